//! Env properties: Pendulum-v1's equations, finiteness, seeding, time limits, bad input; the
//! point mass's LQR optimum.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rl_core::{Env, RlError};
use rl_envs::{Pendulum, PointMass, angle_normalize};
use std::f64::consts::PI;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// One step equals Gymnasium's update written out independently.
    #[test]
    fn pendulum_matches_its_equations(th in -10.0f64..10.0, th_dot in -8.0f64..8.0, u in -5.0f64..5.0) {
        let mut env = Pendulum::new();
        env.state = [th, th_dot];
        let step = env.step(&[u as f32]).unwrap();
        let uc = (u as f32 as f64).clamp(-2.0, 2.0);
        let norm = ((th + PI) % (2.0 * PI) + 2.0 * PI) % (2.0 * PI) - PI;
        let cost = norm * norm + 0.1 * th_dot * th_dot + 0.001 * uc * uc;
        let new_th_dot = (th_dot + (3.0 * 10.0 / 2.0 * th.sin() + 3.0 * uc) * 0.05).clamp(-8.0, 8.0);
        let new_th = th + new_th_dot * 0.05;
        prop_assert!((step.reward + cost).abs() < 1e-12);
        prop_assert!((env.state[0] - new_th).abs() < 1e-12 && (env.state[1] - new_th_dot).abs() < 1e-12);
        prop_assert_eq!(step.observation, vec![new_th.cos() as f32, new_th.sin() as f32, new_th_dot as f32]);
    }

    /// Random in-bound action sequences keep every env finite; the flags are right at the limit.
    #[test]
    fn envs_stay_finite_and_truncate_at_their_limits(seed in 0u64..10_000) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut envs: Vec<Box<dyn Env>> = vec![Box::new(Pendulum::new()), Box::new(PointMass::new())];
        for env in envs.iter_mut() {
            let obs = env.reset(Some(seed));
            prop_assert!(obs.iter().all(|x| x.is_finite()));
            for t in 1..=env.max_episode_steps() {
                let a = env.action_space().sample(&mut rng);
                let step = env.step(&a).unwrap();
                prop_assert!(step.observation.iter().all(|x| x.is_finite()) && step.reward.is_finite());
                prop_assert!(!step.terminated);
                prop_assert_eq!(step.truncated, t == env.max_episode_steps());
            }
        }
    }

    /// The same seed gives the same reset; different seeds differ.
    #[test]
    fn same_seed_same_reset(seed in 0u64..10_000) {
        let (mut a, mut b) = (Pendulum::new(), Pendulum::new());
        prop_assert_eq!(a.reset(Some(seed)), b.reset(Some(seed)));
        prop_assert_ne!(a.reset(Some(seed)), b.reset(Some(seed + 1)));
        let th = a.state[0];
        prop_assert!((-PI..=PI).contains(&th) && (-1.0..=1.0).contains(&a.state[1]));
        let (mut c, mut d) = (PointMass::new(), PointMass::new());
        prop_assert_eq!(c.reset(Some(seed)), d.reset(Some(seed)));
    }
}

#[test]
fn angle_normalize_wraps_into_minus_pi_pi() {
    assert!((angle_normalize(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    assert!((angle_normalize(-PI / 4.0) + PI / 4.0).abs() < 1e-12);
}

#[test]
fn bad_actions_are_errors_not_panics() {
    let mut envs: Vec<Box<dyn Env>> = vec![Box::new(Pendulum::new()), Box::new(PointMass::new())];
    for env in envs.iter_mut() {
        env.reset(Some(0));
        let n = env.action_space().dim();
        assert!(matches!(
            env.step(&vec![0.0; n + 1]),
            Err(RlError::ActionLength { .. })
        ));
        assert!(matches!(env.step(&[]), Err(RlError::ActionLength { .. })));
        assert!(matches!(
            env.step(&vec![f32::NAN; n]),
            Err(RlError::NonFinite { .. })
        ));
        assert!(matches!(
            env.step(&vec![f32::INFINITY; n]),
            Err(RlError::NonFinite { .. })
        ));
        // Out-of-bound actions are clipped, not rejected.
        assert!(env.step(&vec![1e6; n]).is_ok());
    }
}

fn point_mass_return(policy: impl Fn(&[f32]) -> Vec<f32>, episodes: u64) -> f64 {
    let mut env = PointMass::new();
    let mut total = 0.0;
    for e in 0..episodes {
        let mut obs = env.reset(Some(e));
        loop {
            let step = env.step(&policy(&obs)).unwrap();
            total += step.reward;
            obs = step.observation;
            if step.truncated {
                break;
            }
        }
    }
    total / episodes as f64
}

#[test]
fn lqr_is_better_than_perturbed_linear_controllers() {
    let k = PointMass::lqr_gain();
    let lqr = point_mass_return(PointMass::lqr_action, 20);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    for _ in 0..20 {
        let dk = nalgebra::Matrix2x4::from_fn(|_, _| rng.random_range(-0.3..0.3));
        let perturbed = k + dk;
        let r = point_mass_return(
            |s| {
                let s = nalgebra::Vector4::from_iterator(s.iter().map(|&x| x as f64));
                (-perturbed * s).iter().map(|&u| u as f32).collect()
            },
            20,
        );
        assert!(r <= lqr + 1e-9, "perturbed gain {r} beats LQR {lqr}");
    }
    assert!(lqr > point_mass_return(|_| vec![0.0, 0.0], 20));
}
