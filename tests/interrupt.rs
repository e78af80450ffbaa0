//! Ctrl-C and SIGTERM: `render` and `bench` stop once the frame in flight ends, or half a
//! second after the signal where it has not (a gem's frame), with exit code 130 / 143, leaving
//! no partial and no temporary file (an existing output untouched); the viewer ends normally
//! (exit 0). A GPU wait past its bound fails with the work's label.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vkcrystal");

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("interrupt", name)
}

fn start(args: &[&str], display: Option<&str>) -> Child {
    let mut cmd = Command::new(BIN);
    cmd.args(args)
        .env("RUST_BACKTRACE", "0")
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(d) = display {
        cmd.env("DISPLAY", d);
    }
    cmd.spawn().expect("start vkcrystal")
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
}

/// Waits for the child at most `limit`; returns its exit code and stderr.
fn finish(mut child: Child, limit: Duration) -> (Option<i32>, String) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).ok();
            return (status.code(), err);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("did not stop within {limit:?} of the signal");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Starts a long render into `out` (8192 x 8192 shading samples in 16 tiles: many seconds on
/// lavapipe), signals it after 1.5 s and returns how it ended.
fn interrupted_render(out: &Path, name: &str) -> (Option<i32>, String) {
    let child = start(
        &[
            "render",
            "--width",
            "2048",
            "--height",
            "2048",
            "--supersample",
            "4",
            "-o",
            out.to_str().unwrap(),
        ],
        None,
    );
    std::thread::sleep(Duration::from_millis(1500));
    signal(&child, name);
    // The tile in flight (2048 x 2048 at 4x MSAA) ends first: over 3 s of lavapipe on a loaded
    // 2-core machine (a clean-clone CI run saw it), against about a minute for the whole render.
    finish(child, Duration::from_secs(8))
}

#[test]
fn render_stops_on_sigint_and_sigterm_without_a_file() {
    for (name, code) in [("INT", 130), ("TERM", 143)] {
        let dir = scratch(&format!("render-{name}"));
        let existing = dir.join("kept.png");
        std::fs::write(&existing, b"old").unwrap();
        // Into a new file: none appears.
        let (status, stderr) = interrupted_render(&dir.join("big.png"), name);
        assert_eq!(status, Some(code), "SIG{name}: {stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
        assert_eq!(entries(&dir), vec!["kept.png".to_string()], "SIG{name}");
        // Into an existing file: it stays as it was.
        let (status, stderr) = interrupted_render(&existing, name);
        assert_eq!(status, Some(code), "SIG{name}: {stderr}");
        assert_eq!(std::fs::read(&existing).unwrap(), b"old");
        assert_eq!(entries(&dir), vec!["kept.png".to_string()], "SIG{name}");
    }
}

/// A gem's frame is traced in bands of about 5 s, each one GPU submission: the first signal
/// ends the process within a second all the same (the work in flight gets half a second to
/// stop by itself), with no file and the exit code of the signal.
#[test]
fn a_gem_render_stops_within_a_second_of_the_signal() {
    for (name, code) in [("INT", 130), ("TERM", 143)] {
        let dir = scratch(&format!("gem-{name}"));
        let out = dir.join("diamond.png");
        let child = start(
            &["render", "--preset", "diamond", "-o", out.to_str().unwrap()],
            None,
        );
        // Past the start and the ray tree's build, inside the frame (1024x1024: over a minute
        // of lavapipe on 2 cores).
        std::thread::sleep(Duration::from_millis(4000));
        let signalled = Instant::now();
        signal(&child, name);
        let (status, stderr) = finish(child, Duration::from_secs(5));
        let took = signalled.elapsed();
        eprintln!(
            "SIG{name}: ended {:.2} s after the signal",
            took.as_secs_f64()
        );
        assert_eq!(status, Some(code), "SIG{name}: {stderr}");
        assert!(
            stderr.contains("interrupted; nothing was written"),
            "{stderr}"
        );
        assert!(took < Duration::from_millis(1000), "SIG{name}: {took:?}");
        assert!(entries(&dir).is_empty(), "SIG{name}: {:?}", entries(&dir));
    }
}

/// While the program ends at once on a signal, no file is half written: writes wait for the
/// hold, and the hold for the write in progress.
#[test]
fn a_held_write_waits_and_leaves_nothing_behind() {
    let dir = scratch("held-write");
    let path = dir.join("file.txt");
    let hold = vkcrystal::host::output::hold_writes();
    let writer = {
        let path = path.clone();
        std::thread::spawn(move || vkcrystal::host::output::write_bytes_atomic(&path, b"new"))
    };
    std::thread::sleep(Duration::from_millis(300));
    assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
    drop(hold);
    writer.join().unwrap().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"new");
    assert_eq!(entries(&dir), vec!["file.txt".to_string()]);
}

#[test]
fn bench_stops_on_sigint_and_sigterm() {
    for (name, code) in [("INT", 130), ("TERM", 143)] {
        let dir = scratch(&format!("bench-{name}"));
        let child = start(
            &[
                "bench",
                "--width",
                "256",
                "--height",
                "256",
                "--frames",
                "100000",
                "--sweep",
                "--sweep-dir",
                dir.to_str().unwrap(),
            ],
            None,
        );
        std::thread::sleep(Duration::from_millis(1500));
        signal(&child, name);
        let (status, stderr) = finish(child, Duration::from_secs(3));
        assert_eq!(status, Some(code), "SIG{name}: {stderr}");
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
    }
}

#[test]
fn the_viewer_ends_normally_on_sigint_and_sigterm() {
    let x = common::XServer::start();
    for name in ["INT", "TERM"] {
        let child = start(&["view", "--size", "128x128"], Some(&x.display));
        std::thread::sleep(Duration::from_millis(2000));
        signal(&child, name);
        let (status, stderr) = finish(child, Duration::from_secs(3));
        assert_eq!(status, Some(0), "SIG{name}: {stderr}");
        assert!(stderr.contains("frames"), "{stderr}");
    }
}

/// A GPU that stops answering becomes an error naming the work, not a hang: a bound far below
/// what a big render needs.
#[test]
fn a_wait_past_its_bound_fails_with_the_work_label() {
    let dir = scratch("timeout");
    let out = dir.join("slow.png");
    let start_time = Instant::now();
    let child = Command::new(BIN)
        .args([
            "render",
            "--width",
            "2048",
            "--height",
            "2048",
            "--quality",
            "reference",
            "-o",
            out.to_str().unwrap(),
        ])
        .env("VKCRYSTAL_GPU_TIMEOUT", "0.001")
        .env("RUST_BACKTRACE", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (status, stderr) = finish(child, Duration::from_secs(60));
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("did not finish 'headless commands'"),
        "{stderr}"
    );
    assert!(stderr.contains("VKCRYSTAL_GPU_TIMEOUT"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(entries(&dir).is_empty());
    assert!(start_time.elapsed() < Duration::from_secs(60));
}

/// The first Ctrl-C ends every long subcommand within a second, with exit code 130 and no
/// temporary file left: a turntable, the figures, a mesh export and a batch, each signalled
/// two seconds into work of many seconds (render and bench above; the viewer ends normally).
#[test]
fn every_long_subcommand_ends_within_a_second_of_ctrl_c() {
    let mut failures = Vec::new();
    for (name, args) in [
        (
            "turntable",
            &["turntable", "--frames", "400", "--size", "256", "-o"][..],
        ),
        ("figures", &["figures", "--size", "1024", "-o"]),
        ("export", &["export", "--detail", "512", "-o"]),
        (
            "batch",
            &["batch", "--grid", "seed=0..400", "--size", "256", "-o"],
        ),
    ] {
        let dir = scratch(&format!("long-{name}"));
        let out = match name {
            "turntable" => dir.join("t.gif"),
            "figures" => dir.join("figures"),
            "export" => dir.join("e.glb"),
            _ => dir.join("{seed}.png"),
        };
        let mut full: Vec<&str> = args.to_vec();
        full.push(out.to_str().unwrap());
        let child = start(&full, None);
        std::thread::sleep(Duration::from_millis(2000));
        let signalled = Instant::now();
        signal(&child, "INT");
        let (status, stderr) = finish(child, Duration::from_secs(5));
        let took = signalled.elapsed();
        eprintln!("{name}: ended {:.2} s after the signal", took.as_secs_f64());
        let temporary: Vec<String> = walk(&dir)
            .into_iter()
            .filter(|f| f.ends_with(".tmp"))
            .collect();
        if status != Some(130) || took >= Duration::from_secs(1) || !temporary.is_empty() {
            failures.push(format!(
                "{name}: exit {status:?} {:.2} s after the signal, temporary files \
                 {temporary:?}: {stderr}",
                took.as_secs_f64()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every file under `dir`, as paths relative to it.
fn walk(dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = e.path();
            if path.is_dir() {
                todo.push(path);
            } else {
                files.push(path.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    files
}
