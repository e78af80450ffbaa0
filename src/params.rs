//! The crystal's properties: one table of names and ranges, TOML presets and `--set KEY=VALUE`.
//!
//! Every value passes through [`CrystalParams::apply`], which checks it against [`PROPERTIES`];
//! nothing else writes a property from user input.

use crate::color::Srgb8;
use std::fmt;
use std::path::Path;

/// How the crystal is coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorMode {
    /// The original code: `mix(base, main, color_blend)` everywhere.
    Blend,
    /// The report's text: from base towards main as the edge distance grows (brighter inside).
    Noise,
    /// A random colour per Voronoi cell, mixed with the base by `color_blend`.
    Cells,
}

impl ColorMode {
    /// All modes, in the order of the shaders' COLOR_MODE values.
    pub const ALL: [ColorMode; 3] = [ColorMode::Blend, ColorMode::Noise, ColorMode::Cells];

    /// The name used in presets and `--set`.
    pub fn name(self) -> &'static str {
        match self {
            ColorMode::Blend => "blend",
            ColorMode::Noise => "noise",
            ColorMode::Cells => "cells",
        }
    }

    /// The value of the fragment stage's COLOR_MODE specialisation constant.
    pub fn index(self) -> u32 {
        self as u32
    }
}

/// What kind of value a property takes, with its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A finite number in `min..=max`; `min_exclusive` makes the lower bound strict.
    Float {
        /// Lower bound.
        min: f32,
        /// Upper bound (inclusive).
        max: f32,
        /// The lower bound itself is not allowed.
        min_exclusive: bool,
    },
    /// An integer in `min..=max`.
    Int {
        /// Lower bound.
        min: i64,
        /// Upper bound.
        max: i64,
    },
    /// `#rrggbb`, sRGB.
    Color,
    /// Three numbers `x,y,z`, not all zero (a direction).
    Direction,
    /// One of the colour mode names.
    ColorMode,
}

/// One row of the property table.
#[derive(Debug, Clone, Copy)]
pub struct Property {
    /// Key in presets and `--set`.
    pub name: &'static str,
    /// The original Unity shader's property, if it had one.
    pub original: Option<&'static str>,
    /// Kind and range.
    pub kind: Kind,
    /// One line for humans.
    pub description: &'static str,
}

const fn float(min: f32, max: f32, min_exclusive: bool) -> Kind {
    Kind::Float {
        min,
        max,
        min_exclusive,
    }
}

/// The highest tessellation level the push constants can carry; the device's limit
/// (`maxTessellationGenerationLevel`, 64 on most) is checked when rendering.
pub const MAX_TESSELLATION_ENCODABLE: u32 = 255;

/// Every property, its range and its meaning: the one table that validation, the CLI's help and
/// the viewer's panel read.
pub const PROPERTIES: &[Property] = &[
    Property {
        name: "cell_density",
        original: Some("_CellDensity (a cell size: density = radius / size)"),
        kind: float(0.0, 1000.0, true),
        description: "Voronoi cells per unit of sphere radius",
    },
    Property {
        name: "displacement",
        original: Some("_Strength (in object units; ours in radii)"),
        kind: float(0.0, 10.0, false),
        description: "outward push, in sphere radii per cell unit of edge distance",
    },
    Property {
        name: "main_color",
        original: Some("_Color"),
        kind: Kind::Color,
        description: "main colour (sRGB)",
    },
    Property {
        name: "base_color",
        original: Some("_BaseColor"),
        kind: Kind::Color,
        description: "base colour (sRGB)",
    },
    Property {
        name: "color_blend",
        original: Some("_BorderSize"),
        kind: float(0.0, 1.0, false),
        description: "blend from base (0) to main or cell colour (1)",
    },
    Property {
        name: "color_mode",
        original: None,
        kind: Kind::ColorMode,
        description: "blend | noise | cells",
    },
    Property {
        name: "specular_color",
        original: Some("_SpecularColor"),
        kind: Kind::Color,
        description: "specular colour at normal incidence (sRGB)",
    },
    Property {
        name: "specular_power",
        original: Some("_SpecularPower"),
        kind: float(0.0, 1000.0, true),
        description: "Phong exponent",
    },
    Property {
        name: "translucency",
        original: Some("_Translucency"),
        kind: float(0.0, 0.95, false),
        description: "Henyey-Greenstein g (forward scattering)",
    },
    Property {
        name: "transparency",
        original: Some("_Transparency"),
        kind: float(0.0, 1.0, false),
        description: "alpha = 1 - edge distance x transparency",
    },
    Property {
        name: "tessellation",
        original: None,
        kind: Kind::Int {
            min: 1,
            max: MAX_TESSELLATION_ENCODABLE as i64,
        },
        description: "subdivisions per icosahedron edge (1 to the device limit)",
    },
    Property {
        name: "seed",
        original: None,
        kind: Kind::Int {
            min: 0,
            max: u32::MAX as i64,
        },
        description: "noise seed: each seed is a different crystal",
    },
    Property {
        name: "light_direction",
        original: None,
        kind: Kind::Direction,
        description: "x,y,z pointing towards the light (+x right, +y up, +z to the camera)",
    },
    Property {
        name: "light_color",
        original: None,
        kind: Kind::Color,
        description: "directional light colour (sRGB)",
    },
    Property {
        name: "ambient_color",
        original: None,
        kind: Kind::Color,
        description: "ambient sky light (sRGB)",
    },
    Property {
        name: "camera_distance",
        original: None,
        kind: float(1.0, 1000.0, true),
        description: "camera distance from the centre, in sphere radii",
    },
    Property {
        name: "camera_yaw",
        original: None,
        kind: float(-360.0, 360.0, false),
        description: "degrees about +y; 0 puts the camera on +z",
    },
    Property {
        name: "camera_pitch",
        original: None,
        kind: float(-89.0, 89.0, false),
        description: "degrees above the equator",
    },
    Property {
        name: "fov",
        original: None,
        kind: float(5.0, 150.0, false),
        description: "vertical field of view, degrees",
    },
    Property {
        name: "background_top",
        original: None,
        kind: Kind::Color,
        description: "sky gradient at the top of the image (sRGB)",
    },
    Property {
        name: "background_bottom",
        original: None,
        kind: Kind::Color,
        description: "sky gradient at the bottom of the image (sRGB)",
    },
];

/// Looks a property up by name.
pub fn property(name: &str) -> Option<&'static Property> {
    PROPERTIES.iter().find(|p| p.name == name)
}

/// Every property of the crystal, the light, the camera and the background.
#[derive(Debug, Clone, PartialEq)]
pub struct CrystalParams {
    /// Voronoi cells per unit of sphere radius.
    pub cell_density: f32,
    /// Radii of outward push per cell unit of edge distance.
    pub displacement: f32,
    /// Main colour.
    pub main_color: Srgb8,
    /// Base colour.
    pub base_color: Srgb8,
    /// Base-to-main blend.
    pub color_blend: f32,
    /// Colouring.
    pub color_mode: ColorMode,
    /// Specular colour.
    pub specular_color: Srgb8,
    /// Phong exponent.
    pub specular_power: f32,
    /// Henyey-Greenstein g.
    pub translucency: f32,
    /// Transparency factor.
    pub transparency: f32,
    /// Tessellation level.
    pub tessellation: u32,
    /// Noise seed.
    pub seed: u32,
    /// Towards the light (not normalised).
    pub light_direction: [f32; 3],
    /// Light colour.
    pub light_color: Srgb8,
    /// Ambient sky colour.
    pub ambient_color: Srgb8,
    /// Camera distance.
    pub camera_distance: f32,
    /// Camera yaw, degrees.
    pub camera_yaw: f32,
    /// Camera pitch, degrees.
    pub camera_pitch: f32,
    /// Vertical field of view, degrees.
    pub fov: f32,
    /// Sky gradient top.
    pub background_top: Srgb8,
    /// Sky gradient bottom.
    pub background_bottom: Srgb8,
}

impl Default for CrystalParams {
    /// The `seed` preset: the original's shipped material in these units.
    fn default() -> Self {
        crate::presets::builtin("seed")
            .expect("the seed preset is built in")
            .params
    }
}

/// A property value before validation.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// An integer.
    Integer(i64),
    /// Text (colours, modes, or numbers given as text).
    Text(String),
    /// A list of numbers.
    List(Vec<f64>),
}

/// Bad input: names the culprit (the file or flag, the key) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct ParamError {
    /// Where the input came from: a file path, `--set`, a preset name.
    pub origin: String,
    /// What is wrong, naming the key.
    pub message: String,
}

impl ParamError {
    fn new(origin: &str, message: String) -> Self {
        Self {
            origin: origin.to_string(),
            message,
        }
    }
}

/// The names of all properties, for messages.
fn nearest_name(name: &str) -> Option<&'static str> {
    PROPERTIES
        .iter()
        .map(|p| (strsim::levenshtein(name, p.name), p.name))
        .filter(|(d, n)| *d <= 3.max(n.len() / 3) || n.contains(name) && name.len() >= 3)
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
}

/// The message for an unknown key, with the nearest valid name.
pub fn unknown_key_message(key: &str) -> String {
    match nearest_name(key) {
        Some(n) => format!("unknown property '{key}'; did you mean '{n}'?"),
        None => format!(
            "unknown property '{key}'; valid properties: {}",
            PROPERTIES
                .iter()
                .map(|p| p.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn check_float(p: &Property, v: f64) -> Result<f32, String> {
    let Kind::Float {
        min,
        max,
        min_exclusive,
    } = p.kind
    else {
        unreachable!()
    };
    if !v.is_finite() {
        return Err(format!("{} must be a finite number, got {v}", p.name));
    }
    let below = if min_exclusive {
        v <= min as f64
    } else {
        v < min as f64
    };
    if below || v > max as f64 {
        let lo = if min_exclusive { "(" } else { "[" };
        return Err(format!(
            "{} = {v} is out of range {lo}{min}, {max}]",
            p.name
        ));
    }
    Ok(v as f32)
}

fn number_of(p: &Property, value: &Value) -> Result<f64, String> {
    match value {
        Value::Number(n) => Ok(*n),
        Value::Integer(i) => Ok(*i as f64),
        Value::Text(t) => t
            .trim()
            .parse::<f64>()
            .map_err(|_| format!("{} expects a number, got '{t}'", p.name)),
        Value::List(_) => Err(format!("{} expects a number, got a list", p.name)),
    }
}

impl CrystalParams {
    /// Sets property `name` from `value`, checked against [`PROPERTIES`].
    pub fn apply(&mut self, name: &str, value: &Value) -> Result<(), String> {
        let p = property(name).ok_or_else(|| unknown_key_message(name))?;
        match p.kind {
            Kind::Float { .. } => {
                let v = check_float(p, number_of(p, value)?)?;
                *self.float_mut(name).expect("float property") = v;
            }
            Kind::Int { min, max } => {
                let v = match value {
                    Value::Integer(i) => *i,
                    Value::Text(t) => t
                        .trim()
                        .parse::<i64>()
                        .map_err(|_| format!("{} expects a whole number, got '{t}'", p.name))?,
                    Value::Number(n) if n.fract() == 0.0 && n.is_finite() => *n as i64,
                    other => {
                        return Err(format!(
                            "{} expects a whole number, got {}",
                            p.name,
                            describe(other)
                        ))
                    }
                };
                if v < min || v > max {
                    return Err(format!("{} = {v} is out of range [{min}, {max}]", p.name));
                }
                match name {
                    "tessellation" => self.tessellation = v as u32,
                    "seed" => self.seed = v as u32,
                    _ => unreachable!("int property {name}"),
                }
            }
            Kind::Color => {
                let Value::Text(t) = value else {
                    return Err(format!(
                        "{} expects a colour \"#rrggbb\", got {}",
                        p.name,
                        describe(value)
                    ));
                };
                let c = Srgb8::parse(t).map_err(|e| format!("{}: {e}", p.name))?;
                *self.color_mut(name).expect("colour property") = c;
            }
            Kind::Direction => {
                let parts: Vec<f64> = match value {
                    Value::List(l) => l.clone(),
                    Value::Text(t) => t
                        .split(',')
                        .map(|s| {
                            s.trim()
                                .parse::<f64>()
                                .map_err(|_| format!("{} expects x,y,z numbers, got '{t}'", p.name))
                        })
                        .collect::<Result<_, _>>()?,
                    other => {
                        return Err(format!(
                            "{} expects three numbers x,y,z, got {}",
                            p.name,
                            describe(other)
                        ))
                    }
                };
                if parts.len() != 3 {
                    return Err(format!(
                        "{} expects three numbers x,y,z, got {}",
                        p.name,
                        parts.len()
                    ));
                }
                if parts.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
                    return Err(format!(
                        "{} components must be finite numbers of magnitude at most 1e6",
                        p.name
                    ));
                }
                let len = parts.iter().map(|v| v * v).sum::<f64>().sqrt();
                if len < 1e-6 {
                    return Err(format!("{} must not be the zero vector", p.name));
                }
                self.light_direction = [parts[0] as f32, parts[1] as f32, parts[2] as f32];
            }
            Kind::ColorMode => {
                let Value::Text(t) = value else {
                    return Err(format!(
                        "{} expects blend, noise or cells, got {}",
                        p.name,
                        describe(value)
                    ));
                };
                self.color_mode = ColorMode::ALL
                    .into_iter()
                    .find(|m| m.name() == t.trim())
                    .ok_or_else(|| {
                        format!("{} expects blend, noise or cells, got '{t}'", p.name)
                    })?;
            }
        }
        Ok(())
    }

    /// Applies `KEY=VALUE` (the `--set` syntax).
    pub fn apply_assignment(&mut self, assignment: &str) -> Result<(), ParamError> {
        let origin = format!("--set {assignment}");
        let (key, value) = assignment
            .split_once('=')
            .ok_or_else(|| ParamError::new(&origin, "expected KEY=VALUE".to_string()))?;
        self.apply(key.trim(), &Value::Text(value.trim().to_string()))
            .map_err(|m| ParamError::new(&origin, m))
    }

    /// The value of property `name` as preset text would write it.
    pub fn get(&self, name: &str) -> Option<String> {
        let p = property(name)?;
        Some(match p.kind {
            Kind::Float { .. } => format_float(*self.float_ref(name)?),
            Kind::Int { .. } => match name {
                "tessellation" => self.tessellation.to_string(),
                _ => self.seed.to_string(),
            },
            Kind::Color => self.color_ref(name)?.to_string(),
            Kind::Direction => self
                .light_direction
                .iter()
                .map(|v| format_float(*v))
                .collect::<Vec<_>>()
                .join(","),
            Kind::ColorMode => self.color_mode.name().to_string(),
        })
    }

    /// The properties as a TOML preset (every key, in table order).
    pub fn to_toml(&self, description: &str) -> String {
        let mut out = format!("description = {}\n", toml_string(description));
        for p in PROPERTIES {
            let v = self.get(p.name).expect("every property has a value");
            let line = match p.kind {
                Kind::Color | Kind::ColorMode => toml_string(&v),
                Kind::Direction => format!("[{}]", v.replace(',', ", ")),
                _ => v,
            };
            out.push_str(&format!("{} = {}\n", p.name, line));
        }
        out
    }

    fn float_ref(&self, name: &str) -> Option<&f32> {
        Some(match name {
            "cell_density" => &self.cell_density,
            "displacement" => &self.displacement,
            "color_blend" => &self.color_blend,
            "specular_power" => &self.specular_power,
            "translucency" => &self.translucency,
            "transparency" => &self.transparency,
            "camera_distance" => &self.camera_distance,
            "camera_yaw" => &self.camera_yaw,
            "camera_pitch" => &self.camera_pitch,
            "fov" => &self.fov,
            _ => return None,
        })
    }

    fn float_mut(&mut self, name: &str) -> Option<&mut f32> {
        Some(match name {
            "cell_density" => &mut self.cell_density,
            "displacement" => &mut self.displacement,
            "color_blend" => &mut self.color_blend,
            "specular_power" => &mut self.specular_power,
            "translucency" => &mut self.translucency,
            "transparency" => &mut self.transparency,
            "camera_distance" => &mut self.camera_distance,
            "camera_yaw" => &mut self.camera_yaw,
            "camera_pitch" => &mut self.camera_pitch,
            "fov" => &mut self.fov,
            _ => return None,
        })
    }

    fn color_ref(&self, name: &str) -> Option<&Srgb8> {
        Some(match name {
            "main_color" => &self.main_color,
            "base_color" => &self.base_color,
            "specular_color" => &self.specular_color,
            "light_color" => &self.light_color,
            "ambient_color" => &self.ambient_color,
            "background_top" => &self.background_top,
            "background_bottom" => &self.background_bottom,
            _ => return None,
        })
    }

    fn color_mut(&mut self, name: &str) -> Option<&mut Srgb8> {
        Some(match name {
            "main_color" => &mut self.main_color,
            "base_color" => &mut self.base_color,
            "specular_color" => &mut self.specular_color,
            "light_color" => &mut self.light_color,
            "ambient_color" => &mut self.ambient_color,
            "background_top" => &mut self.background_top,
            "background_bottom" => &mut self.background_bottom,
            _ => return None,
        })
    }
}

fn describe(v: &Value) -> String {
    match v {
        Value::Number(n) => format!("the number {n}"),
        Value::Integer(i) => format!("the number {i}"),
        Value::Text(t) => format!("'{t}'"),
        Value::List(l) => format!("a list of {}", l.len()),
    }
}

fn format_float(v: f32) -> String {
    let s = format!("{v}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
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
        params.apply(key, &v).map_err(err)?;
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

impl fmt::Display for CrystalParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in PROPERTIES {
            writeln!(f, "{} = {}", p.name, self.get(p.name).unwrap_or_default())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_property_round_trips_through_text() {
        let params = CrystalParams::default();
        for p in PROPERTIES {
            let text = params.get(p.name).expect("value");
            let mut other = crate::presets::builtin("cells").unwrap().params;
            other.apply(p.name, &Value::Text(text.clone())).unwrap();
            assert_eq!(other.get(p.name).unwrap(), text, "{}", p.name);
        }
    }

    #[test]
    fn to_toml_parses_back_to_the_same_params() {
        let params = crate::presets::builtin("ice").unwrap().params;
        let text = params.to_toml("round trip");
        let back = parse_preset(&text, "round trip", &CrystalParams::default()).unwrap();
        assert_eq!(back.params, params);
        assert_eq!(back.description, "round trip");
    }

    #[test]
    fn seed_preset_sets_every_property() {
        let table: toml::Table = crate::presets::BUILTIN[0].1.parse().unwrap();
        for p in PROPERTIES {
            assert!(table.contains_key(p.name), "seed.toml lacks {}", p.name);
        }
    }

    #[test]
    fn every_builtin_preset_parses() {
        for (name, _) in crate::presets::BUILTIN {
            let preset = crate::presets::builtin(name).unwrap();
            assert!(!preset.description.is_empty(), "{name} has no description");
        }
    }

    #[test]
    fn ranges_are_enforced_at_both_ends() {
        let mut p = CrystalParams::default();
        for prop in PROPERTIES {
            if let Kind::Float {
                min,
                max,
                min_exclusive,
            } = prop.kind
            {
                let lo = if min_exclusive { min } else { min - 0.001 };
                assert!(
                    p.apply(prop.name, &Value::Number(lo as f64)).is_err(),
                    "{}",
                    prop.name
                );
                assert!(p
                    .apply(prop.name, &Value::Number(max as f64 + 0.001))
                    .is_err());
                assert!(p.apply(prop.name, &Value::Number(max as f64)).is_ok());
                assert!(p.apply(prop.name, &Value::Number(f64::NAN)).is_err());
            }
        }
    }
}
