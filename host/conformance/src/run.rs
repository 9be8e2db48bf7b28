//! Running one case on one robot profile: a fresh simulated robot in the case's
//! scenario, the set-up steps, the call, the comparison. With `ros2:PROFILE` the fresh
//! simulated robot is served on ROS 2 and driven over DDS ([`OverDds`]): each worker
//! thread serves one simulator per profile, under a namespace of its own on the
//! profile's DDS domain (`ROS_DOMAIN_ID` when set), and resets it between cases.

use crate::file::{Case, Check, Expect, Suite};
use parking_lot::{Mutex, RwLock};
use serde::Serialize;
use skillhost_runtime::{Context, Outcome, Runtime};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_sim_ros2::OverDds;
use skillhost_tasks::{Library, StepResult, Task};
use skillhost_world::{HOLDING, Query, View};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What a robot over ROS 2 is named with: `ros2:pr2`.
pub const ROS2_PREFIX: &str = "ros2:";

/// Simulators served over ROS 2 by this process, for namespaces of their own.
static SERVED: AtomicUsize = AtomicUsize::new(0);

/// A simulator served over ROS 2 and its backend, kept for the next case.
struct Served {
    robot: Arc<Mutex<OverDds>>,
    sim: Arc<Mutex<SimRobot>>,
}

thread_local! {
    /// This thread's served simulators, by profile name: each case resets one instead of
    /// starting another (discovery takes longer than a case).
    static POOL: std::cell::RefCell<std::collections::HashMap<String, Served>> =
        Default::default();
}

/// The robot a case drives and the simulator behind it: `fresh` itself, or `fresh`
/// served over DDS (the profile `over_ros2`).
fn robot_of(
    fresh: SimRobot,
    over_ros2: Option<&str>,
) -> Result<(skillhost_runtime::SharedRobot, Arc<Mutex<SimRobot>>), String> {
    let Some(name) = over_ros2 else {
        let sim = Arc::new(Mutex::new(fresh));
        return Ok((sim.clone(), sim));
    };
    POOL.with_borrow_mut(|pool| {
        if let Some(s) = pool.get(name) {
            let reset = s.robot.lock().reset(fresh);
            return match reset {
                Ok(()) => Ok((
                    s.robot.clone() as skillhost_runtime::SharedRobot,
                    s.sim.clone(),
                )),
                Err(e) => {
                    pool.remove(name);
                    Err(format!("resetting the simulator served on ROS 2: {e}"))
                }
            };
        }
        let sim = Arc::new(Mutex::new(fresh));
        let robot = Arc::new(Mutex::new(serve(&sim, name)?));
        pool.insert(
            name.to_string(),
            Served {
                robot: robot.clone(),
                sim: sim.clone(),
            },
        );
        Ok((robot as skillhost_runtime::SharedRobot, sim))
    })
}

/// Serves `sim` on the interfaces of profile `name` under a namespace of its own, and
/// connects the backend.
fn serve(sim: &Arc<Mutex<SimRobot>>, name: &str) -> Result<OverDds, String> {
    let path = Profile::path_of(name).map_err(|e| e.to_string())?;
    let mut profile = skillhost_ros2::Ros2Profile::load(&path).map_err(|e| e.to_string())?;
    if let Some(d) = std::env::var("ROS_DOMAIN_ID")
        .ok()
        .and_then(|d| d.trim().parse().ok())
    {
        profile.interfaces.domain_id = d;
    }
    let namespace = format!(
        "/skillhost_conformance_{}_{}",
        std::process::id(),
        SERVED.fetch_add(1, Ordering::Relaxed)
    );
    OverDds::start(sim.clone(), profile, &namespace).map_err(|e| e.to_string())
}

/// Whether a case held.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", content = "why", rename_all = "kebab-case")]
pub enum Verdict {
    /// The call ended as expected and every check held.
    Pass,
    /// It did not: what differed.
    Fail(String),
    /// The case could not be run (scenario, profile or set-up failed).
    Error(String),
}

/// The result of one case on one profile.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// The skill under test.
    pub skill: String,
    /// The profile.
    pub robot: String,
    /// The case.
    pub case: String,
    /// Pass, fail or error.
    pub verdict: Verdict,
    /// What the call did, in one line ("succeeded: ...", "preconditions failed: ...").
    pub observed: String,
    /// Simulated time of the call under test [s].
    pub sim_time: f64,
    /// Simulated time of the set-up steps [s].
    pub setup_time: f64,
    /// Wall-clock time of the whole case [ms].
    pub wall_ms: f64,
}

impl CaseResult {
    /// Whether it passed.
    pub fn passed(&self) -> bool {
        self.verdict == Verdict::Pass
    }
}

fn kind_of(outcome: &Outcome) -> Expect {
    match outcome {
        Outcome::Succeeded { .. } => Expect::Success,
        Outcome::MissingCapabilities { .. } => Expect::MissingCapabilities,
        Outcome::PreconditionsFailed { .. } => Expect::Precondition,
        Outcome::StepFailed { .. } => Expect::Execution,
        Outcome::HoldFailed { .. } => Expect::Hold,
        Outcome::PostconditionsFailed { .. } => Expect::Postcondition,
        Outcome::Aborted { .. } => Expect::Aborted,
    }
}

/// The checks that do not hold, in the world model or in the simulator's truth.
fn failed_checks(
    checks: &[Check],
    ctx: &Context,
    sim: &SimRobot,
    before: &std::collections::BTreeSet<String>,
) -> Vec<String> {
    let world = ctx.world.read();
    let held: Vec<String> = world
        .relations(Some(HOLDING), None, None)
        .into_iter()
        .map(|r| r.object)
        .collect();
    let mut out = Vec::new();
    for c in checks {
        match c {
            Check::Holds(id) => {
                if !held.contains(id) {
                    out.push(format!(
                        "world model: not holding `{id}` (holding {held:?})"
                    ));
                }
                if sim.held() != Some(id.as_str()) {
                    out.push(format!(
                        "truth: the gripper holds {:?}, not `{id}`",
                        sim.held()
                    ));
                }
            }
            Check::HoldsNothing => {
                if !held.is_empty() {
                    out.push(format!("world model: holding {held:?}"));
                }
                if let Some(h) = sim.held() {
                    out.push(format!("truth: the gripper holds `{h}`"));
                }
            }
            Check::At { item, location } => {
                let there = world
                    .find(&Query::kind("item").at(location))
                    .map(|es| es.iter().any(|e| &e.id == item))
                    .unwrap_or(false);
                if !there {
                    out.push(format!("world model: `{item}` is not at `{location}`"));
                }
                // The truth knows fixtures; the rack is checked in the world model.
                if sim.world().fixture(location).is_some() {
                    let on = sim
                        .world()
                        .item_index(item)
                        .and_then(|i| sim.world().resting_on(i))
                        .map(|f| f.id.clone());
                    if on.as_deref() != Some(location.as_str()) {
                        out.push(format!("truth: `{item}` rests on {on:?}, not `{location}`"));
                    }
                }
            }
            Check::Added(id) => {
                if before.contains(id) {
                    out.push(format!("world model: `{id}` was there before the call"));
                } else if world.get(id).is_none() {
                    out.push(format!("world model: `{id}` was not added"));
                }
            }
            Check::Removed(id) => {
                if !before.contains(id) {
                    out.push(format!("world model: `{id}` was not there before the call"));
                } else if world.get(id).is_some() {
                    out.push(format!("world model: `{id}` is still there"));
                }
            }
            Check::Attribute { id, name, value } => {
                match world.get(id).map(|e| e.attribute(name)) {
                    None => out.push(format!("world model: no entity `{id}`")),
                    Some(v) if v == Some(value) => {}
                    Some(Some(v)) => {
                        out.push(format!("world model: {id}.{name} = {v}, not {value}"))
                    }
                    Some(None) => out.push(format!("world model: {id} has no `{name}`")),
                }
            }
            Check::Relation { relation: r, holds } => {
                let found = !world
                    .relations(Some(&r.name), Some(&r.subject), Some(&r.object))
                    .is_empty();
                if found != *holds {
                    out.push(format!(
                        "world model: {}({}, {}) {}",
                        r.name,
                        r.subject,
                        r.object,
                        if *holds { "does not hold" } else { "holds" }
                    ));
                }
            }
        }
    }
    out
}

/// Runs `case` of `suite` on the profile `robot` (a shipped name or a profile file;
/// `ros2:` before it: over ROS 2), with the skills of `library` (which must hold the
/// skill under test and every set-up skill).
pub fn run_case(
    rt: &Runtime,
    library: &Library,
    suite: &Suite,
    case: &Case,
    robot: &str,
) -> CaseResult {
    let started = Instant::now();
    let mut result = CaseResult {
        skill: suite.skill.clone(),
        robot: robot.to_string(),
        case: case.name.clone(),
        verdict: Verdict::Pass,
        observed: String::new(),
        sim_time: 0.0,
        setup_time: 0.0,
        wall_ms: 0.0,
    };
    let verdict = run_into(rt, library, suite, case, robot, &mut result);
    result.verdict = verdict;
    result.wall_ms = started.elapsed().as_secs_f64() * 1e3;
    result
}

fn run_into(
    rt: &Runtime,
    library: &Library,
    suite: &Suite,
    case: &Case,
    robot: &str,
    result: &mut CaseResult,
) -> Verdict {
    let scenario =
        Scenario::named(&case.scenario).map_err(|e| format!("scenario `{}`: {e}", case.scenario));
    let over_ros2 = robot.strip_prefix(ROS2_PREFIX);
    let name = over_ros2.unwrap_or(robot);
    let (scenario, profile) = match (scenario, Profile::named(name).map_err(|e| e.to_string())) {
        (Ok(s), Ok(p)) => (s, Arc::new(p)),
        (Err(e), _) | (_, Err(e)) => return Verdict::Error(e),
    };
    let fresh = SimRobot::new(profile.clone(), &scenario, case.seed)
        .with_disturbances(case.disturbances.clone());
    let (robot, sim) = match robot_of(fresh, over_ros2) {
        Ok(r) => r,
        Err(e) => return Verdict::Error(format!("{robot}: {e}")),
    };
    let ctx = Context {
        world: Arc::new(RwLock::new(scenario.world_model(&profile))),
        robot,
        cancel: Default::default(),
    };
    let task = |steps: Vec<skillhost_tasks::Step>| Task {
        name: case.name.clone(),
        description: String::new(),
        world: None,
        steps: steps.into_iter().map(skillhost_tasks::Node::Step).collect(),
        path: suite.path.clone(),
    };
    if !case.setup.is_empty() {
        let setup = task(case.setup.clone());
        {
            let world = ctx.world.read();
            if let Err(e) = setup.check(library, &*world) {
                return Verdict::Error(format!("set-up: {e}"));
            }
        }
        let report = skillhost_tasks::run(rt, library, &ctx, &setup, &mut |_| {});
        result.setup_time = report.sim_time;
        if let Some(f) = report.failure {
            return Verdict::Error(format!("set-up failed at {f}"));
        }
    }
    if library.get(&suite.skill).is_none() {
        return Verdict::Error(format!("the skill `{}` is not loaded", suite.skill));
    }
    let before: std::collections::BTreeSet<String> = ctx
        .world
        .read()
        .entities()
        .iter()
        .map(|e| e.id.clone())
        .collect();
    // The call is not checked like a task step: refusing bad arguments is the host's
    // job, and some cases test exactly that.
    let report = skillhost_tasks::run(
        rt,
        library,
        &ctx,
        &task(vec![case.call.clone()]),
        &mut |_| {},
    );
    let Some(step) = report.steps.first() else {
        return Verdict::Error("the call did not run".into());
    };
    result.sim_time = step.sim_time;
    result.observed = step.summary();
    let observed = match &step.result {
        StepResult::NotStarted { .. } => Expect::Rejected,
        StepResult::Ran { outcome } => kind_of(outcome),
    };
    if observed != case.expect {
        return Verdict::Fail(format!(
            "expected {}, got {}: {}",
            case.expect.name(),
            observed.name(),
            result.observed
        ));
    }
    if let Some(reason) = &case.reason
        && !result
            .observed
            .to_lowercase()
            .contains(&reason.to_lowercase())
    {
        return Verdict::Fail(format!(
            "{} as expected, but without \"{reason}\": {}",
            observed.name(),
            result.observed
        ));
    }
    let failed = failed_checks(&case.checks, &ctx, &sim.lock(), &before);
    if !failed.is_empty() {
        return Verdict::Fail(failed.join("; "));
    }
    Verdict::Pass
}
