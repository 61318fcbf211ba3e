//! `cassie-stand`: the planar Cassie standing task of the study, in either action space, on
//! the built-in model or a user's MJCF file; evaluated by how well it stands.

use std::path::PathBuf;

use rl_algos::{PpoConfig, ReinforceConfig, TrpoConfig};
use serde::{Deserialize, Serialize};

use super::env::{CatalogEnv, EnvDefaults};
use crate::config::BaselineConfig;
use crate::evaluation::{EvalSummary, Metric, Success};

/// A policy stands when it holds on for the full episode in at least this fraction of the
/// episodes ...
pub const STANDING_FRACTION: f64 = 0.9;
/// ... with a mean pelvis height error of at most this (m).
pub const STANDING_HEIGHT_ERROR: f64 = 0.05;

/// The action space of `cassie-stand` (see `rl_envs::cassie::CassieActionSpace`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActionSpace {
    /// 6 motor torques.
    #[default]
    Torque,
    /// 7 task-space accelerations through the operational-space controller.
    OperationalSpace,
}

/// The options of `cassie-stand` (the config's `env` section, or `--set env.KEY=VALUE`).
///
/// ```
/// let o: rl_runner::catalog::CassieStandOptions =
///     serde_json::from_str(r#"{"action_space": "operational-space"}"#).unwrap();
/// assert!(o.model.is_none());
/// assert!(serde_json::from_str::<rl_runner::catalog::CassieStandOptions>(r#"{"actions": 1}"#).is_err());
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CassieStandOptions {
    /// Action space.
    #[serde(default)]
    pub action_space: ActionSpace,
    /// A Cassie MJCF file (free-floating, like MuJoCo Menagerie's cassie.xml, or planar)
    /// instead of the built-in model; stored absolute.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PathBuf>,
    /// Push the robot during training and evaluation episodes, at most once each, with a
    /// random impulse at a random step (the push-trained stand); absent: never (the study's
    /// task). Robustness sweeps push on their own terms instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pushes: Option<PushOptions>,
    /// The weight of the squared height error in the reward; absent: the study's 5
    /// (`rl_envs::cassie::STUDY_HEIGHT_WEIGHT`). The torque-space height preset raises it
    /// (`configs/cassie-torque-height.json`; docs/cassie.md, "The height weight").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_weight: Option<f64>,
    /// The weight of the squared action in the reward; absent: the study's 0.01
    /// (`rl_envs::cassie::STUDY_EFFORT_WEIGHT`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort_weight: Option<f64>,
    /// The weight of each foot's squared horizontal offset from the pelvis in the reward;
    /// absent: the study's 2 (`rl_envs::cassie::STUDY_FOOT_WEIGHT`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub foot_weight: Option<f64>,
    /// The weight of the support term in the reward, which pays for the capture point's
    /// margin inside the feet's support (`rl_envs::cassie::CassieStand::set_support_weight`);
    /// absent: 0, the study's reward.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_weight: Option<f64>,
    /// The margin (m) beyond which the support term pays no more; absent:
    /// `rl_envs::cassie::SUPPORT_MARGIN_CAP` (0.25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_margin_cap: Option<f64>,
}

/// The pushes of a push-trained `cassie-stand` (`env.pushes`): one per episode with
/// probability `probability`, at a control step uniform in `first_step..=last_step`, of an
/// impulse uniform in `min_impulse..=max_impulse` N s along the walking direction, forwards or
/// backwards with equal chance; with a `ramp`, training's pushes grow from none at its
/// `start_step` env steps to full size at its `end_step` (evaluations push at full size).
///
/// ```
/// let p: rl_runner::catalog::PushOptions = serde_json::from_str(
///     r#"{"first_step": 50, "last_step": 800, "min_impulse": 4, "max_impulse": 14,
///         "ramp": {"start_step": 1000000, "end_step": 2000000}}"#,
/// ).unwrap();
/// assert_eq!(p.probability, 1.0);
/// assert_eq!(p.ramp.unwrap().end_step, 2_000_000);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushOptions {
    /// The chance that an episode is pushed, in [0, 1] (default 1).
    #[serde(default = "always")]
    pub probability: f64,
    /// The earliest control step (5 ms each) of a push.
    pub first_step: usize,
    /// The latest control step of a push.
    pub last_step: usize,
    /// The smallest impulse's size (N s).
    pub min_impulse: f64,
    /// The largest impulse's size (N s).
    pub max_impulse: f64,
    /// Pushes that grow over training (a curriculum in env steps); absent: full size from
    /// the first batch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<rl_core::step_ramp::StepRamp>,
}

fn always() -> f64 {
    1.0
}

/// The planar Cassie standing task.
pub struct CassieStandEnv;

/// Standing: [`STANDING_FRACTION`] of the episodes full length with a mean height error of
/// at most [`STANDING_HEIGHT_ERROR`].
fn stands(summary: &EvalSummary) -> bool {
    summary.full_length_fraction() >= STANDING_FRACTION
        && summary
            .mean_metric("HeightError")
            .is_some_and(|e| e <= STANDING_HEIGHT_ERROR)
}

/// What is the same with and without MuJoCo.
macro_rules! cassie_common {
    () => {
        fn name(&self) -> &'static str {
            "cassie-stand"
        }

        fn about(&self) -> &'static str {
            "the planar Cassie standing task of the study (MuJoCo)"
        }

        /// The study's settings (batch 15000, paths of 1000, gamma 0.99, KL 0.005, initial
        /// std 2.0) and rllab's linear baseline.
        fn defaults(&self, _: &CassieStandOptions) -> EnvDefaults {
            EnvDefaults {
                trpo: TrpoConfig::default(),
                reinforce: ReinforceConfig::default(),
                ppo: PpoConfig::default(),
                baseline: BaselineConfig::Linear,
                algorithm_baselines: Default::default(),
            }
        }

        fn files<'a>(&self, options: &'a mut CassieStandOptions) -> Vec<&'a mut PathBuf> {
            options.model.iter_mut().collect()
        }

        fn metrics(&self) -> &'static [Metric] {
            const METRICS: &[Metric] = &[Metric::mean("HeightError", "height error (m)")];
            METRICS
        }

        fn success(&self) -> Option<Success> {
            Some(Success {
                label: "stands",
                criterion: ">= 90% full-length episodes, mean height error <= 5 cm",
                test: stands,
            })
        }
    };
}

#[cfg(feature = "mujoco")]
pub(super) mod with_mujoco {
    use rl_core::{Result, RlError};
    use rl_envs::cassie::{CassieActionSpace, CassieStand, StandingCassie};

    use super::*;
    use crate::catalog::env::Factory;
    use crate::evaluation::Perturbation;
    use crate::render::{FilmStyle, Frame, Renderer};

    impl CassieStandEnv {
        /// The model (with its standing pose, searched once) and the action space.
        fn standing(options: &CassieStandOptions) -> Result<(StandingCassie, CassieActionSpace)> {
            let cassie = match &options.model {
                Some(path) => StandingCassie::from_file(path)?,
                None => StandingCassie::builtin()?,
            };
            let kind = match options.action_space {
                ActionSpace::Torque => CassieActionSpace::Torque,
                ActionSpace::OperationalSpace => CassieActionSpace::OperationalSpace,
            };
            Ok((cassie, kind))
        }
    }

    /// The options' reward weights (height, effort, feet, support) on `env`, each where given.
    fn set_reward_weights(env: &mut CassieStand, options: &CassieStandOptions) -> Result<()> {
        if let Some(w) = options.height_weight {
            env.set_height_weight(w)?;
        }
        if let Some(w) = options.effort_weight {
            env.set_effort_weight(w)?;
        }
        if let Some(w) = options.foot_weight {
            env.set_foot_weight(w)?;
        }
        if let Some(w) = options.support_weight {
            env.set_support_weight(w)?;
        }
        if let Some(cap) = options.support_margin_cap {
            env.set_support_margin_cap(cap)?;
        }
        Ok(())
    }

    impl CatalogEnv for CassieStandEnv {
        type Options = CassieStandOptions;
        type Env = CassieStand;

        cassie_common!();

        fn factory(&self, options: &CassieStandOptions) -> Result<Factory<CassieStand>> {
            let (cassie, kind) = Self::standing(options)?;
            let pushes = options
                .pushes
                .as_ref()
                .map(|p| rl_envs::cassie::RandomPushes {
                    probability: p.probability,
                    first_step: p.first_step,
                    last_step: p.last_step,
                    min_impulse: p.min_impulse,
                    max_impulse: p.max_impulse,
                    ramp: p.ramp,
                });
            let weights = options.clone();
            let make = move || -> Result<CassieStand> {
                let mut env = cassie.env(kind)?;
                env.set_random_pushes(pushes)?;
                set_reward_weights(&mut env, &weights)?;
                Ok(env)
            };
            // One env first, so that a failure is an error here, not a panic in the factory.
            make()?;
            Ok(Factory::new(move || make().expect("built once already")))
        }

        fn measure(&self, env: &CassieStand, values: &mut [f64]) {
            values[0] = (env.pelvis_height() - env.target_height()).abs();
        }

        fn perturbed(
            &self,
            options: &CassieStandOptions,
            perturbation: &Perturbation,
        ) -> Result<CassieStand> {
            if perturbation.is_none() {
                // The task as trained, its random pushes (if any) included.
                return Ok(self.factory(options)?.make());
            }
            // A sweep's own pushes and starts, instead of the task's random pushes.
            let (model, kind) = Self::standing(options)?;
            let mut env = model.env(kind)?;
            let scale = perturbation.reset_noise_scale;
            if !(scale.is_finite() && scale >= 0.0) {
                return Err(RlError::InvalidConfig(format!(
                    "the reset noise scale must be a non-negative number, not {scale}"
                )));
            }
            env.set_reset_noise(rl_envs::cassie::RESET_NOISE * scale)?;
            set_reward_weights(&mut env, options)?;
            env.set_push(
                perturbation
                    .push
                    .map(|(at_step, impulse)| rl_envs::cassie::Push { at_step, impulse }),
            )?;
            Ok(env)
        }

        fn renderer(&self) -> Option<&dyn Renderer<CassieStand>> {
            Some(&CassieRenderer)
        }
    }

    /// The stick figure from MuJoCo's body positions; the scripted task-space standing
    /// controller as the policy-free driver.
    struct CassieRenderer;

    /// Seconds of one control step (200 Hz).
    const CONTROL_STEP_SECONDS: f64 = 0.005;

    /// The planar Cassie's frame at control step `step`: its stick figure from MuJoCo's
    /// body positions, the pelvis height, and `caption` after the time (shared by the
    /// standing and the walking task's renderers).
    pub(in crate::catalog) fn cassie_frame(
        body: &CassieStand,
        step: usize,
        caption: &str,
    ) -> Frame {
        let height = body.pelvis_height();
        Frame {
            step,
            height,
            segments: body.skeleton(),
            fallen: height < rl_envs::cassie::FALL_HEIGHT,
            label: format!("t {:.2} s, {caption}", step as f64 * CONTROL_STEP_SECONDS),
        }
    }

    /// How the planar Cassie's films look; `after_training` names `train`'s picture.
    pub(in crate::catalog) fn cassie_film_style(after_training: &'static str) -> FilmStyle {
        FilmStyle {
            step_seconds: CONTROL_STEP_SECONDS,
            floor: true,
            reach: None,
            // 20 frames a second of the 200 Hz control.
            animation_every: 10,
            height_name: "pelvis height",
            after_training,
        }
    }

    impl Renderer<CassieStand> for CassieRenderer {
        fn frame(&self, env: &CassieStand, step: usize) -> Frame {
            cassie_frame(env, step, &format!("h {:.3} m", env.pelvis_height()))
        }

        fn style(&self) -> FilmStyle {
            cassie_film_style("stance")
        }

        fn scripted_action(&self, env: &mut CassieStand) -> Option<Result<Vec<f32>>> {
            Some(env.standing_action())
        }
    }
}

#[cfg(not(feature = "mujoco"))]
impl CatalogEnv for CassieStandEnv {
    type Options = CassieStandOptions;
    /// Never made: without MuJoCo the factory is an error.
    type Env = rl_envs::PointMass;

    cassie_common!();

    fn factory(&self, _: &CassieStandOptions) -> rl_core::Result<super::env::Factory<Self::Env>> {
        Err(super::env::needs_mujoco(self.name()))
    }

    fn perturbed(
        &self,
        options: &CassieStandOptions,
        _: &crate::evaluation::Perturbation,
    ) -> rl_core::Result<Self::Env> {
        self.factory(options).map(|f| f.make())
    }
}
