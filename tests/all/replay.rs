//! Replay: a recorded execution re-runs offline against its trace — no robot, no
//! simulator, no world model — bit for bit with the recorded component, and a changed
//! build is reported at the first call where it behaves differently.

use skillhost_runtime::trace::{Answer, Event, Trace};
use skillhost_runtime::{Argument, ImportPolicy, Outcome, Runtime, RuntimeConfig};
use skillhost_sim::disturbance::{Action, Disturbance, Trigger};
use skillhost_tests::{library_dir, plugin, sim_cell_with};

fn tracing_runtime() -> Runtime {
    Runtime::new(RuntimeConfig {
        record_traces: true,
        ..Default::default()
    })
    .unwrap()
}

/// The shipped `pick-up` of BOX-3 on `profile`, with BOX-3 taken away first when
/// `gone`: its execution record, trace included.
fn pick_up(rt: &Runtime, profile: &str, gone: bool) -> skillhost_runtime::Execution {
    let skill = rt
        .load_file(
            &library_dir().join("pick-up.wasm"),
            &ImportPolicy::default(),
        )
        .unwrap();
    let (ctx, _) = sim_cell_with("logistics", profile, 1, |r| {
        if gone {
            r.with_disturbances(vec![Disturbance {
                when: Trigger::At(0.0),
                action: Action::RemoveItem {
                    item: "BOX-3".into(),
                },
            }])
        } else {
            r
        }
    });
    rt.execute(&skill, &ctx, &[Argument::entity("object", "BOX-3")])
        .unwrap()
}

#[test]
fn a_failed_run_of_a_shipped_skill_replays_bit_for_bit_from_its_trace_file() {
    let rt = tracing_runtime();
    for profile in ["pr2", "little-helper"] {
        let run = pick_up(&rt, profile, true);
        assert!(
            matches!(&run.outcome, Outcome::StepFailed { failure } if failure.reason.contains("removed from the world model")),
            "{profile}: {}",
            run.outcome
        );
        let trace = run.trace.expect("recorded");
        assert_eq!(trace.skill, "pick-up");
        assert_eq!(trace.robot, profile);
        // Preconditions, then the looks of the failed re-detection, then `execute`'s
        // failure: every import and both exports are in it, in order.
        let imports = |name: &str| {
            trace
                .events
                .iter()
                .filter(|e| matches!(e, Event::Import { name: n, .. } if n == name))
                .count()
        };
        assert_eq!(imports("perception.observe"), 3, "{profile}");
        assert_eq!(imports("world-model.remove-entity"), 1, "{profile}");
        let exports: Vec<&str> = trace
            .events
            .iter()
            .filter_map(|e| match e {
                Event::Export { name, .. } => Some(name.as_str()),
                _ => None,
            })
            .collect();
        assert_eq!(exports, ["check-preconditions", "execute"]);
        // Through the file format and back, then offline: exactly the same.
        let text = serde_json::to_string(&trace).unwrap();
        let read: Trace = serde_json::from_str(&text).unwrap();
        assert_eq!(read, trace);
        let skill = rt
            .load_file(
                &library_dir().join("pick-up.wasm"),
                &ImportPolicy::default(),
            )
            .unwrap();
        let report = rt.replay(&skill, &read).unwrap();
        assert!(report.identical(), "{profile}: {report:?}");
        assert!(report.same_component);
        assert_eq!(report.agreed, trace.events.len());
    }
}

#[test]
fn a_changed_build_is_reported_at_the_first_call_where_it_behaves_differently() {
    let rt = tracing_runtime();
    let run = pick_up(&rt, "pr2", false);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
    let trace = run.trace.unwrap();
    let rebuilt = rt
        .load_file(&plugin("pick_up_rebuilt"), &ImportPolicy::default())
        .unwrap();
    let report = rt.replay(&rebuilt, &trace).unwrap();
    assert!(!report.same_component);
    let d = report.divergence.expect("a divergence");
    // Everything up to the change agrees: the preconditions, then `execute`'s read of
    // the world model and of the robot's info; the change is an extra `gripper.open`
    // where the recorded build re-detects the object.
    assert_eq!(d.during, "execute");
    assert!(d.actual.contains("gripper.open(0.09)"), "{d}");
    assert!(d.expected.contains("perception.observe"), "{d}");
    assert_eq!(report.agreed, d.event);
    let name = |i: usize| match &trace.events[i] {
        Event::Import { name, .. } | Event::Export { name, .. } => name.as_str(),
    };
    assert_eq!(
        (name(d.event - 2), name(d.event - 1)),
        ("world-model.get", "robot.info")
    );
}

#[test]
fn a_trace_whose_answers_were_changed_makes_the_same_build_diverge() {
    // The recorded answers decide what the component does: change what perception
    // said and the same build takes another path, which the replay reports.
    let rt = tracing_runtime();
    let run = pick_up(&rt, "little-helper", false);
    assert!(run.outcome.succeeded(), "{}", run.outcome);
    let mut trace = run.trace.unwrap();
    // The look that found the box: the last one before its pose is updated.
    let updated = trace
        .events
        .iter()
        .position(|e| matches!(e, Event::Import { name, .. } if name == "world-model.set-pose"))
        .unwrap();
    let first_look = trace.events[..updated]
        .iter()
        .rposition(|e| matches!(e, Event::Import { name, .. } if name == "perception.observe"))
        .unwrap();
    if let Event::Import { result, .. } = &mut trace.events[first_look] {
        let Answer::Ok(v) = result else {
            panic!("{result:?}")
        };
        v["Ok"]["detections"] = serde_json::json!([]);
    }
    let skill = rt
        .load_file(
            &library_dir().join("pick-up.wasm"),
            &ImportPolicy::default(),
        )
        .unwrap();
    let report = rt.replay(&skill, &trace).unwrap();
    assert!(report.same_component);
    assert!(!report.identical());
    // Told it saw nothing, the component looks again where the recording went on to
    // update the box's pose.
    let d = report.divergence.expect("a divergence");
    assert!(d.event > first_look && d.event <= updated, "{d}");
    assert!(d.actual.contains("perception.observe"), "{d}");
    assert!(d.expected.contains("world-model.set-pose"), "{d}");
}
