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
