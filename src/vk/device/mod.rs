//! The logical device vkcrystal's objects are made on, its queue and its memory allocator:
//! vkcrystal's own (picked in `choice`, created here) or a host's, which it only refers to and
//! never waits on or destroys.
//!
//! - `choice`: which physical device, and why the others were passed over;
//! - `info`: [`DeviceInfo`], what vkcrystal knows of the device, and the optional
//!   [`DeviceFeatures`] a host enabled;
//! - `waits`: bounded waits, the queue lock, and what happens after a wait runs past its bound
//!   (nothing is destroyed any more, unless the work finishes within a grace period);
//! - `ledger`: vkcrystal's allocations on the device, and what teardown finds still allocated.

use super::instance::Instance;
use super::memory::{GpuMemory, HostMemory};
use super::{call, fault, VkError, VkResult};
use ash::vk;
use choice::EXTENSIONS_FOR_1_3;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use info::describe;
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::sync::{Arc, Mutex};
use waits::initial_wait_timeout;

mod choice;
mod info;
mod ledger;
mod waits;

pub use info::{DeviceFeatures, DeviceInfo};
pub use waits::DEFAULT_WAIT_TIMEOUT;

/// The logical device vkcrystal's objects are made on, and the allocator they take memory
/// from: either vkcrystal's own device (the headless host and the viewer create one, with its
/// graphics queue and a pipeline cache) or a host's, which it only refers to.
pub struct Device {
    pub(crate) raw: ash::Device,
    pub(crate) instance: Arc<Instance>,
    pub(crate) physical: vk::PhysicalDevice,
    /// The graphics queue (null on a host's device: vkcrystal submits nothing there).
    pub(crate) queue: vk::Queue,
    pub(crate) queue_family: u32,
    /// Taken in `Drop` so the allocator's memory is freed before the device goes.
    allocator: Option<Arc<Mutex<Allocator>>>,
    /// The allocator is a host's, shared: only its allocations named
    /// [`ALLOCATION_PREFIX`] are vkcrystal's.
    shared_allocator: bool,
    /// A host's own allocator, which every buffer and image takes its memory from instead
    /// (`allocator` is then None).
    host_memory: Option<Arc<dyn HostMemory>>,
    debug_utils: Option<ash::ext::debug_utils::Device>,
    info: DeviceInfo,
    /// vkcrystal created the device (and destroys it).
    owned: bool,
    pipeline_cache: vk::PipelineCache,
    /// vkcrystal created the pipeline cache (and destroys it).
    owns_cache: bool,
    pipeline_cache_path: Option<std::path::PathBuf>,
    /// Held for every use of the queue (submit, present, wait idle): renderers on several
    /// threads share one device.
    queue_lock: Mutex<()>,
    /// The bound of every fence and device wait, in nanoseconds.
    wait_timeout_ns: AtomicU64,
    /// A wait ran past its bound: what is still pending may never finish, so nothing made
    /// from this device is destroyed any more (a leak instead of a hang), unless the fence
    /// that timed out signals within a grace period before teardown.
    hung: AtomicBool,
    hung_fence: Mutex<Option<vk::Fence>>,
    /// The account of vkcrystal's allocations on this device.
    memory: Arc<GpuMemory>,
}

impl Device {
    fn create(
        instance: Arc<Instance>,
        physical: vk::PhysicalDevice,
        queue_family: u32,
        through_extensions: bool,
        cache_file: Option<std::path::PathBuf>,
    ) -> VkResult<Arc<Self>> {
        let raw_instance = &instance.raw;
        // SAFETY: a query on a physical device of this instance.
        let supported = unsafe { raw_instance.get_physical_device_features(physical) };
        let features = DeviceFeatures::enable_usable(&supported, Default::default());
        let mut f13_supported = vk::PhysicalDeviceVulkan13Features::default();
        if !through_extensions {
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13_supported);
            // SAFETY: the chain holds only a core 1.3 struct; the device supports 1.3.
            unsafe { raw_instance.get_physical_device_features2(physical, &mut f2) };
        }
        // maintenance4 where offered (it relaxes some interface rules; nothing here needs more:
        // fragment stages leaving some of the displacing stage's outputs unread is valid
        // either way, and `tests/embed.rs` renders on a device without it).
        let maintenance4 = f13_supported.maintenance4 == vk::TRUE;
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true)
            .maintenance4(maintenance4);
        // The same features on a 1.2 device, through their extensions.
        let mut dynamic_rendering =
            vk::PhysicalDeviceDynamicRenderingFeatures::default().dynamic_rendering(true);
        let mut synchronization2 =
            vk::PhysicalDeviceSynchronization2Features::default().synchronization2(true);
        let mut dynamic_state = vk::PhysicalDeviceExtendedDynamicStateFeaturesEXT::default()
            .extended_dynamic_state(true);
        let priorities = [1.0f32];
        let queue_infos = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let available = call("vkEnumerateDeviceExtensionProperties", "", || {
            // SAFETY: enumeration on a physical device of this instance.
            unsafe { raw_instance.enumerate_device_extension_properties(physical) }
        })?;
        // Swapchains only where the instance can make surfaces (a window host).
        let has_swapchain = instance.surface
            && available
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(ash::khr::swapchain::NAME));
        let mut extensions = Vec::new();
        if has_swapchain {
            extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        if through_extensions {
            extensions.extend(EXTENSIONS_FOR_1_3.iter().map(|e| e.as_ptr()));
        }
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .enabled_features(&features)
            .enabled_extension_names(&extensions);
        let info = if through_extensions {
            info.push_next(&mut dynamic_rendering)
                .push_next(&mut synchronization2)
                .push_next(&mut dynamic_state)
        } else {
            info.push_next(&mut f13)
        };
        let raw = call("vkCreateDevice", "vkcrystal device", || {
            // SAFETY: all pointers in `info` refer to locals alive for the call; the features
            // were checked as supported.
            unsafe { raw_instance.create_device(physical, &info, None) }
        })?;
        let features = DeviceFeatures::from_vk(&features);
        let debug_utils = instance.debug_utils.is_some();
        // SAFETY: `raw` was created above from `physical` with these features; nothing has
        // been created from it yet.
        let allocator = match unsafe { new_allocator(&instance.raw, physical, &raw) } {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing was created from the device.
                unsafe { raw.destroy_device(None) };
                return Err(e);
            }
        };
        // SAFETY: a query on a physical device of this instance.
        let props = unsafe { instance.raw.get_physical_device_properties(physical) };
        let pipeline_cache = match super::cache::create(&raw, &props, cache_file.as_deref()) {
            Ok(c) => c,
            Err(e) => {
                drop(allocator);
                // SAFETY: nothing else was created from the device.
                unsafe { raw.destroy_device(None) };
                return Err(e);
            }
        };
        // SAFETY: `raw` and the queue family are ours, created above.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let mut info = describe(&instance.raw, physical, Some(queue_family), features);
        info.vulkan13_through_extensions = through_extensions;
        let debug_utils =
            debug_utils.then(|| ash::ext::debug_utils::Device::new(&instance.raw, &raw));
        let device = Arc::new(Self {
            raw,
            instance,
            physical,
            queue,
            queue_family,
            allocator: Some(allocator),
            debug_utils,
            info,
            owned: true,
            shared_allocator: false,
            host_memory: None,
            pipeline_cache,
            owns_cache: true,
            pipeline_cache_path: cache_file,
            queue_lock: Mutex::new(()),
            wait_timeout_ns: AtomicU64::new(initial_wait_timeout()),
            hung: AtomicBool::new(false),
            hung_fence: Mutex::new(None),
            memory: Arc::default(),
        });
        device.name(device.raw.handle(), "vkcrystal device");
        device.name(device.queue, "graphics queue");
        device.name(device.pipeline_cache, "pipeline cache");
        Ok(device)
    }

    /// Refers to a host's device: vkcrystal makes its objects on it (from `allocator`, or from
    /// an allocator of its own when None) but never submits, waits on or destroys it.
    ///
    /// # Safety
    /// `raw` must be a live device of `physical`, a physical device of `instance`, created with
    /// Vulkan 1.3 and the features in `features` (and `VK_EXT_debug_utils` enabled on the
    /// instance if `debug_utils`); `instance` and `raw` must outlive the returned value and
    /// everything created through it; a given allocator must have been made for this device.
    #[allow(clippy::too_many_arguments)]
    pub(crate) unsafe fn of_host(
        instance: &ash::Instance,
        physical: vk::PhysicalDevice,
        raw: &ash::Device,
        allocator: Option<Arc<Mutex<Allocator>>>,
        host_memory: Option<Arc<dyn HostMemory>>,
        features: DeviceFeatures,
        debug_utils: bool,
        pipeline_cache: vk::PipelineCache,
    ) -> VkResult<Arc<Self>> {
        let shared_allocator = allocator.is_some();
        let allocator = match (allocator, &host_memory) {
            (_, Some(_)) => None,
            (Some(a), None) => Some(a),
            // SAFETY: forwarded from the caller's contract.
            (None, None) => Some(unsafe { new_allocator(instance, physical, raw)? }),
        };
        Ok(Arc::new(Self {
            raw: raw.clone(),
            // SAFETY: forwarded from the caller's contract.
            instance: unsafe { Instance::of_host(instance.clone()) },
            physical,
            queue: vk::Queue::null(),
            queue_family: 0,
            allocator,
            debug_utils: debug_utils.then(|| ash::ext::debug_utils::Device::new(instance, raw)),
            info: describe(instance, physical, None, features),
            owned: false,
            shared_allocator,
            host_memory,
            pipeline_cache,
            owns_cache: false,
            pipeline_cache_path: None,
            queue_lock: Mutex::new(()),
            wait_timeout_ns: AtomicU64::new(initial_wait_timeout()),
            hung: AtomicBool::new(false),
            hung_fence: Mutex::new(None),
            memory: Arc::default(),
        }))
    }

    /// The host's own allocator, where the host gave one: every buffer and image takes its
    /// memory from it.
    pub(crate) fn host_memory(&self) -> Option<&Arc<dyn HostMemory>> {
        self.host_memory.as_ref()
    }

    /// The allocator every buffer and image takes its memory from (unless
    /// [`Device::host_memory`]).
    pub(crate) fn allocator(&self) -> &Mutex<Allocator> {
        self.allocator
            .as_ref()
            .expect("the allocator lives until Drop")
    }

    /// The pipeline cache every vkcrystal pipeline is created with.
    pub fn pipeline_cache(&self) -> vk::PipelineCache {
        self.pipeline_cache
    }

    /// The file the pipeline cache is saved to, if any.
    pub fn pipeline_cache_path(&self) -> Option<&std::path::Path> {
        self.pipeline_cache_path.as_deref()
    }

    /// What the device offers.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// The instance this device belongs to.
    pub fn instance(&self) -> &Arc<Instance> {
        &self.instance
    }

    /// The ash device, for hosts that record their own commands.
    pub fn raw(&self) -> &ash::Device {
        &self.raw
    }

    /// The physical device.
    pub fn physical(&self) -> vk::PhysicalDevice {
        self.physical
    }

    /// The graphics queue and its family.
    pub(crate) fn queue(&self) -> (vk::Queue, u32) {
        (self.queue, self.queue_family)
    }

    /// Gives an object a debug-utils name (a no-op without `VK_EXT_debug_utils`).
    pub(crate) fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(du) = &self.debug_utils else {
            return;
        };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(&name);
        // SAFETY: the handle belongs to this device; the name outlives the call.
        let _ = unsafe { du.set_debug_utils_object_name(&info) };
    }

    pub(crate) fn debug_utils(&self) -> Option<&ash::ext::debug_utils::Device> {
        self.debug_utils.as_ref()
    }

    /// Whether `format` has all of `features` with optimal tiling.
    pub fn format_has(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        // SAFETY: a query on this device's physical device.
        let props = unsafe {
            self.instance
                .raw
                .get_physical_device_format_properties(self.physical, format)
        };
        props.optimal_tiling_features.contains(features)
    }

    /// Whether `format` can be a colour attachment with blending, resolved and copied.
    pub fn supports_color_format(&self, format: vk::Format) -> bool {
        // SAFETY: a query on this device's physical device.
        let props = unsafe {
            self.instance
                .raw
                .get_physical_device_format_properties(self.physical, format)
        };
        props.optimal_tiling_features.contains(
            vk::FormatFeatureFlags::COLOR_ATTACHMENT
                | vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND
                | vk::FormatFeatureFlags::TRANSFER_SRC,
        )
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // Every object created from this device holds an Arc<Device>, so none is alive: the
        // allocator (if this was its last owner) frees its memory blocks, then what vkcrystal
        // created goes. A host's device is neither waited on nor destroyed.
        if !self.recover_if_idle() {
            // Work may still be pending and never finish: waiting could hang and destroying
            // could crash, so the device and its memory are left to the process's end.
            log::warn!("the device stopped answering; its objects are not destroyed");
            // The instance must outlive the device that is never destroyed.
            std::mem::forget(self.instance.clone());
            if let Some(allocator) = self.allocator.take() {
                std::mem::forget(allocator);
            }
            return;
        }
        if self.owned {
            // SAFETY: vkcrystal's own device; its queue is used by no one else.
            let _ = unsafe { self.raw.device_wait_idle() };
        }
        // Nothing made from this device is alive, so nothing of vkcrystal's may be left in
        // the allocator: what is, leaked (counted with the validation messages, so that every
        // test that fails on one fails on this too).
        let left = match (&self.allocator, &self.host_memory) {
            (Some(allocator), _) => self.left_in_allocator(allocator),
            // A host's allocator keeps no report vkcrystal can read: the ledger is the account.
            (None, Some(_)) => self.memory.report().live,
            (None, None) => Vec::new(),
        };
        if !left.is_empty() {
            {
                let bytes: u64 = left.iter().map(|(_, b)| b).sum();
                log::error!(
                    "GPU memory leaked: {} allocations ({bytes} bytes) still allocated when the \
                     device went: {}",
                    left.len(),
                    left.iter()
                        .map(|(n, b)| format!("{n} ({b} bytes)"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                self.instance.messages().add_leaks(left.len() as u32);
                self.memory.set_left_at_teardown(left);
            }
        }
        drop(self.allocator.take());
        // SAFETY: the cache and the device were created by vkcrystal where it destroys them,
        // and nothing made from them is alive.
        unsafe {
            if self.owns_cache {
                self.raw.destroy_pipeline_cache(self.pipeline_cache, None);
            }
            if self.owned {
                self.raw.destroy_device(None);
            }
        }
    }
}

/// A gpu-allocator on `device`.
///
/// # Safety
/// `device` is a live device of `physical`, a physical device of `instance`, and outlives the
/// allocator.
unsafe fn new_allocator(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    device: &ash::Device,
) -> VkResult<Arc<Mutex<Allocator>>> {
    fault::point("gpu_allocator::Allocator::new", "the allocator")?;
    Allocator::new(&AllocatorCreateDesc {
        instance: instance.clone(),
        device: device.clone(),
        physical_device: physical,
        debug_settings: Default::default(),
        buffer_device_address: false,
        allocation_sizes: Default::default(),
    })
    .map(|a| Arc::new(Mutex::new(a)))
    .map_err(|source| VkError::Allocation {
        what: "the allocator".into(),
        source,
    })
}
