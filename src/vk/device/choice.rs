//! Which physical device vkcrystal takes for a device of its own: Vulkan 1.3 (or 1.2 with its
//! extensions, under RenderDoc's capture layer), dynamic rendering, synchronization2 and a
//! graphics queue; discrete, then integrated, virtual, CPU; `VKCRYSTAL_DEVICE=substring` picks
//! by name. The refusals are kept to say why no device was found.

use super::Device;
use crate::vk::instance::Instance;
use crate::vk::{call, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

fn type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

struct Candidate {
    physical: vk::PhysicalDevice,
    through_extensions: bool,
    queue_family: u32,
    rank: u32,
    name: String,
}

impl Device {
    /// Picks a device (discrete, then integrated, virtual, CPU; `VKCRYSTAL_DEVICE=substring`
    /// picks by name) with Vulkan 1.3, dynamic rendering, synchronization2 and a graphics queue,
    /// and creates it.
    pub fn new(instance: Arc<Instance>) -> VkResult<Arc<Self>> {
        Self::with_pipeline_cache(instance, None)
    }

    /// As [`Device::new`], with a pipeline cache seeded from (and saved by
    /// [`Device::save_pipeline_cache`] to) `cache_file`.
    pub fn with_pipeline_cache(
        instance: Arc<Instance>,
        cache_file: Option<std::path::PathBuf>,
    ) -> VkResult<Arc<Self>> {
        let raw_instance = &instance.raw;
        let physicals = call("vkEnumeratePhysicalDevices", "", || {
            // SAFETY: enumeration on a live instance.
            unsafe { raw_instance.enumerate_physical_devices() }
        })?;
        if physicals.is_empty() {
            return Err(VkError::NoDevice(
                "the Vulkan loader found no device (no driver installed?)".into(),
            ));
        }
        let wanted = std::env::var("VKCRYSTAL_DEVICE").ok();
        let mut rejected = Vec::new();
        let mut candidates = Vec::new();
        for physical in physicals {
            // SAFETY: `physical` came from this instance.
            let props = unsafe { raw_instance.get_physical_device_properties(physical) };
            let name = props
                .device_name_as_c_str()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let through_extensions = props.api_version < vk::API_VERSION_1_3
                && props.api_version >= vk::API_VERSION_1_2
                && renderdoc_loaded()
                && has_extensions_for_1_3(raw_instance, physical);
            if props.api_version < vk::API_VERSION_1_3 && !through_extensions {
                rejected.push(format!(
                    "{name}: Vulkan 1.3 is required (it reports {}.{}.{})",
                    vk::api_version_major(props.api_version),
                    vk::api_version_minor(props.api_version),
                    vk::api_version_patch(props.api_version)
                ));
                continue;
            }
            let (dynamic_rendering, synchronization2) = if through_extensions {
                let mut dr = vk::PhysicalDeviceDynamicRenderingFeatures::default();
                let mut s2 = vk::PhysicalDeviceSynchronization2Features::default();
                let mut eds = vk::PhysicalDeviceExtendedDynamicStateFeaturesEXT::default();
                let mut f2 = vk::PhysicalDeviceFeatures2::default()
                    .push_next(&mut dr)
                    .push_next(&mut s2)
                    .push_next(&mut eds);
                // SAFETY: the chain holds the structs of extensions the device offers.
                unsafe { raw_instance.get_physical_device_features2(physical, &mut f2) };
                (
                    dr.dynamic_rendering == vk::TRUE,
                    s2.synchronization2 == vk::TRUE && eds.extended_dynamic_state == vk::TRUE,
                )
            } else {
                let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
                let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
                // SAFETY: the chain holds only structs this API version knows.
                unsafe { raw_instance.get_physical_device_features2(physical, &mut f2) };
                (
                    f13.dynamic_rendering == vk::TRUE,
                    f13.synchronization2 == vk::TRUE,
                )
            };
            if !dynamic_rendering || !synchronization2 {
                rejected.push(format!(
                    "{name}: dynamicRendering and synchronization2 needed"
                ));
                continue;
            }
            // SAFETY: as above.
            let families =
                unsafe { raw_instance.get_physical_device_queue_family_properties(physical) };
            let Some(queue_family) = families
                .iter()
                .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
            else {
                rejected.push(format!("{name}: no graphics queue"));
                continue;
            };
            if let Some(w) = &wanted {
                if !name.to_lowercase().contains(&w.to_lowercase()) {
                    rejected.push(format!("{name}: not matched by VKCRYSTAL_DEVICE={w}"));
                    continue;
                }
            }
            candidates.push(Candidate {
                physical,
                through_extensions,
                queue_family: queue_family as u32,
                rank: type_rank(props.device_type),
                name,
            });
        }
        candidates.sort_by_key(|c| c.rank);
        let Some(chosen) = candidates.into_iter().next() else {
            return Err(VkError::NoDevice(rejected.join("; ")));
        };
        log::info!("using Vulkan device {}", chosen.name);
        Self::create(
            instance,
            chosen.physical,
            chosen.queue_family,
            chosen.through_extensions,
            cache_file,
        )
    }
}

/// The extensions that give a Vulkan 1.2 device what vkcrystal uses of 1.3 (see
/// [`DeviceInfo::vulkan13_through_extensions`]). The commands keep their core names: the
/// capture layer that reports 1.2 answers them.
pub(super) const EXTENSIONS_FOR_1_3: [&std::ffi::CStr; 3] = [
    ash::khr::dynamic_rendering::NAME,
    ash::khr::synchronization2::NAME,
    ash::ext::extended_dynamic_state::NAME,
];

fn has_extensions_for_1_3(instance: &ash::Instance, physical: vk::PhysicalDevice) -> bool {
    // SAFETY: enumeration on a physical device of this instance.
    let Ok(available) = (unsafe { instance.enumerate_device_extension_properties(physical) })
    else {
        return false;
    };
    EXTENSIONS_FOR_1_3.iter().all(|wanted| {
        available
            .iter()
            .any(|e| e.extension_name_as_c_str() == Ok(*wanted))
    })
}

/// Whether RenderDoc's library was loaded by [`crate::vk::RenderDoc::load`].
fn renderdoc_loaded() -> bool {
    #[cfg(feature = "capture")]
    {
        crate::vk::renderdoc::loaded()
    }
    #[cfg(not(feature = "capture"))]
    {
        false
    }
}
