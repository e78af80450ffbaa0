//! Bounded waits: every fence and device wait has a bound (`VKCRYSTAL_GPU_TIMEOUT`,
//! [`Device::set_wait_timeout`]); the queue is locked for each use; a wait past its bound marks
//! the device hung, after which nothing made from it is destroyed (a leak instead of a hang),
//! unless the work that timed out finishes within a grace period.

use super::Device;
use crate::vk::{call, VkError, VkResult};
use ash::vk;
use std::sync::atomic::Ordering;
use std::sync::MutexGuard;

/// The default bound of a GPU wait: generous (a 16384² reference render on lavapipe takes
/// minutes); `VKCRYSTAL_GPU_TIMEOUT=seconds` or [`Device::set_wait_timeout`] changes it.
pub const DEFAULT_WAIT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(300);

/// The least time teardown gives work that ran past its bound to finish after all.
pub const HUNG_GRACE: std::time::Duration = std::time::Duration::from_secs(10);

pub(super) fn initial_wait_timeout() -> u64 {
    std::env::var("VKCRYSTAL_GPU_TIMEOUT")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .map(|s| (s * 1e9) as u64)
        .unwrap_or(DEFAULT_WAIT_TIMEOUT.as_nanos() as u64)
}

impl Device {
    /// Waits until the device is idle (vkcrystal's own device only: its hosts wait on it
    /// before replacing what a frame in flight might use).
    pub(crate) fn wait_idle(&self) -> VkResult<()> {
        if !self.recover_if_idle() {
            return Err(VkError::Timeout {
                what: "vkDeviceWaitIdle",
                label: "work that ran past its bound before".into(),
                seconds: self.wait_timeout().as_secs_f64(),
            });
        }
        let _queue = self.lock_queue();
        call("vkDeviceWaitIdle", "vkcrystal device", || {
            // SAFETY: the queue lock is held: no other thread uses the queue during the call.
            unsafe { self.raw.device_wait_idle() }
        })
    }

    /// Waits for the device before an owner destroys what its work may still use (after an
    /// error between a submission and its fence wait). Not a fault point; skipped on a host's
    /// device (vkcrystal submits nothing there) and once a wait ran past its bound.
    pub fn idle_before_teardown(&self) {
        self.recover_if_idle();
        if self.owned && !self.is_hung() {
            let _queue = self.lock_queue();
            // SAFETY: vkcrystal's own device; the queue lock is held.
            let _ = unsafe { self.raw.device_wait_idle() };
        }
    }

    /// Locks the queue for one submission, presentation or idle wait.
    pub(crate) fn lock_queue(&self) -> MutexGuard<'_, ()> {
        self.queue_lock.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Sets the bound of every later fence and device wait (default [`DEFAULT_WAIT_TIMEOUT`],
    /// or `VKCRYSTAL_GPU_TIMEOUT` seconds): a wait past it fails with [`VkError::Timeout`].
    pub fn set_wait_timeout(&self, timeout: std::time::Duration) {
        let ns = timeout.as_nanos().clamp(1, u64::MAX as u128) as u64;
        self.wait_timeout_ns.store(ns, Ordering::Relaxed);
    }

    /// The bound of a fence wait.
    pub fn wait_timeout(&self) -> std::time::Duration {
        std::time::Duration::from_nanos(self.wait_timeout_ns.load(Ordering::Relaxed))
    }

    /// Records that a wait (on `fence`, if a fence wait) ran past its bound: from now on
    /// objects are leaked, not destroyed, unless [`Device::recover_if_idle`] sees the work
    /// finish.
    pub(crate) fn mark_hung(&self, fence: Option<vk::Fence>) {
        *self.hung_fence.lock().unwrap_or_else(|e| e.into_inner()) = fence;
        self.hung.store(true, Ordering::SeqCst);
    }

    /// After a wait ran past its bound: polls the fence that timed out for one more bound
    /// (at least [`HUNG_GRACE`]), and if it signals, the device is treated as answering
    /// again (teardown then waits and destroys as usual). True when not hung (any more).
    pub(super) fn recover_if_idle(&self) -> bool {
        if !self.is_hung() {
            return true;
        }
        let fence = *self.hung_fence.lock().unwrap_or_else(|e| e.into_inner());
        let Some(fence) = fence else {
            return false;
        };
        let end = std::time::Instant::now() + self.wait_timeout().max(HUNG_GRACE);
        while std::time::Instant::now() < end {
            // SAFETY: the fence belongs to this device and is not destroyed while it is hung.
            match unsafe { self.raw.get_fence_status(fence) } {
                Ok(true) => {
                    log::info!("the work that ran past its bound has finished");
                    self.hung.store(false, Ordering::SeqCst);
                    return true;
                }
                Ok(false) => std::thread::sleep(std::time::Duration::from_millis(10)),
                Err(_) => return false,
            }
        }
        false
    }

    /// Whether a wait on this device ran past its bound (see [`VkError::Timeout`]).
    pub fn is_hung(&self) -> bool {
        self.hung.load(Ordering::SeqCst)
    }
}
