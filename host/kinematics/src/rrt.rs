//! RRT-Connect in joint space with shortcut smoothing.

use rand::Rng;
use skillhost_robot::Real;

/// Largest joint step between collision checks along an edge [rad].
pub const CHECK_STEP: Real = 0.03;

/// Planner settings.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Extension step [rad].
    pub step: Real,
    /// Iterations before giving up.
    pub max_iterations: usize,
    /// Shortcut attempts on the found path.
    pub shortcuts: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            step: 0.2,
            max_iterations: 4000,
            shortcuts: 60,
        }
    }
}

fn dist(a: &[Real], b: &[Real]) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<Real>()
        .sqrt()
}

fn toward(from: &[Real], to: &[Real], step: Real) -> Vec<Real> {
    let d = dist(from, to);
    if d <= step {
        return to.to_vec();
    }
    from.iter()
        .zip(to)
        .map(|(a, b)| a + (b - a) * step / d)
        .collect()
}

/// Whether the straight joint-space segment `a`→`b` is free, checked every
/// [`CHECK_STEP`] of the largest joint change.
pub fn edge_free(a: &[Real], b: &[Real], free: &mut impl FnMut(&[Real]) -> bool) -> bool {
    let span = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, Real::max);
    let n = (span / CHECK_STEP).ceil().max(1.0) as usize;
    (1..=n).all(|k| {
        let t = k as Real / n as Real;
        let q: Vec<Real> = a.iter().zip(b).map(|(x, y)| x + (y - x) * t).collect();
        free(&q)
    })
}

struct Tree {
    nodes: Vec<(Vec<Real>, usize)>,
}

impl Tree {
    fn nearest(&self, q: &[Real]) -> usize {
        (0..self.nodes.len())
            .min_by(|&a, &b| dist(&self.nodes[a].0, q).total_cmp(&dist(&self.nodes[b].0, q)))
            .unwrap_or(0)
    }

    /// Extends towards `q` by one step; returns the new node, if the edge was free.
    fn extend(
        &mut self,
        q: &[Real],
        step: Real,
        free: &mut impl FnMut(&[Real]) -> bool,
    ) -> Option<usize> {
        let near = self.nearest(q);
        let new = toward(&self.nodes[near].0, q, step);
        if edge_free(&self.nodes[near].0, &new, free) {
            self.nodes.push((new, near));
            Some(self.nodes.len() - 1)
        } else {
            None
        }
    }

    fn path_to_root(&self, mut i: usize) -> Vec<Vec<Real>> {
        let mut out = vec![self.nodes[i].0.clone()];
        while i != 0 {
            i = self.nodes[i].1;
            out.push(self.nodes[i].0.clone());
        }
        out
    }
}

/// A collision-free joint path from `start` to `goal` (both included), or `None`.
/// `limits` bound the sampling; `free` says whether a configuration is collision-free.
pub fn rrt_connect(
    start: &[Real],
    goal: &[Real],
    limits: &[(Real, Real)],
    mut free: impl FnMut(&[Real]) -> bool,
    rng: &mut impl Rng,
    settings: Settings,
) -> Option<Vec<Vec<Real>>> {
    if edge_free(start, goal, &mut free) {
        return Some(vec![start.to_vec(), goal.to_vec()]);
    }
    let mut a = Tree {
        nodes: vec![(start.to_vec(), 0)],
    };
    let mut b = Tree {
        nodes: vec![(goal.to_vec(), 0)],
    };
    let mut swapped = false;
    for _ in 0..settings.max_iterations {
        let sample: Vec<Real> = limits
            .iter()
            .map(|(lo, hi)| rng.random_range(*lo..=*hi))
            .collect();
        if let Some(new) = a.extend(&sample, settings.step, &mut free) {
            let target = a.nodes[new].0.clone();
            // Connect: grow b towards the new node until it is reached or blocked.
            loop {
                match b.extend(&target, settings.step, &mut free) {
                    Some(j) if dist(&b.nodes[j].0, &target) < 1e-9 => {
                        let mut path = a.path_to_root(new);
                        path.reverse();
                        path.extend(b.path_to_root(j).into_iter().skip(1));
                        if swapped {
                            path.reverse();
                        }
                        return Some(shortcut(path, &mut free, rng, settings.shortcuts));
                    }
                    Some(_) => continue,
                    None => break,
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        swapped = !swapped;
    }
    None
}

fn shortcut(
    mut path: Vec<Vec<Real>>,
    free: &mut impl FnMut(&[Real]) -> bool,
    rng: &mut impl Rng,
    tries: usize,
) -> Vec<Vec<Real>> {
    for _ in 0..tries {
        if path.len() < 3 {
            break;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if edge_free(&path[i], &path[j], free) {
            path.drain(i + 1..j);
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn finds_a_way_around_a_wall_in_2d() {
        // A wall at x in [0.4, 0.6] for y < 0.8: the path must go over it.
        let free = |q: &[Real]| !(q[0] > 0.4 && q[0] < 0.6 && q[1] < 0.8);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let path = rrt_connect(
            &[0.1, 0.1],
            &[0.9, 0.1],
            &[(0.0, 1.0), (0.0, 1.0)],
            free,
            &mut rng,
            Settings {
                step: 0.05,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(path.first().unwrap(), &vec![0.1, 0.1]);
        assert_eq!(path.last().unwrap(), &vec![0.9, 0.1]);
        let mut f = free;
        assert!(path.windows(2).all(|w| edge_free(&w[0], &w[1], &mut f)));
        assert!(path.iter().any(|q| q[1] >= 0.8));
    }

    #[test]
    fn reports_no_path_when_the_goal_is_walled_in() {
        let free = |q: &[Real]| q[0] < 0.5;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let s = Settings {
            max_iterations: 300,
            ..Default::default()
        };
        assert!(
            rrt_connect(
                &[0.1, 0.1],
                &[0.9, 0.1],
                &[(0.0, 1.0), (0.0, 1.0)],
                free,
                &mut rng,
                s
            )
            .is_none()
        );
    }
}
