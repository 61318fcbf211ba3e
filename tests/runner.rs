//! Workspace-level tests of the runner behind the CLI: config files and a short run.

use cassie_rl::config::RunConfig;
use cassie_rl::experiment::{Algorithm, EnvName, RunSpec, run};

fn temp(name: &str, content: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("cassie-rl-runner-{}-{name}", std::process::id()));
    std::fs::write(&path, content).unwrap();
    path
}

#[test]
fn invalid_config_files_are_clear_errors_naming_the_file_and_the_field() {
    let defaults = cassie_rl::experiment::env_defaults(EnvName::Pendulum);
    let cases = [
        ("syntax.json", "{ not json", "not valid JSON"),
        ("unknown.json", r#"{"sac": {}}"#, "unknown section \"sac\""),
        ("ppo.json", r#"{"ppo": {"clip": 0.3}}"#, "clip"),
        ("field.json", r#"{"trpo": {"stepsize": 0.1}}"#, "stepsize"),
        (
            "nested.json",
            r#"{"trpo": {"policy": {"hidden": [4]}}}"#,
            "hidden",
        ),
        (
            "type.json",
            r#"{"trpo": {"batch_size": "big"}}"#,
            "batch_size",
        ),
        (
            "baseline.json",
            r#"{"baseline": {"kind": "mlp", "epoch": 3}}"#,
            "epoch",
        ),
        ("kind.json", r#"{"baseline": {"kind": "gp"}}"#, "gp"),
        ("env.json", r#"{"env": {"name": "hopper"}}"#, "hopper"),
        ("steps.json", r#"{"steps": -3}"#, "steps"),
    ];
    for (name, content, expected) in cases {
        let path = temp(name, content);
        let err = RunConfig::load(&path)
            .and_then(|c| {
                c.trpo(defaults.trpo.clone())?;
                c.ppo(defaults.ppo.clone())?;
                c.baseline(defaults.baseline.clone())?;
                c.steps()?;
                Ok(())
            })
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("invalid configuration")
                && err.contains(name)
                && err.contains(expected),
            "{name}: {err}"
        );
        std::fs::remove_file(path).unwrap();
    }
    assert!(
        RunConfig::load(std::path::Path::new("/no/such/config.json"))
            .unwrap_err()
            .to_string()
            .contains("/no/such/config.json")
    );
}

#[test]
fn a_config_gives_only_what_it_changes_and_extends_another() {
    let dir = std::env::temp_dir().join(format!("cassie-rl-extends-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("base.json"),
        r#"{"env": {"name": "point-mass"}, "steps": 500, "trpo": {"step_size": 0.02, "policy": {"init_std": 0.7}}}"#,
    )
    .unwrap();
    std::fs::write(
        dir.join("child.json"),
        r#"{"extends": "base.json", "trpo": {"policy": {"normalize_observations": true}}}"#,
    )
    .unwrap();
    let config = RunConfig::load(&dir.join("child.json")).unwrap();
    let trpo = config
        .trpo(cassie_rl::algos::TrpoConfig {
            step_size: 0.05,
            ..cassie_rl::algos::TrpoConfig::for_env(rl_envs::PointMass::preset())
        })
        .unwrap();
    assert_eq!(config.env().name, Some(EnvName::PointMass));
    assert_eq!(config.steps().unwrap(), Some(500));
    assert_eq!(trpo.step_size, 0.02);
    assert_eq!(trpo.common.policy.init_std, 0.7);
    assert!(trpo.common.policy.normalize_observations);
    assert_eq!(trpo.common.policy.hidden_sizes, vec![64, 64]); // the env's default, untouched
    std::fs::write(dir.join("loop.json"), r#"{"extends": "loop.json"}"#).unwrap();
    let err = RunConfig::load(&dir.join("loop.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("cycle"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_shipped_preset_resolves_for_both_algorithms() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let config = RunConfig::load(&path).unwrap();
        let env = config.env().name.expect("every preset names its env");
        let d = cassie_rl::experiment::env_defaults(env);
        config.trpo(d.trpo.clone()).unwrap().validate().unwrap();
        config
            .reinforce(d.reinforce.clone())
            .unwrap()
            .validate()
            .unwrap();
        config.baseline(d.baseline.clone()).unwrap();
        assert!(config.steps().unwrap().is_some(), "{}", path.display());
        seen += 1;
    }
    assert!(seen >= 5, "configs/ has {seen} presets");
}

#[test]
fn an_out_of_range_setting_is_rejected_before_training() {
    let config = RunConfig::from_json_str(r#"{"trpo": {"step_size": -1.0}}"#, "inline").unwrap();
    let spec = RunSpec {
        algorithm: Algorithm::Trpo,
        env: EnvName::PointMass,
        seed: 0,
        total_env_steps: 100,
        eval_every: 1,
        eval_episodes: 1,
        config,
        cassie: Default::default(),
        threads: 2,
        checkpoint_every: 0,
    };
    let err = run(&spec, None, |_| {}, |_| Ok(()))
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
        config: RunConfig::default(),
        cassie: Default::default(),
        threads: 2,
        checkpoint_every: 0,
    };
    let (curve, agent) = run(&spec, None, |_| {}, |_| Ok(())).unwrap();
    assert_eq!(curve.len(), 3);
    assert!(curve[..2].iter().all(|p| p.eval_return.is_nan()));
    assert!(curve[2].eval_return.is_finite());
    assert_eq!(agent.total_env_steps(), 3000);
}

/// Smoke test of TRPO on `cassie-stand` through the runner, in both action spaces and on
/// Menagerie's free-floating model (`--model`, read from `CASSIE_REFERENCE_DIR`, by default
/// `../shared/reference/agility_cassie`; skipped when absent): small batches, two
/// iterations, finite statistics and the KL bound kept. The learning runs are in
/// `docs/cassie.md`.
#[cfg(feature = "mujoco")]
#[test]
fn trpo_runs_on_cassie_stand_in_both_action_spaces_and_on_a_loaded_model() {
    use cassie_rl::experiment::{ActionSpace, CassieOptions};
    let mut cases = vec![
        (ActionSpace::Torque, None),
        (ActionSpace::OperationalSpace, None),
    ];
    if let Some(menagerie) = common::reference_file("cassie.xml") {
        cases.push((ActionSpace::OperationalSpace, Some(menagerie)));
    }
    for (action_space, model) in cases {
        let config = RunConfig::from_json_str(
            r#"{"trpo": {"batch_size": 1000, "max_path_length": 200}}"#,
            "inline",
        )
        .unwrap();
        let spec = RunSpec {
            algorithm: Algorithm::Trpo,
            env: EnvName::CassieStand,
            seed: 0,
            total_env_steps: 2000,
            eval_every: 0,
            eval_episodes: 1,
            config: config.clone(),
            cassie: CassieOptions {
                action_space,
                model: model.clone(),
            },
            threads: 2,
            checkpoint_every: 0,
        };
        let (curve, _) = run(&spec, None, |_| {}, |_| Ok(())).unwrap();
        assert_eq!(curve.len(), 2, "{action_space:?} {model:?}");
        for p in &curve {
            assert!(p.stats.average_return.is_finite());
            assert!(p.stats.mean_kl <= 0.005, "KL {}", p.stats.mean_kl);
        }
        assert!(curve.last().unwrap().eval_return.is_finite());
    }
}

/// A run stopped after any iteration and resumed from the checkpoint the runner handed out
/// then gives the rows of the uninterrupted run, bit for bit (timings aside): TRPO with the
/// tuned torque preset (normalised observations, an MLP baseline with Adam) and REINFORCE in
/// operational space, each resumed on another number of threads.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_runs_resumed_from_a_checkpoint_match_uninterrupted_runs() {
    use cassie_rl::experiment::{ActionSpace, CassieOptions};
    let cases = [
        (
            Algorithm::Trpo,
            ActionSpace::Torque,
            "configs/cassie-torque-tuned.json",
        ),
        (
            Algorithm::Reinforce,
            ActionSpace::OperationalSpace,
            "configs/cassie-operational-space-study.json",
        ),
    ];
    for (algorithm, action_space, preset) in cases {
        let mut config = RunConfig::load(std::path::Path::new(preset)).unwrap();
        for section in ["trpo", "reinforce"] {
            config.set(&format!("{section}.batch_size"), "600").unwrap();
            config
                .set(&format!("{section}.max_path_length"), "150")
                .unwrap();
        }
        let spec = |threads| RunSpec {
            algorithm,
            env: EnvName::CassieStand,
            seed: 3,
            total_env_steps: 2400,
            eval_every: 2,
            eval_episodes: 1,
            config: config.clone(),
            cassie: CassieOptions {
                action_space,
                model: None,
            },
            threads,
            checkpoint_every: 1,
        };
        let rows = |curve: &[cassie_rl::experiment::CurvePoint]| -> Vec<_> {
            curve.iter().map(|p| p.stats.without_times()).collect()
        };
        let mut states = Vec::new();
        let (whole, _) = run(
            &spec(1),
            None,
            |_| {},
            |s| {
                states.push(serde_json::to_string(s).unwrap());
                Ok(())
            },
        )
        .unwrap();
        assert!(
            whole.len() >= 4,
            "{algorithm:?}: {} iterations",
            whole.len()
        );
        assert_eq!(states.len(), whole.len());
        for stop_after in [1, whole.len() - 2] {
            let state = serde_json::from_str(&states[stop_after - 1]).unwrap();
            let (rest, agent) = run(&spec(2), Some(&state), |_| {}, |_| Ok(())).unwrap();
            assert_eq!(
                rows(&rest),
                rows(&whole[stop_after..]),
                "{algorithm:?} resumed after {stop_after}"
            );
            assert_eq!(
                agent.total_env_steps(),
                whole.last().unwrap().stats.total_env_steps
            );
            // The evaluations (every 2nd iteration) fall on the same iterations.
            for (a, b) in rest.iter().zip(&whole[stop_after..]) {
                assert_eq!(a.eval_return.to_bits(), b.eval_return.to_bits());
            }
        }
    }
}

/// Where the reference models are found (`CASSIE_REFERENCE_DIR`), shared with the envs' tests.
#[cfg(feature = "mujoco")]
#[path = "../crates/envs/tests/common/mod.rs"]
mod common;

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
    let err = cassie_rl::evaluation::Evaluator::new(
        EnvName::Pendulum,
        &Default::default(),
        &Default::default(),
    )
    .unwrap()
    .evaluate(&policy, 1, 0)
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("18 observations to 7 actions") && err.contains("3 and 1"),
        "{err}"
    );
}

/// The robustness sweep and the filmstrip on real MuJoCo, tiny: a fresh operational-space
/// policy (whose small mean command the controller absorbs) and the scripted controller.
#[cfg(all(feature = "mujoco", feature = "cli"))]
#[test]
fn robustness_sweep_and_filmstrip_on_cassie() {
    use cassie_rl::evaluation::Perturbation;
    use cassie_rl::experiment::{ActionSpace, CassieOptions};
    let cassie = CassieOptions {
        action_space: ActionSpace::OperationalSpace,
        model: None,
    };
    let policy = cassie_rl::core::GaussianMlpPolicy::new(
        18,
        7,
        &cassie_rl::core::GaussianMlpConfig::default(),
        0,
        &cassie_rl::core::tensor::cpu_device(),
    )
    .unwrap();
    let sweep = cassie_rl::robustness::Sweep {
        episodes: 1,
        seed: 0,
        noise_scales: vec![1.0, 100.0],
        push_step: 20,
        max_impulse: 400.0,
        impulse_step: 200.0,
    };
    let report =
        cassie_rl::robustness::measure(EnvName::CassieStand, &cassie, &policy, &sweep).unwrap();
    assert_eq!(report.reset_noise.len(), 2);
    // A 200 N s shove (6 m/s for a 33 kg robot) topples it: the sweep stops there, per direction.
    assert_eq!(report.pushes.len(), 2, "{report}");
    assert!(
        report.pushes.iter().all(|p| p.full_length_fraction == 0.0),
        "{report}"
    );
    assert_eq!(report.largest_forward_impulse, 0.0);
    assert!(cassie_rl::robustness::measure(EnvName::Pendulum, &cassie, &policy, &sweep).is_err());

    let film = cassie_rl::render::cassie_episode(
        &cassie,
        &cassie_rl::render::Driver::Scripted,
        &Perturbation::default(),
        0,
        250,
    )
    .unwrap();
    assert_eq!(
        film.frames.iter().map(|f| f.step).collect::<Vec<_>>(),
        vec![0, 250, 500, 750, 1000]
    );
    assert!(
        film.frames
            .iter()
            .all(|f| f.height > 0.9 && f.segments.len() > 10 && !f.fallen)
    );
    assert_eq!(film.every(500).frames.len(), 3);
    let svg = std::env::temp_dir().join(format!("cassie-rl-film-{}.svg", std::process::id()));
    cassie_rl::render::draw_filmstrip(&film, "scripted", &svg).unwrap();
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
    assert!(std::fs::metadata(svg.with_extension("png")).unwrap().len() > 1000);
    let animation = svg.with_extension("anim.svg");
    cassie_rl::render::write_animation(&film, "scripted", &animation).unwrap();
    let text = std::fs::read_to_string(&animation).unwrap();
    assert_eq!(
        text.matches("<animate ").count(),
        5,
        "one animated group per frame"
    );
    for file in [svg.clone(), svg.with_extension("png"), animation] {
        std::fs::remove_file(file).unwrap();
    }
}
