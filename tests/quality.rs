//! The default quality (adaptive tessellation with snapped creases, the edge distance from the
//! vertices' candidate sites) against the reference quality (the original's approach: uniform
//! tessellation at the highest level and the exact noise in every fragment), at 1280x720:
//! close enough that the fast path is the same crystal.
//!
//! And the default render against the exact surface shaded, for every preset at 512x512 and
//! 1024x1024 (a supersampled render of the same geometry would share its errors). The
//! geometry itself is held to the exact surface by tests/exact_geometry.rs.

use crate::common;

use vkcrystal::host::headless::HeadlessOptions;
use vkcrystal::{CrystalParams, Quality};

/// The largest mean FLIP allowed between the two qualities. The default's creases and contours
/// are now where the exact surface has them, the reference's where its level-64 chords put
/// them: the bound holds both to one crystal, not to one set of chords.
const MAX_MEAN_FLIP: f32 = 0.026;

/// The presets, each tested.
const PRESETS: [&str; 6] = ["seed", "amethyst", "emerald", "ice", "cells", "backlit"];

/// The largest mean FLIP allowed between a default render and the exact surface shaded
/// (`common::exact::exact_shaded`), by image side. docs/image-quality.md has the measured
/// values: the largest, `backlit`'s, is 0.0141 and 0.01004 on the machine of that table, and
/// 0.01431 and 0.01034 on another 2-core lavapipe machine (every preset 3 to 7 % higher there
/// at 1024², with shaders that render bit for bit the table's images on the table's machine:
/// lavapipe compiles them for the CPU it runs on).
const MAX_FLIP_VS_EXACT: [(u32, f32); 2] = [(512, 0.015), (1024, 0.0106)];

/// The default render of `preset` at each size of [`MAX_FLIP_VS_EXACT`] against the exact surface
/// shaded. One test a preset (in the module below), so that they spread over the cores.
fn matches_the_exact_surface_shaded(preset: &str) {
    let mut failures = Vec::new();
    let sizes = MAX_FLIP_VS_EXACT.map(|(size, _)| size);
    let params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
    let truths = common::exact::exact_shaded(&params, &sizes);
    for ((size, bound), truth) in MAX_FLIP_VS_EXACT.into_iter().zip(truths) {
        let image = common::render(&params, &common::small(size));
        let (map, mean) = common::flip(&truth, &image);
        eprintln!("{preset} {size}x{size}: mean FLIP against the exact surface {mean:.5}");
        if mean > bound {
            common::save_failure(&format!("exact-{preset}-{size}"), &image, &map);
            truth
                .save(common::output_dir().join(format!("exact-{preset}-{size}-truth.png")))
                .unwrap();
            failures.push(format!("{preset} at {size}: {mean:.4} > {bound}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

mod default_render_matches_the_exact_surface_shaded {
    each_preset!(matches_the_exact_surface_shaded, PRESETS: seed, amethyst, emerald, ice, cells, backlit);
}

#[test]
fn default_quality_matches_reference_within_flip_bound() {
    let mut failures = Vec::new();
    for preset in PRESETS {
        let params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
        let fast = HeadlessOptions {
            width: 1280,
            height: 720,
            ..Default::default()
        };
        let reference = HeadlessOptions {
            quality: Quality::Reference,
            ..fast
        };
        let images = common::render_all(&[(params.clone(), fast)]);
        let refs = common::render_all(&[(params, reference)]);
        let (map, mean) = common::flip(&refs[0], &images[0]);
        eprintln!("{preset}: mean FLIP default vs reference {mean:.4}");
        if mean > MAX_MEAN_FLIP {
            common::save_failure(&format!("quality-{preset}"), &images[0], &map);
            failures.push(format!("{preset}: {mean:.4} > {MAX_MEAN_FLIP}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

/// A supersampled render is made of tiles (at most 2048 pixels a side): 600x400 at 4x is
/// 2400x1600, a full tile and a partial one. Against one render of the whole 2400x1600 image,
/// filtered here the same way, only the rasterizer's rounding along triangle edges may differ
/// (the sky gradient and the crystal continue across the tile seam).
#[test]
fn supersampled_tiles_match_one_large_render() {
    let params: CrystalParams = vkcrystal::core::presets::builtin("seed").unwrap().params;
    let tiled = HeadlessOptions {
        width: 600,
        height: 400,
        supersample: 4,
        ..Default::default()
    };
    let whole = HeadlessOptions {
        width: 2400,
        height: 1600,
        ..Default::default()
    };
    let tiled_image = common::render(&params, &tiled);
    let big = common::render(&params, &whole);
    let linear = |b: u8| vkcrystal::core::color::srgb_to_linear(b as f32 / 255.0);
    let filtered = image::RgbaImage::from_fn(600, 400, |x, y| {
        let mut sum = [0.0f32; 3];
        for j in 0..4 {
            for i in 0..4 {
                let p = big.get_pixel(x * 4 + i, y * 4 + j);
                for c in 0..3 {
                    sum[c] += linear(p[c]);
                }
            }
        }
        let byte =
            |v: f32| (vkcrystal::core::color::linear_to_srgb(v / 16.0) * 255.0).round() as u8;
        image::Rgba([byte(sum[0]), byte(sum[1]), byte(sum[2]), 255])
    });
    let (map, mean) = common::flip(&filtered, &tiled_image);
    eprintln!("tiled 4x against one 2400x1600 render: mean FLIP {mean:.5}");
    if mean > 0.001 {
        common::save_failure("supersampled-tiles", &tiled_image, &map);
    }
    assert!(
        mean <= 0.001,
        "tiled supersampling differs: mean FLIP {mean:.5}"
    );
    // The seam column (x = 512 in the output: pixel 2048 of the whole) is no worse than the rest.
    let values = map.to_vec();
    let seam: f32 = (0..400).map(|y| values[y * 600 + 512]).sum::<f32>() / 400.0;
    assert!(
        seam <= 0.01,
        "the tile seam shows: mean FLIP {seam:.4} along it"
    );
}

/// With a transparent background the supersampled image has straight alpha like the plain
/// one: composited over grey, the two agree as closely as two antialiasing levels can, and
/// the background stays fully transparent.
#[test]
fn supersampled_transparent_background_has_straight_alpha() {
    let params: CrystalParams = vkcrystal::core::presets::builtin("seed").unwrap().params;
    let plain = HeadlessOptions {
        width: 256,
        height: 256,
        transparent_background: true,
        ..Default::default()
    };
    let supersampled = HeadlessOptions {
        supersample: 2,
        ..plain
    };
    let over_grey = |image: &image::RgbaImage| {
        use vkcrystal::core::color::{linear_to_srgb, srgb_to_linear};
        image::RgbaImage::from_fn(256, 256, |x, y| {
            let p = image.get_pixel(x, y);
            let a = p[3] as f32 / 255.0;
            let c = |v: u8| {
                let lin = srgb_to_linear(v as f32 / 255.0) * a + 0.2 * (1.0 - a);
                (linear_to_srgb(lin) * 255.0).round() as u8
            };
            image::Rgba([c(p[0]), c(p[1]), c(p[2]), 255])
        })
    };
    let a = common::render(&params, &plain);
    let b = common::render(&params, &supersampled);
    assert_eq!(
        b.get_pixel(0, 0)[3],
        0,
        "the background must stay transparent"
    );
    assert_eq!(b.get_pixel(128, 128)[3], a.get_pixel(128, 128)[3]);
    let (_, mean) = common::flip(&over_grey(&a), &over_grey(&b));
    eprintln!("transparent, plain against 2x supersampled, over grey: mean FLIP {mean:.4}");
    assert!(mean <= 0.03, "mean FLIP {mean:.4}");
}
