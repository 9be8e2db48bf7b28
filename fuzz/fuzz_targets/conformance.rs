//! Conformance files (`skillhost conformance`, `serve --gate`).
#![no_main]
libfuzzer_sys::fuzz_target!(|text: &str| {
    let _ = skillhost_conformance::Suite::parse(text, std::path::Path::new("conformance.toml"));
});
