//! The ledger of vkcrystal's GPU memory on a device: its live allocations, their peak, and what
//! teardown finds still allocated (in a host's shared allocator, only the allocations named
//! [`ALLOCATION_PREFIX`] are vkcrystal's).

use super::Device;
use crate::vk::memory::{GpuMemory, ALLOCATION_PREFIX};
use gpu_allocator::vulkan::Allocator;
use std::sync::{Arc, Mutex};

impl Device {
    /// vkcrystal's GPU memory on this device: live allocations, peak, and (once the device
    /// is gone) what teardown found still allocated. The handle outlives the device.
    pub fn gpu_memory(&self) -> Arc<GpuMemory> {
        self.memory.clone()
    }

    /// What the allocator still holds of vkcrystal's: with an allocator of its own
    /// everything in it, in a host's shared one the allocations named [`ALLOCATION_PREFIX`].
    pub(super) fn left_in_allocator(&self, allocator: &Mutex<Allocator>) -> Vec<(String, u64)> {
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
}
