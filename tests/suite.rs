//! The integration tests, one binary with a module per file (`cargo test --test suite`, or a
//! module's tests alone: `cargo test --test suite golden::`). One binary links once instead of
//! once per file and lets libtest spread every test over the cores; the tests share the
//! process, so none of them may change process-wide state (the environment, the working
//! folder, the interrupt flag).
//!
//! Two files are binaries of their own because they need a process to themselves:
//! `tests/faults.rs` (its library sweep fails the N-th Vulkan call of the whole process) and
//! `tests/memory.rs` (it reads the process's resident memory).

mod common;

mod bad_input;
mod batch;
mod capture;
mod concurrency;
mod docs;
mod embed;
mod exact_geometry;
mod examples;
mod export;
mod figures;
mod fuzz;
mod gem;
mod golden;
mod interrupt;
mod noise_gpu;
mod output;
mod outside_crate;
mod properties;
mod push_layout;
mod quality;
mod spirv;
mod turntable;
mod validation_extra;
mod viewer;
