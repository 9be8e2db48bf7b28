//! The recogniser at the published thresholds and just past them, on hand-made
//! skeleton frames of a person at the origin facing +y (right is +x).

use skillhost_robot::skeleton::{Frame, Joint, JointSample};
use skillhost_robot::{Point, Vector};
use skillhost_teach::{Gesture, Recogniser};

const SHOULDER: f64 = 1.42;

/// The shoulder midpoint.
fn s() -> Point {
    Point::new(0.0, 0.0, SHOULDER)
}

/// A standing person with both arms down, person `id`, at time `t`.
fn frame(id: u32, t: f64) -> Frame {
    let p = |x, y, z| JointSample {
        position: Point::new(x, y, z),
        confidence: 0.9,
    };
    let mut joints = [p(0.0, 0.0, 0.0); 11];
    let set = |j: &mut [JointSample; 11], joint: Joint, s: JointSample| j[joint.index()] = s;
    set(&mut joints, Joint::Head, p(0.0, 0.0, SHOULDER + 0.26));
    set(&mut joints, Joint::Neck, p(0.0, 0.0, SHOULDER + 0.08));
    set(&mut joints, Joint::Torso, p(0.0, 0.0, SHOULDER - 0.25));
    set(&mut joints, Joint::LeftShoulder, p(-0.19, 0.0, SHOULDER));
    set(&mut joints, Joint::RightShoulder, p(0.19, 0.0, SHOULDER));
    set(
        &mut joints,
        Joint::LeftElbow,
        p(-0.19, 0.03, SHOULDER - 0.3),
    );
    set(
        &mut joints,
        Joint::RightElbow,
        p(0.19, 0.03, SHOULDER - 0.3),
    );
    set(&mut joints, Joint::LeftHand, p(-0.19, 0.08, SHOULDER - 0.6));
    set(&mut joints, Joint::RightHand, p(0.19, 0.08, SHOULDER - 0.6));
    set(&mut joints, Joint::LeftHip, p(-0.1, 0.0, SHOULDER - 0.45));
    set(&mut joints, Joint::RightHip, p(0.1, 0.0, SHOULDER - 0.45));
    Frame {
        t,
        person: id,
        joints,
    }
}

fn with(mut f: Frame, joint: Joint, at: Point) -> Frame {
    f.joints[joint.index()].position = at;
    f
}

/// The right hand `h` above the shoulders (0.3 m out to the side).
fn hand_at_height(t: f64, h: f64) -> Frame {
    let f = frame(1, t);
    let f = with(f, Joint::RightElbow, Point::new(0.45, 0.05, SHOULDER - 0.1));
    with(f, Joint::RightHand, Point::new(0.45, 0.05, SHOULDER + h))
}

/// The right forearm `deg` from straight down, pointing forwards and down.
fn pointing(t: f64, deg: f64) -> Frame {
    let elbow = Point::new(0.3, 0.15, SHOULDER - 0.2);
    let a = deg.to_radians();
    let hand = elbow + Vector::new(0.0, a.sin(), -a.cos()) * 0.3;
    with(
        with(frame(1, t), Joint::RightElbow, elbow),
        Joint::RightHand,
        hand,
    )
}

fn holds(r: &Recogniser, f: &Frame, prev: Option<&Frame>, g: Gesture) -> bool {
    let c = r.conditions(f, prev.map(std::slice::from_ref).unwrap_or_default());
    c[Gesture::ALL.iter().position(|x| *x == g).unwrap()]
}

#[test]
fn attention_and_stop_split_at_fifteen_centimetres_above_the_shoulders() {
    let r = Recogniser::default();
    for (h, attention, stop) in [
        (-0.001, false, false),
        (0.0, true, false),
        (0.1499, true, false),
        (0.1501, false, true),
        (0.4, false, true),
    ] {
        let f = hand_at_height(0.0, h);
        assert_eq!(
            holds(&r, &f, None, Gesture::Attention),
            attention,
            "h = {h}"
        );
        assert_eq!(holds(&r, &f, None, Gesture::Stop), stop, "h = {h}");
    }
}

#[test]
fn follow_is_the_right_hand_within_ten_centimetres_of_the_sternum() {
    let r = Recogniser::default();
    let sternum = s() + Vector::y() * 0.12;
    for (off, want) in [(0.0, true), (0.099, true), (0.101, false)] {
        let f = with(
            frame(1, 0.0),
            Joint::RightHand,
            sternum + Vector::new(0.0, 0.0, -off),
        );
        assert_eq!(holds(&r, &f, None, Gesture::Follow), want, "offset {off}");
    }
}

#[test]
fn pointing_needs_thirty_five_degrees_from_down_and_a_still_arm() {
    let r = Recogniser::default();
    let dt = 1.0 / 30.0;
    for (deg, want) in [(34.0, false), (35.5, true), (80.0, true)] {
        let (a, b) = (pointing(0.0, deg), pointing(dt, deg));
        assert_eq!(holds(&r, &b, Some(&a), Gesture::Point), want, "{deg}°");
    }
    // A first frame has no speed: not still yet.
    assert!(!holds(&r, &pointing(0.0, 60.0), None, Gesture::Point));
    // The hand moving just under and just over 0.10 m/s.
    for (speed, want) in [(0.09, true), (0.11, false)] {
        let a = pointing(0.0, 60.0);
        let moved = a.at(Joint::RightHand) + Vector::x() * speed * dt;
        let b = with(pointing(dt, 60.0), Joint::RightHand, moved);
        assert_eq!(holds(&r, &b, Some(&a), Gesture::Point), want, "{speed} m/s");
    }
}

#[test]
fn a_joint_below_confidence_one_half_invalidates_the_gesture() {
    let r = Recogniser::default();
    for (c, want) in [(0.49, false), (0.5, true)] {
        let mut f = hand_at_height(0.0, 0.05);
        f.joints[Joint::RightHand.index()].confidence = c;
        assert_eq!(holds(&r, &f, None, Gesture::Attention), want, "{c}");
        // A shoulder below it invalidates every gesture.
        let mut g = hand_at_height(0.0, 0.05);
        g.joints[Joint::LeftShoulder.index()].confidence = c;
        assert_eq!(r.conditions(&g, &[]).iter().any(|x| *x), want, "{c}");
    }
}

#[test]
fn abort_is_both_hands_up_and_cancels_attention_and_stop() {
    let r = Recogniser::default();
    let f = with(
        hand_at_height(0.0, 0.3),
        Joint::LeftHand,
        Point::new(-0.45, 0.05, SHOULDER + 0.3),
    );
    let c = r.conditions(&f, &[]);
    assert_eq!(c, [false, false, true, false, false], "{c:?}");
}

/// Feeds `frames` at 30 Hz (their own times); the first recognised gesture and its
/// time.
fn first(r: &mut Recogniser, frames: impl Iterator<Item = Frame>) -> Option<(Gesture, f64)> {
    frames
        .filter_map(|f| r.update(&f).map(|g| (g.gesture, g.t)))
        .next()
}

/// A tiny deterministic noise in [-a, a].
fn jitter(k: usize, a: f64) -> f64 {
    (((k * 7919) % 101) as f64 / 50.0 - 1.0) * a
}

#[test]
fn a_gesture_held_one_second_through_noise_is_recognised_and_dropouts_cost_three_frames() {
    let dt = 1.0 / 30.0;
    // Attention held with 2 cm of noise on the hand (always within the band).
    let noisy = |k: usize| {
        let f = hand_at_height(k as f64 * dt, 0.07 + jitter(k, 0.02));
        let p = f.at(Joint::RightHand) + Vector::new(jitter(k + 3, 0.02), jitter(k + 5, 0.02), 0.0);
        with(f, Joint::RightHand, p)
    };
    let mut r = Recogniser::default();
    let (g, t) = first(&mut r, (0..200).map(noisy)).unwrap();
    assert_eq!(g, Gesture::Attention);
    assert!((t - 1.0).abs() < 0.5 * dt, "recognised at {t}");
    assert_eq!(r.instructor(), Some(1));
    // Three frames with the hand dropped below the shoulders: each takes back 2 Δt and
    // adds none, so the hold lasts 3 × 3 frames longer.
    let mut r = Recogniser::default();
    let dropped = |k: usize| {
        if [10, 20, 25].contains(&k) {
            hand_at_height(k as f64 * dt, -0.2)
        } else {
            noisy(k)
        }
    };
    let (_, t) = first(&mut r, (0..200).map(dropped)).unwrap();
    assert!((t - (1.0 + 9.0 * dt)).abs() < 0.5 * dt, "recognised at {t}");
}

#[test]
fn after_a_gesture_one_and_a_half_seconds_are_ignored() {
    let dt = 1.0 / 30.0;
    let mut r = Recogniser::default();
    let times: Vec<f64> = (0..200)
        .filter_map(|k| r.update(&hand_at_height(k as f64 * dt, 0.07)))
        .map(|g| g.t)
        .collect();
    assert!(times.len() >= 2, "{times:?}");
    // Counters reset at the first, nothing counts for 1.5 s, then a new 1 s hold
    // (of stop, attention, whatever: the hand is still up).
    assert!((times[1] - times[0] - 2.5).abs() < 1.5 * dt, "{times:?}");
    let mut r = Recogniser::default();
    let (_, t0) = first(
        &mut r,
        (0..200).map(|k| hand_at_height(k as f64 * dt, 0.07)),
    )
    .unwrap();
    assert!(r.quiet(t0 + 1.49) && !r.quiet(t0 + 1.51));
}

#[test]
fn only_attention_counts_before_an_instructor_and_only_the_instructor_after() {
    let dt = 1.0 / 30.0;
    let mut r = Recogniser::default();
    // Person 2 holds a stop: nothing, there is no instructor.
    let stop2 = |k: usize| {
        let mut f = hand_at_height(k as f64 * dt, 0.4);
        f.person = 2;
        f
    };
    assert_eq!(first(&mut r, (0..60).map(stop2)), None);
    // Person 1 asks for attention and is the instructor.
    let (g, _) = first(
        &mut r,
        (60..200).map(|k| hand_at_height(k as f64 * dt, 0.07)),
    )
    .unwrap();
    assert_eq!((g, r.instructor()), (Gesture::Attention, Some(1)));
    // Person 2's attention is ignored from now on.
    let attention2 = |k: usize| {
        let mut f = hand_at_height(k as f64 * dt, 0.07);
        f.person = 2;
        f
    };
    assert_eq!(first(&mut r, (200..400).map(attention2)), None);
    assert_eq!(r.instructor(), Some(1));
}

#[test]
fn a_recognised_pointing_carries_the_mean_forearm_ray() {
    let dt = 1.0 / 30.0;
    let mut r = Recogniser::default();
    // Become the instructor first.
    first(&mut r, (0..40).map(|k| hand_at_height(k as f64 * dt, 0.07))).unwrap();
    let start = 40 + 46;
    let got = (start..start + 60)
        .filter_map(|k| r.update(&pointing(k as f64 * dt, 60.0)))
        .next()
        .unwrap();
    assert_eq!(got.gesture, Gesture::Point);
    let ray = got.ray.unwrap();
    let want = Vector::new(0.0, 60f64.to_radians().sin(), -60f64.to_radians().cos());
    assert!((ray.direction - want).norm() < 1e-9, "{ray:?}");
}
