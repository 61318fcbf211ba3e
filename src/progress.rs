//! `progress.csv` and `compare`'s curves: one row per iteration with rllab's column names,
//! written as training goes and read back for plots, summaries and resumed runs.

use std::path::PathBuf;

use crate::experiment::{Algorithm, CurvePoint, EnvName};

/// `progress.csv`, one row per iteration, flushed as it goes (an interrupted run keeps the
/// rows it finished). The first write error is kept and reported by `finish`.
pub struct ProgressCsv {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
}

impl ProgressCsv {
    pub fn create(path: &std::path::Path) -> rl_core::Result<Self> {
        use std::io::Write;
        let io = |source| rl_core::RlError::Io {
            path: path.display().to_string(),
            source,
        };
        let mut file = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        file.write_all(CSV_HEADER.as_bytes()).map_err(io)?;
        file.flush().map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            error: None,
        })
    }

    /// Continues the `progress.csv` at `path` of a run resumed after `rows` iterations: rows
    /// past them (iterations done after the checkpoint, which the resumed run does again)
    /// are dropped, atomically, and new rows go after the rest. Returns the kept rows.
    ///
    /// # Errors
    /// If the file cannot be read or rewritten, or holds fewer than `rows` rows.
    pub fn resume(path: &std::path::Path, rows: usize) -> rl_core::Result<(Self, Vec<CurvePoint>)> {
        let io = |source| rl_core::RlError::Io {
            path: path.display().to_string(),
            source,
        };
        let text = std::fs::read_to_string(path).map_err(io)?;
        let mut lines = text.lines();
        let header = format!("{}\n", lines.next().unwrap_or_default());
        let before_ppo = header == HEADER_BEFORE_PPO;
        if header != CSV_HEADER && !before_ppo {
            return Err(io(std::io::Error::other(
                "its header is not this version's progress.csv header",
            )));
        }
        let kept: Vec<String> = lines
            .take(rows)
            .map(|l| {
                if before_ppo {
                    with_ppo_columns(l)
                } else {
                    l.to_string()
                }
            })
            .collect();
        if kept.len() < rows {
            return Err(io(std::io::Error::other(format!(
                "holds {} rows, the checkpoint covers {rows}",
                kept.len()
            ))));
        }
        let mut text = String::from(CSV_HEADER);
        for line in &kept {
            text.push_str(line);
            text.push('\n');
        }
        rl_core::checkpoint::write_atomically(path, text.as_bytes()).map_err(io)?;
        let points = read_csv(path)?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io)?;
        let csv = Self {
            path: path.to_path_buf(),
            file: std::io::BufWriter::new(file),
            error: None,
        };
        Ok((csv, points))
    }

    pub fn append(&mut self, point: &CurvePoint) {
        use std::io::Write;
        if self.error.is_none()
            && let Err(e) = self
                .file
                .write_all(csv_line(point).as_bytes())
                .and_then(|()| self.file.flush())
        {
            self.error = Some(e);
        }
    }

    pub fn finish(self) -> rl_core::Result<()> {
        match self.error {
            Some(source) => Err(rl_core::RlError::Io {
                path: self.path.display().to_string(),
                source,
            }),
            None => Ok(()),
        }
    }
}

/// The columns of `progress.csv` and of `compare`'s curves: rllab's names for the iteration
/// statistics (PPO's `ClipFraction`, `ApproxKL` and `Epochs` empty or 0 for the others),
/// then the evaluation's.
pub const CSV_HEADER: &str = "algorithm,env,seed,Iteration,TotalEnvSteps,WallTime,AverageReturn,StdReturn,MaxReturn,MinReturn,NumTrajs,AveragePolicyStd,Entropy,MeanKL,ExplainedVariance,LineSearchSteps,StepAccepted,ClipFraction,ApproxKL,Epochs,ValueLoss,EvalReturn,EvalFullLength,EvalHeightError,EvalStands,TimeSampling,TimeBaseline,TimeUpdate,TimeEvaluation,ItrTime\n";

/// The header before PPO's columns and `ValueLoss` were added after `StepAccepted`: such a
/// run resumes, its kept rows given empty values there.
const HEADER_BEFORE_PPO: &str = "algorithm,env,seed,Iteration,TotalEnvSteps,WallTime,AverageReturn,StdReturn,MaxReturn,MinReturn,NumTrajs,AveragePolicyStd,Entropy,MeanKL,ExplainedVariance,LineSearchSteps,StepAccepted,EvalReturn,EvalFullLength,EvalHeightError,EvalStands,TimeSampling,TimeBaseline,TimeUpdate,TimeEvaluation,ItrTime\n";

/// Where the columns added with PPO begin, and how many there are.
const PPO_COLUMNS: (usize, usize) = (17, 4);

/// A row of a `progress.csv` with [`HEADER_BEFORE_PPO`], with empty values in the new columns.
fn with_ppo_columns(line: &str) -> String {
    let mut fields: Vec<&str> = line.split(',').collect();
    let (at, count) = PPO_COLUMNS;
    let at = at.min(fields.len());
    fields.splice(at..at, std::iter::repeat_n("", count));
    fields.join(",")
}

pub fn csv_line(p: &CurvePoint) -> String {
    let s = &p.stats;
    format!(
        "{:?},{:?},{},{},{},{:.3},{:.4},{:.4},{:.4},{:.4},{},{:.5},{:.5},{:.6},{:.4},{},{},{},{},{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4}\n",
        p.algorithm,
        p.env,
        p.seed,
        s.iteration,
        s.total_env_steps,
        s.wall_time,
        s.average_return,
        s.std_return,
        s.max_return,
        s.min_return,
        s.num_trajs,
        s.average_policy_std,
        s.entropy,
        s.mean_kl,
        s.explained_variance,
        s.line_search_steps,
        s.step_accepted,
        optional_precise(s.clip_fraction),
        optional_precise(s.approx_kl),
        s.epochs,
        optional(s.value_loss),
        optional(p.eval_return),
        optional(p.eval_full_length_fraction),
        optional(p.eval_height_error),
        if p.eval_return.is_finite() {
            p.eval_stands.to_string()
        } else {
            String::new()
        },
        s.times.time_sampling,
        s.times.time_baseline,
        s.times.time_update,
        p.time_evaluation,
        s.times.itr_time,
    )
}

/// Reads the rows of a CSV written by [`write_csv`] or `progress.csv` (the columns are found
/// by name, so files from before a column was added still read).
pub fn read_csv(path: &std::path::Path) -> rl_core::Result<Vec<CurvePoint>> {
    let name = path.display().to_string();
    let bad = |msg: String| rl_core::RlError::InvalidConfig(format!("{name}: {msg}"));
    let text = std::fs::read_to_string(path).map_err(|source| rl_core::RlError::Io {
        path: name.clone(),
        source,
    })?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| bad("empty file".into()))?
        .split(',')
        .collect();
    let col = |n: &str| header.iter().position(|h| *h == n);
    let need = |n: &str| col(n).ok_or_else(|| bad(format!("no column {n}")));
    let (algo, env_c, seed_c, it, steps, wall, ret) = (
        need("algorithm")?,
        need("env")?,
        need("seed")?,
        need("Iteration")?,
        need("TotalEnvSteps")?,
        need("WallTime")?,
        need("AverageReturn")?,
    );
    let mut points = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let get = |c: Option<usize>| -> f64 {
            c.and_then(|c| f.get(c))
                .and_then(|v| v.parse().ok())
                .unwrap_or(f64::NAN)
        };
        let row = |msg: &str| bad(format!("row {}: {msg}", n + 2));
        let algorithm = match f.get(algo).copied() {
            Some("Trpo") => Algorithm::Trpo,
            Some("Reinforce") => Algorithm::Reinforce,
            Some("Ppo") => Algorithm::Ppo,
            _ => return Err(row("unknown algorithm")),
        };
        let env = EnvName::ALL
            .into_iter()
            .find(|e| Some(format!("{e:?}").as_str()) == f.get(env_c).copied())
            .ok_or_else(|| row("unknown env"))?;
        let int = |c: usize| {
            f.get(c)
                .and_then(|v| v.parse::<usize>().ok())
                .ok_or_else(|| row("not a number"))
        };
        let stats = rl_algos::IterationStats {
            iteration: int(it)?,
            average_return: get(Some(ret)),
            std_return: get(col("StdReturn")),
            max_return: get(col("MaxReturn")),
            min_return: get(col("MinReturn")),
            average_discounted_return: f64::NAN,
            num_trajs: col("NumTrajs").map_or(Ok(0), int)?,
            average_policy_std: get(col("AveragePolicyStd")),
            entropy: get(col("Entropy")),
            mean_kl: get(col("MeanKL")),
            explained_variance: get(col("ExplainedVariance")),
            line_search_steps: col("LineSearchSteps").map_or(Ok(0), int)?,
            step_accepted: col("StepAccepted").and_then(|c| f.get(c)) == Some(&"true"),
            clip_fraction: Some(get(col("ClipFraction"))).filter(|x| x.is_finite()),
            approx_kl: Some(get(col("ApproxKL"))).filter(|x| x.is_finite()),
            epochs: col("Epochs").map_or(Ok(0), |c| {
                if f.get(c).is_some_and(|v| v.is_empty()) {
                    Ok(0)
                } else {
                    int(c)
                }
            })?,
            value_loss: get(col("ValueLoss")),
            total_env_steps: int(steps)?,
            wall_time: get(Some(wall)),
            times: rl_algos::IterationTimes {
                time_sampling: get(col("TimeSampling")),
                time_baseline: get(col("TimeBaseline")),
                time_update: get(col("TimeUpdate")),
                itr_time: get(col("ItrTime")),
            },
        };
        points.push(CurvePoint {
            algorithm,
            env,
            seed: int(seed_c)? as u64,
            stats,
            eval_return: get(col("EvalReturn")),
            time_evaluation: get(col("TimeEvaluation")),
            eval_full_length_fraction: get(col("EvalFullLength")),
            eval_height_error: get(col("EvalHeightError")),
            eval_stands: col("EvalStands").and_then(|c| f.get(c)) == Some(&"true"),
        });
    }
    Ok(points)
}

/// Writes every point to `path`, atomically (a temporary file renamed over it).
pub fn write_csv(path: &std::path::Path, points: &[CurvePoint]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut text = String::from(CSV_HEADER);
    for p in points {
        text.push_str(&csv_line(p));
    }
    rl_core::checkpoint::write_atomically(path, text.as_bytes())
}

/// A small value for the CSV (a fraction, a KL): six decimals, empty when absent.
fn optional_precise(x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| format!("{x:.6}"))
}

/// A value for the CSV: empty when NaN (not measured).
fn optional(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        String::new()
    }
}
