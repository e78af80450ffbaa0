//! Every example in `examples/` is a complete program: each runs here with validation on
//! (`VKCRYSTAL_EXAMPLE_VALIDATION=1`: a missing layer is an error), exits 0, and the pictures
//! it writes show the crystal. `winit_host` runs under its own Xvfb.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The example binaries cargo built beside this test (`cargo test` builds every example).
fn example(name: &str) -> PathBuf {
    let deps = std::env::current_exe().unwrap();
    let path = deps
        .parent()
        .and_then(Path::parent)
        .unwrap()
        .join("examples")
        .join(name);
    assert!(
        path.is_file(),
        "{} is missing: `cargo test` builds the examples (run the whole suite)",
        path.display()
    );
    path
}

fn run(name: &str, args: &[&str], env: &[(&str, &str)]) -> String {
    let out = Command::new(example(name))
        .args(args)
        .env("VKCRYSTAL_EXAMPLE_VALIDATION", "1")
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "{name} exited with {:?}:\n{stderr}",
        out.status
    );
    assert!(
        !stderr.contains("validation"),
        "{name} printed validation messages:\n{stderr}"
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = common::output_dir().join("examples");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

/// Pixels that are clearly crystal-coloured: red (the seed preset) or blue or violet.
fn crystal_pixels(image: &image::RgbaImage) -> usize {
    image
        .pixels()
        .filter(|p| {
            let [r, g, b, _] = p.0.map(i32::from);
            (r > g + 60 && r > 90) || (b > g + 50 && b > 90)
        })
        .count()
}

fn check_picture(path: &Path, width: u32, height: u32, min_crystal: usize) {
    let image = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8();
    assert_eq!(image.dimensions(), (width, height), "{}", path.display());
    let n = crystal_pixels(&image);
    assert!(
        n >= min_crystal,
        "{}: only {n} crystal pixels (at least {min_crystal} expected)",
        path.display()
    );
}

#[test]
fn headless_example_writes_the_crystal() {
    let out = scratch("headless.png");
    run("headless", &[out.to_str().unwrap()], &[]);
    check_picture(&out, 512, 512, 40_000);
}

#[test]
fn ash_host_example_draws_two_crystals_on_its_floor() {
    let out = scratch("ash_host.png");
    run("ash_host", &[out.to_str().unwrap()], &[]);
    check_picture(&out, 640, 400, 15_000);
}

#[test]
fn render_pass_host_example_draws_a_split_screen() {
    let out = scratch("render_pass_host.png");
    run("render_pass_host", &[out.to_str().unwrap()], &[]);
    check_picture(&out, 800, 400, 30_000);
    // Both halves hold a crystal.
    let image = image::open(&out).unwrap().to_rgba8();
    for x0 in [0, 400] {
        let half = image::imageops::crop_imm(&image, x0, 0, 400, 400).to_image();
        assert!(crystal_pixels(&half) > 10_000, "half at x = {x0}");
    }
}

#[test]
fn winit_host_example_runs_frames_under_xvfb() {
    let x = common::XServer::start();
    let stdout = run(
        "winit_host",
        &["--frames", "12"],
        &[("DISPLAY", x.display.as_str())],
    );
    assert!(stdout.contains("12 frames"), "{stdout}");
}

#[test]
fn examples_run_with_no_arguments() {
    // In a scratch folder, as a user would: each writes its default file there.
    let dir = common::output_dir().join("examples-default");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["headless", "ash_host", "render_pass_host"] {
        let status = Command::new(example(name))
            .current_dir(&dir)
            .status()
            .unwrap();
        assert!(status.success(), "{name} without arguments: {status:?}");
        assert!(dir.join(format!("{name}.png")).is_file(), "{name}.png");
    }
}
