//! What every subcommand that draws starts from: the properties from `--preset` and `--set`
//! (checked before any Vulkan work), the headless options from the shared option groups, the
//! pipeline cache file, and a context whose teardown `--validation` reports.

use crate::cli::{Look, PropertyArgs, Style};
use std::path::PathBuf;
use vkcrystal::host::headless::{Context, HeadlessOptions};
use vkcrystal::{CrystalParams, Error, Geometry};

/// The pipeline cache file the CLI keeps (unless VKCRYSTAL_PIPELINE_CACHE=off).
pub fn pipeline_cache() -> Option<PathBuf> {
    match std::env::var("VKCRYSTAL_PIPELINE_CACHE") {
        Ok(v) if v == "off" || v == "0" => None,
        Ok(v) if !v.is_empty() => Some(PathBuf::from(v)),
        _ => vkcrystal::vk::default_cache_path(),
    }
}

/// The properties of a drawing subcommand: its preset and `--set` overrides.
pub fn params_of(style: &Style) -> Result<CrystalParams, Error> {
    properties_of(&style.properties)
}

/// The properties from `--preset` and `--set`, a gem's environment file checked too.
pub fn properties_of(args: &PropertyArgs) -> Result<CrystalParams, Error> {
    let mut params = vkcrystal::core::presets::resolve(&args.preset)?.params;
    for assignment in &args.set {
        params.apply_assignment(assignment)?;
    }
    // A value the chosen optics does not read is said, not dropped in silence.
    for assignment in &args.set {
        let key = assignment
            .split_once('=')
            .map_or(assignment.as_str(), |(k, _)| k.trim());
        if vkcrystal::core::properties::ignored_under(key, params.optics) {
            eprintln!(
                "vkcrystal: warning: --set {assignment}: {key} has no effect with optics = {} \
                 (it acts with optics = {}); it is ignored",
                params.optics.name(),
                match params.optics {
                    vkcrystal::core::params::Optics::Report => "gem",
                    vkcrystal::core::params::Optics::Gem => "report",
                }
            );
        }
    }
    // A gem's environment file is read here, before any Vulkan work, so that a missing or bad
    // file is bad input (exit 2) naming it.
    vkcrystal::host::headless::check_environment(&params)?;
    Ok(params)
}

/// The headless options of the shared option groups; the geometry, where not given, is the
/// device's best.
pub fn options_of(look: &Look, device: Option<&vkcrystal::vk::Device>) -> HeadlessOptions {
    let geometry = match look.style.sampling.geometry {
        Some(g) => g,
        None => match device {
            Some(d) if !d.info().tessellation => Geometry::Mesh,
            _ => Geometry::Tessellated,
        },
    };
    HeadlessOptions {
        width: look.size.width(),
        height: look.size.height(),
        samples: look.style.sampling.samples,
        view: look.style.view,
        geometry,
        transparent_background: false,
        quality: look.style.quality,
        supersample: 1,
        precision: Default::default(),
        pieces: Default::default(),
    }
}

/// Runs `f` with a context; with validation, reports the message count and vkcrystal's GPU
/// memory once everything, the device included, has been destroyed (leaks are reported
/// then).
pub fn with_context<T>(
    validation: bool,
    f: impl FnOnce(&Context) -> Result<T, Error>,
) -> Result<T, Error> {
    let ctx = Context::new(validation)?;
    let messages = ctx.messages();
    let memory = ctx.device.gpu_memory();
    let result = f(&ctx);
    let before_teardown = memory.report();
    drop(ctx);
    if validation {
        report_teardown(&messages, &before_teardown, &memory.report());
    }
    result
}

/// What `--validation` prints at exit: the validation messages, and vkcrystal's GPU memory
/// (what was live just before teardown, the peak, and what teardown found still allocated).
pub fn report_teardown(
    messages: &vkcrystal::vk::MessageCounts,
    before: &vkcrystal::vk::MemoryReport,
    after: &vkcrystal::vk::MemoryReport,
) {
    eprintln!(
        "vkcrystal: validation: {} errors, {} warnings",
        messages.errors(),
        messages.warnings()
    );
    eprintln!(
        "vkcrystal: GPU memory: peak {} allocations, {} bytes ({:.1} MiB); {} made; {} live \
         at exit; {} left after teardown{}",
        after.peak_allocations,
        after.peak_bytes,
        after.peak_bytes as f64 / (1024.0 * 1024.0),
        after.allocations_made,
        before.live.len(),
        after.left_at_teardown.len(),
        if after.left_at_teardown.is_empty() {
            String::new()
        } else {
            format!(" (leaked: {after})")
        }
    );
}
