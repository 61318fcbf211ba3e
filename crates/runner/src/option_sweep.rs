//! A saved policy evaluated at several values of one numeric env option: `cassie-walk`'s
//! measured speed against its commanded speed (`command`), or any env's metric against any
//! of its numeric options.

use rl_core::{GaussianMlpPolicy, Result, RlError};
use serde_json::{Map, Value};

use crate::catalog::EnvEntry;
use crate::evaluation::{EvalSummary, Perturbation};

/// What to sweep: the option `key`, its `values`, and the evaluation at each value.
#[derive(Clone, Debug, PartialEq)]
pub struct OptionSweep {
    /// The env option (a key of the config's `env` section), e.g. `command`.
    pub key: String,
    /// The values it takes, in order.
    pub values: Vec<f64>,
    /// Episodes at each value.
    pub episodes: usize,
    /// Seed of the first episode's reset at each value (then seed + 1, ...).
    pub seed: u64,
    /// Episodes run side by side, one env per thread ([`crate::evaluation::Evaluator::with_threads`]);
    /// any number gives the same points.
    pub threads: usize,
}

/// One value of the sweep and the evaluation there.
#[derive(Clone, Debug)]
pub struct OptionPoint {
    /// The option's value.
    pub value: f64,
    /// The evaluation episodes at it.
    pub summary: EvalSummary,
}

impl OptionPoint {
    /// The mean and the standard deviation over episodes of the metric `name`, if the env
    /// measures it.
    pub fn metric_mean_std(&self, name: &str) -> Option<(f64, f64)> {
        let values = self.summary.metric_values(name)?;
        Some(crate::summary::mean_std(&values))
    }
}

/// Evaluates `policy` on `env` with `options` (resolved), the option `sweep.key` set to each
/// value in turn.
///
/// ```no_run
/// # fn demo(policy: &rl_core::GaussianMlpPolicy) -> rl_core::Result<()> {
/// use rl_runner::option_sweep::{OptionSweep, measure};
/// let catalog = rl_runner::EnvCatalog::builtin();
/// let walk = catalog.get("cassie-walk")?;
/// let options = walk.resolve_options(&serde_json::Map::new())?;
/// let sweep = OptionSweep {
///     key: "command".into(),
///     values: vec![0.5, 1.0],
///     episodes: 10,
///     seed: 0,
///     threads: 2,
/// };
/// for point in measure(walk, &options, policy, &sweep)? {
///     println!("{}: {:?}", point.value, point.metric_mean_std("ForwardSpeed"));
/// }
/// # Ok(()) }
/// ```
///
/// # Errors
/// No values or no episodes; a value the env refuses for that option (naming it); an
/// evaluation error.
pub fn measure(
    env: &dyn EnvEntry,
    options: &Map<String, Value>,
    policy: &GaussianMlpPolicy,
    sweep: &OptionSweep,
) -> Result<Vec<OptionPoint>> {
    if sweep.values.is_empty() || sweep.episodes == 0 {
        return Err(RlError::InvalidConfig(
            "an option sweep needs at least one value and one episode".into(),
        ));
    }
    sweep
        .values
        .iter()
        .map(|&value| {
            let number = serde_json::Number::from_f64(value).ok_or_else(|| {
                RlError::InvalidConfig(format!("{}: {value} is not a finite number", sweep.key))
            })?;
            let mut section = options.clone();
            section.insert(sweep.key.clone(), Value::Number(number));
            let refused = |e: RlError| {
                RlError::InvalidConfig(format!("{} = {value} on {}: {e}", sweep.key, env.name()))
            };
            let resolved = env.resolve_options(&section).map_err(refused)?;
            let mut evaluator = env
                .evaluator(&resolved, &Perturbation::default())
                .map_err(refused)?
                .with_threads(sweep.threads)?;
            let summary = evaluator.evaluate(policy, sweep.episodes, sweep.seed)?;
            Ok(OptionPoint { value, summary })
        })
        .collect()
}
