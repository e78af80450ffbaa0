//! The GPU noise (the `noise` view) equals the CPU reference at sampled pixels.

use crate::common;

use glam::{Vec3, Vec4};
use vkcrystal::core::camera::OrbitCamera;
use vkcrystal::core::params::crystal_radius;
use vkcrystal::host::headless::HeadlessOptions;
use vkcrystal::{CrystalParams, Geometry, View};

fn check(geometry: Geometry, sets: &[&str]) {
    let size = 256u32;
    let mut params = CrystalParams::default();
    for s in sets {
        params.apply_assignment(s).unwrap();
    }
    let options = HeadlessOptions {
        view: View::Noise,
        samples: 1,
        geometry,
        ..common::small(size)
    };
    let image = common::render(&params, &options);

    let camera = OrbitCamera::from_params(&params);
    let inverse = camera.view_proj(1.0, crystal_radius(&params)).inverse();
    let eye = camera.position();
    let (mut checked, mut bad, mut worst) = (0, 0, 0i32);
    for py in (4..size).step_by(5) {
        for px in (4..size).step_by(5) {
            let ndc_x = (px as f32 + 0.5) / size as f32 * 2.0 - 1.0;
            let ndc_y = (py as f32 + 0.5) / size as f32 * 2.0 - 1.0;
            let far = inverse * Vec4::new(ndc_x, ndc_y, 1.0, 1.0);
            let dir = (far.truncate() / far.w - eye).normalize();
            // Ray against the unit sphere.
            let b = eye.dot(dir);
            let disc = b * b - (eye.length_squared() - 1.0);
            if disc <= 0.0 {
                continue;
            }
            let hit: Vec3 = eye + dir * (-b - disc.sqrt());
            if hit.normalize().dot(-dir) < 0.35 {
                continue; // grazing: the faceted sphere and the true one part here
            }
            let p = hit.normalize();
            let f1 =
                vkcrystal::core::noise::voronoi((p * params.cell_density).to_array(), params.seed)
                    .f1;
            let expected = (f1.clamp(0.0, 1.0) * 255.0).round() as i32;
            let actual = image.get_pixel(px, py)[0] as i32;
            let err = (actual - expected).abs();
            worst = worst.max(err);
            checked += 1;
            if err > 2 {
                bad += 1;
            }
        }
    }
    assert!(
        checked > 400,
        "only {checked} sampled pixels hit the sphere"
    );
    assert!(
        bad * 100 <= checked,
        "{bad} of {checked} pixels differ from the CPU noise by more than 2/255 (worst {worst})"
    );
}

#[test]
fn gpu_noise_matches_cpu_reference_tessellated() {
    check(Geometry::Tessellated, &[]);
}

#[test]
fn gpu_noise_matches_cpu_reference_mesh_other_seed() {
    check(Geometry::Mesh, &["seed=12345", "cell_density=6.5"]);
}
