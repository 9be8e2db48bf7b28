//! Task files (`skillhost run`, `POST /tasks`).
#![no_main]
libfuzzer_sys::fuzz_target!(|text: &str| {
    let _ = skillhost_tasks::Task::parse(text, std::path::Path::new("fuzz.toml"));
});
