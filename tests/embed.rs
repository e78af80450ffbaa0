//! The third host: a program that owns its own Vulkan device, attachments and command buffer,
//! and has vkcrystal record the crystal into that command buffer. It picks formats the
//! headless host does not use (BGRA colour, 16-bit depth, no MSAA), and its image must match
//! the headless render.

mod common;

use ash::vk;
use std::sync::Arc;
use vkcrystal::core::renderer::{CrystalRenderer, Frame, Geometry, Shading, TargetFormat};
use vkcrystal::host::headless::RenderOptions;
use vkcrystal::vk::{
    Attachment, Buffer, Device, ExternalFeatures, Image, ImageDesc, Instance, InstanceOptions,
    MemoryLocation, Recorder,
};
use vkcrystal::{CrystalParams, View};

const SIZE: u32 = 160;

/// What the host program does: everything below is its own code, not vkcrystal's.
fn host_renders(instance: &Arc<Instance>, params: &CrystalParams) -> Vec<u8> {
    let raw_instance = instance.raw();
    // SAFETY (the host's): plain Vulkan calls on objects this function creates and destroys.
    unsafe {
        let physical = raw_instance.enumerate_physical_devices().unwrap()[0];
        let family = raw_instance
            .get_physical_device_queue_family_properties(physical)
            .iter()
            .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
            .unwrap() as u32;
        let features = vk::PhysicalDeviceFeatures::default()
            .tessellation_shader(true)
            .fill_mode_non_solid(true);
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true);
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&features)
            .push_next(&mut f13);
        let raw_device = raw_instance.create_device(physical, &info, None).unwrap();
        let queue = raw_device.get_device_queue(family, 0);
        let pool = raw_device
            .create_command_pool(
                &vk::CommandPoolCreateInfo::default().queue_family_index(family),
                None,
            )
            .unwrap();
        let cmd = raw_device
            .allocate_command_buffers(
                &vk::CommandBufferAllocateInfo::default()
                    .command_pool(pool)
                    .level(vk::CommandBufferLevel::PRIMARY)
                    .command_buffer_count(1),
            )
            .unwrap()[0];

        let pixels = {
            let device = Device::from_external(
                instance.clone(),
                raw_device.clone(),
                physical,
                family,
                0,
                ExternalFeatures {
                    tessellation: true,
                    fill_mode_non_solid: true,
                    pipeline_statistics: false,
                },
            )
            .unwrap();
            let format = TargetFormat {
                color: vk::Format::B8G8R8A8_SRGB,
                depth: vk::Format::D16_UNORM,
                samples: vk::SampleCountFlags::TYPE_1,
            };
            let extent = vk::Extent2D {
                width: SIZE,
                height: SIZE,
            };
            let color = Image::new(
                &device,
                "host colour",
                ImageDesc {
                    extent,
                    format: format.color,
                    usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                        | vk::ImageUsageFlags::TRANSFER_SRC,
                    samples: format.samples,
                    aspect: vk::ImageAspectFlags::COLOR,
                },
            )
            .unwrap();
            let depth = Image::new(
                &device,
                "host depth",
                ImageDesc {
                    extent,
                    format: format.depth,
                    usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                    samples: format.samples,
                    aspect: vk::ImageAspectFlags::DEPTH,
                },
            )
            .unwrap();
            let readback = Buffer::new(
                &device,
                "host readback",
                (SIZE * SIZE * 4) as u64,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )
            .unwrap();
            let mut renderer = CrystalRenderer::new(&device, format, Shading::Crystal).unwrap();
            let frame = Frame {
                params,
                extent,
                view: View::Shaded,
                geometry: Geometry::Tessellated,
                background: true,
            };
            renderer.prepare(&frame).unwrap();

            raw_device
                .begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
                .unwrap();
            {
                use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
                let mut rec = Recorder::from_raw(&device, cmd);
                rec.image_barrier(
                    &color,
                    L::UNDEFINED,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    S::TOP_OF_PIPE,
                    A::NONE,
                    S::COLOR_ATTACHMENT_OUTPUT,
                    A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
                );
                rec.image_barrier(
                    &depth,
                    L::UNDEFINED,
                    L::DEPTH_ATTACHMENT_OPTIMAL,
                    S::TOP_OF_PIPE,
                    A::NONE,
                    S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
                    A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
                );
                rec.begin_rendering(
                    extent,
                    Attachment {
                        view: color.view(),
                        resolve: None,
                        clear: Some(vk::ClearValue::default()),
                    },
                    Some(Attachment {
                        view: depth.view(),
                        resolve: None,
                        clear: Some(vk::ClearValue {
                            depth_stencil: vk::ClearDepthStencilValue {
                                depth: 1.0,
                                stencil: 0,
                            },
                        }),
                    }),
                );
                renderer.record(&mut rec, &frame).unwrap();
                rec.end_rendering();
                rec.image_barrier(
                    &color,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    L::TRANSFER_SRC_OPTIMAL,
                    S::COLOR_ATTACHMENT_OUTPUT,
                    A::COLOR_ATTACHMENT_WRITE,
                    S::COPY,
                    A::TRANSFER_READ,
                );
                rec.copy_image_to_buffer(&color, &readback);
                rec.buffer_to_host_barrier(&readback);
            }
            raw_device.end_command_buffer(cmd).unwrap();
            let cmds = [cmd];
            raw_device
                .queue_submit(
                    queue,
                    &[vk::SubmitInfo::default().command_buffers(&cmds)],
                    vk::Fence::null(),
                )
                .unwrap();
            raw_device.queue_wait_idle(queue).unwrap();
            // BGRA to RGBA.
            readback
                .mapped()
                .chunks_exact(4)
                .flat_map(|p| [p[2], p[1], p[0], p[3]])
                .collect::<Vec<u8>>()
            // vkcrystal's objects and the wrapper drop here; the device stays the host's.
        };
        raw_device.destroy_command_pool(pool, None);
        raw_device.destroy_device(None);
        pixels
    }
}

#[test]
fn a_foreign_device_and_command_buffer_host_the_crystal() {
    let params = CrystalParams::default();
    let instance = Instance::new(InstanceOptions {
        validation: true,
        print_messages: true,
        extra_extensions: Vec::new(),
    })
    .expect("a Vulkan instance with validation");
    let messages = instance.messages();
    let pixels = host_renders(&instance, &params);
    drop(instance);
    assert_eq!(messages.total(), 0, "validation messages in the host's run");

    let hosted = image::RgbaImage::from_raw(SIZE, SIZE, pixels).unwrap();
    let headless = common::render(
        &params,
        &RenderOptions {
            samples: 1,
            ..common::small(SIZE)
        },
    );
    let (map, mean) = common::flip(&headless, &hosted);
    if mean > 0.01 {
        common::save_failure("embed", &hosted, &map);
    }
    assert!(
        mean <= 0.01,
        "the hosted render differs from the headless one: FLIP {mean:.4}"
    );
}
