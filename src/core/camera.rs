//! How the crystal is seen: the orbit camera of the properties, or the host's own camera and
//! a model transform that places the crystal in the host's world.
//!
//! The orbit camera goes from distance, yaw, pitch and field of view to Vulkan's clip space.
//! At yaw 0 and pitch 0 the camera sits on +Z looking at the origin, +X is image right and +Y
//! image up. Positive yaw moves the camera towards +X; positive pitch raises it. Clip space is
//! Vulkan's: y points down the image, depth runs 0 (near) to 1 (far).

use glam::{Mat4, Quat, Vec3};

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
        self.view_proj_depth(aspect, radius, false)
    }

    /// As [`OrbitCamera::view_proj`]; with `reverse_z` depth runs 1 (near) to 0 (far), for a
    /// `GREATER`-style depth test.
    pub fn view_proj_depth(&self, aspect: f32, radius: f32, reverse_z: bool) -> Mat4 {
        self.projection(aspect, radius, reverse_z) * self.view()
    }

    /// World to view: the camera at [`OrbitCamera::position`] looking at the origin, +Y up.
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.position(), Vec3::ZERO, Vec3::Y)
    }

    /// View to clip ([`perspective`]) with the near and far planes tight around a crystal of
    /// `radius`: [`OrbitCamera::view_proj_depth`] is this times [`OrbitCamera::view`].
    pub fn projection(&self, aspect: f32, radius: f32, reverse_z: bool) -> Mat4 {
        let near = (self.distance - radius).max(0.01 * self.distance).max(1e-3);
        let far = self.distance + radius;
        perspective(self.fov.to_radians(), aspect, near, far, reverse_z)
    }
}

/// A right-handed perspective projection (view space looks down -Z, +Y up) into Vulkan's clip
/// space, for [`Camera::Host`]: y pointing down the image, depth 0 at `near` and 1 at `far`,
/// or with `reverse_z` 1 at `near` and 0 at `far` (for a `GREATER`-style depth compare,
/// [`crate::RendererOptions::depth_compare`]). `fov_y` is the vertical field of view in
/// radians, `aspect` width / height.
///
/// ```
/// use vkcrystal::glam::{Vec3, Vec4};
/// let p = vkcrystal::perspective(1.0, 16.0 / 9.0, 0.1, 100.0, false);
/// let up = p * Vec4::new(0.0, 1.0, -1.0, 1.0); // above the axis, 1 unit ahead
/// assert!(up.y / up.w < 0.0); // is above the image's centre: y points down
/// let near = p * Vec4::new(0.0, 0.0, -0.1, 1.0);
/// assert!((near.z / near.w).abs() < 1e-6); // depth 0 at the near plane
/// ```
pub fn perspective(fov_y: f32, aspect: f32, near: f32, far: f32, reverse_z: bool) -> Mat4 {
    let mut proj = Mat4::perspective_rh(fov_y, aspect, near, far);
    // Vulkan's framebuffer y points down.
    proj.y_axis.y = -proj.y_axis.y;
    if reverse_z {
        proj = REVERSE_Z * proj;
    }
    proj
}

/// Clip space z' = w - z: depth d becomes 1 - d.
const REVERSE_Z: Mat4 = Mat4::from_cols_array(&[
    1.0, 0.0, 0.0, 0.0, //
    0.0, 1.0, 0.0, 0.0, //
    0.0, 0.0, -1.0, 0.0, //
    0.0, 0.0, 1.0, 1.0,
]);

/// Where the crystal stands in the host's world: the unit sphere at the origin is scaled,
/// rotated, then moved. The scale is uniform, so the lighting keeps its angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Position of the crystal's centre.
    pub translation: Vec3,
    /// Orientation.
    pub rotation: Quat,
    /// Radius of the undisplaced sphere (must be positive).
    pub scale: f32,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The crystal at the origin, unrotated, radius 1.
    pub const IDENTITY: Transform = Transform {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: 1.0,
    };

    /// Object to world.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(
            Vec3::splat(self.scale),
            self.rotation,
            self.translation,
        )
    }
}

/// How a frame sees the crystal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Camera {
    /// The orbit camera of the properties (`camera_distance`, `camera_yaw`, `camera_pitch`,
    /// `fov`), around the crystal at the origin; the aspect ratio is the viewport's.
    #[default]
    Orbit,
    /// The host's camera, and the crystal placed in its world. The light direction of the
    /// properties is then in world space.
    Host {
        /// World to view.
        view: Mat4,
        /// View to Vulkan clip space: y pointing down the image, depth 0..1 (or reversed,
        /// matching the renderer's depth compare); [`perspective`] makes one.
        projection: Mat4,
        /// Object to world.
        model: Transform,
    },
}

/// What the shaders need of a camera, all in the crystal's object space (the unit sphere at
/// the origin, where the noise lives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Object to clip space.
    pub object_to_clip: Mat4,
    /// The eye, in object space.
    pub eye: Vec3,
    /// Towards the light, in object space (unit length).
    pub light: Vec3,
}

impl Placement {
    /// The placement of `camera` for `params` and a viewport of `aspect` = width / height;
    /// `reverse_z` flips the orbit camera's depth (a host's projection is used as given).
    pub fn of(
        camera: &Camera,
        params: &crate::core::params::CrystalParams,
        aspect: f32,
        reverse_z: bool,
    ) -> Self {
        match camera {
            Camera::Orbit => {
                Self::orbit(&OrbitCamera::from_params(params), params, aspect, reverse_z)
            }
            Camera::Host {
                view,
                projection,
                model,
            } => {
                let to_world = model.matrix();
                let eye_world = view.inverse().transform_point3(Vec3::ZERO);
                let light = Vec3::from(params.light_direction).normalize();
                Self {
                    object_to_clip: *projection * *view * to_world,
                    eye: to_world.inverse().transform_point3(eye_world),
                    light: (model.rotation.inverse() * light).normalize(),
                }
            }
        }
    }

    /// The placement of an orbit camera (object and world space are one).
    pub fn orbit(
        orbit: &OrbitCamera,
        params: &crate::core::params::CrystalParams,
        aspect: f32,
        reverse_z: bool,
    ) -> Self {
        Self {
            object_to_clip: orbit.view_proj_depth(
                aspect,
                crate::core::params::crystal_radius(params),
                reverse_z,
            ),
            eye: orbit.position(),
            light: Vec3::from(params.light_direction).normalize(),
        }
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
        // Reversed depth: the same point at 1 - z.
        let r = cam.view_proj_depth(1.0, 2.0, true) * Vec3::ZERO.extend(1.0);
        assert!((r.z / r.w - (1.0 - z)).abs() < 1e-6);
    }

    #[test]
    fn a_host_camera_equal_to_the_orbit_camera_places_the_crystal_the_same() {
        let params = crate::core::params::CrystalParams {
            camera_yaw: 30.0,
            camera_pitch: 20.0,
            ..Default::default()
        };
        let orbit = OrbitCamera::from_params(&params);
        let aspect = 1.5;
        let view = Mat4::look_at_rh(orbit.position(), Vec3::ZERO, Vec3::Y);
        let projection = orbit.view_proj(aspect, 1.6) * view.inverse();
        let a = Placement::of(&Camera::Orbit, &params, aspect, false);
        let host = Camera::Host {
            view,
            projection,
            model: Transform::IDENTITY,
        };
        let b = Placement::of(&host, &params, aspect, false);
        assert!(a.object_to_clip.abs_diff_eq(b.object_to_clip, 1e-4));
        assert!(a.eye.abs_diff_eq(b.eye, 1e-4));
        assert!(a.light.abs_diff_eq(b.light, 1e-6));
    }

    #[test]
    fn the_model_transform_moves_eye_and_light_into_object_space() {
        let params = crate::core::params::CrystalParams {
            light_direction: [1.0, 0.0, 0.0],
            ..Default::default()
        };
        let model = Transform {
            translation: Vec3::new(10.0, 0.0, 0.0),
            rotation: Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            scale: 2.0,
        };
        // Eye 4 units in front of the crystal along world +x.
        let view = Mat4::look_at_rh(Vec3::new(14.0, 0.0, 0.0), model.translation, Vec3::Y);
        let host = Camera::Host {
            view,
            projection: Mat4::perspective_rh(0.7, 1.0, 0.1, 100.0),
            model,
        };
        let p = Placement::of(&host, &params, 1.0, false);
        // World +x is object +z after undoing a quarter turn about y; 4 units are 2 radii.
        assert!(
            p.eye.abs_diff_eq(Vec3::new(0.0, 0.0, 2.0), 1e-4),
            "{}",
            p.eye
        );
        assert!(p.light.abs_diff_eq(Vec3::Z, 1e-5), "{}", p.light);
    }
}
