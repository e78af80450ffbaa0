//! Programs that own a device and draw the crystal through the core: the headless renderer
//! (offscreen target, readback, images; feature `headless`) and the viewer (window,
//! swapchain, property panel; feature `viewer`). Both start from `target`, the attachments
//! and rendering scope they share.

#[cfg(feature = "capture")]
pub mod frame_capture;
#[cfg(feature = "headless")]
pub mod headless;
pub mod interrupt;
#[cfg(feature = "headless")]
pub mod output;
#[cfg(feature = "headless")]
pub mod target;
#[cfg(feature = "viewer")]
pub mod viewer;
