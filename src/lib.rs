//! vkcrystal: procedural crystals on explicit Vulkan.
//!
//! A tessellated unit sphere is pushed out along its normals by 3D Voronoi edge distance into
//! flat-faced convex spikes, then lit with Lambert + ambient sky, Phong specular with a Fresnel
//! weight, alpha transparency and Henyey-Greenstein scattering.
//!
//! Data flows one way: [`CrystalParams`] (presets, `--set`) → [`PushConstants`] (128 bytes) →
//! [`CrystalRenderer`], which records into a command buffer its host owns.
//!
//! ```no_run
//! # #[cfg(feature = "headless")] {
//! let params = vkcrystal::CrystalParams::default();
//! let image = vkcrystal::host::headless::render(&params, &Default::default(), false)?;
//! image.save("crystal.png").unwrap();
//! # }
//! # Ok::<(), vkcrystal::Error>(())
//! ```

#![warn(missing_docs)]

pub mod core;
mod error;
pub mod host;
#[cfg(feature = "bench")]
pub mod tools;
pub mod vk;

pub use crate::core::camera::{Camera, Transform};
pub use crate::core::options::{
    Allocator, DeviceFeatures, Geometry, HostDevice, OutputEncoding, Quality, RenderMode,
    RendererOptions, TargetFormat,
};
pub use crate::core::params::{ColorMode, CrystalParams, ParamError};
pub use crate::core::push::{PushConstants, View};
pub use crate::core::renderer::{CrystalRenderer, Frame};
pub use ash;
pub use error::Error;

/// The compiled SPIR-V of every shader: `shaders/spirv/*.spv` as committed, or, with the
/// repository-internal `shader-compiler` feature, what `build.rs` compiled from `shaders/`.
pub mod spirv {
    #[cfg(feature = "shader-compiler")]
    macro_rules! spv {
        ($name:literal) => {
            include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
        };
    }
    #[cfg(not(feature = "shader-compiler"))]
    macro_rules! spv {
        ($name:literal) => {
            include_bytes!(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/shaders/spirv/",
                $name,
                ".spv"
            ))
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

    /// Every shader: (source file name under `shaders/`, SPIR-V).
    pub const ALL: &[(&str, &[u8])] = &[
        ("background.frag", BACKGROUND_FRAG),
        ("background.vert", BACKGROUND_VERT),
        ("crystal.frag", CRYSTAL_FRAG),
        ("crystal.tesc", CRYSTAL_TESC),
        ("crystal.tese", CRYSTAL_TESE),
        ("crystal.vert", CRYSTAL_VERT),
        ("crystal_reference.frag", CRYSTAL_REFERENCE_FRAG),
        ("flat.frag", FLAT_FRAG),
        ("mesh.vert", MESH_VERT),
    ];
}
