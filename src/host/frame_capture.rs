//! RenderDoc frame captures written where the user asks (feature `capture`).
//!
//! [`FrameCapture::new`] checks the output path and loads RenderDoc before any Vulkan object
//! exists (RenderDoc's layer must be enabled when the instance is made); the host brackets the
//! frame's submissions with [`FrameCapture::start`] and [`FrameCapture::finish`]. RenderDoc
//! writes its file into a private folder beside the output (the same file system), and
//! `finish` flushes it and renames it over the output: like every file vkcrystal writes, a
//! capture appears whole or not at all.

use crate::error::Error;
use crate::host::output;
use crate::vk::{CaptureError, RenderDoc};
use std::path::{Path, PathBuf};

/// A capture of one frame, to be written to one file.
pub struct FrameCapture {
    renderdoc: RenderDoc,
    output: PathBuf,
    // RenderDoc's own file lands here, beside the output (deleted with it).
    staging: tempfile::TempDir,
}

/// A written capture.
#[derive(Debug, Clone)]
pub struct WrittenCapture {
    /// Where it is.
    pub path: PathBuf,
    /// Its size in bytes.
    pub bytes: u64,
}

impl FrameCapture {
    /// Checks that `output` can be written (a `.rdc` file in an existing folder: exit 2
    /// otherwise) and loads RenderDoc (exit 1 with what to install where it is missing). Call
    /// it before the instance is made.
    pub fn new(output: &Path) -> Result<Self, Error> {
        if output.extension().and_then(|e| e.to_str()) != Some("rdc") {
            return Err(Error::Input(format!(
                "{}: a capture file ends in .rdc (RenderDoc's format)",
                output.display()
            )));
        }
        let output = output::check_output_path(output)?;
        let renderdoc = RenderDoc::load()?;
        let folder = match output.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let staging = tempfile::Builder::new()
            .prefix(".vkcrystal-capture.")
            .tempdir_in(&folder)
            .map_err(|e| Error::io(&folder, e))?;
        renderdoc.set_capture_path_template(&staging.path().join("capture"));
        Ok(Self {
            renderdoc,
            output,
            staging,
        })
    }

    /// The file the capture will be written to.
    pub fn output(&self) -> &Path {
        &self.output
    }

    /// RenderDoc itself (its version, or to capture more frames by hand).
    pub fn renderdoc(&self) -> &RenderDoc {
        &self.renderdoc
    }

    /// Starts capturing; `title` is what RenderDoc's UI shows for the capture.
    pub fn start(&self, title: &str) {
        self.renderdoc.set_capture_title(title);
        self.renderdoc.start_frame_capture();
    }

    /// Ends the capture (after the captured submissions have completed) and moves RenderDoc's
    /// file over the output.
    pub fn finish(&self) -> Result<WrittenCapture, Error> {
        let written = self.renderdoc.end_frame_capture()?;
        let io = |e| Error::io(&written, e);
        let file = std::fs::File::open(&written).map_err(io)?;
        file.sync_all().map_err(io)?;
        let bytes = file.metadata().map_err(io)?.len();
        drop(file);
        crate::host::interrupt::check()?;
        std::fs::rename(&written, &self.output).map_err(|e| Error::io(&self.output, e))?;
        if let Ok(dir) = std::fs::File::open(self.staging.path().join("..")) {
            let _ = dir.sync_all();
        }
        Ok(WrittenCapture {
            path: self.output.clone(),
            bytes,
        })
    }
}

impl From<CaptureError> for Error {
    fn from(e: CaptureError) -> Self {
        Error::Capture(e)
    }
}
