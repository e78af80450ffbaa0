//! The headless host: an offscreen target, one submission per frame, readback to an image.
//!
//! - `context`: [`Context`], the instance and device every in-crate host starts from;
//! - `options`: [`HeadlessOptions`], what a render makes;
//! - `renderer`: [`HeadlessRenderer`], which draws, submits, waits and reads back;
//! - `offscreen` (the attachments and the readback buffer) and `tiling` (supersampled renders
//!   in tiles, filtered in linear light), its parts;
//! - [`render`], one image with a fresh context, and [`check_environment`], a gem's environment
//!   file checked before any Vulkan work.

use crate::core::environment::Environment;
use crate::core::params::{CrystalParams, EnvironmentSource, Optics};
use crate::error::Error;

mod context;
mod offscreen;
mod options;
mod renderer;
mod tiling;

pub use context::Context;
pub use options::{HeadlessOptions, Pieces, FIRST_PIECE_PIXELS, MAX_SUPERSAMPLE, MAX_TILE};
pub use renderer::HeadlessRenderer;

/// Reads and checks the environment file of a gem's properties (bad input naming the file:
/// missing, not an image, not 2:1, a NaN or negative texel), so that a host finds it out
/// before any Vulkan work. Nothing to do for the report's model or the built-in studio.
pub fn check_environment(params: &CrystalParams) -> Result<(), Error> {
    match (&params.optics, &params.environment) {
        (Optics::Gem, EnvironmentSource::File(path)) => Environment::load(path).map(drop),
        _ => Ok(()),
    }
}

/// Renders one crystal with a fresh context: the simplest way to get an image.
pub fn render(
    params: &CrystalParams,
    options: &HeadlessOptions,
    validation: bool,
) -> Result<image::RgbaImage, Error> {
    let ctx = Context::new(validation)?;
    let memory = ctx.device.gpu_memory();
    let image = HeadlessRenderer::new(&ctx.device, options)?.render(params, options);
    drop(ctx);
    let report = memory.report();
    if !report.left_at_teardown.is_empty() {
        return Err(Error::Leak(report.to_string()));
    }
    image
}
