//! The front door: build an agent, train it, save it, in three lines (TRPO on Pendulum-v1).
//!
//! `cargo run --release --example quickstart [ENV_STEPS]` (default 20000; 100000 solves it).

use cassie_rl::algos::{Agent, Trpo, TrpoConfig};
use cassie_rl::core::{MlpBaseline, MlpBaselineConfig};
use cassie_rl::envs::Pendulum;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps = std::env::args().nth(1).map_or(Ok(20_000), |s| s.parse())?;
    let critic = MlpBaseline::new(3, MlpBaselineConfig::default(), 0);

    let mut agent = Trpo::with_baseline(
        Pendulum::new,
        critic,
        TrpoConfig::for_env(Pendulum::preset()),
    )?;
    agent.learn(steps, |stats| println!("{stats}"))?;
    let path = std::env::temp_dir().join("pendulum-trpo.json");
    agent.save(&path)?;

    let returns = agent.evaluate(10, 0)?;
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    println!(
        "mean-action return over 10 episodes: {mean:.1}; policy saved to {}",
        path.display()
    );
    Ok(())
}
