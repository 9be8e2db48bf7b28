//! The web console, measured in a real headless Chromium against a real `skillhost
//! serve` on loopback (`cargo bench -p skillhost-cli --bench console`; results in
//! docs/benchmarks.md):
//!
//! 1. First paint and time to interactive (the console's `console-ready` mark: every
//!    view has read the host) — the first load of a fresh browser, then reloads with
//!    the assets in the browser's cache.
//! 2. Map update latency at about 30 world changes per second: a task of drives
//!    between two fixtures at a pace that makes about 30 steps a second; for each step,
//!    from the moment the host committed it (the event's `at_ms`) to the second
//!    animation frame after the map first drew that model revision or a later one
//!    (the frame in which it is on screen).

// The tests' helpers (they allow their own unused parts).
#[path = "../tests/support/mod.rs"]
mod support;

use support::browser::Browser;
use support::{Server, agent, call, serve_robot, wait_run};

/// Reloads measured after the first load.
const RELOADS: usize = 10;
/// Steps of the latency run.
const STEPS: usize = 240;
/// Steps per second aimed at.
const RATE: f64 = 30.0;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// (first contentful paint, console-ready) of the page loaded now [ms].
async fn paint_and_ready(b: &Browser) -> (f64, f64) {
    b.wait_ready().await;
    let v = b
        .eval(
            "const p = performance.getEntriesByName('first-contentful-paint')[0];
             const r = performance.getEntriesByName('console-ready')[0];
             return [p ? p.startTime : -1, r ? r.startTime : -1];",
        )
        .await;
    (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

/// A task of `n` drives back and forth between the workstation and the feeder.
fn drives(n: usize) -> String {
    let mut t = String::from("name = \"back and forth\"\n");
    for k in 0..n {
        let to = if k % 2 == 0 { "FEEDER" } else { "WORKSTATION" };
        t.push_str(&format!("[[step]]\nskill = \"drive-to\"\nto = \"{to}\"\n"));
    }
    t
}

/// Simulated seconds per drive, from a run at full speed on a host of its own.
fn seconds_per_drive() -> f64 {
    let s = serve_robot("pr2", &[]);
    let (_, r) = call(agent().post(format!("{}/tasks", s.url)).send(drives(10)));
    let run = wait_run(&s, r["id"].as_u64().unwrap());
    assert_eq!(run["state"], "succeeded", "{run}");
    run["report"]["sim_time"].as_f64().unwrap() / 10.0
}

async fn loads(s: &Server) {
    let b = Browser::start().await;
    b.client.goto(&s.url).await.unwrap();
    let (paint, ready) = paint_and_ready(&b).await;
    println!("first load of a fresh browser: first paint {paint:.0} ms, interactive {ready:.0} ms");
    let mut paints = Vec::new();
    let mut readies = Vec::new();
    for _ in 0..RELOADS {
        b.client.refresh().await.unwrap();
        let (p, r) = paint_and_ready(&b).await;
        paints.push(p);
        readies.push(r);
    }
    paints.sort_by(f64::total_cmp);
    readies.sort_by(f64::total_cmp);
    println!(
        "{RELOADS} reloads: first paint median {:.0} ms (max {:.0}), interactive median {:.0} ms (max {:.0})",
        percentile(&paints, 0.5),
        paints[paints.len() - 1],
        percentile(&readies, 0.5),
        readies[readies.len() - 1],
    );
}

/// What the page records: each step event (host time, revision) and each map drawing
/// (time of the second frame after it, revision drawn).
const RECORDER: &str = "
    window.benchSteps = [];
    window.benchDraws = [];
    const es = new EventSource('/events');
    es.onmessage = (m) => {
      const e = JSON.parse(m.data);
      if (e.type === 'step') window.benchSteps.push([e.at_ms, e.revision]);
    };
    const map = document.getElementById('map');
    new MutationObserver(() => {
      const rev = Number(map.dataset.revision);
      requestAnimationFrame(() => requestAnimationFrame(() => window.benchDraws.push([Date.now(), rev])));
    }).observe(map, { attributes: true, attributeFilter: ['data-revision'] });
    return true;";

async fn latency(s: &Server) {
    let b = Browser::start().await;
    b.open(&s.url).await;
    b.eval(RECORDER).await;
    let (st, r) = call(agent().post(format!("{}/tasks", s.url)).send(drives(STEPS)));
    assert_eq!(st, 202, "{r}");
    let run = wait_run(s, r["id"].as_u64().unwrap());
    assert_eq!(run["state"], "succeeded", "{run}");
    // The last drawing after the last step.
    tokio::time::sleep(std::time::Duration::from_secs(1)).await;
    let steps = b.eval("return window.benchSteps").await;
    let draws = b.eval("return window.benchDraws").await;
    let pairs = |v: &serde_json::Value| -> Vec<(f64, u64)> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|p| (p[0].as_f64().unwrap(), p[1].as_u64().unwrap()))
            .collect()
    };
    let (steps, draws) = (pairs(&steps), pairs(&draws));
    assert_eq!(steps.len(), STEPS, "every step event reached the page");
    let span = (steps[steps.len() - 1].0 - steps[0].0) / 1000.0;
    let mut late: Vec<f64> = steps
        .iter()
        .map(|&(at, rev)| {
            let (t, _) = draws
                .iter()
                .find(|&&(t, drawn)| drawn >= rev && t >= at)
                .expect("every revision drawn");
            t - at
        })
        .collect();
    late.sort_by(f64::total_cmp);
    println!(
        "{STEPS} steps in {span:.1} s ({:.1} steps/s), {} map drawings: latency from the host's commit \
         to the frame on screen median {:.0} ms, p95 {:.0} ms, max {:.0} ms",
        (STEPS - 1) as f64 / span,
        draws.len(),
        percentile(&late, 0.5),
        percentile(&late, 0.95),
        late[late.len() - 1],
    );
}

fn main() {
    let per_drive = seconds_per_drive();
    let pace = per_drive * RATE;
    println!("a drive takes {per_drive:.2} simulated s: pace {pace:.0} for {RATE} steps/s");
    let s = serve_robot("pr2", &["--pace", &format!("{pace}")]);
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
        .block_on(async {
            loads(&s).await;
            latency(&s).await;
        });
}
