//! [`HeadlessOptions`]: what an offscreen render makes (size, samples, view, geometry, quality,
//! supersampling, precision).

use crate::core::options::{Geometry, Quality};
use crate::core::push::View;
use crate::host::target::Precision;

/// What to render.
#[derive(Debug, Clone, Copy)]
pub struct HeadlessOptions {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel: 1 or 4.
    pub samples: u32,
    /// What to show.
    pub view: View,
    /// Which geometry path.
    pub geometry: Geometry,
    /// Leave the background fully transparent (RGBA with alpha) instead of the sky gradient.
    pub transparent_background: bool,
    /// Shading quality.
    pub quality: Quality,
    /// Supersampling, 1 to [`MAX_SUPERSAMPLE`]: each side is rendered this many times larger
    /// (in tiles of at most [`MAX_TILE`] pixels a side) and box-filtered down in linear light.
    pub supersample: u32,
    /// What the colour target holds (see [`crate::host::output::ImageSpec::precision`]).
    pub precision: Precision,
}

/// The highest [`HeadlessOptions::supersample`].
pub const MAX_SUPERSAMPLE: u32 = 4;
/// The largest side of one tile of a supersampled render (what the target holds at once).
pub const MAX_TILE: u32 = 2048;

impl Default for HeadlessOptions {
    fn default() -> Self {
        Self {
            width: 1024,
            height: 1024,
            samples: 4,
            view: View::Shaded,
            geometry: Geometry::Tessellated,
            transparent_background: false,
            quality: Quality::Default,
            supersample: 1,
            precision: Precision::Srgb8,
        }
    }
}
