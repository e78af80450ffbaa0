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
//! use std::sync::{Arc, Mutex};
//! use vkcrystal::ash::vk;
//! use vkcrystal::glam::{Mat4, Vec3};
//! use vkcrystal::{AllocatorChoice, Camera, CrystalParams, CrystalRenderer, DeviceFeatures,
//!                 Frame, HostDevice, RendererOptions, TargetFormat, Transform};
//! # #[allow(clippy::too_many_arguments)]
//! # fn host(
//! #     instance: &vkcrystal::ash::Instance,
//! #     physical: vk::PhysicalDevice,
//! #     device: &vkcrystal::ash::Device,
//! #     enabled_features: vk::PhysicalDeviceFeatures,
//! #     allocator: Arc<Mutex<gpu_allocator::vulkan::Allocator>>,
//! #     command_buffer: vk::CommandBuffer,
//! #     extent: vk::Extent2D,
//! # ) -> Result<CrystalRenderer, vkcrystal::Error> {
//!
//! // Once, on your objects: your instance, physical device and Vulkan 1.3 device (with
//! // dynamicRendering; `vkcrystal::requirements` lists what else it can use), the features
//! // you created the device with, and your gpu-allocator.
//! let host = HostDevice {
//!     instance: &instance,
//!     physical,
//!     device: &device,
//!     features: DeviceFeatures::from_vk(&enabled_features),
//!     debug_utils: false, // true if you enabled VK_EXT_debug_utils: every object named
//!     pipeline_cache: vk::PipelineCache::null(),
//! };
//! let options = RendererOptions::new(TargetFormat::new(
//!     vk::Format::B8G8R8A8_SRGB,
//!     vk::Format::D32_SFLOAT,
//!     vk::SampleCountFlags::TYPE_1,
//! ));
//! // SAFETY: the device is as above, outlives the renderer, and the allocator is its own.
//! let shared = AllocatorChoice::Shared(allocator.clone());
//! let mut crystal = unsafe { CrystalRenderer::new(&host, shared, &options)? };
//!
//! // Each frame: your camera, the properties, then prepare and draw.
//! let aspect = extent.width as f32 / extent.height as f32;
//! let params = CrystalParams::default();
//! let frame = Frame {
//!     camera: Camera::Host {
//!         view: Mat4::look_at_rh(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y),
//!         projection: vkcrystal::perspective(0.7, aspect, 0.1, 100.0, false),
//!         model: Transform::IDENTITY,
//!     },
//!     background: false,
//!     ..Frame::new(&params, extent) // geometry: tessellated if the device can, else mesh
//! };
//! crystal.prepare(&frame)?; // the pipelines (and mesh) this frame needs, made once
//! // SAFETY: `command_buffer` is recording inside your vkCmdBeginRendering into attachments
//! // of the formats above, and `crystal` outlives the GPU's work on it.
//! unsafe { crystal.cmd_draw(command_buffer, &frame)? };
//! # Ok(crystal) }
//! ```
//!
//! `tests/outside_crate.rs` compiles the lines above (the embedding sections of the README
//! and of docs/embedding.md hold the same lines, checked) in a crate of their own that
//! depends on vkcrystal with `default-features = false`, and runs them on a plain-ash host
//! with validation on.
//!
//! - [`CrystalRenderer::new`] takes the host's [`HostDevice`] and an [`AllocatorChoice`]
//!   (its own gpu-allocator, or the host's `Arc<Mutex<gpu_allocator::vulkan::Allocator>>`);
//!   it never submits, never waits on the device and never destroys what it was given.
//! - [`DeviceFeatures::from_vk`] (or [`DeviceFeatures::from_vk2`]) reads what the host
//!   enabled from the struct it enabled it with; [`DeviceFeatures::enable_usable`] turns on,
//!   in the host's own struct, the optional features vkcrystal can use where the device has
//!   them; [`requirements`] lists the version, features and extensions.
//! - [`RendererOptions`]: [`RenderMode::DynamicRendering`] or a [`RenderMode::RenderPass`]
//!   subpass; a [`TargetFormat`] (colour, optional depth and stencil, samples); `_SRGB`, UNORM
//!   (the shaders encode, [`OutputEncoding`]) and float (HDR) colour targets; the depth compare
//!   (reverse-Z).
//! - [`Frame`]: the properties, a viewport rectangle in the target, the orbit [`Camera`] or the
//!   host's view, projection ([`perspective`]: Vulkan's y-down, 0..1 depth) and model
//!   [`Transform`], the geometry path (None: [`Geometry::for_device`]); 128 bytes of push
//!   constants per draw and no other per-frame state, so any number of frames can be in
//!   flight.
//! - [`glam`] and [`ash`] are re-exported: the versions the API takes.
//! - [`CrystalRenderer::gpu_memory`]: vkcrystal's GPU allocations (named `vkcrystal: ...` in
//!   the allocator), their peak, and what teardown found still allocated.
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
//! layer, of which what a program that lets vkcrystal make its own instance and device needs
//! is public ([`vk::Instance`], [`vk::InstanceOptions`], [`vk::Device`], [`vk::DeviceInfo`],
//! [`vk::MessageCounts`]); an embedding host needs none of it. Each layer imports only from
//! those below it (`vk` < the error type < `core` < `host` < `tools`), and unsafe code lives
//! in `vk`: the repository's `ARCHITECTURE.md` draws the layers and the data flow.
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
// Unsafe code lives under `vk/`; elsewhere the compiler refuses it, but for the renderer's
// `unsafe fn`s: contracts a host holds (each allows it by name, and tests/layers.rs checks that
// nothing else does).
#![deny(unsafe_code)]

pub mod core;
mod error;
pub mod host;
#[cfg(any(feature = "bench", feature = "batch", feature = "export"))]
pub mod tools;
#[allow(unsafe_code)]
pub mod vk;

pub use crate::core::camera::{perspective, Camera, Transform};
pub use crate::core::options::{
    requirements, AllocatorChoice, DeviceFeatures, Geometry, HostDevice, Named, OutputEncoding,
    Quality, RenderMode, RendererOptions, TargetFormat,
};
pub use crate::core::params::{ColorMode, CrystalParams};
pub use crate::core::push::{PushConstants, View};
pub use crate::core::renderer::{CrystalRenderer, Frame, HostEnvironment, Tile};
pub use crate::core::spirv;
pub use ash;
pub use error::{Error, ParamError};
/// The glam that [`Camera::Host`], [`Transform`] and [`perspective`] take and give (0.30).
pub use glam;
