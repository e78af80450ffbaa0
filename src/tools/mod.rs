//! Tools built on the headless host (feature `bench`): the benchmark and its sweep. They use
//! shader variants (the flat baseline, the reference fragments on the default geometry) that
//! are not part of the core's public API.

pub mod bench;
pub mod sweep;
