//! Memory stays flat: 10,000 frames through one headless renderer, resident memory sampled
//! after warm-up and at the end. (The bench and the viewer are measured the same way in the
//! guide's chapter docs/reliability.md.)

use crate::common;

use vkcrystal::host::headless::{HeadlessOptions, HeadlessRenderer};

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

/// The process's resident memory measures the renderer only with no other test beside it: the
/// frames run in a process of their own.
#[test]
fn ten_thousand_frames_in_flat_memory() {
    common::alone("memory::ten_thousand_frames");
}

#[test]
#[ignore = "needs a process of its own: ten_thousand_frames_in_flat_memory runs it"]
fn ten_thousand_frames() {
    common::assert_alone("memory::ten_thousand_frames");
    let frames: u32 = std::env::var("VKCRYSTAL_MEMORY_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let options = HeadlessOptions {
        width: 32,
        height: 32,
        ..Default::default()
    };
    // A low tessellation: what is measured is the renderer's memory from frame to frame,
    // the same allocations and calls at any level, for a quarter of the shading time.
    let mut params = vkcrystal::CrystalParams {
        tessellation: 2,
        ..Default::default()
    };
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

/// Resident memory of process `pid`, in KiB (None once it has exited).
fn rss_of(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
}

#[test]
fn the_viewer_runs_two_thousand_frames_in_flat_memory() {
    let x = common::XServer::start();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_vkcrystal"))
        .args(["view", "--size", "64x64", "--present", "immediate"])
        // A light crystal (the panel, the swapchain and the renderer's memory are what is
        // measured): 2,000 frames in seconds instead of a minute.
        .args(["--set", "tessellation=2", "--exit-after-frames", "2000"])
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start the viewer");
    let start = std::time::Instant::now();
    let mut samples = Vec::new();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if let Some(kib) = rss_of(child.id()) {
            samples.push((start.elapsed().as_secs_f32(), kib));
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(240),
            "the viewer did not finish 2,000 frames in 4 minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert!(status.success(), "{stderr}");
    assert!(stderr.contains("2000 frames"), "{stderr}");
    // The resident set must stop growing after warm-up (the first fifth: pipelines, the
    // panel's font atlas): the median over 20-40 % of the run against the median over
    // 70-90 % (the 2,000th frame and teardown come after), within 2 MiB. Medians, so that a
    // passing spike (a buffer freed again) does not count as growth.
    let total = samples.last().unwrap().0;
    let median = |from: f32, to: f32| {
        let mut v: Vec<u64> = samples
            .iter()
            .filter(|(t, _)| *t >= total * from && *t <= total * to)
            .map(|s| s.1)
            .collect();
        v.sort_unstable();
        v[v.len() / 2]
    };
    let warm = median(0.2, 0.4);
    let late = median(0.7, 0.9);
    let coarse: Vec<_> = samples.iter().step_by(20).collect();
    eprintln!("viewer: seconds, VmRSS KiB: {coarse:?}");
    assert!(
        late <= warm + 2048,
        "the viewer's resident memory grew from {warm} KiB to {late} KiB: {coarse:?}"
    );
}

/// A renderer made and dropped 40 times on one device: while one lives, vkcrystal's GPU memory
/// is what the first held, allocation for allocation; once it is gone, nothing of it is left.
#[test]
fn a_renderer_recreated_forty_times_holds_the_same_gpu_memory() {
    let options = HeadlessOptions {
        width: 32,
        height: 32,
        ..Default::default()
    };
    let params = vkcrystal::CrystalParams {
        tessellation: 8,
        ..Default::default()
    };
    common::with_context(|ctx| {
        let memory = ctx.device.gpu_memory();
        let idle = memory.report();
        assert!(idle.live.is_empty(), "before any renderer: {idle}");
        let mut first = None;
        for i in 0..40 {
            let mut renderer = HeadlessRenderer::new(&ctx.device, &options).expect("renderer");
            renderer.draw(&params, &options).expect("draw");
            let alive = memory.report();
            assert!(!alive.live.is_empty(), "a renderer holds GPU memory");
            let first = first.get_or_insert_with(|| alive.live.clone());
            assert_eq!(&alive.live, first, "renderer {i}: {alive}");
            drop(renderer);
            let gone = memory.report();
            assert!(gone.live.is_empty(), "after renderer {i}: {gone}");
        }
        let end = memory.report();
        eprintln!("after 40 renderers: {end}");
        assert_eq!(end.allocations_made, 40 * first.unwrap().len() as u64);
    });
}
