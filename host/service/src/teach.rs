//! Teaching by gestures on the running host (docs/teaching.md): a task's open
//! parameters taught by the person in front of the robot, seen through the host's
//! teaching rig ([`crate::HostOptions::teaching_rig`]) — on the simulator its scripted
//! instructor, whom the operator directs (point at an entity, show a gesture, walk
//! somewhere, or a whole script) — one session at a time, with the robot idle: no run
//! starts while a teaching goes on.
//!
//! ```text
//! POST   /teach              {"task": "<task file>", "at": [x, y]}   start
//! GET    /teach              the session: state, slot N of M, the gestures expected,
//!                            the counters, the last pointing's ray and choice, values
//! POST   /teach/instructor   {"point-at": "BOX-1"} (walking over first when far) | {"gesture": "follow"} |
//!                            {"walk-to": [x, y]} | {"script": "<instructor script>"}
//! DELETE /teach              end it
//! ```

use crate::Host;
use crate::error::ApiError;
use crate::events::Event;
use axum::http::StatusCode;
use parking_lot::Mutex;
use serde::Serialize;
use skillhost_robot::Real;
use skillhost_robot::rig::{self, DirectionError, Rig};
use skillhost_tasks::{Library, OpenParameter, Task, fill_open, open_parameters};
use skillhost_teach::drive::RATE;
use skillhost_teach::fsm::{Outcome, Slot, State};
use skillhost_teach::pointing::in_model;
use skillhost_teach::{Candidate, Driver, Gesture, Ray};
use skillhost_world::{Change, Query, View as _};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A teaching under way (or ended, until the next starts).
pub struct TeachRun {
    inner: Mutex<Inner>,
    /// Set to end the ticking thread.
    stop: std::sync::atomic::AtomicBool,
}

struct Inner {
    teaching: Driver,
    /// The tracker and base it runs on.
    rig: Box<dyn Rig>,
    /// The task file as given, and its open parameters (the slots, in order).
    text: String,
    open: Vec<OpenParameter>,
    /// The last pointing: its ray and what it chose.
    pointing: Option<(Ray, String)>,
    /// Every recognised gesture and what it did, oldest first.
    log: Vec<(Real, Gesture, Vec<Outcome>)>,
    /// Why the session stopped on its own (a collision while following).
    failure: Option<String>,
}

/// The session as `GET /teach` shows it.
#[derive(Serialize)]
pub struct View {
    state: State,
    ended: bool,
    /// The slot taught next: its index, of how many, the step and parameter.
    slot: Option<usize>,
    slots: Vec<Slot>,
    values: Vec<Option<String>>,
    /// The gestures that mean something now.
    expecting: Vec<&'static str>,
    /// Each gesture's counter in [0, 1].
    counters: Vec<(Gesture, Real)>,
    instructor: Option<u32>,
    /// A scripted person (the simulator's): where, what they show, the step they play;
    /// `null` for a real one.
    person: Option<rig::Person>,
    pointing: Option<PointingView>,
    log: Vec<LogLine>,
    /// Simulated seconds since the start.
    t: Real,
    /// The task with what has been taught so far filled in (TOML).
    task: String,
    failure: Option<String>,
}

#[derive(Serialize)]
struct PointingView {
    origin: [Real; 3],
    direction: [Real; 3],
    chose: String,
}

#[derive(Serialize)]
struct LogLine {
    t: Real,
    gesture: Gesture,
    outcomes: Vec<Outcome>,
}

fn conflict(code: &'static str, message: impl Into<String>) -> ApiError {
    ApiError::new(StatusCode::CONFLICT, code, message)
}

/// The gestures that mean something in `state`.
fn expecting(state: State, slots: usize) -> Vec<&'static str> {
    match state {
        State::AwaitingInstructor => vec!["attention"],
        State::Expecting(k) if k >= slots => vec!["abort (save)", "follow"],
        State::Expecting(_) => vec!["point", "follow", "abort (cancel)"],
        State::Following(_) => vec!["stop", "point", "abort"],
        State::Pointed(k) if k + 1 >= slots => vec!["abort (save)", "stop (redo)", "follow"],
        State::Pointed(_) => vec!["point", "stop (redo)", "follow", "abort (cancel)"],
        State::Saved | State::Cancelled => vec![],
    }
}

impl TeachRun {
    fn view(&self) -> View {
        let i = self.inner.lock();
        let session = &i.teaching.session;
        let t = session.teaching();
        let person = i.rig.person();
        let instructor = session.recogniser().instructor();
        View {
            state: t.state(),
            ended: t.ended(),
            // Before an instructor: the first is next all the same.
            slot: match t.state() {
                State::AwaitingInstructor => (!t.slots().is_empty()).then_some(0),
                _ => t.next_index(),
            },
            slots: t.slots().to_vec(),
            values: t.values().to_vec(),
            expecting: expecting(t.state(), t.slots().len()),
            counters: session
                .recogniser()
                .counters(instructor.or(person.as_ref().map(|p| p.id)).unwrap_or(0))
                .to_vec(),
            instructor,
            person,
            pointing: i.pointing.as_ref().map(|(r, chose)| PointingView {
                origin: [r.origin.x, r.origin.y, r.origin.z],
                direction: [r.direction.x, r.direction.y, r.direction.z],
                chose: chose.clone(),
            }),
            log: i
                .log
                .iter()
                .map(|(t, g, o)| LogLine {
                    t: *t,
                    gesture: *g,
                    outcomes: o.clone(),
                })
                .collect(),
            t: i.teaching.t,
            task: fill_open(&i.text, &i.open, t.values()),
            failure: i.failure.clone(),
        }
    }
}

/// Whether a teaching is under way on `h` (not ended).
pub fn active(h: &Host) -> bool {
    h.teaching.lock().as_ref().is_some_and(|r| {
        let i = r.inner.lock();
        !i.teaching.session.teaching().ended() && i.failure.is_none()
    })
}

/// Starts a teaching of `task`'s open parameters with the instructor standing at `at`
/// (default: 1.5 m in front of the robot).
pub fn start(h: &Arc<Host>, text: &str, at: Option<[Real; 2]>) -> Result<View, ApiError> {
    let Some(make_rig) = h.teaching_rig.clone() else {
        return Err(conflict(
            "no-simulator",
            "teaching by gestures needs a skeleton tracker: this host has no teaching rig",
        ));
    };
    if active(h) {
        return Err(conflict(
            "teaching",
            "a teaching is under way: DELETE /teach ends it",
        ));
    }
    if h.runs.list().iter().any(|r| r.state.is_live()) {
        return Err(conflict(
            "busy",
            "a run is queued or running: teach when the robot is idle",
        ));
    }
    let task = Task::parse(text, std::path::Path::new("task.toml"))
        .map_err(|e| ApiError::malformed(e.to_string()))?;
    let library: Library = h.registry.pin_all().0.into_iter().collect();
    let open = open_parameters(&task.steps, &library);
    if open.is_empty() {
        return Err(ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "nothing-to-teach",
            "the task leaves no parameter open: write `?` for those to teach",
        ));
    }
    if let Some(o) = open.iter().find(|o| o.kind == "?") {
        return Err(ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-task",
            format!("step {}: no active skill `{}`", o.step, o.skill),
        ));
    }
    let count = open.len();
    let slots = open
        .iter()
        .map(|o| Slot {
            step: o.step.clone(),
            skill: o.skill.clone(),
            parameter: o.parameter.clone(),
            kind: o.kind.clone(),
        })
        .collect();
    let rig = make_rig(at);
    let pace = rig.pace();
    let run = Arc::new(TeachRun {
        inner: Mutex::new(Inner {
            teaching: Driver::new(slots),
            rig,
            text: text.to_string(),
            open,
            pointing: None,
            log: Vec::new(),
            failure: None,
        }),
        stop: Default::default(),
    });
    if let Some(old) = h.teaching.lock().replace(run.clone()) {
        old.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    let host = h.clone();
    let ticking = run.clone();
    std::thread::spawn(move || tick(&host, &ticking, pace));
    h.events.send(Event::Teach {
        state: "started".into(),
        detail: format!("{count} parameter(s) to teach"),
    });
    Ok(run.view())
}

/// Ticks the session at the camera's rate, `pace` simulated seconds per wall second,
/// until it ends or is stopped.
fn tick(h: &Host, run: &TeachRun, pace: Real) {
    let started = Instant::now();
    let model = h.ctx.world.clone();
    let candidates = move |slot: &Slot| -> Vec<Candidate> { in_model(&*model.read(), &slot.kind) };
    loop {
        if run.stop.load(std::sync::atomic::Ordering::Relaxed) {
            return;
        }
        let (ended, t, moved) = {
            let mut guard = run.inner.lock();
            let i = &mut *guard;
            let following = i.teaching.session.teaching().following();
            match i.teaching.tick(i.rig.as_mut(), &candidates) {
                Ok(Some(step)) => {
                    let g = step.recognised.gesture;
                    if let Some(ray) = step.recognised.ray {
                        let chose = step
                            .outcomes
                            .iter()
                            .find_map(|o| match o {
                                Outcome::Taught { entity, .. } => Some(entity.clone()),
                                Outcome::Rejected { why, .. } => Some(why.clone()),
                                _ => None,
                            })
                            .unwrap_or_default();
                        i.pointing = Some((ray, chose));
                    }
                    let t = i.teaching.t;
                    i.log.push((t, g, step.outcomes.clone()));
                    let detail = step
                        .outcomes
                        .iter()
                        .map(|o| format!("{o:?}"))
                        .collect::<Vec<_>>()
                        .join("; ");
                    h.events.send(Event::Teach {
                        state: format!("{:?}", i.teaching.session.teaching().state()),
                        detail: format!("{g:?}: {detail}"),
                    });
                }
                Ok(None) => {}
                Err(e) => {
                    i.failure = Some(format!("following stopped: {e}"));
                    h.events.send(Event::Teach {
                        state: "failed".into(),
                        detail: format!("following stopped: {e}"),
                    });
                }
            }
            let now_following = i.teaching.session.teaching().following();
            let ended = i.teaching.session.teaching().ended() || i.failure.is_some();
            let moved = (following && !now_following || ended).then(|| i.rig.base_pose());
            (ended, i.teaching.t, moved)
        };
        if let Some(pose) = moved
            && let Err(why) = record_robot_pose(h, pose)
        {
            // The robot is elsewhere than the model says: a run from here would start
            // from a wrong pose, so the operator is told.
            h.events.send(Event::Teach {
                state: "failed".into(),
                detail: why,
            });
        }
        if ended {
            let state = format!("{:?}", run.view().state);
            h.events.send(Event::Teach {
                state: "ended".into(),
                detail: state,
            });
            return;
        }
        // Keep to the pace: simulated time t is due at t / pace of wall time.
        let due = Duration::from_secs_f64(t / pace);
        if let Some(wait) = due.checked_sub(started.elapsed()) {
            std::thread::sleep(wait.min(Duration::from_secs_f64(1.0 / RATE)));
        }
    }
}

/// The model learns where following took the robot; why not, if it could not.
fn record_robot_pose(h: &Host, pose: skillhost_robot::Isometry) -> Result<(), String> {
    let robot = h
        .world()
        .find(&Query::kind("robot"))
        .ok()
        .and_then(|r| r.first().map(|e| e.id.clone()));
    let Some(robot) = robot else {
        return Err("the world model has no robot to move to where following ended".into());
    };
    h.ctx
        .correct(Change::SetPose { id: robot, pose })
        .map(|_| ())
        .map_err(|e| format!("the model could not store where following took the robot: {e}"))
}

/// The session, if there is one.
pub fn view(h: &Host) -> Result<View, ApiError> {
    let run = h.teaching.lock().clone();
    match run {
        Some(r) => Ok(r.view()),
        None => Err(ApiError::not_found(
            "no-teaching",
            "no teaching has started: POST /teach",
        )),
    }
}

/// What the operator tells the instructor to do next.
#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "kebab-case", deny_unknown_fields, default)]
pub struct Direction {
    point_at: Option<String>,
    gesture: Option<String>,
    walk_to: Option<[Real; 2]>,
    script: Option<String>,
}

/// Tells the rig's scripted person `d`.
pub fn direct(h: &Host, d: Direction) -> Result<View, ApiError> {
    let run = h.teaching.lock().clone().ok_or_else(|| {
        ApiError::not_found("no-teaching", "no teaching has started: POST /teach")
    })?;
    let direction = match (d.point_at, d.gesture, d.walk_to, d.script) {
        (Some(id), None, None, None) => rig::Direction::PointAt(id),
        (None, Some(g), None, None) => rig::Direction::Gesture(g),
        (None, None, Some(at), None) => rig::Direction::WalkTo(at),
        (None, None, None, Some(s)) => rig::Direction::Script(s),
        _ => {
            return Err(ApiError::malformed(
                "give one of point-at, gesture, walk-to, script",
            ));
        }
    };
    {
        let mut i = run.inner.lock();
        if i.teaching.session.teaching().ended() {
            return Err(conflict(
                "ended",
                "the teaching has ended: POST /teach starts another",
            ));
        }
        i.rig.direct(direction).map_err(|e| match e {
            DirectionError::RealPerson => conflict("no-simulator", e.to_string()),
            e => ApiError::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "invalid-script",
                e.to_string(),
            ),
        })?;
    }
    Ok(run.view())
}

/// Ends the session.
pub fn end(h: &Host) -> Result<(), ApiError> {
    match h.teaching.lock().take() {
        Some(r) => {
            r.stop.store(true, std::sync::atomic::Ordering::Relaxed);
            Ok(())
        }
        None => Err(ApiError::not_found(
            "no-teaching",
            "no teaching has started",
        )),
    }
}
