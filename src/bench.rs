//! `vkcrystal bench`: median frame times of the crystal against a flat-shaded baseline with the
//! same geometry and pipeline state.

use crate::crystal::Shading;
use crate::error::Error;
use crate::headless::{HeadlessRenderer, RenderOptions};
use crate::params::CrystalParams;
use crate::vk::{vk, Device, QueryPool};
use std::fmt;
use std::sync::Arc;
use std::time::Instant;

/// Frames rendered before timing starts (lavapipe compiles shaders at the first draw).
pub const WARMUP_FRAMES: u32 = 3;

/// The measured medians.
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
    /// Median wall-clock ms per crystal frame (record, submit, wait).
    pub crystal_ms: f64,
    /// Median wall-clock ms per flat frame.
    pub flat_ms: f64,
    /// Median GPU ms per crystal frame (timestamps), if the queue has timestamps.
    pub crystal_gpu_ms: Option<f64>,
    /// Median GPU ms per flat frame.
    pub flat_gpu_ms: Option<f64>,
    /// Median wall-clock ms per `--quality reference` frame.
    pub reference_ms: f64,
    /// Median GPU ms per reference frame.
    pub reference_gpu_ms: Option<f64>,
    /// One crystal frame's primitives after clipping and fragment-shader invocations (pipeline
    /// statistics; all three variants draw the same geometry), where the device has them.
    pub statistics: Option<(u64, u64)>,
    ratio: f64,
    reference_speedup: f64,
}

impl BenchReport {
    /// How many times longer a crystal frame takes than a flat one: the median over rounds of
    /// crystal / flat, each round timing one frame of each variant back to back (robust to
    /// the load of a shared machine changing during the run).
    pub fn ratio(&self) -> f64 {
        self.ratio
    }

    /// The GPU-timestamp ratio, if measured.
    pub fn gpu_ratio(&self) -> Option<f64> {
        Some(self.crystal_gpu_ms? / self.flat_gpu_ms?)
    }

    /// How many times faster the default quality is than the reference: the median over
    /// rounds of reference / crystal.
    pub fn reference_speedup(&self) -> f64 {
        self.reference_speedup
    }

    /// One JSON object.
    pub fn to_json(&self) -> String {
        serde_json::json!({
            "device": self.device,
            "width": self.width,
            "height": self.height,
            "frames": self.frames,
            "crystal_ms": self.crystal_ms,
            "flat_ms": self.flat_ms,
            "ratio": self.ratio(),
            "crystal_gpu_ms": self.crystal_gpu_ms,
            "flat_gpu_ms": self.flat_gpu_ms,
            "gpu_ratio": self.gpu_ratio(),
            "reference_ms": self.reference_ms,
            "reference_gpu_ms": self.reference_gpu_ms,
            "reference_speedup": self.reference_speedup(),
            "primitives": self.statistics.map(|s| s.0),
            "fragment_invocations": self.statistics.map(|s| s.1),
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
        writeln!(f, "            wall ms   gpu ms")?;
        let row = |f: &mut fmt::Formatter<'_>, name: &str, wall: f64, g: Option<f64>| {
            writeln!(f, "{name:<9} {wall:>9.2} {:>8}", gpu(g))
        };
        row(f, "crystal", self.crystal_ms, self.crystal_gpu_ms)?;
        row(f, "flat", self.flat_ms, self.flat_gpu_ms)?;
        row(f, "reference", self.reference_ms, self.reference_gpu_ms)?;
        writeln!(
            f,
            "crystal / flat:      {:.2} (gpu {})",
            self.ratio(),
            gpu(self.gpu_ratio())
        )?;
        writeln!(f, "reference / crystal: {:.2}", self.reference_speedup())?;
        if let Some((primitives, fragments)) = self.statistics {
            writeln!(
                f,
                "per frame: {primitives} primitives, {fragments} fragment-shader invocations"
            )?;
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
    renderer: HeadlessRenderer,
    queries: Option<QueryPool>,
    pub(crate) wall: Vec<f64>,
    gpu: Vec<f64>,
}

impl Variant {
    pub(crate) fn new(
        device: &Arc<Device>,
        options: &RenderOptions,
        shading: Shading,
        name: &str,
    ) -> Result<Self, Error> {
        let timestamps = device.info().timestamp_valid_bits > 0;
        Ok(Variant {
            renderer: HeadlessRenderer::new(device, options, shading)?,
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
        options: &RenderOptions,
    ) -> Result<Option<(u64, u64)>, Error> {
        let device = self.renderer.device().clone();
        if !device.info().pipeline_statistics {
            return Ok(None);
        }
        let pool = QueryPool::statistics(
            &device,
            "sweep statistics",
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
        Ok(Some((r[0], r[1])))
    }

    pub(crate) fn frame(
        &mut self,
        params: &CrystalParams,
        options: &RenderOptions,
        timed: bool,
    ) -> Result<(), Error> {
        let queries = self.queries.as_ref();
        let start = Instant::now();
        self.renderer.render_with(params, options, |rec, begin| {
            if let Some(q) = queries {
                if begin {
                    rec.reset_queries(q);
                    rec.write_timestamp(q, 0, vk::PipelineStageFlags2::TOP_OF_PIPE);
                } else {
                    rec.write_timestamp(q, 1, vk::PipelineStageFlags2::BOTTOM_OF_PIPE);
                }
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

/// Renders `frames` timed frames of the crystal and of the flat baseline, interleaved, and
/// reports the medians.
pub fn run(
    device: &Arc<Device>,
    params: &CrystalParams,
    options: &RenderOptions,
    frames: u32,
) -> Result<BenchReport, Error> {
    let mut variants = Vec::new();
    for (shading, name) in [
        (Shading::Crystal, "crystal"),
        (Shading::Flat, "flat"),
        (Shading::Reference, "reference"),
    ] {
        variants.push(Variant::new(device, options, shading, name)?);
    }
    for i in 0..(WARMUP_FRAMES + frames) {
        for v in &mut variants {
            v.frame(params, options, i >= WARMUP_FRAMES)?;
        }
    }
    let reference = variants.pop().expect("three variants");
    let flat = variants.pop().expect("three variants");
    let mut crystal = variants.pop().expect("three variants");
    let statistics = crystal.statistics(params, options)?;
    let gpu = |v: &Variant| (!v.gpu.is_empty()).then(|| median(v.gpu.clone()));
    let paired =
        |a: &Variant, b: &Variant| median(a.wall.iter().zip(&b.wall).map(|(a, b)| a / b).collect());
    let ratio = paired(&crystal, &flat);
    let reference_speedup = paired(&reference, &crystal);
    Ok(BenchReport {
        device: device.info().name.clone(),
        width: options.width,
        height: options.height,
        frames,
        crystal_gpu_ms: gpu(&crystal),
        flat_gpu_ms: gpu(&flat),
        reference_gpu_ms: gpu(&reference),
        crystal_ms: median(crystal.wall),
        flat_ms: median(flat.wall),
        ratio,
        reference_speedup,
        reference_ms: median(reference.wall),
        statistics,
    })
}
