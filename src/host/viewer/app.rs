//! The event loop's side: winit's callbacks handed to the [`Viewer`], and the clean exit.

use super::{Viewer, ViewerOptions};
use crate::error::Error;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

pub(super) struct App {
    pub(super) options: ViewerOptions,
    pub(super) state: Option<Viewer>,
    pub(super) error: Option<Error>,
    pub(super) stop: Arc<AtomicBool>,
    pub(super) messages: Option<Arc<crate::vk::MessageCounts>>,
    pub(super) memory: Option<Arc<crate::vk::GpuMemory>>,
    pub(super) first_frame: (usize, u64),
    pub(super) last_frame: (usize, u64),
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match Viewer::new(event_loop, &self.options) {
            Ok(v) => {
                self.messages = Some(v.device.instance().messages());
                self.memory = Some(v.device.gpu_memory());
                self.state = Some(v);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(viewer) = self.state.as_mut() else {
            return;
        };
        if let Err(e) = viewer.window_event(&event) {
            self.error = Some(e);
            viewer.exit_now = true;
        }
        if viewer.exit_now {
            self.finish(event_loop);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(viewer) = self.state.as_mut() else {
            return;
        };
        if self.stop.swap(false, Ordering::SeqCst) {
            // Handled: the viewer ends normally (its exit screenshot is still written, which
            // an interruption left pending would refuse).
            viewer.request_exit();
        }
        viewer.poll_reload();
        viewer.step_resize_storm();
        viewer.step_script();
        if viewer.exit_now {
            self.finish(event_loop);
            return;
        }
        let now = Instant::now();
        match viewer.next_frame_at(now) {
            Some(at) if at <= now => {
                event_loop.set_control_flow(ControlFlow::Poll);
                viewer.window.request_redraw();
            }
            // At rest: wake for egui's next frame, and at least every 100 ms to see an
            // interrupt or a reloaded file (ten wake-ups a second cost next to nothing).
            at => {
                viewer.idle_work();
                let poll = now + std::time::Duration::from_millis(100);
                let wake = at.map_or(poll, |at| at.min(poll));
                event_loop.set_control_flow(ControlFlow::WaitUntil(wake));
            }
        }
    }
}

impl App {
    pub(super) fn finish(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(viewer) = self.state.take() {
            let _ = viewer.wait_frames();
            // On a normal exit every slot is finished (its capture saved and freed) by now.
            self.first_frame = viewer.memory_at_first_frame;
            self.last_frame = live_memory(&viewer.device);
            drop(viewer);
        }
        event_loop.exit();
    }
}

/// vkcrystal's live GPU allocations and bytes on `device`.
pub(super) fn live_memory(device: &crate::vk::Device) -> (usize, u64) {
    device.gpu_memory().live()
}
