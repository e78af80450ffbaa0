//! `vkcrystal properties`: every property of the library's table, as a table or as JSON.

use crate::cli::PropertiesArgs;
use vkcrystal::{CrystalParams, Error};

/// Runs the subcommand.
pub fn run(args: PropertiesArgs) -> Result<(), Error> {
    crate::stdout::write(listing(args.json).as_bytes())
}

/// A bound as JSON: the number its decimal text gives (0.1, not 0.10000000149).
fn float(v: f32) -> serde_json::Value {
    v.to_string().parse::<f64>().expect("a finite bound").into()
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
                    Kind::Float { min, max, .. } => (float(min), float(max)),
                    Kind::Int { min, max } => (min.into(), max.into()),
                    Kind::Abbe => (5.into(), 1000.into()),
                    _ => (serde_json::Value::Null, serde_json::Value::Null),
                };
                let default = default_of(p.name);
                // Numbers as numbers of their type; a direction as its three numbers.
                let default = match p.kind {
                    Kind::Float { .. } | Kind::Abbe => default
                        .parse::<f64>()
                        .map_or(default.clone().into(), serde_json::Value::from),
                    Kind::Int { .. } => default.parse::<i64>().expect("an integer").into(),
                    Kind::Direction => default
                        .split(',')
                        .map(|v| v.parse::<f64>().expect("a number"))
                        .collect::<Vec<_>>()
                        .into(),
                    _ => default.into(),
                };
                serde_json::json!({
                    "name": p.name,
                    "type": p.kind.type_name(),
                    "accepts": p.kind.accepted(),
                    "min": min,
                    "max": max,
                    "min_exclusive": matches!(p.kind, Kind::Float { min_exclusive: true, .. }),
                    "default": default,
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
