//! The committed header is what cbindgen makes of the crate now (as the SPIR-V test does for
//! the shaders): a stale header fails, and `VKCRYSTAL_BLESS=1` rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads capi/src/lib.rs")
        .write(&mut generated);
    let path = crate_dir.join("include/vkcrystal.h");
    if std::env::var_os("VKCRYSTAL_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is stale: regenerate it with VKCRYSTAL_BLESS=1 cargo test -p vkcrystal-capi --test header",
        path.display()
    );
}
