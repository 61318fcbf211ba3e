//! `cassie-rl`: policy-gradient reinforcement learning (REINFORCE, TRPO, PPO) that robotics
//! people can trust, on burn tensors.
//!
//! One crate to depend on; it re-exports the workspace's crates:
//! - [`core`] (`rl-core`): `Env`, `Policy`, `Sampler`, baselines, advantages, optimizers;
//! - [`algos`] (`rl-algos`): [`Reinforce`](algos::Reinforce), [`Trpo`](algos::Trpo) and
//!   [`Ppo`](algos::Ppo) on one policy-gradient core;
//! - [`envs`] (`rl-envs`): `Pendulum` (Gymnasium's Pendulum-v1), `PointMass` (LQR-solvable)
//!   and, with the `mujoco` feature, the planar Cassie;
//! - [`runner`] (`rl-runner`): the experiment layer behind the `cassie-rl` command line: an
//!   env catalog, run settings, training runs with evaluation, checkpoints and resume,
//!   comparisons over seeds.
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
pub use rl_runner as runner;
