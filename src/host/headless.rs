//! The headless host: an offscreen target, one submission per frame, readback to an image.

use crate::core::environment::Environment;
use crate::core::options::{Geometry, Quality, RendererOptions, Shading, TargetFormat};
use crate::core::params::{CrystalParams, EnvironmentSource, Optics};
use crate::core::push::View;
use crate::core::renderer::{CrystalRenderer, Frame, Tile};
use crate::error::Error;
use crate::vk::{
    vk, Buffer, CommandPool, Device, Fence, Image, ImageDesc, Instance, InstanceOptions,
    MemoryLocation, MessageCounts, Recorder,
};
use std::sync::Arc;

/// The colour format of 8-bit offscreen renders: blending in linear light, sRGB bytes out.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// The colour format of 8-bit renders of the data views ([`View::is_data`]): the same bytes
/// as [`COLOR_FORMAT`] (the shaders encode them), but MSAA and blending average the values
/// as stored, so an edge pixel holds the mean normal (or F1) of what it covers.
pub const DATA_COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// The colour format of [`Precision::Float16`] renders: linear light, unclamped.
pub const FLOAT_COLOR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// What the colour target holds, chosen by what the output needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// sRGB-encoded bytes ([`COLOR_FORMAT`]): 8-bit files.
    #[default]
    Srgb8,
    /// Linear half floats ([`FLOAT_COLOR_FORMAT`]), highlights above 1.0 kept: 16-bit and
    /// floating-point files.
    Float16,
}

impl Precision {
    /// The colour format of the target.
    pub fn format(self) -> vk::Format {
        match self {
            Precision::Srgb8 => COLOR_FORMAT,
            Precision::Float16 => FLOAT_COLOR_FORMAT,
        }
    }

    /// Bytes per pixel of the target.
    fn bytes(self) -> usize {
        match self {
            Precision::Srgb8 => 4,
            Precision::Float16 => 8,
        }
    }
}
/// The depth format of offscreen renders.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// An instance and a device: what every host starts from.
pub struct Context {
    /// The device (holds the instance).
    pub device: Arc<Device>,
    messages: Arc<MessageCounts>,
}

impl Context {
    /// Creates the instance (with validation if asked) and picks a device.
    pub fn new(validation: bool) -> Result<Self, Error> {
        Self::with_pipeline_cache(validation, None)
    }

    /// As [`Context::new`], with a pipeline cache kept in `cache_file` (see
    /// [`crate::vk::default_cache_path`]); save it with `device.save_pipeline_cache()`.
    pub fn with_pipeline_cache(
        validation: bool,
        cache_file: Option<std::path::PathBuf>,
    ) -> Result<Self, Error> {
        Ok(Self::timed(validation, cache_file)?.0)
    }

    /// As [`Context::with_pipeline_cache`], also returning how long the instance and the device
    /// took to create.
    pub fn timed(
        validation: bool,
        cache_file: Option<std::path::PathBuf>,
    ) -> Result<(Self, [std::time::Duration; 2]), Error> {
        Self::with_options(
            InstanceOptions {
                validation,
                print_messages: validation,
                extra_extensions: Vec::new(),
                extra_validation: Vec::new(),
            },
            cache_file,
        )
    }

    /// As [`Context::timed`] with any instance options (e.g. best-practices or GPU-assisted
    /// validation).
    pub fn with_options(
        options: InstanceOptions,
        cache_file: Option<std::path::PathBuf>,
    ) -> Result<(Self, [std::time::Duration; 2]), Error> {
        let start = std::time::Instant::now();
        let instance = Instance::new(options)?;
        let instance_time = start.elapsed();
        let messages = instance.messages();
        let device = Device::with_pipeline_cache(instance, cache_file)?;
        Ok((
            Self { device, messages },
            [instance_time, start.elapsed() - instance_time],
        ))
    }

    /// Validation message counts. They stay readable after the context is dropped, which is
    /// when leaks are reported.
    pub fn messages(&self) -> Arc<MessageCounts> {
        self.messages.clone()
    }
}

/// What to render.
#[derive(Debug, Clone, Copy)]
pub struct RenderOptions {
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

/// The highest [`RenderOptions::supersample`].
pub const MAX_SUPERSAMPLE: u32 = 4;
/// The largest side of one tile of a supersampled render (what the target holds at once).
pub const MAX_TILE: u32 = 2048;

impl Default for RenderOptions {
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

/// How a render is laid out in tiles: the output size, the factor, the whole supersampled
/// image and the largest tile (the target's size).
#[derive(Debug, Clone, Copy)]
struct Tiling {
    output: vk::Extent2D,
    factor: u32,
    full: vk::Extent2D,
    tile: vk::Extent2D,
}

impl Tiling {
    fn of(options: &RenderOptions) -> Result<Self, Error> {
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
    fn tiles(&self) -> impl Iterator<Item = vk::Rect2D> + '_ {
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
struct Decoder {
    precision: Precision,
    srgb: [f32; 256],
}

impl Decoder {
    fn new(precision: Precision) -> Self {
        Self {
            precision,
            srgb: std::array::from_fn(|b| crate::core::color::srgb_to_linear(b as f32 / 255.0)),
        }
    }

    /// Pixel `i` of `pixels` as linear RGBA.
    #[inline]
    fn pixel(&self, pixels: &[u8], i: usize) -> [f32; 4] {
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
fn accumulate(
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
fn srgb_bytes(linear: &[[f32; 4]]) -> Vec<u8> {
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

/// Multisampled colour, resolve, depth and readback buffer of one size.
pub(crate) struct OffscreenTarget {
    extent: vk::Extent2D,
    samples: vk::SampleCountFlags,
    precision: Precision,
    /// The colour format: the precision's, or [`DATA_COLOR_FORMAT`] for 8-bit data views.
    color_format: vk::Format,
    color_msaa: Option<Image>,
    resolve: Image,
    depth: Image,
    readback: Buffer,
}

fn sample_flags(samples: u32) -> Result<vk::SampleCountFlags, Error> {
    match samples {
        1 => Ok(vk::SampleCountFlags::TYPE_1),
        4 => Ok(vk::SampleCountFlags::TYPE_4),
        n => Err(Error::Input(format!("--samples {n}: must be 1 or 4"))),
    }
}

impl OffscreenTarget {
    /// Checks the size against the device before allocating anything, then allocates. With
    /// `data` (a renderer made for a [`View::is_data`] view) 8-bit targets are UNORM.
    pub fn new(
        device: &Arc<Device>,
        width: u32,
        height: u32,
        samples: u32,
        precision: Precision,
        data: bool,
    ) -> Result<Self, Error> {
        let color_format = match precision {
            Precision::Srgb8 if data => DATA_COLOR_FORMAT,
            _ => precision.format(),
        };
        Self::check_size(device, width, height)?;
        let info = device.info();
        let samples = sample_flags(samples)?;
        if !info.sample_counts.contains(samples) {
            return Err(Error::Input(format!(
                "{} samples per pixel are not supported by this device",
                samples.as_raw()
            )));
        }
        if !device.supports_color_format(color_format) {
            return Err(Error::Unsupported(format!(
                "this device cannot render to {color_format:?}"
            )));
        }
        let extent = vk::Extent2D { width, height };
        let format = TargetFormat::new(color_format, DEPTH_FORMAT, samples);
        let (color_msaa, depth) =
            crate::host::target::transient_attachments(device, "offscreen", extent, format)?;
        let resolve = Image::new(
            device,
            "offscreen colour",
            ImageDesc {
                extent,
                format: color_format,
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                samples: vk::SampleCountFlags::TYPE_1,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )?;
        let readback = Buffer::new(
            device,
            "readback",
            width as u64 * height as u64 * precision.bytes() as u64,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(Self {
            extent,
            samples,
            precision,
            color_format,
            color_msaa,
            resolve,
            depth,
            readback,
        })
    }

    /// Checks an image size against the device.
    fn check_size(device: &Device, width: u32, height: u32) -> Result<(), Error> {
        let max = device.info().max_image_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(Error::Input(format!(
                "image size {width}x{height} is impossible on this device: each side must be \
                 1 to {max} (maxImageDimension2D)"
            )));
        }
        Ok(())
    }

    /// The formats the crystal's pipelines must match.
    pub fn format(&self) -> TargetFormat {
        TargetFormat::new(self.color_format, DEPTH_FORMAT, self.samples)
    }

    /// The size.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// Transitions the attachments and begins rendering, cleared to `clear` (linear RGBA).
    pub fn begin(&self, rec: &mut Recorder<'_>, clear: [f32; 4]) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        // The previous frame's copy read the resolve image.
        rec.image_barrier(
            &self.resolve,
            L::UNDEFINED,
            L::COLOR_ATTACHMENT_OPTIMAL,
            S::COPY,
            A::TRANSFER_READ,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
        );
        // The rendering scope (the multisampled image resolves at its end), then the readback:
        // a capture shows the two as regions.
        rec.begin_label("offscreen rendering and resolve");
        crate::host::target::begin_crystal_rendering(
            rec,
            self.extent,
            self.color_msaa.as_ref(),
            self.resolve.view(),
            &self.depth,
            clear,
        );
    }

    /// Ends rendering and copies the resolved image into the readback buffer.
    pub fn end_and_copy(&self, rec: &mut Recorder<'_>) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        rec.end_rendering();
        rec.end_label();
        rec.begin_label("readback");
        rec.image_barrier(
            &self.resolve,
            L::COLOR_ATTACHMENT_OPTIMAL,
            L::TRANSFER_SRC_OPTIMAL,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE,
            S::COPY,
            A::TRANSFER_READ,
        );
        rec.copy_image_to_buffer(&self.resolve, &self.readback);
        rec.buffer_to_host_barrier(&self.readback);
        rec.end_label();
    }

    /// The last copied pixels, rows top to bottom: RGBA, sRGB-encoded bytes or linear half
    /// floats (the target's [`Precision`]).
    pub fn pixels(&self) -> &[u8] {
        self.readback.mapped()
    }
}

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
}

impl HeadlessRenderer {
    /// Creates the target (of `options`' size, or of one tile of a supersampled render) and
    /// the pipelines of `options.quality`. Later renders take the size and the supersampling
    /// from these options.
    pub fn new(device: &Arc<Device>, options: &RenderOptions) -> Result<Self, Error> {
        Self::with_shading(device, options, options.quality.shading())
    }

    /// As [`HeadlessRenderer::new`] with any shader variant (the benchmark's too).
    pub(crate) fn with_shading(
        device: &Arc<Device>,
        options: &RenderOptions,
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

    /// Records one frame (with optional extra commands around the draw), submits and waits.
    pub(crate) fn render_with(
        &mut self,
        params: &CrystalParams,
        options: &RenderOptions,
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
        if self.tiling.factor == 1 {
            self.filtered = None;
            return self.render_frame(&frame, options, &mut around);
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
            self.render_frame(&tile, options, &mut around)?;
            accumulate(&mut sums, &tiling, rect, self.target.pixels(), &decode);
        }
        let scale = 1.0 / (tiling.factor * tiling.factor) as f32;
        for s in &mut sums {
            *s = s.map(|v| v * scale);
        }
        self.filtered = Some(sums);
        Ok(())
    }

    /// Records, submits and waits for one frame into the target.
    fn render_frame(
        &mut self,
        frame: &Frame<'_>,
        options: &RenderOptions,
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
        let recorded = {
            let mut rec = self.pool.begin()?;
            around(&mut rec, true);
            self.target.begin(&mut rec, clear);
            let recorded = self.renderer.record(&mut rec, frame);
            self.target.end_and_copy(&mut rec);
            around(&mut rec, false);
            recorded
        };
        // Submit even after a recording error so the command buffer leaves the recording state.
        self.pool.submit_and_wait(&self.fence)?;
        recorded
    }

    /// Renders one frame and waits for it; [`HeadlessRenderer::read_image`] then has it.
    pub fn draw(&mut self, params: &CrystalParams, options: &RenderOptions) -> Result<(), Error> {
        self.render_with(params, options, |_, _| {})
    }

    /// Renders one image.
    pub fn render(
        &mut self,
        params: &CrystalParams,
        options: &RenderOptions,
    ) -> Result<image::RgbaImage, Error> {
        self.render_with(params, options, |_, _| {})?;
        Ok(self.read_image(options))
    }

    /// The last rendered frame as an 8-bit sRGB image (straight alpha with a transparent
    /// background).
    pub fn read_image(&self, options: &RenderOptions) -> image::RgbaImage {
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
    options: &RenderOptions,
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
