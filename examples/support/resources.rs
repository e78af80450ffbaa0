//! Images and readback buffers with memory from the host's gpu-allocator.

use super::{call, Host, HostResult};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

impl Host {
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

    /// A host-visible buffer of `size` bytes to copy images into.
    pub fn readback(&self, size: u64) -> HostResult<Readback> {
        self.buffer(
            "host readback",
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )
    }

    /// An equirectangular environment for gems (`CrystalRenderer::use_host_environment`): the
    /// map's texels (linear rgb, rows from the top, as half floats) uploaded into a sampled
    /// `R16G16B16A16_SFLOAT` image left in `SHADER_READ_ONLY_OPTIMAL`, and a linear sampler
    /// that wraps in longitude and clamps at the poles (vkcrystal's own filtering of its maps).
    pub fn environment_image(
        &self,
        map: &vkcrystal::core::environment::Environment,
    ) -> HostResult<(Image, vk::Sampler)> {
        use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
        let extent = vk::Extent2D {
            width: map.width(),
            height: map.height(),
        };
        // The words the gem's storage buffer holds, after their (width, height) header: each
        // texel's red and green halves, then blue and a zero (alpha, not read).
        let bytes: Vec<u8> = map.gpu_words()[1..]
            .iter()
            .flat_map(|t| t.iter().flat_map(|w| w.to_le_bytes()))
            .collect();
        let staging = self.buffer(
            "host environment staging",
            bytes.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        let mut staging = staging;
        staging
            .allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or("host environment staging: not host visible")?[..bytes.len()]
            .copy_from_slice(&bytes);
        let image = self.image(
            extent,
            vk::Format::R16G16B16A16_SFLOAT,
            vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
            vk::SampleCountFlags::TYPE_1,
        )?;
        let uploaded = self.run_once(|cmd| {
            self.barrier(
                cmd,
                &image,
                (L::UNDEFINED, S::NONE, A::NONE),
                (L::TRANSFER_DST_OPTIMAL, S::COPY, A::TRANSFER_WRITE),
            );
            let region = super::whole_color_image(extent);
            // SAFETY: the staging buffer holds the whole image; the image is in
            // TRANSFER_DST_OPTIMAL after the barrier above.
            unsafe {
                self.device.cmd_copy_buffer_to_image(
                    cmd,
                    staging.raw,
                    image.raw,
                    L::TRANSFER_DST_OPTIMAL,
                    &[region],
                )
            };
            self.barrier(
                cmd,
                &image,
                (L::TRANSFER_DST_OPTIMAL, S::COPY, A::TRANSFER_WRITE),
                (
                    L::SHADER_READ_ONLY_OPTIMAL,
                    S::FRAGMENT_SHADER,
                    A::SHADER_SAMPLED_READ,
                ),
            );
            Ok(())
        });
        self.destroy_readback(staging);
        if let Err(e) = uploaded {
            self.destroy_image(image);
            return Err(e);
        }
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::REPEAT)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        // SAFETY: a valid create info.
        match call("vkCreateSampler", unsafe {
            self.device.create_sampler(&info, None)
        }) {
            Ok(sampler) => Ok((image, sampler)),
            Err(e) => {
                self.destroy_image(image);
                Err(e)
            }
        }
    }

    /// A buffer of `size` bytes with memory at `location`.
    fn buffer(
        &self,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> HostResult<Readback> {
        let info = vk::BufferCreateInfo::default().size(size).usage(usage);
        // SAFETY: a valid create info.
        let raw = call("vkCreateBuffer", unsafe {
            self.device.create_buffer(&info, None)
        })?;
        // SAFETY: `raw` is a live buffer of this device.
        let requirements = unsafe { self.device.get_buffer_memory_requirements(raw) };
        let allocation = match self.allocate(name, requirements, location) {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused and destroyed once.
                unsafe { self.device.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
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

pub(super) fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}
