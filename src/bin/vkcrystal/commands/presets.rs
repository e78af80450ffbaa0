//! `vkcrystal presets`: the built-in presets, a line each.

use crate::stdout::say;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run() -> Result<(), Error> {
    for (name, _) in vkcrystal::core::presets::BUILTIN {
        let preset = vkcrystal::core::presets::builtin(name).expect("built in");
        say!("{name:<10} {}", preset.description)?;
    }
    Ok(())
}
