//! Each property does what it says, measured on rendered images.

use crate::common;

use image::RgbaImage;
use vkcrystal::host::headless::HeadlessOptions;
use vkcrystal::{CrystalParams, Geometry};

fn with(params: &CrystalParams, sets: &[&str]) -> CrystalParams {
    let mut p = params.clone();
    for s in sets {
        p.apply_assignment(s).expect("valid --set");
    }
    p
}

fn transparent(size: u32) -> HeadlessOptions {
    HeadlessOptions {
        transparent_background: true,
        ..common::small(size)
    }
}

/// Radius in pixels of a disc with the image's coverage.
fn coverage_radius(image: &RgbaImage) -> f64 {
    (common::coverage(image, 127) as f64 / std::f64::consts::PI).sqrt()
}

#[test]
fn zero_displacement_gives_a_round_silhouette_of_the_expected_radius() {
    let size = 256;
    let p = with(
        &CrystalParams::default(),
        &["displacement=0", "transparency=0"],
    );
    let image = common::render(&p, &transparent(size));
    // A unit sphere at distance d subtends asin(1/d); its projected radius in pixels follows.
    let d = p.camera_distance as f64;
    let half_fov = (p.fov as f64 / 2.0).to_radians();
    let expected = (1.0 / d).asin().tan() / half_fov.tan() * size as f64 / 2.0;
    let measured = coverage_radius(&image);
    assert!(
        (measured - expected).abs() / expected < 0.015,
        "silhouette radius {measured:.2} px, expected {expected:.2} px"
    );
    // Round: every covered pixel lies within the expected radius (plus a pixel), and the
    // pixels well inside are all covered.
    let c = size as f64 / 2.0;
    for (x, y, px) in image.enumerate_pixels() {
        let r = ((x as f64 + 0.5 - c).powi(2) + (y as f64 + 0.5 - c).powi(2)).sqrt();
        if px[3] > 0 {
            assert!(r < expected + 1.5, "covered pixel at radius {r:.1}");
        } else {
            assert!(r > expected - 1.5, "hole at radius {r:.1}");
        }
    }
}

#[test]
fn more_displacement_gives_a_larger_silhouette() {
    let base = with(&CrystalParams::default(), &["transparency=0"]);
    let jobs: Vec<_> = ["0", "0.3", "0.8"]
        .iter()
        .map(|d| {
            (
                with(&base, &[&format!("displacement={d}")]),
                transparent(192),
            )
        })
        .collect();
    let images = common::render_all(&jobs);
    let radii: Vec<f64> = images.iter().map(coverage_radius).collect();
    assert!(
        radii[0] < radii[1] && radii[1] < radii[2],
        "silhouette radii {radii:?} do not grow with displacement"
    );
    assert!(radii[2] > radii[0] * 1.1, "radii {radii:?}");
}

#[test]
fn transparency_zero_is_opaque_and_one_is_not() {
    let base = CrystalParams::default();
    let jobs = vec![
        (with(&base, &["transparency=0"]), transparent(192)),
        (with(&base, &["transparency=1"]), transparent(192)),
    ];
    let images = common::render_all(&jobs);
    let opaque_fraction =
        |im: &RgbaImage| common::coverage(im, 254) as f64 / common::coverage(im, 0) as f64;
    let (opaque, clear) = (opaque_fraction(&images[0]), opaque_fraction(&images[1]));
    // Only the antialiased rim of the transparency-0 crystal is partly covered.
    assert!(
        opaque > 0.95,
        "transparency 0: only {opaque:.3} of the crystal is opaque"
    );
    assert!(
        clear < 0.5,
        "transparency 1: {clear:.3} of the crystal is opaque"
    );
}

fn hue_saturation(px: &image::Rgba<u8>) -> (f32, f32) {
    let [r, g, b] = [px[0], px[1], px[2]].map(|c| c as f32 / 255.0);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let delta = max - min;
    if delta < 1e-6 {
        return (0.0, 0.0);
    }
    let h = if max == r {
        ((g - b) / delta).rem_euclid(6.0)
    } else if max == g {
        (b - r) / delta + 2.0
    } else {
        (r - g) / delta + 4.0
    };
    (h / 6.0, delta / max)
}

#[test]
fn cells_mode_gives_many_distinct_hues_and_blend_mode_one() {
    let base = CrystalParams::default();
    let jobs = vec![
        (
            with(&base, &["color_mode=cells", "color_blend=1"]),
            transparent(256),
        ),
        (with(&base, &["color_mode=blend"]), transparent(256)),
    ];
    let images = common::render_all(&jobs);
    let hues = |im: &RgbaImage| {
        let mut bins = [0usize; 24];
        for px in im.pixels().filter(|p| p[3] == 255) {
            let (h, s) = hue_saturation(px);
            if s > 0.35 {
                bins[((h * 24.0) as usize).min(23)] += 1;
            }
        }
        let total: usize = bins.iter().sum();
        bins.iter().filter(|&&n| n * 100 > total).count()
    };
    let (cells, blend) = (hues(&images[0]), hues(&images[1]));
    assert!(cells >= 10, "cells mode shows only {cells} of 24 hue bins");
    assert!(blend <= 4, "blend mode shows {blend} hue bins");
}

/// Mean luminance of the opaque pixels in the left (or top) half, or the other half.
fn mean_luminance(im: &RgbaImage, first_half: bool, vertical: bool) -> f64 {
    let (w, h) = im.dimensions();
    let (mut sum, mut n) = (0.0, 0usize);
    for (x, y, px) in im.enumerate_pixels() {
        let in_first = if vertical { y < h / 2 } else { x < w / 2 };
        if px[3] == 255 && in_first == first_half {
            sum += 0.2126 * px[0] as f64 + 0.7152 * px[1] as f64 + 0.0722 * px[2] as f64;
            n += 1;
        }
    }
    sum / n as f64
}

/// (first half, second half) mean luminance.
fn halves(im: &RgbaImage, vertical: bool) -> (f64, f64) {
    (
        mean_luminance(im, true, vertical),
        mean_luminance(im, false, vertical),
    )
}

/// Light from +x, -x and +y, on the smooth sphere (displacement 0: a strong contrast, it checks
/// the derivative normals' sign) and on the spiky crystal (facets face every way, so the
/// contrast is weaker but must still be there).
#[test]
fn the_light_lights_the_side_it_points_to() {
    let unlit = ["transparency=0", "translucency=0", "ambient_color=#000000"];
    for (displacement, min_ratio) in [("displacement=0", 3.0), ("displacement=0.6", 1.15)] {
        let base = with(&with(&CrystalParams::default(), &unlit), &[displacement]);
        let jobs = vec![
            (with(&base, &["light_direction=1,0,0.2"]), transparent(192)),
            (with(&base, &["light_direction=-1,0,0.2"]), transparent(192)),
            (with(&base, &["light_direction=0,1,0.2"]), transparent(192)),
        ];
        let images = common::render_all(&jobs);
        let (l, r) = halves(&images[0], false);
        assert!(
            r > l * min_ratio,
            "{displacement}, light +x: left {l:.1}, right {r:.1}"
        );
        let (l, r) = halves(&images[1], false);
        assert!(
            l > r * min_ratio,
            "{displacement}, light -x: left {l:.1}, right {r:.1}"
        );
        let (t, b) = halves(&images[2], true);
        assert!(
            t > b * min_ratio,
            "{displacement}, light +y: top {t:.1}, bottom {b:.1}"
        );
    }
}

/// The two geometry paths at one level: the tessellated path adapts its levels to the screen
/// with `tessellation` as the cap, and reaches 64 over most of the crystal at this size.
#[test]
fn mesh_and_tessellated_paths_agree() {
    let params = CrystalParams::default();
    let tess = common::small(1280);
    let mesh = HeadlessOptions {
        geometry: Geometry::Mesh,
        ..tess
    };
    let images = common::render_all(&[(params.clone(), tess), (params, mesh)]);
    let (map, mean) = common::flip(&images[0], &images[1]);
    if mean > 0.06 {
        common::save_failure("mesh-vs-tessellated", &images[1], &map);
    }
    assert!(
        mean <= 0.06,
        "mesh and tessellated renders differ: mean FLIP {mean:.4}"
    );
}

#[test]
fn two_renders_of_one_input_are_bit_identical() {
    let params = vkcrystal::core::presets::builtin("cells").unwrap().params;
    let a = common::render(&params, &common::small(200));
    let b = common::render(&params, &common::small(200));
    assert!(a.as_raw() == b.as_raw(), "two renders differ");
}

#[test]
fn each_seed_is_a_different_crystal() {
    let base = CrystalParams::default();
    let jobs = vec![
        (with(&base, &["seed=1"]), common::small(128)),
        (with(&base, &["seed=2"]), common::small(128)),
    ];
    let images = common::render_all(&jobs);
    let (_, mean) = common::flip(&images[0], &images[1]);
    assert!(
        mean > 0.05,
        "seeds 1 and 2 look the same (mean FLIP {mean:.4})"
    );
}

#[test]
fn every_view_renders_without_validation_messages() {
    use vkcrystal::View;
    let params = CrystalParams::default();
    let jobs: Vec<_> = View::ALL
        .iter()
        .flat_map(|&view| {
            [Geometry::Tessellated, Geometry::Mesh].map(|geometry| {
                (
                    params.clone(),
                    HeadlessOptions {
                        view,
                        geometry,
                        samples: 1,
                        ..common::small(96)
                    },
                )
            })
        })
        .collect();
    let images = common::render_all(&jobs);
    for ((_, o), im) in jobs.iter().zip(&images) {
        let covered = im
            .pixels()
            .filter(|p| {
                (p[0], p[1], p[2])
                    != (
                        im.get_pixel(0, 48)[0],
                        im.get_pixel(0, 48)[1],
                        im.get_pixel(0, 48)[2],
                    )
            })
            .count();
        assert!(
            covered > 500,
            "{:?} {:?}: nearly empty image",
            o.view,
            o.geometry
        );
    }
}
