//! `--capture` and `--capture-job`: a RenderDoc capture around the frame a subcommand names,
//! and the line that says where it went.

use std::path::Path;
use vkcrystal::host::frame_capture::{FrameCapture, WrittenCapture};
use vkcrystal::Error;

/// A RenderDoc capture of one frame, to one file.
pub struct Capture(FrameCapture);

impl Capture {
    /// Checks `path` and loads RenderDoc: call it before the instance is made, so that
    /// RenderDoc's layer sees everything.
    pub fn new(path: &Path) -> Result<Self, Error> {
        FrameCapture::new(path).map(Self)
    }

    /// Starts capturing; `title` names the capture in RenderDoc.
    pub fn start(&self, title: &str) {
        self.0.start(title);
    }

    /// Ends the capture and writes its file (see [`Capture::announce`]).
    pub fn finish(&self) -> Result<WrittenCapture, Error> {
        self.0.finish()
    }

    /// The line that says where a capture went.
    pub fn announce(written: &WrittenCapture) {
        eprintln!(
            "vkcrystal: capture {} ({} bytes)",
            written.path.display(),
            written.bytes
        );
    }

    /// For the tools' hooks, called as the captured frame starts and as it ends: starts the
    /// capture, or finishes it and announces the file.
    pub fn around(&self, starting: bool, title: &str) -> Result<(), Error> {
        if starting {
            self.start(title);
        } else {
            Self::announce(&self.finish()?);
        }
        Ok(())
    }
}
