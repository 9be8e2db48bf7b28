//! The host side of every imported interface: world-model reads and buffered writes,
//! primitive calls dispatched to the robot, and the capped log.

use crate::bindings::skillhost::skill::{
    arm, base, gripper, log, perception, robot, types, world_model,
};
use crate::bindings::vec_in;
use crate::budget::{Budget, Cancel, HostStop, Ticks};
use crate::exec::{LogLevel, LogLine, PrimitiveCall};
use crate::holds::{Broken, Holds};
use crate::sandbox::{CappedPipe, Captured, Limiter, Limits};
use crate::scope::Scope;
use crate::{SharedRobot, SharedWorld};
use parking_lot::Mutex;
use skillhost_robot::{self as rb, PrimitiveError};
use skillhost_world::{self as wm, Change, ChangeSet, View};
use std::sync::Arc;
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
    pub(crate) limits: Limits,
    /// Host calls made so far in this execution ([`Limits::host_calls`]).
    pub(crate) host_calls: usize,
    pub calls: Vec<PrimitiveCall>,
    /// The deadline of the call in progress and the execution's cancel flag.
    pub budget: Budget,
    /// Entities the world model held when the execution started.
    entities_at_start: usize,
    /// Bytes the world model held before the execution's first write: summed then,
    /// not for every execution (most read far more than they write).
    bytes_at_start: Option<usize>,
    /// Bytes this execution's writes added (counted when recorded, kept or not).
    bytes_added: usize,
    /// Entities this execution added (counted when recorded, kept or not).
    entities_added: usize,
    /// What the execution may write.
    scope: ScopeState,
    /// What its perception reported, for the write scope (see `scope::Seen`).
    seen: Vec<crate::scope::Seen>,
    /// The hold conditions checked after motions, while `execute` runs.
    pub holds: Option<Holds>,
    /// Recording or replaying the import calls ([`crate::trace`]).
    pub tape: crate::trace::Tape,
}

/// The write scope, built at the first write or detection (most calls never need it).
enum ScopeState {
    /// Anything (`describe`, on its empty world).
    Unscoped,
    /// Not built yet: the execution's entity arguments.
    Pending(Vec<String>),
    /// Built.
    Built(Scope),
}

/// A guest-facing result of a host import that may also stop the guest.
type Trap<T> = wasmtime::Result<T>;

fn stop(s: HostStop) -> wasmtime::Error {
    wasmtime::Error::new(s)
}

impl HostState {
    pub fn new(
        world: SharedWorld,
        robot: Option<SharedRobot>,
        limits: &Limits,
        clock: Ticks,
        cancel: Cancel,
    ) -> HostState {
        let entities_at_start = world.read().len();
        let pipe = CappedPipe {
            inner: Arc::new(Mutex::new(Captured::default())),
            cap: limits.output,
        };
        HostState {
            wasi: crate::sandbox::wasi_ctx(&pipe),
            table: ResourceTable::new(),
            limiter: Limiter::new(limits.memory),
            output: pipe.inner,
            world,
            robot,
            tx: ChangeSet::new(),
            logs: Vec::new(),
            log_bytes: 0,
            log_dropped: 0,
            limits: limits.clone(),
            host_calls: 0,
            calls: Vec::new(),
            budget: Budget::new(clock, cancel),
            entities_at_start,
            bytes_at_start: None,
            bytes_added: 0,
            entities_added: 0,
            scope: ScopeState::Unscoped,
            seen: Vec::new(),
            holds: None,
            tape: crate::trace::Tape::Off,
        }
    }

    /// Limits the execution's writes to the scope of its entity `arguments`.
    pub fn limit_writes(&mut self, arguments: Vec<String>) {
        self.scope = ScopeState::Pending(arguments);
    }

    /// The write scope, built on first use; `None` when unscoped.
    fn scope(&mut self) -> Option<&mut Scope> {
        if let ScopeState::Pending(arguments) = &self.scope {
            let robot = self.peek(|r| r.info().id, "robot".to_string());
            let world = self.world.read();
            let built = Scope::new(&*world, &robot, arguments.iter().map(String::as_str));
            drop(world);
            self.scope = ScopeState::Built(built);
        }
        match &mut self.scope {
            ScopeState::Built(s) => Some(s),
            _ => None,
        }
    }

    /// The store's resource table (WASI pollables live there).
    pub fn table(&mut self) -> &mut ResourceTable {
        &mut self.table
    }

    /// Every import starts here: a guest past its deadline or cancelled stops now,
    /// even if it spends all its time in host calls.
    fn enter(&self) -> Trap<()> {
        self.budget.check().map_err(stop)
    }

    fn read<R>(&self, f: impl FnOnce(&dyn View) -> R) -> R {
        let world = self.world.read();
        f(&self.tx.view(&world))
    }

    /// Records a world-model write after the per-call and per-execution limits.
    fn write(&mut self, change: Change) -> Trap<Result<bool, types::WorldError>> {
        self.enter()?;
        if self.tx.changes().len() >= self.limits.changes {
            return Err(stop(HostStop::Limit(format!(
                "more than {} world-model changes in one call",
                self.limits.changes
            ))));
        }
        // Past a limit the call stops (and its writes are discarded): a skill that
        // floods the model is not left to decide what to keep of it.
        self.check_sizes(&change)
            .map_err(|e| stop(HostStop::Limit(e)))?;
        let plain = match &self.scope {
            ScopeState::Pending(arguments) => {
                crate::scope::plainly_allowed(&change, arguments, || {
                    self.peek(|r| r.info().id, "robot".to_string())
                })
            }
            _ => false,
        };
        if !plain {
            self.scope();
        }
        if let ScopeState::Built(scope) = &mut self.scope {
            let world = self.world.read();
            if let Err(e) = scope.allows(&change, &self.seen, &self.tx.view(&world)) {
                return Ok(Err(world_invalid(e)));
            }
        }
        if matches!(change, Change::AddEntity { .. }) {
            if self.entities_added >= self.limits.new_entities {
                return Err(stop(HostStop::Limit(format!(
                    "an execution may add at most {} entities",
                    self.limits.new_entities
                ))));
            }
            if self.entities_at_start + self.entities_added >= self.limits.world_entities {
                return Err(stop(HostStop::Limit(format!(
                    "the world model may hold at most {} entities",
                    self.limits.world_entities
                ))));
            }
        }
        let added = match &change {
            Change::AddEntity { entity } => Some(entity.id.clone()),
            _ => None,
        };
        let world = self.world.read();
        let at_start = *self
            .bytes_at_start
            .get_or_insert_with(|| world.approx_bytes());
        let growth = self.growth(&self.tx.view(&world), at_start, &change)?;
        let r = self.tx.record(&world, change).map_err(Into::into);
        drop(world);
        if r.is_ok() {
            self.bytes_added += growth;
        }
        if r.is_ok()
            && let Some(id) = added
        {
            self.entities_added += 1;
            if let Some(scope) = self.scope() {
                scope.add(id);
            }
        }
        Ok(r)
    }

    /// How many bytes `change` adds to the world model seen through `view` (which held
    /// `at_start` bytes before this execution wrote); stops the call when the entity it
    /// writes or the whole model would pass its bound.
    fn growth(&self, view: &dyn View, at_start: usize, change: &Change) -> Trap<usize> {
        let (id, after, before) = match change {
            Change::AddEntity { entity } => (&entity.id, entity.approx_bytes(), 0),
            Change::SetAttribute { id, name, value } => {
                let Some(e) = view.get(id) else {
                    return Ok(0);
                };
                let before = e.approx_bytes();
                let old = e
                    .attributes
                    .get(name)
                    .map_or(0, |v| wm::Entity::attribute_bytes(name, v));
                let after = before - old + wm::Entity::attribute_bytes(name, value);
                (id, after, before)
            }
            _ => return Ok(0),
        };
        if after > self.limits.entity_bytes {
            return Err(stop(HostStop::Limit(format!(
                "entity `{id}` would hold {after} bytes (limit {} bytes)",
                self.limits.entity_bytes
            ))));
        }
        let grows = after.saturating_sub(before);
        let total = at_start + self.bytes_added + grows;
        if total > self.limits.world_bytes {
            return Err(stop(HostStop::Limit(format!(
                "the world model would hold {total} bytes (limit {} bytes)",
                self.limits.world_bytes
            ))));
        }
        Ok(grows)
    }

    /// Every text a write carries is within the text limit.
    fn check_sizes(&self, change: &Change) -> Result<(), String> {
        let max = self.limits.text;
        let check = |what: &str, text: &str| {
            if text.len() > max {
                Err(format!(
                    "{what} is {} bytes long (limit {max} bytes)",
                    text.len()
                ))
            } else {
                Ok(())
            }
        };
        let value = |name: &str, v: &wm::Value| match v {
            wm::Value::Text(t) => check(&format!("text value of `{name}`"), t),
            _ => Ok(()),
        };
        match change {
            Change::AddEntity { entity } => {
                check("entity id", &entity.id)?;
                check("entity kind", &entity.kind)?;
                if entity.attributes.len() > 256 {
                    return Err(format!(
                        "entity `{}` has {} attributes (limit 256)",
                        entity.id,
                        entity.attributes.len()
                    ));
                }
                for (n, v) in &entity.attributes {
                    check("attribute name", n)?;
                    value(n, v)?;
                }
                Ok(())
            }
            Change::SetAttribute { id, name, value: v } => {
                check("entity id", id)?;
                check("attribute name", name)?;
                value(name, v)
            }
            Change::RemoveEntity { id }
            | Change::SetPose { id, .. }
            | Change::RemoveAttribute { id, .. } => check("entity id", id),
            Change::AddRelation { relation } | Change::RemoveRelation { relation } => {
                check("relation name", &relation.name)?;
                check("relation subject", &relation.subject)?;
                check("relation object", &relation.object)
            }
        }
    }

    /// Runs a primitive on the robot and records the call in the trace. The budget is
    /// checked before (and after: a slow primitive does not buy the guest more time).
    fn primitive<R>(
        &mut self,
        call: &'static str,
        f: impl FnOnce(&mut dyn rb::Robot) -> rb::Result<R>,
    ) -> Trap<Result<R, types::PrimitiveError>> {
        self.enter()?;
        if self.calls.len() >= self.limits.primitive_calls {
            return Err(stop(HostStop::Limit(format!(
                "more than {} primitive calls in one execution",
                self.limits.primitive_calls
            ))));
        }
        let (result, duration) = match &self.robot {
            Some(robot) => {
                let mut robot = robot.lock();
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
        if crate::holds::can_break(call)
            && let Some(b) = self.broken_hold()
        {
            return Err(stop(HostStop::Hold {
                condition: b.condition,
                reason: b.reason,
                after: format!("{call} (primitive call {})", self.calls.len()),
            }));
        }
        self.enter()?;
        Ok(result.map_err(Into::into))
    }

    /// The first hold condition that no longer holds, if any are being checked.
    pub fn broken_hold(&self) -> Option<Broken> {
        let holds = self.holds.as_ref()?;
        let grasping = self.peek(
            |r| r.gripper_status().state == rb::GripState::Holding,
            false,
        );
        let world = self.world.read();
        holds.broken(&self.tx.view(&world), grasping)
    }

    fn peek<R>(&self, f: impl FnOnce(&dyn rb::Robot) -> R, default: R) -> R {
        match &self.robot {
            Some(robot) => f(&*robot.lock()),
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

impl world_model::Host for HostState {
    fn get(&mut self, id: String) -> Trap<Result<world_model::Entity, types::WorldError>> {
        self.enter()?;
        Ok(self
            .read(|v| v.entity(&id).map(Into::into))
            .map_err(Into::into))
    }

    fn find(
        &mut self,
        filter: world_model::Query,
    ) -> Trap<Result<Vec<world_model::Entity>, types::WorldError>> {
        self.enter()?;
        let near = match filter.near {
            Some(s) => match vec_in(&s.center, "near-query centre") {
                Ok(c) => Some(wm::Sphere {
                    center: c.into(),
                    radius: s.radius,
                }),
                Err(e) => return Ok(Err(world_invalid(e))),
            },
            None => None,
        };
        let query = wm::Query {
            kind: filter.kind,
            attribute: filter.attribute.map(|a| (a.name, a.value.into())),
            near,
            at: filter.at,
        };
        Ok(self
            .read(|v| {
                v.find(&query)
                    .map(|es| es.into_iter().map(Into::into).collect())
            })
            .map_err(Into::into))
    }

    fn relations(
        &mut self,
        name: Option<String>,
        subject: Option<String>,
        object: Option<String>,
    ) -> Trap<Vec<world_model::Relation>> {
        self.enter()?;
        Ok(self.read(|v| {
            v.relations(name.as_deref(), subject.as_deref(), object.as_deref())
                .into_iter()
                .map(|r| world_model::Relation {
                    name: r.name,
                    subject: r.subject,
                    object: r.object,
                })
                .collect()
        }))
    }

    fn set_pose(&mut self, id: String, pose: types::Pose) -> Trap<Result<(), types::WorldError>> {
        self.enter()?;
        let pose = match rb::Isometry::try_from(&pose) {
            Ok(p) => p,
            Err(e) => return Ok(Err(world_invalid(e))),
        };
        Ok(self.write(Change::SetPose { id, pose })?.map(|_| ()))
    }

    fn set_attribute(
        &mut self,
        id: String,
        attribute: types::Attribute,
    ) -> Trap<Result<(), types::WorldError>> {
        let change = Change::SetAttribute {
            id,
            name: attribute.name,
            value: attribute.value.into(),
        };
        Ok(self.write(change)?.map(|_| ()))
    }

    fn remove_attribute(
        &mut self,
        id: String,
        name: String,
    ) -> Trap<Result<bool, types::WorldError>> {
        self.write(Change::RemoveAttribute { id, name })
    }

    fn add_relation(
        &mut self,
        relation: world_model::Relation,
    ) -> Trap<Result<(), types::WorldError>> {
        Ok(self
            .write(Change::AddRelation {
                relation: relation.into(),
            })?
            .map(|_| ()))
    }

    fn remove_relation(
        &mut self,
        relation: world_model::Relation,
    ) -> Trap<Result<bool, types::WorldError>> {
        self.write(Change::RemoveRelation {
            relation: relation.into(),
        })
    }

    fn add_entity(&mut self, entity: world_model::Entity) -> Trap<Result<(), types::WorldError>> {
        self.enter()?;
        let parts = rb::Isometry::try_from(&entity.pose)
            .and_then(|pose| vec_in(&entity.size, "entity size").map(|size| (pose, size)));
        let (pose, size) = match parts {
            Ok(p) => p,
            Err(e) => return Ok(Err(world_invalid(e))),
        };
        let entity = wm::Entity {
            id: entity.id,
            kind: entity.kind,
            pose,
            size,
            attributes: entity
                .attributes
                .into_iter()
                .map(|a| (a.name, a.value.into()))
                .collect(),
        };
        Ok(self.write(Change::AddEntity { entity })?.map(|_| ()))
    }

    fn remove_entity(&mut self, id: String) -> Trap<Result<(), types::WorldError>> {
        Ok(self.write(Change::RemoveEntity { id })?.map(|_| ()))
    }
}

/// How far from a detection's centre (beyond half its diagonal) a modelled entity
/// counts as the one perceived [m].
const PERCEIVED_MARGIN: f64 = 0.05;

/// Largest distance a guarded arm motion may be asked to travel [m].
const MAX_GUARD_DISTANCE: f64 = 10.0;
/// Largest grip force a skill may ask for [N].
const MAX_GRIP_FORCE: f64 = 10_000.0;

impl arm::Host for HostState {
    fn move_to(
        &mut self,
        target: types::Pose,
    ) -> Trap<Result<arm::MotionReport, types::PrimitiveError>> {
        self.enter()?;
        let target = match rb::Isometry::try_from(&target) {
            Ok(t) => t,
            Err(e) => return Ok(Err(invalid(e))),
        };
        Ok(self
            .primitive("arm.move-to", |r| r.move_to(&target))?
            .map(|r| arm::MotionReport {
                strategy: match r.strategy {
                    rb::MotionStrategy::Planned => arm::MotionStrategy::Planned,
                    rb::MotionStrategy::Blind => arm::MotionStrategy::Blind,
                },
                duration: r.duration,
            }))
    }

    fn move_guarded(
        &mut self,
        direction: types::Vec3,
        guard: arm::Guard,
    ) -> Trap<Result<arm::GuardedReport, types::PrimitiveError>> {
        self.enter()?;
        let dir = match vec_in(&direction, "direction") {
            Ok(d) => d,
            Err(e) => return Ok(Err(invalid(e))),
        };
        if dir.norm() < 1e-9 {
            return Ok(Err(invalid("direction must not be the zero vector".into())));
        }
        if !(guard.max_distance.is_finite()
            && guard.max_distance > 0.0
            && guard.max_distance <= MAX_GUARD_DISTANCE)
        {
            return Ok(Err(invalid(format!(
                "guard max-distance {} must be in (0, {MAX_GUARD_DISTANCE}] m",
                guard.max_distance
            ))));
        }
        if let Some(f) = guard.max_force
            && !(f.is_finite() && f > 0.0 && f <= MAX_GRIP_FORCE)
        {
            return Ok(Err(invalid(format!(
                "guard max-force {f} must be in (0, {MAX_GRIP_FORCE}] N"
            ))));
        }
        let guard = rb::Guard {
            max_distance: guard.max_distance,
            stop_on_contact: guard.stop_on_contact,
            max_force: guard.max_force,
        };
        let dir = dir.normalize();
        Ok(self
            .primitive("arm.move-guarded", |r| r.move_guarded(&dir, &guard))?
            .map(|r| arm::GuardedReport {
                stopped_by: match r.stopped_by {
                    rb::StopReason::Contact(with) => arm::StopReason::Contact(with),
                    rb::StopReason::Force(f) => arm::StopReason::Force(f),
                    rb::StopReason::Distance => arm::StopReason::Distance,
                },
                travelled: r.travelled,
                pose: (&r.pose).into(),
                duration: r.duration,
            }))
    }

    fn current_pose(&mut self) -> Trap<types::Pose> {
        self.enter()?;
        Ok((&self.peek(|r| r.tool_pose(), rb::Isometry::identity())).into())
    }

    fn can_reach(&mut self, target: types::Pose) -> Trap<Result<bool, types::PrimitiveError>> {
        self.enter()?;
        Ok(match rb::Isometry::try_from(&target) {
            Ok(t) => Ok(self.peek(|r| r.can_reach(&t), false)),
            Err(e) => Err(invalid(e)),
        })
    }
}

impl gripper::Host for HostState {
    fn open(&mut self, width: f64) -> Trap<Result<gripper::GripperStatus, types::PrimitiveError>> {
        self.enter()?;
        if !(width.is_finite() && width >= 0.0) {
            return Ok(Err(invalid(format!(
                "gripper width {width} must be finite and non-negative"
            ))));
        }
        Ok(self
            .primitive("gripper.open", |r| r.open(width))?
            .map(Into::into))
    }

    fn close(&mut self, force: f64) -> Trap<Result<gripper::GripperStatus, types::PrimitiveError>> {
        self.enter()?;
        if !(force.is_finite() && (0.0..=MAX_GRIP_FORCE).contains(&force)) {
            return Ok(Err(invalid(format!(
                "grip force {force} must be in [0, {MAX_GRIP_FORCE}] N"
            ))));
        }
        Ok(self
            .primitive("gripper.close", |r| r.close(force))?
            .map(Into::into))
    }

    fn status(&mut self) -> Trap<gripper::GripperStatus> {
        self.enter()?;
        let idle = rb::GripperStatus {
            width: 0.0,
            state: rb::GripState::NoPart,
        };
        Ok(self.peek(|r| r.gripper_status(), idle).into())
    }
}

impl base::Host for HostState {
    fn navigate_to(
        &mut self,
        goal: types::Pose,
    ) -> Trap<Result<base::NavigationReport, types::PrimitiveError>> {
        self.enter()?;
        let goal = match rb::Isometry::try_from(&goal) {
            Ok(g) => g,
            Err(e) => return Ok(Err(invalid(e))),
        };
        Ok(self
            .primitive("base.navigate-to", |r| r.navigate_to(&goal))?
            .map(|r| base::NavigationReport {
                pose: (&r.pose).into(),
                distance: r.distance,
                duration: r.duration,
            }))
    }

    fn current_pose(&mut self) -> Trap<types::Pose> {
        self.enter()?;
        Ok((&self.peek(|r| r.base_pose(), rb::Isometry::identity())).into())
    }
}

impl HostState {
    /// Keeps what a look perceived for the write scope: what a code names, and what the
    /// model has where something was seen (a detection by object model carries no id).
    /// Resolved against the model only when a write needs it.
    fn perceived(&mut self, seen: &[rb::Detection]) {
        if matches!(self.scope, ScopeState::Unscoped) {
            return;
        }
        self.seen.extend(seen.iter().map(|d| crate::scope::Seen {
            label: d.label.clone(),
            at: d.pose.translation.vector,
            reach: d.size.norm() / 2.0 + PERCEIVED_MARGIN,
        }));
    }
}

impl perception::Host for HostState {
    fn detect(
        &mut self,
        region: Option<perception::Region>,
    ) -> Trap<Result<Vec<perception::Detection>, types::PrimitiveError>> {
        self.enter()?;
        let region = match region.as_ref().map(rb::Region::try_from).transpose() {
            Ok(r) => r,
            Err(e) => return Ok(Err(invalid(e))),
        };
        let seen = self.primitive("perception.detect", |r| r.detect(region.as_ref()))?;
        if let Ok(seen) = &seen {
            self.perceived(seen);
        }
        Ok(seen.map(|s| s.into_iter().map(Into::into).collect()))
    }

    fn observe(
        &mut self,
        region: Option<perception::Region>,
        probes: Vec<types::Vec3>,
    ) -> Trap<Result<perception::Observation, types::PrimitiveError>> {
        self.enter()?;
        let region = match region.as_ref().map(rb::Region::try_from).transpose() {
            Ok(r) => r,
            Err(e) => return Ok(Err(invalid(e))),
        };
        if probes.len() > rb::MAX_PROBES {
            return Ok(Err(invalid(format!(
                "{} probe points; at most {}",
                probes.len(),
                rb::MAX_PROBES
            ))));
        }
        let probes = match probes
            .iter()
            .map(|p| vec_in(p, "probe point").map(rb::Point::from))
            .collect::<Result<Vec<_>, _>>()
        {
            Ok(p) => p,
            Err(e) => return Ok(Err(invalid(e))),
        };
        let seen = self.primitive("perception.observe", |r| {
            r.observe(region.as_ref(), &probes)
        })?;
        if let Ok(o) = &seen {
            self.perceived(&o.detections);
        }
        Ok(seen.map(|o| perception::Observation {
            detections: o.detections.into_iter().map(Into::into).collect(),
            coverage: o.coverage,
            view: perception::SensorView {
                pose: (&o.view.pose).into(),
                horizontal_fov: o.view.horizontal_fov,
                vertical_fov: o.view.vertical_fov,
                min_range: o.view.min_range,
                max_range: o.view.max_range,
            },
            probes: o
                .probes
                .into_iter()
                .map(|v| match v {
                    rb::Visibility::Visible => perception::Visibility::Visible,
                    rb::Visibility::OutOfView => perception::Visibility::OutOfView,
                    rb::Visibility::Occluded => perception::Visibility::Occluded,
                })
                .collect(),
        }))
    }
}

impl robot::Host for HostState {
    fn info(&mut self) -> Trap<robot::RobotInfo> {
        self.enter()?;
        let info = self
            .peek(|r| Some(r.info()), None)
            .unwrap_or(rb::RobotInfo {
                profile: "none".into(),
                id: "robot".into(),
                capabilities: Vec::new(),
                gripper_max_width: 0.0,
                rack: None,
                reach: None,
            });
        Ok(robot::RobotInfo {
            profile: info.profile,
            id: info.id,
            capabilities: info.capabilities.into_iter().map(Into::into).collect(),
            gripper_max_width: info.gripper_max_width,
            rack: info.rack,
        })
    }
}

impl log::Host for HostState {
    fn log(&mut self, level: log::Level, message: String) -> Trap<()> {
        self.enter()?;
        let message = crate::clip::text(message, self.limits.log_line);
        if self.log_bytes + message.len() > self.limits.log {
            self.log_dropped += 1;
            return Ok(());
        }
        self.log_bytes += message.len();
        let level = match level {
            log::Level::Trace => LogLevel::Trace,
            log::Level::Debug => LogLevel::Debug,
            log::Level::Info => LogLevel::Info,
            log::Level::Warn => LogLevel::Warn,
            log::Level::Error => LogLevel::Error,
        };
        self.logs.push(LogLine { level, message });
        Ok(())
    }
}
