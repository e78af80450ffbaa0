//! The core: the crystal's pipelines and the recording of one crystal into a command buffer.
//!
//! Hosts (the headless renderer, the viewer, another program) own the command buffer, the
//! attachments and the synchronisation; [`CrystalRenderer::record`] only draws, inside the
//! host's dynamic rendering scope.

use crate::core::camera::OrbitCamera;
use crate::core::geometry;
use crate::core::params::{ColorMode, CrystalParams};
use crate::core::push::{BackgroundPush, PushConstants, View};
use crate::error::Error;
use crate::spirv;
use crate::vk::{
    vk, BlendMode, Buffer, Device, GraphicsPipelineDesc, Pipeline, PipelineLayout, Recorder,
    ShaderModule, VertexInput,
};
use std::sync::Arc;

/// The attachments the host renders into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TargetFormat {
    /// Colour attachment format; an `_SRGB` format gives correct blending in linear light.
    pub color: vk::Format,
    /// Depth attachment format.
    pub depth: vk::Format,
    /// Samples per pixel.
    pub samples: vk::SampleCountFlags,
}

/// How the sphere is subdivided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Geometry {
    /// Hardware tessellation of 20 icosahedron patches.
    #[default]
    Tessellated,
    /// A CPU-subdivided icosphere displaced in the vertex shader (the original's approach).
    Mesh,
}

impl Geometry {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Geometry::Tessellated => "tessellated",
            Geometry::Mesh => "mesh",
        }
    }
}

/// Which shaders draw the crystal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// The default: screen-space adaptive tessellation, the edge distance in each fragment from
    /// the vertex's candidate bisector planes.
    #[default]
    Crystal,
    /// The original's approach: every patch at the `tessellation` level (a fixed mesh) and the
    /// exact noise recomputed in every fragment.
    Reference,
    /// The reference's fragment stage on the default's adaptive tessellation: the benchmark's
    /// measure of what the fragment stage alone gains.
    ReferenceFragments,
    /// A flat colour with the default's geometry and pipeline state: the benchmark's baseline.
    Flat,
}

impl Shading {
    /// The name used in object names and the benchmark.
    pub fn name(self) -> &'static str {
        match self {
            Shading::Crystal => "crystal",
            Shading::Reference => "reference",
            Shading::ReferenceFragments => "reference fragments",
            Shading::Flat => "flat",
        }
    }
}

/// How exactly the crystal is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Quality {
    /// Adaptive tessellation, the edge distance from the vertices' candidate planes.
    #[default]
    Default,
    /// The original's approach: uniform tessellation at the `tessellation` level and the full
    /// noise in every fragment.
    Reference,
}

impl Quality {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Quality::Default => "default",
            Quality::Reference => "reference",
        }
    }

    /// The fragment shader of this quality.
    pub fn shading(self) -> Shading {
        match self {
            Quality::Default => Shading::Crystal,
            Quality::Reference => Shading::Reference,
        }
    }
}

/// One frame's input to [`CrystalRenderer::record`].
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The properties.
    pub params: &'a CrystalParams,
    /// The render area (viewport and scissor).
    pub extent: vk::Extent2D,
    /// What to show.
    pub view: View,
    /// Which geometry path.
    pub geometry: Geometry,
    /// Draw the sky gradient first (false: the host's clear colour stays behind the crystal).
    pub background: bool,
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
}

/// What one set of crystal pipelines is specialised for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PassKey {
    geometry: Geometry,
    view: View,
    color_mode: u32,
}

impl PassKey {
    fn of(frame: &Frame<'_>, shading: Shading) -> Self {
        // The flat baseline shows no views; the colour mode only changes the shaded view (and,
        // for the flat baseline, which varyings it consumes: those of the shaded crystal).
        let view = if shading == Shading::Flat {
            View::Shaded
        } else {
            frame.view
        };
        let color_mode = if view == View::Shaded {
            frame.params.color_mode.index()
        } else {
            0
        };
        Self {
            geometry: frame.geometry,
            view,
            color_mode,
        }
    }
}

/// The pipeline of one [`PassKey`] and its draws.
struct Passes {
    key: PassKey,
    /// One pipeline for every draw of the key (the cull mode is dynamic): one set of shaders
    /// for the driver to compile.
    pipeline: Pipeline,
    /// (label, cull mode) of each draw, in order.
    draws: &'static [(&'static str, vk::CullModeFlags)],
}

/// Back faces first, then front faces: the closed surface blends in order wherever it is
/// convex.
const SHADED_DRAWS: &[(&str, vk::CullModeFlags)] = &[
    ("crystal back faces", vk::CullModeFlags::FRONT),
    ("crystal front faces", vk::CullModeFlags::BACK),
];
const WIREFRAME_DRAWS: &[(&str, vk::CullModeFlags)] =
    &[("crystal wireframe", vk::CullModeFlags::BACK)];

/// The shader modules, kept to make pipelines when a frame first needs them.
struct Modules {
    frag: ShaderModule,
    mesh_vert: ShaderModule,
    /// Vertex, control and evaluation stages, where the device has tessellation.
    tessellation: Option<[ShaderModule; 3]>,
}

struct MeshBuffers {
    level: u32,
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
}

/// The crystal's pipelines and geometry for one target format.
pub struct CrystalRenderer {
    device: Arc<Device>,
    format: TargetFormat,
    layout: Arc<PipelineLayout>,
    background_layout: Arc<PipelineLayout>,
    shading: Shading,
    modules: Modules,
    passes: Vec<Passes>,
    background: Pipeline,
    patches: Buffer,
    mesh_buffers: Option<MeshBuffers>,
}

/// How many times larger than the image the crystal's viewport is (where the device allows).
pub const GUARD_BAND: f32 = 3.0;

/// The tessellation level the mesh path allows where the device has no tessellation limit
/// (the minimum `maxTessellationGenerationLevel` the specification guarantees).
pub const MESH_MAX_LEVEL: u32 = 64;

impl CrystalRenderer {
    /// Creates the pipelines for `format`.
    pub fn new(
        device: &Arc<Device>,
        format: TargetFormat,
        shading: Shading,
    ) -> Result<Self, Error> {
        let info = device.info();
        let mut stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        if info.tessellation {
            stages |= vk::ShaderStageFlags::TESSELLATION_CONTROL
                | vk::ShaderStageFlags::TESSELLATION_EVALUATION;
        }
        let layout = Arc::new(PipelineLayout::new(
            device,
            "crystal pipeline layout",
            stages,
            std::mem::size_of::<PushConstants>() as u32,
        )?);
        let background_layout = Arc::new(PipelineLayout::new(
            device,
            "background pipeline layout",
            vk::ShaderStageFlags::VERTEX,
            std::mem::size_of::<BackgroundPush>() as u32,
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
        let background = Pipeline::graphics(
            device,
            &background_layout,
            &GraphicsPipelineDesc {
                name: "background gradient",
                stages: &[
                    (vk::ShaderStageFlags::VERTEX, &bg_vert),
                    (vk::ShaderStageFlags::FRAGMENT, &bg_frag),
                ],
                constants: &[],
                vertex_input: VertexInput::None,
                topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                patch_control_points: 0,
                cull_mode: vk::CullModeFlags::NONE,
                dynamic_cull_mode: false,
                front_face: vk::FrontFace::CLOCKWISE,
                polygon_mode: vk::PolygonMode::FILL,
                depth_test: false,
                depth_write: false,
                blend: BlendMode::Opaque,
                samples: format.samples,
                color_format: format.color,
                depth_format: format.depth,
            },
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
            format,
            layout,
            background_layout,
            shading,
            modules,
            passes: Vec::new(),
            background,
            patches,
            mesh_buffers: None,
        })
    }

    /// Makes the pipelines of `key`: back faces then front faces, or the wireframe.
    fn make_passes(&self, key: PassKey) -> Result<Passes, Error> {
        let stage_list: Vec<(vk::ShaderStageFlags, &ShaderModule)> = match key.geometry {
            Geometry::Tessellated => {
                let [vert, tesc, tese] = self.modules.tessellation.as_ref().expect("checked");
                vec![
                    (vk::ShaderStageFlags::VERTEX, vert),
                    (vk::ShaderStageFlags::TESSELLATION_CONTROL, tesc),
                    (vk::ShaderStageFlags::TESSELLATION_EVALUATION, tese),
                    (vk::ShaderStageFlags::FRAGMENT, &self.modules.frag),
                ]
            }
            Geometry::Mesh => vec![
                (vk::ShaderStageFlags::VERTEX, &self.modules.mesh_vert),
                (vk::ShaderStageFlags::FRAGMENT, &self.modules.frag),
            ],
        };
        let (topology, control_points) = match key.geometry {
            Geometry::Tessellated => (vk::PrimitiveTopology::PATCH_LIST, 3),
            Geometry::Mesh => (vk::PrimitiveTopology::TRIANGLE_LIST, 0),
        };
        let mut constants = [0u32; 3];
        constants[spec_id::VIEW as usize] = key.view as u32;
        constants[spec_id::COLOR_MODE as usize] = key.color_mode;
        constants[spec_id::ADAPTIVE as usize] = u32::from(self.shading != Shading::Reference);
        let base = GraphicsPipelineDesc {
            name: "",
            stages: &stage_list,
            constants: &constants,
            vertex_input: VertexInput::Positions,
            topology,
            patch_control_points: control_points,
            cull_mode: vk::CullModeFlags::NONE,
            dynamic_cull_mode: true,
            // Triangles wind counter-clockwise seen from outside (the icosphere's order; the
            // evaluation stage's `cw` keeps the patches' order), and the y-flipped projection
            // together with Vulkan's y-down framebuffer keeps that orientation.
            front_face: vk::FrontFace::COUNTER_CLOCKWISE,
            polygon_mode: vk::PolygonMode::FILL,
            depth_test: true,
            depth_write: true,
            blend: BlendMode::AlphaOver,
            samples: self.format.samples,
            color_format: self.format.color,
            depth_format: self.format.depth,
        };
        let label = self.shading.name();
        let name = |what: &str| {
            let mode = ColorMode::ALL
                .get(key.color_mode as usize)
                .map_or("?", |m| m.name());
            format!(
                "{label} {} {} view {mode} colours {what}",
                key.geometry.name(),
                key.view.name()
            )
        };
        let (pipeline, draws) = if key.view == View::Wireframe {
            let wire = Pipeline::graphics(
                &self.device,
                &self.layout,
                &GraphicsPipelineDesc {
                    name: &name("wireframe"),
                    polygon_mode: vk::PolygonMode::LINE,
                    blend: BlendMode::Opaque,
                    ..base
                },
            )?;
            (wire, WIREFRAME_DRAWS)
        } else {
            let shaded = Pipeline::graphics(
                &self.device,
                &self.layout,
                &GraphicsPipelineDesc {
                    name: &name("back and front faces"),
                    ..base
                },
            )?;
            (shaded, SHADED_DRAWS)
        };
        Ok(Passes {
            key,
            pipeline,
            draws,
        })
    }

    /// The target format the pipelines were made for.
    pub fn format(&self) -> TargetFormat {
        self.format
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

    /// Checks that the frame can be drawn on this device: geometry path, tessellation level,
    /// view.
    pub fn check(&self, frame: &Frame<'_>) -> Result<(), Error> {
        if frame.geometry == Geometry::Tessellated && self.modules.tessellation.is_none() {
            return Err(Error::Unsupported(
                "this device has no tessellation shaders; use --geometry mesh".into(),
            ));
        }
        let max = self.max_level(frame.geometry);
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
        Ok(())
    }

    /// Makes the pipelines the frame's geometry, view and colour mode need, the first time they
    /// are needed (a pipeline per combination in use: see `crystal_fragment.glsl`), and builds
    /// the mesh path's buffers for the frame's level if they are missing or stale. Call outside
    /// recording, when no submitted frame uses the old buffers (it waits for the device when it
    /// must replace them).
    pub fn prepare(&mut self, frame: &Frame<'_>) -> Result<(), Error> {
        self.check(frame)?;
        let key = PassKey::of(frame, self.shading);
        if !self.passes.iter().any(|p| p.key == key) {
            let passes = self.make_passes(key)?;
            self.passes.push(passes);
        }
        if frame.geometry != Geometry::Mesh {
            return Ok(());
        }
        let level = frame.params.tessellation;
        if self.mesh_buffers.as_ref().map(|m| m.level) == Some(level) {
            return Ok(());
        }
        if self.mesh_buffers.is_some() {
            self.device.wait_idle()?;
        }
        let mesh = geometry::icosphere(level);
        let vertices = Buffer::with_data(
            &self.device,
            &format!("icosphere level {level} vertices"),
            vk::BufferUsageFlags::VERTEX_BUFFER,
            bytemuck::cast_slice(&mesh.positions),
        )?;
        let indices = Buffer::with_data(
            &self.device,
            &format!("icosphere level {level} indices"),
            vk::BufferUsageFlags::INDEX_BUFFER,
            bytemuck::cast_slice(&mesh.indices),
        )?;
        self.mesh_buffers = Some(MeshBuffers {
            level,
            vertices,
            indices,
            index_count: mesh.indices.len() as u32,
        });
        Ok(())
    }

    /// Records the frame into `rec`, inside the host's dynamic rendering scope whose
    /// attachments match [`CrystalRenderer::format`]. Call [`CrystalRenderer::prepare`] first.
    pub fn record(&self, rec: &mut Recorder<'_>, frame: &Frame<'_>) -> Result<(), Error> {
        self.check(frame)?;
        let camera = OrbitCamera::from_params(frame.params);
        // A guard band keeps triangles that cross the image's edges out of the clipper.
        let info = self.device.info();
        let fits = |size: u32, max: u32, bound: f32| {
            let g = GUARD_BAND.min(max as f32 / size.max(1) as f32);
            let half = (g - 1.0) * size as f32 * 0.5;
            if -half >= bound {
                g
            } else {
                1.0
            }
        };
        let guard = fits(
            frame.extent.width,
            info.max_viewport[0],
            info.viewport_bounds[0],
        )
        .min(fits(
            frame.extent.height,
            info.max_viewport[1],
            info.viewport_bounds[0],
        ))
        .max(1.0);
        let push = PushConstants::with_guard_band(
            frame.params,
            &camera,
            (frame.extent.width, frame.extent.height),
            frame.view,
            guard,
        );
        rec.set_viewport_scissor(frame.extent);

        if frame.background {
            rec.begin_label("background");
            rec.bind_pipeline(&self.background);
            rec.push_constants(
                &self.background_layout,
                bytemuck::bytes_of(&BackgroundPush::new(frame.params)),
            );
            rec.draw(3);
            rec.end_label();
        }

        rec.set_guard_band_viewport(frame.extent, guard);
        let key = PassKey::of(frame, self.shading);
        let Some(passes) = self.passes.iter().find(|p| p.key == key) else {
            return Err(Error::Usage(
                "CrystalRenderer::prepare was not called for this frame's geometry, view and \
                 colour mode"
                    .into(),
            ));
        };
        rec.bind_pipeline(&passes.pipeline);
        rec.push_constants(&self.layout, push.bytes());
        for (label, cull_mode) in passes.draws {
            rec.begin_label(label);
            rec.set_cull_mode(*cull_mode);
            match frame.geometry {
                Geometry::Tessellated => {
                    rec.bind_vertex_buffer(&self.patches);
                    rec.draw(geometry::ICOSAHEDRON_FACES.len() as u32 * 3);
                }
                Geometry::Mesh => {
                    let mesh = self
                        .mesh_buffers
                        .as_ref()
                        .filter(|m| m.level == frame.params.tessellation);
                    let Some(mesh) = mesh else {
                        rec.end_label();
                        return Err(Error::Usage(
                            "CrystalRenderer::prepare was not called for this frame's level".into(),
                        ));
                    };
                    rec.bind_vertex_buffer(&mesh.vertices);
                    rec.bind_index_buffer(&mesh.indices);
                    rec.draw_indexed(mesh.index_count);
                }
            }
            rec.end_label();
        }
        Ok(())
    }
}
