//! vkcrystal's own hosts: programs that own a device and draw the crystal through the core, as
//! any embedding program would.
//!
//! - `interrupt`: the flag Ctrl-C and SIGTERM set, which long work checks between frames;
//! - `target` (feature `headless`): the attachments and formats the in-crate hosts render into,
//!   the colour precision a file asks for, and the start of their rendering scope;
//! - `output` (feature `headless`): image files (PNG, JPEG, WebP, TIFF, OpenEXR), written
//!   atomically, and the output-path checks made before any Vulkan work;
//! - `frame_capture` (feature `capture`): RenderDoc captures of a frame, written where the user
//!   asks;
//! - `headless` (feature `headless`): offscreen rendering, readback and supersampling;
//! - `viewer` (feature `viewer`): a window, its swapchain, the property panel, hot reload.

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
