//! Tools built on the headless host: the benchmark and its sweep (feature `bench`; they use
//! shader variants, the flat baseline and the reference fragments on the default geometry,
//! that are not part of the core's public API), and batch renders (feature `batch`).

#[cfg(feature = "batch")]
pub mod batch;
#[cfg(feature = "bench")]
pub mod bench;
#[cfg(feature = "batch")]
pub mod figures;
#[cfg(feature = "bench")]
pub mod sweep;
#[cfg(feature = "batch")]
pub mod turntable;
