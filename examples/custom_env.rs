//! Bring your own environment: implement `rl_core::Env` and any closure that builds it is an
//! env factory for TRPO or REINFORCE.
//!
//! `cargo run --release --example custom_env`

use cassie_rl::algos::{Agent, Trpo, TrpoConfig};
use cassie_rl::core::env::check_action;
use cassie_rl::core::{BoxSpace, Env, Result, Step};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A cart on a rail that must reach the origin and stop there: state (position, velocity),
/// action a force in [-1, 1], 100 steps of 0.05 s.
struct CartToOrigin {
    state: [f64; 2],
    steps: usize,
    rng: ChaCha8Rng,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl CartToOrigin {
    fn new() -> Self {
        Self {
            state: [0.0; 2],
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
            observation_space: BoxSpace::unbounded(2),
            action_space: BoxSpace::new(vec![-1.0], vec![1.0]),
        }
    }

    fn observation(&self) -> Vec<f32> {
        self.state.iter().map(|&x| x as f32).collect()
    }
}

impl Env for CartToOrigin {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn max_episode_steps(&self) -> usize {
        100
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.state = [self.rng.random_range(-1.0..1.0), 0.0];
        self.steps = 0;
        self.observation()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        // Wrong lengths and NaN actions are errors, not panics; in-range values are clipped.
        check_action(&self.action_space, action)?;
        let force = self.action_space.clip(action)[0] as f64;
        let dt = 0.05;
        self.state[1] += force * dt;
        self.state[0] += self.state[1] * dt;
        self.steps += 1;
        let [x, v] = self.state;
        Ok(Step {
            observation: self.observation(),
            reward: -(x * x + 0.1 * v * v + 0.01 * force * force),
            terminated: false,
            // A time limit is a truncation: the learner bootstraps from the value there.
            truncated: self.steps >= 100,
        })
    }
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let config = TrpoConfig {
        step_size: 0.05,
        common: cassie_rl::core::PolicyGradientConfig {
            batch_size: 2000,
            max_path_length: 100,
            ..Default::default()
        },
        ..TrpoConfig::default()
    };
    let mut agent = Trpo::new(CartToOrigin::new, config)?;
    let before = agent.evaluate(20, 0)?.iter().sum::<f64>() / 20.0;
    agent.learn(60_000, |stats| println!("{stats}"))?;
    let after = agent.evaluate(20, 0)?.iter().sum::<f64>() / 20.0;
    println!("mean-action return over 20 episodes: {before:.2} before, {after:.2} after training");
    Ok(())
}
