//! Fences and semaphores.

use super::device::Device;
use super::{call, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// A fence.
pub struct Fence {
    device: Arc<Device>,
    pub(super) raw: vk::Fence,
    name: String,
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
        let raw = call("vkCreateFence", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe {
                device
                    .raw
                    .create_fence(&vk::FenceCreateInfo::default().flags(flags), None)
            }
        })?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
            name: name.to_string(),
        })
    }

    /// Waits until signalled, leaving it signalled (reset it with [`Fence::reset`] once work
    /// will certainly be submitted with it). The wait is bounded by the device's
    /// [`Device::wait_timeout`]: past it the device is marked hung and the error names the
    /// work (`label`: the submission's debug label).
    pub fn wait_for(&self, label: &str) -> VkResult<()> {
        let timeout = self.device.wait_timeout();
        let ns = timeout.as_nanos().min(u64::MAX as u128) as u64;
        let result = call("vkWaitForFences", &self.name, || {
            // SAFETY: the fence belongs to this device.
            unsafe { self.device.raw.wait_for_fences(&[self.raw], true, ns) }
        });
        match result {
            Err(VkError::Call {
                result: vk::Result::TIMEOUT,
                ..
            }) => {
                self.device.mark_hung(Some(self.raw));
                Err(VkError::Timeout {
                    what: "vkWaitForFences",
                    label: label.to_string(),
                    seconds: timeout.as_secs_f64(),
                })
            }
            other => other,
        }
    }

    /// Whether the fence is signalled now (no wait; an error reads as not signalled, and the
    /// next wait reports it).
    pub fn is_signaled(&self) -> bool {
        // SAFETY: the fence belongs to this device.
        unsafe { self.device.raw.get_fence_status(self.raw) }.unwrap_or(false)
    }

    /// [`Fence::wait_for`] the work this fence is named after.
    pub fn wait(&self) -> VkResult<()> {
        self.wait_for(&self.name)
    }

    /// Resets to unsignalled.
    pub fn reset(&self) -> VkResult<()> {
        call("vkResetFences", &self.name, || {
            // SAFETY: no pending submission uses the fence (it was waited on).
            unsafe { self.device.raw.reset_fences(&[self.raw]) }
        })
    }
}

impl Drop for Fence {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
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
        let raw = call("vkCreateSemaphore", name, || {
            // SAFETY: a default create info on a live device.
            unsafe {
                device
                    .raw
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
        })?;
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
        if self.device.is_hung() {
            return;
        }
        // SAFETY: owners wait for the device before dropping semaphores in use.
        unsafe { self.device.raw.destroy_semaphore(self.raw, None) };
    }
}
