//! Output files: every format by its extension decodes to the render, bad output paths are
//! refused before any GPU work (exit 2) without touching an existing file, and nothing is
//! left behind but the finished file.

use crate::common;

use common::vkcrystal;

use image::GenericImageView;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("output", name)
}

/// Renders a 96x96 crystal with validation into `path` with `extra` arguments; asserts
/// success and zero validation messages.
fn render_ok(path: &Path, extra: &[&str]) {
    let mut args = vec![
        "--validation",
        "render",
        "--width",
        "96",
        "--height",
        "96",
        "-o",
        path.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    common::vkcrystal_clean(&args);
}

/// The folder's entries other than `keep` (temporary files left behind, say).
fn others(dir: &Path, keep: &[&str]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect()
}

#[test]
fn every_format_decodes_to_the_render() {
    let dir = scratch("formats");
    let png = dir.join("crystal.png");
    render_ok(&png, &[]);
    let reference = image::open(&png).unwrap().to_rgba8();
    let names = [
        ("crystal.jpg", vec![]),
        ("crystal.jpeg", vec!["--jpeg-quality", "100"]),
        ("crystal.webp", vec![]),
        ("crystal.tif", vec![]),
        ("crystal16.png", vec!["--bit-depth", "16"]),
        ("crystal16.tiff", vec!["--bit-depth", "16"]),
        ("crystal.exr", vec![]),
    ];
    for (name, extra) in &names {
        let path = dir.join(name);
        render_ok(&path, extra);
        let decoded = image::open(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(decoded.dimensions(), (96, 96), "{name}");
        let color = decoded.color();
        let expected = match *name {
            "crystal.jpg" | "crystal.jpeg" => image::ColorType::Rgb8,
            "crystal.webp" | "crystal.tif" => image::ColorType::Rgba8,
            "crystal16.png" | "crystal16.tiff" => image::ColorType::Rgba16,
            _ => image::ColorType::Rgba32F,
        };
        assert_eq!(color, expected, "{name}");
        // Compare in 8-bit sRGB: lossless formats agree to rounding, JPEG to its loss.
        let as_srgb = match &decoded {
            image::DynamicImage::ImageRgba32F(linear) => srgb8(linear),
            other => other.to_rgba8(),
        };
        match *name {
            "crystal.jpg" | "crystal.jpeg" | "crystal.webp" | "crystal.tif" => {
                let worst = max_difference(&reference, &as_srgb);
                let bound = match *name {
                    "crystal.jpg" => 60,
                    "crystal.jpeg" => 24,
                    _ => 0,
                };
                assert!(
                    worst <= bound,
                    "{name}: differs from the PNG by {worst} > {bound}"
                );
            }
            // Rendered in half floats: the same to rounding, except that colour above 1.0 is
            // blended and resolved before it is clipped (an 8-bit target clips each sample
            // first), so highlights' edges come out brighter, never darker.
            _ => {
                let (darker, brighter) = brighter_only(&reference, &as_srgb);
                assert!(darker <= 3, "{name}: darker than the PNG by {darker}");
                assert!(
                    brighter * 100 <= 96 * 96 * 5,
                    "{name}: {brighter} pixels brighter than the PNG by more than rounding"
                );
            }
        }
    }
    let mut keep: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
    keep.push("crystal.png");
    assert_eq!(
        others(&dir, &keep),
        Vec::<String>::new(),
        "files left behind"
    );
}

#[test]
fn openexr_keeps_highlights_above_one() {
    let dir = scratch("exr");
    let path = dir.join("bright.exr");
    // Diffuse and a broad specular highlight add up past 1.0, which 8-bit files clip.
    render_ok(&path, &["--set", "specular_power=4"]);
    let linear = image::open(&path).unwrap().to_rgba32f();
    let max = linear
        .pixels()
        .flat_map(|p| [p[0], p[1], p[2]])
        .fold(0.0f32, f32::max);
    assert!(max > 1.0, "the brightest channel is {max}, clamped at 1?");
    assert!(linear.pixels().all(|p| p[3] <= 1.0 && p[3] >= 0.0));
}

#[test]
fn transparent_background_in_sixteen_bits() {
    let dir = scratch("alpha16");
    let p8 = dir.join("a.png");
    let p16 = dir.join("b.png");
    render_ok(&p8, &["--transparent-background"]);
    render_ok(&p16, &["--transparent-background", "--bit-depth", "16"]);
    let a = image::open(&p8).unwrap().to_rgba8();
    let b = image::open(&p16).unwrap().to_rgba8();
    let background = b.pixels().filter(|p| p[3] == 0).count();
    assert!(
        background > 96 * 96 / 4,
        "the background is not transparent"
    );
    // Alpha agrees to rounding; the colours as in every_format_decodes_to_the_render.
    let alpha = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| p[3].abs_diff(q[3]))
        .max()
        .unwrap();
    assert!(alpha <= 2, "8- and 16-bit alpha differ by {alpha}");
    let (darker, brighter) = brighter_only(&a, &b);
    assert!(darker <= 4, "the 16-bit render is darker by {darker}");
    assert!(brighter * 100 <= 96 * 96 * 5, "{brighter} pixels brighter");
}

/// Output problems are input errors: exit 2, a message naming the culprit, before any GPU
/// work (no validation line: no instance was made), and an existing file untouched.
#[test]
fn bad_outputs_are_refused_before_rendering() {
    let dir = scratch("bad");
    let existing = dir.join("existing.jpx");
    std::fs::write(&existing, b"keep me").unwrap();
    // A folder that cannot be made: a file (a device) stands where it would go.
    let missing = std::path::Path::new("/dev/null/sub/x.png");
    let existing_jpg = dir.join("existing.jpg");
    std::fs::write(&existing_jpg, b"keep me too").unwrap();
    let folder = dir.join("folder.png");
    std::fs::create_dir(&folder).unwrap();
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["-o", existing.to_str().unwrap()],
            &["existing.jpx", "'.jpx'", ".png", ".exr", ".webp"],
        ),
        (vec!["-o", "noextension"], &["noextension", "extension"]),
        (
            vec!["-o", missing.to_str().unwrap()],
            &["/dev/null/sub", "cannot make the folder"],
        ),
        (vec!["-o", "/dev/full"], &["/dev/full"]),
        (
            vec!["-o", folder.to_str().unwrap()],
            &["folder.png", "is a folder"],
        ),
        (
            vec![
                "-o",
                existing_jpg.to_str().unwrap(),
                "--transparent-background",
            ],
            &["JPEG", "alpha"],
        ),
        (
            vec!["-o", existing_jpg.to_str().unwrap(), "--bit-depth", "16"],
            &["--bit-depth 16", "JPEG"],
        ),
        (vec!["-o", "x.exr", "--bit-depth", "8"], &["OpenEXR"]),
        (
            vec!["-o", "x.png", "--bit-depth", "12"],
            &["--bit-depth 12"],
        ),
        (
            vec!["-o", "x.png", "--jpeg-quality", "50"],
            &["--jpeg-quality"],
        ),
        (
            vec!["-o", existing_jpg.to_str().unwrap(), "--jpeg-quality", "0"],
            &["jpeg-quality"],
        ),
    ];
    for (args, needles) in cases {
        let mut full = vec!["--validation", "render", "--width", "32", "--height", "32"];
        full.extend_from_slice(&args);
        let out = vkcrystal(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("validation:"),
            "{args:?}: Vulkan was started before the output was checked: {stderr}"
        );
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: no '{n}' in: {stderr}");
        }
    }
    assert_eq!(std::fs::read(&existing).unwrap(), b"keep me");
    assert_eq!(std::fs::read(&existing_jpg).unwrap(), b"keep me too");
    assert!(!Path::new("x.png").exists() && !Path::new("x.exr").exists());
    let mut left = others(&dir, &["existing.jpx", "existing.jpg", "folder.png"]);
    left.sort();
    assert_eq!(left, Vec::<String>::new(), "files left behind");
}

#[cfg(unix)]
#[test]
fn an_unwritable_folder_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("readonly");
    let locked = dir.join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    let target = locked.join("x.png");
    let out = vkcrystal(&["render", "-o", target.to_str().unwrap()]);
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // root writes anywhere: then the render must simply succeed.
    if out.status.success() {
        assert!(target.exists(), "{stderr}");
        assert!(is_root(), "a read-only folder took a file: {stderr}");
    } else {
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("cannot write in the folder"), "{stderr}");
        assert!(stderr.contains("locked"), "{stderr}");
    }
}

/// Whether this process runs as root (which ignores folder permissions).
fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .map(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .map(|l| l.split_whitespace().nth(1) == Some("0"))
                .unwrap_or(false)
        })
        .unwrap_or(false)
}

/// An existing file is replaced whole: the new one is complete, keeps the old one's mode, and
/// the folder holds nothing else.
#[cfg(unix)]
#[test]
fn an_existing_file_is_replaced_whole() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("replace");
    let path = dir.join("crystal.png");
    std::fs::write(&path, b"old").unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
    render_ok(&path, &[]);
    assert!(image::open(&path).is_ok());
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
    assert_eq!(others(&dir, &["crystal.png"]), Vec::<String>::new());
}

fn srgb8(linear: &image::Rgba32FImage) -> image::RgbaImage {
    let encode = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        let s = if v <= 0.003_130_8 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    image::RgbaImage::from_fn(linear.width(), linear.height(), |x, y| {
        let [r, g, b, a] = linear.get_pixel(x, y).0;
        let k = if a > 0.0 { 1.0 / a } else { 0.0 };
        image::Rgba([
            encode(r * k),
            encode(g * k),
            encode(b * k),
            (a.clamp(0.0, 1.0) * 255.0).round() as u8,
        ])
    })
}

/// How much darker `b` gets than `a` at worst (where alpha is over half), and how many such
/// pixels are brighter by more than 3.
fn brighter_only(a: &image::RgbaImage, b: &image::RgbaImage) -> (u8, usize) {
    let mut darker = 0;
    let mut brighter = 0;
    for (p, q) in a.pixels().zip(b.pixels()).filter(|(p, _)| p[3] > 128) {
        for c in 0..3 {
            darker = darker.max(p[c].saturating_sub(q[c]));
        }
        if (0..3).any(|c| q[c] > p[c].saturating_add(3)) {
            brighter += 1;
        }
    }
    (darker, brighter)
}

fn max_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> u8 {
    a.pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |c| p[c].abs_diff(q[c])))
        .max()
        .unwrap()
}
