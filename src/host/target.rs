//! The attachments the in-crate hosts (headless, viewer) render the crystal into: their
//! formats, the colour precision a file asks for ([`Precision`]), and the start of their
//! rendering scope. A foreign host brings its own.

use crate::core::options::TargetFormat;
use crate::error::Error;
use crate::vk::{vk, Device, Image, ImageDesc, Recorder};
use std::sync::Arc;

/// The colour format of 8-bit offscreen renders: blending in linear light, sRGB bytes out.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// The colour format of 8-bit renders of the data views ([`View::is_data`](crate::View::is_data)): the same bytes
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
    pub(crate) fn bytes(self) -> usize {
        match self {
            Precision::Srgb8 => 4,
            Precision::Float16 => 8,
        }
    }
}
/// The depth format of offscreen renders.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Creates the transient attachments [`begin_crystal_rendering`] renders into for `format`:
/// the multisampled colour image (none with one sample) and the depth image, named after
/// `label`.
pub(crate) fn transient_attachments(
    device: &Arc<Device>,
    label: &str,
    extent: vk::Extent2D,
    format: TargetFormat,
) -> Result<(Option<Image>, Image), Error> {
    let msaa = if format.samples != vk::SampleCountFlags::TYPE_1 {
        Some(Image::new(
            device,
            &format!("{label} colour (multisampled)"),
            ImageDesc {
                extent,
                format: format.color,
                usage: vk::ImageUsageFlags::COLOR_ATTACHMENT
                    | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
                samples: format.samples,
                aspect: vk::ImageAspectFlags::COLOR,
            },
        )?)
    } else {
        None
    };
    let depth = Image::new(
        device,
        &format!("{label} depth"),
        ImageDesc {
            extent,
            format: format.depth,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT,
            samples: format.samples,
            aspect: vk::ImageAspectFlags::DEPTH,
        },
    )?;
    Ok((msaa, depth))
}

/// The whole of an image of `extent`, from its top-left pixel.
pub(crate) fn whole(extent: vk::Extent2D) -> vk::Rect2D {
    vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent,
    }
}

/// Transitions the host's transient attachments (multisampled colour, if any, and depth) from
/// UNDEFINED and begins dynamic rendering into them over `area`, resolving into `target` (or
/// rendering straight into it without MSAA), cleared to `clear` (linear RGBA) and depth 1
/// within `area` (the rest of `target` keeps its pixels). The host has already put `target`
/// in COLOR_ATTACHMENT_OPTIMAL.
pub(crate) fn begin_crystal_rendering(
    rec: &mut Recorder<'_>,
    area: vk::Rect2D,
    msaa: Option<&Image>,
    target: vk::ImageView,
    depth: &Image,
    clear: [f32; 4],
) {
    use crate::vk::Attachment;
    use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
    if let Some(msaa) = msaa {
        rec.image_barrier(
            msaa,
            L::UNDEFINED,
            L::COLOR_ATTACHMENT_OPTIMAL,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::NONE,
            S::COLOR_ATTACHMENT_OUTPUT,
            A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
        );
    }
    rec.image_barrier(
        depth,
        L::UNDEFINED,
        L::DEPTH_ATTACHMENT_OPTIMAL,
        S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
        A::DEPTH_STENCIL_ATTACHMENT_WRITE,
        S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
        A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
    );
    let clear = Some(vk::ClearValue {
        color: vk::ClearColorValue { float32: clear },
    });
    let color = match msaa {
        Some(msaa) => Attachment {
            view: msaa.view(),
            resolve: Some(target),
            clear,
        },
        None => Attachment {
            view: target,
            resolve: None,
            clear,
        },
    };
    let depth = Attachment {
        view: depth.view(),
        resolve: None,
        clear: Some(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        }),
    };
    rec.begin_rendering(area, color, Some(depth));
}
