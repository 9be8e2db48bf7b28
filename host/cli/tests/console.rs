//! The web console in a real headless Chromium against a real `skillhost serve` with
//! real skill components: uploads by drag and drop, the kanban sequence built by
//! dragging and by clicking the map, saved, reloaded and run to 7/7, a run aborted,
//! read-only tokens, keyboard reachability and labels. Screenshots of every view go to
//! target/console-screenshots/.

mod support;

use fantoccini::actions::{
    InputSource, KeyAction, KeyActions, MOUSE_BUTTON_LEFT, MouseActions, PointerAction,
};
use parking_lot::Mutex;
use skillhost_tests::plugin;
use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use support::browser::Browser;
use support::{Server, agent, call, serve_logged};

/// One browser at a time: the machine has two cores.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Runs one browser test; when it fails, prints the end of its host's log.
fn browser_test<F: std::future::Future<Output = ()>>(f: impl FnOnce() -> F) {
    let _one = ONE_AT_A_TIME.lock();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| runtime.block_on(f())));
    if let Err(panic) = outcome {
        let log = std::fs::read_to_string(log_path()).unwrap_or_default();
        let tail: Vec<&str> = log.lines().rev().take(60).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        eprintln!("--- the end of the host's log ---\n{}", tail.join("\n"));
        std::panic::resume_unwind(panic);
    }
}

/// Where this test's host writes its standard error: target/console-logs/TEST.log
/// (tests run on a thread named after them).
fn log_path() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/console-logs");
    std::fs::create_dir_all(&dir).unwrap();
    let name = std::thread::current()
        .name()
        .unwrap_or("test")
        .replace("::", "-");
    dir.join(format!("{name}.log"))
}

/// A host with robot `profile` in the logistics scenario, its log in [`log_path`].
fn host(profile: &str, extra: &[&str]) -> Server {
    serve_logged(profile, extra, &log_path())
}

/// Drops `bytes` as a file called `name` onto the element `css`, as a file dragged
/// from the desktop arrives (a WebDriver cannot drag from outside the page).
async fn drop_file(b: &Browser, css: &str, name: &str, bytes: &[u8]) {
    let script = "const [css, name, bytes] = arguments;
        const file = new File([new Uint8Array(bytes)], name, { type: 'application/wasm' });
        const dt = new DataTransfer();
        dt.items.add(file);
        const zone = document.querySelector(css);
        for (const type of ['dragenter', 'dragover', 'drop']) {
          zone.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
        }";
    b.eval_with(
        script,
        vec![css.into(), name.into(), serde_json::json!(bytes)],
    )
    .await;
}

/// Drags the element `from` onto the element `to` with the mouse (pointer events).
async fn drag(b: &Browser, from: &str, to: &str, dy: f64) {
    let (source, target) = (b.find(from).await, b.find(to).await);
    let mouse = MouseActions::new("mouse".into())
        .then(PointerAction::MoveToElement {
            element: source,
            duration: None,
            x: 0.0,
            y: 0.0,
        })
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(PointerAction::MoveBy {
            duration: Some(std::time::Duration::from_millis(100)),
            x: 20.0,
            y: 10.0,
        })
        .then(PointerAction::MoveToElement {
            element: target,
            duration: Some(std::time::Duration::from_millis(200)),
            x: 0.0,
            y: dy,
        })
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    b.client.perform_actions(mouse).await.unwrap();
}

/// The skill names of the task's steps, in order.
async fn steps(b: &Browser) -> Vec<String> {
    let v = b
        .eval(
            "return [...document.querySelectorAll('#task-steps > li')].map(li => li.dataset.skill)",
        )
        .await;
    serde_json::from_value(v).unwrap()
}

async fn select(b: &Browser, css: &str, value: &str) {
    b.find(css)
        .await
        .select_by_value(value)
        .await
        .unwrap_or_else(|e| panic!("`{css}` = {value}: {e}"));
}

#[test]
fn a_dropped_skill_becomes_active_and_a_rejected_upload_shows_the_apis_error() {
    browser_test(|| async {
        // A conformance gate with one case for the skill dropped.
        let gate =
            std::env::temp_dir().join(format!("skillhost-console-gate-{}", std::process::id()));
        std::fs::create_dir_all(&gate).unwrap();
        std::fs::write(
            gate.join("versioned.toml"),
            "skill = \"versioned\"\n[[case]]\nname = \"answers\"\nscenario = \"logistics\"\n\
             call = { at = \"WORKSTATION\" }\nexpect = \"success\"\nreason = \"version 1\"\n",
        )
        .unwrap();
        let s = host(
            "pr2",
            &["--no-cache", "--empty", "--gate", gate.to_str().unwrap()],
        );
        let b = Browser::start().await;
        b.open(&s.url).await;
        // Not part of a fleet: no Fleet tab.
        assert_eq!(
            b.eval("return document.getElementById('tab-fleet').hidden")
                .await,
            true
        );
        b.click("#tab-skills").await;
        let good = std::fs::read(plugin("versioned_v1")).unwrap();
        drop_file(&b, "#drop-skill", "versioned_v1.wasm", &good).await;
        b.wait_for(
            "versioned 1.0.0 to be active",
            "const r = document.querySelector('tr[data-skill=versioned] .active-version');
             return !!r && r.textContent === '1.0.0'",
        )
        .await;
        assert!(
            b.text("#upload-result")
                .await
                .contains("loaded versioned 1.0.0 (active)")
        );
        // Its detail: the descriptor and the conformance result on this profile, which
        // the button checks again.
        b.click("tr[data-skill=versioned] button.link").await;
        let passed = "return document.getElementById('skill-detail').textContent.includes('passed: passed 1 conformance case(s) on pr2')";
        b.wait_for("the conformance result", passed).await;
        b.eval("document.querySelector('#skill-detail h2').dataset.old = 'yes'")
            .await;
        b.click("button[aria-label='Run the conformance cases of versioned 1.0.0']")
            .await;
        b.wait_for(
            "the check to be shown again",
            "const h = document.querySelector('#skill-detail h2'); return !!h && !h.dataset.old && h.parentNode.textContent.includes('passed 1 conformance')",
        )
        .await;
        b.screenshot("skills").await;
        let _ = std::fs::remove_dir_all(&gate);
        // Bytes that are no component: the API's own refusal, word for word.
        let bad = b"\0asm\x0d\0\x01\0this is not a component".to_vec();
        drop_file(&b, "#drop-skill", "broken.wasm", &bad).await;
        b.wait_for(
            "the refusal",
            "return document.getElementById('upload-result').className === 'error'",
        )
        .await;
        let shown = b.text("#upload-result").await;
        let (status, direct) = call(agent().post(format!("{}/skills", s.url)).send(&bad[..]));
        assert_eq!(status, 422, "{direct}");
        let message = direct["error"]["message"].as_str().unwrap();
        assert!(
            shown.contains("broken.wasm was refused") && shown.contains(message),
            "shown: {shown}\nthe API: {message}"
        );
        b.screenshot("skills-refused").await;
    });
}

/// The kanban steps: skill and the parameters given from the lists ("?" left open:
/// the host binds the held box itself). Step 5's object is clicked on the map.
const KANBAN: [(&str, &[(&str, &str)]); 7] = [
    ("drive-to", &[("to", "WORKSTATION")]),
    ("pick-from", &[("from", "WORKSTATION")]),
    ("drive-to", &[("to", "SHELF-2")]),
    ("place-at", &[("object", "?"), ("to", "SHELF-2")]),
    ("pick-up", &[]),
    ("drive-to", &[("to", "WORKSTATION")]),
    ("place-at", &[("object", "?"), ("to", "WORKSTATION")]),
];

#[test]
fn the_kanban_sequence_is_dragged_together_taught_on_the_map_saved_reloaded_and_run_to_seven_of_seven()
 {
    browser_test(|| async {
        let s = host("little-helper", &["--no-cache"]);
        let b = Browser::start().await;
        b.open(&s.url).await;
        // The robot and, around its arm's mount, how far the arm reaches.
        let r = b
            .eval("const c = document.querySelector('#map .reach'); return c ? Number(c.getAttribute('r')) : 0")
            .await;
        assert!((0.6..1.3).contains(&r.as_f64().unwrap()), "reach {r}");
        b.screenshot("world").await;
        b.click("#tab-sequence").await;
        // Each skill dragged from the palette to the end of the task.
        for (k, (skill, _)) in KANBAN.iter().enumerate() {
            let target = if k == 0 {
                "#task-steps"
            } else {
                "#task-steps > li:last-child"
            };
            drag(
                &b,
                &format!(".palette-item[data-skill='{skill}']"),
                target,
                30.0,
            )
            .await;
            b.wait_for(
                &format!("step {} ({skill})", k + 1),
                &format!(
                    "return document.querySelectorAll('#task-steps > li').length === {}",
                    k + 1
                ),
            )
            .await;
        }
        let want: Vec<String> = KANBAN.iter().map(|(s, _)| s.to_string()).collect();
        assert_eq!(steps(&b).await, want);
        // Reordering: step 2 dragged above step 1 by its handle, then moved back with
        // its ↓ button.
        drag(
            &b,
            "#task-steps > li:nth-child(2) .handle",
            "#task-steps > li:nth-child(1)",
            -15.0,
        )
        .await;
        b.wait_for(
            "the reorder",
            "return document.querySelector('#task-steps > li').dataset.skill === 'pick-from'",
        )
        .await;
        b.click("#task-steps > li:nth-child(1) button[aria-label='Move step 1 down']")
            .await;
        b.wait_for(
            "the move back",
            "return document.querySelector('#task-steps > li').dataset.skill === 'drive-to'",
        )
        .await;
        assert_eq!(steps(&b).await, want);
        for (k, (_, params)) in KANBAN.iter().enumerate() {
            for (p, v) in params.iter() {
                select(&b, &format!("#step-{k}-{p}"), v).await;
            }
        }
        // Step 5's box by clicking it on the map: the empty one on SHELF-2.
        b.click("button[aria-label='Pick object of step 5 on the map']")
            .await;
        b.wait_for(
            "the map",
            "return !document.getElementById('view-world').hidden",
        )
        .await;
        b.click("#map [data-entity='BOX-1']").await;
        b.wait_for("the pick", "return !document.getElementById('view-sequence').hidden && document.getElementById('step-4-object').value === 'BOX-1'").await;
        b.find("#task-name").await.clear().await.unwrap();
        b.type_into("#task-name", "kanban-console").await;
        b.click("#task-check").await;
        b.wait_for(
            "the check",
            "return document.getElementById('task-result').textContent.includes('checks out')",
        )
        .await;
        let file = b
            .eval("return document.getElementById('task-toml').value")
            .await;
        let file = file.as_str().unwrap().to_string();
        // The console's file runs as it is with `skillhost run`'s parser.
        skillhost_tasks::Task::parse(&file, std::path::Path::new("console.toml"))
            .unwrap_or_else(|e| panic!("{e}\n{file}"));
        assert!(file.contains("object = \"BOX-1\""), "{file}");
        b.screenshot("sequence").await;
        // Saved, the page reloaded (nothing kept but the browser's storage), loaded back.
        b.click("#task-save").await;
        b.client.refresh().await.unwrap();
        b.wait_ready().await;
        b.click("#tab-sequence").await;
        assert!(steps(&b).await.is_empty());
        select(&b, "#task-saved", "kanban-console").await;
        b.click("#task-load").await;
        b.wait_for(
            "the loaded task",
            "return document.querySelectorAll('#task-steps > li').length === 7",
        )
        .await;
        let again = b
            .eval("return document.getElementById('task-toml').value")
            .await;
        assert_eq!(again.as_str().unwrap(), file);
        // Run it and watch the live report reach 7/7.
        b.click("#task-run").await;
        b.wait_for(
            "the run to succeed",
            "return document.getElementById('run-state').textContent.startsWith('succeeded')",
        )
        .await;
        assert_eq!(b.text("#run-progress").await, "7/7 steps");
        assert_eq!(
            b.eval("return document.querySelectorAll('#run-steps li.ok').length")
                .await,
            7
        );
        b.screenshot("control").await;
        // The simulator's truth agrees: BOX-1 stands on the workstation.
        let (_, truth) = call(agent().get(format!("{}/truth", s.url)).call());
        let box1 = truth["items"]
            .as_array()
            .unwrap()
            .iter()
            .find(|i| i["id"] == "BOX-1")
            .unwrap();
        let y = box1["pose"]["translation"][1].as_f64().unwrap();
        assert!(
            (y - 4.5).abs() < 0.2,
            "BOX-1 is at y = {y}, not on the workstation"
        );
        b.click("#tab-world").await;
        b.click("#show-truth").await;
        // After the run the map shows the model as it is now, which agrees with the
        // truth, and the path the robot drove.
        b.wait_for(
            "the model and the truth to agree",
            "return document.getElementById('world-diff').textContent === 'the model agrees with the truth'",
        )
        .await;
        let box1 = b
            .eval("const r = document.querySelector(\"#map [data-entity='BOX-1']\"); return r.getAttribute('transform')")
            .await;
        assert!(
            box1.as_str().unwrap().contains("translate(1."),
            "BOX-1 drawn at {box1}"
        );
        assert_eq!(
            b.eval("return document.querySelectorAll('#map .trail').length")
                .await,
            1
        );
        b.screenshot("world-truth").await;
        b.click("#tab-runs").await;
        b.wait_for(
            "the history",
            "return document.querySelectorAll('#runs-table tbody tr').length >= 1",
        )
        .await;
        b.screenshot("runs").await;
    });
}

/// The published sorting goal: a plan of thirteen skills, long enough to abort.
const SORTED: &str = "(and (hand-empty) (forall (?b - box) (and (imply (empty ?b) (at ?b SHELF-1)) (imply (not (empty ?b)) (at ?b SHELF-2)))))";

#[test]
fn a_goal_run_is_aborted_from_the_control_view() {
    browser_test(|| async {
        // Ten times real time: the 13 skills take about 8 s.
        let s = host("pr2", &["--no-cache", "--pace", "10"]);
        let b = Browser::start().await;
        b.open(&s.url).await;
        b.click("#tab-control").await;
        b.type_into("#goal", SORTED).await;
        b.click("#run-goal").await;
        b.wait_for(
            "the first step",
            "return document.querySelectorAll('#run-steps li').length >= 1",
        )
        .await;
        b.click("#run-abort").await;
        b.wait_for(
            "the run to end",
            "const t = document.getElementById('run-state').textContent; return !!t && !t.startsWith('queued') && !t.startsWith('running')",
        )
        .await;
        let state = b.text("#run-state").await;
        assert!(state.starts_with("cancelled"), "{state}");
        let id = b.text("#run-id").await;
        let (_, run) = call(
            agent()
                .get(format!("{}/runs/{}", s.url, id.trim_start_matches('#')))
                .call(),
        );
        assert_eq!(run["state"], "cancelled", "{run}");
        let done = b
            .eval("return document.querySelectorAll('#run-steps li').length")
            .await;
        assert!(done.as_u64().unwrap() < 13, "aborted after {done} steps");
        b.screenshot("control-aborted").await;
    });
}

#[test]
fn a_read_only_token_shows_the_views_without_the_buttons_that_change_anything() {
    browser_test(|| async {
        let dir = std::env::temp_dir().join(format!("skillhost-console-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tokens = dir.join("tokens");
        std::fs::write(
            &tokens,
            "read-only rrrrrrrrrrrrrrrrrrrrrrrr dashboard\noperator oooooooooooooooooooooooo ops\n",
        )
        .unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            std::fs::set_permissions(&tokens, std::fs::Permissions::from_mode(0o600)).unwrap();
        }
        let s = host(
            "pr2",
            &["--no-cache", "--token-file", tokens.to_str().unwrap()],
        );
        let b = Browser::start().await;
        b.client.goto(&s.url).await.unwrap();
        // The page asks for a token.
        b.wait_for(
            "the token dialog",
            "return document.getElementById('token-dialog').open",
        )
        .await;
        b.type_into("#token", "rrrrrrrrrrrrrrrrrrrrrrrr").await;
        b.click("#token-form button[type=submit]").await;
        b.wait_ready().await;
        assert!(b.text("#identity").await.contains("read-only (dashboard)"));
        // Every view is there, with what it shows; nothing that changes anything is.
        b.click("#tab-skills").await;
        b.wait_for(
            "the skills",
            "return document.querySelectorAll('#skills-table tbody tr').length === 8",
        )
        .await;
        for css in ["#drop-skill", "#skills-table tbody button[data-changes]"] {
            let shown = b
                .eval(&format!("return [...document.querySelectorAll('{css}')].some(e => e.offsetParent !== null)"))
                .await;
            assert_eq!(shown, false, "{css} is shown to a read-only caller");
        }
        b.click("#tab-sequence").await;
        for css in ["#task-run", "#task-check"] {
            assert!(!b.shown(css).await, "{css}");
        }
        b.click("#tab-control").await;
        assert!(!b.shown("#run-goal").await);
        b.screenshot("read-only").await;
        // The operator's token brings the buttons back.
        b.eval("sessionStorage.setItem('skillhost-token', 'oooooooooooooooooooooooo')")
            .await;
        b.client.refresh().await.unwrap();
        b.wait_ready().await;
        b.click("#tab-control").await;
        assert!(b.shown("#run-goal").await);
        let _ = std::fs::remove_dir_all(&dir);
    });
}

#[test]
fn every_control_is_reachable_by_keyboard_and_every_input_has_a_label() {
    browser_test(|| async {
        let s = host("pr2", &["--no-cache"]);
        let b = Browser::start().await;
        b.open(&s.url).await;
        // A task with a step, so that its controls exist.
        b.click("#tab-sequence").await;
        // Enter: added without a mouse.
        b.type_into(".palette-item[data-skill='drive-to']", "\u{E007}")
            .await;
        b.wait_for(
            "the step",
            "return document.querySelectorAll('#task-steps > li').length === 1",
        )
        .await;
        for view in ["world", "skills", "sequence", "control", "runs"] {
            b.click(&format!("#tab-{view}")).await;
            let problems = b
                .eval(
                    "const out = [];
                     const view = document.querySelector('[role=tabpanel]:not([hidden])');
                     for (const e of view.querySelectorAll('button, input, select, textarea, [tabindex]')) {
                       if (e.offsetParent === null) continue;
                       const name = e.id || e.textContent.trim() || e.outerHTML.slice(0, 60);
                       if (e.tabIndex < 0 && !e.closest('#map')) out.push('not focusable: ' + name);
                       if (['INPUT', 'SELECT', 'TEXTAREA'].includes(e.tagName)
                           && e.labels.length === 0 && !e.getAttribute('aria-label')) out.push('no label: ' + name);
                       if (e.tagName === 'BUTTON' && !e.textContent.trim() && !e.getAttribute('aria-label')) out.push('no name: ' + name);
                     }
                     return out;",
                )
                .await;
            assert_eq!(problems, serde_json::json!([]), "the {view} view");
        }
        // The tabs: arrow keys move between them.
        b.click("#tab-world").await;
        b.type_into("#tab-world", "\u{E014}").await; // →
        b.wait_for("the skills tab", "return !document.getElementById('view-skills').hidden && document.activeElement.id === 'tab-skills'").await;
        // Tab moves focus through the page's controls, away from the tabs.
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..12 {
            let tab = KeyActions::new("keys".into())
                .then(KeyAction::Down { value: '\u{E004}' })
                .then(KeyAction::Up { value: '\u{E004}' });
            b.client.perform_actions(tab).await.unwrap();
            let id = b
                .eval("return document.activeElement.id || document.activeElement.tagName")
                .await;
            seen.insert(id.as_str().unwrap_or("").to_string());
        }
        assert!(seen.len() >= 4, "Tab reached only {seen:?}");
    });
}

#[test]
fn the_kanban_task_is_taught_in_the_teach_view_by_the_simulated_instructor_and_run() {
    browser_test(|| async {
        // Twenty times real time: the teaching takes about 2.5 s, the run as long.
        let s = host("little-helper", &["--no-cache", "--pace", "20"]);
        let b = Browser::start().await;
        b.open(&s.url).await;
        // The sequence: the kanban task with its places and box left open.
        b.click("#tab-sequence").await;
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let task = root.join("examples/tasks/kanban-teach.toml");
        b.type_into("#task-file", task.canonicalize().unwrap().to_str().unwrap())
            .await;
        b.wait_for(
            "the task",
            "return document.querySelectorAll('#task-steps > li').length === 7",
        )
        .await;
        // Teach: the instructor steps up at (2.5, 2.9) and plays the published part.
        b.click("#tab-teach").await;
        for (css, v) in [("#teach-x", "2.5"), ("#teach-y", "2.9")] {
            b.type_into(css, v).await;
        }
        b.click("#teach-start").await;
        b.wait_for(
            "the teaching",
            "return document.getElementById('teach-expecting').textContent === 'attention'",
        )
        .await;
        assert!(
            b.text("#teach-title")
                .await
                .starts_with("Parameter 1 of 7: to (location) of step 1, drive-to")
        );
        let script = std::fs::read_to_string(root.join("examples/teach/kanban.toml")).unwrap();
        b.eval_with(
            "document.getElementById('teach-script').value = arguments[0]",
            vec![script.into()],
        )
        .await;
        b.click("#teach-play").await;
        // Mid-teaching: the bars move and the last pointing's ray is on the map.
        b.wait_for("a counter above zero", "return [...document.querySelectorAll('#teach-counters meter')].some(m => m.value > 0.2)").await;
        b.wait_for(
            "a pointing",
            "return document.getElementById('teach-pointing').textContent.includes('WORKSTATION')",
        )
        .await;
        b.screenshot("teach").await;
        assert_eq!(
            b.eval("return document.querySelectorAll('#map .ray').length")
                .await,
            1
        );
        b.wait_for(
            "the teaching to be saved",
            "return !document.getElementById('teach-use').hidden",
        )
        .await;
        let log = b.text("#teach-log").await;
        assert!(
            log.contains("redo SHELF-1") || log.contains("redo"),
            "{log}"
        );
        b.screenshot("teach-saved").await;
        // The taught task goes back to the sequence and runs to 7/7.
        b.click("#teach-use").await;
        b.wait_for(
            "the taught sequence",
            "return !document.getElementById('view-sequence').hidden",
        )
        .await;
        let file = b
            .eval("return document.getElementById('task-toml').value")
            .await;
        let file = file.as_str().unwrap();
        assert!(!file.contains("\"?\""), "{file}");
        assert!(
            file.contains("object = \"BOX-1\"") && file.contains("to = \"SHELF-2\""),
            "{file}"
        );
        b.click("#task-run").await;
        b.wait_for(
            "the run to succeed",
            "return document.getElementById('run-state').textContent.startsWith('succeeded')",
        )
        .await;
        assert_eq!(b.text("#run-progress").await, "7/7 steps");
        // What the teaching took, in simulated time, next to the published 2–7.5 min.
        let (_, v) = call(agent().get(format!("{}/teach", s.url)).call());
        let t = v["t"].as_f64().unwrap();
        assert!((20.0..450.0).contains(&t), "taught in {t} s");
    });
}

#[test]
fn the_fleet_view_shows_the_hosts_their_versions_and_the_rollout() {
    use support::fleet_cli::{fleet, live_hosts};
    browser_test(|| async {
        let nats = support::nats::Nats::start("console-fleet");
        let s = host(
            "little-helper",
            &[
                "--no-cache",
                "--empty",
                "--fleet",
                &nats.url,
                "--robot-id",
                "lh-console",
                "--labels",
                "site=hall-2",
            ],
        );
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
        while live_hosts(&nats.url) < 1 {
            assert!(
                std::time::Instant::now() < deadline,
                "the host did not join"
            );
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
        let v1 = plugin("versioned_v1");
        let (code, out, err) = fleet(&nats.url, &["publish", v1.to_str().unwrap()]);
        assert_eq!(code, 0, "{out}{err}");
        let (code, out, err) = fleet(
            &nats.url,
            &[
                "rollout",
                "versioned@1.0.0",
                "--canary",
                "0",
                "--waves",
                "100%",
            ],
        );
        assert_eq!(code, 0, "{out}{err}");
        let b = Browser::start().await;
        b.open(&s.url).await;
        b.click("#tab-fleet").await;
        b.wait_for(
            "the host on version 1.0.0",
            "const r = document.querySelector(\"#fleet-hosts tr[data-host='lh-console'][data-live='true']\");
             return !!r && r.textContent.includes('versioned 1.0.0') && r.textContent.includes('site=hall-2')
               && r.textContent.includes('little-helper')",
        )
        .await;
        b.wait_for(
            "the completed rollout",
            "const r = document.querySelector('#fleet-rollouts tbody tr');
             return !!r && r.dataset.state === 'completed' && r.textContent.includes('versioned@1.0.0')",
        )
        .await;
        b.screenshot("fleet").await;
        // The view keeps reading: a host that joins shows up without a reload.
        let other = host(
            "pr2",
            &[
                "--no-cache",
                "--empty",
                "--fleet",
                &nats.url,
                "--robot-id",
                "pr2-console",
            ],
        );
        b.wait_for(
            "the second host",
            "return !!document.querySelector(\"#fleet-hosts tr[data-host='pr2-console']\")",
        )
        .await;
        drop(other);
    });
}
