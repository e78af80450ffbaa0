//! The host's own geometry: a floor drawn with its own pipeline into the attachments the
//! crystal is drawn into, before it, and the host's camera.

use super::{call, Host, HostResult};
use ash::vk;

/// The host's floor: its own pipeline, drawn into the same colour and depth attachments as
/// the crystal, before it.
pub struct Floor {
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
}

/// The floor's push constants (floor.vert).
#[repr(C)]
#[derive(Clone, Copy)]
struct FloorPush {
    view_proj: [[f32; 4]; 4],
    height: f32,
    half_size: f32,
}

const FLOOR_VERT: &[u8] = include_bytes!("../shaders/floor.vert.spv");
const FLOOR_FRAG: &[u8] = include_bytes!("../shaders/floor.frag.spv");

impl Floor {
    /// The floor's pipeline for `options`' attachments (dynamic rendering or the render pass),
    /// encoding sRGB itself on a UNORM target.
    pub fn new(host: &Host, options: &vkcrystal::RendererOptions) -> HostResult<Self> {
        let d = &host.device;
        let module = |code: &[u8]| -> HostResult<vk::ShaderModule> {
            let words = ash::util::read_spv(&mut std::io::Cursor::new(code))
                .map_err(|e| format!("floor SPIR-V: {e}"))?;
            // SAFETY: valid SPIR-V (compiled by build.rs, checked by tests/spirv.rs).
            call("vkCreateShaderModule", unsafe {
                d.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)
            })
        };
        let (vert, frag) = (module(FLOOR_VERT)?, module(FLOOR_FRAG)?);
        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX,
            offset: 0,
            size: std::mem::size_of::<FloorPush>() as u32,
        }];
        // SAFETY: a valid create info.
        let layout = call("vkCreatePipelineLayout", unsafe {
            d.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&ranges),
                None,
            )
        })?;
        let encode = u32::from(options.output_encoding() == vkcrystal::OutputEncoding::Srgb);
        let entries = [vk::SpecializationMapEntry {
            constant_id: 0,
            offset: 0,
            size: 4,
        }];
        let data = encode.to_ne_bytes();
        let spec = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(&data);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vert)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag)
                .name(c"main")
                .specialization_info(&spec),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
        let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(options.format.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(options.depth_compare);
        let attachments = [vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
        let states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&states);
        let colors = [options.format.color];
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&colors)
            .depth_attachment_format(options.format.depth)
            .stencil_attachment_format(options.format.stencil);
        let mut info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(layout);
        info = match options.mode {
            vkcrystal::RenderMode::DynamicRendering => info.push_next(&mut rendering),
            vkcrystal::RenderMode::RenderPass {
                render_pass,
                subpass,
            } => info.render_pass(render_pass).subpass(subpass),
        };
        // SAFETY: every pointer in `info` outlives the call.
        let pipeline = unsafe {
            d.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
                .map_err(|(_, e)| format!("vkCreateGraphicsPipelines (floor) failed: {e}"))?[0]
        };
        // SAFETY: the modules are no longer needed.
        unsafe {
            d.destroy_shader_module(vert, None);
            d.destroy_shader_module(frag, None);
        }
        Ok(Self { layout, pipeline })
    }

    /// Records the floor at `height` under a camera, filling `area`.
    pub fn draw(
        &self,
        host: &Host,
        cmd: vk::CommandBuffer,
        area: vk::Rect2D,
        view_proj: glam::Mat4,
        height: f32,
    ) {
        let push = FloorPush {
            view_proj: view_proj.to_cols_array_2d(),
            height,
            half_size: 4.0,
        };
        // SAFETY: FloorPush is plain old data of the push range's size.
        let bytes = unsafe {
            std::slice::from_raw_parts(
                &push as *const FloorPush as *const u8,
                std::mem::size_of::<FloorPush>(),
            )
        };
        let viewport = vk::Viewport {
            x: area.offset.x as f32,
            y: area.offset.y as f32,
            width: area.extent.width as f32,
            height: area.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        host.labelled(cmd, c"host floor", || {
            // SAFETY: inside the host's rendering scope, with attachments matching the
            // pipeline.
            unsafe {
                let d = &host.device;
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
                d.cmd_set_viewport(cmd, 0, &[viewport]);
                d.cmd_set_scissor(cmd, 0, &[area]);
                d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::VERTEX, 0, bytes);
                d.cmd_draw(cmd, 6, 1, 0, 0);
            }
        });
    }

    /// Destroys the pipeline (after the work using it is done).
    pub fn destroy(self, host: &Host) {
        // SAFETY: the caller waited for the work using the pipeline.
        unsafe {
            host.device.destroy_pipeline(self.pipeline, None);
            host.device.destroy_pipeline_layout(self.layout, None);
        }
    }
}

/// The host's camera: looking at the crystal from `eye`, Vulkan clip space (y down), depth
/// 0..1 or reversed. Returns (view, projection).
pub fn camera(
    eye: glam::Vec3,
    target: glam::Vec3,
    aspect: f32,
    reverse_z: bool,
) -> (glam::Mat4, glam::Mat4) {
    let view = glam::Mat4::look_at_rh(eye, target, glam::Vec3::Y);
    let projection = vkcrystal::perspective(40f32.to_radians(), aspect, 0.5, 50.0, reverse_z);
    (view, projection)
}
