//! `vkcrystal bench`: timed rounds of the crystal beside the flat baseline and the reference
//! quality (and a gem, with `--gem`), or (`--sweep`) the sweep over tessellation, size and
//! distance with its CSV and plot.

use crate::capture::Capture;
use crate::cli::BenchArgs;
use crate::context::{options_of, params_of, with_context};
use crate::progress::Progress;
use crate::stdout::say;
use vkcrystal::host::output;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: BenchArgs, validation: bool) -> Result<(), Error> {
    if args.sweep {
        sweep(args, validation)
    } else {
        rounds(args, validation)
    }
}

/// `--sweep`.
fn sweep(args: BenchArgs, validation: bool) -> Result<(), Error> {
    let BenchArgs {
        look,
        frames,
        sweep_dir,
        ..
    } = args;
    let look = look.look();
    let params = params_of(&look.style)?;
    let csv = output::check_output_path(&sweep_dir.join("bench-sweep.csv"))?;
    let png = output::check_output_path(&sweep_dir.join("bench-sweep.png"))?;
    let points = with_context(validation, |ctx| {
        let options = options_of(&look, Some(&ctx.device));
        let mut progress = Progress::new("bench --sweep", "points", 1);
        vkcrystal::tools::sweep::run_with_progress(
            &ctx.device,
            &params,
            &options,
            frames,
            |done, total| progress.set(done as u64, total as u64),
        )
    })?;
    output::write_bytes_atomic(&csv, vkcrystal::tools::sweep::to_csv(&points).as_bytes())?;
    vkcrystal::tools::sweep::plot(
        &points,
        &format!(
            "vkcrystal bench --sweep ({} frames per point, {}x{} base, 4x MSAA)",
            frames,
            look.size.width(),
            look.size.height()
        ),
        &png,
    )?;
    crate::stdout::write(vkcrystal::tools::sweep::to_csv(&points).as_bytes())?;
    say!("{}\n{}", csv.display(), png.display())?;
    Ok(())
}

/// The timed rounds.
fn rounds(args: BenchArgs, validation: bool) -> Result<(), Error> {
    let BenchArgs {
        look,
        frames,
        json,
        gem,
        capture,
        ..
    } = args;
    let look = look.look();
    let params = params_of(&look.style)?;
    let gem = match gem {
        Some(name) => {
            let preset = vkcrystal::core::presets::resolve_for("--gem", &name)?.params;
            if preset.optics != vkcrystal::core::params::Optics::Gem {
                return Err(Error::Input(format!(
                    "--gem {name}: that preset's optics is \"report\"; name a gem \
                         preset (diamond, quartz, ruby, glass)"
                )));
            }
            let gem = params.with_optics_of(&preset);
            vkcrystal::host::headless::check_environment(&gem)?;
            Some(gem)
        }
        None => None,
    };
    // Loaded before the instance, so that RenderDoc's layer sees everything.
    let capture = capture.as_deref().map(Capture::new).transpose()?;
    let report = with_context(validation, |ctx| {
        let options = options_of(&look, Some(&ctx.device));
        // The last warm-up round: the timed rounds stay free of the capture's own work.
        let captured = vkcrystal::tools::bench::WARMUP_FRAMES - 1;
        vkcrystal::tools::bench::run_with(
            &ctx.device,
            &params,
            &options,
            frames,
            gem.as_ref(),
            |round, starting| match &capture {
                Some(capture) if round == captured => {
                    capture.around(starting, "vkcrystal bench, last warm-up round")
                }
                _ => Ok(()),
            },
        )
    })?;
    if json {
        say!("{}", report.to_json())?;
    } else {
        crate::stdout::write(report.to_string().as_bytes())?;
    }
    Ok(())
}
