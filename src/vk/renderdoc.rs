//! RenderDoc's in-application API (feature `capture`): frame captures of programs that never
//! present.
//!
//! RenderDoc captures Vulkan through its layer, `VK_LAYER_RENDERDOC_Capture`, an implicit layer
//! that the loader enables when `ENABLE_VULKAN_RENDERDOC_CAPTURE=1`. Loading `librenderdoc.so`
//! into the process sets that variable (the library's own start-up code does it), so the
//! library must be loaded before the loader makes the instance: [`RenderDoc::load`] comes first.
//! A capture normally ends at a present; a headless render has none, so
//! [`RenderDoc::start_frame_capture`] and [`RenderDoc::end_frame_capture`] bracket the
//! submissions that make one image, whatever their number (the tiles of a supersampled render
//! are one capture).
//!
//! Design notes:
//! - The API table is requested at version 1.6.0 (RenderDoc 1.22 and later; Debian 12 ships
//!   1.24). An older library is refused with its version named.
//! - Captures are matched by wildcard (a null device and window): vkcrystal's hosts make one
//!   instance per process.
//! - Where the library is already in the process (the program was started from RenderDoc's UI
//!   or `renderdoccmd capture`), that copy is used.

use renderdoc_sys::RENDERDOC_API_1_6_0 as Api;
use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};

/// What to install where RenderDoc's library is missing.
pub const INSTALL_ADVICE: &str = "install RenderDoc's library: on Debian and Ubuntu \
     apt-get install librenderdoc (and renderdoc for its UI, python3-renderdoc for scripts); \
     elsewhere RenderDoc from its website, with librenderdoc.so on the library path";

/// The library's file name, as the dynamic linker looks it up.
#[cfg(unix)]
pub const LIBRARY: &str = "librenderdoc.so";
/// The library's file name, as the dynamic linker looks it up.
#[cfg(not(unix))]
pub const LIBRARY: &str = "renderdoc.dll";
/// A variable naming the library's path instead, for a RenderDoc unpacked from its release
/// archive (whose layer is registered with `renderdoccmd vulkanlayer --register`).
pub const LIBRARY_VARIABLE: &str = "VKCRYSTAL_RENDERDOC";

/// Why RenderDoc could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    /// The library is not installed (or not on the linker's path).
    #[error("RenderDoc's library ({LIBRARY}) could not be loaded: {0}")]
    NotInstalled(String),
    /// The library is there but does not offer the API version vkcrystal needs.
    #[error("RenderDoc's library ({LIBRARY}) does not offer its in-application API 1.6 ({0})")]
    TooOld(String),
    /// The capture was not written.
    #[error("RenderDoc wrote no capture ({0})")]
    NotWritten(String),
}

static LOADED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether [`RenderDoc::load`] succeeded in this process (device selection then takes a
/// device that RenderDoc reports as Vulkan 1.2, see
/// [`crate::vk::DeviceInfo::vulkan13_through_extensions`]).
pub(crate) fn loaded() -> bool {
    LOADED.load(std::sync::atomic::Ordering::Relaxed)
}

/// RenderDoc, loaded into the process. One per process: RenderDoc's state is global.
pub struct RenderDoc {
    api: *const Api,
    // Kept loaded for as long as `api` is used (RenderDoc itself never unloads).
    _library: libloading::Library,
}

// SAFETY: RenderDoc's in-application API may be called from any thread; the table it points
// to is static in the library, which `_library` keeps loaded.
unsafe impl Send for RenderDoc {}

impl RenderDoc {
    /// Loads RenderDoc's library (`librenderdoc.so`, or the path in `VKCRYSTAL_RENDERDOC`; or
    /// finds it already loaded) and its API. Call it before any [`crate::vk::Instance`] exists, so
    /// that the loader enables RenderDoc's layer.
    pub fn load() -> Result<Self, CaptureError> {
        // SAFETY: loading RenderDoc runs its start-up code, which hooks nothing but sets the
        // variable that enables its Vulkan layer; the symbol is RenderDoc's documented entry
        // point with the signature of `pRENDERDOC_GetAPI`.
        unsafe {
            let name = std::env::var_os(LIBRARY_VARIABLE)
                .unwrap_or_else(|| std::ffi::OsString::from(LIBRARY));
            #[cfg(unix)]
            let library: libloading::Library = {
                const RTLD_NOLOAD: std::os::raw::c_int = 0x4;
                let unix = libloading::os::unix::Library::open(
                    Some(&name),
                    libloading::os::unix::RTLD_NOW | RTLD_NOLOAD,
                )
                .or_else(|_| libloading::os::unix::Library::new(&name))
                .map_err(|e| CaptureError::NotInstalled(e.to_string()))?;
                unix.into()
            };
            #[cfg(not(unix))]
            let library = libloading::Library::new(&name)
                .map_err(|e| CaptureError::NotInstalled(e.to_string()))?;
            let get_api: libloading::Symbol<
                unsafe extern "C" fn(u32, *mut *mut std::ffi::c_void) -> std::os::raw::c_int,
            > = library
                .get(b"RENDERDOC_GetAPI\0")
                .map_err(|e| CaptureError::TooOld(e.to_string()))?;
            let mut api: *mut std::ffi::c_void = std::ptr::null_mut();
            if get_api(renderdoc_sys::eRENDERDOC_API_Version_1_6_0, &mut api) != 1 || api.is_null()
            {
                return Err(CaptureError::TooOld(
                    "RENDERDOC_GetAPI refused version 1.6.0".into(),
                ));
            }
            LOADED.store(true, std::sync::atomic::Ordering::Relaxed);
            Ok(Self {
                api: api as *const Api,
                _library: library,
            })
        }
    }

    fn api(&self) -> &Api {
        // SAFETY: `load` checked the pointer; the table lives as long as the library.
        unsafe { &*self.api }
    }

    /// The library's version, major.minor.patch of its API.
    pub fn api_version(&self) -> (i32, i32, i32) {
        let (mut major, mut minor, mut patch) = (0, 0, 0);
        if let Some(f) = self.api().GetAPIVersion {
            // SAFETY: three valid out pointers.
            unsafe { f(&mut major, &mut minor, &mut patch) };
        }
        (major, minor, patch)
    }

    /// Where captures go: RenderDoc appends `_frameN.rdc` (or `_captureN.rdc`) to `template`.
    pub fn set_capture_path_template(&self, template: &Path) {
        let Ok(text) = CString::new(template.to_string_lossy().into_owned()) else {
            return;
        };
        // SAFETY: both members of the union are the same function pointer type (the name
        // changed in API 1.1.2); the string is NUL-terminated and copied by RenderDoc.
        unsafe {
            if let Some(f) = self.api().__bindgen_anon_2.SetCaptureFilePathTemplate {
                f(text.as_ptr());
            }
        }
    }

    /// The title the capture shows in RenderDoc's UI.
    pub fn set_capture_title(&self, title: &str) {
        let Ok(text) = CString::new(title) else {
            return;
        };
        if let Some(f) = self.api().SetCaptureTitle {
            // SAFETY: a NUL-terminated string, copied by RenderDoc.
            unsafe { f(text.as_ptr()) };
        }
    }

    /// Starts capturing every Vulkan call of the process (the one instance's device).
    pub fn start_frame_capture(&self) {
        if let Some(f) = self.api().StartFrameCapture {
            // SAFETY: null device and window are RenderDoc's wildcard.
            unsafe { f(std::ptr::null_mut(), std::ptr::null_mut()) };
        }
    }

    /// Whether a capture is going on.
    pub fn is_frame_capturing(&self) -> bool {
        // SAFETY: no arguments.
        self.api()
            .IsFrameCapturing
            .is_some_and(|f| unsafe { f() } == 1)
    }

    /// Ends the capture that [`RenderDoc::start_frame_capture`] began and returns the file
    /// RenderDoc wrote. Call it after the captured work has completed.
    pub fn end_frame_capture(&self) -> Result<PathBuf, CaptureError> {
        let before = self.capture_count();
        let ended = self
            .api()
            .EndFrameCapture
            // SAFETY: null device and window are RenderDoc's wildcard.
            .is_some_and(|f| unsafe { f(std::ptr::null_mut(), std::ptr::null_mut()) } == 1);
        if !ended {
            return Err(CaptureError::NotWritten(
                "EndFrameCapture failed: was RenderDoc's Vulkan layer enabled? \
                 (RenderDoc must be loaded before the instance is made; \
                 DISABLE_VULKAN_RENDERDOC_CAPTURE_1_24 must not be set)"
                    .into(),
            ));
        }
        let count = self.capture_count();
        if count <= before {
            return Err(CaptureError::NotWritten("no new capture was listed".into()));
        }
        self.capture_path(count - 1)
            .ok_or_else(|| CaptureError::NotWritten("the new capture has no path".into()))
    }

    fn capture_count(&self) -> u32 {
        // SAFETY: no arguments.
        self.api().GetNumCaptures.map_or(0, |f| unsafe { f() })
    }

    fn capture_path(&self, index: u32) -> Option<PathBuf> {
        let f = self.api().GetCapture?;
        let mut length = 0u32;
        // SAFETY: a null file name asks for the length only (with the NUL).
        if unsafe {
            f(
                index,
                std::ptr::null_mut(),
                &mut length,
                std::ptr::null_mut(),
            )
        } != 1
        {
            return None;
        }
        let mut buffer = vec![0u8; length.max(1) as usize];
        // SAFETY: the buffer holds `length` bytes, as RenderDoc asked.
        if unsafe {
            f(
                index,
                buffer.as_mut_ptr().cast(),
                &mut length,
                std::ptr::null_mut(),
            )
        } != 1
        {
            return None;
        }
        let text = CStr::from_bytes_until_nul(&buffer).ok()?;
        Some(PathBuf::from(text.to_string_lossy().into_owned()))
    }
}
