//! `vkcrystal figures`: the report's Figures 2 to 6, one file each plus a contact sheet, and
//! their panels differing the way the report says.

use crate::common;

use vkcrystal::core::push::View;
use vkcrystal::host::headless::{HeadlessOptions, HeadlessRenderer};
use vkcrystal::tools::figures::figures;

#[test]
fn figures_writes_every_figure_and_the_contact_sheet() {
    let dir = common::scratch_dir("figures", "cli");
    common::vkcrystal_clean(&[
        "--validation",
        "figures",
        "--size",
        "96",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let mut heights = 0;
    let mut widest = 0;
    for figure in figures() {
        let image = image::open(dir.join(figure.file_name()))
            .unwrap_or_else(|e| panic!("{}: {e}", figure.file_name()))
            .to_rgba8();
        let n = figure.panels.len() as u32;
        // The panels side by side: n panels and the gaps between them.
        assert!(image.width() >= n * 96 && image.width() < n * 96 + 8 * (n + 1));
        assert!(image.height() > 96, "no room for caption and labels");
        // The labels are drawn: light text pixels in the strip under the panels.
        let label_rows = (image.height() - 20)..image.height();
        let text = label_rows
            .flat_map(|y| (0..image.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y)[0] > 150)
            .count();
        assert!(text > 30, "figure {}: no label text", figure.number);
        heights += image.height();
        widest = widest.max(image.width());
    }
    let sheet = image::open(dir.join("figures.png")).unwrap().to_rgba8();
    assert_eq!(sheet.dimensions(), (widest, heights));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "figure-2.png",
            "figure-3.png",
            "figure-4.png",
            "figure-5.png",
            "figure-6.png",
            "figures.png"
        ]
    );
}

/// Renders every panel of every figure at 96x96 with a transparent background.
fn panels() -> Vec<(u32, Vec<image::RgbaImage>)> {
    common::with_context(|ctx| {
        let options = HeadlessOptions {
            width: 96,
            height: 96,
            transparent_background: true,
            ..Default::default()
        };
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).unwrap();
        figures()
            .into_iter()
            .map(|f| {
                let images = f
                    .panels
                    .iter()
                    .map(|p| {
                        let o = HeadlessOptions {
                            view: p.view,
                            ..options
                        };
                        renderer.render(&p.params, &o).unwrap()
                    })
                    .collect();
                (f.number, images)
            })
            .collect()
    })
}

fn mean(image: &image::RgbaImage, f: impl Fn(&image::Rgba<u8>) -> f64) -> f64 {
    image.pixels().map(f).sum::<f64>() / (image.width() * image.height()) as f64
}

/// The panels differ as the report's captions say.
#[test]
fn the_panels_differ_as_the_report_says() {
    let all = panels();
    let figure = |n: u32| &all.iter().find(|(m, _)| *m == n).unwrap().1;
    let defs = figures();

    // Figure 2: a) grey levels on the undisplaced sphere, b) the displaced, shaded crystal.
    assert_eq!(defs[0].panels[0].view, View::Noise);
    let grey = figure(2)[0]
        .pixels()
        .filter(|p| p[3] == 255)
        .all(|p| p[0] == p[1] && p[1] == p[2]);
    assert!(grey, "figure 2a is not grey levels");
    assert!(common::coverage(&figure(2)[1], 128) > common::coverage(&figure(2)[0], 128));

    // Figure 3: the highlights add light.
    let luminance = |p: &image::Rgba<u8>| (p[0] as f64 + p[1] as f64 + p[2] as f64) * p[3] as f64;
    let brightest = |im: &image::RgbaImage| {
        let mut v: Vec<f64> = im.pixels().map(luminance).collect();
        v.sort_by(|a, b| b.partial_cmp(a).unwrap());
        v[..v.len() / 50].iter().sum::<f64>()
    };
    assert!(brightest(&figure(3)[1]) > 1.05 * brightest(&figure(3)[0]));

    // Figure 4: T = 1 is more see-through: the crystal's mean transparency (1 - alpha over
    // its pixels) grows by half at least (alpha is 1 - noise·T a layer, two layers deep).
    let see_through = |im: &image::RgbaImage| {
        let crystal: Vec<f64> = im
            .pixels()
            .filter(|p| p[3] > 0)
            .map(|p| 1.0 - p[3] as f64 / 255.0)
            .collect();
        crystal.iter().sum::<f64>() / crystal.len() as f64
    };
    let (t0, t1) = (see_through(&figure(4)[0]), see_through(&figure(4)[1]));
    assert!(
        t1 > 1.5 * t0,
        "mean transparency of the crystal: T=0 {t0:.4}, T=1 {t1:.4}"
    );

    // Figure 5: a tighter phase function (larger g) sends more of the back light through.
    let light = |im: &image::RgbaImage| mean(im, luminance);
    let (g0, g8, g9) = (
        light(&figure(5)[0]),
        light(&figure(5)[1]),
        light(&figure(5)[2]),
    );
    assert!(
        g8 > g0 && g9 > g8,
        "scattered light g=0 {g0:.0}, 0.8 {g8:.0}, 0.9 {g9:.0}"
    );

    // Figure 6: random cell colours give many more hues than the user's two colours.
    let hues = |im: &image::RgbaImage| {
        let mut set = std::collections::BTreeSet::new();
        for p in im.pixels().filter(|p| p[3] == 255) {
            let (r, g, b) = (p[0] as f32, p[1] as f32, p[2] as f32);
            let max = r.max(g).max(b);
            let min = r.min(g).min(b);
            if max - min < 40.0 {
                continue;
            }
            let h = if max == r {
                (g - b) / (max - min)
            } else if max == g {
                2.0 + (b - r) / (max - min)
            } else {
                4.0 + (r - g) / (max - min)
            };
            set.insert(((h + 6.0) % 6.0 * 4.0) as i32); // 24 hue bins
        }
        set.len()
    };
    assert!(
        hues(&figure(6)[1]) >= hues(&figure(6)[0]) + 6,
        "hue bins: user {} cells {}",
        hues(&figure(6)[0]),
        hues(&figure(6)[1])
    );
}

/// specular_strength is a property like the others: validated, and 0 removes the highlights.
#[test]
fn specular_strength_is_a_checked_property() {
    let mut p = vkcrystal::CrystalParams::default();
    assert!(p.apply_assignment("specular_strength=1.5").is_err());
    assert!(p.apply_assignment("specular_strength=-0.1").is_err());
    p.apply_assignment("specular_strength=0.25").unwrap();
    assert_eq!(p.specular_strength, 0.25);
}

/// `figures --properties`: a strip per key property, each panel of a strip its own picture.
#[test]
fn property_strips_show_each_property_at_five_values() {
    use vkcrystal::tools::figures::{property_strips, STRIPS};
    let dir = common::scratch_dir("figures", "properties");
    common::vkcrystal_clean(&[
        "--validation",
        "figures",
        "--properties",
        "--size",
        "64",
        "--samples",
        "1",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let strips = property_strips();
    assert_eq!(strips.len(), STRIPS.len());
    for strip in &strips {
        let image = image::open(dir.join(strip.file_name()))
            .unwrap_or_else(|e| panic!("{}: {e}", strip.file_name()))
            .to_rgba8();
        // The five panels, side by side between the caption and the labels (22 pixels and a
        // gap of 6 under 64-pixel panels): neighbours differ.
        let top = image.height() - 64 - 22 - 6;
        let panel = |i: u32| image::imageops::crop_imm(&image, 6 + i * 70, top, 64, 64).to_image();
        for i in 0..4 {
            let (a, b) = (panel(i), panel(i + 1));
            let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
            assert!(
                differ > 200,
                "{}: panels {i} and {} are nearly the same ({differ} pixels differ)",
                strip.file_name(),
                i + 1
            );
        }
    }
    assert!(dir.join("properties.png").is_file());
    assert!(!dir.join("figures.png").exists());
}
