//! Benchmark: the published kanban teaching (examples/teach/kanban.toml) by the
//! simulated instructor over 10 seeds of tracker noise, on both robots: the simulated
//! teaching time next to the published 2–7.5 minutes (mean just under 3), the
//! gestures recognised, the pointings that chose nothing, and how many camera frames a
//! wall second runs (tracker, recogniser, state machine and robot together).
//!
//! `cargo bench -p skillhost-teach --bench teaching` (part of `cargo xtask bench`).

use skillhost_sim::instructor::{Instructor, parse_script};
use skillhost_sim::rig::pointables;
use skillhost_sim::{Profile, Scenario, SimRig, SimRobot};
use skillhost_teach::drive::RATE;
use skillhost_teach::fsm::{Outcome, Slot, State};
use skillhost_teach::{Candidate, Driver};
use std::sync::Arc;
use std::time::Instant;

/// The kanban task's open parameters, in order (examples/tasks/kanban-teach.toml).
const SLOTS: [(&str, &str, &str); 7] = [
    ("drive-to", "to", "location"),
    ("pick-from", "from", "location"),
    ("drive-to", "to", "location"),
    ("place-at", "to", "location"),
    ("pick-up", "object", "item"),
    ("drive-to", "to", "location"),
    ("place-at", "to", "location"),
];
const WANT: [&str; 7] = [
    "WORKSTATION",
    "WORKSTATION",
    "SHELF-2",
    "SHELF-2",
    "BOX-1",
    "WORKSTATION",
    "WORKSTATION",
];

fn main() {
    let script = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/teach/kanban.toml"
    ))
    .expect("the kanban script");
    let scenario = Scenario::shipped("logistics").unwrap();
    println!("## Kanban teaching by gestures (10 seeds of tracker noise)\n");
    println!(
        "| robot | taught | teaching time (simulated) mean / min / max | gestures | rejected pointings | camera frames per wall second (tracker, recogniser, robot) |"
    );
    println!("|---|---|---|---|---|---|");
    for profile in ["pr2", "little-helper"] {
        let p = Arc::new(Profile::shipped(profile).unwrap());
        let (mut times, mut gestures, mut rejected, mut taught) = (Vec::new(), 0, 0, 0);
        let (mut frames, mut wall) = (0usize, 0.0);
        for seed in 0..10u64 {
            // Where the scenario starts it, at the workstation.
            let robot = SimRobot::new(p.clone(), &scenario, seed);
            let steps = parse_script(&script, robot.world()).unwrap();
            let world = robot.world().clone();
            let robot = Arc::new(parking_lot::Mutex::new(robot));
            let slots = SLOTS
                .iter()
                .enumerate()
                .map(|(k, (skill, parameter, kind))| Slot {
                    step: (k + 1).to_string(),
                    skill: skill.to_string(),
                    parameter: parameter.to_string(),
                    kind: kind.to_string(),
                })
                .collect();
            let mut rig = SimRig::new(robot, Instructor::new(1, [2.5, 2.9], 0.0, steps), seed);
            let mut t = Driver::new(slots);
            let candidates = |s: &Slot| -> Vec<Candidate> {
                pointables(&world, &s.kind)
                    .into_iter()
                    .map(|(id, position)| Candidate { id, position })
                    .collect()
            };
            let start = Instant::now();
            let log = t.run(&mut rig, &candidates, 900.0).expect("no collision");
            wall += start.elapsed().as_secs_f64();
            frames += (t.t * RATE) as usize;
            gestures += log.len();
            rejected += log
                .iter()
                .flat_map(|s| &s.outcomes)
                .filter(|o| matches!(o, Outcome::Rejected { .. }))
                .count();
            let values: Vec<String> = t
                .session
                .teaching()
                .values()
                .iter()
                .flatten()
                .cloned()
                .collect();
            if t.session.teaching().state() == State::Saved && values == WANT {
                taught += 1;
                times.push(t.t);
            }
        }
        let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
        let min = times.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = times.iter().cloned().fold(0.0, f64::max);
        println!(
            "| {profile} | {taught}/10 | {mean:.0} s / {min:.0} s / {max:.0} s | {:.1} | {rejected} | {:.0} |",
            gestures as f64 / 10.0,
            frames as f64 / wall
        );
    }
    println!(
        "\nPublished: 2–7.5 min per operator, mean just under 3 min (17 people new to the robot)."
    );
}
