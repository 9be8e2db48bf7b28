//! The simulator's other inputs: disturbance files (`--disturb`) and fault files.
#![no_main]
libfuzzer_sys::fuzz_target!(|text: &str| {
    let path = std::path::Path::new("fuzz.toml");
    let _ = skillhost_sim::disturbance::parse(text, path);
    let _ = skillhost_sim::Faults::parse(text, path);
});
