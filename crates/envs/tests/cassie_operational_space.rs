//! The operational-space action space of `cassie-stand`: the task-space controller tracks
//! commanded accelerations.
#![cfg(feature = "mujoco")]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::Env;
use rl_envs::cassie::{CassieActionSpace, CassieStand, OPERATIONAL_SPACE_SCALE, SUBSTEPS};

/// Observation indices of the feet's x and z velocities (left, then right).
const FOOT_VELOCITIES: [usize; 4] = [9, 10, 15, 16];

/// On the test rig (pelvis held 0.2 m above its standing height, feet in the air): random
/// foot-acceleration commands, each held for `hold` control steps. Returns the commanded and
/// the measured accelerations (the change of foot velocity over the hold, over its duration),
/// and the largest excursion of the pelvis from where it is held.
fn rig_run(seed: u64, commands: usize, hold: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let mut env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
    let pose = [0.0, env.standing_pose()[1] + 0.2, 0.0];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut commanded, mut measured, mut excursion) = (Vec::new(), Vec::new(), 0.0f64);
    let dt = SUBSTEPS as f64 * env.model().opt().timestep * hold as f64;
    let mut obs = env.hang_on_rig(pose);
    for _ in 0..commands {
        let mut action = [0.0f32; 7];
        for a in &mut action[..4] {
            *a = rng.random_range(-1.0..=1.0);
        }
        let mut next = obs.clone();
        for _ in 0..hold {
            next = env.step(&action).unwrap().observation;
            excursion = excursion.max((next[0] as f64 - pose[0]).hypot(next[1] as f64 - pose[1]));
        }
        for (k, &i) in FOOT_VELOCITIES.iter().enumerate() {
            commanded.push(action[k] as f64 * OPERATIONAL_SPACE_SCALE[k]);
            measured.push((next[i] - obs[i]) as f64 / dt);
        }
        obs = next;
    }
    (commanded, measured, excursion)
}

fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    dot / (norm(a) * norm(b))
}

/// Commands held for 8 control steps (40 ms, about one period of the legs' leaf-spring
/// mode): the controller's rigid-leg model predicts the instantaneous acceleration, and the
/// shin and heel springs ring at ~28 Hz around it, so over a single 5 ms step the measured
/// acceleration is dominated by that ringing (see docs/cassie.md for the per-step figure).
const HOLD: usize = 8;

#[test]
fn commanded_foot_accelerations_are_tracked_with_the_pelvis_held() {
    for seed in 0..3 {
        let (commanded, measured, excursion) = rig_run(seed, 12, HOLD);
        let similarity = cosine(&commanded, &measured);
        println!("seed {seed}: cosine {similarity:.3}, pelvis excursion {excursion:.1e} m");
        assert!(
            similarity >= 0.9,
            "seed {seed}: cosine similarity {similarity}"
        );
        assert!(
            excursion < 1e-3,
            "the rig let the pelvis move {excursion} m"
        );
    }
}

#[test]
fn zero_command_keeps_the_hanging_feet_at_rest() {
    let mut env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
    let pose = [0.0, env.standing_pose()[1] + 0.2, 0.0];
    env.hang_on_rig(pose);
    let mut fastest = 0.0f32;
    for _ in 0..40 {
        let obs = env.step(&[0.0; 7]).unwrap().observation;
        fastest = FOOT_VELOCITIES
            .iter()
            .fold(fastest, |m, &i| m.max(obs[i].abs()));
    }
    // Gravity, springs and the closed chains are compensated: the feet stay put.
    assert!(fastest < 1e-3, "a foot moved at {fastest} m/s");
}

#[test]
fn zero_command_stands_through_noisy_resets() {
    let mut env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
    for seed in 0..3 {
        env.reset(Some(seed));
        let mut steps = 0;
        loop {
            let step = env.step(&[0.0; 7]).unwrap();
            steps += 1;
            assert!(!step.terminated, "seed {seed}: fell after {steps} steps");
            if step.truncated {
                break;
            }
        }
        assert_eq!(steps, 1000);
    }
}

#[test]
fn released_from_the_rig_the_robot_falls_to_its_feet() {
    let mut env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
    let pose = [0.0, env.standing_pose()[1] + 0.05, 0.0];
    env.hang_on_rig(pose);
    env.release_from_rig();
    let mut lowest = f32::INFINITY;
    for _ in 0..100 {
        let obs = env.step(&[0.0; 7]).unwrap().observation;
        lowest = lowest.min(obs[1]);
    }
    // Free again: the pelvis drops the 5 cm (and lands on the feet without the fixture).
    assert!(
        lowest < pose[1] as f32 - 0.03,
        "lowest pelvis height {lowest}"
    );
}

#[test]
fn operational_space_actions_have_seven_values() {
    let mut env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
    assert_eq!(env.action_space().dim(), 7);
    env.reset(Some(0));
    assert!(env.step(&[0.0; 6]).is_err());
    assert!(env.step(&[f32::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    let step = env.step(&[1.0; 7]).unwrap();
    assert!(step.observation.iter().all(|x| x.is_finite()));
}

/// Standing on both feet, random centre-of-mass and pitch commands (half the action box),
/// held for `hold` control steps: the cosine of commanded and measured (centre-of-mass x and
/// z, pelvis pitch) accelerations. A measurement for the record (docs/cassie.md): the body
/// rides on the leaf springs, whose compliance the rigid-leg controller does not model.
/// Run with `--ignored --nocapture`.
#[test]
#[ignore = "a measurement, not a check"]
fn stance_tracking_of_centre_of_mass_and_pitch_commands() {
    for hold in [1, 4, 8] {
        for seed in 0..3 {
            let mut env = CassieStand::new(CassieActionSpace::OperationalSpace).unwrap();
            let dt = SUBSTEPS as f64 * env.model().opt().timestep;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            env.reset(Some(seed));
            // Velocities by differencing the centre of mass over one control step.
            let mut com = [env.centre_of_mass(), env.centre_of_mass()];
            let velocity = |c: &[[f64; 3]; 2]| [(c[1][0] - c[0][0]) / dt, (c[1][2] - c[0][2]) / dt];
            let mut pitch_rate = 0.0;
            let (mut commanded, mut measured) = (Vec::new(), Vec::new());
            for _ in 0..12 {
                let mut action = [0.0f32; 7];
                for a in &mut action[4..] {
                    *a = rng.random_range(-0.5..=0.5);
                }
                let (v0, w0) = (velocity(&com), pitch_rate);
                for _ in 0..hold {
                    let obs = env.step(&action).unwrap().observation;
                    com = [com[1], env.centre_of_mass()];
                    pitch_rate = obs[5] as f64;
                }
                let (v1, span) = (velocity(&com), dt * hold as f64);
                commanded.extend((4..7).map(|k| action[k] as f64 * OPERATIONAL_SPACE_SCALE[k]));
                measured.extend([
                    (v1[0] - v0[0]) / span,
                    (v1[1] - v0[1]) / span,
                    (pitch_rate - w0) / span,
                ]);
            }
            let part =
                |v: &[f64], k: usize| v.iter().skip(k).step_by(3).copied().collect::<Vec<_>>();
            println!(
                "hold {hold} seed {seed}: cosine {:.3} (COM x {:.3}, COM z {:.3}, pitch {:.3})",
                cosine(&commanded, &measured),
                cosine(&part(&commanded, 0), &part(&measured, 0)),
                cosine(&part(&commanded, 1), &part(&measured, 1)),
                cosine(&part(&commanded, 2), &part(&measured, 2)),
            );
        }
    }
}
