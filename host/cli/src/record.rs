//! `--record FILE.mcap` of `run`, `plan --execute` and `serve`: the events each command
//! adds to the robot's recording, and the line it ends with.

use skillhost_record::Recorder;
use skillhost_tasks::Progress;

/// A task's progress as a recorded event.
pub fn progress(recorder: &Recorder, p: &Progress<'_>) {
    let e = match p {
        Progress::Starting {
            step,
            number,
            skill,
            ..
        } => serde_json::json!({
            "type": "step-started", "step": step, "number": number, "skill": skill,
        }),
        Progress::Flow(text) => serde_json::json!({ "type": "flow", "text": text }),
        Progress::Finished(report) => serde_json::json!({
            "type": "step-finished", "report": report,
        }),
    };
    recorder.event(&e);
}

/// Records `value` (anything the host reports: a decision, a service event) as an event
/// of `kind` unless it carries its own `type`.
pub fn event(recorder: &Recorder, kind: &str, value: &impl serde::Serialize) {
    let mut v = serde_json::to_value(value).unwrap_or_default();
    if let Some(o) = v.as_object_mut() {
        o.entry("type").or_insert_with(|| kind.into());
    } else {
        v = serde_json::json!({ "type": kind, "value": v });
    }
    recorder.event(&v);
}

/// Finishes the recording and says what it holds on stderr. A recording that failed is
/// only a warning: the command's exit says how the work itself went.
pub fn finish(recorder: Option<Recorder>) {
    let Some(r) = recorder else { return };
    match r.finish() {
        Ok(summary) => eprintln!("{summary}"),
        Err(e) => eprintln!("warning: {e}"),
    }
}
