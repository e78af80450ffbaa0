//! Hot reload: the watched preset file, applied live when it changes; a broken file keeps the
//! last good properties and shows its error.

use super::Viewer;
use crate::core::params::CrystalParams;
use crate::error::Error;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

impl Viewer {
    pub(super) fn poll_reload(&mut self) {
        let Some((path, _, rx)) = &self.watch else {
            return;
        };
        let mut changed = false;
        while rx.try_recv().is_ok() {
            changed = true;
        }
        if !changed {
            return;
        }
        self.dirty = true;
        let path = path.clone();
        match crate::core::presets::load_preset_file(&path, &CrystalParams::default()) {
            Ok(preset) => {
                eprintln!("vkcrystal view: reloaded {}", path.display());
                self.params = preset.params.clone();
                self.preset_params = preset.params;
                self.message = Some((false, format!("reloaded {}", path.display())));
            }
            Err(e) => {
                eprintln!("vkcrystal view: {e} (keeping the last good properties)");
                self.message = Some((true, e.to_string()));
            }
        }
    }
}

pub(super) fn watch_file(
    path: &Path,
) -> Result<(PathBuf, notify::RecommendedWatcher, mpsc::Receiver<()>), Error> {
    use notify::Watcher;
    let path = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("/")).to_path_buf();
    let (tx, rx) = mpsc::channel();
    let target = path.clone();
    let mut watcher = notify::recommended_watcher(move |event: notify::Result<notify::Event>| {
        if let Ok(event) = event {
            let relevant = matches!(
                event.kind,
                notify::EventKind::Create(_) | notify::EventKind::Modify(_)
            ) && event.paths.iter().any(|p| p == &target);
            if relevant {
                let _ = tx.send(());
            }
        }
    })
    .map_err(|e| Error::Unsupported(format!("file watcher: {e}")))?;
    // Watch the folder: editors often replace the file rather than write it in place.
    watcher
        .watch(&dir, notify::RecursiveMode::NonRecursive)
        .map_err(|e| Error::Unsupported(format!("watching {}: {e}", dir.display())))?;
    Ok((path, watcher, rx))
}
