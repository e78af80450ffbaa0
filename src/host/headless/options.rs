//! [`HeadlessOptions`]: what an offscreen render makes (size, samples, view, geometry, quality,
//! supersampling, precision, pieces).

use crate::core::options::{Geometry, Quality};
use crate::core::push::View;
use crate::host::target::Precision;
use std::time::Duration;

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
    /// How a frame (or a tile of a supersampled render) is cut into submissions.
    pub pieces: Pieces,
}

/// How [`HeadlessRenderer`](super::HeadlessRenderer) cuts a frame into submissions:
/// rectangles, band by band, each drawn with the frame's scissor cut to it
/// ([`Frame::piece`]), submitted and waited for before the next, with a check for an
/// interruption and a progress report between them. The pieces of a frame give exactly the
/// pixels of the frame drawn at once.
///
/// [`Frame::piece`]: crate::core::renderer::Frame::piece
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pieces {
    /// One submission a frame.
    Whole,
    /// Rectangles of this many pixels (each side rounded up to a multiple of 4, so that no
    /// 4x4 block of pixels is cut), for every frame.
    Rects {
        /// Columns of a piece.
        width: u32,
        /// Rows of a piece.
        height: u32,
    },
    /// A traced frame (a gem) in bands of whole rows sized for each to take about this long,
    /// the first of about [`FIRST_PIECE_PIXELS`] pixels; any other frame whole.
    Timed(Duration),
}

/// About how many pixels the first piece of a [`Pieces::Timed`] frame holds: a gem pixel at 4
/// bounces with dispersion takes up to about 0.2 ms of one lavapipe thread, so the first
/// piece ends within a fraction of a second before the next are sized from its time.
pub const FIRST_PIECE_PIXELS: u32 = 2048;

impl Default for Pieces {
    /// Gem frames in bands of about 5 s: each GPU wait stays well within its bound (a gem's
    /// frame at 2048x2048 is minutes of lavapipe) and a progress report follows each band,
    /// while a band stays large enough to cost little: on lavapipe (2 cores) bands of a
    /// quarter of a second cost 1.3 to 1.7 times the frame at once, pieces of 64x64 pixels
    /// with one thread (`LP_NUM_THREADS=1`) the same as the frame.
    fn default() -> Self {
        Pieces::Timed(Duration::from_secs(5))
    }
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
            pieces: Pieces::default(),
        }
    }
}
