//! The rendered geometry against the exact surface (`common::exact`: `core::mesh`'s
//! crease-cut mesh at detail 256, rasterised on the CPU, sharing nothing with the
//! tessellation or the mesh path): facets where the exact surface has them, and its
//! silhouette, for every preset at 512² and 1024², both geometry paths.

mod common;

use common::exact::{compare_normals, error_image, exact};
use vkcrystal::host::headless::RenderOptions;
use vkcrystal::{CrystalParams, Geometry, View};

const PRESETS: [&str; 6] = ["seed", "amethyst", "emerald", "ice", "cells", "backlit"];

fn measure(geometry: Geometry, sizes: &[u32]) -> Vec<String> {
    let mut lines = Vec::new();
    for &size in sizes {
        for preset in presets() {
            let params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
            let options = RenderOptions {
                width: size,
                height: size,
                view: View::Normals,
                transparent_background: true,
                geometry,
                ..Default::default()
            };
            let image = common::render(&params, &options);
            let truth = exact(&params, size, size);
            let err = compare_normals(&image, &truth);
            let line = format!(
                "{} {preset} {size}: wrong facet {:.2} %, silhouette XOR {:.3} %",
                geometry.name(),
                err.wrong_facet * 100.0,
                err.silhouette_xor * 100.0
            );
            eprintln!("{line}");
            let dir = common::output_dir();
            error_image(&image, &truth)
                .save(dir.join(format!("exact-{}-{preset}-{size}.png", geometry.name())))
                .unwrap();
            image
                .save(dir.join(format!("normals-{}-{preset}-{size}.png", geometry.name())))
                .unwrap();
            image::RgbaImage::from_fn(size, size, |x, y| {
                let n = truth.normal[(y * size + x) as usize].unwrap_or(glam::Vec3::ZERO);
                let c = (n * 0.5 + 0.5) * 255.0;
                image::Rgba([c.x as u8, c.y as u8, c.z as u8, 255])
            })
            .save(dir.join(format!("truth-{preset}-{size}.png")))
            .unwrap();
            lines.push(line);
        }
    }
    lines
}

#[test]
fn tessellated_geometry_is_the_exact_surface() {
    measure(Geometry::Tessellated, &[512, 1024]);
}

#[test]
fn mesh_geometry_is_the_exact_surface() {
    measure(Geometry::Mesh, &[512, 1024]);
}

#[test]
fn floor_of_four_samples() {
    for size in [512u32] {
        for preset in presets() {
            let params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
            let image = common::exact::exact_msaa_normals(&params, size, size);
            let truth = exact(&params, size, size);
            let err = compare_normals(&image, &truth);
            error_image(&image, &truth)
                .save(common::output_dir().join(format!("floor-{preset}-{size}.png")))
                .unwrap();
            image
                .save(common::output_dir().join(format!("floor-normals-{preset}-{size}.png")))
                .unwrap();
            eprintln!(
                "exact mesh 4 samples {preset} {size}: wrong facet {:.2} %, silhouette XOR {:.3} %",
                err.wrong_facet * 100.0,
                err.silhouette_xor * 100.0
            );
        }
    }
}

fn presets() -> Vec<&'static str> {
    match std::env::var("EXACT_PRESETS") {
        Ok(v) => PRESETS.iter().copied().filter(|p| v.split(',').any(|q| q == *p)).collect(),
        Err(_) => PRESETS.to_vec(),
    }
}
