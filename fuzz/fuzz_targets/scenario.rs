//! Scenario files (`--world FILE`): parsing and the checks after it never panic.
#![no_main]
libfuzzer_sys::fuzz_target!(|text: &str| {
    let _ = skillhost_sim::Scenario::parse(text, std::path::Path::new("fuzz.toml"));
});
