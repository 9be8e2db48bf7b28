//! Random logistics problems for benchmarks and tests: N boxes spread at random over S
//! shelves and W workstations, F feeders to fill, and one of two goals —
//!
//! - [`LogisticsGoal::Sort`], as in the published scale experiment (the logistics planning scenario): half the boxes full; every box on a shelf that takes its kind (odd
//!   shelves take empty boxes, even ones full boxes);
//! - [`LogisticsGoal::Targets`]: every box at a location drawn for it at random.
//!
//! Solvable by construction: there are at least F full boxes and the locations have
//! room (one slot more than needed) for the start and for the goal.
//!
//! The generator writes a *world model* (locations with footprints, capacities and
//! approach poses, boxes placed inside footprints, a robot away from everything), so a
//! problem is derived from it by the same rules as from a real robot's model. The goal:
//! `(and (not (empty FEEDER-1)) … (hand-empty) (forall (?b - box) (and (imply (empty ?b)
//! (exists (?s - shelf) (and (accepts-empty ?s) (at ?b ?s)))) (imply (not (empty ?b))
//! …))))`.

use skillhost_contract as contract;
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
    /// What the boxes must end as.
    pub goal: LogisticsGoal,
}

/// The goal of a generated problem (besides full feeders and an empty hand).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogisticsGoal {
    /// Every box on a shelf that takes its kind (full or empty), as published.
    Sort,
    /// Every box at a location of its own.
    Targets,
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
    pub fn scaled(boxes: usize, seed: u64, goal: LogisticsGoal) -> Logistics {
        let part = |n: usize| (boxes * n).div_ceil(100).max(1);
        Logistics {
            boxes,
            shelves: part(15),
            workstations: part(3),
            feeders: part(3),
            seed,
            goal,
        }
    }

    /// Full boxes at the start: one per feeder, and half of all when sorting.
    fn full(&self) -> usize {
        match self.goal {
            LogisticsGoal::Sort => (self.boxes / 2).max(self.feeders).min(self.boxes),
            LogisticsGoal::Targets => self.feeders.min(self.boxes),
        }
    }

    /// Slots per location: room for the start over all locations, and for the sorted
    /// state on the shelves of each kind, plus one.
    fn capacity(&self) -> usize {
        let spread = self.boxes.div_ceil(self.shelves + self.workstations) + 1;
        if self.goal == LogisticsGoal::Targets {
            return spread;
        }
        let empty_shelves = self.shelves.div_ceil(2);
        let full_shelves = (self.shelves / 2).max(1);
        let empty_at_end = self.boxes - self.full() + self.feeders;
        let full_at_end = self.full() - self.feeders.min(self.full());
        [
            self.boxes.div_ceil(self.shelves + self.workstations),
            empty_at_end.div_ceil(empty_shelves),
            full_at_end.div_ceil(full_shelves),
        ]
        .into_iter()
        .max()
        .unwrap_or(1)
            + 1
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
                e.attributes
                    .insert(contract::APPROACH_X.into(), Value::Number(x));
                e.attributes
                    .insert(contract::APPROACH_Y.into(), Value::Number(y - 0.8));
                e.attributes.insert(
                    contract::APPROACH_YAW.into(),
                    Value::Number(std::f64::consts::FRAC_PI_2),
                );
                for (k, v) in attrs {
                    e.attributes.insert(k.into(), v);
                }
                w.insert(e).expect("generated entities are valid");
            };
        for (k, (id, kind)) in locations.iter().enumerate() {
            let mut attrs = vec![(contract::CAPACITY, Value::Int(cap as i64))];
            if *kind == "shelf" && self.goal == LogisticsGoal::Sort {
                // SHELF-1, SHELF-3, … take empty boxes; SHELF-2, … full ones.
                let takes = if k % 2 == 0 {
                    contract::ACCEPTS_EMPTY
                } else {
                    contract::ACCEPTS_FULL
                };
                attrs.push((contract::ACCEPTS, Value::Text(takes.into())));
            }
            place(&mut w, id, kind, k, attrs);
        }
        for i in 1..=self.feeders {
            let attrs = vec![
                (contract::CAPACITY, Value::Int(0)),
                (contract::FULL, Value::Bool(false)),
            ];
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
        for (b, &l) in start.iter().enumerate() {
            let id = format!("BOX-{}", b + 1);
            let loc = w.entity(&locations[l].0).expect("generated").clone();
            let slot = used[l] as f64;
            used[l] += 1;
            let x = -loc.size.x / 2.0 + (slot + 0.5) * (BOX.1 + 0.05);
            let mut e = Entity::new(&id, "box");
            e.pose = loc.pose * Isometry::translation(x, 0.0, BOX.2 / 2.0);
            e.size = Vector::new(BOX.1, BOX.0, BOX.2);
            e.attributes
                .insert(contract::FULL.into(), Value::Bool(b < self.full()));
            w.insert(e).expect("valid box");
        }
        let mut goal = String::from("(and");
        for i in 1..=self.feeders {
            let _ = write!(goal, " (not (empty FEEDER-{i}))");
        }
        if self.goal == LogisticsGoal::Targets {
            for (b, t) in target.iter().enumerate() {
                let _ = write!(goal, " (at BOX-{} {})", b + 1, locations[*t].0);
            }
            goal.push_str(" (hand-empty))");
            return (w, goal);
        }
        goal.push_str(
            " (hand-empty) (forall (?b - box) (and \
             (imply (empty ?b) (exists (?s - shelf) (and (accepts-empty ?s) (at ?b ?s)))) \
             (imply (not (empty ?b)) (exists (?s - shelf) (and (accepts-full ?s) (at ?b ?s)))))))",
        );
        (w, goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Goal, Problem};

    #[test]
    fn the_world_derives_the_published_kind_of_problem() {
        let l = Logistics::scaled(100, 7, LogisticsGoal::Sort);
        assert_eq!((l.shelves, l.workstations, l.feeders), (15, 3, 3));
        let (w, goal) = l.generate();
        let p = Problem::from_world(&w).unwrap();
        let facts = p.describe(&p.init);
        let count = |prefix: &str| facts.iter().filter(|f| f.starts_with(prefix)).count();
        assert_eq!(count("(at BOX-"), 100, "every box at a location");
        assert_eq!(count("(accepts-empty SHELF-"), 8);
        assert_eq!(count("(accepts-full SHELF-"), 7);
        assert_eq!(count("(empty BOX-"), 50);
        assert_eq!(count("(empty FEEDER-"), 3);
        assert_eq!(count("(hand-empty)"), 1);
        assert_eq!(
            count("(robot-at"),
            0,
            "the robot starts away from everything"
        );
        Goal::parse(&goal, &p).unwrap();
        // Same seed, same problem; another seed, another.
        assert_eq!(
            Logistics::scaled(100, 7, LogisticsGoal::Sort).generate().1,
            goal
        );
        let other = Logistics::scaled(100, 8, LogisticsGoal::Sort).generate().0;
        let other = Problem::from_world(&other).unwrap();
        assert_ne!(other.describe(&other.init), facts);
    }

    #[test]
    fn target_problems_name_a_location_per_box_with_room_for_all() {
        let l = Logistics::scaled(40, 3, LogisticsGoal::Targets);
        let (w, goal) = l.generate();
        let p = Problem::from_world(&w).unwrap();
        Goal::parse(&goal, &p).unwrap();
        assert_eq!(goal.matches("(at BOX-").count(), 40);
        let facts = p.describe(&p.init);
        assert!(!facts.iter().any(|f| f.starts_with("(accepts")));
        // No location is wanted by more boxes than it has room for.
        let cap = l.capacity();
        for loc in facts
            .iter()
            .filter_map(|f| f.strip_prefix("(= (load-limit "))
        {
            let (id, limit) = loc.trim_end_matches(')').split_once(") ").unwrap();
            if !id.starts_with("FEEDER") {
                assert_eq!(limit, cap.to_string());
                assert!(goal.matches(&format!(" {id})")).count() <= cap, "{id}");
            }
        }
    }
}
