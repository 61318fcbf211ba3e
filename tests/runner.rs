//! Workspace-level tests of the runner behind the CLI: config files and a short run.

use cassie_rl::experiment::{Algorithm, EnvName, Overrides, RunSpec, run};

fn temp(name: &str, content: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("cassie-rl-runner-{}-{name}", std::process::id()));
    std::fs::write(&path, content).unwrap();
    path
}

#[test]
fn invalid_config_files_are_clear_errors_naming_the_file() {
    let cases = [
        ("syntax.json", "{ not json"),
        ("unknown.json", r#"{"ppo": {}}"#),
        ("incomplete.json", r#"{"trpo": {"batch_size": 10}}"#),
    ];
    for (name, content) in cases {
        let path = temp(name, content);
        let err = Overrides::load(&path).unwrap_err().to_string();
        assert!(
            err.starts_with("invalid configuration") && err.contains(name),
            "{err}"
        );
        std::fs::remove_file(path).unwrap();
    }
    assert!(
        Overrides::load(std::path::Path::new("/no/such/config.json"))
            .unwrap_err()
            .to_string()
            .contains("/no/such/config.json")
    );
}

#[test]
fn an_out_of_range_override_is_rejected_before_training() {
    let mut trpo = cassie_rl::algos::TrpoConfig::point_mass();
    trpo.step_size = -1.0;
    let overrides = Overrides {
        trpo: Some(trpo),
        reinforce: None,
    };
    let spec = RunSpec {
        algorithm: Algorithm::Trpo,
        env: EnvName::PointMass,
        seed: 0,
        total_env_steps: 100,
        eval_every: 1,
        eval_episodes: 1,
        overrides,
        cassie: Default::default(),
    };
    let err = run(&spec, |_| {})
        .err()
        .expect("negative KL radius must be rejected")
        .to_string();
    assert!(err.contains("step_size"), "{err}");
}

#[test]
fn a_short_run_reports_every_iteration_and_evaluates_at_the_end() {
    let spec = RunSpec {
        algorithm: Algorithm::Reinforce,
        env: EnvName::PointMass,
        seed: 4,
        total_env_steps: 3000,
        eval_every: 0,
        eval_episodes: 3,
        overrides: Overrides::default(),
        cassie: Default::default(),
    };
    let (curve, agent) = run(&spec, |_| {}).unwrap();
    assert_eq!(curve.len(), 3);
    assert!(curve[..2].iter().all(|p| p.eval_return.is_nan()));
    assert!(curve[2].eval_return.is_finite());
    assert_eq!(agent.total_env_steps(), 3000);
}

/// Smoke test of TRPO on `cassie-stand` through the runner, in both action spaces and on
/// Menagerie's free-floating model (`--model`, read from `../shared`): small batches, two
/// iterations, finite statistics and the KL bound kept. The learning runs are in
/// `docs/cassie.md`.
#[cfg(feature = "mujoco")]
#[test]
fn trpo_runs_on_cassie_stand_in_both_action_spaces_and_on_a_loaded_model() {
    use cassie_rl::experiment::{ActionSpace, CassieOptions};
    let menagerie = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/reference/agility_cassie/cassie.xml");
    let cases = [
        (ActionSpace::Torque, None),
        (ActionSpace::OperationalSpace, None),
        (ActionSpace::OperationalSpace, Some(menagerie)),
    ];
    for (action_space, model) in cases {
        let trpo = cassie_rl::algos::TrpoConfig {
            batch_size: 1000,
            max_path_length: 200,
            ..Default::default()
        };
        let spec = RunSpec {
            algorithm: Algorithm::Trpo,
            env: EnvName::CassieStand,
            seed: 0,
            total_env_steps: 2000,
            eval_every: 0,
            eval_episodes: 1,
            overrides: Overrides {
                trpo: Some(trpo),
                reinforce: None,
            },
            cassie: CassieOptions {
                action_space,
                model: model.clone(),
            },
        };
        let (curve, _) = run(&spec, |_| {}).unwrap();
        assert_eq!(curve.len(), 2, "{action_space:?} {model:?}");
        for p in &curve {
            assert!(p.stats.average_return.is_finite());
            assert!(p.stats.mean_kl <= 0.005, "KL {}", p.stats.mean_kl);
        }
        assert!(curve.last().unwrap().eval_return.is_finite());
    }
}

#[test]
fn evaluating_a_policy_on_an_env_of_other_sizes_is_a_clear_error() {
    let policy = cassie_rl::core::GaussianMlpPolicy::new(
        18,
        7,
        &cassie_rl::core::GaussianMlpConfig::default(),
        0,
        &cassie_rl::core::tensor::cpu_device(),
    )
    .unwrap();
    let err = cassie_rl::experiment::evaluate_policy(
        EnvName::Pendulum,
        &Default::default(),
        &policy,
        1,
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("18 observations to 7 actions") && err.contains("3 and 1"),
        "{err}"
    );
}
