//! The shortest path: properties in, PNG out, on a device vkcrystal makes itself.
//!
//! `cargo run --example headless [-- OUTPUT.png]`

use vkcrystal::host::headless::{render, HeadlessOptions};
use vkcrystal::CrystalParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let output = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "headless.png".into());
    let mut params = CrystalParams::default(); // the seed preset
    params.apply_assignment("main_color=#7b3fe0")?; // the same rules as --set
    params.apply_assignment("seed=3")?;
    let options = HeadlessOptions {
        width: 512,
        height: 512,
        ..Default::default()
    };
    render(&params, &options, false)?.save(&output)?;
    println!("{output}");
    Ok(())
}
