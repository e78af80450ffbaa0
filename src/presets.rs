//! The built-in presets (`presets/*.toml`, embedded at build time) and preset lookup.

use crate::color::Srgb8;
use crate::params::ColorMode;
use crate::params::{load_preset_file, parse_preset, CrystalParams, ParamError, Preset};
use std::path::Path;

/// The built-in presets: name and TOML text. `seed` comes first and is the default.
pub const BUILTIN: &[(&str, &str)] = &[
    ("seed", include_str!("../presets/seed.toml")),
    ("amethyst", include_str!("../presets/amethyst.toml")),
    ("emerald", include_str!("../presets/emerald.toml")),
    ("ice", include_str!("../presets/ice.toml")),
    ("cells", include_str!("../presets/cells.toml")),
    ("backlit", include_str!("../presets/backlit.toml")),
];

/// Values underneath the seed preset. `seed.toml` sets every property (a test checks it), so
/// none of these reach a render; they only make parsing total.
fn fallback() -> CrystalParams {
    let grey = Srgb8::new(128, 128, 128);
    CrystalParams {
        cell_density: 1.0,
        displacement: 0.0,
        main_color: grey,
        base_color: grey,
        color_blend: 0.0,
        color_mode: ColorMode::Blend,
        specular_color: grey,
        specular_power: 1.0,
        translucency: 0.0,
        transparency: 0.0,
        tessellation: 1,
        seed: 0,
        light_direction: [0.0, 0.0, 1.0],
        light_color: grey,
        ambient_color: grey,
        camera_distance: 4.0,
        camera_yaw: 0.0,
        camera_pitch: 0.0,
        fov: 40.0,
        background_top: grey,
        background_bottom: grey,
    }
}

/// Parses the `seed` preset over the fallback values.
pub(crate) fn seed_over(base: &CrystalParams) -> Preset {
    parse_preset(BUILTIN[0].1, "preset seed", base).expect("the built-in seed preset is valid")
}

/// A built-in preset by name, applied over the `seed` preset's values.
pub fn builtin(name: &str) -> Option<Preset> {
    let seed = seed_over(&fallback());
    if name == "seed" {
        return Some(seed);
    }
    let (_, text) = BUILTIN.iter().find(|(n, _)| *n == name)?;
    Some(
        parse_preset(text, &format!("preset {name}"), &seed.params)
            .expect("built-in presets are valid (tested)"),
    )
}

/// A built-in preset by name or a preset file by path (anything with a `/`, a `.toml` ending,
/// or an existing file), applied over the `seed` preset's values.
pub fn resolve(name_or_path: &str) -> Result<Preset, ParamError> {
    if let Some(p) = builtin(name_or_path) {
        return Ok(p);
    }
    let path = Path::new(name_or_path);
    if name_or_path.contains('/') || name_or_path.ends_with(".toml") || path.is_file() {
        return load_preset_file(path, &CrystalParams::default());
    }
    Err(ParamError {
        origin: format!("--preset {name_or_path}"),
        message: format!(
            "no built-in preset '{name_or_path}' (built in: {}) and no such file",
            BUILTIN
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}
