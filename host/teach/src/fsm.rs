//! The teaching state machine, after the published one: the instructor's attention
//! starts it; then for each open parameter of the sequence, in order, a pointing
//! teaches it (the entity nearest the forearm ray, of the parameter's kind); follow-me
//! makes the robot follow until a stop; a stop right after a pointing takes that
//! pointing back, to be done again; abort after the last parameter saves the task with
//! its parameters, before it cancels the teaching.
//!
//! ```text
//!                  attention
//!  AwaitingInstructor ──────► Expecting(k) ──follow──► Following(k) ──stop──► Expecting(k)
//!                              │   ▲    │ abort              │ point / abort: as in Expecting(k)
//!                       point  │   │    └──► Saved (k = n) | Cancelled (k < n)
//!                      (chosen)▼   │ stop (redo k)
//!                             Pointed(k) ──point──► as Expecting(k+1)
//!                                        ──follow─► Following(k+1)
//!                                        ──abort──► as Expecting(k+1)
//! ```

use crate::pointing::Choice;
use crate::recognise::{Gesture, Ray, Recognised};
use serde::Serialize;

/// A parameter to teach: the step of the task it belongs to, its skill, the
/// parameter's name and kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Slot {
    /// The step as the task numbers it: "3" for the third step, "2.1" for the first
    /// step in step 2's body.
    pub step: String,
    /// Its skill.
    pub skill: String,
    /// The parameter.
    pub parameter: String,
    /// The parameter's kind (what may be pointed at).
    pub kind: String,
}

/// Where the teaching is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "state", content = "slot", rename_all = "kebab-case")]
pub enum State {
    /// Waiting for someone's attention.
    AwaitingInstructor,
    /// Expecting a pointing for slot `k` (or, at `k` = the number of slots, abort to
    /// save), a follow-me, an abort.
    Expecting(usize),
    /// The robot follows the instructor; slot `k` is next.
    Following(usize),
    /// Slot `k` was just taught by a pointing: a stop now takes it back.
    Pointed(usize),
    /// Ended with every parameter taught: the task is saved.
    Saved,
    /// Ended early by an abort: nothing saved.
    Cancelled,
}

/// What a gesture did.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Outcome {
    /// This person is the instructor now.
    InstructorChosen {
        /// The tracker's person id.
        person: u32,
    },
    /// The robot starts following the instructor.
    FollowStarted,
    /// The robot stops following.
    FollowStopped,
    /// Slot `slot` is `entity`.
    Taught {
        /// The slot's index.
        slot: usize,
        /// The entity pointed at.
        entity: String,
    },
    /// Slot `slot`'s pointing was taken back (it was `was`): point again.
    Redo {
        /// The slot's index.
        slot: usize,
        /// What it had been taught.
        was: String,
    },
    /// A pointing taught nothing: why.
    Rejected {
        /// The slot it was for.
        slot: usize,
        /// Why (nothing there, ambiguous, every slot taught).
        why: String,
    },
    /// The task is complete and saved with these parameter values, one per slot.
    Saved {
        /// The entity of every slot.
        values: Vec<String>,
    },
    /// The teaching was aborted before every slot was taught.
    Cancelled {
        /// How many slots had been taught.
        taught: usize,
    },
    /// The gesture means nothing here.
    Ignored {
        /// The gesture.
        gesture: Gesture,
    },
}

/// A teaching in progress.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Teaching {
    slots: Vec<Slot>,
    values: Vec<Option<String>>,
    state: State,
}

impl Teaching {
    /// A teaching of `slots`, waiting for an instructor.
    pub fn new(slots: Vec<Slot>) -> Teaching {
        Teaching {
            values: vec![None; slots.len()],
            slots,
            state: State::AwaitingInstructor,
        }
    }

    /// Where it is.
    pub fn state(&self) -> State {
        self.state
    }

    /// The slots.
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// What each slot has been taught so far.
    pub fn values(&self) -> &[Option<String>] {
        &self.values
    }

    /// The slot a pointing would teach now, if any.
    pub fn next_slot(&self) -> Option<&Slot> {
        self.slots.get(self.next_index()?)
    }

    /// The index (in [`Teaching::slots`]) of the slot a pointing would teach now, if
    /// any.
    pub fn next_index(&self) -> Option<usize> {
        let k = match self.state {
            State::Expecting(k) | State::Following(k) => k,
            State::Pointed(k) => k + 1,
            _ => return None,
        };
        (k < self.slots.len()).then_some(k)
    }

    /// Whether the robot should be following the instructor.
    pub fn following(&self) -> bool {
        matches!(self.state, State::Following(_))
    }

    /// Whether the teaching has ended (saved or cancelled).
    pub fn ended(&self) -> bool {
        matches!(self.state, State::Saved | State::Cancelled)
    }

    /// Takes a recognised gesture; `choose` says what a pointing's ray chose among the
    /// entities of the slot's kind. What it did, in order.
    pub fn on(
        &mut self,
        g: &Recognised,
        choose: impl FnOnce(&Ray, &Slot) -> Choice,
    ) -> Vec<Outcome> {
        let ignored = vec![Outcome::Ignored { gesture: g.gesture }];
        match (self.state, g.gesture) {
            (State::AwaitingInstructor, Gesture::Attention) => {
                self.state = State::Expecting(0);
                vec![Outcome::InstructorChosen { person: g.person }]
            }
            (State::AwaitingInstructor | State::Saved | State::Cancelled, _) => ignored,
            (State::Expecting(k), gesture) => self.expecting(k, gesture, g, choose),
            (State::Following(k), Gesture::Stop) => {
                self.state = State::Expecting(k);
                vec![Outcome::FollowStopped]
            }
            (State::Following(k), gesture @ (Gesture::Point | Gesture::Abort)) => {
                self.state = State::Expecting(k);
                let mut out = vec![Outcome::FollowStopped];
                out.extend(self.expecting(k, gesture, g, choose));
                out
            }
            (State::Following(_), _) => ignored,
            (State::Pointed(k), Gesture::Stop) => {
                let was = self.values[k].take().unwrap_or_default();
                self.state = State::Expecting(k);
                vec![Outcome::Redo { slot: k, was }]
            }
            (State::Pointed(_), Gesture::Attention) => ignored,
            (State::Pointed(k), gesture) => self.expecting(k + 1, gesture, g, choose),
        }
    }

    fn expecting(
        &mut self,
        k: usize,
        gesture: Gesture,
        g: &Recognised,
        choose: impl FnOnce(&Ray, &Slot) -> Choice,
    ) -> Vec<Outcome> {
        self.state = State::Expecting(k);
        match gesture {
            Gesture::Follow => {
                self.state = State::Following(k);
                vec![Outcome::FollowStarted]
            }
            Gesture::Abort if k >= self.slots.len() => {
                self.state = State::Saved;
                vec![Outcome::Saved {
                    values: self.values.iter().flatten().cloned().collect(),
                }]
            }
            Gesture::Abort => {
                self.state = State::Cancelled;
                vec![Outcome::Cancelled { taught: k }]
            }
            Gesture::Point => {
                let Some(slot) = self.slots.get(k) else {
                    return vec![Outcome::Rejected {
                        slot: k,
                        why: "every parameter is taught: abort saves the task".into(),
                    }];
                };
                let Some(ray) = &g.ray else {
                    return vec![Outcome::Rejected {
                        slot: k,
                        why: "the pointing had no forearm ray".into(),
                    }];
                };
                match choose(ray, slot) {
                    Choice::Chosen { id, .. } => {
                        self.values[k] = Some(id.clone());
                        self.state = State::Pointed(k);
                        vec![Outcome::Taught {
                            slot: k,
                            entity: id,
                        }]
                    }
                    Choice::Ambiguous { contenders } => vec![Outcome::Rejected {
                        slot: k,
                        why: format!(
                            "ambiguous: {} are about as near the ray; point again",
                            contenders
                                .iter()
                                .map(|(id, d)| format!("`{id}` ({d:.2} m)"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    }],
                    Choice::Nothing { nearest } => vec![Outcome::Rejected {
                        slot: k,
                        why: match nearest {
                            Some((id, d)) => format!(
                                "no {} near the ray (the nearest, `{id}`, is {d:.2} m from it)",
                                slot.kind
                            ),
                            None => format!("no {} ahead of the hand", slot.kind),
                        },
                    }],
                }
            }
            Gesture::Stop | Gesture::Attention => vec![Outcome::Ignored { gesture }],
        }
    }
}
