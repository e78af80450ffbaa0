//! The in-window panel (egui) around the widgets of [`super::panel`], and the status line.

use super::{panel, timestamped_name, Viewer};
use crate::core::options::Geometry;
use crate::core::push::View;

impl Viewer {
    pub(super) fn run_panel(&mut self) -> egui::FullOutput {
        let input = self.egui_state.take_egui_input(&self.window);
        let mut params = self.params.clone();
        let mut view = self.view;
        let mut geometry = self.geometry;
        let mut preset_choice: Option<String> = None;
        let mut reset = false;
        let mut save = false;
        let mut screenshot = false;
        let mut capture = false;
        let can_capture = self.renderdoc.is_some();
        let mut refused = None;
        let visible = self.panel_visible;
        let max_tess = self.max_tessellation();
        let tess_supported = self.device.info().tessellation;
        let fps_line = format!("{}\n{}", self.fps_line(), self.render_scale.describe());
        let message = self.message.clone();
        let mut save_path = self.save_path.clone();
        let preset_name = self.preset.clone();
        let mut panel_points = 0.0f32;
        let output = self.egui_ctx.run_ui(input, |ui| {
            if !visible {
                return;
            }
            let shown = egui::Panel::left("properties")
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
                            capture = ui
                                .add_enabled(can_capture, egui::Button::new("Capture frame"))
                                .on_hover_text("a RenderDoc capture of the next frame (c)")
                                .on_disabled_hover_text(
                                    "start the viewer with --renderdoc to capture frames",
                                )
                                .clicked();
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
                         r: reset camera · h/F1: panel · p/F12: screenshot\n\
                         c: RenderDoc capture (--renderdoc) · Esc: quit",
                        );
                    });
                });
            panel_points = shown.response.rect.width();
        });
        self.save_path = save_path;
        // A widget held under the pointer (a slider being dragged) is an interaction; each
        // new value it gives is an input.
        let using_pointer = visible && self.egui_ctx.egui_is_using_pointer();
        // Held: no full-quality frame while a slider is held still.
        self.render_scale
            .set_held(self.left_down || self.right_down || using_pointer);
        if using_pointer && params != self.params {
            self.render_scale.input(std::time::Instant::now());
        }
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
            let path = std::path::Path::new(&self.save_path);
            self.message = Some(
                match crate::host::output::write_bytes_atomic(path, text.as_bytes()) {
                    Ok(()) => (false, format!("saved {}", self.save_path)),
                    Err(e) => (true, format!("{}: {e}", self.save_path)),
                },
            );
        }
        if screenshot {
            self.screenshot_next = Some(timestamped_name());
        }
        if capture {
            self.request_capture();
        }
        self.panel_px = (panel_points * output.pixels_per_point).round().max(0.0) as u32;
        output
    }

    /// Where the 3D view goes in a window of `extent`: beside the panel (the crystal centred
    /// there), or the whole window with the panel hidden, or where the panel would leave the
    /// view less than a third of the window (the panel then floats over it).
    pub(super) fn view_area(&self, extent: ash::vk::Extent2D) -> ash::vk::Rect2D {
        let panel = if self.panel_visible { self.panel_px } else { 0 };
        let left = if panel > 0 && extent.width.saturating_sub(panel) >= extent.width / 3 {
            panel
        } else {
            0
        };
        ash::vk::Rect2D {
            offset: ash::vk::Offset2D {
                x: left as i32,
                y: 0,
            },
            extent: ash::vk::Extent2D {
                width: extent.width - left,
                height: extent.height,
            },
        }
    }

    pub(super) fn fps_line(&self) -> String {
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
}
