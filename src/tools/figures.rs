//! The seed report's Figures 2 to 6, rendered: each figure's panels side by side in the
//! report's order, each labelled with what it shows (Ubuntu Light from `epaint_default_fonts`,
//! antialiased by `ab_glyph`), a caption above, and a contact sheet of all five. And a strip
//! per key property ([`property_strips`]): the same crystal at five values of it.
//!
//! Every panel is the shipped material (the `seed` preset) with the one change the report's
//! caption names (or the strip's property takes), so the panels of a figure differ only in
//! what the figure is about.

use crate::core::params::{ColorMode, CrystalParams};
use crate::core::push::View;
use crate::error::Error;
use crate::host::headless::{HeadlessOptions, HeadlessRenderer};
use crate::host::output::{self, ImageSpec, Pixels};
use crate::vk::Device;
use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use image::{Rgba, RgbaImage};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One panel: what it shows, the properties and the view.
#[derive(Debug, Clone)]
pub struct Panel {
    /// The label under the panel.
    pub label: String,
    /// The properties it renders.
    pub params: CrystalParams,
    /// What it shows.
    pub view: View,
}

/// One of the report's figures.
#[derive(Debug, Clone)]
pub struct Figure {
    /// The report's number, 2 to 6 (a property strip's place among the strips, from 1).
    pub number: u32,
    /// The file's name without its extension.
    pub file: String,
    /// The caption above the panels.
    pub caption: String,
    /// The panels, left to right in the report's order.
    pub panels: Vec<Panel>,
}

impl Figure {
    /// The file name: `figure-N.png`, or `property-NAME.png` for a property strip.
    pub fn file_name(&self) -> String {
        format!("{}.png", self.file)
    }
}

fn with(base: &CrystalParams, change: impl FnOnce(&mut CrystalParams)) -> CrystalParams {
    let mut p = base.clone();
    change(&mut p);
    p
}

/// The five figures, from the shipped material.
pub fn figures() -> Vec<Figure> {
    let base = crate::core::presets::builtin("seed")
        .expect("the seed preset is built in")
        .params;
    let panel = |label: &str, params, view| Panel {
        label: label.to_string(),
        params,
        view,
    };
    let shaded = View::Shaded;
    // The light behind the crystal, slightly up and to the right (the `backlit` preset's).
    let backlit = |g: f32| {
        with(&base, |p| {
            p.light_direction = [0.12, 0.14, -1.0];
            p.translucency = g;
        })
    };
    vec![
        Figure {
            number: 2,
            file: "figure-2".into(),
            caption: "Figure 2. a) 3D Voronoi noise on the sphere, brighter farther from a site; \
                      b) the sphere displaced along its normals by it"
                .into(),
            panels: vec![
                panel("a) Voronoi noise (F1)", base.clone(), View::Noise),
                panel("b) displaced sphere", base.clone(), shaded),
            ],
        },
        Figure {
            number: 3,
            file: "figure-3".into(),
            caption: "Figure 3. Left: no specular highlights. Right: specular highlights".into(),
            panels: vec![
                panel(
                    "no specular",
                    with(&base, |p| p.specular_strength = 0.0),
                    shaded,
                ),
                panel("Phong specular + Fresnel", base.clone(), shaded),
            ],
        },
        Figure {
            number: 4,
            file: "figure-4".into(),
            caption: "Figure 4. Transparency: left T = 0, right T = 1".into(),
            panels: vec![
                panel("T = 0", with(&base, |p| p.transparency = 0.0), shaded),
                panel("T = 1", with(&base, |p| p.transparency = 1.0), shaded),
            ],
        },
        Figure {
            number: 5,
            file: "figure-5".into(),
            caption: "Figure 5. Scattering with g = 0, 0.8, 0.9; the light behind, slightly to \
                      the upper right"
                .into(),
            panels: vec![
                panel("g = 0", backlit(0.0), shaded),
                panel("g = 0.8", backlit(0.8), shaded),
                panel("g = 0.9", backlit(0.9), shaded),
            ],
        },
        Figure {
            number: 6,
            file: "figure-6".into(),
            caption: "Figure 6. Left: user-defined colours and highlights. Right: random colours \
                      per Voronoi cell, highlights from the cell colours"
                .into(),
            panels: vec![
                panel(
                    "user-defined colours",
                    with(&base, |p| {
                        p.color_mode = ColorMode::Blend;
                        p.main_color = crate::core::color::Srgb8::new(0x3a, 0x9b, 0xd5);
                        p.base_color = crate::core::color::Srgb8::new(0x10, 0x2a, 0x6b);
                        p.specular_color = crate::core::color::Srgb8::new(0xc8, 0xf0, 0xff);
                    }),
                    shaded,
                ),
                panel(
                    "random cell colours",
                    with(&base, |p| p.color_mode = ColorMode::Cells),
                    shaded,
                ),
            ],
        },
    ]
}

/// The properties whose strips `vkcrystal figures --properties` draws, with the five values each
/// shows (the `seed` preset's own among them; `translucency` under the light from behind, as
/// the report's Figure 5, where scattering shows).
pub const STRIPS: &[(&str, [&str; 5])] = &[
    ("cell_density", ["1.5", "2.5", "3.5", "5", "8"]),
    ("displacement", ["0.2", "0.4", "0.6", "0.9", "1.3"]),
    ("transparency", ["0", "0.21", "0.5", "0.75", "1"]),
    ("translucency", ["0", "0.4", "0.7", "0.871", "0.95"]),
    ("specular_power", ["1", "3.11", "10", "40", "200"]),
];

/// A strip per row of [`STRIPS`]: the `seed` preset with the property at each value.
pub fn property_strips() -> Vec<Figure> {
    let base = crate::core::presets::builtin("seed")
        .expect("the seed preset is built in")
        .params;
    STRIPS
        .iter()
        .enumerate()
        .map(|(i, (name, values))| {
            let property = crate::core::properties::property(name).expect("a property");
            let mut start = base.clone();
            if *name == "translucency" {
                start.light_direction = [0.12, 0.14, -1.0];
            }
            Figure {
                number: i as u32 + 1,
                file: format!("property-{name}"),
                caption: format!("{name}: {}", property.description),
                panels: values
                    .iter()
                    .map(|v| {
                        let mut params = start.clone();
                        params
                            .apply_assignment(&format!("{name}={v}"))
                            .expect("a value in range");
                        Panel {
                            label: format!("{name} = {v}"),
                            params,
                            view: View::Shaded,
                        }
                    })
                    .collect(),
            }
        })
        .collect()
}

const BACKGROUND: Rgba<u8> = Rgba([0x16, 0x19, 0x20, 255]);
const TEXT: [u8; 3] = [0xe8, 0xea, 0xee];
const GAP: u32 = 6;

fn font() -> FontRef<'static> {
    FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).expect("a valid built-in font")
}

/// The width of `text` at `px` pixels.
fn text_width(font: &FontRef<'_>, text: &str, px: f32) -> f32 {
    let scaled = font.as_scaled(PxScale::from(px));
    let mut width = 0.0;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    width
}

/// Draws `text` with its baseline at `baseline`, starting at `x`, antialiased.
fn draw_text(
    image: &mut RgbaImage,
    font: &FontRef<'_>,
    text: &str,
    x: f32,
    baseline: f32,
    px: f32,
) {
    let scaled = font.as_scaled(PxScale::from(px));
    let mut caret = x;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            caret += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(px, ab_glyph::point(caret, baseline));
        caret += scaled.h_advance(id);
        previous = Some(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px_x, px_y) = (
                bounds.min.x as i64 + gx as i64,
                bounds.min.y as i64 + gy as i64,
            );
            if px_x < 0 || px_y < 0 || px_x >= image.width() as i64 || px_y >= image.height() as i64
            {
                return;
            }
            let p = image.get_pixel_mut(px_x as u32, px_y as u32);
            let a = coverage.clamp(0.0, 1.0);
            for ch in 0..3 {
                p[ch] = (p[ch] as f32 * (1.0 - a) + TEXT[ch] as f32 * a).round() as u8;
            }
        });
    }
}

/// Splits `text` into lines that fit `width` at `px` (at word boundaries).
fn wrap(font: &FontRef<'_>, text: &str, width: f32, px: f32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if text_width(font, &format!("{line} {word}"), px) <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// Draws `text` centred in the strip `x0..x0 + width`, shrunk to fit.
fn draw_centred(
    image: &mut RgbaImage,
    font: &FontRef<'_>,
    text: &str,
    x0: u32,
    width: u32,
    baseline: f32,
    px: f32,
) {
    let mut px = px;
    while px > 6.0 && text_width(font, text, px) > width as f32 - 8.0 {
        px -= 1.0;
    }
    let w = text_width(font, text, px);
    draw_text(
        image,
        font,
        text,
        x0 as f32 + (width as f32 - w) / 2.0,
        baseline,
        px,
    );
}

/// Lays a figure out: caption on top, the panels side by side, each label under its panel.
fn compose(figure: &Figure, panels: &[RgbaImage], size: u32) -> RgbaImage {
    let font = font();
    let label_h = (size / 7).max(22);
    let n = panels.len() as u32;
    let width = n * size + (n + 1) * GAP;
    // The caption, wrapped at word boundaries to the figure's width.
    let caption_px = (size as f32 / 14.0).max(11.0);
    let line_h = (caption_px * 1.35).ceil() as u32;
    let lines = wrap(
        &font,
        &figure.caption,
        width as f32 - 4.0 * GAP as f32,
        caption_px,
    );
    let caption_h = GAP + line_h * lines.len() as u32 + GAP;
    let height = caption_h + size + label_h + GAP;
    let mut image = RgbaImage::from_pixel(width, height, BACKGROUND);
    for (i, line) in lines.iter().enumerate() {
        let baseline = GAP as f32 + line_h as f32 * (i as f32 + 0.8);
        draw_centred(&mut image, &font, line, 0, width, baseline, caption_px);
    }
    for (i, (panel, pixels)) in figure.panels.iter().zip(panels).enumerate() {
        let x = GAP + i as u32 * (size + GAP);
        image::imageops::overlay(&mut image, pixels, x as i64, caption_h as i64);
        draw_centred(
            &mut image,
            &font,
            &panel.label,
            x,
            size,
            (caption_h + size) as f32 + label_h as f32 * 0.72,
            label_h as f32 * 0.6,
        );
    }
    image
}

/// Stacks the figures, each centred, into one contact sheet.
fn contact_sheet(figures: &[RgbaImage]) -> RgbaImage {
    let width = figures.iter().map(|f| f.width()).max().unwrap_or(1);
    let height = figures.iter().map(|f| f.height()).sum::<u32>().max(1);
    let mut sheet = RgbaImage::from_pixel(width, height, BACKGROUND);
    let mut y = 0;
    for f in figures {
        image::imageops::overlay(&mut sheet, f, ((width - f.width()) / 2) as i64, y as i64);
        y += f.height();
    }
    sheet
}

/// Renders `figures` (the report's, [`figures`], or the property strips,
/// [`property_strips`]) with panels of `size` x `size` pixels into `dir` (created if
/// missing): each figure's file and the contact sheet `sheet` (`figures.png`,
/// `properties.png`), each written atomically. `progress(done, total)` hears of each panel.
/// Returns the files written.
pub fn render(
    device: &Arc<Device>,
    figures: &[Figure],
    sheet: &str,
    size: u32,
    samples: u32,
    dir: &Path,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<PathBuf>, Error> {
    let options = HeadlessOptions {
        width: size,
        height: size,
        samples,
        ..Default::default()
    };
    let mut renderer = HeadlessRenderer::new(device, &options)?;
    let spec = ImageSpec::for_path(Path::new("f.png"), Some(8), None, false)?;
    let total = figures.iter().map(|f| f.panels.len()).sum();
    let mut done = 0;
    let mut composed = Vec::new();
    let mut written = Vec::new();
    for figure in figures {
        let mut panels = Vec::new();
        for panel in &figure.panels {
            crate::host::interrupt::check()?;
            let o = HeadlessOptions {
                view: panel.view,
                ..options
            };
            panels.push(renderer.render(&panel.params, &o)?);
            done += 1;
            progress(done, total);
        }
        let image = compose(figure, &panels, size);
        let path = dir.join(figure.file_name());
        output::save_image(&path, Pixels::Srgb8(&image), &spec)?;
        written.push(path);
        composed.push(image);
    }
    let path = dir.join(sheet);
    output::save_image(&path, Pixels::Srgb8(&contact_sheet(&composed)), &spec)?;
    written.push(path);
    Ok(written)
}
