//! The gem optics on the CPU: dielectric Fresnel, refraction and total internal reflection,
//! dispersion from an Abbe number, Beer–Lambert absorption, and the crystal's exact surface met
//! by a ray from outside or inside: the CPU mirror of `shaders/include/gem.glsl`. The test
//! suite's reference renderer of the whole model (`tests/common/gem_reference.rs`: small
//! images, slow, exact) is built on these, and the GPU is checked against it.
//!
//! The model, per colour channel (each with its own refractive index where there is
//! dispersion):
//! - the view ray meets the exact surface (the star-shaped radius `1 + D·e(u)`, through
//!   [`crate::core::noise`]); it reflects the environment by the exact unpolarised Fresnel
//!   factor `R` and refracts in with `1 - R`;
//! - inside, the ray runs to where it meets the surface again, losing energy by Beer–Lambert
//!   over the path; there a share `1 - R` refracts out into the environment and the rest
//!   reflects (all of it past the critical angle: total internal reflection) for the next
//!   segment, up to `bounces` segments; what is left after the last one leaves along its
//!   direction unrefracted, so no energy is lost (under a uniform environment with no
//!   absorption the crystal disappears: the furnace test);
//! - a ray that leaves is traced on: where it meets the crystal again (another spike) it
//!   enters there, split by Fresnel again; only a ray that leaves for good reads the
//!   environment.
//!
//! After the first hit (on the GPU the view ray's hit on the mesh refined onto the exact surface
//! of its facet, `gem_pixel.glsl`; here [`ExactSurface`]), rays meet the crystal's exact crease-cut mesh ([`crate::core::mesh`], what `export`
//! writes) at [`GEM_MESH_DETAIL`] through a [`Bvh`], each triangle carrying its facet's bisector
//! normal, so that the normal at a hit is the exact surface's ([`GemGeometry::normal_at`]), as the
//! exported mesh's vertex normals give it to other renderers.
//!
//! # The tree of paths
//!
//! Every hit splits a path in two: reflected (share `R`) and transmitted (`1 - R`). The path goes
//! on with the larger share; the smaller waits on a stack of [`GEM_STACK`] branches, or, where
//! its share of the view ray (the product of its Fresnel factors, the same for every channel)
//! is below [`GEM_CUT`] or the stack is full, leaves along its direction at once. A branch that
//! has met the surface `bounces` times, or any once the pixel's paths have traced
//! [`gem_segment_budget`] segments, also leaves along its direction: every share of the light
//! ends in the environment, so under a uniform environment without absorption the crystal
//! disappears (the furnace test). Deterministic: no random numbers. [`trace_gem`] is the CPU
//! mirror of `gem_trace` in `shaders/include/gem.glsl`.

use crate::core::bvh::{Bvh, BvhStats, Side};
use crate::core::mesh::CrystalMesh;
use crate::core::noise::voronoi;
use crate::core::params::CrystalParams;
use glam::Vec3;

/// The Fraunhofer lines the three colour channels take their refractive index at (nm): red
/// at C (656.3), green at d (587.6, where `ior` is given), blue at F (486.1). The Abbe number
/// `(n_d - 1) / (n_F - n_C)` then sets exactly how far red and blue part.
pub const CHANNEL_WAVELENGTHS_NM: [f32; 3] = [656.3, 587.6, 486.1];

/// The optical properties of a gem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GemOptics {
    /// Refractive index at 587.6 nm (the d line).
    pub ior: f32,
    /// Abbe number V_d (lower: more dispersion); None: no dispersion.
    pub abbe: Option<f32>,
    /// The colour white light turns into after `absorption_distance` inside (linear, 0..1;
    /// white: no absorption). As glTF's `KHR_materials_volume` `attenuationColor`.
    pub absorption_color: [f32; 3],
    /// The distance (object units, the sphere's radius is 1) over which white becomes
    /// `absorption_color`.
    pub absorption_distance: f32,
    /// Surface meetings each branch of the tree of paths is followed through (0–64).
    pub bounces: u32,
}

impl CrystalParams {
    /// The gem optics of these properties ([`crate::core::optics`]): the absorption colour
    /// decoded to linear light, the Abbe number None where dispersion is off.
    pub fn gem_optics(&self) -> GemOptics {
        GemOptics {
            ior: self.ior,
            abbe: (self.dispersion > 0.0).then_some(self.dispersion),
            absorption_color: self.absorption_color.to_linear(),
            absorption_distance: self.absorption_distance,
            bounces: self.bounces,
        }
    }
}

impl Default for GemOptics {
    fn default() -> Self {
        Self {
            ior: 1.5,
            abbe: None,
            absorption_color: [1.0; 3],
            absorption_distance: 1.0,
            bounces: 4,
        }
    }
}

/// The exact Fresnel reflectance of unpolarised light meeting a dielectric interface with
/// `cos_i` (> 0) between the ray and the normal on its side, `eta = n_incident /
/// n_transmitted`. 1 past the critical angle (total internal reflection).
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    if eta == 1.0 {
        return 0.0; // no interface
    }
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t2 = eta * eta * (1.0 - cos_i * cos_i);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    // With n_i = eta, n_t = 1 (only the ratio matters).
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The refracted direction of unit `d` through a surface of unit normal `n` facing the ray
/// (`dot(d, n) < 0`), `eta = n_incident / n_transmitted`; None past the critical angle.
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -d.dot(n);
    let sin_t2 = eta * eta * (1.0 - cos_i * cos_i);
    if sin_t2 >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    Some((eta * d + (eta * cos_i - cos_t) * n).normalize())
}

/// The mirror direction of `d` about unit normal `n`.
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - 2.0 * d.dot(n) * n
}

/// Beer–Lambert: the share of each channel left after `distance` inside, white becoming
/// `color` over `absorption_distance`: `color ^ (distance / absorption_distance)`.
pub fn transmittance(color: [f32; 3], absorption_distance: f32, distance: f32) -> Vec3 {
    let k = distance / absorption_distance.max(1e-9);
    Vec3::from(color.map(|c| c.max(0.0).powf(k)))
}

/// The refractive index of each channel ([`CHANNEL_WAVELENGTHS_NM`]) from `ior` at the d line
/// and an Abbe number (Cauchy's `n = A + B / λ²` through n_d, with n_F - n_C = (n_d - 1) /
/// V), or `ior` for all three without.
pub fn channel_iors(ior: f32, abbe: Option<f32>) -> [f32; 3] {
    let Some(v) = abbe else {
        return [ior; 3];
    };
    let inv2 = |nm: f32| 1.0 / (nm * nm);
    let [c, d, f] = CHANNEL_WAVELENGTHS_NM;
    let b = (ior - 1.0) / v / (inv2(f) - inv2(c));
    let a = ior - b * inv2(d);
    CHANNEL_WAVELENGTHS_NM.map(|nm| a + b * inv2(nm))
}

/// The crystal's shape: what the exact surface depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    /// Voronoi cells per unit of radius.
    pub cell_density: f32,
    /// Outward push per unit of edge distance.
    pub displacement: f32,
    /// Noise seed.
    pub seed: u32,
}

impl Shape {
    /// The shape of `params`.
    pub fn of(params: &CrystalParams) -> Self {
        Self {
            cell_density: params.cell_density,
            displacement: params.displacement,
            seed: params.seed,
        }
    }

    /// The radius beyond which nothing of the crystal lies.
    pub fn bound(&self) -> f32 {
        1.0 + self.displacement
    }

    /// Signed: negative inside, positive outside, 0 on the surface: `|q| - 1 - D e(k q/|q|)`.
    pub fn field(&self, q: Vec3) -> f32 {
        let rho = q.length();
        if rho < 1e-6 {
            return -1.0;
        }
        let x = q * (self.cell_density / rho);
        rho - 1.0 - self.displacement * voronoi(x.to_array(), self.seed).edge
    }

    /// The outward unit normal at (or near) surface point `q`: the field's gradient, from the
    /// facet the point lies on.
    pub fn normal(&self, q: Vec3) -> Vec3 {
        let rho = q.length();
        let u = q / rho;
        let x = u * self.cell_density;
        let f = voronoi(x.to_array(), self.seed).facet;
        let n = Vec3::new(f[0], f[1], f[2]);
        (u + (self.displacement * self.cell_density / rho) * (n - n.dot(u) * u)).normalize()
    }

    /// Where the ray `origin + t dir` (unit `dir`) first crosses the surface for `t` in
    /// (`t_min`, `t_max`]: from outside in when `entering`, else from inside out.
    ///
    /// Sphere tracing, safe because the field is Lipschitz: the edge distance `e` is
    /// 1-Lipschitz in noise space and `x = k q / |q|` moves by at most `k / |q|` per unit of
    /// `q`, so the field changes by at most `L = 1 + D k / |q|` per unit. A step of `|f| / L`
    /// (with `|q|` bounded below over the step) cannot pass the surface; steps never fall
    /// below `min_step`, and the last is bisected to 1e-6.
    pub fn crossing(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        min_step: f32,
        entering: bool,
    ) -> Option<f32> {
        let crossed = |f: f32| if entering { f <= 0.0 } else { f >= 0.0 };
        let lift = self.displacement * self.cell_density;
        let mut t = t_min;
        let mut f = self.field(origin + t * dir);
        for _ in 0..100_000 {
            if t >= t_max {
                return None;
            }
            let rho = (origin + t * dir).length();
            let lipschitz = 1.0 + lift / (rho - f.abs()).max(0.05);
            let t1 = (t + (f.abs() / lipschitz).max(min_step)).min(t_max);
            let f1 = self.field(origin + t1 * dir);
            if crossed(f1) {
                let (mut a, mut b) = (t, t1);
                while b - a > 1e-6 {
                    let m = 0.5 * (a + b);
                    if crossed(self.field(origin + m * dir)) {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                return Some(b);
            }
            (t, f) = (t1, f1);
        }
        None
    }

    /// The span of `t` over which the ray is inside the bounding sphere (a little larger than
    /// [`Shape::bound`], so that a surface on it is crossed inside the span), if it meets it.
    pub fn bounding_span(&self, origin: Vec3, dir: Vec3) -> Option<(f32, f32)> {
        sphere_span(origin, dir, self.bound() * 1.001 + 1e-3).map(|(t0, t1)| (t0.max(0.0), t1))
    }
}

/// How a ray meets the crystal: where it first enters (None: it misses), and from a point
/// inside, where it leaves. The exact surface through the noise ([`ExactSurface`]) or, for
/// checks, an analytic shape. `Sync`: a reference renderer shares it among threads.
pub trait Surface: Sync {
    /// The first entry along the ray from outside: (t, outward unit normal).
    fn enter(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)>;
    /// The exit along the ray from a point inside: (t, outward unit normal).
    fn leave(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)>;
}

/// The crystal's exact surface, sphere-traced ([`Shape::crossing`]) and refined by bisection.
pub struct ExactSurface {
    /// The shape.
    pub shape: Shape,
    /// The shortest step along a ray (object units): where a ray grazes the surface without
    /// crossing it, how fast it moves on.
    pub min_step: f32,
}

impl ExactSurface {
    /// Steps no shorter than a ten-thousandth of a cell.
    pub fn new(shape: Shape) -> Self {
        Self {
            min_step: 1e-4 / shape.cell_density.max(0.5),
            shape,
        }
    }
}

impl Surface for ExactSurface {
    fn enter(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        let (t0, t1) = self.shape.bounding_span(origin, dir)?;
        let t = self
            .shape
            .crossing(origin, dir, t0, t1, self.min_step, true)?;
        Some((t, self.shape.normal(origin + t * dir)))
    }

    fn leave(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        let (_, t1) = self.shape.bounding_span(origin, dir)?;
        let t = self
            .shape
            .crossing(origin, dir, 1e-4, t1, self.min_step, false)?;
        Some((t, self.shape.normal(origin + t * dir)))
    }
}

/// Where the line `origin + t dir` (unit `dir`) is inside the sphere of `radius` at the
/// origin: (t in, t out), if it meets it.
pub fn sphere_span(origin: Vec3, dir: Vec3, radius: f32) -> Option<(f32, f32)> {
    let b = origin.dot(dir);
    let disc = b * b - (origin.length_squared() - radius * radius);
    (disc > 0.0).then(|| {
        let s = disc.sqrt();
        (-b - s, -b + s)
    })
}

/// The detail (grid segments per icosahedron edge, [`crate::core::mesh`]) of the mesh that a
/// gem's rays meet after the first hit.
pub const GEM_MESH_DETAIL: u32 = 64;
/// The branches of a pixel's tree of paths that wait while one is followed.
pub const GEM_STACK: usize = 8;
/// The share of the view ray below which a branch is not traced but leaves along its direction.
pub const GEM_CUT: f32 = 1.0 / 256.0;
/// A ray's distance (object units) before it can meet the surface it starts on again.
pub const GEM_RAY_OFFSET: f32 = 1e-4;

/// The most segments one view ray's tree of paths traces (per channel where they part): four
/// times the bounces and two more, so that on most pixels the strongest path and the three or
/// so branches that matter beside it are each followed as far as `bounces` meetings.
pub fn gem_segment_budget(bounces: u32) -> u32 {
    4 * bounces + 2
}

/// How far a tree of paths is followed: [`PathLimits::of`] is what the GPU does; wider limits
/// measure what those drop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLimits {
    /// Surface meetings a branch is followed through (`bounces`).
    pub depth: u32,
    /// Segments traced in all, per view ray and channel.
    pub segments: u32,
    /// Branches that may wait.
    pub stack: usize,
    /// The share of the view ray below which a branch is not traced.
    pub cut: f32,
}

impl PathLimits {
    /// The GPU's limits for `bounces`: [`GEM_STACK`], [`GEM_CUT`], [`gem_segment_budget`].
    pub fn of(bounces: u32) -> Self {
        Self {
            depth: bounces,
            segments: gem_segment_budget(bounces),
            stack: GEM_STACK,
            cut: GEM_CUT,
        }
    }
}

/// The crystal as a gem's rays meet it after the first hit: its crease-cut mesh in a [`Bvh`],
/// each triangle's payload its facet's bisector normal (noise space).
#[derive(Debug, Clone)]
pub struct GemGeometry {
    /// The tree (its GPU words are what the gem's shaders read).
    pub bvh: Bvh,
    /// The shape the mesh was built from.
    pub shape: Shape,
}

impl GemGeometry {
    /// The mesh of `params` at `detail` in a tree. Fails on a bad detail.
    pub fn build(params: &CrystalParams, detail: u32) -> Result<Self, String> {
        let mesh = CrystalMesh::build(params, detail)?;
        let v = |i: u32| Vec3::from(mesh.points[i as usize]);
        let triangles: Vec<([Vec3; 3], Vec3)> = mesh
            .triangles
            .iter()
            .zip(&mesh.triangle_facets)
            .map(|(t, &f)| {
                (
                    [v(t[0]), v(t[1]), v(t[2])],
                    Vec3::from(mesh.facets[f as usize].normal),
                )
            })
            .collect();
        Ok(Self {
            bvh: Bvh::build(&triangles)?,
            shape: Shape::of(params),
        })
    }

    /// The tree's size and shape.
    pub fn stats(&self) -> BvhStats {
        self.bvh.stats()
    }

    /// The outward unit normal of the exact surface at `q` on triangle `triangle` (its facet's
    /// surface, as `Shape::normal` and the GPU's `gem_normal`).
    pub fn normal_at(&self, q: Vec3, triangle: u32) -> Vec3 {
        let n = self.bvh.triangles()[triangle as usize].payload;
        let rho = q.length();
        let u = q / rho;
        let lift = self.shape.displacement * self.shape.cell_density / rho;
        (u + lift * (n - n.dot(u) * u)).normalize()
    }

    /// Where the ray from `origin` along unit `dir` next meets the surface, leaving it (from
    /// `inside`) or entering it: (t, the outward unit normal there).
    pub fn next_hit(&self, origin: Vec3, dir: Vec3, inside: bool) -> Option<(f32, Vec3)> {
        let side = if inside {
            Side::Leaving
        } else {
            Side::Entering
        };
        let hit = self
            .bvh
            .closest(origin, dir, GEM_RAY_OFFSET, f32::INFINITY, side)?;
        Some((hit.t, self.normal_at(origin + hit.t * dir, hit.triangle)))
    }
}

impl Surface for GemGeometry {
    fn enter(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        self.next_hit(origin, dir, false)
    }

    fn leave(&self, origin: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        self.next_hit(origin, dir, true)
    }
}

/// The directional light's highlight on a gem: reflected off the first surface by the Fresnel
/// factor, a Phong lobe of `power` about the light's direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GemHighlight {
    /// Towards the light (unit).
    pub dir: Vec3,
    /// The highlight's radiance scale (linear).
    pub color: Vec3,
    /// Phong exponent.
    pub power: f32,
}

/// One branch of a tree of paths: where it starts, its direction, its share of the view ray
/// (Fresnel factors only), its throughput per channel (with absorption), which side of the
/// surface it is on and how often it has met the surface.
#[derive(Debug, Clone, Copy)]
struct Branch {
    origin: Vec3,
    dir: Vec3,
    weight: f32,
    throughput: Vec3,
    inside: bool,
    depth: u32,
}

/// The normal `n` turned, where it faces away from the ray `dir` (a normal of the exact surface
/// at a point of a chord, or from a pixel's footprint at a contour), until the ray grazes it.
fn facing(n: Vec3, dir: Vec3) -> Vec3 {
    let f = -dir.dot(n);
    if f < 1e-3 {
        (n + (f - 1e-3) * dir).normalize()
    } else {
        n
    }
}

/// The radiance (in the channels of `mask`) that a view ray `dir` meeting the crystal at `p`,
/// outward unit normal `n`, carries back with the index `ior`: the reflection, the highlight and
/// the tree of paths through and around the crystal (see the module's documentation), whose
/// rays meet `surface` (a [`GemGeometry`] as on the GPU, or for checks a closed form).
/// `environment` gives the radiance towards a direction. The CPU mirror of `gem_trace`.
#[allow(clippy::too_many_arguments)]
pub fn trace_gem(
    surface: &dyn Surface,
    optics: &GemOptics,
    ior: f32,
    p: Vec3,
    dir: Vec3,
    n: Vec3,
    environment: &dyn Fn(Vec3) -> Vec3,
    highlight: Option<&GemHighlight>,
    mask: Vec3,
) -> Vec3 {
    let limits = PathLimits::of(optics.bounces);
    trace_gem_within(
        surface,
        optics,
        ior,
        p,
        dir,
        n,
        environment,
        highlight,
        mask,
        &limits,
    )
}

/// [`trace_gem`] within other limits than the GPU's.
#[allow(clippy::too_many_arguments)]
pub fn trace_gem_within(
    surface: &dyn Surface,
    optics: &GemOptics,
    ior: f32,
    p: Vec3,
    dir: Vec3,
    n: Vec3,
    environment: &dyn Fn(Vec3) -> Vec3,
    highlight: Option<&GemHighlight>,
    mask: Vec3,
    limits: &PathLimits,
) -> Vec3 {
    let n = facing(n, dir);
    let r = fresnel_dielectric(-dir.dot(n), 1.0 / ior);
    let mirror = reflect(dir, n);
    let mut radiance = Vec3::ZERO;
    if let Some(h) = highlight {
        radiance += r * h.color * mirror.dot(h.dir).max(0.0).powf(h.power);
    }
    let reflected = Branch {
        origin: p,
        dir: mirror,
        weight: r,
        throughput: Vec3::splat(r),
        inside: false,
        depth: 0,
    };
    let transmitted = refract(dir, n, 1.0 / ior).map(|d| Branch {
        origin: p,
        dir: d,
        weight: 1.0 - r,
        throughput: Vec3::splat(1.0 - r),
        inside: true,
        depth: 0,
    });
    let mut stack: Vec<Branch> = Vec::with_capacity(limits.stack);
    let leave = |b: &Branch, radiance: &mut Vec3| {
        *radiance += b.throughput * environment(b.dir);
    };
    // Of two branches, the one followed (the larger share; the transmitted on a tie) and the
    // one that waits (or leaves now).
    let split = |a: Branch, b: Option<Branch>, radiance: &mut Vec3, stack: &mut Vec<Branch>| {
        let Some(b) = b else { return a };
        let (go, wait) = if b.weight >= a.weight { (b, a) } else { (a, b) };
        if wait.weight >= limits.cut && stack.len() < limits.stack {
            stack.push(wait);
        } else if wait.weight > 0.0 {
            leave(&wait, radiance);
        }
        go
    };
    let mut current = split(reflected, transmitted, &mut radiance, &mut stack);
    let mut segments = 0;
    loop {
        let hit = if current.depth < limits.depth && segments < limits.segments {
            segments += 1;
            if current.inside {
                surface.leave(current.origin, current.dir)
            } else {
                surface.enter(current.origin, current.dir)
            }
        } else {
            None
        };
        match hit {
            None => {
                radiance += current.throughput * environment(current.dir);
                let Some(next) = stack.pop() else {
                    break;
                };
                current = next;
            }
            Some((t, m)) => {
                let mut throughput = current.throughput;
                if current.inside {
                    throughput *=
                        transmittance(optics.absorption_color, optics.absorption_distance, t);
                }
                let at = current.origin + t * current.dir;
                let (normal, eta) = if current.inside {
                    (-m, ior)
                } else {
                    (m, 1.0 / ior)
                };
                let normal = facing(normal, current.dir);
                let r = fresnel_dielectric(-current.dir.dot(normal), eta);
                let next = |dir: Vec3, share: f32, inside: bool| Branch {
                    origin: at,
                    dir,
                    weight: current.weight * share,
                    throughput: throughput * share,
                    inside,
                    depth: current.depth + 1,
                };
                let reflected = next(reflect(current.dir, normal), r, current.inside);
                let transmitted = refract(current.dir, normal, eta)
                    .filter(|_| r < 1.0)
                    .map(|d| next(d, 1.0 - r, !current.inside));
                current = split(reflected, transmitted, &mut radiance, &mut stack);
            }
        }
    }
    radiance * mask
}

/// The gem's colour of a view ray `dir` meeting the crystal at `p` (outward unit normal `n`):
/// one path for the three channels, or with dispersion each channel its own index
/// ([`channel_iors`]). The CPU mirror of `gem_color`.
pub fn gem_color(
    surface: &dyn Surface,
    optics: &GemOptics,
    p: Vec3,
    dir: Vec3,
    n: Vec3,
    environment: &dyn Fn(Vec3) -> Vec3,
    highlight: Option<&GemHighlight>,
) -> Vec3 {
    if optics.abbe.is_none() {
        return trace_gem(
            surface,
            optics,
            optics.ior,
            p,
            dir,
            n,
            environment,
            highlight,
            Vec3::ONE,
        );
    }
    let iors = channel_iors(optics.ior, optics.abbe);
    (0..3)
        .map(|c| {
            let mut mask = Vec3::ZERO;
            mask[c] = 1.0;
            trace_gem(
                surface,
                optics,
                iors[c],
                p,
                dir,
                n,
                environment,
                highlight,
                mask,
            )
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_at_normal_incidence_and_past_the_critical_angle() {
        let n: f32 = 1.5;
        let normal = ((n - 1.0) / (n + 1.0)).powi(2);
        assert!((fresnel_dielectric(1.0, 1.0 / n) - normal).abs() < 1e-6);
        assert!(
            (fresnel_dielectric(1.0, n) - normal).abs() < 1e-6,
            "symmetric"
        );
        // Grazing: everything reflects.
        assert!(fresnel_dielectric(1e-4, 1.0 / n) > 0.99);
        // Inside glass, past asin(1 / 1.5) = 41.8°: total internal reflection.
        let critical = (1.0 / n).asin();
        let just_past = (critical + 0.01).cos();
        let just_before = (critical - 0.01).cos();
        assert_eq!(fresnel_dielectric(just_past, n), 1.0);
        assert!(fresnel_dielectric(just_before, n) < 1.0);
        assert!(refract(
            Vec3::new((critical + 0.01).sin(), -(critical + 0.01).cos(), 0.0),
            Vec3::Y,
            n
        )
        .is_none());
        // Brewster's angle: p-polarised light is not reflected, so R = Rs / 2 there.
        let brewster = n.atan();
        let r = fresnel_dielectric(brewster.cos(), 1.0 / n);
        let (ci, ct) = (brewster.cos(), (1.0 - (brewster.sin() / n).powi(2)).sqrt());
        let rs = ((ci - n * ct) / (ci + n * ct)).powi(2);
        assert!((r - 0.5 * rs).abs() < 1e-5, "{r} {rs}");
    }

    #[test]
    fn refraction_obeys_snells_law() {
        let n = 1.544;
        for deg in [5.0f32, 30.0, 60.0, 85.0] {
            let a = deg.to_radians();
            let d = Vec3::new(a.sin(), -a.cos(), 0.0);
            let t = refract(d, Vec3::Y, 1.0 / n).unwrap();
            assert!((a.sin() - n * t.x).abs() < 1e-5, "{deg}°");
            assert!(t.y < 0.0 && (t.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn beer_lambert_twice_the_path_is_the_square() {
        let c = [0.8, 0.3, 0.1];
        let one = transmittance(c, 0.7, 1.1);
        let two = transmittance(c, 0.7, 2.2);
        assert!((two - one * one).abs().max_element() < 1e-6);
        assert!(
            (transmittance(c, 0.7, 0.7) - Vec3::from(c))
                .abs()
                .max_element()
                < 1e-6
        );
        assert_eq!(transmittance([1.0; 3], 0.1, 50.0), Vec3::ONE);
    }

    #[test]
    fn dispersion_parts_the_channels_by_the_abbe_number() {
        let [r, g, b] = channel_iors(2.417, Some(55.0));
        assert!((g - 2.417).abs() < 1e-5);
        assert!(r < g && g < b);
        assert!(
            ((g - 1.0) / (b - r) - 55.0).abs() < 0.01,
            "V_d = {}",
            (g - 1.0) / (b - r)
        );
        assert_eq!(channel_iors(1.5, None), [1.5; 3]);
        // Through a prism-like interface the channels leave in different directions.
        let d = Vec3::new(0.6, -0.8, 0.0);
        let [tr, tg, tb] = channel_iors(1.5, Some(20.0)).map(|n| refract(d, Vec3::Y, 1.0 / n));
        let (tr, tg, tb) = (tr.unwrap(), tg.unwrap(), tb.unwrap());
        assert!(tr.x > tg.x && tg.x > tb.x, "blue bends most");
    }

    fn seed_geometry(detail: u32) -> (CrystalParams, GemGeometry) {
        let params = CrystalParams::default();
        let g = GemGeometry::build(&params, detail).unwrap();
        (params, g)
    }

    /// Rays from points inside the crystal and from outside it: the tree's nearest hit is the
    /// brute force's, and every ray from inside leaves (the mesh is closed).
    #[test]
    fn the_crystals_tree_meets_rays_as_every_triangle_does() {
        let (_, g) = seed_geometry(64);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let mut unit = || loop {
            let v = Vec3::new(next(), next(), next());
            if v.length() > 0.1 && v.length() <= 1.0 {
                break v.normalize();
            }
        };
        for i in 0..400 {
            let inside = i % 2 == 0;
            let origin = if inside { unit() * 0.95 } else { unit() * 2.5 };
            let dir = if inside {
                unit()
            } else {
                (-origin + unit() * 1.2).normalize()
            };
            let side = if inside {
                Side::Leaving
            } else {
                Side::Entering
            };
            let fast = g
                .bvh
                .closest(origin, dir, GEM_RAY_OFFSET, f32::INFINITY, side);
            let slow = g
                .bvh
                .brute_force(origin, dir, GEM_RAY_OFFSET, f32::INFINITY, side);
            assert_eq!(fast.map(|h| h.t), slow.map(|h| h.t), "ray {i}");
            if inside {
                let hit = fast.expect("a ray from inside leaves");
                let face = g.bvh.triangles()[hit.triangle as usize].face_normal();
                assert!(
                    face.dot(dir) > 0.0,
                    "ray {i} leaves along the outward normal"
                );
                let (t, m) = g.next_hit(origin, dir, true).unwrap();
                assert!(m.is_finite());
                let q = origin + t * dir;
                assert!(
                    g.shape.field(q).abs() < 0.01,
                    "ray {i}: the hit is on the surface"
                );
            }
        }
    }

    #[test]
    fn under_a_uniform_environment_the_tree_of_paths_keeps_every_share() {
        let (params, g) = seed_geometry(64);
        eprintln!("{:?}", g.stats());
        let env = |_: Vec3| Vec3::new(0.25, 0.5, 1.0);
        let surface = ExactSurface::new(g.shape);
        for ior in [1.0, 1.5, 2.417] {
            for bounces in [0, 1, 4, 8] {
                let optics = GemOptics {
                    ior,
                    bounces,
                    abbe: Some(30.0),
                    ..params.gem_optics()
                };
                for k in 0..400 {
                    let a = k as f32 * 0.037;
                    let eye = Vec3::new(3.0 * a.cos(), 0.8 * a.sin(), 3.0 * a.sin());
                    let dir = (Vec3::new(0.002 * k as f32 - 0.4, 0.1, 0.0) - eye).normalize();
                    let Some((t, n)) = surface.enter(eye, dir) else {
                        continue;
                    };
                    let c = gem_color(&g, &optics, eye + t * dir, dir, n, &env, None);
                    let err = (c - env(dir)).abs().max_element();
                    assert!(err < 1e-4, "ior {ior} bounces {bounces} ray {k}: {c} {err}");
                }
            }
        }
    }

    #[test]
    fn at_ior_one_a_view_ray_passes_straight_through() {
        let (params, g) = seed_geometry(12);
        let optics = GemOptics {
            ior: 1.0,
            ..params.gem_optics()
        };
        // An environment that tells directions apart.
        let env = |d: Vec3| Vec3::new(d.x.max(0.0), d.y.max(0.0), d.z.max(0.0)) + 0.1;
        let dir = Vec3::new(0.1, -0.05, -1.0).normalize();
        let eye = Vec3::new(0.0, 0.2, 3.0);
        let (t, n) = ExactSurface::new(g.shape).enter(eye, dir).unwrap();
        let c = gem_color(&g, &optics, eye + t * dir, dir, n, &env, None);
        assert!(
            (c - env(dir)).abs().max_element() < 1e-5,
            "{c} {}",
            env(dir)
        );
    }
}
