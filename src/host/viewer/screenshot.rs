//! Screenshots: the readback of a finished frame written as a PNG, and its default name.

use super::Viewer;
use crate::error::Error;
use crate::vk::vk;
use std::path::PathBuf;

impl Viewer {
    /// After slot `i`'s fence has signalled: free its egui textures, save its screenshot.
    pub(super) fn finish_slot(&mut self, i: usize) -> Result<(), Error> {
        let slot = &mut self.slots[i];
        // The frame's device time, where it was submitted (its fence has signalled).
        if let (Some(quality), Some(timer)) = (slot.timed.take(), &slot.timer) {
            let ticks = timer.results()?;
            let period = self.device.info().timestamp_period as f64;
            let ms = ticks[1].wrapping_sub(ticks[0]) as f64 * period * 1e-6;
            self.render_scale.device_time(quality, ms);
        }
        if !slot.free_textures.is_empty() {
            let ids = std::mem::take(&mut slot.free_textures);
            if let Some(r) = self.egui_renderer.as_mut() {
                for id in ids {
                    r.free_texture(id)
                        .map_err(|e| Error::Unsupported(format!("egui: {e}")))?;
                }
            }
        }
        if let Some((buffer, extent, format, keep, path)) = slot.capture.take() {
            let mut pixels = buffer.mapped().to_vec();
            if format == vk::Format::B8G8R8A8_SRGB {
                for px in pixels.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            for px in pixels.chunks_exact_mut(4) {
                px[3] = 255;
            }
            let whole = image::RgbaImage::from_raw(extent.width, extent.height, pixels)
                .expect("screenshot size");
            let image = image::imageops::crop_imm(
                &whole,
                keep.offset.x as u32,
                keep.offset.y as u32,
                keep.extent.width,
                keep.extent.height,
            )
            .to_image();
            let saved = crate::host::output::ImageSpec::for_path(&path, Some(8), None, false)
                .and_then(|spec| {
                    crate::host::output::save_image(
                        &path,
                        crate::host::output::Pixels::Srgb8(&image),
                        &spec,
                    )
                });
            match saved {
                Ok(()) => {
                    eprintln!("vkcrystal view: screenshot {}", path.display());
                    self.message = Some((false, format!("screenshot {}", path.display())));
                }
                Err(e) => {
                    eprintln!("vkcrystal view: {}: {e}", path.display());
                    self.message = Some((true, format!("{}: {e}", path.display())));
                }
            }
        }
        Ok(())
    }
}

/// `vkcrystal-YYYYMMDD-HHMMSS.png` in UTC.
pub(super) fn timestamped_name() -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    PathBuf::from(format!(
        "vkcrystal-{year:04}{month:02}{day:02}-{:02}{:02}{:02}.png",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    ))
}
