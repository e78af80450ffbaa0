//! Helpers shared by the Vulkan tests: every context has validation on, and every test checks
//! that the messenger counted nothing, undestroyed objects at teardown included.
#![allow(dead_code)]

pub mod exact;
pub mod gem_reference;

use image::RgbaImage;
use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use vkcrystal::host::headless::{Context, HeadlessOptions, HeadlessRenderer};
use vkcrystal::CrystalParams;

/// A context with the validation layer on. Panics (fails the test) without a device: tests
/// never skip.
pub fn context() -> Context {
    match Context::new(true) {
        Ok(ctx) => ctx,
        Err(e) => panic!(
            "no usable Vulkan device with validation ({e}). Install libvulkan1, \
             mesa-vulkan-drivers and vulkan-validationlayers (see .ci/run)"
        ),
    }
}

/// Runs `f` with a fresh validated context, drops it, and fails on any validation message.
pub fn with_context<T>(f: impl FnOnce(&Context) -> T) -> T {
    let ctx = context();
    let messages = ctx.messages();
    let memory = ctx.device.gpu_memory();
    let device = std::sync::Arc::downgrade(&ctx.device);
    let instance = std::sync::Arc::downgrade(ctx.device.instance());
    let out = f(&ctx);
    drop(ctx);
    // Every object holds an Arc<Device>: a leaked one would keep the device (and the
    // validation layer's leak report at vkDestroyDevice) from ever happening.
    assert!(
        device.upgrade().is_none(),
        "Vulkan objects outlived the test: device not destroyed"
    );
    assert!(
        instance.upgrade().is_none(),
        "the instance was not destroyed"
    );
    let report = memory.report();
    assert!(
        report.left_at_teardown.is_empty() && report.live.is_empty(),
        "GPU memory of vkcrystal's outlived its objects: {report}"
    );
    assert_eq!(
        messages.total(),
        0,
        "the validation layer reported {} errors and {} warnings (printed above), and \
         teardown {} leaked allocations",
        messages.errors(),
        messages.warnings(),
        messages.leaks()
    );
    out
}

/// Renders several (params, options) pairs on one device, with one renderer for each run of
/// jobs of the same options.
pub fn render_all(jobs: &[(CrystalParams, HeadlessOptions)]) -> Vec<RgbaImage> {
    with_context(|ctx| {
        let mut current: Option<(String, HeadlessRenderer)> = None;
        jobs.iter()
            .map(|(p, o)| {
                let key = format!("{o:?}");
                if current
                    .as_ref()
                    .is_none_or(|(made_for, _)| *made_for != key)
                {
                    current = None;
                    let renderer = HeadlessRenderer::new(&ctx.device, o).expect("create renderer");
                    current = Some((key, renderer));
                }
                let (_, renderer) = current.as_mut().unwrap();
                renderer.render(p, o).expect("render")
            })
            .collect()
    })
}

/// Renders one image.
pub fn render(params: &CrystalParams, options: &HeadlessOptions) -> RgbaImage {
    render_all(&[(params.clone(), *options)]).remove(0)
}

/// Small options for tests.
pub fn small(size: u32) -> HeadlessOptions {
    HeadlessOptions {
        width: size,
        height: size,
        ..Default::default()
    }
}

fn rgb(image: &RgbaImage) -> Vec<u8> {
    image.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// FLIP between two images of one size: the error map and its mean.
pub fn flip(reference: &RgbaImage, test: &RgbaImage) -> (nv_flip::FlipImageFloat, f32) {
    assert_eq!(
        reference.dimensions(),
        test.dimensions(),
        "image sizes differ"
    );
    let (w, h) = reference.dimensions();
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    let map = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mean = nv_flip::FlipPool::from_image(&map).mean();
    (map, mean)
}

/// Runs the `vkcrystal` binary with `args` (no backtraces, no pipeline-cache file) and waits
/// for it.
pub fn vkcrystal(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vkcrystal"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .env("VKCRYSTAL_PIPELINE_CACHE", "off")
        .output()
        .expect("run vkcrystal")
}

/// Runs the `vkcrystal` binary with `args` (which include `--validation`), asserts that it
/// succeeded with zero validation messages, and returns its stderr.
pub fn vkcrystal_clean(args: &[&str]) -> String {
    let out = vkcrystal(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{args:?}: {stderr}");
    assert!(
        stderr.contains("validation: 0 errors, 0 warnings"),
        "{args:?}: {stderr}"
    );
    stderr
}

/// An empty scratch folder `target/tmp/GROUP/NAME` (emptied if it exists).
pub fn scratch_dir(group: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch folder");
    dir
}

/// Where failing tests leave their images.
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("images");
    std::fs::create_dir_all(&dir).expect("create test output folder");
    dir
}

/// Writes the actual image and a FLIP difference image for a failed comparison.
pub fn save_failure(name: &str, actual: &RgbaImage, map: &nv_flip::FlipImageFloat) -> PathBuf {
    let dir = output_dir();
    let actual_path = dir.join(format!("{name}-actual.png"));
    actual.save(&actual_path).expect("save actual");
    let diff = map.apply_color_lut(&nv_flip::magma_lut());
    image::RgbImage::from_raw(diff.width(), diff.height(), diff.to_vec())
        .expect("diff image")
        .save(dir.join(format!("{name}-flip.png")))
        .expect("save diff");
    actual_path
}

/// Pixels whose alpha is above `threshold` (the crystal on a transparent background).
pub fn coverage(image: &RgbaImage, threshold: u8) -> usize {
    image.pixels().filter(|p| p[3] > threshold).count()
}

/// An Xvfb server on a display it picks itself; killed on drop.
pub struct XServer {
    child: Child,
    /// The DISPLAY value.
    pub display: String,
}

impl XServer {
    /// Starts a server; panics (fails the test) without Xvfb.
    pub fn start() -> Self {
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x1024x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect(
                "Xvfb is needed for the viewer tests (apt-get install xvfb; .ci/run installs it)",
            );
        let mut out = child.stdout.take().unwrap();
        let mut number = String::new();
        let mut byte = [0u8; 1];
        while out.read(&mut byte).map(|n| n == 1).unwrap_or(false) && byte[0] != b'\n' {
            number.push(byte[0] as char);
        }
        assert!(!number.trim().is_empty(), "Xvfb did not report its display");
        Self {
            child,
            display: format!(":{}", number.trim()),
        }
    }
}

impl Drop for XServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The variable that marks a test process started by [`alone`].
const ALONE: &str = "VKCRYSTAL_TEST_ALONE";

/// Runs the ignored test `path` (`module::name`) in a process of its own, a second run of this
/// test binary with only that test, and fails if it fails: for a test that needs the whole
/// process (one that counts every Vulkan call of it, or reads its resident memory), which the
/// other tests of this binary share. Its output is passed on.
pub fn alone(path: &str) {
    let out = Command::new(std::env::current_exe().expect("this test binary"))
        .args([
            path,
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(ALONE, path)
        .output()
        .expect("run this test binary again");
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprint!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.status.success() && stdout.contains("1 passed"),
        "{path}, in a process of its own, failed: {stdout}"
    );
}

/// Panics unless this process was started by [`alone`] for `path`: an ignored test that needs
/// the process to itself refuses to run beside the others (`--ignored` on the whole binary).
pub fn assert_alone(path: &str) {
    assert_eq!(
        std::env::var(ALONE).as_deref(),
        Ok(path),
        "{path} needs a process of its own: it runs through common::alone"
    );
}

/// `each_preset!(check, LIST: a, b, ...)`, inside a module of a test file: one test a preset,
/// named after it, that calls the file's `check("a")`; and a test that `LIST` (a constant of
/// the file) names the same presets in the same order. Separate tests spread over the cores.
macro_rules! each_preset {
    ($check:ident, $list:ident: $($preset:ident),*) => {
        $(
            #[test]
            fn $preset() {
                super::$check(stringify!($preset));
            }
        )*
        #[test]
        fn every_preset_has_its_test() {
            assert_eq!(super::$list, [$(stringify!($preset)),*]);
        }
    };
}
