//! The `cassie-walk` task: its observation, command and clock, seeding, bad input, the
//! reward's range and the gait counters on a scripted hop.
#![cfg(feature = "mujoco")]

use rl_core::{Env, RlError};
use rl_envs::cassie::walk::{COMMAND_RANGE, GAIT_PERIOD_STEPS, WALK_EPISODE_STEPS};
use rl_envs::cassie::{CassieStand, CassieWalk};

#[test]
fn the_observation_holds_the_body_the_clock_and_the_command() {
    let mut env = CassieWalk::new().unwrap();
    assert_eq!(env.max_episode_steps(), WALK_EPISODE_STEPS);
    assert_eq!(env.action_space().dim(), 6);
    let obs = env.reset(Some(3));
    assert_eq!(obs.len(), 20);
    // The stand's observation without the pelvis's x.
    let mut stand = CassieStand::new(rl_envs::cassie::CassieActionSpace::Torque).unwrap();
    let stand_obs = stand.reset(Some(3));
    assert_eq!(&obs[..17], &stand_obs[1..]);
    // Phase 0: sin 0, cos 1; then the command, within the range.
    assert_eq!((obs[17], obs[18]), (0.0, 1.0));
    let command = obs[19] as f64;
    assert!(
        (COMMAND_RANGE.0..=COMMAND_RANGE.1).contains(&command),
        "{command}"
    );
    assert_eq!(command as f32, env.command() as f32);
    // A quarter cycle later the clock reads sin 1, cos 0.
    for _ in 0..GAIT_PERIOD_STEPS / 4 {
        let step = env.step(&[0.0; 6]).unwrap();
        if step.terminated {
            break;
        }
    }
    assert!((env.phase() - 0.25).abs() < 1e-12);
}

#[test]
fn a_seed_fixes_the_command_and_a_fixed_command_overrides_it() {
    let mut env = CassieWalk::new().unwrap();
    let commands: Vec<f64> = (0..20)
        .map(|s| {
            env.reset(Some(s));
            env.command()
        })
        .collect();
    assert!(commands.iter().any(|&c| c < 0.5) && commands.iter().any(|&c| c > 0.8));
    env.reset(Some(4));
    assert_eq!(env.command(), commands[4]);
    env.set_command(Some(1.0)).unwrap();
    env.reset(Some(4));
    assert_eq!(env.command(), 1.0);
    for bad in [f64::NAN, 5.0, f64::INFINITY] {
        let err = env.set_command(Some(bad)).unwrap_err();
        assert!(matches!(err, RlError::InvalidConfig(_)), "{err}");
        assert!(err.to_string().contains("commanded speed"), "{err}");
    }
}

#[test]
fn same_seed_same_episode_and_rewards_lie_in_zero_to_one() {
    let run = || {
        let mut env = CassieWalk::new().unwrap();
        let mut obs = env.reset(Some(11));
        let mut rewards = Vec::new();
        for t in 0..400 {
            let action: Vec<f32> = (0..6)
                .map(|i| (0.05 * (t + i) as f32).sin() * 0.3)
                .collect();
            let step = env.step(&action).unwrap();
            rewards.push(step.reward);
            obs = step.observation;
            if step.terminated {
                break;
            }
        }
        (obs, rewards)
    };
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    assert!(a.1.iter().all(|r| (0.0..=1.0).contains(r)), "{:?}", a.1);
}

#[test]
fn bad_actions_are_errors() {
    let mut env = CassieWalk::new().unwrap();
    env.reset(Some(0));
    assert!(matches!(
        env.step(&[0.0; 5]),
        Err(RlError::ActionLength {
            expected: 6,
            got: 5
        })
    ));
    assert!(env.step(&[f32::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
}

/// Touchdowns count landings after time in the air: the robot standing on both feet counts
/// none; lifting one foot and putting it down again counts one for that foot.
#[test]
fn standing_counts_no_touchdown_and_a_lifted_foot_counts_one_when_it_lands() {
    let mut env = CassieWalk::new().unwrap();
    env.reset(Some(0));
    let forces = env.body().foot_contact_forces();
    assert!(
        forces.iter().all(|&f| f > 30.0),
        "standing: both feet loaded, {forces:?}"
    );
    let weight: f64 = env.body().model().body_mass().iter().sum::<f64>() * 9.81;
    assert!(
        (forces[0] + forces[1] - weight).abs() < 0.2 * weight,
        "the feet carry the robot's weight {weight:.0} N: {forces:?}"
    );
    assert_eq!(env.touchdowns(), [0, 0]);
    // Bend the left knee hard for a while (the foot leaves the ground), then stretch it.
    let mut lifted = false;
    for t in 0..120 {
        let knee = if t < 30 { -1.0 } else { 0.6 };
        let step = env.step(&[0.0, knee, 0.0, 0.0, 0.0, 0.0]).unwrap();
        lifted |= env.body().foot_contact_forces()[0] < 5.0;
        if step.terminated {
            break;
        }
    }
    let [left, right] = env.touchdowns();
    eprintln!("left lifted {lifted}, touchdowns {left} / {right}");
    assert!(lifted, "the left foot never left the ground");
    assert!(left >= 1, "no left touchdown counted");
}
