//! The committed SPIR-V (`shaders/spirv/`, what every dependent builds with) must be exactly
//! what build.rs compiles from `shaders/` with the `shader-compiler` feature. Run with that
//! feature (./dev.sh test does); `VKCRYSTAL_BLESS=1` rewrites the committed files instead of
//! failing (./dev.sh spirv).
#![cfg(feature = "shader-compiler")]

use std::path::{Path, PathBuf};

fn committed_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("shaders/spirv")
}

fn bless() -> bool {
    std::env::var_os("VKCRYSTAL_BLESS").is_some()
}

#[test]
fn committed_spirv_is_what_build_rs_compiles() {
    let dir = committed_dir();
    let mut stale = Vec::new();
    for (name, compiled) in vkcrystal::spirv::ALL {
        let path = dir.join(format!("{name}.spv"));
        if bless() {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, compiled).unwrap();
            continue;
        }
        match std::fs::read(&path) {
            Ok(committed) if committed == *compiled => {}
            Ok(committed) => stale.push(format!(
                "{}: {} bytes committed, {} compiled from shaders/{name}",
                path.display(),
                committed.len(),
                compiled.len()
            )),
            Err(e) => stale.push(format!("{}: {e}", path.display())),
        }
    }
    // Every shader source has its SPIR-V in the list (and so in the package).
    let sources: Vec<String> = std::fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            [".vert", ".tesc", ".tese", ".frag"]
                .iter()
                .any(|x| n.ends_with(x))
        })
        .collect();
    for source in &sources {
        assert!(
            vkcrystal::spirv::ALL.iter().any(|(n, _)| n == source),
            "shaders/{source} is not in vkcrystal::spirv::ALL"
        );
    }
    assert!(
        stale.is_empty(),
        "stale committed SPIR-V (refresh with `./dev.sh spirv`):\n  {}",
        stale.join("\n  ")
    );
}

#[test]
fn the_examples_committed_spirv_is_what_build_rs_compiles() {
    let compiled_dir = PathBuf::from(env!("OUT_DIR")).join("examples");
    let committed_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/shaders");
    let mut stale = Vec::new();
    let mut count = 0;
    for entry in std::fs::read_dir(&compiled_dir).expect("build.rs compiled examples/shaders") {
        let compiled_path = entry.unwrap().path();
        let name = compiled_path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let compiled = std::fs::read(&compiled_path).unwrap();
        let path = committed_dir.join(&name);
        count += 1;
        if bless() {
            std::fs::write(&path, &compiled).unwrap();
            continue;
        }
        if std::fs::read(&path).ok().as_ref() != Some(&compiled) {
            stale.push(path.display().to_string());
        }
    }
    assert!(count >= 2, "the floor's two stages");
    assert!(
        stale.is_empty(),
        "stale committed SPIR-V (refresh with `./dev.sh spirv`): {}",
        stale.join(", ")
    );
}

#[test]
fn committed_source_hash_is_current() {
    let current = include_str!(concat!(env!("OUT_DIR"), "/sources.fnv"));
    let path = committed_dir().join("sources.fnv");
    if bless() {
        std::fs::write(&path, current).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        committed.trim(),
        current.trim(),
        "{} is stale: the shaders changed since it was written (refresh with `./dev.sh spirv`)",
        path.display()
    );
}

/// Every shader source is ASCII: the SPIR-V's debug information carries the source text, split
/// into strings where the compiler likes, and a character of several bytes cut in two makes a
/// module that SPIR-V readers (rspirv, the tests' reflection) refuse.
#[test]
fn shader_sources_are_ascii() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut offenders = Vec::new();
    for dir in [root.clone(), root.join("include")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() || path.extension().is_some_and(|e| e == "spv") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for (i, line) in text.lines().enumerate() {
                if !line.is_ascii() {
                    offenders.push(format!("{}:{}", path.display(), i + 1));
                }
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "non-ASCII shader source at {}",
        offenders.join(", ")
    );
}
