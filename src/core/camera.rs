//! The orbit camera: from distance, yaw, pitch and field of view to Vulkan's clip space.
//!
//! At yaw 0 and pitch 0 the camera sits on +Z looking at the origin, +X is image right and +Y
//! image up. Positive yaw moves the camera towards +X; positive pitch raises it. Clip space is
//! Vulkan's: y points down the image, depth runs 0 (near) to 1 (far).

use glam::{Mat4, Vec3};

/// An orbit camera around the crystal at the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Distance from the origin, in sphere radii.
    pub distance: f32,
    /// Degrees about +Y.
    pub yaw: f32,
    /// Degrees above the equator.
    pub pitch: f32,
    /// Vertical field of view, degrees.
    pub fov: f32,
}

impl OrbitCamera {
    /// The camera of a set of properties.
    pub fn from_params(p: &crate::core::params::CrystalParams) -> Self {
        Self {
            distance: p.camera_distance,
            yaw: p.camera_yaw,
            pitch: p.camera_pitch,
            fov: p.fov,
        }
    }

    /// The camera position.
    pub fn position(&self) -> Vec3 {
        let (yaw, pitch) = (self.yaw.to_radians(), self.pitch.to_radians());
        self.distance
            * Vec3::new(
                pitch.cos() * yaw.sin(),
                pitch.sin(),
                pitch.cos() * yaw.cos(),
            )
    }

    /// World-to-clip matrix for an image of `aspect` = width / height. `radius` bounds the
    /// crystal, which sets the near and far planes tightly around it.
    pub fn view_proj(&self, aspect: f32, radius: f32) -> Mat4 {
        let eye = self.position();
        let view = Mat4::look_at_rh(eye, Vec3::ZERO, Vec3::Y);
        let near = (self.distance - radius).max(0.01 * self.distance).max(1e-3);
        let far = self.distance + radius;
        let mut proj = Mat4::perspective_rh(self.fov.to_radians(), aspect, near, far);
        // Vulkan's framebuffer y points down.
        proj.y_axis.y = -proj.y_axis.y;
        proj * view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conventions() {
        let cam = OrbitCamera {
            distance: 4.0,
            yaw: 0.0,
            pitch: 0.0,
            fov: 40.0,
        };
        assert!((cam.position() - Vec3::new(0.0, 0.0, 4.0)).length() < 1e-6);
        let m = cam.view_proj(1.0, 2.0);
        let clip = |p: Vec3| {
            let c = m * p.extend(1.0);
            c.truncate() / c.w
        };
        // +X is image right (clip x > 0), +Y is image up (clip y < 0 in Vulkan).
        assert!(clip(Vec3::X).x > 0.0);
        assert!(clip(Vec3::Y).y < 0.0);
        // The origin is in front, within depth 0..1.
        let z = clip(Vec3::ZERO).z;
        assert!(z > 0.0 && z < 1.0);
        let yawed = OrbitCamera { yaw: 90.0, ..cam };
        assert!((yawed.position() - Vec3::new(4.0, 0.0, 0.0)).length() < 1e-5);
    }
}
