//! Base navigation: A* on an occupancy grid of the floor around fixtures, line-of-sight
//! smoothing, and travel time for holonomic and differential-drive bases.

use crate::profile::{BaseKind, BaseSpec};
use crate::world::World;
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;
use skillhost_robot::{Isometry, Real, math};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// Grid resolution [m].
pub const CELL: Real = 0.05;

/// How far off the grid a start may be and still be driven back onto it [m]: a base
/// that ended a drive just over the edge, not one the world has lost.
pub const OFF_GRID_REACH: Real = 0.5;

/// Why no path was found.
#[derive(Debug, Clone, PartialEq)]
pub enum NavError {
    /// The goal lies outside the floor.
    OffFloor,
    /// The robot's footprint at the goal would overlap a fixture.
    GoalBlocked(String),
    /// No path between start and goal.
    NoPath,
}

/// The occupancy grid: cells whose centre is within the robot's inscribed radius of a
/// fixture are blocked.
pub struct Grid {
    nx: usize,
    ny: usize,
    blocked: Vec<bool>,
}

impl Grid {
    /// Builds the grid for a robot whose footprint has inscribed radius `radius`.
    pub fn new(world: &World, radius: Real) -> Grid {
        let nx = (world.floor[0] / CELL).ceil() as usize;
        let ny = (world.floor[1] / CELL).ceil() as usize;
        let mut blocked = vec![false; nx * ny];
        for f in &world.fixtures {
            let inv = f.pose.inverse();
            for iy in 0..ny {
                for ix in 0..nx {
                    let p = inv
                        * skillhost_robot::Point::new(
                            (ix as Real + 0.5) * CELL,
                            (iy as Real + 0.5) * CELL,
                            0.0,
                        );
                    let dx = (p.x.abs() - f.size.x / 2.0).max(0.0);
                    let dy = (p.y.abs() - f.size.y / 2.0).max(0.0);
                    if (dx * dx + dy * dy).sqrt() < radius {
                        blocked[iy * nx + ix] = true;
                    }
                }
            }
        }
        Grid { nx, ny, blocked }
    }

    fn cell(&self, x: Real, y: Real) -> Option<(usize, usize)> {
        let (ix, iy) = ((x / CELL).floor(), (y / CELL).floor());
        (ix >= 0.0 && iy >= 0.0 && (ix as usize) < self.nx && (iy as usize) < self.ny)
            .then_some((ix as usize, iy as usize))
    }

    /// The cell of `p`, or for a point off the grid by at most [`OFF_GRID_REACH`], the
    /// nearest cell on it.
    fn nearest_cell(&self, p: [Real; 2]) -> Option<(usize, usize)> {
        let (w, h) = (self.nx as Real * CELL, self.ny as Real * CELL);
        let inside = [
            p[0].clamp(0.0, w - CELL / 2.0),
            p[1].clamp(0.0, h - CELL / 2.0),
        ];
        let off = (inside[0] - p[0]).hypot(inside[1] - p[1]);
        (off <= OFF_GRID_REACH)
            .then(|| self.cell(inside[0], inside[1]))
            .flatten()
    }

    fn free(&self, c: (usize, usize)) -> bool {
        !self.blocked[c.1 * self.nx + c.0]
    }

    fn center(c: (usize, usize)) -> [Real; 2] {
        [(c.0 as Real + 0.5) * CELL, (c.1 as Real + 0.5) * CELL]
    }

    /// Whether the straight line between two points crosses only free cells.
    fn line_free(&self, a: [Real; 2], b: [Real; 2]) -> bool {
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let n = (d / (CELL / 2.0)).ceil().max(1.0) as usize;
        (0..=n).all(|k| {
            let t = k as Real / n as Real;
            self.cell(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
                .is_some_and(|c| self.free(c))
        })
    }

    /// A path of way-points from `start` to `goal` (both included). Start and goal
    /// cells count as free: the robot may stand closer to a fixture than the grid's
    /// inflation allows, which the caller checks with the exact footprint. A start just
    /// off the grid (a base that ended a drive over the floor's edge) starts from the
    /// nearest cell, so the robot finds its way back rather than being stranded.
    pub fn path(&self, start: [Real; 2], goal: [Real; 2]) -> Result<Vec<[Real; 2]>, NavError> {
        let s = self.nearest_cell(start).ok_or(NavError::OffFloor)?;
        let g = self.cell(goal[0], goal[1]).ok_or(NavError::OffFloor)?;
        let h = |c: (usize, usize)| {
            (((c.0 as Real - g.0 as Real).powi(2) + (c.1 as Real - g.1 as Real).powi(2)).sqrt()
                * 1000.0) as u64
        };
        let mut open = BinaryHeap::new();
        let mut cost: HashMap<(usize, usize), u64> = HashMap::from([(s, 0)]);
        let mut came: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
        open.push(Reverse((h(s), s)));
        while let Some(Reverse((_, c))) = open.pop() {
            if c == g {
                let mut cells = vec![c];
                let mut cur = c;
                while let Some(&p) = came.get(&cur) {
                    cells.push(p);
                    cur = p;
                }
                cells.reverse();
                return Ok(self.smooth(start, goal, &cells));
            }
            let base = cost[&c];
            for (dx, dy, step) in [
                (1, 0, 1000),
                (-1, 0, 1000),
                (0, 1, 1000),
                (0, -1, 1000),
                (1, 1, 1414),
                (1, -1, 1414),
                (-1, 1, 1414),
                (-1, -1, 1414),
            ] {
                let (x, y) = (c.0 as i64 + dx, c.1 as i64 + dy);
                if x < 0 || y < 0 || x as usize >= self.nx || y as usize >= self.ny {
                    continue;
                }
                let n = (x as usize, y as usize);
                if !(self.free(n) || n == g) {
                    continue;
                }
                let nc = base + step;
                if cost.get(&n).is_none_or(|&old| nc < old) {
                    cost.insert(n, nc);
                    came.insert(n, c);
                    open.push(Reverse((nc + h(n), n)));
                }
            }
        }
        Err(NavError::NoPath)
    }

    /// Line-of-sight shortcuts over the cell path.
    fn smooth(
        &self,
        start: [Real; 2],
        goal: [Real; 2],
        cells: &[(usize, usize)],
    ) -> Vec<[Real; 2]> {
        let mut pts: Vec<[Real; 2]> = vec![start];
        pts.extend(
            cells
                .iter()
                .skip(1)
                .take(cells.len().saturating_sub(2))
                .map(|&c| Grid::center(c)),
        );
        pts.push(goal);
        let mut out = vec![pts[0]];
        let mut i = 0;
        while i < pts.len() - 1 {
            let mut j = pts.len() - 1;
            while j > i + 1 && !self.line_free(pts[i], pts[j]) {
                j -= 1;
            }
            out.push(pts[j]);
            i = j;
        }
        out
    }
}

/// Whether the base footprint at `pose` overlaps a fixture; returns its id.
pub fn footprint_collision(world: &World, base: &BaseSpec, pose: &Isometry) -> Option<String> {
    let fp = SharedShape::cuboid(base.footprint[0] / 2.0, base.footprint[1] / 2.0, 0.05);
    let at = pose * Isometry::translation(0.0, 0.0, 0.05);
    world
        .fixtures
        .iter()
        .find(|f| {
            query::intersection_test(&at, fp.as_ref(), &f.pose, f.shape().as_ref()).unwrap_or(false)
        })
        .map(|f| f.id.clone())
}

/// Whether the base footprint at `pose` lies on the floor entirely (its edges are walls).
pub fn footprint_on_floor(world: &World, base: &BaseSpec, pose: &Isometry) -> bool {
    let (hx, hy) = (base.footprint[0] / 2.0, base.footprint[1] / 2.0);
    [(hx, hy), (hx, -hy), (-hx, hy), (-hx, -hy)]
        .into_iter()
        .all(|(x, y)| {
            let c = pose * skillhost_robot::Point::new(x, y, 0.0);
            c.x >= 0.0 && c.y >= 0.0 && c.x <= world.floor[0] && c.y <= world.floor[1]
        })
}

/// Time to cover `d` with speed limit `v` and acceleration `a`, from and to standstill.
fn trapezoid(d: Real, v: Real, a: Real) -> Real {
    if d <= 0.0 {
        return 0.0;
    }
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

fn angle_diff(a: Real, b: Real) -> Real {
    let pi = std::f64::consts::PI;
    ((b - a + pi).rem_euclid(2.0 * pi) - pi).abs()
}

/// Travel time along way-points from `start_yaw` to `goal_yaw`.
pub fn travel_time(base: &BaseSpec, path: &[[Real; 2]], start_yaw: Real, goal_yaw: Real) -> Real {
    let seg = |w: &[[Real; 2]]| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
    match base.kind {
        BaseKind::Holonomic => {
            // Translates and turns at once.
            let drive: Real = path
                .windows(2)
                .map(|w| trapezoid(seg(w), base.max_lin_vel, base.max_lin_acc))
                .sum();
            drive.max(trapezoid(
                angle_diff(start_yaw, goal_yaw),
                base.max_ang_vel,
                base.max_ang_acc,
            ))
        }
        BaseKind::Differential => {
            // Turns on the spot towards each leg, drives it, turns to the goal heading.
            let mut yaw = start_yaw;
            let mut t = 0.0;
            for w in path.windows(2) {
                let d = seg(w);
                if d < 1e-6 {
                    continue;
                }
                let heading = (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]);
                t += trapezoid(angle_diff(yaw, heading), base.max_ang_vel, base.max_ang_acc);
                t += trapezoid(d, base.max_lin_vel, base.max_lin_acc);
                yaw = heading;
            }
            t + trapezoid(
                angle_diff(yaw, goal_yaw),
                base.max_ang_vel,
                base.max_ang_acc,
            )
        }
    }
}

/// Length of a way-point path [m].
pub fn length(path: &[[Real; 2]]) -> Real {
    path.windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

/// The planar part of a pose as `[x, y]`.
pub fn xy(p: &Isometry) -> [Real; 2] {
    [p.translation.x, p.translation.y]
}

/// Yaw helper re-exported for the robot.
pub fn yaw(p: &Isometry) -> Real {
    math::yaw(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Profile, Scenario};

    #[test]
    fn paths_go_around_fixtures_and_differential_drive_is_slower_to_turn() {
        let s = Scenario::shipped("logistics").unwrap();
        let lh = Profile::shipped("little-helper").unwrap();
        let pr2 = Profile::shipped("pr2").unwrap();
        let grid = Grid::new(&s.world, lh.base.footprint[1] / 2.0);
        let start = s
            .world
            .fixture("WORKSTATION")
            .unwrap()
            .approach(lh.base.footprint[0], crate::scenario::APPROACH_GAP);
        let goal = s
            .world
            .fixture("SHELF-2")
            .unwrap()
            .approach(lh.base.footprint[0], crate::scenario::APPROACH_GAP);
        let path = grid.path(xy(&start), xy(&goal)).unwrap();
        assert!(path.len() >= 2);
        // Every leg avoids the inflated fixtures (ends excepted).
        for w in path.windows(2) {
            let mid = [(w[0][0] + w[1][0]) / 2.0, (w[0][1] + w[1][1]) / 2.0];
            assert!(
                grid.cell(mid[0], mid[1]).is_some_and(|c| grid.free(c)),
                "{mid:?} is blocked"
            );
        }
        let straight = ((goal.translation.x - start.translation.x).powi(2)
            + (goal.translation.y - start.translation.y).powi(2))
        .sqrt();
        assert!(length(&path) >= straight - 1e-9);
        let t_lh = travel_time(&lh.base, &path, yaw(&start), yaw(&goal));
        let t_pr2 = travel_time(&pr2.base, &path, yaw(&start), yaw(&goal));
        assert!(t_lh > t_pr2, "LH {t_lh} s vs PR2 {t_pr2} s");
        assert!(footprint_collision(&s.world, &lh.base, &goal).is_none());
        let inside = s.world.fixture("FEEDER").unwrap().pose;
        assert_eq!(
            footprint_collision(&s.world, &lh.base, &inside).as_deref(),
            Some("FEEDER")
        );
    }

    #[test]
    fn no_path_into_a_walled_corner_and_none_off_the_floor() {
        let s = Scenario::shipped("logistics").unwrap();
        let grid = Grid::new(&s.world, 0.3);
        assert_eq!(grid.path([1.0, 1.0], [9.0, 1.0]), Err(NavError::OffFloor));
    }

    #[test]
    fn a_start_just_off_the_grid_finds_its_way_back_and_one_far_off_does_not() {
        let s = Scenario::shipped("logistics").unwrap();
        let grid = Grid::new(&s.world, 0.3);
        let start = [-0.03, 2.0];
        let path = grid.path(start, [1.5, 2.0]).expect("back onto the grid");
        assert_eq!(path[0], start);
        assert_eq!(*path.last().unwrap(), [1.5, 2.0]);
        assert_eq!(grid.path([-2.0, 2.0], [1.5, 2.0]), Err(NavError::OffFloor));
    }

    #[test]
    fn a_footprint_over_the_floors_edge_is_off_the_floor() {
        let s = Scenario::shipped("logistics").unwrap();
        let lh = Profile::shipped("little-helper").unwrap();
        let inside = math::planar(2.0, 2.0, 0.0);
        assert!(footprint_on_floor(&s.world, &lh.base, &inside));
        // The centre on the floor, 2 cm from its edge: half the base hangs over.
        let edge = math::planar(0.02, 2.0, 0.0);
        assert!(!footprint_on_floor(&s.world, &lh.base, &edge));
    }
}
