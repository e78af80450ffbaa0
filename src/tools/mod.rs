//! What vkcrystal makes on top of its hosts, each behind a feature:
//!
//! - `bench` (feature `bench`): timed rounds of the crystal against a flat baseline (with shader
//!   variants, the flat fragment stage and the reference quality, that the core's public API
//!   does not offer) on the headless host; `sweep`, the same over tessellation, size and
//!   distance, with a CSV and a plot;
//! - `batch`, `turntable`, `figures` (feature `batch`): many images on one headless renderer
//!   (jobs files, grids, shards), animations of a full turn, the report's figures and the
//!   property strips, labelled;
//! - `export` (feature `export`): the crystal as a mesh file (glTF, OBJ, STL, PLY) from
//!   [`crate::core::mesh`]; it draws nothing and needs no device.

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
