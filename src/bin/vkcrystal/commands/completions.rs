//! `vkcrystal completions`: a shell's completion script, from clap's definitions.

use crate::cli::{Cli, CompletionsArgs};

/// Runs the subcommand.
pub fn run(args: CompletionsArgs) {
    let mut command = <Cli as clap::CommandFactory>::command();
    clap_complete::generate(
        args.shell,
        &mut command,
        "vkcrystal",
        &mut std::io::stdout(),
    );
}
