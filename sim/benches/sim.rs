//! Simulator benchmarks: simulated ÷ wall time of the kanban exchange on both robots,
//! PR2 planning time for pick and place motions at a shelf and a workstation, and
//! collision checks per second. Run with `cargo xtask bench`; results go to
//! docs/benchmarks.md.

#[path = "../tests/support/kanban.rs"]
#[allow(dead_code, reason = "the benchmark uses part of the test support")]
mod kanban;

use rand::{Rng, SeedableRng};
use skillhost_robot::*;
use skillhost_sim::{Profile, Scenario, SimRobot, collision};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn percentile(samples: &mut [Duration], p: usize) -> Duration {
    samples.sort();
    samples[(samples.len() * p / 100).min(samples.len() - 1)]
}

fn down(yaw: Real) -> Rotation {
    Rotation::from_axis_angle(&Vector::z_axis(), yaw)
        * Rotation::from_axis_angle(&Vector::y_axis(), std::f64::consts::FRAC_PI_2)
}

fn main() {
    let scenario = Scenario::shipped("logistics").unwrap();
    println!("| measurement | result | samples |");
    println!("|---|---|---|");

    // 1. Sim speed.
    for name in ["pr2", "little-helper"] {
        let profile = Arc::new(Profile::shipped(name).unwrap());
        let mut ratios = Vec::new();
        let mut walls = Vec::new();
        let mut sim = 0.0;
        for seed in 0..10 {
            let mut r = SimRobot::new(profile.clone(), &scenario, seed);
            let t = Instant::now();
            sim = kanban::exchange(&mut r).expect("the exchange runs");
            let wall = t.elapsed();
            walls.push(wall);
            ratios.push(sim / wall.as_secs_f64());
        }
        ratios.sort_by(f64::total_cmp);
        let median_wall = percentile(&mut walls, 50);
        println!(
            "| kanban exchange on {name}: {sim:.1} s simulated in {median_wall:.1?} wall | {:.0}x real time (median; min {:.0}x) | 10 seeds |",
            ratios[ratios.len() / 2],
            ratios[0]
        );
    }

    // 2. PR2 planning time: pre-grasp and pre-place motions at the workstation and at
    //    SHELF-2 (under its upper board), from varied start configurations.
    let pr2 = Arc::new(Profile::shipped("pr2").unwrap());
    let mut times = Vec::new();
    let mut failed = 0;
    for seed in 0..40u64 {
        for (fixture, spot) in [
            ("WORKSTATION", [0.15, -0.08]),
            ("WORKSTATION", [-0.15, -0.08]),
            ("SHELF-2", [0.2, -0.08]),
            ("SHELF-2", [-0.2, -0.08]),
        ] {
            let mut r = SimRobot::new(pr2.clone(), &scenario, seed);
            let f = scenario.world.fixture(fixture).unwrap().clone();
            r.navigate_to(
                &f.approach(pr2.base.footprint[0], skillhost_sim::scenario::APPROACH_GAP),
            )
            .unwrap();
            let base = r.base_pose();
            // Start from a random collision-free-ish tucked variation of home.
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let home: Vec<Real> = pr2
                .arm
                .home
                .iter()
                .map(|q| q + rng.random_range(-0.2..0.2))
                .collect();
            if r.set_joints(&home).is_err() {
                continue;
            }
            let spot = f.surface() * Point::new(spot[0], spot[1], 0.147 + 0.12);
            let yaw = math::yaw(&base);
            let target = Isometry::from_parts(spot.coords.into(), down(yaw));
            let t = Instant::now();
            match r.move_to(&target) {
                Ok(_) => times.push(t.elapsed()),
                Err(_) => failed += 1,
            }
        }
    }
    let n = times.len();
    let (p50, p95) = (percentile(&mut times, 50), percentile(&mut times, 95));
    println!(
        "| PR2 planned motion to pre-grasp/pre-place poses at a workstation and a shelf | median {p50:.2?}, p95 {p95:.2?} ({failed} of {} found no path) | {n} |",
        n + failed
    );

    // 3. Collision checks per second: the arm, gripper and a held box against the
    //    scenario's fixtures and items, at random configurations.
    let r = SimRobot::new(pr2.clone(), &scenario, 1);
    let obstacles = collision::obstacles(r.world(), None);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let configs: Vec<Vec<Real>> = (0..2000).map(|_| pr2.chain.random(&mut rng)).collect();
    let base = r.true_base();
    let t = Instant::now();
    let mut hits = 0;
    let rounds = 5;
    for _ in 0..rounds {
        for q in &configs {
            let shapes = collision::robot_shapes(
                &pr2,
                r.world(),
                &base,
                q,
                0.05,
                Some((2, Isometry::translation(0.0, 0.0, -0.08))),
            );
            if collision::first_collision(&shapes, &obstacles).is_some() {
                hits += 1;
            }
        }
    }
    let per = t.elapsed() / (rounds * configs.len()) as u32;
    println!(
        "| collision check (7 links + palm + 2 pads + held box vs {} obstacles) | {per:.1?} each, {:.0} checks/s ({}% in collision) | {} |",
        obstacles.len(),
        1.0 / per.as_secs_f64(),
        hits * 100 / (rounds * configs.len()),
        rounds * configs.len()
    );
}
