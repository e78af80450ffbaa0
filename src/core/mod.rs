//! The core: what an embedding program draws with, and what the drawing is made of. Every
//! module here is free of files and windows (but `presets`, behind its feature, and
//! `environment`'s file reader, behind `headless`); none records anything but into a command
//! buffer the host owns. From the bottom up (`tests/layers.rs` holds the order):
//!
//! - [`bvh`], [`color`], [`noise`], `fast_map`, [`pack`], [`spirv`]: the ray tree over a
//!   triangle mesh (CPU mirror of `shaders/include/bvh.glsl`), sRGB, the Voronoi noise (CPU
//!   mirrors of `shaders/include/color.glsl`, `hash.glsl` and `voronoi.glsl`), the mesh
//!   builders' hash map, the GLSL packing built-ins, the compiled shaders; then [`geometry`],
//!   the icosahedron patches and the CPU icosphere;
//! - [`params`]: [`params::CrystalParams`] and its enums, the `seed` defaults;
//!   [`environment`]: the gem's environment maps (the built-in `studio`, files), the CPU mirror
//!   of the map and its lookup in `gem.glsl`;
//! - [`properties`]: the one table of properties and ranges, and the properties by name
//!   (validation, `--set`); [`camera`]: the orbit camera and the host's camera and model
//!   transform; [`mesh`]: the crystal as a watertight triangle mesh with sharp ridges (export,
//!   a host's own vertex buffers, the tests' ground truth);
//! - `presets` (feature `presets`): TOML preset files and the built-in presets; [`push`]: the
//!   128-byte push block, mirrored once from `shaders/include/push_constants.glsl`; [`optics`]:
//!   the gem model's formulas and the exact surface met by rays, the CPU mirror of `gem.glsl`;
//! - [`options`]: what a host chooses (target formats, render mode, geometry, quality, the
//!   device features and allocator it hands over);
//! - [`renderer`]: [`renderer::CrystalRenderer`], the pipelines and the recording of one crystal
//!   into a command buffer the host owns.
//!
//! `creases` (the CPU mirror of `creases.glsl`, vertices snapped onto the ridges and valleys)
//! is built for the library's unit tests only.

pub mod bvh;
pub mod camera;
pub mod color;
#[cfg(test)]
mod creases;
pub mod environment;
mod fast_map;
pub mod geometry;
pub mod mesh;
pub mod noise;
pub mod optics;
pub mod options;
pub mod pack;
pub mod params;
#[cfg(feature = "presets")]
pub mod presets;
pub mod properties;
pub mod push;
pub mod renderer;
pub mod spirv;
