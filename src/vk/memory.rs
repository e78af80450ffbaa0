//! Buffers and images with memory from gpu-allocator or a host's own allocator
//! ([`HostMemory`]), and the account of that memory.
//!
//! Every allocation vkcrystal makes goes through `allocate` and `free` here, which keep the
//! device's [`GpuMemory`] ledger (each live allocation by name and size, the peak, the count
//! made). Its allocations are named `vkcrystal: <object>` in the allocator, so a host that
//! shares its gpu-allocator can tell them apart in the allocator's own report; when the device
//! goes, that report (not the ledger) is checked for what is still allocated (see
//! `Device`'s `Drop`). A host's own allocator keeps no report vkcrystal can read: there the
//! ledger is the account.

use super::device::Device;
use super::{call, fault, VkError, VkResult};
use ash::vk;
use ash::vk::Handle;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
pub use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// What every allocation of vkcrystal's is called in the allocator: this, then the object.
pub const ALLOCATION_PREFIX: &str = "vkcrystal: ";

/// A host's own memory allocator (VMA, a C callback table, ...), which vkcrystal asks for the
/// memory of every buffer and image it makes on the host's device instead of a gpu-allocator.
/// Both calls may come from any thread.
pub trait HostMemory: Send + Sync {
    /// Memory for an object named `name` with `requirements`: host-visible, host-coherent and
    /// mapped where `host_visible` (the block's `mapped` then points at its first byte), else
    /// device-local. `linear` says whether the object is a buffer or a linear image (false: an
    /// optimally tiled image), for allocators that keep the two apart (bufferImageGranularity).
    fn allocate(
        &self,
        name: &str,
        requirements: &vk::MemoryRequirements,
        host_visible: bool,
        linear: bool,
    ) -> Result<HostBlock, String>;
    /// Frees a block `allocate` gave (once, when its object is gone).
    fn free(&self, block: &HostBlock);
}

/// Memory a [`HostMemory`] gave: `size` bytes of `memory` from `offset`, mapped at `mapped`
/// (null where not host-visible); `handle` is the host's own (what it needs to free it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HostBlock {
    /// The memory object.
    pub memory: vk::DeviceMemory,
    /// Where the object's memory starts in it (a multiple of the requirements' alignment).
    pub offset: u64,
    /// How many bytes (at least the requirements' size).
    pub size: u64,
    /// The mapped first byte, or null.
    pub mapped: *mut u8,
    /// The host's handle for the block.
    pub handle: u64,
}

// SAFETY: a HostBlock is plain data; the memory it maps is used only by the one buffer bound
// to it, whose access `&`/`&mut` already orders.
unsafe impl Send for HostBlock {}
// SAFETY: as above.
unsafe impl Sync for HostBlock {}

/// An object's memory: from a gpu-allocator (vkcrystal's own or a host's) or a host's
/// allocator.
enum Memory {
    Gpu(Allocation),
    Host(HostBlock),
}

impl Memory {
    /// The memory handle and the offset the object is bound at.
    fn binding(&self) -> (vk::DeviceMemory, u64) {
        match self {
            // SAFETY: the memory handle is only bound to the object, never freed here.
            Memory::Gpu(a) => (unsafe { a.memory() }, a.offset()),
            Memory::Host(b) => (b.memory, b.offset),
        }
    }

    /// The ledger's key: the memory block and the offset.
    fn key(&self) -> (u64, u64) {
        let (memory, offset) = self.binding();
        (memory.as_raw(), offset)
    }
}

/// vkcrystal's GPU memory on one device, as it allocates and frees it: shared by the device
/// and whoever asks ([`Device::gpu_memory`]), so that it can be read after the device is
/// gone too (what teardown found still allocated).
#[derive(Debug, Default)]
pub struct GpuMemory {
    ledger: Mutex<Ledger>,
}

#[derive(Debug, Default)]
struct Ledger {
    /// (memory handle, offset) -> (name, size).
    live: HashMap<(u64, u64), (String, u64)>,
    live_bytes: u64,
    peak_bytes: u64,
    peak_allocations: usize,
    made: u64,
    left_at_teardown: Vec<(String, u64)>,
}

/// A reading of [`GpuMemory`].
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MemoryReport {
    /// The live allocations, (name, bytes), sorted by name.
    pub live: Vec<(String, u64)>,
    /// Their bytes.
    pub live_bytes: u64,
    /// The most allocations live at once.
    pub peak_allocations: usize,
    /// The most bytes live at once.
    pub peak_bytes: u64,
    /// Allocations made so far.
    pub allocations_made: u64,
    /// What the allocator still held of vkcrystal's when the device went (name, bytes): a
    /// leak. Empty while the device lives, and after a clean teardown.
    pub left_at_teardown: Vec<(String, u64)>,
}

fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / (1024.0 * 1024.0))
}

impl std::fmt::Display for MemoryReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} allocations ({}) live, peak {} ({}), {} made",
            self.live.len(),
            mib(self.live_bytes),
            self.peak_allocations,
            mib(self.peak_bytes),
            self.allocations_made
        )?;
        if !self.left_at_teardown.is_empty() {
            write!(f, "; LEFT AT TEARDOWN:")?;
            for (name, bytes) in &self.left_at_teardown {
                write!(f, " {name} ({bytes} bytes)")?;
            }
        }
        Ok(())
    }
}

impl GpuMemory {
    /// The live allocations and their bytes: what [`GpuMemory::report`] counts, without
    /// copying names (cheap enough for every frame or job).
    pub fn live(&self) -> (usize, u64) {
        let ledger = self.ledger.lock().unwrap_or_else(|e| e.into_inner());
        (ledger.live.len(), ledger.live_bytes)
    }

    /// What is live now, the peak and the count made.
    pub fn report(&self) -> MemoryReport {
        let ledger = self.ledger.lock().unwrap_or_else(|e| e.into_inner());
        let mut live: Vec<(String, u64)> = ledger.live.values().cloned().collect();
        live.sort();
        MemoryReport {
            live,
            live_bytes: ledger.live_bytes,
            peak_allocations: ledger.peak_allocations,
            peak_bytes: ledger.peak_bytes,
            allocations_made: ledger.made,
            left_at_teardown: ledger.left_at_teardown.clone(),
        }
    }

    fn add(&self, key: (u64, u64), name: &str, size: u64) {
        let mut ledger = self.ledger.lock().unwrap_or_else(|e| e.into_inner());
        ledger.live.insert(key, (name.to_string(), size));
        ledger.live_bytes += size;
        ledger.made += 1;
        ledger.peak_bytes = ledger.peak_bytes.max(ledger.live_bytes);
        ledger.peak_allocations = ledger.peak_allocations.max(ledger.live.len());
    }

    fn remove(&self, key: (u64, u64)) {
        let mut ledger = self.ledger.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, size)) = ledger.live.remove(&key) {
            ledger.live_bytes -= size;
        }
    }

    /// Records what the allocator still held of vkcrystal's when the device went.
    pub(crate) fn set_left_at_teardown(&self, left: Vec<(String, u64)>) {
        self.ledger
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .left_at_teardown = left;
    }
}

fn allocate(
    device: &Device,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> VkResult<Memory> {
    fault::point("vkAllocateMemory", name)?;
    if location != MemoryLocation::GpuOnly {
        // gpu-allocator maps host-visible blocks when it allocates them.
        fault::point("vkMapMemory", name)?;
    }
    let memory = match device.host_memory() {
        Some(host) => {
            let host_visible = location != MemoryLocation::GpuOnly;
            let failed = |why: String| VkError::Allocation {
                what: name.to_string(),
                source: gpu_allocator::AllocationError::Internal(format!(
                    "the host's allocator: {why}"
                )),
            };
            let block = host
                .allocate(name, &requirements, host_visible, linear)
                .map_err(failed)?;
            let fits = block.memory != vk::DeviceMemory::null()
                && block.size >= requirements.size
                && block.offset % requirements.alignment.max(1) == 0
                && (!host_visible || !block.mapped.is_null());
            if !fits {
                host.free(&block);
                return Err(failed(format!(
                    "it gave {block:?} for {} bytes aligned to {}{}",
                    requirements.size,
                    requirements.alignment,
                    if host_visible { ", mapped" } else { "" }
                )));
            }
            Memory::Host(block)
        }
        None => Memory::Gpu(
            device
                .allocator()
                .lock()
                .expect("allocator lock")
                .allocate(&AllocationCreateDesc {
                    name: &format!("{ALLOCATION_PREFIX}{name}"),
                    requirements,
                    location,
                    linear,
                    allocation_scheme: AllocationScheme::GpuAllocatorManaged,
                })
                .map_err(|source| VkError::Allocation {
                    what: name.to_string(),
                    source,
                })?,
        ),
    };
    let size = match &memory {
        Memory::Gpu(a) => a.size(),
        Memory::Host(b) => b.size,
    };
    device.gpu_memory().add(memory.key(), name, size);
    Ok(memory)
}

fn free(device: &Device, memory: Option<Memory>) {
    let Some(memory) = memory else {
        return;
    };
    device.gpu_memory().remove(memory.key());
    match memory {
        Memory::Gpu(allocation) => {
            if let Ok(mut allocator) = device.allocator().lock() {
                let _ = allocator.free(allocation);
            }
        }
        Memory::Host(block) => {
            if let Some(host) = device.host_memory() {
                host.free(&block);
            }
        }
    }
}

/// A buffer and its memory.
pub struct Buffer {
    device: Arc<Device>,
    raw: vk::Buffer,
    allocation: Option<Memory>,
    size: u64,
}

impl Buffer {
    /// Creates a buffer of `size` bytes in `location`, named `name`.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> VkResult<Self> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(4))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let raw = call("vkCreateBuffer", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe { device.raw.create_buffer(&info, None) }
        })?;
        // SAFETY: `raw` was just created from this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = match allocate(device, name, requirements, location, true) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer is unused and destroyed once.
                unsafe { device.raw.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        let memory = allocation.binding();
        let buffer = Self {
            device: device.clone(),
            raw,
            allocation: Some(allocation),
            size,
        };
        call("vkBindBufferMemory", name, || {
            // SAFETY: the allocation satisfies the buffer's requirements and outlives the
            // binding.
            unsafe { device.raw.bind_buffer_memory(raw, memory.0, memory.1) }
        })?;
        device.name(raw, name);
        Ok(buffer)
    }

    /// Creates a host-visible buffer holding `data`.
    pub fn with_data(
        device: &Arc<Device>,
        name: &str,
        usage: vk::BufferUsageFlags,
        data: &[u8],
    ) -> VkResult<Self> {
        let mut buffer = Self::new(
            device,
            name,
            data.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        buffer.mapped_mut()[..data.len()].copy_from_slice(data);
        Ok(buffer)
    }

    /// The handle.
    pub fn raw(&self) -> vk::Buffer {
        self.raw
    }

    /// Size in bytes.
    pub fn size(&self) -> u64 {
        self.size
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> &[u8] {
        match self.allocation.as_ref() {
            Some(Memory::Gpu(a)) => {
                &a.mapped_slice().expect("buffer is host visible")[..self.size as usize]
            }
            Some(Memory::Host(b)) if !b.mapped.is_null() => {
                // SAFETY: the host mapped at least `b.size >= self.size` bytes there for this
                // buffer alone (checked in `allocate`); they live until the block is freed in
                // Drop.
                unsafe { std::slice::from_raw_parts(b.mapped, self.size as usize) }
            }
            _ => panic!("buffer is host visible"),
        }
    }

    /// The mapped bytes of a host-visible buffer, writable.
    pub fn mapped_mut(&mut self) -> &mut [u8] {
        let size = self.size as usize;
        match self.allocation.as_mut() {
            Some(Memory::Gpu(a)) => {
                &mut a.mapped_slice_mut().expect("buffer is host visible")[..size]
            }
            Some(Memory::Host(b)) if !b.mapped.is_null() => {
                // SAFETY: as in `mapped`, and `&mut self` makes this the only access.
                unsafe { std::slice::from_raw_parts_mut(b.mapped, size) }
            }
            _ => panic!("buffer is host visible"),
        }
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if self.device.is_hung() {
            std::mem::forget(self.allocation.take());
            return;
        }
        // SAFETY: owners destroy GPU objects only after the work using them has completed.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        free(&self.device, self.allocation.take());
    }
}

/// How to create an [`Image`] (2D, one mip level, one layer).
#[derive(Debug, Clone, Copy)]
pub struct ImageDesc {
    /// Width and height.
    pub extent: vk::Extent2D,
    /// Pixel format.
    pub format: vk::Format,
    /// Usage flags.
    pub usage: vk::ImageUsageFlags,
    /// Samples per pixel.
    pub samples: vk::SampleCountFlags,
    /// Aspect of the image view.
    pub aspect: vk::ImageAspectFlags,
}

/// A 2D image, its memory and a view of it.
pub struct Image {
    device: Arc<Device>,
    raw: vk::Image,
    view: vk::ImageView,
    allocation: Option<Memory>,
    desc: ImageDesc,
}

impl Image {
    /// Creates an image in device memory with a view, both named after `name`.
    pub fn new(device: &Arc<Device>, name: &str, desc: ImageDesc) -> VkResult<Self> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.extent.width,
                height: desc.extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let raw = call("vkCreateImage", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe { device.raw.create_image(&info, None) }
        })?;
        // SAFETY: `raw` was just created from this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = match allocate(device, name, requirements, MemoryLocation::GpuOnly, false)
        {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the image is unused and destroyed once.
                unsafe { device.raw.destroy_image(raw, None) };
                return Err(e);
            }
        };
        let mut image = Self {
            device: device.clone(),
            raw,
            view: vk::ImageView::null(),
            allocation: None,
            desc,
        };
        let memory = allocation.binding();
        image.allocation = Some(allocation);
        call("vkBindImageMemory", name, || {
            // SAFETY: the allocation satisfies the image's requirements and outlives the
            // binding.
            unsafe { device.raw.bind_image_memory(raw, memory.0, memory.1) }
        })?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(desc.format)
            .subresource_range(Self::range(desc.aspect));
        image.view = call("vkCreateImageView", name, || {
            // SAFETY: the image is bound to memory; the view matches its format and aspect.
            unsafe { device.raw.create_image_view(&view_info, None) }
        })?;
        device.name(raw, name);
        device.name(image.view, &format!("{name} view"));
        Ok(image)
    }

    pub(crate) fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange {
            aspect_mask: aspect,
            base_mip_level: 0,
            level_count: 1,
            base_array_layer: 0,
            layer_count: 1,
        }
    }

    /// The image handle.
    pub fn raw(&self) -> vk::Image {
        self.raw
    }

    /// The view handle.
    pub fn view(&self) -> vk::ImageView {
        self.view
    }

    /// How it was created.
    pub fn desc(&self) -> &ImageDesc {
        &self.desc
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        if self.device.is_hung() {
            std::mem::forget(self.allocation.take());
            return;
        }
        // SAFETY: owners destroy GPU objects only after the work using them has completed.
        unsafe {
            if self.view != vk::ImageView::null() {
                self.device.raw.destroy_image_view(self.view, None);
            }
            self.device.raw.destroy_image(self.raw, None);
        }
        free(&self.device, self.allocation.take());
    }
}
