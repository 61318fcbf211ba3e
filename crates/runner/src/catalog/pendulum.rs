//! `pendulum`: Gymnasium's Pendulum-v1, with its tuned presets and a drawing of the rod.

use rl_algos::PpoConfig;
use rl_core::Result;
use rl_envs::Pendulum;

use super::env::{CatalogEnv, EnvDefaults, Factory, NoOptions};
use crate::Algorithm;
use crate::config::BaselineConfig;
use crate::render::{FilmStyle, Frame, Renderer};

/// Pendulum-v1 ([`Pendulum`]).
pub struct PendulumEnv;

impl CatalogEnv for PendulumEnv {
    type Options = NoOptions;
    type Env = Pendulum;

    fn name(&self) -> &'static str {
        "pendulum"
    }

    fn about(&self) -> &'static str {
        "Gymnasium's Pendulum-v1: swing a rod up and hold it"
    }

    /// Its preset ([`Pendulum::preset`]: gamma 0.95, GAE 0.95, batches of 1000 steps, a
    /// 64 x 64 policy), the algorithms' small-task settings and an MLP value baseline; TRPO
    /// is `pendulum_trpo` and PPO `pendulum_ppo` (below), both exploring with gSDE, and PPO's
    /// critic normalises its inputs and targets (`pendulum_ppo_baseline`).
    fn defaults(&self, _: &NoOptions) -> EnvDefaults {
        EnvDefaults {
            trpo: pendulum_trpo(),
            ppo: pendulum_ppo(),
            algorithm_baselines: [(Algorithm::Ppo, pendulum_ppo_baseline())].into(),
            ..EnvDefaults::for_env(Pendulum::preset())
        }
    }

    fn factory(&self, _: &NoOptions) -> Result<Factory<Pendulum>> {
        Ok(Factory::new(Pendulum::new))
    }

    fn renderer(&self) -> Option<&dyn Renderer<Pendulum>> {
        Some(&PendulumRenderer)
    }
}

/// The pendulum's 64 x 64 policy exploring with gSDE, noise held for 4 steps (RL Zoo's
/// `use_sde` with `sde_sample_freq: 4` on Pendulum for TRPO and PPO), `sigma` starting at 0.5
/// (RL Zoo's TRPO starts at 0.135, which learned slower here).
fn pendulum_gsde_policy() -> rl_core::GaussianMlpConfig {
    rl_core::GaussianMlpConfig {
        init_std: 0.5,
        exploration: rl_core::policy::Exploration::StateDependent { resample_every: 4 },
        ..Pendulum::preset().policy
    }
}

/// TRPO on Pendulum-v1: the small-task settings (KL radius 0.01) on batches of 1000 steps, with
/// gamma 0.98 and GAE 0.9, and the gSDE policy's noise held for 8 steps. Why not the preset's
/// gamma 0.95: the evaluation scores the undiscounted 200-step return, and even the best policy
/// for gamma 0.95 scores -166 over seeds 0-4's evaluation starts, -202 on seed 0's
/// (`examples/pendulum_optimum.rs --discount 0.95`); at 0.98 that bound is -156. Measured on 15
/// seeds against the earlier gamma 0.95 / GAE 0.95 / 4 steps (docs/findings/pendulum.md,
/// "Pendulum-v1").
fn pendulum_trpo() -> rl_algos::TrpoConfig {
    let mut common = rl_core::PolicyGradientConfig {
        policy: rl_core::GaussianMlpConfig {
            exploration: rl_core::policy::Exploration::StateDependent { resample_every: 8 },
            ..pendulum_gsde_policy()
        },
        ..Pendulum::preset()
    };
    common.advantage.discount = 0.98;
    common.advantage.gae_lambda = 0.9;
    rl_algos::TrpoConfig::for_env(common)
}

/// PPO on Pendulum-v1: RL Zoo's PPO update for it (Adam at 1e-3, clip 0.2) and its gSDE
/// exploration on the pendulum's 64 x 64 policy, with batches of 2048 steps, gamma 0.99, GAE
/// 0.9, 5 epochs and an entropy bonus of 0.01 where RL Zoo has 4 x 1024, 0.9, 0.95, 10 and
/// none, and a critic on normalised inputs and targets (`pendulum_ppo_baseline`; RL Zoo
/// normalises observations and rewards instead): those learned better here (the sweep in
/// docs/findings/pendulum.md, "PPO's preset"). Adam's rate falls from 1e-3 at 40k steps to 1e-4
/// at 80k (RL Zoo: fixed): each of seeds 0-14 has swung up by 40k, and the fixed rate's drift
/// after that lost a learned swing-up on 2 of 25 seeds (docs/findings/pendulum.md, "PPO's late
/// falls").
fn pendulum_ppo() -> PpoConfig {
    let mut common = rl_core::PolicyGradientConfig {
        batch_size: 2048,
        policy: pendulum_gsde_policy(),
        ..Pendulum::preset()
    };
    common.advantage.discount = 0.99;
    common.advantage.gae_lambda = 0.9;
    PpoConfig {
        learning_rate: 1e-3,
        learning_rate_schedule: Some(rl_core::LearningRateSchedule {
            final_learning_rate: 1e-4,
            start_step: 40_000,
            end_step: 80_000,
        }),
        entropy_coefficient: 0.01,
        epochs: 5,
        ..PpoConfig::for_env(common)
    }
}

/// PPO's critic: the shared MLP value function with its inputs and its targets normalised.
/// With the raw targets (returns in the hundreds) PPO first reached -200 at 35-77k steps
/// where this one reaches it at 24-35k; TRPO keeps the raw one, with which it reaches -200
/// sooner on seed 0 (63k against 91k).
fn pendulum_ppo_baseline() -> BaselineConfig {
    BaselineConfig::Mlp(rl_core::MlpBaselineConfig {
        normalize_inputs: true,
        normalize_outputs: true,
        ..rl_core::MlpBaselineConfig::default()
    })
}

/// The 1 m rod from its pivot.
struct PendulumRenderer;

impl Renderer<Pendulum> for PendulumRenderer {
    fn frame(&self, env: &Pendulum, step: usize) -> Frame {
        let theta = env.state[0];
        Frame {
            step,
            height: theta.cos(),
            segments: vec![[[0.0, 0.0], [theta.sin(), theta.cos()]]],
            fallen: false,
            label: format!(
                "t {:.2} s, {:.0} deg from upright",
                step as f64 * 0.05,
                wrapped_degrees(theta)
            ),
        }
    }

    fn style(&self) -> FilmStyle {
        FilmStyle {
            step_seconds: 0.05,
            floor: false,
            reach: Some(1.0),
            animation_every: 1,
            height_name: "tip height",
            after_training: "swing-up",
        }
    }
}

/// `theta` (rad) as degrees in (-180, 180].
fn wrapped_degrees(theta: f64) -> f64 {
    let d = theta.to_degrees().rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}
