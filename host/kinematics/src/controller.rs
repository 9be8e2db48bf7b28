//! What an arm's controller does with a tool pose when it knows nothing of obstacles
//! (a blind arm): the inverse-kinematics solution that keeps the arm's configuration,
//! a joint motion whose tool path stays close to the straight line, and, with a load,
//! a linear motion along the line itself. The simulator's blind arm and the ROS 2
//! backend (which sends the result as a joint trajectory) decide alike with these.
//!
//! Every choice is deterministic: randomness comes from [`local_rng`], seeded by the
//! question, so the same question always gets the same answer.

use crate::chain::Chain;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillhost_robot::{Isometry, Real};

/// Cartesian sampling step when following a straight line [m].
pub const LINE_STEP: Real = 0.01;
/// Largest tool rotation between two samples of a straight-line motion [rad].
pub const LINE_TURN: Real = 0.05;
/// Largest joint change between two samples of a straight-line motion before it counts
/// as a change of the arm's configuration [rad].
pub const LINE_JUMP: Real = 0.5;
/// Random seeds whose solutions a blind arm's joint motion chooses from, besides those
/// near the current joints.
pub const JOINT_CANDIDATES: usize = 48;
/// A blind arm's joint motion takes, of the solutions it reaches within this factor of
/// the quickest one's time, the one that keeps the tool closest to the straight line.
pub const JOINT_SLACK: Real = 1.5;
/// Samples along a joint motion at which the tool's distance from the straight line is
/// measured.
pub const SWEEP_SAMPLES: usize = 10;
/// Inverse-kinematics seeds tried near the current joints before random ones.
pub const NEAR_SEEDS: usize = 6;
/// Spread of those seeds around the current joints [rad].
pub const NEAR_SPREAD: Real = 0.3;
/// With a load, a motion this short [m] that turns the tool by more than
/// [`LINE_TURN`] and up to [`SHORT_TURN`] but cannot be linear is refused: a step this
/// small is part of a turn the skill chose, not a swing (a larger turn in one motion,
/// such as tipping a box out, is a joint motion of the wrist).
pub const SHORT_LINE: Real = 0.1;
/// See [`SHORT_LINE`] [rad].
pub const SHORT_TURN: Real = 0.6;

/// A seed for inverse kinematics near `q`: each joint moved by up to [`NEAR_SPREAD`],
/// within its limits.
pub fn near_seed(chain: &Chain, q: &[Real], rng: &mut impl Rng) -> Vec<Real> {
    q.iter()
        .zip(chain.joints())
        .map(|(v, j)| j.clamp(v + rng.random_range(-NEAR_SPREAD..NEAR_SPREAD)))
        .collect()
}

/// The largest change of one joint between `a` and `b`.
pub fn largest_change(a: &[Real], b: &[Real]) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max)
}

/// A deterministic generator for one question (an IK query), seeded from a robot's
/// `seed` and the question's numbers.
pub fn local_rng(seed: u64, values: &[Real]) -> ChaCha8Rng {
    let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
    for v in values {
        h = (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
    }
    ChaCha8Rng::seed_from_u64(h)
}

/// IK for `local` (a tool pose in the base frame) from the joints `q`. Attempt 0 starts
/// from `q` (the nearest solution) and seeds near it, as an industrial controller keeps
/// the arm's configuration; later attempts start from random configurations, to find
/// other solutions (e.g. one whose elbow clears a fixture).
pub fn solve(
    chain: &Chain,
    q: &[Real],
    local: &Isometry,
    restarts: usize,
    attempt: usize,
    seed: u64,
) -> Option<Vec<Real>> {
    let t = local.translation.vector;
    let mut rng = local_rng(seed, &[t.x, t.y, t.z, local.rotation.w, attempt as Real]);
    if attempt == 0 {
        if let Some(s) = chain.inverse(local, q, 0, &mut rng) {
            return Some(s);
        }
        for _ in 0..NEAR_SEEDS {
            let near = near_seed(chain, q, &mut rng);
            if let Some(s) = chain.inverse(local, &near, 0, &mut rng) {
                return Some(s);
            }
        }
    }
    let start: Vec<Real> = if attempt == 0 {
        q.to_vec()
    } else {
        chain.random(&mut rng)
    };
    chain.inverse(local, &start, restarts, &mut rng)
}

/// How far the tool strays from the straight line between the ends of a joint motion
/// from `q` to `goal` [m].
pub fn sweep(chain: &Chain, q: &[Real], goal: &[Real]) -> Real {
    let (a, b) = (
        chain.tool(q).translation.vector,
        chain.tool(goal).translation.vector,
    );
    (1..SWEEP_SAMPLES)
        .map(|k| {
            let s = k as Real / SWEEP_SAMPLES as Real;
            let via: Vec<Real> = q.iter().zip(goal).map(|(x, y)| x + (y - x) * s).collect();
            (chain.tool(&via).translation.vector - a.lerp(&b, s)).norm()
        })
        .fold(0.0, Real::max)
}

/// The joint values a blind arm's joint motion from `q` to `local` (base frame) ends
/// at: of the solutions from `q`, from seeds near it and from random seeds, those
/// reached within [`JOINT_SLACK`] of the quickest one's `time`, and of those the one
/// whose motion keeps the tool closest to the straight line — a controller that knows
/// nothing of obstacles but keeps its motions predictable.
pub fn joint_goal(
    chain: &Chain,
    q: &[Real],
    local: &Isometry,
    seed: u64,
    time: impl Fn(&[Real], &[Real]) -> Real,
) -> Option<Vec<Real>> {
    let t = local.translation.vector;
    let mut rng = local_rng(seed, &[t.x, t.y, t.z, local.rotation.w]);
    let mut seeds = vec![q.to_vec()];
    for _ in 0..NEAR_SEEDS {
        seeds.push(near_seed(chain, q, &mut rng));
    }
    for _ in 0..JOINT_CANDIDATES {
        seeds.push(chain.random(&mut rng));
    }
    let found: Vec<Vec<Real>> = seeds
        .iter()
        .filter_map(|s| chain.inverse(local, s, 0, &mut rng))
        .collect();
    let quickest = found
        .iter()
        .map(|g| time(q, g))
        .fold(Real::INFINITY, Real::min);
    found
        .into_iter()
        .filter(|g| time(q, g) <= quickest * JOINT_SLACK + 1e-9)
        .min_by(|a, b| sweep(chain, q, a).total_cmp(&sweep(chain, q, b)))
}

/// The joint path of a straight-line tool motion from `start` to `target` (both in the
/// frame in which the base stands at `base`), from the joints `q`, as a controller's
/// linear motion does it: IK at every [`LINE_STEP`] (and [`LINE_TURN`]) from the
/// previous solution, or, stuck at a joint limit, from seeds beside it; `None` when the
/// line leaves the workspace or needs the arm to change its configuration on the way
/// (a joint jumping more than [`LINE_JUMP`] between two samples). The path's first
/// entry is `q`.
pub fn line_path(
    chain: &Chain,
    q: &[Real],
    base: &Isometry,
    start: &Isometry,
    target: &Isometry,
    seed: u64,
) -> Option<Vec<Vec<Real>>> {
    let span = (target.translation.vector - start.translation.vector).norm();
    let angle = start.rotation.angle_to(&target.rotation);
    let n = (span / LINE_STEP).max(angle / LINE_TURN).ceil().max(1.0) as usize;
    let mut rng = local_rng(seed, &[span, angle]);
    let mut path = vec![q.to_vec()];
    for k in 1..=n {
        let via = start.lerp_slerp(target, k as Real / n as Real);
        let local = base.inverse() * via;
        let last = path.last().expect("the start");
        let next = chain.inverse(&local, last, 0, &mut rng).or_else(|| {
            (0..NEAR_SEEDS).find_map(|_| {
                let near = near_seed(chain, last, &mut rng);
                chain.inverse(&local, &near, 0, &mut rng)
            })
        })?;
        if largest_change(&next, last) > LINE_JUMP {
            return None;
        }
        path.push(next);
    }
    Some(path)
}
