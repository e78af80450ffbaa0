//! RenderDoc frame captures, checked with RenderDoc itself: each command writes a capture that
//! RenderDoc's Python module (Debian's python3-renderdoc, run by /usr/bin/python3) opens and
//! replays on lavapipe; the capture holds one frame, the labelled regions in order and the
//! draws inside them. Needs Debian's librenderdoc and python3-renderdoc (`./dev.sh test`
//! installs them); without them these tests fail, they never skip.

use crate::common;

use common::{scratch_dir, vkcrystal, XServer};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// What RenderDoc's Python module finds in `capture` (tests/capture/inspect.py).
fn inspect(capture: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/capture/inspect.py");
    let out = Command::new("/usr/bin/python3")
        .arg(&script)
        .arg(capture)
        .output()
        .expect("/usr/bin/python3 (Debian's python3 with python3-renderdoc) runs");
    assert!(
        out.status.success(),
        "RenderDoc's Python module could not read {}: {} (install python3-renderdoc)",
        capture.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let found: Value = serde_json::from_slice(&out.stdout).expect("inspect.py prints JSON");
    assert_eq!(found["version"], "1.24", "{found}");
    assert_eq!(
        found["frames"], 1,
        "a capture holds exactly one frame: {found}"
    );
    assert_eq!(
        found["replay"], "Succeeded",
        "RenderDoc replays the capture on this device: {}",
        found["replay"]
    );
    found
}

/// One line per region and draw, indented by depth: "region NAME", "draw N" (vertices or
/// indices), and the other actions by name (copies, presents).
fn outline(actions: &Value) -> Vec<String> {
    fn walk(actions: &Value, depth: usize, out: &mut Vec<String>) {
        for a in actions.as_array().expect("actions") {
            let name = a["name"].as_str().unwrap_or_default();
            let pad = "  ".repeat(depth);
            if a["region"].as_bool() == Some(true) {
                out.push(format!("{pad}region {name}"));
                walk(&a["children"], depth + 1, out);
            } else if a["draw"].as_bool() == Some(true) {
                out.push(format!("{pad}draw {}", a["count"]));
            } else if !name.starts_with("vkCmdEndDebugUtilsLabel")
                && !name.starts_with("vkCmdBeginRendering")
                && !name.starts_with("vkCmdEndRendering")
                && !name.starts_with("=> vkQueueSubmit")
                && name != "End of Capture"
            {
                out.push(format!("{pad}{}", name.split('(').next().unwrap_or(name)));
            }
        }
    }
    let mut out = Vec::new();
    walk(actions, 0, &mut out);
    out
}

/// What one headless frame records: the rendering scope with vkcrystal's regions (the sky,
/// the back faces, the front faces: 20 patches of 3 control points each), then the readback.
const HEADLESS_FRAME: &[&str] = &[
    "region offscreen rendering and resolve",
    "  region vkcrystal",
    "    region background",
    "      draw 3",
    "    region crystal back faces",
    "      draw 60",
    "    region crystal front faces",
    "      draw 60",
    "region readback",
    "  vkCmdCopyImageToBuffer",
];

fn run_ok(args: &[&str]) -> String {
    let out = vkcrystal(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?}: {stderr}");
    assert!(
        stderr.contains("validation: 0 errors, 0 warnings"),
        "{args:?}: {stderr}"
    );
    stderr
}

fn no_staging_left(dir: &Path) {
    for entry in std::fs::read_dir(dir).expect("read the folder") {
        let name = entry.expect("entry").file_name();
        assert!(
            !name.to_string_lossy().starts_with(".vkcrystal-capture"),
            "a staging folder was left in {}: {name:?}",
            dir.display()
        );
    }
}

#[test]
fn a_render_capture_holds_its_frame_in_labelled_regions() {
    let dir = scratch_dir("capture", "render");
    let (png, rdc) = (dir.join("crystal.png"), dir.join("crystal.rdc"));
    let stderr = run_ok(&[
        "--validation",
        "render",
        "--width",
        "96",
        "--height",
        "96",
        "-o",
        png.to_str().unwrap(),
        "--capture",
        rdc.to_str().unwrap(),
    ]);
    assert!(stderr.contains("vkcrystal: capture "), "{stderr}");
    let found = inspect(&rdc);
    assert_eq!(outline(&found["actions"]), HEADLESS_FRAME, "{found}");
    assert_eq!(found["calls"]["vkQueueSubmit"], 1);
    assert_eq!(found["calls"]["vkCmdDraw"], 3);
    no_staging_left(&dir);

    // RenderDoc's layer changes nothing in the picture.
    let plain = dir.join("plain.png");
    run_ok(&[
        "--validation",
        "render",
        "--width",
        "96",
        "--height",
        "96",
        "-o",
        plain.to_str().unwrap(),
    ]);
    let (a, b) = (
        image::open(&png).expect("png").to_rgba8(),
        image::open(&plain).expect("png").to_rgba8(),
    );
    assert!(a == b, "the captured render differs from a plain one");
}

#[test]
fn a_supersampled_capture_holds_every_tile() {
    // 520 x 4 = 2080 pixels wide: two tiles of at most 2048.
    let dir = scratch_dir("capture", "tiles");
    let (png, rdc) = (dir.join("still.png"), dir.join("still.rdc"));
    run_ok(&[
        "--validation",
        "render",
        "--width",
        "520",
        "--height",
        "64",
        "--supersample",
        "4",
        "--set",
        "tessellation=8",
        "-o",
        png.to_str().unwrap(),
        "--capture",
        rdc.to_str().unwrap(),
    ]);
    let found = inspect(&rdc);
    let two: Vec<&str> = HEADLESS_FRAME
        .iter()
        .chain(HEADLESS_FRAME)
        .copied()
        .collect();
    assert_eq!(outline(&found["actions"]), two, "{found}");
    assert_eq!(found["calls"]["vkQueueSubmit"], 2);
}

#[test]
fn bench_and_batch_capture_what_they_say() {
    let dir = scratch_dir("capture", "bench-batch");
    let rdc = dir.join("bench.rdc");
    run_ok(&[
        "--validation",
        "bench",
        "--width",
        "48",
        "--height",
        "48",
        "--frames",
        "1",
        "--capture",
        rdc.to_str().unwrap(),
    ]);
    let found = inspect(&rdc);
    let lines = outline(&found["actions"]);
    let variants: Vec<&str> = lines
        .iter()
        .filter(|l| l.starts_with("region bench: "))
        .map(|l| &l["region bench: ".len()..])
        .collect();
    assert_eq!(
        variants,
        ["crystal", "flat", "reference", "reference fragments"],
        "{lines:#?}"
    );
    assert_eq!(found["calls"]["vkQueueSubmit"], 4);

    let pattern = dir.join("jobs/{seed}.png");
    run_ok(&[
        "--validation",
        "batch",
        "--grid",
        "seed=0..3",
        "--width",
        "48",
        "--height",
        "48",
        "-o",
        pattern.to_str().unwrap(),
        "--capture-job",
        "1",
    ]);
    let jobs = dir.join("jobs");
    assert!(!jobs.join("0.rdc").exists() && !jobs.join("2.rdc").exists());
    let found = inspect(&jobs.join("1.rdc"));
    assert_eq!(outline(&found["actions"]), HEADLESS_FRAME, "{found}");
    no_staging_left(&jobs);
}

#[test]
fn the_viewer_captures_a_frame_with_its_panel_and_present() {
    let x = XServer::start();
    let dir = scratch_dir("capture", "viewer");
    let out = Command::new(env!("CARGO_BIN_EXE_vkcrystal"))
        .current_dir(&dir)
        .args([
            "--validation",
            "view",
            "--size",
            "320x240",
            "--renderdoc",
            "--capture-frame",
            "2",
            "--exit-after-frames",
            "3",
        ])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("VKCRYSTAL_PIPELINE_CACHE", "off")
        .output()
        .expect("run the viewer");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("validation: 0 messages"), "{stderr}");
    let captures: Vec<_> = std::fs::read_dir(&dir)
        .expect("read")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rdc"))
        .collect();
    assert_eq!(captures.len(), 1, "one capture: {captures:?}");
    let found = inspect(&captures[0]);
    let outline = outline(&found["actions"]);
    let regions: Vec<&str> = outline
        .iter()
        .filter(|l| l.trim_start().starts_with("region "))
        .map(|l| l.as_str())
        .collect();
    assert_eq!(
        regions,
        [
            "region crystal",
            "  region vkcrystal",
            "    region background",
            "    region crystal back faces",
            "    region crystal front faces",
            "region panel",
        ],
        "{outline:#?}"
    );
    assert!(
        outline.iter().any(|l| l.starts_with("vkQueuePresentKHR")),
        "{outline:#?}"
    );
    assert_eq!(found["calls"]["vkQueuePresentKHR"], 1);
}

#[test]
fn without_renderdoc_or_with_a_bad_name_nothing_is_done() {
    let dir = scratch_dir("capture", "refused");
    let png = dir.join("crystal.png");
    let out = Command::new(env!("CARGO_BIN_EXE_vkcrystal"))
        .args([
            "render",
            "-o",
            png.to_str().unwrap(),
            "--capture",
            dir.join("crystal.rdc").to_str().unwrap(),
        ])
        .env("VKCRYSTAL_RENDERDOC", dir.join("no/librenderdoc.so"))
        .output()
        .expect("run vkcrystal");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("apt-get install librenderdoc"),
        "names the package: {stderr}"
    );
    let out = vkcrystal(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--capture",
        dir.join("crystal.trace").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("crystal.trace") && stderr.contains(".rdc"),
        "{stderr}"
    );
    assert!(
        std::fs::read_dir(&dir).expect("read").next().is_none(),
        "nothing was written"
    );
}
