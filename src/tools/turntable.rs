//! Turntables: the camera's yaw through 360° in N equal steps (frame N would be frame 0
//! again, so the loop is seamless), written as an animated GIF, APNG or WebP, or as numbered
//! PNGs into a folder. Frames stream from the renderer to the encoder; the animation file is
//! written atomically.

use crate::core::params::CrystalParams;
use crate::error::Error;
use crate::host::headless::{HeadlessOptions, HeadlessRenderer};
use crate::host::output::{self, ImageSpec, Pixels};
use crate::vk::Device;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where a turntable goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TurntableOutput {
    /// An animated GIF (looping; 256 colours a frame).
    Gif(PathBuf),
    /// An animated PNG (`.png` or `.apng`; looping; full colour and alpha).
    Apng(PathBuf),
    /// An animated WebP (looping; lossless, full colour and alpha; libwebp's encoder, which
    /// stores only what changes between frames).
    WebP(PathBuf),
    /// Numbered PNGs `frame-0000.png`, ... in a folder.
    Frames(PathBuf),
}

impl TurntableOutput {
    /// By extension: `.gif`, `.png` / `.apng`, `.webp`; a path ending in `/` or naming an existing
    /// folder is a folder of frames. Checked like `render`'s output, before any GPU work.
    pub fn from_path(path: &Path) -> Result<Self, Error> {
        let text = path.to_string_lossy();
        if text.ends_with('/') || path.is_dir() {
            output::check_output_path(&path.join("frame-0000.png"))?;
            return Ok(Self::Frames(path.to_path_buf()));
        }
        let ext = output::extension_of(path);
        let out = match ext.as_str() {
            "gif" => Self::Gif(path.to_path_buf()),
            "png" | "apng" => Self::Apng(path.to_path_buf()),
            "webp" => Self::WebP(path.to_path_buf()),
            _ => {
                return Err(Error::Input(format!(
                    "{text}: a turntable is a .gif, a .png / .apng (animated PNG), a .webp or a \
                     folder ending in / (numbered PNGs)"
                )))
            }
        };
        output::check_output_path(path)?;
        Ok(out)
    }
}

/// How to turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turntable {
    /// Frames in one turn.
    pub frames: u32,
    /// The camera's pitch, degrees (None: the properties' own).
    pub pitch: Option<f32>,
    /// The light turns with the camera (the lighting on screen stays); otherwise the crystal
    /// turns under a fixed light.
    pub light_follows_camera: bool,
    /// Frames per second of the animation.
    pub fps: u32,
}

/// The properties of frame `i`: yaw advanced by 360°·i/N from the properties' own.
pub fn frame_params(base: &CrystalParams, turn: &Turntable, i: u32) -> CrystalParams {
    let step = 360.0 * i as f32 / turn.frames as f32;
    let mut p = base.clone();
    p.camera_yaw = (base.camera_yaw + step).rem_euclid(360.0);
    if let Some(pitch) = turn.pitch {
        p.camera_pitch = pitch;
    }
    if turn.light_follows_camera {
        let l =
            glam::Quat::from_rotation_y(step.to_radians()) * glam::Vec3::from(base.light_direction);
        p.light_direction = l.to_array();
    }
    p
}

/// Renders the turntable, calling `progress(done, total)` after each frame.
pub fn run(
    device: &Arc<Device>,
    options: &HeadlessOptions,
    base: &CrystalParams,
    turn: &Turntable,
    out: &TurntableOutput,
    mut progress: impl FnMut(u32, u32),
) -> Result<(), Error> {
    if turn.frames == 0 || turn.fps == 0 {
        return Err(Error::Input(
            "a turntable needs at least one frame and 1 fps".into(),
        ));
    }
    let mut renderer = HeadlessRenderer::new(device, options)?;
    let (w, h) = (options.width, options.height);
    let mut render = |i: u32| -> Result<image::RgbaImage, Error> {
        crate::host::interrupt::check()?;
        let image = renderer.render(&frame_params(base, turn, i), options)?;
        progress(i + 1, turn.frames);
        Ok(image)
    };
    match out {
        TurntableOutput::Frames(dir) => {
            let spec = ImageSpec::for_path(Path::new("f.png"), Some(8), None, false)?;
            for i in 0..turn.frames {
                let image = render(i)?;
                let path = dir.join(format!("frame-{i:04}.png"));
                output::save_image(&path, Pixels::Srgb8(&image), &spec)?;
            }
            Ok(())
        }
        TurntableOutput::Gif(path) => output::write_atomic(path, |file| {
            let encode = |e: image::ImageError| Error::Encode {
                path: path.display().to_string(),
                format: "GIF",
                source: e,
            };
            let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(file, 10);
            encoder
                .set_repeat(image::codecs::gif::Repeat::Infinite)
                .map_err(encode)?;
            let delay = image::Delay::from_numer_denom_ms(1000, turn.fps);
            for i in 0..turn.frames {
                let frame = image::Frame::from_parts(render(i)?, 0, 0, delay);
                encoder.encode_frame(frame).map_err(encode)?;
            }
            Ok(())
        }),
        TurntableOutput::Apng(path) => output::write_atomic(path, |file| {
            let png_err = |e: png::EncodingError| Error::write_failed(path, e);
            let mut encoder = png::Encoder::new(file, w, h);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_animated(turn.frames, 0).map_err(png_err)?;
            encoder
                .set_frame_delay(1, turn.fps.min(u16::MAX as u32) as u16)
                .map_err(png_err)?;
            let mut writer = encoder.write_header().map_err(png_err)?;
            for i in 0..turn.frames {
                writer
                    .write_image_data(render(i)?.as_raw())
                    .map_err(png_err)?;
            }
            writer.finish().map_err(png_err)?;
            Ok(())
        }),
        TurntableOutput::WebP(path) => {
            let webp_err = |e: webp_animation::Error| {
                Error::write_failed(path, format_args!("WebP encoder: {e}"))
            };
            // libwebp keeps the encoded frames and assembles the file at the end; the file is
            // written (atomically) only once every frame has been encoded.
            let options = webp_animation::EncoderOptions {
                encoding_config: Some(webp_animation::EncodingConfig {
                    encoding_type: webp_animation::EncodingType::Lossless,
                    // For lossless, the effort: libwebp's own default.
                    quality: 75.0,
                    method: 4,
                }),
                ..Default::default()
            };
            let mut encoder =
                webp_animation::Encoder::new_with_options((w, h), options).map_err(webp_err)?;
            let timestamp = |i: u32| (u64::from(i) * 1000 / u64::from(turn.fps)) as i32;
            for i in 0..turn.frames {
                encoder
                    .add_frame(render(i)?.as_raw(), timestamp(i))
                    .map_err(webp_err)?;
            }
            let data = encoder.finalize(timestamp(turn.frames)).map_err(webp_err)?;
            output::write_bytes_atomic(path, &data)
        }
    }
}
