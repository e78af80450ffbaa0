//! Shader modules, pipeline layouts and graphics pipelines (dynamic rendering or a render
//! pass).

use super::device::Device;
use super::{call, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// A SPIR-V shader module.
pub struct ShaderModule {
    device: Arc<Device>,
    raw: vk::ShaderModule,
}

impl ShaderModule {
    /// Creates a module from SPIR-V bytes (any alignment).
    pub fn new(device: &Arc<Device>, name: &str, spirv: &[u8]) -> VkResult<Self> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv)).map_err(|source| {
            VkError::Spirv {
                what: name.to_string(),
                source,
            }
        })?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        let raw = call("vkCreateShaderModule", name, || {
            // SAFETY: `words` is SPIR-V produced by the build script from our shaders.
            unsafe { device.raw.create_shader_module(&info, None) }
        })?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
        })
    }

    /// The handle.
    pub fn raw(&self) -> vk::ShaderModule {
        self.raw
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: modules are only needed while pipelines are created.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}

/// A pipeline layout with one push-constant range and the given descriptor set layouts.
pub struct PipelineLayout {
    device: Arc<Device>,
    raw: vk::PipelineLayout,
    stages: vk::ShaderStageFlags,
    _sets: Vec<Arc<super::DescriptorSetLayout>>,
}

impl PipelineLayout {
    /// Creates a layout of `size` bytes of push constants for `stages` and the descriptor
    /// set layouts `sets` (set 0, 1, ...).
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        stages: vk::ShaderStageFlags,
        size: u32,
        sets: &[Arc<super::DescriptorSetLayout>],
    ) -> VkResult<Self> {
        let ranges = [vk::PushConstantRange {
            stage_flags: stages,
            offset: 0,
            size,
        }];
        let set_layouts: Vec<vk::DescriptorSetLayout> = sets.iter().map(|s| s.raw()).collect();
        let info = vk::PipelineLayoutCreateInfo::default()
            .push_constant_ranges(&ranges)
            .set_layouts(&set_layouts);
        let raw = call("vkCreatePipelineLayout", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe { device.raw.create_pipeline_layout(&info, None) }
        })?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
            stages,
            _sets: sets.to_vec(),
        })
    }

    /// The handle.
    pub fn raw(&self) -> vk::PipelineLayout {
        self.raw
    }

    /// The stages of the push-constant range.
    pub fn stages(&self) -> vk::ShaderStageFlags {
        self.stages
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: pipelines using this layout hold an Arc to it and are gone.
        unsafe { self.device.raw.destroy_pipeline_layout(self.raw, None) };
    }
}

/// Colour blending of a pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlendMode {
    /// Overwrite.
    Opaque,
    /// Colour: source alpha over destination; alpha: "over" (premultiplied result).
    AlphaOver,
}

/// Vertex input of a pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexInput {
    /// No vertex buffers (positions from gl_VertexIndex).
    None,
    /// One buffer of tightly packed `vec3` positions at location 0.
    Positions,
}

/// Everything that describes one graphics pipeline.
#[derive(Clone)]
pub struct GraphicsPipelineDesc<'a> {
    /// Debug name.
    pub name: &'a str,
    /// (stage, module) pairs, entry point "main".
    pub stages: &'a [(vk::ShaderStageFlags, &'a ShaderModule)],
    /// Specialisation constants of every stage: entry i is the u32 value of `constant_id = i`
    /// (IDs a stage lacks are ignored).
    pub constants: &'a [u32],
    /// Vertex input.
    pub vertex_input: VertexInput,
    /// Primitive topology (PATCH_LIST with tessellation).
    pub topology: vk::PrimitiveTopology,
    /// Control points per patch (tessellation only).
    pub patch_control_points: u32,
    /// Face culling.
    pub cull_mode: vk::CullModeFlags,
    /// The cull mode is dynamic state (`Recorder::set_cull_mode`); `cull_mode` is ignored.
    pub dynamic_cull_mode: bool,
    /// Which winding is front-facing.
    pub front_face: vk::FrontFace,
    /// Fill or lines.
    pub polygon_mode: vk::PolygonMode,
    /// Depth test.
    pub depth_test: bool,
    /// Depth writes.
    pub depth_write: bool,
    /// Blending.
    pub blend: BlendMode,
    /// Depth comparison (with `depth_test`).
    pub depth_compare: vk::CompareOp,
    /// Where the pipeline renders.
    pub target: PipelineTarget,
}

/// The attachments a pipeline renders into: a dynamic-rendering scope or a render pass's
/// subpass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PipelineTarget {
    /// A render pass and subpass index; None for dynamic rendering.
    pub render_pass: Option<(vk::RenderPass, u32)>,
    /// Colour attachment format.
    pub color: vk::Format,
    /// Depth attachment format (UNDEFINED: none).
    pub depth: vk::Format,
    /// Stencil attachment format (UNDEFINED: none).
    pub stencil: vk::Format,
    /// MSAA samples.
    pub samples: vk::SampleCountFlags,
}

/// A graphics pipeline (viewport and scissor are dynamic).
pub struct Pipeline {
    device: Arc<Device>,
    raw: vk::Pipeline,
    _layout: Arc<PipelineLayout>,
}

impl Pipeline {
    /// Creates a graphics pipeline for `desc.target`.
    pub fn graphics(
        device: &Arc<Device>,
        layout: &Arc<PipelineLayout>,
        desc: &GraphicsPipelineDesc<'_>,
    ) -> VkResult<Self> {
        let map_entries: Vec<vk::SpecializationMapEntry> = (0..desc.constants.len())
            .map(|i| vk::SpecializationMapEntry {
                constant_id: i as u32,
                offset: (i * 4) as u32,
                size: 4,
            })
            .collect();
        let constants: &[u8] = bytemuck::cast_slice(desc.constants);
        let specialization = vk::SpecializationInfo::default()
            .map_entries(&map_entries)
            .data(constants);
        let stages: Vec<vk::PipelineShaderStageCreateInfo<'_>> = desc
            .stages
            .iter()
            .map(|(stage, module)| {
                let info = vk::PipelineShaderStageCreateInfo::default()
                    .stage(*stage)
                    .module(module.raw())
                    .name(c"main");
                if !map_entries.is_empty() {
                    info.specialization_info(&specialization)
                } else {
                    info
                }
            })
            .collect();
        let bindings = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: 12,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let attributes = [vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        }];
        let vertex_input = match desc.vertex_input {
            VertexInput::None => vk::PipelineVertexInputStateCreateInfo::default(),
            VertexInput::Positions => vk::PipelineVertexInputStateCreateInfo::default()
                .vertex_binding_descriptions(&bindings)
                .vertex_attribute_descriptions(&attributes),
        };
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
        // The domain origin is given explicitly so the winding does not depend on a default.
        let mut domain_origin = vk::PipelineTessellationDomainOriginStateCreateInfo::default()
            .domain_origin(vk::TessellationDomainOrigin::UPPER_LEFT);
        let tessellation = vk::PipelineTessellationStateCreateInfo::default()
            .patch_control_points(desc.patch_control_points)
            .push_next(&mut domain_origin);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(desc.polygon_mode)
            .cull_mode(desc.cull_mode)
            .front_face(desc.front_face)
            .line_width(1.0);
        let target = &desc.target;
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(target.samples);
        let has_depth = target.depth != vk::Format::UNDEFINED;
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test && has_depth)
            .depth_write_enable(desc.depth_write && has_depth)
            .depth_compare_op(desc.depth_compare);
        let attachment = match desc.blend {
            BlendMode::Opaque => vk::PipelineColorBlendAttachmentState::default()
                .color_write_mask(vk::ColorComponentFlags::RGBA),
            BlendMode::AlphaOver => vk::PipelineColorBlendAttachmentState::default()
                .blend_enable(true)
                .src_color_blend_factor(vk::BlendFactor::SRC_ALPHA)
                .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                .color_blend_op(vk::BlendOp::ADD)
                .src_alpha_blend_factor(vk::BlendFactor::ONE)
                .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                .alpha_blend_op(vk::BlendOp::ADD)
                .color_write_mask(vk::ColorComponentFlags::RGBA),
        };
        let attachments = [attachment];
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
        let mut dynamic_states = vec![vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        if desc.dynamic_cull_mode {
            dynamic_states.push(vk::DynamicState::CULL_MODE);
        }
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let color_formats = [target.color];
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&color_formats)
            .depth_attachment_format(target.depth)
            .stencil_attachment_format(target.stencil);
        let has_tessellation = desc
            .stages
            .iter()
            .any(|(s, _)| s.contains(vk::ShaderStageFlags::TESSELLATION_CONTROL));
        let mut info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(layout.raw());
        info = match target.render_pass {
            Some((render_pass, subpass)) => info.render_pass(render_pass).subpass(subpass),
            None => info.push_next(&mut rendering),
        };
        if has_tessellation {
            info = info.tessellation_state(&tessellation);
        }
        let raw = call("vkCreateGraphicsPipelines", desc.name, || {
            // SAFETY: every pointer in `info` refers to locals alive for the call; the modules
            // and layout are live objects of this device.
            unsafe {
                device
                    .raw
                    .create_graphics_pipelines(device.pipeline_cache(), &[info], None)
            }
            .map_err(|(_, result)| result)
        })?[0];
        device.name(raw, desc.name);
        Ok(Self {
            device: device.clone(),
            raw,
            _layout: layout.clone(),
        })
    }

    /// The handle.
    pub fn raw(&self) -> vk::Pipeline {
        self.raw
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: owners destroy pipelines only after the work using them has completed.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}
