//! The compiled SPIR-V of every shader: `shaders/spirv/*.spv` as committed, or, with the
//! repository-internal `shader-compiler` feature, what `build.rs` compiled from `shaders/`.
//! Re-exported as `vkcrystal::spirv`.

#[cfg(feature = "shader-compiler")]
macro_rules! spv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}
#[cfg(not(feature = "shader-compiler"))]
macro_rules! spv {
    ($name:literal) => {
        include_bytes!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/shaders/spirv/",
            $name,
            ".spv"
        ))
    };
}
/// Tessellated path: vertex stage.
pub const CRYSTAL_VERT: &[u8] = spv!("crystal.vert");
/// Tessellated path: control stage.
pub const CRYSTAL_TESC: &[u8] = spv!("crystal.tesc");
/// Tessellated path: evaluation stage.
pub const CRYSTAL_TESE: &[u8] = spv!("crystal.tese");
/// Mesh path: vertex stage.
pub const MESH_VERT: &[u8] = spv!("mesh.vert");
/// The crystal's fragment stage (default quality).
pub const CRYSTAL_FRAG: &[u8] = spv!("crystal.frag");
/// The crystal's fragment stage, `--quality reference`.
pub const CRYSTAL_REFERENCE_FRAG: &[u8] = spv!("crystal_reference.frag");
/// The crystal's fragment stage, `optics = "gem"`.
pub const CRYSTAL_GEM_FRAG: &[u8] = spv!("crystal_gem.frag");
/// The crystal's fragment stage, `optics = "gem"` under a host's environment image.
pub const CRYSTAL_GEM_IMAGE_FRAG: &[u8] = spv!("crystal_gem_image.frag");
/// The environment behind a gem: vertex stage.
pub const ENVIRONMENT_VERT: &[u8] = spv!("environment.vert");
/// The environment behind a gem: fragment stage.
pub const ENVIRONMENT_FRAG: &[u8] = spv!("environment.frag");
/// The environment behind a gem, from a host's environment image: fragment stage.
pub const ENVIRONMENT_IMAGE_FRAG: &[u8] = spv!("environment_image.frag");
/// The benchmark's flat fragment stage.
pub const FLAT_FRAG: &[u8] = spv!("flat.frag");
/// Background: vertex stage.
pub const BACKGROUND_VERT: &[u8] = spv!("background.vert");
/// Background: fragment stage.
pub const BACKGROUND_FRAG: &[u8] = spv!("background.frag");

/// A fingerprint of every shader's SPIR-V (FNV-1a, 64 bits, over the names and bytes of
/// [`ALL`], as 16 hex digits): two builds that print the same one carry the same shaders.
pub fn fingerprint() -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (name, spirv) in ALL {
        for &b in name
            .as_bytes()
            .iter()
            .chain([0u8].iter())
            .chain(spirv.iter())
        {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Every shader: (source file name under `shaders/`, SPIR-V).
pub const ALL: &[(&str, &[u8])] = &[
    ("background.frag", BACKGROUND_FRAG),
    ("background.vert", BACKGROUND_VERT),
    ("crystal.frag", CRYSTAL_FRAG),
    ("crystal_gem.frag", CRYSTAL_GEM_FRAG),
    ("crystal_gem_image.frag", CRYSTAL_GEM_IMAGE_FRAG),
    ("crystal.tesc", CRYSTAL_TESC),
    ("crystal.tese", CRYSTAL_TESE),
    ("crystal.vert", CRYSTAL_VERT),
    ("crystal_reference.frag", CRYSTAL_REFERENCE_FRAG),
    ("environment.frag", ENVIRONMENT_FRAG),
    ("environment_image.frag", ENVIRONMENT_IMAGE_FRAG),
    ("environment.vert", ENVIRONMENT_VERT),
    ("flat.frag", FLAT_FRAG),
    ("mesh.vert", MESH_VERT),
];
