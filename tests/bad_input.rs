//! Every bad-input rule: a clear message naming the culprit and exit code 2, never a panic.
use std::process::{Command, Output};

/// Runs the binary with `args`.
pub fn vkcrystal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vkcrystal"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run vkcrystal")
}

/// Runs `render` with `args` into a scratch file; expects exit code 2 and `needles` in stderr.
fn expect_bad(args: &[&str], needles: &[&str]) {
    let out_path = std::env::temp_dir().join(format!("vkcrystal-bad-{}.png", std::process::id()));
    let mut full = vec!["render", "-o", out_path.to_str().unwrap()];
    for side in ["--width", "--height"] {
        if !args.iter().any(|a| a.starts_with(side)) {
            full.extend_from_slice(&[side, "32"]);
        }
    }
    full.extend_from_slice(args);
    let out = vkcrystal(&full);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: exit {:?}, stderr: {stderr}",
        out.status
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: stderr lacks '{n}': {stderr}");
    }
}

fn preset_file(name: &str, text: &str) -> String {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("presets");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn out_of_range_values() {
    expect_bad(
        &["--set", "color_blend=1.5"],
        &["color_blend", "out of range"],
    );
    expect_bad(
        &["--set", "cell_density=0"],
        &["cell_density", "out of range"],
    );
    expect_bad(&["--set", "displacement=-0.1"], &["displacement"]);
    expect_bad(&["--set", "translucency=0.96"], &["translucency"]);
    expect_bad(&["--set", "transparency=2"], &["transparency"]);
    expect_bad(&["--set", "specular_power=0"], &["specular_power"]);
    expect_bad(&["--set", "tessellation=0"], &["tessellation"]);
    expect_bad(&["--set", "fov=200"], &["fov"]);
    expect_bad(&["--set", "camera_pitch=95"], &["camera_pitch"]);
    expect_bad(&["--set", "camera_distance=0.5"], &["camera_distance"]);
    expect_bad(&["--set", "seed=-1"], &["seed"]);
    expect_bad(&["--set", "seed=4294967296"], &["seed"]);
}

#[test]
fn nan_and_infinity() {
    expect_bad(&["--set", "displacement=NaN"], &["displacement", "finite"]);
    expect_bad(&["--set", "cell_density=inf"], &["cell_density", "finite"]);
    expect_bad(
        &["--set", "light_direction=1,nan,0"],
        &["light_direction", "finite"],
    );
    let path = preset_file("nan.toml", "displacement = nan\n");
    expect_bad(
        &["--preset", &path],
        &["nan.toml", "line 1", "displacement", "finite"],
    );
}

#[test]
fn unknown_keys_suggest_the_nearest_name() {
    expect_bad(
        &["--set", "displacment=0.3"],
        &["displacment", "did you mean 'displacement'"],
    );
    expect_bad(
        &["--set", "cell_densty=2"],
        &["did you mean 'cell_density'"],
    );
    let path = preset_file("unknown.toml", "cell_density = 2.0\ntransparancy = 0.5\n");
    expect_bad(
        &["--preset", &path],
        &["unknown.toml", "line 2", "did you mean 'transparency'"],
    );
}

#[test]
fn malformed_values() {
    expect_bad(&["--set", "main_color=#12345"], &["main_color", "#rrggbb"]);
    expect_bad(&["--set", "main_color=red"], &["main_color"]);
    expect_bad(&["--set", "base_color=#zz0000"], &["base_color"]);
    expect_bad(
        &["--set", "color_mode=rainbow"],
        &["color_mode", "blend, noise or cells"],
    );
    expect_bad(
        &["--set", "light_direction=1,2"],
        &["light_direction", "three"],
    );
    expect_bad(
        &["--set", "light_direction=0,0,0"],
        &["light_direction", "zero"],
    );
    expect_bad(
        &["--set", "tessellation=2.5"],
        &["tessellation", "whole number"],
    );
    expect_bad(&["--set", "displacement"], &["KEY=VALUE"]);
    let path = preset_file("colour.toml", "main_color = 12\n");
    expect_bad(
        &["--preset", &path],
        &["colour.toml", "main_color", "colour"],
    );
}

#[test]
fn broken_preset_files() {
    let path = preset_file("broken.toml", "cell_density = 2.0\ndisplacement = = 3\n");
    expect_bad(
        &["--preset", &path],
        &["broken.toml", "malformed TOML", "line 2"],
    );
    let path = preset_file(
        "unclosed.toml",
        "description = \"unclosed\ncell_density = 1.0\n",
    );
    expect_bad(
        &["--preset", &path],
        &["unclosed.toml", "malformed TOML", "line 1"],
    );
    expect_bad(
        &["--preset", "no/such/file.toml"],
        &["no/such/file.toml", "cannot read"],
    );
    expect_bad(&["--preset", "nosuchpreset"], &["nosuchpreset", "built in"]);
}

#[test]
fn impossible_image_sizes() {
    expect_bad(&["--width", "0"], &["--width"]);
    expect_bad(&["--height=-5"], &["--height"]);
    expect_bad(&["--width", "abc"], &["--width"]);
    // Beyond maxImageDimension2D: refused before any allocation.
    expect_bad(
        &["--width", "1000000"],
        &["1000000x32", "maxImageDimension2D"],
    );
    expect_bad(&["--samples", "3"], &["--samples"]);
}

#[test]
fn tessellation_above_the_device_limit_is_an_error_not_a_clamp() {
    expect_bad(
        &["--set", "tessellation=200"],
        &["tessellation = 200", "limit"],
    );
}

#[test]
fn supersample_out_of_range() {
    expect_bad(&["--supersample", "0"], &["--supersample", "1..=4"]);
    expect_bad(&["--supersample", "5"], &["--supersample", "1..=4"]);
    expect_bad(&["--supersample", "two"], &["--supersample"]);
}
