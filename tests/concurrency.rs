//! Threads and processes: two headless renderers on one device render from two threads (the
//! queue is locked for each submission), and four `vkcrystal render` processes write into one
//! folder at once: every image correct, zero validation messages.

use crate::common;

use std::path::PathBuf;
use std::process::Command;
use vkcrystal::host::headless::{HeadlessOptions, HeadlessRenderer};

const BIN: &str = env!("CARGO_BIN_EXE_vkcrystal");

/// The report-model presets (the gem's pipelines take lavapipe seconds each to compile; what
/// this tests is the sharing of one device and one folder).
fn presets() -> Vec<(String, vkcrystal::CrystalParams)> {
    vkcrystal::core::presets::BUILTIN
        .iter()
        .map(|(name, _)| {
            let p = vkcrystal::core::presets::builtin(name).expect("built in");
            (name.to_string(), p.params)
        })
        .filter(|(_, p)| p.optics == vkcrystal::core::params::Optics::Report)
        .collect()
}

#[test]
fn two_renderers_on_two_threads_share_one_device() {
    let options = HeadlessOptions {
        width: 80,
        height: 80,
        ..Default::default()
    };
    // What each preset looks like, rendered alone.
    let expected: Vec<image::RgbaImage> = common::with_context(|ctx| {
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).unwrap();
        presets()
            .iter()
            .map(|(_, p)| renderer.render(p, &options).unwrap())
            .collect()
    });
    common::with_context(|ctx| {
        std::thread::scope(|scope| {
            let workers: Vec<_> = (0..2)
                .map(|t| {
                    let device = ctx.device.clone();
                    let expected = &expected;
                    scope.spawn(move || {
                        let mut renderer = HeadlessRenderer::new(&device, &options).unwrap();
                        // Each thread goes through all presets several times, in its own order.
                        let all = presets();
                        for round in 0..3 {
                            for i in 0..all.len() {
                                let k = if t == 0 { i } else { all.len() - 1 - i };
                                let (name, params) = &all[k];
                                let image = renderer.render(params, &options).unwrap();
                                assert!(
                                    image == expected[k],
                                    "thread {t}, round {round}: {name} differs from its render \
                                     alone"
                                );
                            }
                        }
                    })
                })
                .collect();
            for w in workers {
                w.join().expect("render thread");
            }
        });
    });
}

#[test]
fn four_processes_write_into_one_folder() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("four-processes");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cache = dir.join("cache").join("pipeline-cache.bin");
    let run = |name: &str, preset: &str| {
        Command::new(BIN)
            .args(["--validation", "render", "--width", "96", "--height", "96"])
            .args(["--preset", preset, "-o"])
            .arg(dir.join(name))
            // One shared pipeline cache file too: each saves it by its own rename.
            .env("VKCRYSTAL_PIPELINE_CACHE", &cache)
            .env("RUST_BACKTRACE", "0")
            .output()
            .expect("run vkcrystal")
    };
    let jobs = [
        ("a.png", "seed"),
        ("b.png", "amethyst"),
        // Two processes racing for the same file: one whole image wins.
        ("same.png", "emerald"),
        ("same.png", "emerald"),
    ];
    let outputs: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .iter()
            .map(|(n, p)| scope.spawn(move || run(n, p)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (out, (name, _)) in outputs.iter().zip(&jobs) {
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{name}: {stderr}");
        assert!(
            stderr.contains("validation: 0 errors, 0 warnings"),
            "{name}: {stderr}"
        );
    }
    // Each image equals the same preset rendered alone.
    for (name, preset) in &jobs {
        let alone = run("alone.png", preset);
        assert!(alone.status.success());
        let a = image::open(dir.join(name)).unwrap().to_rgba8();
        let b = image::open(dir.join("alone.png")).unwrap().to_rgba8();
        assert!(a == b, "{name} ({preset}) differs from its render alone");
    }
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["a.png", "alone.png", "b.png", "cache", "same.png"]);
    let cache_dir: Vec<_> = std::fs::read_dir(cache.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        cache_dir,
        ["pipeline-cache.bin"],
        "temporary cache files left"
    );
}
