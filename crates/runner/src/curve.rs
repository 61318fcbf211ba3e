//! Learning curves: one point per iteration, with the evaluation when there was one.

use rl_algos::IterationStats;
use serde::Serialize;

use crate::Algorithm;
use crate::evaluation::EvalSummary;

/// A deterministic evaluation at one point of a curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Mean return over the episodes.
    pub mean_return: f64,
    /// Fraction of episodes that ran the full length.
    pub full_length_fraction: f64,
    /// The env's metrics ([`crate::catalog::CatalogEnv::metrics`]), averaged, by name.
    pub metrics: Vec<(String, f64)>,
    /// Whether it met the env's success criterion (`None`: the env has none).
    pub success: Option<bool>,
    /// Episodes.
    pub episodes: usize,
    /// Seconds it took.
    pub seconds: f64,
}

impl Evaluation {
    /// The evaluation `summary`, which took `seconds`.
    pub fn of(summary: &EvalSummary, seconds: f64) -> Self {
        Self {
            mean_return: summary.mean_return(),
            full_length_fraction: summary.full_length_fraction(),
            metrics: summary.mean_metrics(),
            success: summary.succeeded(),
            episodes: summary.episodes.len(),
            seconds,
        }
    }

    /// Whether it succeeded (false for an env without a criterion).
    pub fn succeeded(&self) -> bool {
        self.success == Some(true)
    }

    /// The console's line: return, full length, metrics, success.
    pub fn line(&self, success_label: &str) -> String {
        let mut line = format!(
            "mean deterministic return over {} episodes {:.2}, full length {:.0}%",
            self.episodes,
            self.mean_return,
            100.0 * self.full_length_fraction
        );
        for (name, value) in &self.metrics {
            line.push_str(&format!(", {name} {value:.4}"));
        }
        if let Some(s) = self.success {
            line.push_str(&format!(
                ", {success_label}: {}",
                if s { "yes" } else { "no" }
            ));
        }
        line
    }
}

/// One point of a learning curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// The env's catalog name.
    pub env: String,
    /// Seed.
    pub seed: u64,
    /// The run it belongs to, when several runs share algorithm and seed (the run
    /// directory it was read from; empty otherwise).
    pub run: String,
    /// The iteration's statistics (rllab names).
    pub stats: IterationStats,
    /// The evaluation after this iteration, if there was one.
    pub eval: Option<Evaluation>,
}

impl CurvePoint {
    /// Whether this point's evaluation succeeded.
    pub fn succeeded(&self) -> bool {
        self.eval.as_ref().is_some_and(Evaluation::succeeded)
    }

    /// The evaluation's mean return (NaN when not evaluated).
    pub fn eval_return(&self) -> f64 {
        self.eval.as_ref().map_or(f64::NAN, |e| e.mean_return)
    }

    /// What identifies its run in a pool of curves: algorithm, seed and run.
    pub fn run_key(&self) -> (Algorithm, u64, &str) {
        (self.algorithm, self.seed, &self.run)
    }
}

/// Puts pooled curves in the order a comparison asked for them: algorithm by algorithm in
/// the order of `algorithms`, seed by seed in the order of `seeds`, whatever order the runs
/// were made in (a run read back, copied in or resumed lands in a CSV out of turn); points
/// of other algorithms or seeds go last. Stable: each run keeps the order of its points.
///
/// ```
/// use rl_runner::Algorithm;
/// use rl_runner::curve::sort_runs;
/// # use rl_runner::curve::CurvePoint;
/// # fn point(algorithm: Algorithm, seed: u64) -> CurvePoint {
/// #     CurvePoint { algorithm, env: "pendulum".into(), seed, run: String::new(),
/// #                  stats: Default::default(), eval: None }
/// # }
/// let mut points = vec![point(Algorithm::Trpo, 1), point(Algorithm::Ppo, 0), point(Algorithm::Trpo, 0)];
/// sort_runs(&mut points, &[Algorithm::Ppo, Algorithm::Trpo], &[0, 1]);
/// let order: Vec<(Algorithm, u64)> = points.iter().map(|p| (p.algorithm, p.seed)).collect();
/// assert_eq!(order, [(Algorithm::Ppo, 0), (Algorithm::Trpo, 0), (Algorithm::Trpo, 1)]);
/// ```
pub fn sort_runs(points: &mut [CurvePoint], algorithms: &[Algorithm], seeds: &[u64]) {
    points.sort_by_key(|p| {
        let algorithm = algorithms.iter().position(|&a| a == p.algorithm);
        let seed = seeds.iter().position(|&s| s == p.seed);
        (algorithm.unwrap_or(usize::MAX), seed.unwrap_or(usize::MAX))
    });
}
