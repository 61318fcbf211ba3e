//! The summary table of a comparison: per algorithm, mean +- std across seeds of the final
//! returns and of the env steps and wall time to the first evaluation that succeeds (by the
//! env's criterion, e.g. Cassie stands).

use std::fmt::Write;

use crate::Algorithm;
use crate::curve::CurvePoint;
use crate::evaluation::Metric;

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
    /// The run label when runs of the same algorithm and seed come from several places
    /// ([`CurvePoint::run`]; empty otherwise).
    pub run: String,
    /// Seeds with at least one iteration.
    pub seeds: Vec<u64>,
    /// Per seed: the last iteration's exploring return (`AverageReturn`).
    pub final_exploring_return: Vec<f64>,
    /// Per seed: the last evaluation's mean-action return.
    pub final_eval_return: Vec<f64>,
    /// Per seed: the last evaluation's fraction of full-length episodes.
    pub final_full_length: Vec<f64>,
    /// Per metric of the env (name), per seed: the last evaluation's value.
    pub final_metrics: Vec<(String, Vec<f64>)>,
    /// Per seed that succeeded: env steps and wall seconds at its first successful
    /// evaluation.
    pub first_success: Vec<(u64, usize, f64)>,
    /// Per seed: env steps and wall seconds at the end.
    pub totals: Vec<(usize, f64)>,
}

/// The rows of `points`, one per algorithm (and run label) in order of appearance.
pub fn summarize(points: &[CurvePoint]) -> Vec<SummaryRow> {
    let mut groups: Vec<(Algorithm, &str)> = Vec::new();
    for p in points {
        if !groups.contains(&(p.algorithm, p.run.as_str())) {
            groups.push((p.algorithm, &p.run));
        }
    }
    groups
        .into_iter()
        .map(|(algorithm, label)| {
            let mut row = SummaryRow {
                algorithm,
                run: label.to_string(),
                seeds: Vec::new(),
                final_exploring_return: Vec::new(),
                final_eval_return: Vec::new(),
                final_full_length: Vec::new(),
                final_metrics: Vec::new(),
                first_success: Vec::new(),
                totals: Vec::new(),
            };
            let group = |p: &&CurvePoint| p.algorithm == algorithm && p.run == label;
            for p in points.iter().filter(group) {
                if !row.seeds.contains(&p.seed) {
                    row.seeds.push(p.seed);
                }
            }
            for &seed in &row.seeds {
                let run: Vec<&CurvePoint> = points
                    .iter()
                    .filter(group)
                    .filter(|p| p.seed == seed)
                    .collect();
                let last = run.last().expect("a seed has points");
                row.final_exploring_return.push(last.stats.average_return);
                row.totals
                    .push((last.stats.total_env_steps, last.stats.wall_time));
                if let Some(e) = run.iter().rev().find_map(|p| p.eval.as_ref()) {
                    row.final_eval_return.push(e.mean_return);
                    row.final_full_length.push(e.full_length_fraction);
                    for (name, value) in &e.metrics {
                        match row.final_metrics.iter_mut().find(|(n, _)| n == name) {
                            Some((_, values)) => values.push(*value),
                            None => row.final_metrics.push((name.clone(), vec![*value])),
                        }
                    }
                }
                if let Some(s) = run.iter().find(|p| p.succeeded()) {
                    row.first_success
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

/// The rows as a Markdown table: the env's metrics (`metrics`, name and label) get a column
/// each, and with a success criterion (`success`: what it is called, e.g. `stands`) the
/// seeds that succeeded and the steps and time to the first success.
pub fn markdown(rows: &[SummaryRow], metrics: &[Metric], success: Option<&str>) -> String {
    let mut head = String::from(
        "| algorithm | seeds | final exploring return | final eval return | full-length episodes |",
    );
    let mut rule = String::from("|---|---|---:|---:|---:|");
    for m in metrics {
        let _ = write!(head, " {} |", m.label);
        rule.push_str("---:|");
    }
    if let Some(s) = success {
        let _ = write!(
            head,
            " seeds: {s} | env steps to first: {s} | wall s to first: {s} |"
        );
        rule.push_str("---:|---:|---:|");
    }
    let mut out = format!("{head} env steps/s |\n{rule}---:|\n");
    for r in rows {
        let steps: Vec<f64> = r.first_success.iter().map(|s| s.1 as f64).collect();
        let wall: Vec<f64> = r.first_success.iter().map(|s| s.2).collect();
        let rate: Vec<f64> = r.totals.iter().map(|(s, w)| *s as f64 / w).collect();
        let label = if r.run.is_empty() {
            r.algorithm.to_string()
        } else {
            format!("{} ({})", r.algorithm, r.run)
        };
        let mut metric_cells = String::new();
        for m in metrics {
            let values = r
                .final_metrics
                .iter()
                .find(|(n, _)| n == m.name)
                .map_or(&[][..], |(_, v)| v.as_slice());
            let _ = write!(metric_cells, " {} |", cell(values, 4));
        }
        let success_cells = if success.is_some() {
            format!(
                " {}/{} | {} | {} |",
                r.first_success.len(),
                r.seeds.len(),
                cell(&steps, 0),
                cell(&wall, 1)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "| {label} | {} | {} | {} | {} |{metric_cells}{success_cells} {} |",
            r.seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(","),
            cell(&r.final_exploring_return, 1),
            cell(&r.final_eval_return, 1),
            cell(&r.final_full_length, 2),
            cell(&rate, 0),
        );
    }
    out
}
