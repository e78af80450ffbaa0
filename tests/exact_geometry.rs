//! The rendered geometry against the exact surface (`common::exact`: `core::mesh`'s
//! crease-cut mesh at detail 256, rasterised on the CPU with 16 samples per pixel, sharing
//! nothing with the tessellation or the mesh path): for every preset at 512² and 1024², both
//! geometry paths, the share of the pixels both call fully covered whose normals (the
//! `normals` view against the mean normal of the exact surface over the pixel) differ by more
//! than 20°, and the silhouettes' symmetric difference over their union.

use crate::common;

use common::exact::{
    compare_normals, error_image, exact, exact_msaa_normals, truth_image, truth_mesh,
};
use vkcrystal::host::headless::HeadlessOptions;
use vkcrystal::{CrystalParams, Geometry, View};

/// The presets; `backlit` has the `seed` shape (only its light differs), so its geometry is
/// the same and is not measured twice.
const SHAPES: [&str; 5] = ["seed", "amethyst", "emerald", "ice", "cells"];

const SIZES: [u32; 2] = [512, 1024];

/// The largest wrong-facet share allowed, by geometry, image side and preset (emerald, whose
/// facets are the smallest, last). Measured on lavapipe: see docs/image-quality.md.
fn max_wrong_facet(geometry: Geometry, size: u32, preset: &str) -> f64 {
    let emerald = preset == "emerald";
    match (geometry, size, emerald) {
        (Geometry::Tessellated, 512, false) => 0.0105,
        (Geometry::Tessellated, 512, true) => 0.013,
        (Geometry::Tessellated, _, false) => 0.006,
        (Geometry::Tessellated, _, true) => 0.010,
        (Geometry::Mesh, 512, false) => 0.006,
        (Geometry::Mesh, 512, true) => 0.0115,
        (Geometry::Mesh, _, false) => 0.004,
        (Geometry::Mesh, _, true) => 0.0085,
    }
}

/// The largest silhouette XOR / union allowed, by image side.
fn max_silhouette_xor(size: u32) -> f64 {
    if size <= 512 {
        0.003
    } else {
        0.0015
    }
}

/// Both geometries of `preset` at each of [`SIZES`] against the exact surface. One test a shape
/// (in the module below), so that they spread over the cores.
fn both_geometries_are_the_exact_surface(preset: &str) {
    let mut failures = Vec::new();
    let params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
    let mesh = truth_mesh(&params);
    for size in SIZES {
        let truth = exact(&params, &mesh, size, size);
        for geometry in [Geometry::Tessellated, Geometry::Mesh] {
            let options = HeadlessOptions {
                width: size,
                height: size,
                view: View::Normals,
                transparent_background: true,
                geometry,
                ..Default::default()
            };
            let image = common::render(&params, &options);
            let err = compare_normals(&image, &truth);
            let name = format!("{} {preset} {size}", geometry.name());
            eprintln!(
                "{name}: wrong facet {:.2} %, silhouette XOR {:.3} %",
                err.wrong_facet * 100.0,
                err.silhouette_xor * 100.0
            );
            let (wrong, xor) = (
                max_wrong_facet(geometry, size, preset),
                max_silhouette_xor(size),
            );
            if err.wrong_facet > wrong || err.silhouette_xor > xor {
                let dir = common::output_dir();
                let file = format!("exact-{}-{preset}-{size}", geometry.name());
                image.save(dir.join(format!("{file}-normals.png"))).unwrap();
                truth_image(&truth)
                    .save(dir.join(format!("{file}-truth.png")))
                    .unwrap();
                error_image(&image, &truth)
                    .save(dir.join(format!("{file}-errors.png")))
                    .unwrap();
                failures.push(format!(
                    "{name}: wrong facet {:.4} (at most {wrong}), XOR {:.4} (at most {xor})",
                    err.wrong_facet, err.silhouette_xor
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

mod both_geometries_are_the_exact_surface_for_every_preset {
    each_preset!(both_geometries_are_the_exact_surface, SHAPES: seed, amethyst, emerald, ice, cells);
}

/// The measure itself: the exact mesh drawn with 4 samples per pixel (as MSAA places them)
/// agrees with the 16-sample ground truth on all but the pixels 4 samples cannot resolve: the
/// floor under the bounds above.
#[test]
fn the_measure_sees_four_samples_of_exact_geometry_as_nearly_right() {
    let params: CrystalParams = vkcrystal::core::presets::builtin("seed").unwrap().params;
    let mesh = truth_mesh(&params);
    let truth = exact(&params, &mesh, 512, 512);
    let err = compare_normals(&exact_msaa_normals(&params, &mesh, 512, 512), &truth);
    eprintln!(
        "exact mesh, 4 samples, seed 512: wrong facet {:.2} %, silhouette XOR {:.3} %",
        err.wrong_facet * 100.0,
        err.silhouette_xor * 100.0
    );
    assert!(err.wrong_facet < 0.008, "{err:?}");
    assert!(err.silhouette_xor < 0.004, "{err:?}");
}

/// `CrystalRenderer::use_mesh`, which draws the shaded ground truth: the icosphere given
/// through it renders the image the built-in icosphere of that level does, byte for byte; a
/// coarser sphere given for a level is what that level then draws; a level that has a mesh
/// and indices out of range are refused.
#[test]
fn use_mesh_draws_the_mesh_it_is_given() {
    use vkcrystal::host::headless::HeadlessRenderer;
    let at = |level: u32| CrystalParams {
        tessellation: level,
        ..CrystalParams::default()
    };
    let options = HeadlessOptions {
        geometry: Geometry::Mesh,
        ..common::small(256)
    };
    let sphere = vkcrystal::core::geometry::icosphere(24);
    let coarse = vkcrystal::core::geometry::icosphere(6);
    let (given, coarse_at_30) = common::with_context(|ctx| {
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).unwrap();
        // The headless host keeps only the level it draws: give each mesh before its render.
        let core = renderer.renderer_mut();
        core.use_mesh(30, &coarse.positions, &coarse.indices)
            .unwrap();
        let coarse_at_30 = renderer.render(&at(30), &options).unwrap();
        let core = renderer.renderer_mut();
        assert!(core.use_mesh(24, &sphere.positions, &[0, 1]).is_err());
        assert!(core
            .use_mesh(24, &sphere.positions, &[0, 1, 1 << 30])
            .is_err());
        core.use_mesh(24, &sphere.positions, &sphere.indices)
            .unwrap();
        let again = core.use_mesh(24, &sphere.positions, &sphere.indices);
        assert!(again.is_err(), "a second mesh for one level");
        (renderer.render(&at(24), &options).unwrap(), coarse_at_30)
    });
    assert!(
        given == common::render(&at(24), &options),
        "the given icosphere renders differently"
    );
    assert!(
        coarse_at_30 != common::render(&at(30), &options),
        "level 30 drew its own icosphere, not the mesh it was given"
    );
}
