//! vkcrystal: procedural crystals on explicit Vulkan, drawn into your renderer.
//!
//! A tessellated unit sphere is pushed out along its normals by 3D Voronoi edge distance into
//! flat-faced convex spikes, then lit with Lambert + ambient sky, Phong specular with a Fresnel
//! weight, alpha transparency and Henyey-Greenstein scattering.
//!
//! # Embedding: your device, your allocator, your command buffer
//!
//! With `default-features = false` the crate is the core only (ash, glam, bytemuck,
//! gpu-allocator, log, thiserror) and needs no shader toolchain: the SPIR-V is committed.
//!
//! ```no_run
//! use vkcrystal::ash::{self, vk};
//! use vkcrystal::{Allocator, Camera, CrystalParams, CrystalRenderer, Frame, HostDevice,
//!                 RendererOptions, TargetFormat, Transform};
//!
//! # fn host(instance: &ash::Instance, physical: vk::PhysicalDevice, device: &ash::Device,
//! #         cmd: vk::CommandBuffer, view: glam::Mat4, projection: glam::Mat4)
//! #         -> Result<(), vkcrystal::Error> {
//! // Once, on the host's objects (nothing of vkcrystal's wraps them).
//! let host = HostDevice {
//!     instance,
//!     physical,
//!     device,
//!     features: Default::default(), // the optional features you enabled
//!     debug_utils: false,           // true: every object named, every draw labelled
//!     pipeline_cache: vk::PipelineCache::null(),
//! };
//! let options = RendererOptions::new(TargetFormat::new(
//!     vk::Format::B8G8R8A8_SRGB,
//!     vk::Format::D32_SFLOAT,
//!     vk::SampleCountFlags::TYPE_1,
//! ));
//! // SAFETY: a Vulkan 1.3 device with dynamic rendering, outliving the renderer.
//! let mut crystal = unsafe { CrystalRenderer::new(&host, Allocator::Own, &options)? };
//!
//! // Each frame: prepare outside recording, then draw inside your rendering scope.
//! let params = CrystalParams::default();
//! let frame = Frame {
//!     camera: Camera::Host { view, projection, model: Transform::IDENTITY },
//!     background: false,
//!     ..Frame::new(&params, vk::Extent2D { width: 1280, height: 720 })
//! };
//! crystal.prepare(&frame)?;
//! // SAFETY: `cmd` is recording inside dynamic rendering into the formats above, and the
//! // renderer outlives its execution.
//! unsafe { crystal.cmd_draw(cmd, &frame)? };
//! # Ok(()) }
//! ```
//!
//! - [`CrystalRenderer::new`] takes the host's [`HostDevice`] and an [`Allocator`] (its own, or
//!   the host's `Arc<Mutex<gpu_allocator::vulkan::Allocator>>`); it never submits, never waits
//!   on the device and never destroys what it was given.
//! - [`RendererOptions`]: [`RenderMode::DynamicRendering`] or a [`RenderMode::RenderPass`]
//!   subpass; a [`TargetFormat`] (colour, optional depth and stencil, samples); `_SRGB`, UNORM
//!   (the shaders encode, [`OutputEncoding`]) and float (HDR) colour targets; the depth compare
//!   (reverse-Z).
//! - [`Frame`]: the properties, a viewport rectangle in the target, the orbit [`Camera`] or the
//!   host's view, projection and model [`Transform`]; 128 bytes of push constants per draw and
//!   no other per-frame state, so any number of frames can be in flight.
//! - `examples/`: `headless`, `ash_host` (own device, shared allocator, dynamic rendering, a
//!   floor the crystal depth-tests against), `render_pass_host` (render pass, UNORM,
//!   reverse-Z, viewport rectangles), `winit_host` (own swapchain, three frames in flight).
//!
//! | vkcrystal | ash | gpu-allocator | glam | Vulkan | Rust |
//! | --- | --- | --- | --- | --- | --- |
//! | 0.1 | 0.38 | 0.28 | 0.30 | 1.3 (`dynamicRendering` for dynamic rendering; `tessellationShader`, `fillModeNonSolid` optional) | 1.85 |
//!
//! # The rest of the crate
//!
//! Data flows one way: [`CrystalParams`] (presets, `--set`) → [`PushConstants`] (128 bytes) →
//! [`CrystalRenderer`]. [`core`] is what the above needs; [`host`] holds vkcrystal's own hosts
//! (feature `headless`: offscreen rendering to images; feature `viewer`: a window with a
//! property panel); `tools` the benchmark (feature `bench`), batch renders, turntables and the
//! report's figures (feature `batch`) and mesh files (feature `export`); [`vk`] the Vulkan
//! layer, of which only vkcrystal's own device is public.
//!
//! The crystal as geometry instead of tessellation stages, for a host's own vertex buffers
//! (no GPU needed): [`core::mesh::CrystalMesh`], the exact displaced surface cut along its
//! ridges, watertight.
//!
//! ```
//! let mesh = vkcrystal::core::mesh::CrystalMesh::build(&vkcrystal::CrystalParams::default(), 32)
//!     .expect("detail in range");
//! mesh.check_closed().expect("watertight");
//! let shaded = mesh.shaded(); // positions, normals (a vertex per facet at ridges), indices
//! assert_eq!(shaded.indices.len(), mesh.triangles.len() * 3);
//! ```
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
#[cfg(any(feature = "bench", feature = "batch", feature = "export"))]
pub mod tools;
pub mod vk;

pub use crate::core::camera::{Camera, Transform};
pub use crate::core::options::{
    Allocator, DeviceFeatures, Geometry, HostDevice, Named, OutputEncoding, Quality, RenderMode,
    RendererOptions, TargetFormat,
};
pub use crate::core::params::{ColorMode, CrystalParams, ParamError};
pub use crate::core::push::{PushConstants, View};
pub use crate::core::renderer::{CrystalRenderer, Frame, Tile};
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
