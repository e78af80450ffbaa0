//! Input: window events, the orbit camera and the light under the mouse, keys, and the
//! programmatic resize storm of the tests.

use super::{timestamped_name, Viewer};
use crate::error::Error;
use std::time::{Duration, Instant};
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::keyboard::{Key, NamedKey};

impl Viewer {
    pub(super) fn request_exit(&mut self) {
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

    /// A RenderDoc capture of the next frame, where RenderDoc was loaded.
    pub(super) fn request_capture(&mut self) {
        if self.renderdoc.is_some() {
            self.capture_next = Some(timestamped_name().with_extension("rdc"));
        } else {
            self.message = Some((
                true,
                "start the viewer with --renderdoc to capture frames".into(),
            ));
        }
    }

    pub(super) fn window_event(&mut self, event: &WindowEvent) -> Result<(), Error> {
        let egui_response = self.egui_state.on_window_event(&self.window, event);
        let egui_wants_pointer = self.panel_visible && self.egui_ctx.egui_wants_pointer_input();
        // Any event but the redraw itself may change the picture (input, a resize, the window
        // shown again): the next frame is drawn. An idle window gets none, and rests.
        if !matches!(event, WindowEvent::RedrawRequested) {
            self.dirty = true;
        }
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
                        "c" => self.request_capture(),
                        _ => {}
                    },
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                self.mouse_button(*button, *state == ElementState::Pressed, egui_wants_pointer);
            }
            WindowEvent::CursorMoved { position, .. } => self.cursor_moved(position.x, position.y),
            WindowEvent::MouseWheel { delta, .. } if !egui_wants_pointer => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                let d =
                    (self.params.camera_distance as f64 * 1.1f64.powf(-steps)).clamp(1.05, 1000.0);
                let _ = self.params.apply(
                    "camera_distance",
                    &crate::core::properties::Value::Number(d),
                );
                self.render_scale.input(Instant::now());
            }
            _ => {}
        }
        Ok(())
    }

    /// A mouse button went down or up (on the 3D view unless egui wants the pointer).
    pub(super) fn mouse_button(&mut self, button: MouseButton, pressed: bool, over_panel: bool) {
        match button {
            MouseButton::Left => self.left_down = pressed && !over_panel,
            MouseButton::Right => self.right_down = pressed && !over_panel,
            _ => {}
        }
        self.drag = (self.left_down || self.right_down).then_some(self.cursor);
        self.render_scale
            .set_held(self.left_down || self.right_down);
    }

    /// The pointer moved to (x, y): a drag orbits the camera (or turns the light).
    pub(super) fn cursor_moved(&mut self, x: f64, y: f64) {
        self.cursor = (x, y);
        if let Some((x0, y0)) = self.drag {
            let (dx, dy) = (x - x0, y - y0);
            self.drag = Some(self.cursor);
            if self.right_down || self.shift {
                self.rotate_light(dx as f32, dy as f32);
            } else {
                self.orbit(dx as f32, dy as f32);
            }
            self.render_scale.input(Instant::now());
        }
    }

    /// Drives the scripted drag (see [`super::ViewerOptions::scripted_drag`]): one step per
    /// frame through the mouse's own handlers.
    pub(super) fn step_script(&mut self) {
        let Some(script) = self.script.as_mut() else {
            return;
        };
        if self.frames == 0 || script.done {
            return;
        }
        let now = Instant::now();
        match script.phase {
            // As a user would, the drag starts after a moment at rest.
            ScriptPhase::Waiting
                if self
                    .first_frame_at
                    .is_none_or(|t| now.duration_since(t) < SCRIPT_REST) => {}
            ScriptPhase::Waiting => {
                script.phase = ScriptPhase::Dragging {
                    since: now,
                    frames_at_start: self.frames,
                };
                let (w, h) = self.size;
                self.cursor_moved(w as f64 / 2.0, h as f64 / 2.0);
                self.mouse_button(MouseButton::Left, true, false);
            }
            ScriptPhase::Dragging {
                since,
                frames_at_start,
            } => {
                if now.duration_since(since) >= script.length {
                    let frames = self.frames - frames_at_start;
                    let seconds = now.duration_since(since).as_secs_f64();
                    script.drag = (frames, seconds);
                    script.phase = ScriptPhase::Released { at: now };
                    self.mouse_button(MouseButton::Left, false, false);
                    return;
                }
                // One motion step a frame, back and forth across the window.
                let (x, y) = self.cursor;
                let step = if (now.duration_since(since).as_secs_f64() * 0.5).fract() < 0.5 {
                    6.0
                } else {
                    -6.0
                };
                self.cursor_moved(x + step, y + step * 0.25);
            }
            ScriptPhase::Released { .. } => {}
        }
    }

    pub(super) fn on_resize(&mut self, width: u32, height: u32) {
        self.size = (width, height);
        self.recreate = true;
    }

    pub(super) fn orbit(&mut self, dx: f32, dy: f32) {
        use crate::core::properties::Value;
        let yaw = (self.params.camera_yaw - dx * 0.4 + 540.0).rem_euclid(360.0) - 180.0;
        let pitch = (self.params.camera_pitch + dy * 0.4).clamp(-89.0, 89.0);
        let _ = self.params.apply("camera_yaw", &Value::Number(yaw as f64));
        let _ = self
            .params
            .apply("camera_pitch", &Value::Number(pitch as f64));
    }

    pub(super) fn rotate_light(&mut self, dx: f32, dy: f32) {
        let d = glam::Vec3::from(self.params.light_direction).normalize();
        let yaw = glam::Quat::from_rotation_y((dx * 0.5).to_radians());
        let right = glam::Vec3::Y.cross(d).normalize_or(glam::Vec3::X);
        let pitch = glam::Quat::from_axis_angle(right, (-dy * 0.5).to_radians());
        let n = (pitch * yaw * d).normalize();
        let value =
            crate::core::properties::Value::List(n.to_array().iter().map(|&c| c as f64).collect());
        let _ = self.params.apply("light_direction", &value);
    }

    pub(super) fn reset_camera(&mut self) {
        self.params.camera_distance = self.preset_params.camera_distance;
        self.params.camera_yaw = self.preset_params.camera_yaw;
        self.params.camera_pitch = self.preset_params.camera_pitch;
        self.params.fov = self.preset_params.fov;
    }

    /// When the next frame is due: now where something changed or is under way (input, a
    /// property, a reload, a resize, the resize storm, a screenshot or the exit in progress,
    /// a scripted run with `--exit-after-frames`, which draws continuously), else when egui
    /// asked for one, or never (None): at rest.
    pub(super) fn next_frame_at(&self, now: std::time::Instant) -> Option<std::time::Instant> {
        let script_busy = self
            .script
            .as_ref()
            .is_some_and(|s| !s.done && !matches!(s.phase, ScriptPhase::Waiting));
        let script_start = self
            .script
            .as_ref()
            .filter(|s| matches!(s.phase, ScriptPhase::Waiting))
            .and(self.first_frame_at)
            .map(|t| t + SCRIPT_REST);
        let busy = self.dirty
            || script_busy
            || self.frames == 0
            || self.recreate
            || self.exit_after.is_some()
            || self.exit_requested
            || self.screenshot_next.is_some()
            || self.storm_left > 0
            || self.slots.iter().any(|s| s.capture.is_some());
        if busy {
            Some(now)
        } else {
            // After a preview, the full-quality frame once the interaction has settled.
            [
                self.render_scale.refine_at(now),
                self.egui_repaint_at,
                script_start,
            ]
            .into_iter()
            .flatten()
            .min()
        }
    }

    pub(super) fn step_resize_storm(&mut self) {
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
}

/// How long a scripted drag waits at rest after the first frame before it starts.
const SCRIPT_REST: Duration = Duration::from_millis(500);

/// Where a scripted drag is.
#[derive(Debug, Clone, Copy)]
pub(super) enum ScriptPhase {
    Waiting,
    Dragging {
        since: Instant,
        frames_at_start: u64,
    },
    Released {
        at: Instant,
    },
}

/// A scripted drag (measurement and tests) and what it measured.
#[derive(Debug)]
pub(super) struct ScriptedDrag {
    pub(super) length: Duration,
    pub(super) phase: ScriptPhase,
    /// Frames drawn during the drag and its length in seconds.
    pub(super) drag: (u64, f64),
    /// The scale of each frame drawn during the drag (1 for full-quality ones).
    pub(super) scales: Vec<f32>,
    /// Finished (its report printed).
    pub(super) done: bool,
}

impl ScriptedDrag {
    pub(super) fn new(length: Duration) -> Self {
        Self {
            length,
            phase: ScriptPhase::Waiting,
            drag: (0, 0.0),
            scales: Vec::new(),
            done: false,
        }
    }
}
