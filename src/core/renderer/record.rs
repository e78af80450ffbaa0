//! The recording of one frame into the host's command buffer: the push constants (with the
//! guard band that keeps lavapipe's clipping off the tessellated path), the background, then the
//! back faces and the front faces through the prepared pipelines.

use super::{CrystalRenderer, Frame, PassKey};
use crate::core::camera::Placement;
use crate::core::geometry;
use crate::core::options::Geometry;
use crate::core::push::{BackgroundPush, PushConstants};
use crate::error::Error;
use crate::vk::{vk, Recorder};

/// How many times larger than the image the crystal's viewport is (where the device allows).
pub const GUARD_BAND: f32 = 3.0;

impl CrystalRenderer {
    /// The guard band factor for `area`: as close to [`GUARD_BAND`] as the device's viewport
    /// limits allow around it, at least 1.
    pub(super) fn guard_band(&self, area: vk::Rect2D) -> f32 {
        let info = self.device.info();
        let [lo, hi] = info.viewport_bounds;
        let fits = |offset: i32, size: u32, max: u32| {
            let g = GUARD_BAND.min(max as f32 / size.max(1) as f32);
            let half = (g - 1.0) * size as f32 * 0.5;
            let start = offset as f32 - half;
            if start >= lo && start + g * size as f32 <= hi {
                g
            } else {
                1.0
            }
        };
        fits(area.offset.x, area.extent.width, info.max_viewport[0])
            .min(fits(
                area.offset.y,
                area.extent.height,
                info.max_viewport[1],
            ))
            .max(1.0)
    }
    /// The push constants the frame's crystal is drawn with.
    pub fn push_constants(&self, frame: &Frame<'_>) -> PushConstants {
        self.push_constants_with(frame, self.guard_band(frame.area))
    }
    pub(super) fn push_constants_with(&self, frame: &Frame<'_>, guard: f32) -> PushConstants {
        let (w, h) = (frame.area.extent.width, frame.area.extent.height);
        let whole = frame.tile.map_or(frame.area.extent, |t| t.full);
        let aspect = whole.width as f32 / whole.height.max(1) as f32;
        let mut placement = Placement::of(
            &frame.camera,
            frame.params,
            aspect,
            self.options.reverse_z(),
        );
        if let Some(tile) = &frame.tile {
            placement.object_to_clip =
                tile.clip_transform(frame.area.extent) * placement.object_to_clip;
        }
        PushConstants::placed(frame.params, &placement, (w, h), frame.view, guard)
    }
    /// Records the frame into `cmd`: viewport, scissor, cull mode, pipelines, push constants
    /// and draws (the sky gradient, or a gem's environment, first if `frame.background`; then
    /// the crystal's back faces and front faces, or a gem's full-screen triangle, each pixel
    /// tracing its view ray and writing the hit's depth), inside the host's rendering scope. It leaves the viewport and
    /// scissor set to `frame.area` and the last pipeline bound. Nothing is recorded when it
    /// returns an error (call [`CrystalRenderer::prepare`] for the frame first).
    ///
    /// # Safety
    /// - `cmd` is a command buffer of the renderer's device in the recording state, inside a
    ///   dynamic rendering scope (or the render pass subpass) whose attachments match
    ///   [`CrystalRenderer::options`], and `frame.area` lies within its render area.
    /// - The renderer outlives the execution of `cmd` (do not drop it, or call
    ///   [`CrystalRenderer::release_unused_meshes`], until the host has waited for it).
    /// - `cmd` is not used from another thread during the call.
    #[allow(unsafe_code)] // a contract the host holds (# Safety)
    pub unsafe fn cmd_draw(&self, cmd: vk::CommandBuffer, frame: &Frame<'_>) -> Result<(), Error> {
        // SAFETY: forwarded from the caller's contract.
        let mut rec = unsafe { Recorder::from_raw(&self.device, cmd) };
        self.record(&mut rec, frame)
    }
    /// Whether `frame` traces its pixels (a gem's full-screen pass, whose pixels cost far more
    /// than the report's model's: a host may draw it in pieces, [`Frame::piece`]).
    pub fn traces(&self, frame: &Frame<'_>) -> bool {
        PassKey::of(
            frame,
            self.geometry(frame),
            self.shading,
            self.uses_host_environment(),
        )
        .gem
    }

    /// Records the frame through a recorder of vkcrystal's own hosts (see
    /// [`CrystalRenderer::cmd_draw`]).
    pub(crate) fn record(&self, rec: &mut Recorder<'_>, frame: &Frame<'_>) -> Result<(), Error> {
        self.check(frame)?;
        let geometry = self.geometry(frame);
        let image = self.uses_host_environment();
        let key = PassKey::of(frame, geometry, self.shading, image);
        let Some(passes) = self.passes.iter().find(|p| p.key == key) else {
            return Err(Error::Usage(
                "CrystalRenderer::prepare was not called for this frame's geometry, view and \
                 colour mode"
                    .into(),
            ));
        };
        let mesh = match geometry {
            // A gem draws one full-screen triangle.
            _ if key.gem => None,
            Geometry::Tessellated => None,
            Geometry::Mesh => {
                let level = frame.params.tessellation;
                let Some(mesh) = self.meshes.iter().find(|m| m.level == level) else {
                    return Err(Error::Usage(format!(
                        "CrystalRenderer::prepare was not called for the mesh path at level \
                         {level}"
                    )));
                };
                Some(mesh)
            }
        };
        let guard = self.guard_band(frame.area);
        // Every draw is cut to the frame's piece (the viewport stays the area's).
        let scissor = frame.piece.unwrap_or(frame.area);
        let push = self.push_constants_with(frame, guard);
        let environment_background = self.environment_background[usize::from(image)].as_ref();
        let layout = self.layout_of(key.image);
        let environment = if key.gem {
            let (Some(environment), true) = (
                self.environments.last(),
                environment_background.is_some() || !frame.background,
            ) else {
                return Err(Error::Usage(
                    "CrystalRenderer::prepare was not called for this gem frame".into(),
                ));
            };
            Some(environment)
        } else {
            None
        };

        // The gem's ray tree, of this frame's shape.
        let ray_tree = if key.gem {
            let shape = crate::core::optics::Shape::of(frame.params);
            let tree = self.ray_trees.last().filter(|t| t.shape == shape);
            Some(tree.ok_or_else(|| {
                Error::Usage(
                    "CrystalRenderer::prepare was not called for this gem frame's shape".into(),
                )
            })?)
        } else {
            None
        };

        rec.begin_label("vkcrystal");
        if let (Some(environment), true) = (environment, frame.background) {
            rec.begin_label("environment");
            rec.set_guard_band_viewport(frame.area, guard);
            rec.set_scissor(scissor);
            rec.bind_pipeline(environment_background.expect("checked"));
            rec.bind_descriptor_set(layout, 0, &environment.set);
            rec.push_constants(layout, push.bytes());
            rec.draw(3);
            rec.end_label();
        } else if frame.background {
            rec.begin_label("background");
            rec.set_viewport_scissor(frame.area);
            rec.set_scissor(scissor);
            rec.bind_pipeline(&self.background);
            rec.push_constants(
                &self.background_layout,
                bytemuck::bytes_of(&BackgroundPush::new(
                    frame.params,
                    frame
                        .tile
                        .map_or([0.0, 1.0], |t| t.rows(frame.area.extent.height)),
                )),
            );
            rec.draw(3);
            rec.end_label();
        }

        // A guard band keeps triangles that cross the area's edges out of the clipper.
        rec.set_guard_band_viewport(frame.area, guard);
        rec.set_scissor(scissor);
        let draw_geometry = |rec: &mut Recorder<'_>| match mesh {
            // A gem's pixels: one full-screen triangle, no vertex buffer.
            _ if key.gem => rec.draw(3),
            None => {
                rec.bind_vertex_buffer(&self.patches);
                rec.draw(geometry::ICOSAHEDRON_FACES.len() as u32 * 3);
            }
            Some(mesh) => {
                rec.bind_vertex_buffer(&mesh.vertices);
                rec.bind_index_buffer(&mesh.indices);
                rec.draw_indexed(mesh.index_count);
            }
        };
        rec.bind_pipeline(&passes.pipeline);
        if let Some(environment) = environment {
            rec.bind_descriptor_set(layout, 0, &environment.set);
        }
        if let Some(ray_tree) = ray_tree {
            rec.bind_descriptor_set(layout, 1, &ray_tree.set);
        }
        rec.push_constants(layout, push.bytes());
        for (label, cull_mode) in passes.draws {
            rec.begin_label(label);
            rec.set_cull_mode(*cull_mode);
            draw_geometry(rec);
            rec.end_label();
        }
        rec.set_viewport_scissor(frame.area);
        rec.end_label();
        Ok(())
    }
}
