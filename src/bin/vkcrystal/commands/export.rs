//! `vkcrystal export`: the crystal as a mesh file, and the line that sums it up.

use crate::cli::ExportArgs;
use crate::context::properties_of;
use crate::stdout::say;
use std::time::Instant;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: ExportArgs) -> Result<(), Error> {
    let ExportArgs {
        properties,
        output,
        detail,
        scale,
    } = args;
    let params = properties_of(&properties)?;
    let options = vkcrystal::tools::export::ExportOptions { detail, scale };
    let start = Instant::now();
    let report = vkcrystal::tools::export::export(&params, &options, &output)?;
    let seconds = start.elapsed().as_secs_f64();
    let s = &report.stats;
    for (path, _) in &report.files {
        say!("{}", path.display())?;
    }
    let [lo, hi] = s.bounds;
    eprintln!(
        "vkcrystal export: {} ({}): {} triangles, {} vertices, volume {:.6}, bounds \
         [{:.4}, {:.4}, {:.4}] to [{:.4}, {:.4}, {:.4}], {} in {:.2} s ({:.0} \
         triangles/s)",
        output.display(),
        report.format.name(),
        s.triangles,
        report.vertices,
        s.volume,
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2],
        report
            .files
            .iter()
            .map(|(p, size)| format!(
                "{} {:.1} MB",
                p.file_name().unwrap_or_default().to_string_lossy(),
                *size as f64 / 1e6
            ))
            .collect::<Vec<_>>()
            .join(", "),
        seconds,
        s.triangles as f64 / seconds
    );
    Ok(())
}
