//! The skill host runtime: loads skill components with wasmtime, validates and
//! sandboxes them, and runs them against a robot and the world model.
//!
//! - [`Runtime`] owns the engine, the linker with every host interface, the epoch clock
//!   that enforces time budgets, and the sandbox [`Limits`].
//! - [`Runtime::load`] turns component bytes into a [`Skill`]: checked to be a
//!   component of the skill world, importing only what its [`ImportPolicy`] allows,
//!   pre-instantiated once, with a validated descriptor.
//! - [`Runtime::execute`] runs a skill on a fresh instance against a [`Context`] and
//!   returns an [`Execution`] record: the [`Outcome`], committed world-model changes,
//!   primitive calls, logs and captured output.
//!
//! ```no_run
//! use skillhost_runtime::{Argument, Context, ImportPolicy, Runtime};
//! use skillhost_robot::testbot::TestBot;
//! use std::sync::Arc;
//! use parking_lot::{Mutex, RwLock};
//!
//! let rt = Runtime::new(Default::default())?;
//! let skill = rt.load_file("pick_up.wasm".as_ref(), &ImportPolicy::default())?;
//! let ctx = Context {
//!     world: Arc::new(RwLock::new(Default::default())),
//!     robot: Arc::new(Mutex::new(TestBot::new())),
//!     cancel: Default::default(),
//! };
//! let run = rt.execute(&skill, &ctx, &[Argument::entity("object", "BOX-1")])?;
//! println!("{}", run.outcome);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

mod bindings;
mod budget;
pub mod cache;
mod clip;
mod error;
mod exec;
mod holds;
mod host;
mod imports;
mod load;
mod precheck;
mod sandbox;
mod scope;
mod slots;
mod taped;
pub mod testcell;
pub mod trace;

pub use bindings::{PACKAGE, PACKAGE_VERSION};
pub use budget::{Cancel, HostStop};
pub use cache::CompileCache;
pub use error::{ExecError, LoadError, RuntimeError};
pub use exec::{
    Abort, ArgValue, Argument, ConditionFailure, Context, Execution, Instance, LogLevel, LogLine,
    Outcome, Phase, PrimitiveCall, Report, StepFailure,
};
pub use imports::{Import, ImportPolicy, Interface, classify};
pub use load::Skill;
pub use sandbox::Limits;

use parking_lot::{Mutex, RwLock};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The world model, shared between the host and running executions.
pub type SharedWorld = Arc<RwLock<skillhost_world::WorldModel>>;
/// A robot, shared between the host and running executions.
pub type SharedRobot = Arc<Mutex<dyn skillhost_robot::Robot>>;

/// Settings of a [`Runtime`].
#[derive(Debug, Clone, Default)]
pub struct RuntimeConfig {
    /// Sandbox budgets of every execution.
    pub limits: Limits,
    /// Record every execution's trace ([`Execution::trace`], [`trace`]), for offline
    /// replay. Off by default: a trace costs a JSON value per import call.
    pub record_traces: bool,
}

/// The engine, linker and epoch clock shared by every loaded skill.
pub struct Runtime {
    engine: wasmtime::Engine,
    linker: wasmtime::component::Linker<host::HostState>,
    limits: Limits,
    /// Whether executions record their traces.
    record_traces: bool,
    /// Compiling and describing: a few at a time.
    loads: slots::LoadSlots,
    /// The epoch thread's ticks, which every deadline is on.
    ticks: budget::Ticks,
    /// Held for its `Drop`, which stops the epoch thread.
    _ticker: Ticker,
}

/// Advances the engine's epoch every [`exec::TICK`] so that deadlines fire.
struct Ticker {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Ticker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Runtime {
    /// Creates the engine (Cranelift, epoch interruption) and links every host
    /// interface plus the sandboxed WASI baseline.
    pub fn new(config: RuntimeConfig) -> Result<Runtime, RuntimeError> {
        let mut cfg = wasmtime::Config::new();
        cfg.epoch_interruption(true);
        cfg.wasm_component_model(true);
        let engine = wasmtime::Engine::new(&cfg).map_err(|e| RuntimeError(e.to_string()))?;
        let mut linker = wasmtime::component::Linker::new(&engine);
        wasmtime_wasi::p2::add_to_linker_sync(&mut linker)
            .map_err(|e| RuntimeError(e.to_string()))?;
        budget::link_sleeps(&mut linker).map_err(|e| RuntimeError(e.to_string()))?;
        bindings::SkillPlugin::add_to_linker::<_, taped::Taped>(&mut linker, |s| {
            taped::TapedHost(s)
        })
        .map_err(|e| RuntimeError(e.to_string()))?;
        let stop = Arc::new(AtomicBool::new(false));
        let weak = engine.weak();
        let flag = stop.clone();
        let ticks = budget::Ticks::default();
        let clock = ticks.clone();
        let thread = std::thread::Builder::new()
            .name("skillhost-epoch".into())
            .spawn(move || {
                while !flag.load(Ordering::Relaxed) {
                    std::thread::sleep(exec::TICK);
                    match weak.upgrade() {
                        Some(engine) => {
                            clock.advance();
                            engine.increment_epoch();
                        }
                        None => break,
                    }
                }
            })
            .map_err(|e| RuntimeError(format!("cannot start the epoch thread: {e}")))?;
        Ok(Runtime {
            engine,
            linker,
            loads: slots::LoadSlots::new(config.limits.concurrent_loads),
            ticks,
            limits: config.limits,
            record_traces: config.record_traces,
            _ticker: Ticker {
                stop,
                thread: Some(thread),
            },
        })
    }

    /// The sandbox budgets.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The wasmtime engine (for benchmarks and caching).
    pub fn engine(&self) -> &wasmtime::Engine {
        &self.engine
    }
}
