//! The benchmark suite's table (`cassie-rl suite`): per task and algorithm, over seeds, how
//! often the final policy succeeds, how soon each seed first succeeded (env steps and wall
//! time), and where the runs ended (final evaluation and its metrics).

use crate::{Algorithm, CurvePoint};

/// One task x algorithm of the suite, over its seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteRow {
    /// The task's name in the suite.
    pub task: String,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Seeds with at least one evaluation.
    pub seeds: Vec<u64>,
    /// Seeds whose last evaluation succeeded.
    pub final_successes: usize,
    /// Per seed that ever succeeded: `(seed, env steps, wall seconds)` at its first success.
    pub first_success: Vec<(u64, usize, f64)>,
    /// Per seed: the last evaluation's mean return.
    pub final_eval_return: Vec<f64>,
    /// The env's metrics at each seed's last evaluation, by name (one value per seed).
    pub final_metrics: Vec<(String, Vec<f64>)>,
}

/// The rows of `task` from its runs' `points` (a `compare` curves file), one per algorithm in
/// the order they appear.
///
/// ```
/// let rows = rl_runner::suite::rows("stand", &[]);
/// assert!(rows.is_empty());
/// ```
pub fn rows(task: &str, points: &[CurvePoint]) -> Vec<SuiteRow> {
    let mut algorithms: Vec<Algorithm> = Vec::new();
    for p in points {
        if !algorithms.contains(&p.algorithm) {
            algorithms.push(p.algorithm);
        }
    }
    algorithms
        .into_iter()
        .map(|algorithm| {
            let mut row = SuiteRow {
                task: task.to_string(),
                algorithm,
                seeds: Vec::new(),
                final_successes: 0,
                first_success: Vec::new(),
                final_eval_return: Vec::new(),
                final_metrics: Vec::new(),
            };
            let mut seeds: Vec<u64> = Vec::new();
            for p in points.iter().filter(|p| p.algorithm == algorithm) {
                if !seeds.contains(&p.seed) {
                    seeds.push(p.seed);
                }
            }
            for seed in seeds {
                let evaluated: Vec<&CurvePoint> = points
                    .iter()
                    .filter(|p| p.algorithm == algorithm && p.seed == seed && p.eval.is_some())
                    .collect();
                let Some(last) = evaluated.last() else {
                    continue;
                };
                let eval = last.eval.as_ref().expect("evaluated");
                row.seeds.push(seed);
                row.final_successes += usize::from(eval.succeeded());
                row.final_eval_return.push(eval.mean_return);
                for (name, value) in &eval.metrics {
                    match row.final_metrics.iter_mut().find(|(n, _)| n == name) {
                        Some((_, values)) => values.push(*value),
                        None => row.final_metrics.push((name.clone(), vec![*value])),
                    }
                }
                if let Some(first) = evaluated.iter().find(|p| p.succeeded()) {
                    row.first_success.push((
                        seed,
                        first.stats.total_env_steps,
                        first.stats.wall_time,
                    ));
                }
            }
            row
        })
        .collect()
}

/// The suite table as Markdown: success over seeds, the median env steps and wall time to
/// first success (over the seeds that succeeded), the final evaluation's mean +- std and its
/// metrics' means.
///
/// ```
/// let table = rl_runner::suite::markdown(&[]);
/// assert!(table.starts_with("| task | algorithm |"));
/// ```
pub fn markdown(rows: &[SuiteRow]) -> String {
    let mut out = String::from(
        "| task | algorithm | seeds | final policy succeeds | ever succeeded | env steps to first success (median) | wall s to first success (median) | final eval return | final metrics (mean) |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let n = r.seeds.len();
        let steps: Vec<f64> = r.first_success.iter().map(|s| s.1 as f64).collect();
        let walls: Vec<f64> = r.first_success.iter().map(|s| s.2).collect();
        let (mean, std) = mean_std(&r.final_eval_return);
        let metrics: Vec<String> = r
            .final_metrics
            .iter()
            .map(|(name, values)| format!("{name} {:.4}", mean_std(values).0))
            .collect();
        out.push_str(&format!(
            "| {} | {} | {} | {}/{n} | {}/{n} | {} | {} | {mean:.1} +- {std:.1} | {} |\n",
            r.task,
            r.algorithm,
            n,
            r.final_successes,
            r.first_success.len(),
            median(&steps).map_or("-".into(), |m| format!("{:.0}k", m / 1000.0)),
            median(&walls).map_or("-".into(), |m| format!("{m:.0}")),
            metrics.join(", "),
        ));
    }
    out
}

fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

fn median(values: &[f64]) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::Evaluation;

    fn point(algorithm: Algorithm, seed: u64, steps: usize, success: Option<bool>) -> CurvePoint {
        CurvePoint {
            algorithm,
            env: "cassie-stand".into(),
            seed,
            run: String::new(),
            stats: rl_algos::IterationStats {
                total_env_steps: steps,
                wall_time: steps as f64 / 1000.0,
                ..Default::default()
            },
            eval: success.map(|s| Evaluation {
                mean_return: if s { 990.0 } else { 500.0 },
                full_length_fraction: 1.0,
                metrics: vec![("HeightError".into(), if s { 0.01 } else { 0.2 })],
                success: Some(s),
                episodes: 10,
                seconds: 1.0,
            }),
        }
    }

    #[test]
    fn the_table_counts_successes_and_the_first_one_per_seed() {
        let (t, p) = (Algorithm::Trpo, Algorithm::Ppo);
        let points = vec![
            point(t, 0, 10_000, Some(false)),
            point(t, 0, 20_000, Some(true)),
            point(t, 0, 25_000, None),
            point(t, 0, 30_000, Some(false)), // fell back: not a final success
            point(t, 1, 10_000, Some(true)),
            point(t, 1, 30_000, Some(true)),
            point(p, 0, 30_000, Some(false)),
        ];
        let rows = rows("stand", &points);
        assert_eq!(rows.len(), 2);
        let trpo = &rows[0];
        assert_eq!(trpo.seeds, vec![0, 1]);
        assert_eq!(trpo.final_successes, 1);
        assert_eq!(
            trpo.first_success,
            vec![(0, 20_000, 20.0), (1, 10_000, 10.0)]
        );
        assert_eq!(trpo.final_eval_return, vec![500.0, 990.0]);
        let table = markdown(&rows);
        assert!(
            table.contains(
                "| stand | trpo | 2 | 1/2 | 2/2 | 15k | 15 | 745.0 +- 245.0 | HeightError 0.1050 |"
            ),
            "{table}"
        );
        assert!(
            table.contains("| stand | ppo | 1 | 0/1 | 0/1 | - | - |"),
            "{table}"
        );
    }
}
