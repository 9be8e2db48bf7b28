//! The planning problem from the world model, by the rules of docs/planning.md.

use crate::error::PlanError;
use crate::state::MAX_ARITY;
use crate::state::MAX_SYMBOLS;
use crate::state::{Key, State, key, unkey};
use crate::types::Types;
use skillhost_contract as contract;
use skillhost_domain::Vocabulary;
use skillhost_world::{ATTACHED, Entity, HOLDING, Query, Value, View};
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

/// A predicate's or function's name and argument types.
pub type Symbol = (String, Vec<String>);

/// Objects, the types they belong to, and the initial state.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The objects (for a world problem: every entity except robots, in id order).
    /// Shared: the goal agenda clones problems by the thousand.
    pub objects: std::sync::Arc<Vec<Object>>,
    /// The initial state.
    pub init: State,
    /// The type hierarchy.
    pub types: Types,
    /// The predicates: name and parameter types; a fact's symbol is its index here.
    pub predicates: Vec<Symbol>,
    /// The numeric fluents: name and parameter types; a fluent's symbol is its index here.
    pub functions: Vec<Symbol>,
    index: std::sync::Arc<HashMap<String, u16>>,
    /// The objects of each type (incl. its sub-types).
    members: HashMap<String, Vec<u16>>,
}

fn number(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Number(x) => Some(*x),
        Value::Int(i) => Some(*i as f64),
        _ => None,
    }
}

/// How far the robot's base is from `location`'s approach pose: (distance [m], |yaw
/// difference| [rad]); `None` if the location has no approach pose. Within
/// [`ROBOT_AT_TOLERANCE`] the robot is at the location.
pub fn approach_offset(robot: &Entity, location: &Entity) -> Option<(f64, f64)> {
    let x = number(location.attribute(contract::APPROACH_X))?;
    let y = number(location.attribute(contract::APPROACH_Y))?;
    let yaw = number(location.attribute(contract::APPROACH_YAW))?;
    let t = robot.pose.translation.vector;
    let ryaw = robot.pose.rotation.euler_angles().2;
    let dyaw = (ryaw - yaw + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
        - std::f64::consts::PI;
    Some(((t.x - x).hypot(t.y - y), dyaw.abs()))
}

impl Problem {
    /// A problem over `objects` with these predicates and functions (name, argument
    /// types) and an empty initial state.
    pub fn new(
        types: Types,
        predicates: Vec<Symbol>,
        functions: Vec<Symbol>,
        objects: Vec<Object>,
    ) -> Result<Problem, PlanError> {
        if objects.len() >= 0xffff {
            return Err(PlanError::World(format!(
                "{} objects; the planner handles fewer than 65535",
                objects.len()
            )));
        }
        if let Some((name, args)) = predicates
            .iter()
            .chain(&functions)
            .find(|(_, args)| args.len() > MAX_ARITY)
        {
            return Err(PlanError::World(format!(
                "`{name}` has {} arguments; the planner handles at most {MAX_ARITY}",
                args.len()
            )));
        }
        if predicates.len().max(functions.len()) >= MAX_SYMBOLS {
            return Err(PlanError::World("too many predicates or functions".into()));
        }
        let mut index = HashMap::new();
        for (i, o) in objects.iter().enumerate() {
            if index.insert(o.id.clone(), i as u16).is_some() {
                return Err(PlanError::World(format!(
                    "object `{}` is declared twice",
                    o.id
                )));
            }
            if !types.contains(&o.kind) {
                return Err(PlanError::World(format!(
                    "object `{}`: unknown type `{}`",
                    o.id, o.kind
                )));
            }
        }
        let members: HashMap<String, Vec<u16>> = types
            .all()
            .map(|k| {
                let of: Vec<u16> = objects
                    .iter()
                    .enumerate()
                    .filter(|(_, o)| types.is_a(&o.kind, k))
                    .map(|(i, _)| i as u16)
                    .collect();
                (k.to_string(), of)
            })
            .collect();
        Ok(Problem {
            members,
            objects: std::sync::Arc::new(objects),
            init: State::default(),
            types,
            predicates,
            functions,
            index: std::sync::Arc::new(index),
        })
    }

    /// The problem the world model describes now.
    pub fn from_world(world: &dyn View) -> Result<Problem, PlanError> {
        let vocab = Vocabulary::default();
        let sig = |(n, s): (&str, &skillhost_domain::Signature)| (n.to_string(), s.params.clone());
        let predicates: Vec<Symbol> = vocab.predicates().map(sig).collect();
        let functions: Vec<Symbol> = vocab.functions().map(sig).collect();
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
        let mut p = Problem::new(Types::from_kinds(&kinds), predicates, functions, objects)?;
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
            if let Some(Value::Bool(false)) = e.attribute(contract::FULL) {
                s.add(fact(&p, "empty", &[id]));
            }
            if e.attribute(contract::CALIBRATED) == Some(&Value::Bool(true))
                && kinds.is_a(&e.kind, "location")
            {
                s.add(fact(&p, "calibrated", &[id]));
            }
            if e.attribute(contract::ACTIVATED) == Some(&Value::Bool(true))
                && kinds.is_a(&e.kind, "machine")
            {
                s.add(fact(&p, "activated", &[id]));
            }
            if !kinds.is_a(&e.kind, "location") {
                continue;
            }
            match e.attribute(contract::ACCEPTS) {
                Some(Value::Text(t)) if t == contract::ACCEPTS_FULL => {
                    s.add(fact(&p, "accepts-full", &[id]))
                }
                Some(Value::Text(t)) if t == "empty" => s.add(fact(&p, "accepts-empty", &[id])),
                _ => {}
            }
            let on_robot = !world
                .relations(Some(ATTACHED), Some(id), Some(&robot_id))
                .is_empty();
            if on_robot {
                s.add(fact(&p, "on-robot", &[id]));
            }
            let near = robot
                .as_ref()
                .and_then(|r| approach_offset(r, e))
                .is_some_and(|(d, dyaw)| d <= ROBOT_AT_TOLERANCE.0 && dyaw <= ROBOT_AT_TOLERANCE.1);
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
            let limit = number(e.attribute(contract::CAPACITY)).unwrap_or_else(|| {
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

    /// This problem with `(grasping)` as the gripper reports it (the world model has no
    /// such fact: it is sensed, for hold conditions).
    pub fn with_grasping(mut self, grasping: bool) -> Problem {
        let k = key(self.pred("grasping").expect("vocabulary"), &[]);
        if grasping {
            self.init.add(k);
        } else {
            self.init.delete(k);
        }
        self
    }

    /// The index of object `id`.
    pub fn object(&self, id: &str) -> Option<u16> {
        self.index.get(id).copied()
    }

    /// Registers union types (`(either a b)`), so that their objects can be listed.
    pub fn add_unions(&mut self, unions: &[String]) {
        for u in unions {
            let of: Vec<u16> = self
                .objects
                .iter()
                .enumerate()
                .filter(|(_, o)| self.types.is_a(&o.kind, u))
                .map(|(i, _)| i as u16)
                .collect();
            self.members.insert(u.clone(), of);
        }
    }

    /// Indices of the objects of `kind` or below.
    pub fn members(&self, kind: &str) -> &[u16] {
        self.members.get(kind).map_or(&[], |v| v.as_slice())
    }

    /// Keeps among the members of every type only the objects `keep` accepts: actions
    /// and quantifiers then range over those (the goal agenda's projections).
    pub fn restrict(&mut self, keep: impl Fn(u16) -> bool) {
        for v in self.members.values_mut() {
            v.retain(|o| keep(*o));
        }
    }

    /// The arguments of every `(pred ...)` fact that holds in `state`.
    pub fn facts_of(&self, state: &State, pred: &str) -> Vec<Vec<u16>> {
        let Some(sym) = self.pred(pred) else {
            return Vec::new();
        };
        state
            .facts
            .iter()
            .map(|k| crate::state::unkey(*k))
            .filter(|(s, _)| *s == sym)
            .map(|(_, args)| args)
            .collect()
    }

    /// The objects `(at o location)` holds for in `state`.
    pub fn items_at(&self, state: &State, location: u16) -> Vec<u16> {
        let Some(at) = self.pred("at") else {
            return Vec::new();
        };
        state
            .facts
            .iter()
            .map(|k| crate::state::unkey(*k))
            .filter(|(sym, args)| *sym == at && args.get(1) == Some(&location))
            .map(|(_, args)| args[0])
            .collect()
    }

    /// The symbol of predicate `name`.
    pub fn pred(&self, name: &str) -> Option<usize> {
        self.predicates.iter().position(|(p, _)| p == name)
    }

    /// The symbol of fluent `name`.
    pub fn func(&self, name: &str) -> Option<usize> {
        self.functions.iter().position(|(f, _)| f == name)
    }

    /// The argument types of predicate (`!function`) or function `name`.
    pub fn signature(&self, name: &str, function: bool) -> Option<&[String]> {
        let table = if function {
            &self.functions
        } else {
            &self.predicates
        };
        table
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, a)| a.as_slice())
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
                format!("({}{})", self.predicates[sym].0, args(&a))
            })
            .collect();
        out.extend(state.nums.iter().map(|(k, v)| {
            let (sym, a) = unkey(*k);
            format!(
                "(= ({}{}) {})",
                self.functions[sym].0,
                args(&a),
                f64::from_bits(*v)
            )
        }));
        out
    }
}
