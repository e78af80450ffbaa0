//! A bounding volume hierarchy over a triangle mesh, for rays: built on the CPU with the surface
//! area heuristic, flattened into one array of `vec4` words that the gem's shaders walk
//! (`shaders/include/bvh.glsl`, the GPU mirror of [`Bvh::closest`]).
//!
//! # The build
//!
//! Top down over the triangles' centroids: at each node, 16 bins on each of the three axes,
//! the split of least SAH cost (a node's traversal costs one triangle test; a triangle test is
//! weighted by the share of the node's area its side covers), or a leaf where that is cheaper
//! and the node holds at most [`MAX_LEAF`] triangles. A node whose centroids all coincide, or one
//! at [`MAX_DEPTH`], is split at its median instead, so leaves never hold more than
//! [`MAX_LEAF`]; a tree deeper than [`MAX_DEPTH`] (more than the traversal's stack holds) is
//! refused. The
//! result depends on the triangles alone (no threads, no hashing).
//!
//! # The layout ([`Bvh::gpu_words`])
//!
//! Word 0: the node count, the first triangle's word, the triangle count and the depth (as
//! `u32` bits). Then one node per inner node of the tree, four words each, holding both
//! children's boxes: `(left min, left ref)`, `(left max, right ref)`, `(right min, 0)`,
//! `(right max, 0)`; a ref is a node index, or for a leaf [`LEAF`] `| count << 24 | first`.
//! Node 0 is the root's. Then the triangles in leaf order, three words each:
//! `(v0, payload.x)`, `(v1 - v0, payload.y)`, `(v2 - v0, payload.z)`; the payload is a vector
//! the caller gives each triangle (the gem puts the facet's normal there, for the exact
//! surface's normal at a hit).
//!
//! # The traversal
//!
//! Nearest child first, the farther pushed on a stack; a child's box is entered only where it
//! begins before the nearest hit found so far. Triangles by Möller–Trumbore with a barycentric
//! slack of [`EDGE_SLACK`] (a ray through a shared edge meets at least one of its triangles),
//! seen from one [`Side`]: a ray from inside a closed mesh wound counter-clockwise seen from
//! outside takes only the triangles it leaves through, so that the surface it starts on (or
//! just off) is never taken for the next one.

use glam::Vec3;

/// The most triangles a leaf holds.
pub const MAX_LEAF: usize = 4;
/// The deepest a tree grows (root at depth 1): the GPU traversal's stack has this many entries.
pub const MAX_DEPTH: u32 = 40;
/// A child reference's leaf bit.
pub const LEAF: u32 = 0x8000_0000;
/// How far outside its edges a triangle still counts as hit, in barycentric units.
pub const EDGE_SLACK: f32 = 1e-6;
/// The most triangles a tree holds (a leaf's first triangle has 24 bits).
pub const MAX_TRIANGLES: usize = 1 << 24;
/// Bins per axis of the SAH split search.
const BINS: usize = 16;

/// Which crossings of a triangle a ray takes: every one, only from the side its outward normal
/// (counter-clockwise winding) points to, or only towards that side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Both sides.
    Any,
    /// Against the triangle's normal: a ray from outside coming in.
    Entering,
    /// Along the triangle's normal: a ray from inside going out.
    Leaving,
}

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The least corner.
    pub min: Vec3,
    /// The greatest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box that holds nothing (grows from here).
    pub const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    fn join(&mut self, other: &Aabb) {
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }

    /// Half the surface area (0 for an empty box).
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    /// Where the ray (`inv_dir` the reciprocal of its direction, [`inverse_direction`]) is
    /// inside the box within (`t_min`, `t_max`): its entry, if any.
    pub fn entry(&self, origin: Vec3, inv_dir: Vec3, t_min: f32, t_max: f32) -> Option<f32> {
        let t0 = (self.min - origin) * inv_dir;
        let t1 = (self.max - origin) * inv_dir;
        let near = t0.min(t1).max_element().max(t_min);
        let far = t0.max(t1).min_element().min(t_max);
        (near <= far).then_some(near)
    }
}

/// The reciprocal of a direction, each component at least 1e-12 in size (so that a ray
/// parallel to a box's face gives ±1e12, never a NaN): as `bvh.glsl` computes it.
pub fn inverse_direction(dir: Vec3) -> Vec3 {
    let safe = |c: f32| {
        if c.abs() > 1e-12 {
            c
        } else if c < 0.0 {
            -1e-12
        } else {
            1e-12
        }
    };
    Vec3::new(1.0 / safe(dir.x), 1.0 / safe(dir.y), 1.0 / safe(dir.z))
}

/// One triangle of a tree: its corner, two edges and the caller's payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    /// The first corner.
    pub v0: Vec3,
    /// The second corner minus the first.
    pub e1: Vec3,
    /// The third corner minus the first.
    pub e2: Vec3,
    /// The caller's vector (the gem's facet normal).
    pub payload: Vec3,
}

impl Triangle {
    /// The triangle with corners `v` (counter-clockwise seen from the side its normal faces).
    pub fn new(v: [Vec3; 3], payload: Vec3) -> Self {
        Self {
            v0: v[0],
            e1: v[1] - v[0],
            e2: v[2] - v[0],
            payload,
        }
    }

    /// The unit normal of its plane, on the side it is wound counter-clockwise from.
    pub fn face_normal(&self) -> Vec3 {
        self.e1.cross(self.e2).normalize_or_zero()
    }

    /// Where the ray meets it within (`t_min`, `t_max`) from `side`: Möller–Trumbore, the
    /// barycentric coordinates allowed [`EDGE_SLACK`] outside.
    pub fn hit(&self, origin: Vec3, dir: Vec3, t_min: f32, t_max: f32, side: Side) -> Option<f32> {
        let p = dir.cross(self.e2);
        // det = -dir · (e1 × e2): positive for a ray against the normal.
        let det = self.e1.dot(p);
        let facing = match side {
            Side::Any => det.abs() > 1e-20,
            Side::Entering => det > 1e-20,
            Side::Leaving => det < -1e-20,
        };
        if !facing {
            return None;
        }
        let inv = 1.0 / det;
        let s = origin - self.v0;
        let u = s.dot(p) * inv;
        if !(-EDGE_SLACK..=1.0 + EDGE_SLACK).contains(&u) {
            return None;
        }
        let q = s.cross(self.e1);
        let v = dir.dot(q) * inv;
        if v < -EDGE_SLACK || u + v > 1.0 + EDGE_SLACK {
            return None;
        }
        let t = self.e2.dot(q) * inv;
        (t > t_min && t < t_max).then_some(t)
    }
}

/// A ray's nearest hit: the distance along it and the triangle's index in the tree's order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// The distance along the ray (in units of its direction's length).
    pub t: f32,
    /// The triangle, an index into [`Bvh::triangles`].
    pub triangle: u32,
}

/// What a tree measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhStats {
    /// Triangles.
    pub triangles: usize,
    /// Inner nodes (each holds two child boxes).
    pub nodes: usize,
    /// Leaves.
    pub leaves: usize,
    /// The deepest leaf's depth (the root is at 1).
    pub depth: u32,
    /// The bytes of [`Bvh::gpu_words`].
    pub bytes: usize,
    /// The SAH cost of the tree (expected triangle tests and node visits of a random ray
    /// that meets the root's box).
    pub sah_cost: f32,
}

/// A flattened tree: the GPU's nodes, its triangles in leaf order and where each came from.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<[[f32; 4]; 4]>,
    triangles: Vec<Triangle>,
    source: Vec<u32>,
    bounds: Aabb,
    depth: u32,
    leaves: usize,
    sah_cost: f32,
}

/// A node of the tree while it is built.
enum BuildNode {
    Leaf { first: u32, count: u32 },
    Inner { left: usize, right: usize },
}

struct Builder<'a> {
    boxes: &'a [Aabb],
    centroids: &'a [Vec3],
    order: Vec<u32>,
    nodes: Vec<(Aabb, BuildNode)>,
    depth: u32,
}

impl Builder<'_> {
    fn bounds_of(&self, range: std::ops::Range<usize>) -> (Aabb, Aabb) {
        let mut b = Aabb::EMPTY;
        let mut c = Aabb::EMPTY;
        for &i in &self.order[range] {
            b.join(&self.boxes[i as usize]);
            c.grow(self.centroids[i as usize]);
        }
        (b, c)
    }

    /// The best SAH split of `range` (centroid bounds `cb`, node area `area`): (cost, axis,
    /// the bin boundary), the cost in triangle tests.
    fn best_split(
        &self,
        range: std::ops::Range<usize>,
        cb: &Aabb,
        area: f32,
    ) -> Option<(f32, usize, usize)> {
        let mut best: Option<(f32, usize, usize)> = None;
        for axis in 0..3 {
            let lo = cb.min[axis];
            let extent = cb.max[axis] - lo;
            if extent <= 0.0 {
                continue;
            }
            let scale = BINS as f32 / extent;
            let mut bins = [(Aabb::EMPTY, 0u32); BINS];
            for &i in &self.order[range.clone()] {
                let b = (((self.centroids[i as usize][axis] - lo) * scale) as usize).min(BINS - 1);
                bins[b].0.join(&self.boxes[i as usize]);
                bins[b].1 += 1;
            }
            // Areas and counts left of each boundary, then right of it.
            let mut left = [(0.0f32, 0u32); BINS - 1];
            let (mut acc, mut n) = (Aabb::EMPTY, 0);
            for (b, slot) in bins.iter().zip(left.iter_mut()) {
                acc.join(&b.0);
                n += b.1;
                *slot = (acc.half_area(), n);
            }
            let (mut acc, mut n) = (Aabb::EMPTY, 0);
            for boundary in (1..BINS).rev() {
                acc.join(&bins[boundary].0);
                n += bins[boundary].1;
                let (left_area, left_n) = left[boundary - 1];
                if left_n == 0 || n == 0 {
                    continue;
                }
                let cost = 1.0 + (left_area * left_n as f32 + acc.half_area() * n as f32) / area;
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, boundary));
                }
            }
        }
        best
    }

    fn build(&mut self, range: std::ops::Range<usize>, depth: u32) -> usize {
        self.depth = self.depth.max(depth);
        let (bounds, cb) = self.bounds_of(range.clone());
        let count = range.len();
        let leaf = |b: &mut Self| {
            b.nodes.push((
                bounds,
                BuildNode::Leaf {
                    first: range.start as u32,
                    count: count as u32,
                },
            ));
            b.nodes.len() - 1
        };
        if count <= 1 {
            return leaf(self);
        }
        let split = if depth < MAX_DEPTH {
            self.best_split(range.clone(), &cb, bounds.half_area().max(1e-30))
        } else {
            None
        };
        let mid = match split {
            Some((cost, _, _)) if count <= MAX_LEAF && cost >= count as f32 => {
                return leaf(self);
            }
            Some((_, axis, boundary)) => {
                let lo = cb.min[axis];
                let scale = BINS as f32 / (cb.max[axis] - lo);
                let (centroids, slice) = (self.centroids, &mut self.order[range.clone()]);
                let mut i = 0;
                for j in 0..slice.len() {
                    let c = centroids[slice[j] as usize][axis];
                    if (((c - lo) * scale) as usize).min(BINS - 1) < boundary {
                        slice.swap(i, j);
                        i += 1;
                    }
                }
                range.start + i
            }
            None if count <= MAX_LEAF && depth < MAX_DEPTH => return leaf(self),
            None => {
                // Every centroid in one point, or the depth spent: halve by the order along
                // the longest axis of the centroids (ties by index, so the result is fixed).
                let axis = (cb.max - cb.min).max_position();
                let centroids = self.centroids;
                self.order[range.clone()].sort_by(|&a, &b| {
                    centroids[a as usize][axis]
                        .total_cmp(&centroids[b as usize][axis])
                        .then(a.cmp(&b))
                });
                range.start + count / 2
            }
        };
        let index = self.nodes.len();
        self.nodes
            .push((bounds, BuildNode::Inner { left: 0, right: 0 }));
        let left = self.build(range.start..mid, depth + 1);
        let right = self.build(mid..range.end, depth + 1);
        self.nodes[index].1 = BuildNode::Inner { left, right };
        index
    }
}

impl Bvh {
    /// The tree over `triangles` (corners, payload). Fails above [`MAX_TRIANGLES`], or where a
    /// corner is not finite.
    pub fn build(triangles: &[([Vec3; 3], Vec3)]) -> Result<Self, String> {
        if triangles.len() > MAX_TRIANGLES {
            return Err(format!(
                "{} triangles: a ray tree holds at most {MAX_TRIANGLES}",
                triangles.len()
            ));
        }
        if let Some(i) = triangles
            .iter()
            .position(|(v, _)| !v.iter().all(|p| p.is_finite()))
        {
            return Err(format!(
                "triangle {i} has a corner that is not a finite number"
            ));
        }
        let boxes: Vec<Aabb> = triangles
            .iter()
            .map(|(v, _)| {
                let mut b = Aabb::EMPTY;
                v.iter().for_each(|&p| b.grow(p));
                b
            })
            .collect();
        let centroids: Vec<Vec3> = boxes.iter().map(|b| 0.5 * (b.min + b.max)).collect();
        let mut builder = Builder {
            boxes: &boxes,
            centroids: &centroids,
            order: (0..triangles.len() as u32).collect(),
            nodes: Vec::with_capacity(triangles.len() / 2 + 1),
            depth: 0,
        };
        let root = if triangles.is_empty() {
            builder
                .nodes
                .push((Aabb::EMPTY, BuildNode::Leaf { first: 0, count: 0 }));
            0
        } else {
            builder.build(0..triangles.len(), 1)
        };
        let Builder {
            order,
            nodes: tree,
            depth,
            ..
        } = builder;
        // Median splits below MAX_DEPTH's SAH levels could go deeper than the walk's stack.
        if depth > MAX_DEPTH {
            return Err(format!(
                "the ray tree of {} triangles is {depth} levels deep, more than the {MAX_DEPTH} \
                 its walk holds",
                triangles.len()
            ));
        }
        Ok(Self::flatten(&tree, root, order, triangles, depth))
    }

    /// The tree's inner nodes as the GPU reads them, depth first, each followed by its left
    /// subtree; a root that is a leaf gets a node of its own (with an empty right child).
    fn flatten(
        tree: &[(Aabb, BuildNode)],
        root: usize,
        order: Vec<u32>,
        triangles: &[([Vec3; 3], Vec3)],
        depth: u32,
    ) -> Self {
        let bounds = tree[root].0;
        let root_area = bounds.half_area().max(1e-30);
        let mut nodes: Vec<[[f32; 4]; 4]> = Vec::with_capacity(tree.len() / 2 + 1);
        let mut leaves = 0;
        let mut sah_cost = 0.0;
        // (the tree node whose children this GPU node holds, the GPU slot to fill).
        let mut pending = vec![(root, None::<usize>)];
        let leaf_ref = |first: u32, count: u32| LEAF | (count << 24) | first;
        while let Some((node, parent_slot)) = pending.pop() {
            let (left, right) = match tree[node].1 {
                BuildNode::Inner { left, right } => (Some(left), Some(right)),
                BuildNode::Leaf { .. } => (Some(node), None),
            };
            let index = nodes.len();
            if let Some((parent, which)) = parent_slot.map(|s| (s / 2, s % 2)) {
                nodes[parent][which][3] = f32::from_bits(index as u32);
            }
            sah_cost += tree[node].0.half_area() / root_area;
            // Words: (left min, left ref), (left max, right ref), (right min, 0), (right max, 0).
            let mut gpu = [[0.0f32; 4]; 4];
            for (which, child) in [left, right].into_iter().enumerate() {
                let (b, reference) = match child {
                    None => (Aabb::EMPTY, leaf_ref(0, 0)),
                    Some(c) => match tree[c].1 {
                        BuildNode::Leaf { first, count } => {
                            leaves += 1;
                            sah_cost += tree[c].0.half_area() / root_area * count as f32;
                            (tree[c].0, leaf_ref(first, count))
                        }
                        // Filled in when the child's own node is placed.
                        BuildNode::Inner { .. } => (tree[c].0, 0),
                    },
                };
                gpu[2 * which] = [b.min.x, b.min.y, b.min.z, 0.0];
                gpu[2 * which + 1] = [b.max.x, b.max.y, b.max.z, 0.0];
                gpu[which][3] = f32::from_bits(reference);
            }
            nodes.push(gpu);
            // Right first onto the stack, so that the left subtree follows its parent.
            for (which, child) in [(1, right), (0, left)] {
                if let Some(c) = child {
                    if matches!(tree[c].1, BuildNode::Inner { .. }) {
                        pending.push((c, Some(2 * index + which)));
                    }
                }
            }
        }
        let tris = order
            .iter()
            .map(|&i| {
                let (v, payload) = triangles[i as usize];
                Triangle::new(v, payload)
            })
            .collect();
        Self {
            nodes,
            triangles: tris,
            source: order,
            bounds,
            depth,
            leaves,
            sah_cost,
        }
    }

    /// The triangles in the tree's order.
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// The index (in the slice given to [`Bvh::build`]) of each of [`Bvh::triangles`].
    pub fn source(&self) -> &[u32] {
        &self.source
    }

    /// The box around every triangle.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Its size and shape.
    pub fn stats(&self) -> BvhStats {
        BvhStats {
            triangles: self.triangles.len(),
            nodes: self.nodes.len(),
            leaves: self.leaves,
            depth: self.depth,
            bytes: (1 + 4 * self.nodes.len() + 3 * self.triangles.len()) * 16,
            sah_cost: self.sah_cost,
        }
    }

    /// The flattened tree as `bvh.glsl` reads it (see the module's documentation).
    pub fn gpu_words(&self) -> Vec<[f32; 4]> {
        let first_triangle = 1 + 4 * self.nodes.len();
        let mut words = Vec::with_capacity(first_triangle + 3 * self.triangles.len());
        words.push(
            [
                self.nodes.len() as u32,
                first_triangle as u32,
                self.triangles.len() as u32,
                self.depth,
            ]
            .map(f32::from_bits),
        );
        words.extend(self.nodes.iter().flatten());
        for t in &self.triangles {
            words.push([t.v0.x, t.v0.y, t.v0.z, t.payload.x]);
            words.push([t.e1.x, t.e1.y, t.e1.z, t.payload.y]);
            words.push([t.e2.x, t.e2.y, t.e2.z, t.payload.z]);
        }
        words
    }

    /// The nearest triangle the ray `origin + t dir` meets from `side` for `t` in (`t_min`,
    /// `t_max`): the traversal `bvh.glsl` mirrors.
    pub fn closest(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        side: Side,
    ) -> Option<Hit> {
        let inv_dir = inverse_direction(dir);
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        let mut stack = [0u32; MAX_DEPTH as usize];
        let mut top = 0;
        let mut node = 0u32;
        let v3 = |w: [f32; 4]| Vec3::new(w[0], w[1], w[2]);
        loop {
            let n = &self.nodes[node as usize];
            let refs = [n[0][3].to_bits(), n[1][3].to_bits()];
            let boxes = [
                Aabb {
                    min: v3(n[0]),
                    max: v3(n[1]),
                },
                Aabb {
                    min: v3(n[2]),
                    max: v3(n[3]),
                },
            ];
            // Both boxes against the nearest hit before either leaf is tested (as bvh.glsl).
            let mut entry = boxes.map(|b| b.entry(origin, inv_dir, t_min, t_best));
            for c in 0..2 {
                if entry[c].is_some() && refs[c] & LEAF != 0 {
                    let first = refs[c] & 0x00ff_ffff;
                    let count = (refs[c] >> 24) & 0x7f;
                    for i in first..first + count {
                        if let Some(t) =
                            self.triangles[i as usize].hit(origin, dir, t_min, t_best, side)
                        {
                            t_best = t;
                            best = Some(Hit { t, triangle: i });
                        }
                    }
                    entry[c] = None;
                }
            }
            node = match entry {
                [Some(a), Some(b)] => {
                    let (near, far) = if a <= b { (0, 1) } else { (1, 0) };
                    stack[top] = refs[far];
                    top += 1;
                    refs[near]
                }
                [Some(_), None] => refs[0],
                [None, Some(_)] => refs[1],
                [None, None] => {
                    if top == 0 {
                        return best;
                    }
                    top -= 1;
                    stack[top]
                }
            };
        }
    }

    /// The nearest hit by testing every triangle (what [`Bvh::closest`] is checked against).
    pub fn brute_force(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        side: Side,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (i, tri) in self.triangles.iter().enumerate() {
            let limit = best.map_or(t_max, |h| h.t);
            if let Some(t) = tri.hit(origin, dir, t_min, limit, side) {
                best = Some(Hit {
                    t,
                    triangle: i as u32,
                });
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), so that the tests need no crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn point(&mut self, scale: f32) -> Vec3 {
            Vec3::new(self.next(), self.next(), self.next()) * (2.0 * scale) - Vec3::splat(scale)
        }
        fn dir(&mut self) -> Vec3 {
            loop {
                let p = self.point(1.0);
                let l = p.length();
                if l > 0.1 && l <= 1.0 {
                    return p / l;
                }
            }
        }
    }

    /// A soup of small triangles scattered in a cube, and a few big ones across it.
    fn soup(rng: &mut Rng, n: usize) -> Vec<([Vec3; 3], Vec3)> {
        (0..n)
            .map(|i| {
                let c = rng.point(1.0);
                let size = if i % 97 == 0 { 1.5 } else { 0.08 };
                let v = [
                    c + rng.point(size),
                    c + rng.point(size),
                    c + rng.point(size),
                ];
                (v, Vec3::new(i as f32, 0.0, 0.0))
            })
            .collect()
    }

    fn same(a: Option<Hit>, b: Option<Hit>) -> bool {
        match (a, b) {
            (None, None) => true,
            // Two triangles can meet a ray at the same distance (a shared edge): the distance
            // decides, not which.
            (Some(a), Some(b)) => (a.t - b.t).abs() <= 1e-6 * a.t.abs().max(1.0),
            _ => false,
        }
    }

    #[test]
    fn the_nearest_hit_is_the_brute_forces_for_random_rays() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for n in [0, 1, 3, 5, 64, 2000] {
            let tris = soup(&mut rng, n);
            let bvh = Bvh::build(&tris).unwrap();
            let stats = bvh.stats();
            assert_eq!(stats.triangles, n);
            assert!(stats.depth <= MAX_DEPTH);
            let mut hits = 0;
            for r in 0..2000 {
                let origin = rng.point(if r % 2 == 0 { 1.2 } else { 3.0 });
                let dir = rng.dir();
                for side in [Side::Any, Side::Entering, Side::Leaving] {
                    let fast = bvh.closest(origin, dir, 1e-4, 100.0, side);
                    let slow = bvh.brute_force(origin, dir, 1e-4, 100.0, side);
                    assert!(
                        same(fast, slow),
                        "{n} triangles, ray {r} {side:?}: {fast:?} vs {slow:?}"
                    );
                    hits += fast.is_some() as usize;
                }
            }
            if n >= 64 {
                assert!(
                    hits > n.min(1000) / 2,
                    "{n} triangles: only {hits} hits, too few to test"
                );
            }
        }
    }

    #[test]
    fn axis_aligned_rays_and_a_limited_distance() {
        let mut rng = Rng(12345);
        let tris = soup(&mut rng, 500);
        let bvh = Bvh::build(&tris).unwrap();
        for r in 0..3000 {
            let origin = rng.point(1.5);
            let mut dir = Vec3::ZERO;
            dir[r % 3] = if r % 2 == 0 { 1.0 } else { -1.0 };
            let t_max = 0.2 + rng.next();
            let fast = bvh.closest(origin, dir, 0.0, t_max, Side::Any);
            let slow = bvh.brute_force(origin, dir, 0.0, t_max, Side::Any);
            assert!(same(fast, slow), "ray {r}: {fast:?} vs {slow:?}");
            assert!(fast.is_none_or(|h| h.t < t_max));
        }
    }

    #[test]
    fn coincident_triangles_split_at_the_median_and_keep_small_leaves() {
        // 300 copies of one triangle: no SAH split separates them.
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let tris = vec![(t, Vec3::ZERO); 300];
        let bvh = Bvh::build(&tris).unwrap();
        let words = bvh.gpu_words();
        let nodes = words[0][0].to_bits() as usize;
        for n in 0..nodes {
            for w in 0..2 {
                let r = words[1 + 4 * n + w][3].to_bits();
                if r & LEAF != 0 {
                    assert!(((r >> 24) & 0x7f) as usize <= MAX_LEAF);
                }
            }
        }
        let hit = bvh.closest(
            Vec3::new(0.2, 0.2, 1.0),
            -Vec3::Z,
            0.0,
            10.0,
            Side::Entering,
        );
        assert!((hit.unwrap().t - 1.0).abs() < 1e-6);
        // Wound counter-clockwise seen from +Z: a ray coming from below leaves through it.
        let from_below = Vec3::new(0.2, 0.2, -1.0);
        assert!(bvh
            .closest(from_below, Vec3::Z, 0.0, 10.0, Side::Entering)
            .is_none());
        assert!(bvh
            .closest(from_below, Vec3::Z, 0.0, 10.0, Side::Leaving)
            .is_some());
    }

    #[test]
    fn the_gpu_words_hold_the_tree() {
        let mut rng = Rng(7);
        let tris = soup(&mut rng, 1000);
        let bvh = Bvh::build(&tris).unwrap();
        let words = bvh.gpu_words();
        let header = words[0].map(f32::to_bits);
        let stats = bvh.stats();
        assert_eq!(header[0] as usize, stats.nodes);
        assert_eq!(header[1] as usize, 1 + 4 * stats.nodes);
        assert_eq!(header[2] as usize, 1000);
        assert_eq!(header[3], stats.depth);
        assert_eq!(words.len() * 16, stats.bytes);
        // Every triangle is in exactly one leaf, and each is the one its source names.
        let mut seen = vec![0u32; 1000];
        for n in 0..stats.nodes {
            for w in 0..2 {
                let r = words[1 + 4 * n + w][3].to_bits();
                if r & LEAF != 0 {
                    let (first, count) = (r & 0x00ff_ffff, (r >> 24) & 0x7f);
                    (first..first + count).for_each(|i| seen[i as usize] += 1);
                } else {
                    assert!(
                        (r as usize) < stats.nodes && r as usize > n,
                        "children follow parents"
                    );
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        for (i, &s) in bvh.source().iter().enumerate() {
            let w = &words[header[1] as usize + 3 * i..][..3];
            assert_eq!(Vec3::new(w[0][0], w[0][1], w[0][2]), tris[s as usize].0[0]);
            assert_eq!(w[0][3], s as f32, "the payload travels with its triangle");
        }
        assert!(
            stats.sah_cost > 1.0 && stats.sah_cost < 100.0,
            "{}",
            stats.sah_cost
        );
    }

    #[test]
    fn a_tree_deeper_than_the_walks_stack_is_refused() {
        // Triangles at 2^-i along x: each SAH split takes the largest off the rest, a chain
        // one level a triangle.
        let chain: Vec<([Vec3; 3], Vec3)> = (0..90)
            .map(|i| {
                let x = 0.5f32.powi(i);
                let s = 0.1 * x;
                (
                    [
                        Vec3::new(x, 0.0, 0.0),
                        Vec3::new(x + s, 0.0, 0.0),
                        Vec3::new(x, s, 0.0),
                    ],
                    Vec3::ZERO,
                )
            })
            .collect();
        let err = Bvh::build(&chain).unwrap_err();
        assert!(err.contains("levels deep"), "{err}");
        // Fewer of them fit.
        let bvh = Bvh::build(&chain[..30]).unwrap();
        assert!(bvh.stats().depth <= MAX_DEPTH);
    }

    #[test]
    fn a_corner_that_is_not_a_number_is_refused() {
        let bad = [(
            [Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)],
            Vec3::ZERO,
        )];
        assert!(Bvh::build(&bad).unwrap_err().contains("triangle 0"));
    }
}
