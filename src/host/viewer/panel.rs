//! The property panel: one widget per row of [`PROPERTIES`], with the ranges validation uses.
//! Every edit goes through [`CrystalParams::apply`], the same path as presets and `--set`.

use crate::core::color::Srgb8;
use crate::core::params::{ColorMode, CrystalParams, Optics};
use crate::core::properties::{Kind, Property, Value, PROPERTIES};

/// The widget a property gets, derived from its row of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Widget {
    /// A slider over `min..=max` (whole numbers if `integer`).
    Slider {
        /// Lowest value the slider reaches.
        min: f64,
        /// Highest value.
        max: f64,
        /// Logarithmic scale (ranges over several decades).
        logarithmic: bool,
        /// Whole numbers only.
        integer: bool,
    },
    /// A number field over `min..=max`.
    Drag {
        /// Lowest value.
        min: f64,
        /// Highest value.
        max: f64,
    },
    /// An sRGB colour picker.
    Color,
    /// Three components of a direction, each -1 to 1.
    Direction,
    /// The colour-mode menu.
    ColorMode,
    /// The optics-model menu.
    Optics,
    /// A text field: `studio` or a file's path, taken when the edit ends.
    Environment,
    /// An Abbe number slider over 5..=100, below 5 meaning off.
    Abbe,
}

/// The Abbe slider's ends: below [`ABBE_SLIDER`]`.0` the slider means no dispersion.
pub const ABBE_SLIDER: (f64, f64) = (5.0, 100.0);

/// The widget for `p`. `max_tessellation` is the device's limit for the current geometry.
pub fn widget_for(p: &Property, max_tessellation: u32) -> Widget {
    match p.kind {
        Kind::Float {
            min,
            max,
            min_exclusive,
        } => {
            let (min, max) = (min as f64, max as f64);
            // An open lower bound: start just above it.
            let lo = if min_exclusive {
                min + (max - min) * 1e-6
            } else {
                min
            };
            let logarithmic = lo > 0.0 && max / lo >= 1000.0;
            Widget::Slider {
                min: lo,
                max,
                logarithmic,
                integer: false,
            }
        }
        Kind::Int { min, max } if p.name == "tessellation" => Widget::Slider {
            min: min as f64,
            max: (max as f64).min(max_tessellation as f64),
            logarithmic: false,
            integer: true,
        },
        Kind::Int { min, max } => Widget::Drag {
            min: min as f64,
            max: max as f64,
        },
        Kind::Color => Widget::Color,
        Kind::Direction => Widget::Direction,
        Kind::ColorMode => Widget::ColorMode,
        Kind::Optics => Widget::Optics,
        Kind::Environment => Widget::Environment,
        Kind::Abbe => Widget::Abbe,
    }
}

/// Draws every property's widget; returns an error message if an edit was refused.
pub fn property_widgets(
    ui: &mut egui::Ui,
    params: &mut CrystalParams,
    max_tessellation: u32,
) -> Option<String> {
    let mut refused = None;
    for p in PROPERTIES {
        let widget = widget_for(p, max_tessellation);
        let current = params.get(p.name).unwrap_or_default();
        let new_value: Option<Value> = match widget {
            Widget::Slider {
                min,
                max,
                logarithmic,
                integer,
            } => {
                let mut v: f64 = current.parse().unwrap_or(min);
                let slider = egui::Slider::new(&mut v, min..=max)
                    .logarithmic(logarithmic)
                    .text(p.name);
                let slider = if integer { slider.integer() } else { slider };
                let changed = ui.add(slider).on_hover_text(p.description).changed();
                changed.then(|| {
                    if integer {
                        Value::Integer(v.round() as i64)
                    } else {
                        Value::Number(v)
                    }
                })
            }
            Widget::Drag { min, max } => {
                let mut v: f64 = current.parse().unwrap_or(min);
                let changed = ui
                    .horizontal(|ui| {
                        let r = ui.add(egui::DragValue::new(&mut v).range(min..=max));
                        ui.label(p.name);
                        r.changed()
                    })
                    .inner;
                changed.then(|| Value::Integer(v.round() as i64))
            }
            Widget::Color => {
                let c = Srgb8::parse(&current).unwrap_or(Srgb8::new(0, 0, 0));
                let mut rgb = [c.r, c.g, c.b];
                let changed = ui
                    .horizontal(|ui| {
                        let r = ui.color_edit_button_srgb(&mut rgb);
                        ui.label(p.name).on_hover_text(p.description);
                        r.changed()
                    })
                    .inner;
                changed.then(|| Value::Text(Srgb8::new(rgb[0], rgb[1], rgb[2]).to_string()))
            }
            Widget::Direction => {
                let mut d = params.light_direction;
                let changed = ui
                    .horizontal(|ui| {
                        let mut changed = false;
                        for c in &mut d {
                            changed |= ui
                                .add(egui::DragValue::new(c).range(-1.0..=1.0).speed(0.01))
                                .changed();
                        }
                        ui.label(p.name).on_hover_text(p.description);
                        changed
                    })
                    .inner;
                changed.then(|| Value::List(d.iter().map(|&c| c as f64).collect()))
            }
            Widget::ColorMode => {
                let mut mode = params.color_mode;
                egui::ComboBox::from_label(p.name)
                    .selected_text(mode.name())
                    .show_ui(ui, |ui| {
                        for m in ColorMode::ALL {
                            ui.selectable_value(&mut mode, m, m.name());
                        }
                    });
                (mode != params.color_mode).then(|| Value::Text(mode.name().to_string()))
            }
            Widget::Optics => {
                let mut optics = params.optics;
                egui::ComboBox::from_label(p.name)
                    .selected_text(optics.name())
                    .show_ui(ui, |ui| {
                        for m in Optics::ALL {
                            ui.selectable_value(&mut optics, m, m.name());
                        }
                    });
                (optics != params.optics).then(|| Value::Text(optics.name().to_string()))
            }
            Widget::Environment => {
                let id = ui.id().with(p.name);
                let mut text = ui
                    .data_mut(|d| d.get_temp::<String>(id))
                    .unwrap_or(current.clone());
                let response = ui
                    .horizontal(|ui| {
                        let r = ui.text_edit_singleline(&mut text);
                        ui.label(p.name).on_hover_text(p.description);
                        r
                    })
                    .inner;
                if response.has_focus() {
                    ui.data_mut(|d| d.insert_temp(id, text.clone()));
                    None
                } else {
                    ui.data_mut(|d| d.remove::<String>(id));
                    (response.lost_focus() && text != current).then_some(Value::Text(text))
                }
            }
            Widget::Abbe => {
                let (lo, hi) = ABBE_SLIDER;
                let mut v: f64 = current.parse().unwrap_or(lo - 1.0);
                let slider = egui::Slider::new(&mut v, (lo - 1.0)..=hi)
                    .text(p.name)
                    .custom_formatter(|v, _| {
                        if v < lo {
                            "off".to_string()
                        } else {
                            format!("{v:.1}")
                        }
                    });
                let changed = ui.add(slider).on_hover_text(p.description).changed();
                changed.then(|| {
                    if v < lo {
                        Value::Text("off".into())
                    } else {
                        Value::Number(v)
                    }
                })
            }
        };
        if let Some(v) = new_value {
            if let Err(e) = params.apply(p.name, &v) {
                refused = Some(e.to_string());
            }
        }
    }
    refused
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The panel and the validation read one table: every widget's ends are accepted, and they
    /// reach the validation's ends (no narrower range, no wider one).
    #[test]
    fn widgets_and_validation_agree() {
        let device_limit = 64;
        for p in PROPERTIES {
            let mut params = CrystalParams::default();
            match (widget_for(p, device_limit), p.kind) {
                (
                    Widget::Slider { min, max, .. },
                    Kind::Float {
                        min: vmin,
                        max: vmax,
                        min_exclusive,
                    },
                ) => {
                    assert!(
                        params.apply(p.name, &Value::Number(min)).is_ok(),
                        "{}",
                        p.name
                    );
                    assert!(
                        params.apply(p.name, &Value::Number(max)).is_ok(),
                        "{}",
                        p.name
                    );
                    assert_eq!(max, vmax as f64, "{}: slider max", p.name);
                    let span = (vmax - vmin) as f64;
                    assert!(
                        (min - vmin as f64).abs() <= span * 1e-5,
                        "{}: slider min",
                        p.name
                    );
                    assert!(params
                        .apply(p.name, &Value::Number(vmax as f64 * 1.01 + 0.01))
                        .is_err());
                    if min_exclusive {
                        assert!(params.apply(p.name, &Value::Number(vmin as f64)).is_err());
                    }
                }
                (
                    Widget::Slider {
                        min, max, integer, ..
                    },
                    Kind::Int { min: vmin, .. },
                ) => {
                    assert!(integer);
                    assert_eq!(min, vmin as f64);
                    assert_eq!(
                        max, device_limit as f64,
                        "tessellation slider ends at the device limit"
                    );
                    assert!(params.apply(p.name, &Value::Integer(max as i64)).is_ok());
                    assert!(params.apply(p.name, &Value::Integer(vmin - 1)).is_err());
                }
                (
                    Widget::Drag { min, max },
                    Kind::Int {
                        min: vmin,
                        max: vmax,
                    },
                ) => {
                    assert_eq!((min, max), (vmin as f64, vmax as f64), "{}", p.name);
                    assert!(params.apply(p.name, &Value::Integer(vmax)).is_ok());
                    assert!(params.apply(p.name, &Value::Integer(vmax + 1)).is_err());
                }
                (Widget::Abbe, Kind::Abbe) => {
                    let (lo, hi) = ABBE_SLIDER;
                    assert!(params.apply(p.name, &Value::Number(lo)).is_ok());
                    assert!(params.apply(p.name, &Value::Number(hi)).is_ok());
                    assert!(params.apply(p.name, &Value::Text("off".into())).is_ok());
                    assert!(params.apply(p.name, &Value::Number(lo - 1.0)).is_err());
                }
                (Widget::Color, Kind::Color)
                | (Widget::Direction, Kind::Direction)
                | (Widget::ColorMode, Kind::ColorMode)
                | (Widget::Optics, Kind::Optics)
                | (Widget::Environment, Kind::Environment) => {}
                (w, k) => panic!("{}: widget {w:?} does not fit {k:?}", p.name),
            }
        }
    }
}
