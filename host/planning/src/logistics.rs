//! Random logistics problems for benchmarks and tests: N boxes on S shelves and W
//! workstations, F feeders to fill, solvable by construction.
//!
//! The generator writes a *world model* (locations with footprints, capacities and
//! approach poses, boxes placed inside footprints, a robot away from everything), so a
//! problem is derived from it by the same rules as from a real robot's model. Each
//! box gets a target location with room for it; F of the boxes are full, and each
//! feeder must receive the contents of one of them. The goal:
//! `(and (at BOX-1 SHELF-3) … (not (empty FEEDER-1)) … (hand-empty))`.

use skillhost_world::math::{Isometry, Vector};
use skillhost_world::{Entity, Value, View, WorldModel};
use std::fmt::Write as _;

/// The size of a generated problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Logistics {
    /// Boxes.
    pub boxes: usize,
    /// Shelves.
    pub shelves: usize,
    /// Workstations.
    pub workstations: usize,
    /// Feeders.
    pub feeders: usize,
    /// Random seed.
    pub seed: u64,
}

/// splitmix64: small, seedable, good enough to shuffle.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            v.swap(i, self.below(i + 1));
        }
    }
}

/// Box footprint [m] (the planner's load limit uses `capacity` here, not this).
const BOX: (f64, f64, f64) = (0.3, 0.2, 0.15);

impl Logistics {
    /// `boxes` boxes with shelves, workstations and feeders scaled like the published
    /// 100/15/3/3 (at least one of each).
    pub fn scaled(boxes: usize, seed: u64) -> Logistics {
        let part = |n: usize| (boxes * n).div_ceil(100).max(1);
        Logistics {
            boxes,
            shelves: part(15),
            workstations: part(3),
            feeders: part(3),
            seed,
        }
    }

    fn capacity(&self) -> usize {
        self.boxes.div_ceil(self.shelves + self.workstations) + 1
    }

    fn locations(&self) -> Vec<(String, &'static str)> {
        let mut out = Vec::new();
        for i in 1..=self.shelves {
            out.push((format!("SHELF-{i}"), "shelf"));
        }
        for i in 1..=self.workstations {
            out.push((format!("WS-{i}"), "workstation"));
        }
        out
    }

    /// Assigns each box a slot: `capacity` slots per storage location, shuffled.
    fn assign(&self, rng: &mut Rng) -> Vec<usize> {
        let n = self.shelves + self.workstations;
        let mut slots: Vec<usize> = (0..n)
            .flat_map(|l| std::iter::repeat_n(l, self.capacity()))
            .collect();
        rng.shuffle(&mut slots);
        slots.truncate(self.boxes);
        slots
    }

    /// The world model and the goal.
    pub fn generate(&self) -> (WorldModel, String) {
        let mut rng = Rng(self.seed);
        let mut w = WorldModel::new();
        let locations = self.locations();
        let cap = self.capacity();
        let width = cap as f64 * (BOX.1 + 0.05);
        let place =
            |w: &mut WorldModel, id: &str, kind: &str, k: usize, attrs: Vec<(&str, Value)>| {
                let (x, y) = ((k % 20) as f64 * (width + 1.0), (k / 20) as f64 * 3.0);
                let mut e = Entity::new(id, kind);
                e.pose = Isometry::translation(x, y, 0.8);
                e.size = Vector::new(width, 0.5, 0.4);
                e.attributes.insert("approach-x".into(), Value::Number(x));
                e.attributes
                    .insert("approach-y".into(), Value::Number(y - 0.8));
                e.attributes.insert(
                    "approach-yaw".into(),
                    Value::Number(std::f64::consts::FRAC_PI_2),
                );
                for (k, v) in attrs {
                    e.attributes.insert(k.into(), v);
                }
                w.insert(e).expect("generated entities are valid");
            };
        for (k, (id, kind)) in locations.iter().enumerate() {
            place(
                &mut w,
                id,
                kind,
                k,
                vec![("capacity", Value::Int(cap as i64))],
            );
        }
        for i in 1..=self.feeders {
            let attrs = vec![("capacity", Value::Int(0)), ("full", Value::Bool(false))];
            place(
                &mut w,
                &format!("FEEDER-{i}"),
                "feeder",
                locations.len() + i - 1,
                attrs,
            );
        }
        let mut robot = Entity::new("ROBOT", "robot");
        robot.pose = Isometry::translation(-5.0, -5.0, 0.0);
        w.insert(robot).expect("valid robot");
        let start = self.assign(&mut rng);
        let target = self.assign(&mut rng);
        let mut used = vec![0usize; locations.len()];
        let mut goal = String::from("(and");
        for b in 0..self.boxes {
            let id = format!("BOX-{}", b + 1);
            let l = start[b];
            let loc = w.entity(&locations[l].0).expect("generated").clone();
            let slot = used[l] as f64;
            used[l] += 1;
            let x = -loc.size.x / 2.0 + (slot + 0.5) * (BOX.1 + 0.05);
            let mut e = Entity::new(&id, "box");
            e.pose = loc.pose * Isometry::translation(x, 0.0, BOX.2 / 2.0);
            e.size = Vector::new(BOX.1, BOX.0, BOX.2);
            e.attributes
                .insert("full".into(), Value::Bool(b < self.feeders));
            w.insert(e).expect("valid box");
            let _ = write!(goal, " (at {id} {})", locations[target[b]].0);
        }
        for i in 1..=self.feeders {
            let _ = write!(goal, " (not (empty FEEDER-{i}))");
        }
        goal.push_str(" (hand-empty))");
        (w, goal)
    }
}
