//! A windowed host: its own winit window, surface, swapchain and frame loop with three frames
//! in flight, drawing a turntable of the crystal whose properties change every frame (push
//! constants only, so frames in flight never share mutable state). `--frames N` exits after
//! N frames (for tests under Xvfb); without it the window runs until closed.
//!
//! `cargo run --example winit_host [-- --frames N]`

mod support;

use ash::vk;
use std::process::ExitCode;
use std::sync::Arc;
use support::{Host, HostResult, Image};
use vkcrystal::{
    AllocatorChoice, CrystalParams, CrystalRenderer, Frame, RendererOptions, TargetFormat,
};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

const FRAMES_IN_FLIGHT: usize = 3;
const DEPTH: vk::Format = vk::Format::D32_SFLOAT;

fn main() -> ExitCode {
    let mut frames = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match (arg.as_str(), args.next().map(|n| n.parse::<u32>())) {
            ("--frames", Some(Ok(n))) if n > 0 => frames = Some(n),
            _ => {
                eprintln!("usage: winit_host [--frames N]");
                return ExitCode::from(2);
            }
        }
    }
    let event_loop = match EventLoop::new() {
        Ok(l) => l,
        Err(e) => {
            eprintln!("winit_host: no display ({e}); run under X11 or Xvfb");
            return ExitCode::FAILURE;
        }
    };
    let mut app = App {
        frames,
        drawn: 0,
        state: None,
        error: None,
    };
    if let Err(e) = event_loop.run_app(&mut app) {
        app.error.get_or_insert(e.to_string());
    }
    let messages = app.state.as_ref().map_or(0, |s| s.host.messages());
    // vkcrystal's renderer goes first; then nothing of it may be left in the shared allocator.
    if let Some(left) = app.state.as_mut().map(State::release_renderer) {
        if !left.is_empty() {
            app.error.get_or_insert(format!(
                "the host's allocator still holds vkcrystal's allocations: {left:?}"
            ));
        }
    }
    drop(app.state.take());
    match app.error {
        Some(e) => {
            eprintln!("winit_host: {e}");
            ExitCode::FAILURE
        }
        None if messages > 0 => {
            eprintln!("winit_host: {messages} validation messages (printed above)");
            ExitCode::FAILURE
        }
        None => {
            println!("winit_host: {} frames", app.drawn);
            ExitCode::SUCCESS
        }
    }
}

struct App {
    frames: Option<u32>,
    drawn: u32,
    state: Option<State>,
    error: Option<String>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        let attributes = Window::default_attributes()
            .with_title("vkcrystal in a winit host")
            .with_inner_size(winit::dpi::PhysicalSize::new(640u32, 480u32));
        let result = event_loop
            .create_window(attributes)
            .map_err(|e| e.to_string())
            .and_then(|w| State::new(Arc::new(w)));
        match result {
            Ok(state) => {
                state.window.request_redraw();
                self.state = Some(state);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(state) = self.state.as_mut() else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(_) => state.stale = true,
            WindowEvent::RedrawRequested => {
                match state.draw(self.drawn) {
                    Ok(true) => self.drawn += 1,
                    Ok(false) => {}
                    Err(e) => {
                        self.error = Some(e);
                        event_loop.exit();
                        return;
                    }
                }
                if self.frames.is_some_and(|n| self.drawn >= n) {
                    event_loop.exit();
                } else {
                    state.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}

/// One frame in flight: its command buffer, the fence its submission signals and the
/// semaphore its acquire signals.
struct Slot {
    cmd: vk::CommandBuffer,
    done: vk::Fence,
    acquired: vk::Semaphore,
}

/// The swapchain, its images' views, one render-finished semaphore per image, and the depth
/// image of its size.
struct Swapchain {
    raw: vk::SwapchainKHR,
    extent: vk::Extent2D,
    images: Vec<vk::Image>,
    views: Vec<vk::ImageView>,
    finished: Vec<vk::Semaphore>,
    depth: Image,
}

struct State {
    renderer: Option<CrystalRenderer>,
    swapchain: Option<Swapchain>,
    slots: Vec<Slot>,
    format: vk::SurfaceFormatKHR,
    surface: vk::SurfaceKHR,
    surface_fn: ash::khr::surface::Instance,
    swapchain_fn: ash::khr::swapchain::Device,
    stale: bool,
    window: Arc<Window>,
    host: Host,
}

fn call<T>(what: &str, r: Result<T, vk::Result>) -> HostResult<T> {
    r.map_err(|e| format!("{what} failed: {e}"))
}

impl State {
    fn new(window: Arc<Window>) -> HostResult<Self> {
        let display = window.display_handle().map_err(|e| e.to_string())?.as_raw();
        let handle = window.window_handle().map_err(|e| e.to_string())?.as_raw();
        let extensions = call(
            "surface extensions",
            ash_window::enumerate_required_extensions(display),
        )?;
        let host = Host::new(extensions, true)?;
        // SAFETY: the handles belong to the window, which outlives the surface (State drops
        // the surface before the window).
        let surface = call("vkCreate*SurfaceKHR", unsafe {
            ash_window::create_surface(&host.entry, &host.instance, display, handle, None)
        })?;
        let surface_fn = ash::khr::surface::Instance::new(&host.entry, &host.instance);
        // SAFETY: queries on the host's physical device and this surface.
        let (supported, formats) = unsafe {
            (
                surface_fn.get_physical_device_surface_support(
                    host.physical,
                    host.queue_family,
                    surface,
                ),
                surface_fn.get_physical_device_surface_formats(host.physical, surface),
            )
        };
        if !call("vkGetPhysicalDeviceSurfaceSupportKHR", supported)? {
            return Err("the graphics queue cannot present to this window".into());
        }
        let formats = call("vkGetPhysicalDeviceSurfaceFormatsKHR", formats)?;
        // An sRGB swapchain if there is one; vkcrystal encodes itself on a UNORM one.
        let format = formats
            .iter()
            .find(|f| f.format == vk::Format::B8G8R8A8_SRGB)
            .or_else(|| formats.first())
            .copied()
            .ok_or("the surface offers no format")?;
        let swapchain_fn = ash::khr::swapchain::Device::new(&host.instance, &host.device);
        let options = RendererOptions::new(TargetFormat::new(
            format.format,
            DEPTH,
            vk::SampleCountFlags::TYPE_1,
        ));
        // SAFETY: the host's Vulkan 1.3 device with the features it reports; the renderer is
        // dropped first in Drop, after the device is idle.
        let renderer = unsafe {
            CrystalRenderer::new(
                &host.host_device(),
                AllocatorChoice::Shared(host.allocator()),
                &options,
            )
        }
        .map_err(|e| e.to_string())?;
        let cmds = host.command_buffers(FRAMES_IN_FLIGHT as u32)?;
        let mut slots = Vec::new();
        for cmd in cmds {
            slots.push(Slot {
                cmd,
                done: host.fence(true)?,
                // SAFETY: a default create info.
                acquired: call("vkCreateSemaphore", unsafe {
                    host.device
                        .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                })?,
            });
        }
        Ok(Self {
            renderer: Some(renderer),
            swapchain: None,
            slots,
            format,
            surface,
            surface_fn,
            swapchain_fn,
            stale: true,
            window,
            host,
        })
    }

    /// (Re)creates the swapchain at the window's size; false while the window is 0x0.
    fn recreate(&mut self) -> HostResult<bool> {
        // SAFETY: the host's own device; nothing else submits to it.
        call("vkDeviceWaitIdle", unsafe {
            self.host.device.device_wait_idle()
        })?;
        // SAFETY: a query on the host's physical device and this surface.
        let caps = call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR", unsafe {
            self.surface_fn
                .get_physical_device_surface_capabilities(self.host.physical, self.surface)
        })?;
        let size = self.window.inner_size();
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size
                    .width
                    .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: size
                    .height
                    .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        if extent.width == 0 || extent.height == 0 {
            return Ok(false);
        }
        let old = self.swapchain.take();
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(self.surface)
            .min_image_count(count)
            .image_format(self.format.format)
            .image_color_space(self.format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::COLOR_ATTACHMENT)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true)
            .old_swapchain(old.as_ref().map_or(vk::SwapchainKHR::null(), |s| s.raw));
        // SAFETY: a valid create info for this surface; the old swapchain is retired.
        let raw = call("vkCreateSwapchainKHR", unsafe {
            self.swapchain_fn.create_swapchain(&info, None)
        });
        if let Some(old) = old {
            self.destroy_swapchain(old);
        }
        let raw = raw?;
        // SAFETY: the swapchain was just created.
        let images = call("vkGetSwapchainImagesKHR", unsafe {
            self.swapchain_fn.get_swapchain_images(raw)
        })?;
        let mut views = Vec::new();
        let mut finished = Vec::new();
        for &image in &images {
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(self.format.format)
                .subresource_range(color_range());
            // SAFETY: a view of a swapchain image; a default semaphore.
            unsafe {
                views.push(call(
                    "vkCreateImageView",
                    self.host.device.create_image_view(&view_info, None),
                )?);
                finished.push(call(
                    "vkCreateSemaphore",
                    self.host
                        .device
                        .create_semaphore(&vk::SemaphoreCreateInfo::default(), None),
                )?);
            }
        }
        let depth = self.host.image(
            extent,
            DEPTH,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::SampleCountFlags::TYPE_1,
        )?;
        self.swapchain = Some(Swapchain {
            raw,
            extent,
            images,
            views,
            finished,
            depth,
        });
        self.stale = false;
        Ok(true)
    }

    fn destroy_swapchain(&self, swapchain: Swapchain) {
        // SAFETY: the device is idle (recreate and Drop wait for it).
        unsafe {
            for (&view, &semaphore) in swapchain.views.iter().zip(&swapchain.finished) {
                self.host.device.destroy_image_view(view, None);
                self.host.device.destroy_semaphore(semaphore, None);
            }
            self.swapchain_fn.destroy_swapchain(swapchain.raw, None);
        }
        self.host.destroy_image(swapchain.depth);
    }

    /// Draws frame `n`; false when nothing was drawn (a 0x0 or out-of-date window).
    fn draw(&mut self, n: u32) -> HostResult<bool> {
        if (self.stale || self.swapchain.is_none()) && !self.recreate()? {
            return Ok(false);
        }
        let slot = &self.slots[n as usize % FRAMES_IN_FLIGHT];
        let d = &self.host.device;
        // SAFETY: the fence belongs to this slot's last submission.
        call("vkWaitForFences", unsafe {
            d.wait_for_fences(&[slot.done], true, 10_000_000_000)
        })?;
        let swapchain = self.swapchain.as_ref().expect("created above");
        // SAFETY: the semaphore is unsignalled (its last acquire was waited on by a submission
        // this fence covers).
        let acquired = unsafe {
            self.swapchain_fn.acquire_next_image(
                swapchain.raw,
                10_000_000_000,
                slot.acquired,
                vk::Fence::null(),
            )
        };
        let index = match acquired {
            Ok((index, suboptimal)) => {
                self.stale |= suboptimal;
                index
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                return Ok(false);
            }
            Err(e) => return Err(format!("vkAcquireNextImageKHR failed: {e}")),
        };

        // The properties change every frame: a turntable with a drifting colour blend.
        let params = CrystalParams {
            camera_yaw: (n as f32 * 4.0) % 360.0,
            color_blend: 0.6 + 0.3 * (n as f32 * 0.2).sin().abs(),
            seed: n / 30,
            ..CrystalParams::default()
        };
        let frame = Frame::new(&params, swapchain.extent);
        let renderer = self.renderer.as_mut().expect("alive until Drop");
        renderer.prepare(&frame).map_err(|e| e.to_string())?;

        let cmd = slot.cmd;
        let image = swapchain.images[index as usize];
        // SAFETY: the slot's previous submission finished (its fence was waited on); the
        // recorded commands use objects that live until Drop, which waits for the device.
        unsafe {
            call("vkResetFences", d.reset_fences(&[slot.done]))?;
            call(
                "vkResetCommandBuffer",
                d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()),
            )?;
            call(
                "vkBeginCommandBuffer",
                d.begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default()
                        .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                ),
            )?;
            use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
            let to_attachment = vk::ImageMemoryBarrier2::default()
                .image(image)
                .subresource_range(color_range())
                .old_layout(L::UNDEFINED)
                .new_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
                .src_access_mask(A::NONE)
                .dst_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
                .dst_access_mask(A::COLOR_ATTACHMENT_WRITE);
            let depth_barrier = vk::ImageMemoryBarrier2::default()
                .image(swapchain.depth.raw)
                .subresource_range(vk::ImageSubresourceRange {
                    aspect_mask: vk::ImageAspectFlags::DEPTH,
                    ..color_range()
                })
                .old_layout(L::UNDEFINED)
                .new_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
                .src_stage_mask(S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
                .src_access_mask(A::DEPTH_STENCIL_ATTACHMENT_WRITE)
                .dst_stage_mask(S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS)
                .dst_access_mask(
                    A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
                );
            let barriers = [to_attachment, depth_barrier];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&barriers),
            );
            let colors = [vk::RenderingAttachmentInfo::default()
                .image_view(swapchain.views[index as usize])
                .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::DONT_CARE)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let depth = vk::RenderingAttachmentInfo::default()
                .image_view(swapchain.depth.view)
                .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .clear_value(vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                });
            self.host.labelled(cmd, c"host rendering", || {
                d.cmd_begin_rendering(
                    cmd,
                    &vk::RenderingInfo::default()
                        .render_area(frame.area)
                        .layer_count(1)
                        .color_attachments(&colors)
                        .depth_attachment(&depth),
                );
                // The sky gradient covers the whole image, so the colour needs no clear.
                let drawn = renderer.cmd_draw(cmd, &frame).map_err(|e| e.to_string());
                d.cmd_end_rendering(cmd);
                drawn
            })?;
            let to_present = vk::ImageMemoryBarrier2::default()
                .image(image)
                .subresource_range(color_range())
                .old_layout(L::COLOR_ATTACHMENT_OPTIMAL)
                .new_layout(L::PRESENT_SRC_KHR)
                .src_stage_mask(S::COLOR_ATTACHMENT_OUTPUT)
                .src_access_mask(A::COLOR_ATTACHMENT_WRITE)
                .dst_stage_mask(S::NONE)
                .dst_access_mask(A::NONE);
            let barriers = [to_present];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&barriers),
            );
            call("vkEndCommandBuffer", d.end_command_buffer(cmd))?;
            let cmds = [cmd];
            let waits = [slot.acquired];
            let stages = [vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT];
            let signals = [swapchain.finished[index as usize]];
            call(
                "vkQueueSubmit",
                d.queue_submit(
                    self.host.queue,
                    &[vk::SubmitInfo::default()
                        .command_buffers(&cmds)
                        .wait_semaphores(&waits)
                        .wait_dst_stage_mask(&stages)
                        .signal_semaphores(&signals)],
                    slot.done,
                ),
            )?;
            let swapchains = [swapchain.raw];
            let indices = [index];
            let present = self.swapchain_fn.queue_present(
                self.host.queue,
                &vk::PresentInfoKHR::default()
                    .wait_semaphores(&signals)
                    .swapchains(&swapchains)
                    .image_indices(&indices),
            );
            match present {
                Ok(suboptimal) => self.stale |= suboptimal,
                Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.stale = true,
                Err(e) => return Err(format!("vkQueuePresentKHR failed: {e}")),
            }
        }
        Ok(true)
    }
}

impl State {
    /// Waits for every frame in flight, drops the renderer and returns what the host's
    /// allocator still holds of vkcrystal's (nothing, when all is well).
    fn release_renderer(&mut self) -> Vec<(String, u64)> {
        // SAFETY: waiting for the host's own device to finish what it submitted.
        let _ = unsafe { self.host.device.device_wait_idle() };
        drop(self.renderer.take());
        self.host.vkcrystal_allocations()
    }
}

impl Drop for State {
    fn drop(&mut self) {
        // SAFETY: wait for every frame in flight, then destroy in reverse order of creation;
        // the renderer goes before the device it was made on.
        unsafe {
            let _ = self.host.device.device_wait_idle();
            drop(self.renderer.take());
            if let Some(swapchain) = self.swapchain.take() {
                self.destroy_swapchain(swapchain);
            }
            for slot in &self.slots {
                self.host.device.destroy_fence(slot.done, None);
                self.host.device.destroy_semaphore(slot.acquired, None);
            }
            self.surface_fn.destroy_surface(self.surface, None);
        }
    }
}

fn color_range() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}
