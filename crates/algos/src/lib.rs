//! Policy-gradient algorithms on burn tensors: [`Reinforce`], [`Trpo`] and [`Ppo`].
//!
//! All three are one loop, [`PolicyGradient`] (sample, estimate advantages, refit the
//! baseline, update, report), with the algorithm's [`UpdateRule`]; each algorithm's file
//! reads top to bottom like its paper. The pieces they compose (policy, baseline, sampler,
//! optimizer) live in `rl-core`.

pub mod agent;
pub mod clipped_surrogate;
mod core;
pub mod gradient_signal;
pub mod policy_gradient;
pub mod ppo;
pub mod reinforce;
pub mod stats;
pub mod surrogate;
pub mod training_state;
pub mod trpo;
pub mod update_rule;

pub use agent::{Agent, IterationCallback};
pub use policy_gradient::PolicyGradient;
pub use ppo::{Ppo, PpoConfig, PpoUpdate};
pub use reinforce::{Reinforce, ReinforceConfig, ReinforceUpdate};
pub use stats::{IterationStats, IterationTimes};
pub use surrogate::SurrogateProblem;
pub use training_state::{ResumableAgent, TrainingState};
pub use trpo::{Trpo, TrpoConfig, TrpoUpdate};
pub use update_rule::{AlgorithmConfig, ResumableUpdate, UpdateFromConfig, UpdateRule};
