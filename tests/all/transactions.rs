//! World-model writes commit when a call returns and are discarded when it traps.

use skillhost_runtime::{Argument, Outcome};
use skillhost_tests::{execute, test_context};
use skillhost_world::{Change, View};

#[test]
fn a_change_made_before_a_trap_is_not_committed() {
    let (ctx, _) = test_context();
    let before = ctx.world.read().get("BOX-1").unwrap().clone();
    let run = execute(
        &ctx,
        "hostile_panic",
        &[Argument::entity("target", "BOX-1")],
    );
    assert!(
        matches!(run.outcome, Outcome::Aborted { .. }),
        "{}",
        run.outcome
    );
    let world = ctx.world.read();
    let after = world.get("BOX-1").unwrap();
    // check-preconditions returned, so its write committed ...
    assert_eq!(after.attribute("checked"), Some(&true.into()));
    // ... execute trapped, so neither of its writes did.
    assert_eq!(after.attribute("scribbled"), None);
    assert_eq!(after.pose, before.pose);
    assert_eq!(
        run.committed,
        vec![Change::SetAttribute {
            id: "BOX-1".into(),
            name: "checked".into(),
            value: true.into()
        }]
    );
}
