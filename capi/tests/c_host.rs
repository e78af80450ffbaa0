//! The C library from C: `examples/host.c` compiled as C11 with `-Wall -Wextra -Werror
//! -pedantic` against `libvkcrystal_capi.a`, the header also as C++17, then run on the device
//! (validation on: any message fails the call); its image must be the Rust crate's headless
//! render of the same properties.

use std::path::{Path, PathBuf};
use std::process::Command;

const CRATE: &str = env!("CARGO_MANIFEST_DIR");

/// target/debug (or release): where cargo put this test and the C libraries.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// What a program linking a Rust static library needs from the system (as `rustc --print
/// native-static-libs` lists them on Linux).
const SYSTEM_LIBS: [&str; 6] = ["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl"];

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed:\n{stderr}");
    stderr
}

/// Compiles `examples/{name}.c` as C11 (-Wall -Wextra -Werror -pedantic) against the static
/// library and `libs`, into `dir`.
fn compile_host(dir: &Path, name: &str, libs: &[&str]) -> PathBuf {
    // Built with this test (as the rlib it needs, in the same rustc run), kept in deps/.
    let lib = profile_dir().join("deps/libvkcrystal_capi.a");
    assert!(lib.is_file(), "{} was not built", lib.display());
    let host = dir.join(name);
    let include = format!("-I{CRATE}/include");
    run(Command::new("cc")
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            &include,
        ])
        .arg(Path::new(CRATE).join(format!("examples/{name}.c")))
        .arg(&lib)
        .args(libs)
        .args(SYSTEM_LIBS)
        .arg("-o")
        .arg(&host));
    host
}

/// Reads what a host wrote: (width, height) then RGBA8 rows.
fn read_rgba(path: &Path) -> image::RgbaImage {
    let bytes = std::fs::read(path).unwrap();
    let (w, h) = (
        u32::from_le_bytes(bytes[0..4].try_into().unwrap()),
        u32::from_le_bytes(bytes[4..8].try_into().unwrap()),
    );
    image::RgbaImage::from_raw(w, h, bytes[8..].to_vec()).unwrap()
}

/// Mean FLIP (LDR) of `test` against `reference`.
fn mean_flip(reference: &image::RgbaImage, test: &image::RgbaImage) -> f32 {
    let rgb = |i: &image::RgbaImage| image::DynamicImage::ImageRgba8(i.clone()).to_rgb8();
    let (w, h) = reference.dimensions();
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, rgb(reference).as_raw());
    let test = nv_flip::FlipImageRgb8::with_data(w, h, rgb(test).as_raw());
    let map = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    nv_flip::FlipPool::from_image(&map).mean()
}

/// The embedding from C (`examples/embed_host.c`, C11 -Werror -pedantic, linked with the
/// static library and the Vulkan loader): its own instance with validation and
/// synchronization validation, device, images and clear colour; a crystal drawn with dynamic
/// rendering and the orbit camera, and one in its own VkRenderPass through the host's view and
/// projection matrices. Each is the headless render of its properties
/// (mean FLIP at most 0.001), the host's strip keeps its colour, and no validation message
/// came (leaks at vkDestroyDevice included).
#[test]
fn a_c_vulkan_host_draws_two_crystals_into_its_frame() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-embed");
    std::fs::create_dir_all(&dir).unwrap();
    let host = compile_host(&dir, "embed_host", &["-lvulkan"]);
    // Large enough that emerald's facets are not all smaller than a pixel: the host's
    // matrices give the same camera as the orbit camera only to float rounding, which flips a
    // few sub-pixel decisions (mean FLIP of the matrix half measured 0.0013 at 96², 0.0007 at
    // 128², 0.0004 at 160²).
    let size = 160;
    let out = dir.join("frame.rgba");
    let _ = std::fs::remove_file(&out);
    // The middle crystal through the host's camera: the orbit camera's own view and
    // projection as column-major matrices (the model the identity), so that it is the
    // headless render too.
    let emerald = vkcrystal::core::presets::builtin("emerald").unwrap().params;
    let orbit = vkcrystal::core::camera::OrbitCamera::from_params(&emerald);
    let radius = vkcrystal::core::params::crystal_radius(&emerald);
    let distance = orbit.position().length();
    let near = (distance - radius).max(0.01 * distance).max(1e-3);
    let view = vkcrystal::glam::Mat4::look_at_rh(
        orbit.position(),
        vkcrystal::glam::Vec3::ZERO,
        vkcrystal::glam::Vec3::Y,
    );
    let projection = vkcrystal::perspective(
        emerald.fov.to_radians(),
        1.0,
        near,
        distance + radius,
        false,
    );
    let matrices: Vec<String> = view
        .to_cols_array()
        .iter()
        .chain(projection.to_cols_array().iter())
        .map(|v| format!("{v:.9e}"))
        .collect();
    let stderr = run(Command::new(&host)
        .arg(&out)
        .arg(size.to_string())
        .args(["amethyst", "emerald"])
        .args(&matrices));
    assert!(
        !stderr.contains("[vulkan"),
        "validation messages:\n{stderr}"
    );
    let frame = read_rgba(&out);
    assert_eq!(frame.dimensions(), (2 * size + 16, size));
    for (i, preset) in ["amethyst", "emerald"].into_iter().enumerate() {
        let params = vkcrystal::core::presets::builtin(preset).unwrap().params;
        let options = vkcrystal::host::headless::HeadlessOptions {
            width: size,
            height: size,
            samples: 1,
            ..Default::default()
        };
        let headless = vkcrystal::host::headless::render(&params, &options, false).unwrap();
        let part = image::imageops::crop_imm(&frame, i as u32 * size, 0, size, size).to_image();
        let mean = mean_flip(&headless, &part);
        eprintln!(
            "{preset} ({}): mean FLIP against the headless render {mean:.5}",
            [
                "dynamic rendering, orbit camera",
                "render pass, host matrices"
            ][i]
        );
        if mean > 0.001 {
            part.save(dir.join(format!("{preset}-host.png"))).unwrap();
            headless
                .save(dir.join(format!("{preset}-headless.png")))
                .unwrap();
            panic!("{preset}: mean FLIP {mean} (images in {})", dir.display());
        }
    }
    // Two gems, with the features vkc_enable_device_features turned on (maintenance4 among
    // them): no validation message, and the headless renders' pictures.
    let gems = dir.join("gems.rgba");
    let stderr = run(Command::new(&host)
        .arg(&gems)
        .arg("48")
        .args(["glass", "diamond"]));
    assert!(
        !stderr.contains("[vulkan"),
        "validation messages with gems:\n{stderr}"
    );
    let gem_frame = read_rgba(&gems);
    for (i, preset) in ["glass", "diamond"].into_iter().enumerate() {
        let params = vkcrystal::core::presets::builtin(preset).unwrap().params;
        let options = vkcrystal::host::headless::HeadlessOptions {
            width: 48,
            height: 48,
            samples: 1,
            ..Default::default()
        };
        let headless = vkcrystal::host::headless::render(&params, &options, false).unwrap();
        let part = image::imageops::crop_imm(&gem_frame, i as u32 * 48, 0, 48, 48).to_image();
        let mean = mean_flip(&headless, &part);
        eprintln!("{preset}: mean FLIP against the headless render {mean:.5}");
        assert!(mean <= 0.001, "{preset}: mean FLIP {mean}");
    }
    let linear = [0.05f32, 0.3, 0.1];
    let expected: Vec<u8> = linear
        .iter()
        .map(|&c| (vkcrystal::core::color::linear_to_srgb(c) * 255.0).round() as u8)
        .collect();
    for y in 0..size {
        for x in 2 * size..2 * size + 16 {
            let p = frame.get_pixel(x, y).0;
            assert!(
                (0..3).all(|c| p[c].abs_diff(expected[c]) <= 1),
                "the host's strip at ({x}, {y}) is {p:?}, not its clear colour {expected:?}"
            );
        }
    }
}

#[test]
fn the_header_compiles_as_c11_and_cpp17() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-header");
    std::fs::create_dir_all(&dir).unwrap();
    let include = format!("-I{CRATE}/include");
    let source = "#include \"vkcrystal.h\"\nint main(void) { return vkc_version() == VKC_VERSION ? 0 : 1; }\n";
    for (name, compiler, std) in [
        ("c11.c", "cc", "-std=c11"),
        ("cpp17.cpp", "c++", "-std=c++17"),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, source).unwrap();
        let mut cmd = Command::new(compiler);
        cmd.args([std, "-Wall", "-Wextra", "-Werror", &include, "-c"]);
        if compiler == "cc" {
            cmd.arg("-pedantic");
        }
        run(cmd.arg(&file).arg("-o").arg(dir.join(format!("{name}.o"))));
    }
}

#[test]
fn a_c_host_renders_what_the_rust_crate_renders() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-host");
    std::fs::create_dir_all(&dir).unwrap();
    let host = compile_host(&dir, "host", &[]);
    let out = dir.join("amethyst.rgba");
    let _ = std::fs::remove_file(&out);
    let stderr = run(Command::new(&host).arg(&out).args([
        "amethyst",
        "96",
        "64",
        "displacement=0.3",
        "base_color=#8040ff",
    ]));
    assert!(
        !stderr.contains("[vulkan"),
        "validation messages:\n{stderr}"
    );
    let from_c = read_rgba(&out);
    assert_eq!(from_c.dimensions(), (96, 64));

    let mut params = vkcrystal::core::presets::builtin("amethyst")
        .unwrap()
        .params;
    params.apply_assignment("displacement=0.3").unwrap();
    params.apply_assignment("base_color=#8040ff").unwrap();
    let options = vkcrystal::host::headless::HeadlessOptions {
        width: 96,
        height: 64,
        ..Default::default()
    };
    let from_rust = vkcrystal::host::headless::render(&params, &options, false).unwrap();
    let mean = mean_flip(&from_rust, &from_c);
    eprintln!("C host against the Rust crate: mean FLIP {mean:.5}");
    assert!(mean <= 0.001, "mean FLIP {mean}");
}

/// The C++ host (`examples/host.cpp`, through the RAII header `vkcrystal.hpp`), compiled as
/// C++17 with `-Wall -Wextra -Werror -pedantic` against the static library: its rule checks
/// pass, no validation message comes, and its image is byte for byte the C host's.
#[test]
fn a_cpp_host_through_the_raii_header_renders_what_the_c_host_renders() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-cpp");
    std::fs::create_dir_all(&dir).unwrap();
    let lib = profile_dir().join("deps/libvkcrystal_capi.a");
    let host_cpp = dir.join("host_cpp");
    run(Command::new("c++")
        .args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg(format!("-I{CRATE}/include"))
        .arg(Path::new(CRATE).join("examples/host.cpp"))
        .arg(&lib)
        .args(SYSTEM_LIBS)
        .arg("-o")
        .arg(&host_cpp));
    let args = ["emerald", "64", "48", "displacement=0.4"];
    let from_cpp = dir.join("cpp.rgba");
    let stderr = run(Command::new(&host_cpp).arg(&from_cpp).args(args));
    assert!(
        !stderr.contains("[vulkan"),
        "validation messages:\n{stderr}"
    );
    let host = compile_host(&dir, "host", &[]);
    let from_c = dir.join("c.rgba");
    run(Command::new(&host).arg(&from_c).args(args));
    assert!(
        std::fs::read(&from_cpp).unwrap() == std::fs::read(&from_c).unwrap(),
        "the C++ host's image is not the C host's"
    );
    // A failure reaches C++ as vkc::Error with the code's name and the message.
    let out = Command::new(&host_cpp)
        .arg(dir.join("x.rgba"))
        .args(["seed", "0", "8"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("VKC_ERROR_BAD_INPUT") && stderr.contains("0x8"),
        "{stderr}"
    );
}

/// `capi/install.sh` into a prefix, then the README's link line: `cc host.c $(pkg-config
/// --cflags --libs vkcrystal)` builds a host that runs (against the shared library).
#[test]
fn pkg_config_gives_the_flags_after_install() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-install");
    let _ = std::fs::remove_dir_all(&dir);
    let prefix = dir.join("prefix");
    run(Command::new(Path::new(CRATE).join("install.sh"))
        .arg(&prefix)
        .arg(profile_dir().join("deps")));
    let pc = prefix.join("lib/pkgconfig");
    let flags = Command::new("pkg-config")
        .args(["--cflags", "--libs", "vkcrystal"])
        .env("PKG_CONFIG_PATH", &pc)
        .output()
        .expect("run pkg-config");
    let flags = String::from_utf8(flags.stdout).unwrap();
    assert!(
        flags.contains("-lvkcrystal_capi") && flags.contains("-lvulkan"),
        "{flags}"
    );
    let host = dir.join("host");
    run(Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg(Path::new(CRATE).join("examples/host.c"))
        .args(flags.split_whitespace())
        .arg("-o")
        .arg(&host));
    let out = dir.join("seed.rgba");
    run(Command::new(&host)
        .env("LD_LIBRARY_PATH", prefix.join("lib"))
        .arg(&out)
        .args(["seed", "16", "16"]));
    assert_eq!(std::fs::metadata(&out).unwrap().len(), 8 + 16 * 16 * 4);
    // The shared library is versioned: its SONAME, which the host records, is a link to the
    // installed file, as is the development name.
    let dynamic = |file: &Path| {
        let out = Command::new("readelf")
            .arg("-d")
            .arg(file)
            .output()
            .expect("readelf");
        String::from_utf8(out.stdout).unwrap()
    };
    let lib = prefix.join("lib");
    assert!(
        dynamic(&lib.join("libvkcrystal_capi.so.0.2.0")).contains("[libvkcrystal_capi.so.0]"),
        "no SONAME"
    );
    assert!(dynamic(&host).contains("Shared library: [libvkcrystal_capi.so.0]"));
    for link in ["libvkcrystal_capi.so.0", "libvkcrystal_capi.so"] {
        assert!(
            std::fs::symlink_metadata(lib.join(link))
                .unwrap()
                .is_symlink(),
            "{link}"
        );
    }
}

#[test]
fn errors_name_the_culprit_through_the_c_host() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("capi-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let host = compile_host(&dir, "host", &[]);
    for (args, needle) in [
        (vec!["nope", "32", "32"], "no built-in preset 'nope'"),
        (vec!["seed", "32", "32", "displacement=-1"], "displacement"),
        (vec!["seed", "0", "32"], "image size 0x32"),
    ] {
        let out = Command::new(&host)
            .arg(dir.join("x.rgba"))
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
