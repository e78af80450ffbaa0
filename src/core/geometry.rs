//! The base geometry: icosahedron patches for tessellation and a CPU-subdivided icosphere for
//! the mesh path. Both put vertices on the unit sphere; the shaders displace them.

use crate::core::fast_map::FastMap;

/// The 12 vertices of the unit icosahedron.
pub fn icosahedron_vertices() -> [[f32; 3]; 12] {
    let t = (1.0 + 5.0f32.sqrt()) / 2.0;
    let raw = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    raw.map(normalize)
}

/// The arc of an icosahedron edge on the unit sphere, `acos(1 / sqrt(5))` radians (the
/// shaders' `ICOSAHEDRON_EDGE_ARC`): an icosphere of level `L` has generated edges of about
/// this over `L`.
pub const ICOSAHEDRON_EDGE_ARC: f32 = 1.107_148_7;

/// The 20 faces, counter-clockwise seen from outside.
pub const ICOSAHEDRON_FACES: [[u32; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

fn normalize(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

/// The tessellation path's patch list: 20 patches of 3 control points (60 positions).
pub fn icosahedron_patches() -> Vec<[f32; 3]> {
    let v = icosahedron_vertices();
    ICOSAHEDRON_FACES
        .iter()
        .flat_map(|f| f.map(|i| v[i as usize]))
        .collect()
}

/// An indexed triangle mesh on the unit sphere.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Positions on the unit sphere.
    pub positions: Vec<[f32; 3]>,
    /// Triangle indices, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

/// The icosahedron with every face cut into `level`² triangles on a barycentric grid (the
/// tessellator's equal-spacing pattern), projected onto the sphere. Shared edge vertices are
/// computed once from a canonical key, so the mesh is watertight.
pub fn icosphere(level: u32) -> Mesh {
    let n = level.max(1);
    let corners = icosahedron_vertices();
    let mut positions = Vec::new();
    let mut lookup: FastMap<Vec<(u32, u32)>, u32> = FastMap::default();
    let mut indices = Vec::with_capacity(ICOSAHEDRON_FACES.len() * (n * n * 3) as usize);

    let mut vertex = |face: [u32; 3], weights: [u32; 3]| -> u32 {
        // Canonical key: (corner, weight) pairs with nonzero weight, sorted by corner.
        let mut key: Vec<(u32, u32)> = face
            .iter()
            .zip(weights)
            .filter(|(_, w)| *w > 0)
            .map(|(c, w)| (*c, w))
            .collect();
        key.sort_unstable();
        if let Some(&i) = lookup.get(&key) {
            return i;
        }
        let mut p = [0.0f32; 3];
        for &(c, w) in &key {
            let t = w as f32 / n as f32;
            for (pk, ck) in p.iter_mut().zip(corners[c as usize]) {
                *pk += t * ck;
            }
        }
        let i = positions.len() as u32;
        positions.push(normalize(p));
        lookup.insert(key, i);
        i
    };

    for face in ICOSAHEDRON_FACES {
        // Grid point (i, j): weight n-i-j on corner 0, i on corner 1, j on corner 2.
        let mut idx = |i: u32, j: u32| vertex(face, [n - i - j, i, j]);
        for j in 0..n {
            for i in 0..(n - j) {
                let a = idx(i, j);
                let b = idx(i + 1, j);
                let c = idx(i, j + 1);
                indices.extend_from_slice(&[a, b, c]);
                if i + j + 1 < n {
                    let d = idx(i + 1, j + 1);
                    indices.extend_from_slice(&[b, d, c]);
                }
            }
        }
    }
    Mesh { positions, indices }
}

#[cfg(test)]
mod tests {
    use super::*;

    use glam::Vec3;

    #[test]
    fn faces_wind_outwards() {
        for level in [1, 3] {
            let m = icosphere(level);
            for t in m.indices.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.positions[t[k] as usize]));
                assert!((b - a).cross(c - a).dot(a) > 0.0, "face winds inwards");
            }
        }
    }

    #[test]
    fn counts_and_watertight() {
        for level in [1u32, 2, 5, 16] {
            let m = icosphere(level);
            assert_eq!(m.indices.len() as u32, 20 * level * level * 3);
            // Euler: V = 10 n^2 + 2 for a subdivided icosahedron.
            assert_eq!(m.positions.len() as u32, 10 * level * level + 2);
            assert!(m
                .positions
                .iter()
                .all(|p| (Vec3::from(*p).length() - 1.0).abs() < 1e-5));
        }
    }
}
