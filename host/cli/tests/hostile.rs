//! The hostile suite against a real `skillhost serve --state DIR`: every attack on the
//! host's bounds, as a stranger would send it, through the API. After each one the
//! host must have answered `/health` throughout, its world model must be unchanged,
//! its memory back near where it was; after all of them the next normal task succeeds
//! and `skillhost state check` finds the state directory clean.

mod support;

use skillhost_tests::plugin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use support::{Server, agent, call, wait_run};

/// Resident memory of process `pid` [KiB].
fn rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap()
}

/// Peak resident memory of process `pid` since the last [`reset_peak`] [KiB].
fn peak_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap()
}

/// Starts a new peak-memory measurement of `pid` (Linux: `clear_refs` 5).
fn reset_peak(pid: u32) {
    let _ = std::fs::write(format!("/proc/{pid}/clear_refs"), "5");
}

/// What one attack cost the host.
struct Cost {
    /// From the first request to the attack's answer.
    contained: Duration,
    /// `/health` latencies while it ran, sorted.
    health: Vec<Duration>,
    /// Peak and after-attack resident memory [KiB].
    peak: u64,
    after: u64,
}

impl Cost {
    fn p99(&self) -> Duration {
        self.health[(self.health.len() * 99 / 100).min(self.health.len() - 1)]
    }
    fn worst(&self) -> Duration {
        *self.health.last().unwrap()
    }
}

/// Runs `attack` while polling `/health` every 10 ms; returns its result and cost.
fn measured<R>(s: &Server, attack: impl FnOnce() -> R) -> (R, Cost) {
    let pid = s.child.id();
    reset_peak(pid);
    let stop = Arc::new(AtomicBool::new(false));
    let url = format!("{}/health", s.url);
    let flag = stop.clone();
    let poller = std::thread::spawn(move || {
        let a = agent();
        let mut samples = Vec::new();
        // At least one sample, however quick the attack.
        loop {
            let t = Instant::now();
            let (status, _) = call(a.get(&url).call());
            assert_eq!(status, 200);
            samples.push(t.elapsed());
            if flag.load(Ordering::Relaxed) {
                break samples;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    });
    let started = Instant::now();
    let r = attack();
    let contained = started.elapsed();
    stop.store(true, Ordering::Relaxed);
    let mut health = poller.join().unwrap();
    health.sort();
    let cost = Cost {
        contained,
        health,
        peak: peak_kib(pid),
        after: rss_kib(pid),
    };
    (r, cost)
}

fn world(s: &Server) -> serde_json::Value {
    let (status, w) = call(agent().get(format!("{}/world", s.url)).call());
    assert_eq!(status, 200);
    w
}

fn submit(s: &Server, task: &str) -> u64 {
    let (status, r) = call(
        agent()
            .post(format!("{}/tasks", s.url))
            .send(task.as_bytes()),
    );
    assert_eq!(status, 202, "{r}");
    r["id"].as_u64().unwrap()
}

fn attack_task(mode: u32) -> String {
    format!(
        "name = \"attack-{mode}\"\n[[step]]\nskill = \"hostile-bounds\"\ntarget = \"BOX-1\"\nmode = {mode}\n"
    )
}

fn upload(s: &Server, bytes: &[u8]) -> (u16, serde_json::Value) {
    call(
        agent()
            .post(format!("{}/skills?activate=true", s.url))
            .send(bytes),
    )
}

#[test]
fn no_attack_crashes_wedges_or_corrupts_a_serving_host() {
    attack_all(env!("CARGO_BIN_EXE_skillhost").as_ref());
}

/// The same attacks on a release build, where memory and timing are what users get
/// (a release host fills memory faster than a debug one).
#[test]
fn no_attack_crashes_wedges_or_corrupts_a_serving_release_host() {
    if let Some(bin) = support::release_bin() {
        attack_all(&bin);
    }
}

/// Every attack on a `serve` run from `bin`.
fn attack_all(bin: &std::path::Path) {
    eprintln!("attacking {}", bin.display());
    let dir = tempdir();
    let s = support::serve_bin(
        bin,
        "pr2",
        &["--no-cache", "--state", dir.to_str().unwrap()],
        std::process::Stdio::null(),
    );
    let pid = s.child.id();
    let (status, r) = upload(&s, &std::fs::read(plugin("hostile_bounds")).unwrap());
    assert_eq!(status, 201, "{r}");
    let before = world(&s);
    let rss_before = rss_kib(pid);
    let mut costs: Vec<(String, Cost)> = Vec::new();

    // Floods that stop at a limit: the run fails with the limit's message.
    for (mode, expect) in [
        (3, "more than 10000 primitive calls in one execution"),
        (4, "text value of `junk-0` is 1048576 bytes long"),
        (5, "an execution may add at most 1000 entities"),
        (6, "more than 10000 world-model changes in one call"),
        (10, "farther than 10000 m"),
        (11, "more than 100000 host calls in one execution"),
        (12, "footprint would leave the floor"),
        (14, "would hold"),
        (15, "the world model would hold"),
    ] {
        let (run, cost) = measured(&s, || wait_run(&s, submit(&s, &attack_task(mode))));
        assert_eq!(run["state"], "failed", "mode {mode}: {run}");
        assert!(run.to_string().contains(expect), "mode {mode}: {run}");
        assert_eq!(world(&s), before, "mode {mode} changed the world model");
        costs.push((format!("hostile-bounds mode {mode}: {expect}"), cost));
    }

    // An entity placed far out cannot be attached to the robot (the next drive would
    // carry it out of the world); the entity itself stays, unattached.
    let run = wait_run(&s, submit(&s, &attack_task(13)));
    assert_eq!(run["state"], "failed", "{run}");
    assert!(
        run.to_string()
            .contains("what carries an entity is within 10 m"),
        "{run}"
    );
    assert_eq!(world(&s)["relations"], before["relations"]);
    let before = world(&s);

    // Six `foreach` nested over every entity: the run stops at the task's action
    // limit instead of growing its report for hours.
    let mut nest = String::from("name = \"nest\"\n");
    let mut table = String::from("step");
    for k in 0..6 {
        nest.push_str(&format!(
            "[[{table}]]\nforeach = {{ kind = \"entity\" }}\nas = \"e{k}\"\n"
        ));
        table.push_str(".do");
    }
    nest.push_str(&format!("[[{table}]]\nif = \"(not (hand-empty))\"\n[[{table}.then]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n"));
    let (run, cost) = measured(&s, || wait_run(&s, submit(&s, &nest)));
    assert_eq!(run["state"], "failed", "{run}");
    assert!(
        run.to_string()
            .contains("more than 10000 control-flow decisions"),
        "{run}"
    );
    costs.push(("six nested foreach over every entity".into(), cost));

    // Two 16 000-step task files checked at once: linear, off the async workers (the
    // host answers /health throughout, see the costs below).
    let long = format!(
        "name = \"long\"\n{}",
        "[[step]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n".repeat(16_000)
    );
    let (checked, cost) = measured(&s, || {
        std::thread::scope(|scope| {
            let hands: Vec<_> = (0..2)
                .map(|_| {
                    scope.spawn(|| {
                        call(
                            agent()
                                .post(format!("{}/tasks?check=true", s.url))
                                .send(long.as_bytes()),
                        )
                    })
                })
                .collect();
            hands
                .into_iter()
                .map(|h| h.join().unwrap())
                .collect::<Vec<_>>()
        })
    });
    for (status, r) in &checked {
        assert_eq!((*status, r["steps"].as_u64()), (200, Some(16_000)), "{r}");
    }
    costs.push(("two 16 000-step task files checked at once".into(), cost));

    // A failed run's kept trace is bounded, and says what it left out.
    let id = submit(&s, &attack_task(11));
    assert_eq!(wait_run(&s, id)["state"], "failed");
    let (status, list) = call(agent().get(format!("{}/runs/{id}/traces", s.url)).call());
    assert_eq!(status, 200, "{list}");
    let kept = &list[0];
    assert!(kept["events"].as_u64().unwrap() <= 10_000, "{kept}");
    assert!(kept["truncated"]["events"].as_u64().unwrap() > 0, "{kept}");

    // Sleeping an hour in execute: cancelled, it ends at once, and the next task is not
    // held up behind it.
    let (run, cost) = measured(&s, || {
        let id = submit(&s, &attack_task(1));
        std::thread::sleep(Duration::from_millis(300));
        let cancelled_at = Instant::now();
        let (status, _) = call(
            agent()
                .post(format!("{}/runs/{id}/cancel", s.url))
                .send_empty(),
        );
        assert_eq!(status, 200);
        let run = wait_run(&s, id);
        (run, cancelled_at.elapsed())
    });
    let (run, to_end) = run;
    assert_eq!(run["state"], "cancelled", "{run}");
    assert!(
        to_end < Duration::from_secs(3),
        "ended {to_end:?} after cancel"
    );
    assert_eq!(world(&s), before);
    eprintln!("an hour's sleep in execute ended {to_end:?} after the cancel");
    costs.push((
        "sleep an hour in execute, cancelled after 300 ms".into(),
        cost,
    ));

    // Uploads the host must refuse without compiling for minutes or holding a thread.
    let sleepy = std::fs::read(plugin("hostile_sleepy_describe")).unwrap();
    let deep = std::fs::read(plugin("hostile_deep_descriptor")).unwrap();
    for (what, bytes, expect) in [
        ("upload: describe sleeps an hour", &sleepy, "time budget"),
        ("upload: precondition nested 400 deep", &deep, "nest"),
    ] {
        let ((status, e), cost) = measured(&s, || upload(&s, bytes));
        assert_eq!(status, 422, "{e}");
        assert!(e.to_string().contains(expect), "{e}");
        costs.push((what.into(), cost));
    }

    // A goal nested 100 000 deep: a clear error, not a stack overflow.
    let deep_goal = format!(
        "{}(hand-empty){}",
        "(and ".repeat(100_000),
        ")".repeat(100_000)
    );
    let ((status, e), cost) = measured(&s, || {
        call(
            agent()
                .post(format!("{}/goals", s.url))
                .send_json(serde_json::json!({ "goal": deep_goal })),
        )
    });
    assert!((400..500).contains(&status), "{status} {e}");
    assert!(
        e["error"]["message"]
            .as_str()
            .unwrap_or("")
            .contains("nest"),
        "{e}"
    );
    costs.push(("POST /goals nested 100 000 deep".into(), cost));

    // A skill wide enough to blow up grounding (six entity parameters): the next goal
    // is refused at once, naming it, and the host goes on serving.
    let (status, r) = upload(&s, &std::fs::read(plugin("hostile_wide")).unwrap());
    assert_eq!(status, 201, "{r}");
    let args: String = ["a", "b", "c", "d", "e", "f"]
        .iter()
        .map(|p| format!("{p} = \"BOX-1\"\n"))
        .collect();
    let grow = format!("name = \"grow\"\n[[step]]\nskill = \"hostile-wide\"\n{args}");
    assert_eq!(wait_run(&s, submit(&s, &grow))["state"], "succeeded");
    let (text, cost) = measured(&s, || {
        let (status, g) = call(
            agent()
                .post(format!("{}/goals", s.url))
                .send_json(serde_json::json!({ "goal": "(calibrated WORKSTATION)" })),
        );
        match g["id"].as_u64() {
            Some(id) if status == 202 => wait_run(&s, id).to_string(),
            _ => format!("{status} {g}"),
        }
    });
    assert!(
        text.contains("`hostile-wide` could be called")
            && text.contains("over the planner's limit"),
        "{text}"
    );
    costs.push((
        "a goal with a six-entity-parameter skill loaded".into(),
        cost,
    ));

    // The table docs/reliability.md records (`-- --nocapture`).
    eprintln!(
        "RSS before the attacks: {} MiB\n\n| attack | time to contain | /health p99 | /health worst | RSS peak | RSS after |\n|---|---|---|---|---|---|",
        rss_before / 1024
    );
    for (what, c) in &costs {
        eprintln!(
            "| {what} | {:.0?} | {:.1?} | {:.1?} | {} MiB | {} MiB |",
            c.contained,
            c.p99(),
            c.worst(),
            c.peak / 1024,
            c.after / 1024
        );
    }
    let rss_after = rss_kib(pid);
    for (what, c) in &costs {
        // The host answered throughout (generous on a shared machine: the 50 ms target
        // is measured and recorded in docs/reliability.md, not asserted here).
        assert!(
            c.worst() < Duration::from_secs(1),
            "{what}: {:?}",
            c.worst()
        );
    }
    assert!(
        rss_after < rss_before + 200 * 1024,
        "RSS grew from {rss_before} KiB to {rss_after} KiB"
    );

    // The next normal task succeeds, and the state directory is clean.
    let id = submit(
        &s,
        "name = \"after\"\n[[step]]\nskill = \"drive-to\"\nto = \"SHELF-1\"\n",
    );
    let run = wait_run(&s, id);
    assert_eq!(run["state"], "succeeded", "{run}");
    drop(s);
    let out = std::process::Command::new(bin)
        .args(["state", "check", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn tempdir() -> std::path::PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let d = std::env::temp_dir().join(format!("skillhost-hostile-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
