//! The core: the crystal's pipelines and the recording of one crystal into a command buffer
//! the host owns.
//!
//! `frame`: [`Frame`], one draw's input; `pipelines`: the pipelines, made per pass key;
//! `environments`: a gem's environment on the GPU; `meshes`: the mesh path's icosphere
//! levels; `record`: the push constants and the recording into the host's command buffer.
//!
//! # Design
//!
//! - **The host owns everything that runs**: the command buffers, the attachments, the queue,
//!   the synchronisation. [`CrystalRenderer::cmd_draw`] records draws, state and push
//!   constants into the host's command buffer, inside the host's rendering scope (dynamic
//!   rendering or a render pass subpass); it records no barrier, begins no rendering, submits
//!   nothing and never waits on the device.
//! - **No mutable GPU state.** Every per-frame value (properties, camera, viewport) travels in
//!   128 bytes of push constants; the only buffers are the immutable icosahedron patches and
//!   the mesh path's icosphere of each level prepared. So any number of command buffers can be
//!   in flight at once, each recorded with other properties.
//! - **Pipelines are made on demand** by [`CrystalRenderer::prepare`], one per (geometry,
//!   view, colour mode) a frame uses, and kept. Both transparency passes share one pipeline:
//!   the cull mode is dynamic state.
//! - **Threads.** `CrystalRenderer` is `Send + Sync`: `cmd_draw` takes `&self`, so several
//!   threads may record it into different command buffers at once; `prepare` takes
//!   `&mut self`.
//! - **What can go wrong is found before recording**: `prepare` and `cmd_draw` check the
//!   frame against the device (tessellation level, wireframe support, viewport size) and return
//!   an [`Error`] without touching the command buffer.

use crate::core::camera::Camera;
use crate::core::geometry;
use crate::core::options::{
    AllocatorChoice, Geometry, HostDevice, RenderMode, RendererOptions, Shading, TargetFormat,
};
use crate::core::push::{BackgroundPush, PushConstants, View};
use crate::core::spirv;
use crate::error::Error;
use crate::vk::{vk, Buffer, DescriptorSetLayout, Device, Pipeline, PipelineLayout, ShaderModule};
use std::sync::Arc;

mod environments;
mod frame;
mod meshes;
mod pipelines;
mod ray_trees;
mod record;

use environments::GpuEnvironment;
pub use environments::{HostEnvironment, STUDIO_WIDTH};
pub use frame::{Frame, Tile};
use meshes::MeshBuffers;
use pipelines::{full_screen_pipeline, PassKey, Passes};
pub use ray_trees::RayTreeInfo;
pub use record::GUARD_BAND;

/// The shaders' specialisation constant IDs, mirrored from
/// `shaders/include/spec_constants.glsl` and `shaders/crystal.tesc` (a test checks them
/// against the SPIR-V). Every crystal pipeline passes all of them to every stage.
pub mod spec_id {
    /// What to show: [`crate::core::push::View`] as u32.
    pub const VIEW: u32 = 0;
    /// How to colour: [`crate::core::params::ColorMode::index`].
    pub const COLOR_MODE: u32 = 1;
    /// Tessellation control: 1 adaptive levels and patch culling, 0 every patch at the
    /// highest level (the reference).
    pub const ADAPTIVE: u32 = 2;
    /// Fragment stages: [`crate::core::options::OutputEncoding`] as u32 (0 linear, 1 sRGB).
    pub const OUTPUT_ENCODING: u32 = 3;
    /// The gem's fragment stage: 1 where the channels part (dispersion), 0 where one path
    /// carries all three.
    pub const GEM_DISPERSION: u32 = 4;
    /// The default fragment stage: the colour attachment's samples per pixel where the device
    /// places them at the standard locations (an occluding ridge then sets the sample mask),
    /// else 1.
    pub const SAMPLES: u32 = 5;
}

/// The shader modules, kept to make pipelines when a frame first needs them.
struct Modules {
    frag: ShaderModule,
    /// The gem optics' fragment stage (`optics = "gem"`): under vkcrystal's own environment
    /// and under a host's environment image.
    gem_frag: [ShaderModule; 2],
    /// The environment behind a gem: vertex stage, fragment stage under vkcrystal's own
    /// environment and under a host's image.
    environment: [ShaderModule; 3],
    mesh_vert: ShaderModule,
    /// Vertex, control and evaluation stages, where the device has tessellation.
    tessellation: Option<[ShaderModule; 3]>,
}

/// The crystal's pipelines and geometry for one [`RendererOptions`].
///
/// Made on a host's device with [`CrystalRenderer::new`]; the headless renderer and the
/// viewer make theirs on their own device. Dropping it destroys its pipelines and buffers at
/// once: the host must first have waited for every command buffer it recorded (see
/// [`CrystalRenderer::cmd_draw`]).
pub struct CrystalRenderer {
    device: Arc<Device>,
    options: RendererOptions,
    layout: Arc<PipelineLayout>,
    /// The gem's layout under a host's environment image (its set 0 a combined image sampler;
    /// push constants as `layout`'s).
    image_layout: Arc<PipelineLayout>,
    background_layout: Arc<PipelineLayout>,
    shading: Shading,
    modules: Modules,
    passes: Vec<Passes>,
    background: Pipeline,
    /// The environment behind a gem, made when a frame first needs it: under vkcrystal's own
    /// maps and under a host's image.
    environment_background: [Option<Pipeline>; 2],
    /// Set 0 of `layout` and of `image_layout`.
    environment_layouts: [Arc<DescriptorSetLayout>; 2],
    /// Set 1 of both: the gem's ray tree.
    ray_tree_layout: Arc<DescriptorSetLayout>,
    /// The ray trees built, the current one last (the others stay until released with the
    /// environments, for frames in flight).
    ray_trees: Vec<ray_trees::GpuRayTree>,
    /// The environments uploaded, the current one last (the others stay until released, for
    /// frames in flight).
    environments: Vec<GpuEnvironment>,
    /// Whether a host's environment image stays current whatever the frames'
    /// `CrystalParams::environment` say (from [`CrystalRenderer::use_host_environment`] until
    /// [`CrystalRenderer::use_own_environment`]).
    host_environment: bool,
    patches: Buffer,
    meshes: Vec<MeshBuffers>,
}

/// The tessellation level the mesh path allows where the device has no tessellation limit
/// (the minimum `maxTessellationGenerationLevel` the specification guarantees).
pub const MESH_MAX_LEVEL: u32 = 64;

/// What a device cannot draw of a frame ([`CrystalRenderer::device_limit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeviceLimit {
    /// The tessellated path, on a device without tessellation shaders enabled.
    NoTessellation,
    /// A tessellation level above the device's highest for the frame's geometry.
    Level {
        /// The properties' level.
        level: u32,
        /// The device's highest.
        max: u32,
    },
    /// The wireframe view, without `fillModeNonSolid`.
    NoWireframe,
    /// An area larger than `maxViewportDimensions`.
    Area {
        /// The area's width.
        width: u32,
        /// The area's height.
        height: u32,
        /// `maxViewportDimensions`.
        max: [u32; 2],
    },
}

/// The highest tessellation level the device `info` describes allows for its best geometry
/// ([`Geometry::for_device`]): what a frame that names no geometry may ask.
pub fn best_max_level(info: &crate::vk::DeviceInfo) -> u32 {
    let features = crate::vk::DeviceFeatures {
        tessellation: info.tessellation,
        ..Default::default()
    };
    max_level_on(info, Geometry::for_device(&features))
}

/// The highest tessellation level `geometry` allows on the device `info` describes
/// ([`CrystalRenderer::max_level`], for callers that hold no renderer yet).
pub fn max_level_on(info: &crate::vk::DeviceInfo, geometry: Geometry) -> u32 {
    match geometry {
        Geometry::Tessellated => info.max_tessellation_level,
        Geometry::Mesh => match info.max_tessellation_level {
            0 => MESH_MAX_LEVEL,
            l => l,
        },
    }
}

impl CrystalRenderer {
    /// Makes a renderer on the host's device, for the host's attachments and render mode.
    ///
    /// It creates its pipeline layouts, shader modules, the background pipeline and one small
    /// vertex buffer (memory from `allocator`); the crystal's pipelines follow in
    /// [`CrystalRenderer::prepare`].
    ///
    /// # Safety
    /// - `host.device` is a live device of `host.physical`, a physical device of
    ///   `host.instance`, created with Vulkan 1.3 (API version and `VkPhysicalDeviceVulkan13Features::dynamicRendering`
    ///   for [`RenderMode::DynamicRendering`]) and the features `host.features` names;
    ///   `VK_EXT_debug_utils` is enabled on the instance if `host.debug_utils`.
    /// - The instance and the device outlive the renderer; a render pass in
    ///   `options.mode` is live during this call and each `prepare`; a pipeline cache in
    ///   `host.pipeline_cache` is live and externally synchronised during them.
    /// - An [`AllocatorChoice::Shared`] allocator was made for this device.
    #[allow(unsafe_code)] // a contract the host holds (# Safety)
    pub unsafe fn new(
        host: &HostDevice<'_>,
        allocator: AllocatorChoice,
        options: &RendererOptions,
    ) -> Result<Self, Error> {
        let (allocator, host_memory) = match allocator {
            AllocatorChoice::Own => (None, None),
            AllocatorChoice::Shared(a) => (Some(a), None),
            AllocatorChoice::Host(h) => (None, Some(h)),
        };
        // SAFETY: forwarded from the caller's contract.
        let device = unsafe {
            Device::of_host(
                host.instance,
                host.physical,
                host.device,
                allocator,
                host_memory,
                host.features,
                host.debug_utils,
                host.pipeline_cache,
            )?
        };
        Self::on_device(&device, options, options.quality.shading())
    }
    /// Makes a renderer on vkcrystal's own device (the headless host, the viewer, the bench).
    pub(crate) fn on_device(
        device: &Arc<Device>,
        options: &RendererOptions,
        shading: Shading,
    ) -> Result<Self, Error> {
        let info = device.info();
        let format = options.format;
        if info.api_version < vk::API_VERSION_1_3 && !info.vulkan13_through_extensions {
            return Err(Error::Unsupported(format!(
                "{} supports Vulkan {}; vkcrystal needs 1.3 (dynamic cull mode{})",
                info.name,
                info.api_version_string(),
                if options.mode == RenderMode::DynamicRendering {
                    ", dynamic rendering"
                } else {
                    ""
                }
            )));
        }
        if format.color == vk::Format::UNDEFINED {
            return Err(Error::Usage(
                "RendererOptions: the colour format is UNDEFINED".into(),
            ));
        }
        if !info.sample_counts.contains(format.samples) || format.samples.as_raw().count_ones() != 1
        {
            return Err(Error::Input(format!(
                "RendererOptions: {} samples per pixel are not supported by {} (supported: {:?})",
                format.samples.as_raw(),
                info.name,
                info.sample_counts
            )));
        }
        let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        if info.tessellation {
            stages |= vk::ShaderStageFlags::TESSELLATION_CONTROL
                | vk::ShaderStageFlags::TESSELLATION_EVALUATION;
        }
        // Set 0: the environment the gem's fragment stages read; set 1: the crystal's ray tree
        // (the report's model reads no descriptor, so its pipelines need no set bound).
        let environment_layouts = [
            Arc::new(DescriptorSetLayout::environment(
                device,
                "environment set layout",
                vk::ShaderStageFlags::FRAGMENT,
                false,
            )?),
            Arc::new(DescriptorSetLayout::environment(
                device,
                "host environment image set layout",
                vk::ShaderStageFlags::FRAGMENT,
                true,
            )?),
        ];
        let ray_tree_layout = Arc::new(DescriptorSetLayout::storage_buffer(
            device,
            "gem ray tree set layout",
            vk::ShaderStageFlags::FRAGMENT,
        )?);
        let layout = Arc::new(PipelineLayout::new(
            device,
            "crystal pipeline layout",
            stages,
            std::mem::size_of::<PushConstants>() as u32,
            &[environment_layouts[0].clone(), ray_tree_layout.clone()],
        )?);
        let image_layout = Arc::new(PipelineLayout::new(
            device,
            "crystal pipeline layout (host environment image)",
            stages,
            std::mem::size_of::<PushConstants>() as u32,
            &[environment_layouts[1].clone(), ray_tree_layout.clone()],
        )?);
        let background_layout = Arc::new(PipelineLayout::new(
            device,
            "background pipeline layout",
            vk::ShaderStageFlags::VERTEX,
            std::mem::size_of::<BackgroundPush>() as u32,
            &[],
        )?);

        let frag = match shading {
            Shading::Crystal => ShaderModule::new(device, "crystal.frag", spirv::CRYSTAL_FRAG)?,
            Shading::Reference | Shading::ReferenceFragments => ShaderModule::new(
                device,
                "crystal_reference.frag",
                spirv::CRYSTAL_REFERENCE_FRAG,
            )?,
            Shading::Flat => ShaderModule::new(device, "flat.frag", spirv::FLAT_FRAG)?,
        };
        let modules = Modules {
            frag,
            gem_frag: [
                ShaderModule::new(device, "crystal_gem.frag", spirv::CRYSTAL_GEM_FRAG)?,
                ShaderModule::new(
                    device,
                    "crystal_gem_image.frag",
                    spirv::CRYSTAL_GEM_IMAGE_FRAG,
                )?,
            ],
            environment: [
                ShaderModule::new(device, "environment.vert", spirv::ENVIRONMENT_VERT)?,
                ShaderModule::new(device, "environment.frag", spirv::ENVIRONMENT_FRAG)?,
                ShaderModule::new(
                    device,
                    "environment_image.frag",
                    spirv::ENVIRONMENT_IMAGE_FRAG,
                )?,
            ],
            mesh_vert: ShaderModule::new(device, "mesh.vert", spirv::MESH_VERT)?,
            tessellation: if info.tessellation {
                Some([
                    ShaderModule::new(device, "crystal.vert", spirv::CRYSTAL_VERT)?,
                    ShaderModule::new(device, "crystal.tesc", spirv::CRYSTAL_TESC)?,
                    ShaderModule::new(device, "crystal.tese", spirv::CRYSTAL_TESE)?,
                ])
            } else {
                None
            },
        };

        let bg_vert = ShaderModule::new(device, "background.vert", spirv::BACKGROUND_VERT)?;
        let bg_frag = ShaderModule::new(device, "background.frag", spirv::BACKGROUND_FRAG)?;
        let background = full_screen_pipeline(
            device,
            &background_layout,
            "background gradient",
            [&bg_vert, &bg_frag],
            options,
        )?;

        let patch_data = geometry::icosahedron_patches();
        let patches = Buffer::with_data(
            device,
            "icosahedron patches",
            vk::BufferUsageFlags::VERTEX_BUFFER,
            bytemuck::cast_slice(&patch_data),
        )?;

        Ok(Self {
            device: device.clone(),
            options: *options,
            layout,
            image_layout,
            background_layout,
            shading,
            modules,
            passes: Vec::new(),
            background,
            environment_background: [None, None],
            environment_layouts,
            ray_tree_layout,
            ray_trees: Vec::new(),
            environments: Vec::new(),
            host_environment: false,
            patches,
            meshes: Vec::new(),
        })
    }
    /// What the renderer was made for.
    pub fn options(&self) -> &RendererOptions {
        &self.options
    }
    /// The target format the pipelines were made for.
    pub fn format(&self) -> TargetFormat {
        self.options.format
    }
    /// vkcrystal's GPU memory on this renderer's device: its live allocations (named, with
    /// their sizes), the peak, and, read after the renderer is dropped, what its teardown
    /// found still allocated (a leak; empty when all is well). Keep the handle past the
    /// renderer to check that:
    ///
    /// ```no_run
    /// # fn check(renderer: vkcrystal::CrystalRenderer) {
    /// let memory = renderer.gpu_memory();
    /// drop(renderer);
    /// let report = memory.report();
    /// assert!(report.live.is_empty() && report.left_at_teardown.is_empty(), "{report}");
    /// # }
    /// ```
    ///
    /// With [`crate::AllocatorChoice::Shared`] vkcrystal's allocations are the ones named
    /// [`crate::vk::ALLOCATION_PREFIX`] in the host's allocator's own report.
    pub fn gpu_memory(&self) -> Arc<crate::vk::GpuMemory> {
        self.device.gpu_memory()
    }
    /// What the device offers (as far as vkcrystal uses it).
    pub fn device_info(&self) -> &crate::vk::DeviceInfo {
        self.device.info()
    }
    /// The highest tessellation level `geometry` allows on this device.
    pub fn max_level(&self, geometry: Geometry) -> u32 {
        max_level_on(self.device.info(), geometry)
    }
    /// The geometry path `frame` draws: its own, or where it names none the device's best
    /// ([`Geometry::for_device`]).
    pub fn geometry(&self, frame: &Frame<'_>) -> Geometry {
        frame.geometry.unwrap_or_else(|| {
            Geometry::for_device(&crate::vk::DeviceFeatures {
                tessellation: self.modules.tessellation.is_some(),
                ..Default::default()
            })
        })
    }
    /// What of `frame` this device cannot draw, first found: the geometry path, the
    /// tessellation level, the view, the area's size (each caller says it in its own terms;
    /// [`CrystalRenderer::check`] in the crate's).
    pub fn device_limit(&self, frame: &Frame<'_>) -> Option<DeviceLimit> {
        let geometry = self.geometry(frame);
        if geometry == Geometry::Tessellated && self.modules.tessellation.is_none() {
            return Some(DeviceLimit::NoTessellation);
        }
        let max = self.max_level(geometry);
        if frame.params.tessellation > max {
            return Some(DeviceLimit::Level {
                level: frame.params.tessellation,
                max,
            });
        }
        let info = self.device.info();
        if frame.view == View::Wireframe && !info.fill_mode_non_solid {
            return Some(DeviceLimit::NoWireframe);
        }
        let (w, h) = (frame.area.extent.width, frame.area.extent.height);
        if w > info.max_viewport[0] || h > info.max_viewport[1] {
            return Some(DeviceLimit::Area {
                width: w,
                height: h,
                max: info.max_viewport,
            });
        }
        None
    }

    /// Checks that the frame can be drawn on this device: geometry path, tessellation level,
    /// view, area.
    pub fn check(&self, frame: &Frame<'_>) -> Result<(), Error> {
        let info = self.device.info();
        let a = frame.area;
        let (w, h) = (a.extent.width, a.extent.height);
        let area = || {
            Err(Error::Input(format!(
                "the frame's area {w}x{h} must be 1 to {}x{} pixels (maxViewportDimensions)",
                info.max_viewport[0], info.max_viewport[1]
            )))
        };
        match self.device_limit(frame) {
            Some(DeviceLimit::NoTessellation) => {
                return Err(Error::Unsupported(
                    "Frame::geometry is Geometry::Tessellated, but this device has no \
                     tessellation shaders (DeviceFeatures::tessellation is false): draw \
                     Geometry::Mesh, or leave Frame::geometry None for the device's best (on the \
                     command line: --geometry mesh)"
                        .into(),
                ))
            }
            Some(DeviceLimit::Level { level, max }) => {
                return Err(Error::Input(format!(
                    "tessellation = {level} is above this device's limit of {max} \
                     (maxTessellationGenerationLevel)"
                )))
            }
            Some(DeviceLimit::NoWireframe) => {
                return Err(Error::Unsupported(
                    "the wireframe view needs the fillModeNonSolid feature, which this device \
                     lacks"
                        .into(),
                ))
            }
            Some(DeviceLimit::Area { .. }) => return area(),
            None => {}
        }
        if w == 0 || h == 0 {
            return area();
        }
        if a.offset.x < 0
            || a.offset.y < 0
            || (a.offset.x as i64 + w as i64) > i32::MAX as i64
            || (a.offset.y as i64 + h as i64) > i32::MAX as i64
        {
            return Err(Error::Input(format!(
                "the frame's area at ({}, {}) must start at non-negative pixels and fit i32",
                a.offset.x, a.offset.y
            )));
        }
        if let Some(piece) = &frame.piece {
            let within = |start: i32, size: u32, area_start: i32, area_size: u32| {
                start >= area_start
                    && size > 0
                    && start as i64 + size as i64 <= area_start as i64 + area_size as i64
            };
            if !within(piece.offset.x, piece.extent.width, a.offset.x, w)
                || !within(piece.offset.y, piece.extent.height, a.offset.y, h)
            {
                return Err(Error::Input(format!(
                    "the frame's piece at ({}, {}) of {}x{} pixels must be non-empty and lie \
                     within its area at ({}, {}) of {w}x{h} pixels",
                    piece.offset.x,
                    piece.offset.y,
                    piece.extent.width,
                    piece.extent.height,
                    a.offset.x,
                    a.offset.y
                )));
            }
        }
        if let Some(tile) = &frame.tile {
            let inside = |origin: i32, size: u32, full: u32| {
                origin >= 0 && origin as i64 + size as i64 <= full as i64
            };
            if !inside(tile.origin.x, w, tile.full.width)
                || !inside(tile.origin.y, h, tile.full.height)
            {
                return Err(Error::Input(format!(
                    "the tile at ({}, {}) of {w}x{h} pixels must lie within its {}x{} image",
                    tile.origin.x, tile.origin.y, tile.full.width, tile.full.height
                )));
            }
        }
        if let Camera::Host { model, .. } = &frame.camera {
            if !(model.scale.is_finite() && model.scale > 0.0) {
                return Err(Error::Input(format!(
                    "the model transform's scale must be a positive number, got {}",
                    model.scale
                )));
            }
        }
        Ok(())
    }
    /// Makes the pipelines the frame's geometry, view and colour mode need, the first time they
    /// are needed (a pipeline per combination in use: see `crystal_fragment.glsl`), and for the
    /// mesh path the icosphere of the frame's level; for a gem, its environment and the ray tree
    /// of its shape (built on the CPU when the shape's properties change: about a second).
    /// Call it outside recording; it records
    /// nothing and waits for nothing: what frames in flight use is never replaced (see
    /// [`CrystalRenderer::release_unused_meshes`]).
    pub fn prepare(&mut self, frame: &Frame<'_>) -> Result<(), Error> {
        self.check(frame)?;
        let geometry = self.geometry(frame);
        if PassKey::of(frame, geometry, self.shading, false).gem {
            self.ensure_environment(&frame.params.environment)?;
            self.ensure_ray_tree(frame.params)?;
        }
        let image = self.uses_host_environment();
        let key = PassKey::of(frame, geometry, self.shading, image);
        if !self.passes.iter().any(|p| p.key == key) {
            let passes = self.make_passes(key)?;
            self.passes.push(passes);
        }
        let slot = usize::from(image);
        if key.gem && frame.background && self.environment_background[slot].is_none() {
            self.environment_background[slot] = Some(self.make_environment_background(image)?);
        }
        // A gem draws no mesh.
        if geometry != Geometry::Mesh || key.gem {
            return Ok(());
        }
        let level = frame.params.tessellation;
        if self.meshes.iter().any(|m| m.level == level) {
            return Ok(());
        }
        let mesh = geometry::icosphere(level);
        self.add_mesh("icosphere", level, &mesh.positions, &mesh.indices)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_renderer_can_be_shared_between_recording_threads() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<super::CrystalRenderer>();
    }
}
