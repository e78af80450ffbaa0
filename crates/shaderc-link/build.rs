//! Emits link lines for glslang and SPIRV-Tools static archives when they are present.

use std::path::{Path, PathBuf};

/// The archives Debian's libshaderc.so needs, in link order.
const ARCHIVES: &[&str] = &[
    "glslang",
    "MachineIndependent",
    "OSDependent",
    "GenericCodeGen",
    "OGLCompiler",
    "HLSL",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
    "glslang-default-resource-limits",
];

fn candidate_dirs() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Ok(dir) = std::env::var("SHADERC_LINK_LIB_DIR") {
        dirs.push(PathBuf::from(dir));
    }
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    dirs.push(PathBuf::from(format!("/usr/lib/{arch}-linux-gnu")));
    dirs.push(PathBuf::from("/usr/lib"));
    dirs.push(PathBuf::from("/usr/local/lib"));
    dirs
}

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LINK_LIB_DIR");
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    // Only Linux systems with the split Debian packaging need this.
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("linux") {
        return;
    }
    let found = candidate_dirs().into_iter().find(|dir| {
        ARCHIVES
            .iter()
            .all(|name| Path::new(dir).join(format!("lib{name}.a")).is_file())
    });
    let Some(dir) = found else {
        println!(
            "cargo:warning=shaderc-link: glslang/SPIRV-Tools static archives not found; \
             assuming a self-contained libshaderc"
        );
        return;
    };
    println!("cargo:rustc-link-search=native={}", dir.display());
    for name in ARCHIVES {
        println!("cargo:rustc-link-lib=static:+whole-archive={name}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}
