//! A gem's ray tree on the GPU: the crystal's crease-cut mesh in a bounding volume hierarchy
//! ([`crate::core::optics::GemGeometry`], built on the CPU when the shape's properties change),
//! in a storage buffer behind set 1 of the gem's pipelines (`shaders/include/bvh.glsl` walks
//! it); the current one last, the others kept for frames in flight until released with the
//! environments.

use super::CrystalRenderer;
use crate::core::bvh::{Aabb, BvhStats};
use crate::core::optics::{GemGeometry, Shape, GEM_MESH_DETAIL};
use crate::core::params::CrystalParams;
use crate::error::Error;
use crate::vk::{vk, Buffer, DescriptorSet};
use std::time::{Duration, Instant};

/// A crystal's ray tree on the GPU: the set that points at (and owns) its buffer.
pub(super) struct GpuRayTree {
    pub(super) shape: Shape,
    pub(super) set: DescriptorSet,
    /// The box around the mesh, where the gem's pixels are traced.
    pub(super) bounds: Aabb,
    stats: BvhStats,
    built_in: Duration,
}

/// What the current ray tree measures and how long its build took (the mesh and the tree, on
/// the CPU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayTreeInfo {
    /// The tree's size and shape.
    pub stats: BvhStats,
    /// The mesh's build and the tree's, together.
    pub built_in: Duration,
}

impl CrystalRenderer {
    /// Makes the ray tree of `params`' shape current if it is not.
    pub(super) fn ensure_ray_tree(&mut self, params: &CrystalParams) -> Result<(), Error> {
        let shape = Shape::of(params);
        if self.ray_trees.last().is_some_and(|t| t.shape == shape) {
            return Ok(());
        }
        let start = Instant::now();
        let geometry = GemGeometry::build(params, GEM_MESH_DETAIL)
            .map_err(|e| Error::Unsupported(format!("the gem's ray tree: {e}")))?;
        let built_in = start.elapsed();
        let words = geometry.bvh.gpu_words();
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        let limit = self.device.info().max_storage_buffer_range as usize;
        if bytes.len() > limit {
            return Err(Error::Unsupported(format!(
                "the gem's ray tree takes {} bytes, above this device's limit of {limit} \
                 (maxStorageBufferRange)",
                bytes.len()
            )));
        }
        let name = "gem ray tree";
        let buffer = Buffer::with_data(
            &self.device,
            name,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            bytes,
        )?;
        let set =
            DescriptorSet::with_storage_buffer(&self.device, name, &self.ray_tree_layout, buffer)?;
        self.ray_trees.push(GpuRayTree {
            shape,
            set,
            bounds: geometry.bvh.bounds(),
            stats: geometry.stats(),
            built_in,
        });
        Ok(())
    }

    /// The current ray tree's size and build time (None before the first gem frame).
    pub fn ray_tree_info(&self) -> Option<RayTreeInfo> {
        self.ray_trees.last().map(|t| RayTreeInfo {
            stats: t.stats,
            built_in: t.built_in,
        })
    }

    pub(super) fn keep_current_ray_tree(&mut self) {
        let n = self.ray_trees.len();
        if n > 1 {
            self.ray_trees.drain(..n - 1);
        }
    }
}
