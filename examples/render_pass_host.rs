//! A host that renders with a classic `VkRenderPass` into a UNORM target (vkcrystal's shaders
//! encode sRGB themselves there), with reverse-Z depth (cleared to 0, `GREATER_OR_EQUAL`), and
//! draws the crystal twice in one subpass: a split screen of two viewport rectangles, each
//! with the host's floor and a different camera. Writes `render_pass_host.png` (or the path
//! given).
//!
//! `cargo run --example render_pass_host [-- OUTPUT.png]`

mod support;

use ash::vk;
use glam::Vec3;
use std::process::ExitCode;
use support::{Floor, Host, HostResult};
use vkcrystal::{
    AllocatorChoice, Camera, CrystalParams, CrystalRenderer, Frame, RenderMode, RendererOptions,
    TargetFormat, Transform,
};

fn main() -> ExitCode {
    support::exit_code("render_pass_host", run())
}

fn run() -> HostResult<()> {
    let output = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "render_pass_host.png".into());
    let host = Host::new(&[], false)?;
    let extent = vk::Extent2D {
        width: 800,
        height: 400,
    };
    let (color_format, depth_format) = (vk::Format::R8G8B8A8_UNORM, vk::Format::D32_SFLOAT);
    let pass = host.color_depth_pass(color_format, depth_format)?;
    let options = RendererOptions {
        mode: RenderMode::RenderPass {
            render_pass: pass,
            subpass: 0,
        },
        depth_compare: vk::CompareOp::GREATER_OR_EQUAL,
        ..RendererOptions::new(TargetFormat::new(
            color_format,
            depth_format,
            vk::SampleCountFlags::TYPE_1,
        ))
    };
    // SAFETY: the host's device is a Vulkan 1.3 device of its instance with the features it
    // reports; the render pass is live; the renderer (with its own allocator this time) is
    // dropped before the host destroys anything.
    let mut renderer =
        unsafe { CrystalRenderer::new(&host.host_device(), AllocatorChoice::Own, &options) }
            .map_err(|e| e.to_string())?;

    let color = host.image(
        extent,
        color_format,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        vk::SampleCountFlags::TYPE_1,
    )?;
    let depth = host.image(
        extent,
        depth_format,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        vk::SampleCountFlags::TYPE_1,
    )?;
    let views = [color.view, depth.view];
    let framebuffer_info = vk::FramebufferCreateInfo::default()
        .render_pass(pass)
        .attachments(&views)
        .width(extent.width)
        .height(extent.height)
        .layers(1);
    // SAFETY: the views match the render pass's attachments.
    let framebuffer = unsafe { host.device.create_framebuffer(&framebuffer_info, None) }
        .map_err(|e| format!("vkCreateFramebuffer failed: {e}"))?;
    let readback = host.readback(extent.width as u64 * extent.height as u64 * 4)?;
    let floor = Floor::new(&host, &options)?;

    // Two halves of the image, two cameras on the same scene.
    let half = vk::Extent2D {
        width: extent.width / 2,
        height: extent.height,
    };
    let areas = [
        vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent: half,
        },
        vk::Rect2D {
            offset: vk::Offset2D {
                x: half.width as i32,
                y: 0,
            },
            extent: half,
        },
    ];
    let aspect = half.width as f32 / half.height as f32;
    let eyes = [Vec3::new(0.0, 1.2, 5.5), Vec3::new(4.5, 3.5, 1.5)];
    let params = CrystalParams {
        seed: 11,
        ..CrystalParams::default()
    };
    let cameras: Vec<_> = eyes
        .iter()
        .map(|&eye| support::camera(eye, Vec3::new(0.0, -0.3, 0.0), aspect, true))
        .collect();
    let frames: Vec<Frame> = areas
        .iter()
        .zip(&cameras)
        .map(|(&area, &(view, projection))| Frame {
            area,
            camera: Camera::Host {
                view,
                projection,
                model: Transform {
                    translation: Vec3::new(0.0, -0.2, 0.0),
                    ..Transform::IDENTITY
                },
            },
            background: false,
            ..Frame::new(&params, extent)
        })
        .collect();
    for frame in &frames {
        renderer.prepare(frame).map_err(|e| e.to_string())?;
    }

    host.run_once(|cmd| {
        let clears = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    // UNORM: the host writes encoded values itself.
                    float32: [0.12, 0.13, 0.17, 1.0],
                },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 0.0,
                    stencil: 0,
                },
            },
        ];
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(pass)
            .framebuffer(framebuffer)
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .clear_values(&clears);
        host.labelled(cmd, c"host render pass", || {
            // SAFETY: the framebuffer belongs to the render pass.
            unsafe {
                host.device
                    .cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE)
            };
            for (frame, (view, projection)) in frames.iter().zip(&cameras) {
                floor.draw(&host, cmd, frame.area, *projection * *view, -1.0);
                // SAFETY: inside the subpass the renderer was made for; it outlives the
                // submission (run_once waits for it).
                unsafe { renderer.cmd_draw(cmd, frame) }.map_err(|e| e.to_string())?;
            }
            // SAFETY: ends the render pass begun above; the colour is then
            // TRANSFER_SRC_OPTIMAL.
            unsafe { host.device.cmd_end_render_pass(cmd) };
            Ok::<_, String>(())
        })?;
        host.copy_to(cmd, &color, &readback);
        Ok(())
    })?;
    support::write_png(output.as_ref(), extent, readback.bytes())?;

    // vkcrystal's own allocator goes with the renderer: nothing of it may be left.
    let memory = renderer.gpu_memory();
    drop(renderer);
    Host::check_released(&memory)?;
    floor.destroy(&host);
    host.destroy_readback(readback);
    // SAFETY: the work using them is done.
    unsafe {
        host.device.destroy_framebuffer(framebuffer, None);
        host.device.destroy_render_pass(pass, None);
    }
    host.destroy_image(color);
    host.destroy_image(depth);
    host.check_messages()?;
    println!("{output}");
    Ok(())
}
