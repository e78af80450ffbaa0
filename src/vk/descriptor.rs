//! Descriptor set layouts and sets: the crystal's one set, a storage buffer the gem's
//! fragment stages read the environment from.
//!
//! A [`DescriptorSet`] owns a pool of its own holding just that set, written once when it is
//! made and never updated: a new environment is a new set (and buffer), so command buffers in
//! flight keep the one they were recorded with.

use super::{call, Buffer, Device, VkResult};
use ash::vk;
use std::sync::Arc;

/// A descriptor set layout of one storage buffer at binding 0.
pub struct DescriptorSetLayout {
    device: Arc<Device>,
    raw: vk::DescriptorSetLayout,
}

impl DescriptorSetLayout {
    /// One read-only storage buffer at binding 0, seen by `stages`.
    pub fn storage_buffer(
        device: &Arc<Device>,
        name: &str,
        stages: vk::ShaderStageFlags,
    ) -> VkResult<Self> {
        let bindings = [vk::DescriptorSetLayoutBinding::default()
            .binding(0)
            .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
            .descriptor_count(1)
            .stage_flags(stages)];
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        let raw = call("vkCreateDescriptorSetLayout", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe { device.raw.create_descriptor_set_layout(&info, None) }
        })?;
        device.name(raw, name);
        Ok(Self {
            device: device.clone(),
            raw,
        })
    }

    /// The handle.
    pub fn raw(&self) -> vk::DescriptorSetLayout {
        self.raw
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: pipeline layouts made with it and sets allocated with it are gone (their
        // owners hold an Arc to this layout or are dropped first).
        unsafe {
            self.device
                .raw
                .destroy_descriptor_set_layout(self.raw, None)
        };
    }
}

/// One descriptor set pointing at a whole storage buffer, in a pool of its own.
pub struct DescriptorSet {
    device: Arc<Device>,
    pool: vk::DescriptorPool,
    raw: vk::DescriptorSet,
    _layout: Arc<DescriptorSetLayout>,
}

impl DescriptorSet {
    /// A set of `layout` (one storage buffer at binding 0) pointing at all of `buffer`.
    pub fn storage_buffer(
        device: &Arc<Device>,
        name: &str,
        layout: &Arc<DescriptorSetLayout>,
        buffer: &Buffer,
    ) -> VkResult<Self> {
        let sizes = [vk::DescriptorPoolSize {
            ty: vk::DescriptorType::STORAGE_BUFFER,
            descriptor_count: 1,
        }];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        let pool = call("vkCreateDescriptorPool", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe { device.raw.create_descriptor_pool(&info, None) }
        })?;
        device.name(pool, name);
        let layouts = [layout.raw()];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        let sets = call("vkAllocateDescriptorSets", name, || {
            // SAFETY: the pool has room for exactly this set of a live layout.
            unsafe { device.raw.allocate_descriptor_sets(&alloc) }
        });
        let raw = match sets {
            Ok(sets) => sets[0],
            Err(e) => {
                // SAFETY: the pool is unused and destroyed once.
                unsafe { device.raw.destroy_descriptor_pool(pool, None) };
                return Err(e);
            }
        };
        device.name(raw, name);
        let buffers = [vk::DescriptorBufferInfo {
            buffer: buffer.raw(),
            offset: 0,
            range: vk::WHOLE_SIZE,
        }];
        let write = vk::WriteDescriptorSet::default()
            .dst_set(raw)
            .dst_binding(0)
            .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
            .buffer_info(&buffers);
        // SAFETY: the set was just allocated and no command buffer has used it yet; the buffer
        // is live and was made with STORAGE_BUFFER usage (the caller's buffer outlives the
        // set's use: the renderer keeps them together).
        unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
        Ok(Self {
            device: device.clone(),
            pool,
            raw,
            _layout: layout.clone(),
        })
    }

    /// The handle.
    pub fn raw(&self) -> vk::DescriptorSet {
        self.raw
    }
}

impl Drop for DescriptorSet {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: owners drop sets only after the work using them has completed; destroying
        // the pool frees its set.
        unsafe { self.device.raw.destroy_descriptor_pool(self.pool, None) };
    }
}
