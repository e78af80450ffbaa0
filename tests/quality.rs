//! The default quality (adaptive tessellation, the edge distance from the vertices' candidate
//! planes) against the reference quality (the original's approach: uniform tessellation at the
//! highest level and the exact noise in every fragment), at issue 4's 1280x720: close enough
//! that the fast path is the same crystal. The bound covers both the fragment stage's
//! shortcut and the geometry the adaptive tessellation leaves out.

mod common;

use vkcrystal::host::headless::RenderOptions;
use vkcrystal::{CrystalParams, Quality};

/// The largest mean FLIP allowed between the two qualities (issue 4).
const MAX_MEAN_FLIP: f32 = 0.02;

#[test]
fn default_quality_matches_reference_within_flip_bound() {
    for preset in ["seed", "amethyst", "emerald", "ice", "cells", "backlit"] {
        let params: CrystalParams = vkcrystal::core::presets::builtin(preset).unwrap().params;
        let fast = RenderOptions {
            width: 1280,
            height: 720,
            ..Default::default()
        };
        let reference = RenderOptions {
            quality: Quality::Reference,
            ..fast
        };
        let images = common::render_all(&[(params.clone(), fast)]);
        let refs = common::render_all(&[(params, reference)]);
        let (map, mean) = common::flip(&refs[0], &images[0]);
        eprintln!("{preset}: mean FLIP default vs reference {mean:.4}");
        if mean > MAX_MEAN_FLIP {
            common::save_failure(&format!("quality-{preset}"), &images[0], &map);
        }
        assert!(
            mean <= MAX_MEAN_FLIP,
            "{preset}: mean FLIP {mean:.4} > {MAX_MEAN_FLIP}"
        );
    }
}
