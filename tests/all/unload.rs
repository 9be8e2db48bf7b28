//! `unload-in` empties a full box into the feeder on both simulated robots.

use parking_lot::{Mutex, RwLock};
use skillhost_runtime::{Argument, Context, Outcome};
use skillhost_sim::{Profile, Scenario, SimRobot};
use skillhost_tests::{runtime, skill};
use skillhost_world::View;
use std::sync::Arc;

#[test]
fn a_full_box_is_emptied_into_the_feeder_on_both_robots() {
    for profile in ["pr2", "little-helper"] {
        let scenario = Scenario::shipped("logistics").unwrap();
        let profile_data = Arc::new(Profile::shipped(profile).unwrap());
        let world = scenario.world_model(&profile_data);
        let robot = Arc::new(Mutex::new(SimRobot::new(profile_data, &scenario, 1)));
        let ctx = Context {
            world: Arc::new(RwLock::new(world)),
            robot: robot.clone(),
            cancel: Default::default(),
        };
        let run = |name: &str, args: &[(&str, &str)]| {
            let args: Vec<Argument> = args.iter().map(|(n, v)| Argument::entity(n, v)).collect();
            runtime().execute(&skill(name), &ctx, &args).unwrap()
        };
        // Fetch a full box and drive to the feeder.
        for (name, args) in [
            ("pick_up", &[("object", "BOX-3")][..]),
            ("drive_to", &[("to", "FEEDER")][..]),
        ] {
            let r = run(name, args);
            assert!(r.outcome.succeeded(), "{profile} {name}: {}", r.outcome);
        }
        let r = run("unload_in", &[("object", "BOX-3"), ("feeder", "FEEDER")]);
        assert!(
            r.outcome.succeeded(),
            "{profile}: {}\n{}",
            r.outcome,
            skillhost_sim::events::to_json_lines(robot.lock().events())
        );
        let w = ctx.world.read();
        assert_eq!(
            w.get("BOX-3").unwrap().attribute("full"),
            Some(&false.into()),
            "{profile}"
        );
        assert_eq!(
            w.get("FEEDER").unwrap().attribute("full"),
            Some(&true.into()),
            "{profile}"
        );
        drop(w);
        let sim = robot.lock();
        assert_eq!(
            sim.fixture_full("FEEDER"),
            Some(true),
            "{profile}: the feeder really filled"
        );
        assert!(
            !sim.world().item("BOX-3").unwrap().full,
            "{profile}: the box really emptied"
        );
        assert_eq!(sim.held(), Some("BOX-3"));
        drop(sim);
        // Again, now that it is empty: the precondition says so.
        let r = run("unload_in", &[("object", "BOX-3"), ("feeder", "FEEDER")]);
        match r.outcome {
            Outcome::PreconditionsFailed { failures } => {
                assert_eq!(failures[0].condition, "box full", "{profile}")
            }
            other => panic!("{profile}: expected the box-full precondition to fail, got {other}"),
        }
    }
}
