//! Every transition of the teaching state machine, and the choice of the entity a
//! forearm ray points at.

use skillhost_robot::{Point, Vector};
use skillhost_teach::fsm::{Outcome, State};
use skillhost_teach::{
    Candidate, Choice, Gesture, PointingSettings, Ray, Recognised, Slot, Teaching, choose,
};

fn slots(n: usize) -> Vec<Slot> {
    (0..n)
        .map(|k| Slot {
            step: (k + 1).to_string(),
            skill: "pick-up".into(),
            parameter: "object".into(),
            kind: "box".into(),
        })
        .collect()
}

fn g(gesture: Gesture) -> Recognised {
    Recognised {
        gesture,
        person: 7,
        t: 0.0,
        ray: (gesture == Gesture::Point).then_some(Ray {
            origin: Point::origin(),
            direction: Vector::x(),
        }),
    }
}

/// Feeds `gesture`; a pointing chooses `pick` (or is ambiguous when `None`).
fn feed(t: &mut Teaching, gesture: Gesture, pick: Option<&str>) -> Vec<Outcome> {
    t.on(&g(gesture), |_, _| match pick {
        Some(id) => Choice::Chosen {
            id: id.into(),
            distance: 0.01,
        },
        None => Choice::Ambiguous {
            contenders: vec![("BOX-1".into(), 0.02), ("BOX-2".into(), 0.03)],
        },
    })
}

#[test]
fn attention_chooses_the_instructor_and_nothing_else_starts_a_teaching() {
    let mut t = Teaching::new(slots(2));
    for gesture in [
        Gesture::Point,
        Gesture::Follow,
        Gesture::Stop,
        Gesture::Abort,
    ] {
        assert_eq!(
            feed(&mut t, gesture, Some("BOX-1")),
            [Outcome::Ignored { gesture }]
        );
        assert_eq!(t.state(), State::AwaitingInstructor);
    }
    assert_eq!(
        feed(&mut t, Gesture::Attention, None),
        [Outcome::InstructorChosen { person: 7 }]
    );
    assert_eq!(t.state(), State::Expecting(0));
    assert_eq!(t.next_index(), Some(0));
}

#[test]
fn pointings_teach_the_slots_in_order_and_abort_after_the_last_saves() {
    let mut t = Teaching::new(slots(2));
    feed(&mut t, Gesture::Attention, None);
    assert_eq!(
        feed(&mut t, Gesture::Point, Some("BOX-1")),
        [Outcome::Taught {
            slot: 0,
            entity: "BOX-1".into()
        }]
    );
    assert_eq!(t.state(), State::Pointed(0));
    assert_eq!(t.next_index(), Some(1));
    feed(&mut t, Gesture::Point, Some("BOX-2"));
    assert_eq!(t.state(), State::Pointed(1));
    assert_eq!(t.next_slot(), None);
    // Attention means nothing now; another pointing has no slot left.
    assert!(matches!(
        feed(&mut t, Gesture::Attention, None)[..],
        [Outcome::Ignored { .. }]
    ));
    assert!(matches!(
        &feed(&mut t, Gesture::Point, Some("BOX-3"))[..],
        [Outcome::Rejected { slot: 2, why }] if why.contains("abort saves")
    ));
    assert_eq!(t.state(), State::Expecting(2));
    assert_eq!(
        feed(&mut t, Gesture::Abort, None),
        [Outcome::Saved {
            values: vec!["BOX-1".into(), "BOX-2".into()]
        }]
    );
    assert!(t.ended());
    // Ended: nothing changes it.
    for gesture in Gesture::ALL {
        assert_eq!(
            feed(&mut t, gesture, Some("X")),
            [Outcome::Ignored { gesture }]
        );
    }
    assert_eq!(t.state(), State::Saved);
}

#[test]
fn abort_right_after_the_last_pointing_saves() {
    let mut t = Teaching::new(slots(1));
    feed(&mut t, Gesture::Attention, None);
    feed(&mut t, Gesture::Point, Some("BOX-4"));
    assert_eq!(
        feed(&mut t, Gesture::Abort, None),
        [Outcome::Saved {
            values: vec!["BOX-4".into()]
        }]
    );
}

#[test]
fn a_stop_right_after_a_pointing_takes_it_back() {
    let mut t = Teaching::new(slots(2));
    feed(&mut t, Gesture::Attention, None);
    feed(&mut t, Gesture::Point, Some("BOX-2"));
    assert_eq!(
        feed(&mut t, Gesture::Stop, None),
        [Outcome::Redo {
            slot: 0,
            was: "BOX-2".into()
        }]
    );
    assert_eq!(
        (t.state(), t.values()),
        (State::Expecting(0), &[None, None][..])
    );
    // A stop with nothing to take back means nothing.
    assert_eq!(
        feed(&mut t, Gesture::Stop, None),
        [Outcome::Ignored {
            gesture: Gesture::Stop
        }]
    );
    feed(&mut t, Gesture::Point, Some("BOX-1"));
    assert_eq!(t.values()[0].as_deref(), Some("BOX-1"));
}

#[test]
fn follow_me_runs_until_a_stop_and_a_pointing_or_abort_ends_it_too() {
    let mut t = Teaching::new(slots(2));
    feed(&mut t, Gesture::Attention, None);
    assert_eq!(
        feed(&mut t, Gesture::Follow, None),
        [Outcome::FollowStarted]
    );
    assert_eq!((t.state(), t.following()), (State::Following(0), true));
    for gesture in [Gesture::Follow, Gesture::Attention] {
        assert_eq!(feed(&mut t, gesture, None), [Outcome::Ignored { gesture }]);
    }
    assert_eq!(feed(&mut t, Gesture::Stop, None), [Outcome::FollowStopped]);
    assert_eq!(t.state(), State::Expecting(0));
    // Pointing while following: the robot stops, the pointing teaches.
    feed(&mut t, Gesture::Follow, None);
    assert_eq!(
        feed(&mut t, Gesture::Point, Some("SHELF-2")),
        [
            Outcome::FollowStopped,
            Outcome::Taught {
                slot: 0,
                entity: "SHELF-2".into()
            }
        ]
    );
    // Follow right after a pointing: the next slot is next, and a stop now ends the
    // following (it does not take the pointing back).
    feed(&mut t, Gesture::Follow, None);
    assert_eq!(t.state(), State::Following(1));
    feed(&mut t, Gesture::Stop, None);
    assert_eq!(t.state(), State::Expecting(1));
    assert_eq!(t.values()[0].as_deref(), Some("SHELF-2"));
    // Abort while following, before the last slot: stops and cancels.
    feed(&mut t, Gesture::Follow, None);
    assert_eq!(
        feed(&mut t, Gesture::Abort, None),
        [Outcome::FollowStopped, Outcome::Cancelled { taught: 1 }]
    );
    assert_eq!(t.state(), State::Cancelled);
}

#[test]
fn an_ambiguous_pointing_teaches_nothing_and_says_which_were_close() {
    let mut t = Teaching::new(slots(1));
    feed(&mut t, Gesture::Attention, None);
    let out = feed(&mut t, Gesture::Point, None);
    assert!(
        matches!(&out[..], [Outcome::Rejected { slot: 0, why }] if why.contains("ambiguous") && why.contains("BOX-1") && why.contains("BOX-2")),
        "{out:?}"
    );
    assert_eq!(t.state(), State::Expecting(0));
    // Abort before the last slot cancels.
    assert_eq!(
        feed(&mut t, Gesture::Abort, None),
        [Outcome::Cancelled { taught: 0 }]
    );
}

/// Three boxes 0.2 m apart, 2 m ahead of a hand at the origin.
fn row() -> Vec<Candidate> {
    (0..3)
        .map(|k| Candidate {
            id: format!("BOX-{}", k + 1),
            position: Point::new(2.0, -0.2 + 0.2 * k as f64, 0.0),
        })
        .collect()
}

fn ray_to(p: Point) -> Ray {
    Ray {
        origin: Point::origin(),
        direction: (p - Point::origin()).normalize(),
    }
}

#[test]
fn the_pointing_chooses_the_box_nearest_the_ray_among_neighbours_a_fifth_of_a_metre_apart() {
    let s = PointingSettings::default();
    // Aimed 3 cm off the middle box (about 1°): the middle one.
    for (aim, want) in [(-0.17, "BOX-1"), (0.03, "BOX-2"), (0.18, "BOX-3")] {
        match choose(&ray_to(Point::new(2.0, aim, 0.0)), &row(), &s) {
            Choice::Chosen { id, distance } => {
                assert_eq!(id, want);
                assert!(distance < 0.05, "{distance}");
            }
            other => panic!("aimed at {aim}: {other:?}"),
        }
    }
    // Half way between two: ambiguous, both named.
    match choose(&ray_to(Point::new(2.0, 0.1, 0.0)), &row(), &s) {
        Choice::Ambiguous { contenders } => {
            let ids: Vec<&str> = contenders.iter().map(|(i, _)| i.as_str()).collect();
            assert_eq!(ids, ["BOX-2", "BOX-3"]);
        }
        other => panic!("{other:?}"),
    }
    // Far off the row, and behind the hand: nothing.
    assert!(matches!(
        choose(&ray_to(Point::new(2.0, 1.5, 0.0)), &row(), &s),
        Choice::Nothing { nearest: Some(_) }
    ));
    assert_eq!(
        choose(&ray_to(Point::new(-2.0, 0.0, 0.0)), &row(), &s),
        Choice::Nothing { nearest: None }
    );
}
