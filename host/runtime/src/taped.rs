//! The host interfaces as the linker sees them: each import goes through
//! [`HostState::tape`], which records it, replays it from a trace, or (usually) just
//! calls the live implementation in `host`.

use crate::bindings::skillhost::skill::{
    arm, base, gripper, log, perception, robot, types, world_model,
};
use crate::host::HostState;
use crate::trace::{Answer, Event, Tape, describe_call, diverged};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

/// A guest-facing result of a host import that may also stop the guest.
type Trap<T> = wasmtime::Result<T>;

/// `HasData` for the taped view of a store's data.
pub(crate) struct Taped;

impl wasmtime::component::HasData for Taped {
    type Data<'a> = TapedHost<'a>;
}

/// A store's host state, seen through the tape.
pub(crate) struct TapedHost<'a>(pub &'a mut HostState);

impl HostState {
    /// Runs one import (`args`: its arguments as a JSON array, `null` when not
    /// taping): `live` when not replaying (recording its answer when
    /// recording); the trace's answer when replaying, if the call is the one the trace
    /// has next.
    pub(crate) fn tape<R: Serialize + DeserializeOwned>(
        &mut self,
        name: &'static str,
        args: Value,
        live: impl FnOnce(&mut HostState) -> Trap<R>,
    ) -> Trap<R> {
        // `log` has its own bound (bytes kept, the rest counted), so a chatty skill is
        // cut, not stopped; every other import counts against the host-call cap.
        if name != "log.log" {
            self.host_calls += 1;
        }
        if self.host_calls > self.limits.host_calls {
            return Err(wasmtime::Error::new(crate::budget::HostStop::Limit(
                format!(
                    "more than {} host calls in one execution",
                    self.limits.host_calls
                ),
            )));
        }
        match &mut self.tape {
            Tape::Off => live(self),
            Tape::Record(_) => {
                let r = live(self);
                let result = match &r {
                    Ok(v) => Answer::Ok(serde_json::to_value(v).unwrap_or(Value::Null)),
                    Err(e) => match e.downcast_ref::<crate::budget::HostStop>() {
                        Some(s) => Answer::Stopped(s.clone()),
                        None => Answer::Aborted(format!("{e:#}")),
                    },
                };
                if let Tape::Record(rec) = &mut self.tape {
                    rec.push(
                        Event::Import {
                            name: name.into(),
                            args,
                            result,
                        },
                        &self.limits,
                    );
                }
                r
            }
            Tape::Replay(rp) => {
                let result = match rp.events.get(rp.next) {
                    Some(Event::Import {
                        name: n,
                        args: a,
                        result,
                    }) if n == name && *a == args => result.clone(),
                    _ => {
                        let expected = rp.expected();
                        let actual = format!("import {}", describe_call(name, &args, None));
                        rp.diverge(expected, actual);
                        return Err(diverged());
                    }
                };
                match result {
                    Answer::Ok(v) => match serde_json::from_value::<R>(v) {
                        Ok(v) => {
                            rp.next += 1;
                            Ok(v)
                        }
                        Err(why) => {
                            let expected = rp.expected();
                            rp.diverge(expected, format!("an answer it cannot read ({why})"));
                            Err(diverged())
                        }
                    },
                    Answer::Stopped(s) => {
                        rp.next += 1;
                        Err(wasmtime::Error::new(s))
                    }
                    Answer::Aborted(m) => {
                        rp.next += 1;
                        Err(wasmtime::Error::msg(m))
                    }
                }
            }
        }
    }
}

/// Implements an interface's `Host` trait for [`TapedHost`], each function taped.
macro_rules! taped {
    ($iface:ident { $( fn $f:ident( $($a:ident : $t:ty),* ) -> $r:ty = $name:literal; )* }) => {
        impl $iface::Host for TapedHost<'_> {
            $(
                fn $f(&mut self, $($a: $t),*) -> Trap<$r> {
                    // The arguments as JSON only when taping: most executions are not.
                    let args = match self.0.tape {
                        Tape::Off => Value::Null,
                        _ => serde_json::to_value(($(&$a,)*)).unwrap_or(Value::Null),
                    };
                    self.0.tape($name, args, |h| <HostState as $iface::Host>::$f(h, $($a),*))
                }
            )*
        }
    };
}

impl types::Host for TapedHost<'_> {}

taped!(world_model {
    fn get(id: String) -> Result<world_model::Entity, types::WorldError> = "world-model.get";
    fn find(filter: world_model::Query) -> Result<Vec<world_model::Entity>, types::WorldError> = "world-model.find";
    fn relations(name: Option<String>, subject: Option<String>, object: Option<String>) -> Vec<world_model::Relation> = "world-model.relations";
    fn set_pose(id: String, pose: types::Pose) -> Result<(), types::WorldError> = "world-model.set-pose";
    fn set_attribute(id: String, attribute: types::Attribute) -> Result<(), types::WorldError> = "world-model.set-attribute";
    fn remove_attribute(id: String, name: String) -> Result<bool, types::WorldError> = "world-model.remove-attribute";
    fn add_relation(relation: world_model::Relation) -> Result<(), types::WorldError> = "world-model.add-relation";
    fn remove_relation(relation: world_model::Relation) -> Result<bool, types::WorldError> = "world-model.remove-relation";
    fn add_entity(entity: world_model::Entity) -> Result<(), types::WorldError> = "world-model.add-entity";
    fn remove_entity(id: String) -> Result<(), types::WorldError> = "world-model.remove-entity";
});

taped!(arm {
    fn move_to(target: types::Pose) -> Result<arm::MotionReport, types::PrimitiveError> = "arm.move-to";
    fn move_guarded(direction: types::Vec3, guard: arm::Guard) -> Result<arm::GuardedReport, types::PrimitiveError> = "arm.move-guarded";
    fn current_pose() -> types::Pose = "arm.current-pose";
    fn can_reach(target: types::Pose) -> Result<bool, types::PrimitiveError> = "arm.can-reach";
});

taped!(gripper {
    fn open(width: f64) -> Result<gripper::GripperStatus, types::PrimitiveError> = "gripper.open";
    fn close(force: f64) -> Result<gripper::GripperStatus, types::PrimitiveError> = "gripper.close";
    fn status() -> gripper::GripperStatus = "gripper.status";
});

taped!(base {
    fn navigate_to(goal: types::Pose) -> Result<base::NavigationReport, types::PrimitiveError> = "base.navigate-to";
    fn current_pose() -> types::Pose = "base.current-pose";
});

taped!(perception {
    fn detect(region: Option<perception::Region>) -> Result<Vec<perception::Detection>, types::PrimitiveError> = "perception.detect";
    fn observe(region: Option<perception::Region>, probes: Vec<types::Vec3>) -> Result<perception::Observation, types::PrimitiveError> = "perception.observe";
});

taped!(robot {
    fn info() -> robot::RobotInfo = "robot.info";
});

taped!(log {
    fn log(level: log::Level, message: String) -> () = "log.log";
});
