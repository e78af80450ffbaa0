//! `vkcrystal bench`: median frame times of the crystal against a flat-shaded baseline with the
//! same geometry and pipeline state.

use crate::core::options::Shading;
use crate::core::params::CrystalParams;
use crate::error::Error;
use crate::host::headless::{HeadlessOptions, HeadlessRenderer};
use crate::vk::{vk, Device, QueryPool};
use std::fmt;
use std::sync::Arc;
use std::time::Instant;

/// Frames rendered before timing starts (lavapipe compiles shaders at the first draw).
pub const WARMUP_FRAMES: u32 = 3;

/// One variant's medians.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Median wall-clock ms per frame (record, submit, wait).
    pub wall_ms: f64,
    /// Median GPU ms per frame (timestamps), if the queue has timestamps.
    pub gpu_ms: Option<f64>,
}

/// One frame's pipeline statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Statistics {
    /// Primitives reaching the clipper.
    pub primitives: u64,
    /// Fragment-shader invocations.
    pub fragment_invocations: u64,
}

/// The measured medians. All variants draw the same properties and camera; the crystal, the
/// flat baseline and the reference fragments share the default's adaptive geometry.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// Device name.
    pub device: String,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Timed frames per variant.
    pub frames: u32,
    /// The default quality.
    pub crystal: Timing,
    /// The flat-shaded baseline with the crystal's geometry.
    pub flat: Timing,
    /// `--quality reference`: the original's approach (uniform tessellation, exact noise per
    /// fragment).
    pub reference: Timing,
    /// The reference's fragment stage on the default's geometry.
    pub reference_fragments: Timing,
    /// The crystal's pipeline statistics (shared by the flat baseline and the reference
    /// fragments), where the device has them.
    pub statistics: Option<Statistics>,
    /// The reference's pipeline statistics.
    pub reference_statistics: Option<Statistics>,
    /// The gem variant, where asked for: the same shape with a gem's optics.
    pub gem: Option<Timing>,
    /// The gem's pipeline statistics, where the device has them: the environment's
    /// full-screen draw, then one fragment-shader invocation for each pixel of the crystal's
    /// screen rectangle (each traced once).
    pub gem_statistics: Option<Statistics>,
    gem_ratio: Option<f64>,
    ratio: f64,
    reference_speedup: f64,
    fragment_speedup: f64,
}

impl BenchReport {
    /// How many times longer a crystal frame takes than a flat one: the median over rounds of
    /// crystal / flat, each round timing one frame of each variant back to back (robust to
    /// the load of a shared machine changing during the run).
    pub fn ratio(&self) -> f64 {
        self.ratio
    }

    /// The GPU-timestamp ratio of the medians, if measured.
    pub fn gpu_ratio(&self) -> Option<f64> {
        Some(self.crystal.gpu_ms? / self.flat.gpu_ms?)
    }

    /// How many times faster the default quality is than the reference: the median over
    /// rounds of reference / crystal.
    pub fn reference_speedup(&self) -> f64 {
        self.reference_speedup
    }

    /// How many times faster the default fragment stage makes a frame than the reference's on
    /// the same geometry: the median over rounds of reference fragments / crystal.
    pub fn fragment_speedup(&self) -> f64 {
        self.fragment_speedup
    }

    /// How many times longer the gem variant's frame takes than the crystal's (the report's
    /// model): the median over rounds of gem / crystal, if it ran.
    pub fn gem_ratio(&self) -> Option<f64> {
        self.gem_ratio
    }

    /// One JSON object.
    pub fn to_json(&self) -> String {
        serde_json::json!({
            "device": self.device,
            "width": self.width,
            "height": self.height,
            "frames": self.frames,
            "crystal_ms": self.crystal.wall_ms,
            "flat_ms": self.flat.wall_ms,
            "ratio": self.ratio(),
            "crystal_gpu_ms": self.crystal.gpu_ms,
            "flat_gpu_ms": self.flat.gpu_ms,
            "gpu_ratio": self.gpu_ratio(),
            "reference_ms": self.reference.wall_ms,
            "reference_gpu_ms": self.reference.gpu_ms,
            "reference_speedup": self.reference_speedup(),
            "reference_fragments_ms": self.reference_fragments.wall_ms,
            "reference_fragments_gpu_ms": self.reference_fragments.gpu_ms,
            "fragment_speedup": self.fragment_speedup(),
            "gem_ms": self.gem.map(|t| t.wall_ms),
            "gem_gpu_ms": self.gem.and_then(|t| t.gpu_ms),
            "gem_ratio": self.gem_ratio(),
            "primitives": self.statistics.map(|s| s.primitives),
            "fragment_invocations": self.statistics.map(|s| s.fragment_invocations),
            "reference_primitives": self.reference_statistics.map(|s| s.primitives),
            "reference_fragment_invocations":
                self.reference_statistics.map(|s| s.fragment_invocations),
            "gem_fragment_invocations": self.gem_statistics.map(|s| s.fragment_invocations),
        })
        .to_string()
    }
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} at {}x{}, median of {} frames",
            self.device, self.width, self.height, self.frames
        )?;
        let gpu = |v: Option<f64>| v.map(|v| format!("{v:.2}")).unwrap_or("n/a".into());
        writeln!(f, "                      wall ms   gpu ms")?;
        for (name, t) in [
            ("crystal", self.crystal),
            ("flat", self.flat),
            ("reference", self.reference),
            ("reference fragments", self.reference_fragments),
        ] {
            writeln!(f, "{name:<19} {:>9.2} {:>8}", t.wall_ms, gpu(t.gpu_ms))?;
        }
        if let Some(t) = self.gem {
            writeln!(f, "{:<19} {:>9.2} {:>8}", "gem", t.wall_ms, gpu(t.gpu_ms))?;
        }
        writeln!(
            f,
            "crystal / flat:                   {:.2} (gpu {})",
            self.ratio(),
            gpu(self.gpu_ratio())
        )?;
        writeln!(
            f,
            "reference / crystal:              {:.2}",
            self.reference_speedup()
        )?;
        writeln!(
            f,
            "reference fragments / crystal:    {:.2}",
            self.fragment_speedup()
        )?;
        if let Some(r) = self.gem_ratio() {
            writeln!(f, "gem / crystal:                    {r:.2}")?;
        }
        for (name, s) in [
            ("crystal", self.statistics),
            ("reference", self.reference_statistics),
            ("gem", self.gem_statistics),
        ] {
            if let Some(s) = s {
                writeln!(
                    f,
                    "{name} frame: {} primitives, {} fragment-shader invocations",
                    s.primitives, s.fragment_invocations
                )?;
            }
        }
        Ok(())
    }
}

pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

pub(crate) struct Variant {
    /// The label of its frames' region ("bench: crystal", ...), so that a capture tells the
    /// variants apart.
    label: String,
    renderer: HeadlessRenderer,
    queries: Option<QueryPool>,
    pub(crate) wall: Vec<f64>,
    gpu: Vec<f64>,
}

impl Variant {
    pub(crate) fn new(
        device: &Arc<Device>,
        options: &HeadlessOptions,
        shading: Shading,
        name: &str,
    ) -> Result<Self, Error> {
        let timestamps = device.info().timestamp_valid_bits > 0;
        Ok(Variant {
            label: format!("bench: {name}"),
            renderer: HeadlessRenderer::with_shading(device, options, shading)?,
            queries: if timestamps {
                Some(QueryPool::timestamps(
                    device,
                    &format!("{name} timestamps"),
                    2,
                )?)
            } else {
                None
            },
            wall: Vec::new(),
            gpu: Vec::new(),
        })
    }

    /// Primitives after clipping and fragment-shader invocations of one frame (pipeline
    /// statistics), where the device has them.
    pub(crate) fn statistics(
        &mut self,
        params: &CrystalParams,
        options: &HeadlessOptions,
    ) -> Result<Option<Statistics>, Error> {
        let device = self.renderer.device().clone();
        if !device.info().pipeline_statistics {
            return Ok(None);
        }
        let pool = QueryPool::statistics(
            &device,
            "pipeline statistics",
            1,
            vk::QueryPipelineStatisticFlags::CLIPPING_PRIMITIVES
                | vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS,
        )?;
        self.renderer.render_with(params, options, |rec, begin| {
            if begin {
                rec.reset_queries(&pool);
                rec.begin_query(&pool, 0);
            } else {
                rec.end_query(&pool, 0);
            }
        })?;
        let r = pool.results()?;
        Ok(Some(Statistics {
            primitives: r[0],
            fragment_invocations: r[1],
        }))
    }

    pub(crate) fn frame(
        &mut self,
        params: &CrystalParams,
        options: &HeadlessOptions,
        timed: bool,
    ) -> Result<(), Error> {
        let queries = self.queries.as_ref();
        let start = Instant::now();
        let label = &self.label;
        self.renderer.render_with(params, options, |rec, begin| {
            if begin {
                rec.begin_label(label);
            }
            if let Some(q) = queries {
                if begin {
                    rec.reset_queries(q);
                    rec.write_timestamp(q, 0, vk::PipelineStageFlags2::TOP_OF_PIPE);
                } else {
                    rec.write_timestamp(q, 1, vk::PipelineStageFlags2::BOTTOM_OF_PIPE);
                }
            }
            if !begin {
                rec.end_label();
            }
        })?;
        let wall = start.elapsed().as_secs_f64() * 1e3;
        if timed {
            self.wall.push(wall);
            if let Some(q) = queries {
                let t = q.results()?;
                let period = self.renderer.device().info().timestamp_period as f64;
                self.gpu
                    .push(t[1].wrapping_sub(t[0]) as f64 * period * 1e-6);
            }
        }
        Ok(())
    }
}

/// Renders `frames` timed frames of the crystal, the flat baseline, the reference and the
/// reference fragments, interleaved round by round, and reports the medians. With `gem`
/// (properties with `optics = gem`, for example [`CrystalParams::with_optics_of`] a gem
/// preset), a fifth variant draws those in the same rounds.
pub fn run(
    device: &Arc<Device>,
    params: &CrystalParams,
    options: &HeadlessOptions,
    frames: u32,
    gem: Option<&CrystalParams>,
) -> Result<BenchReport, Error> {
    run_with(device, params, options, frames, gem, |_, _| Ok(()))
}

/// As [`run`], calling `around_round(round, true)` before each round (one frame of every
/// variant, in the order above; the first timed round is [`WARMUP_FRAMES`]) and
/// `around_round(round, false)` once its frames have completed: `bench --capture` captures
/// the last warm-up round there.
pub fn run_with(
    device: &Arc<Device>,
    params: &CrystalParams,
    options: &HeadlessOptions,
    frames: u32,
    gem: Option<&CrystalParams>,
    mut around_round: impl FnMut(u32, bool) -> Result<(), Error>,
) -> Result<BenchReport, Error> {
    let order = [
        Shading::Crystal,
        Shading::Flat,
        Shading::Reference,
        Shading::ReferenceFragments,
    ];
    let mut variants = Vec::new();
    for shading in order {
        variants.push(Variant::new(device, options, shading, shading.name())?);
    }
    let mut gem_variant = match gem {
        Some(_) => Some(Variant::new(device, options, Shading::Crystal, "gem")?),
        None => None,
    };
    for i in 0..(WARMUP_FRAMES + frames) {
        around_round(i, true)?;
        let round = (|| {
            for v in &mut variants {
                v.frame(params, options, i >= WARMUP_FRAMES)?;
            }
            if let (Some(v), Some(gem)) = (&mut gem_variant, gem) {
                v.frame(gem, options, i >= WARMUP_FRAMES)?;
            }
            Ok::<_, Error>(())
        })();
        // The hook hears of the round's end even when it failed (a capture is closed).
        let after = around_round(i, false);
        round?;
        after?;
    }
    let statistics = variants[0].statistics(params, options)?;
    let reference_statistics = variants[2].statistics(params, options)?;
    let gem_statistics = match (&mut gem_variant, gem) {
        (Some(v), Some(gem)) => v.statistics(gem, options)?,
        _ => None,
    };
    let timing = |v: &Variant| Timing {
        wall_ms: median(v.wall.clone()),
        gpu_ms: (!v.gpu.is_empty()).then(|| median(v.gpu.clone())),
    };
    let paired =
        |a: &Variant, b: &Variant| median(a.wall.iter().zip(&b.wall).map(|(a, b)| a / b).collect());
    let [crystal, flat, reference, fragments] = &variants[..] else {
        unreachable!("four variants")
    };
    Ok(BenchReport {
        device: device.info().name.clone(),
        width: options.width,
        height: options.height,
        frames,
        crystal: timing(crystal),
        flat: timing(flat),
        reference: timing(reference),
        reference_fragments: timing(fragments),
        statistics,
        reference_statistics,
        gem: gem_variant.as_ref().map(timing),
        gem_statistics,
        gem_ratio: gem_variant.as_ref().map(|g| paired(g, crystal)),
        ratio: paired(crystal, flat),
        reference_speedup: paired(reference, crystal),
        fragment_speedup: paired(fragments, crystal),
    })
}
