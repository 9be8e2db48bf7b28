//! The planning problem from the world model, by the rules of docs/planning.md.

use crate::error::PlanError;
use crate::state::{Key, State, key, unkey};
use skillhost_domain::Vocabulary;
use skillhost_world::{ATTACHED, HOLDING, Kinds, Query, Value, View};
use std::collections::HashMap;

/// How close the robot's base must be to a location's approach pose for `robot-at`:
/// position [m] and yaw [rad] (the same as `drive-to`'s arrival check).
pub const ROBOT_AT_TOLERANCE: (f64, f64) = (0.10, 0.10);

/// Room the place skills leave between neighbours for a finger [m]: part of the load
/// limit (see docs/planning.md).
pub const FINGER_ROOM: f64 = 0.04;

/// An object of the problem: an entity of the world model.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Entity id.
    pub id: String,
    /// Kind.
    pub kind: String,
}

/// Objects, the kinds they belong to, and the initial state.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Every entity except robots, in id order.
    pub objects: Vec<Object>,
    /// The initial state.
    pub init: State,
    /// The kind hierarchy of the world model.
    pub kinds: Kinds,
    pub(crate) predicates: Vec<String>,
    pub(crate) functions: Vec<String>,
    index: HashMap<String, u16>,
    /// The objects of each kind (incl. its sub-kinds).
    members: HashMap<String, Vec<u16>>,
}

fn number(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Number(x) => Some(*x),
        Value::Int(i) => Some(*i as f64),
        _ => None,
    }
}

impl Problem {
    /// The problem the world model describes now.
    pub fn from_world(world: &dyn View) -> Result<Problem, PlanError> {
        let vocab = Vocabulary::default();
        let predicates: Vec<String> = vocab.predicates().map(|(n, _)| n.to_string()).collect();
        let functions: Vec<String> = vocab.functions().map(|(n, _)| n.to_string()).collect();
        let kinds = world.kinds().clone();
        let mut entities = world.entities();
        entities.sort_by(|a, b| a.id.cmp(&b.id));
        let robot = entities
            .iter()
            .find(|e| kinds.is_a(&e.kind, "robot"))
            .map(|e| (*e).clone());
        let objects: Vec<Object> = entities
            .iter()
            .filter(|e| !kinds.is_a(&e.kind, "robot"))
            .map(|e| Object {
                id: e.id.clone(),
                kind: e.kind.clone(),
            })
            .collect();
        if objects.len() >= 0xffff {
            return Err(PlanError::World(format!(
                "{} entities; the planner handles fewer than 65535",
                objects.len()
            )));
        }
        let index: HashMap<String, u16> = objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.id.clone(), i as u16))
            .collect();
        let members: HashMap<String, Vec<u16>> = kinds
            .all()
            .map(|k| {
                let of: Vec<u16> = objects
                    .iter()
                    .enumerate()
                    .filter(|(_, o)| kinds.is_a(&o.kind, k))
                    .map(|(i, _)| i as u16)
                    .collect();
                (k.to_string(), of)
            })
            .collect();
        let mut p = Problem {
            members,
            objects,
            init: State::default(),
            kinds: kinds.clone(),
            predicates,
            functions,
            index,
        };
        let mut s = State::default();
        let fact = |p: &Problem, name: &str, args: &[&str]| -> Key {
            let ids: Vec<u16> = args.iter().map(|a| p.index[*a]).collect();
            key(p.pred(name).expect("a vocabulary predicate"), &ids)
        };
        let robot_id = robot.as_ref().map(|r| r.id.clone()).unwrap_or_default();
        let held: Vec<String> = world
            .relations(Some(HOLDING), Some(&robot_id), None)
            .into_iter()
            .map(|r| r.object)
            .collect();
        if held.is_empty() {
            s.add(key(p.pred("hand-empty").expect("vocabulary"), &[]));
        }
        for h in &held {
            if p.index.contains_key(h) {
                s.add(fact(&p, "holding", &[h]));
            }
        }
        // The smallest footprint side of any item: how densely a location can be filled.
        let item_width = entities
            .iter()
            .filter(|e| kinds.is_a(&e.kind, "item"))
            .map(|e| e.size.x.min(e.size.y))
            .filter(|w| *w > 0.0)
            .fold(f64::INFINITY, f64::min);
        for e in entities.iter().filter(|e| !kinds.is_a(&e.kind, "robot")) {
            let id = e.id.as_str();
            if let Some(Value::Bool(false)) = e.attribute("full") {
                s.add(fact(&p, "empty", &[id]));
            }
            if e.attribute("calibrated") == Some(&Value::Bool(true))
                && kinds.is_a(&e.kind, "location")
            {
                s.add(fact(&p, "calibrated", &[id]));
            }
            if e.attribute("activated") == Some(&Value::Bool(true))
                && kinds.is_a(&e.kind, "machine")
            {
                s.add(fact(&p, "activated", &[id]));
            }
            if !kinds.is_a(&e.kind, "location") {
                continue;
            }
            match e.attribute("accepts") {
                Some(Value::Text(t)) if t == "full" => s.add(fact(&p, "accepts-full", &[id])),
                Some(Value::Text(t)) if t == "empty" => s.add(fact(&p, "accepts-empty", &[id])),
                _ => {}
            }
            let on_robot = !world
                .relations(Some(ATTACHED), Some(id), Some(&robot_id))
                .is_empty();
            if on_robot {
                s.add(fact(&p, "on-robot", &[id]));
            }
            let near = match (
                &robot,
                number(e.attribute("approach-x")),
                number(e.attribute("approach-y")),
                number(e.attribute("approach-yaw")),
            ) {
                (Some(r), Some(x), Some(y), Some(yaw)) => {
                    let t = r.pose.translation.vector;
                    let ryaw = r.pose.rotation.euler_angles().2;
                    let dyaw = (ryaw - yaw + std::f64::consts::PI)
                        .rem_euclid(2.0 * std::f64::consts::PI)
                        - std::f64::consts::PI;
                    (t.x - x).hypot(t.y - y) <= ROBOT_AT_TOLERANCE.0
                        && dyaw.abs() <= ROBOT_AT_TOLERANCE.1
                }
                _ => false,
            };
            if on_robot || near {
                s.add(fact(&p, "robot-at", &[id]));
            }
            let here = world
                .find(&Query::kind("item").at(id))
                .map_err(|e| PlanError::World(e.to_string()))?;
            let mut load = 0.0;
            for item in here.iter().filter(|i| !held.contains(&i.id)) {
                s.add(fact(&p, "at", &[&item.id, id]));
                load += 1.0;
            }
            let limit = number(e.attribute("capacity")).unwrap_or_else(|| {
                if item_width.is_finite() {
                    (e.size.x.max(e.size.y) / (item_width + FINGER_ROOM) + 1e-9).floor()
                } else {
                    0.0
                }
            });
            let f = |name: &str| key(p.func(name).expect("vocabulary"), &[p.index[id]]);
            s.set(f("load"), load);
            s.set(f("load-limit"), limit);
        }
        p.init = s;
        Ok(p)
    }

    /// The index of object `id`.
    pub(crate) fn object(&self, id: &str) -> Option<u16> {
        self.index.get(id).copied()
    }

    /// Indices of the objects of `kind` or below.
    pub(crate) fn members(&self, kind: &str) -> &[u16] {
        self.members.get(kind).map_or(&[], |v| v.as_slice())
    }

    pub(crate) fn pred(&self, name: &str) -> Option<usize> {
        self.predicates.iter().position(|p| p == name)
    }

    pub(crate) fn func(&self, name: &str) -> Option<usize> {
        self.functions.iter().position(|f| f == name)
    }

    /// The facts of `state` in PDDL syntax, e.g. `(at BOX-1 SHELF-2)`, and the fluents,
    /// e.g. `(= (load SHELF-2) 1)`.
    pub fn describe(&self, state: &State) -> Vec<String> {
        let args = |a: &[u16]| {
            a.iter()
                .map(|i| format!(" {}", self.objects[*i as usize].id))
                .collect::<String>()
        };
        let mut out: Vec<String> = state
            .facts
            .iter()
            .map(|k| {
                let (sym, a) = unkey(*k);
                format!("({}{})", self.predicates[sym], args(&a))
            })
            .collect();
        out.extend(state.nums.iter().map(|(k, v)| {
            let (sym, a) = unkey(*k);
            format!(
                "(= ({}{}) {})",
                self.functions[sym],
                args(&a),
                f64::from_bits(*v)
            )
        }));
        out
    }
}
