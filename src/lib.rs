//! vkcrystal: procedural crystals on explicit Vulkan.
//!
//! A tessellated unit sphere is pushed out along its normals by 3D Voronoi edge distance into
//! flat-faced convex spikes, then lit with Lambert + ambient sky, Phong specular with a Fresnel
//! weight, alpha transparency and Henyey-Greenstein scattering.
//!
//! Data flows one way: [`params::CrystalParams`] (presets, `--set`) →
//! [`push::PushConstants`] (128 bytes) → [`crystal::CrystalRenderer::record`], which draws into
//! a command buffer its host owns. [`headless`] is one host (offscreen, PNG); another program
//! can be a host through [`vk::Recorder::from_raw`].
//!
//! ```no_run
//! let params = vkcrystal::CrystalParams::default();
//! let image = vkcrystal::headless::render(&params, &Default::default(), false)?;
//! image.save("crystal.png").unwrap();
//! # Ok::<(), vkcrystal::Error>(())
//! ```

#![warn(missing_docs)]

pub mod bench;
pub mod camera;
pub mod color;
pub mod crystal;
mod error;
pub mod geometry;
pub mod headless;
pub mod noise;
pub mod params;
pub mod presets;
pub mod push;
pub mod sweep;
pub mod viewer;
pub mod vk;

pub use crystal::{CrystalRenderer, Frame, Geometry, Quality, Shading, TargetFormat};
pub use error::Error;
pub use params::{ColorMode, CrystalParams, ParamError};
pub use push::{PushConstants, View};

/// The compiled SPIR-V of every shader (built from `shaders/` by `build.rs`).
pub mod spirv {
    macro_rules! spv {
        ($name:literal) => {
            include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
        };
    }
    /// Tessellated path: vertex stage.
    pub const CRYSTAL_VERT: &[u8] = spv!("crystal.vert");
    /// Tessellated path: control stage.
    pub const CRYSTAL_TESC: &[u8] = spv!("crystal.tesc");
    /// Tessellated path: evaluation stage.
    pub const CRYSTAL_TESE: &[u8] = spv!("crystal.tese");
    /// Mesh path: vertex stage.
    pub const MESH_VERT: &[u8] = spv!("mesh.vert");
    /// The crystal's fragment stage (default quality).
    pub const CRYSTAL_FRAG: &[u8] = spv!("crystal.frag");
    /// The crystal's fragment stage, `--quality reference`.
    pub const CRYSTAL_REFERENCE_FRAG: &[u8] = spv!("crystal_reference.frag");
    /// The benchmark's flat fragment stage.
    pub const FLAT_FRAG: &[u8] = spv!("flat.frag");
    /// Background: vertex stage.
    pub const BACKGROUND_VERT: &[u8] = spv!("background.vert");
    /// Background: fragment stage.
    pub const BACKGROUND_FRAG: &[u8] = spv!("background.frag");
}
