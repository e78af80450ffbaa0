//! The default quality (edge distance from the vertices) against the reference quality (the
//! exact noise in every fragment): close enough that the fast path is the same crystal.

mod common;

use vkcrystal::headless::RenderOptions;
use vkcrystal::{CrystalParams, Quality};

/// The largest mean FLIP allowed between the two qualities (issue 4).
const MAX_MEAN_FLIP: f32 = 0.02;

#[test]
fn default_quality_matches_reference_within_flip_bound() {
    for preset in ["seed", "cells", "ice"] {
        let params: CrystalParams = vkcrystal::presets::builtin(preset).unwrap().params;
        let fast = RenderOptions {
            width: 640,
            height: 360,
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
