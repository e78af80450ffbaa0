//! The embedding: a renderer on the host's instance, physical device and device (called
//! through the host's `vkGetInstanceProcAddr`), drawing into the host's command buffer inside
//! its dynamic rendering scope or render pass subpass. As the Rust crate's
//! `CrystalRenderer::new` / `prepare` / `cmd_draw`.

use crate::{guard, invalid, read_options, Failure, OptionStruct, VkcProperties, VkcResult};
use vkcrystal::ash::vk;
use vkcrystal::glam::Mat4;
use vkcrystal::{Camera, CrystalRenderer, Frame, Transform};

/// Vulkan's `PFN_vkGetInstanceProcAddr` (nullable, as in C; the header uses Vulkan's own
/// typedef).
#[allow(non_camel_case_types)]
pub type PFN_vkGetInstanceProcAddr = Option<vk::PFN_vkGetInstanceProcAddr>;

/// What `vkc_renderer_create` makes a renderer for. Fill with
/// `vkc_renderer_create_info_default`, then set the handles and formats.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkcRendererCreateInfo {
    /// sizeof(VkcRendererCreateInfo) as the caller was compiled.
    pub struct_size: u32,
    /// The host's instance (apiVersion 1.3 or later).
    pub instance: vk::Instance,
    /// The physical device of `device`.
    pub physical_device: vk::PhysicalDevice,
    /// The host's device (Vulkan 1.3; `dynamicRendering` enabled unless a render pass is
    /// given).
    pub device: vk::Device,
    /// The host's loader entry point: every Vulkan function vkcrystal calls comes from it.
    pub get_instance_proc_addr: PFN_vkGetInstanceProcAddr,
    /// The features the device was created with (`VkDeviceCreateInfo::pEnabledFeatures`, or
    /// the `features` of its `VkPhysicalDeviceFeatures2`); NULL: none of the optional ones
    /// (the mesh path, no wireframe).
    pub enabled_features: *const vk::PhysicalDeviceFeatures,
    /// VK_TRUE if `VK_EXT_debug_utils` is enabled on the instance: vkcrystal then names its
    /// objects and labels what it records.
    pub debug_utils: vk::Bool32,
    /// A pipeline cache of the host's (VK_NULL_HANDLE: none).
    pub pipeline_cache: vk::PipelineCache,
    /// VK_NULL_HANDLE: dynamic rendering; else the render pass whose `subpass` the crystal is
    /// drawn in (it must be live during `vkc_renderer_create` and each `vkc_renderer_prepare`).
    pub render_pass: vk::RenderPass,
    /// The subpass of `render_pass`.
    pub subpass: u32,
    /// The colour attachment's format (`_SRGB`, UNORM or float).
    pub color_format: vk::Format,
    /// The depth attachment's format (VK_FORMAT_UNDEFINED: none).
    pub depth_format: vk::Format,
    /// The stencil attachment's format (VK_FORMAT_UNDEFINED: none; the depth format again for
    /// a combined one). The crystal neither tests nor writes stencil.
    pub stencil_format: vk::Format,
    /// Samples of the attachments.
    pub samples: vk::SampleCountFlags,
    /// The depth test: VK_COMPARE_OP_LESS_OR_EQUAL for depth cleared to 1,
    /// VK_COMPARE_OP_GREATER_OR_EQUAL for reverse-Z (cleared to 0).
    pub depth_compare: vk::CompareOp,
    /// VK_TRUE: the crystal writes depth.
    pub depth_write: vk::Bool32,
    /// 0: the default quality; 1: the reference (the original's approach, slower).
    pub quality: u32,
    /// The host's allocator, which every buffer and image of the renderer takes its memory
    /// from (copied at creation); NULL: a gpu-allocator of vkcrystal's own on the device
    /// (header 0.2).
    pub allocator: *const VkcAllocatorCallbacks,
}

/// One block of a host's memory, as `VkcAllocatorCallbacks::allocate` fills it.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkcMemoryBlock {
    /// The memory object.
    pub memory: vk::DeviceMemory,
    /// Where the object's memory starts in it: a multiple of the requirements' alignment.
    pub offset: vk::DeviceSize,
    /// Its size: at least the requirements' size.
    pub size: vk::DeviceSize,
    /// Host-visible blocks: the mapped first byte (host-coherent); others NULL.
    pub mapped: *mut std::ffi::c_void,
    /// The host's own handle for the block (a VmaAllocation, an index, ...), given back to
    /// `free`.
    pub handle: u64,
}

/// A host's memory allocator as a table of functions (which a host can back with VMA:
/// vmaAllocateMemory with the requirements, vmaGetAllocationInfo for the block). They may be
/// called from any thread that calls vkcrystal with the renderer, and must not call vkcrystal.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkcAllocatorCallbacks {
    /// sizeof(VkcAllocatorCallbacks) as the caller was compiled.
    pub struct_size: u32,
    /// Given back to both functions.
    pub user: *mut std::ffi::c_void,
    /// Memory for one buffer or image with `requirements`: host-visible, host-coherent and
    /// mapped where `host_visible` is VK_TRUE, else device-local; `linear` VK_FALSE for an
    /// optimally tiled image. Fills `*block` and returns VK_SUCCESS, or a VkResult error.
    pub allocate: Option<
        unsafe extern "C" fn(
            user: *mut std::ffi::c_void,
            requirements: *const vk::MemoryRequirements,
            host_visible: vk::Bool32,
            linear: vk::Bool32,
            block: *mut VkcMemoryBlock,
        ) -> vk::Result,
    >,
    /// Frees a block `allocate` gave, once, when its object is gone.
    pub free:
        Option<unsafe extern "C" fn(user: *mut std::ffi::c_void, block: *const VkcMemoryBlock)>,
}

impl Default for VkcAllocatorCallbacks {
    fn default() -> Self {
        Self {
            struct_size: std::mem::size_of::<Self>() as u32,
            user: std::ptr::null_mut(),
            allocate: None,
            free: None,
        }
    }
}

impl OptionStruct for VkcAllocatorCallbacks {
    const NAME: &'static str = "VkcAllocatorCallbacks";
    const DEFAULTS: &'static str = "sizeof(VkcAllocatorCallbacks)";
    const SIZES: &'static [usize] = &[std::mem::size_of::<VkcAllocatorCallbacks>()];
}

impl From<vkcrystal::vk::HostBlock> for VkcMemoryBlock {
    fn from(b: vkcrystal::vk::HostBlock) -> Self {
        Self {
            memory: b.memory,
            offset: b.offset,
            size: b.size,
            mapped: b.mapped.cast(),
            handle: b.handle,
        }
    }
}

/// A host's callback table as vkcrystal's memory source.
struct CallbackMemory {
    callbacks: VkcAllocatorCallbacks,
}

// SAFETY: the host promises that its functions may be called from any thread with its user
// pointer (VkcAllocatorCallbacks' contract); the table itself is plain data.
unsafe impl Send for CallbackMemory {}
// SAFETY: as above.
unsafe impl Sync for CallbackMemory {}

impl vkcrystal::vk::HostMemory for CallbackMemory {
    fn allocate(
        &self,
        _name: &str,
        requirements: &vk::MemoryRequirements,
        host_visible: bool,
        linear: bool,
    ) -> Result<vkcrystal::vk::HostBlock, String> {
        let allocate = self.callbacks.allocate.expect("checked at creation");
        let mut block = VkcMemoryBlock::from(vkcrystal::vk::HostBlock {
            memory: vk::DeviceMemory::null(),
            offset: 0,
            size: 0,
            mapped: std::ptr::null_mut(),
            handle: 0,
        });
        // SAFETY: the host's function with its user pointer, a valid requirements struct and a
        // writable block (the table's contract).
        let result = unsafe {
            allocate(
                self.callbacks.user,
                requirements,
                host_visible.into(),
                linear.into(),
                &mut block,
            )
        };
        if result != vk::Result::SUCCESS {
            return Err(format!(
                "VkcAllocatorCallbacks::allocate returned {result:?}"
            ));
        }
        Ok(vkcrystal::vk::HostBlock {
            memory: block.memory,
            offset: block.offset,
            size: block.size,
            mapped: block.mapped.cast(),
            handle: block.handle,
        })
    }

    fn free(&self, block: &vkcrystal::vk::HostBlock) {
        let free = self.callbacks.free.expect("checked at creation");
        let block = VkcMemoryBlock::from(*block);
        // SAFETY: the host's function with its user pointer and a block it gave.
        unsafe { free(self.callbacks.user, &block) };
    }
}

impl Default for VkcRendererCreateInfo {
    fn default() -> Self {
        Self {
            struct_size: std::mem::size_of::<Self>() as u32,
            instance: vk::Instance::null(),
            physical_device: vk::PhysicalDevice::null(),
            device: vk::Device::null(),
            get_instance_proc_addr: None,
            enabled_features: std::ptr::null(),
            debug_utils: vk::FALSE,
            pipeline_cache: vk::PipelineCache::null(),
            render_pass: vk::RenderPass::null(),
            subpass: 0,
            color_format: vk::Format::R8G8B8A8_SRGB,
            depth_format: vk::Format::UNDEFINED,
            stencil_format: vk::Format::UNDEFINED,
            samples: vk::SampleCountFlags::TYPE_1,
            depth_compare: vk::CompareOp::LESS_OR_EQUAL,
            depth_write: vk::TRUE,
            quality: 0,
            allocator: std::ptr::null(),
        }
    }
}

impl OptionStruct for VkcRendererCreateInfo {
    const NAME: &'static str = "VkcRendererCreateInfo";
    const DEFAULTS: &'static str = "vkc_renderer_create_info_default";
    // Header 0.1's (up to `quality`), then 0.2's (`allocator` added).
    const SIZES: &'static [usize] = &[
        std::mem::offset_of!(VkcRendererCreateInfo, allocator),
        std::mem::size_of::<VkcRendererCreateInfo>(),
    ];
}

impl OptionStruct for VkcFrame {
    const NAME: &'static str = "VkcFrame";
    const DEFAULTS: &'static str = "vkc_frame_default";
    // Header 0.1's (up to `background`), then 0.2's (`geometry` and `view_mode` added).
    const SIZES: &'static [usize] = &[
        std::mem::offset_of!(VkcFrame, geometry),
        std::mem::size_of::<VkcFrame>(),
    ];
}

/// A crystal renderer on the host's device, opaque.
pub struct VkcRenderer {
    renderer: CrystalRenderer,
    // Dropped after the renderer, which calls through them.
    _device: vkcrystal::ash::Device,
    _instance: vkcrystal::ash::Instance,
}

/// Fills `info` with the defaults (dynamic rendering into R8G8B8A8_SRGB, one sample, no depth,
/// LESS_OR_EQUAL with writes, the default quality) and its struct_size.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (info is NULL).
///
/// # Safety
/// `info` is NULL or points to a writable VkcRendererCreateInfo.
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_create_info_default(
    info: *mut VkcRendererCreateInfo,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or writable (contract above).
        let info = unsafe { info.as_mut() }
            .ok_or_else(|| invalid("vkc_renderer_create_info_default: info is NULL"))?;
        *info = VkcRendererCreateInfo::default();
        Ok(())
    })
}

/// Makes a renderer on the host's device: pipeline layouts, shader modules and a small vertex
/// buffer (its own gpu-allocator on the device); the crystal's pipelines follow in
/// `vkc_renderer_prepare`. Nothing of the host's is destroyed, submitted to or waited on.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, info->struct_size,
/// a field of the wrong kind or out of its range), VKC_ERROR_UNSUPPORTED (a format
/// without the features needed, a sample count the device does not take, a
/// device below Vulkan 1.3), VKC_ERROR_VULKAN, VKC_ERROR_DEVICE_LOST, VKC_ERROR_INTERNAL.
///
/// # Safety
/// `info` points to a VkcRendererCreateInfo of at least `info->struct_size` bytes whose
/// handles are live and related as its fields say (a device of the physical device, of the
/// instance, made with Vulkan 1.3), `get_instance_proc_addr` is the loader's for that instance,
/// and they outlive the renderer; `info->allocator` is NULL or a VkcAllocatorCallbacks of its
/// struct_size whose functions keep its contract until the renderer is destroyed; `out` points
/// to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_create(
    info: *const VkcRendererCreateInfo,
    out: *mut *mut VkcRenderer,
) -> VkcResult {
    guard(|| {
        if out.is_null() {
            return Err(invalid("vkc_renderer_create: out is NULL"));
        }
        // SAFETY: checked not null; writable by the contract. NULL until the renderer exists.
        unsafe { *out = std::ptr::null_mut() };
        // SAFETY: the contract above.
        let info = unsafe { read_options(info, "vkc_renderer_create", "info") }?;
        check_values(&info)?;
        let host_allocator = if info.allocator.is_null() {
            None
        } else {
            // SAFETY: not NULL; a VkcAllocatorCallbacks of its struct_size (the contract).
            let callbacks =
                unsafe { read_options(info.allocator, "vkc_renderer_create", "info->allocator") }?;
            if callbacks.allocate.is_none() || callbacks.free.is_none() {
                return Err(invalid(
                    "vkc_renderer_create: info->allocator->allocate and ->free must both be set",
                ));
            }
            Some(callbacks)
        };
        if info.instance == vk::Instance::null()
            || info.physical_device == vk::PhysicalDevice::null()
            || info.device == vk::Device::null()
        {
            return Err(invalid(
                "vkc_renderer_create: instance, physical_device and device must all be set",
            ));
        }
        let Some(get_instance_proc_addr) = info.get_instance_proc_addr else {
            return Err(invalid(
                "vkc_renderer_create: get_instance_proc_addr is NULL (pass the loader's \
                 vkGetInstanceProcAddr)",
            ));
        };
        let quality = match info.quality {
            0 => vkcrystal::Quality::Default,
            _ => vkcrystal::Quality::Reference,
        };
        let features = if info.enabled_features.is_null() {
            vkcrystal::vk::DeviceFeatures::default()
        } else {
            // SAFETY: not null; points to the host's feature struct (contract above).
            vkcrystal::vk::DeviceFeatures::from_vk(unsafe { &*info.enabled_features })
        };
        let static_fn = vkcrystal::ash::StaticFn {
            get_instance_proc_addr,
        };
        // SAFETY: the instance is live and the entry point is its loader's (contract above).
        let instance = unsafe { vkcrystal::ash::Instance::load(&static_fn, info.instance) };
        check_device_support(&instance, &info)?;
        // SAFETY: the device is a live device of that instance (contract above).
        let device = unsafe { vkcrystal::ash::Device::load(instance.fp_v1_0(), info.device) };
        let mode = if info.render_pass == vk::RenderPass::null() {
            vkcrystal::RenderMode::DynamicRendering
        } else {
            vkcrystal::RenderMode::RenderPass {
                render_pass: info.render_pass,
                subpass: info.subpass,
            }
        };
        let options = vkcrystal::RendererOptions {
            mode,
            format: vkcrystal::TargetFormat {
                color: info.color_format,
                depth: info.depth_format,
                stencil: info.stencil_format,
                samples: info.samples,
            },
            encoding: None,
            depth_compare: info.depth_compare,
            depth_write: info.depth_write == vk::TRUE,
            quality,
        };
        let host = vkcrystal::HostDevice {
            instance: &instance,
            physical: info.physical_device,
            device: &device,
            features,
            debug_utils: info.debug_utils == vk::TRUE,
            pipeline_cache: info.pipeline_cache,
        };
        let allocator = match host_allocator {
            Some(callbacks) => {
                vkcrystal::AllocatorChoice::Host(std::sync::Arc::new(CallbackMemory { callbacks }))
            }
            None => vkcrystal::AllocatorChoice::Own,
        };
        // SAFETY: the host's objects are live, related and outlive the renderer (contract
        // above); the memory comes from the host's table or from vkcrystal's own allocator.
        let renderer = unsafe { CrystalRenderer::new(&host, allocator, &options) }?;
        let boxed = Box::into_raw(Box::new(VkcRenderer {
            renderer,
            _device: device,
            _instance: instance,
        }));
        // SAFETY: checked not null; writable by the contract.
        unsafe { *out = boxed };
        Ok(())
    })
}

/// A format as the header spells it: `VK_FORMAT_D32_SFLOAT (126)`.
fn format_name(format: vk::Format) -> String {
    let name = format!("{format:?}");
    match name.parse::<i64>() {
        Ok(_) => format!("{} (no VkFormat)", format.as_raw()),
        Err(_) => format!("VK_FORMAT_{name} ({})", format.as_raw()),
    }
}

/// Whether `format` holds depth or stencil (the formats Vulkan defines with either).
fn is_depth_stencil(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D16_UNORM
            | vk::Format::X8_D24_UNORM_PACK32
            | vk::Format::D32_SFLOAT
            | vk::Format::S8_UINT
            | vk::Format::D16_UNORM_S8_UINT
            | vk::Format::D24_UNORM_S8_UINT
            | vk::Format::D32_SFLOAT_S8_UINT
    )
}

/// The values of `info` that are wrong whatever the device (VKC_ERROR_INVALID_ARGUMENT, the
/// field and the value named), checked before any Vulkan call.
fn check_values(info: &VkcRendererCreateInfo) -> Result<(), Failure> {
    let bad = |what: String| Err(invalid(format!("vkc_renderer_create: info->{what}")));
    if info.color_format == vk::Format::UNDEFINED || is_depth_stencil(info.color_format) {
        return bad(format!(
            "color_format is {}: give the colour attachment's format",
            format_name(info.color_format)
        ));
    }
    let depth = info.depth_format;
    if depth != vk::Format::UNDEFINED && (!is_depth_stencil(depth) || depth == vk::Format::S8_UINT)
    {
        return bad(format!(
            "depth_format is {}: a depth format (VK_FORMAT_D16_UNORM, _X8_D24_UNORM_PACK32, \
             _D32_SFLOAT or one with stencil) or VK_FORMAT_UNDEFINED",
            format_name(depth)
        ));
    }
    let stencil = info.stencil_format;
    let combined = matches!(
        depth,
        vk::Format::D16_UNORM_S8_UINT
            | vk::Format::D24_UNORM_S8_UINT
            | vk::Format::D32_SFLOAT_S8_UINT
    );
    let stencil_ok = stencil == vk::Format::UNDEFINED
        || (stencil == vk::Format::S8_UINT && !combined && depth == vk::Format::UNDEFINED)
        || (combined && stencil == depth);
    if !stencil_ok {
        return bad(format!(
            "stencil_format is {} with depth_format {}: VK_FORMAT_UNDEFINED, VK_FORMAT_S8_UINT \
             without a depth format, or the depth format again where it holds stencil",
            format_name(stencil),
            format_name(depth)
        ));
    }
    let samples = info.samples.as_raw();
    if samples.count_ones() != 1 || samples > vk::SampleCountFlags::TYPE_64.as_raw() {
        return bad(format!(
            "samples is {samples}: one VkSampleCountFlagBits (VK_SAMPLE_COUNT_1_BIT to \
             VK_SAMPLE_COUNT_64_BIT)"
        ));
    }
    let compare = info.depth_compare.as_raw();
    if !(0..=7).contains(&compare) {
        return bad(format!(
            "depth_compare is {compare}: a VkCompareOp (VK_COMPARE_OP_NEVER, 0, to \
             VK_COMPARE_OP_ALWAYS, 7)"
        ));
    }
    for (name, value) in [
        ("debug_utils", info.debug_utils),
        ("depth_write", info.depth_write),
    ] {
        if value > 1 {
            return bad(format!("{name} is {value}: VK_TRUE or VK_FALSE"));
        }
    }
    if info.quality > 1 {
        return bad(format!(
            "quality is {}: 0 (the default quality) or 1 (the reference)",
            info.quality
        ));
    }
    if info.render_pass == vk::RenderPass::null() && info.subpass != 0 {
        return bad(format!(
            "subpass is {} without a render_pass: 0 with dynamic rendering",
            info.subpass
        ));
    }
    Ok(())
}

/// What `info` asks that this device cannot do (VKC_ERROR_UNSUPPORTED, naming the device):
/// formats without the features the crystal needs, a sample count the device's framebuffers
/// do not take. Queries only; nothing is made.
fn check_device_support(
    instance: &vkcrystal::ash::Instance,
    info: &VkcRendererCreateInfo,
) -> Result<(), Failure> {
    // SAFETY: a live physical device of the instance (vkc_renderer_create's contract).
    let properties = unsafe { instance.get_physical_device_properties(info.physical_device) };
    let device = properties
        .device_name_as_c_str()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let unsupported = |what: String| {
        Err(Failure(
            VkcResult::VKC_ERROR_UNSUPPORTED,
            format!("vkc_renderer_create: {device} {what}"),
        ))
    };
    let features = |format| {
        // SAFETY: as above.
        unsafe { instance.get_physical_device_format_properties(info.physical_device, format) }
            .optimal_tiling_features
    };
    let colour =
        vk::FormatFeatureFlags::COLOR_ATTACHMENT | vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND;
    if !features(info.color_format).contains(colour) {
        return unsupported(format!(
            "cannot blend into {} (info->color_format): the crystal is drawn with blending",
            format_name(info.color_format)
        ));
    }
    if info.depth_format != vk::Format::UNDEFINED
        && !features(info.depth_format).contains(vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT)
    {
        return unsupported(format!(
            "cannot use {} (info->depth_format) as a depth attachment",
            format_name(info.depth_format)
        ));
    }
    let limits = properties.limits;
    let mut counts = limits.framebuffer_color_sample_counts;
    if info.depth_format != vk::Format::UNDEFINED {
        counts &= limits.framebuffer_depth_sample_counts;
    }
    if !counts.contains(info.samples) {
        return unsupported(format!(
            "takes {} samples (info->samples is {})",
            sample_counts(counts),
            info.samples.as_raw()
        ));
    }
    Ok(())
}

/// Sample counts as `1, 4`.
fn sample_counts(counts: vk::SampleCountFlags) -> String {
    (0..7)
        .map(|bit| 1u32 << bit)
        .filter(|n| counts.as_raw() & n != 0)
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Destroys the renderer's objects (NULL is allowed). Nothing it recorded may still be
/// pending on the GPU: wait for the host's work first.
///
/// # Safety
/// `renderer` is NULL or from `vkc_renderer_create`, not yet destroyed, and no command buffer
/// it recorded into is pending execution.
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_destroy(renderer: *mut VkcRenderer) {
    if !renderer.is_null() {
        // SAFETY: made by Box::into_raw in vkc_renderer_create, not freed yet (contract).
        let renderer = unsafe { Box::from_raw(renderer) };
        // Nothing to report from a destroy call; a panic still never crosses into C.
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(renderer)));
    }
}

/// The camera of a `VkcFrame`.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub enum VkcCamera {
    /// The orbit camera of the properties (camera_distance, camera_yaw, camera_pitch, fov);
    /// the aspect ratio is the area's.
    VKC_CAMERA_ORBIT = 0,
    /// The host's `view`, `projection` and `model` matrices.
    VKC_CAMERA_HOST = 1,
}

/// One frame: what `vkc_renderer_prepare` and `vkc_cmd_draw` take. Fill with
/// `vkc_frame_default`, then set the properties and the area.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct VkcFrame {
    /// sizeof(VkcFrame) as the caller was compiled.
    pub struct_size: u32,
    /// The crystal's properties.
    pub properties: *const VkcProperties,
    /// Where in the attachments to draw (viewport and scissor), in pixels.
    pub area: vk::Rect2D,
    /// VKC_CAMERA_ORBIT or VKC_CAMERA_HOST (as uint32_t).
    pub camera: u32,
    /// World to view, column-major (with VKC_CAMERA_HOST).
    pub view: [f32; 16],
    /// View to Vulkan clip space (y down the image, depth 0..1, or 1..0 for reverse-Z),
    /// column-major (with VKC_CAMERA_HOST).
    pub projection: [f32; 16],
    /// Object to world, column-major: a rotation, a uniform scale (the radius of the
    /// undisplaced sphere) and a translation (with VKC_CAMERA_HOST).
    pub model: [f32; 16],
    /// VK_TRUE: the sky gradient first, over the whole area; VK_FALSE: what the host drew
    /// stays behind the crystal.
    pub background: vk::Bool32,
    /// A VkcGeometry (as uint32_t): which geometry path draws the crystal (header 0.2).
    pub geometry: u32,
    /// A VkcView (as uint32_t): what is shown (header 0.2).
    pub view_mode: u32,
}

/// The geometry path of a `VkcFrame`.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub enum VkcGeometry {
    /// Tessellated where the renderer's device has `tessellationShader` enabled, else the mesh.
    VKC_GEOMETRY_DEVICE_BEST = 0,
    /// Hardware tessellation (needs `tessellationShader`).
    VKC_GEOMETRY_TESSELLATED = 1,
    /// A subdivided icosphere displaced in the vertex shader.
    VKC_GEOMETRY_MESH = 2,
}

/// What a `VkcFrame` shows.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
pub enum VkcView {
    /// The lit crystal.
    VKC_VIEW_SHADED = 0,
    /// The report's Figure 2a: the noise on the undisplaced sphere.
    VKC_VIEW_NOISE = 1,
    /// The facet normals as colours.
    VKC_VIEW_NORMALS = 2,
    /// The triangles as lines (needs `fillModeNonSolid`).
    VKC_VIEW_WIREFRAME = 3,
}

impl Default for VkcFrame {
    fn default() -> Self {
        let identity = Mat4::IDENTITY.to_cols_array();
        Self {
            struct_size: std::mem::size_of::<Self>() as u32,
            properties: std::ptr::null(),
            area: vk::Rect2D::default(),
            camera: VkcCamera::VKC_CAMERA_ORBIT as u32,
            view: identity,
            projection: identity,
            model: identity,
            background: vk::TRUE,
            geometry: VkcGeometry::VKC_GEOMETRY_DEVICE_BEST as u32,
            view_mode: VkcView::VKC_VIEW_SHADED as u32,
        }
    }
}

/// Fills `frame` with the defaults (no properties, an empty area, the orbit camera, identity
/// matrices, the sky behind) and its struct_size.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (frame is NULL).
///
/// # Safety
/// `frame` is NULL or points to a writable VkcFrame.
#[no_mangle]
pub unsafe extern "C" fn vkc_frame_default(frame: *mut VkcFrame) -> VkcResult {
    guard(|| {
        // SAFETY: null or writable (contract above).
        let frame =
            unsafe { frame.as_mut() }.ok_or_else(|| invalid("vkc_frame_default: frame is NULL"))?;
        *frame = VkcFrame::default();
        Ok(())
    })
}

/// The Rust frame of a C one, checked.
///
/// # Safety
/// `frame` is NULL or points to a VkcFrame of at least its struct_size bytes whose
/// `properties` is NULL or live for `'a`.
unsafe fn frame_of<'a>(frame: *const VkcFrame, function: &str) -> Result<Frame<'a>, Failure> {
    // SAFETY: the contract above.
    let f = unsafe { read_options(frame, function, "frame") }?;
    // SAFETY: null or live for 'a (contract above).
    let properties = unsafe { f.properties.as_ref() }
        .ok_or_else(|| invalid(format!("{function}: frame->properties is NULL")))?;
    let camera = match f.camera {
        0 => Camera::Orbit,
        1 => {
            let model = Mat4::from_cols_array(&f.model);
            let (scale, rotation, translation) = model.to_scale_rotation_translation();
            let uniform = (scale.x - scale.y).abs() <= 1e-4 * scale.x.abs()
                && (scale.x - scale.z).abs() <= 1e-4 * scale.x.abs();
            if !(uniform && scale.x > 0.0 && model.is_finite()) {
                return Err(Failure(
                    VkcResult::VKC_ERROR_BAD_INPUT,
                    format!(
                        "{function}: frame->model must be a rotation, a positive uniform scale \
                         and a translation (its scale is {scale})"
                    ),
                ));
            }
            Camera::Host {
                view: Mat4::from_cols_array(&f.view),
                projection: Mat4::from_cols_array(&f.projection),
                model: Transform {
                    translation,
                    rotation,
                    scale: scale.x,
                },
            }
        }
        c => {
            return Err(Failure(
                VkcResult::VKC_ERROR_BAD_INPUT,
                format!(
                    "{function}: frame->camera {c}: VKC_CAMERA_ORBIT (0) or VKC_CAMERA_HOST (1)"
                ),
            ))
        }
    };
    let geometry = match f.geometry {
        0 => None,
        1 => Some(vkcrystal::Geometry::Tessellated),
        2 => Some(vkcrystal::Geometry::Mesh),
        g => {
            return Err(invalid(format!(
                "{function}: frame->geometry is {g}: VKC_GEOMETRY_DEVICE_BEST (0), \
                 _TESSELLATED (1) or _MESH (2)"
            )))
        }
    };
    let view = match f.view_mode {
        0 => vkcrystal::View::Shaded,
        1 => vkcrystal::View::Noise,
        2 => vkcrystal::View::Normals,
        3 => vkcrystal::View::Wireframe,
        v => {
            return Err(invalid(format!(
                "{function}: frame->view_mode is {v}: VKC_VIEW_SHADED (0), _NOISE (1), \
                 _NORMALS (2) or _WIREFRAME (3)"
            )))
        }
    };
    if f.area.extent.width == 0 || f.area.extent.height == 0 {
        return Err(invalid(format!(
            "{function}: frame->area.extent is {}x{}: each side at least 1 pixel",
            f.area.extent.width, f.area.extent.height
        )));
    }
    if f.background > 1 {
        return Err(invalid(format!(
            "{function}: frame->background is {}: VK_TRUE or VK_FALSE",
            f.background
        )));
    }
    Ok(Frame {
        camera,
        background: f.background == vk::TRUE,
        area: f.area,
        geometry,
        view,
        ..Frame::new(&properties.params, f.area.extent)
    })
}

/// What `frame` asks that the renderer's device cannot do, in the header's words
/// (VKC_ERROR_UNSUPPORTED; the Rust checks behind them speak of Rust types).
fn check_frame_on_device(
    renderer: &CrystalRenderer,
    frame: &Frame<'_>,
    function: &str,
) -> Result<(), Failure> {
    let unsupported = |what: String| {
        Err(Failure(
            VkcResult::VKC_ERROR_UNSUPPORTED,
            format!("{function}: {what}"),
        ))
    };
    use vkcrystal::core::renderer::DeviceLimit;
    match renderer.device_limit(frame) {
        Some(DeviceLimit::NoTessellation) => {
            return unsupported(
                "frame->geometry is VKC_GEOMETRY_TESSELLATED, but the renderer's device has no \
                 tessellationShader enabled (info->enabled_features): use VKC_GEOMETRY_MESH, or \
                 VKC_GEOMETRY_DEVICE_BEST"
                    .into(),
            )
        }
        Some(DeviceLimit::Level { level, max }) => {
            return unsupported(format!(
                "the properties' tessellation {level} is above this device's {max} \
                 (maxTessellationGenerationLevel)"
            ))
        }
        Some(DeviceLimit::NoWireframe) => {
            return unsupported(
                "frame->view_mode is VKC_VIEW_WIREFRAME, but the renderer's device has no \
                 fillModeNonSolid enabled (info->enabled_features)"
                    .into(),
            )
        }
        Some(DeviceLimit::Area { width, height, max }) => {
            return unsupported(format!(
                "frame->area.extent {width}x{height} is above this device's {}x{} \
                 (maxViewportDimensions)",
                max[0], max[1]
            ))
        }
        None => {}
    }
    if frame.area.offset.x < 0 || frame.area.offset.y < 0 {
        return Err(invalid(format!(
            "{function}: frame->area.offset is ({}, {}): not negative",
            frame.area.offset.x, frame.area.offset.y
        )));
    }
    Ok(())
}

/// Makes what `frame` needs (pipelines, the mesh path's sphere, a gem's environment) the first
/// time it is needed. Call it outside recording; it records, submits and waits for nothing.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, frame->struct_size,
/// a field out of its range), VKC_ERROR_BAD_INPUT (the properties: a gem's
/// environment file), VKC_ERROR_UNSUPPORTED (a geometry, view, tessellation
/// level or area the device cannot draw), VKC_ERROR_VULKAN, VKC_ERROR_DEVICE_LOST,
/// VKC_ERROR_INTERNAL.
///
/// # Safety
/// `renderer` is NULL or live; `frame` is NULL or a VkcFrame (see `vkc_frame_default`) whose
/// properties are NULL or live; a render pass the renderer was made for is live.
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_prepare(
    renderer: *mut VkcRenderer,
    frame: *const VkcFrame,
) -> VkcResult {
    guard(|| {
        // SAFETY: the contract above.
        let frame = unsafe { frame_of(frame, "vkc_renderer_prepare") }?;
        // SAFETY: null or live, not used elsewhere during the call (contract above).
        let renderer = unsafe { renderer.as_mut() }
            .ok_or_else(|| invalid("vkc_renderer_prepare: renderer is NULL"))?;
        check_frame_on_device(&renderer.renderer, &frame, "vkc_renderer_prepare")?;
        // A gem's environment file is read (and checked) by prepare, once per file, not here
        // on every frame.
        renderer.renderer.prepare(&frame)?;
        Ok(())
    })
}

/// Records the frame into the host's command buffer (after `vkc_renderer_prepare` with the
/// same kind of frame): the sky if asked, then the crystal, with labels where debug utils are
/// on.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, frame->struct_size,
/// a field out of its range, no vkc_renderer_prepare for a frame like
/// this), VKC_ERROR_UNSUPPORTED (as vkc_renderer_prepare), VKC_ERROR_INTERNAL.
///
/// # Safety
/// `renderer` is NULL or live; `command_buffer` is a command buffer of the renderer's device
/// in the recording state, inside a dynamic rendering scope (or the render pass subpass) whose
/// attachments match the renderer's create info, with `frame->area` inside its render area;
/// the renderer outlives its execution; `frame` is as for `vkc_renderer_prepare`.
#[no_mangle]
pub unsafe extern "C" fn vkc_cmd_draw(
    renderer: *const VkcRenderer,
    command_buffer: vk::CommandBuffer,
    frame: *const VkcFrame,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or live (contract above).
        let renderer = unsafe { renderer.as_ref() }
            .ok_or_else(|| invalid("vkc_cmd_draw: renderer is NULL"))?;
        if command_buffer == vk::CommandBuffer::null() {
            return Err(invalid("vkc_cmd_draw: command_buffer is VK_NULL_HANDLE"));
        }
        // SAFETY: the contract above.
        let frame = unsafe { frame_of(frame, "vkc_cmd_draw") }?;
        check_frame_on_device(&renderer.renderer, &frame, "vkc_cmd_draw")?;
        // SAFETY: forwarded from the contract above.
        unsafe { renderer.renderer.cmd_draw(command_buffer, &frame) }.map_err(|e| match e {
            // The Rust call's order rule, in the header's words.
            vkcrystal::Error::Usage(m) if m.starts_with("CrystalRenderer::prepare") => {
                invalid(format!(
                    "vkc_cmd_draw: vkc_renderer_prepare was not called with a frame like this one \
                     ({}): call it with this frame first, outside recording",
                    m.trim_start_matches("CrystalRenderer::prepare was not called for ")
                        .replace(
                            "this frame's geometry, view and colour mode",
                            "its properties' color_mode and optics"
                        )
                        .replace("this gem frame's shape", "this gem's shape")
                        .replace("the mesh path at level", "tessellation")
                ))
            }
            other => other.into(),
        })?;
        Ok(())
    })
}

/// Frees the mesh path's spheres of every level but the one `frame` draws at (NULL frame:
/// all of them), and environments and gem ray trees no longer in use.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (renderer is NULL, a frame as
/// for vkc_renderer_prepare), VKC_ERROR_INTERNAL.
///
/// # Safety
/// `renderer` is NULL or live; nothing it recorded at another level, or with another
/// environment, is pending execution; `frame` is NULL or as for `vkc_renderer_prepare`.
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_release_unused(
    renderer: *mut VkcRenderer,
    frame: *const VkcFrame,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or live (contract above).
        let renderer = unsafe { renderer.as_mut() }
            .ok_or_else(|| invalid("vkc_renderer_release_unused: renderer is NULL"))?;
        let keep = if frame.is_null() {
            None
        } else {
            // SAFETY: the contract above.
            let frame = unsafe { frame_of(frame, "vkc_renderer_release_unused") }?;
            Some(frame.params.tessellation)
        };
        // SAFETY: nothing recorded with what goes is pending (contract above).
        unsafe {
            renderer.renderer.release_unused_meshes(keep);
            renderer.renderer.release_unused_environments();
        }
        Ok(())
    })
}

/// Makes the host's own environment image the one gem frames reflect, refract and show behind
/// the crystal (whatever their `environment` property says) until
/// `vkc_renderer_use_own_environment`: an equirectangular image (linear light, +Y up, the
/// image's centre facing -Z, 2:1), read at mip level 0 through `sampler` (linear filtering,
/// `addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT` and `addressModeV =
/// VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE` filter it as vkcrystal filters its own maps). Call
/// `vkc_renderer_prepare` before drawing a gem with it.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL or VK_NULL_HANDLE),
/// VKC_ERROR_VULKAN, VKC_ERROR_INTERNAL.
///
/// # Safety
/// `renderer` is NULL or live; `view` is a 2D view of an image of the renderer's device made
/// with `VK_IMAGE_USAGE_SAMPLED_BIT`, in `layout` whenever a command buffer that draws a gem
/// with it executes; `view` and `sampler` outlive every such execution and the renderer's use
/// of them (destroy them after `vkc_renderer_release_unused` freed it, or after
/// `vkc_renderer_destroy`, with nothing pending).
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_use_host_environment(
    renderer: *mut VkcRenderer,
    view: vk::ImageView,
    sampler: vk::Sampler,
    layout: vk::ImageLayout,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or live, not used elsewhere during the call (contract above).
        let renderer = unsafe { renderer.as_mut() }
            .ok_or_else(|| invalid("vkc_renderer_use_host_environment: renderer is NULL"))?;
        if view == vk::ImageView::null() || sampler == vk::Sampler::null() {
            return Err(invalid(
                "vkc_renderer_use_host_environment: view and sampler must not be VK_NULL_HANDLE",
            ));
        }
        // SAFETY: forwarded from the contract above.
        unsafe {
            renderer
                .renderer
                .use_host_environment(vkcrystal::HostEnvironment {
                    view,
                    sampler,
                    layout,
                })
        }?;
        Ok(())
    })
}

/// Ends a host's environment image: the next `vkc_renderer_prepare` of a gem frame loads the
/// frame's `environment` property again.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (renderer is NULL).
///
/// # Safety
/// `renderer` is NULL or live.
#[no_mangle]
pub unsafe extern "C" fn vkc_renderer_use_own_environment(renderer: *mut VkcRenderer) -> VkcResult {
    guard(|| {
        // SAFETY: null or live, not used elsewhere during the call (contract above).
        let renderer = unsafe { renderer.as_mut() }
            .ok_or_else(|| invalid("vkc_renderer_use_own_environment: renderer is NULL"))?;
        renderer.renderer.use_own_environment();
        Ok(())
    })
}

/// The orbit camera of `properties` (camera_distance, camera_yaw, camera_pitch, fov) as the
/// matrices of `VKC_CAMERA_HOST`, column-major: `view` (world to view), `projection` (view to
/// Vulkan clip space for a viewport of `aspect` = width / height, near and far planes tight
/// around the crystal; depth 1 at the near plane with `reverse_z` = VK_TRUE) and `model` (the
/// identity: the orbit camera's crystal is the unit sphere at the origin). A frame drawn with
/// them is the orbit camera's; a host draws its own scene with them to stand beside it.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, aspect not above 0,
/// reverse_z not a VkBool32).
///
/// # Safety
/// `properties` is NULL or live; `view`, `projection` and `model` are NULL or each hold 16
/// writable floats.
#[no_mangle]
pub unsafe extern "C" fn vkc_orbit_camera(
    properties: *const VkcProperties,
    aspect: f32,
    reverse_z: vk::Bool32,
    view: *mut f32,
    projection: *mut f32,
    model: *mut f32,
) -> VkcResult {
    guard(|| {
        // SAFETY: null or live (contract above).
        let properties = unsafe { properties.as_ref() }
            .ok_or_else(|| invalid("vkc_orbit_camera: properties is NULL"))?;
        if view.is_null() || projection.is_null() || model.is_null() {
            return Err(invalid(
                "vkc_orbit_camera: view, projection and model must not be NULL",
            ));
        }
        if !(aspect.is_finite() && aspect > 0.0) {
            return Err(invalid(format!(
                "vkc_orbit_camera: aspect is {aspect}: width / height, above 0"
            )));
        }
        if reverse_z > 1 {
            return Err(invalid(format!(
                "vkc_orbit_camera: reverse_z is {reverse_z}: VK_TRUE or VK_FALSE"
            )));
        }
        let params = &properties.params;
        let orbit = vkcrystal::core::camera::OrbitCamera::from_params(params);
        let radius = vkcrystal::core::params::crystal_radius(params);
        for (out, matrix) in [
            (view, orbit.view()),
            (
                projection,
                orbit.projection(aspect, radius, reverse_z == vk::TRUE),
            ),
            (model, Mat4::IDENTITY),
        ] {
            // SAFETY: 16 writable floats (contract above).
            unsafe { std::ptr::copy_nonoverlapping(matrix.to_cols_array().as_ptr(), out, 16) };
        }
        Ok(())
    })
}

/// A right-handed perspective projection (view space looks down -Z, +Y up) into Vulkan's clip
/// space, column-major into `out`: y down the image, depth 0 at `near` and 1 at `far` (1 and 0
/// with `reverse_z` = VK_TRUE). `fov_y` is the vertical field of view in radians, `aspect`
/// width / height; 0 < near < far.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (out is NULL, a value out of its
/// range).
///
/// # Safety
/// `out` is NULL or holds 16 writable floats.
#[no_mangle]
pub unsafe extern "C" fn vkc_perspective(
    fov_y: f32,
    aspect: f32,
    near: f32,
    far: f32,
    reverse_z: vk::Bool32,
    out: *mut f32,
) -> VkcResult {
    guard(|| {
        if out.is_null() {
            return Err(invalid("vkc_perspective: out is NULL"));
        }
        let positive = |v: f32| v.is_finite() && v > 0.0;
        if !(positive(fov_y) && fov_y < std::f32::consts::PI && positive(aspect)) {
            return Err(invalid(format!(
                "vkc_perspective: fov_y {fov_y} and aspect {aspect}: 0 < fov_y < pi, aspect > 0"
            )));
        }
        if !(positive(near) && far.is_finite() && far > near) {
            return Err(invalid(format!(
                "vkc_perspective: near {near} and far {far}: 0 < near < far"
            )));
        }
        if reverse_z > 1 {
            return Err(invalid(format!(
                "vkc_perspective: reverse_z is {reverse_z}: VK_TRUE or VK_FALSE"
            )));
        }
        let matrix = vkcrystal::perspective(fov_y, aspect, near, far, reverse_z == vk::TRUE);
        // SAFETY: 16 writable floats (contract above).
        unsafe { std::ptr::copy_nonoverlapping(matrix.to_cols_array().as_ptr(), out, 16) };
        Ok(())
    })
}

/// Turns on, in the host's `VkPhysicalDeviceFeatures2` chain (then chained into its
/// `VkDeviceCreateInfo`), what vkcrystal needs and what it uses where `physical_device` offers
/// it, leaving every other field as the host set it: `tessellationShader` (the tessellated
/// path), `fillModeNonSolid` (the wireframe view) and `pipelineStatisticsQuery` where offered;
/// in the chain's `VkPhysicalDeviceVulkan13Features` (which must be there),
/// `dynamicRendering` when `dynamic_rendering` is VK_TRUE (no render pass) and `maintenance4`
/// (every 1.3 device has it; without it a gem's draw draws validation warnings). No device
/// extension is needed; `VK_EXT_debug_utils` on the instance, where enabled, names vkcrystal's
/// objects. A query only: nothing is made.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (a NULL, features->sType,
/// no VkPhysicalDeviceVulkan13Features in the chain).
///
/// # Safety
/// `instance` and `physical_device` are live and related, `get_instance_proc_addr` is the
/// loader's for that instance; `features` is NULL or a `VkPhysicalDeviceFeatures2` whose
/// `pNext` chain holds valid Vulkan structures (each beginning with sType and pNext).
#[no_mangle]
pub unsafe extern "C" fn vkc_enable_device_features(
    instance: vk::Instance,
    physical_device: vk::PhysicalDevice,
    get_instance_proc_addr: PFN_vkGetInstanceProcAddr,
    dynamic_rendering: vk::Bool32,
    features: *mut vk::PhysicalDeviceFeatures2<'static>,
) -> VkcResult {
    guard(|| {
        let function = "vkc_enable_device_features";
        if instance == vk::Instance::null() || physical_device == vk::PhysicalDevice::null() {
            return Err(invalid(format!(
                "{function}: instance and physical_device must be set"
            )));
        }
        let Some(get_instance_proc_addr) = get_instance_proc_addr else {
            return Err(invalid(format!(
                "{function}: get_instance_proc_addr is NULL"
            )));
        };
        if dynamic_rendering > 1 {
            return Err(invalid(format!(
                "{function}: dynamic_rendering is {dynamic_rendering}: VK_TRUE or VK_FALSE"
            )));
        }
        // SAFETY: null or a valid VkPhysicalDeviceFeatures2 (contract above).
        let features = unsafe { features.as_mut() }
            .ok_or_else(|| invalid(format!("{function}: features is NULL")))?;
        if features.s_type != vk::StructureType::PHYSICAL_DEVICE_FEATURES_2 {
            return Err(invalid(format!(
                "{function}: features->sType is {}: VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2",
                features.s_type.as_raw()
            )));
        }
        // The chain's VkPhysicalDeviceVulkan13Features.
        let mut next = features.p_next.cast::<vk::BaseOutStructure<'static>>();
        let mut vulkan13 = None;
        while !next.is_null() {
            // SAFETY: every structure of the chain begins with sType and pNext (contract).
            let base = unsafe { &mut *next };
            if base.s_type == vk::StructureType::PHYSICAL_DEVICE_VULKAN_1_3_FEATURES {
                vulkan13 = Some(next.cast::<vk::PhysicalDeviceVulkan13Features<'static>>());
                break;
            }
            next = base.p_next;
        }
        let Some(vulkan13) = vulkan13 else {
            return Err(invalid(format!(
                "{function}: features->pNext holds no VkPhysicalDeviceVulkan13Features: chain \
                 one (VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES)"
            )));
        };
        let static_fn = vkcrystal::ash::StaticFn {
            get_instance_proc_addr,
        };
        // SAFETY: the instance is live and the entry point is its loader's (contract above).
        let instance = unsafe { vkcrystal::ash::Instance::load(&static_fn, instance) };
        // SAFETY: a live physical device of the instance (contract above).
        let supported = unsafe { instance.get_physical_device_features(physical_device) };
        features.features = vkcrystal::DeviceFeatures::enable_usable(&supported, features.features);
        // SAFETY: found in the chain above by its sType: a VkPhysicalDeviceVulkan13Features.
        let vulkan13 = unsafe { &mut *vulkan13 };
        if dynamic_rendering == vk::TRUE {
            vulkan13.dynamic_rendering = vk::TRUE;
        }
        vulkan13.maintenance4 = vk::TRUE;
        Ok(())
    })
}
