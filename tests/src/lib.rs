//! Helpers for the integration tests: where the built plugins are, one shared runtime,
//! and the test cell.
//!
//! The plugins are built for wasm32-wasip2 by `cargo xtask build-plugins` (which
//! `cargo xtask test` runs first) into `target/wasm32-wasip2/guest/`; set
//! `SKILLHOST_PLUGIN_DIR` to look elsewhere.

#![deny(missing_docs)]

use parking_lot::{Mutex, RwLock};
use skillhost_robot::testbot::TestBot;
use skillhost_runtime::{
    Argument, Context, Execution, ImportPolicy, Runtime, RuntimeConfig, Skill,
};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_tasks::{GoalReport, Library, MonitorOptions, Task, TaskReport, run_goal};
use skillhost_world::WorldModel;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

pub use skillhost_runtime::testcell::{TABLE_TOP, test_cell};

/// Directory holding the built `.wasm` components.
pub fn plugin_dir() -> PathBuf {
    match std::env::var_os("SKILLHOST_PLUGIN_DIR") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/wasm32-wasip2/guest"),
    }
}

/// The built component `name` (file stem, e.g. `pick_up`), or a panic that says how to
/// build it.
pub fn plugin(name: &str) -> PathBuf {
    let path = plugin_dir().join(format!("{name}.wasm"));
    assert!(
        path.exists(),
        "{} is not built: run `cargo xtask test` (or `cargo xtask build-plugins` before `cargo test`)",
        path.display()
    );
    path
}

/// The component's bytes.
pub fn plugin_bytes(name: &str) -> Vec<u8> {
    std::fs::read(plugin(name)).expect("readable plugin")
}

/// One runtime per test binary with the default limits.
pub fn runtime() -> &'static Runtime {
    static RT: OnceLock<Runtime> = OnceLock::new();
    RT.get_or_init(|| Runtime::new(RuntimeConfig::default()).expect("runtime"))
}

/// `name` loaded with the default policy, compiled once per test binary.
pub fn skill(name: &str) -> Arc<Skill> {
    static CACHE: OnceLock<Mutex<HashMap<String, Arc<Skill>>>> = OnceLock::new();
    let mut cache = CACHE.get_or_init(Default::default).lock();
    cache
        .entry(name.into())
        .or_insert_with(|| {
            let s = runtime().load_file(&plugin(name), &ImportPolicy::default());
            Arc::new(s.unwrap_or_else(|e| panic!("loading {name}: {e}")))
        })
        .clone()
}

/// Executes the built skill `name` (loaded once per test binary) with `args` on `ctx`;
/// panics if the host refuses to start it.
pub fn execute(ctx: &Context, name: &str, args: &[Argument]) -> Execution {
    runtime()
        .execute(&skill(name), ctx, args)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A context over the test cell, plus a handle on the concrete robot to inspect it.
pub fn test_context() -> (Context, Arc<Mutex<TestBot>>) {
    let (world, bot) = test_cell();
    context_with(world, bot)
}

/// A context over a given world and robot.
pub fn context_with(world: WorldModel, bot: TestBot) -> (Context, Arc<Mutex<TestBot>>) {
    let bot = Arc::new(Mutex::new(bot));
    let ctx = Context {
        world: Arc::new(RwLock::new(world)),
        robot: bot.clone(),
        cancel: Default::default(),
    };
    (ctx, bot)
}

/// The skill library `cargo xtask build-plugins` writes: target/skills/ (shipped skills
/// only), or `SKILLHOST_SKILLS`.
pub fn library_dir() -> PathBuf {
    match std::env::var_os("SKILLHOST_SKILLS") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/skills"),
    }
}

/// The shipped skills, loaded once per test binary.
pub fn library() -> &'static Library {
    static LIB: OnceLock<Library> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = library_dir();
        let (lib, rejected) = Library::load_dir(runtime(), &dir, &ImportPolicy::default())
            .unwrap_or_else(|e| {
                panic!(
                    "{}: {e}; run `cargo xtask test` (or `cargo xtask build-plugins` first)",
                    dir.display()
                )
            });
        assert!(rejected.is_empty(), "rejected shipped skills: {rejected:?}");
        lib
    })
}

/// A simulated robot of shipped `profile` in shipped (or file) `scenario`, seeded, with
/// the world model it starts from.
pub fn sim_cell(scenario: &str, profile: &str, seed: u64) -> (Context, Arc<Mutex<SimRobot>>) {
    sim_cell_with(scenario, profile, seed, |r| r)
}

/// [`sim_cell`] with the simulated robot set up by `setup` (faults, disturbances).
pub fn sim_cell_with(
    scenario: &str,
    profile: &str,
    seed: u64,
    setup: impl FnOnce(SimRobot) -> SimRobot,
) -> (Context, Arc<Mutex<SimRobot>>) {
    let scenario = Scenario::named(scenario).unwrap_or_else(|e| panic!("{e}"));
    let profile = Arc::new(Profile::named(profile).unwrap_or_else(|e| panic!("{e}")));
    let robot = Arc::new(Mutex::new(setup(SimRobot::new(
        profile.clone(),
        &scenario,
        seed,
    ))));
    let ctx = Context {
        world: Arc::new(RwLock::new(scenario.world_model(&profile))),
        robot: robot.clone(),
        cancel: Default::default(),
    };
    (ctx, robot)
}

/// [`sim_cell`] (seed 1) with the disturbances of `disturbances` (TOML, as in a
/// `--disturb` file).
pub fn disturbed_cell(
    scenario: &str,
    profile: &str,
    disturbances: &str,
) -> (Context, Arc<Mutex<SimRobot>>) {
    let d = skillhost_sim::disturbance::parse(disturbances, std::path::Path::new("d.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    sim_cell_with(scenario, profile, 1, |r| r.with_disturbances(d))
}

/// Reaches `goal` on `ctx` with the shipped library and the monitor's default options.
pub fn reach(ctx: &Context, goal: &str) -> GoalReport {
    run_goal(
        runtime(),
        library(),
        ctx,
        goal,
        &MonitorOptions::default(),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{goal}: {e}"))
}

/// The shipped task `name` (examples/tasks/<name>.toml).
pub fn shipped_task(name: &str) -> Task {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../examples/tasks/{name}.toml"));
    Task::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Checks `task` against the library and `ctx`'s world model, then runs it.
pub fn run_task(ctx: &Context, task: &Task) -> TaskReport {
    {
        let world = ctx.world.read();
        task.check(library(), &*world)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    skillhost_tasks::run(runtime(), library(), ctx, task, &mut |_| {})
}
