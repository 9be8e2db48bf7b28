//! Write skillhost skills in plain Rust.
//!
//! A skill is a type implementing [`Skill`] — describe, check preconditions, execute,
//! check postconditions — registered with [`export_skill!`]. The robot's primitives
//! ([`arm`], [`gripper`], [`base`], [`perception`], [`robot`]) and the [`world`] model
//! are plain functions with nalgebra poses; [`log`] writes to the host's log. The
//! WebAssembly plumbing stays inside this crate.
//!
//! ```ignore
//! use skillhost_sdk::prelude::*;
//!
//! #[derive(Default)]
//! struct Wave;
//!
//! impl Skill for Wave {
//!     fn describe() -> Descriptor {
//!         Descriptor::new("wave", env!("CARGO_PKG_VERSION"), "Wave the arm")
//!             .requires(Capability::Arm)
//!     }
//!     fn execute(&mut self, _args: &Args) -> Result<Report, StepFailure> {
//!         let here = arm::current_pose();
//!         arm::move_to(&here).map_err(|e| StepFailure::new("wave", "arm did not move").caused_by(e))?;
//!         Ok(Report::new("waved"))
//!     }
//! }
//!
//! export_skill!(Wave);
//! ```
//!
//! Build with `cargo build --target wasm32-wasip2 --release`; the `.wasm` in
//! `target/wasm32-wasip2/release/` is the component. See docs/writing-a-skill.md.

#![deny(missing_docs)]

#[doc(hidden)]
pub mod bindings {
    #![allow(missing_docs, reason = "generated code")]
    wit_bindgen::generate!({
        path: "wit",
        world: "skill-plugin",
        pub_export_macro: true,
        export_macro_name: "__export_skill_world",
        default_bindings_module: "skillhost_sdk::bindings",
        additional_derives: [PartialEq],
    });
}

mod convert;
mod descriptor;
mod skill;

pub mod arm;
pub mod base;
pub mod blind;
pub mod contract;
pub mod gripper;
pub mod log;
pub mod math;
pub mod mobile;
pub mod perception;
pub mod pick;
pub mod place;
pub mod robot;
pub mod survey;
pub mod world;

pub use descriptor::{Descriptor, Param};
pub use skill::{Args, ConditionFailure, Report, Skill, StepFailure};
pub use types::{Capability, PrimitiveError};
pub use world::Value;

/// Value types shared by the primitive modules.
pub mod types {
    pub use crate::bindings::skillhost::skill::types::Capability;
    pub use crate::convert::PrimitiveError;
}

/// Everything a skill usually needs.
pub mod prelude {
    pub use crate::math::{Isometry, Point, Pose, Rotation, Vector};
    pub use crate::{
        Args, Capability, ConditionFailure, Descriptor, Param, PrimitiveError, Report, Skill,
        StepFailure, Value, arm, base, contract, export_skill, gripper, log, mobile, perception,
        robot, world,
    };
}

/// Registers `$ty` (a [`Skill`] + `Default`) as this component's skill.
#[macro_export]
macro_rules! export_skill {
    ($ty:ty) => {
        #[doc(hidden)]
        struct __SkillhostExport;

        impl $crate::bindings::exports::skillhost::skill::skill::Guest for __SkillhostExport {
            fn describe() -> $crate::bindings::exports::skillhost::skill::skill::Descriptor {
                $crate::__private::describe::<$ty>()
            }
            fn check_preconditions(
                args: ::std::vec::Vec<$crate::bindings::exports::skillhost::skill::skill::Argument>,
            ) -> ::std::result::Result<(), ::std::vec::Vec<$crate::bindings::exports::skillhost::skill::skill::ConditionFailure>> {
                $crate::__private::check_preconditions::<$ty>(args)
            }
            fn execute(
                args: ::std::vec::Vec<$crate::bindings::exports::skillhost::skill::skill::Argument>,
            ) -> ::std::result::Result<
                $crate::bindings::exports::skillhost::skill::skill::ExecutionReport,
                $crate::bindings::exports::skillhost::skill::skill::StepFailure,
            > {
                $crate::__private::execute::<$ty>(args)
            }
            fn check_postconditions(
                args: ::std::vec::Vec<$crate::bindings::exports::skillhost::skill::skill::Argument>,
            ) -> ::std::result::Result<(), ::std::vec::Vec<$crate::bindings::exports::skillhost::skill::skill::ConditionFailure>> {
                $crate::__private::check_postconditions::<$ty>(args)
            }
        }

        $crate::bindings::__export_skill_world!(__SkillhostExport with_types_in $crate::bindings);
    };
}

#[doc(hidden)]
pub mod __private {
    pub use crate::skill::{check_postconditions, check_preconditions, describe, execute};
}
