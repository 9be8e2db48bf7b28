//! The base: navigation on the occupancy grid with localisation error, and velocity
//! control.

use super::*;

impl Base for SimRobot {
    fn navigate_to(&mut self, goal: &Isometry) -> Result<NavigationReport> {
        self.advance(0.0);
        // A navigation starts and ends at rest.
        self.velocity = BaseVelocity::default();
        // The base localises against the map while it drives, so a navigation goal is
        // taken in the map (true) frame; the localisation error is re-drawn at arrival.
        let goal_true = math::planar(goal.translation.x, goal.translation.y, math::yaw(goal));
        let g = navigation::xy(&goal_true);
        if g[0] < 0.0 || g[1] < 0.0 || g[0] > self.world.floor[0] || g[1] > self.world.floor[1] {
            return Err(PrimitiveError::Unreachable(format!(
                "goal ({:.2}, {:.2}) is off the floor",
                g[0], g[1]
            )));
        }
        // The floor's edges are walls: the whole footprint must fit, with room for the
        // arrival tolerance, or the base would end a drive over the edge.
        let b = &self.profile.base;
        let fits = [
            (b.goal_tol_xy, 0.0),
            (-b.goal_tol_xy, 0.0),
            (0.0, b.goal_tol_xy),
            (0.0, -b.goal_tol_xy),
        ]
        .into_iter()
        .all(|(dx, dy)| {
            let at = goal_true * math::planar(dx, dy, 0.0);
            navigation::footprint_on_floor(&self.world, b, &at)
        });
        if !fits {
            return Err(PrimitiveError::Unreachable(format!(
                "at the goal ({:.2}, {:.2}) the base's {:.2} × {:.2} m footprint would leave the floor",
                g[0], g[1], b.footprint[0], b.footprint[1]
            )));
        }
        if let Some(id) =
            navigation::footprint_collision(&self.world, &self.profile.base, &goal_true)
        {
            return Err(PrimitiveError::Unreachable(format!(
                "at the goal ({:.2}, {:.2}) the base would overlap {id}",
                g[0], g[1]
            )));
        }
        let path = match self.grid.path(navigation::xy(&self.base_true), g) {
            Ok(p) => p,
            Err(NavError::NoPath) => {
                return Err(PrimitiveError::Unreachable(format!(
                    "no path to ({:.2}, {:.2}) around the fixtures",
                    g[0], g[1]
                )));
            }
            Err(NavError::OffFloor | NavError::GoalBlocked(_)) => {
                return Err(PrimitiveError::Unreachable(
                    "the start or goal is off the grid".into(),
                ));
            }
        };
        let profile = self.profile.clone();
        let b = &profile.base;
        let duration =
            navigation::travel_time(b, &path, math::yaw(&self.base_true), math::yaw(&goal_true));
        let distance = navigation::length(&path);
        self.drives += 1;
        let n = self.drives;
        self.fire(|t| *t == Trigger::WhileDriving(n));
        if path.len() >= 2
            && self.fault(
                |f| f.navigation_failure,
                || format!("drive {n} stopped halfway"),
            )
        {
            // Stopped halfway along the path, facing along it; localised there.
            let mut left = navigation::length(&path) / 2.0;
            let mut walked = vec![path[0]];
            let mut stop = self.base_true;
            for w in path.windows(2) {
                let (a, b) = (w[0], w[1]);
                let seg = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
                if seg >= left {
                    let k = if seg > 0.0 { left / seg } else { 0.0 };
                    let p = [a[0] + k * (b[0] - a[0]), a[1] + k * (b[1] - a[1])];
                    walked.push(p);
                    stop = math::planar(p[0], p[1], yaw);
                    break;
                }
                left -= seg;
                walked.push(b);
            }
            let partial = navigation::length(&walked);
            let t = navigation::travel_time(
                &profile.base,
                &walked,
                math::yaw(&self.base_true),
                math::yaw(&stop),
            );
            self.base_true = stop;
            self.base_belief = stop;
            self.sync_held();
            self.advance(t);
            self.events.push(Event::Drive {
                t: r(self.clock),
                path: walked.iter().map(|p| [r(p[0]), r(p[1])]).collect(),
                distance: r(partial),
                duration: r(t),
                arrived: planar_of(&stop),
            });
            return Err(PrimitiveError::Failed(format!(
                "the base stopped after {partial:.2} m of {distance:.2} m (obstacle detected)"
            )));
        }
        // Arrival: the controller stops within its tolerance of the goal as the robot
        // believes it; the believed pose is off the truth by the localisation error.
        let (tol, tol_yaw) = (b.goal_tol_xy / 2.0, b.goal_tol_yaw / 2.0);
        let (dx, dy, dyaw) = (
            self.rng.random_range(-tol..=tol),
            self.rng.random_range(-tol..=tol),
            self.rng.random_range(-tol_yaw..=tol_yaw),
        );
        // The stopping offset is in the goal's frame, in belief and in truth alike.
        let believed = math::planar(goal.translation.x, goal.translation.y, math::yaw(goal))
            * math::planar(dx, dy, dyaw);
        let (ex, ey, eyaw) = (
            self.noise(b.pose_noise_xy_sigma),
            self.noise(b.pose_noise_xy_sigma),
            self.noise(b.pose_noise_yaw_sigma),
        );
        // A deviation fault adds an arrival error the robot does not know about.
        let deviation = self
            .faults
            .as_ref()
            .map_or(0.0, |(f, _)| f.navigation_deviation);
        let (fx, fy) = match &mut self.faults {
            Some((_, rng)) if deviation > 0.0 => {
                let n = Normal::new(0.0, deviation).expect("σ > 0");
                (n.sample(rng), n.sample(rng))
            }
            _ => (0.0, 0.0),
        };
        let arrived = goal_true * math::planar(dx + ex + fx, dy + ey + fy, dyaw + eyaw);
        self.base_belief = believed;
        self.base_true = arrived;
        self.sync_held();
        self.advance(duration);
        self.events.push(Event::Drive {
            t: r(self.clock),
            path: path.iter().map(|p| [r(p[0]), r(p[1])]).collect(),
            distance: r(distance),
            duration: r(duration),
            arrived: planar_of(&arrived),
        });
        Ok(NavigationReport {
            pose: believed,
            distance,
            duration,
        })
    }

    fn base_pose(&self) -> Isometry {
        self.base_belief
    }

    fn drive(&mut self, velocity: &BaseVelocity, dt: Real) -> Result<Isometry> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 1.0) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "a drive cycle of {dt} s (0 < dt ≤ 1)"
            )));
        }
        self.advance(0.0);
        let b = self.profile.base.clone();
        // Within the speed limits, and reached within the acceleration limits.
        let toward = |now: Real, want: Real, max: Real, acc: Real| {
            let want = want.clamp(-max, max);
            now + (want - now).clamp(-acc * dt, acc * dt)
        };
        let v = BaseVelocity {
            forward: toward(
                self.velocity.forward,
                velocity.forward,
                b.max_lin_vel,
                b.max_lin_acc,
            ),
            lateral: toward(
                self.velocity.lateral,
                velocity.lateral,
                b.max_lat_vel,
                b.max_lin_acc,
            ),
            turn: toward(
                self.velocity.turn,
                velocity.turn,
                b.max_ang_vel,
                b.max_ang_acc,
            ),
        };
        // One cycle of constant velocity, in the base's own frame.
        let step = math::planar(v.forward * dt, v.lateral * dt, v.turn * dt);
        let next = self.base_true * step;
        let p = navigation::xy(&next);
        let hit = if !navigation::footprint_on_floor(&self.world, &b, &next) {
            Some("the edge of the floor".to_string())
        } else {
            navigation::footprint_collision(&self.world, &self.profile.base, &next)
        };
        if let Some(with) = hit {
            self.velocity = BaseVelocity::default();
            self.advance(dt);
            return Err(PrimitiveError::Collision {
                with,
                at: self.base_belief,
            });
        }
        let from = navigation::xy(&self.base_true);
        self.velocity = v;
        self.base_true = next;
        self.base_belief *= step;
        self.sync_held();
        self.advance(dt);
        let distance = ((p[0] - from[0]).powi(2) + (p[1] - from[1]).powi(2)).sqrt();
        self.events.push(Event::Drive {
            t: r(self.clock),
            path: vec![[r(from[0]), r(from[1])], [r(p[0]), r(p[1])]],
            distance: r(distance),
            duration: r(dt),
            arrived: planar_of(&next),
        });
        Ok(self.base_belief)
    }
}
