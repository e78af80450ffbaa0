//! The crystal's properties: the values, their validation and `--set KEY=VALUE`.
//!
//! Every value passes through [`CrystalParams::apply`], which checks it against [`PROPERTIES`]
//! (the table lives in [`crate::core::properties`]); nothing else writes a property from user
//! input.

use crate::core::color::Srgb8;
use crate::core::properties::Access;
pub use crate::core::properties::{
    property, Kind, Property, MAX_TESSELLATION_ENCODABLE, PROPERTIES,
};
use std::fmt;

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

/// Which optics model lights the crystal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Optics {
    /// The report's: Lambert + ambient, Phong with a Fresnel weight, Henyey-Greenstein
    /// scattering, alpha over the background.
    #[default]
    Report,
    /// A dielectric gem: exact Fresnel reflection of the environment, refraction in, internal
    /// reflections on the exact surface, dispersion and absorption ([`crate::core::optics`]).
    Gem,
}

impl Optics {
    /// Both models.
    pub const ALL: [Optics; 2] = [Optics::Report, Optics::Gem];

    /// The name used in presets and `--set`.
    pub fn name(self) -> &'static str {
        match self {
            Optics::Report => "report",
            Optics::Gem => "gem",
        }
    }
}

/// Where a gem's environment comes from.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum EnvironmentSource {
    /// The built-in studio: soft boxes over a dim gradient
    /// ([`crate::core::environment::Environment::studio`]).
    #[default]
    Studio,
    /// An equirectangular `.hdr` or `.exr` file.
    File(std::path::PathBuf),
}

impl fmt::Display for EnvironmentSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnvironmentSource::Studio => f.write_str("studio"),
            EnvironmentSource::File(path) => write!(f, "{}", path.display()),
        }
    }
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
    /// Scale of the specular highlights, 0 (none) to 1 (the original's).
    pub specular_strength: f32,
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
    /// The optics model.
    pub optics: Optics,
    /// The gem's environment.
    pub environment: EnvironmentSource,
    /// The environment's turn about +Y, degrees.
    pub environment_rotation: f32,
    /// Scale of the environment's radiance.
    pub environment_intensity: f32,
    /// Refractive index at 587.6 nm.
    pub ior: f32,
    /// Abbe number; 0: no dispersion.
    pub dispersion: f32,
    /// The colour white turns into after `absorption_distance` inside (sRGB).
    pub absorption_color: Srgb8,
    /// The distance over which white becomes `absorption_color`, sphere radii.
    pub absorption_distance: f32,
    /// Internal segments followed.
    pub bounces: u32,
}

impl CrystalParams {
    /// The `seed` preset (`presets/seed.toml`): the original's shipped material in these
    /// units. A test checks that the file and this value agree.
    pub const SEED: CrystalParams = CrystalParams {
        cell_density: 3.5,
        displacement: 0.6,
        main_color: Srgb8::new(0xec, 0x34, 0x0f),
        base_color: Srgb8::new(0x93, 0x00, 0x14),
        color_blend: 0.838,
        color_mode: ColorMode::Blend,
        specular_color: Srgb8::new(0xcd, 0xb6, 0xab),
        specular_power: 3.11,
        specular_strength: 1.0,
        translucency: 0.871,
        transparency: 0.21,
        tessellation: 64,
        seed: 0,
        light_direction: [-0.45, 0.6, 0.65],
        light_color: Srgb8::new(0xff, 0xf4, 0xd6),
        ambient_color: Srgb8::new(0x4a, 0x52, 0x63),
        camera_distance: 4.6,
        camera_yaw: 0.0,
        camera_pitch: 0.0,
        fov: 40.0,
        background_top: Srgb8::new(0x1f, 0x2b, 0x40),
        background_bottom: Srgb8::new(0x7d, 0x8c, 0xa3),
        optics: Optics::Report,
        environment: EnvironmentSource::Studio,
        environment_rotation: 0.0,
        environment_intensity: 1.0,
        ior: 1.5,
        dispersion: 0.0,
        absorption_color: Srgb8::new(0xff, 0xff, 0xff),
        absorption_distance: 1.0,
        bounces: 4,
    };

    /// These properties with `other`'s optics (`optics`, the environment and its rotation and
    /// intensity, `ior`, `dispersion`, the absorption and `bounces`): the same crystal, lit as
    /// `other` is (the benchmark's gem variant puts a gem preset's optics on its shape).
    pub fn with_optics_of(&self, other: &CrystalParams) -> CrystalParams {
        CrystalParams {
            optics: other.optics,
            environment: other.environment.clone(),
            environment_rotation: other.environment_rotation,
            environment_intensity: other.environment_intensity,
            ior: other.ior,
            dispersion: other.dispersion,
            absorption_color: other.absorption_color,
            absorption_distance: other.absorption_distance,
            bounces: other.bounces,
            ..self.clone()
        }
    }

    /// The gem optics of these properties ([`crate::core::optics`]): the absorption colour
    /// decoded to linear light, the Abbe number None where dispersion is off.
    pub fn gem_optics(&self) -> crate::core::optics::GemOptics {
        crate::core::optics::GemOptics {
            ior: self.ior,
            abbe: (self.dispersion > 0.0).then_some(self.dispersion),
            absorption_color: self.absorption_color.to_linear(),
            absorption_distance: self.absorption_distance,
            bounces: self.bounces,
        }
    }
}

impl Default for CrystalParams {
    /// [`CrystalParams::SEED`].
    fn default() -> Self {
        Self::SEED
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

/// Bad property input, from any source: names the culprit (the file or flag, the key) and
/// what is wrong. The one error type of [`CrystalParams::apply`],
/// [`CrystalParams::apply_assignment`] and the presets.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Where the input came from: a file path, `--set KEY=VALUE`, a preset name, a batch job;
    /// empty where the caller has not said ([`CrystalParams::apply`]; see
    /// [`ParamError::at`]).
    pub origin: String,
    /// What is wrong, naming the key.
    pub message: String,
}

impl ParamError {
    pub(crate) fn new(origin: &str, message: String) -> Self {
        Self {
            origin: origin.to_string(),
            message,
        }
    }

    /// The error with `origin` as where the input came from, unless it already says.
    pub fn at(mut self, origin: &str) -> Self {
        if self.origin.is_empty() {
            self.origin = origin.to_string();
        }
        self
    }
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.origin.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.origin, self.message)
        }
    }
}

impl std::error::Error for ParamError {}

/// The edit distance between two names (insertions, deletions, substitutions).
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != *cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

/// The property nearest to an unknown name, for messages.
fn nearest_name(name: &str) -> Option<&'static str> {
    PROPERTIES
        .iter()
        .map(|p| (levenshtein(name, p.name), p.name))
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
    // Compared as the f32 the property holds: the bounds are f32s, so a bound written in
    // decimal (0.95) is accepted at its own value.
    let f = v as f32;
    let below = if min_exclusive { f <= min } else { f < min };
    if below || f > max || f.is_infinite() {
        let lo = if min_exclusive { "(" } else { "[" };
        return Err(format!(
            "{} = {v} is out of range {lo}{min}, {max}]",
            p.name
        ));
    }
    Ok(f)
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
    /// Sets property `name` from `value`, checked against [`PROPERTIES`]; on bad input
    /// nothing changes and the error names the property (its origin is empty: add yours
    /// with [`ParamError::at`]).
    pub fn apply(&mut self, name: &str, value: &Value) -> Result<(), ParamError> {
        self.apply_checked(name, value)
            .map_err(|message| ParamError::new("", message))
    }

    /// [`CrystalParams::apply`], the message alone.
    pub(crate) fn apply_checked(&mut self, name: &str, value: &Value) -> Result<(), String> {
        let p = property(name).ok_or_else(|| unknown_key_message(name))?;
        match p.kind {
            Kind::Float { .. } => {
                let v = check_float(p, number_of(p, value)?)?;
                let Access::Float(_, field) = p.access else {
                    unreachable!("{name}: a float row reaches a float field")
                };
                *field(self) = v;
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
                let Access::Int(_, field) = p.access else {
                    unreachable!("{name}: an integer row reaches an integer field")
                };
                *field(self) = v as u32;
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
                let Access::Color(_, field) = p.access else {
                    unreachable!("{name}: a colour row reaches a colour field")
                };
                *field(self) = c;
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
                let Access::Direction(_, field) = p.access else {
                    unreachable!("{name}: a direction row reaches a direction field")
                };
                *field(self) = [parts[0] as f32, parts[1] as f32, parts[2] as f32];
            }
            Kind::Optics => {
                let Value::Text(t) = value else {
                    return Err(format!(
                        "{} expects report or gem, got {}",
                        p.name,
                        describe(value)
                    ));
                };
                let Access::Optics(_, field) = p.access else {
                    unreachable!("{name}: an optics row reaches an optics field")
                };
                *field(self) = Optics::ALL
                    .into_iter()
                    .find(|m| m.name() == t.trim())
                    .ok_or_else(|| format!("{} expects report or gem, got '{t}'", p.name))?;
            }
            Kind::Environment => {
                let Value::Text(t) = value else {
                    return Err(format!(
                        "{} expects studio or the path of an .hdr or .exr file, got {}",
                        p.name,
                        describe(value)
                    ));
                };
                let t = t.trim();
                if t.is_empty() {
                    return Err(format!(
                        "{} expects studio or the path of an .hdr or .exr file, got ''",
                        p.name
                    ));
                }
                let Access::Environment(_, field) = p.access else {
                    unreachable!("{name}: an environment row reaches an environment field")
                };
                *field(self) = if t == "studio" {
                    EnvironmentSource::Studio
                } else {
                    EnvironmentSource::File(t.into())
                };
            }
            Kind::Abbe => {
                let v = match value {
                    Value::Text(t) if t.trim() == "off" => 0.0,
                    other => number_of(p, other).map_err(|_| {
                        format!(
                            "{} expects an Abbe number (5 to 1000) or off, got {}",
                            p.name,
                            describe(other)
                        )
                    })?,
                };
                if !(v == 0.0 || (5.0..=1000.0).contains(&v)) {
                    return Err(format!(
                        "{} = {v}: an Abbe number is 5 to 1000 (diamond 55, quartz 70), or off \
                         (0) for no dispersion",
                        p.name
                    ));
                }
                let Access::Float(_, field) = p.access else {
                    unreachable!("{name}: an Abbe row reaches a float field")
                };
                *field(self) = v as f32;
            }
            Kind::ColorMode => {
                let Value::Text(t) = value else {
                    return Err(format!(
                        "{} expects blend, noise or cells, got {}",
                        p.name,
                        describe(value)
                    ));
                };
                let Access::ColorMode(_, field) = p.access else {
                    unreachable!("{name}: a colour-mode row reaches a colour-mode field")
                };
                *field(self) = ColorMode::ALL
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
            .map_err(|e| e.at(&origin))
    }

    /// The value of property `name` as preset text would write it.
    pub fn get(&self, name: &str) -> Option<String> {
        let p = property(name)?;
        Some(match p.access {
            Access::Float(field, _) if p.kind == Kind::Abbe && *field(self) == 0.0 => {
                "off".to_string()
            }
            Access::Float(field, _) => format_float(*field(self)),
            Access::Int(field, _) => field(self).to_string(),
            Access::Color(field, _) => field(self).to_string(),
            Access::Direction(field, _) => field(self)
                .iter()
                .map(|v| format_float(*v))
                .collect::<Vec<_>>()
                .join(","),
            Access::ColorMode(field, _) => field(self).name().to_string(),
            Access::Optics(field, _) => field(self).name().to_string(),
            Access::Environment(field, _) => field(self).to_string(),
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
    fn one_error_type_for_property_input_with_its_origin() {
        let mut p = CrystalParams::default();
        let e = p.apply("displacement", &Value::Number(11.0)).unwrap_err();
        assert!(e.origin.is_empty());
        assert!(e.message.contains("displacement"), "{e}");
        assert_eq!(e.to_string(), e.message);
        let placed = e.clone().at("scene.toml");
        assert_eq!(placed.to_string(), format!("scene.toml: {}", e.message));
        assert_eq!(placed.clone().at("elsewhere"), placed, "an origin is kept");
        let e = p.apply_assignment("displacement=11").unwrap_err();
        assert_eq!(e.origin, "--set displacement=11");
        assert_eq!(p, CrystalParams::default(), "nothing changed");
    }

    #[test]
    fn edit_distance() {
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("displacment", "displacement"), 1);
        assert_eq!(levenshtein("same", "same"), 0);
    }

    #[test]
    fn every_property_round_trips_through_text() {
        let params = CrystalParams::default();
        for p in PROPERTIES {
            let text = params.get(p.name).expect("value");
            let mut other = CrystalParams {
                seed: 7,
                main_color: Srgb8::new(1, 2, 3),
                ..CrystalParams::SEED
            };
            other.apply(p.name, &Value::Text(text.clone())).unwrap();
            assert_eq!(other.get(p.name).unwrap(), text, "{}", p.name);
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
                // The bound as a user writes it (0.95, not 0.949999988079071).
                assert!(
                    p.apply_assignment(&format!("{}={max}", prop.name)).is_ok(),
                    "{}={max}",
                    prop.name
                );
                assert!(p.apply(prop.name, &Value::Number(f64::NAN)).is_err());
            }
        }
    }
}
