//! What users and maintainers read speaks of the software, not of how its work was organised:
//! no tracker numbers and no talk of who did what when, in the README, the docs, the code,
//! the shaders, the tests or the examples.

use crate::common;

use std::path::{Path, PathBuf};

/// The phrases refused, lower case (each written in two pieces, so that this file passes).
fn refused() -> Vec<String> {
    [
        ("iss", "ue #"),
        ("the iss", "ue"),
        ("iss", "ue's"),
        ("this ses", "sion"),
        ("last st", "op"),
        ("previous ses", "sion"),
    ]
    .iter()
    .map(|(a, b)| format!("{a}{b}"))
    .collect()
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files(&path, out);
        } else if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some(
                "rs" | "md"
                    | "glsl"
                    | "vert"
                    | "frag"
                    | "tesc"
                    | "tese"
                    | "c"
                    | "h"
                    | "toml"
                    | "sh"
                    | "py"
            )
        ) {
            out.push(path);
        }
    }
}

#[test]
fn no_words_about_how_the_work_was_organised() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths = vec![
        root.join("README.md"),
        root.join("build.rs"),
        root.join("dev.sh"),
    ];
    for dir in ["docs", "src", "tests", "examples", "shaders", "capi", ".ci"] {
        files(&root.join(dir), &mut paths);
    }
    let refused = refused();
    // "issue" followed by a number.
    let numbered = |line: &str| {
        line.match_indices("issue ")
            .any(|(i, m)| line[i + m.len()..].starts_with(|c: char| c.is_ascii_digit()))
    };
    let mut found = Vec::new();
    for path in &paths {
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            let lower = line.to_lowercase();
            if numbered(&lower) || refused.iter().any(|r| lower.contains(r.as_str())) {
                found.push(format!("{}:{}: {line}", path.display(), n + 1));
            }
        }
    }
    assert!(found.is_empty(), "process words:\n{}", found.join("\n"));
    assert!(
        paths.len() > 50,
        "the walk found only {} files",
        paths.len()
    );
}

/// One shell command the docs show: where, and the line.
struct Shown {
    origin: String,
    /// The block it is shown in (its file and first line), or its table cell's place.
    block: String,
    line: String,
}

/// The `vkcrystal` commands of every ```sh block of the README and the guide, and those in
/// the code spans of the README's "What it does" table; and the files the guide shows in
/// blocks such as ```toml file=looks.toml (written to the scratch folder first).
fn shown_commands(root: &Path) -> (Vec<Shown>, Vec<(String, String)>) {
    let mut docs = vec![root.join("README.md")];
    let mut guide: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    guide.sort();
    docs.extend(guide);
    let mut commands = Vec::new();
    let mut files = Vec::new();
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        let name = doc.strip_prefix(root).unwrap().display().to_string();
        let mut block: Option<(String, Vec<String>)> = None;
        let mut block_start = 0;
        let mut in_table = false;
        for (n, line) in text.lines().enumerate() {
            if let Some(info) = line.strip_prefix("```") {
                match block.take() {
                    Some((info, lines)) => {
                        if let Some(file) = info
                            .split_whitespace()
                            .find_map(|w| w.strip_prefix("file="))
                        {
                            files.push((file.to_string(), lines.join("\n") + "\n"));
                        }
                    }
                    None => {
                        block = Some((info.to_string(), Vec::new()));
                        block_start = n + 1;
                    }
                }
                continue;
            }
            if let Some((info, lines)) = &mut block {
                lines.push(line.to_string());
                let command = line.split(" # ").next().unwrap().trim();
                if info == "sh"
                    && (command.starts_with("vkcrystal ") || command.contains(" vkcrystal "))
                {
                    commands.push(Shown {
                        origin: format!("{name}:{}", n + 1),
                        block: format!("{name}:{block_start}"),
                        line: command.to_string(),
                    });
                }
                continue;
            }
            if name == "README.md" {
                if line.starts_with("## ") {
                    in_table = line == "## What it does";
                }
                if in_table && line.starts_with('|') {
                    for span in line.split('`').skip(1).step_by(2) {
                        if span.starts_with("vkcrystal ") {
                            commands.push(Shown {
                                origin: format!("{name}:{}", n + 1),
                                block: format!("{name}:{}:{}", n + 1, commands.len()),
                                line: span.to_string(),
                            });
                        }
                    }
                }
            }
        }
    }
    (commands, files)
}

/// The one switch the docs' commands run under: small sizes. Every image is 64 pixels a side
/// (the viewer's window 160x120, two frames), a turntable 3 frames, a benchmark 1 frame, a
/// mesh export detail 16, a grid range at most 4 values; nothing else changes.
fn small(line: &str) -> String {
    let words: Vec<String> = line.split_whitespace().map(str::to_string).collect();
    let sub = words
        .iter()
        .position(|w| w == "vkcrystal")
        .and_then(|i| words.get(i + 1))
        .cloned()
        .unwrap_or_default();
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let w = &words[i];
        let value = words.get(i + 1).cloned().unwrap_or_default();
        let replaced = match w.as_str() {
            "--width" | "--height" => Some("64".to_string()),
            "--frames" if sub == "turntable" => Some("3".to_string()),
            "--frames" if sub == "bench" => Some("1".to_string()),
            "--detail" => Some("16".to_string()),
            "--grid" => Some(shrink_range(&value)),
            _ => None,
        };
        out.push(w.clone());
        if let Some(v) = replaced {
            out.push(v);
            i += 2;
        } else {
            i += 1;
        }
    }
    let has = |flag: &str| words.iter().any(|w| w == flag);
    let mut extra: Vec<&str> = Vec::new();
    match sub.as_str() {
        "render" | "batch" | "turntable" | "bench" if !has("--width") => {
            extra.extend(["--width", "64", "--height", "64"])
        }
        _ => {}
    }
    match sub.as_str() {
        "turntable" if !has("--frames") => extra.extend(["--frames", "3"]),
        "bench" if !has("--frames") => extra.extend(["--frames", "1"]),
        "export" if !has("--detail") => extra.extend(["--detail", "16"]),
        "view" => extra.extend(["--size", "160x120", "--exit-after-frames", "2"]),
        _ => {}
    }
    // The options go right after the subcommand's own words (before a `:::` of parallel's).
    let at = out.iter().position(|w| w == ":::").unwrap_or(out.len());
    out.splice(at..at, extra.iter().map(|s| s.to_string()));
    out.join(" ")
}

/// `seed=0..1000` -> `seed=0..4`, `seed=1..=8` -> `seed=1..=4`; lists stay.
fn shrink_range(axis: &str) -> String {
    let Some((key, values)) = axis.split_once('=') else {
        return axis.to_string();
    };
    let (start, inclusive, end) = if let Some((a, b)) = values.split_once("..=") {
        (a, true, b)
    } else if let Some((a, b)) = values.split_once("..") {
        (a, false, b)
    } else {
        return axis.to_string();
    };
    let (Ok(a), Ok(b)) = (start.parse::<u64>(), end.parse::<u64>()) else {
        return axis.to_string();
    };
    let b = b.min(a + if inclusive { 3 } else { 4 });
    format!("{key}={a}..{}{b}", if inclusive { "=" } else { "" })
}

#[test]
fn the_small_switch_shrinks_sizes_only() {
    assert_eq!(
        small("vkcrystal turntable --width 1920 --height 1080 -o frames/"),
        "vkcrystal turntable --width 64 --height 64 -o frames/ --frames 3"
    );
    assert_eq!(
        small("vkcrystal batch --grid seed=0..1000 --grid cell_density=2,3.5,5 -o 'o/{seed}.png'"),
        "vkcrystal batch --grid seed=0..4 --grid cell_density=2,3.5,5 -o 'o/{seed}.png' --width 64 --height 64"
    );
    assert_eq!(
        small("parallel -j4 vkcrystal batch --grid seed=1..=8 -o 'c-{seed}.png' --shard {}/4 ::: 0 1"),
        "parallel -j4 vkcrystal batch --grid seed=1..=4 -o 'c-{seed}.png' --shard {}/4 --width 64 --height 64 ::: 0 1"
    );
    assert_eq!(
        small("vkcrystal export -o a.glb"),
        "vkcrystal export -o a.glb --detail 16"
    );
}

/// Every command the README and the guide show runs, under the small switch, in a scratch
/// folder with the files the guide shows, and succeeds.
#[test]
fn every_command_the_docs_show_runs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (commands, files) = shown_commands(root);
    assert!(
        commands.len() >= 25,
        "only {} commands found",
        commands.len()
    );
    let scratch = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("docs-commands");
    let _ = std::fs::remove_dir_all(&scratch);
    // Each block's commands in a folder of their own, in the order shown (a block's command
    // may read what an earlier one of the block wrote), holding only the files the guide
    // shows (so that one block's outputs are not another's), with one pipeline cache for all.
    let folder = |block: &str| {
        let dir = scratch.join(block.replace(['/', ':', '.'], "-"));
        if !dir.exists() {
            std::fs::create_dir_all(dir.join("docs")).unwrap();
            for (name, text) in &files {
                std::fs::write(dir.join(name), text).unwrap();
            }
        }
        dir
    };
    // Mesa's shader cache stays the one the rest of the suite shares (HOME and XDG_CACHE_HOME
    // above would give the docs' commands one of their own, where every pipeline, the gems'
    // among them, would be compiled again). Mesa appends `mesa_shader_cache` to each of these.
    let mesa_cache = std::env::var_os("MESA_SHADER_CACHE_DIR")
        .or_else(|| std::env::var_os("XDG_CACHE_HOME"))
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(|| scratch.join("cache"));
    let mut seen = std::collections::HashSet::new();
    let bin = Path::new(env!("CARGO_BIN_EXE_vkcrystal")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut display = None;
    let mut failures = Vec::new();
    for shown in &commands {
        let line = small(&shown.line);
        if !seen.insert((shown.block.clone(), line.clone())) {
            continue;
        }
        let dir = folder(&shown.block);
        if line.contains("vkcrystal view") && display.is_none() {
            display = Some(common::XServer::start());
        }
        let mut command = std::process::Command::new("bash");
        command
            .arg("-c")
            .arg(&line)
            .current_dir(&dir)
            .env("PATH", &path)
            .env("HOME", &dir)
            .env("XDG_CACHE_HOME", scratch.join("cache"))
            .env("MESA_SHADER_CACHE_DIR", &mesa_cache)
            .env("RUST_BACKTRACE", "0");
        if let Some(x) = &display {
            command.env("DISPLAY", &x.display);
        }
        let started = std::time::Instant::now();
        let out = command.output().unwrap();
        eprintln!(
            "{} ({:.1} s): {line}",
            shown.origin,
            started.elapsed().as_secs_f64()
        );
        if !out.status.success() {
            failures.push(format!(
                "{}: {line}\n  exit {:?}\n  {}",
                shown.origin,
                out.status.code(),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A heading's anchor as GitHub makes it: lower case, spaces to hyphens, punctuation but
/// hyphens and underscores dropped.
fn anchor_of(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The lines of a Markdown text outside its fenced code blocks, numbered from 1.
fn prose_lines(text: &str) -> Vec<(usize, &str)> {
    let mut in_block = false;
    let mut prose = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            in_block = !in_block;
        } else if !in_block {
            prose.push((n + 1, line));
        }
    }
    prose
}

/// The relative links of a Markdown text (`[text](target)`, outside code blocks and spans).
fn links_of(text: &str) -> Vec<(usize, String)> {
    let mut links = Vec::new();
    for (n, line) in prose_lines(text) {
        // Code spans hold no links.
        let prose: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        let mut rest = prose.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            let target = &after[..end];
            if !target.contains("://") && !target.starts_with("mailto:") {
                links.push((n, target.to_string()));
            }
            rest = &after[end..];
        }
    }
    links
}

/// Every link between the README, ARCHITECTURE.md and the guide names a file that exists, and
/// a heading of it where it names one.
#[test]
fn every_link_in_the_docs_resolves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut docs = vec![root.join("README.md"), root.join("ARCHITECTURE.md")];
    files(&root.join("docs"), &mut docs);
    docs.retain(|p| p.extension().is_some_and(|e| e == "md"));
    // A `#` line inside a code block (a shell comment) is not a heading.
    let headings = |path: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        prose_lines(&text)
            .into_iter()
            .filter_map(|(_, l)| l.strip_prefix('#'))
            .map(|l| anchor_of(l.trim_start_matches('#')))
            .collect()
    };
    let mut broken = Vec::new();
    let mut count = 0;
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        for (line, target) in links_of(&text) {
            count += 1;
            let (file, anchor) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            let path = if file.is_empty() {
                doc.clone()
            } else {
                doc.parent().unwrap().join(file)
            };
            let origin = format!("{}:{line}", doc.strip_prefix(root).unwrap().display());
            if !path.exists() {
                broken.push(format!("{origin}: {target}: no such file"));
            } else if let Some(anchor) = anchor {
                if !headings(&path).iter().any(|h| h == anchor) {
                    broken.push(format!("{origin}: {target}: no such heading"));
                }
            }
        }
    }
    assert!(count > 40, "only {count} links found");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}
