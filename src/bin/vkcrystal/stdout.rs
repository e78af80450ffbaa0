//! Standard output for what the subcommands print. A reader that goes away early
//! (`vkcrystal presets | head -1`) ends the printing quietly, as ripgrep's does: no panic, no
//! message, and the command goes on with its work (a batch still writes every image) and exits
//! as it would have. Any other failure to write (a full disk behind `>`) is an error that names
//! standard output.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use vkcrystal::Error;

/// Set once a write has found the reader gone: nothing more is printed.
static READER_GONE: AtomicBool = AtomicBool::new(false);

/// Writes `bytes` to standard output and flushes them.
pub fn write(bytes: &[u8]) -> Result<(), Error> {
    if READER_GONE.load(Ordering::Relaxed) {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            READER_GONE.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(source) => Err(Error::Io {
            path: "standard output".to_string(),
            source,
        }),
    }
}

/// Prints the formatted text and a newline on standard output (see [`write`]).
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::stdout::write(format!("{}\n", format_args!($($arg)*)).as_bytes())
    };
}
pub(crate) use say;
