//! The attachments the in-crate hosts (headless, viewer) render the crystal into, and the
//! start of their rendering scope. A foreign host brings its own.

use crate::core::options::TargetFormat;
use crate::error::Error;
use crate::vk::{vk, Device, Image, ImageDesc, Recorder};
use std::sync::Arc;

/// Creates the transient attachments [`begin_crystal_rendering`] renders into for `format`:
/// the multisampled colour image (none with one sample) and the depth image, named after
/// `label`.
pub fn transient_attachments(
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

/// Transitions the host's transient attachments (multisampled colour, if any, and depth) from
/// UNDEFINED and begins dynamic rendering into them, resolving into `target` (or rendering
/// straight into it without MSAA), cleared to `clear` (linear RGBA) and depth 1. The host has
/// already put `target` in COLOR_ATTACHMENT_OPTIMAL.
pub fn begin_crystal_rendering(
    rec: &mut Recorder<'_>,
    extent: vk::Extent2D,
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
    rec.begin_rendering(extent, color, Some(depth));
}
