//! Supersampling: how a render larger than one target is laid out in tiles, and how each
//! tile's pixels are decoded to linear light and box-filtered into the output pixels.

use super::options::{HeadlessOptions, MAX_SUPERSAMPLE, MAX_TILE};
use crate::error::Error;
use crate::host::target::Precision;
use crate::vk::vk;

/// How a render is laid out in tiles: the output size, the factor, the whole supersampled
/// image and the largest tile (the target's size).
#[derive(Debug, Clone, Copy)]
pub(super) struct Tiling {
    pub output: vk::Extent2D,
    pub factor: u32,
    pub full: vk::Extent2D,
    pub tile: vk::Extent2D,
}

impl Tiling {
    pub fn of(options: &HeadlessOptions) -> Result<Self, Error> {
        let factor = options.supersample;
        if !(1..=MAX_SUPERSAMPLE).contains(&factor) {
            return Err(Error::Input(format!(
                "supersample = {factor}: must be 1 to {MAX_SUPERSAMPLE}"
            )));
        }
        let output = vk::Extent2D {
            width: options.width,
            height: options.height,
        };
        let full = vk::Extent2D {
            width: options.width.saturating_mul(factor),
            height: options.height.saturating_mul(factor),
        };
        // Tiles hold whole output pixels, so that each output pixel is filtered from one tile.
        let side = |n: u32| {
            if factor == 1 {
                n
            } else {
                n.min(MAX_TILE / factor * factor)
            }
        };
        let tile = vk::Extent2D {
            width: side(full.width),
            height: side(full.height),
        };
        Ok(Self {
            output,
            factor,
            full,
            tile,
        })
    }

    /// Each tile's rectangle in the whole supersampled image, row by row.
    pub fn tiles(&self) -> impl Iterator<Item = vk::Rect2D> + '_ {
        let (tw, th) = (self.tile.width, self.tile.height);
        (0..self.full.height)
            .step_by(th as usize)
            .flat_map(move |y| {
                (0..self.full.width)
                    .step_by(tw as usize)
                    .map(move |x| vk::Rect2D {
                        offset: vk::Offset2D {
                            x: x as i32,
                            y: y as i32,
                        },
                        extent: vk::Extent2D {
                            width: tw.min(self.full.width - x),
                            height: th.min(self.full.height - y),
                        },
                    })
            })
    }
}

/// Decodes the target's pixels to linear light (premultiplied, as the target holds them).
pub(super) struct Decoder {
    precision: Precision,
    srgb: [f32; 256],
}

impl Decoder {
    pub fn new(precision: Precision) -> Self {
        Self {
            precision,
            srgb: std::array::from_fn(|b| crate::core::color::srgb_to_linear(b as f32 / 255.0)),
        }
    }

    /// Pixel `i` of `pixels` as linear RGBA.
    #[inline]
    pub fn pixel(&self, pixels: &[u8], i: usize) -> [f32; 4] {
        match self.precision {
            Precision::Srgb8 => {
                let px = &pixels[i * 4..i * 4 + 4];
                [
                    self.srgb[px[0] as usize],
                    self.srgb[px[1] as usize],
                    self.srgb[px[2] as usize],
                    px[3] as f32 / 255.0,
                ]
            }
            Precision::Float16 => {
                let px = &pixels[i * 8..i * 8 + 8];
                std::array::from_fn(|c| {
                    half::f16::from_le_bytes([px[2 * c], px[2 * c + 1]]).to_f32()
                })
            }
        }
    }
}

/// Sums a supersampled tile's pixels (in linear light) into the output pixels they cover.
pub(super) fn accumulate(
    sums: &mut [[f32; 4]],
    tiling: &Tiling,
    rect: vk::Rect2D,
    pixels: &[u8],
    decode: &Decoder,
) {
    let n = tiling.factor as usize;
    let out_w = tiling.output.width as usize;
    let (x0, y0) = (rect.offset.x as usize, rect.offset.y as usize);
    for y in 0..rect.extent.height as usize {
        let row = y * tiling.tile.width as usize;
        let out_row = (y0 + y) / n * out_w;
        for x in 0..rect.extent.width as usize {
            let px = decode.pixel(pixels, row + x);
            let sum = &mut sums[out_row + (x0 + x) / n];
            for c in 0..4 {
                sum[c] += px[c];
            }
        }
    }
}

/// Linear premultiplied RGBA as sRGB bytes with straight alpha: colour divided by alpha in
/// linear light before the one rounding to bytes.
pub(super) fn srgb_bytes(linear: &[[f32; 4]]) -> Vec<u8> {
    use crate::core::color::linear_to_srgb;
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    linear
        .iter()
        .flat_map(|s| {
            let alpha = s[3].clamp(0.0, 1.0);
            let colour = if alpha > 0.0 { 1.0 / alpha } else { 0.0 };
            [
                byte(linear_to_srgb(s[0] * colour)),
                byte(linear_to_srgb(s[1] * colour)),
                byte(linear_to_srgb(s[2] * colour)),
                byte(alpha),
            ]
        })
        .collect()
}
