//! Environments for the gem optics: an equirectangular radiance map (linear light, HDR) and
//! how a direction looks it up.
//!
//! Conventions: +Y is up. Longitude runs with the image's columns: the image's centre faces
//! -Z (the direction the orbit camera looks at yaw 0 and pitch 0, so it is what shows behind
//! the crystal), its left and right edges face +Z, a quarter of the width left of the centre
//! faces -X. Rows run from straight up (the top row) to straight down. A rotation of the
//! environment turns it about +Y, positive angles counter-clockwise seen from above (as the
//! orbit camera's yaw moves the camera towards +X).
//!
//! [`Environment::studio`] is made in code: a few bright soft boxes over a dim gradient, so a
//! gem looks right with no files. Files are read by [`Environment::from_texels`]'s callers
//! (the hosts), which check them with it.

use glam::Vec3;

/// An equirectangular radiance map, linear light, row-major from the top row.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    width: u32,
    height: u32,
    texels: Vec<[f32; 3]>,
}

/// The direction a texel centre of an equirectangular map of `width` x `height` faces.
pub fn texel_direction(x: u32, y: u32, width: u32, height: u32) -> Vec3 {
    let u = (x as f32 + 0.5) / width as f32;
    let v = (y as f32 + 0.5) / height as f32;
    direction_of(u, v)
}

/// The direction at map coordinates (u, v) in [0, 1]²: u = 0.5 faces -Z, v = 0 is up.
pub fn direction_of(u: f32, v: f32) -> Vec3 {
    let phi = (u - 0.5) * std::f32::consts::TAU;
    let theta = v * std::f32::consts::PI;
    let (st, ct) = theta.sin_cos();
    Vec3::new(st * phi.sin(), ct, -st * phi.cos())
}

/// The map coordinates (u, v) of a unit direction: the inverse of [`direction_of`].
pub fn coordinates_of(d: Vec3) -> (f32, f32) {
    let u = 0.5 + d.x.atan2(-d.z) / std::f32::consts::TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    (u, v)
}

/// The value of IEEE 754 binary16 bits.
fn half_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let mantissa = (h & 0x3ff) as f32;
    sign * match exp {
        0 => mantissa * 2f32.powi(-24),
        0x1f if mantissa == 0.0 => f32::INFINITY,
        0x1f => f32::NAN,
        e => (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

/// Smooth 0..1 ramp.
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A soft rectangular light of the studio: centred on `dir`, `half_size` (radians of arc
/// across its two axes), `radiance`, with an edge that falls off over `soft` of its size.
struct SoftBox {
    dir: Vec3,
    half_size: [f32; 2],
    radiance: Vec3,
}

impl SoftBox {
    fn at(&self, d: Vec3) -> Vec3 {
        let facing = d.dot(self.dir);
        if facing <= 0.0 {
            return Vec3::ZERO;
        }
        // Gnomonic coordinates on the box's plane.
        let side = self.dir.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = side.cross(self.dir);
        let p = d / facing;
        let (a, b) = (p.dot(side).abs(), p.dot(up).abs());
        let (ha, hb) = (self.half_size[0].tan(), self.half_size[1].tan());
        let soft = 0.25;
        let wa = 1.0 - smoothstep(ha * (1.0 - soft), ha, a);
        let wb = 1.0 - smoothstep(hb * (1.0 - soft), hb, b);
        self.radiance * (wa * wb)
    }
}

impl Environment {
    /// A map of `width` x `height` from its texels (row-major from the top row), checked: 2:1
    /// (width = 2 height), at least 8 x 4, every value finite and non-negative. The message
    /// names what is wrong (the caller adds the file).
    pub fn from_texels(width: u32, height: u32, texels: Vec<[f32; 3]>) -> Result<Self, String> {
        if width != 2 * height {
            return Err(format!(
                "an equirectangular environment is twice as wide as high; this one is \
                 {width}x{height}"
            ));
        }
        if height < 4 {
            return Err(format!(
                "the environment is {width}x{height}; at least 8x4 texels are needed"
            ));
        }
        if texels.len() != (width * height) as usize {
            return Err(format!("{} texels for {width}x{height}", texels.len()));
        }
        if let Some(i) = texels
            .iter()
            .position(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0))
        {
            let (x, y) = (i as u32 % width, i as u32 / width);
            return Err(format!(
                "texel ({x}, {y}) is {:?}: radiance must be finite and non-negative",
                texels[i]
            ));
        }
        Ok(Self {
            width,
            height,
            texels,
        })
    }

    /// The same radiance in every direction (the furnace test's).
    pub fn uniform(radiance: [f32; 3]) -> Self {
        Self::from_fn(8, 4, |_| Vec3::from(radiance))
    }

    /// A map of `width` x `width / 2` texels whose radiance is `f` of each texel's direction.
    pub fn from_fn(width: u32, height: u32, f: impl Fn(Vec3) -> Vec3) -> Self {
        let texels = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| f(texel_direction(x, y, width, height)).to_array())
            .collect();
        Self {
            width,
            height,
            texels,
        }
    }

    /// The built-in `studio`: a dim cool-to-warm gradient (sky above, floor below) and four
    /// soft boxes: a large key above and in front of the camera's left, a fill on the right,
    /// a strip overhead and a rim light behind the crystal. Peak radiance 12.
    pub fn studio(width: u32) -> Self {
        let boxes = [
            SoftBox {
                dir: Vec3::new(-0.55, 0.55, 0.63).normalize(),
                half_size: [0.38, 0.30],
                radiance: Vec3::new(12.0, 11.6, 11.0),
            },
            SoftBox {
                dir: Vec3::new(0.8, 0.15, 0.58).normalize(),
                half_size: [0.22, 0.42],
                radiance: Vec3::new(3.2, 3.4, 3.8),
            },
            SoftBox {
                dir: Vec3::new(0.0, 1.0, 0.02).normalize(),
                half_size: [0.12, 0.5],
                radiance: Vec3::new(6.0, 6.0, 6.0),
            },
            SoftBox {
                dir: Vec3::new(0.25, 0.3, -0.92).normalize(),
                half_size: [0.3, 0.12],
                radiance: Vec3::new(5.0, 4.8, 4.4),
            },
        ];
        Self::from_fn(width, width / 2, |d| {
            let sky = Vec3::new(0.10, 0.11, 0.13).lerp(Vec3::new(0.05, 0.055, 0.07), d.y.max(0.0));
            let floor = Vec3::new(0.035, 0.03, 0.028);
            let base = floor.lerp(sky, smoothstep(-0.15, 0.1, d.y));
            boxes.iter().fold(base, |acc, b| acc + b.at(d))
        })
    }

    /// Reads an equirectangular Radiance `.hdr` or OpenEXR `.exr` file (linear light; alpha
    /// ignored) and checks it as [`Environment::from_texels`] does. Every failure is bad input
    /// naming the file: missing or unreadable, not an image, not 2:1, a NaN or negative
    /// texel.
    #[cfg(feature = "headless")]
    pub fn load(path: &std::path::Path) -> Result<Self, crate::error::Error> {
        let bad = |why: String| {
            crate::error::Error::Input(format!("environment {}: {why}", path.display()))
        };
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !matches!(extension.as_deref(), Some("hdr" | "exr")) {
            return Err(bad(
                "an environment is an equirectangular .hdr or .exr file".into(),
            ));
        }
        let reader = image::ImageReader::open(path)
            .map_err(|e| bad(format!("cannot be read: {e}")))?
            .with_guessed_format()
            .map_err(|e| bad(format!("cannot be read: {e}")))?;
        let image = reader
            .decode()
            .map_err(|e| bad(format!("is not a readable image: {e}")))?
            .into_rgb32f();
        let (width, height) = image.dimensions();
        let texels = image.pixels().map(|p| p.0).collect();
        Self::from_texels(width, height, texels).map_err(bad)
    }

    /// The map as the gem's fragment stages read it (`gem.glsl`): a header of (width,
    /// height), then each texel's red and green as half floats in the first word, blue in the
    /// second, row-major from the top row.
    pub fn gpu_words(&self) -> Vec<[u32; 2]> {
        use crate::core::pack::pack_half2x16;
        let mut words = Vec::with_capacity(self.texels.len() + 1);
        words.push([self.width, self.height]);
        words.extend(
            self.texels
                .iter()
                .map(|[r, g, b]| [pack_half2x16(*r, *g), pack_half2x16(*b, 0.0)]),
        );
        words
    }

    /// The map with every texel rounded to half precision as [`Environment::gpu_words`]
    /// stores it (for comparing the CPU reference with a GPU render texel for texel).
    pub fn rounded_to_half(&self) -> Self {
        let round = |v: f32| half_to_f32(crate::core::pack::f16_bits(v));
        Self {
            width: self.width,
            height: self.height,
            texels: self.texels.iter().map(|t| t.map(round)).collect(),
        }
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The texels, row-major from the top row.
    pub fn texels(&self) -> &[[f32; 3]] {
        &self.texels
    }

    fn texel(&self, x: i64, y: i64) -> Vec3 {
        let x = x.rem_euclid(self.width as i64) as u32;
        let y = y.clamp(0, self.height as i64 - 1) as u32;
        Vec3::from(self.texels[(y * self.width + x) as usize])
    }

    /// The radiance towards unit direction `d`, bilinear between texel centres (wrapping in
    /// longitude, clamped at the poles), the map turned by `rotation` radians about +Y.
    pub fn radiance(&self, d: Vec3, rotation: f32) -> Vec3 {
        let (s, c) = (-rotation).sin_cos();
        let d = Vec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
        let (u, v) = coordinates_of(d);
        let fx = u * self.width as f32 - 0.5;
        let fy = v * self.height as f32 - 0.5;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = self.texel(x0, y0).lerp(self.texel(x0 + 1, y0), tx);
        let bottom = self.texel(x0, y0 + 1).lerp(self.texel(x0 + 1, y0 + 1), tx);
        top.lerp(bottom, ty)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_and_coordinates_are_inverse_and_the_centre_faces_minus_z() {
        assert!((direction_of(0.5, 0.5) - Vec3::NEG_Z).length() < 1e-6);
        assert!((direction_of(0.25, 0.5) - Vec3::NEG_X).length() < 1e-6);
        assert!((direction_of(0.3, 0.0) - Vec3::Y).length() < 1e-6);
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.9, 0.7), (0.33, 0.95)] {
            let (u2, v2) = coordinates_of(direction_of(u, v));
            assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "{u} {v}");
        }
    }

    #[test]
    fn bad_texels_are_refused_with_the_reason() {
        let ok = vec![[0.5f32; 3]; 32];
        assert!(Environment::from_texels(8, 4, ok.clone()).is_ok());
        let e = Environment::from_texels(8, 8, vec![[0.5; 3]; 64]).unwrap_err();
        assert!(e.contains("twice as wide"), "{e}");
        let mut nan = ok.clone();
        nan[9][1] = f32::NAN;
        let e = Environment::from_texels(8, 4, nan).unwrap_err();
        assert!(e.contains("texel (1, 1)"), "{e}");
        let mut negative = ok;
        negative[3][0] = -1.0;
        assert!(Environment::from_texels(8, 4, negative).is_err());
    }

    #[test]
    fn lookups_interpolate_and_rotation_turns_about_y() {
        let env = Environment::from_fn(64, 32, |d| Vec3::new(d.x.max(0.0), d.y.max(0.0), 0.0));
        // A smooth map is reproduced between texels to within the interpolation error.
        for d in [Vec3::X, Vec3::new(0.3, 0.5, -0.8).normalize()] {
            let r = env.radiance(d, 0.0);
            assert!((r.x - d.x.max(0.0)).abs() < 0.02, "{d} {r}");
        }
        // Turned by +90° about +Y, what faced +X faces -Z (the camera's yaw convention).
        let quarter = std::f32::consts::FRAC_PI_2;
        let r = env.radiance(Vec3::NEG_Z, quarter);
        assert!((r.x - 1.0).abs() < 0.02, "{r}");
        // (+X now shows what faced +Z, where d.x is 0; the seam's interpolation is 0.025.)
        assert!(env.radiance(Vec3::X, quarter).x < 0.03);
    }

    #[cfg(feature = "headless")]
    #[test]
    fn files_are_read_and_bad_ones_refused_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("vkcrystal-env-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let write = |name: &str, w: u32, h: u32, f: &dyn Fn(u32, u32) -> [f32; 3]| {
            let path = dir.join(name);
            image::Rgb32FImage::from_fn(w, h, |x, y| image::Rgb(f(x, y)))
                .save(&path)
                .unwrap();
            path
        };
        let good = write("good.exr", 16, 8, &|x, y| [x as f32 * 0.1, y as f32, 0.5]);
        let env = Environment::load(&good).unwrap();
        assert_eq!((env.width(), env.height()), (16, 8));
        let t = env.texels()[16 + 3]; // x 3, y 1
        assert!(
            (t[0] - 0.3).abs() < 1e-3 && t[1] == 1.0 && t[2] == 0.5,
            "{t:?}"
        );
        let hdr = write("good.hdr", 16, 8, &|_, _| [2.0, 1.0, 0.25]);
        let env = Environment::load(&hdr).unwrap();
        assert!(
            (env.texels()[5][0] - 2.0).abs() < 0.02,
            "{:?}",
            env.texels()[5]
        );
        let message = |path: &std::path::Path| Environment::load(path).unwrap_err().to_string();
        let square = write("square.exr", 8, 8, &|_, _| [1.0; 3]);
        assert!(message(&square).contains("square.exr") && message(&square).contains("twice"));
        let nan = write("nan.exr", 16, 8, &|x, _| {
            [if x == 5 { f32::NAN } else { 1.0 }; 3]
        });
        assert!(message(&nan).contains("texel (5, 0)"), "{}", message(&nan));
        let negative = write("negative.exr", 16, 8, &|_, y| {
            [if y == 7 { -1.0 } else { 1.0 }; 3]
        });
        assert!(message(&negative).contains("non-negative"));
        let missing = dir.join("missing.hdr");
        assert!(message(&missing).contains("missing.hdr"));
        let garbage = dir.join("garbage.exr");
        std::fs::write(&garbage, b"not an image at all").unwrap();
        assert!(
            message(&garbage).contains("not a readable image"),
            "{}",
            message(&garbage)
        );
        let png = dir.join("sky.png");
        assert!(message(&png).contains(".hdr or .exr"));
        assert_eq!(
            Environment::load(&garbage).unwrap_err().exit_code(),
            2,
            "bad input"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_studio_is_dim_with_bright_boxes() {
        let env = Environment::studio(256);
        let texels = env.texels();
        let max = texels.iter().map(|t| t[0]).fold(0.0, f32::max);
        let dim = texels.iter().filter(|t| t[0] < 0.2).count();
        assert!(max > 10.0 && max <= 12.5, "{max}");
        assert!(
            dim > texels.len() * 3 / 4,
            "mostly dim: {dim} of {}",
            texels.len()
        );
        // The key light is above, in front of the camera, on its left.
        let key = env.radiance(Vec3::new(-0.55, 0.55, 0.63).normalize(), 0.0);
        assert!(key.x > 10.0, "{key}");
    }
}
