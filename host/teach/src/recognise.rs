//! The gesture recogniser, after the published rules, on a skeleton tracker's frames.
//!
//! With the shoulder midpoint `s`, the body's up `u` (along the spine), its forward `v`
//! and the sternum `s' = s + 0.12·v`, a gesture's condition holds in a frame when:
//!
//! | gesture | condition |
//! |---|---|
//! | attention | `0 ≤ (p_hand_r − s)·u < 0.15 m` |
//! | stop | `(p_hand_r − s)·u ≥ 0.15 m` |
//! | abort | both hands above the shoulders; it cancels attention and stop |
//! | follow | `|p_hand_r − s'| ≤ 0.10 m` |
//! | point | the right forearm ≥ 35° from straight down, hand and elbow moving < 0.10 m/s, none of the above |
//!
//! Speeds are measured over the last half second (the mean of its first and last
//! thirds of frames): from one frame to the next, a tracker's centimetre of noise alone
//! reads as 0.7 m/s.
//!
//! A joint below confidence 0.5 makes every condition that needs it fail. Each gesture
//! has a counter in [0, 1] that grows by Δt while its condition holds and shrinks by
//! 2·Δt while it does not; at 1 the gesture is recognised, every counter is reset and
//! gestures are ignored for 1.5 s. Until someone is the instructor only attention
//! counts; the first person whose attention is recognised becomes the instructor, and
//! from then on only their frames count.
//!
//! "None of the above" for pointing is ours: the attention pose and the hand on the
//! chest also hold the forearm still and away from straight down.

use serde::Serialize;
use skillhost_robot::skeleton::{Frame, Joint};
use skillhost_robot::{Point, Real, Vector};
use std::collections::BTreeMap;

/// A gesture the recogniser knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Gesture {
    /// The right hand raised to just above the shoulders: "I am the instructor".
    Attention,
    /// The right hand high: stop following, or redo the last pointing.
    Stop,
    /// Both hands up: end the teaching.
    Abort,
    /// The right hand on the chest: follow me.
    Follow,
    /// The right forearm held still towards something: this one.
    Point,
}

impl Gesture {
    /// Every gesture, in the order of [`Recogniser::counters`].
    pub const ALL: [Gesture; 5] = [
        Gesture::Attention,
        Gesture::Stop,
        Gesture::Abort,
        Gesture::Follow,
        Gesture::Point,
    ];

    fn index(self) -> usize {
        self as usize
    }
}

/// The thresholds (the published values by default).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    /// Joints below this confidence invalidate a gesture.
    pub min_confidence: Real,
    /// Height band of the attention hand above the shoulders [m]; stop above it.
    pub attention_band: Real,
    /// The sternum lies this far forward of the shoulder midpoint [m].
    pub sternum_offset: Real,
    /// Largest distance of the follow hand from the sternum [m].
    pub follow_radius: Real,
    /// Smallest angle of a pointing forearm from straight down [rad].
    pub point_angle: Real,
    /// Largest speed of a pointing hand and elbow [m/s].
    pub still_speed: Real,
    /// Time over which speeds are measured [s].
    pub speed_window: Real,
    /// Time after a recognised gesture during which gestures are ignored [s].
    pub refractory: Real,
    /// Longest gap between frames that counts in full (a dropped stretch counts as
    /// this much) [s].
    pub max_gap: Real,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            min_confidence: 0.5,
            attention_band: 0.15,
            sternum_offset: 0.12,
            follow_radius: 0.10,
            point_angle: 35f64.to_radians(),
            still_speed: 0.10,
            speed_window: 0.5,
            refractory: 1.5,
            max_gap: 0.2,
        }
    }
}

/// A forearm ray: from the hand along the forearm (elbow to hand).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ray {
    /// The hand [m].
    pub origin: Point,
    /// Unit direction.
    pub direction: Vector,
}

/// A recognised gesture.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recognised {
    /// Which.
    pub gesture: Gesture,
    /// Whose (the tracker's person id).
    pub person: u32,
    /// The frame's time [s].
    pub t: Real,
    /// For a pointing, the forearm ray averaged over the frames it was held.
    pub ray: Option<Ray>,
}

/// The body frame of one skeleton frame.
struct BodyFrame {
    /// Shoulder midpoint.
    s: Point,
    /// Up, along the spine.
    u: Vector,
    /// Forwards.
    v: Vector,
}

fn body(frame: &Frame) -> Option<BodyFrame> {
    let (ls, rs) = (
        frame.at(Joint::LeftShoulder),
        frame.at(Joint::RightShoulder),
    );
    let right = (rs - ls).try_normalize(1e-6)?;
    let spine = frame.at(Joint::Neck) - frame.at(Joint::Torso);
    let u = (spine - right * spine.dot(&right)).try_normalize(1e-6)?;
    Some(BodyFrame {
        s: nalgebra::center(&ls, &rs),
        u,
        v: u.cross(&right),
    })
}

/// One person's counters and recent frames.
#[derive(Debug, Clone, Default)]
struct Track {
    counters: [Real; 5],
    /// The frames of the last [`Settings::speed_window`], oldest first.
    history: std::collections::VecDeque<Frame>,
    /// Hand and elbow of the frames the current pointing was held, for its ray.
    pointing: Vec<(Point, Point)>,
}

/// The recogniser: feed it every frame of every tracked person, in time order.
#[derive(Debug, Clone)]
pub struct Recogniser {
    settings: Settings,
    instructor: Option<u32>,
    people: BTreeMap<u32, Track>,
    quiet_until: Real,
}

impl Default for Recogniser {
    fn default() -> Recogniser {
        Recogniser::new(Settings::default())
    }
}

impl Recogniser {
    /// A recogniser with these thresholds and no instructor yet.
    pub fn new(settings: Settings) -> Recogniser {
        Recogniser {
            settings,
            instructor: None,
            people: BTreeMap::new(),
            quiet_until: Real::NEG_INFINITY,
        }
    }

    /// The thresholds.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The instructor, once someone's attention was recognised.
    pub fn instructor(&self) -> Option<u32> {
        self.instructor
    }

    /// The counters of `person`, in [`Gesture::ALL`] order (all 0 for someone not
    /// tracked).
    pub fn counters(&self, person: u32) -> [(Gesture, Real); 5] {
        let c = self.people.get(&person).map_or([0.0; 5], |t| t.counters);
        std::array::from_fn(|i| (Gesture::ALL[i], c[i]))
    }

    /// Whether gestures are being ignored at `t` (after a recognised one).
    pub fn quiet(&self, t: Real) -> bool {
        t < self.quiet_until
    }

    /// Which gestures' conditions hold in `frame` (`history`: the same person's
    /// frames before it, oldest first, for the speeds), in [`Gesture::ALL`] order.
    pub fn conditions(&self, frame: &Frame, history: &[Frame]) -> [bool; 5] {
        let st = &self.settings;
        let sure = |joints: &[Joint]| {
            joints
                .iter()
                .all(|j| frame.joint(*j).confidence >= st.min_confidence)
        };
        let mut out = [false; 5];
        if !sure(&[
            Joint::LeftShoulder,
            Joint::RightShoulder,
            Joint::Neck,
            Joint::Torso,
        ]) {
            return out;
        }
        let Some(b) = body(frame) else {
            return out;
        };
        let rh = frame.at(Joint::RightHand);
        let lh = frame.at(Joint::LeftHand);
        let right_sure = sure(&[Joint::RightHand]);
        let height = (rh - b.s).dot(&b.u);
        let abort =
            right_sure && sure(&[Joint::LeftHand]) && height > 0.0 && (lh - b.s).dot(&b.u) > 0.0;
        let attention = right_sure && !abort && (0.0..st.attention_band).contains(&height);
        let stop = right_sure && !abort && height >= st.attention_band;
        let sternum = b.s + b.v * st.sternum_offset;
        let follow = right_sure && (rh - sternum).norm() <= st.follow_radius;
        let point = right_sure
            && !(abort || attention || stop || follow)
            && sure(&[Joint::RightElbow])
            && {
                let re = frame.at(Joint::RightElbow);
                let forearm = rh - re;
                let angle = forearm.angle(&-b.u);
                let still = self
                    .speeds(frame, history)
                    .is_some_and(|(hand, elbow)| hand < st.still_speed && elbow < st.still_speed);
                forearm.norm() > 1e-3 && angle >= st.point_angle && still
            };
        out[Gesture::Attention.index()] = attention;
        out[Gesture::Stop.index()] = stop;
        out[Gesture::Abort.index()] = abort;
        out[Gesture::Follow.index()] = follow;
        out[Gesture::Point.index()] = point;
        out
    }

    /// The speeds of the right hand and elbow at `frame` over the frames of `history`
    /// within the speed window: the distance between the means of its first and last
    /// thirds over the time between them. `None` without an earlier frame or with an
    /// unsure joint.
    fn speeds(&self, frame: &Frame, history: &[Frame]) -> Option<(Real, Real)> {
        let st = &self.settings;
        let recent: Vec<&Frame> = history
            .iter()
            .filter(|f| frame.t - f.t <= st.speed_window + 1e-9)
            .chain(std::iter::once(frame))
            .collect();
        if recent.len() < 2 {
            return None;
        }
        let joints = [Joint::RightHand, Joint::RightElbow];
        if recent.iter().any(|f| {
            joints
                .iter()
                .any(|j| f.joint(*j).confidence < st.min_confidence)
        }) {
            return None;
        }
        let k = (recent.len() / 3).max(1);
        let (early, late) = (&recent[..k], &recent[recent.len() - k..]);
        let mean_t = |fs: &[&Frame]| fs.iter().map(|f| f.t).sum::<Real>() / fs.len() as Real;
        let mean = |fs: &[&Frame], j: Joint| {
            fs.iter().fold(Vector::zeros(), |a, f| a + f.at(j).coords) / fs.len() as Real
        };
        let dt = mean_t(late) - mean_t(early);
        if dt <= 0.0 {
            return None;
        }
        let speed = |j| (mean(late, j) - mean(early, j)).norm() / dt;
        Some((speed(Joint::RightHand), speed(Joint::RightElbow)))
    }

    /// Takes one frame; the gesture it completes, if any.
    pub fn update(&mut self, frame: &Frame) -> Option<Recognised> {
        if self.instructor.is_some_and(|i| i != frame.person) {
            return None;
        }
        let window = self.settings.speed_window;
        let track = self.people.entry(frame.person).or_default();
        let dt = track
            .history
            .back()
            .map_or(0.0, |p| (frame.t - p.t).clamp(0.0, self.settings.max_gap));
        let history: Vec<Frame> = track.history.iter().cloned().collect();
        track.history.push_back(frame.clone());
        while track
            .history
            .front()
            .is_some_and(|f| frame.t - f.t > window + 1e-9)
        {
            track.history.pop_front();
        }
        if self.quiet(frame.t) {
            return None;
        }
        let mut valid = self.conditions(frame, &history);
        if self.instructor.is_none() {
            // Until there is an instructor, attention is all that counts.
            valid = std::array::from_fn(|i| i == Gesture::Attention.index() && valid[i]);
        }
        let track = self.people.get_mut(&frame.person).expect("inserted above");
        for (c, ok) in track.counters.iter_mut().zip(valid) {
            *c = if ok { *c + dt } else { *c - 2.0 * dt }.clamp(0.0, 1.0);
        }
        if valid[Gesture::Point.index()] {
            track
                .pointing
                .push((frame.at(Joint::RightHand), frame.at(Joint::RightElbow)));
        } else if track.counters[Gesture::Point.index()] == 0.0 {
            track.pointing.clear();
        }
        // Sums of many 1/30 s steps land a hair below 1.
        let done = (0..5)
            .filter(|i| track.counters[*i] >= 1.0 - 1e-9)
            .max_by(|a, b| track.counters[*a].total_cmp(&track.counters[*b]))?;
        let gesture = Gesture::ALL[done];
        let ray = (gesture == Gesture::Point).then(|| average_ray(&track.pointing));
        for t in self.people.values_mut() {
            t.counters = [0.0; 5];
            t.pointing.clear();
        }
        self.quiet_until = frame.t + self.settings.refractory;
        if gesture == Gesture::Attention && self.instructor.is_none() {
            self.instructor = Some(frame.person);
        }
        Some(Recognised {
            gesture,
            person: frame.person,
            t: frame.t,
            ray: ray.flatten(),
        })
    }
}

/// The forearm ray through the mean hand and elbow of the frames a pointing was held
/// (the last second of them: the tracker's noise averages out).
fn average_ray(held: &[(Point, Point)]) -> Option<Ray> {
    let recent = &held[held.len().saturating_sub(30)..];
    if recent.is_empty() {
        return None;
    }
    let n = recent.len() as Real;
    let hand = recent
        .iter()
        .fold(Vector::zeros(), |a, (h, _)| a + h.coords)
        / n;
    let elbow = recent
        .iter()
        .fold(Vector::zeros(), |a, (_, e)| a + e.coords)
        / n;
    Some(Ray {
        origin: hand.into(),
        direction: (hand - elbow).try_normalize(1e-6)?,
    })
}
