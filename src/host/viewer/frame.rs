//! One frame: acquire, record the crystal and the panel, submit, present, recreate when
//! stale.

use super::input::ScriptPhase;
use super::scale::{preview_params, FrameQuality, TARGET_FRAME_MS};
use super::{Viewer, FRAMES_IN_FLIGHT};
use crate::core::options::Geometry;
use crate::core::renderer::Frame;
use crate::error::Error;
use crate::vk::{vk, Acquired, Attachment, Buffer, MemoryLocation};
use std::time::Instant;

impl Viewer {
    pub(super) fn draw(&mut self) -> Result<(), Error> {
        if self.recreate {
            self.recreate_swapchain()?;
        }
        if self.size.0 == 0 || self.size.1 == 0 {
            self.zero_size_skips += 1;
            // Minimised: nothing to draw until the window comes back (a resize says when).
            self.dirty = false;
            return Ok(());
        }
        if self.capture_frame == Some(self.frames + 1) {
            self.request_capture();
        }
        let mut egui_output = self.run_panel();
        self.dirty = false;
        self.egui_repaint_at = egui_output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .and_then(|v| Instant::now().checked_add(v.repaint_delay));
        self.egui_state
            .handle_platform_output(&self.window, egui_output.platform_output.clone());
        // Texture changes wait here until a frame is actually recorded.
        for (id, deltas) in egui_output.textures_delta.set.drain() {
            self.pending_textures
                .extend(deltas.into_iter().map(|d| (id, d)));
        }
        self.pending_free
            .extend(egui_output.textures_delta.free.drain());
        egui_output.textures_delta.clear();

        // Pipelines and meshes are made before an image is acquired, so that a frame given up
        // leaves no acquired image and no signalled semaphore behind.
        let extent = self.swapchain.as_ref().expect("swapchain").extent();
        let mut params = self.params.clone();
        let area = self.view_area(extent);
        // While the user interacts a frame may be a preview (scale.rs): smaller, with fewer
        // triangles, blitted over the view. A screenshot is always the full picture.
        // What the frames done so far cost (a driver whose present waits for the frame has
        // finished each by now), and a full frame still on the device has cost at least its
        // time there so far.
        self.read_finished_slots();
        let now = Instant::now();
        for slot in &self.slots {
            if let (Some(FrameQuality::Full), Some(at)) = (slot.timed, slot.submitted_at) {
                let ms = now.duration_since(at).as_secs_f64() * 1e3;
                if slot.fence_pending && ms > TARGET_FRAME_MS && !slot.fence.is_signaled() {
                    self.render_scale.full_frame_running(ms);
                }
            }
        }
        let mut quality = self.render_scale.begin_frame(now);
        if self.screenshot_next.is_some() {
            self.render_scale.override_full();
            quality = FrameQuality::Full;
        }
        let preview = match quality {
            FrameQuality::Preview(scale) => {
                preview_params(&mut params, self.geometry);
                let has_image = self.targets.as_ref().is_some_and(|t| t.preview.is_some());
                has_image.then(|| vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent: vk::Extent2D {
                        width: ((area.extent.width as f32 * scale).round() as u32).max(1),
                        height: ((area.extent.height as f32 * scale).round() as u32).max(1),
                    },
                })
            }
            FrameQuality::Full => None,
        };
        let frame = Frame {
            view: self.view,
            geometry: Some(self.geometry),
            area: preview.unwrap_or(area),
            ..Frame::new(&params, extent)
        };
        // Previews draw with the one-sample renderer where there is one.
        let one_sample = preview.is_some()
            && self.preview_renderer.is_some()
            && self
                .targets
                .as_ref()
                .is_some_and(|t| t.preview_depth.is_some());
        let prepared = match (&mut self.preview_renderer, one_sample) {
            (Some(r), true) => r.prepare(&frame),
            _ => self.renderer.prepare(&frame),
        };
        match prepared {
            Ok(()) => {}
            // A runtime failure ends the viewer.
            Err(e @ Error::Vulkan(_)) => return Err(e),
            Err(e) => {
                // A value the device cannot take (e.g. a tessellation level) or an environment
                // file that cannot be read: say so, go back to what worked, go on.
                self.message = Some((true, e.to_string()));
                self.params.tessellation = self.params.tessellation.min(self.max_tessellation());
                if self.renderer.environment_source() != Some(&self.params.environment) {
                    self.params.environment = self
                        .renderer
                        .environment_source()
                        .cloned()
                        .unwrap_or_default();
                }
                return Ok(());
            }
        }

        let slot_index = self.slot;
        if self.slots[slot_index].fence_pending {
            self.slots[slot_index].fence.wait()?;
        }
        self.finish_slot(slot_index)?;

        let swapchain = self.swapchain.as_ref().expect("swapchain");
        let (index, suboptimal) =
            match swapchain.acquire(&self.slots[slot_index].image_available)? {
                Acquired::Image { index, suboptimal } => (index, suboptimal),
                Acquired::OutOfDate => {
                    self.recreate = true;
                    return Ok(());
                }
            };
        let image = swapchain.images()[index as usize];
        let view_handle = swapchain.views()[index as usize];

        // egui textures and meshes.
        let primitives = self
            .egui_ctx
            .tessellate(egui_output.shapes, egui_output.pixels_per_point);
        let egui_renderer = self.egui_renderer.as_mut().expect("egui renderer");
        let (queue, _) = self.device.queue();
        for (id, delta) in self.pending_textures.drain(..) {
            egui_renderer
                .set_texture(queue, self.slots[slot_index].pool.raw_pool(), id, &delta)
                .map_err(|e| Error::Unsupported(format!("egui texture upload: {e}")))?;
        }

        let keep = (self.geometry == Geometry::Mesh).then_some(self.params.tessellation);
        self.renderer.release_meshes_when_idle(keep)?;
        self.renderer.release_environments_when_idle()?;
        if let Some(r) = &mut self.preview_renderer {
            r.release_meshes_when_idle(keep)?;
            r.release_environments_when_idle()?;
        }
        let capture_path = self.screenshot_next.take();
        let capture = match &capture_path {
            Some(_) if swapchain.can_copy() => Some(Buffer::new(
                &self.device,
                "screenshot readback",
                extent.width as u64 * extent.height as u64 * 4,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?),
            Some(_) => {
                self.message = Some((true, "this swapchain cannot be copied from".into()));
                None
            }
            None => None,
        };

        // A RenderDoc capture brackets the frame's recording, submission and present.
        let frame_capture = match self.capture_next.take() {
            Some(path) => match crate::host::frame_capture::FrameCapture::new(&path) {
                Ok(c) => {
                    c.start("vkcrystal view");
                    Some(c)
                }
                Err(e) => {
                    self.message = Some((true, format!("capture: {e}")));
                    None
                }
            },
            None => None,
        };
        let targets = self.targets.as_ref().expect("targets");
        let slot = &mut self.slots[slot_index];
        let recorded = {
            use vk::{AccessFlags2 as A, ImageLayout as L, PipelineStageFlags2 as S};
            let mut rec = slot.pool.begin()?;
            if let Some(timer) = &slot.timer {
                rec.reset_queries(timer);
                rec.write_timestamp(timer, 0, S::TOP_OF_PIPE);
            }
            let color_stage = (
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
            );
            let [r, g, b] = self.params.background_bottom.to_linear();
            let recorded = match (preview, targets.preview.as_ref()) {
                (Some(rect), Some(preview_image)) => {
                    // The previous frame's blit read the preview image.
                    rec.image_barrier(
                        preview_image,
                        L::UNDEFINED,
                        L::COLOR_ATTACHMENT_OPTIMAL,
                        S::BLIT | S::COLOR_ATTACHMENT_OUTPUT,
                        A::NONE,
                        S::COLOR_ATTACHMENT_OUTPUT,
                        A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
                    );
                    rec.begin_label("crystal preview");
                    let (renderer, msaa, depth) =
                        match (&self.preview_renderer, &targets.preview_depth, one_sample) {
                            (Some(r), Some(depth), true) => (r, None, depth),
                            _ => (&self.renderer, targets.msaa.as_ref(), &targets.depth),
                        };
                    crate::host::target::begin_crystal_rendering(
                        &mut rec,
                        crate::host::target::whole(rect.extent),
                        msaa,
                        preview_image.view(),
                        depth,
                        [r, g, b, 1.0],
                    );
                    let recorded = renderer.record(&mut rec, &frame);
                    rec.end_rendering();
                    rec.end_label();
                    rec.begin_label("preview upscale");
                    rec.image_barrier(
                        preview_image,
                        L::COLOR_ATTACHMENT_OPTIMAL,
                        L::TRANSFER_SRC_OPTIMAL,
                        S::COLOR_ATTACHMENT_OUTPUT,
                        A::COLOR_ATTACHMENT_WRITE,
                        S::BLIT,
                        A::TRANSFER_READ,
                    );
                    rec.raw_image_barrier(
                        image,
                        vk::ImageAspectFlags::COLOR,
                        L::UNDEFINED,
                        L::TRANSFER_DST_OPTIMAL,
                        (S::COLOR_ATTACHMENT_OUTPUT, A::NONE),
                        (S::CLEAR | S::BLIT, A::TRANSFER_WRITE),
                    );
                    // Beside the view (the panel's side) the window gets the background's
                    // colour, as the full frame's clear gives it.
                    if area.extent != extent {
                        rec.clear_raw_color(image, [r, g, b, 1.0]);
                        rec.raw_image_barrier(
                            image,
                            vk::ImageAspectFlags::COLOR,
                            L::TRANSFER_DST_OPTIMAL,
                            L::TRANSFER_DST_OPTIMAL,
                            (S::CLEAR, A::TRANSFER_WRITE),
                            (S::BLIT, A::TRANSFER_WRITE),
                        );
                    }
                    rec.blit_to_raw(preview_image, rect.extent, image, area);
                    rec.raw_image_barrier(
                        image,
                        vk::ImageAspectFlags::COLOR,
                        L::TRANSFER_DST_OPTIMAL,
                        L::COLOR_ATTACHMENT_OPTIMAL,
                        (S::BLIT, A::TRANSFER_WRITE),
                        color_stage,
                    );
                    rec.end_label();
                    recorded
                }
                _ => {
                    rec.raw_image_barrier(
                        image,
                        vk::ImageAspectFlags::COLOR,
                        L::UNDEFINED,
                        L::COLOR_ATTACHMENT_OPTIMAL,
                        (S::COLOR_ATTACHMENT_OUTPUT, A::NONE),
                        color_stage,
                    );
                    rec.begin_label("crystal");
                    crate::host::target::begin_crystal_rendering(
                        &mut rec,
                        crate::host::target::whole(extent),
                        targets.msaa.as_ref(),
                        view_handle,
                        &targets.depth,
                        [r, g, b, 1.0],
                    );
                    let recorded = self.renderer.record(&mut rec, &frame);
                    rec.end_rendering();
                    rec.end_label();
                    recorded
                }
            };

            let copy = |rec: &mut crate::vk::Recorder<'_>, buffer: &Buffer| {
                rec.begin_label("screenshot readback");
                rec.raw_image_barrier(
                    image,
                    vk::ImageAspectFlags::COLOR,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    L::TRANSFER_SRC_OPTIMAL,
                    (S::COLOR_ATTACHMENT_OUTPUT, A::COLOR_ATTACHMENT_WRITE),
                    (S::COPY, A::TRANSFER_READ),
                );
                rec.copy_raw_image_to_buffer(image, extent, buffer);
                rec.buffer_to_host_barrier(buffer);
                rec.raw_image_barrier(
                    image,
                    vk::ImageAspectFlags::COLOR,
                    L::TRANSFER_SRC_OPTIMAL,
                    L::COLOR_ATTACHMENT_OPTIMAL,
                    (S::COPY, A::TRANSFER_READ),
                    color_stage,
                );
                rec.end_label();
            };
            if let Some(buffer) = capture.as_ref().filter(|_| !self.screenshot_with_panel) {
                copy(&mut rec, buffer); // the frame without the panel
            }

            rec.begin_label("panel");
            rec.begin_rendering(
                crate::host::target::whole(extent),
                Attachment {
                    view: view_handle,
                    resolve: None,
                    clear: None,
                },
                None,
            );
            rec.set_viewport_scissor(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            });
            let egui_result = egui_renderer.cmd_draw(
                rec.raw(),
                extent,
                egui_output.pixels_per_point,
                &primitives,
            );
            rec.end_rendering();
            rec.end_label();
            if let Some(buffer) = capture.as_ref().filter(|_| self.screenshot_with_panel) {
                copy(&mut rec, buffer);
            }
            rec.raw_image_barrier(
                image,
                vk::ImageAspectFlags::COLOR,
                L::COLOR_ATTACHMENT_OPTIMAL,
                L::PRESENT_SRC_KHR,
                color_stage,
                (S::NONE, A::NONE),
            );
            if let Some(timer) = &slot.timer {
                rec.write_timestamp(timer, 1, S::BOTTOM_OF_PIPE);
            }
            recorded.and(egui_result.map_err(|e| Error::Unsupported(format!("egui draw: {e}"))))
        };
        slot.fence.reset()?;
        slot.fence_pending = false;
        slot.pool.submit(
            Some(&slot.image_available),
            Some(swapchain.render_finished(index)),
            &slot.fence,
        )?;
        slot.fence_pending = true;
        slot.timed = Some(quality);
        slot.submitted_at = Some(Instant::now());
        slot.free_textures = std::mem::take(&mut self.pending_free);
        if let (Some(buffer), Some(path)) = (capture, capture_path) {
            // The 3D view alone, unless the panel is wanted too.
            let keep = if self.screenshot_with_panel {
                vk::Rect2D {
                    offset: vk::Offset2D::default(),
                    extent,
                }
            } else {
                area
            };
            slot.capture = Some((buffer, extent, swapchain.format(), keep, path));
        }
        let presented = swapchain.present(index);
        if let Some(c) = frame_capture {
            self.message = Some(match c.finish() {
                Ok(w) => (
                    false,
                    format!("captured {} ({} bytes)", w.path.display(), w.bytes),
                ),
                Err(e) => (true, format!("capture: {e}")),
            });
        }
        let stale = presented?;
        if stale || suboptimal {
            self.recreate = true;
        }
        recorded?;

        self.slot = (self.slot + 1) % FRAMES_IN_FLIGHT;
        self.frames += 1;
        let now = Instant::now();
        self.frame_times
            .push_back((now - self.last_frame).as_secs_f64());
        self.last_frame = now;
        if self.frame_times.len() > 60 {
            self.frame_times.pop_front();
        }
        if self.frames == 1 {
            eprintln!("vkcrystal view: first frame");
            self.first_frame_at = Some(now);
            self.memory_at_first_frame = super::app::live_memory(&self.device);
        }
        if self.exit_after.is_some_and(|n| self.frames >= n) {
            self.request_exit();
        }
        self.finish_script(now, quality);
        if self.exit_requested && self.screenshot_next.is_none() {
            // The exit screenshot (if any) was submitted this frame: wait and save it.
            self.wait_frames()?;
            for i in 0..FRAMES_IN_FLIGHT {
                self.finish_slot(i)?;
            }
            self.exit_now = true;
        }
        Ok(())
    }

    /// After the scripted drag's release, the first full-quality frame ends it: its report,
    /// then the exit (with the exit screenshot, if any).
    fn finish_script(&mut self, now: Instant, quality: FrameQuality) {
        let Some(script) = self.script.as_mut() else {
            return;
        };
        if let ScriptPhase::Dragging { .. } = script.phase {
            script.scales.push(match quality {
                FrameQuality::Full => 1.0,
                FrameQuality::Preview(s) => s,
            });
        }
        let ScriptPhase::Released { at } = script.phase else {
            return;
        };
        if script.done || quality != FrameQuality::Full {
            return;
        }
        script.done = true;
        let (frames, seconds) = script.drag;
        let mut scales = script.scales.clone();
        scales.sort_by(f32::total_cmp);
        let median = scales.get(scales.len() / 2).copied().unwrap_or(1.0);
        let previews = scales.iter().filter(|&&s| s < 1.0).count();
        let first = script.scales.first().copied().unwrap_or(1.0);
        eprintln!(
            "vkcrystal view: scripted drag: {frames} frames in {seconds:.2} s ({:.1} frames/s); \
             {previews} previews, median render scale {median:.3}, the first {first:.3}; full \
             quality {:.0} ms after the release; camera yaw {} pitch {}",
            frames as f64 / seconds.max(1e-9),
            now.duration_since(at).as_secs_f64() * 1e3,
            self.params.camera_yaw,
            self.params.camera_pitch,
        );
        self.request_exit();
    }

    /// Reads the device time of the frames that have finished (their fences signalled).
    fn read_finished_slots(&mut self) {
        for i in 0..self.slots.len() {
            let slot = &self.slots[i];
            if slot.fence_pending && slot.timed.is_some() && slot.fence.is_signaled() {
                if let Err(e) = self.finish_slot(i) {
                    log::warn!("finishing frame slot {i}: {e}");
                }
            }
        }
    }

    /// At rest: reads the device time of frames that have finished (so that an interaction
    /// starting now knows what a full frame costs) and makes the previews' pipelines for the
    /// current view, so that the first preview does not wait for them.
    pub(super) fn idle_work(&mut self) {
        self.read_finished_slots();
        if self.frames == 0 {
            return;
        }
        let Some(preview_renderer) = self.preview_renderer.as_mut() else {
            return;
        };
        let Some(swapchain) = self.swapchain.as_ref() else {
            return;
        };
        let extent = swapchain.extent();
        let mut params = self.params.clone();
        preview_params(&mut params, self.geometry);
        // Once per state: an idle window wakes ten times a second and must cost nothing.
        let state = (params, self.view, self.geometry);
        if self.previews_prepared.as_ref() == Some(&state) {
            return;
        }
        let frame = Frame {
            view: state.1,
            geometry: Some(state.2),
            ..Frame::new(&state.0, extent)
        };
        // A failure here is the next preview's to report.
        let _ = preview_renderer.prepare(&frame);
        self.previews_prepared = Some(state);
    }
}
