//! The Vulkan layer: every raw Vulkan call and `unsafe` block of the crate lives under this
//! module (`lib.rs` denies unsafe code elsewhere; the renderer's `unsafe fn`s only forward a
//! host's contract here).
//!
//! A module per concept: `instance` (loader, instance, debug messenger), `device` (physical
//! device choice, logical device, queue, allocator, bounded waits and the memory ledger; or a
//! host's device, referred to, never waited on or destroyed), `memory` (buffers and images from gpu-allocator), `pipeline`
//! (shader modules, layouts, graphics pipelines for dynamic rendering or a render pass),
//! `descriptor` (the environment's descriptor set layout and sets), `fault` (fault points),
//! `commands` (command pools, the recorder), `sync` (fences, semaphores), `query`
//! (timestamps, pipeline statistics), `swapchain` (window
//! surfaces and swapchains, feature `window`), `cache` (the pipeline cache file), `renderdoc`
//! (RenderDoc's in-application API, feature `capture`), `debug`
//! (validation messages through `log` and counters).
//!
//! One owner per object family, each destroying what it created in `Drop`: `Instance`
//! (entry, instance, debug messenger), `Device` (logical device, queue, memory allocator),
//! `Buffer` and `Image` (memory), `Pipeline`, `PipelineLayout` and `ShaderModule`,
//! `DescriptorSetLayout` and `DescriptorSet` (with its pool),
//! `CommandPool`, `QueryPool`, `Fence`, `Semaphore`, `Surface`, `Swapchain`. Objects hold an
//! `Arc<Device>`, so the device outlives them, and the device holds an `Arc<Instance>`.
//!
//! Public from here: what a program that lets vkcrystal make its own instance and device uses
//! ([`Instance`] and [`InstanceOptions`], [`Device`] and [`DeviceInfo`], the validation
//! [`MessageCounts`], [`DEFAULT_WAIT_TIMEOUT`], [`default_cache_path`]), the account of
//! vkcrystal's GPU memory ([`GpuMemory`], [`MemoryReport`]), [`DeviceFeatures`]
//! (which an embedding host fills from its own features), the error [`VkError`] and `ash`'s
//! [`vk`]. What records commands or owns GPU memory stays the crate's own.

// The hosts (features `headless`, `viewer`, `bench`) use all of this layer; the lean core and
// other feature sets use a part of it.
#![cfg_attr(
    not(all(feature = "viewer", feature = "bench")),
    allow(dead_code, unused_imports)
)]

mod cache;
mod commands;
mod debug;
mod descriptor;
mod device;
/// Fault injection for tests (feature `fault-injection`).
pub mod fault;
mod instance;
mod memory;
mod pipeline;
mod query;
#[cfg(feature = "capture")]
mod renderdoc;
#[cfg(feature = "window")]
mod swapchain;
mod sync;

// Public: what a program that lets vkcrystal make its own device sees of it (its name and
// limits, validation counts), and the error type. Everything that records commands or owns
// GPU memory is the crate's own: its safe methods have preconditions only vkcrystal's hosts
// keep.
pub use ash::vk;
pub use cache::default_cache_path;
pub use debug::{MessageCounts, EXPECTED_MESSAGES};
pub use device::{Device, DeviceFeatures, DeviceInfo, DEFAULT_WAIT_TIMEOUT};
pub use instance::{Instance, InstanceOptions};
pub use memory::{GpuMemory, HostBlock, HostMemory, MemoryReport, ALLOCATION_PREFIX};
#[cfg(feature = "capture")]
pub use renderdoc::{CaptureError, RenderDoc, INSTALL_ADVICE};

pub(crate) use commands::{Attachment, CommandPool, Recorder};
pub(crate) use descriptor::{DescriptorSet, DescriptorSetLayout, SetContents};
pub(crate) use memory::{Buffer, Image, ImageDesc, MemoryLocation};
pub(crate) use pipeline::{
    BlendMode, GraphicsPipelineDesc, Pipeline, PipelineLayout, PipelineTarget, ShaderModule,
    VertexInput,
};
pub(crate) use query::QueryPool;
#[cfg(feature = "window")]
pub(crate) use swapchain::{window_extensions, Acquired, Surface, Swapchain};
pub(crate) use sync::{Fence, Semaphore};

/// A failure in the Vulkan layer, with what was being done.
#[derive(Debug, thiserror::Error)]
pub enum VkError {
    /// The Vulkan loader (libvulkan.so.1) could not be loaded.
    #[error("the Vulkan loader could not be loaded ({0})")]
    Loader(String),
    /// A Vulkan call failed.
    #[error(
        "{what}{} failed: {result:?}{}",
        for_object(.object),
        injected.map(|n| format!(", injected at fault point {n}")).unwrap_or_default()
    )]
    Call {
        /// The call.
        what: &'static str,
        /// The object it was for (its debug name), or empty.
        object: String,
        /// The result code.
        result: vk::Result,
        /// Made to fail by fault injection ([`fault`]): the fault point's number.
        injected: Option<u64>,
    },
    /// A wait for the GPU ran past its bound ([`Device::set_wait_timeout`]): the device stopped
    /// answering while doing `label`.
    #[error(
        "the GPU did not finish '{label}' within {seconds} s ({what}); the device is hung or far \
         too slow for this request (VKCRYSTAL_GPU_TIMEOUT=seconds sets the bound)"
    )]
    Timeout {
        /// The wait.
        what: &'static str,
        /// The debug label of the work waited for.
        label: String,
        /// The bound.
        seconds: f64,
    },
    /// No physical device offers what the renderer needs.
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),
    /// The validation layer was asked for but is not installed.
    #[error(
        "the Khronos validation layer (VK_LAYER_KHRONOS_validation) is not installed; \
         on Debian/Ubuntu: apt-get install vulkan-validationlayers"
    )]
    NoValidationLayer,
    /// The memory allocator failed.
    #[error("memory allocation for {what} failed: {source}")]
    Allocation {
        /// What the memory was for.
        what: String,
        /// The allocator's error.
        source: gpu_allocator::AllocationError,
    },
    /// SPIR-V words could not be read.
    #[error("invalid SPIR-V for {what}: {source}")]
    Spirv {
        /// The shader.
        what: String,
        /// Why.
        source: std::io::Error,
    },
}

impl VkError {
    /// True when the device was lost (the run cannot continue).
    pub fn is_device_lost(&self) -> bool {
        matches!(
            self,
            VkError::Call {
                result: vk::Result::ERROR_DEVICE_LOST,
                ..
            }
        )
    }
}

fn for_object(object: &str) -> String {
    if object.is_empty() {
        String::new()
    } else {
        format!(" for '{object}'")
    }
}

/// Result of the Vulkan layer.
pub type VkResult<T> = Result<T, VkError>;

/// Makes the fallible Vulkan call `what` for `object` (its debug name): a fault point
/// ([`fault`]) first, then `f`, its error naming both.
pub(crate) fn call<T>(
    what: &'static str,
    object: &str,
    f: impl FnOnce() -> Result<T, vk::Result>,
) -> VkResult<T> {
    fault::point(what, object)?;
    f().map_err(|result| VkError::Call {
        what,
        object: object.to_string(),
        result,
        injected: None,
    })
}
