//! PDDL problem generators that share no code with skillhost's world model or its PDDL
//! writer: classic benchmark shapes (blocksworld, typed logistics, a zenotravel-like
//! numeric domain, briefcase with conditional effects) and the published logistics
//! domain written out as a PDDL file. Seeded, so a size and a seed give one problem.

#![allow(dead_code, reason = "each test binary uses some of them")]

/// A small deterministic generator (xorshift64*): no dependency, same numbers everywhere.
pub struct Rng(u64);

impl Rng {
    /// Seeded; a zero seed is moved off zero.
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    /// A number in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 33) % n as u64) as usize
    }

    /// `items` in a random order.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            items.swap(i, self.below(i + 1));
        }
    }
}

/// A generated task: (domain, problem).
pub type Generated = (String, String);

/// Random towers of `blocks` blocks.
fn towers(rng: &mut Rng, blocks: usize) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..blocks).collect();
    rng.shuffle(&mut order);
    let mut out: Vec<Vec<usize>> = Vec::new();
    for b in order {
        match out.len() {
            0 => out.push(vec![b]),
            n => match rng.below(n + 1) {
                k if k == n => out.push(vec![b]),
                k => out[k].push(b),
            },
        }
    }
    out
}

fn tower_facts(t: &[Vec<usize>]) -> Vec<String> {
    let mut f = Vec::new();
    for tower in t {
        f.push(format!("(ontable b{})", tower[0]));
        for w in tower.windows(2) {
            f.push(format!("(on b{} b{})", w[1], w[0]));
        }
        f.push(format!("(clear b{})", tower[tower.len() - 1]));
    }
    f
}

/// Typed four-operator blocksworld.
pub fn blocksworld(blocks: usize, seed: u64) -> Generated {
    let mut rng = Rng::new(seed);
    let domain = "(define (domain blocksworld) (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x ?y - block) (ontable ?x - block) (clear ?x - block) (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x - block)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))"
        .to_string();
    let init = towers(&mut rng, blocks);
    let goal = towers(&mut rng, blocks);
    let objects: Vec<String> = (0..blocks).map(|b| format!("b{b}")).collect();
    let goal_facts: Vec<String> = tower_facts(&goal)
        .into_iter()
        .filter(|f| f.starts_with("(on "))
        .collect();
    let problem = format!(
        "(define (problem bw-{blocks}-{seed}) (:domain blocksworld)
  (:objects {} - block)
  (:init (handempty) {})
  (:goal (and {})))",
        objects.join(" "),
        tower_facts(&init).join(" "),
        if goal_facts.is_empty() {
            "(handempty)".to_string()
        } else {
            goal_facts.join(" ")
        }
    );
    (domain, problem)
}

/// Typed logistics (IPC-2000 shape: types used as parents before their declaration).
pub fn logistics(cities: usize, packages: usize, seed: u64) -> Generated {
    let mut rng = Rng::new(seed);
    let domain = "(define (domain logistics) (:requirements :strips :typing)
  (:types truck airplane - vehicle package vehicle - physobj airport location - place
          city place physobj - object)
  (:predicates (in-city ?loc - place ?city - city) (at ?obj - physobj ?loc - place)
               (in ?pkg - package ?veh - vehicle))
  (:action load-truck :parameters (?pkg - package ?truck - truck ?loc - place)
    :precondition (and (at ?truck ?loc) (at ?pkg ?loc))
    :effect (and (not (at ?pkg ?loc)) (in ?pkg ?truck)))
  (:action load-airplane :parameters (?pkg - package ?airplane - airplane ?loc - place)
    :precondition (and (at ?pkg ?loc) (at ?airplane ?loc))
    :effect (and (not (at ?pkg ?loc)) (in ?pkg ?airplane)))
  (:action unload-truck :parameters (?pkg - package ?truck - truck ?loc - place)
    :precondition (and (at ?truck ?loc) (in ?pkg ?truck))
    :effect (and (not (in ?pkg ?truck)) (at ?pkg ?loc)))
  (:action unload-airplane :parameters (?pkg - package ?airplane - airplane ?loc - place)
    :precondition (and (in ?pkg ?airplane) (at ?airplane ?loc))
    :effect (and (not (in ?pkg ?airplane)) (at ?pkg ?loc)))
  (:action drive-truck :parameters (?truck - truck ?from ?to - place ?city - city)
    :precondition (and (at ?truck ?from) (in-city ?from ?city) (in-city ?to ?city))
    :effect (and (not (at ?truck ?from)) (at ?truck ?to)))
  (:action fly-airplane :parameters (?airplane - airplane ?from ?to - airport)
    :precondition (at ?airplane ?from)
    :effect (and (not (at ?airplane ?from)) (at ?airplane ?to))))"
        .to_string();
    let mut objects = Vec::new();
    let mut init = Vec::new();
    for c in 0..cities {
        objects.push(format!(
            "city{c} - city apt{c} - airport loc{c} - location truck{c} - truck"
        ));
        init.push(format!(
            "(in-city apt{c} city{c}) (in-city loc{c} city{c}) (at truck{c} loc{c})"
        ));
    }
    objects.push("plane0 - airplane".into());
    init.push("(at plane0 apt0)".into());
    let place = |rng: &mut Rng| {
        let c = rng.below(cities);
        if rng.below(2) == 0 {
            format!("apt{c}")
        } else {
            format!("loc{c}")
        }
    };
    let mut goal = Vec::new();
    for p in 0..packages {
        objects.push(format!("pkg{p} - package"));
        init.push(format!("(at pkg{p} {})", place(&mut rng)));
        goal.push(format!("(at pkg{p} {})", place(&mut rng)));
    }
    let problem = format!(
        "(define (problem log-{cities}-{packages}-{seed}) (:domain logistics)
  (:objects {})
  (:init {})
  (:goal (and {})))",
        objects.join(" "),
        init.join(" "),
        goal.join(" ")
    );
    (domain, problem)
}

/// Zenotravel-like numeric travel: aircraft with fuel tanks and a fuel-used total,
/// people boarding and leaving, refuelling; the metric weighs actions and fuel.
pub fn zenotravel(cities: usize, planes: usize, people: usize, seed: u64) -> Generated {
    let mut rng = Rng::new(seed);
    let domain = "(define (domain zenotravel) (:requirements :typing :fluents)
  (:types aircraft person city)
  (:predicates (at ?x - (either person aircraft) ?c - city) (in ?p - person ?a - aircraft))
  (:functions (fuel ?a - aircraft) (distance ?c1 ?c2 - city) (burn ?a - aircraft)
              (capacity ?a - aircraft) (total-fuel-used) (onboard ?a - aircraft) (seats ?a - aircraft))
  (:action board :parameters (?p - person ?a - aircraft ?c - city)
    :precondition (and (at ?p ?c) (at ?a ?c) (< (onboard ?a) (seats ?a)))
    :effect (and (not (at ?p ?c)) (in ?p ?a) (increase (onboard ?a) 1)))
  (:action debark :parameters (?p - person ?a - aircraft ?c - city)
    :precondition (and (in ?p ?a) (at ?a ?c))
    :effect (and (not (in ?p ?a)) (at ?p ?c) (decrease (onboard ?a) 1)))
  (:action fly :parameters (?a - aircraft ?c1 ?c2 - city)
    :precondition (and (at ?a ?c1) (>= (fuel ?a) (* (distance ?c1 ?c2) (burn ?a))))
    :effect (and (not (at ?a ?c1)) (at ?a ?c2)
                 (increase (total-fuel-used) (* (distance ?c1 ?c2) (burn ?a)))
                 (decrease (fuel ?a) (* (distance ?c1 ?c2) (burn ?a)))))
  (:action refuel :parameters (?a - aircraft ?c - city)
    :precondition (and (< (fuel ?a) (capacity ?a)) (at ?a ?c))
    :effect (assign (fuel ?a) (capacity ?a))))"
        .to_string();
    let mut objects = Vec::new();
    let mut init = vec!["(= (total-fuel-used) 0)".to_string()];
    for c in 0..cities {
        objects.push(format!("c{c} - city"));
        for d in 0..cities {
            let dist = if c == d {
                0
            } else {
                100 + 50 * ((c * 7 + d * 3 + seed as usize) % 7)
            };
            init.push(format!("(= (distance c{c} c{d}) {dist})"));
        }
    }
    for a in 0..planes {
        objects.push(format!("plane{a} - aircraft"));
        let cap = 2000 + 500 * rng.below(4);
        init.push(format!(
            "(at plane{a} c{}) (= (capacity plane{a}) {cap}) (= (fuel plane{a}) {}) (= (burn plane{a}) {}) (= (onboard plane{a}) 0) (= (seats plane{a}) {})",
            rng.below(cities),
            cap / 2,
            1 + rng.below(3),
            2 + rng.below(3)
        ));
    }
    let mut goal = Vec::new();
    for p in 0..people {
        objects.push(format!("person{p} - person"));
        init.push(format!("(at person{p} c{})", rng.below(cities)));
        goal.push(format!("(at person{p} c{})", rng.below(cities)));
    }
    let problem = format!(
        "(define (problem zeno-{cities}-{planes}-{people}-{seed}) (:domain zenotravel)
  (:objects {})
  (:init {})
  (:goal (and {}))
  (:metric minimize (+ (* 4 (total-time)) (* 1 (total-fuel-used)))))",
        objects.join(" "),
        init.join(" "),
        goal.join(" ")
    );
    (domain, problem)
}

/// Briefcase (ADL): moving the briefcase moves everything in it (`forall`/`when`).
pub fn briefcase(places: usize, objects: usize, seed: u64) -> Generated {
    let mut rng = Rng::new(seed);
    let domain = "(define (domain briefcase) (:requirements :typing :equality :conditional-effects :negative-preconditions)
  (:types place portable)
  (:predicates (at-b ?l - place) (at ?o - portable ?l - place) (in ?o - portable))
  (:action move :parameters (?from ?to - place)
    :precondition (and (at-b ?from) (not (= ?from ?to)))
    :effect (and (at-b ?to) (not (at-b ?from))
                 (forall (?o - portable) (when (in ?o) (and (at ?o ?to) (not (at ?o ?from)))))))
  (:action put-in :parameters (?o - portable ?l - place)
    :precondition (and (at ?o ?l) (at-b ?l) (not (in ?o)))
    :effect (in ?o))
  (:action take-out :parameters (?o - portable)
    :precondition (in ?o)
    :effect (not (in ?o))))"
        .to_string();
    let mut objs = Vec::new();
    let mut init = vec![format!("(at-b p{})", rng.below(places))];
    let mut goal = Vec::new();
    for p in 0..places {
        objs.push(format!("p{p} - place"));
    }
    for o in 0..objects {
        objs.push(format!("o{o} - portable"));
        init.push(format!("(at o{o} p{})", rng.below(places)));
        goal.push(format!("(at o{o} p{})", rng.below(places)));
    }
    goal.push("(forall (?o - portable) (not (in ?o)))".into());
    let problem = format!(
        "(define (problem bc-{places}-{objects}-{seed}) (:domain briefcase)
  (:requirements :universal-preconditions)
  (:objects {})
  (:init {})
  (:goal (and {})))",
        objs.join(" "),
        init.join(" "),
        goal.join(" ")
    );
    (domain, problem)
}

/// The published logistics domain as a PDDL file: a mobile robot carries boxes between
/// shelves, workstations and feeders, with load limits, conditional costs (cheaper on
/// its own rack) and the sorting goal as a `forall`. Written from the thesis listing,
/// its typos fixed; sizes are (boxes, shelves, workstations, feeders).
pub fn published(
    boxes: usize,
    shelves: usize,
    workstations: usize,
    feeders: usize,
    seed: u64,
) -> Generated {
    let mut rng = Rng::new(seed);
    let domain = "(define (domain kanban-logistics)
  (:requirements :typing :equality :negative-preconditions :disjunctive-preconditions
                 :conditional-effects :numeric-fluents :universal-preconditions :existential-preconditions)
  (:types box loc robot - object feeder - loc)
  (:predicates (at ?b - box ?l - loc) (robot-at ?r - robot ?l - loc) (holding ?r - robot ?b - box)
               (free ?r - robot) (empty ?b - box) (full-shelf ?l - loc) (empty-shelf ?l - loc)
               (rack ?l - loc))
  (:functions (loadlimit ?l - loc) (currentload ?l - loc) (total-cost))
  (:action drive :parameters (?r - robot ?from ?to - loc)
    :precondition (and (robot-at ?r ?from) (not (= ?from ?to)) (not (rack ?to)))
    :effect (and (not (robot-at ?r ?from)) (robot-at ?r ?to) (increase (total-cost) 10)))
  (:action pick :parameters (?r - robot ?b - box ?l - loc)
    :precondition (and (free ?r) (at ?b ?l) (or (robot-at ?r ?l) (rack ?l)))
    :effect (and (not (free ?r)) (holding ?r ?b) (not (at ?b ?l)) (decrease (currentload ?l) 1)
                 (when (rack ?l) (increase (total-cost) 1))
                 (when (not (rack ?l)) (increase (total-cost) 2))))
  (:action place :parameters (?r - robot ?b - box ?l - loc)
    :precondition (and (holding ?r ?b) (or (robot-at ?r ?l) (rack ?l))
                       (< (currentload ?l) (loadlimit ?l))
                       (or (rack ?l) (and (full-shelf ?l) (not (empty ?b))) (and (empty-shelf ?l) (empty ?b))
                           (and (not (full-shelf ?l)) (not (empty-shelf ?l)))))
    :effect (and (free ?r) (not (holding ?r ?b)) (at ?b ?l) (increase (currentload ?l) 1)
                 (when (rack ?l) (increase (total-cost) 1))
                 (when (not (rack ?l)) (increase (total-cost) 2))))
  (:action unload :parameters (?r - robot ?b - box ?f - feeder)
    :precondition (and (holding ?r ?b) (robot-at ?r ?f) (not (empty ?b)))
    :effect (and (empty ?b) (increase (total-cost) 2))))"
        .to_string();
    let mut objects = vec!["robot1 - robot".to_string(), "rack1 - loc".to_string()];
    let mut init =
        vec!["(free robot1) (rack rack1) (= (loadlimit rack1) 2) (= (total-cost) 0)".to_string()];
    let mut places = Vec::new();
    for s in 0..shelves {
        objects.push(format!("shelf{s} - loc"));
        let kind = if s % 2 == 0 {
            "empty-shelf"
        } else {
            "full-shelf"
        };
        init.push(format!("({kind} shelf{s})"));
        places.push(format!("shelf{s}"));
    }
    for w in 0..workstations {
        objects.push(format!("ws{w} - loc"));
        places.push(format!("ws{w}"));
    }
    for f in 0..feeders {
        objects.push(format!("feeder{f} - feeder"));
    }
    init.push(format!("(robot-at robot1 {})", places[0]));
    // Room enough on the shelves for every box of a kind (the problems are solvable);
    // a workstation holds what it has.
    let mut load = vec![0usize; places.len()];
    for b in 0..boxes {
        objects.push(format!("box{b} - box"));
        let l = rng.below(places.len());
        load[l] += 1;
        init.push(format!("(at box{b} {})", places[l]));
        if rng.below(2) == 0 {
            init.push(format!("(empty box{b})"));
        }
    }
    for (p, n) in places.iter().zip(&load) {
        let limit = if p.starts_with("shelf") { boxes } else { *n };
        init.push(format!(
            "(= (loadlimit {p}) {limit}) (= (currentload {p}) {n})"
        ));
    }
    init.push("(= (currentload rack1) 0)".into());
    for f in 0..feeders {
        init.push(format!(
            "(= (loadlimit feeder{f}) 0) (= (currentload feeder{f}) 0)"
        ));
    }
    let problem = format!(
        "(define (problem sort-{boxes}-{shelves}-{workstations}-{feeders}-{seed}) (:domain kanban-logistics)
  (:objects {})
  (:init {})
  (:goal (and (free robot1)
              (forall (?b - box) (and (imply (empty ?b) (exists (?l - loc) (and (empty-shelf ?l) (at ?b ?l))))
                                      (imply (not (empty ?b)) (exists (?l - loc) (and (full-shelf ?l) (at ?b ?l))))))))
  (:metric minimize (total-cost)))",
        objects.join(" "),
        init.join(" ")
    );
    (domain, problem)
}
