//! [`Frame`]: one draw's input (the properties, the area, the camera, the view, the geometry
//! path, the background), and [`Tile`], a part of a larger image.

use crate::core::camera::Camera;
use crate::core::options::Geometry;
use crate::core::params::CrystalParams;
use crate::core::push::View;
use crate::vk::vk;

/// One frame's input to [`CrystalRenderer::cmd_draw`](super::CrystalRenderer::cmd_draw).
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The properties.
    pub params: &'a CrystalParams,
    /// Where in the target to draw (viewport and scissor), in pixels.
    pub area: vk::Rect2D,
    /// The orbit camera of the properties, or the host's camera and model transform.
    pub camera: Camera,
    /// What to show.
    pub view: View,
    /// Which geometry path; None: the device's best ([`Geometry::for_device`]: tessellated
    /// where the host enabled `tessellationShader`, else the mesh path).
    pub geometry: Option<Geometry>,
    /// Draw the sky gradient first, over the whole area (false: what the host drew, or its
    /// clear colour, stays behind the crystal).
    pub background: bool,
    /// Draw only one tile of a larger image into `area` (None: the whole image is `area`).
    pub tile: Option<Tile>,
    /// Draw only the pixels of this rectangle of the target, which lies within `area` (the
    /// scissor; None: the whole area). The crystal is placed as without it, so the pieces of a
    /// frame drawn one by one, in separate submissions, give exactly the pixels of the frame
    /// drawn at once: how the headless host traces a gem's long frame in pieces, checking for
    /// an interruption between them.
    pub piece: Option<vk::Rect2D>,
}

/// One tile of an image larger than the frame's area: the crystal, its tessellation and the
/// sky gradient are placed as in the whole image, and `area` shows the rectangle of it that
/// starts at `origin` and has the area's size. Tiles of one image put side by side give the
/// image one render of the whole would give, up to the rasterizer's rounding along triangle
/// edges (how `--supersample` renders images larger than the target it holds at once).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tile {
    /// The whole image, in pixels.
    pub full: vk::Extent2D,
    /// The tile's top-left pixel in the whole image.
    pub origin: vk::Offset2D,
}

impl Tile {
    /// The clip-space transform from the whole image to a tile of `size` pixels: scales and
    /// shifts x and y so that the tile's rectangle becomes the whole of clip space.
    pub fn clip_transform(&self, size: vk::Extent2D) -> glam::Mat4 {
        let axis = |full: u32, origin: i32, size: u32| {
            let scale = full as f32 / size.max(1) as f32;
            (
                scale,
                scale - 2.0 * origin as f32 / size.max(1) as f32 - 1.0,
            )
        };
        let (sx, tx) = axis(self.full.width, self.origin.x, size.width);
        let (sy, ty) = axis(self.full.height, self.origin.y, size.height);
        glam::Mat4::from_cols(
            glam::Vec4::new(sx, 0.0, 0.0, 0.0),
            glam::Vec4::new(0.0, sy, 0.0, 0.0),
            glam::Vec4::Z,
            glam::Vec4::new(tx, ty, 0.0, 1.0),
        )
    }

    /// The tile's rows as a part of the whole image's height: (first, count) / height, for the
    /// sky gradient.
    pub(super) fn rows(&self, height: u32) -> [f32; 2] {
        let full = self.full.height.max(1) as f32;
        [self.origin.y as f32 / full, height as f32 / full]
    }
}

impl<'a> Frame<'a> {
    /// The shaded crystal of `params` filling `extent` (from its top-left corner), seen by the
    /// orbit camera, over the sky gradient, on the device's best geometry path.
    pub fn new(params: &'a CrystalParams, extent: vk::Extent2D) -> Self {
        Self {
            params,
            area: vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            },
            camera: Camera::Orbit,
            view: View::Shaded,
            geometry: None,
            background: true,
            tile: None,
            piece: None,
        }
    }
}
