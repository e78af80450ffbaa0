//! The integration tests, one binary with a module per file (`cargo test --test suite`, or a
//! module's tests alone: `cargo test --test suite golden::`). One binary links once instead of
//! once per file and lets libtest spread every test over the cores; the tests share the
//! process, so none of them may change process-wide state (the environment, the working
//! folder, the interrupt flag).
//!
//! A test that needs the whole process (the fault-injection sweep of the library, which fails
//! the N-th Vulkan call of the process; the flat-memory run, which reads the process's
//! resident memory) is an ignored test that a second test runs alone in a new process of this
//! binary (`common::alone`).

#[macro_use]
mod common;

mod bad_input;
mod batch;
mod capture;
mod command_line;
mod command_line_rules;
mod concurrency;
mod docs;
mod embed;
mod exact_geometry;
mod examples;
mod export;
#[cfg(feature = "fault-injection")]
mod faults;
mod figures;
mod fuzz;
mod gem;
mod golden;
mod interrupt;
mod layers;
mod memory;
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
