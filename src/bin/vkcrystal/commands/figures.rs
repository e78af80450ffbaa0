//! `vkcrystal figures`: the report's figures, or a strip per key property, and their sheet.

use crate::cli::FiguresArgs;
use crate::context::with_context;
use crate::progress::Progress;
use crate::stdout::say;
use std::time::Instant;
use vkcrystal::host::output;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: FiguresArgs, validation: bool) -> Result<(), Error> {
    let FiguresArgs {
        output,
        size,
        samples,
        properties,
        ..
    } = args;
    let (figures, sheet) = if properties {
        (
            vkcrystal::tools::figures::property_strips(),
            "properties.png",
        )
    } else {
        (vkcrystal::tools::figures::figures(), "figures.png")
    };
    std::fs::create_dir_all(&output).map_err(|source| {
        Error::Input(format!(
            "{}: cannot create the folder: {source}",
            output.display()
        ))
    })?;
    output::check_output_path(&output.join(sheet))?;
    let start = Instant::now();
    let panels = figures.iter().map(|f| f.panels.len() as u64).sum();
    let written = with_context(validation, |ctx| {
        let mut progress = Progress::new("figures", "panels", panels);
        vkcrystal::tools::figures::render(
            &ctx.device,
            &figures,
            sheet,
            size,
            samples,
            &output,
            |d, t| progress.set(d as u64, t as u64),
        )
    })?;
    for path in &written {
        say!("{}", path.display())?;
    }
    eprintln!(
        "vkcrystal figures: {} files in {:.1} s",
        written.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
