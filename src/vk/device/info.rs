//! [`DeviceInfo`]: the device's name, driver, limits and features as vkcrystal uses them, and
//! the optional [`DeviceFeatures`] a host enabled.

use ash::vk;

/// What the renderer knows about the device it runs on.
#[derive(Debug, Clone)]
pub struct DeviceInfo {
    /// Device name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// Device type.
    pub device_type: vk::PhysicalDeviceType,
    /// Vulkan API version the device supports.
    pub api_version: u32,
    /// The device reports Vulkan 1.2 and was taken because it offers what vkcrystal uses of
    /// 1.3 through extensions (`VK_KHR_dynamic_rendering`, `VK_KHR_synchronization2`,
    /// `VK_EXT_extended_dynamic_state`), enabled as such. Only while RenderDoc's capture layer
    /// is loaded (`vkcrystal::vk::RenderDoc`, feature `capture`): it reports 1.2 for devices without
    /// `bufferDeviceAddressCaptureReplay`, lavapipe among them.
    pub vulkan13_through_extensions: bool,
    /// Driver name and info, e.g. "llvmpipe" / "Mesa 22.3.6".
    pub driver: String,
    /// `maxImageDimension2D`.
    pub max_image_dimension_2d: u32,
    /// `maxTessellationGenerationLevel` (0 without tessellation shaders).
    pub max_tessellation_level: u32,
    /// `maxPushConstantsSize`.
    pub max_push_constants_size: u32,
    /// `maxViewportDimensions`.
    pub max_viewport: [u32; 2],
    /// `maxStorageBufferRange` (the largest environment map, in bytes).
    pub max_storage_buffer_range: u32,
    /// `viewportBoundsRange`.
    pub viewport_bounds: [f32; 2],
    /// Sample counts usable for both colour and depth attachments.
    pub sample_counts: vk::SampleCountFlags,
    /// `standardSampleLocations`: samples sit where the Vulkan specification places them.
    pub standard_sample_locations: bool,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f32,
    /// Valid bits of the graphics queue's timestamps (0: none).
    pub timestamp_valid_bits: u32,
    /// `tessellationShader` is available and enabled.
    pub tessellation: bool,
    /// `fillModeNonSolid` is available and enabled (wireframe view).
    pub fill_mode_non_solid: bool,
    /// `pipelineStatisticsQuery` is available and enabled.
    pub pipeline_statistics: bool,
}

impl DeviceInfo {
    /// The API version as "major.minor.patch".
    pub fn api_version_string(&self) -> String {
        format!(
            "{}.{}.{}",
            vk::api_version_major(self.api_version),
            vk::api_version_minor(self.api_version),
            vk::api_version_patch(self.api_version)
        )
    }
}

/// The optional features a host enabled on the device it gives vkcrystal.
#[derive(Debug, Clone, Copy, Default)]
pub struct DeviceFeatures {
    /// `tessellationShader`.
    pub tessellation: bool,
    /// `fillModeNonSolid`.
    pub fill_mode_non_solid: bool,
    /// `pipelineStatisticsQuery`.
    pub pipeline_statistics: bool,
}

/// What vkcrystal knows of `physical` with `features` enabled; timestamps are read only on
/// vkcrystal's own queue (`queue_family`).
pub(super) fn describe(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    queue_family: Option<u32>,
    features: DeviceFeatures,
) -> DeviceInfo {
    // SAFETY: queries on a physical device of this instance.
    let (props, families) = unsafe {
        (
            instance.get_physical_device_properties(physical),
            instance.get_physical_device_queue_family_properties(physical),
        )
    };
    let mut driver_props = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver_props);
    // SAFETY: the chain holds a core 1.2 struct; the device supports 1.2 at least.
    unsafe { instance.get_physical_device_properties2(physical, &mut props2) };
    let driver = format!(
        "{} ({})",
        driver_props
            .driver_name_as_c_str()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        driver_props
            .driver_info_as_c_str()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    );
    let limits = &props.limits;
    DeviceInfo {
        name: props
            .device_name_as_c_str()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        device_type: props.device_type,
        api_version: props.api_version,
        vulkan13_through_extensions: false,
        driver,
        max_image_dimension_2d: limits.max_image_dimension2_d,
        max_tessellation_level: if features.tessellation {
            limits.max_tessellation_generation_level
        } else {
            0
        },
        max_push_constants_size: limits.max_push_constants_size,
        max_viewport: limits.max_viewport_dimensions,
        max_storage_buffer_range: limits.max_storage_buffer_range,
        viewport_bounds: limits.viewport_bounds_range,
        sample_counts: limits.framebuffer_color_sample_counts
            & limits.framebuffer_depth_sample_counts,
        standard_sample_locations: limits.standard_sample_locations == vk::TRUE,
        timestamp_period: limits.timestamp_period,
        timestamp_valid_bits: queue_family.map_or(0, |f| families[f as usize].timestamp_valid_bits),
        tessellation: features.tessellation,
        fill_mode_non_solid: features.fill_mode_non_solid,
        pipeline_statistics: features.pipeline_statistics,
    }
}
