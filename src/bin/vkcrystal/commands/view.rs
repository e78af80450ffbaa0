//! `vkcrystal view`: the viewer, and what `--validation` reports when it closes.

use crate::cli::{PresentArg, ViewArgs};
use crate::context::params_of;
use std::path::PathBuf;
use vkcrystal::host::output::{self, ImageSpec};
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: ViewArgs, validation: bool) -> Result<(), Error> {
    let ViewArgs {
        style,
        size,
        width,
        height,
        present,
        exit_after_frames,
        screenshot,
        hide_panel,
        resize_storm,
        screenshot_with_panel,
        renderdoc,
        capture_frame,
        scripted_drag,
    } = args;
    let size = (width.unwrap_or(size.0), height.unwrap_or(size.1));
    let params = params_of(&style)?;
    if let Some(path) = &screenshot {
        ImageSpec::for_path(path, Some(8), None, false)?;
        output::check_output_path(path)?;
    }
    let watch = vkcrystal::core::presets::builtin(&style.properties.preset)
        .is_none()
        .then(|| PathBuf::from(&style.properties.preset));
    let summary = vkcrystal::host::viewer::run(vkcrystal::host::viewer::ViewerOptions {
        params,
        preset: style.properties.preset.clone(),
        watch,
        size,
        present_mode: match present {
            PresentArg::Fifo => vkcrystal::vk::vk::PresentModeKHR::FIFO,
            PresentArg::Mailbox => vkcrystal::vk::vk::PresentModeKHR::MAILBOX,
            PresentArg::Immediate => vkcrystal::vk::vk::PresentModeKHR::IMMEDIATE,
        },
        samples: style.sampling.samples,
        view: style.view,
        geometry: style.sampling.geometry.unwrap_or_default(),
        validation,
        exit_after_frames,
        screenshot,
        resize_storm,
        hide_panel,
        screenshot_with_panel,
        quality: style.quality,
        renderdoc,
        capture_frame,
        scripted_drag: scripted_drag
            .filter(|s| s.is_finite() && *s > 0.0)
            .map(std::time::Duration::from_secs_f64),
    })?;
    if validation {
        eprintln!("vkcrystal: validation: {} messages", summary.messages);
        eprintln!(
            "vkcrystal: GPU memory: {} allocations, {} bytes live at the first frame, \
             {} allocations, {} bytes at the last; peak {} allocations, {} bytes; {} \
             made; {} left after teardown",
            summary.first_frame.0,
            summary.first_frame.1,
            summary.last_frame.0,
            summary.last_frame.1,
            summary.memory.peak_allocations,
            summary.memory.peak_bytes,
            summary.memory.allocations_made,
            summary.memory.left_at_teardown.len()
        );
    }
    Ok(())
}
