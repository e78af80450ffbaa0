//! Compiles the GLSL shaders under `shaders/` to SPIR-V with shaderc.
//!
//! Every `shaders/*.{vert,tesc,tese,frag}` becomes `$OUT_DIR/<name>.spv`; `#include "x.glsl"`
//! resolves against the including file's folder, then `shaders/include/`. Errors name the file
//! and line and stop the build.

// Debian's libshaderc.so needs glslang's static archives; see crates/shaderc-link.
use shaderc_link as _;

use std::path::{Path, PathBuf};

const STAGES: &[(&str, shaderc::ShaderKind)] = &[
    ("vert", shaderc::ShaderKind::Vertex),
    ("tesc", shaderc::ShaderKind::TessControl),
    ("tese", shaderc::ShaderKind::TessEvaluation),
    ("frag", shaderc::ShaderKind::Fragment),
];

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let shader_dir = root.join("shaders");
    let include_dir = shader_dir.join("include");
    println!("cargo:rerun-if-changed={}", shader_dir.display());
    println!("cargo:rerun-if-changed={}", include_dir.display());

    let mut includes: Vec<PathBuf> = std::fs::read_dir(&include_dir)
        .expect("shaders/include")
        .map(|e| e.expect("dir entry").path())
        .collect();
    includes.sort();
    for path in &includes {
        println!("cargo:rerun-if-changed={}", path.display());
    }

    let compiler = shaderc::Compiler::new().expect("shaderc compiler");
    let mut sources: Vec<PathBuf> = std::fs::read_dir(&shader_dir)
        .expect("shaders/")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.is_file())
        .collect();
    sources.sort();

    let mut failed = false;
    for path in sources {
        let Some(ext) = path.extension().and_then(|e| e.to_str()) else {
            continue;
        };
        let Some(&(_, kind)) = STAGES.iter().find(|(e, _)| *e == ext) else {
            continue;
        };
        println!("cargo:rerun-if-changed={}", path.display());
        let source = std::fs::read_to_string(&path).expect("read shader");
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
        let src_dir = shader_dir.clone();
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
            return Ok(shaderc::ResolvedInclude {
                resolved_name: candidate.to_string_lossy().into_owned(),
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
