//! `cassie-walk`: the planar Cassie walks forward at a commanded speed, in torque space
//! (`rl_envs::cassie::CassieWalk`); evaluated by its speed against the command, its falls and
//! its steps.

use serde::{Deserialize, Serialize};

use super::env::{CatalogEnv, EnvDefaults};
use crate::config::BaselineConfig;
use crate::evaluation::{EvalSummary, Metric, Success};

/// A walk succeeds when at least this fraction of the episodes run the full 10 s ...
pub const WALKING_FRACTION: f64 = 0.9;
/// ... at a mean speed within this of the command (m/s; the mean over episodes of each
/// episode's distance from its command) ...
pub const WALKING_SPEED_ERROR: f64 = 0.1;
/// ... with at least this many touchdowns of each foot per episode, on average.
pub const WALKING_TOUCHDOWNS: f64 = 5.0;

/// The options of `cassie-walk` (the config's `env` section, or `--set env.KEY=VALUE`).
///
/// ```
/// let o: rl_runner::catalog::CassieWalkOptions =
///     serde_json::from_str(r#"{"command": 0.5}"#).unwrap();
/// assert_eq!(o.command, Some(0.5));
/// assert!(serde_json::from_str::<rl_runner::catalog::CassieWalkOptions>(r#"{"speed": 1}"#).is_err());
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CassieWalkOptions {
    /// Walk at this speed (m/s) in every episode; absent: a command drawn per episode from
    /// 0.3-1.0 m/s (training). Evaluate at 0.5 and 1.0 with `evaluate --command 0.5`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<f64>,
}

/// The planar Cassie walking task.
pub struct CassieWalkEnv;

/// The evaluation's metrics, in the order `measure` writes them.
const METRICS: &[Metric] = &[
    Metric::mean("ForwardSpeed", "forward speed (m/s)"),
    Metric::mean("SpeedError", "mean speed minus command, signed (m/s)"),
    Metric::at_end("Distance", "distance (m)"),
    Metric::at_end("LeftTouchdowns", "left touchdowns"),
    Metric::at_end("RightTouchdowns", "right touchdowns"),
];

/// Walking: [`WALKING_FRACTION`] of the episodes full length, each episode's mean speed within
/// [`WALKING_SPEED_ERROR`] of its command on average, each foot at least
/// [`WALKING_TOUCHDOWNS`] steps per episode on average.
fn walks(summary: &EvalSummary) -> bool {
    let metric = |name| summary.mean_metric(name).unwrap_or(f64::NAN);
    // Each episode's own error: episodes too fast and too slow must not cancel.
    let speed_error = summary
        .metric_values("SpeedError")
        .map_or(f64::NAN, |errors| {
            errors.iter().map(|e| e.abs()).sum::<f64>() / errors.len().max(1) as f64
        });
    summary.full_length_fraction() >= WALKING_FRACTION
        && speed_error <= WALKING_SPEED_ERROR
        && metric("LeftTouchdowns").min(metric("RightTouchdowns")) >= WALKING_TOUCHDOWNS
}

/// The walking presets (docs/cassie.md, "cassie-walk"): paths of 10 s (2000 steps) in
/// batches of 20000, gamma 0.99, GAE 0.95, a 64 x 64 tanh policy on normalised observations
/// (filter updates that keep the actions) of initial std 0.3 in the [-1, 1] torque range, an
/// MLP value function with normalised inputs and targets. TRPO: KL radius 0.02 with the
/// whole batch in the Fisher products; PPO: the PPO paper's update (10 epochs, Adam 3e-4,
/// clip 0.2) on minibatches of 512.
fn defaults() -> EnvDefaults {
    let policy = rl_core::GaussianMlpConfig {
        hidden_sizes: vec![64, 64],
        init_std: 0.3,
        normalize_observations: true,
        keep_actions_on_filter_update: true,
        ..rl_core::GaussianMlpConfig::default()
    };
    let common = rl_core::PolicyGradientConfig {
        batch_size: 20_000,
        max_path_length: 2000,
        advantage: rl_core::AdvantageConfig {
            discount: 0.99,
            gae_lambda: 0.95,
            normalize: true,
        },
        policy,
        seed: 0,
    };
    let mut defaults = EnvDefaults::for_env(common);
    defaults.trpo.step_size = 0.02;
    defaults.ppo.minibatch_size = 512;
    defaults.baseline = BaselineConfig::Mlp(rl_core::MlpBaselineConfig {
        normalize_inputs: true,
        normalize_outputs: true,
        ..rl_core::MlpBaselineConfig::default()
    });
    defaults
}

/// What is the same with and without MuJoCo.
macro_rules! cassie_walk_common {
    () => {
        fn name(&self) -> &'static str {
            "cassie-walk"
        }

        fn about(&self) -> &'static str {
            "the planar Cassie walks at a commanded speed, in torque space (MuJoCo)"
        }

        fn defaults(&self, _: &CassieWalkOptions) -> EnvDefaults {
            defaults()
        }

        fn metrics(&self) -> &'static [Metric] {
            METRICS
        }

        fn success(&self) -> Option<Success> {
            Some(Success {
                label: "walks",
                criterion: ">= 90% full 10 s episodes, mean speed within 0.1 m/s of the command, \
                            >= 5 touchdowns per foot",
                test: walks,
            })
        }
    };
}

#[cfg(feature = "mujoco")]
mod with_mujoco {
    use rl_core::Result;
    use rl_envs::cassie::{CassieWalk, StandingCassie};

    use super::*;
    use crate::catalog::cassie::with_mujoco::{cassie_film_style, cassie_frame};
    use crate::catalog::env::Factory;
    use crate::render::{FilmStyle, Frame, Renderer};

    impl CatalogEnv for CassieWalkEnv {
        type Options = CassieWalkOptions;
        type Env = CassieWalk;

        cassie_walk_common!();

        fn factory(&self, options: &CassieWalkOptions) -> Result<Factory<CassieWalk>> {
            let cassie = StandingCassie::builtin()?;
            let command = options.command;
            let make = move || -> Result<CassieWalk> {
                let mut env = CassieWalk::on(&cassie)?;
                env.set_command(command)?;
                Ok(env)
            };
            // One env first, so that a bad option is an error here, not a panic in the factory.
            make()?;
            Ok(Factory::new(move || make().expect("built once already")))
        }

        fn measure(&self, env: &CassieWalk, values: &mut [f64]) {
            let [left, right] = env.touchdowns();
            values[0] = env.forward_speed();
            values[1] = env.forward_speed() - env.command();
            values[2] = env.distance();
            values[3] = left as f64;
            values[4] = right as f64;
        }

        fn renderer(&self) -> Option<&dyn Renderer<CassieWalk>> {
            Some(&WalkRenderer)
        }
    }

    /// The stick figure from MuJoCo's body positions, captioned with speed and command.
    struct WalkRenderer;

    impl Renderer<CassieWalk> for WalkRenderer {
        fn frame(&self, env: &CassieWalk, step: usize) -> Frame {
            let caption = format!(
                "{:.2} m/s (command {:.2}), {:.1} m",
                env.forward_speed(),
                env.command(),
                env.distance()
            );
            cassie_frame(env.body(), step, &caption)
        }

        fn style(&self) -> FilmStyle {
            cassie_film_style("gait")
        }
    }
}

#[cfg(not(feature = "mujoco"))]
impl CatalogEnv for CassieWalkEnv {
    type Options = CassieWalkOptions;
    /// Never made: without MuJoCo the factory is an error.
    type Env = rl_envs::PointMass;

    cassie_walk_common!();

    fn factory(&self, _: &CassieWalkOptions) -> rl_core::Result<super::env::Factory<Self::Env>> {
        Err(super::env::needs_mujoco(self.name()))
    }
}
