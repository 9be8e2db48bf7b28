//! The cell around the robot: time passing, scheduled disturbances, items settling
//! and pouring, machine buttons and feeders.

use super::*;

/// Tilt of a box's opening from upright beyond which its contents pour out [rad].
const POUR_TILT: Real = 1.75;

impl SimRobot {
    /// Rebuilds what follows from the fixtures' poses: fixed obstacles and the grid.
    pub(crate) fn rebuild_static(&mut self) {
        self.fixtures = collision::obstacles(
            &World {
                items: Vec::new(),
                ..self.world.clone()
            },
            None,
        );
        self.grid = Grid::new(&self.world, self.profile.base.footprint[1] / 2.0);
    }

    /// Moves fixture `id` by `shift` along the floor, with everything resting on it.
    pub(super) fn shift_fixture(&mut self, id: &str, shift: [Real; 2]) -> String {
        let Some(k) = self.world.fixtures.iter().position(|f| f.id == id) else {
            return format!("moved-station: no fixture {id}");
        };
        let on: Vec<usize> = (0..self.world.items.len())
            .filter(|&i| self.world.resting_on(i).is_some_and(|f| f.id == id))
            .collect();
        let t = Isometry::translation(shift[0], shift[1], 0.0);
        self.world.fixtures[k].pose = t * self.world.fixtures[k].pose;
        for i in on {
            self.world.items[i].pose = t * self.world.items[i].pose;
        }
        self.rebuild_static();
        format!(
            "fault: {id} moved by ({:.3}, {:.3}) m after calibration",
            shift[0], shift[1]
        )
    }

    pub(super) fn advance(&mut self, dt: Real) {
        self.clock += dt;
        if let Some(pace) = self.pace
            && dt > 0.0
        {
            // Motions take their time, scaled: people watch a run as it happens.
            std::thread::sleep(std::time::Duration::from_secs_f64(dt / pace));
        }
        self.fire(|t| matches!(t, Trigger::At(at) if *at <= 0.0));
        let now = self.clock;
        self.fire(|t| matches!(t, Trigger::At(at) if *at <= now));
    }

    pub(super) fn fire(&mut self, due: impl Fn(&Trigger) -> bool) {
        let (now, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending)
            .into_iter()
            .partition(|d| due(&d.when));
        self.pending = later;
        for d in now {
            let what = self.apply(&d.action);
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what,
            });
        }
    }

    pub(super) fn apply(&mut self, action: &Action) -> String {
        match action {
            Action::RemoveHeld => match self.held.take() {
                Some((i, _)) => {
                    self.world.items[i].present = false;
                    self.grip = GripState::NoPart;
                    self.width = 0.0;
                    format!("{} taken out of the gripper", self.world.items[i].id)
                }
                None => "remove-held: the gripper held nothing".into(),
            },
            Action::RemoveItem { item } => match self.world.item_index(item) {
                Some(i) => {
                    self.world.items[i].present = false;
                    self.carried.retain(|(j, _)| *j != i);
                    if self.held.is_some_and(|(j, _)| j == i) {
                        self.held = None;
                        self.grip = GripState::NoPart;
                        self.width = 0.0;
                    }
                    format!("{item} removed")
                }
                None => format!("remove-item: no item {item}"),
            },
            Action::MoveItem { item, to, at } => {
                let (Some(i), Some(f)) =
                    (self.world.item_index(item), self.world.fixture(to).cloned())
                else {
                    return format!("move-item: no item {item} or fixture {to}");
                };
                self.carried.retain(|(j, _)| *j != i);
                if self.held.is_some_and(|(j, _)| j == i) {
                    // The fingers, still closing, meet.
                    self.held = None;
                    self.grip = GripState::NoPart;
                    self.width = 0.0;
                }
                let it = &mut self.world.items[i];
                let bottom = f.surface() * Point::new(at[0], at[1], 0.0);
                it.pose = standing(bottom, math::yaw(&it.pose), &it.size);
                it.present = true;
                format!("{item} moved to {to}")
            }
            Action::AddBox { id, on, at, full } => {
                let Some(f) = self.world.fixture(on).cloned() else {
                    return format!("add-box: no fixture {on}");
                };
                if self.world.item(id).is_some() {
                    return format!("add-box: {id} exists already");
                }
                let size = Vector::new(0.297, 0.198, 0.147);
                let bottom = f.surface() * Point::new(at[0], at[1], 0.0);
                self.world.items.push(crate::world::Item {
                    id: id.clone(),
                    kind: "box".into(),
                    model: "KLT3147".into(),
                    shape: crate::world::ItemShape::Box,
                    size,
                    pose: standing(
                        bottom,
                        math::yaw(&f.pose) + std::f64::consts::FRAC_PI_2,
                        &size,
                    ),
                    full: *full,
                    mass: crate::scenario::default_mass("KLT3147", &size, *full),
                    code: Some(id.clone()),
                    present: true,
                });
                format!("{id} appeared on {on}")
            }
        }
    }

    /// Lets item `i` come to rest on the highest support under it (a fixture surface,
    /// the rack floor, or the floor).
    pub(super) fn settle(&mut self, i: usize) -> String {
        let item = self.world.items[i].clone();
        let bottom = item.bottom();
        let mut support: (Real, String) = (0.0, "floor".into());
        for f in &self.world.fixtures {
            let z = f.surface().translation.z;
            if f.over(&bottom) && z <= bottom.z + REST_SLACK && z > support.0 {
                support = (z, f.id.clone());
            }
        }
        let mut rack = false;
        if let Some(spec) = &self.profile.rack {
            let floor =
                self.base_true * Isometry::translation(spec.pose[0], spec.pose[1], spec.pose[2]);
            let l = floor.inverse_transform_point(&bottom);
            if l.x.abs() <= spec.size[0] / 2.0
                && l.y.abs() <= spec.size[1] / 2.0
                && l.z >= -REST_SLACK
                && floor.translation.z > support.0
            {
                support = (floor.translation.z, "RACK".into());
                rack = true;
            }
        }
        let rest = Point::new(bottom.x, bottom.y, support.0);
        self.world.items[i].pose = standing(rest, math::yaw(&item.pose), &item.size);
        if rack {
            self.carried
                .push((i, self.base_true.inverse() * self.world.items[i].pose));
        }
        support.1
    }

    /// A full held box whose opening points down (tipped more than [`POUR_TILT`]) over a
    /// feeder empties into it.
    pub(super) fn pour(&mut self) {
        let Some((i, _)) = self.held else { return };
        let item = &self.world.items[i];
        let up = item.pose.rotation * Vector::z();
        if !item.full || item.shape != crate::world::ItemShape::Box || up.z > POUR_TILT.cos() {
            return;
        }
        let centre = Point::from(item.pose.translation.vector);
        let Some(f) = self.world.fixtures.iter().position(|f| {
            f.kind == "feeder" && f.over(&centre) && centre.z > f.surface().translation.z
        }) else {
            return;
        };
        self.world.items[i].full = false;
        self.world.fixtures[f].full = true;
        let (item, into) = (
            self.world.items[i].id.clone(),
            self.world.fixtures[f].id.clone(),
        );
        self.events.push(Event::Pour {
            t: r(self.clock),
            item,
            into,
        });
    }

    /// How far the robot pushes fixture `f`'s button cap down now [m]: the least depth
    /// (up to the travel) at which the cap no longer intersects the gripper, the held
    /// item or a link.
    pub(super) fn cap_depth(&self, f: &Fixture) -> Real {
        let Some(b) = &f.button else { return 0.0 };
        let shapes = self.shapes(&self.q);
        let hits = |depth: Real| {
            let (pose, cap) = f.button_cap(depth).expect("has a button");
            shapes.iter().any(|m| {
                parry3d_f64::query::intersection_test(
                    &m.pose,
                    m.shape.as_ref(),
                    &pose,
                    cap.as_ref(),
                )
                .unwrap_or(false)
            })
        };
        if !hits(0.0) {
            return 0.0;
        }
        if hits(b.travel) {
            return b.travel;
        }
        let (mut lo, mut hi) = (0.0, b.travel);
        for _ in 0..14 {
            let mid = (lo + hi) / 2.0;
            if hits(mid) { lo = mid } else { hi = mid }
        }
        hi
    }

    /// Switches every button pushed past its actuation depth (a machine, once started,
    /// keeps running).
    pub(super) fn press_buttons(&mut self) {
        for i in 0..self.world.fixtures.len() {
            let f = &self.world.fixtures[i];
            let Some(b) = &f.button else { continue };
            let depth = self.cap_depth(f);
            if depth >= b.actuation && !f.activated {
                let id = f.id.clone();
                self.world.fixtures[i].activated = true;
                self.events.push(Event::Button {
                    t: r(self.clock),
                    machine: id,
                    depth: r(depth),
                });
            }
        }
    }

    /// The button caps at rest, as obstacles a guarded motion can touch (blind and
    /// planned motions push through them: they yield).
    pub(super) fn caps(&self) -> Vec<(usize, Obstacle)> {
        self.world
            .fixtures
            .iter()
            .enumerate()
            .filter_map(|(i, f)| {
                let (pose, shape) = f.button_cap(0.0)?;
                Some((
                    i,
                    Obstacle {
                        id: format!("{} button", f.id),
                        item: false,
                        pose,
                        shape,
                    },
                ))
            })
            .collect()
    }

    /// Whether fixture `id`'s button has been pressed (the machine runs).
    pub fn fixture_activated(&self, id: &str) -> Option<bool> {
        self.world.fixture(id).map(|f| f.activated)
    }

    /// Whether fixture `id` has received contents (feeders).
    pub fn fixture_full(&self, id: &str) -> Option<bool> {
        self.world.fixture(id).map(|f| f.full)
    }
}
