//! The gem optics on the GPU (`optics = "gem"`) against the CPU's model of it
//! (`core::optics`, the exact surface sphere-traced through `core::noise`, and a closed-form
//! sphere): a furnace, invisibility at ior 1, a ball lens, every gem preset, and bad
//! environment files refused before any Vulkan work.

use crate::common;

use crate::common::gem_reference::{render_reference, Light, Pinhole, Scene, Sphere};
use glam::Vec3;
use image::RgbaImage;
use std::path::{Path, PathBuf};
use vkcrystal::core::color::linear_to_srgb;
use vkcrystal::core::environment::Environment;
use vkcrystal::core::optics::{
    ExactSurface, GemGeometry, PathLimits, Shape, Surface, GEM_MESH_DETAIL,
};
use vkcrystal::core::params::{EnvironmentSource, Optics};
use vkcrystal::core::renderer::STUDIO_WIDTH;
use vkcrystal::host::headless::{HeadlessOptions, HeadlessRenderer};
use vkcrystal::host::target::Precision;
use vkcrystal::CrystalParams;

/// The orbit camera of `params` as the reference renderer's pinhole.
fn pinhole(params: &CrystalParams) -> Pinhole {
    Pinhole {
        eye: vkcrystal::core::camera::OrbitCamera::from_params(params).position(),
        target: Vec3::ZERO,
        fov_y: params.fov.to_radians(),
    }
}

/// The directional light's highlight as the GPU draws it.
fn light(params: &CrystalParams) -> Option<Light> {
    let color = Vec3::from(params.light_color.to_linear()) * params.specular_strength;
    (color.max_element() > 0.0).then(|| Light {
        dir: Vec3::from(params.light_direction).normalize(),
        color,
        power: params.specular_power,
    })
}

/// Linear radiance to an opaque 8-bit sRGB image (clamped).
fn encode(width: u32, pixels: impl Iterator<Item = Vec3>) -> RgbaImage {
    let pixels: Vec<Vec3> = pixels.collect();
    let height = pixels.len() as u32 / width;
    let byte = |v: f32| (linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0).round() as u8;
    RgbaImage::from_fn(width, height, |x, y| {
        let c = pixels[(y * width + x) as usize];
        image::Rgba([byte(c.x), byte(c.y), byte(c.z), 255])
    })
}

/// The CPU reference of `params` over `env` (the environment behind it): `factor`x`factor`
/// rays per pixel, box-filtered in linear light.
fn reference(
    params: &CrystalParams,
    env: &Environment,
    first: &dyn Surface,
    rest: &dyn Surface,
    size: u32,
    factor: u32,
) -> RgbaImage {
    reference_within(params, env, first, rest, size, factor, None)
}

/// [`reference`] with the tree of paths followed within `limits` (None: the GPU's).
fn reference_within(
    params: &CrystalParams,
    env: &Environment,
    first: &dyn Surface,
    rest: &dyn Surface,
    size: u32,
    factor: u32,
    limits: Option<PathLimits>,
) -> RgbaImage {
    let scene = Scene {
        first,
        rest,
        optics: params.gem_optics(),
        env,
        rotation: params.environment_rotation.to_radians(),
        light: light(params),
        limits,
    };
    let (pixels, _) = render_reference(&scene, &pinhole(params), size, size, factor);
    encode(size, pixels.into_iter())
}

/// The GPU render of `params`, `factor`x`factor` supersampled (the shading samples of the
/// reference's grid of rays) into a half-float target, box-filtered in linear light and then
/// encoded as the reference is.
fn gpu(params: &CrystalParams, size: u32, factor: u32) -> RgbaImage {
    let options = HeadlessOptions {
        supersample: factor,
        precision: Precision::Float16,
        ..common::small(size)
    };
    common::with_context(|ctx| {
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).unwrap();
        renderer.draw(params, &options).unwrap();
        let linear = renderer.read_linear();
        encode(size, linear.pixels().map(|p| Vec3::new(p[0], p[1], p[2])))
    })
}

fn gem_preset(name: &str) -> CrystalParams {
    let params = vkcrystal::core::presets::builtin(name).unwrap().params;
    assert_eq!(params.optics, Optics::Gem, "{name}");
    params
}

/// A uniform environment of `radiance` written as an equirectangular Radiance file.
fn uniform_hdr(dir: &Path, radiance: f32) -> PathBuf {
    let path = dir.join(format!("uniform-{radiance}.hdr"));
    image::Rgb32FImage::from_pixel(64, 32, image::Rgb([radiance; 3]))
        .save(&path)
        .expect("write .hdr");
    path
}

/// Under a uniform environment, with no absorption and no light, a gem of any index gives
/// back exactly what it receives: every pixel equals the environment.
#[test]
fn furnace_a_gem_in_a_uniform_environment_disappears() {
    let dir = common::scratch_dir("gem", "furnace");
    let path = uniform_hdr(&dir, 0.5);
    let options = HeadlessOptions {
        precision: Precision::Float16,
        ..common::small(48)
    };
    common::with_context(|ctx| {
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).unwrap();
        for (ior, dispersion) in [(1.3, 0.0), (1.544, 70.0), (2.417, 20.0)] {
            let params = CrystalParams {
                optics: Optics::Gem,
                environment: EnvironmentSource::File(path.clone()),
                ior,
                dispersion,
                bounces: 8,
                specular_strength: 0.0,
                ..CrystalParams::default()
            };
            renderer.draw(&params, &options).unwrap();
            let image = renderer.read_linear();
            let worst = image
                .pixels()
                .flat_map(|p| p.0[..3].to_vec())
                .map(|v| (v / 0.5 - 1.0).abs())
                .fold(0.0f32, f32::max);
            eprintln!("furnace, ior {ior}, Abbe {dispersion}: worst relative error {worst:.5}");
            assert!(worst < 0.01, "ior {ior}: worst relative error {worst}");
        }
    });
}

/// At ior 1 nothing reflects or bends: with no absorption and no light the render is the
/// environment alone.
#[test]
fn at_ior_one_the_gem_is_invisible() {
    let params = CrystalParams {
        optics: Optics::Gem,
        ior: 1.0,
        specular_strength: 0.0,
        environment_rotation: 40.0,
        ..CrystalParams::default()
    };
    let size = 64;
    let gpu = gpu(&params, size, 2);
    // The environment alone: the reference's rays, all of them missing a crystal of nothing.
    let env = Environment::studio(STUDIO_WIDTH).rounded_to_half();
    let none = Sphere { radius: 0.0 };
    let cpu = reference(&params, &env, &none, &none, size, 2);
    let (map, mean) = common::flip(&cpu, &gpu);
    eprintln!("ior 1 against the environment alone: mean FLIP {mean:.4}");
    if mean > 0.01 {
        common::save_failure("gem-ior-one", &gpu, &map);
        cpu.save(common::output_dir().join("gem-ior-one-truth.png"))
            .unwrap();
    }
    assert!(mean <= 0.01, "mean FLIP {mean}");
}

/// With no displacement the crystal is the unit sphere: the GPU's glass ball matches a ray
/// trace of the closed-form sphere in the same environment.
#[test]
fn a_ball_lens_matches_the_closed_form_sphere() {
    let params = CrystalParams {
        optics: Optics::Gem,
        displacement: 0.0,
        ior: 1.5,
        bounces: 4,
        absorption_color: vkcrystal::core::color::Srgb8::new(0xe8, 0xd8, 0xc8),
        absorption_distance: 2.0,
        camera_distance: 3.2,
        ..CrystalParams::default()
    };
    let size = 64;
    let gpu = gpu(&params, size, 3);
    let env = Environment::studio(STUDIO_WIDTH).rounded_to_half();
    let sphere = Sphere { radius: 1.0 };
    let cpu = reference(&params, &env, &sphere, &sphere, size, 3);
    let (map, mean) = common::flip(&cpu, &gpu);
    eprintln!("ball lens against the closed-form sphere: mean FLIP {mean:.4}");
    if mean > 0.02 {
        common::save_failure("gem-ball-lens", &gpu, &map);
        cpu.save(common::output_dir().join("gem-ball-lens-truth.png"))
            .unwrap();
    }
    assert!(mean <= 0.02, "mean FLIP {mean}");
}

/// The largest mean FLIP allowed between a gem preset's GPU render and the CPU reference at
/// 40x40, both 2x2 samples per pixel on the same grid (measured 0.026 for ruby to 0.034 for
/// diamond). The two first hits differ by rounding (the GPU refines its ray's hit on the mesh
/// onto the exact facet, the CPU sphere-traces the exact field), and paths that part at every
/// meeting carry such differences into whole pixels here and there.
const MAX_FLIP_VS_CPU_REFERENCE: f32 = 0.05;

/// What the GPU's limits on the tree of paths drop (`bounces` meetings a branch, four times as
/// many segments and two more in all, eight waiting branches, a cut at 1/256 of the view ray):
/// the CPU model within them against the same model followed through 64 meetings, 4,096
/// segments, 64 waiting branches and a cut at 1e-6, for the spikiest presets at 32 bounces
/// (measured 0.014 for glass, 0.044 for diamond; at the presets' 4 bounces 0.12 and 0.15).
#[test]
fn the_tree_of_paths_keeps_what_matters_at_32_bounces() {
    let size = 48;
    let env = Environment::studio(STUDIO_WIDTH).rounded_to_half();
    let wide = PathLimits {
        depth: 64,
        segments: 4096,
        stack: 64,
        cut: 1e-6,
    };
    let mut failures = Vec::new();
    for name in ["glass", "diamond"] {
        let params = CrystalParams {
            bounces: 32,
            dispersion: 0.0,
            ..gem_preset(name)
        };
        let surface = ExactSurface::new(Shape::of(&params));
        let geometry = GemGeometry::build(&params, GEM_MESH_DETAIL).unwrap();
        let kept = reference_within(&params, &env, &surface, &geometry, size, 1, None);
        let all = reference_within(&params, &env, &surface, &geometry, size, 1, Some(wide));
        let (map, mean) = common::flip(&all, &kept);
        eprintln!("{name}: mean FLIP of the GPU's limits against wide ones {mean:.4}");
        if mean > 0.05 {
            common::save_failure(&format!("gem-limits-{name}"), &kept, &map);
            failures.push(format!("{name}: {mean:.4}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

/// Every gem preset against the CPU reference of the whole model on the exact surface.
#[test]
fn every_gem_preset_matches_the_cpu_reference() {
    let size = 40;
    let env = Environment::studio(STUDIO_WIDTH).rounded_to_half();
    let mut failures = Vec::new();
    for name in ["diamond", "quartz", "ruby", "glass"] {
        let params = gem_preset(name);
        let gpu = gpu(&params, size, 2);
        let surface = ExactSurface::new(Shape::of(&params));
        let geometry = GemGeometry::build(&params, GEM_MESH_DETAIL).unwrap();
        let cpu = reference(&params, &env, &surface, &geometry, size, 2);
        let (map, mean) = common::flip(&cpu, &gpu);
        eprintln!("{name}: mean FLIP against the CPU reference {mean:.4}");
        if mean > MAX_FLIP_VS_CPU_REFERENCE {
            common::save_failure(&format!("gem-{name}"), &gpu, &map);
            cpu.save(common::output_dir().join(format!("gem-{name}-truth.png")))
                .unwrap();
            failures.push(format!("{name}: {mean:.4}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

/// Bad environment files are bad input (exit 2) naming the file, found before any Vulkan
/// work; the report's model never reads one.
#[test]
fn bad_environment_files_are_refused_naming_them() {
    let dir = common::scratch_dir("gem", "bad-environments");
    let missing = dir.join("missing.hdr");
    let not_an_image = dir.join("notes.hdr");
    std::fs::write(&not_an_image, "not an image").unwrap();
    let square = dir.join("square.hdr");
    image::Rgb32FImage::from_pixel(16, 16, image::Rgb([0.5; 3]))
        .save(&square)
        .unwrap();
    let negative = dir.join("negative.exr");
    let mut texels = image::Rgb32FImage::from_pixel(16, 8, image::Rgb([0.5; 3]));
    texels.put_pixel(3, 2, image::Rgb([0.5, -1.0, 0.5]));
    texels.save(&negative).unwrap();
    let nan = dir.join("nan.exr");
    texels.put_pixel(3, 2, image::Rgb([f32::NAN, 0.5, 0.5]));
    texels.save(&nan).unwrap();
    let out = dir.join("out.png");
    for (file, why) in [
        (&missing, "cannot be read"),
        (&not_an_image, "not a readable image"),
        (&square, "twice as wide"),
        (&negative, "texel (3, 2)"),
        (&nan, "texel (3, 2)"),
    ] {
        let env = format!("environment={}", file.display());
        let result = common::vkcrystal(&[
            "render",
            "--set",
            "optics=gem",
            "--set",
            &env,
            "-o",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{file:?}: {stderr}");
        assert!(
            stderr.contains(&file.display().to_string()) && stderr.contains(why),
            "{file:?}: {stderr}"
        );
        assert!(!out.exists());
    }
    // The report's model has no use for the environment: the same file is not read.
    let env = format!("environment={}", missing.display());
    let result = common::vkcrystal(&[
        "render",
        "--width",
        "32",
        "--height",
        "32",
        "--set",
        &env,
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// A long frame is drawn in pieces (bands of rows, each its own submission): the pieces give
/// exactly the bytes of the frame drawn at once, for a gem (with and without MSAA, and in the
/// tiles of a supersampled render) and for the report's model, and the progress callback
/// hears of every piece up to the whole.
#[test]
fn a_frame_in_pieces_is_the_frame_drawn_at_once() {
    use std::sync::{Arc, Mutex};
    use std::time::Duration;
    use vkcrystal::host::headless::Pieces;
    let diamond = gem_preset("diamond");
    let seed = CrystalParams::default();
    common::with_context(|ctx| {
        let cases = [
            ("diamond, 4 samples", &diamond, 4, 1),
            ("diamond, 1 sample", &diamond, 1, 1),
            ("diamond, supersampled 2x", &diamond, 4, 2),
            ("the report's model", &seed, 4, 1),
        ];
        for (name, params, samples, supersample) in cases {
            let whole_options = HeadlessOptions {
                samples,
                supersample,
                pieces: Pieces::Whole,
                ..common::small(58)
            };
            let mut renderer = HeadlessRenderer::new(&ctx.device, &whole_options).unwrap();
            let whole = renderer.render(params, &whole_options).unwrap();
            for pieces in [
                Pieces::Rects {
                    width: 200,
                    height: 6,
                },
                Pieces::Rects {
                    width: 20,
                    height: 28,
                },
                Pieces::Timed(Duration::ZERO),
            ] {
                let options = HeadlessOptions {
                    pieces,
                    ..whole_options
                };
                // Something else first, so that no pixel of the target is left as it was.
                let other = CrystalParams {
                    background_top: vkcrystal::core::color::Srgb8::new(255, 0, 0),
                    background_bottom: vkcrystal::core::color::Srgb8::new(0, 255, 0),
                    ..seed.clone()
                };
                renderer.render(&other, &whole_options).unwrap();
                let heard = Arc::new(Mutex::new(Vec::new()));
                let log = heard.clone();
                renderer.on_progress(move |done, total| log.lock().unwrap().push((done, total)));
                let drawn = renderer.render(params, &options).unwrap();
                let heard = heard.lock().unwrap().clone();
                let total = (58 * supersample) as u64 * (58 * supersample) as u64;
                // Bands of 8 rows (6 rounded up), pieces of 20x28; Timed(0): a first piece of
                // 2048 pixels, then bands of 4 rows, for a gem, the report's model whole.
                let traced = params.optics == Optics::Gem;
                let least = match pieces {
                    Pieces::Timed(_) if traced => 2,
                    Pieces::Timed(_) => 1,
                    _ => 8,
                };
                assert!(heard.len() >= least, "{name}, {pieces:?}: {heard:?}");
                assert!(
                    heard.windows(2).all(|w| w[0].0 < w[1].0),
                    "{name}, {pieces:?}: {heard:?}"
                );
                assert_eq!(heard.last(), Some(&(total, total)), "{name}, {pieces:?}");
                let differing = whole
                    .pixels()
                    .zip(drawn.pixels())
                    .filter(|(a, b)| a != b)
                    .count();
                assert_eq!(
                    differing, 0,
                    "{name}, {pieces:?}: pixels differ from one draw"
                );
            }
        }
    });
}
