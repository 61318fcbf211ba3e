//! The `cassie-stand` task: feasibility (a scripted PD stands for the whole episode), the
//! settled standing height, the observation, bad input and seeding.
#![cfg(feature = "mujoco")]

use rand::SeedableRng;
use rl_core::{Env, RlError};
use rl_envs::cassie::{CassieActionSpace, CassieStand, MAX_EPISODE_STEPS};

fn env() -> CassieStand {
    CassieStand::new(CassieActionSpace::Torque).unwrap()
}

/// The stance search meets its specification: set down with the found joint targets, the
/// robot rests level at the nominal height. (The height is chosen, so this checks the search,
/// not the model's fidelity: `cassie_model.rs` does that.)
#[test]
fn the_standing_pose_rests_level_at_the_nominal_height() {
    let env = env();
    let q = env.standing_pose();
    eprintln!(
        "standing pose: pelvis height {:.4} m, pitch {:.5} rad",
        q[1], q[2]
    );
    assert!(
        (q[1] - rl_envs::cassie::STANDING_HEIGHT).abs() <= 3e-3,
        "height {}",
        q[1]
    );
    assert!(q[2].abs() <= 3e-3, "pitch {}", q[2]);
    assert_eq!(env.target_height(), q[1]);
}

/// Feasibility: the scripted task-space standing controller keeps the robot up for whole
/// episodes after noisy resets, in both action spaces, near the target height.
#[test]
fn the_scripted_controller_stands_for_all_1000_steps_after_noisy_resets() {
    for kind in [
        CassieActionSpace::Torque,
        CassieActionSpace::OperationalSpace,
    ] {
        let mut env = CassieStand::new(kind).unwrap();
        for seed in 0..10 {
            env.reset(Some(seed));
            let (mut total, mut min_h) = (0.0, f64::INFINITY);
            for t in 1..=MAX_EPISODE_STEPS {
                let action = env.standing_action().unwrap();
                let step = env.step(&action).unwrap();
                total += step.reward;
                min_h = min_h.min(env.qpos()[1]);
                assert!(!step.terminated, "{kind:?} seed {seed}: fell at step {t}");
                assert_eq!(step.truncated, t == MAX_EPISODE_STEPS);
            }
            if seed == 0 {
                eprintln!("{kind:?}: return {total:.1}, lowest pelvis height {min_h:.4}");
            }
            assert!(total > 950.0, "{kind:?} seed {seed}: return {total}");
            assert!(min_h > env.target_height() - 0.01, "sagged to {min_h}");
        }
    }
}

/// The joint-space PD (NOTES' gains) from the standing pose at rest: up for the whole episode.
#[test]
fn the_joint_pd_stands_for_all_1000_steps_from_the_standing_pose() {
    let mut env = env();
    env.reset_to_standing_pose();
    let mut total = 0.0;
    for t in 1..=MAX_EPISODE_STEPS {
        let step = env.step(&env.pd_standing_action()).unwrap();
        total += step.reward;
        assert!(!step.terminated, "fell at step {t}");
    }
    assert!(total > 900.0, "return {total}");
}

/// How often each scripted controller survives noisy resets (a measurement for the record:
/// the joint PD is not robust, see `pd_standing_action`). Run with `--ignored --nocapture`.
#[test]
#[ignore = "a measurement, not a check"]
fn scripted_controller_survival_over_noisy_resets() {
    let mut env = env();
    let (mut joint_pd, mut task_space) = (0, 0);
    for seed in 0..20 {
        for task in [false, true] {
            env.reset(Some(seed));
            let mut ok = true;
            for _ in 0..MAX_EPISODE_STEPS {
                let action = if task {
                    env.standing_action().unwrap()
                } else {
                    env.pd_standing_action()
                };
                if env.step(&action).unwrap().terminated {
                    ok = false;
                    break;
                }
            }
            *if task { &mut task_space } else { &mut joint_pd } += ok as usize;
        }
    }
    eprintln!(
        "stood 1000 steps after 20 noisy resets: joint PD {joint_pd}, task-space PD {task_space}"
    );
}

#[test]
fn zero_torque_falls_and_terminates() {
    let mut env = env();
    env.reset(Some(0));
    let mut steps = 0;
    loop {
        steps += 1;
        let s = env.step(&[0.0; 6]).unwrap();
        if s.terminated {
            break;
        }
        assert!(steps < MAX_EPISODE_STEPS, "never fell with zero torque");
    }
    eprintln!(
        "zero torque: terminated after {steps} steps ({:.3} s)",
        steps as f64 / 200.0
    );
    assert!(steps < 200);
}

#[test]
fn observation_matches_its_definition_at_the_standing_pose() {
    let mut env = env();
    let obs = env.reset(Some(1));
    assert_eq!(obs.len(), 18);
    assert!(obs.iter().all(|x| x.is_finite()));
    // Pelvis height and feet below the pelvis, near the reference's (-0.0115, -0.9456).
    assert!((obs[1] as f64 - env.target_height()).abs() < 0.05);
    for foot in [6, 12] {
        assert!(
            obs[foot].abs() < 0.1 && (obs[foot + 1] + 0.94).abs() < 0.05,
            "foot at ({}, {})",
            obs[foot],
            obs[foot + 1]
        );
    }
    // At rest, every velocity is zero.
    for i in [3, 4, 5, 9, 10, 11, 15, 16, 17] {
        assert!(obs[i].abs() < 1e-6, "velocity {i} = {}", obs[i]);
    }
}

#[test]
fn bad_actions_are_errors_and_the_state_stays_finite() {
    let mut env = env();
    env.reset(Some(0));
    assert!(matches!(
        env.step(&[0.0; 5]),
        Err(RlError::ActionLength {
            expected: 6,
            got: 5
        })
    ));
    assert!(matches!(
        env.step(&[f32::NAN; 6]),
        Err(RlError::NonFinite { .. })
    ));
    assert!(matches!(
        env.step(&[0.0, 0.0, f32::INFINITY, 0.0, 0.0, 0.0]),
        Err(RlError::NonFinite { .. })
    ));
    // Out-of-range values are clipped; random in-bound sequences keep the simulation finite.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    env.step(&[50.0; 6]).unwrap();
    for _ in 0..300 {
        let a = env.action_space().sample(&mut rng);
        let s = env.step(&a).unwrap();
        assert!(s.observation.iter().all(|x| x.is_finite()) && s.reward.is_finite());
        if s.terminated {
            env.reset(None);
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_reset_and_rollout() {
    let (mut a, mut b) = (env(), env());
    assert_eq!(a.reset(Some(42)), b.reset(Some(42)));
    assert_ne!(a.reset(Some(42)), b.reset(Some(43)));
    a.reset(Some(5));
    b.reset(Some(5));
    for _ in 0..50 {
        assert_eq!(
            a.step(&[0.1, -0.2, 0.3, 0.0, 0.5, -0.5]).unwrap(),
            b.step(&[0.1, -0.2, 0.3, 0.0, 0.5, -0.5]).unwrap()
        );
    }
}

/// Harder starts: the reset noise scales the joint perturbation (and only when asked), and a
/// push changes the pelvis's momentum by its impulse in the control step it is scheduled for.
#[test]
fn reset_noise_and_pushes_act_as_specified() {
    let mut env = env();
    let stand = env.standing_pose().to_vec();
    let deviation = |env: &CassieStand| {
        env.qpos()
            .iter()
            .zip(&stand)
            .map(|(q, s)| (q - s).abs())
            .fold(0.0, f64::max)
    };
    env.reset(Some(3));
    let default = deviation(&env);
    assert!(default > 0.0 && default <= rl_envs::cassie::RESET_NOISE + 1e-12);
    env.set_reset_noise(100.0 * rl_envs::cassie::RESET_NOISE)
        .unwrap();
    env.reset(Some(3));
    let large = deviation(&env);
    assert!(
        (large / default - 100.0).abs() < 1e-6,
        "{large} vs {default}"
    );
    assert!(env.set_reset_noise(-1.0).is_err());
    assert!(env.set_reset_noise(f64::NAN).is_err());
    env.set_reset_noise(0.0).unwrap();

    // The same episode with and without a push: identical up to the pushed step, then the
    // robot's forward momentum differs by about the impulse.
    let mass: f64 = env.model().body_mass().iter().sum();
    let run = |env: &mut CassieStand, push: Option<rl_envs::cassie::Push>| {
        env.set_push(push).unwrap();
        env.reset(Some(0));
        let mut vx = Vec::new();
        for _ in 0..30 {
            let action = env.standing_action().unwrap();
            env.step(&action).unwrap();
            vx.push(env.centre_of_mass_velocity_x());
        }
        vx
    };
    let calm = run(&mut env, None);
    let pushed = run(
        &mut env,
        Some(rl_envs::cassie::Push {
            at_step: 10,
            impulse: 4.0,
        }),
    );
    assert_eq!(calm[..10], pushed[..10], "nothing changes before the push");
    let gained = mass * (pushed[10] - calm[10]);
    eprintln!("momentum gained in the pushed step: {gained:.3} N s of 4");
    assert!((gained - 4.0).abs() < 0.4, "momentum gained {gained}");
    assert!(
        env.set_push(Some(rl_envs::cassie::Push {
            at_step: 1,
            impulse: f64::INFINITY
        }))
        .is_err()
    );
}

/// Random pushes (the push-trained stand): each seeded reset draws its own push, the same
/// for the same seed, in the configured ranges and in both directions; the push acts at its
/// drawn step; bad ranges are errors naming the field.
#[test]
fn random_pushes_are_drawn_per_episode_within_their_ranges() {
    use rl_envs::cassie::RandomPushes;
    let mut env = env();
    env.set_reset_noise(0.0).unwrap();
    let pushes = RandomPushes {
        probability: 1.0,
        first_step: 3,
        last_step: 12,
        min_impulse: 3.0,
        max_impulse: 6.0,
        ramp: None,
    };
    env.set_random_pushes(Some(pushes)).unwrap();
    let mass: f64 = env.model().body_mass().iter().sum();
    // Per episode: the step at which the forward momentum jumps, and by how much.
    let episode = |env: &mut CassieStand, seed: u64| {
        env.reset(Some(seed));
        let mut last = env.centre_of_mass_velocity_x();
        let mut jump = (0, 0.0_f64);
        for step in 0..16 {
            let action = env.standing_action().unwrap();
            env.step(&action).unwrap();
            let vx = env.centre_of_mass_velocity_x();
            let gained = mass * (vx - last);
            if gained.abs() > jump.1.abs() {
                jump = (step, gained);
            }
            last = vx;
        }
        jump
    };
    let jumps: Vec<_> = (0..8).map(|seed| episode(&mut env, seed)).collect();
    for &(step, gained) in &jumps {
        assert!((3..=12).contains(&step), "{jumps:?}");
        assert!(
            (2.6..=6.6).contains(&gained.abs()),
            "an impulse of 3-6 N s: {jumps:?}"
        );
    }
    assert!(jumps.iter().any(|j| j.1 > 0.0) && jumps.iter().any(|j| j.1 < 0.0));
    assert!(jumps.windows(2).any(|w| w[0].0 != w[1].0), "{jumps:?}");
    assert_eq!(
        episode(&mut env, 5),
        jumps[5],
        "the same seed, the same push"
    );

    // With a ramp, a training env's pushes grow with the env steps it is told: none before
    // the ramp, the same push at half its impulse halfway, full size after; an env never
    // told (evaluation) pushes at full size.
    let ramp = rl_core::step_ramp::StepRamp {
        start_step: 1000,
        end_step: 3000,
    };
    let mut ramped = self::env();
    ramped.set_reset_noise(0.0).unwrap();
    ramped
        .set_random_pushes(Some(RandomPushes {
            ramp: Some(ramp),
            ..pushes
        }))
        .unwrap();
    assert_eq!(episode(&mut ramped, 5), jumps[5], "not training: full size");
    let mut unpushed = self::env();
    unpushed.set_reset_noise(0.0).unwrap();
    ramped.set_training_env_steps(1000);
    assert_eq!(
        episode(&mut ramped, 5),
        episode(&mut unpushed, 5),
        "no push before the ramp"
    );
    ramped.set_training_env_steps(2000);
    let half = episode(&mut ramped, 5);
    assert_eq!(half.0, jumps[5].0, "the same step");
    assert!(
        (half.1 - jumps[5].1 / 2.0).abs() < 0.15,
        "half the impulse: {half:?} against {:?}",
        jumps[5]
    );
    ramped.set_training_env_steps(5000);
    assert_eq!(
        episode(&mut ramped, 5),
        jumps[5],
        "full size after the ramp"
    );

    let mut bad = |p: RandomPushes| env.set_random_pushes(Some(p)).unwrap_err().to_string();
    assert!(
        bad(RandomPushes {
            probability: 1.5,
            ..pushes
        })
        .contains("probability")
    );
    assert!(
        bad(RandomPushes {
            first_step: 20,
            ..pushes
        })
        .contains("first_step")
    );
    assert!(
        bad(RandomPushes {
            min_impulse: 9.0,
            ..pushes
        })
        .contains("min_impulse")
    );
    assert!(
        bad(RandomPushes {
            ramp: Some(rl_core::step_ramp::StepRamp {
                start_step: 10,
                end_step: 10
            }),
            ..pushes
        })
        .contains("pushes.ramp.end_step")
    );
}

/// The effort weight changes the reward by exactly its share, `(0.01 - w) sum(a^2)`, and
/// nothing else: the same seed and actions give the same states under either weight.
#[test]
fn the_effort_weight_scales_only_the_effort_term() {
    let (mut study, mut free) = (env(), env());
    assert_eq!(study.effort_weight(), rl_envs::cassie::STUDY_EFFORT_WEIGHT);
    free.set_effort_weight(0.0).unwrap();
    study.reset(Some(4));
    free.reset(Some(4));
    let action = [0.3, -0.5, 0.2, 0.0, -0.1, 0.4];
    let effort: f64 = action.iter().map(|&a: &f32| (a as f64).powi(2)).sum();
    for _ in 0..40 {
        let (a, b) = (study.step(&action).unwrap(), free.step(&action).unwrap());
        assert_eq!(a.observation, b.observation);
        let gap = b.reward - a.reward;
        assert!(
            (gap - 0.01 * effort).abs() < 1e-12,
            "reward gap {gap} against {}",
            0.01 * effort
        );
    }
    for bad in [-0.5, f64::NAN, f64::NEG_INFINITY] {
        assert!(matches!(
            free.set_effort_weight(bad),
            Err(RlError::InvalidConfig(_))
        ));
    }
}

/// The foot term is linear in its weight: weight 0 gains what weight 4 loses against the
/// study's 2 (`2 (x_left^2 + x_right^2)`, never negative and above 1e-6 at some step), and
/// the states are the same under every weight.
#[test]
fn the_foot_weight_scales_only_the_foot_term() {
    let (mut study, mut free, mut heavy) = (env(), env(), env());
    assert_eq!(study.foot_weight(), rl_envs::cassie::STUDY_FOOT_WEIGHT);
    free.set_foot_weight(0.0).unwrap();
    heavy.set_foot_weight(4.0).unwrap();
    for e in [&mut study, &mut free, &mut heavy] {
        e.reset(Some(5));
    }
    let action = [0.6, -0.4, 0.5, -0.6, 0.3, 0.2];
    let mut largest_gap: f64 = 0.0;
    for _ in 0..60 {
        let (a, b, c) = (
            study.step(&action).unwrap(),
            free.step(&action).unwrap(),
            heavy.step(&action).unwrap(),
        );
        assert_eq!(a.observation, b.observation);
        assert_eq!(a.observation, c.observation);
        let (gained, lost) = (b.reward - a.reward, a.reward - c.reward);
        assert!(gained >= 0.0, "weight 0 gains {gained}");
        assert!(
            (gained - lost).abs() < 1e-12,
            "gained {gained}, lost {lost}"
        );
        largest_gap = largest_gap.max(gained);
    }
    assert!(
        largest_gap > 1e-6,
        "the feet never left the pelvis: {largest_gap}"
    );
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            free.set_foot_weight(bad),
            Err(RlError::InvalidConfig(_))
        ));
    }
}

/// The height weight changes the reward by exactly its share, `(5 - w) (h_target - h)^2`,
/// and nothing else: the same seed and actions give the same states under either weight.
#[test]
fn the_height_weight_scales_only_the_height_term() {
    let (mut study, mut heavy) = (env(), env());
    assert_eq!(study.height_weight(), rl_envs::cassie::STUDY_HEIGHT_WEIGHT);
    heavy.set_height_weight(50.0).unwrap();
    study.reset(Some(3));
    heavy.reset(Some(3));
    let mut largest_error: f64 = 0.0;
    for _ in 0..60 {
        // Zero torque: the robot sinks, so the height error grows.
        let (a, b) = (
            study.step(&[0.0; 6]).unwrap(),
            heavy.step(&[0.0; 6]).unwrap(),
        );
        assert_eq!(a.observation, b.observation);
        let error = heavy.target_height() - heavy.pelvis_height();
        largest_error = largest_error.max(error.abs());
        let expected = (50.0 - 5.0) * error * error;
        assert!(
            ((a.reward - b.reward) - expected).abs() < 1e-12,
            "reward gap {} against {expected}",
            a.reward - b.reward
        );
    }
    assert!(
        largest_error > 0.05,
        "the robot did not sink: {largest_error}"
    );
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            heavy.set_height_weight(bad),
            Err(RlError::InvalidConfig(_))
        ));
    }
}

/// The support term: at the standing pose both feet touch and the capture point, at rest the
/// centre of mass, lies inside the feet's heel-to-toe span; a push moves the
/// capture point by the impulse over the robot's mass and `omega` (the linear inverted
/// pendulum's prediction, within 15 %, the ground's friction acting over the 5 ms); the
/// weight changes the reward by exactly `weight * clamp(margin, +-cap)` and nothing else, the
/// clamp included; in the air there is no support and the term is minus the whole cap; a bad
/// weight or cap is an error.
#[test]
fn the_support_term_pays_for_the_capture_point_inside_the_feet() {
    use rl_envs::cassie::{Push, SUPPORT_MARGIN_CAP};
    let mut still = env();
    assert_eq!(still.support_weight(), 0.0);
    still.reset_to_standing_pose();
    let [back, front] = still.support_interval().expect("standing on both feet");
    let foot = front - back;
    assert!((0.1..0.3).contains(&foot), "support {back}..{front}");
    // At rest the capture point is the centre of mass, over the feet.
    let at_rest = still.capture_point_x() - still.centre_of_mass()[0];
    assert!(
        at_rest.abs() < 1e-3,
        "capture point {at_rest} m from the centre of mass"
    );
    let margin = still.support_margin();
    assert!(margin > 0.0, "margin {margin}");

    let impulse = 10.0;
    let (mut unpushed, mut pushed) = (env(), env());
    pushed
        .set_push(Some(Push {
            at_step: 20,
            impulse,
        }))
        .unwrap();
    unpushed.reset(Some(1));
    pushed.reset(Some(1));
    for _ in 0..21 {
        let (a, b) = (unpushed.pd_standing_action(), pushed.pd_standing_action());
        unpushed.step(&a).unwrap();
        pushed.step(&b).unwrap();
    }
    let mass: f64 = pushed.model().body_mass().iter().sum();
    let omega = (9.81 / pushed.centre_of_mass()[2]).sqrt();
    let expected = impulse / (mass * omega);
    let moved = pushed.capture_point_x() - unpushed.capture_point_x();
    assert!(
        (moved / expected - 1.0).abs() < 0.15,
        "the capture point moved {moved} m, the pendulum says {expected} m"
    );

    let (mut study, mut paid) = (env(), env());
    assert_eq!(paid.support_margin_cap(), SUPPORT_MARGIN_CAP);
    paid.set_support_weight(2.0).unwrap();
    // A cap the margins cross, so that the clamp is exercised.
    paid.set_support_margin_cap(0.05).unwrap();
    study.reset(Some(6));
    paid.reset(Some(6));
    let action = [0.5, -0.3, 0.4, -0.5, 0.2, 0.3];
    let mut margins = Vec::new();
    for _ in 0..80 {
        let (a, b) = (study.step(&action).unwrap(), paid.step(&action).unwrap());
        assert_eq!(a.observation, b.observation);
        let margin = paid.support_margin();
        let term = 2.0 * margin.clamp(-0.05, 0.05);
        assert!(
            (b.reward - a.reward - term).abs() < 1e-12,
            "reward gap {} against {term}",
            b.reward - a.reward
        );
        margins.push(margin);
        if a.terminated {
            break;
        }
    }
    // The actions tip the robot over: the margin is not one constant.
    let (low, high) = margins
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &m| (l.min(m), h.max(m)));
    assert!(high - low > 0.05, "margins {low}..{high}");
    assert!(
        margins.iter().any(|m| m.abs() > 0.05),
        "no margin beyond the cap: {low}..{high}"
    );

    // In the air: no support, and the term charges the whole cap, a finite amount.
    let (mut hung, mut hung_paid) = (env(), env());
    hung_paid.set_support_weight(2.0).unwrap();
    for e in [&mut hung, &mut hung_paid] {
        e.hang_on_rig([0.0, 1.5, 0.0]);
    }
    let (a, b) = (
        hung.step(&[0.0; 6]).unwrap(),
        hung_paid.step(&[0.0; 6]).unwrap(),
    );
    assert_eq!(hung_paid.support_interval(), None);
    assert_eq!(hung_paid.support_margin(), f64::NEG_INFINITY);
    assert!(
        (b.reward - a.reward + 2.0 * SUPPORT_MARGIN_CAP).abs() < 1e-12,
        "in the air: {} against {}",
        b.reward,
        a.reward
    );
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            paid.set_support_weight(bad),
            Err(RlError::InvalidConfig(_))
        ));
    }
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            paid.set_support_margin_cap(bad),
            Err(RlError::InvalidConfig(_))
        ));
    }
}
