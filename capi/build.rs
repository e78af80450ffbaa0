//! The shared library's SONAME on Linux: `libvkcrystal_capi.so.0`. Within 0.x a release only
//! adds to the ABI (see src/lib.rs), so programs linked against any 0.x library load any later
//! one; `capi/install.sh` installs the file under its full version with the links.

fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libvkcrystal_capi.so.0");
    }
}
