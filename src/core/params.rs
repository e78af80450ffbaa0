//! The crystal's properties as values: [`CrystalParams`], its enums and the `seed` defaults.
//!
//! Values from users (presets, `--set`, the panel, batch jobs, the C API) reach it only through
//! [`CrystalParams::apply`], which [`crate::core::properties`] defines beside the table it
//! checks them against.

use crate::core::color::Srgb8;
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
    /// Surface meetings each branch of a gem's tree of paths is followed through.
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
}

/// A bound on the crystal's radius: 1 + displacement x the largest edge distance (below 1).
pub fn crystal_radius(params: &CrystalParams) -> f32 {
    1.0 + params.displacement
}

impl Default for CrystalParams {
    /// [`CrystalParams::SEED`].
    fn default() -> Self {
        Self::SEED
    }
}
