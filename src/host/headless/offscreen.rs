//! [`OffscreenTarget`]: the headless host's attachments (multisampled colour, resolve, depth)
//! and the readback buffer the resolved image is copied into.

use crate::core::options::TargetFormat;
use crate::error::Error;
use crate::host::target::{Precision, DATA_COLOR_FORMAT, DEPTH_FORMAT};
use crate::vk::{vk, Buffer, Device, Image, ImageDesc, MemoryLocation, Recorder};
use std::sync::Arc;

/// Multisampled colour, resolve, depth and readback buffer of one size.
pub(crate) struct OffscreenTarget {
    extent: vk::Extent2D,
    samples: vk::SampleCountFlags,
    pub(super) precision: Precision,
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
    /// `data` (a renderer made for a [`View::is_data`](crate::View::is_data) view) 8-bit targets are UNORM.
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
    pub(super) fn check_size(device: &Device, width: u32, height: u32) -> Result<(), Error> {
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

    /// Transitions the attachments and begins rendering over `area` of the target, cleared to
    /// `clear` (linear RGBA) there. The first piece of a frame (`first`) starts the colour image
    /// afresh; a later piece keeps what the earlier ones resolved into it.
    pub fn begin(&self, rec: &mut Recorder<'_>, clear: [f32; 4], area: vk::Rect2D, first: bool) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        if first {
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
        } else {
            // The previous piece resolved (or drew) into it: keep its pixels.
            rec.image_barrier(
                &self.resolve,
                L::COLOR_ATTACHMENT_OPTIMAL,
                L::COLOR_ATTACHMENT_OPTIMAL,
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE,
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
            );
        }
        // The rendering scope (the multisampled image resolves at its end), then the readback:
        // a capture shows the two as regions.
        rec.begin_label(if first {
            "offscreen rendering and resolve"
        } else {
            "offscreen rendering and resolve: a further piece"
        });
        crate::host::target::begin_crystal_rendering(
            rec,
            area,
            self.color_msaa.as_ref(),
            self.resolve.view(),
            &self.depth,
            clear,
        );
    }

    /// Ends rendering (a piece that is not the frame's last).
    pub fn end(&self, rec: &mut Recorder<'_>) {
        rec.end_rendering();
        rec.end_label();
    }

    /// Ends rendering and copies the resolved image into the readback buffer.
    pub fn end_and_copy(&self, rec: &mut Recorder<'_>) {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        self.end(rec);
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
