//! Input: window events, the orbit camera and the light under the mouse, keys, and the
//! programmatic resize storm of the tests.

use super::{timestamped_name, Viewer};
use crate::error::Error;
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

    pub(super) fn on_resize(&mut self, width: u32, height: u32) {
        self.size = (width, height);
        self.recreate = true;
    }

    pub(super) fn orbit(&mut self, dx: f32, dy: f32) {
        use crate::core::params::Value;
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
            crate::core::params::Value::List(n.to_array().iter().map(|&c| c as f64).collect());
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
        let busy = self.dirty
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
            self.egui_repaint_at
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
