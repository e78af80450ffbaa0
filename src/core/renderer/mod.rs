//! The core: the crystal's pipelines and the recording of one crystal into a command buffer
//! the host owns.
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

use crate::core::camera::{Camera, Placement};
use crate::core::environment::Environment;
use crate::core::geometry;
use crate::core::options::{
    AllocatorChoice, Geometry, HostDevice, RenderMode, RendererOptions, Shading, TargetFormat,
};
use crate::core::params::{CrystalParams, EnvironmentSource};
use crate::core::push::{BackgroundPush, PushConstants, View};
use crate::error::Error;
use crate::spirv;
use crate::vk::{
    vk, Buffer, DescriptorSet, DescriptorSetLayout, Device, Pipeline, PipelineLayout, Recorder,
    SetContents, ShaderModule,
};
use std::sync::Arc;

mod pipelines;
use pipelines::{full_screen_pipeline, PassKey, Passes};

/// One frame's input to [`CrystalRenderer::cmd_draw`].
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The properties.
    pub params: &'a CrystalParams,
    /// Where in the target to draw (viewport and scissor), in pixels.
    pub area: vk::Rect2D,
    /// The orbit camera of the properties, or the host's camera and model transform.
    pub camera: Camera,
    /// What to show.
    pub view: View,
    /// Which geometry path; None: the device's best ([`Geometry::for_device`]: tessellated
    /// where the host enabled `tessellationShader`, else the mesh path).
    pub geometry: Option<Geometry>,
    /// Draw the sky gradient first, over the whole area (false: what the host drew, or its
    /// clear colour, stays behind the crystal).
    pub background: bool,
    /// Draw only one tile of a larger image into `area` (None: the whole image is `area`).
    pub tile: Option<Tile>,
}

/// One tile of an image larger than the frame's area: the crystal, its tessellation and the
/// sky gradient are placed as in the whole image, and `area` shows the rectangle of it that
/// starts at `origin` and has the area's size. Tiles of one image put side by side give the
/// image one render of the whole would give, up to the rasterizer's rounding along triangle
/// edges (how `--supersample` renders images larger than the target it holds at once).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tile {
    /// The whole image, in pixels.
    pub full: vk::Extent2D,
    /// The tile's top-left pixel in the whole image.
    pub origin: vk::Offset2D,
}

impl Tile {
    /// The clip-space transform from the whole image to a tile of `size` pixels: scales and
    /// shifts x and y so that the tile's rectangle becomes the whole of clip space.
    pub fn clip_transform(&self, size: vk::Extent2D) -> glam::Mat4 {
        let axis = |full: u32, origin: i32, size: u32| {
            let scale = full as f32 / size.max(1) as f32;
            (
                scale,
                scale - 2.0 * origin as f32 / size.max(1) as f32 - 1.0,
            )
        };
        let (sx, tx) = axis(self.full.width, self.origin.x, size.width);
        let (sy, ty) = axis(self.full.height, self.origin.y, size.height);
        glam::Mat4::from_cols(
            glam::Vec4::new(sx, 0.0, 0.0, 0.0),
            glam::Vec4::new(0.0, sy, 0.0, 0.0),
            glam::Vec4::Z,
            glam::Vec4::new(tx, ty, 0.0, 1.0),
        )
    }

    /// The tile's rows as a part of the whole image's height: (first, count) / height, for the
    /// sky gradient.
    fn rows(&self, height: u32) -> [f32; 2] {
        let full = self.full.height.max(1) as f32;
        [self.origin.y as f32 / full, height as f32 / full]
    }
}

impl<'a> Frame<'a> {
    /// The shaded crystal of `params` filling `extent` (from its top-left corner), seen by the
    /// orbit camera, over the sky gradient, on the device's best geometry path.
    pub fn new(params: &'a CrystalParams, extent: vk::Extent2D) -> Self {
        Self {
            params,
            area: vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            },
            camera: Camera::Orbit,
            view: View::Shaded,
            geometry: None,
            background: true,
            tile: None,
        }
    }
}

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

/// The mesh path's icosphere of one level.
struct MeshBuffers {
    level: u32,
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
}

/// An environment on the GPU: the descriptor set the gem's pipelines read it through and, for
/// vkcrystal's own maps, the storage buffer it points at (see `gem.glsl`).
struct GpuEnvironment {
    /// Where the map came from: None for a host's image.
    source: Option<EnvironmentSource>,
    set: DescriptorSet,
    _buffer: Option<Buffer>,
}

/// A host's own environment for gem frames: an equirectangular image (linear light, +Y up, the
/// image's centre facing -Z, 2:1, as a file given to `environment` would be) that the host
/// made, uploaded and keeps, read through its own sampler. A sampler with linear filtering,
/// `addressModeU = REPEAT` and `addressModeV = CLAMP_TO_EDGE` filters it as vkcrystal filters
/// its own maps; the shaders read mip level 0.
#[derive(Debug, Clone, Copy)]
pub struct HostEnvironment {
    /// A 2D view of the image (a colour format the device can sample; the red, green and blue
    /// channels are read).
    pub view: vk::ImageView,
    /// The sampler the gem's fragment stages read the view through.
    pub sampler: vk::Sampler,
    /// The image's layout whenever a command buffer that draws a gem with it executes:
    /// `SHADER_READ_ONLY_OPTIMAL` (or `GENERAL`, `READ_ONLY_OPTIMAL`).
    pub layout: vk::ImageLayout,
}

/// The width of the built-in `studio` environment the renderer makes (its height is half).
pub const STUDIO_WIDTH: u32 = 512;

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

/// How many times larger than the image the crystal's viewport is (where the device allows).
pub const GUARD_BAND: f32 = 3.0;

/// The tessellation level the mesh path allows where the device has no tessellation limit
/// (the minimum `maxTessellationGenerationLevel` the specification guarantees).
pub const MESH_MAX_LEVEL: u32 = 64;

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
    pub unsafe fn new(
        host: &HostDevice<'_>,
        allocator: AllocatorChoice,
        options: &RendererOptions,
    ) -> Result<Self, Error> {
        let allocator = match allocator {
            AllocatorChoice::Own => None,
            AllocatorChoice::Shared(a) => Some(a),
        };
        // SAFETY: forwarded from the caller's contract.
        let device = unsafe {
            Device::of_host(
                host.instance,
                host.physical,
                host.device,
                allocator,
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
        // Set 0: the environment the gem's fragment stages read (the report's model reads no
        // descriptor, so its pipelines need no set bound).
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
        let layout = Arc::new(PipelineLayout::new(
            device,
            "crystal pipeline layout",
            stages,
            std::mem::size_of::<PushConstants>() as u32,
            std::slice::from_ref(&environment_layouts[0]),
        )?);
        let image_layout = Arc::new(PipelineLayout::new(
            device,
            "crystal pipeline layout (host environment image)",
            stages,
            std::mem::size_of::<PushConstants>() as u32,
            std::slice::from_ref(&environment_layouts[1]),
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
            environments: Vec::new(),
            host_environment: false,
            patches,
            meshes: Vec::new(),
        })
    }

    /// Makes `environment` the one gem frames reflect and refract (and show behind the
    /// crystal), recorded as coming from `source`: [`CrystalRenderer::prepare`] loads
    /// `CrystalParams::environment` itself where it differs from the current source, so a
    /// host that has already loaded the file (to check it before any GPU work) hands it over
    /// here. The map goes into a new buffer and descriptor set; the previous ones stay until
    /// [`CrystalRenderer::release_unused_environments`], so frames in flight keep theirs. It
    /// ends a host's environment image (see [`CrystalRenderer::use_host_environment`]).
    pub fn set_environment(
        &mut self,
        source: EnvironmentSource,
        environment: &Environment,
    ) -> Result<(), Error> {
        let words = environment.gpu_words();
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        let limit = self.device.info().max_storage_buffer_range as usize;
        if bytes.len() > limit {
            return Err(Error::Input(format!(
                "environment {source}: {}x{} texels take {} bytes, above this device's limit of \
                 {limit} (maxStorageBufferRange): use a smaller map",
                environment.width(),
                environment.height(),
                bytes.len()
            )));
        }
        let name = format!("environment {source}");
        let buffer = Buffer::with_data(
            &self.device,
            &name,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            bytes,
        )?;
        // SAFETY: a storage buffer, kept with the set.
        let set = unsafe {
            DescriptorSet::environment(
                &self.device,
                &name,
                &self.environment_layouts[0],
                SetContents::StorageBuffer(&buffer),
            )?
        };
        self.environments.push(GpuEnvironment {
            source: Some(source),
            set,
            _buffer: Some(buffer),
        });
        self.host_environment = false;
        Ok(())
    }

    /// Makes the host's own environment image the one gem frames reflect, refract and show
    /// behind the crystal, whatever their `CrystalParams::environment` says, until
    /// [`CrystalRenderer::use_own_environment`] or [`CrystalRenderer::set_environment`]. The
    /// environment's rotation and intensity still come from the frame's properties. It makes a
    /// new descriptor set; the previous environment stays until
    /// [`CrystalRenderer::release_unused_environments`], so frames in flight keep theirs.
    /// Call [`CrystalRenderer::prepare`] again before recording a gem frame (the image's
    /// pipelines are made there).
    ///
    /// # Safety
    /// - `environment.view` and `environment.sampler` are live handles of the renderer's
    ///   device; the view is a 2D view of an image made with `SAMPLED` usage, in
    ///   `environment.layout` whenever a command buffer that draws a gem with it executes.
    /// - Both outlive every such command buffer's execution and the set's release (destroy
    ///   them only after [`CrystalRenderer::release_unused_environments`] freed it, or after
    ///   dropping the renderer, with no such work pending).
    pub unsafe fn use_host_environment(
        &mut self,
        environment: HostEnvironment,
    ) -> Result<(), Error> {
        // SAFETY: forwarded from the caller's contract.
        let set = unsafe {
            DescriptorSet::environment(
                &self.device,
                "host environment",
                &self.environment_layouts[1],
                SetContents::Image {
                    view: environment.view,
                    sampler: environment.sampler,
                    layout: environment.layout,
                },
            )?
        };
        self.environments.push(GpuEnvironment {
            source: None,
            set,
            _buffer: None,
        });
        self.host_environment = true;
        Ok(())
    }

    /// Ends a host's environment image: the next [`CrystalRenderer::prepare`] of a gem frame
    /// loads the frame's `CrystalParams::environment` again (the host's set stays until
    /// [`CrystalRenderer::release_unused_environments`]).
    pub fn use_own_environment(&mut self) {
        self.host_environment = false;
    }

    /// Whether gem frames read a host's environment image (see
    /// [`CrystalRenderer::use_host_environment`]).
    pub fn uses_host_environment(&self) -> bool {
        self.environments.last().is_some_and(|e| e.source.is_none())
    }

    /// Frees every environment but the current one.
    ///
    /// # Safety
    /// No command buffer that recorded this renderer drawing a gem with another environment
    /// is pending execution.
    pub unsafe fn release_unused_environments(&mut self) {
        self.keep_current_environment();
    }

    fn keep_current_environment(&mut self) {
        let n = self.environments.len();
        if n > 1 {
            self.environments.drain(..n - 1);
        }
    }

    /// For vkcrystal's own hosts: frees every environment but the current one, after waiting
    /// for the device if there is any to free.
    #[cfg_attr(not(feature = "headless"), allow(dead_code))]
    pub(crate) fn release_environments_when_idle(&mut self) -> Result<(), Error> {
        if self.environments.len() > 1 {
            self.device.wait_idle()?;
            self.keep_current_environment();
        }
        Ok(())
    }

    /// The crystal's pipeline layout, or (`image`) the one of gems under a host's image.
    pub(super) fn layout_of(&self, image: bool) -> &Arc<PipelineLayout> {
        if image {
            &self.image_layout
        } else {
            &self.layout
        }
    }

    /// Where the current environment came from (None before any gem frame or
    /// [`CrystalRenderer::set_environment`], and while a host's image is current).
    pub fn environment_source(&self) -> Option<&EnvironmentSource> {
        self.environments.last().and_then(|e| e.source.as_ref())
    }

    /// Makes the environment `source` current if it is not: the built-in studio, or (with the
    /// `headless` feature, which reads image files) a file.
    fn ensure_environment(&mut self, source: &EnvironmentSource) -> Result<(), Error> {
        if self.host_environment || self.environment_source() == Some(source) {
            return Ok(());
        }
        let environment = match source {
            EnvironmentSource::Studio => Environment::studio(STUDIO_WIDTH),
            #[cfg(feature = "headless")]
            EnvironmentSource::File(path) => Environment::load(path)?,
            #[cfg(not(feature = "headless"))]
            EnvironmentSource::File(path) => {
                return Err(Error::Usage(format!(
                    "environment {}: reading image files needs vkcrystal's `headless` \
                     feature; load the map yourself and give it with \
                     CrystalRenderer::set_environment",
                    path.display()
                )))
            }
        };
        self.set_environment(source.clone(), &environment)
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
        match geometry {
            Geometry::Tessellated => self.device.info().max_tessellation_level,
            Geometry::Mesh => match self.device.info().max_tessellation_level {
                0 => MESH_MAX_LEVEL,
                l => l,
            },
        }
    }

    /// The geometry path `frame` draws: its own, or where it names none the device's best
    /// ([`Geometry::for_device`]).
    pub fn geometry(&self, frame: &Frame<'_>) -> Geometry {
        frame.geometry.unwrap_or_else(|| {
            Geometry::for_device(&crate::DeviceFeatures {
                tessellation: self.modules.tessellation.is_some(),
                ..Default::default()
            })
        })
    }

    /// Checks that the frame can be drawn on this device: geometry path, tessellation level,
    /// view, area.
    pub fn check(&self, frame: &Frame<'_>) -> Result<(), Error> {
        let geometry = self.geometry(frame);
        if geometry == Geometry::Tessellated && self.modules.tessellation.is_none() {
            return Err(Error::Unsupported(
                "Frame::geometry is Geometry::Tessellated, but this device has no tessellation \
                 shaders (DeviceFeatures::tessellation is false): draw Geometry::Mesh, or leave \
                 Frame::geometry None for the device's best (on the command line: --geometry \
                 mesh)"
                    .into(),
            ));
        }
        let max = self.max_level(geometry);
        if frame.params.tessellation > max {
            return Err(Error::Input(format!(
                "tessellation = {} is above this device's limit of {max} \
                 (maxTessellationGenerationLevel)",
                frame.params.tessellation
            )));
        }
        if frame.view == View::Wireframe && !self.device.info().fill_mode_non_solid {
            return Err(Error::Unsupported(
                "the wireframe view needs the fillModeNonSolid feature, which this device lacks"
                    .into(),
            ));
        }
        let info = self.device.info();
        let a = frame.area;
        let (w, h) = (a.extent.width, a.extent.height);
        if w == 0 || h == 0 || w > info.max_viewport[0] || h > info.max_viewport[1] {
            return Err(Error::Input(format!(
                "the frame's area {w}x{h} must be 1 to {}x{} pixels (maxViewportDimensions)",
                info.max_viewport[0], info.max_viewport[1]
            )));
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
    /// mesh path the icosphere of the frame's level. Call it outside recording; it records
    /// nothing and waits for nothing: what frames in flight use is never replaced (see
    /// [`CrystalRenderer::release_unused_meshes`]).
    pub fn prepare(&mut self, frame: &Frame<'_>) -> Result<(), Error> {
        self.check(frame)?;
        let geometry = self.geometry(frame);
        if PassKey::of(frame, geometry, self.shading, false).gem {
            self.ensure_environment(&frame.params.environment)?;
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
        if geometry != Geometry::Mesh {
            return Ok(());
        }
        let level = frame.params.tessellation;
        if self.meshes.iter().any(|m| m.level == level) {
            return Ok(());
        }
        let mesh = geometry::icosphere(level);
        self.add_mesh("icosphere", level, &mesh.positions, &mesh.indices)
    }

    /// Uploads a mesh path mesh for `level` (its buffers named after `what`).
    fn add_mesh(
        &mut self,
        what: &str,
        level: u32,
        points: &[[f32; 3]],
        indices: &[u32],
    ) -> Result<(), Error> {
        let vertices = Buffer::with_data(
            &self.device,
            &format!("{what} level {level} vertices"),
            vk::BufferUsageFlags::VERTEX_BUFFER,
            bytemuck::cast_slice(points),
        )?;
        let index_buffer = Buffer::with_data(
            &self.device,
            &format!("{what} level {level} indices"),
            vk::BufferUsageFlags::INDEX_BUFFER,
            bytemuck::cast_slice(indices),
        )?;
        self.meshes.push(MeshBuffers {
            level,
            vertices,
            indices: index_buffer,
            index_count: indices.len() as u32,
        });
        Ok(())
    }

    /// Makes the mesh path draw `indices` (a triangle list, counter-clockwise seen from
    /// outside) over `sphere_points` (points of the unit sphere, displaced and, in the default
    /// quality, snapped onto the creases as the icosphere's are) wherever a frame asks for it
    /// at `level`, instead of the icosphere of that level: a host's own sphere mesh, or
    /// `core::mesh`'s exact crease-cut mesh (`CrystalMesh::sphere_points`), which the
    /// reference quality (no snapping) then draws as it is. The level still sets the snap
    /// radius of the default quality. Fails if the level already has a mesh (free it first
    /// with [`CrystalRenderer::release_unused_meshes`]) or if an index is out of range.
    /// vkcrystal's own hosts free the meshes of the levels they are not drawing: through
    /// `host::headless::HeadlessRenderer::renderer_mut` (feature `headless`), give the mesh
    /// of the level the next render draws.
    pub fn use_mesh(
        &mut self,
        level: u32,
        sphere_points: &[[f32; 3]],
        indices: &[u32],
    ) -> Result<(), Error> {
        if self.meshes.iter().any(|m| m.level == level) {
            return Err(Error::Usage(format!(
                "CrystalRenderer::use_mesh: level {level} already has a mesh"
            )));
        }
        if indices.is_empty()
            || indices.len() % 3 != 0
            || indices.iter().any(|&i| i as usize >= sphere_points.len())
            || sphere_points
                .iter()
                .any(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(Error::Input(format!(
                "CrystalRenderer::use_mesh: {} indices over {} points must be whole triangles \
                 of finite points",
                indices.len(),
                sphere_points.len()
            )));
        }
        self.add_mesh("host mesh", level, sphere_points, indices)
    }

    /// Frees the mesh path's icosphere of every level but `keep` (a level the mesh path
    /// draws at keeps its buffers until then, so that frames in flight stay valid).
    ///
    /// # Safety
    /// No command buffer that recorded this renderer drawing the mesh path at another level is
    /// pending execution.
    pub unsafe fn release_unused_meshes(&mut self, keep: Option<u32>) {
        self.keep_only_mesh(keep);
    }

    fn keep_only_mesh(&mut self, keep: Option<u32>) {
        self.meshes.retain(|m| Some(m.level) == keep);
    }

    /// For vkcrystal's own hosts (nothing else submits to their device): frees the mesh
    /// path's icosphere of every level but `keep`, after waiting for the device if there is
    /// any to free. This keeps the viewer's memory flat while its tessellation slider moves.
    #[cfg_attr(not(feature = "headless"), allow(dead_code))]
    pub(crate) fn release_meshes_when_idle(&mut self, keep: Option<u32>) -> Result<(), Error> {
        if self.meshes.iter().all(|m| Some(m.level) == keep) {
            return Ok(());
        }
        self.device.wait_idle()?;
        self.keep_only_mesh(keep);
        Ok(())
    }

    /// The guard band factor for `area`: as close to [`GUARD_BAND`] as the device's viewport
    /// limits allow around it, at least 1.
    fn guard_band(&self, area: vk::Rect2D) -> f32 {
        let info = self.device.info();
        let [lo, hi] = info.viewport_bounds;
        let fits = |offset: i32, size: u32, max: u32| {
            let g = GUARD_BAND.min(max as f32 / size.max(1) as f32);
            let half = (g - 1.0) * size as f32 * 0.5;
            let start = offset as f32 - half;
            if start >= lo && start + g * size as f32 <= hi {
                g
            } else {
                1.0
            }
        };
        fits(area.offset.x, area.extent.width, info.max_viewport[0])
            .min(fits(
                area.offset.y,
                area.extent.height,
                info.max_viewport[1],
            ))
            .max(1.0)
    }

    /// The push constants the frame's crystal is drawn with.
    pub fn push_constants(&self, frame: &Frame<'_>) -> PushConstants {
        self.push_constants_with(frame, self.guard_band(frame.area))
    }

    fn push_constants_with(&self, frame: &Frame<'_>, guard: f32) -> PushConstants {
        let (w, h) = (frame.area.extent.width, frame.area.extent.height);
        let whole = frame.tile.map_or(frame.area.extent, |t| t.full);
        let aspect = whole.width as f32 / whole.height.max(1) as f32;
        let mut placement = Placement::of(
            &frame.camera,
            frame.params,
            aspect,
            self.options.reverse_z(),
        );
        if let Some(tile) = &frame.tile {
            placement.object_to_clip =
                tile.clip_transform(frame.area.extent) * placement.object_to_clip;
        }
        PushConstants::placed(frame.params, &placement, (w, h), frame.view, guard)
    }

    /// Records the frame into `cmd`: viewport, scissor, cull mode, pipelines, push constants
    /// and draws (the sky gradient first if `frame.background`, then the crystal's back faces
    /// and front faces), inside the host's rendering scope. It leaves the viewport and
    /// scissor set to `frame.area` and the last pipeline bound. Nothing is recorded when it
    /// returns an error (call [`CrystalRenderer::prepare`] for the frame first).
    ///
    /// # Safety
    /// - `cmd` is a command buffer of the renderer's device in the recording state, inside a
    ///   dynamic rendering scope (or the render pass subpass) whose attachments match
    ///   [`CrystalRenderer::options`], and `frame.area` lies within its render area.
    /// - The renderer outlives the execution of `cmd` (do not drop it, or call
    ///   [`CrystalRenderer::release_unused_meshes`], until the host has waited for it).
    /// - `cmd` is not used from another thread during the call.
    pub unsafe fn cmd_draw(&self, cmd: vk::CommandBuffer, frame: &Frame<'_>) -> Result<(), Error> {
        // SAFETY: forwarded from the caller's contract.
        let mut rec = unsafe { Recorder::from_raw(&self.device, cmd) };
        self.record(&mut rec, frame)
    }

    /// Records the frame through a recorder of vkcrystal's own hosts (see
    /// [`CrystalRenderer::cmd_draw`]).
    pub(crate) fn record(&self, rec: &mut Recorder<'_>, frame: &Frame<'_>) -> Result<(), Error> {
        self.check(frame)?;
        let geometry = self.geometry(frame);
        let image = self.uses_host_environment();
        let key = PassKey::of(frame, geometry, self.shading, image);
        let Some(passes) = self.passes.iter().find(|p| p.key == key) else {
            return Err(Error::Usage(
                "CrystalRenderer::prepare was not called for this frame's geometry, view and \
                 colour mode"
                    .into(),
            ));
        };
        let mesh = match geometry {
            Geometry::Tessellated => None,
            Geometry::Mesh => {
                let level = frame.params.tessellation;
                let Some(mesh) = self.meshes.iter().find(|m| m.level == level) else {
                    return Err(Error::Usage(format!(
                        "CrystalRenderer::prepare was not called for the mesh path at level \
                         {level}"
                    )));
                };
                Some(mesh)
            }
        };
        let guard = self.guard_band(frame.area);
        let push = self.push_constants_with(frame, guard);
        let environment_background = self.environment_background[usize::from(image)].as_ref();
        let layout = self.layout_of(key.image);
        let environment = if key.gem {
            let (Some(environment), true) = (
                self.environments.last(),
                environment_background.is_some() || !frame.background,
            ) else {
                return Err(Error::Usage(
                    "CrystalRenderer::prepare was not called for this gem frame".into(),
                ));
            };
            Some(environment)
        } else {
            None
        };

        rec.begin_label("vkcrystal");
        if let (Some(environment), true) = (environment, frame.background) {
            rec.begin_label("environment");
            rec.set_guard_band_viewport(frame.area, guard);
            rec.bind_pipeline(environment_background.expect("checked"));
            rec.bind_descriptor_set(layout, &environment.set);
            rec.push_constants(layout, push.bytes());
            rec.draw(3);
            rec.end_label();
        } else if frame.background {
            rec.begin_label("background");
            rec.set_viewport_scissor(frame.area);
            rec.bind_pipeline(&self.background);
            rec.push_constants(
                &self.background_layout,
                bytemuck::bytes_of(&BackgroundPush::new(
                    frame.params,
                    frame
                        .tile
                        .map_or([0.0, 1.0], |t| t.rows(frame.area.extent.height)),
                )),
            );
            rec.draw(3);
            rec.end_label();
        }

        // A guard band keeps triangles that cross the area's edges out of the clipper.
        rec.set_guard_band_viewport(frame.area, guard);
        let draw_geometry = |rec: &mut Recorder<'_>| match mesh {
            None => {
                rec.bind_vertex_buffer(&self.patches);
                rec.draw(geometry::ICOSAHEDRON_FACES.len() as u32 * 3);
            }
            Some(mesh) => {
                rec.bind_vertex_buffer(&mesh.vertices);
                rec.bind_index_buffer(&mesh.indices);
                rec.draw_indexed(mesh.index_count);
            }
        };
        if let Some(prepass) = &passes.depth_prepass {
            rec.begin_label("gem depth pre-pass");
            rec.bind_pipeline(prepass);
            rec.push_constants(layout, push.bytes());
            rec.set_cull_mode(vk::CullModeFlags::BACK);
            draw_geometry(rec);
            rec.end_label();
        }
        rec.bind_pipeline(&passes.pipeline);
        if let Some(environment) = environment {
            rec.bind_descriptor_set(layout, &environment.set);
        }
        rec.push_constants(layout, push.bytes());
        for (label, cull_mode) in passes.draws {
            rec.begin_label(label);
            rec.set_cull_mode(*cull_mode);
            draw_geometry(rec);
            rec.end_label();
        }
        rec.set_viewport_scissor(frame.area);
        rec.end_label();
        Ok(())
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
