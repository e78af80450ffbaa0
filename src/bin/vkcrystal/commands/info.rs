//! `vkcrystal info`: the device, its driver, and the limits and features the renderer uses.

use crate::context::with_context;
use crate::stdout::say;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(validation: bool) -> Result<(), Error> {
    with_context(validation, |ctx| {
        let i = ctx.device.info();
        say!("device:                  {} ({:?})", i.name, i.device_type)?;
        say!("driver:                  {}", i.driver)?;
        say!("Vulkan API:              {}", i.api_version_string())?;
        say!("maxImageDimension2D:     {}", i.max_image_dimension_2d)?;
        say!(
            "maxTessellationGenerationLevel: {}",
            i.max_tessellation_level
        )?;
        say!(
            "maxPushConstantsSize:    {} (the crystal uses {})",
            i.max_push_constants_size,
            std::mem::size_of::<vkcrystal::PushConstants>()
        )?;
        say!("sample counts:           {:?}", i.sample_counts)?;
        say!("tessellationShader:      {}", i.tessellation)?;
        say!("fillModeNonSolid:        {}", i.fill_mode_non_solid)?;
        say!("pipelineStatisticsQuery: {}", i.pipeline_statistics)?;
        say!(
            "timestamps:              {} valid bits, {} ns per tick",
            i.timestamp_valid_bits,
            i.timestamp_period
        )?;
        Ok(())
    })
}
