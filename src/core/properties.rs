//! The one table of properties, and the properties by name: each name (the [`CrystalParams`]
//! field it reaches), the original's property, the kind and range, a description; and
//! [`CrystalParams::apply`], [`CrystalParams::apply_assignment`] and [`CrystalParams::get`],
//! which check every value from users against the table (`--set KEY=VALUE`, presets, the
//! viewer's panel, batch jobs). Validation, the CLI's help, the viewer's panel and preset files
//! all read it.

use crate::core::color::Srgb8;
use crate::core::params::{ColorMode, CrystalParams, EnvironmentSource, Optics};
use crate::error::ParamError;
use std::fmt;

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
    /// One of the optics models' names (`report`, `gem`).
    Optics,
    /// An environment: `studio` (built in) or the path of an equirectangular `.hdr` / `.exr`.
    Environment,
    /// An Abbe number in `5..=1000` (lower: more dispersion), or `off` (also written 0).
    Abbe,
}

impl Kind {
    /// The value's type in one word: `float`, `integer`, `colour`, `direction`, `name`,
    /// `environment` or `abbe`.
    pub fn type_name(&self) -> &'static str {
        match self {
            Kind::Float { .. } => "float",
            Kind::Int { .. } => "integer",
            Kind::Color => "colour",
            Kind::Direction => "direction",
            Kind::ColorMode | Kind::Optics => "name",
            Kind::Environment => "environment",
            Kind::Abbe => "abbe",
        }
    }

    /// What validation accepts, as a user writes it: `0 < x <= 10`, `1 to 64`, `#rrggbb`, the
    /// names, ...
    pub fn accepted(&self) -> String {
        match *self {
            Kind::Float {
                min,
                max,
                min_exclusive,
            } => format!(
                "{min} {} x <= {max}",
                if min_exclusive { "<" } else { "<=" }
            ),
            Kind::Int { min, max } => format!("{min} to {max}"),
            Kind::Color => "#rrggbb".into(),
            Kind::Direction => "x,y,z (not all 0)".into(),
            Kind::ColorMode => crate::core::params::ColorMode::ALL
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(" | "),
            Kind::Optics => crate::core::params::Optics::ALL
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(" | "),
            Kind::Environment => "studio | FILE.hdr | FILE.exr".into(),
            Kind::Abbe => "5 to 1000, or off".into(),
        }
    }
}

/// Where a property's value lives in [`CrystalParams`]: read and write accessors of the field
/// the row is named after (made by the table's `row!` macro, so each name is written once).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Access {
    Float(
        fn(&CrystalParams) -> &f32,
        fn(&mut CrystalParams) -> &mut f32,
    ),
    Int(
        fn(&CrystalParams) -> &u32,
        fn(&mut CrystalParams) -> &mut u32,
    ),
    Color(
        fn(&CrystalParams) -> &Srgb8,
        fn(&mut CrystalParams) -> &mut Srgb8,
    ),
    Direction(
        fn(&CrystalParams) -> &[f32; 3],
        fn(&mut CrystalParams) -> &mut [f32; 3],
    ),
    ColorMode(
        fn(&CrystalParams) -> &ColorMode,
        fn(&mut CrystalParams) -> &mut ColorMode,
    ),
    Optics(
        fn(&CrystalParams) -> &Optics,
        fn(&mut CrystalParams) -> &mut Optics,
    ),
    Environment(
        fn(&CrystalParams) -> &EnvironmentSource,
        fn(&mut CrystalParams) -> &mut EnvironmentSource,
    ),
}

/// One row of the property table.
#[derive(Debug, Clone, Copy)]
pub struct Property {
    /// Key in presets and `--set`: the name of the [`CrystalParams`] field.
    pub name: &'static str,
    /// The original Unity shader's property, if it had one.
    pub original: Option<&'static str>,
    /// Kind and range.
    pub kind: Kind,
    /// One line for humans.
    pub description: &'static str,
    /// The unit of a number (`radii`, `degrees`, ...), `sRGB` for colours, `direction` for
    /// directions; empty where the value has none (a factor, a name).
    pub unit: &'static str,
    pub(crate) access: Access,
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

/// A row of [`PROPERTIES`]: the field's name (also the key), how to reach it, the original's
/// property, the kind and range, the description and the unit.
macro_rules! row {
    ($field:ident, $access:ident, $original:expr, $kind:expr, $description:expr, $unit:expr $(,)?) => {
        Property {
            name: stringify!($field),
            original: $original,
            kind: $kind,
            description: $description,
            unit: $unit,
            access: Access::$access(|p| &p.$field, |p| &mut p.$field),
        }
    };
}

/// Every property, its range and its meaning: the one table that validation, the CLI's help and
/// the viewer's panel read.
pub const PROPERTIES: &[Property] = &[
    row!(
        cell_density,
        Float,
        Some("_CellDensity (a cell size: density = radius / size)"),
        float(0.0, 1000.0, true),
        "Voronoi cells per unit of sphere radius",
        "cells per radius",
    ),
    row!(
        displacement,
        Float,
        Some("_Strength (in object units; ours in radii)"),
        float(0.0, 10.0, false),
        "outward push, in sphere radii per cell unit of edge distance",
        "radii per cell unit",
    ),
    row!(
        main_color,
        Color,
        Some("_Color"),
        Kind::Color,
        "main colour (sRGB)",
        "sRGB",
    ),
    row!(
        base_color,
        Color,
        Some("_BaseColor"),
        Kind::Color,
        "base colour (sRGB)",
        "sRGB",
    ),
    row!(
        color_blend,
        Float,
        Some("_BorderSize"),
        float(0.0, 1.0, false),
        "blend from base (0) to main or cell colour (1)",
        "",
    ),
    row!(
        color_mode,
        ColorMode,
        None,
        Kind::ColorMode,
        "blend | noise | cells",
        "",
    ),
    row!(
        specular_color,
        Color,
        Some("_SpecularColor"),
        Kind::Color,
        "specular colour at normal incidence (sRGB)",
        "sRGB",
    ),
    row!(
        specular_power,
        Float,
        Some("_SpecularPower"),
        float(0.0, 1000.0, true),
        "Phong exponent",
        "",
    ),
    row!(
        specular_strength,
        Float,
        None,
        float(0.0, 1.0, false),
        "scale of the specular highlights: 0 none (the report's Figure 3, left), 1 the original's",
        "",
    ),
    row!(
        translucency,
        Float,
        Some("_Translucency"),
        float(0.0, 0.95, false),
        "Henyey-Greenstein g (forward scattering)",
        "",
    ),
    row!(
        transparency,
        Float,
        Some("_Transparency"),
        float(0.0, 1.0, false),
        "alpha = 1 - edge distance x transparency",
        "",
    ),
    row!(
        tessellation,
        Int,
        None,
        Kind::Int {
            min: 1,
            max: MAX_TESSELLATION_ENCODABLE as i64,
        },
        "subdivisions per icosahedron edge (1 to the device limit)",
        "segments per edge",
    ),
    row!(
        seed,
        Int,
        None,
        Kind::Int {
            min: 0,
            max: u32::MAX as i64,
        },
        "noise seed: each seed is a different crystal",
        "",
    ),
    row!(
        light_direction,
        Direction,
        None,
        Kind::Direction,
        "x,y,z pointing towards the light (+x right, +y up, +z to the camera)",
        "direction",
    ),
    row!(
        light_color,
        Color,
        None,
        Kind::Color,
        "directional light colour (sRGB)",
        "sRGB",
    ),
    row!(
        ambient_color,
        Color,
        None,
        Kind::Color,
        "ambient sky light (sRGB)",
        "sRGB",
    ),
    row!(
        camera_distance,
        Float,
        None,
        float(1.0, 1000.0, true),
        "camera distance from the centre, in sphere radii",
        "radii",
    ),
    row!(
        camera_yaw,
        Float,
        None,
        float(-360.0, 360.0, false),
        "degrees about +y; 0 puts the camera on +z",
        "degrees",
    ),
    row!(
        camera_pitch,
        Float,
        None,
        float(-89.0, 89.0, false),
        "degrees above the equator",
        "degrees",
    ),
    row!(
        fov,
        Float,
        None,
        float(5.0, 150.0, false),
        "vertical field of view, degrees",
        "degrees",
    ),
    row!(
        background_top,
        Color,
        None,
        Kind::Color,
        "sky gradient at the top of the image (sRGB)",
        "sRGB",
    ),
    row!(
        background_bottom,
        Color,
        None,
        Kind::Color,
        "sky gradient at the bottom of the image (sRGB)",
        "sRGB",
    ),
    row!(
        optics,
        Optics,
        None,
        Kind::Optics,
        "report (the report's shading, alpha over the sky) | gem (refraction, internal \
         reflection, dispersion and absorption under an environment)",
        "",
    ),
    row!(
        environment,
        Environment,
        None,
        Kind::Environment,
        "gem: studio (built in) or an equirectangular .hdr / .exr file (+y up, the image's \
         centre facing -z)",
        "",
    ),
    row!(
        environment_rotation,
        Float,
        None,
        float(-360.0, 360.0, false),
        "gem: degrees the environment turns about +y",
        "degrees",
    ),
    row!(
        environment_intensity,
        Float,
        None,
        float(0.0, 100.0, false),
        "gem: scale of the environment's radiance",
        "",
    ),
    row!(
        ior,
        Float,
        None,
        float(1.0, 4.0, false),
        "gem: refractive index at 587.6 nm (the d line)",
        "",
    ),
    row!(
        dispersion,
        Float,
        None,
        Kind::Abbe,
        "gem: Abbe number (diamond 55, quartz 70; lower parts the colours more) or off",
        "Abbe number",
    ),
    row!(
        absorption_color,
        Color,
        None,
        Kind::Color,
        "gem: the colour white light turns into after absorption_distance inside (sRGB)",
        "sRGB",
    ),
    row!(
        absorption_distance,
        Float,
        None,
        float(0.0, 1000.0, true),
        "gem: the distance (sphere radii) over which white becomes absorption_color",
        "radii",
    ),
    row!(
        bounces,
        Int,
        None,
        Kind::Int { min: 0, max: 64 },
        "gem: surface meetings each branch of the tree of paths is followed through (spiky \
         crystals need 24 to 32 to approach a path tracer); what is left leaves along its direction",
        "meetings",
    ),
];

/// The properties only the gem's optics reads.
const GEM_ONLY: [&str; 8] = [
    "environment",
    "environment_rotation",
    "environment_intensity",
    "ior",
    "dispersion",
    "absorption_color",
    "absorption_distance",
    "bounces",
];

/// The properties only the report's model reads (the gem draws its environment behind it and
/// carries its own values in their push-constant words).
const REPORT_ONLY: [&str; 9] = [
    "main_color",
    "base_color",
    "color_blend",
    "color_mode",
    "translucency",
    "transparency",
    "ambient_color",
    "background_top",
    "background_bottom",
];

/// Whether the property `name` has no effect under `optics` (a value given for it there would
/// be silently dropped: callers warn).
pub fn ignored_under(name: &str, optics: crate::core::params::Optics) -> bool {
    use crate::core::params::Optics;
    match optics {
        Optics::Report => GEM_ONLY.contains(&name),
        Optics::Gem => REPORT_ONLY.contains(&name),
    }
}

/// Looks a property up by name.
pub fn property(name: &str) -> Option<&'static Property> {
    PROPERTIES.iter().find(|p| p.name == name)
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

/// The edit distance between two names (insertions, deletions, substitutions).
pub(crate) fn levenshtein(a: &str, b: &str) -> usize {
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

/// The name of `names` nearest to an unknown `name` (a few edits away, or containing it), for
/// messages.
pub(crate) fn nearest<'a>(name: &str, names: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    names
        .into_iter()
        .map(|n| (levenshtein(name, n), n))
        .filter(|(d, n)| *d <= 3.max(n.len() / 3) || n.contains(name) && name.len() >= 3)
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
}

/// The property nearest to an unknown name, for messages.
fn nearest_name(name: &str) -> Option<&'static str> {
    nearest(name, PROPERTIES.iter().map(|p| p.name))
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
    fn the_optics_lists_name_real_properties() {
        for name in GEM_ONLY.iter().chain(&REPORT_ONLY) {
            assert!(property(name).is_some(), "{name}");
        }
        // The gem's own properties say so in their descriptions, and only those.
        for p in PROPERTIES {
            assert_eq!(
                p.description.starts_with("gem:"),
                GEM_ONLY.contains(&p.name),
                "{}",
                p.name
            );
        }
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
