//! Preset files (TOML) and the built-in presets (`presets/*.toml`, embedded at build time).
//!
//! Behind the `presets` feature: the core takes its defaults from [`CrystalParams::SEED`] and
//! needs no TOML parser.

use crate::core::color::Srgb8;
use crate::core::params::{ColorMode, CrystalParams, EnvironmentSource, Optics};
use crate::core::properties::{Kind, Value, PROPERTIES};
use crate::error::ParamError;
use std::path::Path;

/// The built-in presets: name and TOML text. `seed` comes first and is the default.
pub const BUILTIN: &[(&str, &str)] = &[
    ("seed", include_str!("../../presets/seed.toml")),
    ("amethyst", include_str!("../../presets/amethyst.toml")),
    ("emerald", include_str!("../../presets/emerald.toml")),
    ("ice", include_str!("../../presets/ice.toml")),
    ("cells", include_str!("../../presets/cells.toml")),
    ("backlit", include_str!("../../presets/backlit.toml")),
    ("diamond", include_str!("../../presets/diamond.toml")),
    ("quartz", include_str!("../../presets/quartz.toml")),
    ("ruby", include_str!("../../presets/ruby.toml")),
    ("glass", include_str!("../../presets/glass.toml")),
];

impl CrystalParams {
    /// The properties as a TOML preset (every key, in table order).
    pub fn to_toml(&self, description: &str) -> String {
        let mut out = format!("description = {}\n", toml_string(description));
        for p in PROPERTIES {
            let v = self.get(p.name).expect("every property has a value");
            let line = match p.kind {
                Kind::Color | Kind::ColorMode | Kind::Optics | Kind::Environment => toml_string(&v),
                Kind::Abbe if v == "off" => toml_string(&v),
                Kind::Direction => format!("[{}]", v.replace(',', ", ")),
                _ => v,
            };
            out.push_str(&format!("{} = {}\n", p.name, line));
        }
        out
    }
}

fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// A parsed preset: its description and the properties it sets, applied over the defaults.
#[derive(Debug, Clone)]
pub struct Preset {
    /// One line for `vkcrystal presets`.
    pub description: String,
    /// The properties (defaults where the file is silent).
    pub params: CrystalParams,
}

/// Parses preset TOML over `base`. `origin` names the file in messages.
pub fn parse_preset(text: &str, origin: &str, base: &CrystalParams) -> Result<Preset, ParamError> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((0, 0));
        ParamError::new(
            origin,
            format!(
                "malformed TOML at line {line}, column {col}: {}",
                e.message()
            ),
        )
    })?;
    let mut params = base.clone();
    let mut description = String::new();
    for (key, value) in &table {
        if key == "description" {
            match value {
                toml::Value::String(s) => description = s.clone(),
                _ => {
                    return Err(ParamError::new(
                        origin,
                        "description must be a string".into(),
                    ))
                }
            }
            continue;
        }
        let line = find_key_line(text, key);
        let err = |m: String| {
            ParamError::new(
                origin,
                match line {
                    Some(l) => format!("line {l}: {m}"),
                    None => m,
                },
            )
        };
        let v = match value {
            toml::Value::Float(f) => Value::Number(*f),
            toml::Value::Integer(i) => Value::Integer(*i),
            toml::Value::String(s) => Value::Text(s.clone()),
            toml::Value::Array(items) => {
                let mut nums = Vec::new();
                for item in items {
                    match item {
                        toml::Value::Float(f) => nums.push(*f),
                        toml::Value::Integer(i) => nums.push(*i as f64),
                        _ => return Err(err(format!("{key}: list items must be numbers"))),
                    }
                }
                Value::List(nums)
            }
            other => {
                return Err(err(format!(
                    "{key}: unsupported value of type {}",
                    other.type_str()
                )))
            }
        };
        params.apply_checked(key, &v).map_err(err)?;
    }
    Ok(Preset {
        description,
        params,
    })
}

/// Reads and parses a preset file over `base`.
pub fn load_preset_file(path: &Path, base: &CrystalParams) -> Result<Preset, ParamError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ParamError::new(&origin, format!("cannot read preset file: {e}")))?;
    parse_preset(&text, &origin, base)
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    (line, col)
}

fn find_key_line(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let t = l.trim_start();
            t.strip_prefix(key)
                .map(|rest| rest.trim_start().starts_with('='))
                .unwrap_or(false)
        })
        .map(|i| i + 1)
}

/// Values underneath the seed preset. `seed.toml` sets every property (a test checks it), so
/// none of these reach a render; they only make parsing total.
fn fallback() -> CrystalParams {
    let grey = Srgb8::new(128, 128, 128);
    CrystalParams {
        cell_density: 1.0,
        displacement: 0.0,
        main_color: grey,
        base_color: grey,
        color_blend: 0.0,
        color_mode: ColorMode::Blend,
        specular_color: grey,
        specular_power: 1.0,
        specular_strength: 1.0,
        translucency: 0.0,
        transparency: 0.0,
        tessellation: 1,
        seed: 0,
        light_direction: [0.0, 0.0, 1.0],
        light_color: grey,
        ambient_color: grey,
        camera_distance: 4.0,
        camera_yaw: 0.0,
        camera_pitch: 0.0,
        fov: 40.0,
        background_top: grey,
        background_bottom: grey,
        optics: Optics::Report,
        environment: EnvironmentSource::Studio,
        environment_rotation: 0.0,
        environment_intensity: 1.0,
        ior: 1.0,
        dispersion: 0.0,
        absorption_color: grey,
        absorption_distance: 1.0,
        bounces: 0,
    }
}

/// Parses the `seed` preset over the fallback values.
pub(crate) fn seed_over(base: &CrystalParams) -> Preset {
    parse_preset(BUILTIN[0].1, "preset seed", base).expect("the built-in seed preset is valid")
}

/// A built-in preset by name, applied over the `seed` preset's values.
pub fn builtin(name: &str) -> Option<Preset> {
    let seed = seed_over(&fallback());
    if name == "seed" {
        return Some(seed);
    }
    let (_, text) = BUILTIN.iter().find(|(n, _)| *n == name)?;
    Some(
        parse_preset(text, &format!("preset {name}"), &seed.params)
            .expect("built-in presets are valid (tested)"),
    )
}

/// A built-in preset by name or a preset file by path (anything with a `/`, a `.toml` ending,
/// or an existing file), applied over the `seed` preset's values.
pub fn resolve(name_or_path: &str) -> Result<Preset, ParamError> {
    resolve_for("--preset", name_or_path)
}

/// As [`resolve`], for a preset named by the command-line option `option` (the error's
/// origin, for example `--gem diamond`).
pub fn resolve_for(option: &str, name_or_path: &str) -> Result<Preset, ParamError> {
    if let Some(p) = builtin(name_or_path) {
        return Ok(p);
    }
    let path = Path::new(name_or_path);
    if name_or_path.contains('/') || name_or_path.ends_with(".toml") || path.exists() {
        return load_preset_file(path, &CrystalParams::default()).map_err(|e| ParamError {
            origin: format!("{option} {}", e.origin),
            message: e.message,
        });
    }
    let names = BUILTIN.iter().map(|(n, _)| *n);
    let guess = crate::core::properties::nearest(name_or_path, names.clone())
        .map(|n| format!("; did you mean '{n}'?"))
        .unwrap_or_default();
    Err(ParamError {
        origin: format!("{option} {name_or_path}"),
        message: format!(
            "no built-in preset '{name_or_path}' and no such file{guess} (built in: {})",
            names.collect::<Vec<_>>().join(", ")
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seed_file_is_crystal_params_seed() {
        assert_eq!(seed_over(&fallback()).params, CrystalParams::SEED);
    }

    #[test]
    fn to_toml_parses_back_to_the_same_params() {
        let params = builtin("ice").unwrap().params;
        let text = params.to_toml("round trip");
        let back = parse_preset(&text, "round trip", &CrystalParams::default()).unwrap();
        assert_eq!(back.params, params);
        assert_eq!(back.description, "round trip");
    }

    #[test]
    fn seed_preset_sets_every_property() {
        let table: toml::Table = BUILTIN[0].1.parse().unwrap();
        for p in PROPERTIES {
            assert!(table.contains_key(p.name), "seed.toml lacks {}", p.name);
        }
    }

    #[test]
    fn every_builtin_preset_parses() {
        for (name, _) in BUILTIN {
            let preset = builtin(name).unwrap();
            assert!(!preset.description.is_empty(), "{name} has no description");
        }
    }
}
