//! `vkcrystal properties`: every property of the library's table, as a table or as JSON.

use crate::cli::PropertiesArgs;
use vkcrystal::{CrystalParams, Error};

/// Runs the subcommand: the table with this device's narrower limits (where a Vulkan device
/// answers; without one, the types' own).
pub fn run(args: PropertiesArgs) -> Result<(), Error> {
    crate::stdout::write(listing(args.json, device_limits()).as_bytes())
}

/// The limits a device puts on properties, narrower than their types'.
#[derive(Clone, Copy, Default)]
struct DeviceLimits {
    /// The highest `tessellation` the device draws at its best geometry
    /// (`maxTessellationGenerationLevel`, or the mesh path's limit without tessellation).
    tessellation: Option<u32>,
}

/// The limits of the device the drawing subcommands would pick (none where no Vulkan device
/// can be made: the listing needs none).
fn device_limits() -> DeviceLimits {
    match vkcrystal::host::headless::Context::new(false) {
        Ok(ctx) => DeviceLimits {
            tessellation: Some(vkcrystal::core::renderer::best_max_level(ctx.device.info())),
        },
        Err(e) => {
            log::info!("properties: no device, the types' limits only: {e}");
            DeviceLimits::default()
        }
    }
}

/// The bound the device puts on `name` where it is narrower than its type's `max`.
fn device_max(name: &str, max: i64, limits: DeviceLimits) -> Option<i64> {
    match (name, limits.tessellation) {
        ("tessellation", Some(level)) if i64::from(level) < max => Some(level.into()),
        _ => None,
    }
}

/// A bound as JSON: the number its decimal text gives (0.1, not 0.10000000149).
fn float(v: f32) -> serde_json::Value {
    v.to_string().parse::<f64>().expect("a finite bound").into()
}

/// `vkcrystal properties`: the table, or (`json`) a JSON array, from the library's table.
fn listing(json: bool, limits: DeviceLimits) -> String {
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
                    // The highest value this device takes, where narrower than "max".
                    "device_max": match p.kind {
                        Kind::Int { max, .. } => device_max(p.name, max, limits),
                        _ => None,
                    },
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
            match p.kind {
                Kind::Int { min, max } => match device_max(p.name, max, limits) {
                    Some(narrower) => format!("{min} to {narrower} (this device)"),
                    None => p.kind.accepted(),
                },
                _ => p.kind.accepted(),
            },
            default_of(p.name),
            if p.unit.is_empty() { "-" } else { p.unit },
            p.description
        );
    }
    out
}
