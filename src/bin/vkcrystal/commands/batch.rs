//! `vkcrystal batch`: the jobs of a file and a grid, this shard's share, rendered on one
//! device with encoding overlapped, or listed (`--dry-run`).

use crate::capture::Capture;
use crate::cli::BatchArgs;
use crate::context::{options_of, params_of, with_context};
use crate::progress::Progress;
use crate::stdout::say;
use vkcrystal::Error;

/// Runs the subcommand.
pub fn run(args: BatchArgs, validation: bool) -> Result<(), Error> {
    let BatchArgs {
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
    } = args;
    use vkcrystal::tools::batch;
    // Everything is checked before any Vulkan work.
    let base = params_of(&look.style)?;
    let spec = format.spec(std::path::Path::new(&output))?;
    let file_jobs = match &jobs {
        // Any failure to read or parse the file is bad input, named by its option.
        Some(path) => batch::read_jobs_file(path).map_err(|e| match e {
            Error::Io { .. } | Error::Input(_) => Error::Input(format!("--jobs {e}")),
            other => other,
        })?,
        None => Vec::new(),
    };
    let axes = grid
        .iter()
        .map(|g| batch::parse_grid(g))
        .collect::<Result<Vec<_>, _>>()?;
    let all = batch::plan(&base, batch::combine(file_jobs, &axes)?, &output)?;
    let total = all.len();
    // A key of the jobs or the grid that no job's optics reads is said, not dropped in silence.
    let mut keys: Vec<&str> = all
        .iter()
        .flat_map(|j| j.settings.iter().map(|(k, _)| k.as_str()))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    for key in keys {
        let ignored = all
            .iter()
            .filter(|j| j.settings.iter().any(|(k, _)| k == key))
            .all(|j| vkcrystal::core::properties::ignored_under(key, j.params.optics));
        if ignored {
            eprintln!(
                "vkcrystal: warning: {key} (from the jobs or the grid) has no effect with the \
                 jobs' optics; it is ignored"
            );
        }
    }
    let shard = batch::shard_from(shard.as_deref(), shard_count, |v| std::env::var(v).ok())?;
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
            say!(
                "{}\t{}\t{}",
                job.index,
                job.output.display(),
                settings.join(" ")
            )?;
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
            let capture = Capture::new(&job.output.with_extension("rdc"))?;
            Some((n, capture))
        }
    };
    // The first failure to print a finished job's path (the batch goes on: a reader that
    // goes away ends only the printing).
    let mut printed = Ok(());
    // Every output can be written (its folders made) before any Vulkan work.
    batch::check_outputs(&mine)?;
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
                if printed.is_ok() {
                    printed = say!("{}", job.output.display());
                }
                progress.set(done as u64, of as u64);
            },
            |job, starting| match &capture {
                Some((n, capture)) if *n == job.index => {
                    capture.around(starting, &format!("vkcrystal batch job {n}"))
                }
                _ => Ok(()),
            },
        )
    })?;
    printed?;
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
