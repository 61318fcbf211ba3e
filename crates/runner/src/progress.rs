//! `progress.csv` and `compare`'s curves.csv: one row per iteration with rllab's column names,
//! then the evaluation's (the env's metrics as `Eval<name>` columns at the end). One row type,
//! [`ProgressRow`], is written and read back by the same code, through serde and `csv`.

use std::path::Path;

use rl_algos::{IterationStats, IterationTimes};
use rl_core::{Result, RlError};
use serde::{Deserialize, Serialize};

use crate::Algorithm;
use crate::curve::{CurvePoint, Evaluation};
use crate::evaluation::Metric;

/// One row: an iteration's statistics and its evaluation, if any.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "PascalCase")]
pub struct ProgressRow {
    /// The algorithm (`trpo`).
    #[serde(rename = "algorithm")]
    pub algorithm: Algorithm,
    /// The env (`cassie-stand`).
    #[serde(rename = "env")]
    pub env: String,
    /// The seed.
    #[serde(rename = "seed")]
    pub seed: u64,
    /// [`IterationStats::iteration`].
    pub iteration: usize,
    /// [`IterationStats::total_env_steps`].
    pub total_env_steps: usize,
    /// [`IterationStats::wall_time`].
    pub wall_time: f64,
    /// [`IterationStats::average_return`].
    pub average_return: f64,
    /// [`IterationStats::std_return`].
    pub std_return: f64,
    /// [`IterationStats::max_return`].
    pub max_return: f64,
    /// [`IterationStats::min_return`].
    pub min_return: f64,
    /// [`IterationStats::num_trajs`].
    pub num_trajs: usize,
    /// [`IterationStats::average_policy_std`].
    pub average_policy_std: f64,
    /// [`IterationStats::entropy`].
    pub entropy: f64,
    /// [`IterationStats::mean_kl`].
    #[serde(rename = "MeanKL")]
    pub mean_kl: f64,
    /// [`IterationStats::explained_variance`].
    pub explained_variance: f64,
    /// [`IterationStats::line_search_steps`].
    pub line_search_steps: usize,
    /// [`IterationStats::step_accepted`].
    pub step_accepted: bool,
    /// [`IterationStats::clip_fraction`] (PPO).
    pub clip_fraction: Option<f64>,
    /// [`IterationStats::approx_kl`] (PPO).
    #[serde(rename = "ApproxKL")]
    pub approx_kl: Option<f64>,
    /// [`IterationStats::epochs`].
    pub epochs: usize,
    /// [`IterationStats::gradient_signal`] (TRPO with `noise_scaled_step`; a column files
    /// written before it may lack).
    #[serde(default)]
    pub gradient_signal: Option<f64>,
    /// [`IterationStats::value_loss`] (empty when not measured).
    pub value_loss: Option<f64>,
    /// [`IterationStats::advantage_std`] (a column files written before it lack).
    #[serde(default)]
    pub advantage_std: Option<f64>,
    /// [`IterationStats::filter_kl`] (a column files written before it lack).
    #[serde(default, rename = "FilterKL")]
    pub filter_kl: Option<f64>,
    /// [`Evaluation::mean_return`].
    pub eval_return: Option<f64>,
    /// [`Evaluation::full_length_fraction`].
    pub eval_full_length: Option<f64>,
    /// [`Evaluation::success`].
    pub eval_success: Option<bool>,
    /// [`Evaluation::episodes`].
    pub eval_episodes: Option<usize>,
    /// Seconds sampling.
    pub time_sampling: f64,
    /// Seconds fitting the baseline.
    pub time_baseline: f64,
    /// Seconds updating the policy.
    pub time_update: f64,
    /// Seconds evaluating.
    pub time_evaluation: f64,
    /// Seconds for the whole iteration.
    pub itr_time: f64,
}

/// The fixed columns, in order (the env's metric columns follow).
pub const COLUMNS: [&str; 33] = [
    "algorithm",
    "env",
    "seed",
    "Iteration",
    "TotalEnvSteps",
    "WallTime",
    "AverageReturn",
    "StdReturn",
    "MaxReturn",
    "MinReturn",
    "NumTrajs",
    "AveragePolicyStd",
    "Entropy",
    "MeanKL",
    "ExplainedVariance",
    "LineSearchSteps",
    "StepAccepted",
    "ClipFraction",
    "ApproxKL",
    "Epochs",
    "GradientSignal",
    "ValueLoss",
    "AdvantageStd",
    "FilterKL",
    "EvalReturn",
    "EvalFullLength",
    "EvalSuccess",
    "EvalEpisodes",
    "TimeSampling",
    "TimeBaseline",
    "TimeUpdate",
    "TimeEvaluation",
    "ItrTime",
];

impl ProgressRow {
    /// The row of `p`, and its metric values in the order of `metrics` (empty when not
    /// evaluated).
    pub fn of(p: &CurvePoint, metrics: &[Metric]) -> (Self, Vec<Option<f64>>) {
        let s = &p.stats;
        let e = p.eval.as_ref();
        let row = Self {
            algorithm: p.algorithm,
            env: p.env.clone(),
            seed: p.seed,
            iteration: s.iteration,
            total_env_steps: s.total_env_steps,
            wall_time: s.wall_time,
            average_return: s.average_return,
            std_return: s.std_return,
            max_return: s.max_return,
            min_return: s.min_return,
            num_trajs: s.num_trajs,
            average_policy_std: s.average_policy_std,
            entropy: s.entropy,
            mean_kl: s.mean_kl,
            explained_variance: s.explained_variance,
            line_search_steps: s.line_search_steps,
            step_accepted: s.step_accepted,
            clip_fraction: s.clip_fraction,
            approx_kl: s.approx_kl,
            epochs: s.epochs,
            gradient_signal: s.gradient_signal,
            value_loss: Some(s.value_loss).filter(|v| v.is_finite()),
            advantage_std: Some(s.advantage_std).filter(|v| v.is_finite()),
            filter_kl: s.filter_kl.filter(|v| v.is_finite()),
            eval_return: e.map(|e| e.mean_return),
            eval_full_length: e.map(|e| e.full_length_fraction),
            eval_success: e.and_then(|e| e.success),
            eval_episodes: e.map(|e| e.episodes),
            time_sampling: s.times.time_sampling,
            time_baseline: s.times.time_baseline,
            time_update: s.times.time_update,
            time_evaluation: e.map_or(0.0, |e| e.seconds),
            itr_time: s.times.itr_time,
        };
        let values = metrics
            .iter()
            .map(|m| {
                e.and_then(|e| e.metrics.iter().find(|(n, _)| n == m.name))
                    .map(|(_, v)| *v)
            })
            .collect();
        (row, values)
    }

    /// The point of this row, with the metric columns `metrics` (name, value).
    pub fn into_point(self, metrics: Vec<(String, f64)>, run: &str) -> CurvePoint {
        let eval = self.eval_return.map(|mean_return| Evaluation {
            mean_return,
            full_length_fraction: self.eval_full_length.unwrap_or(f64::NAN),
            metrics,
            success: self.eval_success,
            episodes: self.eval_episodes.unwrap_or(0),
            seconds: self.time_evaluation,
        });
        CurvePoint {
            algorithm: self.algorithm,
            env: self.env,
            seed: self.seed,
            run: run.to_string(),
            stats: IterationStats {
                iteration: self.iteration,
                average_return: self.average_return,
                std_return: self.std_return,
                max_return: self.max_return,
                min_return: self.min_return,
                average_discounted_return: f64::NAN,
                num_trajs: self.num_trajs,
                average_policy_std: self.average_policy_std,
                entropy: self.entropy,
                mean_kl: self.mean_kl,
                explained_variance: self.explained_variance,
                line_search_steps: self.line_search_steps,
                step_accepted: self.step_accepted,
                clip_fraction: self.clip_fraction,
                approx_kl: self.approx_kl,
                epochs: self.epochs,
                gradient_signal: self.gradient_signal,
                value_loss: self.value_loss.unwrap_or(f64::NAN),
                advantage_std: self.advantage_std.unwrap_or(f64::NAN),
                filter_kl: self.filter_kl,
                total_env_steps: self.total_env_steps,
                wall_time: self.wall_time,
                times: IterationTimes {
                    time_sampling: self.time_sampling,
                    time_baseline: self.time_baseline,
                    time_update: self.time_update,
                    itr_time: self.itr_time,
                },
            },
            eval,
        }
    }
}

/// Columns a file of this format may lack (added since format 2; read as empty).
const OPTIONAL_COLUMNS: [&str; 3] = ["GradientSignal", "AdvantageStd", "FilterKL"];

/// The header of a file with `metrics`.
pub fn header(metrics: &[Metric]) -> Vec<String> {
    COLUMNS
        .iter()
        .map(|c| (*c).to_string())
        .chain(metrics.iter().map(|m| format!("Eval{}", m.name)))
        .collect()
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> RlError + '_ {
    move |source| RlError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn csv_error(path: &Path, e: csv::Error) -> RlError {
    RlError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Rows as CSV text with the header of `metrics`.
fn to_csv(points: &[CurvePoint], metrics: &[Metric], with_header: bool) -> csv::Result<Vec<u8>> {
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    if with_header {
        writer.write_record(header(metrics))?;
    }
    for p in points {
        writer.serialize(ProgressRow::of(p, metrics))?;
    }
    writer.into_inner().map_err(|e| e.into_error().into())
}

/// `progress.csv`, one row per iteration, flushed as it goes (an interrupted run keeps the
/// rows it finished). The first write error is kept and reported by
/// [`finish`](Self::finish).
pub struct ProgressCsv {
    path: std::path::PathBuf,
    file: std::fs::File,
    metrics: &'static [Metric],
    error: Option<std::io::Error>,
}

impl ProgressCsv {
    /// A new file at `path` (replacing one there) with the columns of `metrics`.
    ///
    /// # Errors
    /// If it cannot be written.
    pub fn create(path: &Path, metrics: &'static [Metric]) -> Result<Self> {
        Self::write_with(path, &[], metrics)
    }

    /// The file at `path` holding exactly `kept` (the rows a resumed run keeps), written
    /// atomically; new rows go after them.
    ///
    /// # Errors
    /// If it cannot be written.
    pub fn continue_after(
        path: &Path,
        kept: &[CurvePoint],
        metrics: &'static [Metric],
    ) -> Result<Self> {
        Self::write_with(path, kept, metrics)
    }

    fn write_with(path: &Path, kept: &[CurvePoint], metrics: &'static [Metric]) -> Result<Self> {
        let text = to_csv(kept, metrics, true).map_err(|e| csv_error(path, e))?;
        rl_core::checkpoint::write_atomically(path, &text).map_err(io_error(path))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_error(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            metrics,
            error: None,
        })
    }

    /// Appends one row.
    pub fn append(&mut self, point: &CurvePoint) {
        use std::io::Write;
        if self.error.is_some() {
            return;
        }
        let line = to_csv(std::slice::from_ref(point), self.metrics, false)
            .map_err(|e| std::io::Error::other(e.to_string()));
        if let Err(e) = line.and_then(|l| self.file.write_all(&l)) {
            self.error = Some(e);
        }
    }

    /// Reports the first write error, if there was one.
    ///
    /// # Errors
    /// That error, naming the file.
    pub fn finish(self) -> Result<()> {
        match self.error {
            Some(source) => Err(RlError::Io {
                path: self.path.display().to_string(),
                source,
            }),
            None => Ok(()),
        }
    }
}

/// The rows of `path` (a `progress.csv` or curves.csv of this version); each point's
/// [`CurvePoint::run`] is `run`.
///
/// # Errors
/// An unreadable file, one of another format (naming the missing column) or a bad row
/// (naming it).
pub fn read_csv(path: &Path, run: &str) -> Result<Vec<CurvePoint>> {
    let bad = |msg: String| RlError::InvalidConfig(format!("{}: {msg}", path.display()));
    let file = std::fs::File::open(path).map_err(io_error(path))?;
    let mut reader = csv::Reader::from_reader(std::io::BufReader::new(file));
    let headers = reader.headers().map_err(|e| csv_error(path, e))?.clone();
    if let Some(missing) = COLUMNS
        .iter()
        .filter(|c| !OPTIONAL_COLUMNS.contains(c))
        .find(|c| !headers.iter().any(|h| h == **c))
    {
        return Err(bad(format!(
            "no column {missing}: not a progress.csv of this version (files from before the \
             runner's format 2 are not read)"
        )));
    }
    let metric_columns: Vec<(usize, String)> = headers
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("Eval") && !COLUMNS.contains(h))
        .map(|(i, h)| (i, h["Eval".len()..].to_string()))
        .collect();
    let mut points = Vec::new();
    for (n, record) in reader.records().enumerate() {
        let row_error = |e: &dyn std::fmt::Display| bad(format!("row {}: {e}", n + 2));
        let record = record.map_err(|e| row_error(&e))?;
        let row: ProgressRow = record
            .deserialize(Some(&headers))
            .map_err(|e| row_error(&e))?;
        let metrics = if row.eval_return.is_some() {
            metric_columns
                .iter()
                .map(|(i, name)| {
                    let value = record.get(*i).unwrap_or_default();
                    value
                        .parse::<f64>()
                        .map(|v| (name.clone(), v))
                        .map_err(|_| row_error(&format!("Eval{name} {value:?} is not a number")))
                })
                .collect::<Result<Vec<_>>>()?
        } else {
            Vec::new()
        };
        points.push(row.into_point(metrics, run));
    }
    Ok(points)
}

/// Writes every point to `path` with the columns of `metrics`, atomically (a temporary file
/// renamed over it).
///
/// # Errors
/// If it cannot be written.
pub fn write_csv(path: &Path, points: &[CurvePoint], metrics: &[Metric]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_error(path))?;
    }
    let text = to_csv(points, metrics, true).map_err(|e| csv_error(path, e))?;
    rl_core::checkpoint::write_atomically(path, &text).map_err(io_error(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(iteration: usize, eval: bool) -> CurvePoint {
        let stats = IterationStats {
            iteration,
            total_env_steps: 100 * (iteration + 1),
            average_return: -1.5,
            value_loss: f64::NAN,
            ..IterationStats::default()
        };
        CurvePoint {
            algorithm: Algorithm::Ppo,
            env: "cassie-stand".into(),
            seed: 3,
            run: String::new(),
            stats,
            eval: eval.then(|| Evaluation {
                mean_return: 12.25,
                full_length_fraction: 0.9,
                metrics: vec![("HeightError".into(), 0.0123)],
                success: Some(true),
                episodes: 10,
                seconds: 0.5,
            }),
        }
    }

    const METRICS: &[Metric] = &[Metric::mean("HeightError", "height error (m)")];

    #[test]
    fn rows_read_back_as_they_were_written() {
        let path = std::env::temp_dir().join(format!("progress-{}.csv", std::process::id()));
        let points = vec![point(0, false), point(1, true)];
        write_csv(&path, &points, METRICS).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("algorithm,env,seed,Iteration,"), "{text}");
        assert!(
            text.lines()
                .next()
                .unwrap()
                .ends_with(",ItrTime,EvalHeightError")
        );
        assert!(text.contains("ppo,cassie-stand,3,1,"));
        let back = read_csv(&path, "").unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[1].eval, points[1].eval);
        assert!(back[0].eval.is_none());
        assert_eq!(back[1].stats.total_env_steps, 200);
        std::fs::remove_file(path).unwrap();
    }
}
