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
    let out = TurntableOutput::from_path(&output)?;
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
    say!("{}", output.display())?;
    Ok(())
}
