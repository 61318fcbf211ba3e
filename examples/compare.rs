//! Compare algorithms from the library: the runner's `compare` gives the curves and the
//! summary that `cassie-rl compare` writes, here for TRPO against REINFORCE and PPO on
//! Pendulum-v1, two seeds, 20k steps each.
//!
//! `cargo run --release --example compare`

use cassie_rl::runner::compare::{CompareSpec, compare};
use cassie_rl::runner::config::RunConfig;
use cassie_rl::runner::{Algorithm, EnvCatalog, Overrides, RunSettings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let catalog = EnvCatalog::builtin();
    let overrides = Overrides {
        env: Some("pendulum".into()),
        steps: Some(20_000),
        ..Overrides::default()
    };
    let settings = RunSettings::resolve(&catalog, &RunConfig::default(), &overrides)?;
    let spec = CompareSpec {
        algorithms: vec![Algorithm::Trpo, Algorithm::Reinforce, Algorithm::Ppo],
        seeds: vec![0, 1],
        settings,
    };
    let comparison = compare(&catalog, &spec, Default::default(), &mut ())?;
    let last = comparison.curves.last().expect("at least one point");
    println!(
        "{} points, the last at {} env steps",
        comparison.curves.len(),
        last.stats.total_env_steps
    );
    print!(
        "{}",
        cassie_rl::runner::summary::markdown(&comparison.summary, &[], None)
    );
    Ok(())
}
