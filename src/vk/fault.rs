//! Fault injection (cargo feature `fault-injection`, off by default), after SQLite's way of
//! testing: every fallible Vulkan call of vkcrystal's goes through a fault point first, which counts
//! it; `VKCRYSTAL_FAIL_AT=N` makes the N-th of the process fail *instead of being made*, with
//! `VK_ERROR_OUT_OF_DEVICE_MEMORY`, or `VK_ERROR_DEVICE_LOST` with
//! `VKCRYSTAL_FAIL_WITH=device-lost`. Exactly one call fails; the cleanup after it runs for
//! real, which is what a test of that failure checks (no leak, no object destroyed in use).
//!
//! The fault points are object creation, memory allocation and mapping, submission, fence
//! waits and swapchain acquire/present; calls made while tearing down (the waits in `Drop`)
//! are not points, since nothing could report their failure.
//!
//! Without the feature, the fault points are inline no-ops.

use super::VkResult;

#[cfg(feature = "fault-injection")]
mod enabled {
    use super::super::{vk, VkError};
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::Mutex;

    static CALLS: AtomicU64 = AtomicU64::new(0);
    /// (fail at, with): read from the environment on the first point, or set by [`configure`].
    static PLAN: Mutex<Option<Option<(u64, vk::Result)>>> = Mutex::new(None);

    fn from_env() -> Option<(u64, vk::Result)> {
        let at = std::env::var("VKCRYSTAL_FAIL_AT")
            .ok()?
            .trim()
            .parse::<u64>()
            .ok()?;
        let with = match std::env::var("VKCRYSTAL_FAIL_WITH").as_deref() {
            Ok("device-lost") => vk::Result::ERROR_DEVICE_LOST,
            _ => vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        };
        (at > 0).then_some((at, with))
    }

    pub(crate) fn point(what: &'static str, object: &str) -> Result<(), VkError> {
        let n = CALLS.fetch_add(1, Ordering::SeqCst) + 1;
        let plan = *PLAN
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get_or_insert_with(from_env);
        match plan {
            Some((at, result)) if at == n => {
                log::info!("fault injection: call {n} ({what} for {object}) fails with {result}");
                Err(VkError::Call {
                    what,
                    object: object.to_string(),
                    result,
                    injected: Some(n),
                })
            }
            _ => Ok(()),
        }
    }

    /// Sets the plan for the calls from now on and restarts the count (the library's tests
    /// sweep N in one process): fail the `at`-th call with `result`, or nothing with None.
    pub fn configure(plan: Option<(u64, vk::Result)>) {
        *PLAN.lock().unwrap_or_else(|e| e.into_inner()) = Some(plan);
        CALLS.store(0, Ordering::SeqCst);
    }

    /// The fault points passed since the start or the last [`configure`].
    pub fn calls() -> u64 {
        CALLS.load(Ordering::SeqCst)
    }
}

#[cfg(feature = "fault-injection")]
pub use enabled::{calls, configure};

/// A fault point before the call `what` for `object`: fails when injection says so.
#[inline(always)]
pub(crate) fn point(what: &'static str, object: &str) -> VkResult<()> {
    #[cfg(feature = "fault-injection")]
    {
        enabled::point(what, object)
    }
    #[cfg(not(feature = "fault-injection"))]
    {
        let _ = (what, object);
        Ok(())
    }
}
