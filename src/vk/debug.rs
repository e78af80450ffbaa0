//! The debug-utils messenger: every message is counted (atomics, no panics in the callback) and,
//! when asked for, printed.

use ash::vk;
use std::ffi::CStr;
use std::io::Write;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Arc;

/// Counts of the validation messages the messenger received, shared with the callback.
#[derive(Debug, Default)]
pub struct MessageCounts {
    errors: AtomicU32,
    warnings: AtomicU32,
    /// GPU allocations of vkcrystal's still allocated when their device went (not the
    /// layer's: vkcrystal's own teardown check, counted here so that whatever fails on a
    /// validation message fails on a leak too).
    leaks: AtomicU32,
    print: AtomicBool,
}

impl MessageCounts {
    pub(crate) fn new(print: bool) -> Arc<Self> {
        let counts = Self::default();
        counts.print.store(print, Ordering::Relaxed);
        Arc::new(counts)
    }

    /// Error messages so far.
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::SeqCst)
    }

    /// Warning messages so far.
    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
    }

    /// GPU allocations found still allocated at a device's teardown.
    pub fn leaks(&self) -> u32 {
        self.leaks.load(Ordering::SeqCst)
    }

    pub(crate) fn add_leaks(&self, n: u32) {
        self.leaks.fetch_add(n, Ordering::SeqCst);
    }

    /// Errors, warnings and leaked allocations together: what a test must see as zero.
    pub fn total(&self) -> u32 {
        self.errors() + self.warnings() + self.leaks()
    }
}

/// Messages that are expected and not counted (logged at debug level instead), each with the
/// reason. Keep this list short: every entry hides a message from every test.
pub const EXPECTED_MESSAGES: &[(&str, &str)] = &[(
    // Best practices: enabling VK_EXT_debug_utils / VK_EXT_validation_features, "intended
    // for debugging". They are enabled exactly when validation is asked for, which is
    // debugging.
    "UNASSIGNED-BestPractices-vkCreateInstance-specialuse-extension-debugging",
    "the debug extensions are what --validation asks for",
)];

/// Whether a message with this id name is in [`EXPECTED_MESSAGES`].
fn expected(id_name: &str) -> bool {
    EXPECTED_MESSAGES.iter().any(|(id, _)| *id == id_name)
}

/// The severities the messenger subscribes to.
pub(crate) fn severities() -> vk::DebugUtilsMessageSeverityFlagsEXT {
    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
}

/// The message types the messenger subscribes to.
pub(crate) fn types() -> vk::DebugUtilsMessageTypeFlagsEXT {
    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE
}

/// The messenger callback. It must never panic: a panic unwinding out of an `extern "system"`
/// function aborts the process.
pub(crate) unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut std::ffi::c_void,
) -> vk::Bool32 {
    if user.is_null() {
        return vk::FALSE;
    }
    // SAFETY: `user` is the `MessageCounts` pointer given at messenger creation; the instance
    // keeps that `Arc` alive until after the messenger is destroyed.
    let counts = unsafe { &*(user as *const MessageCounts) };
    if !data.is_null() {
        // SAFETY: the loader passes a valid callback-data struct for the call's duration;
        // p_message_id_name is null or a NUL-terminated string owned by the layer.
        let id = unsafe { (*data).p_message_id_name };
        if !id.is_null() {
            // SAFETY: as above.
            let id = unsafe { CStr::from_ptr(id) }.to_string_lossy();
            if expected(&id) {
                log::debug!("expected validation message {id}");
                return vk::FALSE;
            }
        }
    }
    if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        counts.errors.fetch_add(1, Ordering::SeqCst);
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        counts.warnings.fetch_add(1, Ordering::SeqCst);
    }
    if counts.print.load(Ordering::Relaxed) && !data.is_null() {
        // SAFETY: the loader passes a valid callback-data struct for the call's duration.
        let data = unsafe { &*data };
        let message = if data.p_message.is_null() {
            std::borrow::Cow::Borrowed("(no message)")
        } else {
            // SAFETY: p_message is a NUL-terminated string owned by the layer.
            unsafe { CStr::from_ptr(data.p_message) }.to_string_lossy()
        };
        let _ = writeln!(
            std::io::stderr(),
            "[vulkan {:?} {:?}] {}",
            severity,
            kind,
            message
        );
    }
    vk::FALSE
}
