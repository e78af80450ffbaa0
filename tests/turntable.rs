//! `vkcrystal turntable`: N frames through 360° that loop seamlessly (the last frame leads back
//! to the first like any other step), each frame the still render at its yaw, as GIF, APNG or
//! numbered PNGs or animated WebP; the light fixed or following the camera; progress lines off a terminal.

use crate::common;

use common::vkcrystal;

use image::AnimationDecoder;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("turntable", name)
}

fn turntable(out: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "--validation",
        "turntable",
        "--width",
        "64",
        "--height",
        "64",
        "--frames",
        "12",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    common::vkcrystal_clean(&args)
}

fn apng_frames(path: &Path) -> Vec<image::RgbaImage> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let decoder = image::codecs::png::PngDecoder::new(file).unwrap();
    decoder
        .apng()
        .unwrap()
        .into_frames()
        .map(|f| f.unwrap().into_buffer())
        .collect()
}

/// Every frame an animation decoder yields.
fn all_frames<'a>(decoder: impl AnimationDecoder<'a>) -> Vec<image::Frame> {
    decoder
        .into_frames()
        .collect::<Result<_, _>>()
        .expect("decode the frames")
}

fn reader(path: &Path) -> std::io::BufReader<std::fs::File> {
    std::io::BufReader::new(std::fs::File::open(path).unwrap())
}

/// Mean absolute difference of two images' colour, 0 to 255.
fn difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let sum: u64 = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c]) as u64).sum::<u64>())
        .sum();
    sum as f64 / (a.width() * a.height() * 3) as f64
}

fn brightness(a: &image::RgbaImage) -> f64 {
    a.pixels()
        .map(|p| p[0] as f64 + p[1] as f64 + p[2] as f64)
        .sum::<f64>()
        / (a.width() * a.height() * 3) as f64
}

#[test]
fn an_apng_turntable_is_the_still_renders_and_loops() {
    let dir = scratch("apng");
    let out = dir.join("turn.png");
    let stderr = turntable(&out, &[]);
    // Off a terminal, progress comes as plain lines.
    assert!(
        stderr.contains("vkcrystal turntable: 12/12 frames"),
        "{stderr}"
    );
    let frames = apng_frames(&out);
    assert_eq!(frames.len(), 12);
    // Frame 3 of 12 is the still render at a yaw of 90°, byte for byte.
    let still = dir.join("still.png");
    let run = vkcrystal(&[
        "render",
        "--width",
        "64",
        "--height",
        "64",
        "--set",
        "camera_yaw=90",
        "-o",
        still.to_str().unwrap(),
    ]);
    assert!(run.status.success());
    let still = image::open(&still).unwrap().to_rgba8();
    let d: Vec<String> = frames
        .iter()
        .map(|f| format!("{:.3}", difference(&still, f)))
        .collect();
    assert!(still == frames[3], "differences to the still at 90°: {d:?}");
    // Seamless: last -> first is a step like the others.
    let steps: Vec<f64> = (0..12)
        .map(|i| difference(&frames[i], &frames[(i + 1) % 12]))
        .collect();
    let mean = steps[..11].iter().sum::<f64>() / 11.0;
    assert!(
        steps[11] < 1.5 * mean && steps[11] > 0.5 * mean,
        "the loop jumps: last->first {:.2} against a mean step of {mean:.2}",
        steps[11]
    );
    // And no frame repeats (frame 12 would be frame 0 again, so it is not written).
    assert!(steps.iter().all(|&s| s > 0.1 * mean), "{steps:?}");
}

#[test]
fn a_gif_turntable_and_numbered_frames() {
    let dir = scratch("gif");
    let gif = dir.join("turn.gif");
    turntable(&gif, &["--fps", "25"]);
    let frames = all_frames(image::codecs::gif::GifDecoder::new(reader(&gif)).unwrap());
    assert_eq!(frames.len(), 12);
    let (num, den) = frames[0].delay().numer_denom_ms();
    assert_eq!(num / den, 40, "25 frames a second");
    let folder = dir.join("frames");
    turntable(&PathBuf::from(format!("{}/", folder.display())), &[]);
    let mut names: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 12);
    assert_eq!(names[0], "frame-0000.png");
    assert_eq!(names[11], "frame-0011.png");
    // The GIF is the same turn, in 256 colours a frame.
    let first = image::open(folder.join("frame-0000.png"))
        .unwrap()
        .to_rgba8();
    let gif_first = frames[0].buffer().clone();
    assert!(difference(&first, &gif_first) < 6.0);
}

#[test]
fn an_animated_webp_turntable_is_the_apng_frame_for_frame() {
    let dir = scratch("webp");
    let webp = dir.join("turn.webp");
    let apng = dir.join("turn.png");
    turntable(&webp, &["--fps", "20"]);
    turntable(&apng, &[]);
    let frames = all_frames(image::codecs::webp::WebPDecoder::new(reader(&webp)).unwrap());
    assert_eq!(frames.len(), 12);
    for f in &frames {
        let (num, den) = f.delay().numer_denom_ms();
        assert_eq!(num / den, 50, "20 frames a second");
    }
    // Lossless: every frame is the APNG's, byte for byte.
    for (i, (w, a)) in frames.iter().zip(apng_frames(&apng)).enumerate() {
        assert!(
            *w.buffer() == a,
            "frame {i} differs from the APNG's by {:.3}",
            difference(w.buffer(), &a)
        );
    }
    // Written atomically: no temporary file is left beside it.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn the_light_stays_with_the_crystal_or_follows_the_camera() {
    let dir = scratch("light");
    let fixed = dir.join("fixed.png");
    let follows = dir.join("follows.png");
    turntable(&fixed, &["--pitch", "10"]);
    turntable(&follows, &["--pitch", "10", "--light-follows-camera"]);
    let spread = |frames: &[image::RgbaImage]| {
        let b: Vec<f64> = frames.iter().map(brightness).collect();
        b.iter().cloned().fold(f64::MIN, f64::max) - b.iter().cloned().fold(f64::MAX, f64::min)
    };
    let (fixed, follows) = (apng_frames(&fixed), apng_frames(&follows));
    // With a fixed light, the far side turns into view unlit; a following light keeps the lit
    // side towards the camera.
    assert!(
        spread(&fixed) > 3.0 * spread(&follows),
        "brightness spread: fixed light {:.2}, following light {:.2}",
        spread(&fixed),
        spread(&follows)
    );
    assert!(fixed[0] == follows[0], "frame 0 is the same either way");
}

#[test]
fn bad_turntables_are_refused_before_rendering() {
    for (args, needle) in [
        (vec!["-o", "t.jpg"], ".webp"),
        (vec!["-o", "t.bmp"], ".gif"),
        (vec!["-o", "t.gif", "--frames", "0"], "--frames"),
        (vec!["-o", "t.gif", "--pitch", "95"], "pitch"),
        // A folder that cannot be made under a file.
        (vec!["-o", "/dev/null/sub/t.gif"], "cannot make the folder"),
    ] {
        let mut full = vec!["--validation", "turntable"];
        full.extend_from_slice(&args);
        let out = vkcrystal(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("validation:"), "{args:?}: {stderr}");
    }
}
