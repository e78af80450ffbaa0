//! `vkcrystal render`: one image file, optionally supersampled, timed or captured.

use crate::capture::Capture;
use crate::cli::RenderArgs;
use crate::context::{options_of, params_of, pipeline_cache, report_teardown};
use crate::progress::Progress;
use crate::stdout::say;
use std::time::{Duration, Instant};

/// How long a render runs before its progress bar shows itself.
const RENDER_BAR_DELAY: Duration = Duration::from_secs(2);
use vkcrystal::host::headless::{Context, HeadlessRenderer};
use vkcrystal::host::output::{self, Pixels};
use vkcrystal::host::target::Precision;
use vkcrystal::Error;

/// A render read back in the form its file needs.
enum Rendered {
    Srgb8(image::RgbaImage),
    Linear(image::Rgba32FImage),
}

/// Runs the subcommand.
pub fn run(args: RenderArgs, validation: bool) -> Result<(), Error> {
    let RenderArgs {
        look,
        output,
        format,
        supersample,
        timings,
        capture,
    } = args;
    let start = Instant::now();
    // Input, the output's format and its folder are checked before any Vulkan object
    // exists.
    let params = params_of(&look.style)?;
    // `-o -`: the image as PNG on standard output, unless that is a terminal.
    let to_stdout = crate::stdout::is_dash(&output, "crystal.png")?;
    let spec = format.spec(if to_stdout {
        std::path::Path::new("-.png")
    } else {
        &output
    })?;
    let target = match to_stdout {
        true => output.clone(),
        false => output::check_output_path(&output)?,
    };
    // RenderDoc is loaded before the instance, so that its layer sees everything.
    let capture = capture.as_deref().map(Capture::new).transpose()?;
    let (ctx, [t_instance, t_device]) = Context::timed(validation, pipeline_cache())?;
    let messages = ctx.messages();
    let memory = ctx.device.gpu_memory();
    let mut options = options_of(&look, Some(&ctx.device));
    options.transparent_background = format.transparent_background;
    options.supersample = supersample;
    options.precision = spec.precision();
    let mut steps: Vec<(&str, std::time::Duration)> =
        vec![("instance", t_instance), ("device", t_device)];
    let image = (|| {
        let t = Instant::now();
        let mut renderer = HeadlessRenderer::new(&ctx.device, &options)?;
        // A gem's frame is traced in pieces: a bar on a terminal once it has taken 2 s.
        let mut progress = Progress::on_terminal_after("render", "pixels", RENDER_BAR_DELAY);
        renderer.on_progress(move |done, total| progress.set(done, total));
        steps.push(("pipelines and target", t.elapsed()));
        let t = Instant::now();
        if let Some(capture) = &capture {
            capture.start(&format!("vkcrystal render {}", output.display()));
        }
        let drawn = renderer.draw(&params, &options);
        let captured = capture.as_ref().map(|c| c.finish()).transpose();
        drawn?;
        if let Some(written) = captured? {
            Capture::announce(&written);
        }
        steps.push(("first draw (submit to idle)", t.elapsed()));
        let t = Instant::now();
        let image = match spec.precision() {
            Precision::Srgb8 => Rendered::Srgb8(renderer.read_image(&options)),
            Precision::Float16 => Rendered::Linear(renderer.read_linear()),
        };
        steps.push(("readback", t.elapsed()));
        Ok::<_, Error>(image)
    })();
    let t = Instant::now();
    if let Err(e) = ctx.device.save_pipeline_cache() {
        log::warn!("could not save the pipeline cache: {e}");
    }
    steps.push(("pipeline cache save", t.elapsed()));
    let t = Instant::now();
    let before_teardown = memory.report();
    drop(ctx);
    steps.push(("teardown", t.elapsed()));
    if validation {
        report_teardown(&messages, &before_teardown, &memory.report());
    }
    let image = image?;
    vkcrystal::host::interrupt::check()?;
    let t = Instant::now();
    let pixels = match &image {
        Rendered::Srgb8(i) => Pixels::Srgb8(i),
        Rendered::Linear(i) => Pixels::Linear(i),
    };
    if to_stdout {
        let mut png = Vec::new();
        output::encode_image(
            std::path::Path::new("standard output"),
            pixels,
            &spec,
            &mut png,
        )?;
        crate::stdout::write(&png)?;
    } else {
        output::save_image(&target, pixels, &spec)?;
    }
    steps.push(("encode and write", t.elapsed()));
    if !to_stdout {
        say!("{}", output.display())?;
    }
    if timings {
        for (name, d) in &steps {
            eprintln!("{name:<28} {:>8.1} ms", d.as_secs_f64() * 1e3);
        }
        eprintln!(
            "{:<28} {:>8.1} ms (process start to file written: add the loader's start)",
            "total",
            start.elapsed().as_secs_f64() * 1e3
        );
    }
    Ok(())
}
