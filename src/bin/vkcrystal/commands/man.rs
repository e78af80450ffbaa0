//! `vkcrystal man`: the man pages, from clap's definitions.

use crate::cli::{long_version, Cli, ManArgs};
use crate::stdout::say;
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
        say!("{}", path.display())?;
    }
    Ok(())
}
