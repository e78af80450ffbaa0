//! The core: what an embedding program needs and nothing more.
//!
//! - [`properties`]: the one table of properties and ranges; [`params`]: [`params::CrystalParams`],
//!   validation and `--set`;
//! - `presets` (feature `presets`): TOML preset files and the built-in presets;
//! - [`push`]: the 128-byte push block, mirrored once from `shaders/include/push_constants.glsl`;
//! - [`camera`]: the orbit camera and the host's own camera and model transform;
//! - [`color`], [`noise`], [`creases`]: CPU mirrors of `shaders/include/color.glsl`,
//!   `voronoi.glsl` and `creases.glsl` (vertices snapped onto the ridges and valleys);
//! - [`geometry`]: the icosahedron patches and the CPU icosphere;
//! - [`mesh`]: the crystal as a watertight triangle mesh with sharp ridges (export, or a host's
//!   own vertex buffers);
//! - [`environment`] and [`optics`]: the gem optics' environment maps (the built-in `studio`)
//!   and its model on the CPU (dielectric Fresnel, refraction and total internal reflection,
//!   dispersion, Beer–Lambert, rays meeting the exact surface) with a reference renderer;
//! - [`renderer`]: [`renderer::CrystalRenderer`], the pipelines and the recording of one crystal
//!   into a command buffer the host owns.

pub mod camera;
pub mod color;
pub mod creases;
pub mod environment;
pub mod geometry;
pub mod mesh;
pub mod noise;
pub mod optics;
pub mod options;
pub mod params;
#[cfg(feature = "presets")]
pub mod presets;
pub mod properties;
pub mod push;
pub mod renderer;
