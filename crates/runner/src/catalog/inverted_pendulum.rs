//! `inverted-pendulum`: Gymnasium's InvertedPendulum-v5 (MuJoCo), balanced for 1000 steps.

use super::env::{CatalogEnv, EnvDefaults, NoOptions};
use crate::evaluation::{EvalSummary, Success};

/// InvertedPendulum-v5 (`rl_envs::gymnasium::InvertedPendulum`).
pub struct InvertedPendulumEnv;

/// Balanced: every evaluation episode runs the full 1000 steps.
fn balances(summary: &EvalSummary) -> bool {
    summary.full_length_fraction() >= 1.0
}

/// The balancing tasks' success: [`balances`].
pub(super) fn balancing() -> Success {
    Success {
        label: "balances",
        criterion: "every episode the full 1000 steps",
        test: balances,
    }
}

/// RL Zoo's settings for InvertedPendulum (TRPO and PPO: batches of 2048 to 5000 steps,
/// gamma 0.99, GAE 0.95; here batches of 5000 on a 64 x 64 policy), paths of Gymnasium's
/// 1000 steps, an MLP value baseline.
pub(super) fn defaults() -> EnvDefaults {
    EnvDefaults::for_env(rl_core::PolicyGradientConfig {
        batch_size: 5000,
        max_path_length: 1000,
        advantage: rl_core::AdvantageConfig {
            discount: 0.99,
            gae_lambda: 0.95,
            normalize: true,
        },
        ..rl_envs::Pendulum::preset()
    })
}

/// What is the same with and without MuJoCo.
macro_rules! inverted_pendulum_common {
    () => {
        fn name(&self) -> &'static str {
            "inverted-pendulum"
        }

        fn about(&self) -> &'static str {
            "Gymnasium's InvertedPendulum-v5: balance a pole on a cart (MuJoCo)"
        }

        fn defaults(&self, _: &NoOptions) -> EnvDefaults {
            defaults()
        }

        fn success(&self) -> Option<Success> {
            Some(balancing())
        }
    };
}

#[cfg(feature = "mujoco")]
mod with_mujoco {
    use rl_core::Result;
    use rl_envs::gymnasium::InvertedPendulum;

    use super::*;
    use crate::catalog::env::Factory;
    use crate::render::{FilmStyle, Frame, Renderer};

    impl CatalogEnv for InvertedPendulumEnv {
        type Options = NoOptions;
        type Env = InvertedPendulum;

        inverted_pendulum_common!();

        fn factory(&self, _: &NoOptions) -> Result<Factory<InvertedPendulum>> {
            // One env first, so that a failure is an error here, not a panic in the factory.
            InvertedPendulum::new()?;
            Ok(Factory::new(|| {
                InvertedPendulum::new().expect("built once already")
            }))
        }

        fn renderer(&self) -> Option<&dyn Renderer<InvertedPendulum>> {
            Some(&PoleRenderer)
        }
    }

    /// The cart as a bar on the rail, the 0.6 m pole above it.
    struct PoleRenderer;

    impl Renderer<InvertedPendulum> for PoleRenderer {
        fn frame(&self, env: &InvertedPendulum, step: usize) -> Frame {
            let [x, angle] = env.positions();
            let tip = [x + 0.6 * angle.sin(), 0.6 * angle.cos()];
            Frame {
                step,
                height: tip[1],
                segments: vec![[[x, 0.0], tip], [[x - 0.1, 0.0], [x + 0.1, 0.0]]],
                fallen: angle.abs() > InvertedPendulum::MAX_ANGLE,
                label: format!(
                    "t {:.2} s, {:.1} deg",
                    step as f64 * 0.04,
                    angle.to_degrees()
                ),
            }
        }

        fn style(&self) -> FilmStyle {
            FilmStyle {
                step_seconds: 0.04,
                floor: false,
                reach: Some(0.6),
                animation_every: 1,
                height_name: "pole tip height",
                after_training: "balance",
            }
        }
    }
}

#[cfg(not(feature = "mujoco"))]
impl CatalogEnv for InvertedPendulumEnv {
    type Options = NoOptions;
    /// Never made: without MuJoCo the factory is an error.
    type Env = rl_envs::PointMass;

    inverted_pendulum_common!();

    fn factory(&self, _: &NoOptions) -> rl_core::Result<super::env::Factory<Self::Env>> {
        Err(super::env::needs_mujoco(self.name()))
    }
}
