//! The `vkcrystal` command: a thin layer over the library.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;
use vkcrystal::host::capture::FrameCapture;
use vkcrystal::host::headless::{Context, HeadlessRenderer, RenderOptions};
use vkcrystal::host::output::{self, ImageSpec, Pixels};
use vkcrystal::{CrystalParams, Error, Geometry, Named, Quality, View};

/// `--version`: the crate's version and the fingerprint of the SPIR-V it carries.
fn long_version() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        format!(
            "{} (SPIR-V {})",
            env!("CARGO_PKG_VERSION"),
            vkcrystal::spirv::fingerprint()
        )
    })
}

#[derive(Parser)]
#[command(
    name = "vkcrystal",
    version = long_version(),
    about = "Procedural crystals on explicit Vulkan"
)]
struct Cli {
    /// Turn on the Khronos validation layer (with synchronization validation) and print every
    /// message it sends (also accepted after the subcommands that use a device).
    #[arg(long)]
    validation: bool,
    #[command(subcommand)]
    command: Command,
}

/// The options of every subcommand that makes a Vulkan device.
#[derive(clap::Args)]
struct Gpu {
    /// Turn on the Khronos validation layer (with synchronization validation) and print every
    /// message it sends.
    #[arg(long)]
    validation: bool,
}

/// Where the properties come from: a preset and overrides.
#[derive(clap::Args)]
struct PropertyArgs {
    /// A built-in preset name (see `vkcrystal presets`) or a preset TOML file.
    #[arg(long, default_value = "seed")]
    preset: String,
    /// Override a property: KEY=VALUE (repeatable), e.g. --set displacement=0.8 (see
    /// `vkcrystal properties`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// A value list from the library's own names ([`Named`]).
fn named<T: Named>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::ALL.iter().map(|v| v.name()))
        .map(|s| T::from_name(&s).expect("one of the possible values"))
}

/// Samples and geometry: what every drawing subcommand takes.
#[derive(clap::Args)]
struct Sampling {
    /// Samples per pixel (MSAA): 1 or 4.
    #[arg(long, default_value_t = 4, value_parser = parse_samples)]
    samples: u32,
    /// Hardware tessellation or a CPU-subdivided mesh displaced in the vertex shader.
    #[arg(long, value_parser = named::<Geometry>())]
    geometry: Option<Geometry>,
}

#[derive(clap::Args)]
struct Style {
    #[command(flatten)]
    properties: PropertyArgs,
    #[command(flatten)]
    gpu: Gpu,
    #[command(flatten)]
    sampling: Sampling,
    /// What to show.
    #[arg(long, value_parser = named::<View>(), default_value = "shaded")]
    view: View,
    /// default: adaptive tessellation, edge distance from the vertices; reference: the
    /// original's approach, a uniformly tessellated mesh and the exact noise in every fragment
    /// (slower).
    #[arg(long, value_parser = named::<Quality>(), default_value = "default")]
    quality: Quality,
}

/// An offscreen image's size.
#[derive(clap::Args)]
struct Size {
    /// Image width in pixels.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..))]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..))]
    height: u32,
}

#[derive(clap::Args)]
struct Look {
    #[command(flatten)]
    style: Style,
    #[command(flatten)]
    size: Size,
}

/// What `bench` times: render's look without `--view` and `--quality` (it times the shaded
/// crystal at the default quality, and the reference quality beside it).
#[derive(clap::Args)]
struct BenchLook {
    #[command(flatten)]
    properties: PropertyArgs,
    #[command(flatten)]
    gpu: Gpu,
    #[command(flatten)]
    sampling: Sampling,
    #[command(flatten)]
    size: Size,
}

impl BenchLook {
    /// The look bench draws: the shaded view at the default quality.
    fn look(self) -> Look {
        Look {
            style: Style {
                properties: self.properties,
                gpu: self.gpu,
                sampling: self.sampling,
                view: View::Shaded,
                quality: Quality::Default,
            },
            size: self.size,
        }
    }
}

/// How an image file is written: `render`'s and `batch`'s format options.
#[derive(clap::Args)]
struct Format {
    /// Bits per channel: 8, or 16 for PNG and TIFF (rendered in floating point).
    #[arg(long, value_name = "BITS", value_parser = clap::value_parser!(u32).range(1..=64))]
    bit_depth: Option<u32>,
    /// JPEG quality, 1 to 100 (default 92).
    #[arg(long, value_name = "Q", value_parser = clap::value_parser!(u8).range(1..=100))]
    jpeg_quality: Option<u8>,
    /// Leave the background fully transparent (alpha; not for JPEG).
    #[arg(long)]
    transparent_background: bool,
}

impl Format {
    /// The spec for `path`'s format, refusing what that format cannot hold.
    fn spec(&self, path: &std::path::Path) -> Result<ImageSpec, Error> {
        ImageSpec::for_path(
            path,
            self.bit_depth,
            self.jpeg_quality,
            self.transparent_background,
        )
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum PresentArg {
    Fifo,
    Mailbox,
    Immediate,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{text}' is not a size: use WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("'{text}': each side must be 1 to 16384"));
    }
    Ok((w, h))
}

#[derive(Subcommand)]
enum Command {
    /// Render a crystal to an image file (PNG, JPEG, WebP, TIFF or OpenEXR, by extension).
    Render {
        #[command(flatten)]
        look: Look,
        /// Output file: .png, .jpg/.jpeg, .webp (lossless), .tif/.tiff or .exr (linear float
        /// colour and alpha, premultiplied, highlights above 1.0 kept). Written atomically.
        #[arg(short, long, default_value = "crystal.png")]
        output: PathBuf,
        #[command(flatten)]
        format: Format,
        /// Supersampling for print-quality stills: each side rendered N times larger (in tiles
        /// where needed) and box-filtered down in linear light, N x N shading samples per pixel.
        #[arg(long, value_name = "N", default_value_t = 1,
              value_parser = clap::value_parser!(u32).range(1..=vkcrystal::host::headless::MAX_SUPERSAMPLE as i64))]
        supersample: u32,
        /// Print where the time goes: instance, device, pipelines, first draw, readback, PNG.
        #[arg(long)]
        timings: bool,
        /// Also write a RenderDoc capture of the frame that makes the image (every tile of a
        /// supersampled render) to FILE.rdc, atomically. Needs RenderDoc's library
        /// (Debian: librenderdoc).
        #[arg(long, value_name = "FILE.rdc")]
        capture: Option<PathBuf>,
    },
    /// Open a window with the crystal, an orbit camera and a live property panel.
    View {
        #[command(flatten)]
        style: Style,
        /// Window size.
        #[arg(long, default_value = "1280x720", value_parser = parse_size, value_name = "WxH")]
        size: (u32, u32),
        /// Present mode (falls back to fifo, with a log line, where unsupported).
        #[arg(long, value_enum, default_value = "fifo")]
        present: PresentArg,
        /// Exit after this many frames.
        #[arg(long, value_name = "N")]
        exit_after_frames: Option<u64>,
        /// Write the last frame (without the panel) to this PNG at exit (atomically).
        #[arg(long, value_name = "PATH")]
        screenshot: Option<PathBuf>,
        /// Start with the panel hidden (h or F1 toggles it).
        #[arg(long)]
        hide_panel: bool,
        /// Testing: resize the window programmatically N times (some to 0x0) after the first
        /// frame.
        #[arg(long, value_name = "N", default_value_t = 0, hide = true)]
        resize_storm: u32,
        /// Documentation: screenshots include the panel.
        #[arg(long, hide = true)]
        screenshot_with_panel: bool,
        /// Load RenderDoc (Debian: librenderdoc) so that c, or the panel's Capture frame
        /// button, writes a RenderDoc capture of the next frame (vkcrystal-<time>.rdc).
        #[arg(long)]
        renderdoc: bool,
        /// Testing: request a RenderDoc capture of this frame (1 = the first), as c would.
        #[arg(long, value_name = "N", hide = true, requires = "renderdoc")]
        capture_frame: Option<u64>,
        /// Measurement: after the first frame, drag the camera for SECONDS through the mouse's
        /// own handlers, release, report frames/s during the drag and the time to the
        /// full-quality frame, and exit (writing --screenshot of that frame).
        #[arg(long, value_name = "SECONDS", hide = true)]
        scripted_drag: Option<f64>,
    },
    /// Render many crystals: the jobs of a file and/or a grid of values, one device and
    /// renderer for all, encoding overlapped with rendering. Restartable (complete outputs are
    /// skipped) and shardable across job runners (--shard, Slurm arrays, Kubernetes Indexed
    /// Jobs).
    Batch {
        #[command(flatten)]
        look: Look,
        /// A jobs file: TOML (`[[job]]` tables of properties) or CSV (a header row of property
        /// names, a row a job).
        #[arg(long, value_name = "FILE")]
        jobs: Option<PathBuf>,
        /// A grid axis, KEY=VALUES: `seed=0..1000` (0 to 999), `seed=1..=8`, or a list
        /// `cell_density=2,3.5,5`. Repeatable: every combination (times every job of --jobs).
        #[arg(long = "grid", value_name = "KEY=VALUES")]
        grid: Vec<String>,
        /// Output pattern: `{KEY}` is the job's value of property KEY, `{index}` its number;
        /// the extension picks the format, as for `render`. Folders are created.
        #[arg(short, long, value_name = "PATTERN")]
        output: String,
        /// Render only shard K of N (jobs whose index is K modulo N). Without it, the shard
        /// comes from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT, or from
        /// JOB_COMPLETION_INDEX with --shard-count.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// The shard count of a Kubernetes Indexed Job (its completions).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        shard_count: Option<u32>,
        #[command(flatten)]
        format: Format,
        /// Encoder threads (default: the number of CPUs).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=256))]
        encoders: Option<u32>,
        /// List this shard's jobs (index, output, settings) and render nothing.
        #[arg(long)]
        dry_run: bool,
        /// Write a RenderDoc capture of job N's frame (N as `{index}` counts) beside its image,
        /// with the extension .rdc. Needs RenderDoc's library (Debian: librenderdoc).
        #[arg(long, value_name = "N")]
        capture_job: Option<usize>,
    },
    /// Render a turntable: the camera's yaw through 360° in N frames (a seamless loop), as an
    /// animated GIF, PNG or WebP, or numbered PNGs in a folder.
    Turntable {
        #[command(flatten)]
        look: Look,
        /// Output: .gif, .png / .apng (animated PNG), .webp (animated, lossless), or a folder
        /// ending in / (frame-0000.png, ...). Written atomically.
        #[arg(short, long, default_value = "turntable.gif")]
        output: PathBuf,
        /// Frames in one turn.
        #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u32).range(1..=100_000))]
        frames: u32,
        /// Frames per second of the animation.
        #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=1000))]
        fps: u32,
        /// The camera's pitch in degrees (default: the properties' camera_pitch).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_pitch)]
        pitch: Option<f32>,
        /// The light turns with the camera (the lighting on screen stays); by default the
        /// crystal turns under a fixed light.
        #[arg(long)]
        light_follows_camera: bool,
        /// Leave the background fully transparent.
        #[arg(long)]
        transparent_background: bool,
    },
    /// Reproduce the seed report's Figures 2 to 6 (figure-2.png ... figure-6.png, labelled
    /// panels side by side) and a contact sheet of them (figures.png), or (--properties) a
    /// strip per key property.
    Figures {
        /// The folder (created if missing).
        #[arg(short, long, default_value = "figures")]
        output: PathBuf,
        /// Each panel's width and height in pixels.
        #[arg(long, default_value_t = 384, value_parser = clap::value_parser!(u32).range(64..=4096))]
        size: u32,
        /// Samples per pixel (MSAA): 1 or 4.
        #[arg(long, default_value_t = 4, value_parser = parse_samples)]
        samples: u32,
        /// Instead of the report's figures, a strip per key property (the crystal at five of
        /// its values): property-NAME.png and the sheet properties.png.
        #[arg(long)]
        properties: bool,
        #[command(flatten)]
        gpu: Gpu,
    },
    /// Export the crystal as a mesh file, the format by extension: glTF binary (.glb),
    /// Wavefront OBJ (.obj, with its .mtl), binary STL (.stl) or binary PLY (.ply). No GPU.
    Export {
        #[command(flatten)]
        properties: PropertyArgs,
        /// Output file; written atomically.
        #[arg(short, long, default_value = "crystal.glb")]
        output: PathBuf,
        /// Grid segments per icosahedron edge, 4 to 512: about 20 x N² triangles before the
        /// cuts along the ridges.
        #[arg(long, default_value_t = vkcrystal::core::mesh::DEFAULT_DETAIL)]
        detail: u32,
        /// Factor on every coordinate (1: the undisplaced sphere has radius 1; STL is read in
        /// millimetres, so --scale 25 makes that radius 25 mm).
        #[arg(long, default_value_t = 1.0)]
        scale: f32,
    },
    /// List the built-in presets.
    Presets,
    /// List every property: its type, what it accepts, its default, its unit and what it
    /// does (the table `--set`, presets and the viewer's panel are checked against).
    Properties {
        /// Print a JSON array (one object per property) instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Print a shell completion script for vkcrystal to stdout (e.g. `vkcrystal completions
    /// bash > /etc/bash_completion.d/vkcrystal`).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Write man pages: vkcrystal.1 and one vkcrystal-SUBCOMMAND.1 per subcommand.
    Man {
        /// The folder (created if missing); each page is written atomically.
        #[arg(short, long, default_value = "man")]
        output: PathBuf,
    },
    /// Show the device, driver, and the limits and features the renderer uses.
    Info {
        #[command(flatten)]
        gpu: Gpu,
    },
    /// Time offscreen frames of the crystal against a flat-shaded baseline.
    Bench {
        #[command(flatten)]
        look: BenchLook,
        /// Frames to time (after warm-up).
        #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..))]
        frames: u32,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
        /// Also time a gem: the same crystal with this preset's optics (for example diamond:
        /// 4 bounces, dispersion on), in the same rounds. Slow on a software rasteriser.
        #[arg(long, value_name = "PRESET")]
        gem: Option<String>,
        /// Sweep tessellation (1 to the device limit), resolution (4 sizes up to 1920x1080) and
        /// camera distance; write a CSV and a PNG plot.
        #[arg(long)]
        sweep: bool,
        /// Where --sweep writes `bench-sweep.csv` and `bench-sweep.png`.
        #[arg(long, default_value = "docs", requires = "sweep")]
        sweep_dir: PathBuf,
        /// Write a RenderDoc capture of the last warm-up round (one frame of every variant, in
        /// the order timed) to FILE.rdc. Needs RenderDoc's library (Debian: librenderdoc);
        /// its layer stays loaded, so the timings are RenderDoc's, not the device's.
        #[arg(long, value_name = "FILE.rdc", conflicts_with = "sweep")]
        capture: Option<PathBuf>,
    },
}

/// Progress of long work on stderr: a bar (done, rate, time left) on a terminal, one plain
/// line a second otherwise (CI logs stay readable).
struct Progress {
    label: &'static str,
    unit: &'static str,
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    last_line: Option<Instant>,
}

impl Progress {
    fn new(label: &'static str, unit: &'static str, total: u64) -> Self {
        use std::io::IsTerminal;
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{label} {{bar:30}} {{pos}}/{{len}} {unit}, {{per_sec}}, {{eta}} left"
                ))
                .expect("a valid template"),
            );
            bar
        });
        Self {
            label,
            unit,
            bar,
            started: Instant::now(),
            last_line: None,
        }
    }

    fn set(&mut self, done: u64, total: u64) {
        if let Some(bar) = &self.bar {
            bar.set_length(total);
            bar.set_position(done);
            if done == total {
                bar.finish_and_clear();
            }
            return;
        }
        if done != total
            && self
                .last_line
                .is_some_and(|t| t.elapsed().as_secs_f64() < 1.0)
        {
            return;
        }
        self.last_line = Some(Instant::now());
        let rate = done as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        eprintln!(
            "vkcrystal {}: {done}/{total} {}, {rate:.1}/s, {:.0} s left",
            self.label,
            self.unit,
            (total - done) as f64 / rate.max(1e-9)
        );
    }
}

/// A render read back in the form its file needs.
enum Rendered {
    Srgb8(image::RgbaImage),
    Linear(image::Rgba32FImage),
}

fn parse_pitch(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(v) if (-89.0..=89.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "'{text}' is not a pitch: use degrees from -89 to 89"
        )),
    }
}

fn parse_samples(text: &str) -> Result<u32, String> {
    match text {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("'{text}' is not a sample count: use 1 or 4")),
    }
}

/// The pipeline cache file the CLI keeps (unless VKCRYSTAL_PIPELINE_CACHE=off).
fn pipeline_cache() -> Option<PathBuf> {
    match std::env::var("VKCRYSTAL_PIPELINE_CACHE") {
        Ok(v) if v == "off" || v == "0" => None,
        Ok(v) if !v.is_empty() => Some(PathBuf::from(v)),
        _ => vkcrystal::vk::default_cache_path(),
    }
}

/// Routes Ctrl-C and SIGTERM to the library's interrupt flag; returns where the signal's
/// number lands.
fn install_signal_handlers() -> Arc<AtomicUsize> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let which = Arc::new(AtomicUsize::new(0));
    for signal in [SIGINT, SIGTERM] {
        let flag = vkcrystal::host::interrupt::flag().clone();
        // A second signal, while the first waits for the GPU's frame to end, exits at once
        // (registered first, so that it sees the flag the first signal set).
        if let Err(e) =
            signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, flag.clone())
                .and_then(|_| signal_hook::flag::register(signal, flag))
                .and_then(|_| {
                    signal_hook::flag::register_usize(signal, which.clone(), signal as usize)
                })
        {
            log::warn!("cannot handle signal {signal}: {e}");
        }
    }
    which
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let signal = install_signal_handlers();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Error::Interrupted) => {
            let signal = signal.load(Ordering::SeqCst);
            eprintln!("vkcrystal: interrupted; nothing was written");
            // 128 + the signal, as shells report it (130 for Ctrl-C, 143 for SIGTERM).
            ExitCode::from(128 + if signal == 0 { 2 } else { signal as u8 })
        }
        Err(e) => {
            eprintln!("vkcrystal: error: {e}");
            if let Some(advice) = e.advice() {
                eprintln!("vkcrystal: {advice}");
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn params_of(style: &Style) -> Result<CrystalParams, Error> {
    properties_of(&style.properties)
}

fn properties_of(args: &PropertyArgs) -> Result<CrystalParams, Error> {
    let mut params = vkcrystal::core::presets::resolve(&args.preset)?.params;
    for assignment in &args.set {
        params.apply_assignment(assignment)?;
    }
    // A gem's environment file is read here, before any Vulkan work, so that a missing or bad
    // file is bad input (exit 2) naming it.
    vkcrystal::host::headless::check_environment(&params)?;
    Ok(params)
}

fn options_of(look: &Look, device: Option<&vkcrystal::vk::Device>) -> RenderOptions {
    let geometry = match look.style.sampling.geometry {
        Some(g) => g,
        None => match device {
            Some(d) if !d.info().tessellation => Geometry::Mesh,
            _ => Geometry::Tessellated,
        },
    };
    RenderOptions {
        width: look.size.width,
        height: look.size.height,
        samples: look.style.sampling.samples,
        view: look.style.view,
        geometry,
        transparent_background: false,
        quality: look.style.quality,
        supersample: 1,
        precision: Default::default(),
    }
}

/// Runs `f` with a context; with validation, reports the message count and vkcrystal's GPU
/// memory once everything, the device included, has been destroyed (leaks are reported
/// then).
fn with_context<T>(
    validation: bool,
    f: impl FnOnce(&Context) -> Result<T, Error>,
) -> Result<T, Error> {
    let ctx = Context::new(validation)?;
    let messages = ctx.messages();
    let memory = ctx.device.gpu_memory();
    let result = f(&ctx);
    let before_teardown = memory.report();
    drop(ctx);
    if validation {
        report_teardown(&messages, &before_teardown, &memory.report());
    }
    result
}

/// What `--validation` prints at exit: the validation messages, and vkcrystal's GPU memory
/// (what was live just before teardown, the peak, and what teardown found still allocated).
fn report_teardown(
    messages: &vkcrystal::vk::MessageCounts,
    before: &vkcrystal::vk::MemoryReport,
    after: &vkcrystal::vk::MemoryReport,
) {
    eprintln!(
        "vkcrystal: validation: {} errors, {} warnings",
        messages.errors(),
        messages.warnings()
    );
    eprintln!(
        "vkcrystal: GPU memory: peak {} allocations, {} bytes ({:.1} MiB); {} made; {} live \
         at exit; {} left after teardown{}",
        after.peak_allocations,
        after.peak_bytes,
        after.peak_bytes as f64 / (1024.0 * 1024.0),
        after.allocations_made,
        before.live.len(),
        after.left_at_teardown.len(),
        if after.left_at_teardown.is_empty() {
            String::new()
        } else {
            format!(" (leaked: {after})")
        }
    );
}

impl Command {
    /// `--validation` after the subcommand; None for the subcommands that make no device.
    fn validation(&self) -> Option<bool> {
        let gpu = match self {
            Command::Render { look, .. }
            | Command::Batch { look, .. }
            | Command::Turntable { look, .. } => &look.style.gpu,
            Command::Bench { look, .. } => &look.gpu,
            Command::View { style, .. } => &style.gpu,
            Command::Figures { gpu, .. } | Command::Info { gpu } => gpu,
            Command::Export { .. }
            | Command::Presets
            | Command::Properties { .. }
            | Command::Completions { .. }
            | Command::Man { .. } => return None,
        };
        Some(gpu.validation)
    }

    /// The subcommand's name, as typed.
    fn name(&self) -> &'static str {
        match self {
            Command::Render { .. } => "render",
            Command::View { .. } => "view",
            Command::Batch { .. } => "batch",
            Command::Turntable { .. } => "turntable",
            Command::Figures { .. } => "figures",
            Command::Export { .. } => "export",
            Command::Presets => "presets",
            Command::Properties { .. } => "properties",
            Command::Completions { .. } => "completions",
            Command::Man { .. } => "man",
            Command::Info { .. } => "info",
            Command::Bench { .. } => "bench",
        }
    }
}

/// `vkcrystal properties`: the table, or (`json`) a JSON array, from the library's table.
fn properties_listing(json: bool) -> String {
    use vkcrystal::core::properties::{Kind, PROPERTIES};
    let defaults = CrystalParams::default();
    let default_of = |name: &str| defaults.get(name).expect("a property of the table");
    if json {
        let rows: Vec<serde_json::Value> = PROPERTIES
            .iter()
            .map(|p| {
                let (min, max) = match p.kind {
                    Kind::Float { min, max, .. } => (Some(min as f64), Some(max as f64)),
                    Kind::Int { min, max } => (Some(min as f64), Some(max as f64)),
                    Kind::Abbe => (Some(5.0), Some(1000.0)),
                    _ => (None, None),
                };
                serde_json::json!({
                    "name": p.name,
                    "type": p.kind.type_name(),
                    "accepts": p.kind.accepted(),
                    "min": min,
                    "max": max,
                    "min_exclusive": matches!(p.kind, Kind::Float { min_exclusive: true, .. }),
                    "default": default_of(p.name),
                    "unit": p.unit,
                    "description": p.description,
                    "original": p.original,
                })
            })
            .collect();
        return serde_json::to_string_pretty(&rows).expect("JSON") + "\n";
    }
    let mut out = format!(
        "{:<22} {:<11} {:<28} {:<20} {:<20} {}\n",
        "property", "type", "accepts", "default", "unit", "meaning"
    );
    for p in PROPERTIES {
        out += &format!(
            "{:<22} {:<11} {:<28} {:<20} {:<20} {}\n",
            p.name,
            p.kind.type_name(),
            p.kind.accepted(),
            default_of(p.name),
            if p.unit.is_empty() { "-" } else { p.unit },
            p.description
        );
    }
    out
}

/// `vkcrystal man`: vkcrystal.1 and one page per subcommand, each written atomically.
fn write_man_pages(dir: &std::path::Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|source| {
        Error::Input(format!(
            "{}: cannot create the folder: {source}",
            dir.display()
        ))
    })?;
    let command = <Cli as clap::CommandFactory>::command();
    let mut pages = vec![("vkcrystal.1".to_string(), command.clone())];
    for sub in command.get_subcommands().filter(|c| !c.is_hide_set()) {
        let name = format!("vkcrystal-{}", sub.get_name());
        pages.push((
            format!("{name}.1"),
            sub.clone()
                .name(Box::leak(name.into_boxed_str()) as &'static str)
                .version(long_version()),
        ));
    }
    for (file, page) in pages {
        let mut text = Vec::new();
        let path = dir.join(&file);
        clap_mangen::Man::new(page)
            .render(&mut text)
            .map_err(|source| Error::Io {
                path: path.display().to_string(),
                source,
            })?;
        output::write_bytes_atomic(&path, &text)?;
        println!("{}", path.display());
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Error> {
    let validation = match cli.command.validation() {
        Some(after) => cli.validation || after,
        None if cli.validation => {
            return Err(Error::Input(format!(
                "--validation: `vkcrystal {}` makes no Vulkan device",
                cli.command.name()
            )))
        }
        None => false,
    };
    match cli.command {
        Command::Render {
            look,
            output,
            format,
            supersample,
            timings,
            capture,
        } => {
            let start = Instant::now();
            // Input, the output's format and its folder are checked before any Vulkan object
            // exists.
            let params = params_of(&look.style)?;
            let spec = format.spec(&output)?;
            let target = output::check_output_path(&output)?;
            // RenderDoc is loaded before the instance, so that its layer sees everything.
            let capture = capture.as_deref().map(FrameCapture::new).transpose()?;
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
                steps.push(("pipelines and target", t.elapsed()));
                let t = Instant::now();
                if let Some(capture) = &capture {
                    capture.start(&format!("vkcrystal render {}", output.display()));
                }
                let drawn = renderer.draw(&params, &options);
                let captured = capture.as_ref().map(|c| c.finish()).transpose();
                drawn?;
                if let Some(written) = captured? {
                    eprintln!(
                        "vkcrystal: capture {} ({} bytes)",
                        written.path.display(),
                        written.bytes
                    );
                }
                steps.push(("first draw (submit to idle)", t.elapsed()));
                let t = Instant::now();
                let image = match spec.precision() {
                    vkcrystal::host::headless::Precision::Srgb8 => {
                        Rendered::Srgb8(renderer.read_image(&options))
                    }
                    vkcrystal::host::headless::Precision::Float16 => {
                        Rendered::Linear(renderer.read_linear())
                    }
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
            output::save_image(&target, pixels, &spec)?;
            steps.push(("encode and write", t.elapsed()));
            println!("{}", output.display());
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
        Command::View {
            style,
            size,
            present,
            exit_after_frames,
            screenshot,
            hide_panel,
            resize_storm,
            screenshot_with_panel,
            renderdoc,
            capture_frame,
            scripted_drag,
        } => {
            let params = params_of(&style)?;
            if let Some(path) = &screenshot {
                ImageSpec::for_path(path, Some(8), None, false)?;
                output::check_output_path(path)?;
            }
            let watch = vkcrystal::core::presets::builtin(&style.properties.preset)
                .is_none()
                .then(|| PathBuf::from(&style.properties.preset));
            let summary = vkcrystal::host::viewer::run(vkcrystal::host::viewer::ViewerOptions {
                params,
                preset: style.properties.preset.clone(),
                watch,
                size,
                present_mode: match present {
                    PresentArg::Fifo => vkcrystal::vk::vk::PresentModeKHR::FIFO,
                    PresentArg::Mailbox => vkcrystal::vk::vk::PresentModeKHR::MAILBOX,
                    PresentArg::Immediate => vkcrystal::vk::vk::PresentModeKHR::IMMEDIATE,
                },
                samples: style.sampling.samples,
                view: style.view,
                geometry: style.sampling.geometry.unwrap_or_default(),
                validation,
                exit_after_frames,
                screenshot,
                resize_storm,
                hide_panel,
                screenshot_with_panel,
                quality: style.quality,
                renderdoc,
                capture_frame,
                scripted_drag: scripted_drag
                    .filter(|s| s.is_finite() && *s > 0.0)
                    .map(std::time::Duration::from_secs_f64),
            })?;
            if validation {
                eprintln!("vkcrystal: validation: {} messages", summary.messages);
                eprintln!(
                    "vkcrystal: GPU memory: {} allocations, {} bytes live at the first frame, \
                     {} allocations, {} bytes at the last; peak {} allocations, {} bytes; {} \
                     made; {} left after teardown",
                    summary.first_frame.0,
                    summary.first_frame.1,
                    summary.last_frame.0,
                    summary.last_frame.1,
                    summary.memory.peak_allocations,
                    summary.memory.peak_bytes,
                    summary.memory.allocations_made,
                    summary.memory.left_at_teardown.len()
                );
            }
            Ok(())
        }
        Command::Batch {
            look,
            jobs,
            grid,
            output,
            shard,
            shard_count,
            format,
            encoders,
            dry_run,
            capture_job,
        } => {
            use vkcrystal::tools::batch;
            // Everything is checked before any Vulkan work.
            let base = params_of(&look.style)?;
            let spec = format.spec(std::path::Path::new(&output))?;
            let file_jobs = match &jobs {
                Some(path) => batch::read_jobs_file(path)?,
                None => Vec::new(),
            };
            let axes = grid
                .iter()
                .map(|g| batch::parse_grid(g))
                .collect::<Result<Vec<_>, _>>()?;
            let all = batch::plan(&base, batch::combine(file_jobs, &axes)?, &output)?;
            let total = all.len();
            let shard =
                batch::shard_from(shard.as_deref(), shard_count, |v| std::env::var(v).ok())?;
            let mine: Vec<_> = all
                .into_iter()
                .filter(|j| shard.is_none_or(|s| s.takes(j.index)))
                .collect();
            let shard_text = shard
                .map(|s| format!("shard {}/{} of ", s.index, s.count))
                .unwrap_or_default();
            if dry_run {
                for job in &mine {
                    let settings: Vec<String> = job
                        .settings
                        .iter()
                        .map(|(k, v)| format!("{k}={v}"))
                        .collect();
                    println!(
                        "{}	{}	{}",
                        job.index,
                        job.output.display(),
                        settings.join(" ")
                    );
                }
                eprintln!("vkcrystal batch: {} jobs ({shard_text}{total})", mine.len());
                return Ok(());
            }
            let encoders = encoders
                .map(|n| n as usize)
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
            let capture = match capture_job {
                None => None,
                Some(n) => {
                    let Some(job) = mine.iter().find(|j| j.index == n) else {
                        return Err(Error::Input(format!(
                            "--capture-job {n}: no such job in {shard_text}{total} jobs                              (see --dry-run)"
                        )));
                    };
                    if batch::is_complete(&job.output) {
                        return Err(Error::Input(format!(
                            "--capture-job {n}: {} is complete already, so the job would be \
                             skipped; delete it to capture the job",
                            job.output.display()
                        )));
                    }
                    // The job's folder is made now (the batch would make it anyway), and
                    // RenderDoc loaded before the instance, so that its layer sees everything.
                    if let Some(dir) = job.output.parent().filter(|d| !d.as_os_str().is_empty()) {
                        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
                            path: dir.display().to_string(),
                            source,
                        })?;
                    }
                    let capture = FrameCapture::new(&job.output.with_extension("rdc"))?;
                    Some((n, capture))
                }
            };
            let report = with_context(validation, |ctx| {
                let mut options = options_of(&look, Some(&ctx.device));
                options.transparent_background = format.transparent_background;
                let mut progress = Progress::new("batch", "written", mine.len() as u64);
                batch::run_with(
                    &ctx.device,
                    &options,
                    &spec,
                    &mine,
                    encoders,
                    |job, done, of| {
                        println!("{}", job.output.display());
                        progress.set(done as u64, of as u64);
                    },
                    |job, starting| match &capture {
                        Some((n, capture)) if *n == job.index => {
                            if starting {
                                capture.start(&format!("vkcrystal batch job {n}"));
                            } else {
                                let written = capture.finish()?;
                                eprintln!(
                                    "vkcrystal: capture {} ({} bytes)",
                                    written.path.display(),
                                    written.bytes
                                );
                            }
                            Ok(())
                        }
                        _ => Ok(()),
                    },
                )
            })?;
            eprintln!(
                "vkcrystal batch: {} rendered, {} skipped (complete already); {} jobs \
                 ({shard_text}{total}); {:.1} images/s, {encoders} encoder threads",
                report.rendered,
                report.skipped,
                mine.len(),
                report.images_per_second()
            );
            if validation && report.rendered > 0 {
                let ((a0, b0), (a1, b1)) = (report.memory_after_first, report.memory_after_last);
                eprintln!(
                    "vkcrystal batch: GPU memory live after the first job {a0} allocations, {b0} \
                     bytes; after the last {a1} allocations, {b1} bytes{}",
                    if (a0, b0) == (a1, b1) {
                        " (steady)"
                    } else {
                        // Not by itself a leak: a later job may need what the first did not
                        // (a gem's environment, another mesh level).
                        " (GREW: jobs that differ from the first may keep buffers of their \
                         own, such as a gem's environment; alike jobs must stay steady)"
                    }
                );
            }
            Ok(())
        }
        Command::Turntable {
            look,
            output,
            frames,
            fps,
            pitch,
            light_follows_camera,
            transparent_background,
        } => {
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
            println!("{}", output.display());
            Ok(())
        }
        Command::Figures {
            output,
            size,
            samples,
            properties,
            ..
        } => {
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
                println!("{}", path.display());
            }
            eprintln!(
                "vkcrystal figures: {} files in {:.1} s",
                written.len(),
                start.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Command::Export {
            properties,
            output,
            detail,
            scale,
        } => {
            let params = properties_of(&properties)?;
            let options = vkcrystal::tools::export::ExportOptions { detail, scale };
            let start = Instant::now();
            let report = vkcrystal::tools::export::export(&params, &options, &output)?;
            let seconds = start.elapsed().as_secs_f64();
            let s = &report.stats;
            for (path, _) in &report.files {
                println!("{}", path.display());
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
        Command::Presets => {
            for (name, _) in vkcrystal::core::presets::BUILTIN {
                let preset = vkcrystal::core::presets::builtin(name).expect("built in");
                println!("{name:<10} {}", preset.description);
            }
            Ok(())
        }
        Command::Properties { json } => {
            print!("{}", properties_listing(json));
            Ok(())
        }
        Command::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "vkcrystal", &mut std::io::stdout());
            Ok(())
        }
        Command::Man { output } => write_man_pages(&output),
        Command::Info { .. } => with_context(validation, |ctx| {
            let i = ctx.device.info();
            println!("device:                  {} ({:?})", i.name, i.device_type);
            println!("driver:                  {}", i.driver);
            println!("Vulkan API:              {}", i.api_version_string());
            println!("maxImageDimension2D:     {}", i.max_image_dimension_2d);
            println!(
                "maxTessellationGenerationLevel: {}",
                i.max_tessellation_level
            );
            println!(
                "maxPushConstantsSize:    {} (the crystal uses {})",
                i.max_push_constants_size,
                std::mem::size_of::<vkcrystal::PushConstants>()
            );
            println!("sample counts:           {:?}", i.sample_counts);
            println!("tessellationShader:      {}", i.tessellation);
            println!("fillModeNonSolid:        {}", i.fill_mode_non_solid);
            println!("pipelineStatisticsQuery: {}", i.pipeline_statistics);
            println!(
                "timestamps:              {} valid bits, {} ns per tick",
                i.timestamp_valid_bits, i.timestamp_period
            );
            Ok(())
        }),
        Command::Bench {
            look,
            frames,
            sweep: true,
            sweep_dir,
            ..
        } => {
            let look = look.look();
            let params = params_of(&look.style)?;
            if !sweep_dir.is_dir() {
                return Err(Error::Input(format!(
                    "--sweep-dir {}: the folder does not exist",
                    sweep_dir.display()
                )));
            }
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
                    frames, look.size.width, look.size.height
                ),
                &png,
            )?;
            print!("{}", vkcrystal::tools::sweep::to_csv(&points));
            println!("{}\n{}", csv.display(), png.display());
            Ok(())
        }
        Command::Bench {
            look,
            frames,
            json,
            gem,
            capture,
            ..
        } => {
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
            let capture = capture.as_deref().map(FrameCapture::new).transpose()?;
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
                            if starting {
                                capture.start("vkcrystal bench, last warm-up round");
                            } else {
                                let written = capture.finish()?;
                                eprintln!(
                                    "vkcrystal: capture {} ({} bytes)",
                                    written.path.display(),
                                    written.bytes
                                );
                            }
                            Ok(())
                        }
                        _ => Ok(()),
                    },
                )
            })?;
            if json {
                println!("{}", report.to_json());
            } else {
                print!("{report}");
            }
            Ok(())
        }
    }
}
