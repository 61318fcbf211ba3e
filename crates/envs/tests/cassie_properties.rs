//! Properties of `cassie-stand` under arbitrary actions, in both action spaces.
#![cfg(feature = "mujoco")]

use proptest::prelude::*;
use rl_core::Env;
use rl_envs::cassie::{CassieActionSpace, CassieStand, StandingCassie};

fn env(operational: bool) -> CassieStand {
    let kind = if operational {
        CassieActionSpace::OperationalSpace
    } else {
        CassieActionSpace::Torque
    };
    StandingCassie::builtin().unwrap().env(kind).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Any finite actions, in the box or out of it: the state stays finite, every reward is
    /// at most 1 (its alive bonus), and out-of-box values act exactly as their clipped ones.
    #[test]
    fn arbitrary_actions_keep_the_state_finite_and_are_clipped(
        operational in any::<bool>(),
        seed in 0u64..1000,
        actions in prop::collection::vec(prop::collection::vec(-3.0f32..3.0, 7), 1..25),
    ) {
        let (mut raw, mut clipped) = (env(operational), env(operational));
        let dim = raw.action_space().dim();
        raw.reset(Some(seed));
        clipped.reset(Some(seed));
        for a in &actions {
            let a = &a[..dim];
            let c: Vec<f32> = a.iter().map(|x| x.clamp(-1.0, 1.0)).collect();
            let (s, t) = (raw.step(a).unwrap(), clipped.step(&c).unwrap());
            prop_assert!(s.observation.iter().all(|x| x.is_finite()));
            prop_assert!(s.reward.is_finite() && s.reward <= 1.0, "reward {}", s.reward);
            prop_assert_eq!(&s, &t);
            if s.terminated {
                break;
            }
        }
    }
}
