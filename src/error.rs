//! The crate's error type and its exit codes.

use crate::vk::VkError;

/// Anything that can go wrong, split by who must act: bad input (exit code 2) or a runtime
/// failure (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A property, preset or option is invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Input that is valid in itself but not for this device or request.
    #[error("{0}")]
    Input(String),
    /// The device cannot do what was asked.
    #[error("{0}")]
    Unsupported(String),
    /// The library was used in the wrong order.
    #[error("{0}")]
    Usage(String),
    /// A Vulkan failure.
    #[error(transparent)]
    Vulkan(#[from] VkError),
    /// Writing or reading a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Encoding the image failed.
    #[cfg(feature = "headless")]
    #[error("{path}: {format} encoding failed: {source}")]
    Encode {
        /// The file.
        path: String,
        /// The format.
        format: &'static str,
        /// Why.
        source: image::ImageError,
    },
    /// vkcrystal's GPU memory outlived the objects it belonged to: a bug in vkcrystal, found
    /// at teardown (what was left, by name).
    #[error("GPU memory leaked (a bug in vkcrystal; please report it): {0}")]
    Leak(String),
    /// A RenderDoc capture could not be made (feature `capture`).
    #[cfg(feature = "capture")]
    #[error(transparent)]
    Capture(crate::vk::CaptureError),
    /// The work was interrupted ([`crate::host::interrupt`]): the file in progress was not
    /// written (any written before it are complete).
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// Reading or writing `path` failed. (The lean core touches no files.)
    #[cfg_attr(not(any(feature = "headless", feature = "viewer")), allow(dead_code))]
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// A writer or encoder failed on `path` with `what` (carried as an I/O error).
    #[cfg(any(feature = "batch", feature = "export"))]
    pub(crate) fn write_failed(path: &std::path::Path, what: impl std::fmt::Display) -> Self {
        Self::io(path, std::io::Error::other(what.to_string()))
    }

    /// 2 for bad input, 1 for runtime failures (an interruption's code is the signal's:
    /// the program knows which).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Param(_) | Error::Input(_) => 2,
            Error::Interrupted => 130,
            _ => 1,
        }
    }

    /// Advice for runtime failures a user can fix.
    pub fn advice(&self) -> Option<&'static str> {
        match self {
            Error::Vulkan(VkError::Loader(_))
            | Error::Vulkan(VkError::NoDevice(_))
            | Error::Vulkan(VkError::Call {
                result:
                    ash::vk::Result::ERROR_INCOMPATIBLE_DRIVER
                    | ash::vk::Result::ERROR_INITIALIZATION_FAILED,
                ..
            }) => Some(
                "install a Vulkan driver; without a GPU, Mesa's lavapipe works: \
                 apt-get install libvulkan1 mesa-vulkan-drivers \
                 (select it with VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json)",
            ),
            Error::Vulkan(VkError::Timeout { .. }) => Some(
                "the GPU stopped answering; try again, a lower tessellation level or a smaller \
                 image, or raise the bound with VKCRYSTAL_GPU_TIMEOUT=seconds",
            ),
            Error::Vulkan(e) if e.is_device_lost() => Some(
                "the device was lost (driver reset or crash); try again, a lower tessellation \
                 level or a smaller image",
            ),
            #[cfg(feature = "capture")]
            Error::Capture(crate::vk::CaptureError::NotInstalled(_)) => {
                Some(crate::vk::INSTALL_ADVICE)
            }
            #[cfg(feature = "capture")]
            Error::Capture(crate::vk::CaptureError::TooOld(_)) => {
                Some("install RenderDoc 1.22 or later (Debian 12 and Ubuntu 24.04 ship 1.24)")
            }
            _ => None,
        }
    }
}

/// Bad property input, from any source: names the culprit (the file or flag, the key) and
/// what is wrong. The one error type of [`CrystalParams::apply`](crate::CrystalParams::apply),
/// [`CrystalParams::apply_assignment`](crate::CrystalParams::apply_assignment) and the presets.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Where the input came from: a file path, `--set KEY=VALUE`, a preset name, a batch job;
    /// empty where the caller has not said ([`CrystalParams::apply`](crate::CrystalParams::apply); see
    /// [`ParamError::at`]).
    pub origin: String,
    /// What is wrong, naming the key.
    pub message: String,
}

impl ParamError {
    pub(crate) fn new(origin: &str, message: String) -> Self {
        Self {
            origin: origin.to_string(),
            message,
        }
    }

    /// The error with `origin` as where the input came from, unless it already says.
    pub fn at(mut self, origin: &str) -> Self {
        if self.origin.is_empty() {
            self.origin = origin.to_string();
        }
        self
    }
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.origin.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.origin, self.message)
        }
    }
}

impl std::error::Error for ParamError {}
