//! The benchmark suite's table (`cassie-rl suite`): per task and algorithm, over seeds, how
//! often the final policy succeeds, how soon each seed first succeeded (env steps and wall
//! time), and where the runs ended (final evaluation and its metrics).

use crate::CurvePoint;
use crate::summary::{SummaryRow, mean_std, summarize};

/// One task x algorithm of the suite, over its seeds: the comparison's summary row
/// ([`summarize`]: seeds, first successes, final evaluations and metrics) and how many final
/// policies succeed.
#[derive(Clone, Debug, PartialEq)]
pub struct SuiteRow {
    /// The task's name in the suite.
    pub task: String,
    /// The algorithm's row of the task's comparison.
    pub summary: SummaryRow,
    /// Seeds whose last evaluation succeeded.
    pub final_successes: usize,
}

/// The rows of `task` from its runs' `points` (a `compare` curves file), one per algorithm in
/// the order they appear.
///
/// ```
/// let rows = rl_runner::suite::rows("stand", &[]);
/// assert!(rows.is_empty());
/// ```
pub fn rows(task: &str, points: &[CurvePoint]) -> Vec<SuiteRow> {
    summarize(points)
        .into_iter()
        .map(|summary| {
            let final_successes = summary
                .seeds
                .iter()
                .filter(|&&seed| {
                    points
                        .iter()
                        .rev()
                        .filter(|p| p.algorithm == summary.algorithm && p.run == summary.run)
                        .find(|p| p.seed == seed && p.eval.is_some())
                        .is_some_and(CurvePoint::succeeded)
                })
                .count();
            SuiteRow {
                task: task.to_string(),
                summary,
                final_successes,
            }
        })
        .collect()
}

/// The head of [`markdown`]'s table: its column names and alignment row.
pub const MARKDOWN_HEAD: &str = "| task | algorithm | seeds | final policy succeeds | ever succeeded | env steps to first success (median) | wall s to first success (median) | final eval return | final metrics (mean) |\n\
     |---|---|---:|---:|---:|---:|---:|---:|---|\n";

/// The suite table as Markdown: success over seeds, the median env steps and wall time to
/// first success (over the seeds that succeeded), the final evaluation's mean +- std and its
/// metrics' means.
///
/// ```
/// let table = rl_runner::suite::markdown(&[]);
/// assert_eq!(table, rl_runner::suite::MARKDOWN_HEAD);
/// assert!(table.starts_with("| task | algorithm |"));
/// ```
pub fn markdown(rows: &[SuiteRow]) -> String {
    let mut out = String::from(MARKDOWN_HEAD);
    for r in rows {
        let s = &r.summary;
        let n = s.seeds.len();
        let steps: Vec<f64> = s.first_success.iter().map(|f| f.1 as f64).collect();
        let walls: Vec<f64> = s.first_success.iter().map(|f| f.2).collect();
        let (mean, std) = mean_std(&s.final_eval_return);
        let metrics: Vec<String> = s
            .final_metrics
            .iter()
            .map(|(name, values)| format!("{name} {:.4}", mean_std(values).0))
            .collect();
        out.push_str(&format!(
            "| {} | {} | {} | {}/{n} | {}/{n} | {} | {} | {mean:.1} +- {std:.1} | {} |\n",
            r.task,
            s.algorithm,
            n,
            r.final_successes,
            s.first_success.len(),
            median(&steps).map_or("-".into(), |m| format!("{:.0}k", m / 1000.0)),
            median(&walls).map_or("-".into(), |m| format!("{m:.0}")),
            metrics.join(", "),
        ));
    }
    out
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
    use crate::Algorithm;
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
        assert_eq!(trpo.summary.seeds, vec![0, 1]);
        assert_eq!(trpo.final_successes, 1);
        assert_eq!(
            trpo.summary.first_success,
            vec![(0, 20_000, 20.0), (1, 10_000, 10.0)]
        );
        assert_eq!(trpo.summary.final_eval_return, vec![500.0, 990.0]);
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
