//! `vkcrystal completions`: a shell's completion script, from clap's definitions.

use crate::cli::{Cli, CompletionsArgs};
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: CompletionsArgs) -> Result<(), Error> {
    let mut command = <Cli as clap::CommandFactory>::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "vkcrystal", &mut script);
    crate::stdout::write(&script)
}
