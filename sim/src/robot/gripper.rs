//! The gripper: the WSG open/close cycle, friction against the held item's weight.

use super::*;

/// Friction coefficient between the finger pads and an item. G: rubber on plastic.
const PAD_FRICTION: Real = 0.5;
/// Standard gravity [m/s²].
const GRAVITY: Real = 9.81;

impl SimRobot {
    pub(super) fn gripper_event(&mut self) {
        let holding = self.held().map(str::to_string);
        self.events.push(Event::Gripper {
            t: r(self.clock),
            width: r(self.width),
            state: <&str>::from(self.grip).into(),
            holding,
        });
    }
}

impl Gripper for SimRobot {
    fn open(&mut self, width: Real) -> Result<GripperStatus> {
        self.advance(0.0);
        let g = &self.profile.gripper;
        if !(0.0..=g.max_width).contains(&width) {
            return Err(PrimitiveError::InvalidArgument(format!(
                "width {width:.3} m is outside the {} gripper's stroke 0..{:.3} m",
                self.profile.name, g.max_width
            )));
        }
        let dt = (width - self.width).abs() / g.speed;
        self.width = width;
        self.grip = GripState::Open;
        if let Some((i, _)) = self.held.take() {
            let on = self.settle(i);
            let at = xyz(&self.world.items[i].pose);
            self.events.push(Event::Release {
                t: r(self.clock),
                item: self.world.items[i].id.clone(),
                on,
                at,
            });
        }
        self.advance(dt);
        self.gripper_event();
        Ok(self.gripper_status())
    }

    fn close(&mut self, force: Real) -> Result<GripperStatus> {
        if !force.is_finite() {
            return Err(PrimitiveError::InvalidArgument(format!(
                "grip force {force} N is not a number"
            )));
        }
        self.advance(0.0);
        let g = self.profile.gripper.clone();
        let force = force.clamp(g.min_force, g.max_force);
        let tool = self.true_tool();
        // The feature between the fingers: centred between them along the closing axis,
        // within the finger length, narrower than the opening. Prefer the widest (the
        // whole item over one of its walls).
        let mut best: Option<(usize, Real)> = None;
        for (i, it) in self.world.items.iter().enumerate() {
            if !it.present || self.held.is_some_and(|(j, _)| j == i) {
                continue;
            }
            for (fp, fs) in it.grasp_features() {
                let f = tool.inverse() * (it.pose * fp);
                let half = |axis: usize| {
                    (0..3)
                        .map(|k| f.rotation.to_rotation_matrix()[(axis, k)].abs() * fs[k] / 2.0)
                        .sum::<Real>()
                };
                let c = f.translation.vector;
                let (hx, hy, hz) = (half(0), half(1), half(2));
                let between = c.y.abs() + hy <= self.width / 2.0 + 1e-9;
                let along = c.x - hx <= 0.0 && c.x + hx >= -g.finger_length;
                let height = c.z.abs() <= hz + collision::PAD_HALF_HEIGHT;
                if between && along && height && best.is_none_or(|(_, w)| 2.0 * hy > w) {
                    best = Some((i, 2.0 * hy));
                }
            }
        }
        // Friction between two pads and the item must carry its weight.
        let too_heavy = best.is_some_and(|(i, _)| {
            let it = &self.world.items[i];
            it.mass * GRAVITY > 2.0 * PAD_FRICTION * force
        });
        if let (true, Some((i, _))) = (too_heavy, best) {
            let it = &self.world.items[i];
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what: format!(
                    "{} ({:.2} kg) slipped out of the fingers: a grip of {force} N holds at most {:.2} kg",
                    it.id,
                    it.mass,
                    2.0 * PAD_FRICTION * force / GRAVITY
                ),
            });
        }
        let slipped = too_heavy
            || match best {
                Some((i, _)) => {
                    let id = self.world.items[i].id.clone();
                    let stuck = self
                        .faults
                        .as_ref()
                        .is_some_and(|(f, _)| f.unliftable.contains(&id));
                    self.fault(
                        |f| if stuck { 1.0 } else { f.gripper_slip },
                        || format!("{id} slipped out of the closing fingers"),
                    )
                }
                None => false,
            };
        let target = match best.filter(|_| !slipped) {
            Some((i, w)) => {
                self.held = Some((i, tool.inverse() * self.world.items[i].pose));
                self.carried.retain(|(j, _)| *j != i);
                self.grip = GripState::Holding;
                w
            }
            None => {
                self.grip = GripState::NoPart;
                0.0
            }
        };
        let dt = (self.width - target).abs() / g.speed;
        self.width = target;
        self.advance(dt);
        self.gripper_event();
        Ok(self.gripper_status())
    }

    fn gripper_status(&self) -> GripperStatus {
        GripperStatus {
            width: self.width,
            state: self.grip,
        }
    }
}
