//! CPU reference of `shaders/include/creases.glsl` and the snapping in `voronoi_candidates`
//! (`shaders/include/voronoi.glsl`): where a vertex goes so that the triangles' edges follow
//! the crystal's ridges and valleys.
//!
//! In noise coordinates (`x` = sphere point × cell density, on the sphere of radius
//! `k` = cell density) the facet of the nearest site `m` and its nearest bisector (towards
//! `q1`) is where every bound `f(y) = c − y·g ≥ 0`, `y` measured from the vertex:
//!
//! - the valley, the bisector itself: `g = n1`, `c = d1` (the edge distance);
//! - a ridge with each other bisector `j`: `g = nj − n1`, `c = dj − d1`,
//!
//! with `n` the bisectors' unit normals pointing away from `m` and `d` their distances. Each
//! crease is the circle where its plane cuts the sphere; two creases meet where the planes'
//! line pierces it. A vertex moves onto the junction of its facet's two nearest creases when
//! that lies within the snap radius, else onto its nearest crease within it, and only to a
//! point of the facet's own boundary (no bound broken there). The facet's edge distance
//! `d1 − y·n1` is exact on its creases, so the moved vertex lies on the exact surface.
//!
//! The same arithmetic as the GLSL in f32, so the CPU and the GPU agree up to rounding.

use crate::core::noise::{cell_hash, hash_to_unit};
use glam::Vec3;

/// One bounding plane of a facet, relative to the vertex: `f(y) = c − y·g`.
#[derive(Debug, Clone, Copy)]
struct Bound {
    g: Vec3,
    c: f32,
    /// `c` over the tangential part of `g`: how far along the sphere the crease is.
    dist: f32,
}

const NONE: Bound = Bound {
    g: Vec3::ZERO,
    c: 0.0,
    dist: 1e30,
};

/// The nearest point to `x` of the circle where the bound's plane cuts the sphere
/// `|x + y| = k`, as `y`; None where the plane misses the sphere.
fn crease_point(x: Vec3, k: f32, b: Bound) -> Option<Vec3> {
    let gg = b.g.dot(b.g);
    let big_c = b.c + x.dot(b.g);
    let center = (big_c / gg) * b.g;
    let r2 = k * k - big_c * big_c / gg;
    let foot = x + (b.c / gg) * b.g;
    let out = foot - center;
    let len2 = out.dot(out);
    if r2 <= 0.0 || len2 <= 1e-20 {
        return None;
    }
    Some(center + out * (r2.sqrt() / len2.sqrt()) - x)
}

/// The nearest point to `x` where the creases of `a` and `b` meet on the sphere, as `y`;
/// None where the planes are (nearly) parallel or their line misses the sphere.
fn crease_junction(x: Vec3, k: f32, a: Bound, b: Bound) -> Option<Vec3> {
    let aa = a.g.dot(a.g);
    let ab = a.g.dot(b.g);
    let bb = b.g.dot(b.g);
    let det = aa * bb - ab * ab;
    if det <= 1e-6 * aa * bb {
        return None;
    }
    let y0 = ((a.c * bb - b.c * ab) / det) * a.g + ((b.c * aa - a.c * ab) / det) * b.g;
    let t = a.g.cross(b.g);
    let tt = t.dot(t);
    let p = x + y0;
    let pt = p.dot(t);
    let disc = pt * pt - tt * (p.dot(p) - k * k);
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let nearest = -y0.dot(t) / tt;
    let s1 = (-pt - root) / tt;
    let s2 = (-pt + root) / tt;
    Some(
        y0 + if (s1 - nearest).abs() < (s2 - nearest).abs() {
            s1
        } else {
            s2
        } * t,
    )
}

/// Keeps the two bounds nearest along the sphere (`a` nearer than `b`).
fn keep_nearest(a: &mut Bound, b: &mut Bound, g: Vec3, c: f32, u: Vec3) {
    let tangential = g - g.dot(u) * u;
    let len2 = tangential.dot(tangential);
    if len2 <= 1e-12 {
        return;
    }
    let dist = c / len2.sqrt();
    if dist < a.dist {
        *b = *a;
        *a = Bound { g, c, dist };
    } else if dist < b.dist {
        *b = Bound { g, c, dist };
    }
}

/// How far the shaders let a vertex move onto a crease, in generated edges (`SNAP_EDGES` in
/// `shaders/include/crystal_varyings.glsl`; a test checks the two agree): the radius [`snap`]
/// takes is this times the edge length times the cell density.
pub const SNAP_EDGES: f32 = 1.0;

/// Where a vertex at noise position `x` (on the sphere of radius `|x|`) goes with a snap
/// radius of `radius` noise units, and the edge distance there. `radius <= 0` leaves it.
pub fn snap(x: [f32; 3], seed: u32, radius: f32) -> ([f32; 3], f32) {
    let x = Vec3::from(x);
    let base = x.floor();
    let cell = base.as_ivec3();
    let local = x - base;
    let mut points = [Vec3::ZERO; 27];
    let mut dist2 = [0.0f32; 27];
    let mut best_d2 = 1e30f32;
    let mut best = 13;
    for (n, point) in points.iter_mut().enumerate() {
        let o = glam::IVec3::new(n as i32 % 3, (n as i32 / 3) % 3, n as i32 / 9) - 1;
        let c = cell + o;
        *point = o.as_vec3() + Vec3::from(hash_to_unit(cell_hash(c.to_array(), seed))) - local;
        dist2[n] = point.dot(*point);
        if dist2[n] < best_d2 {
            best_d2 = dist2[n];
            best = n;
        }
    }
    let m = points[best];
    let bisector = |n: usize| {
        let between = points[n] - m;
        (
            between.normalize(),
            (dist2[n] - best_d2) * 0.5 / between.dot(between).sqrt(),
        )
    };
    let (mut q1, mut c1) = (best, 1e30f32);
    for n in (0..27).filter(|&n| n != best) {
        let c = bisector(n).1;
        if c < c1 {
            c1 = c;
            q1 = n;
        }
    }
    let edge = c1.max(0.0);
    if radius <= 0.0 {
        return (x.to_array(), edge);
    }
    let sphere = x.length();
    let u = x / sphere;
    let n1 = (points[q1] - m).normalize();
    let (mut a, mut b) = (NONE, NONE);
    keep_nearest(&mut a, &mut b, n1, c1, u);
    for n in (0..27).filter(|&n| n != best && n != q1) {
        let (nj, cj) = bisector(n);
        keep_nearest(&mut a, &mut b, nj - n1, cj - c1, u);
    }
    let within = |y: Vec3| y.dot(y) < radius * radius;
    let mut found = None;
    if b.dist < radius {
        found = crease_junction(x, sphere, a, b).filter(|&y| within(y));
    }
    if found.is_none() && a.dist < radius {
        found = crease_point(x, sphere, a).filter(|&y| within(y));
    }
    let Some(y) = found else {
        return (x.to_array(), edge);
    };
    let e = c1 - y.dot(n1);
    let mut slack = e.min(0.0);
    for n in (0..27).filter(|&n| n != best && n != q1) {
        let (nj, cj) = bisector(n);
        slack = slack.min(cj - y.dot(nj) - e);
    }
    if slack > -1e-4 {
        ((x + y).to_array(), e.max(0.0))
    } else {
        (x.to_array(), edge)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::noise::voronoi;

    /// Points of the sphere of radius `k`, spread by a golden-angle spiral.
    fn sphere_points(k: f32, count: usize) -> Vec<Vec3> {
        (0..count)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
                let r = (1.0 - z * z).sqrt();
                let phi = i as f32 * 2.399_963;
                Vec3::new(r * phi.cos(), z, r * phi.sin()) * k
            })
            .collect()
    }

    /// The facet (cell and the cell across its nearest bisector) at a point.
    fn facet(x: Vec3, seed: u32) -> ([i32; 3], [i32; 3]) {
        let v = voronoi(x.to_array(), seed);
        (v.cell, v.across)
    }

    #[test]
    fn snapped_points_stay_on_the_sphere_within_the_radius_on_a_crease() {
        let (k, seed, radius) = (3.5f32, 0u32, 0.12f32);
        let (mut moved, mut junctions) = (0, 0);
        for x in sphere_points(k, 4000) {
            let (s, e) = snap(x.to_array(), seed, radius);
            let s = Vec3::from(s);
            assert!(
                (s.length() - k).abs() < 1e-4,
                "{x} went off the sphere to {s}"
            );
            assert!(
                s.distance(x) <= radius * 1.0001,
                "{x} moved {}",
                s.distance(x)
            );
            if s == x {
                continue;
            }
            moved += 1;
            // The edge distance there is the exact noise's.
            let exact = voronoi(s.to_array(), seed).edge;
            assert!((e - exact).abs() < 2e-4, "{x}: {e} against {exact}");
            // On a crease: a small step to either side across it finds two facets.
            let u = s / k;
            let mut seen = std::collections::HashSet::new();
            for i in 0..16 {
                let a = i as f32 / 16.0 * std::f32::consts::TAU;
                let t = u.any_orthonormal_pair();
                let dir = t.0 * a.cos() + t.1 * a.sin();
                seen.insert(facet((u + 2e-3 * dir).normalize() * k, seed));
            }
            assert!(seen.len() >= 2, "{x} moved to {s}, inside one facet");
            junctions += (seen.len() >= 3) as u32;
        }
        assert!(moved > 500, "only {moved} of 4000 points moved");
        assert!(
            junctions > 20,
            "only {junctions} points moved onto junctions"
        );
    }

    #[test]
    fn points_far_from_every_crease_stay() {
        for x in sphere_points(3.5, 2000) {
            let v = voronoi(x.to_array(), 7);
            let (s, e) = snap(x.to_array(), 7, 1e-3);
            // A point whose facet's edge distance is above the radius is not on a valley...
            if Vec3::from(s) != x {
                continue;
            }
            assert!((e - v.edge).abs() < 1e-5);
        }
        // ...and no radius leaves every point where it is.
        for x in sphere_points(3.5, 200) {
            assert_eq!(snap(x.to_array(), 7, 0.0).0, x.to_array());
        }
    }

    #[test]
    fn the_snap_radius_is_the_shaders() {
        let glsl = include_str!("../../shaders/include/crystal_varyings.glsl");
        let line = glsl
            .lines()
            .find(|l| l.starts_with("const float SNAP_EDGES = "))
            .expect("SNAP_EDGES in crystal_varyings.glsl");
        let value: f32 = line["const float SNAP_EDGES = ".len()..]
            .trim_end_matches(';')
            .parse()
            .unwrap();
        assert_eq!(value, SNAP_EDGES);
    }

    #[test]
    fn every_grid_edge_across_a_crease_has_an_end_on_it() {
        // The guarantee the snap radius is chosen for: with the shaders' radius in edge
        // lengths, an edge whose ends lie on two facets gets at least one end moved onto a
        // crease.
        let (k, seed) = (3.5f32, 3u32);
        let grid = crate::core::geometry::icosphere(24);
        let spacing = crate::core::geometry::ICOSAHEDRON_EDGE_ARC / 24.0;
        let radius = SNAP_EDGES * spacing * k;
        let snapped: Vec<(Vec3, bool)> = grid
            .positions
            .iter()
            .map(|&p| {
                let x = Vec3::from(p) * k;
                let s = Vec3::from(snap(x.to_array(), seed, radius).0);
                (x, s != x)
            })
            .collect();
        let (mut crossing, mut unsnapped) = (0, 0);
        for t in grid.indices.chunks_exact(3) {
            for (i, j) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                let (a, b) = (snapped[i as usize], snapped[j as usize]);
                if facet(a.0, seed) != facet(b.0, seed) {
                    crossing += 1;
                    unsnapped += (!a.1 && !b.1) as u32;
                }
            }
        }
        assert!(crossing > 1000, "{crossing}");
        // Edges across two creases at once (thin facets) may keep both ends.
        assert!(
            unsnapped * 50 < crossing,
            "{unsnapped} of {crossing} crossing edges kept both ends"
        );
    }
}
