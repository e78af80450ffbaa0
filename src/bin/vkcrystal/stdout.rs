//! Standard output for what the subcommands print. A reader that goes away early
//! (`vkcrystal presets | head -1`) ends the printing quietly, as ripgrep's does: no panic, no
//! message, and the command goes on with its work (a batch still writes every image) and exits
//! as it would have. Any other failure to write (a full disk behind `>`) is an error that names
//! standard output.

use std::io::{IsTerminal, Write};
use std::path::Path;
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

/// Whether `-o` is `-` (the one file goes to standard output); refused where standard output is
/// a terminal, with `example` (`crystal.png`) in the advice.
pub fn is_dash(output: &Path, example: &str) -> Result<bool, Error> {
    if output.as_os_str() != "-" {
        return Ok(false);
    }
    if std::io::stdout().is_terminal() {
        return Err(Error::Input(format!(
            "-o -: standard output is a terminal; send it to a file or a program \
             (-o - > {example}) or give a file name"
        )));
    }
    Ok(true)
}

/// Prints the formatted text and a newline on standard output (see [`write`]).
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::stdout::write(format!("{}\n", format_args!($($arg)*)).as_bytes())
    };
}
pub(crate) use say;
