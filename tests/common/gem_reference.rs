//! The gem model's reference renderer on the CPU: a scene (the surface a view ray first meets,
//! the surface the tree of paths meets after it, the optics, an environment, a light), each
//! view ray traced through it channel by channel with `vkcrystal::core::optics` (`trace_gem`,
//! the CPU mirror of the GPU's `gem.glsl`), and small images of it: what the GPU's gem shading
//! is checked against (`gem::`). Its own checks (a furnace, the gem invisible at ior 1, a ball
//! lens of the crystal's mesh against the closed-form sphere, total internal reflection) run
//! here.

use glam::Vec3;
use vkcrystal::core::environment::Environment;
use vkcrystal::core::optics::{
    channel_iors, fresnel_dielectric, sphere_span, trace_gem_within, ExactSurface, GemGeometry,
    GemHighlight, GemOptics, PathLimits, Shape, Surface, GEM_RAY_OFFSET,
};
use vkcrystal::CrystalParams;

/// A sphere of radius `radius` at the origin, met in closed form (the ball-lens check).
pub struct Sphere {
    /// The radius.
    pub radius: f32,
}

impl Surface for Sphere {
    fn enter(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        // A ray that leaves the sphere starts on it: the sphere is convex, nothing to meet.
        let (t, _) = sphere_span(origin, dir, self.radius)?;
        (t > GEM_RAY_OFFSET).then(|| (t, (origin + t * dir) / self.radius))
    }

    fn leave(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        // From a point on or inside the sphere the line always meets it (up to rounding).
        let (_, t) = sphere_span(origin, dir, self.radius).unwrap_or((0.0, 0.0));
        (t > 1e-5).then(|| (t, (origin + t * dir) / self.radius))
    }
}

/// What lights a gem besides its environment: the directional light's highlight (reflected
/// off the first surface by the Fresnel factor, a Phong lobe of `power`).
pub type Light = GemHighlight;

/// What a gem is seen in: the surface a view ray first meets (the exact surface, as the GPU's
/// raster pass finds it, or a closed form), the one the paths meet after that (the crystal's
/// mesh in its ray tree, as on the GPU, or the same closed form), its optics, the environment
/// (turned by `rotation` radians about +Y) and the light.
pub struct Scene<'a> {
    /// Where view rays first meet the crystal.
    pub first: &'a dyn Surface,
    /// What the tree of paths meets after the first hit.
    pub rest: &'a dyn Surface,
    /// The optics.
    pub optics: GemOptics,
    /// The environment.
    pub env: &'a Environment,
    /// The environment's turn about +Y, radians.
    pub rotation: f32,
    /// The directional light's highlight, if any.
    pub light: Option<Light>,
    /// How far the tree of paths is followed: None for the GPU's limits.
    pub limits: Option<PathLimits>,
}

impl Scene<'_> {
    /// The radiance one channel of a view ray carries back, with that channel's `ior`: the
    /// reflection, the light's highlight and the tree of paths through and around the crystal.
    /// None where the ray misses the crystal.
    pub fn trace_channel(&self, ior: f32, origin: Vec3, dir: Vec3, channel: usize) -> Option<f32> {
        let (t, n) = self.first.enter(origin, dir)?;
        let mut mask = Vec3::ZERO;
        mask[channel] = 1.0;
        let env = |d: Vec3| self.env.radiance(d, self.rotation);
        let limits = self
            .limits
            .unwrap_or_else(|| PathLimits::of(self.optics.bounces));
        let c = trace_gem_within(
            self.rest,
            &self.optics,
            ior,
            origin + t * dir,
            dir,
            n,
            &env,
            self.light.as_ref(),
            mask,
            &limits,
        );
        Some(c[channel])
    }
}

/// A pinhole camera for the reference renderer: eye, the point looked at, vertical field of
/// view (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinhole {
    /// The eye.
    pub eye: Vec3,
    /// The point at the image's centre.
    pub target: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

impl Pinhole {
    /// The unit direction through pixel (x, y)'s point (sx, sy) in [0, 1)² of a `width` x
    /// `height` image (y down).
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> Vec3 {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let h = (0.5 * self.fov_y).tan();
        let aspect = width as f32 / height as f32;
        let px = (2.0 * x / width as f32 - 1.0) * h * aspect;
        let py = (1.0 - 2.0 * y / height as f32) * h;
        (forward + px * right + py * up).normalize()
    }
}

/// The reference image of the gem model in `scene`: linear radiance per pixel (`samples` x
/// `samples` rays per pixel, box-filtered), and per pixel the share of its rays that met the
/// crystal. Where a ray misses, the environment behind. Rows are shared among the machine's
/// cores; each pixel is computed alone, so the image does not depend on how many there are.
pub fn render_reference(
    scene: &Scene<'_>,
    camera: &Pinhole,
    width: u32,
    height: u32,
    samples: u32,
) -> (Vec<Vec3>, Vec<f32>) {
    let iors = channel_iors(scene.optics.ior, scene.optics.abbe);
    let pixel = |x: u32, y: u32| {
        let (mut sum, mut hits) = (Vec3::ZERO, 0u32);
        for j in 0..samples {
            for i in 0..samples {
                let sx = x as f32 + (i as f32 + 0.5) / samples as f32;
                let sy = y as f32 + (j as f32 + 0.5) / samples as f32;
                let dir = camera.ray(sx, sy, width, height);
                let mut c = [0.0f32; 3];
                let mut hit = false;
                for (ch, value) in c.iter_mut().enumerate() {
                    *value = match scene.trace_channel(iors[ch], camera.eye, dir, ch) {
                        Some(v) => {
                            hit = true;
                            v
                        }
                        None => scene.env.radiance(dir, scene.rotation)[ch],
                    };
                }
                hits += hit as u32;
                sum += Vec3::from(c);
            }
        }
        let n = (samples * samples) as f32;
        (sum / n, hits as f32 / n)
    };
    let mut out = vec![(Vec3::ZERO, 0.0f32); (width * height) as usize];
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let rows_each = (height as usize).div_ceil(threads.max(1)).max(1);
    std::thread::scope(|scope| {
        for (chunk, rows) in out.chunks_mut(rows_each * width as usize).enumerate() {
            let pixel = &pixel;
            scope.spawn(move || {
                for (k, value) in rows.iter_mut().enumerate() {
                    let y = (chunk * rows_each + k / width as usize) as u32;
                    *value = pixel(k as u32 % width, y);
                }
            });
        }
    });
    out.into_iter().unzip()
}

fn camera() -> Pinhole {
    Pinhole {
        eye: Vec3::new(0.0, 0.4, 4.5),
        target: Vec3::ZERO,
        fov_y: 0.6,
    }
}

fn seed_shape() -> Shape {
    Shape::of(&CrystalParams::default())
}

/// The seed crystal's mesh in its ray tree, coarse (the checks below hold at any detail).
fn seed_geometry() -> GemGeometry {
    GemGeometry::build(&CrystalParams::default(), 16).unwrap()
}

/// Under a uniform white environment with no absorption and no light the gem vanishes,
/// whatever its index: every ray's energy comes back.
#[test]
fn furnace_the_gem_equals_a_uniform_environment() {
    let env = Environment::uniform([1.0; 3]);
    let surface = ExactSurface::new(seed_shape());
    let geometry = seed_geometry();
    for ior in [1.3, 1.544, 2.417] {
        let optics = GemOptics {
            ior,
            abbe: Some(40.0),
            bounces: 6,
            ..GemOptics::default()
        };
        let scene = Scene {
            first: &surface,
            rest: &geometry,
            optics,
            env: &env,
            rotation: 0.0,
            light: None,
            limits: None,
        };
        let (image, coverage) = render_reference(&scene, &camera(), 12, 12, 1);
        assert!(coverage.iter().filter(|c| **c > 0.0).count() > 40);
        for p in image {
            assert!((p - Vec3::ONE).abs().max_element() < 1e-4, "ior {ior}: {p}");
        }
    }
}

/// At ior 1 nothing bends or reflects: the image is the environment alone.
#[test]
fn at_ior_one_the_gem_is_invisible() {
    let env = Environment::studio(64);
    let surface = ExactSurface::new(seed_shape());
    let geometry = seed_geometry();
    let optics = GemOptics {
        ior: 1.0,
        ..GemOptics::default()
    };
    let scene = Scene {
        first: &surface,
        rest: &geometry,
        optics,
        env: &env,
        rotation: 0.3,
        light: None,
        limits: None,
    };
    let (image, _) = render_reference(&scene, &camera(), 10, 10, 1);
    for (i, p) in image.iter().enumerate() {
        let (x, y) = ((i % 10) as f32 + 0.5, (i / 10) as f32 + 0.5);
        let behind = env.radiance(camera().ray(x, y, 10, 10), 0.3);
        assert!((*p - behind).abs().max_element() < 1e-4, "{p} {behind}");
    }
}

/// With no displacement the crystal is the unit sphere: the exact surface's first hit and the
/// paths through the crystal's mesh (its ray tree, the exact normal at each hit) give the
/// closed-form sphere's image (a ball lens).
#[test]
fn a_ball_lens_matches_the_closed_form_sphere() {
    let env = Environment::studio(128);
    let params = CrystalParams {
        displacement: 0.0,
        ..CrystalParams::default()
    };
    let flat = Shape::of(&params);
    let mesh = GemGeometry::build(&params, vkcrystal::core::optics::GEM_MESH_DETAIL).unwrap();
    let optics = GemOptics {
        ior: 1.5,
        bounces: 3,
        absorption_color: [0.9, 0.8, 0.7],
        absorption_distance: 2.0,
        ..GemOptics::default()
    };
    let light = Light {
        dir: Vec3::new(0.3, 0.8, 0.5).normalize(),
        color: Vec3::splat(4.0),
        power: 60.0,
    };
    let render = |first: &dyn Surface, rest: &dyn Surface| {
        let scene = Scene {
            first,
            rest,
            optics,
            env: &env,
            rotation: 0.0,
            light: Some(light),
            limits: None,
        };
        render_reference(&scene, &camera(), 16, 16, 1).0
    };
    let sphere = Sphere { radius: 1.0 };
    let meshed = render(&ExactSurface::new(flat), &mesh);
    let closed = render(&sphere, &sphere);
    let worst = meshed
        .iter()
        .zip(&closed)
        .map(|(a, b)| (*a - *b).abs().max_element() / b.max_element().max(0.05))
        .fold(0.0, f32::max);
    assert!(worst < 0.02, "relative difference {worst}");
}

#[test]
fn total_internal_reflection_traps_light_in_a_high_index_sphere() {
    // A ray entering a sphere keeps its angle to the normal at every meeting inside, so it
    // always leaves partly: with absorption the energy out falls with each bounce.
    let env = Environment::uniform([1.0; 3]);
    let optics = GemOptics {
        ior: 2.417,
        bounces: 8,
        absorption_color: [0.5; 3],
        absorption_distance: 1.0,
        ..GemOptics::default()
    };
    let sphere = Sphere { radius: 1.0 };
    let dir = Vec3::NEG_Z;
    let origin = Vec3::new(0.7, 0.0, 5.0);
    let scene = Scene {
        first: &sphere,
        rest: &sphere,
        optics,
        env: &env,
        rotation: 0.0,
        light: None,
        limits: None,
    };
    let v = scene.trace_channel(2.417, origin, dir, 0).unwrap();
    assert!(v > 0.0 && v < 1.0, "{v}");
    // Inside a flat slab past the critical angle nothing leaves: all reflects.
    let n = 2.417f32;
    let steep = (1.0 / n).asin() + 0.2;
    let inside = Vec3::new(steep.sin(), steep.cos(), 0.0);
    assert_eq!(fresnel_dielectric(inside.y, n), 1.0);
}
