//! Comparisons: each algorithm trained on each seed with the same settings, the curves pooled
//! and summarised. What `cassie-rl compare` runs, for a library user or a benchmark too.

use rl_core::{Result, RlError};

use crate::Algorithm;
use crate::agent::DynAgent;
use crate::catalog::EnvCatalog;
use crate::curve::CurvePoint;
use crate::experiment::RunObserver;
use crate::spec::{RunSettings, RunSpec};
use crate::summary::{SummaryRow, summarize};

/// What to compare.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareSpec {
    /// The algorithms, in order.
    pub algorithms: Vec<Algorithm>,
    /// The seeds each algorithm runs.
    pub seeds: Vec<u64>,
    /// Everything else, the same for every run.
    pub settings: RunSettings,
}

/// What a comparison produced.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Every run's curve, in the order they ran (runs kept from before first).
    pub curves: Vec<CurvePoint>,
    /// One row per algorithm.
    pub summary: Vec<SummaryRow>,
    /// Whether the observer stopped it before every run finished.
    pub stopped: bool,
}

/// What a comparison tells its caller, and how the caller stops it.
pub trait CompareObserver {
    /// After every iteration of every run.
    fn on_point(&mut self, point: &CurvePoint) {
        let _ = point;
    }

    /// A run kept from an earlier comparison is skipped.
    fn on_skipped(&mut self, algorithm: Algorithm, seed: u64) {
        let _ = (algorithm, seed);
    }

    /// After each run: every curve so far (this run's last) and the run's agent.
    ///
    /// # Errors
    /// Stops the comparison with this error.
    fn on_run_finished(&mut self, curves: &[CurvePoint], agent: &DynAgent) -> Result<()> {
        let _ = (curves, agent);
        Ok(())
    }

    /// Asked after every iteration: `true` ends the current run there (evaluated) and the
    /// comparison after it.
    fn should_stop(&mut self) -> bool {
        false
    }
}

/// An observer that watches nothing.
impl CompareObserver for () {}

/// Runs every algorithm of `spec` on every seed, except the runs already in `kept` (whole
/// runs of an earlier comparison with the same settings, see [`finished_runs`]).
///
/// ```
/// use rl_runner::{Algorithm, EnvCatalog, Overrides, RunSettings, config::RunConfig};
/// use rl_runner::compare::{CompareSpec, compare};
/// let catalog = EnvCatalog::builtin();
/// let mut config = RunConfig::default();
/// config.set("trpo.batch_size", "200").unwrap();
/// config.set("reinforce.batch_size", "200").unwrap();
/// let overrides = Overrides { steps: Some(400), threads: Some(1), ..Overrides::default() };
/// let settings = RunSettings::resolve(&catalog, &config, &overrides).unwrap();
/// let spec = CompareSpec { algorithms: vec![Algorithm::Trpo, Algorithm::Reinforce], seeds: vec![0, 1], settings };
/// let comparison = compare(&catalog, &spec, Vec::new(), &mut ()).unwrap();
/// assert_eq!(comparison.curves.len(), 8); // 2 algorithms x 2 seeds x 2 iterations
/// assert_eq!(comparison.summary.len(), 2);
/// ```
///
/// # Errors
/// An empty list of algorithms or seeds; a run's error; the observer's.
pub fn compare(
    catalog: &EnvCatalog,
    spec: &CompareSpec,
    kept: Vec<CurvePoint>,
    observer: &mut dyn CompareObserver,
) -> Result<Comparison> {
    if spec.algorithms.is_empty() || spec.seeds.is_empty() {
        return Err(RlError::InvalidConfig(
            "a comparison needs at least one algorithm and one seed".into(),
        ));
    }
    for &algorithm in &spec.algorithms {
        spec.settings.check(catalog, algorithm)?;
    }
    let mut curves = kept;
    let mut stopped = false;
    'runs: for &algorithm in &spec.algorithms {
        for &seed in &spec.seeds {
            if curves
                .iter()
                .any(|p| p.algorithm == algorithm && p.seed == seed)
            {
                observer.on_skipped(algorithm, seed);
                continue;
            }
            let run = RunSpec {
                algorithm,
                seed,
                settings: spec.settings.clone(),
                checkpoint_every: 0,
            };
            let mut forward = Forward { inner: observer };
            let outcome = crate::run(catalog, &run, None, &mut forward)?;
            curves.extend(outcome.curve);
            observer.on_run_finished(&curves, &outcome.agent)?;
            if outcome.stopped {
                stopped = true;
                break 'runs;
            }
        }
    }
    let summary = summarize(&curves);
    Ok(Comparison {
        curves,
        summary,
        stopped,
    })
}

/// A comparison's observer as one run's.
struct Forward<'a> {
    inner: &'a mut dyn CompareObserver,
}

impl RunObserver for Forward<'_> {
    fn on_point(&mut self, point: &CurvePoint) {
        self.inner.on_point(point);
    }

    fn should_stop(&mut self) -> bool {
        self.inner.should_stop()
    }
}

/// The points of the runs in `points` that finished a budget of exactly `steps` env steps
/// (their last iteration is the first to reach it, and was evaluated); an interrupted run's
/// points are dropped, to be run again.
pub fn finished_runs(points: Vec<CurvePoint>, steps: usize) -> Vec<CurvePoint> {
    let finished = |algorithm: Algorithm, seed: u64| {
        let run: Vec<&CurvePoint> = points
            .iter()
            .filter(|p| p.algorithm == algorithm && p.seed == seed)
            .collect();
        let reached = |p: &CurvePoint| p.stats.total_env_steps >= steps && p.eval.is_some();
        match run.as_slice() {
            [.., before, last] => reached(last) && before.stats.total_env_steps < steps,
            [last] => reached(last),
            [] => false,
        }
    };
    points
        .iter()
        .filter(|p| finished(p.algorithm, p.seed))
        .cloned()
        .collect()
}
