//! What users and maintainers read speaks of the software, not of how its work was organised:
//! no tracker numbers and no talk of who did what when, in the README, the docs, the code,
//! the shaders, the tests or the examples.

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
