//! Validation beyond the core checks: every preset with both geometries, rendered with the
//! best-practices checks and with GPU-assisted validation, gives zero messages. The only
//! messages not counted are `vkcrystal::vk::EXPECTED_MESSAGES` (one list, each entry with
//! its reason).

use vkcrystal::core::options::Geometry;
use vkcrystal::host::headless::{Context, HeadlessOptions, HeadlessRenderer};
use vkcrystal::vk::{vk, InstanceOptions};

/// Every report-model preset and one gem preset (the gem pipelines take lavapipe seconds each
/// to compile; tests/gem.rs renders every gem preset with validation on).
fn presets() -> Vec<&'static str> {
    vkcrystal::core::presets::BUILTIN
        .iter()
        .map(|(name, _)| *name)
        .filter(|name| {
            let preset = vkcrystal::core::presets::builtin(name).expect("built in");
            preset.params.optics == vkcrystal::core::params::Optics::Report || *name == "glass"
        })
        .collect()
}

fn render_every_preset(feature: vk::ValidationFeatureEnableEXT) {
    let (ctx, _) = Context::with_options(
        InstanceOptions {
            validation: true,
            print_messages: true,
            extra_extensions: Vec::new(),
            extra_validation: vec![feature],
        },
        None,
    )
    .unwrap_or_else(|e| panic!("no validated Vulkan device ({e}); see .ci/run"));
    let messages = ctx.messages();
    let device = std::sync::Arc::downgrade(&ctx.device);
    let mut rendered = 0;
    for geometry in [Geometry::Tessellated, Geometry::Mesh] {
        let options = HeadlessOptions {
            width: 64,
            height: 64,
            geometry,
            ..Default::default()
        };
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).expect("renderer");
        for name in presets() {
            let preset = vkcrystal::core::presets::builtin(name).expect("built in");
            let image = renderer.render(&preset.params, &options).expect("render");
            assert!(image.pixels().any(|p| p[3] == 255), "{name}: empty image");
            rendered += 1;
        }
    }
    drop(ctx);
    assert!(device.upgrade().is_none(), "objects outlived the context");
    assert_eq!(rendered, 2 * presets().len());
    assert_eq!(
        messages.total(),
        0,
        "{feature:?}: {} errors and {} warnings (printed above)",
        messages.errors(),
        messages.warnings()
    );
}

#[test]
fn best_practices_are_clean_for_every_preset_and_geometry() {
    render_every_preset(vk::ValidationFeatureEnableEXT::BEST_PRACTICES);
}

#[test]
fn gpu_assisted_validation_is_clean_for_every_preset_and_geometry() {
    render_every_preset(vk::ValidationFeatureEnableEXT::GPU_ASSISTED);
}

#[test]
fn the_expected_messages_are_few_and_explained() {
    let list = vkcrystal::vk::EXPECTED_MESSAGES;
    assert_eq!(
        list.len(),
        1,
        "a new exception needs its reason and a review"
    );
    for (id, why) in list {
        assert!(id.contains("specialuse-extension-debugging"), "{id}");
        assert!(!why.is_empty());
    }
}
