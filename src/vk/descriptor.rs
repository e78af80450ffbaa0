//! Descriptor set layouts and sets: the gem's two sets. Set 0, the environment the gem's
//! fragment stages read: a storage buffer at binding 0 (vkcrystal's own maps) or a combined image
//! sampler at binding 1 (a host's image view and sampler), each in a layout of its own (a set
//! with an unwritten binding is valid where no pipeline reads it, but lavapipe's
//! vkCmdBindDescriptorSets reads every binding and crashes on an unwritten storage buffer).
//! Set 1, the crystal's ray tree: a storage buffer at binding 0.
//!
//! A [`DescriptorSet`] owns a pool of its own holding just that set, written once when it is
//! made and never updated: a new environment is a new set (and buffer), so command buffers in
//! flight keep the one they were recorded with.

use super::{call, Buffer, Device, VkResult};
use ash::vk;
use std::sync::Arc;

/// A descriptor set layout of one environment binding.
pub struct DescriptorSetLayout {
    device: Arc<Device>,
    raw: vk::DescriptorSetLayout,
}

impl DescriptorSetLayout {
    /// A read-only storage buffer at binding 0 or (`image`) a combined image sampler at
    /// binding 1, seen by `stages`.
    pub fn environment(
        device: &Arc<Device>,
        name: &str,
        stages: vk::ShaderStageFlags,
        image: bool,
    ) -> VkResult<Self> {
        let bindings = [if image {
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
        } else {
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
        }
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

    /// A read-only storage buffer at binding 0, seen by `stages` (the layout of
    /// [`DescriptorSet::with_storage_buffer`]: a gem's ray tree).
    pub fn storage_buffer(
        device: &Arc<Device>,
        name: &str,
        stages: vk::ShaderStageFlags,
    ) -> VkResult<Self> {
        Self::environment(device, name, stages, false)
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

/// What a [`DescriptorSet`] points at.
pub enum SetContents<'a> {
    /// All of a storage buffer, at binding 0.
    StorageBuffer(&'a Buffer),
    /// A host's image view and sampler, at binding 1, in the layout given.
    Image {
        /// A view of a sampled image.
        view: vk::ImageView,
        /// The sampler it is read through.
        sampler: vk::Sampler,
        /// The image's layout whenever the set is used.
        layout: vk::ImageLayout,
    },
}

/// One descriptor set of an environment layout, in a pool of its own.
pub struct DescriptorSet {
    device: Arc<Device>,
    pool: vk::DescriptorPool,
    raw: vk::DescriptorSet,
    _layout: Arc<DescriptorSetLayout>,
    /// The storage buffer the set points at, where it owns it (dropped after the pool).
    _buffer: Option<Buffer>,
}

impl DescriptorSet {
    /// A set of a buffer layout (see [`DescriptorSetLayout::environment`]) pointing at all of
    /// `buffer`, a storage buffer that the set keeps as long as it lives.
    pub fn with_storage_buffer(
        device: &Arc<Device>,
        name: &str,
        layout: &Arc<DescriptorSetLayout>,
        buffer: Buffer,
    ) -> VkResult<Self> {
        // SAFETY: the contract concerns images only; the set owns the buffer it points at.
        let mut set = unsafe {
            Self::environment(device, name, layout, SetContents::StorageBuffer(&buffer))?
        };
        set._buffer = Some(buffer);
        Ok(set)
    }

    /// A set of `layout` (see [`DescriptorSetLayout::environment`]: an image layout for
    /// [`SetContents::Image`], else a buffer layout) pointing at `contents`.
    ///
    /// # Safety
    /// For [`SetContents::Image`]: `view` and `sampler` are live handles of this device, the
    /// view's image was made with SAMPLED usage, and both outlive every use of the set.
    pub unsafe fn environment(
        device: &Arc<Device>,
        name: &str,
        layout: &Arc<DescriptorSetLayout>,
        contents: SetContents<'_>,
    ) -> VkResult<Self> {
        let ty = match contents {
            SetContents::StorageBuffer(_) => vk::DescriptorType::STORAGE_BUFFER,
            SetContents::Image { .. } => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        };
        let sizes = [vk::DescriptorPoolSize {
            ty,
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
        let buffers;
        let images;
        let write = vk::WriteDescriptorSet::default()
            .dst_set(raw)
            .descriptor_type(ty);
        let write = match contents {
            SetContents::StorageBuffer(buffer) => {
                buffers = [vk::DescriptorBufferInfo {
                    buffer: buffer.raw(),
                    offset: 0,
                    range: vk::WHOLE_SIZE,
                }];
                write.dst_binding(0).buffer_info(&buffers)
            }
            SetContents::Image {
                view,
                sampler,
                layout,
            } => {
                images = [vk::DescriptorImageInfo {
                    sampler,
                    image_view: view,
                    image_layout: layout,
                }];
                write.dst_binding(1).image_info(&images)
            }
        };
        // SAFETY: the set was just allocated and no command buffer has used it yet; a buffer
        // is live and was made with STORAGE_BUFFER usage (the renderer keeps it with the set);
        // an image view and sampler are live and outlive the set's use (the caller's
        // contract).
        unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
        Ok(Self {
            device: device.clone(),
            pool,
            raw,
            _layout: layout.clone(),
            _buffer: None,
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
