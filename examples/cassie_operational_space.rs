//! Cassie in its two action spaces: the scripted standing controller in each, then a few
//! TRPO iterations with task-space actions.
//!
//! `cargo xtask example cassie_operational_space [MODEL.xml]`: with a path, any Cassie MJCF
//! (MuJoCo Menagerie's free-floating `cassie.xml` or `scene.xml`) is made planar and used
//! instead of the built-in model.

use cassie_rl::algos::{Agent, Trpo, TrpoConfig};
use cassie_rl::core::Env;
use cassie_rl::envs::cassie::{CassieActionSpace, StandingCassie};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A model plus its standing pose, found once (about a second) and shared by every env.
    let cassie = match std::env::args().nth(1) {
        Some(path) => StandingCassie::from_file(path)?,
        None => StandingCassie::builtin()?,
    };
    println!(
        "standing pose: pelvis at {:.4} m",
        cassie.standing_pose()[1]
    );

    for kind in [
        CassieActionSpace::Torque,
        CassieActionSpace::OperationalSpace,
    ] {
        let mut env = cassie.env(kind)?;
        env.reset(Some(0));
        let (mut total, mut steps) = (0.0, 0);
        loop {
            let action = env.standing_action()?;
            let step = env.step(&action)?;
            total += step.reward;
            steps += 1;
            if step.terminated || step.truncated {
                break;
            }
        }
        println!(
            "scripted controller, {kind:?} ({} actions): {steps} steps, return {total:.1}",
            kind.dim()
        );
    }

    // TRPO on task-space accelerations, with smaller batches than the study's 15000.
    let config = TrpoConfig {
        common: cassie_rl::core::PolicyGradientConfig {
            batch_size: 5000,
            ..Default::default()
        },
        ..TrpoConfig::default()
    };
    let factory = move || {
        cassie
            .env(CassieActionSpace::OperationalSpace)
            .expect("built above")
    };
    let mut agent = Trpo::new(factory, config)?;
    agent.learn(15_000, |stats| println!("{stats}"))?;
    Ok(())
}
