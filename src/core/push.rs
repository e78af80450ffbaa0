//! The push-constant blocks, mirrored once from `shaders/include/push_constants.glsl` and
//! `shaders/include/background_push.glsl`. A test checks these offsets against the compiled
//! SPIR-V.

use crate::core::camera::{OrbitCamera, Placement};
use crate::core::pack::{oct_encode, pack_half2x16, pack_unorm2x16};
use crate::core::params::{CrystalParams, Optics};
use bytemuck::{Pod, Zeroable};

/// What the fragment stage shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// The lit crystal.
    #[default]
    Shaded,
    /// The report's Figure 2a: F1 as grey levels on the undisplaced sphere.
    Noise,
    /// Surface normals as colours (x, y, z to r, g, b).
    Normals,
    /// The triangles as lines (needs `fillModeNonSolid`).
    Wireframe,
}

impl View {
    /// All views.
    pub const ALL: [View; 4] = [View::Shaded, View::Noise, View::Normals, View::Wireframe];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            View::Shaded => "shaded",
            View::Noise => "noise",
            View::Normals => "normals",
            View::Wireframe => "wireframe",
        }
    }

    /// Whether the view shows data (F1, normals) rather than colour: its pixels are values a
    /// program reads back, so edges should average them as numbers, not as light (the
    /// headless renderer then draws into a UNORM target, the shaders encoding the bytes).
    pub fn is_data(self) -> bool {
        matches!(self, View::Noise | View::Normals)
    }
}

/// The crystal's push constants: 128 bytes, `std430` as in the GLSL block.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct PushConstants {
    /// Object (unit sphere at the origin) to clip space, column major.
    pub view_proj: [[f32; 4]; 4],
    /// Camera position, object space.
    pub camera_pos: [f32; 3],
    /// Cells per unit radius.
    pub cell_density: f32,
    /// Radii per cell unit of edge distance.
    pub displacement: f32,
    /// Towards the light, octahedral snorm 2x16.
    pub light_dir_oct: u32,
    /// Noise seed.
    pub seed: u32,
    /// The highest tessellation level.
    pub tess_level: u32,
    /// sRGB unorm 4x8.
    pub main_color: u32,
    /// sRGB unorm 4x8.
    pub base_color: u32,
    /// sRGB unorm 4x8.
    pub specular_color: u32,
    /// sRGB unorm 4x8.
    pub light_color: u32,
    /// sRGB unorm 4x8.
    pub ambient_color: u32,
    /// unorm 2x16: colour blend, transparency.
    pub blend_transparency: u32,
    /// half 2x16: specular power, translucency.
    pub power_translucency: u32,
    /// The render area in pixels: width in the low 16 bits, height in the high 16 bits.
    pub viewport: u32,
}

const _: () = assert!(std::mem::size_of::<PushConstants>() == 128);

/// The background pass's push constants.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct BackgroundPush {
    /// Top of the gradient, sRGB unorm 4x8.
    pub top_color: u32,
    /// Bottom of the gradient, sRGB unorm 4x8.
    pub bottom_color: u32,
    /// Where the drawn rows start in the whole image, as a part of its height (0 unless a
    /// tile is drawn).
    pub rows_start: f32,
    /// How much of the whole image's height the drawn rows are (1 unless a tile is drawn).
    pub rows_scale: f32,
}

const _: () = assert!(std::mem::size_of::<BackgroundPush>() == 16);

impl PushConstants {
    /// Packs properties, an orbit camera and the view for a render area of `viewport` pixels
    /// (no guard band, depth 0..1).
    pub fn new(
        params: &CrystalParams,
        camera: &OrbitCamera,
        viewport: (u32, u32),
        view: View,
    ) -> Self {
        let aspect = viewport.0 as f32 / viewport.1.max(1) as f32;
        let placement = Placement::orbit(camera, params, aspect, false);
        Self::placed(params, &placement, viewport, view, 1.0)
    }

    /// Packs properties, a [`Placement`] and the view for a render area of `viewport`
    /// pixels drawn through a viewport `guard` times larger (see
    /// `Recorder::set_guard_band_viewport`): the projection shrinks by the same factor.
    pub fn placed(
        params: &CrystalParams,
        placement: &Placement,
        viewport: (u32, u32),
        view: View,
        guard: f32,
    ) -> Self {
        let view_proj = glam::Mat4::from_scale(glam::Vec3::new(1.0 / guard, 1.0 / guard, 1.0))
            * placement.object_to_clip;
        let viewport = (
            (viewport.0 as f32 * guard).round() as u32,
            (viewport.1 as f32 * guard).round() as u32,
        );
        let displacement = if view == View::Noise {
            0.0
        } else {
            params.displacement
        };
        let mut push = Self {
            view_proj: view_proj.to_cols_array_2d(),
            camera_pos: placement.eye.to_array(),
            cell_density: params.cell_density,
            displacement,
            light_dir_oct: oct_encode(placement.light),
            seed: params.seed,
            tess_level: params.tessellation,
            main_color: params.main_color.pack(),
            base_color: params.base_color.pack(),
            // The alpha byte carries the specular strength.
            specular_color: (params.specular_color.pack() & 0x00ff_ffff)
                | (((params.specular_strength.clamp(0.0, 1.0) * 255.0).round() as u32) << 24),
            light_color: params.light_color.pack(),
            ambient_color: params.ambient_color.pack(),
            blend_transparency: pack_unorm2x16(params.color_blend, params.transparency),
            power_translucency: pack_half2x16(params.specular_power, params.translucency),
            viewport: (viewport.0.min(0xffff)) | (viewport.1.min(0xffff) << 16),
        };
        if params.optics == Optics::Gem && view == View::Shaded {
            push.pack_gem(params);
        }
        push
    }

    /// The gem's values in the words the report's model alone reads (see
    /// `push_constants.glsl` and `gem.glsl`).
    fn pack_gem(&mut self, params: &CrystalParams) {
        let turns = (params.environment_rotation / 360.0).rem_euclid(1.0);
        let rotation = ((turns * 65536.0).round() as u32) & 0xffff;
        self.tess_level = (params.tessellation & 0xffff) | (rotation << 16);
        self.main_color =
            (params.absorption_color.pack() & 0x00ff_ffff) | (params.bounces.min(255) << 24);
        self.base_color = params.ior.to_bits();
        self.ambient_color = params.dispersion.to_bits();
        self.blend_transparency = params.absorption_distance.to_bits();
        self.power_translucency =
            pack_half2x16(params.specular_power, params.environment_intensity);
    }

    /// The bytes to push.
    pub fn bytes(&self) -> &[u8] {
        bytemuck::bytes_of(self)
    }
}

impl BackgroundPush {
    /// The gradient of a set of properties over rows `[start, scale]` of the whole image
    /// (as parts of its height: `[0.0, 1.0]` for the whole).
    pub fn new(params: &CrystalParams, [rows_start, rows_scale]: [f32; 2]) -> Self {
        Self {
            top_color: params.background_top.pack(),
            bottom_color: params.background_bottom.pack(),
            rows_start,
            rows_scale,
        }
    }
}
