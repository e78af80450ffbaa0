//! Image files: the format chosen by the extension, the output path checked before any GPU
//! work, and every file written atomically.
//!
//! [`write_atomic`] writes to a temporary file in the target's own folder (so the rename
//! cannot cross file systems), flushes it to disk and renames it over the target only when
//! complete: a failure, an interruption or a kill at any point leaves an existing file as it
//! was and no temporary file behind (the temporary file is removed on every error path; only
//! a kill between its creation and the rename can leave one, named `.NAME.XXXXXX.tmp`).

use crate::error::Error;
use crate::host::target::Precision;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An image file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG, 8 or 16 bits per channel, with alpha.
    Png,
    /// JPEG, 8 bits, no alpha.
    Jpeg,
    /// WebP, lossless, 8 bits, with alpha.
    WebP,
    /// TIFF, 8 or 16 bits per channel, with alpha.
    Tiff,
    /// OpenEXR: linear 32-bit float colour and alpha (premultiplied, as OpenEXR defines),
    /// unclamped.
    Exr,
}

/// Every format with its extensions.
pub const FORMATS: [(ImageFormat, &[&str]); 5] = [
    (ImageFormat::Png, &["png"]),
    (ImageFormat::Jpeg, &["jpg", "jpeg"]),
    (ImageFormat::WebP, &["webp"]),
    (ImageFormat::Tiff, &["tif", "tiff"]),
    (ImageFormat::Exr, &["exr"]),
];

/// The extensions [`ImageFormat::from_path`] knows, for messages: ".png, .jpg, ...".
pub fn known_extensions() -> String {
    FORMATS
        .iter()
        .flat_map(|(_, exts)| exts.iter().map(|e| format!(".{e}")))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `path`'s extension in lower case ("" for none): what picks a file's format.
pub fn extension_of(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}

impl ImageFormat {
    /// The format of `path`, by its extension (any case).
    pub fn from_path(path: &Path) -> Result<Self, Error> {
        let ext = extension_of(path);
        FORMATS
            .iter()
            .find(|(_, exts)| exts.contains(&ext.as_str()))
            .map(|(f, _)| *f)
            .ok_or_else(|| {
                Error::Input(format!(
                    "{}: {} is not an image format vkcrystal writes; use one of {}",
                    path.display(),
                    if ext.is_empty() {
                        "a name without an extension".to_string()
                    } else {
                        format!("'.{ext}'")
                    },
                    known_extensions()
                ))
            })
    }

    /// The format's name.
    pub fn name(self) -> &'static str {
        match self {
            ImageFormat::Png => "PNG",
            ImageFormat::Jpeg => "JPEG",
            ImageFormat::WebP => "WebP",
            ImageFormat::Tiff => "TIFF",
            ImageFormat::Exr => "OpenEXR",
        }
    }

    /// The bits per channel it can hold (OpenEXR: 32-bit float only).
    pub fn bit_depths(self) -> &'static [u32] {
        match self {
            ImageFormat::Png | ImageFormat::Tiff => &[8, 16],
            ImageFormat::Jpeg | ImageFormat::WebP => &[8],
            ImageFormat::Exr => &[32],
        }
    }

    /// The bit depth written when none is asked for.
    pub fn default_bit_depth(self) -> u32 {
        self.bit_depths()[0]
    }

    /// Whether it keeps alpha.
    pub fn has_alpha(self) -> bool {
        self != ImageFormat::Jpeg
    }
}

/// How to write one image: format, bits per channel, JPEG quality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageSpec {
    /// The format.
    pub format: ImageFormat,
    /// Bits per channel: one of [`ImageFormat::bit_depths`].
    pub bit_depth: u32,
    /// JPEG quality, 1 to 100.
    pub jpeg_quality: u8,
}

/// The default JPEG quality.
pub const DEFAULT_JPEG_QUALITY: u8 = 92;

impl ImageSpec {
    /// The spec for `path`'s format: `bit_depth` (None: the format's default), `jpeg_quality`
    /// (None: [`DEFAULT_JPEG_QUALITY`]), `alpha` whether the image needs alpha (a transparent
    /// background). Refuses combinations the format cannot hold.
    pub fn for_path(
        path: &Path,
        bit_depth: Option<u32>,
        jpeg_quality: Option<u8>,
        alpha: bool,
    ) -> Result<Self, Error> {
        let format = ImageFormat::from_path(path)?;
        let bit_depth = bit_depth.unwrap_or(format.default_bit_depth());
        if !format.bit_depths().contains(&bit_depth) {
            return Err(Error::Input(format!(
                "--bit-depth {bit_depth}: {} holds {} bits per channel",
                format.name(),
                format
                    .bit_depths()
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(" or ")
            )));
        }
        if let Some(q) = jpeg_quality {
            if format != ImageFormat::Jpeg {
                return Err(Error::Input(format!(
                    "--jpeg-quality is for .jpg files, not {}",
                    format.name()
                )));
            }
            if !(1..=100).contains(&q) {
                return Err(Error::Input(format!(
                    "--jpeg-quality {q}: must be 1 to 100"
                )));
            }
        }
        if alpha && !format.has_alpha() {
            return Err(Error::Input(format!(
                "{}: {} has no alpha channel for a transparent background; use .png, .webp, \
                 .tif or .exr",
                path.display(),
                format.name()
            )));
        }
        Ok(Self {
            format,
            bit_depth,
            jpeg_quality: jpeg_quality.unwrap_or(DEFAULT_JPEG_QUALITY),
        })
    }

    /// What the render target must hold for this file: linear floats for 16 bits and
    /// OpenEXR, sRGB bytes otherwise.
    pub fn precision(&self) -> Precision {
        if self.bit_depth > 8 {
            Precision::Float16
        } else {
            Precision::Srgb8
        }
    }
}

/// Readies `path` to be written, before any GPU work: checks that it names a file (not a
/// folder, not a device or other special file), makes the folders it goes in where they do not
/// exist yet (as `mkdir -p` does; every vkcrystal command that writes does so), and checks that
/// its folder takes new files. Returns the path to write (a symbolic link's target, so that the
/// link stays). A folder that cannot be made (a file in the way, no permission) is bad input.
pub fn check_output_path(path: &Path) -> Result<PathBuf, Error> {
    let shown = path.display();
    if path.as_os_str().is_empty() {
        return Err(Error::Input("the output path is empty".into()));
    }
    let path = match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => {
            return Err(Error::Input(format!("{shown} is a folder, not a file")));
        }
        Ok(meta) if !meta.is_file() => {
            return Err(Error::Input(format!(
                "{shown} is not a regular file (a device, a pipe or a socket): vkcrystal \
                 replaces files whole, so it writes only regular files"
            )));
        }
        Ok(_) => path.canonicalize().map_err(|e| Error::io(path, e))?,
        Err(_) => path.to_path_buf(),
    };
    if path.file_name().is_none() {
        return Err(Error::Input(format!("{shown} does not name a file")));
    }
    let dir = folder_of(&path);
    match std::fs::metadata(&dir) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => {
            return Err(Error::Input(format!(
                "{}: '{}' is not a folder",
                shown,
                dir.display()
            )))
        }
        Err(_) => std::fs::create_dir_all(&dir).map_err(|e| {
            Error::Input(format!(
                "{}: cannot make the folder '{}': {e}",
                shown,
                dir.display()
            ))
        })?,
    }
    // The only sure test of a folder taking new files is making one.
    let _writing = writing();
    temp_in(&dir, &path).map_err(|e| {
        Error::Input(format!(
            "{}: cannot write in the folder '{}': {e}",
            shown,
            dir.display()
        ))
    })?;
    Ok(path)
}

/// The folder a file goes in ("." for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Shared by every temporary file's life, from its creation to its rename or removal (writes
/// go on side by side); taken whole by [`hold_writes`].
static WRITES: std::sync::RwLock<()> = std::sync::RwLock::new(());

/// A temporary file's share of [`WRITES`].
fn writing() -> std::sync::RwLockReadGuard<'static, ()> {
    WRITES
        .read()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Waits for the temporary files being written (if any) to be renamed or removed, and keeps
/// any other from being made while the guard lives: a program that ends at once (on a signal
/// that the work in flight has not answered in time) takes it first, so that it leaves no
/// temporary file behind.
pub fn hold_writes() -> std::sync::RwLockWriteGuard<'static, ()> {
    WRITES
        .write()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// How many files [`write_atomic`] has put in place in this process.
static FILES_WRITTEN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many files this process has written ([`write_atomic`], every file vkcrystal writes):
/// what a program interrupted part-way can tell its user was kept.
pub fn files_written() -> usize {
    FILES_WRITTEN.load(std::sync::atomic::Ordering::SeqCst)
}

fn temp_in(dir: &Path, target: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(dir)
}

/// Writes `path` atomically: `write` fills a temporary file in the same folder, which is
/// flushed to disk and renamed over `path` only when `write` succeeded and no interruption
/// ([`crate::host::interrupt`]) was asked for. A new file gets mode 0644 (an existing one
/// keeps its mode).
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), Error>,
) -> Result<(), Error> {
    let io = |source| Error::io(path, source);
    let dir = folder_of(path);
    // Dropped after `tmp`: the temporary file is gone or renamed before another may start.
    let _writing = writing();
    let mut tmp = temp_in(&dir, path).map_err(io)?;
    {
        let mut out = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut out)?;
        out.flush().map_err(io)?;
    }
    tmp.as_file().sync_all().map_err(io)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path)
            .map(|m| m.permissions().mode())
            .unwrap_or(0o644);
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(io)?;
    }
    crate::host::interrupt::check()?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    FILES_WRITTEN.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    // The rename itself reaches the disk with the folder.
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Writes bytes atomically (see [`write_atomic`]).
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(path, |out| {
        out.write_all(bytes).map_err(|e| Error::io(path, e))
    })
}

/// A rendered image in the forms the formats need.
pub enum Pixels<'a> {
    /// 8-bit sRGB with straight alpha.
    Srgb8(&'a image::RgbaImage),
    /// Linear light, colour premultiplied by alpha, unclamped.
    Linear(&'a image::Rgba32FImage),
}

/// Encodes `pixels` as `spec` says and writes them to `path` atomically.
pub fn save_image(path: &Path, pixels: Pixels<'_>, spec: &ImageSpec) -> Result<(), Error> {
    write_atomic(path, |out| encode_image(path, pixels, spec, out))
}

/// Encodes `pixels` as `spec` says into `out` (for a file, [`save_image`]; for standard
/// output, the bytes a pipe gets); `path` is what its errors name.
pub fn encode_image(
    path: &Path,
    pixels: Pixels<'_>,
    spec: &ImageSpec,
    out: &mut dyn Write,
) -> Result<(), Error> {
    use image::{ExtendedColorType as C, ImageFormat as F};
    // The pixels as the encoder takes them: borrowed where the render already has that form,
    // converted only for 16 bits (sRGB words) and JPEG (no alpha).
    let converted16;
    let (width, height, bytes, color): (u32, u32, &[u8], C) =
        match (spec.format, spec.bit_depth, pixels) {
            (ImageFormat::Exr, _, Pixels::Linear(linear)) => (
                linear.width(),
                linear.height(),
                bytemuck::cast_slice(linear.as_raw()),
                C::Rgba32F,
            ),
            (_, 16, Pixels::Linear(linear)) => {
                converted16 = srgb16(linear);
                (
                    linear.width(),
                    linear.height(),
                    bytemuck::cast_slice(converted16.as_raw()),
                    C::Rgba16,
                )
            }
            (_, _, Pixels::Srgb8(image)) if spec.bit_depth == 8 => {
                (image.width(), image.height(), image.as_raw(), C::Rgba8)
            }
            (format, depth, _) => {
                return Err(Error::Usage(format!(
                    "{} at {depth} bits needs the other pixel form",
                    format.name()
                )))
            }
        };
    let encode = |source| Error::Encode {
        path: path.display().to_string(),
        format: spec.format.name(),
        source,
    };
    {
        match spec.format {
            ImageFormat::Jpeg => {
                let rgb: Vec<u8> = bytes
                    .chunks_exact(4)
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect();
                image::codecs::jpeg::JpegEncoder::new_with_quality(out, spec.jpeg_quality)
                    .encode(&rgb, width, height, C::Rgb8)
                    .map_err(encode)?;
            }
            format => {
                // The encoders that need to seek (TIFF) write to memory first.
                let mut encoded = std::io::Cursor::new(Vec::new());
                let f = match format {
                    ImageFormat::Png => F::Png,
                    ImageFormat::WebP => F::WebP,
                    ImageFormat::Tiff => F::Tiff,
                    ImageFormat::Exr => F::OpenExr,
                    ImageFormat::Jpeg => unreachable!("encoded above"),
                };
                image::write_buffer_with_format(&mut encoded, bytes, width, height, color, f)
                    .map_err(encode)?;
                out.write_all(encoded.get_ref())
                    .map_err(|e| Error::io(path, e))?;
            }
        }
        Ok(())
    }
}

/// Linear premultiplied floats as 16-bit sRGB with straight alpha.
fn srgb16(linear: &image::Rgba32FImage) -> image::ImageBuffer<image::Rgba<u16>, Vec<u16>> {
    use crate::core::color::linear_to_srgb;
    let word = |v: f32| (v.clamp(0.0, 1.0) * 65535.0).round() as u16;
    image::ImageBuffer::from_fn(linear.width(), linear.height(), |x, y| {
        let [r, g, b, a] = linear.get_pixel(x, y).0;
        let a = a.clamp(0.0, 1.0);
        let k = if a > 0.0 { 1.0 / a } else { 0.0 };
        image::Rgba([
            word(linear_to_srgb(r * k)),
            word(linear_to_srgb(g * k)),
            word(linear_to_srgb(b * k)),
            word(a),
        ])
    })
}
