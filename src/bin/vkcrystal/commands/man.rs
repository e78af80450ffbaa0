//! `vkcrystal man`: the man pages, from clap's definitions: clap_mangen's name, description,
//! options and subcommands, with a synopsis of this module's own (every option with its value,
//! only the options the page's command takes) and the sections clap knows nothing of: EXIT
//! STATUS, ENVIRONMENT and EXAMPLES.

use crate::cli::{Cli, ManArgs};
use crate::stdout::say;
use roff::{bold, italic, roman, Inline, Roff};
use vkcrystal::host::output;
use vkcrystal::Error;

/// `vkcrystal man`: vkcrystal.1 and one page per subcommand, each written atomically.
pub fn run(args: ManArgs) -> Result<(), Error> {
    let dir: &std::path::Path = &args.output;
    std::fs::create_dir_all(dir).map_err(|source| {
        Error::Input(format!(
            "{}: cannot create the folder: {source}",
            dir.display()
        ))
    })?;
    for (file, text) in pages() {
        let path = dir.join(&file);
        output::write_bytes_atomic(&path, text.as_bytes())?;
        say!("{}", path.display())?;
    }
    Ok(())
}

/// Every page: its file name and its roff text.
pub fn pages() -> Vec<(String, String)> {
    // `vkcrystal help` works, but has no page of its own to refer to.
    let mut command = <Cli as clap::CommandFactory>::command().disable_help_subcommand(true);
    command.build();
    let mut pages = vec![("vkcrystal.1".to_string(), page(&command, "vkcrystal", None))];
    for sub in command.get_subcommands().filter(|c| !c.is_hide_set()) {
        let name = format!("vkcrystal-{}", sub.get_name());
        // A subcommand has no --version of its own: the page says only what it takes.
        let renamed = sub
            .clone()
            .name(Box::leak(name.clone().into_boxed_str()) as &'static str)
            .version(None::<&str>)
            .long_version(None::<&str>)
            .disable_version_flag(true);
        pages.push((
            format!("{name}.1"),
            page(
                &renamed,
                &format!("vkcrystal {}", sub.get_name()),
                Some(sub.get_name()),
            ),
        ));
    }
    pages
}

/// One page: clap_mangen's, its synopsis replaced by [`synopsis`], the sections of
/// [`closing_sections`] before its VERSION (or at its end).
fn page(command: &clap::Command, typed: &str, subcommand: Option<&str>) -> String {
    let mut text = Vec::new();
    clap_mangen::Man::new(command.clone())
        .render(&mut text)
        .expect("a page renders into memory");
    let text = String::from_utf8(text).expect("clap_mangen writes UTF-8");
    let mut sections: Vec<String> = Vec::new();
    for line in text.split_inclusive('\n') {
        match sections.last_mut() {
            Some(last) if !line.starts_with(".SH ") => last.push_str(line),
            _ => sections.push(line.to_string()),
        }
    }
    let mut out = String::new();
    let closing = closing_sections(subcommand);
    let mut closed = false;
    for section in sections {
        if section.starts_with(".SH SYNOPSIS") {
            out += &synopsis(command, typed);
            continue;
        }
        if section.starts_with(".SH VERSION") && !closed {
            out += &closing;
            closed = true;
        }
        out += &section;
    }
    if !closed {
        out += &closing;
    }
    out
}

/// The synopsis as the command is typed (`vkcrystal render`), every option the command takes
/// with its value (`--width W`, `--geometry tessellated|mesh`), `...` where it repeats.
fn synopsis(command: &clap::Command, typed: &str) -> String {
    let mut line: Vec<Inline> = vec![bold(typed)];
    for arg in command.get_arguments().filter(|a| !a.is_hide_set()) {
        line.push(roman(" "));
        let value = || {
            let names: Vec<String> = match arg.get_value_names() {
                Some(names) => names.iter().map(|n| n.to_string()).collect(),
                None => vec![arg.get_id().as_str().to_uppercase()],
            };
            let possible: Vec<String> = arg
                .get_possible_values()
                .iter()
                .filter(|v| !v.is_hide_set())
                .map(|v| v.get_name().to_string())
                .collect();
            if possible.is_empty() || arg.is_hide_possible_values_set() {
                names.join(" ")
            } else {
                possible.join("|")
            }
        };
        let repeats = matches!(arg.get_action(), clap::ArgAction::Append);
        if arg.is_positional() {
            let v = value();
            line.push(if arg.is_required_set() {
                italic(v)
            } else {
                roman(format!("[{v}]"))
            });
            continue;
        }
        line.push(roman("["));
        let mut flags = Vec::new();
        if let Some(short) = arg.get_short() {
            flags.push(format!("-{short}"));
        }
        if let Some(long) = arg.get_long() {
            flags.push(format!("--{long}"));
        }
        for (i, flag) in flags.iter().enumerate() {
            if i > 0 {
                line.push(roman("|"));
            }
            line.push(bold(flag.as_str()));
        }
        if arg.get_action().takes_values() {
            line.push(roman(" "));
            line.push(italic(value()));
        }
        line.push(roman("]"));
        if repeats {
            line.push(roman("..."));
        }
    }
    if command.has_subcommands() {
        line.push(roman(" "));
        line.push(italic("COMMAND"));
        line.push(roman(" [OPTIONS]"));
    }
    Roff::new().control("SH", ["SYNOPSIS"]).text(line).to_roff()
}

/// Where the page's command makes a Vulkan device.
fn makes_a_device(subcommand: Option<&str>) -> bool {
    matches!(
        subcommand,
        None | Some("render" | "view" | "batch" | "turntable" | "figures" | "info" | "bench")
    )
}

/// EXIT STATUS, ENVIRONMENT and EXAMPLES for the page of `subcommand` (`None`: vkcrystal.1).
fn closing_sections(subcommand: Option<&str>) -> String {
    let mut roff = Roff::new();
    roff.control("SH", ["EXIT STATUS"]);
    let mut statuses = vec![
        ("0", "Done."),
        (
            "1",
            "A failure at run time (no Vulkan driver, a device lost, a GPU wait past its \
             bound, a file that could not be written), with advice.",
        ),
        (
            "2",
            "Bad input: an option, a property, a preset, a jobs or environment file that \
             cannot be used, named in the message; checked before any Vulkan work.",
        ),
    ];
    if subcommand != Some("view") {
        statuses.push((
            "130, 143",
            "Interrupted by Ctrl-C (SIGINT) or SIGTERM: the file in progress is not \
             written; the message says what was written before it.",
        ));
    } else {
        statuses.push((
            "0",
            "Also when ended by Ctrl-C or SIGTERM: the viewer closes normally.",
        ));
    }
    for (code, meaning) in statuses {
        roff.control("TP", [])
            .text([bold(code)])
            .text([roman(meaning)]);
    }

    roff.control("SH", ["ENVIRONMENT"]);
    let mut variables: Vec<(&str, &str)> = Vec::new();
    if makes_a_device(subcommand) {
        variables.extend([
            (
                "VK_DRIVER_FILES, VK_ICD_FILENAMES",
                "The Vulkan loader's choice of drivers (for example Mesa's lavapipe: \
                 /usr/share/vulkan/icd.d/lvp_icd.x86_64.json).",
            ),
            (
                "VKCRYSTAL_DEVICE",
                "Picks the first device whose name contains this text (otherwise discrete, \
                 then integrated, virtual, CPU).",
            ),
            (
                "VKCRYSTAL_GPU_TIMEOUT",
                "The bound, in seconds, of every wait for the GPU; a wait past it fails \
                 (exit 1) naming the work.",
            ),
            (
                "VKCRYSTAL_PIPELINE_CACHE",
                "off: keep no pipeline cache (by default it lives under \
                 $XDG_CACHE_HOME/vkcrystal, or ~/.cache/vkcrystal).",
            ),
        ]);
    }
    if matches!(
        subcommand,
        None | Some("render" | "batch" | "bench" | "view")
    ) {
        variables.push((
            "VKCRYSTAL_RENDERDOC",
            "The path of librenderdoc.so for frame captures, where it is not on the \
             library path.",
        ));
    }
    if matches!(subcommand, None | Some("view")) {
        variables.push((
            "DISPLAY, WAYLAND_DISPLAY",
            "The display the viewer opens its window on.",
        ));
    }
    if matches!(subcommand, None | Some("batch")) {
        variables.push((
            "SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT, \
             JOB_COMPLETION_INDEX",
            "Without --shard, a Slurm job array's task or a Kubernetes Indexed Job's index \
             picks the shard.",
        ));
    }
    variables.extend([
        (
            "RUST_LOG",
            "What is logged to standard error (default: warn; for example info or debug).",
        ),
        ("NO_COLOR", "Set to anything: log messages without colour."),
    ]);
    for (name, meaning) in variables {
        roff.control("TP", [])
            .text([bold(name)])
            .text([roman(meaning)]);
    }

    roff.control("SH", ["EXAMPLES"]);
    for (example, what) in examples(subcommand) {
        roff.control("TP", [])
            .text([bold(example)])
            .text([roman(what)]);
    }
    roff.to_roff()
}

/// A page's examples: each a command and what it does.
fn examples(subcommand: Option<&str>) -> Vec<(&'static str, &'static str)> {
    match subcommand {
        None => vec![
            (
                "vkcrystal render -o crystal.png",
                "The default crystal at 1024x1024.",
            ),
            (
                "vkcrystal view --preset amethyst",
                "The viewer, with a preset.",
            ),
            ("vkcrystal presets", "The built-in presets."),
        ],
        Some("render") => vec![
            (
                "vkcrystal render -o crystal.png",
                "The default crystal at 1024x1024.",
            ),
            (
                "vkcrystal render --preset diamond --width 512 --height 512 -o diamond.png",
                "A gem preset at 512x512.",
            ),
            (
                "vkcrystal render --set displacement=0.8 --set seed=3 -o spiky.exr",
                "Two properties changed, as linear OpenEXR.",
            ),
        ],
        Some("view") => vec![
            ("vkcrystal view", "The default crystal in a window."),
            (
                "vkcrystal view --preset my.toml",
                "A preset file, reloaded when it changes.",
            ),
        ],
        Some("batch") => vec![
            (
                "vkcrystal batch --grid seed=0..8 -o out/{index}.png",
                "Eight seeds, one image each.",
            ),
            (
                "vkcrystal batch --jobs jobs.toml --shard 0/4 -o out/{index}.png",
                "The first of four shards of a jobs file.",
            ),
        ],
        Some("turntable") => vec![(
            "vkcrystal turntable --frames 60 -o spin.gif",
            "One turn in 60 frames.",
        )],
        Some("figures") => vec![("vkcrystal figures -o figures", "The report's figures.")],
        Some("export") => vec![(
            "vkcrystal export --preset quartz -o quartz.glb",
            "The crystal as a glTF mesh.",
        )],
        Some("environment") => vec![(
            "vkcrystal environment -o studio.hdr",
            "The built-in studio as Radiance HDR, for --set environment=studio.hdr.",
        )],
        Some("presets") => vec![("vkcrystal presets", "The built-in presets, one a line.")],
        Some("properties") => vec![("vkcrystal properties --json", "Every property as JSON.")],
        Some("completions") => vec![(
            "vkcrystal completions bash > ~/.local/share/bash-completion/completions/vkcrystal",
            "Completions for bash.",
        )],
        Some("man") => vec![("vkcrystal man -o man", "These pages, into man/.")],
        Some("info") => vec![("vkcrystal info", "The device, its driver and limits.")],
        Some("bench") => vec![
            (
                "vkcrystal bench --width 256 --height 256 --frames 10",
                "Frame times at 256x256.",
            ),
            (
                "vkcrystal bench --gem diamond --json",
                "A gem beside the crystal, as JSON.",
            ),
        ],
        Some(_) => Vec::new(),
    }
}
