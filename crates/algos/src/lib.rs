//! Policy-gradient algorithms on burn tensors: [`Reinforce`] and [`Trpo`].
//!
//! Each algorithm is one file whose `train_iteration` reads top to bottom like its paper; the
//! pieces it composes (policy, baseline, sampler, optimizer) live in `rl-core`.

pub mod agent;
mod core;
pub mod reinforce;
pub mod stats;
pub mod surrogate;
pub mod training_state;
pub mod trpo;

pub use agent::{Agent, IterationCallback};
pub use reinforce::{Reinforce, ReinforceConfig};
pub use stats::{IterationStats, IterationTimes};
pub use surrogate::SurrogateProblem;
pub use training_state::{ResumableAgent, TrainingState};
pub use trpo::{Trpo, TrpoConfig};
