//! The `vkcrystal` command: `cli` defines the arguments (clap), `commands` holds one module a
//! subcommand, each with its own `run`, over the library's hosts and tools; `context`,
//! `progress`, `stdout` and `capture` are what several subcommands share. This file parses the command
//! line, routes signals to the library's interrupt flag, runs the subcommand and turns its
//! result into the exit code (0; 2 for bad input, 1 for runtime failures with advice; 128 + the
//! signal when interrupted).

#![forbid(unsafe_code)]

mod capture;
mod cli;
mod commands;
mod context;
mod progress;
mod stdout;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;
use vkcrystal::Error;

/// How long the work in flight has, after the first Ctrl-C or SIGTERM, to stop by itself
/// (long work polls the flag between GPU submissions) before the process ends at once: one
/// submission (a band of a gem's frame, on a software rasteriser) may take seconds.
const SIGNAL_GRACE: Duration = Duration::from_millis(500);

/// Routes Ctrl-C and SIGTERM to the library's interrupt flag; returns where the signal's
/// number lands.
fn install_signal_handlers() -> Arc<AtomicUsize> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let which = Arc::new(AtomicUsize::new(0));
    for signal in [SIGINT, SIGTERM] {
        let flag = vkcrystal::host::interrupt::flag().clone();
        // A second signal, while the first waits for the GPU's frame to end, exits at once
        // (registered first, so that it sees the flag the first signal set).
        if let Err(e) =
            signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, flag.clone())
                .and_then(|_| signal_hook::flag::register(signal, flag))
                .and_then(|_| {
                    signal_hook::flag::register_usize(signal, which.clone(), signal as usize)
                })
        {
            log::warn!("cannot handle signal {signal}: {e}");
        }
    }
    which
}

/// Says that the work was interrupted and what it had written by then (once, from whichever
/// thread comes first; `batch` adds that running it again goes on where it stopped), and gives
/// the exit code: 128 + the signal, as shells report it (130 for Ctrl-C, 143 for SIGTERM).
fn interrupted(signal: &AtomicUsize, batch: bool) -> u8 {
    static SAID: AtomicBool = AtomicBool::new(false);
    if !SAID.swap(true, Ordering::SeqCst) {
        eprintln!(
            "vkcrystal: {}",
            interrupted_message(vkcrystal::host::output::files_written(), batch)
        );
    }
    let signal = signal.load(Ordering::SeqCst);
    128 + if signal == 0 { 2 } else { signal as u8 }
}

/// What an interrupted command tells its user, given how many files it had written.
fn interrupted_message(written: usize, batch: bool) -> String {
    let plural = if written == 1 { "" } else { "s" };
    match (written, batch) {
        (0, _) => "interrupted; nothing was written".to_string(),
        (n, true) => format!(
            "interrupted after {n} finished image{plural}, which are kept; the same command \
             again renders the rest (finished images are skipped)"
        ),
        (n, false) => format!(
            "interrupted after {n} file{plural} had been written, each complete; the rest \
             were not written"
        ),
    }
}

/// Ends the process [`SIGNAL_GRACE`] after the first signal if the work has not stopped by
/// then, once no file is being written (a temporary file is renamed or removed first).
fn end_late_work_on_signal(signal: Arc<AtomicUsize>, batch: bool) {
    std::thread::spawn(move || {
        while !vkcrystal::host::interrupt::requested() {
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(SIGNAL_GRACE);
        let _no_writes = vkcrystal::host::output::hold_writes();
        std::process::exit(interrupted(&signal, batch).into());
    });
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let signal = install_signal_handlers();
    let batch = matches!(cli.command, Command::Batch(_));
    // The viewer answers a signal itself, ending normally.
    if !matches!(cli.command, Command::View(_)) {
        end_late_work_on_signal(signal.clone(), batch);
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Error::Interrupted) => ExitCode::from(interrupted(&signal, batch)),
        Err(e) => {
            eprintln!("vkcrystal: error: {e}");
            if let Some(advice) = e.advice() {
                eprintln!("vkcrystal: {advice}");
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// Checks the top-level `--validation` against the subcommand, then runs it.
fn run(cli: Cli) -> Result<(), Error> {
    let validation = match cli.command.validation() {
        Some(after) => cli.validation || after,
        None if cli.validation => {
            return Err(Error::Input(format!(
                "--validation: `vkcrystal {}` makes no Vulkan device",
                cli.command.name()
            )))
        }
        None => false,
    };
    match cli.command {
        Command::Render(args) => commands::render::run(args, validation),
        Command::View(args) => commands::view::run(args, validation),
        Command::Batch(args) => commands::batch::run(args, validation),
        Command::Turntable(args) => commands::turntable::run(args, validation),
        Command::Figures(args) => commands::figures::run(args, validation),
        Command::Export(args) => commands::export::run(args),
        Command::Environment(args) => commands::environment::run(args),
        Command::Presets => commands::presets::run(),
        Command::Properties(args) => commands::properties::run(args),
        Command::Completions(args) => commands::completions::run(args),
        Command::Man(args) => commands::man::run(args),
        Command::Info(_) => commands::info::run(validation),
        Command::Bench(args) => commands::bench::run(args, validation),
    }
}
