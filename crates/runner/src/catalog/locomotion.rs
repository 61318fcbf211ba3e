//! `hopper`, `walker2d`, `half-cheetah`, `swimmer`: Gymnasium's planar locomotion tasks
//! (v5, MuJoCo), one catalog entry each over `rl_envs::gymnasium::Locomotion`.

use serde::{Deserialize, Serialize};

use super::env::{CatalogEnv, EnvDefaults};
use crate::config::BaselineConfig;
use crate::evaluation::Metric;

/// One of the four locomotion tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Task {
    Hopper,
    Walker2d,
    HalfCheetah,
    Swimmer,
}

/// A Gymnasium locomotion task in the catalog: [`hopper`](Self::hopper),
/// [`walker2d`](Self::walker2d), [`half_cheetah`](Self::half_cheetah),
/// [`swimmer`](Self::swimmer).
pub struct LocomotionEnv {
    task: Task,
}

/// The options of the locomotion tasks (the config's `env` section).
///
/// ```
/// let o: rl_runner::catalog::LocomotionOptions = serde_json::from_str("{}").unwrap();
/// assert!(o.clip_actions);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocomotionOptions {
    /// Clip each action to [-1, 1] before the step, as Stable-Baselines3 does with every
    /// policy sample (so the control cost is of the clipped action); `false`: Gymnasium's env
    /// as it is, the cost of the sample as drawn.
    #[serde(default = "clip_by_default")]
    pub clip_actions: bool,
}

fn clip_by_default() -> bool {
    true
}

impl Default for LocomotionOptions {
    fn default() -> Self {
        Self { clip_actions: true }
    }
}

impl LocomotionEnv {
    /// `hopper`: Hopper-v5.
    pub fn hopper() -> Self {
        Self { task: Task::Hopper }
    }

    /// `walker2d`: Walker2d-v5.
    pub fn walker2d() -> Self {
        Self {
            task: Task::Walker2d,
        }
    }

    /// `half-cheetah`: HalfCheetah-v5.
    pub fn half_cheetah() -> Self {
        Self {
            task: Task::HalfCheetah,
        }
    }

    /// `swimmer`: Swimmer-v5.
    pub fn swimmer() -> Self {
        Self {
            task: Task::Swimmer,
        }
    }

    /// All four, in Gymnasium's order.
    pub fn all() -> [Self; 4] {
        [
            Self::hopper(),
            Self::walker2d(),
            Self::half_cheetah(),
            Self::swimmer(),
        ]
    }
}

/// RL Zoo's TRPO settings for the MuJoCo tasks (`hyperparams/trpo.yml`, `mujoco-defaults`):
/// batches of 2048 (2 envs x 1024 steps), gamma 0.99 (Swimmer 0.9999), GAE 0.95,
/// normalised observations, a 64 x 64 tanh policy of initial std 1, KL radius 0.01
/// (HalfCheetah 0.04), 25 conjugate-gradient steps with damping 0.1, the whole batch in the
/// Fisher products, a 64 x 64 value function fitted by 20 epochs of Adam (lr 1e-3, minibatches
/// of 128). RL Zoo also normalises rewards; here the value function normalises its targets
/// instead. PPO: the PPO paper's MuJoCo settings (and SB3's defaults): the same batches, 10
/// epochs of minibatches of 64, Adam 3e-4, clip 0.2.
fn defaults(task: Task) -> EnvDefaults {
    let mut policy = rl_core::GaussianMlpConfig {
        hidden_sizes: vec![64, 64],
        init_std: 1.0,
        ..rl_core::GaussianMlpConfig::default()
    };
    policy.normalize_observations = true;
    let common = rl_core::PolicyGradientConfig {
        batch_size: 2048,
        max_path_length: 1000,
        advantage: rl_core::AdvantageConfig {
            discount: if task == Task::Swimmer { 0.9999 } else { 0.99 },
            gae_lambda: 0.95,
            normalize: true,
        },
        policy,
        seed: 0,
    };
    let mut defaults = EnvDefaults::for_env(common);
    defaults.trpo.step_size = if task == Task::HalfCheetah {
        0.04
    } else {
        0.01
    };
    defaults.trpo.optimizer.cg_iterations = 25;
    defaults.baseline = BaselineConfig::Mlp(rl_core::MlpBaselineConfig {
        normalize_inputs: true,
        normalize_outputs: true,
        ..rl_core::MlpBaselineConfig::default()
    });
    defaults
}

/// What the evaluations measure: the mean forward speed.
const METRICS: &[Metric] = &[Metric::mean("ForwardSpeed", "forward speed (m/s)")];

impl Task {
    fn name(self) -> &'static str {
        match self {
            Task::Hopper => "hopper",
            Task::Walker2d => "walker2d",
            Task::HalfCheetah => "half-cheetah",
            Task::Swimmer => "swimmer",
        }
    }

    fn about(self) -> &'static str {
        match self {
            Task::Hopper => "Gymnasium's Hopper-v5: a one-legged hopper hops forward (MuJoCo)",
            Task::Walker2d => "Gymnasium's Walker2d-v5: a planar biped walks forward (MuJoCo)",
            Task::HalfCheetah => "Gymnasium's HalfCheetah-v5: a planar quadruped runs (MuJoCo)",
            Task::Swimmer => "Gymnasium's Swimmer-v5: a three-link swimmer swims (MuJoCo)",
        }
    }
}

/// What is the same with and without MuJoCo.
macro_rules! locomotion_common {
    () => {
        fn name(&self) -> &'static str {
            self.task.name()
        }

        fn about(&self) -> &'static str {
            self.task.about()
        }

        fn defaults(&self, _: &LocomotionOptions) -> EnvDefaults {
            defaults(self.task)
        }

        fn metrics(&self) -> &'static [Metric] {
            METRICS
        }
    };
}

#[cfg(feature = "mujoco")]
mod with_mujoco {
    use rl_core::{Result, RlError};
    use rl_envs::gymnasium::{Locomotion, LocomotionTask};

    use super::*;
    use crate::catalog::env::Factory;
    use crate::evaluation::Perturbation;
    use crate::render::{FilmStyle, Frame, Renderer};

    impl Task {
        fn gymnasium(self) -> LocomotionTask {
            match self {
                Task::Hopper => LocomotionTask::Hopper,
                Task::Walker2d => LocomotionTask::Walker2d,
                Task::HalfCheetah => LocomotionTask::HalfCheetah,
                Task::Swimmer => LocomotionTask::Swimmer,
            }
        }
    }

    impl CatalogEnv for LocomotionEnv {
        type Options = LocomotionOptions;
        type Env = Locomotion;

        locomotion_common!();

        fn factory(&self, options: &LocomotionOptions) -> Result<Factory<Locomotion>> {
            let (task, clip) = (self.task.gymnasium(), options.clip_actions);
            // One env first, so that a failure is an error here, not a panic in the factory.
            Locomotion::new(task)?;
            Ok(Factory::new(move || {
                Locomotion::new(task)
                    .expect("built once already")
                    .with_action_clipping(clip)
            }))
        }

        fn measure(&self, env: &Locomotion, values: &mut [f64]) {
            values[0] = env.last_info().x_velocity;
        }

        /// Hopper and Walker2d only: the others never end an episode early, so no push or
        /// start can make them fail.
        fn perturbed(
            &self,
            options: &LocomotionOptions,
            perturbation: &Perturbation,
        ) -> Result<Locomotion> {
            let env = self.factory(options)?.make();
            if perturbation.is_none() {
                return Ok(env);
            }
            if env.task().spec().healthy.is_none() {
                return Err(RlError::InvalidConfig(format!(
                    "{} never ends an episode early: pushes and harder starts cannot make it \
                     fail, so a robustness sweep has nothing to measure",
                    self.name()
                )));
            }
            let env = env.with_reset_noise_multiplier(perturbation.reset_noise_scale)?;
            match perturbation.push {
                Some((step, impulse)) => env.with_push(step, impulse),
                None => Ok(env),
            }
        }

        fn renderer(&self) -> Option<&dyn Renderer<Locomotion>> {
            Some(&RENDERERS[self.task.gymnasium() as usize])
        }
    }

    /// Every capsule as a segment between its two end points: seen from the side (x, z), the
    /// swimmer from above (x, y).
    struct CapsuleRenderer(LocomotionTask);

    /// One per task, for [`CatalogEnv::renderer`]'s reference.
    static RENDERERS: [CapsuleRenderer; 4] = [
        CapsuleRenderer(LocomotionTask::Hopper),
        CapsuleRenderer(LocomotionTask::Walker2d),
        CapsuleRenderer(LocomotionTask::HalfCheetah),
        CapsuleRenderer(LocomotionTask::Swimmer),
    ];

    /// The task's env step (s); its model compiled before any film is drawn.
    fn env_dt(task: LocomotionTask) -> f64 {
        task.dt().unwrap_or(f64::NAN)
    }

    impl Renderer<Locomotion> for CapsuleRenderer {
        fn frame(&self, env: &Locomotion, step: usize) -> Frame {
            let data = env.data();
            let top_view = self.0 == LocomotionTask::Swimmer;
            let up = if top_view { 1 } else { 2 };
            let segments = env
                .capsules()
                .iter()
                .map(|[a, b]| [[a[0], a[up]], [b[0], b[up]]])
                .collect();
            // Body 1 is the torso in all four models (body 0 is the world).
            let [x, _, z] = data.xpos()[1];
            Frame {
                step,
                height: if top_view { 0.0 } else { z },
                segments,
                fallen: !env.is_healthy(),
                label: format!("t {:.2} s, x {x:.2} m", step as f64 * env.dt()),
            }
        }

        fn style(&self) -> FilmStyle {
            let top_view = self.0 == LocomotionTask::Swimmer;
            FilmStyle {
                step_seconds: env_dt(self.0),
                floor: !top_view,
                reach: None,
                // About 30 frames a second.
                animation_every: if env_dt(self.0) < 0.02 { 4 } else { 1 },
                height_name: if top_view { "depth" } else { "torso height" },
                after_training: "gait",
            }
        }
    }
}

#[cfg(not(feature = "mujoco"))]
impl CatalogEnv for LocomotionEnv {
    type Options = LocomotionOptions;
    /// Never made: without MuJoCo the factory is an error.
    type Env = rl_envs::PointMass;

    locomotion_common!();

    fn factory(&self, _: &LocomotionOptions) -> rl_core::Result<super::env::Factory<Self::Env>> {
        Err(super::env::needs_mujoco(self.name()))
    }
}
