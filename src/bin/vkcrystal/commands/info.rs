//! `vkcrystal info`: the device, its driver, and the limits and features the renderer uses.

use crate::context::with_context;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(validation: bool) -> Result<(), Error> {
    with_context(validation, |ctx| {
        let i = ctx.device.info();
        println!("device:                  {} ({:?})", i.name, i.device_type);
        println!("driver:                  {}", i.driver);
        println!("Vulkan API:              {}", i.api_version_string());
        println!("maxImageDimension2D:     {}", i.max_image_dimension_2d);
        println!(
            "maxTessellationGenerationLevel: {}",
            i.max_tessellation_level
        );
        println!(
            "maxPushConstantsSize:    {} (the crystal uses {})",
            i.max_push_constants_size,
            std::mem::size_of::<vkcrystal::PushConstants>()
        );
        println!("sample counts:           {:?}", i.sample_counts);
        println!("tessellationShader:      {}", i.tessellation);
        println!("fillModeNonSolid:        {}", i.fill_mode_non_solid);
        println!("pipelineStatisticsQuery: {}", i.pipeline_statistics);
        println!(
            "timestamps:              {} valid bits, {} ns per tick",
            i.timestamp_valid_bits, i.timestamp_period
        );
        Ok(())
    })
}
