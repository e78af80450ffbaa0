//! The issue's "done means", checked on every run: a crate outside this repository that
//! depends on vkcrystal by path with `default-features = false` builds with none of the
//! application's dependencies (no shaderc: no shader toolchain; no winit, egui, plotters,
//! notify, signal-hook, clap) and draws the crystal into its own device with its own allocator.
//! The crate is the `ash_host` example, copied out; it builds offline against the versions in
//! this repository's Cargo.lock, in a target folder of its own kept between runs.

use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn copy(from: &str, to: &Path) {
    std::fs::create_dir_all(to.parent().unwrap()).unwrap();
    std::fs::copy(Path::new(ROOT).join(from), to)
        .unwrap_or_else(|e| panic!("{from} -> {}: {e}", to.display()));
}

fn cargo(dir: &Path, target: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO"))
        .args(args)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        // Nothing of this repository's build reaches the outside crate.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "cargo {args:?} in {} failed:\n{stderr}",
        dir.display()
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn an_outside_crate_builds_the_lean_core_and_draws_with_its_own_device() {
    let scratch = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("outside-crate");
    let dir = scratch.join("host");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            r#"[package]
name = "outside-host"
version = "0.1.0"
edition = "2021"
publish = false

[workspace]

[dependencies]
vkcrystal = {{ path = "{ROOT}", default-features = false }}
ash = "0.38"
gpu-allocator = {{ version = "0.28", default-features = false, features = ["std", "vulkan"] }}
glam = "0.30"
image = {{ version = "0.25", default-features = false, features = ["png"] }}
"#
        ),
    )
    .unwrap();
    copy("Cargo.lock", &dir.join("Cargo.lock"));
    copy("examples/ash_host.rs", &dir.join("src/main.rs"));
    for file in ["mod.rs", "floor.rs", "resources.rs"] {
        copy(
            &format!("examples/support/{file}"),
            &dir.join("src/support").join(file),
        );
    }
    for stage in ["vert", "frag"] {
        let name = format!("floor.{stage}.spv");
        copy(
            &format!("examples/shaders/{name}"),
            &dir.join("src/shaders").join(&name),
        );
    }
    let target = scratch.join("target");

    let tree = cargo(
        &dir,
        &target,
        &[
            "tree",
            "--offline",
            "-e",
            "normal,build",
            "--prefix",
            "none",
        ],
    );
    for banned in [
        "shaderc",
        "winit",
        "egui",
        "plotters",
        "notify",
        "signal-hook",
        "clap",
        "toml",
        "serde",
        "tempfile",
    ] {
        assert!(
            !tree.lines().any(|l| l.starts_with(banned)),
            "the lean core pulls in {banned}:\n{tree}"
        );
    }
    cargo(&dir, &target, &["build", "--offline", "--quiet"]);

    let png = scratch.join("outside.png");
    let _ = std::fs::remove_file(&png);
    let out = Command::new(target.join("debug/outside-host"))
        .arg(&png)
        .env("VKCRYSTAL_EXAMPLE_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the outside host failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&png).unwrap().to_rgba8();
    let red = image
        .pixels()
        .filter(|p| p[0] as i32 > p[1] as i32 + 60 && p[0] > 90)
        .count();
    assert!(
        red > 5_000,
        "the outside host's picture shows {red} crystal pixels"
    );
}
