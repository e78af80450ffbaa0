//! The one table of properties: each name (the [`CrystalParams`] field it reaches), the
//! original's property, the kind and range, a description. Validation, the CLI's help, the
//! viewer's panel and preset files all read it.

use crate::core::color::Srgb8;
use crate::core::params::{ColorMode, CrystalParams, EnvironmentSource, Optics};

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
        Kind::Int { min: 0, max: 8 },
        "gem: internal segments followed; what is left after the last leaves unrefracted",
        "segments",
    ),
];

/// Looks a property up by name.
pub fn property(name: &str) -> Option<&'static Property> {
    PROPERTIES.iter().find(|p| p.name == name)
}
