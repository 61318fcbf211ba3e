//! `std_schedule`: the policy's std is lowered to the schedule's ceiling (and only where it is
//! above it), the mean network untouched and the parameter ids kept.

use rl_core::policy::StdSchedule;
use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Policy};

fn policy(schedule: Option<StdSchedule>) -> GaussianMlpPolicy {
    let config = GaussianMlpConfig {
        hidden_sizes: vec![8],
        init_std: 0.2,
        std_schedule: schedule,
        ..GaussianMlpConfig::default()
    };
    GaussianMlpPolicy::new(4, 3, &config, 3, &rl_core::tensor::cpu_device()).unwrap()
}

const SCHEDULE: StdSchedule = StdSchedule {
    final_std: 0.05,
    start_step: 1000,
    end_step: 3000,
};

#[test]
fn the_std_follows_the_ceiling_down_and_nothing_else_moves() {
    let mut p = policy(Some(SCHEDULE));
    let (ids, mean_params) = (
        rl_core::flat::param_ids(&p),
        burn::module::Module::num_params(&p.mean_network),
    );
    // Before start_step no ceiling: a std learned above init_std stays.
    let mut params = p.flat_params();
    let n = params.len();
    params[n - 1] = 0.3f64.ln();
    p = p.with_flat_params(&params).unwrap();
    let before = p.flat_params();
    p.apply_std_schedule(999).unwrap();
    assert_eq!(
        p.flat_params(),
        before,
        "before start_step there is no ceiling"
    );
    // From start_step on, init_std: the 0.3 comes down to 0.2.
    p.apply_std_schedule(1000).unwrap();
    assert!(
        p.std().iter().all(|s| (s - 0.2).abs() < 1e-6),
        "{:?}",
        p.std()
    );
    for (steps, ceiling) in [(2000, 0.1), (3000, 0.05), (10_000, 0.05)] {
        p.apply_std_schedule(steps).unwrap();
        for s in p.std() {
            assert!(
                (s - ceiling).abs() < 1e-6,
                "std {s} at {steps} steps, ceiling {ceiling}"
            );
        }
        assert_eq!(p.flat_params()[..mean_params], before[..mean_params]);
        assert_eq!(rl_core::flat::param_ids(&p), ids);
    }
}

#[test]
fn a_std_already_under_the_ceiling_is_kept_and_no_schedule_changes_nothing() {
    let mut p = policy(Some(SCHEDULE));
    let mut params = p.flat_params();
    let n = params.len();
    params[n - 3] = 0.01f64.ln(); // one dimension learned down to 0.01
    p = p.with_flat_params(&params).unwrap();
    p.apply_std_schedule(2000).unwrap();
    let std = p.std();
    assert!((std[0] - 0.01).abs() < 1e-6, "{std:?}");
    assert!(std[1..].iter().all(|s| (s - 0.1).abs() < 1e-6), "{std:?}");

    let mut plain = policy(None);
    let before = plain.flat_params();
    plain.apply_std_schedule(1_000_000).unwrap();
    assert_eq!(plain.flat_params(), before);
}

#[test]
fn a_schedule_above_the_initial_std_is_refused() {
    let config = GaussianMlpConfig {
        init_std: 0.2,
        std_schedule: Some(StdSchedule {
            final_std: 0.5,
            ..SCHEDULE
        }),
        ..GaussianMlpConfig::default()
    };
    let e = GaussianMlpPolicy::new(4, 3, &config, 3, &rl_core::tensor::cpu_device())
        .unwrap_err()
        .to_string();
    assert!(e.contains("std_schedule.final_std"), "{e}");
}
