//! The command line's rules, each held over every subcommand it concerns: what a subcommand
//! prints ends quietly when its reader goes away (`| head`); every option that reads a file,
//! given a missing, unreadable or malformed one, is bad input (exit 2) that names the option
//! and the file, before any Vulkan work; an interrupted batch says how many images it kept and
//! that running it again goes on from there.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vkcrystal");

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("command-line-rules", name)
}

/// Runs `args` in `dir` where no Vulkan driver can be found (and on X display `display`, or
/// none): what it says comes before any Vulkan work.
fn without_vulkan<S: AsRef<std::ffi::OsStr>>(
    args: &[S],
    dir: &Path,
    display: Option<&str>,
) -> Output {
    let mut command = Command::new(BIN);
    command
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .env("VK_DRIVER_FILES", dir.join("no-driver.json"))
        .env_remove("WAYLAND_DISPLAY");
    match display {
        Some(d) => command.env("DISPLAY", d),
        None => command.env_remove("DISPLAY"),
    };
    command.output().expect("run vkcrystal")
}

/// Runs `args` in `dir` with standard output's reader gone before the first write.
fn with_reader_gone(args: &[&str], dir: &Path) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vkcrystal");
    drop(child.stdout.take());
    child.wait_with_output().expect("wait for vkcrystal")
}

/// Every subcommand that prints on standard output (the listings, the help, and the paths of
/// what the drawing subcommands write), with its reader gone: exit 0, nothing about the pipe
/// on stderr, and the files written all the same.
#[test]
fn every_printing_subcommand_ends_quietly_when_its_reader_goes_away() {
    let dir = scratch("pipes");
    let small = ["--width", "16", "--height", "16"];
    let mut runs: Vec<(Vec<&str>, Option<&str>)> = vec![
        (vec!["presets"], None),
        (vec!["properties"], None),
        (vec!["properties", "--json"], None),
        (vec!["--help"], None),
        (vec!["render", "--help"], None),
        (vec!["--version"], None),
        (vec!["info"], None),
        (vec!["man", "-o", "man"], Some("man/vkcrystal.1")),
        (vec!["environment", "-o", "studio.hdr"], Some("studio.hdr")),
        (
            vec![
                "batch",
                "--dry-run",
                "--grid",
                "cell_density=1,2",
                "-o",
                "dry/{index}.png",
            ],
            None,
        ),
        (
            [
                &[
                    "batch",
                    "--grid",
                    "cell_density=1,2",
                    "-o",
                    "batch/{index}.png",
                ],
                &small[..],
            ]
            .concat(),
            Some("batch/1.png"),
        ),
        (
            [&["render", "-o", "render.png"], &small[..]].concat(),
            Some("render.png"),
        ),
        (
            [
                &["turntable", "--frames", "2", "-o", "turn.gif"],
                &small[..],
            ]
            .concat(),
            Some("turn.gif"),
        ),
        (
            vec!["figures", "--size", "64", "--samples", "1", "-o", "figures"],
            Some("figures"),
        ),
        (
            vec!["export", "--detail", "8", "-o", "export.glb"],
            Some("export.glb"),
        ),
        ([&["bench", "--frames", "1"], &small[..]].concat(), None),
        (
            [&["bench", "--frames", "1", "--json"], &small[..]].concat(),
            None,
        ),
    ];
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        runs.push((vec!["completions", shell], None));
    }
    let mut failures = Vec::new();
    for (args, writes) in runs {
        let out = with_reader_gone(&args, &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.code() != Some(0)
            || stderr.contains("panicked")
            || stderr.to_lowercase().contains("broken pipe")
            || stderr.contains("standard output")
        {
            failures.push(format!("{args:?}: {:?}: {stderr}", out.status));
        }
        if let Some(file) = writes {
            if !dir.join(file).exists() {
                failures.push(format!("{args:?}: {file} not written"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A full disk behind `>` is not a reader that went away: the command fails (exit 1) naming
/// standard output.
#[test]
fn a_failed_write_to_standard_output_is_an_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    for args in [
        &["presets"][..],
        &["properties", "--json"],
        &["completions", "bash"],
    ] {
        let out = Command::new(BIN)
            .args(args)
            .stdout(full.try_clone().unwrap())
            .output()
            .expect("run vkcrystal");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("standard output") && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
}

/// Every option that reads a file, given a file that is missing, one that cannot be read (a
/// folder in its place) and one that is malformed, in every subcommand that takes it: exit 2,
/// the option and the path named, before any Vulkan work (no Vulkan driver is reachable).
#[test]
fn every_file_option_refuses_a_missing_unreadable_or_malformed_file() {
    let dir = scratch("files");
    let folder = dir.join("folder.toml");
    std::fs::create_dir_all(&folder).unwrap();
    let csv_folder = dir.join("folder.csv");
    std::fs::create_dir_all(&csv_folder).unwrap();
    let hdr_folder = dir.join("folder.hdr");
    std::fs::create_dir_all(&hdr_folder).unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_string_lossy().into_owned()
    };
    let bad_toml = write("bad.toml", "displacement = = 3\n");
    let bad_csv = write("bad.csv", "cell_density,displacement\n1\n");
    let bad_hdr = write("bad.hdr", "not an image\n");
    let missing = |ext: &str| {
        dir.join(format!("missing.{ext}"))
            .to_string_lossy()
            .into_owned()
    };
    let folder = folder.to_string_lossy().into_owned();
    let csv_folder = csv_folder.to_string_lossy().into_owned();
    let hdr_folder = hdr_folder.to_string_lossy().into_owned();
    let cases: Vec<(&str, &str, Vec<String>)> = vec![
        (
            "--preset",
            ".toml",
            vec![missing("toml"), folder.clone(), bad_toml.clone()],
        ),
        (
            "--jobs",
            ".toml",
            vec![missing("toml"), folder.clone(), bad_toml.clone()],
        ),
        ("--jobs", ".csv", vec![missing("csv"), csv_folder, bad_csv]),
        (
            "environment",
            ".hdr",
            vec![missing("hdr"), hdr_folder, bad_hdr],
        ),
    ];
    // Where each option is taken, with what else the subcommand needs.
    let commands: Vec<(&str, Vec<&str>)> = vec![
        ("render", vec!["-o", "x.png"]),
        ("view", vec![]),
        ("batch", vec!["-o", "b/{index}.png"]),
        ("turntable", vec!["-o", "x.gif"]),
        ("export", vec!["-o", "x.glb"]),
        ("bench", vec![]),
    ];
    let mut failures = Vec::new();
    for (option, _, files) in &cases {
        for (command, rest) in &commands {
            let takes = match *option {
                "--jobs" => *command == "batch",
                "environment" => *command != "export",
                _ => true,
            };
            if !takes {
                continue;
            }
            for file in files {
                let mut args: Vec<String> = vec![command.to_string()];
                args.extend(rest.iter().map(|s| s.to_string()));
                match *option {
                    "environment" => args.extend([
                        "--preset".to_string(),
                        "glass".to_string(),
                        "--set".to_string(),
                        format!("environment={file}"),
                    ]),
                    _ => args.extend([option.to_string(), file.clone()]),
                }
                let out = without_vulkan(&args, &dir, None);
                let stderr = String::from_utf8_lossy(&out.stderr);
                if out.status.code() != Some(2)
                    || !stderr.contains(option)
                    || !stderr.contains(file.as_str())
                    || stderr.contains("panicked")
                {
                    failures.push(format!("{args:?}: {:?}: {stderr}", out.status.code()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A batch interrupted part-way keeps the images it finished, says how many (as many as are in
/// its folder) and that the same command again goes on; run again, it renders only the rest.
#[test]
fn an_interrupted_batch_says_what_it_kept_and_resumes() {
    let dir = scratch("batch-interrupt");
    let args = [
        "batch",
        "--grid",
        "cell_density=1,1.5,2,2.5,3,3.5,4,4.5,5,5.5,6,6.5,7,7.5,8,8.5,9,9.5,10,10.5",
        "--grid",
        "displacement=0.1,0.2,0.3",
        "--width",
        "96",
        "--height",
        "96",
        "-o",
        "out/{index}.png",
    ];
    let count = |dir: &Path| -> usize {
        std::fs::read_dir(dir)
            .map(|d| {
                d.filter(|e| {
                    e.as_ref()
                        .unwrap()
                        .file_name()
                        .to_string_lossy()
                        .ends_with(".png")
                })
                .count()
            })
            .unwrap_or(0)
    };
    let out_dir = dir.join("out");
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(&dir)
        .env("RUST_BACKTRACE", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vkcrystal");
    let start = Instant::now();
    while count(&out_dir) < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no images after 120 s"
        );
        assert!(child.try_wait().unwrap().is_none(), "the batch ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let kept = count(&out_dir);
    assert!(kept < 60, "the batch finished before the signal: {stderr}");
    assert!(
        stderr.contains(&format!("interrupted after {kept} finished image"))
            && stderr.contains("the same command again"),
        "{kept} images kept: {stderr}"
    );
    assert!(!stderr.contains("nothing was written"), "{stderr}");
    let leftovers: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".png"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    let out = Command::new(BIN)
        .args(args)
        .current_dir(&dir)
        .output()
        .expect("run vkcrystal");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("{} rendered, {kept} skipped", 60 - kept)),
        "{stderr}"
    );
    assert_eq!(count(&out_dir), 60);
}

/// Every man page's synopsis offers only what its command takes: each flag it shows, given to
/// that command (with a flag that exists nowhere after it), is not one clap calls unexpected.
/// Every page has EXIT STATUS, ENVIRONMENT and EXAMPLES, and refers to no page that is not
/// written.
#[test]
fn every_man_page_offers_only_what_its_command_takes() {
    let dir = scratch("man");
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(BIN)
        .args(["man", "-o", dir.to_str().unwrap()])
        .output()
        .expect("run vkcrystal");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut failures = Vec::new();
    let mut pages = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let file = entry.unwrap().file_name().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(dir.join(&file)).unwrap();
        pages += 1;
        let subcommand: Vec<String> = file
            .strip_suffix(".1")
            .and_then(|f| f.strip_prefix("vkcrystal-"))
            .map(|s| vec![s.to_string()])
            .unwrap_or_default();
        for section in [
            "SYNOPSIS",
            "EXIT STATUS",
            "ENVIRONMENT",
            "EXAMPLES",
            "OPTIONS",
        ] {
            let heading = if section.contains(' ') {
                format!(".SH \"{section}\"")
            } else {
                format!(".SH {section}")
            };
            if !text.contains(&heading) {
                failures.push(format!("{file}: no {section}"));
            }
        }
        // Pages it refers to, as `vkcrystal-NAME(1)` (roff writes the hyphen `\-`).
        for (at, _) in text.match_indices("vkcrystal\\-") {
            let rest = &text[at + "vkcrystal\\-".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase())
                .collect();
            if rest[name.len()..].starts_with("(1)")
                && !dir.join(format!("vkcrystal-{name}.1")).exists()
            {
                failures.push(format!(
                    "{file}: refers to vkcrystal-{name}(1), not written"
                ));
            }
        }
        let synopsis = text
            .split(".SH SYNOPSIS")
            .nth(1)
            .and_then(|rest| rest.split("\n.SH").next())
            .unwrap_or_default();
        let flags: Vec<String> = synopsis
            .split("\\fB")
            .skip(1)
            .filter_map(|s| s.split("\\f").next())
            .map(|s| s.replace("\\-", "-"))
            .filter(|s| s.starts_with('-'))
            .collect();
        if flags.is_empty() {
            failures.push(format!("{file}: no flags in its synopsis: {synopsis}"));
        }
        for flag in flags {
            let mut args = subcommand.clone();
            args.extend([flag.clone(), "--no-such-flag-anywhere".to_string()]);
            let out = without_vulkan(&args, &dir, None);
            let stderr = String::from_utf8_lossy(&out.stderr);
            if stderr.contains(&format!("unexpected argument '{flag}'")) {
                failures.push(format!("{file}: {args:?} refused: {stderr}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(pages, 14, "vkcrystal.1 and a page a subcommand");
}

/// One way to give a size everywhere, with what each subcommand took before still working:
/// `--size WxH` (or `N`) is `--width W --height H` to render, turntable, batch and bench, the
/// viewer's window takes `--width` and `--height` as well as `--size`, and the figures' square
/// panels take `--size NxN` as `--size N`.
#[test]
fn every_subcommand_takes_the_size_both_ways() {
    let dir = scratch("sizes");
    let run = |args: &[&str], display: Option<&str>| -> Output {
        let mut command = Command::new(BIN);
        command
            .args(args)
            .current_dir(&dir)
            .env("RUST_BACKTRACE", "0")
            .env_remove("WAYLAND_DISPLAY");
        if let Some(d) = display {
            command.env("DISPLAY", d);
        }
        let out = command.output().expect("run vkcrystal");
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    let bytes = |file: &str| std::fs::read(dir.join(file)).unwrap();
    let dimensions = |file: &str| {
        image::image_dimensions(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
    };
    // render, turntable, batch: the same files either way.
    for (sub, out, extra) in [
        ("render", "r", &[][..]),
        ("turntable", "t", &["--frames", "2"][..]),
    ] {
        let ext = if sub == "render" { "png" } else { "gif" };
        let a = format!("{out}-a.{ext}");
        let b = format!("{out}-b.{ext}");
        run(&[&[sub, "--size", "24x16", "-o", &a], extra].concat(), None);
        run(
            &[&[sub, "--width", "24", "--height", "16", "-o", &b], extra].concat(),
            None,
        );
        assert_eq!(dimensions(&a), (24, 16), "{sub}");
        assert!(
            bytes(&a) == bytes(&b),
            "{sub}: --size and --width/--height differ"
        );
    }
    run(
        &[
            "batch",
            "--grid",
            "seed=0..1",
            "--size",
            "20",
            "-o",
            "b-a-{seed}.png",
        ],
        None,
    );
    run(
        &[
            "batch",
            "--grid",
            "seed=0..1",
            "--width",
            "20",
            "--height",
            "20",
            "-o",
            "b-b-{seed}.png",
        ],
        None,
    );
    assert_eq!(dimensions("b-a-0.png"), (20, 20));
    assert!(bytes("b-a-0.png") == bytes("b-b-0.png"), "batch");
    // bench reports the size it timed.
    let json = |args: &[&str]| -> serde_json::Value {
        serde_json::from_slice(&run(args, None).stdout).expect("one JSON object")
    };
    for args in [
        &["bench", "--size", "24x16", "--frames", "1", "--json"][..],
        &[
            "bench", "--width", "24", "--height", "16", "--frames", "1", "--json",
        ],
    ] {
        let report = json(args);
        assert_eq!(
            (report["width"].as_u64(), report["height"].as_u64()),
            (Some(24), Some(16)),
            "{args:?}"
        );
    }
    // Giving both forms is refused, naming them.
    let out = Command::new(BIN)
        .args(["render", "--size", "24x16", "--width", "8", "-o", "x.png"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--size"));
    // The figures' panels.
    run(
        &["figures", "--size", "64x64", "--samples", "1", "-o", "fa"],
        None,
    );
    run(
        &["figures", "--size", "64", "--samples", "1", "-o", "fb"],
        None,
    );
    assert!(
        bytes("fa/figure-2.png") == bytes("fb/figure-2.png"),
        "figures"
    );
    // The viewer's window, its screenshot without the panel.
    let x = common::XServer::start();
    for (args, shot) in [
        (&["--size", "160x120"][..], "v-a.png"),
        (&["--width", "160", "--height", "120"], "v-b.png"),
    ] {
        run(
            &[
                &[
                    "view",
                    "--exit-after-frames",
                    "2",
                    "--hide-panel",
                    "--screenshot",
                    shot,
                ][..],
                args,
            ]
            .concat(),
            Some(&x.display),
        );
        assert_eq!(dimensions(shot), (160, 120), "{args:?}");
    }
}

/// One policy for output folders: every subcommand that writes makes the folders its output
/// goes in where they do not exist (as `mkdir -p` does) before any Vulkan work, and a folder
/// that cannot be made (a file in the way) is bad input naming the path.
#[test]
fn every_writing_subcommand_makes_its_missing_folders() {
    let dir = scratch("folders");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("file"), b"in the way").unwrap();
    let small = ["--width", "16", "--height", "16"];
    let x = common::XServer::start();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            [&["render", "-o", "r/a/r.png"], &small[..]].concat(),
            "r/a/r.png",
        ),
        (
            [
                &["turntable", "--frames", "2", "-o", "t/a/t.gif"],
                &small[..],
            ]
            .concat(),
            "t/a/t.gif",
        ),
        (
            [&["turntable", "--frames", "2", "-o", "tf/a/"], &small[..]].concat(),
            "tf/a/frame-0000.png",
        ),
        (
            [
                &["batch", "--grid", "seed=0..1", "-o", "b/{seed}/x.png"],
                &small[..],
            ]
            .concat(),
            "b/0/x.png",
        ),
        (
            vec!["export", "--detail", "8", "-o", "e/a/e.glb"],
            "e/a/e.glb",
        ),
        (
            vec!["environment", "--width", "16", "-o", "n/a/s.hdr"],
            "n/a/s.hdr",
        ),
        (
            vec!["figures", "--size", "64", "--samples", "1", "-o", "f/a"],
            "f/a/figures.png",
        ),
        (vec!["man", "-o", "m/a"], "m/a/vkcrystal.1"),
        (
            vec![
                "view",
                "--size",
                "64x48",
                "--exit-after-frames",
                "2",
                "--screenshot",
                "v/a/v.png",
            ],
            "v/a/v.png",
        ),
    ];
    let mut failures = Vec::new();
    for (args, file) in &cases {
        let run = |args: &[&str]| {
            Command::new(BIN)
                .args(args)
                .current_dir(&dir)
                .env("RUST_BACKTRACE", "0")
                .env("DISPLAY", &x.display)
                .env_remove("WAYLAND_DISPLAY")
                .output()
                .expect("run vkcrystal")
        };
        let out = run(args);
        if !out.status.success() || !dir.join(file).is_file() {
            failures.push(format!(
                "{args:?}: {:?}, {file} {}: {}",
                out.status.code(),
                if dir.join(file).is_file() {
                    "written"
                } else {
                    "missing"
                },
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        // The same output under a file: refused before any Vulkan work.
        let blocked: Vec<String> = args
            .iter()
            .enumerate()
            .map(
                |(i, a)| match i > 0 && matches!(args[i - 1], "-o" | "--screenshot") {
                    true => format!("file/{a}"),
                    false => a.to_string(),
                },
            )
            .collect();
        let out = without_vulkan(&blocked, &dir, Some(&x.display));
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.code() != Some(2) || !stderr.contains("file/") {
            failures.push(format!("{blocked:?}: {:?}: {stderr}", out.status.code()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `-o -` where one image is written: `render` gives the PNG its file would hold, `environment`
/// the Radiance HDR, `turntable` the GIF, on standard output and nothing else there; to a terminal it is refused
/// (exit 2) before any Vulkan work.
#[test]
fn a_single_image_goes_to_standard_output_with_dash() {
    let dir = scratch("stdout");
    let run = |args: &[&str]| -> Output {
        let out = Command::new(BIN)
            .args(args)
            .current_dir(&dir)
            .output()
            .expect("run vkcrystal");
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    let piped = run(&["render", "--size", "24x16", "-o", "-"]);
    run(&["render", "--size", "24x16", "-o", "file.png"]);
    assert!(
        piped.stdout == std::fs::read(dir.join("file.png")).unwrap(),
        "render -o - is not the file's PNG"
    );
    assert!(!dir.join("-").exists(), "a file named '-' was written");
    let piped = run(&["environment", "--width", "16", "-o", "-"]);
    run(&["environment", "--width", "16", "-o", "file.hdr"]);
    assert!(piped.stdout == std::fs::read(dir.join("file.hdr")).unwrap());
    let piped = run(&["turntable", "--size", "16", "--frames", "2", "-o", "-"]);
    run(&[
        "turntable",
        "--size",
        "16",
        "--frames",
        "2",
        "-o",
        "file.gif",
    ]);
    assert!(piped.stdout == std::fs::read(dir.join("file.gif")).unwrap());
    // To a terminal (script(1) gives the command one): refused.
    for command in ["render -o -", "environment -o -", "turntable -o -"] {
        let out = Command::new("script")
            .args(["-qec", &format!("{BIN} {command}"), "/dev/null"])
            .current_dir(&dir)
            .env("VK_DRIVER_FILES", dir.join("no-driver.json"))
            .output()
            .expect("script(1), from util-linux");
        let text = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(2), "{command}: {text}");
        assert!(text.contains("terminal"), "{command}: {text}");
    }
}

/// Nothing given is dropped in silence: a property the crystal's optics does not read, given
/// with `--set` (or a batch's grid), is warned about on stderr, naming it; one it reads is not.
#[test]
fn a_property_the_optics_ignores_is_warned_about() {
    let dir = scratch("ignored");
    for (args, warned) in [
        (&["--set", "ior=1.7"][..], Some("ior")),
        (&["--set", "environment=nosuch.hdr"], Some("environment")),
        (
            &["--preset", "glass", "--set", "main_color=#ff0000"],
            Some("main_color"),
        ),
        (
            &["--preset", "glass", "--set", "transparency=0.5"],
            Some("transparency"),
        ),
        (&["--preset", "glass", "--set", "ior=1.7"], None),
        (&["--set", "main_color=#ff0000"], None),
    ] {
        let out = Command::new(BIN)
            .args([&["render", "--size", "8", "-o", "x.png"], args].concat())
            .current_dir(&dir)
            .output()
            .expect("run vkcrystal");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {stderr}");
        match warned {
            Some(key) => assert!(
                stderr.contains("warning") && stderr.contains(key) && stderr.contains("ignored"),
                "{args:?}: {stderr}"
            ),
            None => assert!(!stderr.contains("warning"), "{args:?}: {stderr}"),
        }
    }
    for (grid, warned) in [("ior=1.5,1.6", true), ("displacement=0.3,0.4", false)] {
        let out = Command::new(BIN)
            .args(["batch", "--dry-run", "--grid", grid, "-o", "b/{index}.png"])
            .current_dir(&dir)
            .output()
            .expect("run vkcrystal");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{grid}: {stderr}");
        assert_eq!(stderr.contains("warning"), warned, "{grid}: {stderr}");
    }
}
