//! Memory stays flat: 10,000 frames through one headless renderer, resident memory sampled
//! after warm-up and at the end. (The bench and the viewer are measured the same way in the
//! README's Reliability section.)

mod common;

use vkcrystal::host::headless::{HeadlessRenderer, RenderOptions};

/// Resident memory of this process, in KiB.
fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .expect("VmRSS")
}

#[test]
fn ten_thousand_frames_in_flat_memory() {
    let frames: u32 = std::env::var("VKCRYSTAL_MEMORY_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let options = RenderOptions {
        width: 32,
        height: 32,
        ..Default::default()
    };
    let mut params = vkcrystal::CrystalParams::default();
    params.tessellation = 8;
    let samples = common::with_context(|ctx| {
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options).expect("renderer");
        let mut samples = Vec::new();
        for i in 0..frames {
            // Vary what changes from frame to frame in real use: the camera and a property.
            params.camera_yaw = (i % 360) as f32;
            params.displacement = 0.2 + 0.1 * ((i % 7) as f32 / 7.0);
            renderer.draw(&params, &options).expect("draw");
            if i % 500 == 499 {
                samples.push((i + 1, rss_kib()));
            }
        }
        samples
    });
    eprintln!("frames, VmRSS KiB: {samples:?}");
    // After warm-up (the first 1,000 frames) the resident set must stop growing: allow 2 MiB
    // of allocator noise over the remaining 9,000 frames.
    let warm = samples
        .iter()
        .find(|(f, _)| *f >= frames / 10)
        .map(|s| s.1)
        .unwrap();
    let end = samples.last().unwrap().1;
    assert!(
        end <= warm + 2048,
        "resident memory grew from {warm} KiB after warm-up to {end} KiB: {samples:?}"
    );
}
