//! The exact ground truth of the crystal's geometry, sharing nothing with the renderer's
//! geometry: `core::mesh`'s crease-cut mesh at a high detail (its ridges and valleys cut where
//! the facets change), rasterised here on the CPU from the render's camera. What it gives per
//! pixel, from 4x4 samples: how much of the pixel the crystal covers and the mean normal of
//! the nearest surface over it.

use glam::{Mat4, Vec2, Vec3, Vec3Swizzles, Vec4Swizzles};
use image::{Rgba32FImage, RgbaImage};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, OnceLock};
use vkcrystal::core::camera::{OrbitCamera, Placement};
use vkcrystal::core::mesh::{CrystalMesh, ShadedMesh};
use vkcrystal::host::headless::{HeadlessOptions, HeadlessRenderer};
use vkcrystal::{CrystalParams, Geometry, Quality};

/// The detail of the ground-truth mesh: 20 x 256² grid triangles (about 1.5 million after the
/// cuts); detail 256 and 512 agree on all but 0.001 % of a 512² image's pixels.
pub const TRUTH_DETAIL: u32 = 256;

/// Samples per pixel side for the coverage.
const COVERAGE_SAMPLES: u32 = 4;

/// The exact surface seen from the render's camera.
pub struct Truth {
    pub width: u32,
    pub height: u32,
    /// Covered share of each pixel, 0 to 1 (16 samples).
    pub coverage: Vec<f32>,
    /// The mean of the nearest surface's unit normals over the pixel's covered samples
    /// (normalised), as a box filter sees the surface.
    pub normal: Vec<Option<Vec3>>,
}

/// The screen positions (pixels, y down as Vulkan's framebuffer) and depths of `points`.
fn project(points: &[[f32; 3]], object_to_clip: Mat4, width: u32, height: u32) -> Vec<(Vec2, f32)> {
    let size = Vec2::new(width as f32, height as f32);
    points
        .iter()
        .map(|p| {
            let c = object_to_clip * Vec3::from(*p).extend(1.0);
            let ndc = c.xyz() / c.w;
            ((ndc.xy() * 0.5 + 0.5) * size, ndc.z)
        })
        .collect()
}

/// Calls `hit(x, y, depth)` for every sample point (x + 0.5) / scale, (y + 0.5) / scale of the
/// grid `scale` times finer than the pixels that the triangle a, b, c covers (either winding).
fn cover(
    [a, b, c]: [(Vec2, f32); 3],
    scale: f32,
    limit: (u32, u32),
    mut hit: impl FnMut(u32, u32, f32),
) {
    let (a, za) = (a.0 * scale, a.1);
    let (b, zb) = (b.0 * scale, b.1);
    let (c, zc) = (c.0 * scale, c.1);
    let area = (b - a).perp_dot(c - a);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    let lo = (a.min(b).min(c) - 0.5).ceil().max(Vec2::ZERO);
    let hi = (a.max(b).max(c) - 0.5)
        .floor()
        .min(Vec2::new(limit.0 as f32 - 1.0, limit.1 as f32 - 1.0));
    if lo.x > hi.x || lo.y > hi.y {
        return;
    }
    for y in lo.y as u32..=hi.y as u32 {
        for x in lo.x as u32..=hi.x as u32 {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let wa = (c - b).perp_dot(p - b) / area;
            let wb = (a - c).perp_dot(p - c) / area;
            let wc = 1.0 - wa - wb;
            if wa >= 0.0 && wb >= 0.0 && wc >= 0.0 {
                hit(x, y, wa * za + wb * zb + wc * zc);
            }
        }
    }
}

/// The ground-truth mesh of `params` (positions, normals, indices).
pub fn truth_mesh(params: &CrystalParams) -> ShadedMesh {
    truth_crystal_mesh(params).shaded()
}

/// The ground-truth mesh of `params` at [`TRUTH_DETAIL`], built once a process: the
/// exact-surface tests of several files use the same presets' meshes, and one takes seconds
/// to build. (Tests asking for one mesh at once wait for one build.)
pub fn truth_crystal_mesh(params: &CrystalParams) -> Arc<CrystalMesh> {
    type Slot = Arc<OnceLock<Arc<CrystalMesh>>>;
    static MESHES: Mutex<BTreeMap<String, Slot>> = Mutex::new(BTreeMap::new());
    let slot = MESHES
        .lock()
        .unwrap()
        .entry(format!("{params:?}"))
        .or_default()
        .clone();
    slot.get_or_init(|| {
        Arc::new(CrystalMesh::build(params, TRUTH_DETAIL).expect("ground-truth mesh"))
    })
    .clone()
}

/// The exact surface of `params` (its [`truth_mesh`]) seen by its orbit camera in a `width` x
/// `height` image.
pub fn exact(params: &CrystalParams, shaded: &ShadedMesh, width: u32, height: u32) -> Truth {
    let camera = OrbitCamera::from_params(params);
    let placement = Placement::orbit(&camera, params, width as f32 / height as f32, false);
    let screen = project(&shaded.positions, placement.object_to_clip, width, height);

    let s = COVERAGE_SAMPLES;
    let (sw, sh) = (width * s, height * s);
    let mut depth = vec![f32::INFINITY; (sw * sh) as usize];
    let mut nearest = vec![u32::MAX; (sw * sh) as usize];
    for (k, t) in shaded.indices.chunks_exact(3).enumerate() {
        let corners = [0, 1, 2].map(|c| screen[t[c] as usize]);
        cover(corners, s as f32, (sw, sh), |x, y, z| {
            let i = (y * sw + x) as usize;
            if z < depth[i] {
                depth[i] = z;
                nearest[i] = k as u32;
            }
        });
    }
    let triangle_normal = |k: u32| {
        let t = &shaded.indices[k as usize * 3..k as usize * 3 + 3];
        t.iter()
            .map(|&v| Vec3::from(shaded.normals[v as usize]))
            .sum::<Vec3>()
            .normalize()
    };
    let mut coverage = Vec::with_capacity((width * height) as usize);
    let mut normal = Vec::with_capacity((width * height) as usize);
    for py in 0..height {
        for px in 0..width {
            let (mut n, mut sum) = (0, Vec3::ZERO);
            for j in 0..s {
                for k in 0..s {
                    let t = nearest[((py * s + j) * sw + px * s + k) as usize];
                    if t != u32::MAX {
                        n += 1;
                        sum += triangle_normal(t);
                    }
                }
            }
            coverage.push(n as f32 / (s * s) as f32);
            normal.push((n > 0).then(|| sum.normalize_or_zero()));
        }
    }
    Truth {
        width,
        height,
        coverage,
        normal,
    }
}

/// Vulkan's standard positions of 4 samples in a pixel.
const MSAA4: [(f32, f32); 4] = [
    (0.375, 0.125),
    (0.875, 0.375),
    (0.125, 0.625),
    (0.625, 0.875),
];

/// The exact mesh's normals as a 4x MSAA rasteriser draws them (`--view normals
/// --transparent-background`: each sample the nearest triangle's normal, the pixel their
/// average, alpha the covered share): what 4 samples per pixel of exact geometry reach.
pub fn exact_msaa_normals(
    params: &CrystalParams,
    shaded: &ShadedMesh,
    width: u32,
    height: u32,
) -> RgbaImage {
    let camera = OrbitCamera::from_params(params);
    let placement = Placement::orbit(&camera, params, width as f32 / height as f32, false);
    let screen = project(&shaded.positions, placement.object_to_clip, width, height);
    let mut depth = vec![f32::INFINITY; (width * height * 4) as usize];
    let mut normal = vec![Vec3::ZERO; (width * height * 4) as usize];
    for t in shaded.indices.chunks_exact(3) {
        let corners = [0, 1, 2].map(|k| screen[t[k] as usize]);
        let n = [0, 1, 2]
            .map(|k| Vec3::from(shaded.normals[t[k] as usize]))
            .into_iter()
            .sum::<Vec3>()
            .normalize();
        for (s, &(ox, oy)) in MSAA4.iter().enumerate() {
            // Sample s of every pixel is the centre of a pixel of the grid shifted by it.
            let shifted = corners.map(|(p, z)| (p - Vec2::new(ox, oy) + 0.5, z));
            cover(shifted, 1.0, (width, height), |x, y, z| {
                let i = ((y * width + x) * 4) as usize + s;
                if z < depth[i] {
                    depth[i] = z;
                    normal[i] = n;
                }
            });
        }
    }
    RgbaImage::from_fn(width, height, |x, y| {
        let i = ((y * width + x) * 4) as usize;
        let covered = (0..4).filter(|&s| depth[i + s].is_finite()).count();
        if covered == 0 {
            return image::Rgba([0, 0, 0, 0]);
        }
        let sum: Vec3 = (0..4)
            .filter(|&s| depth[i + s].is_finite())
            .map(|s| normal[i + s] * 0.5 + 0.5)
            .sum::<Vec3>()
            / covered as f32;
        let byte = |v: f32| (v * 255.0).round().clamp(0.0, 255.0) as u8;
        image::Rgba([
            byte(sum.x),
            byte(sum.y),
            byte(sum.z),
            (covered * 255 / 4) as u8,
        ])
    })
}

/// How a render's geometry compares with the exact surface.
#[derive(Debug, Clone, Copy)]
pub struct GeometryError {
    /// Of the pixels both call fully covered, the share whose normals differ by more than 20°.
    pub wrong_facet: f64,
    /// Pixels inside one silhouette but not the other, over the pixels inside either.
    pub silhouette_xor: f64,
}

/// Compares a `--view normals --transparent-background` render with the exact surface.
pub fn compare_normals(render: &RgbaImage, truth: &Truth) -> GeometryError {
    assert_eq!(render.dimensions(), (truth.width, truth.height));
    let cos_limit = 20f32.to_radians().cos();
    let (mut full, mut wrong, mut xor, mut union) = (0u64, 0u64, 0u64, 0u64);
    for (i, px) in render.pixels().enumerate() {
        let inside_render = px[3] >= 128;
        let inside_truth = truth.coverage[i] >= 0.5;
        xor += (inside_render != inside_truth) as u64;
        union += (inside_render || inside_truth) as u64;
        if px[3] == 255 && truth.coverage[i] == 1.0 {
            if let Some(n) = truth.normal[i] {
                full += 1;
                let rendered =
                    Vec3::new(px[0] as f32, px[1] as f32, px[2] as f32) / 127.5 - Vec3::ONE;
                if rendered.normalize_or_zero().dot(n) < cos_limit {
                    wrong += 1;
                }
            }
        }
    }
    GeometryError {
        wrong_facet: wrong as f64 / full.max(1) as f64,
        silhouette_xor: xor as f64 / union.max(1) as f64,
    }
}

/// A picture of where a render's normals and the exact surface's disagree (for a failing
/// test): white where the facet is wrong, red where only the render covers, blue where only
/// the exact surface does, grey inside both.
pub fn error_image(render: &RgbaImage, truth: &Truth) -> RgbaImage {
    let cos_limit = 20f32.to_radians().cos();
    RgbaImage::from_fn(truth.width, truth.height, |x, y| {
        let i = (y * truth.width + x) as usize;
        let px = render.get_pixel(x, y);
        let (r, t) = (px[3] >= 128, truth.coverage[i] >= 0.5);
        match (r, t) {
            (true, false) => image::Rgba([255, 0, 0, 255]),
            (false, true) => image::Rgba([0, 80, 255, 255]),
            (false, false) => image::Rgba([0, 0, 0, 255]),
            (true, true) => {
                let rendered =
                    Vec3::new(px[0] as f32, px[1] as f32, px[2] as f32) / 127.5 - Vec3::ONE;
                let bad = px[3] == 255
                    && truth.coverage[i] == 1.0
                    && truth.normal[i]
                        .is_some_and(|n| rendered.normalize_or_zero().dot(n) < cos_limit);
                if bad {
                    image::Rgba([255, 255, 255, 255])
                } else {
                    image::Rgba([70, 70, 70, 255])
                }
            }
        }
    })
}

/// The exact surface's normals as the `normals` view encodes them (N * 0.5 + 0.5, alpha the
/// covered share), to set beside a failing render.
pub fn truth_image(truth: &Truth) -> RgbaImage {
    RgbaImage::from_fn(truth.width, truth.height, |x, y| {
        let i = (y * truth.width + x) as usize;
        match truth.normal[i] {
            Some(n) => {
                let c = (n * 0.5 + Vec3::splat(0.5)) * 255.0;
                let a = truth.coverage[i] * 255.0;
                image::Rgba([c.x as u8, c.y as u8, c.z as u8, a as u8])
            }
            None => image::Rgba([0, 0, 0, 0]),
        }
    })
}

/// The exact surface shaded at each of `sizes` (square): the ground-truth mesh drawn through
/// the mesh path with `CrystalRenderer::use_mesh`, in the reference quality (no snapping, the
/// full noise in every fragment). It shares the shading with the render under test, and
/// nothing of its geometry. The largest size is supersampled 4x per side; a smaller size that
/// divides it is that image box-filtered in linear light (so 8x at half the side: the same
/// 4x-per-side samples a render of its own at 8x would take, for none of its cost).
pub fn exact_shaded(params: &CrystalParams, sizes: &[u32]) -> Vec<RgbaImage> {
    let largest = *sizes.iter().max().expect("a size");
    let mesh = truth_crystal_mesh(params);
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let render = |size: u32| {
        super::with_context(|ctx| {
            let options = HeadlessOptions {
                width: size,
                height: size,
                geometry: Geometry::Mesh,
                quality: Quality::Reference,
                supersample: 4,
                ..Default::default()
            };
            let mut renderer = HeadlessRenderer::new(&ctx.device, &options).expect("renderer");
            renderer
                .renderer_mut()
                .use_mesh(params.tessellation, &mesh.sphere_points, &indices)
                .expect("the exact mesh");
            renderer.draw(params, &options).expect("render");
            renderer.read_linear()
        })
    };
    let full = render(largest);
    sizes
        .iter()
        .map(|&size| match largest % size {
            0 => box_filter(&full, largest / size),
            _ => box_filter(&render(size), 1),
        })
        .collect()
}

/// Linear premultiplied `image` reduced by `factor` per side (each output pixel the mean of
/// its factor x factor block, as the renderer's own supersampling filters), as 8-bit sRGB with
/// straight alpha: rounded once, as the renderer's output is.
pub fn box_filter(image: &Rgba32FImage, factor: u32) -> RgbaImage {
    use vkcrystal::core::color::linear_to_srgb;
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let (w, h) = (image.width() / factor, image.height() / factor);
    let n = (factor * factor) as f32;
    RgbaImage::from_fn(w, h, |x, y| {
        let mut sum = [0.0f32; 4];
        for j in 0..factor {
            for i in 0..factor {
                let p = image.get_pixel(x * factor + i, y * factor + j);
                for c in 0..4 {
                    sum[c] += p[c] / n;
                }
            }
        }
        let alpha = sum[3].clamp(0.0, 1.0);
        let colour = if alpha > 0.0 { 1.0 / alpha } else { 0.0 };
        image::Rgba([
            byte(linear_to_srgb(sum[0] * colour)),
            byte(linear_to_srgb(sum[1] * colour)),
            byte(linear_to_srgb(sum[2] * colour)),
            byte(alpha),
        ])
    })
}
