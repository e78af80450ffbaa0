//! `vkcrystal presets`: the built-in presets, a line each.

/// Runs the subcommand.
pub fn run() {
    for (name, _) in vkcrystal::core::presets::BUILTIN {
        let preset = vkcrystal::core::presets::builtin(name).expect("built in");
        println!("{name:<10} {}", preset.description);
    }
}
