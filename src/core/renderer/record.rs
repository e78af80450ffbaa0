//! The recording of one frame into the host's command buffer: the push constants (with the
//! guard band that keeps lavapipe's clipping off the tessellated path), the background, then the
//! back faces and the front faces through the prepared pipelines.

use super::{CrystalRenderer, Frame, PassKey};
use crate::core::bvh::Aabb;
use crate::core::camera::Placement;
use crate::core::geometry;
use crate::core::options::Geometry;
use crate::core::push::{BackgroundPush, PushConstants};
use crate::error::Error;
use crate::vk::{vk, Recorder};
use glam::{Mat4, Vec3};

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
        let placement = self.placement(frame);
        PushConstants::placed(frame.params, &placement, (w, h), frame.view, guard)
    }
    /// Where the frame's crystal is: its camera and, for a tile, the tile's clip transform.
    fn placement(&self, frame: &Frame<'_>) -> Placement {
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
        placement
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
        if let Some(ray_tree) = ray_tree {
            // A gem's view rays can meet the crystal only inside its box's screen rectangle:
            // the pixels outside it would trace a miss and discard.
            let object_to_clip = self.placement(frame).object_to_clip;
            rec.set_scissor(screen_rectangle(
                &ray_tree.bounds,
                object_to_clip,
                frame.area,
                scissor,
            ));
        }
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

/// The pixels of `within` (a rectangle of `area`) that the box `bounds` can cover, seen through
/// `object_to_clip` with `area` as the viewport: the pixels the box's projected corners span,
/// one more on every side (for rounding), so that no pixel whose square meets the box's
/// picture is left out. `within` itself where a corner lies at or behind the camera's plane
/// (the picture is unbounded there); an empty rectangle where the box is outside `within`.
pub(super) fn screen_rectangle(
    bounds: &Aabb,
    object_to_clip: Mat4,
    area: vk::Rect2D,
    within: vk::Rect2D,
) -> vk::Rect2D {
    let (mut lo, mut hi) = (
        glam::Vec2::splat(f32::INFINITY),
        glam::Vec2::splat(f32::NEG_INFINITY),
    );
    for corner in 0..8 {
        let pick = |bit: u32, min: f32, max: f32| if corner & bit == 0 { min } else { max };
        let p = Vec3::new(
            pick(1, bounds.min.x, bounds.max.x),
            pick(2, bounds.min.y, bounds.max.y),
            pick(4, bounds.min.z, bounds.max.z),
        );
        let clip = object_to_clip * p.extend(1.0);
        if clip.w <= 1e-6 || !clip.is_finite() {
            return within;
        }
        let ndc = glam::Vec2::new(clip.x, clip.y) / clip.w;
        let pixel = glam::Vec2::new(area.offset.x as f32, area.offset.y as f32)
            + (ndc * 0.5 + 0.5)
                * glam::Vec2::new(area.extent.width as f32, area.extent.height as f32);
        lo = lo.min(pixel);
        hi = hi.max(pixel);
    }
    let (x0, y0) = (within.offset.x as f64, within.offset.y as f64);
    let (x1, y1) = (
        x0 + within.extent.width as f64,
        y0 + within.extent.height as f64,
    );
    let left = (lo.x.floor() as f64 - 1.0).clamp(x0, x1);
    let top = (lo.y.floor() as f64 - 1.0).clamp(y0, y1);
    let right = (hi.x.ceil() as f64 + 1.0).clamp(left, x1);
    let bottom = (hi.y.ceil() as f64 + 1.0).clamp(top, y1);
    vk::Rect2D {
        offset: vk::Offset2D {
            x: left as i32,
            y: top as i32,
        },
        extent: vk::Extent2D {
            width: (right - left) as u32,
            height: (bottom - top) as u32,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: i32, y: i32, w: u32, h: u32) -> vk::Rect2D {
        vk::Rect2D {
            offset: vk::Offset2D { x, y },
            extent: vk::Extent2D {
                width: w,
                height: h,
            },
        }
    }

    fn unit_box() -> Aabb {
        Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        }
    }

    #[test]
    fn the_rectangle_holds_every_pixel_a_ray_into_the_box_passes() {
        let area = rect(10, 20, 200, 100);
        let projection = Mat4::perspective_rh(0.8, 2.0, 0.1, 100.0);
        let view = Mat4::look_at_rh(Vec3::new(0.7, 0.4, 6.0), Vec3::ZERO, Vec3::Y);
        let object_to_clip = projection * view;
        let r = screen_rectangle(&unit_box(), object_to_clip, area, area);
        assert!(r.extent.width > 0 && r.extent.width < 200, "{r:?}");
        assert!(r.extent.height > 0 && r.extent.height < 100, "{r:?}");
        // Points inside the box land inside the rectangle, points whose pixel is outside it
        // miss the box.
        let mut state = 1u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        for _ in 0..10_000 {
            let p = Vec3::new(next(), next(), next());
            let clip = object_to_clip * p.extend(1.0);
            let x = area.offset.x as f32 + (clip.x / clip.w * 0.5 + 0.5) * 200.0;
            let y = area.offset.y as f32 + (clip.y / clip.w * 0.5 + 0.5) * 100.0;
            assert!(
                x >= r.offset.x as f32 + 0.5
                    && x <= (r.offset.x + r.extent.width as i32) as f32 - 0.5,
                "{x} {r:?}"
            );
            assert!(
                y >= r.offset.y as f32 + 0.5
                    && y <= (r.offset.y + r.extent.height as i32) as f32 - 0.5,
                "{y} {r:?}"
            );
        }
    }

    #[test]
    fn a_box_behind_the_camera_plane_keeps_the_whole_scissor_and_one_outside_gets_none() {
        let area = rect(0, 0, 64, 64);
        let piece = rect(0, 16, 64, 16);
        let projection = Mat4::perspective_rh(0.8, 1.0, 0.1, 100.0);
        // The camera inside the box: a corner behind it.
        let inside = projection * Mat4::look_at_rh(Vec3::ZERO, Vec3::Z, Vec3::Y);
        assert_eq!(screen_rectangle(&unit_box(), inside, area, piece), piece);
        // The box far to the right of the view: nothing of the piece.
        let aside = projection
            * Mat4::look_at_rh(
                Vec3::new(-30.0, 0.0, 5.0),
                Vec3::new(-30.0, 0.0, 0.0),
                Vec3::Y,
            );
        let r = screen_rectangle(&unit_box(), aside, area, piece);
        assert_eq!(r.extent.width * r.extent.height, 0, "{r:?}");
        assert!(r.offset.x >= 0 && r.offset.x <= 64 && r.offset.y >= 16 && r.offset.y <= 32);
    }
}
