//! Truthful goal checks: a goal is "reached" only when every fact it depends on was
//! seen by a look that covered it, an item is forgotten only when its place was in
//! view, and what cannot be confirmed ends the run unverified, with the facts listed.

use parking_lot::{Mutex, RwLock};
use skillhost_runtime::Context;
use skillhost_tasks::{Decision, GoalReport};
use skillhost_tests::{reach, sim_cell};
use skillhost_world::View;
use std::sync::Arc;

fn cabinet(profile: &str) -> Context {
    // A closed cabinet (walled in front, behind and above) with BOX-1 inside.
    let scenario = skillhost_sim::Scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cabinet.toml"),
    )
    .unwrap();
    let profile = Arc::new(skillhost_sim::Profile::shipped(profile).unwrap());
    Context {
        world: Arc::new(RwLock::new(scenario.world_model(&profile))),
        robot: Arc::new(Mutex::new(skillhost_sim::SimRobot::new(
            profile.clone(),
            &scenario,
            1,
        ))),
        cancel: Default::default(),
    }
}

fn corrections(r: &GoalReport) -> Vec<&str> {
    r.decisions
        .iter()
        .filter_map(|d| match d {
            Decision::Corrected { what } => Some(what.as_str()),
            _ => None,
        })
        .collect()
}

#[test]
fn a_box_no_viewpoint_can_see_ends_the_run_unverified_and_stays_in_the_model() {
    for profile in ["pr2", "little-helper"] {
        let ctx = cabinet(profile);
        // The model already says the goal holds: only the check stands between it and
        // "reached".
        let r = reach(&ctx, "(at BOX-1 CABINET)");
        assert!(!r.succeeded, "{profile}: {:#?}", r.decisions);
        assert!(
            matches!(r.decisions.last(), Some(Decision::Unverified { .. })),
            "{profile}: {:#?}",
            r.decisions
        );
        assert!(
            !r.decisions
                .iter()
                .any(|d| matches!(d, Decision::GoalReached)),
            "{profile}"
        );
        assert_eq!(r.unconfirmed.len(), 1, "{profile}: {:?}", r.unconfirmed);
        let fact = &r.unconfirmed[0];
        assert!(
            fact.starts_with("`BOX-1` on CABINET: not in view from any pose tried"),
            "{profile}: {fact}"
        );
        assert!(fact.contains("hidden in"), "{profile}: {fact}");
        // Other viewpoints were tried before giving up.
        let looks = r
            .decisions
            .iter()
            .filter(|d| matches!(d, Decision::LookAgain { location, unseen, .. } if location == "CABINET" && unseen == &["BOX-1"]))
            .count();
        assert!(looks >= 3, "{profile}: {:#?}", r.decisions);
        // Not seen is not gone: the model keeps the box where it had it.
        let world = ctx.world.read();
        assert!(world.get("BOX-1").is_some(), "{profile}: forgotten");
        assert!(
            !corrections(&r).iter().any(|c| c.contains("removed")),
            "{profile}"
        );
    }
}

#[test]
fn the_decision_text_lists_the_facts_not_confirmed() {
    let d = Decision::Unverified {
        unconfirmed: vec!["`BOX-1` on CABINET: not in view".into()],
    };
    assert_eq!(
        d.summary(),
        "goal unverified: the model says it holds, but one fact could not be confirmed: `BOX-1` on CABINET: not in view"
    );
}

/// Holds in the initial logistics model: no box is in the feeder.
const NONE_IN_FEEDER: &str = "(forall (?b - box) (not (at ?b FEEDER)))";

#[test]
fn a_quantified_goal_is_reached_only_after_every_box_was_seen_where_the_model_has_it() {
    let (ctx, robot) = sim_cell("logistics", "little-helper", 3);
    let r = reach(&ctx, NONE_IN_FEEDER);
    assert!(r.succeeded, "{:#?}", r.decisions);
    assert!(r.unconfirmed.is_empty());
    // The boxes stand at the workstation (where the robot starts) and on both shelves:
    // the check drove to each shelf to see them.
    let drives: Vec<String> = r
        .decisions
        .iter()
        .filter_map(|d| match d {
            Decision::Step(s) if s.skill == "drive-to" => Some(s.arguments_text()),
            _ => None,
        })
        .collect();
    for shelf in ["SHELF-1", "SHELF-2"] {
        assert!(drives.iter().any(|d| d.contains(shelf)), "{drives:?}");
    }
    assert!(corrections(&r).is_empty(), "{:?}", corrections(&r));
    let robot = robot.lock();
    for id in ["BOX-1", "BOX-2", "BOX-3", "BOX-4"] {
        assert!(robot.world().item(id).is_some_and(|i| i.present), "{id}");
    }
}

#[test]
fn a_box_gone_from_the_cell_is_searched_for_and_the_quantified_goal_is_not_claimed() {
    // Someone takes BOX-4 off SHELF-1 before anything runs. The model still has it
    // there; the forall would hold trivially once the model forgot it. The check sees
    // SHELF-1 without it (its place in view), forgets it, searches every location,
    // and ends unverified naming it.
    let (ctx, _) = skillhost_tests::disturbed_cell(
        "logistics",
        "little-helper",
        "[[disturbance]]\nwhen = { at = 0.0 }\naction = \"remove-item\"\nitem = \"BOX-4\"\n",
    );
    let r = reach(&ctx, NONE_IN_FEEDER);
    assert!(!r.succeeded, "{:#?}", r.decisions);
    assert!(
        corrections(&r)
            .iter()
            .any(|c| c.starts_with("`BOX-4` is not on SHELF-1") && c.contains("in view")),
        "{:?}",
        corrections(&r)
    );
    assert_eq!(
        r.unconfirmed,
        ["`BOX-4`: lost from the world model and not found at any location"],
        "{:#?}",
        r.decisions
    );
    assert!(matches!(
        r.decisions.last(),
        Some(Decision::Unverified { .. })
    ));
}

/// The published sorting goal: every box on its right shelf, the robot carries nothing.
const SORTED: &str = "(and (hand-empty)
    (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1))
                            (imply (not (empty ?b)) (at ?b SHELF-2)))))";

/// Seeds 0–19: the runs of the fault benchmark without faults.
const SEEDS: std::ops::Range<u64> = 0..20;

#[test]
fn the_little_helper_sorts_the_boxes_via_its_rack_verified_in_the_simulators_truth() {
    // The blind arm's swing from the rack onto SHELF-2 once arced into the shelf's
    // upper board, and the monitor then retried the same place five times. Seeds 14
    // and 19 failed while the blind arm moved every time by joint interpolation (a
    // swing onto the rack into the workstation, a descent onto the shelf into its
    // board); its controller now moves linearly where it can. Seeds 0 and 16 failed
    // while a motion through a shelf was tried and hit it (reaching back to the rack
    // from in front of SHELF-2, raising a load out of it): the controller now refuses
    // such a motion before it moves and the skills go round.
    for seed in SEEDS {
        let (ctx, robot) = sim_cell("logistics", "little-helper", seed);
        let r = reach(&ctx, SORTED);
        assert!(r.succeeded, "seed {seed}: {:#?}", r.decisions);
        let racked = r.decisions.iter().any(|d| {
            matches!(d, Decision::Step(s) if s.skill == "place-at" && s.arguments_text().contains("RACK"))
        });
        assert!(racked, "seed {seed}: the rack is used");
        let robot = robot.lock();
        let w = robot.world();
        assert!(robot.held().is_none(), "seed {seed}");
        assert_eq!(
            robot.racked(),
            Vec::<&str>::new(),
            "seed {seed}: rack empty in truth"
        );
        for item in w.items.iter().filter(|i| i.kind == "box") {
            let on = w
                .item_index(&item.id)
                .and_then(|i| w.resting_on(i))
                .map(|f| f.id.as_str());
            let want = if item.full { "SHELF-2" } else { "SHELF-1" };
            assert_eq!(on, Some(want), "seed {seed}: {} in truth", item.id);
        }
    }
}

#[test]
fn the_little_helper_fills_the_feeder_with_the_published_goal_verified_in_the_simulators_truth() {
    // The published goal exactly: the feeder filled, nothing held, the rack's load 0 —
    // so the emptied box may not stay in the rack.
    const GOAL: &str = "(and (not (empty FEEDER)) (hand-empty) (= (load RACK) 0))";
    for seed in SEEDS {
        let (ctx, robot) = sim_cell("logistics", "little-helper", seed);
        let r = reach(&ctx, GOAL);
        assert!(r.succeeded, "seed {seed}: {:#?}", r.decisions);
        let robot = robot.lock();
        assert_eq!(
            robot.fixture_full("FEEDER"),
            Some(true),
            "seed {seed}: truth"
        );
        assert!(robot.held().is_none(), "seed {seed}");
        assert_eq!(
            robot.racked(),
            Vec::<&str>::new(),
            "seed {seed}: rack empty in truth"
        );
    }
}

/// The values of a successful execution's report.
fn values(run: &skillhost_runtime::Execution) -> std::collections::BTreeMap<String, i64> {
    let skillhost_runtime::Outcome::Succeeded { values, .. } = &run.outcome else {
        panic!("{:?}", run.outcome)
    };
    values
        .iter()
        .filter_map(|(n, v)| match v {
            skillhost_world::Value::Int(i) => Some((n.clone(), *i)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_sensing_skill_forgets_only_what_it_saw_to_be_gone_on_both_robots() {
    use skillhost_runtime::Argument;
    use skillhost_tests::execute;
    let count =
        |ctx: &Context| execute(ctx, "count_at", &[Argument::entity("location", "SHELF-2")]);
    let drive = |ctx: &Context| {
        let run = execute(ctx, "drive_to", &[Argument::entity("to", "SHELF-2")]);
        assert!(run.outcome.succeeded(), "{:?}", run.outcome);
    };
    for profile in ["pr2", "little-helper"] {
        // From the workstation SHELF-2 is beyond the camera's range: BOX-1 is not seen,
        // and not forgotten either.
        let (ctx, _) = sim_cell("logistics", profile, 1);
        let v = values(&count(&ctx));
        assert_eq!(
            (v["seen"], v["not-in-view"], v["gone"]),
            (0, 1, 0),
            "{profile}: {v:?}"
        );
        assert!(ctx.world.read().get("BOX-1").is_some(), "{profile}");
        // In front of it: seen.
        drive(&ctx);
        let v = values(&count(&ctx));
        assert_eq!((v["seen"], v["gone"]), (1, 0), "{profile}: {v:?}");
        // Someone took BOX-1: its place is in view and empty, so it is forgotten.
        let (ctx, _) = skillhost_tests::disturbed_cell(
            "logistics",
            profile,
            "[[disturbance]]\nwhen = { at = 0.0 }\naction = \"remove-item\"\nitem = \"BOX-1\"\n",
        );
        drive(&ctx);
        let v = values(&count(&ctx));
        assert_eq!((v["seen"], v["gone"]), (0, 1), "{profile}: {v:?}");
        assert!(ctx.world.read().get("BOX-1").is_none(), "{profile}");
    }
}
