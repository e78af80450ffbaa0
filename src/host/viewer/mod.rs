//! `vkcrystal view`: the second host of the core. A window (winit), a swapchain, two frames in
//! flight, an orbit camera, the property panel (egui), hot reload and screenshots.

pub mod panel;

use crate::core::options::{Geometry, RendererOptions, TargetFormat};
use crate::core::params::CrystalParams;
use crate::core::push::View;
use crate::core::renderer::{CrystalRenderer, Frame};
use crate::error::Error;
use crate::vk::{
    vk, window_extensions, Acquired, Attachment, Buffer, CommandPool, Device, Fence, Image,
    Instance, InstanceOptions, MemoryLocation, Semaphore, Surface, Swapchain,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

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
}

/// Runs the viewer until the window closes. Returns the validation message count.
pub fn run(options: ViewerOptions) -> Result<u32, Error> {
    let event_loop = EventLoop::new().map_err(|e| {
        Error::Unsupported(format!(
            "cannot open a window: {e}. `vkcrystal view` needs a display (X11: set DISPLAY, \
             or run under Xvfb); `vkcrystal render` works without one"
        ))
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second handler (a test harness running viewers in one process) is not an error.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let mut app = App {
        options,
        state: None,
        error: None,
        stop,
        messages: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| Error::Unsupported(format!("event loop failed: {e}")))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    Ok(app.messages.map(|m| m.total()).unwrap_or(0))
}

struct App {
    options: ViewerOptions,
    state: Option<Viewer>,
    error: Option<Error>,
    stop: Arc<AtomicBool>,
    messages: Option<Arc<crate::vk::MessageCounts>>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match Viewer::new(event_loop, &self.options) {
            Ok(v) => {
                self.messages = Some(v.device.instance().messages());
                self.state = Some(v);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(viewer) = self.state.as_mut() else {
            return;
        };
        if let Err(e) = viewer.window_event(&event) {
            self.error = Some(e);
            viewer.exit_now = true;
        }
        if viewer.exit_now {
            self.finish(event_loop);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(viewer) = self.state.as_mut() else {
            return;
        };
        if self.stop.load(Ordering::SeqCst) {
            viewer.request_exit();
        }
        viewer.poll_reload();
        viewer.step_resize_storm();
        if viewer.exit_now {
            self.finish(event_loop);
        } else {
            viewer.window.request_redraw();
        }
    }
}

impl App {
    fn finish(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(viewer) = self.state.take() {
            let _ = viewer.device.wait_idle();
            drop(viewer);
        }
        event_loop.exit();
    }
}

struct FrameSlot {
    pool: CommandPool,
    image_available: Semaphore,
    fence: Fence,
    /// egui textures to free once this slot's fence has signalled.
    free_textures: Vec<egui::TextureId>,
    /// A screenshot copied in this slot's submission, saved once its fence has signalled.
    capture: Option<(Buffer, vk::Extent2D, vk::Format, PathBuf)>,
}

struct Targets {
    msaa: Option<Image>,
    depth: Image,
}

struct Viewer {
    window: Arc<Window>,
    device: Arc<Device>,
    // Drop order matters: GPU objects before the device they hold an Arc to.
    egui_renderer:
        Option<egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>>,
    renderer: CrystalRenderer,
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
    first_frame_at: Option<Instant>,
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
        let instance = Instance::new(InstanceOptions {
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
        let format = TargetFormat::new(
            swapchain.format(),
            crate::host::headless::DEPTH_FORMAT,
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
        let mut slots = Vec::new();
        for i in 0..FRAMES_IN_FLIGHT {
            slots.push(FrameSlot {
                pool: CommandPool::new(&device, &format!("frame {i} commands"))?,
                image_available: Semaphore::new(&device, &format!("image available {i}"))?,
                fence: Fence::signaled(&device, &format!("frame {i} done"))?,
                free_textures: Vec::new(),
                capture: None,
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
            first_frame_at: None,
        };
        viewer.make_targets()?;
        Ok(viewer)
    }

    fn make_targets(&mut self) -> Result<(), Error> {
        let extent = self.swapchain.as_ref().expect("swapchain").extent();
        let (msaa, depth) = crate::host::target::transient_attachments(
            &self.device,
            "window",
            extent,
            self.renderer.format(),
        )?;
        self.targets = Some(Targets { msaa, depth });
        Ok(())
    }

    fn recreate_swapchain(&mut self) -> Result<(), Error> {
        // The size of the last Resized event (0x0 while minimised).
        let size = PhysicalSize::new(self.size.0, self.size.1);
        if size.width == 0 || size.height == 0 {
            return Ok(()); // minimised: keep the old swapchain, draw nothing
        }
        self.device.wait_idle()?;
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

    fn request_exit(&mut self) {
        if self.exit_requested {
            return;
        }
        self.exit_requested = true;
        match self.exit_screenshot.take() {
            // One more frame carries the screenshot; exit once it is saved.
            Some(path) => self.screenshot_next = Some(path),
            None => self.exit_now = true,
        }
    }

    fn window_event(&mut self, event: &WindowEvent) -> Result<(), Error> {
        let egui_response = self.egui_state.on_window_event(&self.window, event);
        let egui_wants_pointer = self.panel_visible && self.egui_ctx.egui_wants_pointer_input();
        match event {
            WindowEvent::CloseRequested => self.request_exit(),
            WindowEvent::Resized(size) => self.on_resize(size.width, size.height),
            WindowEvent::RedrawRequested => self.draw()?,
            WindowEvent::ModifiersChanged(m) => self.shift = m.state().shift_key(),
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !egui_response.consumed =>
            {
                match &event.logical_key {
                    Key::Named(NamedKey::Escape) => self.request_exit(),
                    Key::Named(NamedKey::F1) => self.panel_visible = !self.panel_visible,
                    Key::Named(NamedKey::F12) => self.screenshot_next = Some(timestamped_name()),
                    Key::Character(c) => match c.as_str() {
                        "h" => self.panel_visible = !self.panel_visible,
                        "r" => self.reset_camera(),
                        "p" => self.screenshot_next = Some(timestamped_name()),
                        _ => {}
                    },
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = *state == ElementState::Pressed;
                match button {
                    MouseButton::Left => self.left_down = pressed && !egui_wants_pointer,
                    MouseButton::Right => self.right_down = pressed && !egui_wants_pointer,
                    _ => {}
                }
                self.drag = (self.left_down || self.right_down).then_some(self.cursor);
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((x0, y0)) = self.drag {
                    let (dx, dy) = (position.x - x0, position.y - y0);
                    self.drag = Some(self.cursor);
                    if self.right_down || self.shift {
                        self.rotate_light(dx as f32, dy as f32);
                    } else {
                        self.orbit(dx as f32, dy as f32);
                    }
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !egui_wants_pointer => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                let d =
                    (self.params.camera_distance as f64 * 1.1f64.powf(-steps)).clamp(1.05, 1000.0);
                let _ = self
                    .params
                    .apply("camera_distance", &crate::core::params::Value::Number(d));
            }
            _ => {}
        }
        Ok(())
    }

    fn on_resize(&mut self, width: u32, height: u32) {
        self.size = (width, height);
        self.recreate = true;
    }

    fn orbit(&mut self, dx: f32, dy: f32) {
        use crate::core::params::Value;
        let yaw = (self.params.camera_yaw - dx * 0.4 + 540.0).rem_euclid(360.0) - 180.0;
        let pitch = (self.params.camera_pitch + dy * 0.4).clamp(-89.0, 89.0);
        let _ = self.params.apply("camera_yaw", &Value::Number(yaw as f64));
        let _ = self
            .params
            .apply("camera_pitch", &Value::Number(pitch as f64));
    }

    fn rotate_light(&mut self, dx: f32, dy: f32) {
        let d = glam::Vec3::from(self.params.light_direction).normalize();
        let yaw = glam::Quat::from_rotation_y((dx * 0.5).to_radians());
        let right = glam::Vec3::Y.cross(d).normalize_or(glam::Vec3::X);
        let pitch = glam::Quat::from_axis_angle(right, (-dy * 0.5).to_radians());
        let n = (pitch * yaw * d).normalize();
        let value =
            crate::core::params::Value::List(n.to_array().iter().map(|&c| c as f64).collect());
        let _ = self.params.apply("light_direction", &value);
    }

    fn reset_camera(&mut self) {
        self.params.camera_distance = self.preset_params.camera_distance;
        self.params.camera_yaw = self.preset_params.camera_yaw;
        self.params.camera_pitch = self.preset_params.camera_pitch;
        self.params.fov = self.preset_params.fov;
    }

    fn poll_reload(&mut self) {
        let Some((path, _, rx)) = &self.watch else {
            return;
        };
        let mut changed = false;
        while rx.try_recv().is_ok() {
            changed = true;
        }
        if !changed {
            return;
        }
        let path = path.clone();
        match crate::core::presets::load_preset_file(&path, &CrystalParams::default()) {
            Ok(preset) => {
                eprintln!("vkcrystal view: reloaded {}", path.display());
                self.params = preset.params.clone();
                self.preset_params = preset.params;
                self.message = Some((false, format!("reloaded {}", path.display())));
            }
            Err(e) => {
                eprintln!("vkcrystal view: {e} (keeping the last good properties)");
                self.message = Some((true, e.to_string()));
            }
        }
    }

    fn step_resize_storm(&mut self) {
        if self.storm_left == 0 || self.frames == 0 {
            return;
        }
        self.storm_left -= 1;
        self.storm_step += 1;
        const SIZES: [(u32, u32); 7] = [
            (320, 240),
            (0, 0),
            (641, 359),
            (200, 520),
            (0, 0),
            (97, 61),
            (800, 600),
        ];
        let (w, h) = if self.storm_left == 0 {
            self.requested_size
        } else {
            SIZES[self.storm_step as usize % SIZES.len()]
        };
        if w == 0 || h == 0 {
            // What a minimise delivers: a zero-sized window, nothing may be drawn.
            self.on_resize(0, 0);
        } else {
            if self.size == (0, 0) {
                // What restoring delivers: the window's size again.
                let restored = self.window.inner_size();
                self.on_resize(restored.width, restored.height);
            }
            let _ = self.window.request_inner_size(PhysicalSize::new(w, h));
        }
        if self.storm_left == 0 {
            eprintln!("vkcrystal view: resize storm done");
        }
    }

    fn max_tessellation(&self) -> u32 {
        self.renderer.max_level(self.geometry)
    }

    fn run_panel(&mut self) -> egui::FullOutput {
        let input = self.egui_state.take_egui_input(&self.window);
        let mut params = self.params.clone();
        let mut view = self.view;
        let mut geometry = self.geometry;
        let mut preset_choice: Option<String> = None;
        let mut reset = false;
        let mut save = false;
        let mut screenshot = false;
        let mut refused = None;
        let visible = self.panel_visible;
        let max_tess = self.max_tessellation();
        let tess_supported = self.device.info().tessellation;
        let fps_line = self.fps_line();
        let message = self.message.clone();
        let mut save_path = self.save_path.clone();
        let preset_name = self.preset.clone();
        let output = self.egui_ctx.run_ui(input, |ui| {
            if !visible {
                return;
            }
            egui::Panel::left("properties")
                .resizable(true)
                .default_size(320.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        ui.heading("vkcrystal");
                        ui.label(&fps_line);
                        ui.separator();
                        egui::ComboBox::from_label("preset")
                            .selected_text(&preset_name)
                            .show_ui(ui, |ui| {
                                for (name, _) in crate::core::presets::BUILTIN {
                                    if ui.selectable_label(preset_name == *name, *name).clicked() {
                                        preset_choice = Some(name.to_string());
                                    }
                                }
                            });
                        ui.horizontal(|ui| {
                            reset = ui.button("Reset to preset").clicked();
                            screenshot = ui.button("Screenshot").clicked();
                        });
                        ui.horizontal(|ui| {
                            ui.text_edit_singleline(&mut save_path);
                            save = ui.button("Save preset").clicked();
                        });
                        egui::ComboBox::from_label("view")
                            .selected_text(view.name())
                            .show_ui(ui, |ui| {
                                for v in View::ALL {
                                    ui.selectable_value(&mut view, v, v.name());
                                }
                            });
                        egui::ComboBox::from_label("geometry")
                            .selected_text(geometry.name())
                            .show_ui(ui, |ui| {
                                if tess_supported {
                                    ui.selectable_value(
                                        &mut geometry,
                                        Geometry::Tessellated,
                                        "tessellated",
                                    );
                                }
                                ui.selectable_value(&mut geometry, Geometry::Mesh, "mesh");
                            });
                        ui.separator();
                        refused = panel::property_widgets(ui, &mut params, max_tess);
                        if let Some((is_error, text)) = &message {
                            ui.separator();
                            let color = if *is_error {
                                egui::Color32::from_rgb(255, 110, 110)
                            } else {
                                egui::Color32::from_rgb(150, 220, 150)
                            };
                            ui.colored_label(color, text);
                        }
                        ui.separator();
                        ui.label(
                            "drag: orbit · shift/right drag: light · scroll: zoom\n\
                         r: reset camera · h/F1: panel · p/F12: screenshot · Esc: quit",
                        );
                    });
                });
        });
        self.save_path = save_path;
        self.params = params;
        self.view = view;
        self.geometry = geometry;
        if let Some(e) = refused {
            self.message = Some((true, e));
        }
        if let Some(name) = preset_choice {
            if let Some(p) = crate::core::presets::builtin(&name) {
                self.params = p.params.clone();
                self.preset_params = p.params;
                self.preset = name;
            }
        }
        if reset {
            self.params = self.preset_params.clone();
        }
        if save {
            let text = self.params.to_toml("saved from vkcrystal view");
            self.message = Some(match std::fs::write(&self.save_path, text) {
                Ok(()) => (false, format!("saved {}", self.save_path)),
                Err(e) => (true, format!("{}: {e}", self.save_path)),
            });
        }
        if screenshot {
            self.screenshot_next = Some(timestamped_name());
        }
        output
    }

    fn fps_line(&self) -> String {
        if self.frame_times.is_empty() {
            return "frame time: -".into();
        }
        let mean = self.frame_times.iter().sum::<f64>() / self.frame_times.len() as f64;
        format!(
            "frame time {:.1} ms · {:.1} frames/s",
            mean * 1e3,
            1.0 / mean
        )
    }

    fn draw(&mut self) -> Result<(), Error> {
        if self.recreate {
            self.recreate_swapchain()?;
        }
        if self.size.0 == 0 || self.size.1 == 0 {
            self.zero_size_skips += 1;
            return Ok(()); // minimised
        }
        let mut egui_output = self.run_panel();
        self.egui_state
            .handle_platform_output(&self.window, egui_output.platform_output.clone());
        // Texture changes wait here until a frame is actually recorded.
        for (id, deltas) in egui_output.textures_delta.set.drain() {
            self.pending_textures
                .extend(deltas.into_iter().map(|d| (id, d)));
        }
        self.pending_free
            .extend(egui_output.textures_delta.free.drain());
        egui_output.textures_delta.clear();

        let slot_index = self.slot;
        self.slots[slot_index].fence.wait()?;
        self.finish_slot(slot_index)?;

        let swapchain = self.swapchain.as_ref().expect("swapchain");
        let (index, suboptimal) =
            match swapchain.acquire(&self.slots[slot_index].image_available)? {
                Acquired::Image { index, suboptimal } => (index, suboptimal),
                Acquired::OutOfDate => {
                    self.recreate = true;
                    return Ok(());
                }
            };
        self.slots[slot_index].fence.reset()?;
        let extent = swapchain.extent();
        let image = swapchain.images()[index as usize];
        let view_handle = swapchain.views()[index as usize];

        // egui textures and meshes.
        let primitives = self
            .egui_ctx
            .tessellate(egui_output.shapes, egui_output.pixels_per_point);
        let egui_renderer = self.egui_renderer.as_mut().expect("egui renderer");
        let (queue, _) = self.device.queue();
        for (id, delta) in self.pending_textures.drain(..) {
            egui_renderer
                .set_texture(queue, self.slots[slot_index].pool.raw_pool(), id, &delta)
                .map_err(|e| Error::Unsupported(format!("egui texture upload: {e}")))?;
        }

        let frame = Frame {
            view: self.view,
            geometry: self.geometry,
            ..Frame::new(&self.params, extent)
        };
        if let Err(e) = self.renderer.prepare(&frame) {
            // A value the device cannot take (e.g. a tessellation level): say so, keep going.
            self.message = Some((true, e.to_string()));
            self.params.tessellation = self.params.tessellation.min(self.max_tessellation());
            return Ok(());
        }
        let capture_path = self.screenshot_next.take();
        let capture = match &capture_path {
            Some(_) if swapchain.can_copy() => Some(Buffer::new(
                &self.device,
                "screenshot readback",
                extent.width as u64 * extent.height as u64 * 4,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?),
            Some(_) => {
                self.message = Some((true, "this swapchain cannot be copied from".into()));
                None
            }
            None => None,
        };

        let targets = self.targets.as_ref().expect("targets");
        let slot = &mut self.slots[slot_index];
        let recorded = {
            use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
            let mut rec = slot.pool.begin()?;
            let color_stage = (
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
            );
            rec.raw_image_barrier(
                image,
                vk::ImageAspectFlags::COLOR,
                L::UNDEFINED,
                L::COLOR_ATTACHMENT_OPTIMAL,
                (S::COLOR_ATTACHMENT_OUTPUT, A::NONE),
                color_stage,
            );
            let [r, g, b] = self.params.background_bottom.to_linear();
            rec.begin_label("crystal");
            crate::host::target::begin_crystal_rendering(
                &mut rec,
                extent,
                targets.msaa.as_ref(),
                view_handle,
                &targets.depth,
                [r, g, b, 1.0],
            );
            let recorded = self.renderer.record(&mut rec, &frame);
            rec.end_rendering();
            rec.end_label();

            let copy = |rec: &mut crate::vk::Recorder<'_>, buffer: &Buffer| {
                rec.raw_image_barrier(
                    image,
                    vk::ImageAspectFlags::COLOR,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    L::TRANSFER_SRC_OPTIMAL,
                    (S::COLOR_ATTACHMENT_OUTPUT, A::COLOR_ATTACHMENT_WRITE),
                    (S::COPY, A::TRANSFER_READ),
                );
                rec.copy_raw_image_to_buffer(image, extent, buffer);
                rec.buffer_to_host_barrier(buffer);
                rec.raw_image_barrier(
                    image,
                    vk::ImageAspectFlags::COLOR,
                    L::TRANSFER_SRC_OPTIMAL,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    (S::COPY, A::TRANSFER_READ),
                    color_stage,
                );
            };
            if let Some(buffer) = capture.as_ref().filter(|_| !self.screenshot_with_panel) {
                copy(&mut rec, buffer); // the frame without the panel
            }

            rec.begin_label("panel");
            rec.begin_rendering(
                extent,
                Attachment {
                    view: view_handle,
                    resolve: None,
                    clear: None,
                },
                None,
            );
            rec.set_viewport_scissor(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            });
            let egui_result = egui_renderer.cmd_draw(
                rec.raw(),
                extent,
                egui_output.pixels_per_point,
                &primitives,
            );
            rec.end_rendering();
            rec.end_label();
            if let Some(buffer) = capture.as_ref().filter(|_| self.screenshot_with_panel) {
                copy(&mut rec, buffer);
            }
            rec.raw_image_barrier(
                image,
                vk::ImageAspectFlags::COLOR,
                L::COLOR_ATTACHMENT_OPTIMAL,
                L::PRESENT_SRC_KHR,
                color_stage,
                (S::NONE, A::NONE),
            );
            recorded.and(egui_result.map_err(|e| Error::Unsupported(format!("egui draw: {e}"))))
        };
        slot.pool.submit(
            Some(&slot.image_available),
            Some(swapchain.render_finished(index)),
            &slot.fence,
        )?;
        slot.free_textures = std::mem::take(&mut self.pending_free);
        if let (Some(buffer), Some(path)) = (capture, capture_path) {
            slot.capture = Some((buffer, extent, swapchain.format(), path));
        }
        let stale = swapchain.present(index)?;
        if stale || suboptimal {
            self.recreate = true;
        }
        recorded?;

        self.slot = (self.slot + 1) % FRAMES_IN_FLIGHT;
        self.frames += 1;
        let now = Instant::now();
        self.frame_times
            .push_back((now - self.last_frame).as_secs_f64());
        self.last_frame = now;
        if self.frame_times.len() > 60 {
            self.frame_times.pop_front();
        }
        if self.frames == 1 {
            eprintln!("vkcrystal view: first frame");
            self.first_frame_at = Some(now);
        }
        if self.exit_after.is_some_and(|n| self.frames >= n) {
            self.request_exit();
        }
        if self.exit_requested && self.screenshot_next.is_none() {
            // The exit screenshot (if any) was submitted this frame: wait and save it.
            self.device.wait_idle()?;
            for i in 0..FRAMES_IN_FLIGHT {
                self.finish_slot(i)?;
            }
            self.exit_now = true;
        }
        Ok(())
    }

    /// After slot `i`'s fence has signalled: free its egui textures, save its screenshot.
    fn finish_slot(&mut self, i: usize) -> Result<(), Error> {
        let slot = &mut self.slots[i];
        if !slot.free_textures.is_empty() {
            let ids = std::mem::take(&mut slot.free_textures);
            if let Some(r) = self.egui_renderer.as_mut() {
                for id in ids {
                    r.free_texture(id)
                        .map_err(|e| Error::Unsupported(format!("egui: {e}")))?;
                }
            }
        }
        if let Some((buffer, extent, format, path)) = slot.capture.take() {
            let mut pixels = buffer.mapped().to_vec();
            if format == vk::Format::B8G8R8A8_SRGB {
                for px in pixels.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            for px in pixels.chunks_exact_mut(4) {
                px[3] = 255;
            }
            let image = image::RgbaImage::from_raw(extent.width, extent.height, pixels)
                .expect("screenshot size");
            match image.save(&path) {
                Ok(()) => {
                    eprintln!("vkcrystal view: screenshot {}", path.display());
                    self.message = Some((false, format!("screenshot {}", path.display())));
                }
                Err(e) => {
                    eprintln!("vkcrystal view: {}: {e}", path.display());
                    self.message = Some((true, format!("{}: {e}", path.display())));
                }
            }
        }
        Ok(())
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
            "vkcrystal view: {} frames ({rate:.2} frames/s after the first), {} swapchain \
             recreations, {} zero-size frames skipped",
            self.frames, self.recreations, self.zero_size_skips
        );
        let _ = self.device.wait_idle();
        // The egui renderer owns raw objects of our device: destroy them first.
        self.egui_renderer = None;
    }
}

fn watch_file(
    path: &Path,
) -> Result<(PathBuf, notify::RecommendedWatcher, mpsc::Receiver<()>), Error> {
    use notify::Watcher;
    let path = std::fs::canonicalize(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new("/")).to_path_buf();
    let (tx, rx) = mpsc::channel();
    let target = path.clone();
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(event) = event {
            let relevant = matches!(
                event.kind,
                notify::EventKind::Create(_) | notify::EventKind::Modify(_)
            ) && event.paths.iter().any(|p| p == &target);
            if relevant {
                let _ = tx.send(());
            }
        }
    })
    .map_err(|e| Error::Unsupported(format!("file watcher: {e}")))?;
    // Watch the folder: editors often replace the file rather than write it in place.
    watcher
        .watch(&dir, notify::RecursiveMode::NonRecursive)
        .map_err(|e| Error::Unsupported(format!("watching {}: {e}", dir.display())))?;
    Ok((path, watcher, rx))
}

/// `vkcrystal-YYYYMMDD-HHMMSS.png` in UTC.
fn timestamped_name() -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    PathBuf::from(format!(
        "vkcrystal-{year:04}{month:02}{day:02}-{:02}{:02}{:02}.png",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    ))
}
