//! The skill registry with real components: versions, atomic activation and rollback,
//! rejected uploads that change nothing, unloading only what no execution uses, and hot
//! swaps while many executions run.

use parking_lot::Mutex;
use skillhost_registry::{LoadOptions, Registry, RegistryError};
use skillhost_runtime::{Argument, ImportPolicy, Interface, Outcome};
use skillhost_tests::{plugin_bytes, runtime, sim_cell};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

fn v(s: &str) -> semver::Version {
    semver::Version::parse(s).unwrap()
}

/// Loads test component `name` into `r` with the default policy.
fn load(r: &Registry, name: &str, opts: LoadOptions) -> skillhost_registry::Loaded {
    r.load(
        runtime(),
        &plugin_bytes(name),
        &ImportPolicy::default(),
        opts,
    )
    .unwrap()
}

fn with_v1() -> Registry {
    let r = Registry::new();
    let loaded = load(&r, "versioned_v1", LoadOptions::default());
    assert!(loaded.active, "a first version becomes active");
    r
}

/// Runs the pinned version of `versioned` once; the version its report names.
fn run_pinned(r: &Registry, ctx: &skillhost_runtime::Context) -> (String, u64, String) {
    let pinned = r.pin("versioned").expect("active");
    let run = runtime()
        .execute(&pinned.skill, ctx, &[Argument::entity("at", "WORKSTATION")])
        .unwrap();
    let reported = match run.outcome {
        Outcome::Succeeded { summary, .. } => summary,
        other => panic!("{other}"),
    };
    (
        pinned.skill.version().to_string(),
        pinned.generation,
        reported,
    )
}

#[test]
fn versions_activate_roll_back_and_unload_only_when_unused() {
    let r = with_v1();
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let loaded = load(&r, "versioned_v2", LoadOptions::default());
    assert!(!loaded.active, "a later version waits for activation");
    let list = r.list();
    assert_eq!(list[0].active.as_deref(), Some("1.0.0"));
    assert_eq!(list[0].versions.len(), 2);
    assert_eq!(run_pinned(&r, &ctx).2, "version 1.0.0");

    let s = r.activate("versioned", &v("2.0.0")).unwrap();
    assert_eq!((s.from.as_deref(), s.to.as_str()), (Some("1.0.0"), "2.0.0"));
    assert_eq!(run_pinned(&r, &ctx).2, "version 2.0.0");
    let s = r.rollback("versioned").unwrap();
    assert_eq!((s.from.as_deref(), s.to.as_str()), (Some("2.0.0"), "1.0.0"));
    assert_eq!(run_pinned(&r, &ctx).2, "version 1.0.0");
    assert!(matches!(
        r.rollback("versioned"),
        Err(RegistryError::NothingToRollBack(_))
    ));

    // The active version cannot go while another exists; a pinned one not at all.
    assert!(matches!(
        r.unload("versioned", &v("1.0.0")),
        Err(RegistryError::Active { .. })
    ));
    r.activate("versioned", &v("2.0.0")).unwrap();
    let held = r.pin("versioned").unwrap();
    r.rollback("versioned").unwrap();
    let e = r.unload("versioned", &v("2.0.0")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "`versioned` 2.0.0 is in use by 1 execution(s)"
    );
    assert_eq!(r.list()[0].versions[1].in_use, 1);
    drop(held);
    r.unload("versioned", &v("2.0.0")).unwrap();
    assert_eq!(r.list()[0].versions.len(), 1);
    // Unknown names and versions say what there is.
    let e = r.activate("versioned", &v("3.0.0")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "`versioned` has no version 3.0.0 (loaded: 1.0.0)"
    );
    assert!(matches!(
        r.activate("nothing", &v("1.0.0")),
        Err(RegistryError::UnknownSkill(_))
    ));
    // The last version takes the skill with it.
    r.unload("versioned", &v("1.0.0")).unwrap();
    assert!(r.list().is_empty() && r.pin("versioned").is_none());
}

#[test]
fn a_rejected_upload_leaves_the_active_version_serving() {
    let r = with_v1();
    load(
        &r,
        "versioned_v2",
        LoadOptions {
            activate: true,
            ..Default::default()
        },
    );
    // Only 2.0.0 loaded: 1.0.0 is then a downgrade.
    r.unload("versioned", &v("1.0.0")).unwrap();
    let (ctx, _) = sim_cell("logistics", "pr2", 1);
    let before = (r.list(), r.generation());
    let no_robot = ImportPolicy::allow(
        Interface::ALL
            .iter()
            .copied()
            .filter(|i| *i != Interface::Robot),
    );
    let cases: Vec<(Vec<u8>, ImportPolicy, LoadOptions, &str)> = vec![
        (
            b"not a component".to_vec(),
            ImportPolicy::default(),
            LoadOptions::default(),
            "rejected: ",
        ),
        (
            plugin_bytes("not-a-skill"),
            ImportPolicy::default(),
            LoadOptions::default(),
            "rejected: ",
        ),
        (
            plugin_bytes("versioned_v2"),
            no_robot,
            LoadOptions::default(),
            "robot",
        ),
        (
            plugin_bytes("versioned_v2"),
            ImportPolicy::default(),
            LoadOptions::default(),
            "loaded already",
        ),
        (
            plugin_bytes("versioned_v1"),
            ImportPolicy::default(),
            LoadOptions::default(),
            "downgrades are not allowed",
        ),
    ];
    for (bytes, policy, opts, want) in cases {
        let e = r
            .load(runtime(), &bytes, &policy, opts)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{e} (wanted {want})");
        assert_eq!(
            (r.list(), r.generation()),
            before,
            "nothing changed after: {e}"
        );
        assert_eq!(run_pinned(&r, &ctx).2, "version 2.0.0", "still serving");
    }
}

#[test]
fn executions_never_mix_versions_while_versions_swap_under_load() {
    let r = Arc::new(with_v1());
    load(&r, "versioned_v2", LoadOptions::default());
    // Which version was active at each generation, as the switcher saw it.
    let active_at: Arc<Mutex<BTreeMap<u64, String>>> = Arc::new(Mutex::new(BTreeMap::from([(
        r.generation(),
        "1.0.0".to_string(),
    )])));
    let stop = Arc::new(AtomicBool::new(false));
    let workers: Vec<_> = (0..4u64)
        .map(|w| {
            let (r, stop) = (r.clone(), stop.clone());
            std::thread::spawn(move || {
                let (ctx, _) = sim_cell("logistics", "pr2", w);
                let mut runs = Vec::new();
                while !stop.load(Ordering::Relaxed) || runs.len() < 20 {
                    runs.push(run_pinned(&r, &ctx));
                }
                runs
            })
        })
        .collect();
    let mut switches = 0;
    for i in 0..40 {
        let s = if i % 2 == 0 {
            r.activate("versioned", &v("2.0.0")).unwrap()
        } else {
            r.rollback("versioned").unwrap()
        };
        active_at.lock().insert(s.generation, s.to.clone());
        switches += 1;
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    stop.store(true, Ordering::Relaxed);
    let runs: Vec<(String, u64, String)> = workers
        .into_iter()
        .flat_map(|w| w.join().unwrap())
        .collect();
    let active_at = active_at.lock();
    assert_eq!(switches, 40);
    let mut seen = BTreeMap::<String, usize>::new();
    for (pinned, generation, reported) in &runs {
        // The execution ran the version it pinned, start to end...
        assert_eq!(reported, &format!("version {pinned}"));
        // ... and that was the version active when it started.
        assert_eq!(
            active_at.get(generation),
            Some(pinned),
            "generation {generation}"
        );
        *seen.entry(pinned.clone()).or_default() += 1;
    }
    assert_eq!(seen.len(), 2, "both versions ran: {seen:?}");
    assert!(runs.len() >= 80, "{} runs", runs.len());
}

#[test]
fn a_compile_cache_skips_compilation_the_second_time_and_replaces_a_bad_file() {
    let dir = std::env::temp_dir().join(format!("skillhost-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = skillhost_runtime::CompileCache::open(&dir).unwrap();
    let check = |expect_cached: bool| {
        let r = Registry::with_cache(cache.clone());
        let l = load(&r, "versioned_v1", LoadOptions::default());
        assert_eq!(l.cached, expect_cached);
        let (ctx, _) = sim_cell("logistics", "pr2", 1);
        assert_eq!(run_pinned(&r, &ctx).2, "version 1.0.0");
    };
    check(false);
    check(true);
    let files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    assert!(files[0].extension().is_some_and(|e| e == "cwasm"));
    // A damaged file is not trusted: compiled again and replaced.
    std::fs::write(&files[0], b"not compiled code").unwrap();
    check(false);
    check(true);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_restored_registry_has_the_same_versions_active_version_and_rollback_history() {
    let r = with_v1();
    load(
        &r,
        "versioned_v2",
        LoadOptions {
            activate: true,
            ..LoadOptions::default()
        },
    );
    let record = r.record();
    let components: BTreeMap<String, Vec<u8>> = ["versioned_v1", "versioned_v2"]
        .into_iter()
        .map(|n| {
            (
                skillhost_runtime::cache::digest(&plugin_bytes(n)),
                plugin_bytes(n),
            )
        })
        .collect();
    let back = Registry::new();
    let problems = back.restore(
        runtime(),
        &record,
        |d| {
            components
                .get(d)
                .cloned()
                .ok_or_else(|| format!("component {d} is not stored"))
        },
        |_| ImportPolicy::default(),
    );
    assert!(problems.is_empty(), "{problems:?}");
    assert_eq!(back.record(), record);
    assert_eq!(back.pin("versioned").unwrap().skill.version(), &v("2.0.0"));
    assert_eq!(back.rollback("versioned").unwrap().to, "1.0.0");

    // A component that is gone, or no longer allowed its imports, is reported and left
    // out; the rest comes back.
    let partial = Registry::new();
    let v1 = skillhost_runtime::cache::digest(&plugin_bytes("versioned_v1"));
    let problems = partial.restore(
        runtime(),
        &record,
        |d| {
            components
                .get(d)
                .filter(|_| d != v1)
                .cloned()
                .ok_or_else(|| format!("component {d} is not stored"))
        },
        |_| ImportPolicy::default(),
    );
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0].reason.contains("not stored"),
        "{}",
        problems[0].reason
    );
    assert_eq!(
        partial.pin("versioned").unwrap().skill.version(),
        &v("2.0.0")
    );
    let refused = Registry::new();
    let problems = refused.restore(
        runtime(),
        &record,
        |d| {
            components
                .get(d)
                .cloned()
                .ok_or_else(|| format!("component {d} is not stored"))
        },
        |_| ImportPolicy::allow([Interface::Log]),
    );
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(refused.pin("versioned").is_none());
}
