//! World snapshots (`serve --load-world FILE`): JSON, then the model's checks.
#![no_main]
libfuzzer_sys::fuzz_target!(|bytes: &[u8]| {
    if let Ok(s) = serde_json::from_slice::<skillhost_world::Snapshot>(bytes)
        && let Ok(w) = skillhost_world::WorldModel::from_snapshot(&s)
    {
        // A model that loads exports and loads again as itself.
        let again = skillhost_world::WorldModel::from_snapshot(&w.snapshot()).expect("round trip");
        assert_eq!(again, w);
    }
});
