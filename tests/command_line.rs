//! The command line as a user meets it: each listing subcommand against the library's table,
//! `render`'s output, `bench` under validation, completions through their shells, man pages,
//! `--version`'s fingerprint, the options a subcommand does not use refused, and every option
//! of every subcommand, read from clap's own help, changing what the run leaves.

use crate::bad_input::vkcrystal;
use crate::common;

use std::process::Command;

#[test]
fn presets_command_lists_every_preset() {
    let out = vkcrystal(&["presets"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for (name, _) in vkcrystal::core::presets::BUILTIN {
        assert!(
            text.lines().any(|l| l.starts_with(name)),
            "{name} missing: {text}"
        );
    }
}

#[test]
fn bench_runs_clean_under_validation() {
    let out = vkcrystal(&[
        "--validation",
        "bench",
        "--width",
        "48",
        "--height",
        "32",
        "--frames",
        "1",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("[vulkan"), "validation messages: {stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for key in [
        "crystal_ms",
        "flat_ms",
        "ratio",
        "reference_ms",
        "reference_speedup",
        "reference_fragments_ms",
        "fragment_speedup",
    ] {
        assert!(
            json[key].as_f64().is_some_and(|v| v > 0.0),
            "{key} missing: {json}"
        );
    }
}

/// `bench --gem PRESET` times the same crystal with a gem preset's optics in the same rounds
/// (a gem costs more than the report's model: the ratio is above 1); a preset that is no gem,
/// or none at all, is bad input naming `--gem`.
#[test]
fn bench_times_a_gem_beside_the_crystal() {
    let out = vkcrystal(&[
        "--validation",
        "bench",
        "--width",
        "24",
        "--height",
        "24",
        "--frames",
        "1",
        "--json",
        "--gem",
        "glass",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("[vulkan"), "validation messages: {stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert!(json["gem_ms"].as_f64().is_some_and(|v| v > 0.0), "{json}");
    assert!(
        json["gem_ratio"].as_f64().is_some_and(|v| v > 1.0),
        "{json}"
    );
    // The environment's pixels and then the traced ones (lavapipe counts whole 4x4 blocks).
    assert!(
        json["gem_fragment_invocations"]
            .as_u64()
            .is_some_and(|v| v > 24 * 24),
        "{json}"
    );
    let plain = vkcrystal(&[
        "bench", "--width", "24", "--height", "24", "--frames", "1", "--json",
    ]);
    let json: serde_json::Value = serde_json::from_slice(&plain.stdout).expect("one JSON object");
    assert!(json["gem_ms"].is_null(), "no gem asked for: {json}");
    assert!(json["gem_fragment_invocations"].is_null(), "{json}");
    for (name, needle) in [
        ("seed", "optics is \"report\""),
        ("nope", "no built-in preset"),
    ] {
        let out = vkcrystal(&["bench", "--frames", "1", "--gem", name]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--gem {name}: {stderr}");
        assert!(stderr.contains(&format!("--gem {name}")), "{stderr}");
        assert!(stderr.contains(needle), "{stderr}");
    }
}

#[test]
fn render_writes_the_png_and_prints_its_path() {
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-render.png");
    let _ = std::fs::remove_file(&path);
    let out = vkcrystal(&[
        "--validation",
        "render",
        "--width",
        "64",
        "--height",
        "48",
        "-o",
        path.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("[vulkan"), "validation messages: {stderr}");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        path.to_str().unwrap()
    );
    let image = image::open(&path).expect("a PNG was written");
    assert_eq!((image.width(), image.height()), (64, 48));
}

#[test]
fn version_prints_the_spirv_fingerprint() {
    let out = vkcrystal(&["--version"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        text.trim(),
        format!(
            "vkcrystal {} (SPIR-V {})",
            env!("CARGO_PKG_VERSION"),
            vkcrystal::spirv::fingerprint()
        )
    );
}

/// `vkcrystal properties` lists every row of the table with its default, and each default it
/// prints is a value `--set` accepts and that reads back the same.
#[test]
fn properties_lists_the_table_validation_uses() {
    use vkcrystal::core::properties::PROPERTIES;
    let defaults = vkcrystal::CrystalParams::default();
    let out = vkcrystal(&["properties"]);
    assert!(out.status.success());
    let table = String::from_utf8_lossy(&out.stdout);
    assert_eq!(table.lines().count(), PROPERTIES.len() + 1, "{table}");
    for p in PROPERTIES {
        assert!(
            table
                .lines()
                .any(|l| l.split_whitespace().next() == Some(p.name)),
            "{} missing: {table}",
            p.name
        );
    }
    let out = vkcrystal(&["properties", "--json"]);
    assert!(out.status.success());
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.len(), PROPERTIES.len());
    for (row, p) in rows.iter().zip(PROPERTIES) {
        assert_eq!(row["name"], p.name);
        assert_eq!(row["type"], p.kind.type_name());
        assert_eq!(row["unit"], p.unit);
        assert_eq!(row["description"], p.description);
        // Numbers as numbers of their type (integers as integers), a direction as three
        // numbers, the rest as text; the text form is what `--set` takes.
        use vkcrystal::core::properties::Kind;
        let value = &row["default"];
        let number = |v: &serde_json::Value| {
            let text = v.as_f64().unwrap().to_string();
            match text.contains('.') || text.contains('e') {
                true => text,
                false => format!("{text}.0"),
            }
        };
        let text = match p.kind {
            Kind::Int { .. } => {
                assert!(value.is_i64(), "{}: {value}", p.name);
                for bound in ["min", "max"] {
                    assert!(row[bound].is_i64(), "{}: {bound} {}", p.name, row[bound]);
                }
                value.to_string()
            }
            Kind::Float { .. } => {
                assert!(value.is_f64(), "{}: {value}", p.name);
                number(value)
            }
            Kind::Abbe if value.is_number() => number(value),
            Kind::Direction => value
                .as_array()
                .unwrap_or_else(|| panic!("{}: {value}", p.name))
                .iter()
                .map(number)
                .collect::<Vec<_>>()
                .join(","),
            _ => value
                .as_str()
                .unwrap_or_else(|| panic!("{}: {value}", p.name))
                .to_string(),
        };
        let default = text.as_str();
        assert_eq!(
            Some(default.to_string()),
            defaults.get(p.name),
            "{}",
            p.name
        );
        let mut params = vkcrystal::CrystalParams {
            seed: 99,
            cell_density: 7.0,
            ..vkcrystal::CrystalParams::default()
        };
        params
            .apply_assignment(&format!("{}={default}", p.name))
            .unwrap_or_else(|e| panic!("{}: the listed default is refused: {e}", p.name));
        assert_eq!(params.get(p.name).as_deref(), Some(default), "{}", p.name);
    }
}

/// Each completion script is accepted by its shell where the shell is installed (bash always:
/// ./dev.sh's machines have it); bash's completes `--preset` with the presets' names and
/// `--set` with the properties' keys, as zsh's and fish's offer them.
#[test]
fn completion_scripts_are_accepted_by_their_shells() {
    for (shell, check) in [
        ("bash", Some(("bash", "-n"))),
        ("zsh", Some(("zsh", "-n"))),
        ("fish", Some(("fish", "--no-execute"))),
        ("elvish", None),
        ("powershell", None),
    ] {
        let out = vkcrystal(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let script = String::from_utf8_lossy(&out.stdout);
        for sub in ["render", "export", "properties", "completions"] {
            assert!(script.contains(sub), "{shell}: no {sub}");
        }
        let Some((program, flag)) = check else {
            continue;
        };
        // Where the shell completes values: the presets' names and the properties' keys.
        for word in ["amethyst", "diamond", "cell_density=", "bounces="] {
            assert!(script.contains(word), "{shell}: does not offer {word}");
        }
        let path = std::env::temp_dir().join(format!(
            "vkcrystal-completion-{}.{shell}",
            std::process::id()
        ));
        std::fs::write(&path, &out.stdout).unwrap();
        let run = Command::new(program).arg(flag).arg(&path).output();
        std::fs::remove_file(&path).unwrap();
        match run {
            Ok(run) => assert!(
                run.status.success(),
                "{program} refuses the script: {}",
                String::from_utf8_lossy(&run.stderr)
            ),
            Err(e) if shell != "bash" && e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => panic!("{program}: {e}"),
        }
    }
    // bash itself, asked as it asks at a Tab.
    let script = String::from_utf8(vkcrystal(&["completions", "bash"]).stdout).unwrap();
    for (words, expected) in [
        ("render --preset am", "amethyst"),
        ("render --set displ", "displacement="),
        ("batch --set bou", "bounces="),
    ] {
        let line = format!(
            "{script}\nCOMP_WORDS=(vkcrystal {words}); COMP_CWORD=${{#COMP_WORDS[@]}}; \
             COMP_CWORD=$((COMP_CWORD - 1)); _vkcrystal vkcrystal \"${{COMP_WORDS[COMP_CWORD]}}\" \
             \"${{COMP_WORDS[COMP_CWORD-1]}}\"; echo \"${{COMPREPLY[@]}}\""
        );
        let out = Command::new("bash").arg("-c").arg(&line).output().unwrap();
        let offered = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            offered.trim(),
            expected,
            "{words}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// `vkcrystal man` writes a page for the command and one per subcommand, each a roff page
/// naming its own options.
#[test]
fn man_pages_one_per_subcommand() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("man");
    let _ = std::fs::remove_dir_all(&dir);
    let out = vkcrystal(&["man", "-o", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut pages: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    pages.sort();
    let subcommands = [
        "batch",
        "bench",
        "completions",
        "environment",
        "export",
        "figures",
        "info",
        "man",
        "presets",
        "properties",
        "render",
        "turntable",
        "view",
    ];
    let mut expected: Vec<String> = subcommands
        .iter()
        .map(|s| format!("vkcrystal-{s}.1"))
        .chain(["vkcrystal.1".to_string()])
        .collect();
    expected.sort();
    assert_eq!(pages, expected);
    let render = std::fs::read_to_string(dir.join("vkcrystal-render.1")).unwrap();
    assert!(
        render.starts_with(".ie") || render.contains(".TH"),
        "{render}"
    );
    assert!(render.contains("supersample"), "{render}");
    let export = std::fs::read_to_string(dir.join("vkcrystal-export.1")).unwrap();
    assert!(!export.contains("samples"), "{export}");
}

/// The subcommands that make no image offer no image options: each is refused (exit 2,
/// naming it), as `--validation` is where no device is made.
#[test]
fn subcommands_refuse_the_options_they_do_not_use() {
    let glb = std::env::temp_dir().join(format!("vkcrystal-unused-{}.glb", std::process::id()));
    let glb = glb.to_str().unwrap();
    for option in [
        "--samples=1",
        "--view=normals",
        "--geometry=mesh",
        "--quality=reference",
        "--width=64",
        "--validation",
    ] {
        for args in [
            vec!["export", "-o", glb, option],
            vec!["presets", option],
            vec!["properties", option],
        ] {
            let out = vkcrystal(&args);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
            let name = option.split('=').next().unwrap();
            assert!(stderr.contains(name), "{args:?}: {stderr}");
        }
    }
    for args in [
        ["--validation", "export", "-o", glb],
        ["--validation", "presets", "", ""],
    ] {
        let args: Vec<&str> = args.into_iter().filter(|a| !a.is_empty()).collect();
        let out = vkcrystal(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("--validation"), "{args:?}: {stderr}");
    }
    assert!(!std::path::Path::new(glb).exists());
}

/// The long options `vkcrystal SUBCOMMAND --help` offers (clap's own list), less --help and
/// --version.
fn offered(subcommand: &str) -> Vec<String> {
    let out = vkcrystal(&[subcommand, "--help"]);
    assert!(out.status.success(), "{subcommand} --help");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.starts_with(' ') && l.trim_start().starts_with('-'))
        .filter_map(|l| l.split_whitespace().find(|w| w.starts_with("--")))
        .map(|w| w.trim_end_matches(',').to_string())
        .filter(|w| w != "--help" && w != "--version")
        .collect()
}

/// What a run leaves: its exit code, its output files (name and a hash of the bytes), its
/// stdout, and its stderr without its timings (bench's stdout too).
/// Each run starts in an empty folder holding only `jobs.toml` (two jobs).
type Observation = (Option<i32>, Vec<(String, u64)>, String, String);

/// On X display `display` where given.
fn observed(dir: &std::path::Path, args: &[&str], display: Option<&str>) -> Observation {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("jobs.toml"),
        "[[job]]\ncell_density = 2.5\n\n[[job]]\ndisplacement = 0.3\n",
    )
    .unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_vkcrystal"));
    command
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0");
    if let Some(display) = display {
        command.env("DISPLAY", display);
    }
    let out = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success() || out.status.code() == Some(2),
        "{args:?}: {stderr}"
    );
    let hash = |bytes: &[u8]| {
        bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let mut files: Vec<(String, u64)> = walk(dir)
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (
                p.strip_prefix(dir).unwrap().display().to_string(),
                hash(&bytes),
            )
        })
        .collect();
    files.sort();
    // Decimal numbers, and the whole numbers of a duration or a rate ("12 ms", "(9017
    // triangles/s)"), differ from run to run.
    let without_decimals = |text: &str| -> String {
        let words: Vec<&str> = text.split_whitespace().collect();
        let timing = |i: usize| {
            let word = words[i];
            let next = words.get(i + 1).copied().unwrap_or("");
            let unit = next.contains("/s")
                || matches!(next.trim_end_matches([')', ',', '.', ';']), "s" | "ms");
            word.chars().any(|c| c.is_ascii_digit()) && (word.contains('.') || unit)
        };
        (0..words.len())
            .filter(|&i| !timing(i))
            .map(|i| words[i])
            .collect::<Vec<_>>()
            .join(" ")
    };
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    // bench prints its timings (its frame counts and pipeline statistics stay).
    let stdout = match args.first() {
        Some(&"bench") => without_decimals(&stdout),
        // batch prints each path as its encoder thread finishes it: in any order.
        Some(&"batch") => {
            let mut lines: Vec<&str> = stdout.lines().collect();
            lines.sort_unstable();
            lines.join("\n")
        }
        _ => stdout,
    };
    (out.status.code(), files, stdout, without_decimals(&stderr))
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// `base` with the options of `change`: one the base already gives (`-o`, `--output`, or the
/// same flag) takes the new value in its place, the others are added.
fn with<'a>(base: &[&'a str], change: &[&'a str]) -> Vec<&'a str> {
    let mut args = base.to_vec();
    let mut i = 0;
    while i < change.len() {
        let flag = change[i];
        let value = change.get(i + 1).filter(|v| !v.starts_with("--"));
        let same = |a: &str| {
            a == flag || (matches!(a, "-o" | "--output") && matches!(flag, "-o" | "--output"))
        };
        match (args.iter().position(|a| same(a)), value) {
            (Some(at), Some(v)) => args[at + 1] = v,
            (_, Some(v)) => args.extend([flag, v]),
            (_, None) => args.push(flag),
        }
        i += if value.is_some() { 2 } else { 1 };
    }
    args
}

/// Every option of the subcommands below, walked from clap's own `--help`: each, given a value
/// other than its default, changes what the run leaves (its files, its output or its
/// messages) or is refused; an option without a case here fails the test, so none is offered
/// unused (`view` and `bench` below).
#[test]
fn every_option_changes_something() {
    let scratch = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("options");
    // render's, turntable's and batch's look: the drawing options and the image size.
    let look = |set| {
        [
            drawing_options(set, &["--samples", "4"]),
            vec![
                ("--width", &["--width", "20"][..]),
                ("--height", &["--height", "20"]),
                // Beside a base run's --width and --height: refused (the two forms are one
                // option; command_line_rules checks that --size draws what they draw).
                ("--size", &["--size", "20x20"]),
            ],
        ]
        .concat()
    };
    let cases: Vec<Case> = vec![
        (
            "render",
            &[
                "render",
                "--width",
                "24",
                "--height",
                "24",
                "--samples",
                "1",
            ],
            [
                look(&["--set", "seed=3"]),
                vec![
                    ("--output", &["--output", "other.png"]),
                    ("--bit-depth", &["--bit-depth", "16"]),
                    ("--jpeg-quality", &["-o", "c.jpg", "--jpeg-quality", "30"]),
                    ("--transparent-background", &["--transparent-background"]),
                    ("--supersample", &["--supersample", "2"]),
                    ("--timings", &["--timings"]),
                    ("--capture", &["--capture", "c.rdc"]),
                ],
            ]
            .concat(),
        ),
        (
            "export",
            &["export", "--detail", "8"],
            vec![
                ("--preset", &["--preset", "amethyst"]),
                ("--set", &["--set", "seed=3"]),
                ("--output", &["--output", "c.obj"]),
                ("--detail", &["--detail", "12"]),
                ("--scale", &["--scale", "2"]),
            ],
        ),
        (
            "figures",
            &["figures", "--size", "64", "--samples", "1"],
            vec![
                ("--output", &["--output", "elsewhere"]),
                ("--size", &["--size", "72"]),
                ("--samples", &["--samples", "4"]),
                ("--properties", &["--properties"]),
                ("--validation", &["--validation"]),
            ],
        ),
        (
            "turntable",
            &[
                "turntable",
                "--width",
                "24",
                "--height",
                "24",
                "--samples",
                "1",
                "--frames",
                "2",
                "-o",
                "t.gif",
            ],
            [
                look(&["--set", "seed=3"]),
                vec![
                    ("--output", &["--output", "t.png"]),
                    ("--frames", &["--frames", "3"]),
                    ("--fps", &["--fps", "10"]),
                    ("--pitch", &["--pitch", "30"]),
                    ("--light-follows-camera", &["--light-follows-camera"]),
                    ("--transparent-background", &["--transparent-background"]),
                ],
            ]
            .concat(),
        ),
        (
            "batch",
            &[
                "batch",
                "--grid",
                "seed=0..2",
                "-o",
                "out/{seed}.png",
                "--width",
                "24",
                "--height",
                "24",
                "--samples",
                "1",
            ],
            [
                look(&["--set", "cell_density=2"]),
                vec![
                    ("--jobs", &["--jobs", "jobs.toml"]),
                    ("--grid", &["--grid", "seed=0..3"]),
                    ("--output", &["--output", "other/{seed}.png"]),
                    ("--shard", &["--shard", "1/2"]),
                    ("--shard-count", &["--shard-count", "2"]),
                    ("--bit-depth", &["--bit-depth", "16"]),
                    (
                        "--jpeg-quality",
                        &["-o", "out/{seed}.jpg", "--jpeg-quality", "30"],
                    ),
                    ("--transparent-background", &["--transparent-background"]),
                    ("--encoders", &["--encoders", "1"]),
                    ("--dry-run", &["--dry-run"]),
                    ("--capture-job", &["--capture-job", "1"]),
                ],
            ]
            .concat(),
        ),
        ("info", &["info"], vec![("--validation", &["--validation"])]),
        ("properties", &["properties"], vec![("--json", &["--json"])]),
        ("man", &["man"], vec![("--output", &["--output", "pages"])]),
        (
            "environment",
            &["environment", "--width", "16"],
            vec![
                ("--output", &["--output", "other.exr"]),
                ("--width", &["--width", "32"]),
            ],
        ),
    ];
    walk_options(&scratch, &cases, None);
}

/// The options every subcommand that draws takes, each with arguments that change its run:
/// `--set` and `--samples` as given (a batch's grid sets the seed; each base run gives its own
/// sample count).
fn drawing_options(
    set: &'static [&'static str],
    samples: &'static [&'static str],
) -> Vec<(&'static str, &'static [&'static str])> {
    vec![
        ("--preset", &["--preset", "amethyst"]),
        ("--set", set),
        ("--validation", &["--validation"]),
        ("--samples", samples),
        ("--view", &["--view", "normals"]),
        ("--geometry", &["--geometry", "mesh"]),
        ("--quality", &["--quality", "reference"]),
    ]
}

/// The base run's arguments and, per option, the arguments that change it, by subcommand.
type Case<'a> = (&'a str, &'a [&'a str], Vec<(&'a str, &'a [&'a str])>);

/// Checks that `cases` list every option each subcommand's `--help` offers, and that each
/// changes what the run leaves (on X display `display` where given).
fn walk_options(scratch: &std::path::Path, cases: &[Case], display: Option<&str>) {
    let observed = |dir: &std::path::Path, args: &[&str]| observed(dir, args, display);
    for (subcommand, base, options) in cases {
        let mut expected = offered(subcommand);
        expected.sort();
        let mut listed: Vec<String> = options.iter().map(|(name, _)| name.to_string()).collect();
        listed.sort();
        assert_eq!(
            expected, listed,
            "{subcommand}: the options --help offers and those this test changes"
        );
        let baseline = observed(&scratch.join(subcommand).join("base"), base);
        // What a run leaves must not change from run to run, or every option would seem to
        // change something.
        assert_eq!(
            observed(&scratch.join(subcommand).join("again"), base),
            baseline,
            "{subcommand}: the same run left something else the second time"
        );
        for (name, change) in options.iter() {
            // A jpeg's quality is compared with a jpeg's default.
            let reference = if *name == "--jpeg-quality" {
                let jpeg = with(base, &change[..2]);
                observed(&scratch.join(subcommand).join("jpeg"), &jpeg)
            } else {
                baseline.clone()
            };
            let args = with(base, change);
            let dir = scratch.join(subcommand).join(name.trim_start_matches('-'));
            let changed = observed(&dir, &args);
            assert_ne!(changed, reference, "{subcommand} {name}: changed nothing");
        }
    }
}

/// The walk above for the viewer (under Xvfb: two frames and a screenshot of the crystal; its
/// closing line names the present mode, the panel's state and RenderDoc) and the benchmark
/// (one frame a variant at 24x24).
#[test]
fn every_view_and_bench_option_changes_something() {
    let scratch = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("options-window");
    let x = common::XServer::start();
    let cases: Vec<Case> = vec![
        (
            "view",
            &[
                "view",
                "--size",
                "48x48",
                "--exit-after-frames",
                "2",
                "--screenshot",
                "s.png",
            ],
            [
                drawing_options(&["--set", "seed=3"], &["--samples", "1"]),
                vec![
                    ("--size", &["--size", "40x48"][..]),
                    ("--width", &["--width", "40"]),
                    ("--height", &["--height", "48"]),
                    ("--present", &["--present", "immediate"]),
                    ("--exit-after-frames", &["--exit-after-frames", "3"]),
                    ("--screenshot", &["--screenshot", "other.png"]),
                    ("--hide-panel", &["--hide-panel"]),
                    ("--renderdoc", &["--renderdoc"]),
                ],
            ]
            .concat(),
        ),
        (
            "bench",
            &[
                "bench",
                "--width",
                "24",
                "--height",
                "24",
                "--frames",
                "1",
                "--samples",
                "1",
            ],
            // bench times the shaded crystal at both qualities: no --view, no --quality.
            drawing_options(&["--set", "seed=3"], &["--samples", "4"])
                .into_iter()
                .filter(|(name, _)| !matches!(*name, "--view" | "--quality"))
                .chain([
                    ("--width", &["--width", "20"][..]),
                    ("--height", &["--height", "20"]),
                    ("--size", &["--size", "20x20"]),
                    ("--frames", &["--frames", "2"]),
                    ("--json", &["--json"]),
                    ("--gem", &["--gem", "glass"]),
                    ("--sweep", &["--sweep", "--sweep-dir", "."]),
                    // Only with --sweep: refused without it.
                    ("--sweep-dir", &["--sweep-dir", "."]),
                    ("--capture", &["--capture", "c.rdc"]),
                ])
                .collect(),
        ),
    ];
    walk_options(&scratch, &cases, Some(&x.display));
}

/// `environment` writes the built-in studio: as OpenEXR it reads back as the very map the
/// renderer builds in (a gem drawn with the file is the built-in's image byte for byte), as
/// Radiance HDR within its 8-bit mantissas (the image within 1 of 255 in every channel); an
/// odd width or another extension is bad input.
#[test]
fn environment_writes_the_built_in_studio() {
    let dir = common::scratch_dir("command-line", "environment");
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_vkcrystal"))
            .args(args)
            .current_dir(&dir)
            .output()
            .expect("run vkcrystal");
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        (out.status.code(), stderr)
    };
    for file in ["studio.exr", "studio.hdr"] {
        assert_eq!(run(&["environment", "-o", file]).0, Some(0), "{file}");
    }
    let render = |extra: &[&str], png: &str| {
        let mut args = vec![
            "render", "--preset", "glass", "--width", "64", "--height", "64", "-o", png,
        ];
        args.extend_from_slice(extra);
        let (code, stderr) = run(&args);
        assert_eq!(code, Some(0), "{stderr}");
        image::open(dir.join(png)).unwrap().to_rgba8()
    };
    let built_in = render(&[], "built-in.png");
    let exr = render(&["--set", "environment=studio.exr"], "exr.png");
    assert!(built_in == exr, "the .exr is not the built-in map");
    let hdr = render(&["--set", "environment=studio.hdr"], "hdr.png");
    let largest = built_in
        .as_raw()
        .iter()
        .zip(hdr.as_raw())
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap();
    assert!(
        largest <= 1,
        "the .hdr's image is {largest} of 255 from the built-in's"
    );
    for (args, culprit) in [
        (&["environment", "--width", "513"][..], "--width 513"),
        (&["environment", "-o", "studio.png"], "studio.png"),
    ] {
        let (code, stderr) = run(args);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(culprit), "{args:?}: {stderr}");
    }
}

/// `properties` gives the limits this device puts on a property where they are narrower than
/// its type's (tessellation: `info`'s maxTessellationGenerationLevel), and the type's own where
/// no device can be made.
#[test]
fn properties_shows_the_devices_narrower_limits() {
    let info = String::from_utf8(vkcrystal(&["info"]).stdout).unwrap();
    let level: i64 = info
        .lines()
        .find_map(|l| l.strip_prefix("maxTessellationGenerationLevel:"))
        .expect("info names the limit")
        .trim()
        .parse()
        .unwrap();
    let tessellation = |driver: Option<&str>| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_vkcrystal"));
        command.args(["properties", "--json"]);
        if let Some(d) = driver {
            command.env("VK_DRIVER_FILES", d);
        }
        let out = command.output().unwrap();
        assert!(out.status.success());
        let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
        rows.into_iter()
            .find(|r| r["name"] == "tessellation")
            .unwrap()
    };
    let row = tessellation(None);
    assert_eq!(row["max"], 255, "{row}");
    assert_eq!(
        row["device_max"].as_i64(),
        Some(level).filter(|l| *l < 255),
        "{row}"
    );
    let table = String::from_utf8(vkcrystal(&["properties"]).stdout).unwrap();
    let line = table
        .lines()
        .find(|l| l.starts_with("tessellation"))
        .unwrap();
    assert!(
        line.contains(&format!("1 to {level} (this device)")),
        "{line}"
    );
    let row = tessellation(Some("/nonexistent/driver.json"));
    assert!(row["device_max"].is_null(), "{row}");
}
