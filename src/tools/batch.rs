//! Batch renders: a list of jobs (property sets from a TOML or CSV file, a grid of values, or
//! both multiplied), one device and one renderer for all of them, image encoding on worker
//! threads overlapped with rendering. Restartable (outputs that exist and decode are skipped;
//! every write is atomic) and shardable: shard K of N takes the jobs whose index is K modulo
//! N, so that job runners (Slurm arrays, Kubernetes Indexed Jobs, GNU parallel) do the
//! distribution and vkcrystal needs no scheduler of its own.
//!
//! Everything a batch could refuse (a bad value, an unknown placeholder, two jobs writing one
//! file) is found by [`plan`] before any Vulkan work.

use crate::core::params::CrystalParams;
use crate::core::properties::Value;
use crate::error::Error;
use crate::host::headless::{HeadlessOptions, HeadlessRenderer};
use crate::host::output::{self, ImageSpec, Pixels};
use crate::host::target::Precision;
use crate::vk::Device;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The most jobs one batch may hold (a typo in a grid must not plan a billion renders).
pub const MAX_JOBS: usize = 10_000_000;

/// One job's settings: (key, value as text), in order.
pub type Settings = Vec<(String, String)>;

/// One render of a batch.
#[derive(Debug, Clone)]
pub struct Job {
    /// Position in the whole batch (0-based), the same in every shard.
    pub index: usize,
    /// What the job sets over the base properties.
    pub settings: Settings,
    /// The properties it renders.
    pub params: CrystalParams,
    /// Where it writes.
    pub output: PathBuf,
}

/// A slice of a batch: index `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0 to `count` - 1.
    pub index: u32,
    /// How many shards the batch is cut into.
    pub count: u32,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let bad = || {
            Error::Input(format!(
                "--shard {text}: use K/N with 0 <= K < N, e.g. --shard 0/4"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u32 = k.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        Self::new(index, count).map_err(|_| bad())
    }

    /// A shard, checked.
    pub fn new(index: u32, count: u32) -> Result<Self, Error> {
        if count == 0 || index >= count {
            return Err(Error::Input(format!(
                "shard {index} of {count}: the index must be 0 to {}",
                count.saturating_sub(1)
            )));
        }
        Ok(Self { index, count })
    }

    /// Whether job `i` belongs to this shard.
    pub fn takes(&self, i: usize) -> bool {
        i % self.count as usize == self.index as usize
    }
}

/// The shard to render: `--shard` if given, else a Slurm job array
/// (`SLURM_ARRAY_TASK_ID` counted from `SLURM_ARRAY_TASK_MIN`, `SLURM_ARRAY_TASK_COUNT`),
/// else a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`, with the count from
/// `shard_count`), else none (every job). `env` reads a variable.
pub fn shard_from(
    explicit: Option<&str>,
    shard_count: Option<u32>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<Shard>, Error> {
    if let Some(text) = explicit {
        return Shard::parse(text).map(Some);
    }
    let number = |name: &str| -> Result<Option<u32>, Error> {
        match env(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| Error::Input(format!("{name}={v}: not a whole number"))),
        }
    };
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let count = number("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
            Error::Input("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not".into())
        })?;
        let index = id.checked_sub(min).ok_or_else(|| {
            Error::Input(format!(
                "SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"
            ))
        })?;
        return Shard::new(index, count).map(Some);
    }
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let count = shard_count.ok_or_else(|| {
            Error::Input(
                "JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job): pass the job's \
                 completions as --shard-count N"
                    .into(),
            )
        })?;
        return Shard::new(index, count).map(Some);
    }
    if shard_count.is_some() {
        return Err(Error::Input(
            "--shard-count goes with JOB_COMPLETION_INDEX (a Kubernetes Indexed Job); use \
             --shard K/N otherwise"
                .into(),
        ));
    }
    Ok(None)
}

/// Parses one `--grid KEY=VALUES`: `a..b` (whole numbers from a to b - 1), `a..=b` (a to b),
/// or a comma-separated list (`2,3.5,5`; a direction's commas are not possible here, use a
/// jobs file for those).
pub fn parse_grid(text: &str) -> Result<(String, Vec<String>), Error> {
    let bad = |why: &str| Error::Input(format!("--grid {text}: {why}"));
    let (key, spec) = text
        .split_once('=')
        .ok_or_else(|| bad("use KEY=VALUES, e.g. seed=0..100 or cell_density=2,3.5,5"))?;
    let (key, spec) = (key.trim(), spec.trim());
    if crate::core::properties::property(key).is_none() {
        return Err(Error::Input(format!(
            "--grid {text}: {}",
            crate::core::properties::unknown_key_message(key)
        )));
    }
    let range = |inclusive: bool, (a, b): (&str, &str)| -> Result<Vec<String>, Error> {
        let a: i64 = a
            .trim()
            .parse()
            .map_err(|_| bad("a range takes whole numbers"))?;
        let b: i64 = b
            .trim()
            .parse()
            .map_err(|_| bad("a range takes whole numbers"))?;
        let end =
            if inclusive { b.checked_add(1) } else { Some(b) }.ok_or_else(|| bad("too large"))?;
        if end <= a {
            return Err(bad("the range is empty"));
        }
        if (end - a) as u128 > MAX_JOBS as u128 {
            return Err(bad(&format!("more than {MAX_JOBS} values")));
        }
        Ok((a..end).map(|v| v.to_string()).collect())
    };
    let values = if let Some(parts) = spec.split_once("..=") {
        range(true, parts)?
    } else if let Some(parts) = spec.split_once("..") {
        range(false, parts)?
    } else {
        spec.split(',').map(|v| v.trim().to_string()).collect()
    };
    if values.iter().any(String::is_empty) {
        return Err(bad("an empty value"));
    }
    Ok((key.to_string(), values))
}

/// Reads a jobs file: TOML (`[[job]]` tables of properties) or CSV (a header of keys, a row a
/// job; a direction as `"x,y,z"` in quotes).
pub fn read_jobs_file(path: &Path) -> Result<Vec<Settings>, Error> {
    let shown = path.display().to_string();
    let parse = match output::extension_of(path).as_str() {
        "toml" => jobs_from_toml,
        "csv" => jobs_from_csv,
        _ => {
            return Err(Error::Input(format!(
                "{shown}: a jobs file is .toml ([[job]] tables) or .csv (a header of property \
                 names)"
            )))
        }
    };
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, &shown)
}

fn jobs_from_toml(text: &str, origin: &str) -> Result<Vec<Settings>, Error> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::Input(format!("{origin}: {}", e.message())))?;
    let jobs = match table.get("job") {
        Some(toml::Value::Array(jobs)) => jobs,
        _ => {
            return Err(Error::Input(format!(
                "{origin}: no [[job]] tables (each job is a [[job]] table of properties)"
            )))
        }
    };
    if let Some(key) = table.keys().find(|k| *k != "job") {
        return Err(Error::Input(format!(
            "{origin}: '{key}' outside a [[job]] table"
        )));
    }
    jobs.iter()
        .enumerate()
        .map(|(i, job)| {
            let toml::Value::Table(job) = job else {
                return Err(Error::Input(format!(
                    "{origin}: job {}: not a table",
                    i + 1
                )));
            };
            job.iter()
                .map(|(k, v)| {
                    let text = match v {
                        toml::Value::String(s) => s.clone(),
                        toml::Value::Integer(n) => n.to_string(),
                        toml::Value::Float(f) => f.to_string(),
                        toml::Value::Array(items) => items
                            .iter()
                            .map(|x| match x {
                                toml::Value::Integer(n) => Ok(n.to_string()),
                                toml::Value::Float(f) => Ok(f.to_string()),
                                _ => Err(()),
                            })
                            .collect::<Result<Vec<_>, ()>>()
                            .map(|v| v.join(","))
                            .map_err(|_| {
                                Error::Input(format!(
                                    "{origin}: job {}: {k}: list items must be numbers",
                                    i + 1
                                ))
                            })?,
                        other => {
                            return Err(Error::Input(format!(
                                "{origin}: job {}: {k}: unsupported value of type {}",
                                i + 1,
                                other.type_str()
                            )))
                        }
                    };
                    Ok((k.clone(), text))
                })
                .collect()
        })
        .collect()
}

fn jobs_from_csv(text: &str, origin: &str) -> Result<Vec<Settings>, Error> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let bad = |e: csv::Error| Error::Input(format!("{origin}: {e}"));
    let header: Vec<String> = reader
        .headers()
        .map_err(bad)?
        .iter()
        .map(str::to_string)
        .collect();
    if header.iter().all(|h| h.is_empty()) {
        return Err(Error::Input(format!(
            "{origin}: no header row of property names"
        )));
    }
    reader
        .records()
        .map(|record| {
            let record = record.map_err(bad)?;
            Ok(header
                .iter()
                .zip(record.iter())
                .filter(|(_, v)| !v.is_empty())
                .map(|(k, v)| (k.clone(), v.to_string()))
                .collect())
        })
        .collect()
}

/// Every combination of the grid's values (the first axis varies slowest), each over every
/// job of `base_jobs` (or over nothing).
pub fn combine(
    base_jobs: Vec<Settings>,
    grid: &[(String, Vec<String>)],
) -> Result<Vec<Settings>, Error> {
    let mut jobs = if base_jobs.is_empty() {
        vec![Vec::new()]
    } else {
        base_jobs
    };
    for (key, values) in grid {
        if jobs.len().saturating_mul(values.len()) > MAX_JOBS {
            return Err(Error::Input(format!(
                "the batch would hold more than {MAX_JOBS} jobs"
            )));
        }
        jobs = jobs
            .into_iter()
            .flat_map(|job| {
                values.iter().map(move |v| {
                    let mut j = job.clone();
                    j.retain(|(k, _)| k != key);
                    j.push((key.clone(), v.clone()));
                    j
                })
            })
            .collect();
    }
    Ok(jobs)
}

/// The output of a job: `pattern` with `{KEY}` replaced by the job's value of property KEY
/// (its setting as written, or the property's value), `{index}` by the job's index. Refuses
/// unknown placeholders.
pub fn output_of(
    pattern: &str,
    index: usize,
    job: &Settings,
    params: &CrystalParams,
) -> Result<PathBuf, Error> {
    let mut out = String::new();
    let mut rest = pattern;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let close = rest[open..]
            .find('}')
            .ok_or_else(|| Error::Input(format!("-o {pattern}: a '{{' without its '}}'")))?
            + open;
        let name = &rest[open + 1..close];
        let value = if name == "index" {
            index.to_string()
        } else if let Some((_, v)) = job.iter().find(|(k, _)| k == name) {
            v.clone()
        } else {
            params.get(name).ok_or_else(|| {
                Error::Input(format!(
                    "-o {pattern}: {{{name}}} is not a property nor {{index}}"
                ))
            })?
        };
        // A value must not reach into other folders.
        out.push_str(&value.replace(['/', '\\'], "_"));
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    Ok(PathBuf::from(out))
}

/// Checks that the jobs' outputs can be written, as `render`'s is, and makes their folders:
/// the first output of each folder in full (a folder's test is a temporary file made in it),
/// so a batch of many images in few folders costs a few checks.
pub fn check_outputs<'a>(jobs: impl IntoIterator<Item = &'a Job>) -> Result<(), Error> {
    let mut seen = std::collections::HashSet::new();
    for job in jobs {
        if seen.insert(job.output.parent().map(Path::to_path_buf)) {
            output::check_output_path(&job.output)?;
        }
    }
    Ok(())
}

/// Makes the jobs: each setting applied over `base` and checked, each output filled in; two
/// jobs may not write one file. All of it before any Vulkan work.
pub fn plan(base: &CrystalParams, sets: Vec<Settings>, pattern: &str) -> Result<Vec<Job>, Error> {
    let mut seen: HashMap<PathBuf, usize> = HashMap::new();
    let mut jobs = Vec::with_capacity(sets.len());
    for (index, settings) in sets.into_iter().enumerate() {
        let mut params = base.clone();
        for (key, value) in &settings {
            params
                .apply(key, &Value::Text(value.clone()))
                .map_err(|e| {
                    Error::Param(e.at(&format!("job {index} ({})", describe(&settings))))
                })?;
        }
        let output = output_of(pattern, index, &settings, &params)?;
        if let Some(first) = seen.insert(output.clone(), index) {
            return Err(Error::Input(format!(
                "jobs {first} and {index} would both write {}: put the keys that differ \
                 (or {{index}}) in the -o pattern",
                output.display()
            )));
        }
        jobs.push(Job {
            index,
            settings,
            params,
            output,
        });
    }
    Ok(jobs)
}

fn describe(settings: &Settings) -> String {
    settings
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Whether `path` holds a complete image (it decodes): what a restarted batch skips.
pub fn is_complete(path: &Path) -> bool {
    path.is_file()
        && image::ImageReader::open(path)
            .and_then(|r| r.with_guessed_format())
            .map(|r| r.decode().is_ok())
            .unwrap_or(false)
}

/// What a batch did.
#[derive(Debug, Clone, Copy, Default)]
pub struct BatchReport {
    /// Images rendered and written.
    pub rendered: usize,
    /// Jobs skipped: their output was complete already.
    pub skipped: usize,
    /// Seconds from the first render to the last file written.
    pub seconds: f64,
    /// vkcrystal's live GPU allocations and their bytes once the first job had rendered
    /// ([`crate::vk::Device::gpu_memory`]); (0, 0) when nothing rendered.
    pub memory_after_first: (usize, u64),
    /// The same once the last job had rendered: equal to the first in a steady state.
    pub memory_after_last: (usize, u64),
}

impl BatchReport {
    /// Rendered images per second.
    pub fn images_per_second(&self) -> f64 {
        if self.seconds > 0.0 {
            self.rendered as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// Renders `jobs` with one renderer on `device`, encoding on `encoders` worker threads while
/// the next job renders. `options` gives size and look (its precision is set from `spec`);
/// `written` hears of each file once it is in place. Jobs whose output is complete already
/// are skipped. Stops between jobs when interrupted ([`crate::host::interrupt`]).
pub fn run(
    device: &Arc<Device>,
    options: &HeadlessOptions,
    spec: &ImageSpec,
    jobs: &[Job],
    encoders: usize,
    written: impl FnMut(&Job, usize, usize),
) -> Result<BatchReport, Error> {
    run_with(
        device,
        options,
        spec,
        jobs,
        encoders,
        written,
        |_, _| Ok(()),
    )
}

/// As [`run`], calling `around_render(job, true)` before each job's frame is recorded and
/// `around_render(job, false)` once it has completed (before its file is encoded):
/// `batch --capture-job` captures one job's frame there.
pub fn run_with(
    device: &Arc<Device>,
    options: &HeadlessOptions,
    spec: &ImageSpec,
    jobs: &[Job],
    encoders: usize,
    mut written: impl FnMut(&Job, usize, usize),
    mut around_render: impl FnMut(&Job, bool) -> Result<(), Error>,
) -> Result<BatchReport, Error> {
    let options = HeadlessOptions {
        precision: spec.precision(),
        ..*options
    };
    let todo: Vec<&Job> = jobs.iter().filter(|j| !is_complete(&j.output)).collect();
    let mut report = BatchReport {
        skipped: jobs.len() - todo.len(),
        ..Default::default()
    };
    if todo.is_empty() {
        return Ok(report);
    }
    // Before any rendering (the command line checks before its device, too).
    check_outputs(todo.iter().copied())?;
    let start = std::time::Instant::now();
    let mut renderer = HeadlessRenderer::new(device, &options)?;
    let encoders = encoders.max(1);
    let total = todo.len();
    std::thread::scope(|scope| -> Result<(), Error> {
        // Rendered images go to the encoders through a bounded queue (two waiting per
        // encoder at most); results come back on another.
        let (send, receive) = std::sync::mpsc::sync_channel::<(usize, Rendered)>(2 * encoders);
        let receive = std::sync::Arc::new(std::sync::Mutex::new(receive));
        let (done_send, done) = std::sync::mpsc::channel::<(usize, Result<(), Error>)>();
        for _ in 0..encoders {
            let receive = receive.clone();
            let done_send = done_send.clone();
            let spec = *spec;
            let todo = &todo;
            scope.spawn(move || loop {
                let next = receive.lock().unwrap_or_else(|e| e.into_inner()).recv();
                let Ok((i, image)) = next else { break };
                let pixels = match &image {
                    Rendered::Srgb8(im) => Pixels::Srgb8(im),
                    Rendered::Linear(im) => Pixels::Linear(im),
                };
                let result = output::save_image(&todo[i].output, pixels, &spec);
                if done_send.send((i, result)).is_err() {
                    break;
                }
            });
        }
        drop(done_send);
        let mut finished = 0;
        let mut first_error = None;
        let mut collect = |r: (usize, Result<(), Error>), finished: &mut usize| match r {
            (i, Ok(())) => {
                *finished += 1;
                written(todo[i], *finished, total);
            }
            (_, Err(e)) => {
                first_error.get_or_insert(e);
            }
        };
        let mut render_error = None;
        for (i, job) in todo.iter().enumerate() {
            if let Err(e) = crate::host::interrupt::check() {
                render_error = Some(e);
                break;
            }
            if let Err(e) = around_render(job, true) {
                render_error = Some(e);
                break;
            }
            let rendered = renderer.render(&job.params, &options);
            let after = around_render(job, false);
            let rendered = rendered.and_then(|image| after.map(|()| image));
            let live = device.gpu_memory().live();
            if i == 0 {
                report.memory_after_first = live;
            }
            report.memory_after_last = live;
            let image = match rendered {
                Ok(_) if options.precision == Precision::Float16 => {
                    Rendered::Linear(renderer.read_linear())
                }
                Ok(image) => Rendered::Srgb8(image),
                Err(e) => {
                    render_error = Some(e);
                    break;
                }
            };
            if send.send((i, image)).is_err() {
                break;
            }
            while let Ok(r) = done.try_recv() {
                collect(r, &mut finished);
            }
        }
        drop(send);
        for r in done.iter() {
            collect(r, &mut finished);
        }
        report.rendered = finished;
        match render_error.or(first_error) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    })?;
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// A rendered image in the form its file needs.
enum Rendered {
    Srgb8(image::RgbaImage),
    Linear(image::Rgba32FImage),
}
