//! The crystal as a triangle mesh on the CPU: the same surface the GPU draws, for export
//! (`vkcrystal export`) and for hosts that want geometry instead of the tessellation stages.
//!
//! # How it is built
//!
//! - **The grid.** [`geometry::icosphere`]`(detail)`: the icosahedron with each face cut into
//!   `detail`² triangles, on the unit sphere, watertight (shared vertices come from canonical
//!   keys).
//! - **The surface.** Every point `u` of the sphere goes to `u · (1 + displacement · E(u ·
//!   cell_density))`, E the edge distance of [`noise::voronoi`], the CPU mirror of the
//!   shaders' noise: the same hash, lattice and seed, so the points lie on the surface the
//!   render shows.
//! - **Sharp ridges.** Each point is classified by its *facet*: the nearest site and the
//!   nearest bisector (the pair of cells). A grid edge whose ends lie on different facets is cut
//!   where the facet changes (bisection along the edge, to 2^-16 of it; the cut depends on the
//!   edge alone, so both triangles beside it get the same point), and its triangles are split
//!   along the cuts: a triangle over two facets becomes one triangle and a quad, one over three
//!   a fan around its centre. The mesh's edges follow the ridges and valleys instead of cutting
//!   across them. Cuts within a small fraction of an edge from a grid point snap to that point,
//!   so no sliver triangles are made. The noise at the grid points and the cuts are computed on
//!   every core (scoped threads); the result does not depend on how many.
//! - **Normals.** A facet's surface is `u · (1 + D (w - k u·n))` (plane `(n, w)` in noise
//!   coordinates, `k` the cell density, `D` the displacement); its normal at `u` is
//!   `normalize((1 + D e) u + D k (n - (n·u) u))`, the same function the fragment stage
//!   differentiates. [`CrystalMesh::shaded`] splits each point into one vertex per facet that
//!   meets there, so ridges and valleys stay sharp in any renderer.
//!
//! The welded mesh ([`CrystalMesh::points`], [`CrystalMesh::triangles`]) is 2-manifold,
//! watertight and wound counter-clockwise seen from outside (the surface is a radial graph over
//! the sphere, so the sphere's orientation carries over); [`CrystalMesh::check_closed`] proves
//! it for a given mesh.

use crate::core::color::{hue_color, Srgb8};
use crate::core::fast_map::{self, FastMap};
use crate::core::geometry;
use crate::core::noise;
use crate::core::params::{ColorMode, CrystalParams};
use glam::Vec3;

/// The default `detail`: grid segments per icosahedron edge (20 · 128² = 327,680 grid
/// triangles; 417,000 to 516,000 after the ridge cuts for the built-in presets).
pub const DEFAULT_DETAIL: u32 = 128;
/// The coarsest `detail` accepted.
pub const MIN_DETAIL: u32 = 4;
/// The finest `detail` accepted (5.2 million grid triangles).
pub const MAX_DETAIL: u32 = 512;

/// A cut closer than this (as a fraction of the edge) to a grid point snaps to the point.
const SNAP: f32 = 0.04;
/// Bisection steps along an edge: the cut to within 2^-16 of the edge (a few 1e-7 of the
/// radius at the default detail).
const BISECTION_STEPS: u32 = 16;

/// One facet: a site's cell and the cell across its nearest bisector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facet {
    /// The nearest site's lattice cell.
    pub cell: [i32; 3],
    /// The cell beyond the facet's bisector.
    pub across: [i32; 3],
    /// The bisector's unit normal in noise coordinates, pointing away from the site.
    pub normal: [f32; 3],
    /// The site's cell's random value in [0, 1) (the cells colour mode's hue).
    pub value: f32,
}

/// The crystal's surface as a welded, watertight triangle mesh with a facet per triangle.
#[derive(Debug, Clone)]
pub struct CrystalMesh {
    /// Surface points in object space (the undisplaced sphere has radius 1, +Y up).
    pub points: Vec<[f32; 3]>,
    /// The point of the unit sphere each surface point was displaced from.
    pub sphere_points: Vec<[f32; 3]>,
    /// The edge distance at each point, in cell units.
    pub edge: Vec<f32>,
    /// Triangles, indices into `points`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// The facet of each triangle (index into `facets`).
    pub triangle_facets: Vec<u32>,
    /// Every facet the mesh touches.
    pub facets: Vec<Facet>,
    displacement: f32,
    cell_density: f32,
}

/// A mesh ready for a vertex and index buffer: one vertex per (point, facet), so normals and
/// colours are sharp across ridges and valleys.
#[derive(Debug, Clone, Default)]
pub struct ShadedMesh {
    /// Vertex positions, object space.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals: the facet's surface normal at the vertex.
    pub normals: Vec<[f32; 3]>,
    /// Triangle list, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
    /// The welded point each vertex comes from ([`CrystalMesh::points`]).
    pub point_of: Vec<u32>,
    /// The facet of each vertex ([`CrystalMesh::facets`]).
    pub facet_of: Vec<u32>,
}

/// What a mesh measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshStats {
    /// Triangles.
    pub triangles: usize,
    /// Welded points.
    pub points: usize,
    /// Enclosed volume (positive for outward winding).
    pub volume: f64,
    /// Axis-aligned bounds, min and max.
    pub bounds: [[f32; 3]; 2],
    /// The smallest triangle area.
    pub min_area: f64,
}

/// The bad `detail`: a message naming it and the range.
pub fn check_detail(detail: u32) -> Result<(), String> {
    if (MIN_DETAIL..=MAX_DETAIL).contains(&detail) {
        Ok(())
    } else {
        Err(format!(
            "detail {detail} is out of range: {MIN_DETAIL} to {MAX_DETAIL} grid segments per \
             icosahedron edge (about 20 x detail² triangles; default {DEFAULT_DETAIL})"
        ))
    }
}

struct Builder {
    density: f32,
    displacement: f32,
    seed: u32,
    points: Vec<[f32; 3]>,
    sphere_points: Vec<[f32; 3]>,
    edge: Vec<f32>,
    facets: Vec<Facet>,
    facet_ids: FastMap<([i32; 3], [i32; 3]), u32>,
    /// The facet of each grid point (cut points are on two and get none).
    point_facet: Vec<u32>,
    cuts: FastMap<(u32, u32), u32>,
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from(a)
}

/// The point of the unit sphere a fraction `t` along the chord from `a` to `b` (as the
/// tessellator places points).
fn along(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    v3(a).lerp(v3(b), t).normalize().to_array()
}

/// Where a grid edge's cut falls: on one of its ends (snapped) or at a new sphere point.
enum Cut {
    Lo,
    Hi,
    At([f32; 3], f32),
}

/// `f` over `items` on every core (scoped threads over contiguous chunks), in order.
fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if threads == 1 || items.len() < 4096 {
        return items.iter().map(f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let f = &f;
        let parts: Vec<_> = items
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(f).collect::<Vec<R>>()))
            .collect();
        parts
            .into_iter()
            .flat_map(|h| h.join().expect("a mesh worker thread panicked"))
            .collect()
    })
}

impl Builder {
    fn noise(&self, u: [f32; 3]) -> noise::Voronoi {
        noise::voronoi(u.map(|c| c * self.density), self.seed)
    }

    /// The id of a point's facet, registered on first sight.
    fn intern(&mut self, v: &noise::Voronoi) -> u32 {
        let next = self.facets.len() as u32;
        let id = *self.facet_ids.entry((v.cell, v.across)).or_insert(next);
        if id == next {
            self.facets.push(Facet {
                cell: v.cell,
                across: v.across,
                normal: [v.facet[0], v.facet[1], v.facet[2]],
                value: v.value,
            });
        }
        id
    }

    fn push_point(&mut self, u: [f32; 3], edge: f32, facet: u32) -> u32 {
        let lift = 1.0 + self.displacement * edge;
        self.points.push(u.map(|c| c * lift));
        self.sphere_points.push(u);
        self.edge.push(edge);
        self.point_facet.push(facet);
        (self.points.len() - 1) as u32
    }

    /// Where the facet changes along the grid edge lo-hi (lo < hi), by bisection from lo.
    fn find_cut(&self, lo: u32, hi: u32) -> Cut {
        let (u0, u1) = (
            self.sphere_points[lo as usize],
            self.sphere_points[hi as usize],
        );
        let f0 = &self.facets[self.point_facet[lo as usize] as usize];
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for _ in 0..BISECTION_STEPS {
            let t = 0.5 * (t0 + t1);
            let v = self.noise(along(u0, u1, t));
            if (v.cell, v.across) == (f0.cell, f0.across) {
                t0 = t;
            } else {
                t1 = t;
            }
        }
        let t = 0.5 * (t0 + t1);
        if t < SNAP {
            Cut::Lo
        } else if t > 1.0 - SNAP {
            Cut::Hi
        } else {
            let u = along(u0, u1, t);
            Cut::At(u, self.noise(u).edge)
        }
    }

    /// Cuts every grid edge whose ends lie on different facets (on every core); each edge's
    /// cut is its own, so both triangles beside it share it.
    fn cut_edges(&mut self, indices: &[u32]) {
        let mut edges: Vec<(u32, u32)> = indices
            .chunks_exact(3)
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .filter(|&(a, b)| self.point_facet[a as usize] != self.point_facet[b as usize])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let found = parallel_map(&edges, |&(lo, hi)| self.find_cut(lo, hi));
        self.cuts.reserve(edges.len());
        for ((lo, hi), cut) in edges.into_iter().zip(found) {
            let p = match cut {
                Cut::Lo => lo,
                Cut::Hi => hi,
                Cut::At(u, e) => self.push_point(u, e, u32::MAX),
            };
            self.cuts.insert((lo, hi), p);
        }
    }

    /// The cut point of the grid edge a-b (made by `cut_edges`).
    fn cut(&self, a: u32, b: u32) -> u32 {
        self.cuts[&(a.min(b), a.max(b))]
    }

    /// The point inside a grid triangle over three facets that its fan turns around: the
    /// triangle's centre, which keeps every triangle of the fan well shaped wherever the
    /// cuts fell.
    fn junction(&mut self, corners: [u32; 3]) -> u32 {
        let s = corners.map(|i| self.sphere_points[i as usize]);
        let u = (v3(s[0]) + v3(s[1]) + v3(s[2])).normalize().to_array();
        let e = self.noise(u).edge;
        self.push_point(u, e, u32::MAX)
    }
}

impl CrystalMesh {
    /// The crystal of `params` at `detail` grid segments per icosahedron edge (see
    /// [`check_detail`] for the range). Deterministic: the same properties give the same mesh.
    pub fn build(params: &CrystalParams, detail: u32) -> Result<Self, String> {
        check_detail(detail)?;
        let grid = geometry::icosphere(detail);
        let mut b = Builder {
            density: params.cell_density,
            displacement: params.displacement,
            seed: params.seed,
            points: Vec::with_capacity(grid.positions.len() * 5 / 4),
            sphere_points: Vec::with_capacity(grid.positions.len() * 5 / 4),
            edge: Vec::with_capacity(grid.positions.len() * 5 / 4),
            facets: Vec::new(),
            facet_ids: FastMap::default(),
            point_facet: Vec::with_capacity(grid.positions.len() * 5 / 4),
            cuts: FastMap::default(),
        };
        let noise = parallel_map(&grid.positions, |&u| b.noise(u));
        for (&u, v) in grid.positions.iter().zip(&noise) {
            let f = b.intern(v);
            b.push_point(u, v.edge, f);
        }
        b.cut_edges(&grid.indices);
        let mut triangles = Vec::with_capacity(grid.indices.len() / 3 * 6 / 5);
        let mut triangle_facets = Vec::with_capacity(grid.indices.len() / 3 * 6 / 5);
        let mut emit = |t: [u32; 3], f: u32| {
            if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] {
                triangles.push(t);
                triangle_facets.push(f);
            }
        };
        for tri in grid.indices.chunks_exact(3) {
            let v = [tri[0], tri[1], tri[2]];
            let f = v.map(|i| b.point_facet[i as usize]);
            if f[0] == f[1] && f[1] == f[2] {
                emit(v, f[0]);
            } else if f[0] != f[1] && f[1] != f[2] && f[2] != f[0] {
                // Three facets: a fan around a junction inside, each corner's region its own.
                let p = b.cut(v[0], v[1]);
                let q = b.cut(v[1], v[2]);
                let r = b.cut(v[2], v[0]);
                let m = b.junction(v);
                emit([v[0], p, m], f[0]);
                emit([v[0], m, r], f[0]);
                emit([v[1], q, m], f[1]);
                emit([v[1], m, p], f[1]);
                emit([v[2], r, m], f[2]);
                emit([v[2], m, q], f[2]);
            } else {
                // Two facets: rotate (keeping the winding) so that corner z is the odd one.
                let k = if f[0] == f[1] {
                    0
                } else if f[1] == f[2] {
                    1
                } else {
                    2
                };
                let (x, y, z) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
                let (fxy, fz) = (b.point_facet[x as usize], b.point_facet[z as usize]);
                let p = b.cut(y, z);
                let q = b.cut(z, x);
                emit([p, z, q], fz);
                // The quad x, y, p, q, split along its shorter diagonal. A cut that snapped to z
                // leaves y, p, z (or z, q, x) on one line: then only the diagonal from the cut
                // keeps the cut point on the grid edge (no T-junction, no zero-area sliver).
                let pos = |i: u32| v3(b.points[i as usize]);
                let from_p = if q == z {
                    true
                } else if p == z {
                    false
                } else {
                    pos(x).distance_squared(pos(p)) <= pos(y).distance_squared(pos(q))
                };
                if from_p {
                    emit([x, y, p], fxy);
                    emit([x, p, q], fxy);
                } else {
                    emit([x, y, q], fxy);
                    emit([y, p, q], fxy);
                }
            }
        }
        Ok(CrystalMesh {
            points: b.points,
            sphere_points: b.sphere_points,
            edge: b.edge,
            triangles,
            triangle_facets,
            facets: b.facets,
            displacement: params.displacement,
            cell_density: params.cell_density,
        })
    }

    /// The unit normal of facet `facet`'s surface at point `point`.
    pub fn normal(&self, point: u32, facet: u32) -> [f32; 3] {
        let u = v3(self.sphere_points[point as usize]);
        let n = v3(self.facets[facet as usize].normal);
        let h = 1.0 + self.displacement * self.edge[point as usize];
        let lift = self.displacement * self.cell_density;
        (h * u + lift * (n - n.dot(u) * u)).normalize().to_array()
    }

    /// One vertex per (point, facet) with the facet's normal: sharp ridges in any renderer.
    pub fn shaded(&self) -> ShadedMesh {
        let mut out = ShadedMesh::default();
        let mut ids: FastMap<(u32, u32), u32> = fast_map::with_capacity(self.points.len() * 3 / 2);
        out.indices.reserve(self.triangles.len() * 3);
        for (t, &f) in self.triangles.iter().zip(&self.triangle_facets) {
            for &p in t {
                let next = out.positions.len() as u32;
                let id = *ids.entry((p, f)).or_insert(next);
                if id == next {
                    out.positions.push(self.points[p as usize]);
                    out.normals.push(self.normal(p, f));
                    out.point_of.push(p);
                    out.facet_of.push(f);
                }
                out.indices.push(id);
            }
        }
        out
    }

    /// Triangles, points, volume, bounds and the smallest triangle's area.
    pub fn stats(&self) -> MeshStats {
        let mut volume = 0.0f64;
        let mut min_area = f64::INFINITY;
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| v3(self.points[i as usize]).as_dvec3());
            volume += a.dot(b.cross(c)) / 6.0;
            min_area = min_area.min(0.5 * (b - a).cross(c - a).length());
        }
        let mut bounds = [[f32::INFINITY; 3], [f32::NEG_INFINITY; 3]];
        for p in &self.points {
            for k in 0..3 {
                bounds[0][k] = bounds[0][k].min(p[k]);
                bounds[1][k] = bounds[1][k].max(p[k]);
            }
        }
        MeshStats {
            triangles: self.triangles.len(),
            points: self.points.len(),
            volume,
            bounds,
            min_area,
        }
    }

    /// Checks that the welded mesh is closed and 2-manifold with consistent winding: every
    /// directed edge appears exactly once and its reverse exactly once, every point is used,
    /// and no triangle repeats a point or has (numerically) zero area.
    pub fn check_closed(&self) -> Result<(), String> {
        let mut directed: FastMap<(u32, u32), u32> =
            fast_map::with_capacity(self.triangles.len() * 3);
        let mut used = vec![false; self.points.len()];
        for (i, t) in self.triangles.iter().enumerate() {
            if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
                return Err(format!("triangle {i} repeats a point: {t:?}"));
            }
            let [a, b, c] = t.map(|k| v3(self.points[k as usize]));
            let area2 = (b - a).cross(c - a).length_squared();
            if area2 <= 0.0 {
                return Err(format!("triangle {i} has zero area: {t:?}"));
            }
            for k in 0..3 {
                used[t[k] as usize] = true;
                let e = (t[k], t[(k + 1) % 3]);
                if let Some(other) = directed.insert(e, i as u32) {
                    return Err(format!(
                        "edge {e:?} is used twice in the same direction (triangles {other} and \
                         {i}): not 2-manifold or inconsistently wound"
                    ));
                }
            }
        }
        for (&(a, b), &t) in &directed {
            if !directed.contains_key(&(b, a)) {
                return Err(format!(
                    "edge ({a}, {b}) of triangle {t} has no neighbour: the mesh is open"
                ));
            }
        }
        if let Some(p) = used.iter().position(|u| !u) {
            return Err(format!("point {p} is in no triangle"));
        }
        Ok(())
    }

    /// The colour the render gives a vertex of `facet` at `point`, in linear light, with the
    /// render's alpha `1 - edge · transparency` (the colour modes of
    /// `shaders/include/crystal_fragment.glsl`; lighting left to the renderer that imports it).
    pub fn albedo(&self, params: &CrystalParams, point: u32, facet: u32) -> [f32; 4] {
        let e = self.edge[point as usize].max(0.0);
        let base = params.base_color.to_linear();
        let main = params.main_color.to_linear();
        let mix = |a: [f32; 3], b: [f32; 3], t: f32| v3(a).lerp(v3(b), t).to_array();
        let albedo = match params.color_mode {
            ColorMode::Blend => mix(base, main, params.color_blend),
            ColorMode::Noise => mix(base, main, params.color_blend * (2.0 * e).clamp(0.0, 1.0)),
            ColorMode::Cells => mix(
                base,
                hue_color(self.facets[facet as usize].value, 0.7, 0.95),
                params.color_blend,
            ),
        };
        let alpha = (1.0 - e * params.transparency).clamp(0.0, 1.0);
        [albedo[0], albedo[1], albedo[2], alpha]
    }
}

/// The specular colour in linear light, scaled by the specular strength.
pub fn specular_linear(params: &CrystalParams) -> [f32; 3] {
    let s: Srgb8 = params.specular_color;
    s.to_linear().map(|c| c * params.specular_strength)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed() -> CrystalParams {
        CrystalParams::SEED
    }

    #[test]
    fn the_mesh_is_closed_manifold_and_outward() {
        let m = CrystalMesh::build(&seed(), 24).unwrap();
        m.check_closed().unwrap();
        let s = m.stats();
        assert!(s.volume > 4.0 / 3.0 * std::f64::consts::PI, "{s:?}");
        // No slivers: the smallest triangle is not far below the grid's.
        let grid_area = 4.0 * std::f64::consts::PI / (20.0 * 24.0 * 24.0);
        assert!(s.min_area > 1e-4 * grid_area, "{s:?}");
        assert!(
            s.triangles > 20 * 24 * 24,
            "the ridge cuts add triangles: {s:?}"
        );
    }

    #[test]
    fn points_lie_on_the_displaced_surface() {
        let p = seed();
        let m = CrystalMesh::build(&p, 16).unwrap();
        for (i, &u) in m.sphere_points.iter().enumerate().step_by(37) {
            let s = noise::crystal_surface(u, p.cell_density, p.displacement, p.seed);
            let q = m.points[i];
            assert!(v3(s).distance_squared(v3(q)) < 1e-10, "{i}: {s:?} {q:?}");
        }
    }

    #[test]
    fn normals_are_the_facets_surface_normals() {
        // Against a finite-difference normal of the facet's own surface function.
        let p = seed();
        let m = CrystalMesh::build(&p, 16).unwrap();
        let mut checked = 0;
        for (t, &f) in m.triangles.iter().zip(&m.triangle_facets).step_by(11) {
            let fc = m.facets[f as usize];
            let u = m.sphere_points[t[0] as usize];
            let k = p.cell_density;
            let surface = |u: [f32; 3]| {
                let v = noise::voronoi(u.map(|c| c * k), p.seed);
                (v.cell == fc.cell && v.across == fc.across)
                    .then(|| u.map(|c| c * (1.0 + p.displacement * v.edge)))
            };
            // Two small steps on the sphere inside the facet, if both stay on it.
            let uv = v3(u);
            let (ta, tb) = uv.any_orthonormal_pair();
            let step = |t: Vec3| (uv + 1e-3 * t).normalize().to_array();
            let (Some(s0), Some(sa), Some(sb)) = (surface(u), surface(step(ta)), surface(step(tb)))
            else {
                continue;
            };
            let (s0, sa, sb) = (v3(s0), v3(sa), v3(sb));
            let fd = (sa - s0).cross(sb - s0).normalize();
            // The pair's orientation is arbitrary: compare directions up to sign, then check
            // that the normal points outwards.
            let n = v3(m.normal(t[0], f));
            assert!(fd.dot(n).abs() > 0.999, "{fd:?} vs {n:?}");
            assert!(n.dot(uv) > 0.0, "{n:?} points inwards at {uv:?}");
            checked += 1;
        }
        assert!(checked > 50, "{checked}");
    }

    #[test]
    fn shaded_vertices_split_at_ridges_only() {
        let m = CrystalMesh::build(&seed(), 16).unwrap();
        let s = m.shaded();
        assert_eq!(s.indices.len(), m.triangles.len() * 3);
        assert!(s.positions.len() > m.points.len(), "ridges split vertices");
        assert!(s.positions.len() < 2 * m.points.len());
        for n in &s.normals {
            assert!((v3(*n).length_squared() - 1.0).abs() < 1e-4);
        }
    }

    #[test]
    fn the_parallel_map_keeps_the_order() {
        let items: Vec<u32> = (0..100_003).collect();
        let doubled = parallel_map(&items, |&x| 2 * x);
        assert_eq!(doubled, items.iter().map(|x| 2 * x).collect::<Vec<_>>());
    }

    #[test]
    fn detail_out_of_range_is_refused() {
        assert!(CrystalMesh::build(&seed(), 3)
            .unwrap_err()
            .contains("detail 3"));
        assert!(CrystalMesh::build(&seed(), MAX_DETAIL + 1).is_err());
    }
}
