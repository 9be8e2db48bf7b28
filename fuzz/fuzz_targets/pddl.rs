//! PDDL (`skillhost pddl solve|validate`): a domain and a problem, split at the first
//! NUL byte; when both read, a plan file after a second NUL byte.
#![no_main]
libfuzzer_sys::fuzz_target!(|text: &str| {
    let mut parts = text.splitn(3, '\0');
    let (domain, problem) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    if let Ok(task) = skillhost_planning::read_pddl(("d.pddl", domain), ("p.pddl", problem)) {
        let _ = skillhost_planning::read_plan(parts.next().unwrap_or(""), &task.domain, &task.problem);
    }
});
