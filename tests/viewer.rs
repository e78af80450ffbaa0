//! The viewer under Xvfb with lavapipe: it renders, survives a resize storm, hot-reloads its
//! preset, and says clearly when there is no display. Each test starts its own X server.

use crate::common;

use common::XServer;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vkcrystal");

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A running viewer whose stderr lines arrive on a channel.
struct Viewer {
    child: Child,
    lines: mpsc::Receiver<String>,
    log: Vec<String>,
}

impl Viewer {
    fn start(x: &XServer, args: &[&str]) -> Self {
        let mut child = Command::new(BIN)
            .arg("--validation")
            .arg("view")
            .args(args)
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .env("RUST_BACKTRACE", "0")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start the viewer");
        let stderr = child.stderr.take().unwrap();
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Self {
            child,
            lines,
            log: Vec::new(),
        }
    }

    /// Waits for a stderr line containing `needle`.
    fn wait_for(&mut self, needle: &str, timeout: Duration) {
        let end = Instant::now() + timeout;
        while let Some(left) = end.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    let hit = line.contains(needle);
                    self.log.push(line);
                    if hit {
                        return;
                    }
                }
                Err(_) => break,
            }
        }
        let _ = self.child.kill();
        panic!(
            "the viewer never said '{needle}'; it said:\n{}",
            self.log.join("\n")
        );
    }

    /// Waits for the process to end; returns its exit code and all it said.
    fn finish(mut self, timeout: Duration) -> (Option<i32>, String) {
        let end = Instant::now() + timeout;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                while let Ok(line) = self.lines.recv_timeout(Duration::from_millis(200)) {
                    self.log.push(line);
                }
                return (status.code(), self.log.join("\n"));
            }
            while let Ok(line) = self.lines.try_recv() {
                self.log.push(line);
            }
            if Instant::now() > end {
                let _ = self.child.kill();
                panic!(
                    "the viewer did not exit in time; it said:\n{}",
                    self.log.join("\n")
                );
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn terminate(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
    }
}

/// Asserts a clean run: exit 0, no validation message, the final count zero.
fn assert_clean(code: Option<i32>, log: &str) {
    assert_eq!(code, Some(0), "viewer failed:\n{log}");
    assert!(!log.contains("[vulkan"), "validation messages:\n{log}");
    assert!(
        log.contains("validation: 0 messages"),
        "no validation summary:\n{log}"
    );
}

/// `vkcrystal render` of the same look and size.
fn render(args: &[&str], size: (u32, u32), out: &Path) -> image::RgbaImage {
    let status = Command::new(BIN)
        .arg("render")
        .args(args)
        .args([
            "--width",
            &size.0.to_string(),
            "--height",
            &size.1.to_string(),
        ])
        .arg("-o")
        .arg(out)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    image::open(out).unwrap().to_rgba8()
}

fn assert_similar(name: &str, reference: &image::RgbaImage, shot: &image::RgbaImage, max: f32) {
    assert_eq!(
        reference.dimensions(),
        shot.dimensions(),
        "{name}: sizes differ"
    );
    let (map, mean) = common::flip(reference, shot);
    if mean > max {
        common::save_failure(name, shot, &map);
    }
    assert!(mean <= max, "{name}: mean FLIP {mean:.4} > {max}");
}

const LOOK: [&str; 4] = ["--set", "tessellation=24", "--set", "seed=3"];

#[test]
fn viewer_renders_frames_and_its_screenshot_matches_render() {
    let x = XServer::start();
    let shot = scratch("frames.png");
    let _ = std::fs::remove_file(&shot);
    let mut args = vec!["--size", "320x240", "--exit-after-frames", "4"];
    args.extend_from_slice(&LOOK);
    args.extend_from_slice(&["--screenshot", shot.to_str().unwrap()]);
    let (code, log) = Viewer::start(&x, &args).finish(Duration::from_secs(120));
    assert_clean(code, &log);
    let shot = image::open(&shot).expect("screenshot written").to_rgba8();
    let reference = render(&LOOK, (320, 240), &scratch("frames-render.png"));
    assert_similar("viewer-frames", &reference, &shot, 0.01);
}

#[test]
fn a_resize_storm_ends_clean_with_a_correct_last_frame() {
    let x = XServer::start();
    let shot = scratch("storm.png");
    let _ = std::fs::remove_file(&shot);
    let mut args = vec![
        "--size",
        "256x192",
        "--resize-storm",
        "60",
        "--exit-after-frames",
        "90",
        "--samples",
        "1",
    ];
    args.extend_from_slice(&LOOK);
    args.extend_from_slice(&["--screenshot", shot.to_str().unwrap()]);
    let (code, log) = Viewer::start(&x, &args).finish(Duration::from_secs(300));
    assert_clean(code, &log);
    assert!(
        log.contains("resize storm done"),
        "the storm did not finish:\n{log}"
    );
    let stats = log
        .lines()
        .find(|l| l.contains("swapchain recreations"))
        .expect("the viewer's closing statistics");
    let number = |word: &str| -> u32 {
        let words: Vec<&str> = stats.split_whitespace().collect();
        let i = words.iter().position(|w| w.starts_with(word)).unwrap();
        words[i - 1].parse().unwrap()
    };
    assert!(
        number("swapchain") >= 20,
        "too few swapchain recreations: {stats}"
    );
    assert!(
        number("zero-size") >= 1,
        "no zero-size frame was skipped: {stats}"
    );
    // Back at its first size, the viewer holds the GPU memory it held at its first frame.
    let memory = log
        .lines()
        .find(|l| l.contains("vkcrystal: GPU memory:"))
        .expect("the viewer's GPU memory report");
    let words: Vec<&str> = memory
        .split([' ', ',', ';'])
        .filter(|w| !w.is_empty())
        .collect();
    let before = |word: &str, nth: usize| -> u64 {
        let at: Vec<usize> = (0..words.len()).filter(|&i| words[i] == word).collect();
        words[at[nth] - 1].parse().unwrap()
    };
    assert_eq!(
        (before("allocations", 0), before("bytes", 0)),
        (before("allocations", 1), before("bytes", 1)),
        "the resize storm changed vkcrystal's GPU memory: {memory}"
    );
    assert!(before("allocations", 0) > 0, "{memory}");
    assert!(memory.ends_with("0 left after teardown"), "{memory}");
    let shot = image::open(&shot).expect("screenshot written").to_rgba8();
    let mut look = LOOK.to_vec();
    look.extend_from_slice(&["--samples", "1"]);
    let reference = render(&look, (256, 192), &scratch("storm-render.png"));
    assert_similar("viewer-storm", &reference, &shot, 0.01);
}

#[test]
fn hot_reload_applies_good_files_and_survives_broken_ones() {
    let x = XServer::start();
    let preset = scratch("live.toml");
    let first = "tessellation = 24\nseed = 3\n";
    let second = "tessellation = 24\nseed = 8\ncolor_mode = \"cells\"\n";
    std::fs::write(&preset, first).unwrap();
    let shot = scratch("reload.png");
    let _ = std::fs::remove_file(&shot);
    let mut viewer = Viewer::start(
        &x,
        &[
            "--size",
            "240x180",
            "--preset",
            preset.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
        ],
    );
    viewer.wait_for("first frame", Duration::from_secs(120));
    std::fs::write(&preset, second).unwrap();
    viewer.wait_for("reloaded", Duration::from_secs(30));
    std::fs::write(&preset, "tessellation = = 3\n").unwrap();
    viewer.wait_for("keeping the last good properties", Duration::from_secs(30));
    viewer.terminate();
    let (code, log) = viewer.finish(Duration::from_secs(120));
    assert_clean(code, &log);
    assert!(
        log.contains("malformed TOML"),
        "the broken file's error was not shown:\n{log}"
    );

    let shot = image::open(&shot).expect("screenshot written").to_rgba8();
    std::fs::write(&preset, second).unwrap();
    let reloaded = render(
        &["--preset", preset.to_str().unwrap()],
        (240, 180),
        &scratch("reload-2.png"),
    );
    assert_similar("viewer-reload", &reloaded, &shot, 0.01);
    std::fs::write(&preset, first).unwrap();
    let before = render(
        &["--preset", preset.to_str().unwrap()],
        (240, 180),
        &scratch("reload-1.png"),
    );
    let (_, mean) = common::flip(&before, &shot);
    assert!(
        mean > 0.05,
        "the screenshot still shows the first preset (FLIP {mean:.4})"
    );
}

/// No display set, and a display set where no server answers: exit 1, a message that says what
/// is missing and what to do, and nothing of the windowing library's source (its paths).
#[test]
fn without_a_display_the_viewer_exits_1_with_a_clear_message() {
    for display in [None, Some(":97")] {
        let mut command = Command::new(BIN);
        command
            .args(["view", "--exit-after-frames", "1"])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .env("RUST_BACKTRACE", "0");
        if let Some(d) = display {
            command.env("DISPLAY", d);
        }
        let out = command.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{display:?}: {stderr}");
        assert!(stderr.contains("needs a display"), "{display:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains(".rs:"),
            "{display:?}: {stderr}"
        );
        if display.is_none() {
            assert!(stderr.contains("neither DISPLAY nor"), "{stderr}");
        }
    }
}

#[test]
fn headless_commands_need_no_display() {
    let out = Command::new(BIN)
        .args(["render", "--width", "32", "--height", "32", "-o"])
        .arg(scratch("no-display.png"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The 3D view takes the area beside the panel, the crystal centred there; the screenshot is
/// that view alone and matches `render` at its size. Hidden, the panel gives the window back.
#[test]
fn the_view_goes_beside_the_panel() {
    let x = XServer::start();
    for hide in [false, true] {
        let shot = scratch(&format!("beside-{hide}.png"));
        let _ = std::fs::remove_file(&shot);
        let mut args = vec!["--size", "800x300", "--exit-after-frames", "3"];
        args.extend_from_slice(&LOOK);
        args.extend_from_slice(&["--screenshot", shot.to_str().unwrap()]);
        if hide {
            args.push("--hide-panel");
        }
        let (code, log) = Viewer::start(&x, &args).finish(Duration::from_secs(120));
        assert_clean(code, &log);
        let shot = image::open(&shot).expect("screenshot written").to_rgba8();
        let (w, h) = shot.dimensions();
        assert_eq!(h, 300);
        if hide {
            assert_eq!(w, 800, "the hidden panel gives the whole window back");
        } else {
            assert!(
                (300..800).contains(&w),
                "the view should be the window less the panel: {w} wide"
            );
        }
        let reference = render(
            &LOOK,
            (w, h),
            &scratch(&format!("beside-{hide}-render.png")),
        );
        assert_similar(&format!("viewer-beside-{hide}"), &reference, &shot, 0.01);
    }
}

/// CPU time of process `pid` so far (user and system, all threads), in clock ticks.
fn cpu_ticks(pid: u32) -> u64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("/proc/PID/stat");
    // The fields after the command's closing parenthesis: state is the 3rd, utime the 14th.
    let fields: Vec<&str> = stat[stat.rfind(')').unwrap() + 2..].split(' ').collect();
    fields[11].parse::<u64>().unwrap() + fields[12].parse::<u64>().unwrap()
}

/// A window nobody touches costs next to nothing: over 5 s at rest the viewer uses at most 2 %
/// of one core (it wakes ten times a second to look for an interrupt or a reloaded file, and
/// draws nothing).
#[test]
fn an_idle_window_rests() {
    let x = XServer::start();
    let mut viewer = Viewer::start(&x, &LOOK);
    viewer.wait_for("first frame", Duration::from_secs(120));
    std::thread::sleep(Duration::from_secs(1));
    let pid = viewer.child.id();
    let clock = String::from_utf8(
        Command::new("getconf")
            .arg("CLK_TCK")
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap()
    .trim()
    .parse::<f64>()
    .unwrap();
    // After its first frame the viewer still has work of its own (the previews' pipelines,
    // compiled for as long as the machine's load and Mesa's shader cache make it take): rest
    // begins with the first second that costs at most the bound, waited for up to a minute.
    let share_over = |seconds: u64| {
        let before = cpu_ticks(pid);
        std::thread::sleep(Duration::from_secs(seconds));
        (cpu_ticks(pid) - before) as f64 / clock / seconds as f64
    };
    let waited = Instant::now();
    while share_over(1) > 0.02 && waited.elapsed() < Duration::from_secs(60) {}
    let share = share_over(5);
    viewer.terminate();
    let (code, log) = viewer.finish(Duration::from_secs(60));
    assert_clean(code, &log);
    eprintln!("idle viewer: {:.1} % of one core over 5 s", share * 100.0);
    assert!(
        share <= 0.02,
        "the idle viewer used {:.1} % of one core",
        share * 100.0
    );
}

/// A drag through the mouse's own handlers: while it lasts the frames are previews (a lower
/// render scale, chosen from the measured frame time), and once it is over the full picture
/// follows, equal to `render` of the view the drag left (its exit screenshot). The figures it
/// prints (frames/s during the drag, the time from the release to the full picture) are the
/// guide's (docs/viewer.md); no time is asserted here, nor a number of frames.
#[test]
fn a_drag_previews_then_refines_to_the_full_picture() {
    let x = XServer::start();
    let shot = scratch("drag-shot.png");
    let _ = std::fs::remove_file(&shot);
    // The viewer's own size: a full frame there takes lavapipe several times the target, so
    // the drag previews whatever the machine's load (at 640x360 a quiet run kept up).
    let size = (1280u32, 720u32);
    let size_arg = format!("{}x{}", size.0, size.1);
    let mut args: Vec<&str> = vec![
        "--size",
        &size_arg,
        "--hide-panel",
        "--scripted-drag",
        "3",
        "--screenshot",
        shot.to_str().unwrap(),
    ];
    args.extend(LOOK);
    let viewer = Viewer::start(&x, &args);
    let (code, log) = viewer.finish(Duration::from_secs(180));
    assert_clean(code, &log);
    let line = log
        .lines()
        .find(|l| l.contains("scripted drag:"))
        .unwrap_or_else(|| panic!("no drag report:\n{log}"));
    eprintln!("{line}");
    let number_after = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key}: {line}")) + key.len()..];
        rest.split_whitespace()
            .next()
            .unwrap()
            .trim_end_matches([';', ','])
            .parse()
            .unwrap_or_else(|e| panic!("{key} in {line}: {e}"))
    };
    // How many frames the drag has depends on the machine's load; that most of them are
    // previews does not.
    let frames = number_after("scripted drag: ");
    let previews = number_after("frames/s); ");
    assert!(
        frames >= 2.0,
        "the machine is too busy to see a drag: {line}"
    );
    assert!(
        previews >= 1.0 && 2.0 * previews >= frames,
        "a full frame at {size_arg} takes longer than the target on lavapipe, so the drag \
         previews: {line}"
    );
    let scale = number_after("median render scale ");
    assert!((0.1..=1.0).contains(&scale), "{line}");
    let (yaw, pitch) = (number_after("camera yaw "), number_after("pitch "));
    assert!(yaw.abs() > 1.0, "the drag turned the camera: {line}");
    let mut look: Vec<String> = LOOK.iter().map(|s| s.to_string()).collect();
    look.extend([
        "--set".into(),
        format!("camera_yaw={yaw}"),
        "--set".into(),
        format!("camera_pitch={pitch}"),
    ]);
    let look: Vec<&str> = look.iter().map(|s| s.as_str()).collect();
    let reference = render(&look, size, &scratch("drag-render.png"));
    let shot = image::open(&shot).expect("the screenshot").to_rgba8();
    assert_similar("viewer-after-drag", &reference, &shot, 0.001);

    // Scale changes while the window is resized (to 0x0 among others): no message.
    let mut args: Vec<&str> = vec![
        "--size",
        &size_arg,
        "--scripted-drag",
        "1",
        "--resize-storm",
        "8",
    ];
    args.extend(LOOK);
    let (code, log) = Viewer::start(&x, &args).finish(Duration::from_secs(180));
    assert_clean(code, &log);
    assert!(log.contains("scripted drag:"), "{log}");
}

/// A gem's full frame takes lavapipe most of a second even small: a drag previews from its
/// first frame (the full frame before it is known to be slow), and the picture after the
/// release is `render`'s.
#[test]
fn a_gem_drag_previews_from_its_first_frame() {
    let x = XServer::start();
    let shot = scratch("gem-drag-shot.png");
    let _ = std::fs::remove_file(&shot);
    let size = (240u32, 136u32);
    let size_arg = format!("{}x{}", size.0, size.1);
    let look = ["--preset", "diamond", "--set", "bounces=2"];
    let mut args: Vec<&str> = vec![
        "--size",
        &size_arg,
        "--hide-panel",
        "--scripted-drag",
        "1.5",
        "--screenshot",
        shot.to_str().unwrap(),
    ];
    args.extend(look);
    let (code, log) = Viewer::start(&x, &args).finish(Duration::from_secs(180));
    assert_clean(code, &log);
    let line = log
        .lines()
        .find(|l| l.contains("scripted drag:"))
        .unwrap_or_else(|| panic!("no drag report:\n{log}"));
    eprintln!("{line}");
    let field = |key: &str| -> String {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key}: {line}")) + key.len()..];
        rest.split_whitespace()
            .next()
            .unwrap()
            .trim_end_matches([';', ','])
            .to_string()
    };
    let previews: u64 = field("frames/s); ").parse().unwrap();
    let first: f64 = field("the first ").parse().unwrap();
    assert!(
        previews >= 1 && first < 1.0,
        "the drag's first frame is a preview: {line}"
    );
    let (yaw, pitch) = (field("camera yaw "), field("pitch "));
    let mut with_camera: Vec<String> = look.iter().map(|s| s.to_string()).collect();
    with_camera.extend([
        "--set".into(),
        format!("camera_yaw={yaw}"),
        "--set".into(),
        format!("camera_pitch={pitch}"),
    ]);
    let with_camera: Vec<&str> = with_camera.iter().map(|s| s.as_str()).collect();
    let reference = render(&with_camera, size, &scratch("gem-drag-render.png"));
    let shot = image::open(&shot).expect("the screenshot").to_rgba8();
    assert_similar("viewer-after-gem-drag", &reference, &shot, 0.001);
}
