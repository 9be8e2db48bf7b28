//! Teaching by gestures over the HTTP API (`/teach`), against a real `skillhost serve`:
//! what it refuses and why, the robot kept to the teaching while it runs, and a
//! teaching directed step by step to its saved task.

mod support;

use support::{agent, call, serve_robot};

fn post(url: &str, body: serde_json::Value) -> (u16, serde_json::Value) {
    call(agent().post(url).send_json(body))
}

const TWO_OPEN: &str = "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = \"?\"\n\n[[step]]\nskill = \"pick-up\"\nobject = \"?\"\n";

#[test]
fn a_teaching_refuses_bad_input_keeps_the_robot_and_saves_what_it_was_shown() {
    let s = serve_robot("pr2", &["--no-cache", "--pace", "50"]);
    let u = |p: &str| format!("{}{p}", s.url);
    // Nothing to teach, a broken file, no session yet.
    let (st, e) = post(
        &u("/teach"),
        serde_json::json!({"task": "name = \"t\"\n[[step]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n"}),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (422, Some("nothing-to-teach")),
        "{e}"
    );
    let (st, e) = post(
        &u("/teach"),
        serde_json::json!({"task": "[[step]]\nskill = \n"}),
    );
    assert_eq!(st, 400, "{e}");
    let (st, e) = call(agent().get(u("/teach")).call());
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (404, Some("no-teaching"))
    );
    // A session: the instructor at (2.5, 3.0); two parameters to teach.
    let (st, v) = post(
        &u("/teach"),
        serde_json::json!({"task": TWO_OPEN, "at": [2.5, 3.0]}),
    );
    assert_eq!(st, 201, "{v}");
    assert_eq!(v["slots"].as_array().unwrap().len(), 2);
    assert_eq!(v["expecting"], serde_json::json!(["attention"]));
    // A second session, a task or a goal while it runs: refused, the robot is taken.
    let (st, e) = post(&u("/teach"), serde_json::json!({"task": TWO_OPEN}));
    assert_eq!((st, e["error"]["code"].as_str()), (409, Some("teaching")));
    let (st, e) = call(
        agent().post(u("/tasks")).send(
            TWO_OPEN
                .replace("\"?\"", "\"SHELF-1\"")
                .replace("object = \"SHELF-1\"", "object = \"BOX-1\""),
        ),
    );
    assert_eq!(
        (st, e["error"]["code"].as_str()),
        (409, Some("teaching")),
        "{e}"
    );
    let (st, e) = post(&u("/goals"), serde_json::json!({"goal": "(hand-empty)"}));
    assert_eq!((st, e["error"]["code"].as_str()), (409, Some("teaching")));
    // Bad directions: an unknown entity, an unknown gesture, two at once.
    for (body, code) in [
        (serde_json::json!({"point-at": "BOX-9"}), "invalid-script"),
        (serde_json::json!({"gesture": "wave"}), "invalid-script"),
        (
            serde_json::json!({"gesture": "stop", "point-at": "BOX-1"}),
            "malformed",
        ),
        (serde_json::json!({"jump": true}), "malformed"),
    ] {
        let (st, e) = post(&u("/teach/instructor"), body.clone());
        assert_eq!(e["error"]["code"].as_str(), Some(code), "{body}: {st} {e}");
    }
    // Directed step by step: attention, SHELF-1, BOX-4 (on it), abort.
    for body in [
        serde_json::json!({"gesture": "attention"}),
        serde_json::json!({"point-at": "SHELF-1"}),
        serde_json::json!({"point-at": "BOX-4"}),
        serde_json::json!({"gesture": "abort"}),
    ] {
        let (st, e) = post(&u("/teach/instructor"), body);
        assert_eq!(st, 200, "{e}");
    }
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let v = loop {
        let (_, v) = call(agent().get(u("/teach")).call());
        if v["ended"] == true {
            break v;
        }
        assert!(std::time::Instant::now() < deadline, "{v}");
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    assert_eq!(v["state"]["state"], "saved", "{v}");
    assert_eq!(v["values"], serde_json::json!(["SHELF-1", "BOX-4"]), "{v}");
    // Told to point at SHELF-1 from 4.1 m away, the person walked towards it first.
    let at = &v["person"]["at"];
    let (x, y) = (at[0].as_f64().unwrap(), at[1].as_f64().unwrap());
    let to_shelf = |x: f64, y: f64| (6.2 - x).hypot(1.2 - y);
    assert!(
        to_shelf(x, y) < to_shelf(2.5, 3.0) - 0.3,
        "the person stayed at ({x:.2}, {y:.2})"
    );
    let task = v["task"].as_str().unwrap();
    assert!(
        task.contains("to = \"SHELF-1\"") && task.contains("object = \"BOX-4\""),
        "{task}"
    );
    // Ended: the robot is free again, and the saved task checks out.
    let (st, e) = call(agent().post(u("/tasks?check=true")).send(task));
    assert_eq!(st, 200, "{e}");
    let (st, _) = call(agent().delete(u("/teach")).call());
    assert_eq!(st, 204);
}
