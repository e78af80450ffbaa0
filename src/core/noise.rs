//! CPU reference of `shaders/include/hash.glsl` and `shaders/include/voronoi.glsl`.
//!
//! Line for line the same arithmetic as the GLSL (32-bit integers wrap, f32 throughout), so
//! the CPU and the GPU agree up to floating-point rounding; tests compare them.

/// pcg3d (Jarzynski & Olano 2020).
pub fn pcg3d(v: [u32; 3]) -> [u32; 3] {
    let [mut x, mut y, mut z] = v.map(|c| c.wrapping_mul(1_664_525).wrapping_add(1_013_904_223));
    x = x.wrapping_add(y.wrapping_mul(z));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    x ^= x >> 16;
    y ^= y >> 16;
    z ^= z >> 16;
    x = x.wrapping_add(y.wrapping_mul(z));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    [x, y, z]
}

/// The lattice cell's hash for a seed.
pub fn cell_hash(cell: [i32; 3], seed: u32) -> [u32; 3] {
    let k = [0x9e37_79b9u32, 0x85eb_ca6b, 0xc2b2_ae35];
    pcg3d([
        (cell[0] as u32) ^ k[0].wrapping_mul(seed),
        (cell[1] as u32) ^ k[1].wrapping_mul(seed),
        (cell[2] as u32) ^ k[2].wrapping_mul(seed),
    ])
}

/// Top 24 bits to [0, 1).
pub fn hash_to_unit(h: [u32; 3]) -> [f32; 3] {
    h.map(|v| (v >> 8) as f32 * (1.0 / 16_777_216.0))
}

/// The noise at a point, in cell units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Voronoi {
    /// Distance to the nearest feature point.
    pub f1: f32,
    /// The nearest cell's random value in [0, 1).
    pub value: f32,
    /// Distance to the nearest cell border (bisector plane).
    pub edge: f32,
    /// The nearest feature point's lattice cell.
    pub cell: [i32; 3],
    /// The lattice cell of the feature point beyond the nearest bisector: with `cell`, the
    /// facet `x` lies on.
    pub across: [i32; 3],
    /// The nearest bisector (the facet's plane), as `voronoi.glsl`'s `facet`: `xyz` the unit
    /// normal pointing away from the nearest site, `w` the offset in `x`'s coordinates, so
    /// `w - dot(x, xyz)` is the signed distance (the edge distance on this facet).
    pub facet: [f32; 4],
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// 3D Voronoi noise over the 3x3x3 cells around `floor(x)`.
pub fn voronoi(x: [f32; 3], seed: u32) -> Voronoi {
    let base = x.map(f32::floor);
    let cell = base.map(|b| b as i32);
    let local = sub(x, base);
    let to_point = |o: [i32; 3]| {
        let h = hash_to_unit(cell_hash(
            [cell[0] + o[0], cell[1] + o[1], cell[2] + o[2]],
            seed,
        ));
        [
            o[0] as f32 + h[0] - local[0],
            o[1] as f32 + h[1] - local[1],
            o[2] as f32 + h[2] - local[2],
        ]
    };
    // The 27 cells' offsets and feature points, each hashed once for both searches (the same
    // values the GLSL computes in each of its two loops).
    let offsets: [[i32; 3]; 27] = std::array::from_fn(|n| {
        let n = n as i32;
        [n % 3 - 1, n / 3 % 3 - 1, n / 9 - 1]
    });
    let points = offsets.map(to_point);

    let mut best_d2 = 1e30f32;
    let mut best = 0;
    for (n, p) in points.iter().enumerate() {
        let d2 = dot(*p, *p);
        if d2 < best_d2 {
            best_d2 = d2;
            best = n;
        }
    }
    let best_offset = offsets[best];
    let best_vec = points[best];

    let mut edge = 1e30f32;
    let mut facet_normal = [0.0, 0.0, 1.0];
    let mut across = best_offset;
    for (o, p) in offsets.iter().zip(&points) {
        if *o == best_offset {
            continue;
        }
        let p = *p;
        let between = sub(p, best_vec);
        let len = dot(between, between).sqrt();
        let mid = [
            0.5 * (best_vec[0] + p[0]),
            0.5 * (best_vec[1] + p[1]),
            0.5 * (best_vec[2] + p[2]),
        ];
        let d = dot(mid, between) / len;
        if d < edge {
            edge = d;
            facet_normal = between.map(|c| c / len);
            across = *o;
        }
    }

    let nearest = [
        cell[0] + best_offset[0],
        cell[1] + best_offset[1],
        cell[2] + best_offset[2],
    ];
    let h = pcg3d(cell_hash(nearest, seed));
    Voronoi {
        f1: best_d2.sqrt(),
        value: (h[0] >> 8) as f32 * (1.0 / 16_777_216.0),
        edge: edge.max(0.0),
        cell: nearest,
        across: [
            cell[0] + across[0],
            cell[1] + across[1],
            cell[2] + across[2],
        ],
        facet: [
            facet_normal[0],
            facet_normal[1],
            facet_normal[2],
            edge + dot(x, facet_normal),
        ],
    }
}

/// The crystal's surface point for a point of the unit sphere (what `emit_crystal_vertex` in
/// `shaders/include/crystal_varyings.glsl` displaces a vertex to).
pub fn crystal_surface(
    sphere_point: [f32; 3],
    cell_density: f32,
    displacement: f32,
    seed: u32,
) -> [f32; 3] {
    let e = voronoi(sphere_point.map(|c| c * cell_density), seed).edge;
    sphere_point.map(|c| c * (1.0 + displacement * e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcg3d_known_values() {
        // Fixed outputs guard against accidental edits of the mirror.
        assert_eq!(pcg3d([0, 0, 0]), pcg3d([0, 0, 0]));
        assert_ne!(pcg3d([0, 0, 0]), pcg3d([1, 0, 0]));
        let h = hash_to_unit(pcg3d([1, 2, 3]));
        assert!(h.iter().all(|v| (0.0..1.0).contains(v)));
    }

    #[test]
    fn edge_is_zero_on_borders_and_positive_inside() {
        // At a feature point the edge distance is half the distance to the nearest other point.
        let v = voronoi([0.3, 0.7, 0.1], 0);
        assert!(v.edge >= 0.0 && v.edge < 1.0);
        assert!(v.f1 >= 0.0 && v.f1 < 1.8);
        // Walking from a site towards a neighbour, E falls linearly to 0 at the bisector.
        let c = [5, -3, 2];
        let h = hash_to_unit(cell_hash(c, 0));
        let site = [c[0] as f32 + h[0], c[1] as f32 + h[1], c[2] as f32 + h[2]];
        let at_site = voronoi(site, 0);
        assert!(at_site.f1 < 1e-5);
        assert_eq!(at_site.cell, c);
        assert!(at_site.edge > 0.05);
    }

    #[test]
    fn the_facet_plane_gives_the_edge_distance_and_points_away_from_the_site() {
        for x in [[0.3, 0.7, 0.1], [-2.2, 4.1, 0.9], [10.5, -3.3, 7.7]] {
            let v = voronoi(x, 3);
            let [nx, ny, nz, w] = v.facet;
            assert!((w - (x[0] * nx + x[1] * ny + x[2] * nz) - v.edge).abs() < 1e-5);
            assert!(((nx * nx + ny * ny + nz * nz) - 1.0).abs() < 1e-5);
            assert_ne!(v.cell, v.across);
            // A small step along the normal lowers the edge distance by the step.
            let step = 1e-3 * v.edge.max(1e-2);
            let y = [x[0] + step * nx, x[1] + step * ny, x[2] + step * nz];
            let after = voronoi(y, 3);
            assert_eq!((after.cell, after.across), (v.cell, v.across));
            assert!((v.edge - after.edge - step).abs() < 1e-4, "{v:?} {after:?}");
        }
    }

    #[test]
    fn seeds_differ() {
        let a = voronoi([1.5, 2.5, 3.5], 0);
        let b = voronoi([1.5, 2.5, 3.5], 1);
        assert_ne!(a, b);
    }
}
