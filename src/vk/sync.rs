//! Fences and semaphores.

use super::device::Device;
use super::{Check, VkResult};
use ash::vk;
use std::sync::Arc;

/// A fence.
pub struct Fence {
    device: Arc<Device>,
    pub(super) raw: vk::Fence,
}

impl Fence {
    /// Creates an unsignalled fence.
    pub fn new(device: &Arc<Device>, name: &str) -> VkResult<Self> {
        Self::with_flags(device, name, vk::FenceCreateFlags::empty())
    }

    /// Creates a signalled fence (for the first wait of a frame in flight).
    pub fn signaled(device: &Arc<Device>, name: &str) -> VkResult<Self> {
        Self::with_flags(device, name, vk::FenceCreateFlags::SIGNALED)
    }

    fn with_flags(device: &Arc<Device>, name: &str, flags: vk::FenceCreateFlags) -> VkResult<Self> {
        // SAFETY: a valid create info on a live device.
        let raw = unsafe {
            device
                .raw
                .create_fence(&vk::FenceCreateInfo::default().flags(flags), None)
        }
        .check("vkCreateFence")?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
        })
    }

    /// Waits until signalled, then resets.
    pub fn wait_and_reset(&self) -> VkResult<()> {
        self.wait()?;
        self.reset()
    }

    /// Waits until signalled, leaving it signalled (reset it with [`Fence::reset`] once work
    /// will certainly be submitted with it).
    pub fn wait(&self) -> VkResult<()> {
        // SAFETY: the fence belongs to this device.
        unsafe {
            self.device
                .raw
                .wait_for_fences(&[self.raw], true, u64::MAX)
                .check("vkWaitForFences")
        }
    }

    /// Resets to unsignalled.
    pub fn reset(&self) -> VkResult<()> {
        // SAFETY: no pending submission uses the fence (it was waited on).
        unsafe { self.device.raw.reset_fences(&[self.raw]) }.check("vkResetFences")
    }
}

impl Drop for Fence {
    fn drop(&mut self) {
        // SAFETY: nothing waits on the fence any more.
        unsafe { self.device.raw.destroy_fence(self.raw, None) };
    }
}

/// A binary semaphore.
pub struct Semaphore {
    device: Arc<Device>,
    raw: vk::Semaphore,
}

impl Semaphore {
    /// Creates a semaphore.
    pub fn new(device: &Arc<Device>, name: &str) -> VkResult<Self> {
        // SAFETY: a default create info on a live device.
        let raw = unsafe {
            device
                .raw
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
        }
        .check("vkCreateSemaphore")?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
        })
    }

    /// The handle.
    pub fn raw(&self) -> vk::Semaphore {
        self.raw
    }
}

impl Drop for Semaphore {
    fn drop(&mut self) {
        // SAFETY: owners wait for the device before dropping semaphores in use.
        unsafe { self.device.raw.destroy_semaphore(self.raw, None) };
    }
}
