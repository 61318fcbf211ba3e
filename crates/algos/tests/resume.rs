//! A run stopped at any iteration, saved to JSON and restored into a fresh agent continues
//! exactly as the uninterrupted run: the same statistics and parameters, bit for bit.

use rl_algos::{
    IterationStats, Ppo, PpoConfig, Reinforce, ReinforceConfig, ResumableAgent, Trpo, TrpoConfig,
};
use rl_core::{
    GaussianMlpConfig, MlpBaseline, MlpBaselineConfig, ParallelSampler, Policy, RlError,
};
use rl_envs::Pendulum;

/// `iterations` iterations of `make()`'s agent; the statistics (timings aside) and the final
/// parameters as bits.
fn uninterrupted<A: ResumableAgent>(
    make: &dyn Fn() -> A,
    iterations: usize,
) -> (Vec<IterationStats>, Vec<u64>) {
    let mut agent = make();
    let stats = (0..iterations)
        .map(|_| agent.train_iteration().unwrap().without_times())
        .collect();
    (stats, bits(&agent.policy().flat_params()))
}

/// The same, stopped after `stop_at` iterations: the state goes through JSON text (as in a
/// checkpoint file) into an agent made by `make_resumed`, which does the rest.
fn interrupted<A: ResumableAgent, R: ResumableAgent>(
    make: &dyn Fn() -> A,
    make_resumed: &dyn Fn() -> R,
    iterations: usize,
    stop_at: usize,
) -> (Vec<IterationStats>, Vec<u64>) {
    let mut agent = make();
    let mut stats: Vec<_> = (0..stop_at)
        .map(|_| agent.train_iteration().unwrap().without_times())
        .collect();
    let text = serde_json::to_string(&agent.training_state().unwrap()).unwrap();
    drop(agent);
    let mut resumed = make_resumed();
    resumed
        .restore(&serde_json::from_str(&text).unwrap())
        .unwrap();
    assert_eq!(
        resumed.total_env_steps(),
        stats.last().unwrap().total_env_steps
    );
    stats.extend((stop_at..iterations).map(|_| resumed.train_iteration().unwrap().without_times()));
    (stats, bits(&resumed.policy().flat_params()))
}

/// The uninterrupted run of `iterations` iterations, after checking that the run stopped
/// after each of `stops` iterations and resumed in a fresh agent ends the same, bit for bit.
fn resumes_bit_for_bit<A: ResumableAgent>(
    make: &dyn Fn() -> A,
    iterations: usize,
    stops: &[usize],
) -> (Vec<IterationStats>, Vec<u64>) {
    let expected = uninterrupted(make, iterations);
    for &stop_at in stops {
        assert_eq!(
            interrupted(make, make, iterations, stop_at),
            expected,
            "stopped at {stop_at}"
        );
    }
    expected
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Everything that carries state: a normalising policy, an MLP baseline with normalised
/// inputs and outputs (Adam, its shuffler), Fisher subsampling (TRPO's generator).
fn policy_config() -> GaussianMlpConfig {
    GaussianMlpConfig {
        hidden_sizes: vec![16, 16],
        normalize_observations: true,
        ..GaussianMlpConfig::default()
    }
}

fn mlp_baseline(seed: u64) -> MlpBaseline {
    let config = MlpBaselineConfig {
        hidden_sizes: vec![16],
        epochs: 3,
        normalize_inputs: true,
        normalize_outputs: true,
        ..MlpBaselineConfig::default()
    };
    MlpBaseline::new(3, config, seed)
}

fn trpo_config() -> TrpoConfig {
    TrpoConfig {
        fisher_subsample: 0.5,
        ..TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 300,
            seed: 9,
            policy: policy_config(),
            ..rl_envs::Pendulum::preset()
        })
    }
}

fn reinforce_config() -> ReinforceConfig {
    ReinforceConfig::for_env(rl_core::PolicyGradientConfig {
        batch_size: 300,
        seed: 4,
        policy: policy_config(),
        ..rl_envs::Pendulum::preset()
    })
}

#[test]
fn trpo_resumed_at_any_iteration_matches_the_uninterrupted_run() {
    let make = || Trpo::with_baseline(Pendulum::new, mlp_baseline(9), trpo_config()).unwrap();
    resumes_bit_for_bit(&make, 5, &[1, 3]);
}

#[test]
fn reinforce_resumed_at_any_iteration_matches_the_uninterrupted_run() {
    // REINFORCE's own Adam moments are part of the state.
    let make =
        || Reinforce::with_baseline(Pendulum::new, mlp_baseline(4), reinforce_config()).unwrap();
    resumes_bit_for_bit(&make, 5, &[2, 4]);
}

/// Small batches and minibatches and an entropy bonus: PPO's Adam moments and its minibatch
/// shuffler are part of the state.
fn ppo_config() -> PpoConfig {
    PpoConfig {
        epochs: 3,
        minibatch_size: 100,
        entropy_coefficient: 0.01,
        ..PpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 300,
            seed: 7,
            policy: policy_config(),
            ..rl_envs::Pendulum::preset()
        })
    }
}

#[test]
fn ppo_resumed_at_any_iteration_matches_the_uninterrupted_run() {
    let make = || Ppo::with_baseline(Pendulum::new, mlp_baseline(7), ppo_config()).unwrap();
    resumes_bit_for_bit(&make, 4, &[1, 3]);
}

#[test]
fn a_run_may_resume_on_another_number_of_threads() {
    let parallel = |threads: usize| {
        move || {
            let config = reinforce_config();
            let sampler = ParallelSampler::new(
                &Pendulum::new,
                threads,
                config.common.max_path_length,
                config.common.seed,
            )
            .unwrap();
            Reinforce::with_sampler(Pendulum::new, mlp_baseline(4), sampler, config).unwrap()
        }
    };
    let serial =
        || Reinforce::with_baseline(Pendulum::new, mlp_baseline(4), reinforce_config()).unwrap();
    let expected = uninterrupted(&serial, 4);
    assert_eq!(interrupted(&parallel(2), &parallel(3), 4, 2), expected);
}

#[test]
fn a_state_restores_only_into_the_algorithm_and_config_that_saved_it() {
    let mut agent = Trpo::with_baseline(Pendulum::new, mlp_baseline(9), trpo_config()).unwrap();
    agent.train_iteration().unwrap();
    let state = agent.training_state().unwrap();

    let other_step = TrpoConfig {
        step_size: 0.02,
        ..trpo_config()
    };
    let mut other = Trpo::with_baseline(Pendulum::new, mlp_baseline(9), other_step).unwrap();
    let err = other.restore(&state).unwrap_err();
    assert!(matches!(err, RlError::State(_)), "{err}");
    assert!(
        err.to_string().contains("trpo.step_size was 0.01, is 0.02"),
        "{err}"
    );

    let mut reinforce =
        Reinforce::with_baseline(Pendulum::new, mlp_baseline(4), reinforce_config()).unwrap();
    let err = reinforce.restore(&state).unwrap_err();
    assert!(
        err.to_string()
            .contains("saved by trpo, restored into reinforce"),
        "{err}"
    );

    // A baseline of another shape: named, and the agent keeps its own policy.
    let mut small = Trpo::with_baseline(
        Pendulum::new,
        MlpBaseline::new(
            3,
            MlpBaselineConfig {
                hidden_sizes: vec![8],
                ..MlpBaselineConfig::default()
            },
            9,
        ),
        trpo_config(),
    )
    .unwrap();
    let before = small.policy().flat_params();
    let err = small.restore(&state).unwrap_err();
    assert!(err.to_string().contains("MLP baseline"), "{err}");
    assert_eq!(small.policy().flat_params(), before);

    // A corrupted field is an error, not a panic.
    let mut broken = state.clone();
    broken.rng = serde_json::json!({"seed": "zz", "stream": 0, "word_pos": "0"});
    let mut fresh = Trpo::with_baseline(Pendulum::new, mlp_baseline(9), trpo_config()).unwrap();
    let err = fresh.restore(&broken).unwrap_err();
    assert!(err.to_string().contains("random generator"), "{err}");
}

/// A std schedule that acts while the run is stopped and resumed: the ceiling depends on the
/// env steps alone (restored with the state), and lowering the std keeps the parameter ids
/// PPO's Adam moments are keyed by.
#[test]
fn ppo_with_a_falling_std_ceiling_resumes_bit_for_bit_and_ends_under_it() {
    let config = || {
        let mut c = ppo_config();
        c.common.policy.init_std = 1.0;
        c.common.policy.std_schedule = Some(rl_core::policy::StdSchedule {
            final_std: 0.25,
            start_step: 300,
            end_step: 900,
        });
        c
    };
    let make = || Ppo::with_baseline(Pendulum::new, mlp_baseline(7), config()).unwrap();
    let expected = resumes_bit_for_bit(&make, 5, &[1, 2, 4]);
    // The fifth iteration sampled at or under 0.25 (1200 steps trained); its update may
    // raise the std by a step's worth at most.
    let std_at_fifth = expected.0[4].average_policy_std;
    assert!(
        std_at_fifth < 0.3,
        "the sampling std {std_at_fifth} did not follow the schedule to 0.25"
    );
}

/// A learning-rate schedule that falls while the run is stopped and resumed: the rate is a
/// function of the env steps alone, and Adam's saved state keeps its own rate, so the resumed
/// run takes the unbroken run's steps. The schedule changes the run from its start on and
/// not before.
#[test]
fn ppo_with_a_falling_learning_rate_resumes_bit_for_bit() {
    let scheduled = || PpoConfig {
        learning_rate_schedule: Some(rl_core::LearningRateSchedule {
            final_learning_rate: 3e-5,
            start_step: 400,
            end_step: 1200,
        }),
        ..ppo_config()
    };
    let make = || Ppo::with_baseline(Pendulum::new, mlp_baseline(7), scheduled()).unwrap();
    let expected = resumes_bit_for_bit(&make, 5, &[1, 2, 4]);
    let fixed = || Ppo::with_baseline(Pendulum::new, mlp_baseline(7), ppo_config()).unwrap();
    let unscheduled = uninterrupted(&fixed, 5);
    // Batches of two whole paths: the first update (at 0 steps trained) is the same, the
    // second (at the schedule's start, 400) still is, then they part.
    assert_eq!(expected.0[0].total_env_steps, 400);
    assert_eq!(expected.0[..2], unscheduled.0[..2]);
    assert_ne!(expected.0[2..], unscheduled.0[2..]);
    assert_ne!(expected.1, unscheduled.1);
}
