//! The arm: planned, blind and guarded motions, inverse kinematics and the checks a
//! motion must pass before the simulated arm moves.

use super::*;
use skillhost_kinematics::controller::{
    self, LINE_STEP, LINE_TURN, SHORT_LINE, SHORT_TURN, largest_change, local_rng,
};

/// Contact stiffness used when a guarded motion pushes on until a force limit [N/m]. G.
const CONTACT_STIFFNESS: Real = 2000.0;
/// IK solutions tried for a planned motion's goal before it counts as in collision.
const GOAL_ATTEMPTS: usize = 12;

/// The joint values along the straight joint-space segment `a`→`b`, every
/// [`planner::CHECK_STEP`] of the largest joint change, each with its fraction of the
/// way (the first one step after `a`, the last at `b`).
pub(super) fn joint_samples<'p>(
    a: &'p [Real],
    b: &'p [Real],
) -> impl Iterator<Item = (Real, Vec<Real>)> + 'p {
    let n = (largest_change(a, b) / planner::CHECK_STEP).ceil().max(1.0) as usize;
    (1..=n).map(move |k| {
        let s = k as Real / n as Real;
        (s, a.iter().zip(b).map(|(x, y)| x + (y - x) * s).collect())
    })
}

impl SimRobot {
    /// IK for a true-frame tool pose. Attempt 0 starts from the current joints (the
    /// nearest solution); later attempts start from random configurations, to find
    /// other solutions (e.g. one whose elbow clears a fixture).
    pub(super) fn ik(
        &self,
        target_true: &Isometry,
        restarts: usize,
        attempt: usize,
    ) -> Option<Vec<Real>> {
        let local = self.base_true.inverse() * target_true;
        controller::solve(
            &self.profile.chain,
            &self.q,
            &local,
            restarts,
            attempt,
            self.seed,
        )
    }

    /// The joint values a blind arm's joint motion to `target` (true frame) ends at: of
    /// the solutions from the current joints, from seeds near them and from random
    /// seeds, those the arm reaches within [`JOINT_SLACK`] of the quickest one's time,
    /// and of those the one whose motion keeps the tool closest to the straight line —
    /// a controller that knows nothing of obstacles but keeps its motions predictable.
    pub(super) fn joint_goal(&self, target_true: &Isometry) -> Option<Vec<Real>> {
        let local = self.base_true.inverse() * target_true;
        controller::joint_goal(&self.profile.chain, &self.q, &local, self.seed, |a, b| {
            self.joint_time(a, b)
        })
    }

    /// The joint path of a straight-line tool motion to `target` (true frame) in the
    /// arm's current configuration, as a controller's linear motion does it: IK at every
    /// [`LINE_STEP`] (and [`LINE_TURN`]) from the previous solution, or, stuck at a joint
    /// limit, from seeds beside it; `None` when the line leaves the workspace or needs
    /// the arm to change its configuration on the way (a joint jumping more than
    /// [`LINE_JUMP`] between two samples).
    pub(super) fn line_path(&self, target: &Isometry) -> Option<Vec<Vec<Real>>> {
        controller::line_path(
            &self.profile.chain,
            &self.q,
            &self.base_true,
            &self.true_tool(),
            target,
            self.seed,
        )
    }

    /// Moves the arm along the joint `path` (its first entry is where the arm is),
    /// interpolating between its entries, and stops at the first collision.
    pub(super) fn follow_joints(
        &mut self,
        path: &[Vec<Real>],
        obstacles: &[Obstacle],
        touching: &[String],
        from: &Point,
    ) -> Result<MotionReport> {
        let mut elapsed = 0.0;
        for w in path.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let mut s_prev = 0.0;
            for (s, q) in joint_samples(a, b) {
                if let Some(o) = self.hit(&q, obstacles, touching, from) {
                    let with = o.id.clone();
                    self.q = a.iter().zip(b).map(|(x, y)| x + (y - x) * s_prev).collect();
                    self.sync_held();
                    self.advance(elapsed + self.joint_time(a, b) * s_prev);
                    return Err(self.collision_stop(with));
                }
                s_prev = s;
            }
            elapsed += self.joint_time(a, b);
        }
        let end = path.last().expect("the start").clone();
        self.finish_motion(end, elapsed, "blind", path.len());
        Ok(MotionReport {
            strategy: MotionStrategy::Blind,
            duration: elapsed,
        })
    }

    pub(super) fn joint_time(&self, a: &[Real], b: &[Real]) -> Real {
        let scale = self.profile.arm.velocity_scale;
        self.profile
            .chain
            .joints()
            .iter()
            .zip(a.iter().zip(b))
            .map(|(j, (x, y))| (x - y).abs() / (j.velocity * scale))
            .fold(0.0, Real::max)
    }

    /// Puts the arm at `q` after a completed motion of `duration`.
    pub(super) fn finish_motion(
        &mut self,
        q: Vec<Real>,
        duration: Real,
        strategy: &str,
        waypoints: usize,
    ) {
        self.q = q;
        self.sync_held();
        self.pour();
        self.press_buttons();
        self.advance(duration);
        let (t, tool) = (r(self.clock), xyz(&self.true_tool()));
        self.events.push(Event::Arm {
            t,
            strategy: strategy.into(),
            tool,
            waypoints,
            duration: r(duration),
        });
    }

    /// Logs a collision that stopped the arm where it is now, and the error for it.
    pub(super) fn collision_stop(&mut self, with: String) -> PrimitiveError {
        let at = self.base_belief * self.profile.chain.tool(&self.q);
        self.events.push(Event::Collision {
            t: r(self.clock),
            with: with.clone(),
            tool: xyz(&self.true_tool()),
        });
        PrimitiveError::Collision { with, at }
    }
}

impl Arm for SimRobot {
    fn move_to(&mut self, target: &Isometry) -> Result<MotionReport> {
        self.advance(0.0);
        let target = self.err() * target;
        let obstacles = self.obstacles();
        let touching = self.touching(&obstacles);
        let from: Point = self.true_tool().translation.vector.into();
        let mut goal = None;
        if self.profile.arm.motion == MotionKind::Blind {
            // As an industrial arm is programmed: with a load, a linear motion where the
            // arm can keep its configuration along the line (the load travels the path
            // the skill chose), else the joint motion closest to it; without one, a
            // joint motion to the solution nearest the current joints.
            if self.held.is_some()
                && let Some(path) = self.line_path(&target)
            {
                if let Some(f) = self.swept_fixture(&path) {
                    return Err(Self::sweep_refused(&target, &f));
                }
                return self.follow_joints(&path, &obstacles, &touching, &from);
            }
            goal = if self.held.is_some() {
                let span = (target.translation.vector - from.coords).norm();
                let turn = self.true_tool().rotation.angle_to(&target.rotation);
                if span <= SHORT_LINE && turn > LINE_TURN && turn <= SHORT_TURN {
                    // A short step that turns the load is part of a turn the skill chose;
                    // where the wrist meets its limit the controller stops with an error
                    // (the skill can turn the other way round) rather than flipping the
                    // wrist, which swings the load round the tool.
                    let t = target.translation.vector;
                    return Err(PrimitiveError::Unreachable(format!(
                        "tool pose ({:.3}, {:.3}, {:.3}): the held load cannot turn there the \
                         short way ({turn:.2} rad) without a joint passing its limit",
                        t.x, t.y, t.z
                    )));
                }
                self.joint_goal(&target)
            } else {
                self.ik(&target, 12, 0)
            };
        } else {
            for attempt in 0..GOAL_ATTEMPTS {
                if let Some(q) = self.ik(&target, 12, attempt)
                    && self.hit(&q, &obstacles, &touching, &from).is_none()
                {
                    goal = Some(q);
                    break;
                }
            }
        }
        let t = target.translation.vector;
        let Some(goal) = goal else {
            let why = if self.ik(&target, 12, 0).is_some() {
                "every inverse-kinematics solution is in collision"
            } else {
                "no inverse-kinematics solution within the joint limits"
            };
            return Err(PrimitiveError::Unreachable(format!(
                "tool pose ({:.3}, {:.3}, {:.3}): {why}",
                t.x, t.y, t.z
            )));
        };
        match self.profile.arm.motion {
            MotionKind::Planned => {
                let limits: Vec<(Real, Real)> = self
                    .profile
                    .chain
                    .joints()
                    .iter()
                    .map(|j| j.limits())
                    .collect();
                let start = self.q.clone();
                let mut rng = ChaCha8Rng::seed_from_u64(self.rng.random());
                let path = {
                    let free = |q: &[Real]| self.hit(q, &obstacles, &touching, &from).is_none();
                    planner::rrt_connect(
                        &start,
                        &goal,
                        &limits,
                        free,
                        &mut rng,
                        Settings::default(),
                    )
                };
                let Some(path) = path else {
                    return Err(PrimitiveError::Unreachable(format!(
                        "no collision-free path to ({:.3}, {:.3}, {:.3}) after {} samples",
                        t.x,
                        t.y,
                        t.z,
                        Settings::default().max_iterations
                    )));
                };
                let duration: Real = path.windows(2).map(|w| self.joint_time(&w[0], &w[1])).sum();
                self.finish_motion(goal, duration, "planned", path.len());
                Ok(MotionReport {
                    strategy: MotionStrategy::Planned,
                    duration,
                })
            }
            MotionKind::Blind => {
                let path = [self.q.clone(), goal];
                if let Some(f) = self.swept_fixture(&path) {
                    return Err(Self::sweep_refused(&target, &f));
                }
                self.follow_joints(&path, &obstacles, &touching, &from)
            }
        }
    }

    fn move_guarded(&mut self, direction: &Vector, guard: &Guard) -> Result<GuardedReport> {
        self.advance(0.0);
        let Some(speed) = self
            .profile
            .arm
            .guarded_speed
            .filter(|_| self.profile.has(Capability::GuardedMotion))
        else {
            return Err(PrimitiveError::Unsupported(format!(
                "guarded-motion: the {} arm is position-controlled and cannot stop on contact",
                self.profile.name
            )));
        };
        let dir = (self.err().rotation * direction).normalize();
        let obstacles = self.obstacles();
        let touching = self.touching(&obstacles);
        let free: Vec<Obstacle> = obstacles
            .into_iter()
            .filter(|o| !touching.contains(&o.id))
            .collect();
        let shapes: Vec<_> = self
            .shapes(&self.q)
            .into_iter()
            .filter(|m| m.part != Part::Link)
            .collect();
        let caps = self.caps();
        let mut cast = free;
        cast.extend(caps.iter().map(|(_, o)| o.clone()));
        let contact = collision::contact_distance(&shapes, &cast, &dir, guard.max_distance);
        let button = contact.as_ref().and_then(|(_, with)| {
            caps.iter()
                .find(|(_, o)| &o.id == with)
                .map(|(i, _)| &self.world.fixtures[*i])
        });
        let (travel, stopped_by) = match contact {
            Some((d, with)) if guard.stop_on_contact => (d, StopReason::Contact(with)),
            Some((d, _)) if guard.max_force.is_some() => {
                let f = guard.max_force.unwrap_or_default();
                // A button cap gives way on its spring until its travel ends; anything
                // else (and the cap's end stop) is stiff.
                let give = match button {
                    Some(fx) => {
                        let b = fx.button.as_ref().expect("a cap has a button");
                        let already = self.cap_depth(fx);
                        let k = b.stiffness();
                        if f / k <= b.travel {
                            (f / k - already).max(0.0)
                        } else {
                            b.travel - already + (f - k * b.travel) / CONTACT_STIFFNESS
                        }
                    }
                    None => f / CONTACT_STIFFNESS,
                };
                let push = d + give;
                if push <= guard.max_distance {
                    (push, StopReason::Force(f))
                } else {
                    (guard.max_distance, StopReason::Distance)
                }
            }
            Some((d, with)) => {
                // Nothing told the arm to stop: the safety controller halts on the collision.
                self.follow_line(&dir, d)?;
                return Err(self.collision_stop(with));
            }
            None => (guard.max_distance, StopReason::Distance),
        };
        self.follow_line(&dir, travel)?;
        self.press_buttons();
        let duration = travel / speed;
        self.advance(duration);
        let stopped = match &stopped_by {
            StopReason::Contact(w) => format!("contact with {w}"),
            StopReason::Force(f) => format!("force {f} N"),
            StopReason::Distance => "distance".into(),
        };
        self.events.push(Event::Guarded {
            t: r(self.clock),
            travelled: r(travel),
            stopped_by: stopped,
        });
        Ok(GuardedReport {
            stopped_by,
            travelled: travel,
            pose: self.tool_pose(),
            duration,
        })
    }

    fn tool_pose(&self) -> Isometry {
        self.base_belief * self.profile.chain.tool(&self.q)
    }

    fn can_reach(&self, target: &Isometry) -> bool {
        self.ik(&(self.err() * target), 12, 0).is_some()
    }
}

impl SimRobot {
    /// Moves the tool `distance` along the true-frame unit `dir`, keeping orientation,
    /// following the line with IK; fails where the line leaves the workspace.
    pub(super) fn follow_line(&mut self, dir: &Vector, distance: Real) -> Result<()> {
        let start = self.true_tool();
        let n = (distance / LINE_STEP).ceil().max(1.0) as usize;
        for k in 1..=n {
            let d = distance * k as Real / n as Real;
            let target =
                Isometry::from_parts((start.translation.vector + dir * d).into(), start.rotation);
            let local = self.base_true.inverse() * target;
            let mut rng = local_rng(self.seed, &[d]);
            match self.profile.chain.inverse(&local, &self.q, 0, &mut rng) {
                Some(q) => {
                    self.q = q;
                    self.sync_held();
                }
                None => {
                    return Err(PrimitiveError::Unreachable(format!(
                        "straight-line motion leaves the workspace after {:.3} m",
                        distance * (k - 1) as Real / n as Real
                    )));
                }
            }
        }
        Ok(())
    }
}

impl SimRobot {
    /// Moves the arm through joint `waypoints` (each one value per joint, in the chain's
    /// order), interpolating linearly in joint space from where it is, as a joint
    /// trajectory controller does — no inverse kinematics, no planning, no map check:
    /// whoever sent the trajectory planned it. Stops at the first collision
    /// ([`PrimitiveError::Collision`], the arm where it stopped). A waypoint with the
    /// wrong number of values, a value that is not finite or one outside its joint's
    /// limits is refused before the arm moves.
    pub fn follow_joint_trajectory(&mut self, waypoints: &[Vec<Real>]) -> Result<MotionReport> {
        self.advance(0.0);
        let chain = &self.profile.chain;
        for (i, q) in waypoints.iter().enumerate() {
            if q.len() != chain.dof() {
                return Err(PrimitiveError::InvalidArgument(format!(
                    "waypoint {}: {} joint values for {} joints",
                    i + 1,
                    q.len(),
                    chain.dof()
                )));
            }
            if let Some((j, v)) = chain
                .joints()
                .iter()
                .zip(q)
                .find(|(j, v)| !v.is_finite() || !j.within(**v))
            {
                let (lo, hi) = j.limits();
                return Err(PrimitiveError::InvalidArgument(format!(
                    "waypoint {}: joint `{}` at {v} is outside its limits [{lo:.3}, {hi:.3}]",
                    i + 1,
                    j.name
                )));
            }
        }
        let obstacles = self.obstacles();
        let touching = self.touching(&obstacles);
        let from: Point = self.true_tool().translation.vector.into();
        let mut path = vec![self.q.clone()];
        path.extend(waypoints.iter().cloned());
        self.follow_joints(&path, &obstacles, &touching, &from)
    }

    /// The arm's joint names, in the chain's order (the order of [`SimRobot::joints`]).
    pub fn joint_names(&self) -> Vec<String> {
        self.profile
            .chain
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }
}
