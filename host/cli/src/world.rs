//! `skillhost world show`: the world model a robot starts from in a scenario, offline —
//! every entity's id, kind, pose, size and attributes (approach poses included), where
//! each item is, and the relations. What a skill or task author needs to know which
//! ids and attributes exist.

use crate::sim::{profile, scenario};
use skillhost_world::{Query, Value, View};
use std::process::ExitCode;

/// `world show` arguments.
#[derive(clap::Args)]
pub struct ShowArgs {
    /// The scenario: a file, or a shipped name (logistics, rotor-caps).
    #[arg(long)]
    world: String,
    /// The robot profile (pr2, little-helper, or a profile file): the model differs by
    /// robot (approach poses, the rack).
    #[arg(long, default_value = "pr2")]
    robot: String,
    /// Print the model as a JSON snapshot (kinds, entities, relations), the format of
    /// `world export` and `serve --load-world`.
    #[arg(long)]
    json: bool,
}

/// Prints the world model of `--world` for `--robot`.
pub fn show(args: &ShowArgs) -> anyhow::Result<ExitCode> {
    let s = scenario(&args.world)?;
    let p = profile(&args.robot)?;
    let model = s.world_model(&p);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&model.snapshot())?);
        return Ok(ExitCode::SUCCESS);
    }
    let mut entities = model.entities();
    entities.sort_by(|a, b| a.id.cmp(&b.id));
    println!(
        "`{}` on the simulated {} — the world model at the start: {} entities",
        s.name,
        p.name,
        entities.len()
    );
    for e in &entities {
        let t = e.pose.translation.vector;
        let yaw = skillhost_robot::math::yaw(&e.pose).to_degrees();
        println!(
            "{:<12} {:<11} at ({:.3}, {:.3}, {:.3}) yaw {yaw:.0}°, size {:.3} × {:.3} × {:.3} m",
            e.id, e.kind, t.x, t.y, t.z, e.size.x, e.size.y, e.size.z
        );
        for (name, value) in &e.attributes {
            println!("{:<12}   {name} = {}", "", shown(value));
        }
        if model.kinds().is_a(&e.kind, "location") {
            let here = model
                .find(&Query::kind("item").at(&e.id))
                .unwrap_or_default();
            if !here.is_empty() {
                let ids: Vec<&str> = here.iter().map(|i| i.id.as_str()).collect();
                println!("{:<12}   holds: {}", "", ids.join(", "));
            }
        }
    }
    let relations = model.relations(None, None, None);
    if !relations.is_empty() {
        println!("relations:");
        for r in relations {
            println!("  {}({}, {})", r.name, r.subject, r.object);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// An attribute value for people: numbers to the millimetre (or milliradian), not to
/// the last bit.
fn shown(v: &Value) -> String {
    match v {
        Value::Number(x) => {
            let t = format!("{x:.3}");
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        other => other.to_string(),
    }
}
