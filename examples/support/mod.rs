//! What the example hosts do for themselves, with plain ash and gpu-allocator: nothing here
//! is vkcrystal's. An instance (with the validation layer where it is installed, counting
//! every message), a device with the features the crystal can use, a queue, a command pool
//! and a gpu-allocator; images, a readback buffer, the host's own floor pipeline, PNG output.
//! The tests host the crystal through the same code. Validation is on wherever the layer is
//! installed (with synchronization validation); `VKCRYSTAL_EXAMPLE_VALIDATION=1` makes a
//! missing layer an error, `=0` turns it off.
#![allow(dead_code)]

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator};
use gpu_allocator::MemoryLocation;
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
    messages: Box<AtomicU32>,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub pool: vk::CommandPool,
    /// Taken in `Drop`, before the device goes.
    allocator: Option<Arc<Mutex<Allocator>>>,
    pub features: vkcrystal::DeviceFeatures,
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
        let features = vkcrystal::DeviceFeatures {
            tessellation: supported.tessellation_shader == vk::TRUE,
            fill_mode_non_solid: supported.fill_mode_non_solid == vk::TRUE,
            pipeline_statistics: false,
        };
        let enabled = vk::PhysicalDeviceFeatures::default()
            .tessellation_shader(features.tessellation)
            .fill_mode_non_solid(features.fill_mode_non_solid);
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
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
        Ok(Self {
            entry,
            instance,
            debug,
            messages,
            physical,
            device,
            queue,
            queue_family,
            pool,
            allocator: Some(Arc::new(Mutex::new(allocator))),
            features,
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

    /// The host's allocator, to share with vkcrystal.
    pub fn allocator(&self) -> Arc<Mutex<Allocator>> {
        self.allocator.clone().expect("alive until Drop")
    }

    /// Validation messages so far (0 without the layer).
    pub fn messages(&self) -> u32 {
        self.messages.load(Ordering::SeqCst)
    }

    /// An error if the validation layer reported anything.
    pub fn check_messages(&self) -> HostResult<()> {
        match self.messages() {
            0 => Ok(()),
            n => Err(format!("{n} validation messages (printed above)")),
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

    /// A 2D image with memory from the host's allocator, and its view.
    pub fn image(
        &self,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        samples: vk::SampleCountFlags,
    ) -> HostResult<Image> {
        let aspect = aspect_of(format);
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: a valid create info.
        let raw = call("vkCreateImage", unsafe {
            self.device.create_image(&info, None)
        })?;
        // SAFETY: `raw` is a live image of this device.
        let requirements = unsafe { self.device.get_image_memory_requirements(raw) };
        let allocation = self.allocate("host image", requirements, MemoryLocation::GpuOnly)?;
        // SAFETY: the allocation fits the image's requirements.
        call("vkBindImageMemory", unsafe {
            self.device
                .bind_image_memory(raw, allocation.memory(), allocation.offset())
        })?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(range(aspect));
        // SAFETY: a view of the whole image.
        let view = call("vkCreateImageView", unsafe {
            self.device.create_image_view(&view_info, None)
        })?;
        Ok(Image {
            raw,
            view,
            aspect,
            extent,
            allocation: Some(allocation),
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

    /// A host-visible buffer of `size` bytes to copy images into.
    pub fn readback(&self, size: u64) -> HostResult<Readback> {
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(vk::BufferUsageFlags::TRANSFER_DST);
        // SAFETY: a valid create info.
        let raw = call("vkCreateBuffer", unsafe {
            self.device.create_buffer(&info, None)
        })?;
        // SAFETY: `raw` is a live buffer of this device.
        let requirements = unsafe { self.device.get_buffer_memory_requirements(raw) };
        let allocation = self.allocate("host readback", requirements, MemoryLocation::GpuToCpu)?;
        // SAFETY: the allocation fits the buffer's requirements.
        call("vkBindBufferMemory", unsafe {
            self.device
                .bind_buffer_memory(raw, allocation.memory(), allocation.offset())
        })?;
        Ok(Readback {
            raw,
            size,
            allocation: Some(allocation),
        })
    }

    fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
    ) -> HostResult<Allocation> {
        self.allocator()
            .lock()
            .unwrap()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear: location != MemoryLocation::GpuOnly,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| format!("{name}: {e}"))
    }

    /// Destroys an image and frees its memory (after the work using it is done).
    pub fn destroy_image(&self, mut image: Image) {
        // SAFETY: the caller waited for the work using the image.
        unsafe {
            self.device.destroy_image_view(image.view, None);
            self.device.destroy_image(image.raw, None);
        }
        if let Some(a) = image.allocation.take() {
            let _ = self.allocator().lock().unwrap().free(a);
        }
    }

    /// Destroys a readback buffer and frees its memory.
    pub fn destroy_readback(&self, mut buffer: Readback) {
        // SAFETY: the caller waited for the work using the buffer.
        unsafe { self.device.destroy_buffer(buffer.raw, None) };
        if let Some(a) = buffer.allocation.take() {
            let _ = self.allocator().lock().unwrap().free(a);
        }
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
        let region = vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            })
            .image_extent(vk::Extent3D {
                width: image.extent.width,
                height: image.extent.height,
                depth: 1,
            });
        let to_host = vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ);
        let barriers = [to_host];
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

/// An image, its view and its memory.
pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub aspect: vk::ImageAspectFlags,
    pub extent: vk::Extent2D,
    allocation: Option<Allocation>,
}

/// A host-visible buffer.
pub struct Readback {
    pub raw: vk::Buffer,
    pub size: u64,
    allocation: Option<Allocation>,
}

impl Readback {
    /// The bytes the GPU copied (after the host waited for the copy).
    pub fn bytes(&self) -> &[u8] {
        let slice = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .expect("host visible");
        &slice[..self.size as usize]
    }
}

fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::X8_D24_UNORM_PACK32 => {
            vk::ImageAspectFlags::DEPTH
        }
        vk::Format::D16_UNORM_S8_UINT
        | vk::Format::D24_UNORM_S8_UINT
        | vk::Format::D32_SFLOAT_S8_UINT => {
            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
        }
        _ => vk::ImageAspectFlags::COLOR,
    }
}

fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// The host's floor: its own pipeline, drawn into the same colour and depth attachments as
/// the crystal, before it.
pub struct Floor {
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
}

/// The floor's push constants (floor.vert).
#[repr(C)]
#[derive(Clone, Copy)]
struct FloorPush {
    view_proj: [[f32; 4]; 4],
    height: f32,
    half_size: f32,
}

const FLOOR_VERT: &[u8] = include_bytes!("../shaders/floor.vert.spv");
const FLOOR_FRAG: &[u8] = include_bytes!("../shaders/floor.frag.spv");

impl Floor {
    /// The floor's pipeline for `options`' attachments (dynamic rendering or the render pass),
    /// encoding sRGB itself on a UNORM target.
    pub fn new(host: &Host, options: &vkcrystal::RendererOptions) -> HostResult<Self> {
        let d = &host.device;
        let module = |code: &[u8]| -> HostResult<vk::ShaderModule> {
            let words = ash::util::read_spv(&mut std::io::Cursor::new(code))
                .map_err(|e| format!("floor SPIR-V: {e}"))?;
            // SAFETY: valid SPIR-V (compiled by build.rs, checked by tests/spirv.rs).
            call("vkCreateShaderModule", unsafe {
                d.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)
            })
        };
        let (vert, frag) = (module(FLOOR_VERT)?, module(FLOOR_FRAG)?);
        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX,
            offset: 0,
            size: std::mem::size_of::<FloorPush>() as u32,
        }];
        // SAFETY: a valid create info.
        let layout = call("vkCreatePipelineLayout", unsafe {
            d.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default().push_constant_ranges(&ranges),
                None,
            )
        })?;
        let encode = u32::from(options.output_encoding() == vkcrystal::OutputEncoding::Srgb);
        let entries = [vk::SpecializationMapEntry {
            constant_id: 0,
            offset: 0,
            size: 4,
        }];
        let data = encode.to_ne_bytes();
        let spec = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(&data);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vert)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(frag)
                .name(c"main")
                .specialization_info(&spec),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
        let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(options.format.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(options.depth_compare);
        let attachments = [vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
        let states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&states);
        let colors = [options.format.color];
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&colors)
            .depth_attachment_format(options.format.depth)
            .stencil_attachment_format(options.format.stencil);
        let mut info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(layout);
        info = match options.mode {
            vkcrystal::RenderMode::DynamicRendering => info.push_next(&mut rendering),
            vkcrystal::RenderMode::RenderPass {
                render_pass,
                subpass,
            } => info.render_pass(render_pass).subpass(subpass),
        };
        // SAFETY: every pointer in `info` outlives the call.
        let pipeline = unsafe {
            d.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
                .map_err(|(_, e)| format!("vkCreateGraphicsPipelines (floor) failed: {e}"))?[0]
        };
        // SAFETY: the modules are no longer needed.
        unsafe {
            d.destroy_shader_module(vert, None);
            d.destroy_shader_module(frag, None);
        }
        Ok(Self { layout, pipeline })
    }

    /// Records the floor at `height` under a camera, filling `area`.
    pub fn draw(
        &self,
        host: &Host,
        cmd: vk::CommandBuffer,
        area: vk::Rect2D,
        view_proj: glam::Mat4,
        height: f32,
    ) {
        let push = FloorPush {
            view_proj: view_proj.to_cols_array_2d(),
            height,
            half_size: 4.0,
        };
        // SAFETY: FloorPush is plain old data of the push range's size.
        let bytes = unsafe {
            std::slice::from_raw_parts(
                &push as *const FloorPush as *const u8,
                std::mem::size_of::<FloorPush>(),
            )
        };
        let viewport = vk::Viewport {
            x: area.offset.x as f32,
            y: area.offset.y as f32,
            width: area.extent.width as f32,
            height: area.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: inside the host's rendering scope, with attachments matching the pipeline.
        unsafe {
            let d = &host.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[area]);
            d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::VERTEX, 0, bytes);
            d.cmd_draw(cmd, 6, 1, 0, 0);
        }
    }

    /// Destroys the pipeline (after the work using it is done).
    pub fn destroy(self, host: &Host) {
        // SAFETY: the caller waited for the work using the pipeline.
        unsafe {
            host.device.destroy_pipeline(self.pipeline, None);
            host.device.destroy_pipeline_layout(self.layout, None);
        }
    }
}

/// The host's camera: looking at the crystal from `eye`, Vulkan clip space (y down), depth
/// 0..1 or reversed. Returns (view, projection).
pub fn camera(
    eye: glam::Vec3,
    target: glam::Vec3,
    aspect: f32,
    reverse_z: bool,
) -> (glam::Mat4, glam::Mat4) {
    let view = glam::Mat4::look_at_rh(eye, target, glam::Vec3::Y);
    let (near, far) = (0.5, 50.0);
    let mut projection = if reverse_z {
        glam::Mat4::perspective_rh(40f32.to_radians(), aspect, far, near)
    } else {
        glam::Mat4::perspective_rh(40f32.to_radians(), aspect, near, far)
    };
    projection.y_axis.y = -projection.y_axis.y;
    (view, projection)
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
