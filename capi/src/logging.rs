//! The host's log function: vkcrystal's log records (and gpu-allocator's, which vkcrystal's
//! buffers come from) handed to C instead of being dropped.

use crate::{guard, invalid, Failure, VkcResult};
use std::ffi::{c_char, c_void, CString};
use std::sync::RwLock;

/// A host's log function: `level` 1 error, 2 warning, 3 information, 4 debug; `message` is
/// UTF-8 and lives for the call; `user` is what `vkc_set_log_callback` was given. It may be
/// called from any thread that calls vkcrystal, and must not call vkcrystal itself.
pub type VkcLogCallback =
    Option<unsafe extern "C" fn(level: u32, message: *const c_char, user: *mut c_void)>;

/// A log function as Rust holds it.
type LogFn = unsafe extern "C" fn(u32, *const c_char, *mut c_void);

/// The callback, its user pointer (as an address) and the highest level it takes.
static CALLBACK: RwLock<Option<(LogFn, usize, u32)>> = RwLock::new(None);

struct ToHost;

static TO_HOST: ToHost = ToHost;

fn level_of(level: log::Level) -> u32 {
    match level {
        log::Level::Error => 1,
        log::Level::Warn => 2,
        log::Level::Info => 3,
        log::Level::Debug | log::Level::Trace => 4,
    }
}

impl ToHost {
    /// The callback and its user pointer, where a record of `metadata` is for it.
    fn taker(metadata: &log::Metadata<'_>) -> Option<(LogFn, usize)> {
        let ours = metadata.target().starts_with("vkcrystal")
            || metadata.target().starts_with("gpu_allocator");
        let (callback, user, max) = CALLBACK.read().ok().and_then(|c| *c)?;
        (ours && level_of(metadata.level()) <= max).then_some((callback, user))
    }
}

impl log::Log for ToHost {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        Self::taker(metadata).is_some()
    }

    fn log(&self, record: &log::Record<'_>) {
        let Some((callback, user)) = Self::taker(record.metadata()) else {
            return;
        };
        let text = format!("{}", record.args()).replace('\0', " ");
        let text = CString::new(text).unwrap_or_default();
        // SAFETY: the host's function, given with its user pointer (vkc_set_log_callback's
        // contract); the message lives for the call.
        unsafe { callback(level_of(record.level()), text.as_ptr(), user as *mut c_void) };
    }

    fn flush(&self) {}
}

/// Hands vkcrystal's log records of `max_level` (1 errors ... 4 debug) and above to
/// `callback` from now on (NULL: to nobody, as before the first call). Validation messages of
/// `vkc_render_rgba8`'s own device still go to standard error. The process's one Rust logger
/// is installed the first time: where another is installed already (a Rust host's),
/// VKC_ERROR_UNSUPPORTED.
///
/// Returns VKC_SUCCESS or VKC_ERROR_INVALID_ARGUMENT (max_level out of 1 to 4),
/// VKC_ERROR_UNSUPPORTED (the process has a Rust logger of its own).
///
/// # Safety
/// `callback` is NULL or a function that may be called from any thread with `user` until the
/// next `vkc_set_log_callback`, and does not call vkcrystal.
#[no_mangle]
pub unsafe extern "C" fn vkc_set_log_callback(
    callback: VkcLogCallback,
    max_level: u32,
    user: *mut c_void,
) -> VkcResult {
    guard(|| {
        if !(1..=4).contains(&max_level) {
            return Err(invalid(format!(
                "vkc_set_log_callback: max_level is {max_level}: 1 (errors) to 4 (debug)"
            )));
        }
        // The process's one logger: ours since an earlier call, or now.
        static INSTALLED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        let installed = *INSTALLED.get_or_init(|| log::set_logger(&TO_HOST).is_ok());
        if !installed {
            return Err(Failure(
                VkcResult::VKC_ERROR_UNSUPPORTED,
                "vkc_set_log_callback: this process has a Rust logger of its own already".into(),
            ));
        }
        log::set_max_level(log::LevelFilter::Debug);
        let mut slot = CALLBACK.write().unwrap_or_else(|p| p.into_inner());
        *slot = callback.map(|c| (c, user as usize, max_level));
        Ok(())
    })
}
