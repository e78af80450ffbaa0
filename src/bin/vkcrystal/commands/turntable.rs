//! `vkcrystal turntable`: the camera's yaw through a full turn, as an animation or frames.

use crate::cli::TurntableArgs;
use crate::context::{options_of, params_of, with_context};
use crate::progress::Progress;
use crate::stdout::say;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: TurntableArgs, validation: bool) -> Result<(), Error> {
    let TurntableArgs {
        look,
        output,
        frames,
        fps,
        pitch,
        light_follows_camera,
        transparent_background,
    } = args;
    use vkcrystal::tools::turntable::{self, Turntable, TurntableOutput};
    let params = params_of(&look.style)?;
    // `-o -`: the animated GIF on standard output (made in a temporary folder, then copied),
    // unless that is a terminal.
    let to_stdout = crate::stdout::is_dash(&output, "turntable.gif")?;
    let scratch = match to_stdout {
        true => Some(tempfile::tempdir().map_err(|e| Error::Io {
            path: std::env::temp_dir().display().to_string(),
            source: e,
        })?),
        false => None,
    };
    let written = match &scratch {
        Some(dir) => dir.path().join("turntable.gif"),
        None => output.clone(),
    };
    let out = TurntableOutput::from_path(&written)?;
    let turn = Turntable {
        frames,
        pitch,
        light_follows_camera,
        fps,
    };
    with_context(validation, |ctx| {
        let mut options = options_of(&look, Some(&ctx.device));
        options.transparent_background = transparent_background;
        let mut progress = Progress::new("turntable", "frames", frames as u64);
        turntable::run(
            &ctx.device,
            &options,
            &params,
            &turn,
            &out,
            |done, total| progress.set(done as u64, total as u64),
        )
    })?;
    if to_stdout {
        let gif = std::fs::read(&written).map_err(|source| Error::Io {
            path: written.display().to_string(),
            source,
        })?;
        return crate::stdout::write(&gif);
    }
    say!("{}", output.display())?;
    Ok(())
}
