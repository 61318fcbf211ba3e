//! `cassie-rl`: policy-gradient reinforcement learning (REINFORCE, TRPO) that robotics people
//! can trust, on burn tensors.
//!
//! One crate to depend on; it re-exports the workspace's crates:
//! - [`core`] (`rl-core`): `Env`, `Policy`, `Sampler`, baselines, advantages, optimizers;
//! - [`algos`] (`rl-algos`): [`Reinforce`](algos::Reinforce) and [`Trpo`](algos::Trpo);
//! - [`envs`] (`rl-envs`): `Pendulum` (Gymnasium's Pendulum-v1) and `PointMass` (LQR-solvable).
//!
//! ```no_run
//! use cassie_rl::algos::{Agent, Trpo, TrpoConfig};
//! let mut agent = Trpo::new(cassie_rl::envs::Pendulum::new, TrpoConfig::for_env(cassie_rl::envs::Pendulum::preset())).unwrap();
//! agent.learn(100_000, |stats| println!("{stats}")).unwrap();
//! agent.save("pendulum-trpo.json").unwrap();
//! ```

pub use rl_algos as algos;
pub use rl_core as core;
pub use rl_envs as envs;

pub mod config;
pub mod env_catalog;
pub mod evaluation;
pub mod experiment;
pub mod interrupt;
#[cfg(feature = "mpi")]
pub mod mpi_run;
#[cfg(feature = "cli")]
pub mod plot;
pub mod progress;
#[cfg(feature = "cli")]
pub mod render;
pub mod robustness;
pub mod run_checkpoint;
pub mod sampling;
pub mod summary;
pub mod trained_on;
