//! PPO as a full citizen of the shared loop: it learns, a run is the same on any number of
//! sampler threads (its resume from any iteration is in `resume.rs`), its settings are checked, and
//! its statistics (clip fraction, approximate KL, epochs) mean what they say.

use rl_algos::{Agent, IterationStats, Ppo, PpoConfig, ResumableAgent};
use rl_core::{
    GaussianMlpConfig, MlpBaseline, MlpBaselineConfig, ParallelSampler, Policy,
    PolicyGradientConfig, RlError,
};
use rl_envs::{Pendulum, PointMass};

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn critic(od: usize, seed: u64) -> MlpBaseline {
    let config = MlpBaselineConfig {
        hidden_sizes: vec![16],
        epochs: 3,
        normalize_inputs: true,
        normalize_outputs: true,
        ..MlpBaselineConfig::default()
    };
    MlpBaseline::new(od, config, seed)
}

/// Small batches and minibatches, a normalising policy, an entropy bonus: every piece of
/// state PPO carries.
fn small_config(seed: u64) -> PpoConfig {
    PpoConfig {
        epochs: 3,
        minibatch_size: 100,
        entropy_coefficient: 0.01,
        ..PpoConfig::for_env(PolicyGradientConfig {
            batch_size: 300,
            seed,
            policy: GaussianMlpConfig {
                hidden_sizes: vec![16, 16],
                normalize_observations: true,
                ..GaussianMlpConfig::default()
            },
            ..Pendulum::preset()
        })
    }
}

fn without_times(stats: Vec<IterationStats>) -> Vec<IterationStats> {
    stats.iter().map(IterationStats::without_times).collect()
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn ppo_improves_on_point_mass() {
    let config = PpoConfig {
        learning_rate: 1e-3,
        ..PpoConfig::for_env(PolicyGradientConfig {
            batch_size: 1000,
            ..PointMass::preset()
        })
    };
    let mut agent = Ppo::with_baseline(
        PointMass::new,
        MlpBaseline::new(4, MlpBaselineConfig::default(), 0),
        config,
    )
    .unwrap();
    let before = mean(&agent.evaluate(10, 77).unwrap());
    let stats = agent.learn(10_000, |_| {}).unwrap();
    let after = mean(&agent.evaluate(10, 77).unwrap());
    eprintln!("point mass PPO: before {before:.2}, after {after:.2}");
    assert!(
        after > before + 0.5 * before.abs(),
        "PPO did not improve: {before} -> {after}"
    );
    // Ten epochs ran every iteration (no KL target), and the statistics are in range.
    for s in &stats {
        assert_eq!(s.epochs, 10);
        let clip = s.clip_fraction.unwrap();
        assert!((0.0..=1.0).contains(&clip), "clip fraction {clip}");
        assert!(s.approx_kl.unwrap() >= 0.0 && s.mean_kl >= 0.0);
        assert!(s.value_loss.is_finite() && s.value_loss >= 0.0);
    }
}

#[test]
fn a_kl_target_stops_the_epochs_early() {
    // A large learning rate moves the policy far within an epoch: the target stops it.
    let config = PpoConfig {
        learning_rate: 0.05,
        target_kl: Some(0.001),
        ..small_config(3)
    };
    let mut agent = Ppo::with_baseline(Pendulum::new, critic(3, 3), config).unwrap();
    let stats = agent.learn(900, |_| {}).unwrap();
    assert!(
        stats.iter().any(|s| s.epochs < 3),
        "epochs {:?}",
        stats.iter().map(|s| s.epochs).collect::<Vec<_>>()
    );
    let unlimited = PpoConfig {
        learning_rate: 0.05,
        ..small_config(3)
    };
    let mut agent = Ppo::with_baseline(Pendulum::new, critic(3, 3), unlimited).unwrap();
    assert!(
        agent
            .learn(900, |_| {})
            .unwrap()
            .iter()
            .all(|s| s.epochs == 3)
    );
}

#[test]
fn ppo_is_the_same_on_any_number_of_threads() {
    let serial = {
        let mut agent = Ppo::with_baseline(Pendulum::new, critic(3, 5), small_config(5)).unwrap();
        let stats = without_times(agent.learn(900, |_| {}).unwrap());
        (stats, bits(&agent.policy().flat_params()))
    };
    let parallel = {
        let sampler = ParallelSampler::new(&Pendulum::new, 3, 200, 5).unwrap();
        let mut agent =
            Ppo::with_sampler(Pendulum::new, critic(3, 5), sampler, small_config(5)).unwrap();
        let stats = without_times(agent.learn(900, |_| {}).unwrap());
        (stats, bits(&agent.policy().flat_params()))
    };
    assert_eq!(serial, parallel);
}

#[test]
fn a_ppo_state_restores_only_into_ppo_with_its_config() {
    let mut agent = Ppo::with_baseline(Pendulum::new, critic(3, 7), small_config(7)).unwrap();
    agent.train_iteration().unwrap();
    let state = agent.training_state().unwrap();
    assert_eq!(state.algorithm, "ppo");
    let other = PpoConfig {
        clip_range: 0.1,
        ..small_config(7)
    };
    let mut wrong = Ppo::with_baseline(Pendulum::new, critic(3, 7), other).unwrap();
    let err = wrong.restore(&state).unwrap_err();
    assert!(
        err.to_string().contains("ppo.clip_range was 0.2, is 0.1"),
        "{err}"
    );
    let trpo_config = rl_algos::TrpoConfig::for_env(small_config(7).common);
    let mut trpo = rl_algos::Trpo::with_baseline(Pendulum::new, critic(3, 7), trpo_config).unwrap();
    let err = trpo.restore(&state).unwrap_err();
    assert!(
        err.to_string().contains("saved by ppo, restored into trpo"),
        "{err}"
    );
}

#[test]
fn invalid_ppo_configs_are_clear_errors() {
    let base = || PpoConfig::for_env(Pendulum::preset());
    let bad = [
        (
            PpoConfig {
                clip_range: 0.0,
                ..base()
            },
            "clip_range",
        ),
        (
            PpoConfig {
                clip_range: f64::NAN,
                ..base()
            },
            "clip_range",
        ),
        (
            PpoConfig {
                epochs: 0,
                ..base()
            },
            "epochs",
        ),
        (
            PpoConfig {
                minibatch_size: 0,
                ..base()
            },
            "minibatch_size",
        ),
        (
            PpoConfig {
                learning_rate: -1.0,
                ..base()
            },
            "learning_rate",
        ),
        (
            PpoConfig {
                max_grad_norm: 0.0,
                ..base()
            },
            "max_grad_norm",
        ),
        (
            PpoConfig {
                entropy_coefficient: f64::INFINITY,
                ..base()
            },
            "entropy_coefficient",
        ),
        (
            PpoConfig {
                target_kl: Some(0.0),
                ..base()
            },
            "target_kl",
        ),
        (
            PpoConfig {
                // Above the optimizer's own rate (3e-4).
                learning_rate_schedule: Some(rl_core::LearningRateSchedule {
                    final_learning_rate: 1e-3,
                    start_step: 0,
                    end_step: 1000,
                }),
                ..base()
            },
            "learning_rate_schedule.final_learning_rate",
        ),
    ];
    for (config, field) in bad {
        match Ppo::new(Pendulum::new, config) {
            Err(RlError::InvalidConfig(msg)) => assert!(msg.contains(field), "{msg}"),
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("invalid {field} accepted"),
        }
    }
    // In a file: unknown fields are named.
    let mut json = serde_json::to_value(base()).unwrap();
    json["clip"] = 0.3.into();
    let err = serde_json::from_value::<PpoConfig>(json)
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown field `clip`"), "{err}");
}

#[test]
fn ppo_configs_round_trip_through_json() {
    let config = PpoConfig {
        target_kl: Some(0.02),
        learning_rate_schedule: Some(rl_core::LearningRateSchedule {
            final_learning_rate: 1e-5,
            start_step: 10,
            end_step: 20,
        }),
        ..small_config(1)
    };
    let text = serde_json::to_string(&config).unwrap();
    assert_eq!(serde_json::from_str::<PpoConfig>(&text).unwrap(), config);
    assert_eq!(
        serde_json::from_str::<PpoConfig>(&serde_json::to_string(&PpoConfig::default()).unwrap())
            .unwrap(),
        PpoConfig::default()
    );
}
