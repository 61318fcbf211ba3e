//! One training run: the agent of a spec trained to its budget, evaluated on its schedule,
//! checkpointed, and stopped when the observer says so.

use std::ops::ControlFlow;
use std::time::Instant;

use rl_algos::TrainingState;
use rl_core::{Policy, Result};

use crate::agent::DynAgent;
use crate::catalog::EnvCatalog;
use crate::curve::{CurvePoint, Evaluation};
use crate::evaluation::Perturbation;
use crate::spec::RunSpec;

/// What a run tells its caller, and how the caller stops it.
pub trait RunObserver {
    /// After every iteration (evaluated or not).
    fn on_point(&mut self, point: &CurvePoint) {
        let _ = point;
    }

    /// With the agent's training state, every `checkpoint_every` iterations, after the last
    /// one and when stopped.
    ///
    /// # Errors
    /// Stops the run with this error.
    fn on_checkpoint(&mut self, state: &TrainingState) -> Result<()> {
        let _ = state;
        Ok(())
    }

    /// Asked before each iteration's evaluation: `true` ends the run after this iteration,
    /// evaluated and checkpointed as the last one is (e.g. on Ctrl-C).
    fn should_stop(&mut self) -> bool {
        false
    }
}

/// An observer that only watches the points.
impl<F: FnMut(&CurvePoint)> RunObserver for F {
    fn on_point(&mut self, point: &CurvePoint) {
        self(point);
    }
}

/// What a run produced.
pub struct RunOutcome {
    /// The curve's new points (from the resumed iteration on, after a resume).
    pub curve: Vec<CurvePoint>,
    /// The trained agent.
    pub agent: DynAgent,
    /// Whether the observer stopped it before its budget.
    pub stopped: bool,
}

/// Trains `spec`'s agent (on `catalog`'s env), from `resume` if given (a state saved by a run
/// of the same spec), telling `observer` as it goes.
///
/// ```
/// use rl_runner::{Algorithm, EnvCatalog, Overrides, RunSettings, RunSpec, config::RunConfig};
/// let catalog = EnvCatalog::builtin();
/// let mut config = RunConfig::default();
/// config.set("trpo.batch_size", "200").unwrap();
/// let overrides = Overrides { steps: Some(400), threads: Some(1), ..Overrides::default() };
/// let settings = RunSettings::resolve(&catalog, &config, &overrides).unwrap();
/// let spec = RunSpec { algorithm: Algorithm::Trpo, seed: 0, settings, checkpoint_every: 0 };
/// let outcome = rl_runner::run(&catalog, &spec, None, &mut |_: &rl_runner::CurvePoint| {}).unwrap();
/// assert_eq!(outcome.curve.len(), 2);
/// assert!(outcome.curve[1].eval.is_some()); // the last iteration is evaluated
/// ```
///
/// # Errors
/// As the agent's, or the observer's checkpoint; a state that does not fit the spec's agent.
pub fn run(
    catalog: &EnvCatalog,
    spec: &RunSpec,
    resume: Option<&TrainingState>,
    observer: &mut dyn RunObserver,
) -> Result<RunOutcome> {
    let settings = &spec.settings;
    let entry = catalog.get(&settings.env.name)?;
    // The full check, without building an env only to learn its sizes: the agent's policy
    // has them.
    settings.check_sizes(spec.algorithm)?;
    let mut agent = entry.agent(spec)?;
    let policy = agent.policy();
    settings.check_memory(
        spec.algorithm,
        policy.observation_dim(),
        policy.action_dim(),
    )?;
    if let Some(state) = resume {
        agent.restore(state)?;
    }
    let mut evaluator = entry
        .evaluator(&settings.env.options, &Perturbation::default())?
        .with_threads(settings.threads)?;
    let (total, mut curve, mut stopped) = (settings.steps, Vec::new(), false);
    while !stopped && agent.total_env_steps() < total {
        // Iterations until the next checkpoint is due.
        agent.learn_with(total, &mut |stats, policy| {
            stopped = observer.should_stop();
            let last = stats.total_env_steps >= total || stopped;
            let number = stats.iteration + 1;
            let eval = if last || number % settings.eval_every == 0 {
                let start = Instant::now();
                let summary =
                    evaluator.evaluate(policy, settings.eval_episodes, spec.evaluation_seed())?;
                Some(Evaluation::of(&summary, start.elapsed().as_secs_f64()))
            } else {
                None
            };
            let point = CurvePoint {
                algorithm: spec.algorithm,
                env: settings.env.name.clone(),
                seed: spec.seed,
                run: String::new(),
                stats: stats.clone(),
                eval,
            };
            observer.on_point(&point);
            curve.push(point);
            let checkpoint_due = spec.checkpoint_every > 0 && number % spec.checkpoint_every == 0;
            Ok(if last || checkpoint_due {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            })
        })?;
        observer.on_checkpoint(&agent.training_state()?)?;
    }
    Ok(RunOutcome {
        curve,
        agent,
        stopped,
    })
}
