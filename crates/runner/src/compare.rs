//! Comparisons: each algorithm trained on each seed with the same settings, the curves pooled
//! and summarised. What `cassie-rl compare` runs, for a library user or a benchmark too.

use rl_algos::TrainingState;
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
    /// Every run's curve, algorithm by algorithm and seed by seed in the order of the spec
    /// (runs of others that `earlier` kept go last). The CSV the observer writes keeps the
    /// order the runs were made in.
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

    /// After each run: every curve so far (this run's last), the run's agent, and whether
    /// the run was stopped before its budget.
    ///
    /// # Errors
    /// Stops the comparison with this error.
    fn on_run_finished(
        &mut self,
        curves: &[CurvePoint],
        agent: &DynAgent,
        stopped: bool,
    ) -> Result<()> {
        let _ = (curves, agent, stopped);
        Ok(())
    }

    /// How many iterations apart a run's training state is handed to
    /// [`on_checkpoint`](Self::on_checkpoint) (also after a run's last iteration and when
    /// stopped); 0, the default: never.
    fn checkpoint_every(&self) -> usize {
        0
    }

    /// A run's training state after its iteration `state.iteration` (see
    /// [`checkpoint_every`](Self::checkpoint_every)), with every curve so far: this run's
    /// points up to that iteration last. What [`StoppedRun`] resumes from.
    ///
    /// # Errors
    /// Stops the comparison with this error.
    fn on_checkpoint(
        &mut self,
        curves: &[CurvePoint],
        algorithm: Algorithm,
        seed: u64,
        state: &TrainingState,
    ) -> Result<()> {
        let _ = (curves, algorithm, seed, state);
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

/// What an earlier comparison with the same settings left to go on from: its finished runs
/// (their whole curves, see [`finished_runs`]) and the runs it stopped midway.
#[derive(Clone, Debug, Default)]
pub struct Earlier {
    /// Points of whole runs: these runs are not run again.
    pub finished: Vec<CurvePoint>,
    /// Runs stopped midway: each goes on from its checkpoint.
    pub stopped: Vec<StoppedRun>,
}

/// Whole runs of an earlier comparison, none stopped midway.
impl From<Vec<CurvePoint>> for Earlier {
    fn from(finished: Vec<CurvePoint>) -> Self {
        Self {
            finished,
            stopped: Vec::new(),
        }
    }
}

/// A run an earlier comparison stopped midway: its points up to its checkpoint and the
/// checkpoint's training state. Resumed, it gives the uninterrupted run's points, bit for bit
/// (timings aside).
#[derive(Clone, Debug)]
pub struct StoppedRun {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The seed.
    pub seed: u64,
    /// Its points, iterations `0..state.iteration`.
    pub points: Vec<CurvePoint>,
    /// The agent's state after those iterations.
    pub state: TrainingState,
}

impl StoppedRun {
    /// `algorithm`'s run on `seed` from an earlier comparison's `points` (all its runs') and
    /// the run's checkpoint `state`: its points before the checkpoint, or `None` if `points`
    /// does not hold every one of them (a curve written before the checkpoint was).
    pub fn from_points(
        points: &[CurvePoint],
        algorithm: Algorithm,
        seed: u64,
        state: TrainingState,
    ) -> Option<Self> {
        let run = Self {
            algorithm,
            seed,
            points: points
                .iter()
                .filter(|p| p.algorithm == algorithm && p.seed == seed)
                .filter(|p| p.stats.iteration < state.iteration)
                .cloned()
                .collect(),
            state,
        };
        run.is_whole().then_some(run)
    }

    /// Whether its points are its iterations `0..state.iteration`, in order.
    fn is_whole(&self) -> bool {
        self.points.len() == self.state.iteration
            && self
                .points
                .iter()
                .enumerate()
                .all(|(i, p)| p.stats.iteration == i)
    }
}

/// Runs every algorithm of `spec` on every seed, except the runs `earlier` finished; a run
/// it stopped midway goes on from its checkpoint.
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
/// let comparison = compare(&catalog, &spec, Default::default(), &mut ()).unwrap();
/// assert_eq!(comparison.curves.len(), 8); // 2 algorithms x 2 seeds x 2 iterations
/// assert_eq!(comparison.summary.len(), 2);
/// ```
///
/// # Errors
/// An empty list of algorithms or seeds; a stopped run whose points do not match its
/// checkpoint; a run's error; the observer's.
pub fn compare(
    catalog: &EnvCatalog,
    spec: &CompareSpec,
    earlier: Earlier,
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
    let Earlier {
        finished: mut curves,
        stopped: mut stopped_runs,
    } = earlier;
    for run in &stopped_runs {
        if !run.is_whole() {
            return Err(RlError::InvalidConfig(format!(
                "{} seed {}: its checkpoint is after iteration {} but its curve has {} points",
                run.algorithm,
                run.seed,
                run.state.iteration,
                run.points.len()
            )));
        }
    }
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
            let resume = stopped_runs
                .iter()
                .position(|r| r.algorithm == algorithm && r.seed == seed)
                .map(|i| stopped_runs.swap_remove(i));
            let run = RunSpec {
                algorithm,
                seed,
                settings: spec.settings.clone(),
                checkpoint_every: observer.checkpoint_every(),
            };
            let state = resume.map(|r| {
                curves.extend(r.points);
                r.state
            });
            let mut forward = Forward {
                inner: observer,
                curves: &mut curves,
                algorithm,
                seed,
            };
            let outcome = crate::run(catalog, &run, state.as_ref(), &mut forward)?;
            // The run's points are in `curves` already (`Forward::on_point`).
            observer.on_run_finished(&curves, &outcome.agent, outcome.stopped)?;
            if outcome.stopped {
                stopped = true;
                break 'runs;
            }
        }
    }
    // However the runs were made (finished ones read back or copied in come first).
    crate::curve::sort_runs(&mut curves, &spec.algorithms, &spec.seeds);
    let summary = summarize(&curves);
    Ok(Comparison {
        curves,
        summary,
        stopped,
    })
}

/// A comparison's observer as one run's: it adds the run's points to the comparison's
/// curves as they come, so that a checkpoint sees every point before it.
struct Forward<'a> {
    inner: &'a mut dyn CompareObserver,
    curves: &'a mut Vec<CurvePoint>,
    algorithm: Algorithm,
    seed: u64,
}

impl RunObserver for Forward<'_> {
    fn on_point(&mut self, point: &CurvePoint) {
        self.inner.on_point(point);
        self.curves.push(point.clone());
    }

    fn on_checkpoint(&mut self, state: &TrainingState) -> Result<()> {
        self.inner
            .on_checkpoint(self.curves, self.algorithm, self.seed, state)
    }

    fn should_stop(&mut self) -> bool {
        self.inner.should_stop()
    }
}

/// The points of the runs in `points` that finished a budget of exactly `steps` env steps
/// (their last iteration is the first to reach it, and was evaluated); an interrupted run's
/// points are dropped, to be run again.
pub fn finished_runs(points: &[CurvePoint], steps: usize) -> Vec<CurvePoint> {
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
