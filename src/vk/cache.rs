//! A pipeline cache kept in a file between runs. Real GPUs reuse compiled pipelines from it;
//! lavapipe's cache data is only a 32-byte header (it compiles at the first draw and relies on
//! Mesa's own shader cache, `MESA_SHADER_CACHE_DIR`, instead).

use super::device::Device;
use super::{call, VkResult};
use ash::vk;
use std::path::{Path, PathBuf};

/// The default cache file: `$XDG_CACHE_HOME/vkcrystal/pipeline-cache.bin`, else
/// `~/.cache/vkcrystal/pipeline-cache.bin`.
pub fn default_cache_path() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .filter(|p| p.is_absolute())
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("vkcrystal").join("pipeline-cache.bin"))
}

/// Whether `data` carries this device's pipeline-cache header (version one, vendor, device and
/// cache UUID), so that stale or foreign files are never handed to the driver.
fn header_matches(data: &[u8], props: &vk::PhysicalDeviceProperties) -> bool {
    if data.len() < 32 {
        return false;
    }
    let word = |i: usize| u32::from_le_bytes(data[i..i + 4].try_into().expect("4 bytes"));
    let header_len = word(0) as usize;
    header_len >= 32
        && data.len() >= header_len
        && word(4) == vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32
        && word(8) == props.vendor_id
        && word(12) == props.device_id
        && data[16..32] == props.pipeline_cache_uuid
}

/// Creates the device's pipeline cache, seeded from `path` when it holds this device's data.
pub(crate) fn create(
    device: &ash::Device,
    props: &vk::PhysicalDeviceProperties,
    path: Option<&Path>,
) -> VkResult<vk::PipelineCache> {
    let initial = path
        .and_then(|p| std::fs::read(p).ok())
        .filter(|d| header_matches(d, props))
        .unwrap_or_default();
    let info = vk::PipelineCacheCreateInfo::default().initial_data(&initial);
    call("vkCreatePipelineCache", "pipeline cache", || {
        // SAFETY: the initial data was checked against this device's header.
        unsafe { device.create_pipeline_cache(&info, None) }
    })
}

impl Device {
    /// Writes the pipeline cache to its file (if the device has one). Returns the bytes written.
    pub fn save_pipeline_cache(&self) -> std::io::Result<usize> {
        let Some(path) = self.pipeline_cache_path() else {
            return Ok(0);
        };
        // SAFETY: the cache belongs to this device; reading its data needs no synchronisation
        // with pipeline creation on this thread.
        let data = unsafe { self.raw.get_pipeline_cache_data(self.pipeline_cache()) }
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        // A file of this process's own, renamed into place: processes saving at once never
        // mix their bytes, and a reader sees an old or a new file, never half of one.
        let tmp = path.with_extension(format!("tmp.{}", std::process::id()));
        let written = std::fs::write(&tmp, &data).and_then(|()| std::fs::rename(&tmp, path));
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written.map(|()| data.len())
    }
}
