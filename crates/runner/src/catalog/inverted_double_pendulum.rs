//! `inverted-double-pendulum`: Gymnasium's InvertedDoublePendulum-v5 (MuJoCo).

use super::env::{CatalogEnv, EnvDefaults, NoOptions};
use super::inverted_pendulum::{balancing, defaults};
use crate::evaluation::Success;

/// InvertedDoublePendulum-v5 (`rl_envs::gymnasium::InvertedDoublePendulum`), with the
/// inverted pendulum's settings (batches of 5000, paths of 1000, gamma 0.99, GAE 0.95).
pub struct InvertedDoublePendulumEnv;

/// What is the same with and without MuJoCo.
macro_rules! double_pendulum_common {
    () => {
        fn name(&self) -> &'static str {
            "inverted-double-pendulum"
        }

        fn about(&self) -> &'static str {
            "Gymnasium's InvertedDoublePendulum-v5: balance two poles on a cart (MuJoCo)"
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
    use rl_envs::gymnasium::InvertedDoublePendulum;

    use super::*;
    use crate::catalog::env::Factory;
    use crate::render::{FilmStyle, Frame, Renderer};

    impl CatalogEnv for InvertedDoublePendulumEnv {
        type Options = NoOptions;
        type Env = InvertedDoublePendulum;

        double_pendulum_common!();

        fn factory(&self, _: &NoOptions) -> Result<Factory<InvertedDoublePendulum>> {
            // One env first, so that a failure is an error here, not a panic in the factory.
            InvertedDoublePendulum::new()?;
            Ok(Factory::new(|| {
                InvertedDoublePendulum::new().expect("built once already")
            }))
        }

        fn renderer(&self) -> Option<&dyn Renderer<InvertedDoublePendulum>> {
            Some(&PolesRenderer)
        }
    }

    /// The cart as a bar on the rail, the two 0.6 m poles above it.
    struct PolesRenderer;

    impl Renderer<InvertedDoublePendulum> for PolesRenderer {
        fn frame(&self, env: &InvertedDoublePendulum, step: usize) -> Frame {
            let [x, a1, a2] = env.positions();
            let elbow = [x + 0.6 * a1.sin(), 0.6 * a1.cos()];
            let tip = [
                elbow[0] + 0.6 * (a1 + a2).sin(),
                elbow[1] + 0.6 * (a1 + a2).cos(),
            ];
            Frame {
                step,
                height: tip[1],
                segments: vec![
                    [[x, 0.0], elbow],
                    [elbow, tip],
                    [[x - 0.1, 0.0], [x + 0.1, 0.0]],
                ],
                fallen: tip[1] <= 1.0,
                label: format!("t {:.2} s, tip {:.2} m", step as f64 * 0.05, tip[1]),
            }
        }

        fn style(&self) -> FilmStyle {
            FilmStyle {
                step_seconds: 0.05,
                floor: false,
                reach: Some(1.2),
                animation_every: 1,
                height_name: "tip height",
                after_training: "balance",
            }
        }
    }
}

#[cfg(not(feature = "mujoco"))]
impl CatalogEnv for InvertedDoublePendulumEnv {
    type Options = NoOptions;
    /// Never made: without MuJoCo the factory is an error.
    type Env = rl_envs::PointMass;

    double_pendulum_common!();

    fn factory(&self, _: &NoOptions) -> rl_core::Result<super::env::Factory<Self::Env>> {
        Err(super::env::needs_mujoco(self.name()))
    }
}
