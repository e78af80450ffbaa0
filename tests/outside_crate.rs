//! What an embedding program gets, checked on every run: a crate outside this repository that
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

/// Runs cargo in `dir`; returns its stdout and stderr.
fn cargo_output(dir: &Path, target: &Path, args: &[&str]) -> (String, String) {
    let out = Command::new(env!("CARGO"))
        .args(args)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        // Nothing of this repository's build reaches the outside crate.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("RUSTC_WORKSPACE_WRAPPER")
        .env_remove("CLIPPY_ARGS")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "cargo {args:?} in {} failed:\n{stderr}",
        dir.display()
    );
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr.into_owned(),
    )
}

fn cargo(dir: &Path, target: &Path, args: &[&str]) -> String {
    cargo_output(dir, target, args).0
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

# Built once a run from nothing: no debug information, which nothing here reads.
[profile.dev]
debug = false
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
    std::fs::create_dir_all(dir.join("src/bin")).unwrap();
    std::fs::write(dir.join("src/bin/snippet.rs"), snippet_program()).unwrap();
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
    // The lean core, the host and the snippet compile without a warning (CI lints the lean core
    // with the presets on).
    let (_, stderr) = cargo_output(&dir, &target, &["build", "--offline", "--quiet"]);
    assert!(
        !stderr.contains("warning"),
        "the lean core builds with warnings:\n{stderr}"
    );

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
    let out = Command::new(target.join("debug/snippet"))
        .env("VKCRYSTAL_EXAMPLE_VALIDATION", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the embedding snippet failed:\n{}{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let crystal: usize = stdout
        .trim()
        .parse()
        .expect("the snippet prints its crystal pixels");
    assert!(
        crystal > 5_000,
        "the embedding snippet drew {crystal} crystal pixels"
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

/// The lines of the first Rust block after `heading` in `text` (Markdown, or `//! ` doc lines
/// with rustdoc's hidden `# ` lines left out): what a reader sees.
fn shown_block(text: &str, heading: &str, fence: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.contains(heading))
        .unwrap_or_else(|| panic!("no {heading:?}"));
    let open = at
        + lines[at..]
            .iter()
            .position(|l| *l == fence)
            .unwrap_or_else(|| panic!("no {fence:?} after {heading:?}"));
    let mut shown = Vec::new();
    for line in &lines[open + 1..] {
        let line = line
            .strip_prefix("//! ")
            .or_else(|| line.strip_prefix("//!"))
            .unwrap_or(line);
        if line == "```" {
            return shown.join("\n");
        }
        if line != "#" && !line.starts_with("# ") {
            shown.push(line);
        }
    }
    panic!("the block after {heading:?} does not end");
}

/// The crate-root embedding example as the crate docs, the README and the guide show it (one
/// text, the same in all three), as a program: its free names (the host's instance, physical device, device,
/// enabled features, allocator, command buffer and extent) are a function's parameters, and
/// `main` calls it on a plain-ash host inside dynamic rendering, submits, reads back and
/// prints the crystal's pixel count; any validation message fails it.
fn snippet_program() -> String {
    let read = |file: &str| std::fs::read_to_string(Path::new(ROOT).join(file)).unwrap();
    let docs = shown_block(
        &read("src/lib.rs"),
        "# Embedding: your device, your allocator, your command buffer",
        "//! ```no_run",
    );
    let readme = shown_block(
        &read("README.md"),
        "## Embedding vkcrystal in your renderer",
        "```rust",
    );
    assert_eq!(
        docs, readme,
        "the README's embedding snippet is not the crate docs' example"
    );
    let guide = shown_block(
        &read("docs/embedding.md"),
        "# Embedding vkcrystal in your renderer",
        "```rust",
    );
    assert_eq!(
        docs, guide,
        "the guide's embedding snippet is not the crate docs' example"
    );
    format!(
        r#"#[path = "../support/mod.rs"]
mod support;

use vkcrystal::ash;

// The snippet's `use std::sync::{{Arc, Mutex}}` serves the signature its docs hide; this one
// is written out in full.
#[allow(clippy::too_many_arguments, unused_imports)]
fn snippet(
    instance: &ash::Instance,
    physical: ash::vk::PhysicalDevice,
    device: &ash::Device,
    enabled_features: ash::vk::PhysicalDeviceFeatures,
    allocator: std::sync::Arc<std::sync::Mutex<gpu_allocator::vulkan::Allocator>>,
    command_buffer: ash::vk::CommandBuffer,
    extent: ash::vk::Extent2D,
) -> Result<vkcrystal::CrystalRenderer, vkcrystal::Error> {{
{docs}
    Ok(crystal)
}}

fn main() {{
    use ash::vk;
    use vk::{{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S}};
    let host = support::Host::new(&[], false).expect("the host");
    let extent = vk::Extent2D {{ width: 256, height: 256 }};
    let one = vk::SampleCountFlags::TYPE_1;
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let color = host.image(extent, vk::Format::B8G8R8A8_SRGB, usage, one).unwrap();
    let depth_usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
    let depth = host.image(extent, vk::Format::D32_SFLOAT, depth_usage, one).unwrap();
    let readback = host.readback(256 * 256 * 4).unwrap();
    let mut crystal = None;
    host.run_once(|cmd| {{
        let attachment = (
            L::COLOR_ATTACHMENT_OPTIMAL,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
        );
        let undefined = (L::UNDEFINED, S::NONE, A::NONE);
        host.barrier(cmd, &color, undefined, attachment);
        let depth_attachment_state = (
            L::DEPTH_ATTACHMENT_OPTIMAL,
            S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
            A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
        );
        host.barrier(cmd, &depth, undefined, depth_attachment_state);
        let colors = [vk::RenderingAttachmentInfo::default()
            .image_view(color.view)
            .image_layout(L::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)];
        let depth_info = vk::RenderingAttachmentInfo::default()
            .image_view(depth.view)
            .image_layout(L::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue {{
                depth_stencil: vk::ClearDepthStencilValue {{ depth: 1.0, stencil: 0 }},
            }});
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D {{ offset: vk::Offset2D::default(), extent }})
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth_info);
        // SAFETY: the attachments are in the layouts the barriers put them in.
        unsafe {{ host.device.cmd_begin_rendering(cmd, &rendering) }};
        crystal = Some(
            snippet(
                &host.instance,
                host.physical,
                &host.device,
                host.enabled_features,
                host.allocator(),
                cmd,
                extent,
            )
            .map_err(|e| e.to_string())?,
        );
        // SAFETY: ends the rendering begun above.
        unsafe {{ host.device.cmd_end_rendering(cmd) }};
        host.barrier(cmd, &color, attachment, (L::TRANSFER_SRC_OPTIMAL, S::COPY, A::TRANSFER_READ));
        host.copy_to(cmd, &color, &readback);
        Ok(())
    }})
    .expect("the snippet's frame");
    // B8G8R8A8: the default crystal is red.
    let red = readback
        .bytes()
        .chunks_exact(4)
        .filter(|p| p[2] as i32 > p[1] as i32 + 60 && p[2] > 90)
        .count();
    drop(crystal);
    host.destroy_readback(readback);
    host.destroy_image(color);
    host.destroy_image(depth);
    host.check_messages().expect("no validation messages");
    println!("{{red}}");
}}
"#
    )
}
