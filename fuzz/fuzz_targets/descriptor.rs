//! Descriptors as plugins report them: one field per line (name, version, summary,
//! preconditions, effects, cost, capabilities, then `name:type` parameters).
#![no_main]
use skillhost_domain::{Descriptor, Parameter, Vocabulary};
use skillhost_world::Kinds;

libfuzzer_sys::fuzz_target!(|text: &str| {
    let mut lines = text.split('\n');
    let mut next = || lines.next().unwrap_or("").to_string();
    let (name, version, summary) = (next(), next(), next());
    let (preconditions, effects, cost, capabilities) = (next(), next(), next(), next());
    let parameters = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(n, t)| Parameter {
            name: n.into(),
            type_name: t.into(),
            description: String::new(),
        })
        .collect();
    let d = Descriptor {
        name,
        version,
        summary,
        parameters,
        preconditions,
        effects,
        cost,
        capabilities: capabilities.split(',').map(str::to_string).collect(),
    };
    let _ = d.validate(&Vocabulary::default(), &Kinds::default());
});
