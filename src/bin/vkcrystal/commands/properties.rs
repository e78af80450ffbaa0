//! `vkcrystal properties`: every property of the library's table, as a table or as JSON.

use crate::cli::PropertiesArgs;
use vkcrystal::{CrystalParams, Error};

/// Runs the subcommand.
pub fn run(args: PropertiesArgs) -> Result<(), Error> {
    crate::stdout::write(listing(args.json).as_bytes())
}

/// `vkcrystal properties`: the table, or (`json`) a JSON array, from the library's table.
fn listing(json: bool) -> String {
    use vkcrystal::core::properties::{Kind, PROPERTIES};
    let defaults = CrystalParams::default();
    let default_of = |name: &str| defaults.get(name).expect("a property of the table");
    if json {
        let rows: Vec<serde_json::Value> = PROPERTIES
            .iter()
            .map(|p| {
                let (min, max) = match p.kind {
                    Kind::Float { min, max, .. } => (Some(min as f64), Some(max as f64)),
                    Kind::Int { min, max } => (Some(min as f64), Some(max as f64)),
                    Kind::Abbe => (Some(5.0), Some(1000.0)),
                    _ => (None, None),
                };
                serde_json::json!({
                    "name": p.name,
                    "type": p.kind.type_name(),
                    "accepts": p.kind.accepted(),
                    "min": min,
                    "max": max,
                    "min_exclusive": matches!(p.kind, Kind::Float { min_exclusive: true, .. }),
                    "default": default_of(p.name),
                    "unit": p.unit,
                    "description": p.description,
                    "original": p.original,
                })
            })
            .collect();
        return serde_json::to_string_pretty(&rows).expect("JSON") + "\n";
    }
    let mut out = format!(
        "{:<22} {:<11} {:<28} {:<20} {:<20} {}\n",
        "property", "type", "accepts", "default", "unit", "meaning"
    );
    for p in PROPERTIES {
        out += &format!(
            "{:<22} {:<11} {:<28} {:<20} {:<20} {}\n",
            p.name,
            p.kind.type_name(),
            p.kind.accepted(),
            default_of(p.name),
            if p.unit.is_empty() { "-" } else { p.unit },
            p.description
        );
    }
    out
}
