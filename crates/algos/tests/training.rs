//! Training runs: learning smoke tests, bit-for-bit determinism, robustness to bad numbers,
//! config validation, checkpoints.

use rl_algos::{Agent, Reinforce, ReinforceConfig, Trpo, TrpoConfig};
use rl_core::checkpoint::PolicyCheckpoint;
use rl_core::{
    BoxSpace, Env, GaussianMlpConfig, MlpBaseline, MlpBaselineConfig, Policy, Result, RlError,
    Step, ZeroBaseline,
};
use rl_envs::{Pendulum, PointMass};

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn trpo_improves_on_point_mass_within_a_small_budget() {
    let config = TrpoConfig {
        step_size: 0.05,
        ..TrpoConfig::for_env(rl_envs::PointMass::preset())
    };
    let mut agent = Trpo::with_baseline(
        PointMass::new,
        MlpBaseline::new(4, MlpBaselineConfig::default(), 0),
        config,
    )
    .unwrap();
    let before = mean(&agent.evaluate(10, 77).unwrap());
    agent.learn(10_000, |_| {}).unwrap();
    let after = mean(&agent.evaluate(10, 77).unwrap());
    let lqr = {
        let mut env = PointMass::new();
        let mut total = 0.0;
        for e in 0..10 {
            let mut obs = env.reset(Some(77 + e));
            loop {
                let s = env.step(&PointMass::lqr_action(&obs)).unwrap();
                total += s.reward;
                obs = s.observation;
                if s.truncated {
                    break;
                }
            }
        }
        total / 10.0
    };
    eprintln!("point mass: before {before:.2}, after {after:.2}, LQR {lqr:.2}");
    assert!(
        after > before + 0.8 * (lqr - before),
        "TRPO {after} did not close 80% of the gap from {before} to LQR {lqr}"
    );
}

#[test]
fn trpo_improves_on_pendulum_within_40k_steps() {
    let mut agent = Trpo::with_baseline(
        Pendulum::new,
        MlpBaseline::new(3, MlpBaselineConfig::default(), 0),
        TrpoConfig::for_env(rl_envs::Pendulum::preset()),
    )
    .unwrap();
    let before = mean(&agent.evaluate(10, 5).unwrap());
    agent.learn(40_000, |_| {}).unwrap();
    let after = mean(&agent.evaluate(10, 5).unwrap());
    eprintln!("pendulum TRPO: before {before:.1}, after 40k steps {after:.1}");
    assert!(
        after > before + 500.0,
        "no clear improvement: {before} -> {after}"
    );
}

#[test]
fn reinforce_improves_on_point_mass() {
    let config = ReinforceConfig::for_env(rl_envs::PointMass::preset());
    let mut agent = Reinforce::new(PointMass::new, config).unwrap();
    let before = mean(&agent.evaluate(10, 77).unwrap());
    agent.learn(10_000, |_| {}).unwrap();
    let after = mean(&agent.evaluate(10, 77).unwrap());
    eprintln!("point mass REINFORCE: before {before:.2}, after {after:.2}");
    assert!(
        after > before,
        "REINFORCE did not improve: {before} -> {after}"
    );
}

/// With `max_kl`, every REINFORCE step's mean KL on its batch is at most the cap, along the
/// same direction (the capped run still improves); the uncapped steps of the same run are
/// larger than the cap, so the cap is what bounds them.
#[test]
fn reinforce_steps_stay_within_max_kl() {
    let uncapped = ReinforceConfig {
        learning_rate: 0.05,
        ..ReinforceConfig::for_env(rl_envs::PointMass::preset())
    };
    let limit = 1e-3;
    let capped = ReinforceConfig {
        max_kl: Some(limit),
        ..uncapped.clone()
    };
    let mut kls = Vec::new();
    let mut agent = Reinforce::new(PointMass::new, uncapped).unwrap();
    agent.learn(4_000, |s| kls.push(s.mean_kl)).unwrap();
    assert!(
        kls.iter().all(|&kl| kl > limit),
        "uncapped steps {kls:?} should exceed {limit}"
    );

    let mut agent = Reinforce::new(PointMass::new, capped).unwrap();
    let before = mean(&agent.evaluate(10, 77).unwrap());
    let mut steps = Vec::new();
    agent
        .learn(10_000, |s| steps.push((s.mean_kl, s.step_accepted)))
        .unwrap();
    let after = mean(&agent.evaluate(10, 77).unwrap());
    for (kl, accepted) in &steps {
        assert!(
            *kl <= limit && *accepted,
            "step KL {kl} over the cap {limit}"
        );
    }
    assert!(
        steps.iter().any(|(kl, _)| *kl > 0.5 * limit),
        "the cap should bind: {steps:?}"
    );
    assert!(
        after > before,
        "capped REINFORCE did not improve: {before} -> {after}"
    );
}

fn strip_time(s: rl_algos::IterationStats) -> rl_algos::IterationStats {
    s.without_times()
}

/// The std schedule's ceiling exists only from its start_step: before it a scheduled run is
/// the unscheduled one, bit for bit; after it they part.
#[test]
fn a_std_schedule_changes_nothing_before_its_start_step() {
    let run = |schedule: Option<rl_core::policy::StdSchedule>| {
        let preset = rl_envs::Pendulum::preset();
        let config = TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 400,
            seed: 5,
            policy: GaussianMlpConfig {
                std_schedule: schedule,
                ..preset.policy.clone()
            },
            ..preset
        });
        let mut agent = Trpo::new(Pendulum::new, config).unwrap();
        let stats: Vec<_> = agent
            .learn(2000, |_| {})
            .unwrap()
            .into_iter()
            .map(strip_time)
            .collect();
        stats
    };
    let plain = run(None);
    let scheduled = run(Some(rl_core::policy::StdSchedule {
        final_std: 0.05,
        start_step: 1200,
        end_step: 1600,
    }));
    // Iterations 0-2 sample before step 1200 (400 each); the fourth samples at 1200.
    assert_eq!(plain[..3], scheduled[..3]);
    assert_ne!(plain[3..], scheduled[3..]);
    assert!(scheduled.last().unwrap().average_policy_std < 0.06);
}

#[test]
fn same_seed_same_statistics_bit_for_bit() {
    let run = || {
        let config = TrpoConfig {
            fisher_subsample: 0.5,
            ..TrpoConfig::for_env(rl_core::PolicyGradientConfig {
                batch_size: 400,
                seed: 11,
                ..rl_envs::Pendulum::preset()
            })
        };
        let mut agent = Trpo::with_baseline(
            Pendulum::new,
            MlpBaseline::new(3, MlpBaselineConfig::default(), 11),
            config,
        )
        .unwrap();
        let stats: Vec<_> = agent
            .learn(1200, |_| {})
            .unwrap()
            .into_iter()
            .map(strip_time)
            .collect();
        (stats, agent.policy().flat_params())
    };
    let (a, pa) = run();
    let (b, pb) = run();
    assert_eq!(a, b);
    assert_eq!(
        pa.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        pb.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    let run_reinforce = || {
        let config = ReinforceConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 400,
            seed: 3,
            ..rl_envs::Pendulum::preset()
        });
        let mut agent = Reinforce::new(Pendulum::new, config).unwrap();
        let stats: Vec<_> = agent
            .learn(1200, |_| {})
            .unwrap()
            .into_iter()
            .map(strip_time)
            .collect();
        stats
    };
    assert_eq!(run_reinforce(), run_reinforce());
}

/// Pendulum whose reward turns NaN (or observation infinite) after `after` steps.
struct Poisoned {
    inner: Pendulum,
    t: usize,
    after: usize,
    observation: bool,
}

impl Env for Poisoned {
    fn observation_space(&self) -> &BoxSpace {
        self.inner.observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        self.inner.action_space()
    }
    fn max_episode_steps(&self) -> usize {
        self.inner.max_episode_steps()
    }
    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        self.inner.reset(seed)
    }
    fn step(&mut self, action: &[f32]) -> Result<Step> {
        let mut s = self.inner.step(action)?;
        self.t += 1;
        if self.t > self.after {
            if self.observation {
                s.observation[2] = f32::INFINITY
            } else {
                s.reward = f64::NAN
            }
        }
        Ok(s)
    }
}

#[test]
fn non_finite_batches_are_rejected_and_parameters_stay_finite_and_unchanged() {
    for observation in [false, true] {
        let factory = move || Poisoned {
            inner: Pendulum::new(),
            t: 0,
            after: 250,
            observation,
        };
        let config = TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 200,
            ..rl_envs::Pendulum::preset()
        });
        let mut trpo = Trpo::new(factory, config).unwrap();
        trpo.train_iteration().unwrap(); // first 200 steps are clean
        let before = trpo.policy().flat_params();
        let err = trpo.train_iteration().unwrap_err();
        assert!(matches!(err, RlError::NonFinite { .. }), "{err}");
        assert_eq!(trpo.policy().flat_params(), before);

        let config = ReinforceConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 200,
            ..rl_envs::Pendulum::preset()
        });
        let mut reinforce = Reinforce::new(factory, config).unwrap();
        reinforce.train_iteration().unwrap();
        let before = reinforce.policy().flat_params();
        assert!(matches!(
            reinforce.train_iteration(),
            Err(RlError::NonFinite { .. })
        ));
        assert_eq!(reinforce.policy().flat_params(), before);
    }
}

/// Reward `sign * |a|^2`: +1 pushes the std up without bound, -1 drives it to zero.
struct ActionCost(f64, BoxSpace, BoxSpace, usize);

impl Env for ActionCost {
    fn observation_space(&self) -> &BoxSpace {
        &self.1
    }
    fn action_space(&self) -> &BoxSpace {
        &self.2
    }
    fn max_episode_steps(&self) -> usize {
        10
    }
    fn reset(&mut self, _: Option<u64>) -> Vec<f32> {
        self.3 = 0;
        vec![0.0]
    }
    fn step(&mut self, a: &[f32]) -> Result<Step> {
        self.3 += 1;
        Ok(Step {
            observation: vec![0.0],
            reward: self.0 * (a[0] as f64).powi(2),
            terminated: false,
            truncated: self.3 >= 10,
        })
    }
}

#[test]
fn log_std_stays_in_its_documented_range_under_adversarial_advantages() {
    for sign in [1.0, -1.0] {
        let policy = GaussianMlpConfig {
            min_std: 0.05,
            max_std: 3.0,
            ..GaussianMlpConfig::default()
        };
        let config = ReinforceConfig {
            learning_rate: 0.5,
            ..ReinforceConfig::for_env(rl_core::PolicyGradientConfig {
                batch_size: 100,
                max_path_length: 10,
                policy: policy.clone(),
                ..rl_envs::Pendulum::preset()
            })
        };
        let factory = move || ActionCost(sign, BoxSpace::unbounded(1), BoxSpace::unbounded(1), 0);
        let mut agent = Reinforce::with_baseline(factory, ZeroBaseline, config).unwrap();
        agent.learn(3000, |_| {}).unwrap();
        let std = agent.policy().std()[0];
        assert!(
            (0.05 * (1.0 - 1e-6)..=3.0 * (1.0 + 1e-6)).contains(&std),
            "std {std} left [0.05, 3]"
        );
        assert!(agent.policy().flat_params().iter().all(|p| p.is_finite()));
        let expected_bound = if sign > 0.0 { 3.0 } else { 0.05 };
        assert!(
            (std - expected_bound).abs() / expected_bound < 0.05,
            "std {std} should be pushed to {expected_bound}"
        );

        let trpo_config = TrpoConfig {
            step_size: 0.5,
            ..TrpoConfig::for_env(rl_core::PolicyGradientConfig {
                batch_size: 100,
                max_path_length: 10,
                policy,
                ..rl_envs::Pendulum::preset()
            })
        };
        let mut trpo = Trpo::with_baseline(factory, ZeroBaseline, trpo_config).unwrap();
        trpo.learn(3000, |_| {}).unwrap();
        let std = trpo.policy().std()[0];
        assert!(
            (0.05 * (1.0 - 1e-6)..=3.0 * (1.0 + 1e-6)).contains(&std),
            "TRPO std {std} left [0.05, 3]"
        );
    }
}

#[test]
fn invalid_configs_are_clear_errors() {
    let bad = [
        TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 0,
            ..rl_envs::Pendulum::preset()
        }),
        TrpoConfig {
            step_size: -1.0,
            ..TrpoConfig::for_env(rl_envs::Pendulum::preset())
        },
        TrpoConfig {
            step_size: f64::NAN,
            ..TrpoConfig::for_env(rl_envs::Pendulum::preset())
        },
        TrpoConfig {
            fisher_subsample: 0.0,
            ..TrpoConfig::for_env(rl_envs::Pendulum::preset())
        },
        TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            policy: GaussianMlpConfig {
                init_std: 0.0,
                ..Default::default()
            },
            ..rl_envs::Pendulum::preset()
        }),
    ];
    for config in bad {
        match Trpo::new(Pendulum::new, config) {
            Err(RlError::InvalidConfig(msg)) => assert!(!msg.is_empty()),
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("invalid config accepted"),
        }
    }
    assert!(
        Reinforce::new(
            Pendulum::new,
            ReinforceConfig {
                learning_rate: 0.0,
                ..ReinforceConfig::for_env(rl_envs::Pendulum::preset())
            }
        )
        .is_err()
    );
    for max_kl in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        match Reinforce::new(
            Pendulum::new,
            ReinforceConfig {
                max_kl: Some(max_kl),
                ..ReinforceConfig::for_env(rl_envs::Pendulum::preset())
            },
        ) {
            Err(RlError::InvalidConfig(msg)) => assert!(msg.contains("max_kl"), "{msg}"),
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("max_kl {max_kl} accepted"),
        }
    }
    for adam_beta1 in [1.0, -0.1, f64::NAN] {
        match Reinforce::new(
            Pendulum::new,
            ReinforceConfig {
                adam_beta1,
                ..ReinforceConfig::for_env(rl_envs::Pendulum::preset())
            },
        ) {
            Err(RlError::InvalidConfig(msg)) => assert!(msg.contains("adam_beta1"), "{msg}"),
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("adam_beta1 {adam_beta1} accepted"),
        }
    }
}

#[test]
fn checkpoints_round_trip_and_bad_files_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("cassie-rl-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut agent = Trpo::new(
        Pendulum::new,
        TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            batch_size: 200,
            ..rl_envs::Pendulum::preset()
        }),
    )
    .unwrap();
    agent.train_iteration().unwrap();
    let path = dir.join("policy.json");
    agent.save(&path).unwrap();
    let restored = PolicyCheckpoint::load(&path)
        .unwrap()
        .policy(&rl_core::tensor::cpu_device())
        .unwrap();
    assert_eq!(restored.flat_params(), agent.policy().flat_params());

    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            "truncated.json",
            text[..text.len() / 2].to_string(),
            "not valid JSON",
        ),
        (
            "foreign.json",
            r#"{"weights": [1, 2, 3]}"#.to_string(),
            "not a policy checkpoint",
        ),
        (
            "version.json",
            text.replace(
                &format!("\"version\": {}", rl_core::checkpoint::VERSION),
                "\"version\": 99",
            ),
            "version 99",
        ),
        (
            "garbage.json",
            "\u{0}\u{1}binary".to_string(),
            "not valid JSON",
        ),
    ];
    for (name, content, expected) in cases {
        let p = dir.join(name);
        std::fs::write(&p, content).unwrap();
        let err = PolicyCheckpoint::load(&p).unwrap_err().to_string();
        assert!(
            err.contains(expected) && err.contains(name),
            "{name}: {err}"
        );
    }
    let mut wrong_count: PolicyCheckpoint = serde_json::from_str(&text).unwrap();
    wrong_count.parameters.pop();
    assert!(wrong_count.policy(&rl_core::tensor::cpu_device()).is_err());
    assert!(matches!(
        PolicyCheckpoint::load(dir.join("missing.json")),
        Err(RlError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn observation_normalisation_learns_from_every_batch_and_survives_a_checkpoint() {
    let config = TrpoConfig {
        step_size: 0.05,
        ..TrpoConfig::for_env(rl_core::PolicyGradientConfig {
            policy: GaussianMlpConfig {
                normalize_observations: true,
                ..rl_envs::PointMass::preset().policy
            },
            ..rl_envs::PointMass::preset()
        })
    };
    let mut agent = Trpo::new(PointMass::new, config.clone()).unwrap();
    let before = agent.policy().normalizer().unwrap().clone();
    assert_eq!(before.count(), 0.0);
    let stats = agent.learn(3000, |_| {}).unwrap();
    let filter = agent.policy().normalizer().unwrap();
    assert_eq!(filter.count() as usize, agent.total_env_steps());
    assert!(filter.std().iter().all(|&s| s > 0.0 && s != 1.0));
    assert!(stats.iter().all(|s| s.mean_kl <= config.step_size));

    let dir = std::env::temp_dir().join(format!("cassie-rl-norm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.json");
    agent.save(&path).unwrap();
    let checkpoint = PolicyCheckpoint::load(&path).unwrap();
    assert_eq!(checkpoint.observation_normalizer.as_ref(), Some(filter));
    let restored = checkpoint.policy(&rl_core::tensor::cpu_device()).unwrap();
    for obs in [[0.3_f32, -0.2, 0.1, 0.0], [2.0, 1.0, -1.0, 0.5]] {
        assert_eq!(
            restored.deterministic_action(&obs),
            agent.policy().deterministic_action(&obs)
        );
    }
    // The filter matters: the same weights without it act differently.
    let mut plain = checkpoint.clone();
    plain.policy_config.normalize_observations = false;
    plain.observation_normalizer = None;
    let unfiltered = plain.policy(&rl_core::tensor::cpu_device()).unwrap();
    assert_ne!(
        unfiltered.deterministic_action(&[2.0, 1.0, -1.0, 0.5]),
        restored.deterministic_action(&[2.0, 1.0, -1.0, 0.5])
    );
    // A checkpoint that lost its filter is a clear error, not a silently different policy.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value
        .as_object_mut()
        .unwrap()
        .remove("observation_normalizer");
    let broken = dir.join("no-filter.json");
    std::fs::write(&broken, value.to_string()).unwrap();
    let err = PolicyCheckpoint::load(&broken).unwrap_err().to_string();
    assert!(
        err.contains("observation_normalizer") && err.contains("no-filter.json"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run is the same on any number of sampler threads: TRPO and REINFORCE with a
/// three-thread `ParallelSampler` reproduce the serial runs' statistics and parameters.
#[test]
fn training_with_parallel_sampling_matches_serial_training_bit_for_bit() {
    use rl_core::ParallelSampler;
    let trpo_config = TrpoConfig::for_env(rl_core::PolicyGradientConfig {
        batch_size: 400,
        seed: 5,
        ..rl_envs::Pendulum::preset()
    });
    let trpo = |threads: Option<usize>| {
        let baseline = MlpBaseline::new(3, MlpBaselineConfig::default(), 5);
        let stats = match threads {
            None => {
                let mut agent =
                    Trpo::with_baseline(Pendulum::new, baseline, trpo_config.clone()).unwrap();
                let stats = agent.learn(1200, |_| {}).unwrap();
                (stats, agent.policy().flat_params())
            }
            Some(n) => {
                let sampler = ParallelSampler::new(&Pendulum::new, n, 200, 5).unwrap();
                let mut agent =
                    Trpo::with_sampler(Pendulum::new, baseline, sampler, trpo_config.clone())
                        .unwrap();
                let stats = agent.learn(1200, |_| {}).unwrap();
                (stats, agent.policy().flat_params())
            }
        };
        (
            stats.0.into_iter().map(strip_time).collect::<Vec<_>>(),
            stats.1,
        )
    };
    assert_eq!(trpo(None), trpo(Some(3)));

    let reinforce_config = ReinforceConfig::for_env(rl_core::PolicyGradientConfig {
        batch_size: 400,
        seed: 2,
        ..rl_envs::Pendulum::preset()
    });
    let serial = {
        let mut agent = Reinforce::new(Pendulum::new, reinforce_config.clone()).unwrap();
        let stats: Vec<_> = agent.learn(1200, |_| {}).unwrap();
        stats.into_iter().map(strip_time).collect::<Vec<_>>()
    };
    let parallel = {
        let sampler = ParallelSampler::new(&Pendulum::new, 2, 200, 2).unwrap();
        let baseline = rl_core::LinearFeatureBaseline::new(3);
        let mut agent =
            Reinforce::with_sampler(Pendulum::new, baseline, sampler, reinforce_config).unwrap();
        let stats: Vec<_> = agent.learn(1200, |_| {}).unwrap();
        stats.into_iter().map(strip_time).collect::<Vec<_>>()
    };
    assert_eq!(serial, parallel);
}

/// Pendulum with rewards near `f64`'s comfortable range but past `f32`'s: advantages are
/// finite on the host and overflow to infinity in the loss tensor.
struct HugeReward(Pendulum);

impl Env for HugeReward {
    fn observation_space(&self) -> &BoxSpace {
        self.0.observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        self.0.action_space()
    }
    fn max_episode_steps(&self) -> usize {
        self.0.max_episode_steps()
    }
    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        self.0.reset(seed)
    }
    fn step(&mut self, action: &[f32]) -> Result<Step> {
        let mut s = self.0.step(action)?;
        s.reward = 1e38 * (1.0 + s.reward.abs());
        Ok(s)
    }
}

/// A gradient that overflows makes a NaN Adam step: REINFORCE reports it as `NonFinite` and
/// keeps its parameters, instead of panicking in `Policy::project`.
#[test]
fn a_non_finite_reinforce_step_is_an_error_and_changes_nothing() {
    let config = ReinforceConfig::for_env(rl_core::PolicyGradientConfig {
        batch_size: 200,
        advantage: rl_core::AdvantageConfig {
            normalize: false,
            ..rl_envs::Pendulum::preset().advantage
        },
        ..rl_envs::Pendulum::preset()
    });
    let factory = || HugeReward(Pendulum::new());
    let mut agent = Reinforce::with_baseline(factory, ZeroBaseline, config).unwrap();
    let before = agent.policy().flat_params();
    let err = agent.train_iteration().unwrap_err();
    assert!(matches!(err, RlError::NonFinite { .. }), "{err}");
    assert_eq!(agent.policy().flat_params(), before);
}
