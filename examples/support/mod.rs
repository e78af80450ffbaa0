//! What the example hosts do for themselves, with plain ash and gpu-allocator: nothing here
//! is vkcrystal's. An instance (with the validation layer where it is installed, counting
//! every message), a device with the features the crystal can use, a queue, a command pool
//! and a gpu-allocator; images, a readback buffer, the host's own floor pipeline, PNG output.
//! The tests host the crystal through the same code. Validation is on wherever the layer is
//! installed (with synchronization validation); `VKCRYSTAL_EXAMPLE_VALIDATION=1` makes a
//! missing layer an error, `=0` turns it off.
#![allow(dead_code, unused_imports)]

mod floor;
mod resources;

pub use floor::{camera, Floor};
use resources::range;
pub use resources::{Image, Readback};

use ash::vk;
use gpu_allocator::vulkan::Allocator;
use std::ffi::{c_char, c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

/// A failure of the host's own setup, with what it was doing.
pub type HostResult<T> = Result<T, String>;

fn call<T>(what: &str, r: Result<T, vk::Result>) -> HostResult<T> {
    r.map_err(|e| format!("{what} failed: {e}"))
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data; `user` is the host's counter, which
    // outlives the messenger.
    unsafe {
        let text = if data.is_null() || (*data).p_message.is_null() {
            "(no message)".into()
        } else {
            CStr::from_ptr((*data).p_message).to_string_lossy()
        };
        eprintln!("validation {severity:?}: {text}");
        (*(user as *const AtomicU32)).fetch_add(1, Ordering::SeqCst);
    }
    vk::FALSE
}

/// The host's instance, device, queue, command pool and allocator.
pub struct Host {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Command-buffer labels (with the debug extension, where validation is on).
    labels: Option<ash::ext::debug_utils::Device>,
    messages: Box<AtomicU32>,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub pool: vk::CommandPool,
    /// Taken in `Drop`, before the device goes.
    allocator: Option<Arc<Mutex<Allocator>>>,
    pub features: vkcrystal::DeviceFeatures,
    /// The features the device was created with.
    pub enabled_features: vk::PhysicalDeviceFeatures,
}

impl Host {
    /// Creates everything, with `instance_extensions` (a window system's) and, if
    /// `swapchain`, `VK_KHR_swapchain`.
    pub fn new(instance_extensions: &[*const c_char], swapchain: bool) -> HostResult<Self> {
        // SAFETY: loading the system's Vulkan loader.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| format!("no Vulkan loader: {e}"))?;
        let layer = c"VK_LAYER_KHRONOS_validation";
        // SAFETY: plain enumeration.
        let layers = call("vkEnumerateInstanceLayerProperties", unsafe {
            entry.enumerate_instance_layer_properties()
        })?;
        let wanted = std::env::var("VKCRYSTAL_EXAMPLE_VALIDATION").ok();
        let installed = layers.iter().any(|l| l.layer_name_as_c_str() == Ok(layer));
        if wanted.as_deref() == Some("1") && !installed {
            return Err(
                "VKCRYSTAL_EXAMPLE_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not \
                        installed (apt-get install vulkan-validationlayers)"
                    .into(),
            );
        }
        let validation = wanted.as_deref() != Some("0") && installed;
        let mut extensions = instance_extensions.to_vec();
        if validation {
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
            extensions.push(ash::ext::validation_features::NAME.as_ptr());
        }
        let layer_names = if validation {
            vec![layer.as_ptr()]
        } else {
            vec![]
        };
        let app = vk::ApplicationInfo::default()
            .application_name(c"a vkcrystal host")
            .api_version(vk::API_VERSION_1_3);
        let messages = Box::new(AtomicU32::new(0));
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(on_message))
            .user_data(&*messages as *const AtomicU32 as *mut c_void);
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_extension_names(&extensions)
            .enabled_layer_names(&layer_names);
        if validation {
            info = info.push_next(&mut messenger_info).push_next(&mut features);
        }
        // SAFETY: every pointer in `info` outlives the call.
        let instance = call("vkCreateInstance", unsafe {
            entry.create_instance(&info, None)
        })?;
        let debug = if validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            // SAFETY: the counter outlives the messenger (destroyed in Drop first).
            let messenger = call("vkCreateDebugUtilsMessengerEXT", unsafe {
                du.create_debug_utils_messenger(&messenger_info, None)
            })?;
            Some((du, messenger))
        } else {
            None
        };

        // SAFETY: enumeration on a live instance.
        let physicals = call("vkEnumeratePhysicalDevices", unsafe {
            instance.enumerate_physical_devices()
        })?;
        let (physical, queue_family) = physicals
            .iter()
            .find_map(|&p| {
                // SAFETY: queries on a physical device of this instance.
                let (props, families) = unsafe {
                    (
                        instance.get_physical_device_properties(p),
                        instance.get_physical_device_queue_family_properties(p),
                    )
                };
                let family = families
                    .iter()
                    .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))?;
                (props.api_version >= vk::API_VERSION_1_3).then_some((p, family as u32))
            })
            .ok_or("no Vulkan 1.3 device with a graphics queue")?;
        // SAFETY: a query on a physical device of this instance.
        let supported = unsafe { instance.get_physical_device_features(physical) };
        // What vkcrystal can use of what the device offers, on top of what the host wants
        // for itself (nothing optional), and Vulkan 1.3's dynamic rendering (vkcrystal) and
        // synchronization2 (the host's own barriers).
        let enabled = vkcrystal::DeviceFeatures::enable_usable(&supported, Default::default());
        let features = vkcrystal::DeviceFeatures::from_vk(&enabled);
        let mut f13 =
            vkcrystal::requirements::vulkan13_features(vkcrystal::RenderMode::DynamicRendering)
                .synchronization2(true);
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let device_extensions = if swapchain {
            vec![ash::khr::swapchain::NAME.as_ptr()]
        } else {
            vec![]
        };
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_features(&enabled)
            .enabled_extension_names(&device_extensions)
            .push_next(&mut f13);
        // SAFETY: every pointer in `info` outlives the call; the features were queried.
        let device = call("vkCreateDevice", unsafe {
            instance.create_device(physical, &info, None)
        })?;
        // SAFETY: the queue family was requested above.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create info.
        let pool = call("vkCreateCommandPool", unsafe {
            device.create_command_pool(&pool_info, None)
        })?;
        let allocator = Allocator::new(&gpu_allocator::vulkan::AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| format!("the host's allocator: {e}"))?;
        let labels = debug
            .as_ref()
            .map(|_| ash::ext::debug_utils::Device::new(&instance, &device));
        Ok(Self {
            entry,
            instance,
            labels,
            debug,
            messages,
            physical,
            device,
            queue,
            queue_family,
            pool,
            allocator: Some(Arc::new(Mutex::new(allocator))),
            features,
            enabled_features: enabled,
        })
    }

    /// The host's objects as vkcrystal takes them.
    pub fn host_device(&self) -> vkcrystal::HostDevice<'_> {
        vkcrystal::HostDevice {
            instance: &self.instance,
            physical: self.physical,
            device: &self.device,
            features: self.features,
            debug_utils: self.debug.is_some(),
            pipeline_cache: vk::PipelineCache::null(),
        }
    }

    /// Records `f` inside a debug label region named `name` (where the debug extension is
    /// on), so a frame capture shows the host's own passes beside vkcrystal's.
    pub fn labelled<T>(&self, cmd: vk::CommandBuffer, name: &CStr, f: impl FnOnce() -> T) -> T {
        let label = vk::DebugUtilsLabelEXT::default().label_name(name);
        if let Some(du) = &self.labels {
            // SAFETY: `cmd` is recording; the name outlives the call.
            unsafe { du.cmd_begin_debug_utils_label(cmd, &label) };
        }
        let out = f();
        if let Some(du) = &self.labels {
            // SAFETY: closes the region begun above, in the same command buffer.
            unsafe { du.cmd_end_debug_utils_label(cmd) };
        }
        out
    }

    /// The host's allocator, to share with vkcrystal.
    pub fn allocator(&self) -> Arc<Mutex<Allocator>> {
        self.allocator.clone().expect("alive until Drop")
    }

    /// Validation messages so far (0 without the layer).
    pub fn messages(&self) -> u32 {
        self.messages.load(Ordering::SeqCst)
    }

    /// An error if the validation layer reported anything, or if the host's allocator still
    /// holds an allocation of vkcrystal's (call it once vkcrystal's renderer is gone).
    pub fn check_messages(&self) -> HostResult<()> {
        let left = self.vkcrystal_allocations();
        if !left.is_empty() {
            return Err(format!(
                "the host's allocator still holds vkcrystal's allocations: {left:?}"
            ));
        }
        match self.messages() {
            0 => Ok(()),
            n => Err(format!("{n} validation messages (printed above)")),
        }
    }

    /// The live allocations of vkcrystal's in the host's allocator (from the allocator's own
    /// report: vkcrystal names its allocations `vkcrystal: ...`), with their sizes.
    pub fn vkcrystal_allocations(&self) -> Vec<(String, u64)> {
        let allocator = self.allocator.as_ref().expect("alive until Drop");
        let report = allocator.lock().expect("allocator lock").generate_report();
        report
            .allocations
            .into_iter()
            .filter(|a| a.name.starts_with(vkcrystal::vk::ALLOCATION_PREFIX))
            .map(|a| (a.name, a.size))
            .collect()
    }

    /// An error naming what is left if vkcrystal's own allocator (`AllocatorChoice::Own`)
    /// still held anything when its renderer went (read `memory` after dropping it).
    pub fn check_released(memory: &vkcrystal::vk::GpuMemory) -> HostResult<()> {
        let report = memory.report();
        if report.live.is_empty() && report.left_at_teardown.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "vkcrystal's GPU memory outlived its renderer: {report}"
            ))
        }
    }

    /// Whether the validation layer is on.
    pub fn validation(&self) -> bool {
        self.debug.is_some()
    }

    /// Allocates `n` primary command buffers from the host's pool.
    pub fn command_buffers(&self, n: u32) -> HostResult<Vec<vk::CommandBuffer>> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(n);
        // SAFETY: the pool is live.
        call("vkAllocateCommandBuffers", unsafe {
            self.device.allocate_command_buffers(&info)
        })
    }

    /// Records `f` into a fresh command buffer, submits it and waits for it.
    pub fn run_once(&self, f: impl FnOnce(vk::CommandBuffer) -> HostResult<()>) -> HostResult<()> {
        let cmd = self.command_buffers(1)?[0];
        let fence = self.fence(false)?;
        let result = (|| {
            // SAFETY: a fresh command buffer of this device.
            call("vkBeginCommandBuffer", unsafe {
                self.device
                    .begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
            })?;
            f(cmd)?;
            // SAFETY: recording ends, the buffer is submitted once and waited for.
            unsafe {
                call("vkEndCommandBuffer", self.device.end_command_buffer(cmd))?;
                let cmds = [cmd];
                call(
                    "vkQueueSubmit",
                    self.device.queue_submit(
                        self.queue,
                        &[vk::SubmitInfo::default().command_buffers(&cmds)],
                        fence,
                    ),
                )?;
                call(
                    "vkWaitForFences",
                    self.device.wait_for_fences(&[fence], true, 60_000_000_000),
                )
            }
        })();
        // SAFETY: the work is done (or was never submitted).
        unsafe {
            self.device.destroy_fence(fence, None);
            self.device.free_command_buffers(self.pool, &[cmd]);
        }
        result
    }

    /// A fence, signalled or not.
    pub fn fence(&self, signaled: bool) -> HostResult<vk::Fence> {
        let flags = if signaled {
            vk::FenceCreateFlags::SIGNALED
        } else {
            vk::FenceCreateFlags::empty()
        };
        // SAFETY: a valid create info.
        call("vkCreateFence", unsafe {
            self.device
                .create_fence(&vk::FenceCreateInfo::default().flags(flags), None)
        })
    }

    /// A render pass of one subpass: a colour attachment (cleared, stored, left in
    /// TRANSFER_SRC_OPTIMAL for a copy) and a depth attachment (cleared).
    pub fn color_depth_pass(
        &self,
        color: vk::Format,
        depth: vk::Format,
    ) -> HostResult<vk::RenderPass> {
        let attachments = [
            vk::AttachmentDescription::default()
                .format(color)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL),
            vk::AttachmentDescription::default()
                .format(depth)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::UNDEFINED)
                .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
        ];
        let color_refs = [vk::AttachmentReference {
            attachment: 0,
            layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        }];
        let depth_ref = vk::AttachmentReference {
            attachment: 1,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let subpasses = [vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs)
            .depth_stencil_attachment(&depth_ref)];
        // The colour is copied after the pass: make its writes visible to the copy.
        let dependencies = [vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ)];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: every pointer in `info` outlives the call.
        unsafe { self.device.create_render_pass(&info, None) }
            .map_err(|e| format!("vkCreateRenderPass failed: {e}"))
    }

    /// Records a layout transition of a whole image.
    pub fn barrier(
        &self,
        cmd: vk::CommandBuffer,
        image: &Image,
        from: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
        to: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barrier = vk::ImageMemoryBarrier2::default()
            .image(image.raw)
            .subresource_range(range(image.aspect))
            .old_layout(from.0)
            .src_stage_mask(from.1)
            .src_access_mask(from.2)
            .new_layout(to.0)
            .dst_stage_mask(to.1)
            .dst_access_mask(to.2);
        let barriers = [barrier];
        // SAFETY: a recording command buffer; synchronization2 is enabled.
        unsafe {
            self.device.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&barriers),
            )
        };
    }

    /// Records the copy of a colour image (in TRANSFER_SRC_OPTIMAL) into `buffer`, and the
    /// barrier that makes it visible to the host.
    pub fn copy_to(&self, cmd: vk::CommandBuffer, image: &Image, buffer: &Readback) {
        let region = whole_color_image(image.extent);
        let to_host = vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ);
        let barriers = [to_host];
        self.labelled(cmd, c"host readback", || {
            // SAFETY: the image is in TRANSFER_SRC_OPTIMAL; the buffer is large enough.
            unsafe {
                self.device.cmd_copy_image_to_buffer(
                    cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.raw,
                    &[region],
                );
                self.device.cmd_pipeline_barrier2(
                    cmd,
                    &vk::DependencyInfo::default().memory_barriers(&barriers),
                );
            }
        });
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        // SAFETY: in reverse order of creation, after all work is done; the allocator (and
        // every clone of it: vkcrystal's renderer is dropped before the host) goes first.
        unsafe {
            let _ = self.device.device_wait_idle();
            drop(self.allocator.take());
            self.device.destroy_command_pool(self.pool, None);
            self.device.destroy_device(None);
            if let Some((du, messenger)) = self.debug.take() {
                du.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// A buffer-image copy of a whole colour image of `extent`, mip level 0, tightly packed.
pub fn whole_color_image(extent: vk::Extent2D) -> vk::BufferImageCopy {
    vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        })
        .image_extent(vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        })
}

/// The exit code of an example's `run`: 0, or 1 with its error on stderr.
pub fn exit_code(name: &str, result: HostResult<()>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Writes RGBA8 pixels (already sRGB-encoded) as a PNG, atomically: a temporary file in the
/// same folder renamed into place.
pub fn write_png(path: &std::path::Path, extent: vk::Extent2D, rgba: &[u8]) -> HostResult<()> {
    let image = image::RgbaImage::from_raw(extent.width, extent.height, rgba.to_vec())
        .ok_or("pixel count does not match the size")?;
    let tmp = path.with_extension("png.tmp");
    image
        .save_with_format(&tmp, image::ImageFormat::Png)
        .map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}
