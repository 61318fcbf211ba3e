//! The suite's full table: every task's summary rows, taken from its `suite-<task>` file in
//! the suite's order, into `<out>/suite.md` and into the block of docs/benchmarks.md marked
//! for it (`<out>/../benchmarks.md`, where `--out` is docs/results). Rewritten with the
//! index, from the files present: a task whose file is missing is named as not generated.

use std::path::{Path, PathBuf};

use rl_runner::suite::MARKDOWN_HEAD;

use super::stamp::build_and_date;
use crate::cli::suite::TASKS;

/// The suite table's file name in the output folder.
pub const SUITE_TABLE: &str = "suite.md";
/// The line that opens the block of benchmarks.md that `results` rewrites.
pub const BEGIN: &str = "<!-- the suite table, written by `cargo xtask results`: do not edit -->";
/// The line that closes it.
pub const END: &str = "<!-- end of the suite table -->";

/// The table and, below it, where each task's rows come from; links relative to a page in
/// the folder `to_out` leads from to `out` (`""` in `out` itself, `"results/"` in docs/).
fn block(out: &Path, to_out: &str) -> String {
    let mut rows = String::new();
    let mut sources = Vec::new();
    let mut missing = Vec::new();
    for task in &TASKS {
        let id = format!("suite-{}", task.name);
        let name = format!("{id}.md");
        let Ok(text) = std::fs::read_to_string(out.join(&name)) else {
            missing.push(format!("`{id}`"));
            continue;
        };
        let stamp = build_and_date(&text).map_or("no stamp".to_string(), |(build, date)| {
            format!("build {build}, {date}")
        });
        sources.push(format!("[{name}]({to_out}{name}) ({stamp})"));
        if let Some(start) = text.find(MARKDOWN_HEAD) {
            text[start + MARKDOWN_HEAD.len()..]
                .lines()
                .take_while(|l| l.starts_with("| "))
                .for_each(|l| {
                    rows.push_str(l);
                    rows.push('\n');
                });
        }
    }
    let mut text = format!(
        "{MARKDOWN_HEAD}{rows}\nThe rows of each task's file, written by `cargo xtask results --only \
         suite-<task>`: {}.",
        if sources.is_empty() {
            "none yet".to_string()
        } else {
            sources.join("; ")
        }
    );
    if !missing.is_empty() {
        text.push_str(&format!(
            " Not generated yet: {} (`cargo xtask results --only <id>`).",
            missing.join(", ")
        ));
    }
    text.push('\n');
    text
}

/// `<out>/suite.md`'s text: the table of [`block`] under a heading.
pub fn suite_table_text(out: &Path) -> String {
    format!(
        "# The Cassie suite: every task\n\nWritten by `cargo xtask results` with the index, \
         from the suite's experiments' files in this folder (docs/benchmarks.md has the tasks \
         and how to read the columns).\n\n{}",
        block(out, "")
    )
}

/// `page` (benchmarks.md, in the folder above `out`) with the block between [`BEGIN`] and
/// [`END`] rewritten from the files in `out`; `None` if it has no such block.
pub fn benchmarks_with_table(page: &str, out: &Path) -> Option<String> {
    let (begin, end) = (page.find(BEGIN)?, page.find(END)?);
    (begin < end).then(|| {
        let folder = out
            .file_name()
            .map_or(String::new(), |f| format!("{}/", f.to_string_lossy()));
        format!(
            "{}{BEGIN}\n{}{}",
            &page[..begin],
            block(out, &folder),
            &page[end..]
        )
    })
}

/// Writes `<out>/suite.md`, and the block between [`BEGIN`] and [`END`] of
/// `<out>/../benchmarks.md` where that file has them (the rest of it as it was). Returns the
/// files written.
///
/// # Errors
/// A file that cannot be written.
pub fn write_suite_table(out: &Path) -> rl_core::Result<Vec<PathBuf>> {
    let path = out.join(SUITE_TABLE);
    rl_runner::run_dir::write_file(&path, suite_table_text(out).as_bytes())?;
    let mut written = vec![path];
    let benchmarks = out.parent().map(|d| d.join("benchmarks.md"));
    if let Some(benchmarks) = benchmarks
        && let Ok(page) = std::fs::read_to_string(&benchmarks)
        && let Some(page) = benchmarks_with_table(&page, out)
    {
        rl_runner::run_dir::write_file(&benchmarks, page.as_bytes())?;
        written.push(benchmarks);
    }
    Ok(written)
}
