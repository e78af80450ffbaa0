//! Golden images of every built-in preset, compared with FLIP: the report's model at 256x256,
//! the gems at 128x128 (a gem frame costs a hundred times the report's on lavapipe; its
//! model is held to the CPU reference by tests/gem.rs, this guards its look).
//!
//! Regenerate the references with `VKCRYSTAL_BLESS=1 cargo test --test suite golden::`, then look at
//! every image in tests/golden/ before committing them.

use crate::common;

use std::path::PathBuf;
use vkcrystal::core::presets::{builtin, BUILTIN};

/// Mean FLIP error allowed between a render and its reference.
const MAX_MEAN_FLIP: f32 = 0.01;

#[test]
fn every_preset_matches_its_golden_image() {
    let jobs: Vec<_> = BUILTIN
        .iter()
        .map(|(name, _)| {
            let params = builtin(name).unwrap().params;
            let size = match params.optics {
                vkcrystal::core::params::Optics::Gem => 128,
                _ => 256,
            };
            (params, common::small(size))
        })
        .collect();
    let images = common::render_all(&jobs);
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let bless = std::env::var_os("VKCRYSTAL_BLESS").is_some();
    let mut failures = Vec::new();
    for ((name, _), image) in BUILTIN.iter().zip(&images) {
        let path = golden.join(format!("{name}.png"));
        if bless {
            image.save(&path).expect("write golden image");
            continue;
        }
        let reference = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (run with VKCRYSTAL_BLESS=1)", path.display()))
            .to_rgba8();
        let (map, mean) = common::flip(&reference, image);
        if mean > MAX_MEAN_FLIP {
            let actual = common::save_failure(&format!("golden-{name}"), image, &map);
            failures.push(format!(
                "{name}: mean FLIP {mean:.4} > {MAX_MEAN_FLIP} (actual and difference next to {})",
                actual.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
