//! `vkcrystal view`: the second host of the core. A window (winit), a swapchain, two frames in
//! flight, an orbit camera, the property panel (egui), hot reload and screenshots.
//!
//! This module holds the options, the entry point and the `Viewer`'s state with its setup
//! and swapchain recreation; the rest is split by concern: `app` (winit's callbacks), `input`
//! (mouse, keys, the resize storm), `frame` (recording and presenting one frame), `gui` (the
//! egui panel around [`panel`]'s widgets), `screenshot` (screenshots), `reload` (the watched
//! preset file), `scale` (the render scale while the user interacts).

mod app;
mod frame;
mod gui;
mod input;
pub mod panel;
mod reload;
mod scale;
mod screenshot;

use app::App;
use reload::watch_file;
use screenshot::timestamped_name;

use crate::core::options::{Geometry, RendererOptions, TargetFormat};
use crate::core::params::CrystalParams;
use crate::core::push::View;
use crate::core::renderer::CrystalRenderer;
use crate::error::Error;
use crate::vk::{
    vk, window_extensions, Buffer, CommandPool, Device, Fence, Image, Instance, InstanceOptions,
    QueryPool, Semaphore, Surface, Swapchain,
};
use std::path::PathBuf;
use std::sync::{mpsc, Arc};
use std::time::Instant;
use winit::dpi::PhysicalSize;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::Window;

/// Frames the CPU may record ahead of the GPU.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// How to start the viewer.
#[derive(Debug, Clone)]
pub struct ViewerOptions {
    /// Starting properties.
    pub params: CrystalParams,
    /// The preset they came from: a built-in name or a file (watched for changes).
    pub preset: String,
    /// A preset file to watch (hot reload).
    pub watch: Option<PathBuf>,
    /// Window size in pixels.
    pub size: (u32, u32),
    /// Present mode.
    pub present_mode: vk::PresentModeKHR,
    /// MSAA samples (1 or 4).
    pub samples: u32,
    /// First view and geometry.
    pub view: View,
    /// First geometry path.
    pub geometry: Geometry,
    /// Validation layer on.
    pub validation: bool,
    /// Exit after this many presented frames.
    pub exit_after_frames: Option<u64>,
    /// Write the last frame (without the panel) here at exit.
    pub screenshot: Option<PathBuf>,
    /// Testing: resize the window programmatically this many times (some to 0x0) first.
    pub resize_storm: u32,
    /// Start with the panel hidden.
    pub hide_panel: bool,
    /// Screenshots include the panel (for documentation).
    pub screenshot_with_panel: bool,
    /// Shading quality.
    pub quality: crate::core::options::Quality,
    /// Load RenderDoc before the instance, so that `c` and the panel's Capture button write
    /// a RenderDoc capture of the next frame (`vkcrystal-<time>.rdc`).
    pub renderdoc: bool,
    /// Testing: request a capture of this frame (1 = the first), as `c` would.
    pub capture_frame: Option<u64>,
    /// Measurement: after the first frame, drag the camera across the view for this long
    /// through the mouse's own handlers, release, and report the frames/s during the drag and
    /// the time from the release to the full-quality frame; then exit (with the
    /// `screenshot`, if any, of that frame).
    pub scripted_drag: Option<std::time::Duration>,
}

/// What a viewer run leaves to report.
#[derive(Debug, Clone, Default)]
pub struct ViewerSummary {
    /// Validation messages and leaked allocations ([`crate::vk::MessageCounts::total`]).
    pub messages: u32,
    /// vkcrystal's live GPU allocations and bytes once the first frame was presented.
    pub first_frame: (usize, u64),
    /// The same once the last frame was done (its captures freed): equal to the first where
    /// the window ends at its first size.
    pub last_frame: (usize, u64),
    /// vkcrystal's GPU memory after teardown: the peak, the count made, what was left.
    pub memory: crate::vk::MemoryReport,
}

/// An event loop's error as a user reads it: winit's OS errors start with the place in
/// winit's source that raised them ("os error at …/mod.rs:765: …"), left out here.
fn without_source_location(e: &winit::error::EventLoopError) -> String {
    let text = e.to_string();
    match text.find(".rs:") {
        Some(at) => match text[at..].find(": ") {
            Some(end) => text[at + end + 2..].trim_end_matches('.').to_string(),
            None => text,
        },
        None => text.trim_end_matches('.').to_string(),
    }
}

/// Runs the viewer until the window closes.
pub fn run(options: ViewerOptions) -> Result<ViewerSummary, Error> {
    let no_display = |why: String| {
        Error::Unsupported(format!(
            "cannot open a window: {why}. `vkcrystal view` needs a display (X11: set DISPLAY, \
             or run under Xvfb); `vkcrystal render` works without one"
        ))
    };
    if ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
        .iter()
        .all(|v| std::env::var_os(v).is_none_or(|s| s.is_empty()))
    {
        return Err(no_display(
            "no display (neither DISPLAY nor WAYLAND_DISPLAY is set)".to_string(),
        ));
    }
    let event_loop = EventLoop::new().map_err(|e| no_display(without_source_location(&e)))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    // Ctrl-C and SIGTERM end the viewer normally where the program routes them to
    // `crate::host::interrupt` (the `vkcrystal` command does).
    let stop = crate::host::interrupt::flag().clone();
    let mut app = App {
        options,
        state: None,
        error: None,
        stop,
        messages: None,
        memory: None,
        first_frame: (0, 0),
        last_frame: (0, 0),
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| Error::Unsupported(format!("event loop failed: {e}")))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    Ok(ViewerSummary {
        messages: app.messages.map(|m| m.total()).unwrap_or(0),
        first_frame: app.first_frame,
        last_frame: app.last_frame,
        memory: app.memory.map(|m| m.report()).unwrap_or_default(),
    })
}

struct FrameSlot {
    pool: CommandPool,
    image_available: Semaphore,
    fence: Fence,
    /// The fence is signalled or will be (false from its reset until its submission went
    /// through): a failed frame leaves nothing to wait for.
    fence_pending: bool,
    /// egui textures to free once this slot's fence has signalled.
    free_textures: Vec<egui::TextureId>,
    /// A screenshot copied in this slot's submission, saved once its fence has signalled.
    /// (readback, the window's size, its format, the part to keep, the file).
    capture: Option<(Buffer, vk::Extent2D, vk::Format, vk::Rect2D, PathBuf)>,
    /// Timestamps at the start and end of the slot's frame (where the queue has them).
    timer: Option<QueryPool>,
    /// What the slot's submitted frame was, read back with its timestamps once it is done.
    timed: Option<scale::FrameQuality>,
    /// When the slot's frame was submitted.
    submitted_at: Option<std::time::Instant>,
}

struct Targets {
    msaa: Option<Image>,
    depth: Image,
    /// Where a preview frame resolves before it is blitted over the view (the swapchain's
    /// format and size; None where the swapchain cannot be blitted into).
    preview: Option<Image>,
    /// The previews' depth, one sample per pixel (with `preview_renderer`).
    preview_depth: Option<Image>,
}

struct Viewer {
    window: Arc<Window>,
    device: Arc<Device>,
    // Drop order matters: GPU objects before the device they hold an Arc to.
    egui_renderer:
        Option<egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>>,
    renderer: CrystalRenderer,
    /// The previews' renderer: one sample per pixel (previews are blurred by their upscale
    /// anyway, and MSAA costs a software rasteriser a third of a small frame); None where the
    /// window itself has one sample.
    preview_renderer: Option<CrystalRenderer>,
    targets: Option<Targets>,
    swapchain: Option<Swapchain>,
    surface: Arc<Surface>,
    slots: Vec<FrameSlot>,
    slot: usize,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    // Properties and interaction.
    params: CrystalParams,
    preset_params: CrystalParams,
    preset: String,
    view: View,
    geometry: Geometry,
    present_mode: vk::PresentModeKHR,
    panel_visible: bool,
    /// The panel's width in pixels at the last frame (the 3D view goes beside it).
    panel_px: u32,
    message: Option<(bool, String)>,
    save_path: String,
    drag: Option<(f64, f64)>,
    cursor: (f64, f64),
    shift: bool,
    left_down: bool,
    right_down: bool,
    // Lifecycle.
    recreate: bool,
    size: (u32, u32),
    frames: u64,
    exit_after: Option<u64>,
    exit_screenshot: Option<PathBuf>,
    exit_requested: bool,
    exit_now: bool,
    screenshot_next: Option<PathBuf>,
    /// RenderDoc, where the viewer was asked to load it.
    renderdoc: Option<crate::vk::RenderDoc>,
    /// Where the next frame's RenderDoc capture goes.
    capture_next: Option<PathBuf>,
    /// The render scale while the user interacts.
    render_scale: scale::RenderScale,
    /// What the previews' pipelines were last made for at rest.
    previews_prepared: Option<(CrystalParams, View, Geometry)>,
    /// Testing and measurement: a scripted drag and what it measured.
    script: Option<input::ScriptedDrag>,
    /// Testing: the frame to capture without a key.
    capture_frame: Option<u64>,
    storm_left: u32,
    storm_step: u32,
    requested_size: (u32, u32),
    watch: Option<(PathBuf, notify::RecommendedWatcher, mpsc::Receiver<()>)>,
    frame_times: std::collections::VecDeque<f64>,
    last_frame: Instant,
    pending_textures: Vec<(egui::TextureId, egui::epaint::ImageDelta)>,
    pending_free: Vec<egui::TextureId>,
    screenshot_with_panel: bool,
    recreations: u32,
    zero_size_skips: u32,
    /// The present mode in use (the one asked for, or FIFO where it is unsupported).
    presenting: vk::PresentModeKHR,
    first_frame_at: Option<Instant>,
    /// vkcrystal's live GPU allocations and bytes once the first frame was presented.
    memory_at_first_frame: (usize, u64),
    /// Something changed since the last frame (input, a property, a reload, a resize): draw.
    dirty: bool,
    /// When egui asked to be drawn again (an animation, a tooltip's delay).
    egui_repaint_at: Option<Instant>,
}

fn present_mode_name(m: vk::PresentModeKHR) -> &'static str {
    match m {
        vk::PresentModeKHR::MAILBOX => "mailbox",
        vk::PresentModeKHR::IMMEDIATE => "immediate",
        _ => "fifo",
    }
}

impl Viewer {
    fn new(event_loop: &ActiveEventLoop, o: &ViewerOptions) -> Result<Self, Error> {
        let attrs = Window::default_attributes()
            .with_title("vkcrystal")
            .with_inner_size(PhysicalSize::new(o.size.0, o.size.1));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| Error::Unsupported(format!("cannot create a window: {e}")))?,
        );
        let display = {
            use raw_window_handle::HasDisplayHandle;
            window
                .display_handle()
                .map_err(|e| Error::Unsupported(format!("no display handle: {e}")))?
                .as_raw()
        };
        // RenderDoc's layer is enabled by loading its library before the instance is made.
        let renderdoc = if o.renderdoc {
            Some(crate::vk::RenderDoc::load()?)
        } else {
            None
        };
        let instance = Instance::new(InstanceOptions {
            extra_validation: Vec::new(),
            validation: o.validation,
            print_messages: o.validation,
            extra_extensions: window_extensions(display)?,
        })?;
        let surface = Arc::new(Surface::new(&instance, window.clone())?);
        let device = Device::new(instance)?;
        if !surface.supported_by(&device)? {
            return Err(Error::Unsupported(
                "the chosen device's graphics queue cannot present to this window".into(),
            ));
        }
        let geometry = if o.geometry == Geometry::Tessellated && !device.info().tessellation {
            log::warn!("this device has no tessellation shaders; using the mesh path");
            Geometry::Mesh
        } else {
            o.geometry
        };
        let samples = match o.samples {
            1 => vk::SampleCountFlags::TYPE_1,
            _ => vk::SampleCountFlags::TYPE_4,
        };
        let size = window.inner_size();
        let swapchain = Swapchain::new(
            &device,
            &surface,
            vk::Extent2D {
                width: size.width.max(1),
                height: size.height.max(1),
            },
            o.present_mode,
            None,
        )?;
        log::info!(
            "swapchain {:?} {}x{}, present mode {}",
            swapchain.format(),
            swapchain.extent().width,
            swapchain.extent().height,
            present_mode_name(swapchain.present_mode())
        );
        let presenting = swapchain.present_mode();
        let format = TargetFormat::new(
            swapchain.format(),
            crate::host::target::DEPTH_FORMAT,
            samples,
        );
        let renderer = CrystalRenderer::on_device(
            &device,
            &RendererOptions {
                quality: o.quality,
                ..RendererOptions::new(format)
            },
            o.quality.shading(),
        )?;
        let preview_renderer = if samples == vk::SampleCountFlags::TYPE_1 {
            None
        } else {
            Some(CrystalRenderer::on_device(
                &device,
                &RendererOptions {
                    quality: o.quality,
                    ..RendererOptions::new(TargetFormat {
                        samples: vk::SampleCountFlags::TYPE_1,
                        ..format
                    })
                },
                o.quality.shading(),
            )?)
        };
        let mut slots = Vec::new();
        for i in 0..FRAMES_IN_FLIGHT {
            slots.push(FrameSlot {
                pool: CommandPool::new(&device, &format!("frame {i} commands"))?,
                image_available: Semaphore::new(&device, &format!("image available {i}"))?,
                fence: Fence::signaled(&device, &format!("frame {i} done"))?,
                fence_pending: true,
                free_textures: Vec::new(),
                capture: None,
                timer: if device.info().timestamp_valid_bits > 0 {
                    Some(QueryPool::timestamps(
                        &device,
                        &format!("frame {i} timestamps"),
                        2,
                    )?)
                } else {
                    None
                },
                timed: None,
                submitted_at: None,
            });
        }
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(device.info().max_image_dimension_2d as usize),
        );
        let egui_renderer = egui_ash_renderer::Renderer::with_default_allocator(
            device.instance().raw(),
            device.physical(),
            device.raw().clone(),
            egui_ash_renderer::RenderMode::DynamicRendering(egui_ash_renderer::DynamicRendering {
                color_attachment_format: swapchain.format(),
                depth_attachment_format: None,
                stencil_attachment_format: None,
            }),
            egui_ash_renderer::Options {
                in_flight_frames: FRAMES_IN_FLIGHT,
                enable_depth_test: false,
                enable_depth_write: false,
                srgb_framebuffer: true,
            },
        )
        .map_err(|e| Error::Unsupported(format!("egui renderer: {e}")))?;

        let watch = match &o.watch {
            Some(path) => Some(watch_file(path)?),
            None => None,
        };
        let mut viewer = Self {
            window,
            device,
            egui_renderer: Some(egui_renderer),
            renderer,
            preview_renderer,
            targets: None,
            swapchain: Some(swapchain),
            surface,
            slots,
            slot: 0,
            egui_ctx,
            egui_state,
            params: o.params.clone(),
            preset_params: o.params.clone(),
            preset: o.preset.clone(),
            view: o.view,
            geometry,
            present_mode: o.present_mode,
            panel_visible: !o.hide_panel,
            panel_px: 0,
            message: None,
            save_path: "my-crystal.toml".into(),
            drag: None,
            cursor: (0.0, 0.0),
            shift: false,
            left_down: false,
            right_down: false,
            recreate: false,
            size: (size.width, size.height),
            frames: 0,
            exit_after: o.exit_after_frames,
            exit_screenshot: o.screenshot.clone(),
            exit_requested: false,
            exit_now: false,
            screenshot_next: None,
            renderdoc,
            capture_next: None,
            capture_frame: o.capture_frame,
            render_scale: scale::RenderScale::default(),
            previews_prepared: None,
            script: o.scripted_drag.map(input::ScriptedDrag::new),
            storm_left: o.resize_storm,
            storm_step: 0,
            requested_size: o.size,
            watch,
            frame_times: Default::default(),
            last_frame: Instant::now(),
            pending_textures: Vec::new(),
            pending_free: Vec::new(),
            screenshot_with_panel: o.screenshot_with_panel,
            recreations: 0,
            zero_size_skips: 0,
            presenting,
            first_frame_at: None,
            memory_at_first_frame: (0, 0),
            dirty: true,
            egui_repaint_at: None,
        };
        viewer.make_targets()?;
        Ok(viewer)
    }

    fn make_targets(&mut self) -> Result<(), Error> {
        let extent = self.swapchain.as_ref().expect("swapchain").extent();
        let swapchain = self.swapchain.as_ref().expect("swapchain");
        let (msaa, depth) = crate::host::target::transient_attachments(
            &self.device,
            "window",
            extent,
            self.renderer.format(),
        )?;
        let preview_depth = match (&self.preview_renderer, swapchain.can_blit_into()) {
            (Some(r), true) => Some(
                crate::host::target::transient_attachments(
                    &self.device,
                    "preview",
                    extent,
                    r.format(),
                )?
                .1,
            ),
            _ => None,
        };
        let preview = if swapchain.can_blit_into() {
            Some(Image::new(
                &self.device,
                "preview (scaled frames)",
                crate::vk::ImageDesc {
                    extent,
                    format: swapchain.format(),
                    usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                        | vk::ImageUsageFlags::TRANSFER_SRC,
                    samples: vk::SampleCountFlags::TYPE_1,
                    aspect: vk::ImageAspectFlags::COLOR,
                },
            )?)
        } else {
            None
        };
        self.targets = Some(Targets {
            msaa,
            depth,
            preview,
            preview_depth,
        });
        Ok(())
    }

    fn recreate_swapchain(&mut self) -> Result<(), Error> {
        // The size of the last Resized event (0x0 while minimised).
        let size = PhysicalSize::new(self.size.0, self.size.1);
        if size.width == 0 || size.height == 0 {
            return Ok(()); // minimised: keep the old swapchain, draw nothing
        }
        self.wait_frames()?;
        self.targets = None;
        let old = self.swapchain.take();
        let new = Swapchain::new(
            &self.device,
            &self.surface,
            vk::Extent2D {
                width: size.width,
                height: size.height,
            },
            self.present_mode,
            old.as_ref(),
        )?;
        drop(old);
        self.swapchain = Some(new);
        self.make_targets()?;
        self.recreate = false;
        self.recreations += 1;
        Ok(())
    }

    /// Waits for every frame in flight (each wait bounded, see [`crate::vk::Device::wait_timeout`]),
    /// then for the device (quick by then; refused once a wait has run past its bound).
    pub(super) fn wait_frames(&self) -> Result<(), Error> {
        for slot in self.slots.iter().filter(|s| s.fence_pending) {
            slot.fence.wait()?;
        }
        self.device.wait_idle()?;
        Ok(())
    }

    fn max_tessellation(&self) -> u32 {
        self.renderer.max_level(self.geometry)
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let rate = match self.first_frame_at {
            Some(t) if self.frames > 1 => {
                (self.frames - 1) as f64 / t.elapsed().as_secs_f64().max(1e-9)
            }
            _ => 0.0,
        };
        eprintln!(
            "vkcrystal view: {} frames ({rate:.2} frames/s after the first, present mode {}, \
             panel {}), {} swapchain recreations, {} zero-size frames skipped{}",
            self.frames,
            present_mode_name(self.presenting),
            if self.panel_visible {
                "shown"
            } else {
                "hidden"
            },
            self.recreations,
            self.zero_size_skips,
            if self.renderdoc.is_some() {
                ", RenderDoc loaded"
            } else {
                ""
            }
        );
        let _ = self.wait_frames();
        // The egui renderer owns raw objects of our device: destroy them first.
        self.egui_renderer = None;
    }
}
