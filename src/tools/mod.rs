//! Tools built on the headless host: the benchmark and its sweep (feature `bench`; they use
//! shader variants, the flat baseline and the reference fragments on the default geometry,
//! that are not part of the core's public API), batch renders (feature `batch`) and mesh export (feature `export`).

#[cfg(feature = "batch")]
pub mod batch;
#[cfg(feature = "bench")]
pub mod bench;
#[cfg(feature = "export")]
pub mod export;
#[cfg(feature = "batch")]
pub mod figures;
#[cfg(feature = "bench")]
pub mod sweep;
#[cfg(feature = "batch")]
pub mod turntable;
