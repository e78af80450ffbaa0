//! The command line's definitions (clap): the top-level options, the option groups the
//! subcommands share, each subcommand's arguments, and the value parsers. Nothing here runs
//! anything; `commands/` does.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use vkcrystal::host::output::ImageSpec;
use vkcrystal::{Error, Geometry, Named, Quality, View};

/// `--version`: the crate's version and the fingerprint of the SPIR-V it carries.
pub fn long_version() -> &'static str {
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
pub struct Cli {
    /// Turn on the Khronos validation layer (with synchronization validation) and print every
    /// message it sends (also accepted after the subcommands that use a device).
    #[arg(long)]
    pub validation: bool,
    #[command(subcommand)]
    pub command: Command,
}

/// The options of every subcommand that makes a Vulkan device.
#[derive(clap::Args)]
pub struct Gpu {
    /// Turn on the Khronos validation layer (with synchronization validation) and print every
    /// message it sends.
    #[arg(long)]
    pub validation: bool,
}

/// Where the properties come from: a preset and overrides.
#[derive(clap::Args)]
pub struct PropertyArgs {
    /// A built-in preset name (see `vkcrystal presets`) or a preset TOML file.
    #[arg(long, default_value = "seed", value_parser = Offered(Offer::Presets),
          hide_possible_values = true)]
    pub preset: String,
    /// Override a property: KEY=VALUE (repeatable), e.g. --set displacement=0.8 (see
    /// `vkcrystal properties`).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = Offered(Offer::Keys),
          hide_possible_values = true)]
    pub set: Vec<String>,
}

/// What the shell completions offer for a free-form value.
#[derive(Clone, Copy)]
pub enum Offer {
    /// The built-in presets' names (a preset file's path is taken as well).
    Presets,
    /// `KEY=` for every property.
    Keys,
}

/// A value parser that takes any text and offers names to complete: the completion scripts
/// list them, the value itself is checked later with the library's own messages.
#[derive(Clone, Copy)]
pub struct Offered(pub Offer);

impl TypedValueParser for Offered {
    type Value = String;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<String, clap::Error> {
        clap::builder::StringValueParser::new().parse_ref(cmd, arg, value)
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        // clap's names are `&'static str`: the keys' are made once.
        static KEYS: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
        let names: Vec<&'static str> = match self.0 {
            Offer::Presets => vkcrystal::core::presets::BUILTIN
                .iter()
                .map(|(name, _)| *name)
                .collect(),
            Offer::Keys => KEYS
                .get_or_init(|| {
                    vkcrystal::core::properties::PROPERTIES
                        .iter()
                        .map(|p| &*Box::leak(format!("{}=", p.name).into_boxed_str()))
                        .collect()
                })
                .clone(),
        };
        Some(Box::new(
            names.into_iter().map(clap::builder::PossibleValue::new),
        ))
    }
}

/// A value list from the library's own names ([`Named`]).
pub fn named<T: Named>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::ALL.iter().map(|v| v.name()))
        .map(|s| T::from_name(&s).expect("one of the possible values"))
}

/// Samples and geometry: what every drawing subcommand takes.
#[derive(clap::Args)]
pub struct Sampling {
    /// Samples per pixel (MSAA): 1 or 4.
    #[arg(long, default_value_t = 4, value_parser = parse_samples)]
    pub samples: u32,
    /// Hardware tessellation or a CPU-subdivided mesh displaced in the vertex shader.
    #[arg(long, value_parser = named::<Geometry>())]
    pub geometry: Option<Geometry>,
}

#[derive(clap::Args)]
pub struct Style {
    #[command(flatten)]
    pub properties: PropertyArgs,
    #[command(flatten)]
    pub gpu: Gpu,
    #[command(flatten)]
    pub sampling: Sampling,
    /// What to show.
    #[arg(long, value_parser = named::<View>(), default_value = "shaded")]
    pub view: View,
    /// default: adaptive tessellation, edge distance from the vertices; reference: the
    /// original's approach, a uniformly tessellated mesh and the exact noise in every fragment
    /// (slower).
    #[arg(long, value_parser = named::<Quality>(), default_value = "default")]
    pub quality: Quality,
}

/// An offscreen image's size: `--width` and `--height`, or `--size WxH` (as the viewer's
/// window takes it).
#[derive(clap::Args)]
pub struct Size {
    /// Image width in pixels.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..))]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 1024, value_parser = clap::value_parser!(u32).range(1..))]
    height: u32,
    /// Image size, WIDTHxHEIGHT (or N for NxN): --width and --height in one.
    #[arg(long, value_name = "WxH", value_parser = parse_size, conflicts_with_all = ["width", "height"])]
    size: Option<(u32, u32)>,
}

impl Size {
    /// The width in pixels.
    pub fn width(&self) -> u32 {
        self.size.map_or(self.width, |(w, _)| w)
    }

    /// The height in pixels.
    pub fn height(&self) -> u32 {
        self.size.map_or(self.height, |(_, h)| h)
    }
}

#[derive(clap::Args)]
pub struct Look {
    #[command(flatten)]
    pub style: Style,
    #[command(flatten)]
    pub size: Size,
}

/// What `bench` times: render's look without `--view` and `--quality` (it times the shaded
/// crystal at the default quality, and the reference quality beside it).
#[derive(clap::Args)]
pub struct BenchLook {
    #[command(flatten)]
    pub properties: PropertyArgs,
    #[command(flatten)]
    pub gpu: Gpu,
    #[command(flatten)]
    pub sampling: Sampling,
    #[command(flatten)]
    pub size: Size,
}

impl BenchLook {
    /// The look bench draws: the shaded view at the default quality.
    pub fn look(self) -> Look {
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
pub struct Format {
    /// Bits per channel: 8, or 16 for PNG and TIFF (rendered in floating point).
    #[arg(long, value_name = "BITS", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub bit_depth: Option<u32>,
    /// JPEG quality, 1 to 100 (default 92).
    #[arg(long, value_name = "Q", value_parser = clap::value_parser!(u8).range(1..=100))]
    pub jpeg_quality: Option<u8>,
    /// Leave the background fully transparent (alpha; not for JPEG).
    #[arg(long)]
    pub transparent_background: bool,
}

impl Format {
    /// The spec for `path`'s format, refusing what that format cannot hold.
    pub fn spec(&self, path: &std::path::Path) -> Result<ImageSpec, Error> {
        ImageSpec::for_path(
            path,
            self.bit_depth,
            self.jpeg_quality,
            self.transparent_background,
        )
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub enum PresentArg {
    Fifo,
    Mailbox,
    Immediate,
}

pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{text}' is not a size: use WIDTHxHEIGHT, e.g. 1280x720, or N for NxN");
    let (w, h) = text.split_once(['x', 'X']).unwrap_or((text, text));
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("'{text}': each side must be 1 to 16384"));
    }
    Ok((w, h))
}

/// A figure panel's side: `N` or `NxN`, 64 to 4096.
pub fn parse_panel_size(text: &str) -> Result<u32, String> {
    let (w, h) = parse_size(text)?;
    if w != h {
        return Err(format!(
            "'{text}': the figures' panels are square: give N (or NxN)"
        ));
    }
    if !(64..=4096).contains(&w) {
        return Err(format!("'{text}': a panel's side must be 64 to 4096"));
    }
    Ok(w)
}

#[derive(Subcommand)]
pub enum Command {
    /// Render a crystal to an image file (PNG, JPEG, WebP, TIFF or OpenEXR, by extension).
    Render(RenderArgs),
    /// Open a window with the crystal, an orbit camera and a live property panel.
    View(ViewArgs),
    /// Render many crystals: the jobs of a file and/or a grid of values, one device and
    /// renderer for all, encoding overlapped with rendering. Restartable (complete outputs are
    /// skipped) and shardable across job runners (--shard, Slurm arrays, Kubernetes Indexed
    /// Jobs).
    Batch(BatchArgs),
    /// Render a turntable: the camera's yaw through 360° in N frames (a seamless loop), as an
    /// animated GIF, PNG or WebP, or numbered PNGs in a folder.
    Turntable(TurntableArgs),
    /// Reproduce the seed report's Figures 2 to 6 (figure-2.png ... figure-6.png, labelled
    /// panels side by side) and a contact sheet of them (figures.png), or (--properties) a
    /// strip per key property.
    Figures(FiguresArgs),
    /// Export the crystal as a mesh file, the format by extension: glTF binary (.glb),
    /// Wavefront OBJ (.obj, with its .mtl), binary STL (.stl) or binary PLY (.ply). No GPU.
    Export(ExportArgs),
    /// Write the built-in `studio` environment as an equirectangular image, Radiance HDR
    /// (.hdr) or OpenEXR (.exr) by extension: a file to edit or start from, which
    /// `--set environment=FILE` reads.
    Environment(EnvironmentArgs),
    /// List the built-in presets.
    Presets,
    /// List every property: its type, what it accepts, its default, its unit and what it
    /// does (the table `--set`, presets and the viewer's panel are checked against).
    Properties(PropertiesArgs),
    /// Print a shell completion script for vkcrystal to stdout (e.g. `vkcrystal completions
    /// bash > /etc/bash_completion.d/vkcrystal`).
    Completions(CompletionsArgs),
    /// Write man pages: vkcrystal.1 and one vkcrystal-SUBCOMMAND.1 per subcommand.
    Man(ManArgs),
    /// Show the device, driver, and the limits and features the renderer uses.
    Info(InfoArgs),
    /// Time offscreen frames of the crystal against a flat-shaded baseline.
    Bench(BenchArgs),
}

// `vkcrystal render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub look: Look,
    /// Output file: .png, .jpg/.jpeg, .webp (lossless), .tif/.tiff or .exr (linear float
    /// colour and alpha, premultiplied, highlights above 1.0 kept). Written atomically; its
    /// folders are made. `-` writes a PNG to standard output.
    #[arg(short, long, default_value = "crystal.png")]
    pub output: PathBuf,
    #[command(flatten)]
    pub format: Format,
    /// Supersampling for print-quality stills: each side rendered N times larger (in tiles
    /// where needed) and box-filtered down in linear light, N x N shading samples per pixel.
    #[arg(long, value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..=vkcrystal::host::headless::MAX_SUPERSAMPLE as i64))]
    pub supersample: u32,
    /// Print where the time goes: instance, device, pipelines, first draw, readback, PNG.
    #[arg(long)]
    pub timings: bool,
    /// Also write a RenderDoc capture of the frame that makes the image (every tile of a
    /// supersampled render) to FILE.rdc, atomically. Needs RenderDoc's library
    /// (Debian: librenderdoc).
    #[arg(long, value_name = "FILE.rdc")]
    pub capture: Option<PathBuf>,
}

// `vkcrystal view`.
#[derive(clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub style: Style,
    /// Window size, WIDTHxHEIGHT (or N for NxN).
    #[arg(long, default_value = "1280x720", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Window width in pixels (the height stays --size's unless --height is given).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384), conflicts_with = "size")]
    pub width: Option<u32>,
    /// Window height in pixels.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384), conflicts_with = "size")]
    pub height: Option<u32>,
    /// Present mode (falls back to fifo, with a log line, where unsupported).
    #[arg(long, value_enum, default_value = "fifo")]
    pub present: PresentArg,
    /// Exit after this many frames.
    #[arg(long, value_name = "N")]
    pub exit_after_frames: Option<u64>,
    /// Write the last frame (without the panel) to this PNG at exit (atomically).
    #[arg(long, value_name = "PATH")]
    pub screenshot: Option<PathBuf>,
    /// Start with the panel hidden (h or F1 toggles it).
    #[arg(long)]
    pub hide_panel: bool,
    /// Testing: resize the window programmatically N times (some to 0x0) after the first
    /// frame.
    #[arg(long, value_name = "N", default_value_t = 0, hide = true)]
    pub resize_storm: u32,
    /// Documentation: screenshots include the panel.
    #[arg(long, hide = true)]
    pub screenshot_with_panel: bool,
    /// Load RenderDoc (Debian: librenderdoc) so that c, or the panel's Capture frame
    /// button, writes a RenderDoc capture of the next frame (vkcrystal-<time>.rdc).
    #[arg(long)]
    pub renderdoc: bool,
    /// Testing: request a RenderDoc capture of this frame (1 = the first), as c would.
    #[arg(long, value_name = "N", hide = true, requires = "renderdoc")]
    pub capture_frame: Option<u64>,
    /// Measurement: after the first frame, drag the camera for SECONDS through the mouse's
    /// own handlers, release, report frames/s during the drag and the time to the
    /// full-quality frame, and exit (writing --screenshot of that frame).
    #[arg(long, value_name = "SECONDS", hide = true)]
    pub scripted_drag: Option<f64>,
}

// `vkcrystal batch`.
#[derive(clap::Args)]
pub struct BatchArgs {
    #[command(flatten)]
    pub look: Look,
    /// A jobs file: TOML (`[[job]]` tables of properties) or CSV (a header row of property
    /// names, a row a job).
    #[arg(long, value_name = "FILE")]
    pub jobs: Option<PathBuf>,
    /// A grid axis, KEY=VALUES: `seed=0..1000` (0 to 999), `seed=1..=8`, or a list
    /// `cell_density=2,3.5,5`. Repeatable: every combination (times every job of --jobs).
    #[arg(long = "grid", value_name = "KEY=VALUES")]
    pub grid: Vec<String>,
    /// Output pattern: `{KEY}` is the job's value of property KEY, `{index}` its number;
    /// the extension picks the format, as for `render`. Folders are created.
    #[arg(short, long, value_name = "PATTERN")]
    pub output: String,
    /// Render only shard K of N (jobs whose index is K modulo N). Without it, the shard
    /// comes from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT, or from
    /// JOB_COMPLETION_INDEX with --shard-count.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// The shard count of a Kubernetes Indexed Job (its completions).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub shard_count: Option<u32>,
    #[command(flatten)]
    pub format: Format,
    /// Encoder threads (default: the number of CPUs).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=256))]
    pub encoders: Option<u32>,
    /// List this shard's jobs (index, output, settings) and render nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Write a RenderDoc capture of job N's frame (N as `{index}` counts) beside its image,
    /// with the extension .rdc. Needs RenderDoc's library (Debian: librenderdoc).
    #[arg(long, value_name = "N")]
    pub capture_job: Option<usize>,
}

// `vkcrystal turntable`.
#[derive(clap::Args)]
pub struct TurntableArgs {
    #[command(flatten)]
    pub look: Look,
    /// Output: .gif, .png / .apng (animated PNG), .webp (animated, lossless), or a folder
    /// ending in / (frame-0000.png, ...). Written atomically; its folders are made. `-` writes
    /// the GIF to standard output.
    #[arg(short, long, default_value = "turntable.gif")]
    pub output: PathBuf,
    /// Frames in one turn.
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub fps: u32,
    /// The camera's pitch in degrees (default: the properties' camera_pitch).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_pitch)]
    pub pitch: Option<f32>,
    /// The light turns with the camera (the lighting on screen stays); by default the
    /// crystal turns under a fixed light.
    #[arg(long)]
    pub light_follows_camera: bool,
    /// Leave the background fully transparent.
    #[arg(long)]
    pub transparent_background: bool,
}

// `vkcrystal figures`.
#[derive(clap::Args)]
pub struct FiguresArgs {
    /// The folder (created if missing).
    #[arg(short, long, default_value = "figures")]
    pub output: PathBuf,
    /// Each panel's side in pixels, 64 to 4096: N, or NxN (the panels are square).
    #[arg(long, value_name = "N", default_value_t = 384, value_parser = parse_panel_size)]
    pub size: u32,
    /// Samples per pixel (MSAA): 1 or 4.
    #[arg(long, default_value_t = 4, value_parser = parse_samples)]
    pub samples: u32,
    /// Instead of the report's figures, a strip per key property (the crystal at five of
    /// its values): property-NAME.png and the sheet properties.png.
    #[arg(long)]
    pub properties: bool,
    #[command(flatten)]
    pub gpu: Gpu,
}

// `vkcrystal export`.
#[derive(clap::Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub properties: PropertyArgs,
    /// Output file; written atomically.
    #[arg(short, long, default_value = "crystal.glb")]
    pub output: PathBuf,
    /// Grid segments per icosahedron edge, 4 to 512: about 20 x N² triangles before the
    /// cuts along the ridges.
    #[arg(long, default_value_t = vkcrystal::core::mesh::DEFAULT_DETAIL)]
    pub detail: u32,
    /// Factor on every coordinate (1: the undisplaced sphere has radius 1; STL is read in
    /// millimetres, so --scale 25 makes that radius 25 mm).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f32,
}

// `vkcrystal properties`.
#[derive(clap::Args)]
pub struct PropertiesArgs {
    /// Print a JSON array (one object per property) instead of the table.
    #[arg(long)]
    pub json: bool,
}

// `vkcrystal environment`.
#[derive(clap::Args)]
pub struct EnvironmentArgs {
    /// Output file: .hdr (Radiance RGBE) or .exr (32-bit float). Written atomically; its
    /// folders are made. `-` writes Radiance HDR to standard output.
    #[arg(short, long, default_value = "studio.hdr")]
    pub output: PathBuf,
    /// Width in texels, even (the height is half of it); the built-in map the renderer uses is
    /// this wide by default.
    #[arg(long, value_name = "W", default_value_t = vkcrystal::core::renderer::STUDIO_WIDTH,
          value_parser = clap::value_parser!(u32).range(2..=16384))]
    pub width: u32,
}

// `vkcrystal completions`.
#[derive(clap::Args)]
pub struct CompletionsArgs {
    /// The shell.
    pub shell: clap_complete::Shell,
}

// `vkcrystal man`.
#[derive(clap::Args)]
pub struct ManArgs {
    /// The folder (created if missing); each page is written atomically.
    #[arg(short, long, default_value = "man")]
    pub output: PathBuf,
}

// `vkcrystal info`.
#[derive(clap::Args)]
pub struct InfoArgs {
    #[command(flatten)]
    pub gpu: Gpu,
}

// `vkcrystal bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub look: BenchLook,
    /// Frames to time (after warm-up).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Also time a gem: the same crystal with this preset's optics (for example diamond:
    /// 4 bounces, dispersion on), in the same rounds. Slow on a software rasteriser.
    #[arg(long, value_name = "PRESET")]
    pub gem: Option<String>,
    /// Sweep tessellation (1 to the device limit), resolution (4 sizes up to 1920x1080) and
    /// camera distance; write a CSV and a PNG plot.
    #[arg(long)]
    pub sweep: bool,
    /// Where --sweep writes `bench-sweep.csv` and `bench-sweep.png`.
    #[arg(long, default_value = "docs", requires = "sweep")]
    pub sweep_dir: PathBuf,
    /// Write a RenderDoc capture of the last warm-up round (one frame of every variant, in
    /// the order timed) to FILE.rdc. Needs RenderDoc's library (Debian: librenderdoc);
    /// its layer stays loaded, so the timings are RenderDoc's, not the device's.
    #[arg(long, value_name = "FILE.rdc", conflicts_with = "sweep")]
    pub capture: Option<PathBuf>,
}

pub fn parse_pitch(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(v) if (-89.0..=89.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "'{text}' is not a pitch: use degrees from -89 to 89"
        )),
    }
}

pub fn parse_samples(text: &str) -> Result<u32, String> {
    match text {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("'{text}' is not a sample count: use 1 or 4")),
    }
}

impl Command {
    /// `--validation` after the subcommand; None for the subcommands that make no device.
    pub fn validation(&self) -> Option<bool> {
        let gpu = match self {
            Command::Render(a) => &a.look.style.gpu,
            Command::Batch(a) => &a.look.style.gpu,
            Command::Turntable(a) => &a.look.style.gpu,
            Command::Bench(a) => &a.look.gpu,
            Command::View(a) => &a.style.gpu,
            Command::Figures(a) => &a.gpu,
            Command::Info(a) => &a.gpu,
            Command::Export(_)
            | Command::Environment(_)
            | Command::Presets
            | Command::Properties(_)
            | Command::Completions(_)
            | Command::Man(_) => return None,
        };
        Some(gpu.validation)
    }

    /// The subcommand's name, as typed.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Render(_) => "render",
            Command::View(_) => "view",
            Command::Batch(_) => "batch",
            Command::Turntable(_) => "turntable",
            Command::Figures(_) => "figures",
            Command::Export(_) => "export",
            Command::Environment(_) => "environment",
            Command::Presets => "presets",
            Command::Properties(_) => "properties",
            Command::Completions(_) => "completions",
            Command::Man(_) => "man",
            Command::Info(_) => "info",
            Command::Bench(_) => "bench",
        }
    }
}
