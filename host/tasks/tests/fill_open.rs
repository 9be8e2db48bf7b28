//! Filling a task's open parameters into its text, as a teaching saves it: exactly the
//! parameters `open_parameters` lists, in its order, and nothing else in the file.

use skillhost_tasks::{ArgSpec, Library, Node, Task, fill_open, open_parameters};
use std::path::Path;

/// Two open parameters in one step written against the order `open_parameters` lists
/// them in (by name), an open parameter in a loop body and in an `else`, and `"?"`
/// where no parameter is: in a comment and in a description.
const TEXT: &str = r#"name = "t"
description = 'write to = "?" for a value to teach'
# to = "?" in a comment is no parameter

[[step]]
skill = "place-at"
to = "?"           # taught second: `open_parameters` lists by name
at = '?'

[[step]]
foreach = { kind = "box", at = "SHELF-1" }
as = "b"
[[step.do]]
skill = "pick-up"
object = "?b"
[[step.do]]
skill = "drive-to"
to = "?"

[[step]]
if = "(robot-at robot SHELF-1)"
then = [{ skill = "drive-to", to = "SHELF-2" }]
else = [{ skill = "drive-to", to = "?" }]
"#;

#[test]
fn taught_values_fill_exactly_the_open_parameters_in_their_order() {
    let path = Path::new("t.toml");
    let task = Task::parse(TEXT, path).unwrap();
    let open = open_parameters(&task.steps, &Library::default());
    let listed: Vec<(&str, &str)> = open
        .iter()
        .map(|o| (o.step.as_str(), o.parameter.as_str()))
        .collect();
    assert_eq!(
        listed,
        [("1", "at"), ("1", "to"), ("2.2", "to"), ("3.else.1", "to")]
    );
    let values = [
        Some("A\"B".to_string()),
        Some("TO-1".to_string()),
        None,
        Some("TO-3".to_string()),
    ];
    let filled = fill_open(TEXT, &open, &values);
    let again = Task::parse(&filled, path).unwrap();
    // Only the one left `None` is still open.
    let still: Vec<(String, String)> = open_parameters(&again.steps, &Library::default())
        .into_iter()
        .map(|o| (o.step, o.parameter))
        .collect();
    assert_eq!(still, [("2.2".to_string(), "to".to_string())]);
    // A value is written as TOML reads it back, quotes and all.
    let Node::Step(first) = &again.steps[0] else {
        panic!("step 1 is a skill call")
    };
    assert_eq!(
        first.args,
        [
            ("at".to_string(), ArgSpec::Entity("A\"B".into())),
            ("to".to_string(), ArgSpec::Entity("TO-1".into()))
        ]
    );
    assert!(
        filled.contains(r#"to = "TO-1"           # taught second"#),
        "{filled}"
    );
    assert!(filled.contains(r#"else = [{ skill = "drive-to", to = "TO-3" }]"#));
    // Every other `"?"` and every comment is as it was.
    for kept in [
        r#"description = 'write to = "?" for a value to teach'"#,
        r#"# to = "?" in a comment is no parameter"#,
        r#"object = "?b""#,
    ] {
        assert!(filled.contains(kept), "{kept} changed: {filled}");
    }
    assert_eq!(filled.lines().count(), TEXT.lines().count());
}
