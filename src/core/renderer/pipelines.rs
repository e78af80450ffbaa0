//! The crystal's pipelines: one per (geometry, view, colour mode) a frame uses, each with the
//! specialisation constants of its key and the renderer's attachments, and the draws each
//! makes (back faces then front faces, the wireframe, or a gem's full-screen triangle).

use super::{spec_id, CrystalRenderer, Frame};
use crate::core::options::{Geometry, RenderMode, RendererOptions, Shading};
use crate::core::params::ColorMode;
use crate::core::push::View;
use crate::error::Error;
use crate::vk::{
    vk, BlendMode, GraphicsPipelineDesc, Pipeline, PipelineTarget, ShaderModule, VertexInput,
};

/// What one set of crystal pipelines is specialised for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct PassKey {
    geometry: Geometry,
    view: View,
    color_mode: u32,
    /// The gem optics (the shaded view of `optics = "gem"`; the flat baseline has none).
    pub(super) gem: bool,
    /// The gem's channels part (`dispersion` is not off).
    dispersion: bool,
    /// The gem reads a host's environment image.
    pub(super) image: bool,
}

impl PassKey {
    /// The key of `frame`'s crystal; `image`: gems read a host's environment image.
    pub(super) fn of(frame: &Frame<'_>, geometry: Geometry, shading: Shading, image: bool) -> Self {
        // The flat baseline shows no views; the colour mode only changes the shaded view (and,
        // for the flat baseline, which varyings it consumes: those of the shaded crystal).
        let view = if shading == Shading::Flat {
            View::Shaded
        } else {
            frame.view
        };
        let gem = view == View::Shaded
            && shading != Shading::Flat
            && frame.params.optics == crate::core::params::Optics::Gem;
        let color_mode = if view == View::Shaded && !gem {
            frame.params.color_mode.index()
        } else {
            0
        };
        Self {
            // A gem draws no geometry (one full-screen triangle): one pipeline for both paths,
            // keyed as the mesh path's, which every device has.
            geometry: if gem { Geometry::Mesh } else { geometry },
            view,
            color_mode,
            gem,
            dispersion: gem && frame.params.dispersion > 0.0,
            image: gem && image,
        }
    }
}

/// The pipeline of one [`PassKey`] and its draws.
pub(super) struct Passes {
    pub(super) key: PassKey,
    /// One pipeline for every draw of the key (the cull mode is dynamic): one set of shaders
    /// for the driver to compile.
    pub(super) pipeline: Pipeline,
    /// (label, cull mode) of each draw, in order.
    pub(super) draws: &'static [(&'static str, vk::CullModeFlags)],
}

/// Back faces first, then front faces: the closed surface blends in order wherever it is
/// convex.
const SHADED_DRAWS: &[(&str, vk::CullModeFlags)] = &[
    ("crystal back faces", vk::CullModeFlags::FRONT),
    ("crystal front faces", vk::CullModeFlags::BACK),
];
/// A gem: one full-screen triangle, each pixel tracing its view ray (opaque: what refracts
/// through comes from the environment).
const GEM_DRAWS: &[(&str, vk::CullModeFlags)] = &[("gem pixels", vk::CullModeFlags::NONE)];
const WIREFRAME_DRAWS: &[(&str, vk::CullModeFlags)] =
    &[("crystal wireframe", vk::CullModeFlags::BACK)];

impl CrystalRenderer {
    /// Makes the pipelines of `key`: back faces then front faces, the wireframe, or a gem's
    /// pixels.
    pub(super) fn make_passes(&self, key: PassKey) -> Result<Passes, Error> {
        // The raster stages (a gem's own stages are chosen below).
        let frag = &self.modules.frag;
        let stage_list: Vec<(vk::ShaderStageFlags, &ShaderModule)> = match key.geometry {
            Geometry::Tessellated => {
                let [vert, tesc, tese] = self.modules.tessellation.as_ref().expect("checked");
                vec![
                    (vk::ShaderStageFlags::VERTEX, vert),
                    (vk::ShaderStageFlags::TESSELLATION_CONTROL, tesc),
                    (vk::ShaderStageFlags::TESSELLATION_EVALUATION, tese),
                    (vk::ShaderStageFlags::FRAGMENT, frag),
                ]
            }
            Geometry::Mesh => vec![
                (vk::ShaderStageFlags::VERTEX, &self.modules.mesh_vert),
                (vk::ShaderStageFlags::FRAGMENT, frag),
            ],
        };
        let (topology, control_points) = match key.geometry {
            Geometry::Tessellated => (vk::PrimitiveTopology::PATCH_LIST, 3),
            Geometry::Mesh => (vk::PrimitiveTopology::TRIANGLE_LIST, 0),
        };
        let mut constants = [0u32; 6];
        constants[spec_id::GEM_DISPERSION as usize] = u32::from(key.dispersion);
        constants[spec_id::SAMPLES as usize] = if self.device.info().standard_sample_locations {
            self.options.format.samples.as_raw()
        } else {
            1
        };
        constants[spec_id::VIEW as usize] = key.view as u32;
        constants[spec_id::COLOR_MODE as usize] = key.color_mode;
        constants[spec_id::ADAPTIVE as usize] = u32::from(self.shading != Shading::Reference);
        constants[spec_id::OUTPUT_ENCODING as usize] = encoding_constant(&self.options);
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
            depth_write: self.options.depth_write,
            depth_compare: self.options.depth_compare,
            blend: BlendMode::AlphaOver,
            target: pipeline_target(&self.options),
        };
        let label = if key.gem { "gem" } else { self.shading.name() };
        let name = |what: &str| {
            let mode = ColorMode::ALL
                .get(key.color_mode as usize)
                .map_or("?", |m| m.name());
            if key.gem {
                format!("{label} {} view {what}", key.view.name())
            } else {
                format!(
                    "{label} {} {} view {mode} colours {what}",
                    key.geometry.name(),
                    key.view.name()
                )
            }
        };
        let (pipeline, draws) = if key.view == View::Wireframe {
            let wire = Pipeline::graphics(
                &self.device,
                self.layout_of(key.image),
                &GraphicsPipelineDesc {
                    name: &name("wireframe"),
                    polygon_mode: vk::PolygonMode::LINE,
                    blend: BlendMode::Opaque,
                    ..base
                },
            )?;
            (wire, WIREFRAME_DRAWS)
        } else if key.gem {
            // Each pixel traced once: a full-screen triangle (environment.vert) whose fragments
            // find the crystal along their view rays and write the hit's depth.
            let [vert, _, _] = &self.modules.environment;
            let frag = &self.modules.gem_frag[usize::from(key.image)];
            let gem = Pipeline::graphics(
                &self.device,
                self.layout_of(key.image),
                &GraphicsPipelineDesc {
                    name: &name("pixels"),
                    stages: &[
                        (vk::ShaderStageFlags::VERTEX, vert),
                        (vk::ShaderStageFlags::FRAGMENT, frag),
                    ],
                    vertex_input: VertexInput::None,
                    topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                    patch_control_points: 0,
                    blend: BlendMode::Opaque,
                    ..base
                },
            )?;
            (gem, GEM_DRAWS)
        } else {
            let shaded = Pipeline::graphics(
                &self.device,
                self.layout_of(key.image),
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
}

impl CrystalRenderer {
    /// The environment behind a gem: a full-screen triangle on the crystal's layout (its push
    /// constants give the rays); `image`: from a host's environment image.
    pub(super) fn make_environment_background(&self, image: bool) -> Result<Pipeline, Error> {
        let [vert, own, host] = &self.modules.environment;
        full_screen_pipeline(
            &self.device,
            self.layout_of(image),
            if image {
                "environment background (host image)"
            } else {
                "environment background"
            },
            [vert, if image { host } else { own }],
            &self.options,
        )
    }
}

/// A full-screen triangle's pipeline (no vertex buffer, no depth, opaque) for the renderer's
/// attachments: the sky gradient and the environment behind a gem.
pub(super) fn full_screen_pipeline(
    device: &std::sync::Arc<crate::vk::Device>,
    layout: &std::sync::Arc<crate::vk::PipelineLayout>,
    name: &str,
    [vert, frag]: [&ShaderModule; 2],
    options: &RendererOptions,
) -> Result<Pipeline, Error> {
    let mut constants = [0u32; 4];
    constants[spec_id::OUTPUT_ENCODING as usize] = encoding_constant(options);
    Ok(Pipeline::graphics(
        device,
        layout,
        &GraphicsPipelineDesc {
            name,
            stages: &[
                (vk::ShaderStageFlags::VERTEX, vert),
                (vk::ShaderStageFlags::FRAGMENT, frag),
            ],
            constants: &constants,
            vertex_input: VertexInput::None,
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            patch_control_points: 0,
            cull_mode: vk::CullModeFlags::NONE,
            dynamic_cull_mode: false,
            front_face: vk::FrontFace::CLOCKWISE,
            polygon_mode: vk::PolygonMode::FILL,
            depth_test: false,
            depth_write: false,
            depth_compare: options.depth_compare,
            blend: BlendMode::Opaque,
            target: pipeline_target(options),
        },
    )?)
}

/// The pipelines' attachments.
pub(super) fn pipeline_target(options: &RendererOptions) -> PipelineTarget {
    PipelineTarget {
        render_pass: match options.mode {
            RenderMode::DynamicRendering => None,
            RenderMode::RenderPass {
                render_pass,
                subpass,
            } => Some((render_pass, subpass)),
        },
        color: options.format.color,
        depth: options.format.depth,
        stencil: options.format.stencil,
        samples: options.format.samples,
    }
}

/// The OUTPUT_ENCODING specialisation constant.
pub(super) fn encoding_constant(options: &RendererOptions) -> u32 {
    options.output_encoding() as u32
}
