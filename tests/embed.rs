//! A foreign host (the examples' plain-ash host code, with validation and synchronization
//! validation on) draws the crystal through `CrystalRenderer::new` / `cmd_draw` in every render
//! mode and target it offers, and each picture must be the headless renderer's.

use crate::common;
#[path = "../examples/support/mod.rs"]
mod support;

use ash::vk;
use glam::Vec3;
use support::{Floor, Host, Image, Readback};
use vkcrystal::host::headless::HeadlessOptions;
use vkcrystal::{
    AllocatorChoice, Camera, CrystalParams, CrystalRenderer, DeviceFeatures, Frame, Geometry,
    HostDevice, RenderMode, RendererOptions, TargetFormat, Transform,
};

const SIZE: u32 = 160;

/// The examples' host, which turns validation on where the layer is installed; here a host
/// without it fails the test. (Checked on the host rather than asked for through
/// `VKCRYSTAL_EXAMPLE_VALIDATION`: setting a variable would race with the Vulkan loader reading
/// the environment on other test threads of this process.)
fn host() -> Host {
    let host = Host::new(&[], false).unwrap_or_else(|e| {
        panic!("the host needs a Vulkan 1.3 device and the validation layer: {e}")
    });
    assert!(
        host.validation(),
        "the host runs without the validation layer: install vulkan-validationlayers \
         (and leave VKCRYSTAL_EXAMPLE_VALIDATION unset)"
    );
    host
}

fn extent(width: u32, height: u32) -> vk::Extent2D {
    vk::Extent2D { width, height }
}

/// What one host render draws: the crystals (and the host's floor) into a target of `size`.
struct Scene<'a> {
    size: vk::Extent2D,
    options: RendererOptions,
    frames: Vec<Frame<'a>>,
    /// The host's floor at this height under the first frame's host camera.
    floor: Option<f32>,
    /// The host's clear colour (as stored: linear for sRGB/float targets).
    clear: [f32; 4],
}

/// A colour target, depth, readback and (for a render pass mode) the framebuffer.
struct Target {
    color: Image,
    depth: Image,
    readback: Readback,
    pass: Option<(vk::RenderPass, vk::Framebuffer)>,
}

fn bytes_per_pixel(format: vk::Format) -> u64 {
    match format {
        vk::Format::R16G16B16A16_SFLOAT => 8,
        _ => 4,
    }
}

impl Target {
    fn new(
        host: &Host,
        size: vk::Extent2D,
        format: &TargetFormat,
        pass: Option<vk::RenderPass>,
    ) -> Self {
        let color = host
            .image(
                size,
                format.color,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::SampleCountFlags::TYPE_1,
            )
            .unwrap();
        let depth = host
            .image(
                size,
                format.depth,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                vk::SampleCountFlags::TYPE_1,
            )
            .unwrap();
        let readback = host
            .readback(size.width as u64 * size.height as u64 * bytes_per_pixel(format.color))
            .unwrap();
        let pass = pass.map(|pass| {
            let views = [color.view, depth.view];
            let info = vk::FramebufferCreateInfo::default()
                .render_pass(pass)
                .attachments(&views)
                .width(size.width)
                .height(size.height)
                .layers(1);
            // SAFETY (the host's): the views match the pass.
            (
                pass,
                unsafe { host.device.create_framebuffer(&info, None) }.unwrap(),
            )
        });
        Self {
            color,
            depth,
            readback,
            pass,
        }
    }

    /// Records the host's rendering scope around `draw`, then the copy to the readback.
    fn record(&self, host: &Host, cmd: vk::CommandBuffer, scene: &Scene<'_>, draw: impl FnOnce()) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        let depth_clear = if scene.options.reverse_z() { 0.0 } else { 1.0 };
        let clears = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: scene.clear,
                },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: depth_clear,
                    stencil: 0,
                },
            },
        ];
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: scene.size,
        };
        match self.pass {
            Some((pass, framebuffer)) => {
                let begin = vk::RenderPassBeginInfo::default()
                    .render_pass(pass)
                    .framebuffer(framebuffer)
                    .render_area(area)
                    .clear_values(&clears);
                // SAFETY (the host's): the framebuffer belongs to the pass.
                unsafe {
                    host.device
                        .cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE)
                };
                draw();
                // SAFETY (the host's): ends the pass; the colour is TRANSFER_SRC_OPTIMAL.
                unsafe { host.device.cmd_end_render_pass(cmd) };
            }
            None => {
                let attachment = (
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    S::COLOR_ATTACHMENT_OUTPUT,
                    A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
                );
                let depth_state = (
                    L::DEPTH_ATTACHMENT_OPTIMAL,
                    S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
                    A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
                );
                // The previous frame in this target was copied out.
                host.barrier(
                    cmd,
                    &self.color,
                    (L::UNDEFINED, S::COPY, A::TRANSFER_READ),
                    attachment,
                );
                host.barrier(
                    cmd,
                    &self.depth,
                    (L::UNDEFINED, depth_state.1, depth_state.2),
                    depth_state,
                );
                let colors = [vk::RenderingAttachmentInfo::default()
                    .image_view(self.color.view)
                    .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(clears[0])];
                let depth = vk::RenderingAttachmentInfo::default()
                    .image_view(self.depth.view)
                    .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::DONT_CARE)
                    .clear_value(clears[1]);
                let info = vk::RenderingInfo::default()
                    .render_area(area)
                    .layer_count(1)
                    .color_attachments(&colors)
                    .depth_attachment(&depth);
                // SAFETY (the host's): the attachments are in the layouts named.
                unsafe { host.device.cmd_begin_rendering(cmd, &info) };
                draw();
                // SAFETY (the host's): ends the rendering begun above.
                unsafe { host.device.cmd_end_rendering(cmd) };
                host.barrier(
                    cmd,
                    &self.color,
                    attachment,
                    (L::TRANSFER_SRC_OPTIMAL, S::COPY, A::TRANSFER_READ),
                );
            }
        }
        host.copy_to(cmd, &self.color, &self.readback);
    }

    /// The copied pixels as sRGB bytes (float targets encoded here, as a PNG writer would).
    fn image(&self, size: vk::Extent2D, format: vk::Format) -> image::RgbaImage {
        let bytes = self.readback.bytes();
        let rgba: Vec<u8> = match format {
            vk::Format::R16G16B16A16_SFLOAT => bytes
                .chunks_exact(8)
                .flat_map(|p| {
                    let c = |i: usize| half::f16::from_le_bytes([p[2 * i], p[2 * i + 1]]).to_f32();
                    let enc = |v: f32| {
                        (vkcrystal::core::color::linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0).round()
                            as u8
                    };
                    [
                        enc(c(0)),
                        enc(c(1)),
                        enc(c(2)),
                        (c(3).clamp(0.0, 1.0) * 255.0).round() as u8,
                    ]
                })
                .collect(),
            vk::Format::B8G8R8A8_SRGB | vk::Format::B8G8R8A8_UNORM => bytes
                .chunks_exact(4)
                .flat_map(|p| [p[2], p[1], p[0], p[3]])
                .collect(),
            _ => bytes.to_vec(),
        };
        image::RgbaImage::from_raw(size.width, size.height, rgba).unwrap()
    }

    fn destroy(self, host: &Host) {
        if let Some((_, framebuffer)) = self.pass {
            // SAFETY (the host's): the work using it is done.
            unsafe { host.device.destroy_framebuffer(framebuffer, None) };
        }
        host.destroy_image(self.color);
        host.destroy_image(self.depth);
        host.destroy_readback(self.readback);
    }
}

/// Renders `scene` through the foreign host and returns the picture; fails on any validation
/// message.
fn host_render(host: &Host, allocator: AllocatorChoice, scene: &mut Scene<'_>) -> image::RgbaImage {
    host_render_on(host, host.host_device(), allocator, scene)
}

/// [`host_render`] with the host's objects described by `host_device`.
fn host_render_on(
    host: &Host,
    host_device: HostDevice<'_>,
    allocator: AllocatorChoice,
    scene: &mut Scene<'_>,
) -> image::RgbaImage {
    let pass = match scene.options.mode {
        RenderMode::RenderPass { .. } => {
            let pass = host
                .color_depth_pass(scene.options.format.color, scene.options.format.depth)
                .unwrap();
            scene.options.mode = RenderMode::RenderPass {
                render_pass: pass,
                subpass: 0,
            };
            Some(pass)
        }
        RenderMode::DynamicRendering => None,
    };
    // SAFETY: the host's device is a Vulkan 1.3 device with the features it reports; the
    // renderer is dropped below, after the submission finished.
    let mut renderer = unsafe { CrystalRenderer::new(&host_device, allocator, &scene.options) }
        .expect("renderer on the host's device");
    for frame in &scene.frames {
        renderer.prepare(frame).unwrap();
    }
    let floor = scene
        .floor
        .map(|_| Floor::new(host, &scene.options).unwrap());
    let target = Target::new(host, scene.size, &scene.options.format, pass);
    host.run_once(|cmd| {
        target.record(host, cmd, scene, || {
            if let (
                Some(floor),
                Some(height),
                Camera::Host {
                    view, projection, ..
                },
            ) = (&floor, scene.floor, scene.frames[0].camera)
            {
                let area = vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent: scene.size,
                };
                floor.draw(host, cmd, area, projection * view, height);
            }
            for frame in &scene.frames {
                // SAFETY: inside the host's scope made for these options; the renderer
                // outlives the submission (run_once waits).
                unsafe { renderer.cmd_draw(cmd, frame) }.unwrap();
            }
        });
        Ok(())
    })
    .unwrap();
    let picture = target.image(scene.size, scene.options.format.color);
    let memory = renderer.gpu_memory();
    drop(renderer);
    let report = memory.report();
    assert!(
        report.live.is_empty() && report.left_at_teardown.is_empty(),
        "vkcrystal's GPU memory outlived its renderer: {report}"
    );
    let left = host.vkcrystal_allocations();
    assert!(
        left.is_empty(),
        "the host's allocator still holds vkcrystal's {left:?}"
    );
    target.destroy(host);
    if let Some(floor) = floor {
        floor.destroy(host);
    }
    if let Some(pass) = pass {
        // SAFETY (the host's): the work using it is done.
        unsafe { host.device.destroy_render_pass(pass, None) };
    }
    assert_eq!(host.messages(), 0, "validation messages (printed above)");
    picture
}

fn headless(params: &CrystalParams, width: u32, height: u32) -> image::RgbaImage {
    common::render(
        params,
        &HeadlessOptions {
            width,
            height,
            samples: 1,
            ..HeadlessOptions::default()
        },
    )
}

fn assert_same(name: &str, expected: &image::RgbaImage, actual: &image::RgbaImage, bound: f32) {
    let (map, mean) = common::flip(expected, actual);
    eprintln!("{name}: mean FLIP {mean:.4} (bound {bound})");
    if mean > bound {
        common::save_failure(name, actual, &map);
    }
    assert!(
        mean <= bound,
        "{name}: FLIP {mean:.4} against the headless render (bound {bound})"
    );
}

fn single(format: vk::Format, depth: vk::Format) -> TargetFormat {
    TargetFormat::new(format, depth, vk::SampleCountFlags::TYPE_1)
}

#[test]
fn every_render_mode_and_colour_target_gives_the_headless_picture() {
    let params = CrystalParams::default();
    let expected = headless(&params, SIZE, SIZE);
    let host = host();
    let size = extent(SIZE, SIZE);
    let render_pass = RenderMode::RenderPass {
        render_pass: vk::RenderPass::null(),
        subpass: 0,
    };
    // (name, mode, colour, depth, FLIP bound). The exceptions are the targets' own nature, not
    // the shaders': UNORM blends encoded values where the crystal is transparent (measured
    // 0.023); the float target keeps highlights above 1 and full precision between the back-
    // and front-face passes, where 8-bit sRGB clamps and rounds (measured 0.013).
    let cases = [
        (
            "dynamic sRGB",
            RenderMode::DynamicRendering,
            vk::Format::R8G8B8A8_SRGB,
            vk::Format::D32_SFLOAT,
            0.001,
        ),
        (
            "dynamic BGRA sRGB D16",
            RenderMode::DynamicRendering,
            vk::Format::B8G8R8A8_SRGB,
            vk::Format::D16_UNORM,
            0.001,
        ),
        (
            "dynamic UNORM",
            RenderMode::DynamicRendering,
            vk::Format::R8G8B8A8_UNORM,
            vk::Format::D32_SFLOAT,
            0.03,
        ),
        (
            "dynamic float (HDR)",
            RenderMode::DynamicRendering,
            vk::Format::R16G16B16A16_SFLOAT,
            vk::Format::D32_SFLOAT,
            0.02,
        ),
        (
            "dynamic sRGB, depth with stencil",
            RenderMode::DynamicRendering,
            vk::Format::R8G8B8A8_SRGB,
            vk::Format::D32_SFLOAT_S8_UINT,
            0.001,
        ),
        (
            "render pass sRGB",
            render_pass,
            vk::Format::R8G8B8A8_SRGB,
            vk::Format::D32_SFLOAT,
            0.001,
        ),
        (
            "render pass UNORM",
            render_pass,
            vk::Format::R8G8B8A8_UNORM,
            vk::Format::D32_SFLOAT,
            0.03,
        ),
    ];
    for (i, (name, mode, color, depth, bound)) in cases.into_iter().enumerate() {
        let mut format = single(color, depth);
        if depth == vk::Format::D32_SFLOAT_S8_UINT {
            format.stencil = depth;
        }
        let mut scene = Scene {
            size,
            options: RendererOptions {
                mode,
                ..RendererOptions::new(format)
            },
            frames: vec![Frame::new(&params, size)],
            floor: None,
            clear: [0.0, 0.0, 0.0, 1.0],
        };
        let allocator = if i % 2 == 0 {
            AllocatorChoice::Shared(host.allocator())
        } else {
            AllocatorChoice::Own
        };
        let picture = host_render(&host, allocator, &mut scene);
        assert_same(&format!("embed {name}"), &expected, &picture, bound);
    }
}

/// A host that did not enable `tessellationShader` gets the mesh path from `Frame::new` (the
/// geometry left to the device), the picture the headless mesh path gives; a frame that asks
/// for tessellation is refused before anything is recorded, with advice for library users.
#[test]
fn a_device_without_tessellation_draws_the_mesh_path_from_frame_new() {
    let params = CrystalParams::default();
    let expected = common::render(
        &params,
        &HeadlessOptions {
            width: SIZE,
            height: SIZE,
            samples: 1,
            geometry: Geometry::Mesh,
            ..HeadlessOptions::default()
        },
    );
    let host = host();
    let size = extent(SIZE, SIZE);
    let enabled = vk::PhysicalDeviceFeatures::default().fill_mode_non_solid(true);
    let without = HostDevice {
        features: DeviceFeatures::from_vk(&enabled),
        ..host.host_device()
    };
    assert_eq!(Geometry::for_device(&without.features), Geometry::Mesh);
    let options = RendererOptions::new(single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT));
    // SAFETY: as in host_render (the host enabled more than it says; vkcrystal uses less).
    let mut renderer =
        unsafe { CrystalRenderer::new(&without, AllocatorChoice::Own, &options) }.unwrap();
    let frame = Frame::new(&params, size);
    assert_eq!(renderer.geometry(&frame), Geometry::Mesh);
    let tessellated = Frame {
        geometry: Some(Geometry::Tessellated),
        ..frame
    };
    let err = renderer.prepare(&tessellated).unwrap_err().to_string();
    assert!(
        err.contains("Geometry::Mesh") && err.contains("Frame::geometry"),
        "{err}"
    );
    drop(renderer);
    let mut scene = Scene {
        size,
        options,
        frames: vec![frame],
        floor: None,
        clear: [0.0, 0.0, 0.0, 1.0],
    };
    let picture = host_render_on(&host, without, AllocatorChoice::Own, &mut scene);
    assert_same("embed without tessellation", &expected, &picture, 0.001);
}

#[test]
fn a_viewport_rectangle_draws_inside_it_only() {
    let params = CrystalParams::default();
    let expected = headless(&params, SIZE, SIZE);
    let host = host();
    let size = extent(SIZE + 70, SIZE + 50);
    let area = vk::Rect2D {
        offset: vk::Offset2D { x: 40, y: 30 },
        extent: extent(SIZE, SIZE),
    };
    let mut scene = Scene {
        size,
        options: RendererOptions::new(single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT)),
        frames: vec![Frame {
            area,
            ..Frame::new(&params, size)
        }],
        floor: None,
        clear: [1.0, 0.0, 1.0, 1.0],
    };
    let picture = host_render(&host, AllocatorChoice::Own, &mut scene);
    let inside = image::imageops::crop_imm(&picture, 40, 30, SIZE, SIZE).to_image();
    assert_same("embed viewport rectangle", &expected, &inside, 0.001);
    for (x, y, p) in picture.enumerate_pixels() {
        let outside = x < 40 || y < 30 || x >= 40 + SIZE || y >= 30 + SIZE;
        if outside {
            assert_eq!(
                p.0,
                [255, 0, 255, 255],
                "pixel ({x}, {y}) outside the area was drawn"
            );
        }
    }
}

#[test]
fn reverse_z_and_a_host_camera_equal_to_the_orbit_camera_give_the_same_picture() {
    let params = CrystalParams {
        camera_yaw: 35.0,
        camera_pitch: 25.0,
        ..CrystalParams::default()
    };
    let expected = headless(&params, SIZE, SIZE);
    let host = host();
    let size = extent(SIZE, SIZE);
    let format = single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT);
    // The orbit camera with reversed depth (cleared to 0, GREATER_OR_EQUAL).
    let reversed = RendererOptions {
        depth_compare: vk::CompareOp::GREATER_OR_EQUAL,
        ..RendererOptions::new(format)
    };
    let mut scene = Scene {
        size,
        options: reversed,
        frames: vec![Frame::new(&params, size)],
        floor: None,
        clear: [0.0, 0.0, 0.0, 1.0],
    };
    let picture = host_render(&host, AllocatorChoice::Own, &mut scene);
    assert_same("embed reverse-Z", &expected, &picture, 0.001);

    // The host's own view and projection looking from the orbit camera's position, the
    // crystal moved, turned and scaled in the host's world by as much as the camera.
    let orbit = vkcrystal::core::camera::OrbitCamera::from_params(&params);
    let model = Transform {
        translation: Vec3::new(3.0, -1.0, 2.0),
        rotation: glam::Quat::from_rotation_x(0.7),
        scale: 2.0,
    };
    let eye = model.matrix().transform_point3(orbit.position());
    let up = model.rotation * Vec3::Y;
    let view = glam::Mat4::look_at_rh(eye, model.translation, up);
    let radius = vkcrystal::core::params::crystal_radius(&params);
    let object_projection = orbit.view_proj(1.0, radius)
        * glam::Mat4::look_at_rh(orbit.position(), Vec3::ZERO, Vec3::Y).inverse();
    // The object-space projection works in world units 2x larger: same picture.
    let projection = object_projection * glam::Mat4::from_scale(Vec3::splat(0.5));
    let light = model.rotation * Vec3::from(params.light_direction);
    let lit = CrystalParams {
        light_direction: light.to_array(),
        ..params.clone()
    };
    let mut scene = Scene {
        size,
        options: RendererOptions::new(format),
        frames: vec![Frame {
            camera: Camera::Host {
                view,
                projection,
                model,
            },
            ..Frame::new(&lit, size)
        }],
        floor: None,
        clear: [0.0, 0.0, 0.0, 1.0],
    };
    let picture = host_render(&host, AllocatorChoice::Shared(host.allocator()), &mut scene);
    assert_same("embed host camera", &expected, &picture, 0.002);
}

#[test]
fn the_crystal_depth_tests_against_what_the_host_drew() {
    let params = CrystalParams::default();
    let host = host();
    let size = extent(SIZE, SIZE);
    let (view, projection) = support::camera(
        Vec3::new(0.0, 4.0, 5.0),
        Vec3::new(0.0, 0.0, 0.0),
        1.0,
        false,
    );
    let format = single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT);
    let at = |y: f32| Frame {
        camera: Camera::Host {
            view,
            projection,
            model: Transform {
                translation: Vec3::new(0.0, y, 0.0),
                scale: 0.5,
                ..Transform::IDENTITY
            },
        },
        background: false,
        ..Frame::new(&params, size)
    };
    let render = |frames: Vec<Frame<'_>>, floor: bool| {
        let mut scene = Scene {
            size,
            options: RendererOptions::new(format),
            frames,
            floor: floor.then_some(0.0),
            clear: [0.0, 0.0, 0.0, 1.0],
        };
        host_render(&host, AllocatorChoice::Own, &mut scene)
    };
    // The floor alone (the floor takes the first frame's camera): a crystal beyond the far
    // plane.
    let floor_only = render(vec![at(-50.0)], true);
    let below = render(vec![at(-2.0)], true);
    let above = render(vec![at(1.5)], true);
    let crystal_only = render(vec![at(1.5)], false);
    let differing = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
    };
    let covered = crystal_only
        .pixels()
        .filter(|p| p.0 != [0, 0, 0, 255])
        .count();
    assert!(
        covered > 1000,
        "the crystal above the floor covers {covered} pixels"
    );
    assert_eq!(
        differing(&floor_only, &below),
        0,
        "a crystal under the floor must be hidden by the floor's depth"
    );
    assert!(
        differing(&floor_only, &above) > covered / 2,
        "a crystal above the floor must be drawn over it"
    );
}

#[test]
fn three_frames_in_flight_with_other_properties_each_frame() {
    let host = host();
    let size = extent(96, 96);
    let format = single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT);
    let options = RendererOptions::new(format);
    // SAFETY: as in host_render; the renderer is dropped after the device is idle.
    let mut renderer = unsafe {
        CrystalRenderer::new(
            &host.host_device(),
            AllocatorChoice::Shared(host.allocator()),
            &options,
        )
    }
    .unwrap();
    let params: Vec<CrystalParams> = (0..9)
        .map(|i| CrystalParams {
            seed: i,
            camera_yaw: i as f32 * 40.0,
            color_blend: 0.1 * i as f32,
            displacement: 0.3 + 0.05 * i as f32,
            ..CrystalParams::default()
        })
        .collect();
    let frames: Vec<Frame> = params.iter().map(|p| Frame::new(p, size)).collect();
    for frame in &frames {
        renderer.prepare(frame).unwrap();
    }
    let expected: Vec<image::RgbaImage> = {
        let jobs: Vec<_> = params
            .iter()
            .map(|p| {
                (
                    p.clone(),
                    HeadlessOptions {
                        width: size.width,
                        height: size.height,
                        samples: 1,
                        ..HeadlessOptions::default()
                    },
                )
            })
            .collect();
        common::render_all(&jobs)
    };
    let scene = Scene {
        size,
        options,
        frames: Vec::new(),
        floor: None,
        clear: [0.0, 0.0, 0.0, 1.0],
    };
    struct Slot {
        cmd: vk::CommandBuffer,
        fence: vk::Fence,
        target: Target,
        frame: Option<usize>,
    }
    let cmds = host.command_buffers(3).unwrap();
    let mut slots: Vec<Slot> = cmds
        .into_iter()
        .map(|cmd| Slot {
            cmd,
            fence: host.fence(true).unwrap(),
            target: Target::new(&host, size, &format, None),
            frame: None,
        })
        .collect();
    let mut checked = 0;
    let mut check = |slot: &Slot| {
        if let Some(i) = slot.frame {
            let picture = slot.target.image(size, format.color);
            assert_same(
                &format!("embed in flight {i}"),
                &expected[i],
                &picture,
                0.001,
            );
            checked += 1;
        }
    };
    let d = &host.device;
    for (i, frame) in frames.iter().enumerate() {
        let slot = &mut slots[i % 3];
        // SAFETY (the host's): the fence covers the slot's last submission.
        unsafe { d.wait_for_fences(&[slot.fence], true, 60_000_000_000) }.unwrap();
        check(slot);
        // SAFETY (the host's): the slot's previous work is done; the renderer outlives
        // every submission (it is dropped after the device is idle).
        unsafe {
            d.reset_fences(&[slot.fence]).unwrap();
            d.reset_command_buffer(slot.cmd, vk::CommandBufferResetFlags::empty())
                .unwrap();
            d.begin_command_buffer(slot.cmd, &vk::CommandBufferBeginInfo::default())
                .unwrap();
            slot.target.record(&host, slot.cmd, &scene, || {
                renderer.cmd_draw(slot.cmd, frame).unwrap();
            });
            d.end_command_buffer(slot.cmd).unwrap();
            let cmds = [slot.cmd];
            d.queue_submit(
                host.queue,
                &[vk::SubmitInfo::default().command_buffers(&cmds)],
                slot.fence,
            )
            .unwrap();
        }
        slot.frame = Some(i);
    }
    for slot in &slots {
        // SAFETY (the host's): waits for the last frames.
        unsafe { d.wait_for_fences(&[slot.fence], true, 60_000_000_000) }.unwrap();
        check(slot);
    }
    assert_eq!(checked, frames.len());
    drop(renderer);
    for slot in slots {
        // SAFETY (the host's): all work is done.
        unsafe { d.destroy_fence(slot.fence, None) };
        slot.target.destroy(&host);
    }
    assert_eq!(host.messages(), 0, "validation messages (printed above)");
}

#[test]
fn bad_frames_are_refused_before_anything_is_recorded() {
    let host = host();
    let params = CrystalParams::default();
    let options = RendererOptions::new(single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT));
    // SAFETY: as in host_render.
    let mut renderer =
        unsafe { CrystalRenderer::new(&host.host_device(), AllocatorChoice::Own, &options) }
            .unwrap();
    let size = extent(64, 64);
    let unprepared = Frame::new(&params, size);
    let cmd = host.command_buffers(1).unwrap()[0];
    // SAFETY: the error is returned before `cmd` is touched (it is not even recording).
    let err = unsafe { renderer.cmd_draw(cmd, &unprepared) }.unwrap_err();
    assert!(err.to_string().contains("prepare"), "{err}");
    let empty = Frame::new(&params, extent(0, 64));
    assert!(renderer.prepare(&empty).is_err());
    let bad_scale = Frame {
        camera: Camera::Host {
            view: glam::Mat4::IDENTITY,
            projection: glam::Mat4::IDENTITY,
            model: Transform {
                scale: 0.0,
                ..Transform::IDENTITY
            },
        },
        ..Frame::new(&params, size)
    };
    let err = renderer.prepare(&bad_scale).unwrap_err();
    assert!(err.to_string().contains("scale"), "{err}");
    // A sample count the device lacks is refused when the renderer is made.
    let mut bad = options;
    bad.format.samples = vk::SampleCountFlags::TYPE_64;
    // SAFETY: as in host_render.
    let err = unsafe { CrystalRenderer::new(&host.host_device(), AllocatorChoice::Own, &bad) }
        .err()
        .expect("64 samples are refused");
    assert!(err.to_string().contains("samples"), "{err}");
    let too_high = CrystalParams {
        tessellation: 255,
        ..CrystalParams::default()
    };
    assert!(renderer.prepare(&Frame::new(&too_high, size)).is_err());
    drop(renderer);
    assert_eq!(host.messages(), 0, "validation messages (printed above)");
}

/// A host's own environment image (`use_host_environment`): the studio map turned a quarter
/// turn in its texels and uploaded by the host lights a gem (and shows behind it) as
/// vkcrystal's own studio map turned by `environment_rotation = 90` does; with the host's image
/// ignored (vkcrystal's own map unturned) the pictures would differ. Back to vkcrystal's own
/// map after `use_own_environment`.
#[test]
fn a_host_environment_image_lights_a_gem_as_vkcrystals_own_map_does() {
    use vkcrystal::core::environment::Environment;
    use vkcrystal::core::renderer::STUDIO_WIDTH;
    use vkcrystal::HostEnvironment;
    let size = 64;
    let params = CrystalParams {
        dispersion: 0.0,
        bounces: 2,
        ..vkcrystal::core::presets::builtin("glass").unwrap().params
    };
    let turned = CrystalParams {
        environment_rotation: 90.0,
        ..params.clone()
    };
    let expected_host = headless(&turned, size, size);
    let expected_own = headless(&params, size, size);
    let (_, apart) = common::flip(&expected_host, &expected_own);
    assert!(
        apart > 0.05,
        "the turned map must change the picture (FLIP {apart:.4})"
    );

    let studio = Environment::studio(STUDIO_WIDTH);
    let quarter = std::f32::consts::FRAC_PI_2;
    let map = Environment::from_fn(STUDIO_WIDTH, STUDIO_WIDTH / 2, |d| {
        studio.radiance(d, quarter)
    });
    let host = host();
    let (image, sampler) = host.environment_image(&map).unwrap();
    let options = RendererOptions::new(single(vk::Format::R8G8B8A8_SRGB, vk::Format::D32_SFLOAT));
    // SAFETY: the host's device is a Vulkan 1.3 device with the features it reports; the
    // renderer is dropped before the image and sampler are destroyed, after the work is done.
    let mut renderer =
        unsafe { CrystalRenderer::new(&host.host_device(), AllocatorChoice::Own, &options) }
            .unwrap();
    let frame = Frame::new(&params, extent(size, size));
    let draw = |renderer: &mut CrystalRenderer| {
        renderer.prepare(&frame).unwrap();
        let target = Target::new(&host, extent(size, size), &options.format, None);
        let scene = Scene {
            size: extent(size, size),
            options,
            frames: vec![],
            floor: None,
            clear: [0.0; 4],
        };
        host.run_once(|cmd| {
            target.record(&host, cmd, &scene, || {
                // SAFETY: inside the host's scope made for these options; the renderer, the
                // image and the sampler outlive the submission (run_once waits).
                unsafe { renderer.cmd_draw(cmd, &frame) }.unwrap();
            });
            Ok(())
        })
        .unwrap();
        let picture = target.image(extent(size, size), options.format.color);
        target.destroy(&host);
        picture
    };
    // SAFETY: a view of a sampled image in SHADER_READ_ONLY_OPTIMAL and a sampler of this
    // device, destroyed below after the renderer.
    unsafe {
        renderer.use_host_environment(HostEnvironment {
            view: image.view,
            sampler,
            layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        })
    }
    .unwrap();
    assert!(renderer.uses_host_environment());
    let through_host = draw(&mut renderer);
    assert_same(
        "host environment image",
        &expected_host,
        &through_host,
        0.01,
    );

    renderer.use_own_environment();
    let own = draw(&mut renderer);
    assert!(!renderer.uses_host_environment());
    assert_same(
        "own environment after the host's",
        &expected_own,
        &own,
        0.01,
    );
    // SAFETY: run_once waited for the frames drawn with the host's set.
    unsafe { renderer.release_unused_environments() };
    drop(renderer);
    // SAFETY: the renderer and every use of the image and sampler are gone.
    unsafe { host.device.destroy_sampler(sampler, None) };
    host.destroy_image(image);
    assert_eq!(host.messages(), 0, "validation messages (printed above)");
}

/// A host's own allocator, as a C host backs `VkcAllocatorCallbacks` or VMA would: one
/// `vkAllocateMemory` per object, host-visible blocks mapped whole; it counts what it gave and
/// what came back.
struct DedicatedMemory {
    device: ash::Device,
    types: vk::PhysicalDeviceMemoryProperties,
    made: std::sync::atomic::AtomicUsize,
    freed: std::sync::atomic::AtomicUsize,
}

impl vkcrystal::vk::HostMemory for DedicatedMemory {
    fn allocate(
        &self,
        _name: &str,
        requirements: &vk::MemoryRequirements,
        host_visible: bool,
        _linear: bool,
    ) -> Result<vkcrystal::vk::HostBlock, String> {
        let wanted = if host_visible {
            vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT
        } else {
            vk::MemoryPropertyFlags::DEVICE_LOCAL
        };
        let index = (0..self.types.memory_type_count)
            .find(|&i| {
                requirements.memory_type_bits & (1 << i) != 0
                    && self.types.memory_types[i as usize]
                        .property_flags
                        .contains(wanted)
            })
            .ok_or("no memory type")?;
        let info = vk::MemoryAllocateInfo::default()
            .allocation_size(requirements.size)
            .memory_type_index(index);
        // SAFETY: a valid allocate info on the host's live device.
        let memory =
            unsafe { self.device.allocate_memory(&info, None) }.map_err(|e| e.to_string())?;
        let mapped = if host_visible {
            // SAFETY: host-visible memory just allocated, mapped once, whole.
            unsafe {
                self.device
                    .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
            }
            .map_err(|e| e.to_string())?
            .cast()
        } else {
            std::ptr::null_mut()
        };
        self.made.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        Ok(vkcrystal::vk::HostBlock {
            memory,
            offset: 0,
            size: requirements.size,
            mapped,
            handle: vk::Handle::as_raw(memory),
        })
    }

    fn free(&self, block: &vkcrystal::vk::HostBlock) {
        // SAFETY: a block this allocator gave, freed once, its object gone.
        unsafe { self.device.free_memory(block.memory, None) };
        self.freed.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    }
}

/// With the host's own allocator (`AllocatorChoice::Host`) the report's crystal and a gem
/// (its environment image and ray tree too) draw the headless pictures, every block asked for
/// comes back when the renderer goes, and no validation message comes.
#[test]
fn the_hosts_own_allocator_gives_the_same_pictures() {
    let host = host();
    // SAFETY: the host's live physical device.
    let types = unsafe {
        host.instance
            .get_physical_device_memory_properties(host.physical)
    };
    let memory = std::sync::Arc::new(DedicatedMemory {
        device: host.device.clone(),
        types,
        made: Default::default(),
        freed: Default::default(),
    });
    let size = extent(96, 96);
    for preset in ["amethyst", "glass"] {
        let params = vkcrystal::core::presets::builtin(preset).unwrap().params;
        let expected = headless(&params, size.width, size.height);
        let mut scene = Scene {
            size,
            options: RendererOptions::new(single(
                vk::Format::R8G8B8A8_SRGB,
                vk::Format::D32_SFLOAT,
            )),
            frames: vec![Frame::new(&params, size)],
            floor: None,
            clear: [0.0, 0.0, 0.0, 1.0],
        };
        let picture = host_render(&host, AllocatorChoice::Host(memory.clone()), &mut scene);
        assert_same(
            &format!("host allocator {preset}"),
            &expected,
            &picture,
            0.001,
        );
    }
    let made = memory.made.load(std::sync::atomic::Ordering::SeqCst);
    assert!(made > 0, "the host's allocator was never asked");
    assert_eq!(made, memory.freed.load(std::sync::atomic::Ordering::SeqCst));
}
