//! `vkcrystal batch`: four shards at once under GNU parallel render every job exactly once,
//! each image byte for byte the unsharded one; a restarted batch renders only what is missing
//! or broken; jobs files and job-runner environments; bad input refused before Vulkan starts.

use crate::common;

use common::vkcrystal;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use vkcrystal::tools::batch::{self, Shard};

const BIN: &str = env!("CARGO_BIN_EXE_vkcrystal");
const GRID: [&str; 4] = ["--grid", "seed=0..6", "--grid", "cell_density=2,3.5"];

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("batch", name)
}

fn files(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

fn batch_args<'a>(pattern: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["--validation", "batch", "--width", "48", "--height", "48"];
    args.extend_from_slice(&GRID);
    args.extend_from_slice(&["-o", pattern]);
    args.extend_from_slice(extra);
    args
}

#[test]
fn four_shards_under_gnu_parallel_render_every_job_once() {
    let whole = scratch("whole");
    let pattern = format!("{}/c-{{seed}}-{{cell_density}}.png", whole.display());
    let out = vkcrystal(&batch_args(&pattern, &[]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("validation: 0 errors, 0 warnings"),
        "{stderr}"
    );
    assert!(stderr.contains("12 rendered"), "{stderr}");

    let sharded = scratch("sharded");
    let pattern = format!("{}/c-{{seed}}-{{cell_density}}.png", sharded.display());
    let mut args = vec!["-j", "4", "--halt", "now,fail=1", BIN];
    args.extend(batch_args(&pattern, &["--shard", "{}/4"]));
    args.extend([":::", "0", "1", "2", "3"]);
    let out = Command::new("parallel")
        .args(&args)
        .env("VKCRYSTAL_PIPELINE_CACHE", "off")
        .output()
        .expect("GNU parallel is needed (apt-get install parallel; ./dev.sh test installs it)");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches("validation: 0 errors, 0 warnings").count(),
        4,
        "{stderr}"
    );
    // Each written path is printed once by the shard that wrote it: the union is every job
    // exactly once.
    let stdout = String::from_utf8_lossy(&out.stdout);
    let printed: Vec<&str> = stdout.lines().collect();
    let unique: BTreeSet<&str> = printed.iter().copied().collect();
    assert_eq!(printed.len(), 12, "{stdout}");
    assert_eq!(unique.len(), 12, "a job was rendered twice: {stdout}");
    assert_eq!(files(&sharded), files(&whole));
    for name in files(&whole) {
        assert_eq!(
            std::fs::read(whole.join(&name)).unwrap(),
            std::fs::read(sharded.join(&name)).unwrap(),
            "{name}: the sharded image differs from the unsharded one"
        );
    }
}

/// A thousand jobs through one renderer: vkcrystal's GPU memory after the last job is what it
/// was after the first (no allocation grows with the job count), and nothing is left after
/// teardown.
#[test]
fn a_thousand_jobs_hold_the_gpu_memory_of_the_first() {
    let dir = scratch("thousand");
    let pattern = format!("{}/t-{{seed}}.png", dir.display());
    let out = vkcrystal(&[
        "--validation",
        "batch",
        "--width",
        "16",
        "--height",
        "16",
        "--set",
        "tessellation=8",
        "--grid",
        "seed=0..1000",
        "-o",
        &pattern,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("1000 rendered"), "{stderr}");
    assert!(
        stderr.contains("validation: 0 errors, 0 warnings"),
        "{stderr}"
    );
    let steady = stderr
        .lines()
        .find(|l| l.contains("GPU memory live after the first job"))
        .unwrap_or_else(|| panic!("no GPU memory report:\n{stderr}"));
    assert!(steady.ends_with("(steady)"), "{steady}");
    assert!(stderr.contains("0 left after teardown"), "{stderr}");
    assert_eq!(files(&dir).len(), 1000);
}

#[test]
fn a_restarted_batch_renders_only_what_is_missing_or_broken() {
    let dir = scratch("restart");
    let pattern = format!("{}/c-{{index}}.png", dir.display());
    let out = vkcrystal(&batch_args(&pattern, &[]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let before = std::fs::read(dir.join("c-5.png")).unwrap();
    std::fs::remove_file(dir.join("c-3.png")).unwrap();
    std::fs::remove_file(dir.join("c-7.png")).unwrap();
    // A truncated file (a copy cut short by some other tool) is not complete.
    let broken = std::fs::read(dir.join("c-9.png")).unwrap();
    std::fs::write(dir.join("c-9.png"), &broken[..broken.len() / 2]).unwrap();
    let out = vkcrystal(&batch_args(&pattern, &[]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("3 rendered, 9 skipped"), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut written: Vec<&str> = stdout.lines().collect();
    written.sort();
    assert_eq!(written.len(), 3, "{stdout}");
    assert!(written
        .iter()
        .all(|w| w.ends_with("c-3.png") || w.ends_with("c-7.png") || w.ends_with("c-9.png")));
    assert_eq!(std::fs::read(dir.join("c-9.png")).unwrap(), broken);
    assert_eq!(std::fs::read(dir.join("c-5.png")).unwrap(), before);
    assert_eq!(files(&dir).len(), 12, "{:?}", files(&dir));
}

#[test]
fn jobs_files_in_toml_and_csv() {
    let dir = scratch("files");
    let toml = dir.join("jobs.toml");
    std::fs::write(
        &toml,
        "[[job]]\nseed = 3\nmain_color = \"#ff0000\"\n\n[[job]]\nseed = 4\nlight_direction = [1, 1, 0]\n",
    )
    .unwrap();
    let csv = dir.join("jobs.csv");
    std::fs::write(&csv, "seed,light_direction\n5,\"0,1,1\"\n6,\n").unwrap();
    for (file, expected) in [
        // (A TOML table's keys come sorted.)
        (
            &toml,
            vec![
                "0\tj-3.png\tmain_color=#ff0000 seed=3",
                "1\tj-4.png\tlight_direction=1,1,0 seed=4",
            ],
        ),
        (
            &csv,
            vec![
                "0\tj-5.png\tseed=5 light_direction=0,1,1",
                "1\tj-6.png\tseed=6",
            ],
        ),
    ] {
        let out = vkcrystal(&[
            "batch",
            "--jobs",
            file.to_str().unwrap(),
            "-o",
            "j-{seed}.png",
            "--dry-run",
        ]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(stdout.lines().collect::<Vec<_>>(), expected);
    }
    // A jobs file times a grid: every job with every value.
    let out = vkcrystal(&[
        "batch",
        "--jobs",
        csv.to_str().unwrap(),
        "--grid",
        "fov=30,40",
        "-o",
        "j-{seed}-{fov}.png",
        "--dry-run",
    ]);
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 4);
}

#[test]
fn shards_come_from_job_runners() {
    let env = |pairs: &'static [(&'static str, &'static str)]| {
        move |name: &str| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        }
    };
    let none = env(&[]);
    assert_eq!(batch::shard_from(None, None, none).unwrap(), None);
    assert_eq!(
        batch::shard_from(Some("2/5"), None, none).unwrap(),
        Some(Shard { index: 2, count: 5 })
    );
    // Slurm: --array=1-4 gives IDs 1..4 with MIN 1.
    let slurm = env(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]);
    assert_eq!(
        batch::shard_from(None, None, slurm).unwrap(),
        Some(Shard { index: 2, count: 4 })
    );
    // --shard wins over the environment.
    assert_eq!(
        batch::shard_from(Some("0/2"), None, slurm).unwrap(),
        Some(Shard { index: 0, count: 2 })
    );
    let k8s = env(&[("JOB_COMPLETION_INDEX", "1")]);
    assert_eq!(
        batch::shard_from(None, Some(3), k8s).unwrap(),
        Some(Shard { index: 1, count: 3 })
    );
    assert!(
        batch::shard_from(None, None, k8s).is_err(),
        "a count is needed"
    );
    for bad in ["4/4", "1", "a/b", "0/0", "-1/3"] {
        assert!(batch::shard_from(Some(bad), None, none).is_err(), "{bad}");
    }
    // The shards of any count cut the jobs into disjoint slices that cover them all.
    for count in 1..7u32 {
        let mut seen = vec![0; 50];
        for index in 0..count {
            let shard = Shard::new(index, count).unwrap();
            for (i, s) in seen.iter_mut().enumerate() {
                if shard.takes(i) {
                    *s += 1;
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1), "{count}: {seen:?}");
    }
}

#[test]
fn bad_batches_are_refused_before_rendering() {
    let cases: [(&[&str], &str); 8] = [
        (
            &["--grid", "seed=0..3", "-o", "same.png"],
            "would both write",
        ),
        (
            &["--grid", "seedx=0..3", "-o", "{seed}.png"],
            "did you mean 'seed'",
        ),
        (&["--grid", "seed=3..3", "-o", "{seed}.png"], "empty"),
        (&["--grid", "seed=0..3", "-o", "{nope}.png"], "{nope}"),
        (&["--grid", "fov=30,400", "-o", "{fov}.png"], "fov"),
        (&["--grid", "seed=0..3", "-o", "{seed}.jpx"], "'.jpx'"),
        (
            &["--grid", "seed=0..3", "-o", "{seed}.png", "--shard", "4/4"],
            "--shard 4/4",
        ),
        (
            &[
                "--grid",
                "seed=0..100000",
                "--grid",
                "seed=0..100000",
                "-o",
                "{seed}.png",
            ],
            "more than",
        ),
    ];
    for (args, needle) in cases {
        let mut full = vec!["--validation", "batch"];
        full.extend_from_slice(args);
        let out = vkcrystal(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: no '{needle}' in {stderr}"
        );
        assert!(
            !stderr.contains("validation:"),
            "{args:?}: Vulkan started: {stderr}"
        );
    }
}

/// Gems through the batch and the turntable: a grid over `optics` renders the report's model
/// and the gem (with its environment) in one run, validation-clean, each gem image the one
/// `render` makes alone, different from the report's; a gem turntable encodes its frames.
#[test]
fn gems_render_in_batches_and_turntables() {
    let dir = scratch("gems");
    let pattern = format!("{}/g-{{optics}}-{{seed}}.png", dir.display());
    let out = vkcrystal(&[
        "--validation",
        "batch",
        "--preset",
        "glass",
        "--width",
        "32",
        "--height",
        "32",
        "--grid",
        "optics=report,gem",
        "--grid",
        "seed=1,2",
        "-o",
        &pattern,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("validation: 0 errors, 0 warnings"),
        "{stderr}"
    );
    assert!(stderr.contains("4 rendered"), "{stderr}");
    let read = |name: &str| image::open(dir.join(name)).unwrap().to_rgba8();
    let single = dir.join("single.png");
    let out = vkcrystal(&[
        "render",
        "--preset",
        "glass",
        "--set",
        "seed=2",
        "--width",
        "32",
        "--height",
        "32",
        "-o",
        single.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        read("g-gem-2.png"),
        read("single.png"),
        "batch and render differ"
    );
    assert_ne!(
        read("g-gem-2.png"),
        read("g-report-2.png"),
        "the gem looks like the report"
    );

    let gif = dir.join("glass.gif");
    let out = vkcrystal(&[
        "--validation",
        "turntable",
        "--preset",
        "glass",
        "--frames",
        "2",
        "--width",
        "32",
        "--height",
        "32",
        "-o",
        gif.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("validation: 0 errors, 0 warnings"),
        "{stderr}"
    );
    let frames = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(
        std::fs::File::open(&gif).unwrap(),
    ))
    .unwrap();
    use image::AnimationDecoder;
    assert_eq!(frames.into_frames().count(), 2);
}
