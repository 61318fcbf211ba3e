//! `plot`: the figures and summary of CSV files that `train` (progress.csv) or `compare`
//! (curves.csv) wrote, pooled.

use std::path::{Path, PathBuf};

use rl_runner::run_dir::{ensure_writable, write_file};
use rl_runner::{CurvePoint, EnvCatalog};

use crate::cli::output::say;

/// Reads every file; when runs of the same algorithm and seed come from several files, each
/// file's points are labelled with its run directory, so that they are told apart rather than
/// merged.
///
/// # Errors
/// An unreadable file or one of another format.
pub fn read_pooled(files: &[PathBuf]) -> rl_core::Result<Vec<CurvePoint>> {
    let mut per_file = Vec::new();
    for path in files {
        per_file.push((path, rl_runner::progress::read_csv(path, "")?));
    }
    let clash = per_file.iter().enumerate().any(|(i, (_, a))| {
        per_file[i + 1..].iter().any(|(_, b)| {
            a.iter().any(|p| {
                b.iter()
                    .any(|q| (p.algorithm, p.seed) == (q.algorithm, q.seed))
            })
        })
    });
    let mut points = Vec::new();
    for (path, mut file_points) in per_file {
        if clash {
            let label = run_label(path);
            file_points.iter_mut().for_each(|p| p.run = label.clone());
        }
        points.extend(file_points);
    }
    Ok(points)
}

/// A file's run: its directory's name (the file's own name when it has none).
fn run_label(path: &Path) -> String {
    let dir = path.parent().and_then(Path::file_name);
    dir.or_else(|| path.file_name()).map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// `plot`.
///
/// # Errors
/// As [`read_pooled`]; a figure or the summary that cannot be written.
pub fn plot(
    catalog: &EnvCatalog,
    files: &[PathBuf],
    out: &Path,
    title: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let points = read_pooled(files)?;
    ensure_writable(out)?;
    let figures = out.with_extension("study.svg");
    if points.iter().any(|p| p.eval.is_some()) {
        super::plot_eval_curves(&points, title, out)?;
        say!("evaluation curves written to {}", out.display());
    }
    super::plot_study_figures(&points, title, &figures)?;
    say!("study figures written to {}", figures.display());
    let entry = points.first().and_then(|p| catalog.get(&p.env).ok());
    let table = rl_runner::summary::markdown(
        &rl_runner::summary::summarize(&points),
        entry.map_or(&[], |e| e.metrics()),
        entry.and_then(|e| e.success()).map(|s| s.label),
    );
    let summary_path = out.with_extension("summary.md");
    write_file(&summary_path, table.as_bytes())?;
    say!("{table}summary written to {}", summary_path.display());
    Ok(())
}
