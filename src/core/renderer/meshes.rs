//! The mesh path's geometry: an icosphere per tessellation level a frame asks for, snapped onto
//! the creases as the tessellated path's vertices are, or a host's own mesh; kept until
//! released.

use super::CrystalRenderer;
use crate::error::Error;
use crate::vk::{vk, Buffer};

/// The mesh path's icosphere of one level.
pub(super) struct MeshBuffers {
    pub(super) level: u32,
    pub(super) vertices: Buffer,
    pub(super) indices: Buffer,
    pub(super) index_count: u32,
}

impl CrystalRenderer {
    /// Uploads a mesh path mesh for `level` (its buffers named after `what`).
    pub(super) fn add_mesh(
        &mut self,
        what: &str,
        level: u32,
        points: &[[f32; 3]],
        indices: &[u32],
    ) -> Result<(), Error> {
        let vertices = Buffer::with_data(
            &self.device,
            &format!("{what} level {level} vertices"),
            vk::BufferUsageFlags::VERTEX_BUFFER,
            bytemuck::cast_slice(points),
        )?;
        let index_buffer = Buffer::with_data(
            &self.device,
            &format!("{what} level {level} indices"),
            vk::BufferUsageFlags::INDEX_BUFFER,
            bytemuck::cast_slice(indices),
        )?;
        self.meshes.push(MeshBuffers {
            level,
            vertices,
            indices: index_buffer,
            index_count: indices.len() as u32,
        });
        Ok(())
    }
    /// Makes the mesh path draw `indices` (a triangle list, counter-clockwise seen from
    /// outside) over `sphere_points` (points of the unit sphere, displaced and, in the default
    /// quality, snapped onto the creases as the icosphere's are) wherever a frame asks for it
    /// at `level`, instead of the icosphere of that level: a host's own sphere mesh, or
    /// `core::mesh`'s exact crease-cut mesh (`CrystalMesh::sphere_points`), which the
    /// reference quality (no snapping) then draws as it is. The level still sets the snap
    /// radius of the default quality. Fails if the level already has a mesh (free it first
    /// with [`CrystalRenderer::release_unused_meshes`]) or if an index is out of range.
    /// vkcrystal's own hosts free the meshes of the levels they are not drawing: through
    /// `host::headless::HeadlessRenderer::renderer_mut` (feature `headless`), give the mesh
    /// of the level the next render draws.
    pub fn use_mesh(
        &mut self,
        level: u32,
        sphere_points: &[[f32; 3]],
        indices: &[u32],
    ) -> Result<(), Error> {
        if self.meshes.iter().any(|m| m.level == level) {
            return Err(Error::Usage(format!(
                "CrystalRenderer::use_mesh: level {level} already has a mesh"
            )));
        }
        if indices.is_empty()
            || indices.len() % 3 != 0
            || indices.iter().any(|&i| i as usize >= sphere_points.len())
            || sphere_points
                .iter()
                .any(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(Error::Input(format!(
                "CrystalRenderer::use_mesh: {} indices over {} points must be whole triangles \
                 of finite points",
                indices.len(),
                sphere_points.len()
            )));
        }
        self.add_mesh("host mesh", level, sphere_points, indices)
    }
    /// Frees the mesh path's icosphere of every level but `keep` (a level the mesh path
    /// draws at keeps its buffers until then, so that frames in flight stay valid).
    ///
    /// # Safety
    /// No command buffer that recorded this renderer drawing the mesh path at another level is
    /// pending execution.
    #[allow(unsafe_code)] // a contract the host holds (# Safety)
    pub unsafe fn release_unused_meshes(&mut self, keep: Option<u32>) {
        self.keep_only_mesh(keep);
    }
    pub(super) fn keep_only_mesh(&mut self, keep: Option<u32>) {
        self.meshes.retain(|m| Some(m.level) == keep);
    }
    /// For vkcrystal's own hosts (nothing else submits to their device): frees the mesh
    /// path's icosphere of every level but `keep`, after waiting for the device if there is
    /// any to free. This keeps the viewer's memory flat while its tessellation slider moves.
    #[cfg_attr(not(feature = "headless"), allow(dead_code))]
    pub(crate) fn release_meshes_when_idle(&mut self, keep: Option<u32>) -> Result<(), Error> {
        if self.meshes.iter().all(|m| Some(m.level) == keep) {
            return Ok(());
        }
        self.device.wait_idle()?;
        self.keep_only_mesh(keep);
        Ok(())
    }
}
