//! Physical device choice, the logical device, its queue and the memory allocator.

use super::instance::Instance;
use super::memory::{GpuMemory, ALLOCATION_PREFIX};
use super::{call, fault, VkError, VkResult};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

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

/// The default bound of a GPU wait: generous (a 16384² reference render on lavapipe takes
/// minutes); `VKCRYSTAL_GPU_TIMEOUT=seconds` or [`Device::set_wait_timeout`] changes it.
pub const DEFAULT_WAIT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(300);

/// The least time teardown gives work that ran past its bound to finish after all.
pub const HUNG_GRACE: std::time::Duration = std::time::Duration::from_secs(10);

fn initial_wait_timeout() -> u64 {
    std::env::var("VKCRYSTAL_GPU_TIMEOUT")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .map(|s| (s * 1e9) as u64)
        .unwrap_or(DEFAULT_WAIT_TIMEOUT.as_nanos() as u64)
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
        features: DeviceFeatures,
        debug_utils: bool,
        pipeline_cache: vk::PipelineCache,
    ) -> VkResult<Arc<Self>> {
        let shared_allocator = allocator.is_some();
        let allocator = match allocator {
            Some(a) => a,
            // SAFETY: forwarded from the caller's contract.
            None => unsafe { new_allocator(instance, physical, raw)? },
        };
        Ok(Arc::new(Self {
            raw: raw.clone(),
            // SAFETY: forwarded from the caller's contract.
            instance: unsafe { Instance::of_host(instance.clone()) },
            physical,
            queue: vk::Queue::null(),
            queue_family: 0,
            allocator: Some(allocator),
            debug_utils: debug_utils.then(|| ash::ext::debug_utils::Device::new(instance, raw)),
            info: describe(instance, physical, None, features),
            owned: false,
            shared_allocator,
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

    /// vkcrystal's GPU memory on this device: live allocations, peak, and (once the device
    /// is gone) what teardown found still allocated. The handle outlives the device.
    pub fn gpu_memory(&self) -> Arc<GpuMemory> {
        self.memory.clone()
    }

    /// What the allocator still holds of vkcrystal's: with an allocator of its own
    /// everything in it, in a host's shared one the allocations named [`ALLOCATION_PREFIX`].
    fn left_in_allocator(&self, allocator: &Mutex<Allocator>) -> Vec<(String, u64)> {
        let Ok(allocator) = allocator.lock() else {
            return Vec::new();
        };
        let mut left: Vec<(String, u64)> = allocator
            .generate_report()
            .allocations
            .into_iter()
            .filter(|a| !self.shared_allocator || a.name.starts_with(ALLOCATION_PREFIX))
            .map(|a| (a.name, a.size))
            .collect();
        left.sort();
        left
    }

    /// The allocator every buffer and image takes its memory from.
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

    /// Waits until the device is idle (vkcrystal's own device only: its hosts wait on it
    /// before replacing what a frame in flight might use).
    pub(crate) fn wait_idle(&self) -> VkResult<()> {
        if !self.recover_if_idle() {
            return Err(VkError::Timeout {
                what: "vkDeviceWaitIdle",
                label: "work that ran past its bound before".into(),
                seconds: self.wait_timeout().as_secs_f64(),
            });
        }
        let _queue = self.lock_queue();
        call("vkDeviceWaitIdle", "vkcrystal device", || {
            // SAFETY: the queue lock is held: no other thread uses the queue during the call.
            unsafe { self.raw.device_wait_idle() }
        })
    }

    /// Waits for the device before an owner destroys what its work may still use (after an
    /// error between a submission and its fence wait). Not a fault point; skipped on a host's
    /// device (vkcrystal submits nothing there) and once a wait ran past its bound.
    pub fn idle_before_teardown(&self) {
        self.recover_if_idle();
        if self.owned && !self.is_hung() {
            let _queue = self.lock_queue();
            // SAFETY: vkcrystal's own device; the queue lock is held.
            let _ = unsafe { self.raw.device_wait_idle() };
        }
    }

    /// Locks the queue for one submission, presentation or idle wait.
    pub(crate) fn lock_queue(&self) -> MutexGuard<'_, ()> {
        self.queue_lock.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Sets the bound of every later fence and device wait (default [`DEFAULT_WAIT_TIMEOUT`],
    /// or `VKCRYSTAL_GPU_TIMEOUT` seconds): a wait past it fails with [`VkError::Timeout`].
    pub fn set_wait_timeout(&self, timeout: std::time::Duration) {
        let ns = timeout.as_nanos().clamp(1, u64::MAX as u128) as u64;
        self.wait_timeout_ns.store(ns, Ordering::Relaxed);
    }

    /// The bound of a fence wait.
    pub fn wait_timeout(&self) -> std::time::Duration {
        std::time::Duration::from_nanos(self.wait_timeout_ns.load(Ordering::Relaxed))
    }

    /// Records that a wait (on `fence`, if a fence wait) ran past its bound: from now on
    /// objects are leaked, not destroyed, unless [`Device::recover_if_idle`] sees the work
    /// finish.
    pub(crate) fn mark_hung(&self, fence: Option<vk::Fence>) {
        *self.hung_fence.lock().unwrap_or_else(|e| e.into_inner()) = fence;
        self.hung.store(true, Ordering::SeqCst);
    }

    /// After a wait ran past its bound: polls the fence that timed out for one more bound
    /// (at least [`HUNG_GRACE`]), and if it signals, the device is treated as answering
    /// again (teardown then waits and destroys as usual). True when not hung (any more).
    fn recover_if_idle(&self) -> bool {
        if !self.is_hung() {
            return true;
        }
        let fence = *self.hung_fence.lock().unwrap_or_else(|e| e.into_inner());
        let Some(fence) = fence else {
            return false;
        };
        let end = std::time::Instant::now() + self.wait_timeout().max(HUNG_GRACE);
        while std::time::Instant::now() < end {
            // SAFETY: the fence belongs to this device and is not destroyed while it is hung.
            match unsafe { self.raw.get_fence_status(fence) } {
                Ok(true) => {
                    log::info!("the work that ran past its bound has finished");
                    self.hung.store(false, Ordering::SeqCst);
                    return true;
                }
                Ok(false) => std::thread::sleep(std::time::Duration::from_millis(10)),
                Err(_) => return false,
            }
        }
        false
    }

    /// Whether a wait on this device ran past its bound (see [`VkError::Timeout`]).
    pub fn is_hung(&self) -> bool {
        self.hung.load(Ordering::SeqCst)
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
        if let Some(allocator) = &self.allocator {
            let left = self.left_in_allocator(allocator);
            if !left.is_empty() {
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

/// What vkcrystal knows of `physical` with `features` enabled; timestamps are read only on
/// vkcrystal's own queue (`queue_family`).
/// The extensions that give a Vulkan 1.2 device what vkcrystal uses of 1.3 (see
/// [`DeviceInfo::vulkan13_through_extensions`]). The commands keep their core names: the
/// capture layer that reports 1.2 answers them.
const EXTENSIONS_FOR_1_3: [&std::ffi::CStr; 3] = [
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
        super::capture::loaded()
    }
    #[cfg(not(feature = "capture"))]
    {
        false
    }
}

fn describe(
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
