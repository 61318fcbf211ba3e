//! docs/results/README.md: the index of the generated files. Every experiment, the build
//! and date of its file (or that it has none yet) and the docs page that reads it; rewritten
//! from the files present after each experiment `results` writes, so it lists what is there,
//! not only what ran this time.

use std::path::{Path, PathBuf};

use super::stamp::build_and_date;
use crate::cli::experiments::EXPERIMENTS;

/// The index's file name in the output folder.
pub const INDEX: &str = "README.md";

/// Writes `<out>/README.md`, [`index_text`].
pub fn write_index(out: &Path) -> rl_core::Result<PathBuf> {
    let path = out.join(INDEX);
    rl_runner::run_dir::write_file(&path, index_text(out).as_bytes())?;
    Ok(path)
}

/// The index of the experiments' files in `out`.
pub fn index_text(out: &Path) -> String {
    let mut text = String::from(
        "# The generated results\n\n\
         Every file here is written by `cargo xtask results` (docs/results.md says how), and\n\
         this index with them: each experiment, the build and the date that made its file,\n\
         and the page that reads its tables. An experiment with no file has not been run yet.\n\
         The suite's full table, from the `suite-*` files: [suite.md](suite.md).\n\n\
         | experiment | what it runs | generated | read in |\n|---|---|---|---|\n",
    );
    for experiment in &EXPERIMENTS {
        let name = format!("{}.md", experiment.id);
        let file = std::fs::read_to_string(out.join(&name)).ok();
        let generated = match file.as_deref().and_then(build_and_date) {
            Some((build, date)) => format!("[{name}]({name}): build {build}, {date}"),
            None if file.is_some() => format!("[{name}]({name}): no stamp"),
            None => "not yet".to_string(),
        };
        text.push_str(&format!(
            "| `{}` | {} | {generated} | [{}](../{}) |\n",
            experiment.id, experiment.title, experiment.page, experiment.page
        ));
    }
    text
}
