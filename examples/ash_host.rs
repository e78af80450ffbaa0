//! A program with its own Vulkan instance, device, gpu-allocator and command buffer draws two
//! crystals standing on its own floor, with dynamic rendering, 4x MSAA and an sRGB target,
//! and writes `ash_host.png` (or the path given).
//!
//! vkcrystal is handed the host's objects (`HostDevice`), shares the host's allocator, and
//! records into the host's command buffer between the host's `vkCmdBeginRendering` and
//! `vkCmdEndRendering`; the crystals depth-test against the floor the host drew first.
//!
//! `cargo run --example ash_host [-- OUTPUT.png]`

mod support;

use ash::vk;
use glam::{Quat, Vec3};
use std::process::ExitCode;
use support::{Floor, Host, HostResult};
use vkcrystal::{
    AllocatorChoice, Camera, CrystalParams, CrystalRenderer, Frame, RendererOptions, TargetFormat,
    Transform,
};

fn main() -> ExitCode {
    support::exit_code("ash_host", run())
}

fn run() -> HostResult<()> {
    let output = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "ash_host.png".into());
    let host = Host::new(&[], false)?;
    let extent = vk::Extent2D {
        width: 640,
        height: 400,
    };
    let samples = vk::SampleCountFlags::TYPE_4;
    let options = RendererOptions::new(TargetFormat::new(
        vk::Format::R8G8B8A8_SRGB,
        vk::Format::D32_SFLOAT,
        samples,
    ));
    // SAFETY: the host's device is a Vulkan 1.3 device of its instance with dynamic rendering
    // and the features it reports; the allocator was made for it; the renderer is dropped
    // before the host destroys any of them.
    let mut renderer = unsafe {
        CrystalRenderer::new(
            &host.host_device(),
            AllocatorChoice::Shared(host.allocator()),
            &options,
        )
    }
    .map_err(|e| e.to_string())?;

    let color = vk::ImageUsageFlags::COLOR_ATTACHMENT;
    let msaa = host.image(
        extent,
        options.format.color,
        color | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
        samples,
    )?;
    let resolved = host.image(
        extent,
        options.format.color,
        color | vk::ImageUsageFlags::TRANSFER_SRC,
        vk::SampleCountFlags::TYPE_1,
    )?;
    let depth = host.image(
        extent,
        options.format.depth,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
        samples,
    )?;
    let readback = host.readback(extent.width as u64 * extent.height as u64 * 4)?;
    let floor = Floor::new(&host, &options)?;

    // The host's scene: its camera, a floor at y = -1, two crystals standing on it (their
    // lowest spikes go through the floor, which hides them).
    let aspect = extent.width as f32 / extent.height as f32;
    let (view, projection) = support::camera(
        Vec3::new(2.0, 1.6, 6.0),
        Vec3::new(0.0, -0.2, 0.0),
        aspect,
        false,
    );
    let red = CrystalParams::default();
    let mut blue = CrystalParams {
        seed: 7,
        cell_density: 2.5,
        ..CrystalParams::default()
    };
    blue.apply_assignment("main_color=#3f7fe0")
        .map_err(|e| e.to_string())?;
    blue.apply_assignment("base_color=#102a66")
        .map_err(|e| e.to_string())?;
    let placed = |params, translation, turn: f32, scale| Frame {
        camera: Camera::Host {
            view,
            projection,
            model: Transform {
                translation,
                rotation: Quat::from_rotation_y(turn),
                scale,
            },
        },
        background: false,
        ..Frame::new(params, extent)
    };
    let frames = [
        placed(&red, Vec3::new(-1.2, -0.3, 0.0), 0.0, 0.8),
        placed(&blue, Vec3::new(1.3, -0.45, -0.6), 0.6, 0.65),
    ];
    for frame in &frames {
        renderer.prepare(frame).map_err(|e| e.to_string())?;
    }

    host.run_once(|cmd| {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        let attachment = (
            L::COLOR_ATTACHMENT_OPTIMAL,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
        );
        let undefined = (L::UNDEFINED, S::NONE, A::NONE);
        host.barrier(cmd, &msaa, undefined, attachment);
        host.barrier(cmd, &resolved, undefined, attachment);
        host.barrier(
            cmd,
            &depth,
            undefined,
            (
                L::DEPTH_ATTACHMENT_OPTIMAL,
                S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
                A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
            ),
        );
        let colors = [vk::RenderingAttachmentInfo::default()
            .image_view(msaa.view)
            .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: [0.02, 0.025, 0.04, 1.0],
                },
            })
            .resolve_mode(vk::ResolveModeFlags::AVERAGE)
            .resolve_image_view(resolved.view)
            .resolve_image_layout(L::COLOR_ATTACHMENT_OPTIMAL)];
        let depth_attachment = vk::RenderingAttachmentInfo::default()
            .image_view(depth.view)
            .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: 1.0,
                    stencil: 0,
                },
            });
        let area = frames[0].area;
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth_attachment);
        // The host's rendering scope (it resolves at its end) holds its floor and vkcrystal's
        // regions: a capture shows both.
        host.labelled(cmd, c"host rendering and resolve", || {
            // SAFETY: the attachments are in the layouts the barriers above put them in.
            unsafe { host.device.cmd_begin_rendering(cmd, &rendering) };
            floor.draw(&host, cmd, area, projection * view, -1.0);
            for frame in &frames {
                // SAFETY: `cmd` records inside dynamic rendering with the renderer's formats;
                // the renderer outlives the submission (run_once waits for it).
                unsafe { renderer.cmd_draw(cmd, frame) }.map_err(|e| e.to_string())?;
            }
            // SAFETY: ends the rendering begun above.
            unsafe { host.device.cmd_end_rendering(cmd) };
            Ok::<_, String>(())
        })?;
        host.barrier(
            cmd,
            &resolved,
            attachment,
            (L::TRANSFER_SRC_OPTIMAL, S::COPY, A::TRANSFER_READ),
        );
        host.copy_to(cmd, &resolved, &readback);
        Ok(())
    })?;
    support::write_png(output.as_ref(), extent, readback.bytes())?;

    drop(renderer);
    floor.destroy(&host);
    host.destroy_readback(readback);
    for image in [msaa, resolved, depth] {
        host.destroy_image(image);
    }
    host.check_messages()?;
    println!("{output}");
    Ok(())
}
