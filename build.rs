//! Provides the SPIR-V of every shader under `shaders/`.
//!
//! Without the `shader-compiler` feature (every crate that depends on vkcrystal) the committed
//! `shaders/spirv/*.spv` are used as they are; this script only checks that they were built
//! from the GLSL beside them (`shaders/spirv/sources.fnv` holds a hash of the sources) and
//! stops the build, naming what changed, where they were not.
//!
//! With `shader-compiler` (this repository's ./dev.sh and CI) every
//! `shaders/*.{vert,tesc,tese,frag}` is compiled with shaderc into `$OUT_DIR/<name>.spv`;
//! `#include "x.glsl"` resolves against the including file's folder, then `shaders/include/`.
//! Errors name the file and line and stop the build. `tests/spirv.rs` fails, naming the file,
//! when the committed SPIR-V differs from what this compiles, and refreshes it with
//! `VKCRYSTAL_BLESS=1`.

use std::path::{Path, PathBuf};

const STAGES: &[&str] = &["vert", "tesc", "tese", "frag"];

/// The shader sources: (path relative to `shaders/`, full path), sorted.
fn sources(shader_dir: &Path) -> Vec<(String, PathBuf)> {
    let mut out = Vec::new();
    for (dir, prefix) in [
        (shader_dir.to_path_buf(), ""),
        (shader_dir.join("include"), "include/"),
    ] {
        for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let path = entry.expect("dir entry").path();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if path.is_file() && (STAGES.contains(&ext) || ext == "glsl") {
                let name = path.file_name().unwrap().to_string_lossy().into_owned();
                out.push((format!("{prefix}{name}"), path));
            }
        }
    }
    out.sort();
    out
}

/// FNV-1a (64 bit) over every source's relative path and text (line endings normalised), as
/// 16 hex digits: the fingerprint `shaders/spirv/sources.fnv` records.
fn source_hash(sources: &[(String, PathBuf)]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for (name, path) in sources {
        let text =
            std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        eat(name.as_bytes());
        eat(&[0]);
        eat(text.replace('\r', "").as_bytes());
        eat(&[0]);
    }
    format!("{h:016x}")
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let shader_dir = root.join("shaders");
    println!("cargo:rerun-if-changed={}", shader_dir.display());
    println!(
        "cargo:rerun-if-changed={}",
        shader_dir.join("include").display()
    );
    let sources = sources(&shader_dir);
    for (_, path) in &sources {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    let hash = source_hash(&sources);
    std::fs::write(out.join("sources.fnv"), format!("{hash}\n")).expect("write sources.fnv");

    #[cfg(feature = "shader-compiler")]
    {
        compile::all(&shader_dir, &shader_dir, &out, &sources);
        // The examples' own shaders (a host's floor), checked against their committed SPIR-V
        // by tests/spirv.rs like the crate's.
        let example_dir = root.join("examples/shaders");
        if example_dir.is_dir() {
            println!("cargo:rerun-if-changed={}", example_dir.display());
            let mut examples = Vec::new();
            for entry in std::fs::read_dir(&example_dir).expect("examples/shaders") {
                let path = entry.expect("dir entry").path();
                let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
                if STAGES.contains(&ext) {
                    println!("cargo:rerun-if-changed={}", path.display());
                    let name = path.file_name().unwrap().to_string_lossy().into_owned();
                    examples.push((name, path));
                }
            }
            examples.sort();
            let example_out = out.join("examples");
            std::fs::create_dir_all(&example_out).expect("create OUT_DIR/examples");
            compile::all(&example_dir, &shader_dir, &example_out, &examples);
        }
    }

    #[cfg(not(feature = "shader-compiler"))]
    check_committed(&shader_dir, &sources, &hash);
}

/// Stops the build where the committed SPIR-V is missing or was built from other sources.
#[cfg(not(feature = "shader-compiler"))]
fn check_committed(shader_dir: &Path, sources: &[(String, PathBuf)], hash: &str) {
    let spirv = shader_dir.join("spirv");
    let recorded_path = spirv.join("sources.fnv");
    println!("cargo:rerun-if-changed={}", recorded_path.display());
    let mut problems = Vec::new();
    for (name, _) in sources.iter().filter(|(n, _)| !n.starts_with("include/")) {
        let spv = spirv.join(format!("{name}.spv"));
        println!("cargo:rerun-if-changed={}", spv.display());
        if !spv.is_file() {
            problems.push(format!("{} is missing", spv.display()));
        }
    }
    let recorded = std::fs::read_to_string(&recorded_path).unwrap_or_default();
    if recorded.trim() != hash {
        problems.push(format!(
            "{} records sources {} but shaders/ now hashes to {hash}: the GLSL changed since the \
             SPIR-V was compiled",
            recorded_path.display(),
            if recorded.trim().is_empty() {
                "(none)"
            } else {
                recorded.trim()
            }
        ));
    }
    if !problems.is_empty() {
        for p in &problems {
            println!("cargo:warning={p}");
        }
        eprintln!(
            "the committed SPIR-V does not match shaders/:\n  {}\nrebuild it with \
             `VKCRYSTAL_BLESS=1 cargo test --features shader-compiler --test spirv` \
             (./dev.sh spirv), which needs libshaderc-dev, glslang-dev and spirv-tools",
            problems.join("\n  ")
        );
        std::process::exit(1);
    }
}

#[cfg(feature = "shader-compiler")]
mod compile {
    use std::path::{Path, PathBuf};

    const KINDS: &[(&str, shaderc::ShaderKind)] = &[
        ("vert", shaderc::ShaderKind::Vertex),
        ("tesc", shaderc::ShaderKind::TessControl),
        ("tese", shaderc::ShaderKind::TessEvaluation),
        ("frag", shaderc::ShaderKind::Fragment),
    ];

    /// Compiles the stage files of `sources` (in `source_dir`) into `out`; includes resolve
    /// against the including file's folder, then `shader_dir/include`.
    pub fn all(source_dir: &Path, shader_dir: &Path, out: &Path, sources: &[(String, PathBuf)]) {
        let include_dir = shader_dir.join("include");
        let compiler = shaderc::Compiler::new().expect("shaderc compiler");

        let mut failed = false;
        for (_, path) in sources.iter().filter(|(n, _)| !n.starts_with("include/")) {
            let Some(ext) = path.extension().and_then(|e| e.to_str()) else {
                continue;
            };
            let Some(&(_, kind)) = KINDS.iter().find(|(e, _)| *e == ext) else {
                continue;
            };
            let source = std::fs::read_to_string(path).expect("read shader");
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let mut options = shaderc::CompileOptions::new().expect("shaderc options");
            options.set_optimization_level(shaderc::OptimizationLevel::Performance);
            options.set_target_env(
                shaderc::TargetEnv::Vulkan,
                shaderc::EnvVersion::Vulkan1_2 as u32,
            );
            options.set_warnings_as_errors();
            // Keeps OpName/OpMemberName, so tests and validation messages can name members.
            options.set_generate_debug_info();
            let inc_dir = include_dir.clone();
            let src_dir = source_dir.to_path_buf();
            options.set_include_callback(move |requested, _type, requester, _depth| {
                resolve_include(requested, requester, &src_dir, &inc_dir)
            });
            match compiler.compile_into_spirv(&source, kind, &name, "main", Some(&options)) {
                Ok(artifact) => {
                    if artifact.get_num_warnings() > 0 {
                        println!("cargo:warning={}", artifact.get_warning_messages());
                    }
                    let spv = out.join(format!("{name}.spv"));
                    std::fs::write(&spv, artifact.as_binary_u8()).expect("write SPIR-V");
                }
                Err(err) => {
                    // shaderc's messages read "file:line: error: ...".
                    eprintln!("shader compilation failed: {}\n{err}", path.display());
                    for line in err.to_string().lines() {
                        println!("cargo:warning={line}");
                    }
                    failed = true;
                }
            }
        }
        if failed {
            std::process::exit(1);
        }
    }

    fn resolve_include(
        requested: &str,
        requester: &str,
        shader_dir: &Path,
        include_dir: &Path,
    ) -> Result<shaderc::ResolvedInclude, String> {
        let requester_dir = Path::new(requester)
            .parent()
            .map(|p| {
                if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    shader_dir.join(p)
                }
            })
            .unwrap_or_else(|| shader_dir.to_path_buf());
        for dir in [requester_dir.as_path(), include_dir] {
            let candidate = dir.join(requested);
            if candidate.is_file() {
                let content = std::fs::read_to_string(&candidate)
                    .map_err(|e| format!("{}: {e}", candidate.display()))?;
                // Relative to shaders/, so the debug info (and the SPIR-V) is the same in every
                // checkout.
                let relative = candidate.strip_prefix(shader_dir).unwrap_or(&candidate);
                let resolved_name = relative
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy())
                    .collect::<Vec<_>>()
                    .join("/");
                return Ok(shaderc::ResolvedInclude {
                    resolved_name,
                    content,
                });
            }
        }
        Err(format!(
            "#include \"{requested}\" from {requester}: not found in {} or {}",
            requester_dir.display(),
            include_dir.display()
        ))
    }
}
