//! Fault injection, SQLite style (feature `fault-injection`): for every N from 1 until the run
//! succeeds, the N-th fallible Vulkan call fails (out of device memory, or device lost). Each
//! failing run must exit 1 with a message naming the call and the object, write no file and
//! leave an existing one untouched, never panic or hang, and report zero validation messages
//! (no leaked object, nothing destroyed while in use).

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vkcrystal");
/// A run that takes longer than this hangs.
const RUN_LIMIT: Duration = Duration::from_secs(60);
/// Far more than any command's fault points: a sweep that gets here never succeeds.
const MAX_POINTS: u64 = 400;

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("faults", name)
}

/// Runs `vkcrystal --validation ARGS` with the N-th call failing; returns (exit code, stderr).
fn run_failing(args: &[&str], n: u64, with: &str, display: Option<&str>) -> (Option<i32>, String) {
    let mut cmd = Command::new(BIN);
    cmd.arg("--validation")
        .args(args)
        .env("VKCRYSTAL_FAIL_AT", n.to_string())
        .env("VKCRYSTAL_FAIL_WITH", with)
        .env("VKCRYSTAL_PIPELINE_CACHE", "off")
        // A wait that fails to come back fails the run instead of hanging the test.
        .env("VKCRYSTAL_GPU_TIMEOUT", "20")
        .env("RUST_BACKTRACE", "0")
        .env_remove("WAYLAND_DISPLAY")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    if let Some(d) = display {
        cmd.env("DISPLAY", d);
    }
    let mut child = cmd.spawn().expect("run vkcrystal");
    let start = Instant::now();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut s).ok();
        s
    });
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > RUN_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} with fault point {n} ({with}) hung");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    (status.code(), reader.join().unwrap())
}

/// Sweeps N for one command; `output` is the file it writes (which holds "old" before each
/// run). Returns the number of fault points.
fn sweep(args: &[&str], output: &Path, with: &str, display: Option<&str>) -> u64 {
    let dir = output.parent().unwrap();
    for n in 1..=MAX_POINTS {
        std::fs::write(output, b"old").unwrap();
        let (code, stderr) = run_failing(args, n, with, display);
        let context = format!("{args:?}, fault point {n} ({with}):\n{stderr}");
        assert!(!stderr.contains("panicked"), "{context}");
        assert!(
            !stderr.contains("[vulkan"),
            "validation messages: {context}"
        );
        for line in stderr.lines().filter(|l| l.contains("validation:")) {
            assert!(
                line.ends_with(" 0 errors, 0 warnings") || line.ends_with(" 0 messages"),
                "{context}"
            );
        }
        for line in stderr.lines().filter(|l| l.contains("GPU memory:")) {
            assert!(line.ends_with(" 0 left after teardown"), "{context}");
        }
        let leftovers: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|name| Path::new(name) != output.file_name().unwrap())
            .collect();
        assert!(leftovers.is_empty(), "left behind {leftovers:?}: {context}");
        if code == Some(0) {
            assert!(
                image::open(output).is_ok(),
                "the successful run wrote no image: {context}"
            );
            assert!(n > 20, "only {n} fault points? {context}");
            return n - 1;
        }
        assert_eq!(code, Some(1), "{context}");
        assert_eq!(
            std::fs::read(output).unwrap(),
            b"old",
            "the existing file was touched: {context}"
        );
        let error = stderr
            .lines()
            .find(|l| l.starts_with("vkcrystal: error:"))
            .unwrap_or_else(|| panic!("no error line: {context}"));
        assert!(
            error.contains(&format!("injected at fault point {n}")),
            "the error does not name the failed call: {context}"
        );
        let expected = match with {
            "device-lost" => "ERROR_DEVICE_LOST",
            _ => "ERROR_OUT_OF_DEVICE_MEMORY",
        };
        assert!(error.contains(expected), "{context}");
        // The call ("vkCreateImage", "gpu_allocator::...") and, where it has one, the object.
        assert!(error.contains(" failed: "), "{context}");
    }
    panic!("{args:?} never succeeded in {MAX_POINTS} fault points");
}

#[test]
fn render_fails_cleanly_at_every_fault_point() {
    for with in ["out-of-memory", "device-lost"] {
        let dir = scratch(&format!("render-{with}"));
        let out = dir.join("crystal.png");
        let points = sweep(
            &[
                "render",
                "--width",
                "48",
                "--height",
                "48",
                "-o",
                out.to_str().unwrap(),
            ],
            &out,
            with,
            None,
        );
        eprintln!("render: {points} fault points ({with})");
    }
    // The float target and the tiles of a supersampled OpenEXR render take other paths.
    let dir = scratch("render-exr");
    let out = dir.join("crystal.exr");
    let points = sweep(
        &[
            "render",
            "--width",
            "24",
            "--height",
            "24",
            "--supersample",
            "2",
            "--transparent-background",
            "-o",
            out.to_str().unwrap(),
        ],
        &out,
        "out-of-memory",
        None,
    );
    eprintln!("render to OpenEXR, supersampled: {points} fault points");
}

#[test]
fn view_fails_cleanly_at_every_fault_point() {
    let x = common::XServer::start();
    for with in ["out-of-memory", "device-lost"] {
        let dir = scratch(&format!("view-{with}"));
        let out = dir.join("shot.png");
        let points = sweep(
            // A light crystal: the tessellation level is a push constant, so the calls (and
            // the fault points) are the default's, for a third of each run's time.
            &[
                "view",
                "--size",
                "64x64",
                "--set",
                "tessellation=2",
                "--exit-after-frames",
                "3",
                "--screenshot",
                out.to_str().unwrap(),
            ],
            &out,
            with,
            Some(&x.display),
        );
        eprintln!("view: {points} fault points ({with})");
    }
}

/// The library API: every fault point of making a context and a renderer and rendering two
/// frames gives an error (never a panic), and everything is destroyed cleanly. The N-th call
/// is counted over the whole process, so the sweep runs in a process of its own.
#[test]
fn library_fails_cleanly_at_every_fault_point() {
    common::alone("faults::library_sweep");
}

#[test]
#[ignore = "needs a process of its own: library_fails_cleanly_at_every_fault_point runs it"]
fn library_sweep() {
    common::assert_alone("faults::library_sweep");
    use vkcrystal::host::headless::{Context, HeadlessOptions, HeadlessRenderer};
    use vkcrystal::host::target::Precision;
    use vkcrystal::vk::{fault, vk};
    let options = HeadlessOptions {
        width: 40,
        height: 40,
        precision: Precision::Float16,
        ..Default::default()
    };
    let params = vkcrystal::CrystalParams::default();
    for with in [
        vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        vk::Result::ERROR_DEVICE_LOST,
    ] {
        let mut points = 0;
        for n in 1..=MAX_POINTS {
            fault::configure(Some((n, with)));
            let mut counts = None;
            let mut device = None;
            let mut memory = None;
            let result = (|| {
                let ctx = Context::new(true)?;
                counts = Some(ctx.messages());
                memory = Some(ctx.device.gpu_memory());
                device = Some(std::sync::Arc::downgrade(&ctx.device));
                let mut renderer = HeadlessRenderer::new(&ctx.device, &options)?;
                renderer.draw(&params, &options)?;
                renderer.draw(&params, &options)?;
                Ok::<_, vkcrystal::Error>(renderer.read_linear())
            })();
            fault::configure(None);
            if let Some(device) = device {
                assert!(device.upgrade().is_none(), "fault point {n}: device leaked");
            }
            if let Some(counts) = counts {
                assert_eq!(counts.total(), 0, "fault point {n}: validation messages");
            }
            if let Some(memory) = memory {
                let report = memory.report();
                assert!(
                    report.left_at_teardown.is_empty(),
                    "fault point {n}: GPU memory leaked: {report}"
                );
            }
            match result {
                Ok(image) => {
                    assert_eq!(image.dimensions(), (40, 40));
                    points = n - 1;
                    break;
                }
                Err(e) => {
                    let text = e.to_string();
                    assert!(
                        text.contains(&format!("injected at fault point {n}")),
                        "fault point {n}: {text}"
                    );
                    assert_eq!(e.exit_code(), 1, "{text}");
                }
            }
        }
        assert!(points > 20, "{with:?}: the sweep never succeeded");
        eprintln!("library: {points} fault points ({with:?})");
    }
}
