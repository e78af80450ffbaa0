//! One module a subcommand, each with its own `run`.

pub mod batch;
pub mod bench;
pub mod completions;
pub mod environment;
pub mod export;
pub mod figures;
pub mod info;
pub mod man;
pub mod presets;
pub mod properties;
pub mod render;
pub mod turntable;
pub mod view;
