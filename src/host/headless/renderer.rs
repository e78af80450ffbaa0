//! [`HeadlessRenderer`]: the crystal renderer, an offscreen target, one submission per frame
//! (or per tile of a supersampled render) and the readback to an image.

use super::offscreen::OffscreenTarget;
use super::options::{HeadlessOptions, Pieces, FIRST_PIECE_PIXELS};
use super::tiling::{accumulate, srgb_bytes, Decoder, Tiling};
use crate::core::options::{Geometry, RendererOptions, Shading};
use crate::core::params::CrystalParams;
use crate::core::renderer::{CrystalRenderer, Frame, Tile};
use crate::error::Error;
use crate::host::target::Precision;
use crate::vk::{vk, CommandPool, Device, Fence, Recorder};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Hears how far a render is: (pixels done, pixels in all) after each piece or tile.
type ProgressFn = Box<dyn FnMut(u64, u64)>;

/// Renders crystals offscreen and reads them back; reuses its target while the size stays.
pub struct HeadlessRenderer {
    device: Arc<Device>,
    renderer: CrystalRenderer,
    tiling: Tiling,
    target: OffscreenTarget,
    pool: CommandPool,
    fence: Fence,
    /// The last supersampled render, filtered: linear, premultiplied (None without
    /// supersampling).
    filtered: Option<Vec<[f32; 4]>>,
    progress: Option<ProgressFn>,
    /// The render in progress: pixels done and in all.
    done: (u64, u64),
}

impl HeadlessRenderer {
    /// Creates the target (of `options`' size, or of one tile of a supersampled render) and
    /// the pipelines of `options.quality`. Later renders take the size and the supersampling
    /// from these options.
    pub fn new(device: &Arc<Device>, options: &HeadlessOptions) -> Result<Self, Error> {
        Self::with_shading(device, options, options.quality.shading())
    }

    /// As [`HeadlessRenderer::new`] with any shader variant (the benchmark's too).
    pub(crate) fn with_shading(
        device: &Arc<Device>,
        options: &HeadlessOptions,
        shading: Shading,
    ) -> Result<Self, Error> {
        let tiling = Tiling::of(options)?;
        if tiling.factor > 1 {
            // The output itself must be a possible image, as without supersampling.
            OffscreenTarget::check_size(device, options.width, options.height)?;
        }
        let target = OffscreenTarget::new(
            device,
            tiling.tile.width,
            tiling.tile.height,
            options.samples,
            options.precision,
            options.view.is_data(),
        )?;
        let renderer = CrystalRenderer::on_device(
            device,
            &RendererOptions {
                quality: options.quality,
                ..RendererOptions::new(target.format())
            },
            shading,
        )?;
        Ok(Self {
            device: device.clone(),
            renderer,
            tiling,
            target,
            pool: CommandPool::new(device, "headless commands")?,
            fence: Fence::new(device, "headless frame done")?,
            filtered: None,
            progress: None,
            done: (0, 0),
        })
    }

    /// The core renderer.
    pub fn renderer(&self) -> &CrystalRenderer {
        &self.renderer
    }

    /// The core renderer, to change what it draws between renders (for example
    /// [`CrystalRenderer::use_mesh`]); nothing is pending between renders.
    pub fn renderer_mut(&mut self) -> &mut CrystalRenderer {
        &mut self.renderer
    }

    /// The device.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// Calls `progress(pixels done, pixels in all)` after each piece of a frame or tile of a
    /// supersampled render (see [`Pieces`]) from now on.
    pub fn on_progress(&mut self, progress: impl FnMut(u64, u64) + 'static) {
        self.progress = Some(Box::new(progress));
    }

    /// Records one frame with extra commands around the draw (the benchmark's queries and
    /// labels), submits and waits: whole, whatever `options.pieces` says, so that the commands
    /// around it are in its one command buffer.
    #[cfg(feature = "bench")]
    pub(crate) fn render_with(
        &mut self,
        params: &CrystalParams,
        options: &HeadlessOptions,
        around: impl FnMut(&mut Recorder<'_>, bool),
    ) -> Result<(), Error> {
        self.render_in(params, options, Pieces::Whole, around)
    }

    /// Records one frame (each tile of a supersampled one) in `pieces`, submits and waits.
    fn render_in(
        &mut self,
        params: &CrystalParams,
        options: &HeadlessOptions,
        pieces: Pieces,
        mut around: impl FnMut(&mut Recorder<'_>, bool),
    ) -> Result<(), Error> {
        let frame = Frame {
            view: options.view,
            geometry: Some(options.geometry),
            background: !options.transparent_background,
            ..Frame::new(params, self.target.extent())
        };
        let made_for = (
            self.tiling.output,
            self.tiling.factor,
            self.target.precision,
        );
        let asked = (
            vk::Extent2D {
                width: options.width,
                height: options.height,
            },
            options.supersample,
            options.precision,
        );
        if asked != made_for {
            return Err(Error::Usage(format!(
                "this HeadlessRenderer was made for {}x{} pixels, supersampled {}x, {:?}; the \
                 options ask for {}x{}, {}x, {:?}: make a renderer for them",
                made_for.0.width,
                made_for.0.height,
                made_for.1,
                made_for.2,
                asked.0.width,
                asked.0.height,
                asked.1,
                asked.2
            )));
        }
        crate::host::interrupt::check()?;
        let full = self.tiling.full;
        self.done = (0, full.width as u64 * full.height as u64);
        if self.tiling.factor == 1 {
            self.filtered = None;
            return self.render_frame(&frame, options, pieces, &mut around);
        }
        let tiling = self.tiling;
        let decode = Decoder::new(self.target.precision);
        let mut sums =
            vec![[0.0f32; 4]; tiling.output.width as usize * tiling.output.height as usize];
        for rect in tiling.tiles() {
            let tile = Frame {
                area: vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent: rect.extent,
                },
                tile: Some(Tile {
                    full: tiling.full,
                    origin: rect.offset,
                }),
                ..frame
            };
            crate::host::interrupt::check()?;
            self.render_frame(&tile, options, pieces, &mut around)?;
            accumulate(&mut sums, &tiling, rect, self.target.pixels(), &decode);
        }
        let scale = 1.0 / (tiling.factor * tiling.factor) as f32;
        for s in &mut sums {
            *s = s.map(|v| v * scale);
        }
        self.filtered = Some(sums);
        Ok(())
    }

    /// Records, submits and waits for one frame into the target, in `pieces`.
    fn render_frame(
        &mut self,
        frame: &Frame<'_>,
        options: &HeadlessOptions,
        pieces: Pieces,
        around: &mut impl FnMut(&mut Recorder<'_>, bool),
    ) -> Result<(), Error> {
        let params = frame.params;
        self.renderer.prepare(frame)?;
        // Each frame is waited for, so other levels' meshes can go at once.
        let keep = (options.geometry == Geometry::Mesh).then_some(params.tessellation);
        self.renderer.release_meshes_when_idle(keep)?;
        self.renderer.release_environments_when_idle()?;
        let clear = if options.transparent_background {
            [0.0; 4]
        } else {
            let [r, g, b] = params.background_bottom.to_linear();
            [r, g, b, 1.0]
        };
        let area = frame.area;
        let (width, height) = (area.extent.width, area.extent.height);
        let blocks = |n: u32| n.max(1).saturating_add(BLOCK - 1) / BLOCK * BLOCK;
        // Pieces of `columns` x `rows` pixels, band by band.
        let (columns, mut rows) = match pieces {
            Pieces::Rects { width, height } => (blocks(width), blocks(height)),
            Pieces::Timed(_) if self.renderer.traces(frame) => {
                (width, blocks(FIRST_PIECE_PIXELS / width))
            }
            _ => (width, height),
        };
        if columns >= width && rows >= height {
            // One piece: the whole target, as the frame's own scissor has it.
            self.draw_piece(frame, None, clear, (true, true), around)?;
            self.report(width as u64 * height as u64);
            return Ok(());
        }
        // The slowest a timed frame's pieces have been: seconds a pixel.
        let mut slowest = 0.0f64;
        let mut y = 0;
        while y < height {
            let n = rows.min(height - y);
            let mut x = 0;
            while x < width {
                if x > 0 || y > 0 {
                    crate::host::interrupt::check()?;
                }
                let m = columns.min(width - x);
                let piece = vk::Rect2D {
                    offset: vk::Offset2D {
                        x: area.offset.x + x as i32,
                        y: area.offset.y + y as i32,
                    },
                    extent: vk::Extent2D {
                        width: m,
                        height: n,
                    },
                };
                let ends = (x == 0 && y == 0, x + m == width && y + n == height);
                let started = Instant::now();
                self.draw_piece(frame, Some(piece), clear, ends, around)?;
                let pixels = m as u64 * n as u64;
                // Not the first piece's time: it holds the first draw's shader compilation
                // (seconds of LLVM on lavapipe with an empty cache), which would keep every
                // later band small.
                if !ends.0 {
                    slowest = slowest.max(started.elapsed().as_secs_f64() / pixels as f64);
                }
                self.report(pixels);
                x += m;
            }
            if let Pieces::Timed(target) = pieces {
                rows = next_rows(n, slowest * columns.min(width) as f64, target);
            }
            y += n;
        }
        Ok(())
    }

    /// Records, submits and waits for one piece of a frame (None: the whole target); `ends`:
    /// whether it is the frame's first and last.
    fn draw_piece(
        &mut self,
        frame: &Frame<'_>,
        piece: Option<vk::Rect2D>,
        clear: [f32; 4],
        (first, last): (bool, bool),
        around: &mut impl FnMut(&mut Recorder<'_>, bool),
    ) -> Result<(), Error> {
        let recorded = {
            let mut rec = self.pool.begin()?;
            if first {
                around(&mut rec, true);
            }
            let render_area = piece.unwrap_or(crate::host::target::whole(self.target.extent()));
            self.target.begin(&mut rec, clear, render_area, first);
            let recorded = self.renderer.record(&mut rec, &Frame { piece, ..*frame });
            if last {
                self.target.end_and_copy(&mut rec);
                around(&mut rec, false);
            } else {
                self.target.end(&mut rec);
            }
            recorded
        };
        // Submit even after a recording error so the command buffer leaves the recording state.
        self.pool.submit_and_wait(&self.fence)?;
        recorded
    }

    /// Counts `pixels` more done and tells the progress callback.
    fn report(&mut self, pixels: u64) {
        self.done.0 = (self.done.0 + pixels).min(self.done.1);
        if let Some(progress) = &mut self.progress {
            progress(self.done.0, self.done.1);
        }
    }

    /// Renders one frame and waits for it; [`HeadlessRenderer::read_image`] then has it.
    pub fn draw(&mut self, params: &CrystalParams, options: &HeadlessOptions) -> Result<(), Error> {
        self.render_in(params, options, options.pieces, |_, _| {})
    }

    /// Renders one image.
    pub fn render(
        &mut self,
        params: &CrystalParams,
        options: &HeadlessOptions,
    ) -> Result<image::RgbaImage, Error> {
        self.render_in(params, options, options.pieces, |_, _| {})?;
        Ok(self.read_image(options))
    }

    /// The last rendered frame as an 8-bit sRGB image (straight alpha with a transparent
    /// background).
    pub fn read_image(&self, options: &HeadlessOptions) -> image::RgbaImage {
        let extent = self.tiling.output;
        let pixels = match (&self.filtered, self.target.precision) {
            (Some(filtered), _) => srgb_bytes(filtered),
            (None, Precision::Float16) => srgb_bytes(&self.linear_pixels()),
            (None, Precision::Srgb8) => {
                let mut pixels = self.target.pixels().to_vec();
                if options.transparent_background {
                    unpremultiply(&mut pixels);
                }
                pixels
            }
        };
        image::RgbaImage::from_raw(extent.width, extent.height, pixels)
            .expect("readback holds width x height RGBA pixels")
    }

    /// The last rendered frame in linear light, colour premultiplied by alpha (as OpenEXR
    /// keeps it), unclamped with [`Precision::Float16`].
    pub fn read_linear(&self) -> image::Rgba32FImage {
        let extent = self.tiling.output;
        let linear = match &self.filtered {
            Some(filtered) => filtered.clone(),
            None => self.linear_pixels(),
        };
        image::Rgba32FImage::from_raw(
            extent.width,
            extent.height,
            linear.into_iter().flatten().collect(),
        )
        .expect("width x height RGBA pixels")
    }

    /// The target's pixels in linear light (premultiplied).
    fn linear_pixels(&self) -> Vec<[f32; 4]> {
        let decode = Decoder::new(self.target.precision);
        let extent = self.target.extent();
        let pixels = self.target.pixels();
        (0..extent.width as usize * extent.height as usize)
            .map(|i| decode.pixel(pixels, i))
            .collect()
    }
}

impl Drop for HeadlessRenderer {
    fn drop(&mut self) {
        // An error between a submission and its wait may leave work pending.
        self.device.idle_before_teardown();
    }
}

/// Pieces are made of whole blocks of this many rows and columns: lavapipe shades 4x4 blocks
/// of pixels, and a piece that cut them would shade the blocks it shares with the next twice.
const BLOCK: u32 = 4;

/// The rows of a timed frame's next band after one of `rows` rows: as many as take about
/// `target` a piece at the slowest rate seen so far (`slowest_row`: seconds a row of a piece;
/// the first rows of a frame may be sky alone), at most four times as many, in whole blocks,
/// at least one.
fn next_rows(rows: u32, slowest_row: f64, target: Duration) -> u32 {
    let fit = (target.as_secs_f64() / slowest_row.max(1e-9)).min(4.0 * rows as f64);
    ((fit as u32) / BLOCK * BLOCK).max(BLOCK)
}

/// The target holds colour premultiplied by alpha (blending over a transparent clear); PNG
/// wants straight alpha. Works in linear light.
fn unpremultiply(pixels: &mut [u8]) {
    use crate::core::color::{linear_to_srgb, srgb_to_linear};
    for px in pixels.chunks_exact_mut(4) {
        let a = px[3] as f32 / 255.0;
        if a <= 0.0 || a >= 1.0 {
            continue;
        }
        for c in &mut px[..3] {
            let lin = srgb_to_linear(*c as f32 / 255.0) / a;
            *c = (linear_to_srgb(lin.min(1.0)) * 255.0).round() as u8;
        }
    }
}
