//! The summary table of a comparison: per algorithm, mean +- std across seeds of the final
//! returns and of the env steps and wall time to the first evaluation that stands.

use std::fmt::Write;

use crate::experiment::{Algorithm, CurvePoint};

/// Mean and (population) standard deviation; NaN for no values.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// One algorithm's row.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Seeds with at least one iteration.
    pub seeds: Vec<u64>,
    /// Per seed: the last iteration's exploring return (`AverageReturn`).
    pub final_exploring_return: Vec<f64>,
    /// Per seed: the last evaluation's mean-action return.
    pub final_eval_return: Vec<f64>,
    /// Per seed: the last evaluation's fraction of full-length episodes.
    pub final_full_length: Vec<f64>,
    /// Per seed: the last evaluation's mean height error (NaN off Cassie).
    pub final_height_error: Vec<f64>,
    /// Per seed that stood: env steps and wall seconds at its first standing evaluation.
    pub first_standing: Vec<(u64, usize, f64)>,
    /// Per seed: env steps and wall seconds at the end.
    pub totals: Vec<(usize, f64)>,
}

/// The rows of `points`, one per algorithm in order of appearance.
pub fn summarize(points: &[CurvePoint]) -> Vec<SummaryRow> {
    let mut algorithms: Vec<Algorithm> = Vec::new();
    for p in points {
        if !algorithms.contains(&p.algorithm) {
            algorithms.push(p.algorithm);
        }
    }
    algorithms
        .into_iter()
        .map(|algorithm| {
            let mut row = SummaryRow {
                algorithm,
                seeds: Vec::new(),
                final_exploring_return: Vec::new(),
                final_eval_return: Vec::new(),
                final_full_length: Vec::new(),
                final_height_error: Vec::new(),
                first_standing: Vec::new(),
                totals: Vec::new(),
            };
            for p in points.iter().filter(|p| p.algorithm == algorithm) {
                if !row.seeds.contains(&p.seed) {
                    row.seeds.push(p.seed);
                }
            }
            for &seed in &row.seeds {
                let run: Vec<&CurvePoint> = points
                    .iter()
                    .filter(|p| p.algorithm == algorithm && p.seed == seed)
                    .collect();
                let last = run.last().expect("a seed has points");
                row.final_exploring_return.push(last.stats.average_return);
                row.totals
                    .push((last.stats.total_env_steps, last.stats.wall_time));
                if let Some(e) = run.iter().rev().find(|p| p.eval_return.is_finite()) {
                    row.final_eval_return.push(e.eval_return);
                    row.final_full_length.push(e.eval_full_length_fraction);
                    row.final_height_error.push(e.eval_height_error);
                }
                if let Some(s) = run.iter().find(|p| p.eval_stands) {
                    row.first_standing
                        .push((seed, s.stats.total_env_steps, s.stats.wall_time));
                }
            }
            row
        })
        .collect()
}

fn cell(values: &[f64], decimals: usize) -> String {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.is_empty() {
        return "-".into();
    }
    let (m, s) = mean_std(&finite);
    format!("{m:.decimals$} +- {s:.decimals$}")
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[SummaryRow]) -> String {
    let mut out = String::from(
        "| algorithm | seeds | final exploring return | final eval return | full-length episodes | height error (m) | seeds standing | env steps to first standing | wall s to first standing | env steps/s |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let steps: Vec<f64> = r.first_standing.iter().map(|s| s.1 as f64).collect();
        let wall: Vec<f64> = r.first_standing.iter().map(|s| s.2).collect();
        let rate: Vec<f64> = r.totals.iter().map(|(s, w)| *s as f64 / w).collect();
        let _ = writeln!(
            out,
            "| {:?} | {} | {} | {} | {} | {} | {}/{} | {} | {} | {} |",
            r.algorithm,
            r.seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(","),
            cell(&r.final_exploring_return, 1),
            cell(&r.final_eval_return, 1),
            cell(&r.final_full_length, 2),
            cell(&r.final_height_error, 4),
            r.first_standing.len(),
            r.seeds.len(),
            cell(&steps, 0),
            cell(&wall, 1),
            cell(&rate, 0),
        );
    }
    out
}
