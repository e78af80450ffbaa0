//! Link helper for the system `libshaderc` on Debian and Ubuntu.
//!
//! Debian's `libshaderc.so` (package `libshaderc-dev`) leaves glslang's symbols undefined and does
//! not record glslang as a dependency, so a program that links it fails with undefined
//! references. This crate's build script adds the missing static archives (from `glslang-dev`
//! and `spirv-tools`) with `whole-archive`, but only where it finds them. A crate's build script
//! cannot add link lines to itself, so the renderer's build script depends on this crate and
//! names it with `use shaderc_link as _;`.
