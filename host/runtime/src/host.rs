//! The host side of every imported interface: world-model reads and buffered writes,
//! primitive calls dispatched to the robot, and the capped log.

use crate::bindings::skillhost::skill::{
    arm, base, gripper, log, perception, robot, types, world_model,
};
use crate::bindings::{
    capability_out, pose_in, pose_out, primitive_error_out, value_in, value_out, vec_in, vec_out,
    world_error_out,
};
use crate::exec::{LogLevel, LogLine, PrimitiveCall};
use crate::sandbox::{CappedPipe, Captured, Limiter, Limits};
use crate::{SharedRobot, SharedWorld};
use skillhost_robot::{self as rb, PrimitiveError};
use skillhost_world::{self as wm, Change, ChangeSet, View};
use std::sync::{Arc, Mutex};
use wasmtime::component::ResourceTable;
use wasmtime_wasi::{WasiCtx, WasiCtxView, WasiView};

/// Everything one execution's store holds.
pub(crate) struct HostState {
    wasi: WasiCtx,
    table: ResourceTable,
    pub limiter: Limiter,
    pub output: Arc<Mutex<Captured>>,
    world: SharedWorld,
    robot: Option<SharedRobot>,
    /// Writes of the exported call in progress.
    pub tx: ChangeSet,
    pub logs: Vec<LogLine>,
    log_bytes: usize,
    pub log_dropped: u64,
    limits: Limits,
    pub calls: Vec<PrimitiveCall>,
}

impl HostState {
    pub fn new(world: SharedWorld, robot: Option<SharedRobot>, limits: &Limits) -> HostState {
        let pipe = CappedPipe {
            inner: Arc::new(Mutex::new(Captured::default())),
            cap: limits.output,
        };
        HostState {
            wasi: crate::sandbox::wasi_ctx(&pipe),
            table: ResourceTable::new(),
            limiter: Limiter {
                memory: limits.memory,
                refused: None,
            },
            output: pipe.inner,
            world,
            robot,
            tx: ChangeSet::new(),
            logs: Vec::new(),
            log_bytes: 0,
            log_dropped: 0,
            limits: limits.clone(),
            calls: Vec::new(),
        }
    }

    fn read<R>(&self, f: impl FnOnce(&dyn View) -> R) -> R {
        let world = self.world.read().unwrap_or_else(|p| p.into_inner());
        f(&self.tx.view(&world))
    }

    fn write(&mut self, change: Change) -> Result<bool, types::WorldError> {
        let world = self.world.read().unwrap_or_else(|p| p.into_inner());
        self.tx.record(&world, change).map_err(world_error_out)
    }

    /// Runs a primitive on the robot and records the call in the trace.
    fn primitive<R>(
        &mut self,
        call: &'static str,
        f: impl FnOnce(&mut dyn rb::Robot) -> rb::Result<R>,
    ) -> Result<R, types::PrimitiveError> {
        let (result, duration) = match &self.robot {
            Some(robot) => {
                let mut robot = robot.lock().unwrap_or_else(|p| p.into_inner());
                let start = robot.clock();
                let r = f(&mut *robot);
                (r, robot.clock() - start)
            }
            None => {
                let e = PrimitiveError::Failed(format!(
                    "{call} is not available while the host asks for the descriptor"
                ));
                (Err(e), 0.0)
            }
        };
        self.calls.push(PrimitiveCall {
            call: call.into(),
            duration,
            error: result.as_ref().err().map(|e| e.to_string()),
        });
        result.map_err(primitive_error_out)
    }

    fn peek<R>(&self, f: impl FnOnce(&dyn rb::Robot) -> R, default: R) -> R {
        match &self.robot {
            Some(robot) => f(&*robot.lock().unwrap_or_else(|p| p.into_inner())),
            None => default,
        }
    }
}

fn invalid(message: String) -> types::PrimitiveError {
    types::PrimitiveError::InvalidArgument(message)
}

fn world_invalid(message: String) -> types::WorldError {
    types::WorldError::InvalidArgument(message)
}

impl WasiView for HostState {
    fn ctx(&mut self) -> WasiCtxView<'_> {
        WasiCtxView {
            ctx: &mut self.wasi,
            table: &mut self.table,
        }
    }
}

impl types::Host for HostState {}

fn entity_out(e: &wm::Entity) -> world_model::Entity {
    world_model::Entity {
        id: e.id.clone(),
        kind: e.kind.clone(),
        pose: pose_out(&e.pose),
        size: vec_out(&e.size),
        attributes: e
            .attributes
            .iter()
            .map(|(name, v)| types::Attribute {
                name: name.clone(),
                value: value_out(v),
            })
            .collect(),
    }
}

fn relation_in(r: world_model::Relation) -> wm::Relation {
    wm::Relation {
        name: r.name,
        subject: r.subject,
        object: r.object,
    }
}

impl world_model::Host for HostState {
    fn get(&mut self, id: String) -> Result<world_model::Entity, types::WorldError> {
        self.read(|v| v.entity(&id).map(entity_out))
            .map_err(world_error_out)
    }

    fn find(
        &mut self,
        filter: world_model::Query,
    ) -> Result<Vec<world_model::Entity>, types::WorldError> {
        let near = match filter.near {
            Some(s) => Some(wm::Sphere {
                center: vec_in(&s.center, "near-query centre")
                    .map_err(world_invalid)?
                    .into(),
                radius: s.radius,
            }),
            None => None,
        };
        let query = wm::Query {
            kind: filter.kind,
            attribute: filter.attribute.map(|a| (a.name, value_in(a.value))),
            near,
            at: filter.at,
        };
        self.read(|v| {
            v.find(&query)
                .map(|es| es.into_iter().map(entity_out).collect())
        })
        .map_err(world_error_out)
    }

    fn relations(
        &mut self,
        name: Option<String>,
        subject: Option<String>,
        object: Option<String>,
    ) -> Vec<world_model::Relation> {
        self.read(|v| {
            v.relations(name.as_deref(), subject.as_deref(), object.as_deref())
                .into_iter()
                .map(|r| world_model::Relation {
                    name: r.name,
                    subject: r.subject,
                    object: r.object,
                })
                .collect()
        })
    }

    fn set_pose(&mut self, id: String, pose: types::Pose) -> Result<(), types::WorldError> {
        let pose = pose_in(&pose).map_err(world_invalid)?;
        self.write(Change::SetPose { id, pose }).map(|_| ())
    }

    fn set_attribute(
        &mut self,
        id: String,
        attribute: types::Attribute,
    ) -> Result<(), types::WorldError> {
        let change = Change::SetAttribute {
            id,
            name: attribute.name,
            value: value_in(attribute.value),
        };
        self.write(change).map(|_| ())
    }

    fn remove_attribute(&mut self, id: String, name: String) -> Result<bool, types::WorldError> {
        self.write(Change::RemoveAttribute { id, name })
    }

    fn add_relation(&mut self, relation: world_model::Relation) -> Result<(), types::WorldError> {
        self.write(Change::AddRelation {
            relation: relation_in(relation),
        })
        .map(|_| ())
    }

    fn remove_relation(
        &mut self,
        relation: world_model::Relation,
    ) -> Result<bool, types::WorldError> {
        self.write(Change::RemoveRelation {
            relation: relation_in(relation),
        })
    }

    fn add_entity(&mut self, entity: world_model::Entity) -> Result<(), types::WorldError> {
        let pose = pose_in(&entity.pose).map_err(world_invalid)?;
        let size = vec_in(&entity.size, "entity size").map_err(world_invalid)?;
        let entity = wm::Entity {
            id: entity.id,
            kind: entity.kind,
            pose,
            size,
            attributes: entity
                .attributes
                .into_iter()
                .map(|a| (a.name, value_in(a.value)))
                .collect(),
        };
        self.write(Change::AddEntity { entity }).map(|_| ())
    }

    fn remove_entity(&mut self, id: String) -> Result<(), types::WorldError> {
        self.write(Change::RemoveEntity { id }).map(|_| ())
    }
}

impl arm::Host for HostState {
    fn move_to(&mut self, target: types::Pose) -> Result<arm::MotionReport, types::PrimitiveError> {
        let target = pose_in(&target).map_err(invalid)?;
        let r = self.primitive("arm.move-to", |r| r.move_to(&target))?;
        Ok(arm::MotionReport {
            strategy: match r.strategy {
                rb::MotionStrategy::Planned => arm::MotionStrategy::Planned,
                rb::MotionStrategy::Blind => arm::MotionStrategy::Blind,
            },
            duration: r.duration,
        })
    }

    fn move_guarded(
        &mut self,
        direction: types::Vec3,
        guard: arm::Guard,
    ) -> Result<arm::GuardedReport, types::PrimitiveError> {
        let dir = vec_in(&direction, "direction").map_err(invalid)?;
        if dir.norm() < 1e-9 {
            return Err(invalid("direction must not be the zero vector".into()));
        }
        if !(guard.max_distance.is_finite() && guard.max_distance > 0.0) {
            return Err(invalid(format!(
                "guard max-distance {} must be finite and > 0",
                guard.max_distance
            )));
        }
        if let Some(f) = guard.max_force
            && !(f.is_finite() && f > 0.0)
        {
            return Err(invalid(format!(
                "guard max-force {f} must be finite and > 0"
            )));
        }
        let guard = rb::Guard {
            max_distance: guard.max_distance,
            stop_on_contact: guard.stop_on_contact,
            max_force: guard.max_force,
        };
        let dir = dir.normalize();
        let r = self.primitive("arm.move-guarded", |r| r.move_guarded(&dir, &guard))?;
        Ok(arm::GuardedReport {
            stopped_by: match r.stopped_by {
                rb::StopReason::Contact(with) => arm::StopReason::Contact(with),
                rb::StopReason::Force(f) => arm::StopReason::Force(f),
                rb::StopReason::Distance => arm::StopReason::Distance,
            },
            travelled: r.travelled,
            pose: pose_out(&r.pose),
            duration: r.duration,
        })
    }

    fn current_pose(&mut self) -> types::Pose {
        pose_out(&self.peek(|r| r.tool_pose(), rb::Isometry::identity()))
    }

    fn can_reach(&mut self, target: types::Pose) -> Result<bool, types::PrimitiveError> {
        let target = pose_in(&target).map_err(invalid)?;
        Ok(self.peek(|r| r.can_reach(&target), false))
    }
}

fn status_out(s: rb::GripperStatus) -> gripper::GripperStatus {
    gripper::GripperStatus {
        width: s.width,
        state: match s.state {
            rb::GripState::Open => gripper::GripState::Open,
            rb::GripState::Holding => gripper::GripState::Holding,
            rb::GripState::NoPart => gripper::GripState::NoPart,
        },
    }
}

impl gripper::Host for HostState {
    fn open(&mut self, width: f64) -> Result<gripper::GripperStatus, types::PrimitiveError> {
        if !width.is_finite() {
            return Err(invalid(format!("gripper width {width} is not finite")));
        }
        self.primitive("gripper.open", |r| r.open(width))
            .map(status_out)
    }

    fn close(&mut self, force: f64) -> Result<gripper::GripperStatus, types::PrimitiveError> {
        if !(force.is_finite() && force >= 0.0) {
            return Err(invalid(format!(
                "grip force {force} must be finite and non-negative"
            )));
        }
        self.primitive("gripper.close", |r| r.close(force))
            .map(status_out)
    }

    fn status(&mut self) -> gripper::GripperStatus {
        let idle = rb::GripperStatus {
            width: 0.0,
            state: rb::GripState::NoPart,
        };
        status_out(self.peek(|r| r.gripper_status(), idle))
    }
}

impl base::Host for HostState {
    fn navigate_to(
        &mut self,
        goal: types::Pose,
    ) -> Result<base::NavigationReport, types::PrimitiveError> {
        let goal = pose_in(&goal).map_err(invalid)?;
        let r = self.primitive("base.navigate-to", |r| r.navigate_to(&goal))?;
        Ok(base::NavigationReport {
            pose: pose_out(&r.pose),
            distance: r.distance,
            duration: r.duration,
        })
    }

    fn current_pose(&mut self) -> types::Pose {
        pose_out(&self.peek(|r| r.base_pose(), rb::Isometry::identity()))
    }
}

impl perception::Host for HostState {
    fn detect(
        &mut self,
        region: Option<perception::Region>,
    ) -> Result<Vec<perception::Detection>, types::PrimitiveError> {
        let region = match region {
            Some(r) => {
                let size = vec_in(&r.size, "region size").map_err(invalid)?;
                if size.iter().any(|v| *v <= 0.0) {
                    return Err(invalid("region size must be > 0 along every axis".into()));
                }
                Some(rb::Region {
                    center: pose_in(&r.center).map_err(invalid)?,
                    size,
                })
            }
            None => None,
        };
        let seen = self.primitive("perception.detect", |r| r.detect(region.as_ref()))?;
        Ok(seen
            .into_iter()
            .map(|d| perception::Detection {
                kind: d.kind,
                label: d.label,
                pose: pose_out(&d.pose),
                size: vec_out(&d.size),
            })
            .collect())
    }
}

impl robot::Host for HostState {
    fn info(&mut self) -> robot::RobotInfo {
        let info = self
            .peek(|r| Some(r.info()), None)
            .unwrap_or(rb::RobotInfo {
                profile: "none".into(),
                id: "robot".into(),
                capabilities: Vec::new(),
                gripper_max_width: 0.0,
                rack: None,
            });
        robot::RobotInfo {
            profile: info.profile,
            id: info.id,
            capabilities: info.capabilities.into_iter().map(capability_out).collect(),
            gripper_max_width: info.gripper_max_width,
            rack: info.rack,
        }
    }
}

impl log::Host for HostState {
    fn log(&mut self, level: log::Level, message: String) {
        let mut message = message;
        if message.len() > self.limits.log_line {
            let mut cut = self.limits.log_line;
            while !message.is_char_boundary(cut) {
                cut -= 1;
            }
            message.truncate(cut);
            message.push_str(" …[truncated]");
        }
        if self.log_bytes + message.len() > self.limits.log {
            self.log_dropped += 1;
            return;
        }
        self.log_bytes += message.len();
        let level = match level {
            log::Level::Trace => LogLevel::Trace,
            log::Level::Debug => LogLevel::Debug,
            log::Level::Info => LogLevel::Info,
            log::Level::Warn => LogLevel::Warn,
            log::Level::Error => LogLevel::Error,
        };
        tracing::debug!(target: "skill", ?level, "{message}");
        self.logs.push(LogLine { level, message });
    }
}
