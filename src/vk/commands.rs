//! Command pools and the command recorder.

use super::device::Device;
use super::memory::{Buffer, Image};
use super::pipeline::{Pipeline, PipelineLayout};
use super::query::QueryPool;
use super::sync::Fence;
use super::{call, VkResult};
use ash::vk;
use std::sync::Arc;

/// A command pool with one primary command buffer, for hosts that submit and wait.
pub struct CommandPool {
    device: Arc<Device>,
    pool: vk::CommandPool,
    buffer: vk::CommandBuffer,
    name: String,
}

impl CommandPool {
    /// Creates a pool on the graphics queue family and one primary buffer. The pool is reset
    /// as a whole before each recording (cheaper than resetting single buffers, and what the
    /// best-practices layer asks for).
    pub fn new(device: &Arc<Device>, name: &str) -> VkResult<Self> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        let pool = call("vkCreateCommandPool", name, || {
            // SAFETY: a valid create info on a live device.
            unsafe { device.raw.create_command_pool(&info, None) }
        })?;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let allocated = call("vkAllocateCommandBuffers", name, || {
            // SAFETY: `pool` is live; one buffer is allocated from it.
            unsafe { device.raw.allocate_command_buffers(&alloc) }
        });
        let buffer = match allocated {
            Ok(b) => b[0],
            Err(e) => {
                // SAFETY: the pool has no buffers in use.
                unsafe { device.raw.destroy_command_pool(pool, None) };
                return Err(e);
            }
        };
        device.name(pool, name);
        device.name(buffer, &format!("{name} buffer"));
        Ok(Self {
            device: device.clone(),
            pool,
            buffer,
            name: name.to_string(),
        })
    }

    /// Resets the buffer and begins one-time recording.
    pub fn begin(&mut self) -> VkResult<Recorder<'_>> {
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let (device, pool, buffer) = (&self.device, self.pool, self.buffer);
        call("vkResetCommandPool", &self.name, || {
            // SAFETY: the buffer is not pending (its owner waited for its fence).
            unsafe {
                device
                    .raw
                    .reset_command_pool(pool, vk::CommandPoolResetFlags::empty())
            }
        })?;
        call("vkBeginCommandBuffer", &self.name, || {
            // SAFETY: the buffer was just reset with its pool.
            unsafe { device.raw.begin_command_buffer(buffer, &info) }
        })?;
        Ok(Recorder {
            device: &self.device,
            cmd: self.buffer,
        })
    }

    /// Ends recording, submits to the graphics queue and waits on `fence` (then resets it).
    pub fn submit_and_wait(&mut self, fence: &Fence) -> VkResult<()> {
        self.submit(None, None, fence)?;
        fence.wait_for(&self.name)?;
        fence.reset()
    }

    /// Ends recording and submits to the graphics queue: waits for `wait` at
    /// COLOR_ATTACHMENT_OUTPUT, signals `signal` and `fence` when done; does not wait.
    pub fn submit(
        &mut self,
        wait: Option<&super::Semaphore>,
        signal: Option<&super::Semaphore>,
        fence: &Fence,
    ) -> VkResult<()> {
        let (device, buffer) = (&self.device, self.buffer);
        call("vkEndCommandBuffer", &self.name, || {
            // SAFETY: the buffer is in the recording state (begin() was called).
            unsafe { device.raw.end_command_buffer(buffer) }
        })?;
        let buffers = [self.buffer];
        let waits: Vec<vk::Semaphore> = wait.iter().map(|s| s.raw()).collect();
        let stages: Vec<vk::PipelineStageFlags> = wait
            .iter()
            .map(|_| vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .collect();
        let signals: Vec<vk::Semaphore> = signal.iter().map(|s| s.raw()).collect();
        // Empty lists stay null pointers (the best-practices layer warns about a pointer set
        // with a count of 0).
        let mut submit = vk::SubmitInfo::default().command_buffers(&buffers);
        if !waits.is_empty() {
            submit = submit.wait_semaphores(&waits).wait_dst_stage_mask(&stages);
        }
        if !signals.is_empty() {
            submit = submit.signal_semaphores(&signals);
        }
        let _queue = device.lock_queue();
        call("vkQueueSubmit", &self.name, || {
            // SAFETY: the fence is unsignalled (its owner resets it before recording); the
            // semaphores are live and used as the swapchain protocol requires; the queue lock
            // is held.
            unsafe { device.raw.queue_submit(device.queue, &[submit], fence.raw) }
        })
    }

    /// The pool handle (for libraries that upload through their own command buffers).
    pub fn raw_pool(&self) -> vk::CommandPool {
        self.pool
    }
}

impl Drop for CommandPool {
    fn drop(&mut self) {
        if self.device.is_hung() {
            return;
        }
        // SAFETY: submit_and_wait leaves nothing pending; the pool frees its buffer.
        unsafe { self.device.raw.destroy_command_pool(self.pool, None) };
    }
}

/// A colour or depth attachment for [`Recorder::begin_rendering`].
#[derive(Clone, Copy)]
pub struct Attachment {
    /// The view rendered to (multisampled where MSAA is on).
    pub view: vk::ImageView,
    /// Single-sample view the colour is resolved into, if any.
    pub resolve: Option<vk::ImageView>,
    /// Clear value (None: load the current contents).
    pub clear: Option<vk::ClearValue>,
}

/// Records commands into a command buffer in the recording state.
///
/// The crystal's core records through this, so a host can hand it any command buffer it owns.
pub struct Recorder<'a> {
    device: &'a Device,
    cmd: vk::CommandBuffer,
}

impl<'a> Recorder<'a> {
    /// Wraps a command buffer that another program allocated and began.
    ///
    /// # Safety
    /// `cmd` must be a primary command buffer of `device` in the recording state, not used by
    /// anything else while the recorder lives, and the host must keep the objects the recorded
    /// commands use alive until the buffer has executed.
    pub unsafe fn from_raw(device: &'a Device, cmd: vk::CommandBuffer) -> Self {
        Self { device, cmd }
    }

    /// The command buffer handle.
    pub fn raw(&self) -> vk::CommandBuffer {
        self.cmd
    }

    /// Begins dynamic rendering over `area` (the render area: what a clear clears and a
    /// resolve writes) into one colour and an optional depth attachment.
    pub fn begin_rendering(
        &mut self,
        area: vk::Rect2D,
        color: Attachment,
        depth: Option<Attachment>,
    ) {
        let color_info = {
            let mut info = vk::RenderingAttachmentInfo::default()
                .image_view(color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(if color.clear.is_some() {
                    vk::AttachmentLoadOp::CLEAR
                } else {
                    vk::AttachmentLoadOp::LOAD
                })
                .store_op(if color.resolve.is_some() {
                    vk::AttachmentStoreOp::DONT_CARE
                } else {
                    vk::AttachmentStoreOp::STORE
                })
                .clear_value(color.clear.unwrap_or_default());
            if let Some(resolve) = color.resolve {
                info = info
                    .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                    .resolve_image_view(resolve)
                    .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
            }
            info
        };
        let depth_info = depth.map(|d| {
            vk::RenderingAttachmentInfo::default()
                .image_view(d.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(if d.clear.is_some() {
                    vk::AttachmentLoadOp::CLEAR
                } else {
                    vk::AttachmentLoadOp::LOAD
                })
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .clear_value(d.clear.unwrap_or_default())
        });
        let colors = [color_info];
        let mut info = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors);
        if let Some(d) = depth_info.as_ref() {
            info = info.depth_attachment(d);
        }
        // SAFETY: the buffer is recording outside a render pass; the views are live and in the
        // layouts named above (the host's barriers put them there).
        unsafe { self.device.raw.cmd_begin_rendering(self.cmd, &info) };
    }

    /// Ends dynamic rendering.
    pub fn end_rendering(&mut self) {
        // SAFETY: matches a begin_rendering in this buffer.
        unsafe { self.device.raw.cmd_end_rendering(self.cmd) };
    }

    /// Sets the viewport and scissor to `area`.
    pub fn set_viewport_scissor(&mut self, area: vk::Rect2D) {
        self.set_guard_band_viewport(area, 1.0);
    }

    /// Sets a viewport `guard` times the size of `area`, centred on it, and a scissor of
    /// `area`: geometry drawn with a projection scaled by 1 / `guard` lands where it would
    /// with the plain viewport, but triangles crossing the area's edges stay inside the clip
    /// volume, so they need no clipping (lavapipe's tessellated path clips slowly).
    pub fn set_guard_band_viewport(&mut self, area: vk::Rect2D, guard: f32) {
        let (aw, ah) = (area.extent.width as f32, area.extent.height as f32);
        let (w, h) = (aw * guard, ah * guard);
        let viewport = vk::Viewport {
            x: area.offset.x as f32 - (w - aw) * 0.5,
            y: area.offset.y as f32 - (h - ah) * 0.5,
            width: w,
            height: h,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: plain state commands on a recording buffer; the caller keeps the viewport
        // within the device's maxViewportDimensions and viewportBoundsRange.
        unsafe {
            self.device.raw.cmd_set_viewport(self.cmd, 0, &[viewport]);
            self.device.raw.cmd_set_scissor(self.cmd, 0, &[area]);
        }
    }

    /// Sets the scissor alone (the viewport stays as it was).
    pub fn set_scissor(&mut self, area: vk::Rect2D) {
        // SAFETY: a plain state command on a recording buffer.
        unsafe { self.device.raw.cmd_set_scissor(self.cmd, 0, &[area]) };
    }

    /// Binds a graphics pipeline.
    pub fn bind_pipeline(&mut self, pipeline: &Pipeline) {
        // SAFETY: the pipeline is live; the host keeps it alive until execution.
        unsafe {
            self.device.raw.cmd_bind_pipeline(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline.raw(),
            )
        };
    }

    /// Sets the cull mode of a pipeline made with `dynamic_cull_mode`.
    pub fn set_cull_mode(&mut self, mode: vk::CullModeFlags) {
        // SAFETY: a recording command buffer; the cull mode is dynamic state of the bound
        // pipeline (core in Vulkan 1.3).
        unsafe { self.device.raw.cmd_set_cull_mode(self.cmd, mode) };
    }

    /// Pushes `bytes` at offset 0 of the layout's push-constant range.
    pub fn push_constants(&mut self, layout: &PipelineLayout, bytes: &[u8]) {
        // SAFETY: the layout's single range starts at 0 and covers `bytes` (checked by callers'
        // compile-time size assertions) for exactly the layout's stages.
        unsafe {
            self.device
                .raw
                .cmd_push_constants(self.cmd, layout.raw(), layout.stages(), 0, bytes)
        };
    }

    /// Binds `set` as descriptor set `index` of `layout` for graphics pipelines.
    pub fn bind_descriptor_set(
        &mut self,
        layout: &PipelineLayout,
        index: u32,
        set: &super::DescriptorSet,
    ) {
        // SAFETY: a recording command buffer; the set is live and of the layout's set `index`
        // (the renderer makes both from one set layout) and outlives the execution.
        unsafe {
            self.device.raw.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw(),
                index,
                &[set.raw()],
                &[],
            )
        };
    }

    /// Binds a vertex buffer at binding 0.
    pub fn bind_vertex_buffer(&mut self, buffer: &Buffer) {
        // SAFETY: the buffer is live and was created with VERTEX_BUFFER usage.
        unsafe {
            self.device
                .raw
                .cmd_bind_vertex_buffers(self.cmd, 0, &[buffer.raw()], &[0])
        };
    }

    /// Binds a 32-bit index buffer.
    pub fn bind_index_buffer(&mut self, buffer: &Buffer) {
        // SAFETY: the buffer is live and was created with INDEX_BUFFER usage.
        unsafe {
            self.device
                .raw
                .cmd_bind_index_buffer(self.cmd, buffer.raw(), 0, vk::IndexType::UINT32)
        };
    }

    /// Draws `vertices` vertices.
    pub fn draw(&mut self, vertices: u32) {
        // SAFETY: a pipeline and its inputs are bound inside rendering.
        unsafe { self.device.raw.cmd_draw(self.cmd, vertices, 1, 0, 0) };
    }

    /// Draws `indices` indices.
    pub fn draw_indexed(&mut self, indices: u32) {
        // SAFETY: a pipeline, vertex and index buffers are bound inside rendering.
        unsafe {
            self.device
                .raw
                .cmd_draw_indexed(self.cmd, indices, 1, 0, 0, 0)
        };
    }

    /// A layout transition / memory dependency on a whole single-level image.
    #[allow(clippy::too_many_arguments)]
    pub fn image_barrier(
        &mut self,
        image: &Image,
        old_layout: vk::ImageLayout,
        new_layout: vk::ImageLayout,
        src_stage: vk::PipelineStageFlags2,
        src_access: vk::AccessFlags2,
        dst_stage: vk::PipelineStageFlags2,
        dst_access: vk::AccessFlags2,
    ) {
        self.raw_image_barrier(
            image.raw(),
            image.desc().aspect,
            old_layout,
            new_layout,
            (src_stage, src_access),
            (dst_stage, dst_access),
        );
    }

    /// As [`Recorder::image_barrier`] for an image the host owns (a swapchain image).
    pub fn raw_image_barrier(
        &mut self,
        image: vk::Image,
        aspect: vk::ImageAspectFlags,
        old_layout: vk::ImageLayout,
        new_layout: vk::ImageLayout,
        src: (vk::PipelineStageFlags2, vk::AccessFlags2),
        dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barrier = vk::ImageMemoryBarrier2::default()
            .image(image)
            .subresource_range(Image::range(aspect))
            .old_layout(old_layout)
            .new_layout(new_layout)
            .src_stage_mask(src.0)
            .src_access_mask(src.1)
            .dst_stage_mask(dst.0)
            .dst_access_mask(dst.1)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED);
        let barriers = [barrier];
        let dep = vk::DependencyInfo::default().image_memory_barriers(&barriers);
        // SAFETY: synchronization2 is enabled; the image is live.
        unsafe { self.device.raw.cmd_pipeline_barrier2(self.cmd, &dep) };
    }

    /// Copies a colour image (TRANSFER_SRC_OPTIMAL) into a tightly packed buffer.
    pub fn copy_image_to_buffer(&mut self, image: &Image, buffer: &Buffer) {
        self.copy_raw_image_to_buffer(image.raw(), image.desc().extent, buffer);
    }

    /// As [`Recorder::copy_image_to_buffer`] for an image the host owns (a swapchain image) of
    /// `extent` and a 4-byte format.
    pub fn copy_raw_image_to_buffer(
        &mut self,
        image: vk::Image,
        extent: vk::Extent2D,
        buffer: &Buffer,
    ) {
        assert!(
            buffer.size() >= extent.width as u64 * extent.height as u64 * 4,
            "readback buffer too small"
        );
        let region = vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: 0,
            buffer_image_height: 0,
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_offset: vk::Offset3D::default(),
            image_extent: vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            },
        };
        // SAFETY: the image is in TRANSFER_SRC_OPTIMAL and the buffer is large enough (its
        // owner sizes it from the image's extent and format).
        unsafe {
            self.device.raw.cmd_copy_image_to_buffer(
                self.cmd,
                image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw(),
                &[region],
            )
        };
    }

    /// Makes transfer writes to `buffer` visible to the host.
    pub fn buffer_to_host_barrier(&mut self, buffer: &Buffer) {
        let barrier = vk::BufferMemoryBarrier2::default()
            .buffer(buffer.raw())
            .offset(0)
            .size(vk::WHOLE_SIZE)
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED);
        let barriers = [barrier];
        let dep = vk::DependencyInfo::default().buffer_memory_barriers(&barriers);
        // SAFETY: synchronization2 is enabled; the buffer is live.
        unsafe { self.device.raw.cmd_pipeline_barrier2(self.cmd, &dep) };
    }

    /// Resets all queries of `pool` (outside rendering).
    pub fn reset_queries(&mut self, pool: &QueryPool) {
        // SAFETY: the pool is live and no query of it is active.
        unsafe {
            self.device
                .raw
                .cmd_reset_query_pool(self.cmd, pool.raw, 0, pool.count)
        };
    }

    /// Writes a timestamp after all previous work reaches `stage`.
    pub fn write_timestamp(
        &mut self,
        pool: &QueryPool,
        index: u32,
        stage: vk::PipelineStageFlags2,
    ) {
        // SAFETY: the query was reset in this buffer; the queue supports timestamps (the
        // caller checks timestamp_valid_bits).
        unsafe {
            self.device
                .raw
                .cmd_write_timestamp2(self.cmd, stage, pool.raw, index)
        };
    }

    /// Begins query `index` of a statistics pool.
    pub fn begin_query(&mut self, pool: &QueryPool, index: u32) {
        // SAFETY: the query was reset and is not active.
        unsafe {
            self.device.raw.cmd_begin_query(
                self.cmd,
                pool.raw,
                index,
                vk::QueryControlFlags::empty(),
            )
        };
    }

    /// Ends query `index`.
    pub fn end_query(&mut self, pool: &QueryPool, index: u32) {
        // SAFETY: the query is active in this buffer.
        unsafe { self.device.raw.cmd_end_query(self.cmd, pool.raw, index) };
    }

    /// Blits `src`'s rectangle `from` (at the origin) into `dst`'s rectangle `to`, scaled with
    /// a linear filter. `src` is in TRANSFER_SRC_OPTIMAL, `dst` in TRANSFER_DST_OPTIMAL.
    pub fn blit_to_raw(&mut self, src: &Image, from: vk::Extent2D, dst: vk::Image, to: vk::Rect2D) {
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let corner = |x: i32, y: i32| vk::Offset3D { x, y, z: 0 };
        let far = |x: i32, y: i32| vk::Offset3D { x, y, z: 1 };
        let region = vk::ImageBlit {
            src_subresource: layers,
            src_offsets: [corner(0, 0), far(from.width as i32, from.height as i32)],
            dst_subresource: layers,
            dst_offsets: [
                corner(to.offset.x, to.offset.y),
                far(
                    to.offset.x + to.extent.width as i32,
                    to.offset.y + to.extent.height as i32,
                ),
            ],
        };
        // SAFETY: both images are this device's, in the layouts the caller put them in; the
        // rectangles lie within them.
        unsafe {
            self.device.raw.cmd_blit_image(
                self.cmd,
                src.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                dst,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                vk::Filter::LINEAR,
            )
        };
    }

    /// Clears all of the colour image `image` (in TRANSFER_DST_OPTIMAL) to `color`.
    pub fn clear_raw_color(&mut self, image: vk::Image, color: [f32; 4]) {
        let range = Image::range(vk::ImageAspectFlags::COLOR);
        // SAFETY: the image is this device's, in TRANSFER_DST_OPTIMAL.
        unsafe {
            self.device.raw.cmd_clear_color_image(
                self.cmd,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &vk::ClearColorValue { float32: color },
                &[range],
            )
        };
    }

    /// Opens a debug label region (shown by validation messages and capture tools).
    pub fn begin_label(&mut self, name: &str) {
        let Some(du) = self.device.debug_utils() else {
            return;
        };
        let Ok(name) = std::ffi::CString::new(name) else {
            return;
        };
        let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
        // SAFETY: debug utils is enabled on the instance; the name outlives the call.
        unsafe { du.cmd_begin_debug_utils_label(self.cmd, &label) };
    }

    /// Closes the innermost label region.
    pub fn end_label(&mut self) {
        if let Some(du) = self.device.debug_utils() {
            // SAFETY: matches a begin_label in this buffer.
            unsafe { du.cmd_end_debug_utils_label(self.cmd) };
        }
    }
}
