//! The shipped robots' kinematic chains (skillhost-kinematics, loaded from the
//! profiles' URDFs): zero poses against the published offsets, FK/IK round trips,
//! poses out of reach.

use rand::SeedableRng;
use skillhost_kinematics::chain::Chain;
use skillhost_robot::{Isometry, Vector};

fn chain(name: &str) -> Chain {
    skillhost_sim::Profile::shipped(name).unwrap().chain
}

#[test]
fn pr2_zero_pose_matches_the_published_offsets() {
    let c = chain("pr2");
    assert_eq!(c.dof(), 7);
    // Tool at zero angles: torso (-0.05, 0, 0.051 + 0.739675 + 0.30), then
    // shoulder (0, -0.188, 0), 0.1 + 0.4 + 0.321 + 0.18 forward.
    let t = c.tool(&[0.0; 7]).translation.vector;
    assert!(
        (t - Vector::new(-0.05 + 1.001, -0.188, 1.090675)).norm() < 1e-9,
        "{t}"
    );
}

#[test]
fn lwr_zero_pose_points_straight_up() {
    let c = chain("little-helper");
    let tool = c.tool(&[0.0; 7]);
    let t = tool.translation.vector;
    assert!(
        (t - Vector::new(
            0.35,
            0.0,
            0.60 + 0.11 + 0.2005 + 0.2 + 0.2 + 0.2 + 0.19 + 0.078 + 0.1425
        ))
        .norm()
            < 1e-9,
        "{t}"
    );
    // Tool x is the flange z: up.
    assert!((tool.rotation * Vector::x() - Vector::z()).norm() < 1e-9);
}

#[test]
fn fk_ik_round_trip_over_random_reachable_poses_on_both_arms() {
    for name in ["pr2", "little-helper"] {
        let c = chain(name);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut solved = 0;
        for _ in 0..40 {
            let q = c.random(&mut rng);
            let target = c.tool(&q);
            let seed = vec![0.1; c.dof()];
            if let Some(sol) = c.inverse(&target, &seed, 8, &mut rng) {
                solved += 1;
                assert!(c.within_limits(&sol), "{name}: {sol:?} outside the limits");
                let got = c.tool(&sol);
                assert!(
                    (got.translation.vector - target.translation.vector).norm() < 1e-3,
                    "{name}"
                );
                assert!(
                    (got.rotation * target.rotation.inverse()).angle() < 1e-2,
                    "{name}"
                );
            }
        }
        assert!(
            solved >= 36,
            "{name}: only {solved}/40 reachable poses solved"
        );
    }
}

#[test]
fn a_pose_out_of_reach_has_no_solution() {
    let c = chain("pr2");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let far = Isometry::translation(3.0, 0.0, 1.0);
    assert!(c.inverse(&far, &[0.0; 7], 3, &mut rng).is_none());
}
