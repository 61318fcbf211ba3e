//! Workspace-level tests of the runner behind the CLI: config files and a short run.

//! (Moved here from the workspace root with the runner; the CLI's own tests stay there.)

use rl_runner::config::RunConfig;
use rl_runner::{
    Algorithm, CurvePoint, EnvCatalog, Overrides, RunObserver, RunOutcome, RunSettings, RunSpec,
    run,
};

fn temp(name: &str, content: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("cassie-rl-runner-{}-{name}", std::process::id()));
    std::fs::write(&path, content).unwrap();
    path
}

#[test]
fn invalid_config_files_are_clear_errors_naming_the_file_and_the_field() {
    let catalog = EnvCatalog::builtin();
    let defaults = catalog
        .get("pendulum")
        .unwrap()
        .defaults(&Default::default())
        .unwrap();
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
        .trpo(rl_algos::TrpoConfig {
            step_size: 0.05,
            ..rl_algos::TrpoConfig::for_env(rl_envs::PointMass::preset())
        })
        .unwrap();
    assert_eq!(config.env().name.as_deref(), Some("point-mass"));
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
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let config = RunConfig::load(&path).unwrap();
        assert!(config.env().name.is_some(), "every preset names its env");
        let s =
            RunSettings::resolve(&EnvCatalog::builtin(), &config, &Overrides::default()).unwrap();
        for algorithm in Algorithm::ALL {
            match s.check(&EnvCatalog::builtin(), algorithm) {
                Ok(()) => {}
                // Without MuJoCo the MuJoCo envs cannot be built to learn their sizes; their
                // algorithm settings are still checked above by resolving them.
                Err(e) if !cfg!(feature = "mujoco") && e.to_string().contains("needs MuJoCo") => {}
                Err(e) => panic!("{}: {algorithm}: {e}", path.display()),
            }
        }
        assert!(config.steps().unwrap().is_some(), "{}", path.display());
        seen += 1;
    }
    assert!(seen >= 5, "configs/ has {seen} presets");
}

/// Settings of `json` (a config) on `steps` steps, one thread.
fn settings(json: &str, steps: usize) -> RunSettings {
    let config = RunConfig::from_json_str(json, "inline").unwrap();
    let overrides = Overrides {
        steps: Some(steps),
        threads: Some(2),
        ..Overrides::default()
    };
    RunSettings::resolve(&EnvCatalog::builtin(), &config, &overrides).unwrap()
}

/// A run from the start on the built-in catalog, nothing observed.
fn run_unobserved(spec: &RunSpec) -> rl_core::Result<RunOutcome> {
    run(&EnvCatalog::builtin(), spec, None, &mut |_: &CurvePoint| {})
}

fn spec(algorithm: Algorithm, seed: u64, settings: RunSettings) -> RunSpec {
    RunSpec {
        algorithm,
        seed,
        settings,
        checkpoint_every: 0,
    }
}

#[test]
fn an_out_of_range_setting_is_rejected_before_training() {
    let s = settings(
        r#"{"env": {"name": "point-mass"}, "trpo": {"step_size": -1.0}}"#,
        100,
    );
    let err = run_unobserved(&spec(Algorithm::Trpo, 0, s))
        .err()
        .expect("negative KL radius must be rejected")
        .to_string();
    assert!(err.contains("step_size"), "{err}");
}

#[test]
fn a_batch_larger_than_the_budget_or_the_memory_is_refused_before_the_first_step() {
    let catalog = EnvCatalog::builtin();
    let big = settings(r#"{"trpo": {"batch_size": 1000000000000}}"#, 2000);
    let err = big
        .check(&catalog, Algorithm::Trpo)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("trpo.batch_size") && err.contains("budget of 2000"),
        "{err}"
    );
    let huge = settings(
        r#"{"trpo": {"batch_size": 1000000000000}}"#,
        2_000_000_000_000,
    );
    let err = huge
        .check(&catalog, Algorithm::Trpo)
        .unwrap_err()
        .to_string();
    assert!(err.contains("GiB"), "{err}");
}

#[test]
fn a_short_run_reports_every_iteration_and_evaluates_on_its_schedule() {
    let mut s = settings(r#"{"env": {"name": "point-mass"}}"#, 3000);
    s.eval_every = 100;
    s.eval_episodes = 3;
    let outcome = run_unobserved(&spec(Algorithm::Reinforce, 4, s)).unwrap();
    let curve = outcome.curve;
    assert_eq!(curve.len(), 3);
    assert!(curve[..2].iter().all(|p| p.eval.is_none()));
    let last = curve[2].eval.as_ref().unwrap();
    assert_eq!(last.episodes, 3);
    assert!(last.mean_return.is_finite() && last.metrics.is_empty() && last.success.is_none());
    assert_eq!(outcome.agent.total_env_steps(), 3000);
}

/// An observer that stops the run ends it after that iteration, evaluated as the last one.
#[test]
fn the_observer_stops_a_run_through_its_callback() {
    struct StopAfter(usize, usize);
    impl RunObserver for StopAfter {
        fn on_point(&mut self, _: &CurvePoint) {
            self.1 += 1;
        }
        fn should_stop(&mut self) -> bool {
            self.1 + 1 >= self.0
        }
    }
    let s = settings(r#"{"trpo": {"batch_size": 200}}"#, 2000);
    let outcome = run(
        &EnvCatalog::builtin(),
        &spec(Algorithm::Trpo, 0, s),
        None,
        &mut StopAfter(3, 0),
    )
    .unwrap();
    assert!(outcome.stopped);
    assert_eq!(outcome.curve.len(), 3);
    assert!(outcome.curve[2].eval.is_some());
}

/// Smoke test of TRPO on `cassie-stand` through the runner, in both action spaces and on
/// Menagerie's free-floating model (`env.model`, read from `CASSIE_REFERENCE_DIR`, by default
/// `../shared/reference/agility_cassie`; skipped when absent): small batches, two
/// iterations, finite statistics and the KL bound kept. The learning runs are in
/// `docs/cassie.md`.
#[cfg(feature = "mujoco")]
#[test]
fn trpo_runs_on_cassie_stand_in_both_action_spaces_and_on_a_loaded_model() {
    let mut cases = vec![
        r#""action_space": "torque""#.to_string(),
        r#""action_space": "operational-space""#.to_string(),
    ];
    if let Some(menagerie) = common::reference_file("cassie.xml") {
        cases.push(format!(
            r#""action_space": "operational-space", "model": {}"#,
            serde_json::to_string(&menagerie).unwrap()
        ));
    }
    for options in cases {
        let mut s = settings(
            &format!(
                r#"{{"env": {{"name": "cassie-stand", {options}}}, "trpo": {{"batch_size": 1000, "max_path_length": 200}}}}"#
            ),
            2000,
        );
        s.eval_every = 100;
        s.eval_episodes = 1;
        let curve = run_unobserved(&spec(Algorithm::Trpo, 0, s)).unwrap().curve;
        assert_eq!(curve.len(), 2, "{options}");
        for p in &curve {
            assert!(p.stats.average_return.is_finite());
            assert!(p.stats.mean_kl <= 0.005, "KL {}", p.stats.mean_kl);
        }
        let eval = curve.last().unwrap().eval.as_ref().unwrap();
        assert!(eval.mean_return.is_finite());
        assert_eq!(eval.metrics[0].0, "HeightError");
        assert!(eval.success.is_some());
    }
}

/// Smoke test of `cassie-walk` through the runner: TRPO and PPO with small batches, the
/// evaluation at a fixed command with its gait metrics (distance and touchdowns taken at an
/// episode's end, never more touchdowns than steps / `MIN_AIR_STEPS`), the same statistics
/// on 1 and 2 threads. The learning runs are in docs/results.md.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_walk_trains_and_evaluates_its_gait_metrics_the_same_on_any_thread_count() {
    let run_with = |algorithm, threads| {
        let mut s = settings(
            r#"{"env": {"name": "cassie-walk", "command": 0.5},
                "trpo": {"batch_size": 1000, "max_path_length": 300},
                "ppo": {"batch_size": 1000, "max_path_length": 300, "epochs": 2}}"#,
            2000,
        );
        s.eval_every = 100;
        s.eval_episodes = 2;
        s.threads = threads;
        run_unobserved(&spec(algorithm, 0, s)).unwrap().curve
    };
    for algorithm in [Algorithm::Trpo, Algorithm::Ppo] {
        let curve = run_with(algorithm, 1);
        assert_eq!(curve.len(), 2);
        let eval = curve.last().unwrap().eval.as_ref().unwrap();
        let metric = |name: &str| eval.metrics.iter().find(|(n, _)| n == name).unwrap().1;
        assert!((metric("ForwardSpeed") - metric("SpeedError") - 0.5).abs() < 1e-9);
        for side in ["LeftTouchdowns", "RightTouchdowns"] {
            let count = metric(side);
            // Whole counts, averaged over the two episodes.
            assert!(
                count >= 0.0 && (count * 2.0).fract() == 0.0,
                "{side} {count}"
            );
            assert!(count <= 300.0 / rl_envs::cassie::walk::MIN_AIR_STEPS as f64);
        }
        assert!(metric("Distance").is_finite());
        assert_eq!(
            eval.success,
            Some(false),
            "an untrained policy does not walk"
        );
        let strip = |c: Vec<rl_runner::CurvePoint>| -> Vec<_> {
            c.iter().map(|p| p.stats.without_times()).collect()
        };
        assert_eq!(strip(curve), strip(run_with(algorithm, 2)), "{algorithm:?}");
    }
}

/// A small operational-space `cassie-stand` TRPO config with `pushes` (e.g. `, "pushes":
/// {...}`, or empty) appended to its env section.
#[cfg(feature = "mujoco")]
fn pushed_stand_json(pushes: &str) -> String {
    format!(
        r#"{{"env": {{"name": "cassie-stand", "action_space": "operational-space"{pushes}}},
             "trpo": {{"batch_size": 1000, "max_path_length": 300}}}}"#
    )
}

/// The iteration statistics (wall times cleared) of a TRPO run of `steps` env steps on
/// `threads` threads of the config `json`, evaluating once at most.
#[cfg(feature = "mujoco")]
fn pushed_stand_rows(json: &str, steps: usize, threads: usize) -> Vec<rl_algos::IterationStats> {
    let mut s = settings(json, steps);
    s.threads = threads;
    s.eval_every = 100;
    s.eval_episodes = 1;
    let curve = run_unobserved(&spec(Algorithm::Trpo, 0, s)).unwrap().curve;
    curve.iter().map(|p| p.stats.without_times()).collect()
}

/// The push-trained stand (`env.pushes`): training episodes are pushed (the returns differ
/// from the unpushed task's), the run is the same on 1 and 2 threads, and bad ranges are
/// errors naming the field.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_trains_under_random_pushes_the_same_on_any_thread_count() {
    let pushed = pushed_stand_json(
        r#", "pushes": {"first_step": 5, "last_step": 50, "min_impulse": 20, "max_impulse": 30}"#,
    );
    let rows = |json: &str, threads: usize| pushed_stand_rows(json, 2000, threads);
    let calm = rows(&pushed_stand_json(""), 2);
    let shoved = rows(&pushed, 2);
    assert_ne!(
        calm, shoved,
        "20-30 N s pushes change the training episodes"
    );
    assert_eq!(shoved, rows(&pushed, 1), "1 and 2 threads");
    // Evaluations are of the task as trained: the same policy, pushed and not.
    let evaluate = |json: &str| {
        let config = RunConfig::from_json_str(json, "inline").unwrap();
        let catalog = EnvCatalog::builtin();
        let entry = catalog.get("cassie-stand").unwrap();
        let options = &config.env().options;
        entry
            .evaluator(options, &Default::default())
            .unwrap()
            .evaluate(&fresh_policy(18, 7), 2, 0)
            .unwrap()
            .mean_return()
    };
    assert_ne!(evaluate(&pushed_stand_json("")), evaluate(&pushed));
    let s = settings(
        &pushed_stand_json(
            r#", "pushes": {"first_step": 9, "last_step": 5, "min_impulse": 1, "max_impulse": 2}"#,
        ),
        2000,
    );
    let err = run_unobserved(&spec(Algorithm::Trpo, 0, s))
        .err()
        .expect("first_step after last_step")
        .to_string();
    assert!(err.contains("first_step"), "{err}");
}

/// Pushes that grow over training (`env.pushes.ramp`): until the ramp starts, training is
/// the unpushed task's bit for bit; once it has started the batches differ; any thread count
/// gives the same run; a ramp that does not end after it starts is an error naming it.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_pushes_grow_with_their_ramp_the_same_on_any_thread_count() {
    let ramped = |ramp: &str| {
        pushed_stand_json(&format!(
            r#", "pushes": {{"first_step": 5, "last_step": 50, "min_impulse": 20,
                 "max_impulse": 30, "ramp": {ramp}}}"#
        ))
    };
    let rows = |json: &str, threads: usize| pushed_stand_rows(json, 3000, threads);
    let calm = rows(&pushed_stand_json(""), 2);
    let growing = ramped(r#"{"start_step": 1900, "end_step": 2500}"#);
    let pushed = rows(&growing, 2);
    assert_eq!(calm.len(), 3);
    assert_eq!(pushed[..2], calm[..2], "no pushes before 1900 env steps");
    assert_ne!(pushed[2], calm[2], "pushes from the third batch on");
    assert_eq!(pushed, rows(&growing, 1), "1 and 2 threads");
    let s = settings(&ramped(r#"{"start_step": 5, "end_step": 5}"#), 2000);
    let err = run_unobserved(&spec(Algorithm::Trpo, 0, s))
        .err()
        .expect("a ramp of no length")
        .to_string();
    assert!(err.contains("pushes.ramp.end_step"), "{err}");
}

/// `env.height_weight`, `env.effort_weight`, `env.foot_weight` and `env.support_weight` reach
/// the env, the task as trained and a perturbed one alike: the same policy's evaluation loses
/// more return under a heavier weight (the support term: another return), and a negative
/// weight is an error naming it.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_stand_reward_weight_options_change_the_reward() {
    let evaluate_with = |weight: &str, perturbation: &rl_runner::evaluation::Perturbation| {
        let json =
            format!(r#"{{"env": {{"name": "cassie-stand", "action_space": "torque"{weight}}}}}"#);
        let config = RunConfig::from_json_str(&json, "inline").unwrap();
        let catalog = EnvCatalog::builtin();
        let entry = catalog.get("cassie-stand").unwrap();
        entry
            .evaluator(&config.env().options, perturbation)
            .map(|mut e| {
                e.evaluate(&fresh_policy(18, 6), 2, 0)
                    .unwrap()
                    .mean_return()
            })
    };
    let evaluate = |weight: &str| evaluate_with(weight, &Default::default());
    let (study, heavy) = (
        evaluate("").unwrap(),
        evaluate(r#", "height_weight": 50"#).unwrap(),
    );
    assert!(heavy < study, "weight 50: {heavy}, the study's 5: {study}");
    let err = evaluate(r#", "height_weight": -1"#)
        .expect_err("negative weight")
        .to_string();
    assert!(err.contains("height weight"), "{err}");
    let effortless = evaluate(r#", "effort_weight": 0"#).unwrap();
    assert!(
        effortless > study,
        "effort weight 0: {effortless}, the study's 0.01: {study}"
    );
    let err = evaluate(r#", "effort_weight": -0.01"#)
        .expect_err("negative weight")
        .to_string();
    assert!(err.contains("effort weight"), "{err}");
    let noisy = rl_runner::evaluation::Perturbation {
        reset_noise_scale: 10.0,
        push: None,
    };
    for perturbation in [Default::default(), noisy] {
        let (study, heavy) = (
            evaluate_with("", &perturbation).unwrap(),
            evaluate_with(r#", "foot_weight": 50"#, &perturbation).unwrap(),
        );
        assert!(
            heavy < study,
            "{perturbation:?}: foot weight 50: {heavy}, the study's 2: {study}"
        );
    }
    let err = evaluate(r#", "foot_weight": -2"#)
        .expect_err("negative weight")
        .to_string();
    assert!(err.contains("foot weight"), "{err}");
    // The support term's sign depends on the policy's falls; that it reaches the env does not.
    let supported = evaluate(r#", "support_weight": 2"#).unwrap();
    assert_ne!(
        supported, study,
        "support weight 2 left the return at {study}"
    );
    let err = evaluate(r#", "support_weight": -2"#)
        .expect_err("negative weight")
        .to_string();
    assert!(err.contains("support weight"), "{err}");
    let narrow = evaluate(r#", "support_weight": 2, "support_margin_cap": 0.01"#).unwrap();
    assert_ne!(
        narrow, supported,
        "the cap 0.01 left the return at {supported}"
    );
    let err = evaluate(r#", "support_weight": 2, "support_margin_cap": 0"#)
        .expect_err("a cap of zero")
        .to_string();
    assert!(err.contains("support margin cap"), "{err}");
}

/// A run stopped after any iteration and resumed from the checkpoint the runner handed out
/// then gives the rows of the uninterrupted run, bit for bit (timings aside): TRPO with the
/// tuned torque preset (normalised observations, an MLP baseline with Adam) and REINFORCE in
/// operational space, each resumed on another number of threads.
#[cfg(feature = "mujoco")]
#[test]
fn cassie_runs_resumed_from_a_checkpoint_match_uninterrupted_runs() {
    struct Checkpoints(Vec<String>);
    impl RunObserver for Checkpoints {
        fn on_checkpoint(&mut self, state: &rl_algos::TrainingState) -> rl_core::Result<()> {
            self.0.push(serde_json::to_string(state).unwrap());
            Ok(())
        }
    }
    let cases = [
        (Algorithm::Trpo, "cassie-torque-tuned.json"),
        (Algorithm::Reinforce, "cassie-operational-space-study.json"),
    ];
    let catalog = EnvCatalog::builtin();
    for (algorithm, preset) in cases {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs")
            .join(preset);
        let mut config = RunConfig::load(&path).unwrap();
        for section in ["trpo", "reinforce"] {
            config.set(&format!("{section}.batch_size"), "600").unwrap();
            config
                .set(&format!("{section}.max_path_length"), "150")
                .unwrap();
        }
        let spec = |threads| {
            let overrides = Overrides {
                steps: Some(2400),
                threads: Some(threads),
                eval_every: Some(2),
                eval_episodes: Some(1),
                ..Overrides::default()
            };
            RunSpec {
                algorithm,
                seed: 3,
                settings: RunSettings::resolve(&catalog, &config, &overrides).unwrap(),
                checkpoint_every: 1,
            }
        };
        let rows = |curve: &[CurvePoint]| -> Vec<_> {
            curve.iter().map(|p| p.stats.without_times()).collect()
        };
        let mut states = Checkpoints(Vec::new());
        let whole = run(&catalog, &spec(1), None, &mut states).unwrap().curve;
        assert!(whole.len() >= 4, "{algorithm}: {} iterations", whole.len());
        assert_eq!(states.0.len(), whole.len());
        for stop_after in [1, whole.len() - 2] {
            let state = serde_json::from_str(&states.0[stop_after - 1]).unwrap();
            let outcome = run(&catalog, &spec(2), Some(&state), &mut |_: &CurvePoint| {}).unwrap();
            let rest = outcome.curve;
            assert_eq!(
                rows(&rest),
                rows(&whole[stop_after..]),
                "{algorithm} resumed after {stop_after}"
            );
            assert_eq!(
                outcome.agent.total_env_steps(),
                whole.last().unwrap().stats.total_env_steps
            );
            // The evaluations (every 2nd iteration) fall on the same iterations.
            for (a, b) in rest.iter().zip(&whole[stop_after..]) {
                assert_eq!(a.eval_return().to_bits(), b.eval_return().to_bits());
            }
        }
    }
}

/// Where the reference models are found (`CASSIE_REFERENCE_DIR`), shared with the envs' tests.
#[cfg(feature = "mujoco")]
#[path = "../../envs/tests/common/mod.rs"]
mod common;

fn fresh_policy(observations: usize, actions: usize) -> rl_core::GaussianMlpPolicy {
    rl_core::GaussianMlpPolicy::new(
        observations,
        actions,
        &rl_core::GaussianMlpConfig::default(),
        0,
        &rl_core::tensor::cpu_device(),
    )
    .unwrap()
}

/// Evaluations spread over threads give the episodes of one thread, bit for bit and in seed
/// order, on every kind of env (MuJoCo's too, pushed by the task or by a robustness setting),
/// with the mean action and the sampled one; an evaluator keeps its envs for the next
/// evaluation, which is the same again; and zero threads is an error.
#[test]
fn evaluations_are_the_same_on_any_number_of_threads() {
    use rl_runner::evaluation::{EvalActions, Perturbation};
    let calm = Perturbation::default();
    let mut cases = vec![("pendulum", "{}", calm)];
    if cfg!(feature = "mujoco") {
        let pushed = Perturbation {
            reset_noise_scale: 10.0,
            push: Some((20, 5.0)),
        };
        cases.extend([
            (
                "cassie-stand",
                r#"{"action_space": "torque", "pushes": {"first_step": 5, "last_step": 60,
                    "min_impulse": 20, "max_impulse": 30}}"#,
                calm,
            ),
            (
                "cassie-stand",
                r#"{"action_space": "operational-space"}"#,
                pushed,
            ),
            ("cassie-walk", "{}", calm),
            ("hopper", "{}", pushed),
        ]);
    }
    let catalog = EnvCatalog::builtin();
    for (name, options, perturbation) in cases {
        let entry = catalog.get(name).unwrap();
        let options = entry
            .resolve_options(&serde_json::from_str(options).unwrap())
            .unwrap();
        let (observations, actions) = entry.dims(&options).unwrap();
        let policy = fresh_policy(observations, actions);
        let episodes = |threads: usize, actions: EvalActions| {
            let mut evaluator = entry
                .evaluator(&options, &perturbation)
                .unwrap()
                .with_threads(threads)
                .unwrap();
            let first = evaluator.evaluate_with(&policy, 5, 3, actions).unwrap();
            let again = evaluator.evaluate_with(&policy, 5, 3, actions).unwrap();
            assert_eq!(first.episodes, again.episodes, "{name}: the kept envs");
            first.episodes
        };
        for actions in [EvalActions::Mean, EvalActions::Sampled] {
            let one = episodes(1, actions);
            let lengths: Vec<usize> = one.iter().map(|e| e.length).collect();
            assert!(
                one.windows(2).any(|w| w[0] != w[1]),
                "{name}: the seeds give different episodes ({lengths:?})"
            );
            assert_eq!(
                one,
                episodes(3, actions),
                "{name}, {actions:?}: 1 and 3 threads"
            );
            assert_eq!(
                one,
                episodes(8, actions),
                "{name}, {actions:?}: more threads than episodes"
            );
        }
    }
    let err = catalog
        .get("pendulum")
        .unwrap()
        .evaluator(&serde_json::Map::new(), &calm)
        .unwrap()
        .with_threads(0)
        .err()
        .expect("zero threads")
        .to_string();
    assert!(err.contains("evaluation threads"), "{err}");
}

#[test]
fn evaluating_a_policy_on_an_env_of_other_sizes_is_a_clear_error() {
    let err = EnvCatalog::builtin()
        .get("pendulum")
        .unwrap()
        .evaluator(&Default::default(), &Default::default())
        .unwrap()
        .evaluate(&fresh_policy(18, 7), 1, 0)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("18 observations to 7 actions") && err.contains("3 and 1"),
        "{err}"
    );
}

#[test]
fn unknown_envs_and_options_are_errors_naming_them() {
    let catalog = EnvCatalog::builtin();
    let resolve = |json: &str| {
        let config = RunConfig::from_json_str(json, "inline.json").unwrap();
        RunSettings::resolve(&catalog, &config, &Overrides::default())
            .unwrap_err()
            .to_string()
    };
    let err = resolve(r#"{"env": {"name": "humanoid"}}"#);
    assert!(
        err.contains("humanoid") && err.contains("cassie-stand"),
        "{err}"
    );
    let err = resolve(r#"{"env": {"name": "pendulum", "action_space": "torque"}}"#);
    assert!(
        err.contains("inline.json") && err.contains("action_space"),
        "{err}"
    );
    let err = resolve(r#"{"env": {"name": "cassie-stand", "action_space": "joints"}}"#);
    assert!(
        err.contains("action_space") && err.contains("joints"),
        "{err}"
    );
    let err = resolve(r#"{"env": {"name": "cassie-stand", "model": "no/such/model.xml"}}"#);
    assert!(err.contains("no/such/model.xml"), "{err}");
}

/// The robustness sweep and the filmstrip frames on real MuJoCo, tiny: a fresh
/// operational-space policy (whose small mean command the controller absorbs) and the
/// scripted controller.
#[cfg(feature = "mujoco")]
#[test]
fn robustness_sweep_and_film_on_cassie() {
    use rl_runner::render::Driver;
    let catalog = EnvCatalog::builtin();
    let cassie = catalog.get("cassie-stand").unwrap();
    let options = cassie
        .resolve_options(&serde_json::from_str(r#"{"action_space": "operational-space"}"#).unwrap())
        .unwrap();
    let policy = fresh_policy(18, 7);
    let sweep = rl_runner::robustness::Sweep {
        episodes: 1,
        seed: 0,
        noise_scales: vec![1.0, 100.0],
        push_step: 20,
        max_impulse: 400.0,
        impulse_step: 200.0,
        threads: 1,
    };
    let report = rl_runner::robustness::measure(cassie, &options, &policy, &sweep).unwrap();
    assert_eq!(report.reset_noise.len(), 2);
    // A 200 N s shove (6 m/s for a 33 kg robot) topples it: the sweep stops there, per direction.
    assert_eq!(report.pushes.len(), 2, "{report}");
    assert!(
        report.pushes.iter().all(|p| p.full_length_fraction == 0.0),
        "{report}"
    );
    assert_eq!(report.largest_forward_impulse, 0.0);
    let pendulum = catalog.get("pendulum").unwrap();
    let err =
        rl_runner::robustness::measure(pendulum, &Default::default(), &fresh_policy(3, 1), &sweep)
            .unwrap_err()
            .to_string();
    assert!(err.contains("pendulum has no perturbations"), "{err}");

    let film = cassie
        .film(&options, Driver::Scripted, &Default::default(), 0, 250)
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
    let err = pendulum
        .film(
            &Default::default(),
            Driver::Scripted,
            &Default::default(),
            0,
            10,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("no scripted controller"), "{err}");
}

/// A relative model path is stored resolved, with its fingerprint, so that evaluate, render
/// and resume work from any folder and notice a changed file.
#[test]
fn a_relative_model_file_is_stored_absolute_with_its_fingerprint() {
    let catalog = EnvCatalog::builtin();
    let dir = std::env::temp_dir().join(format!("rl-runner-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("my-cassie.xml");
    std::fs::write(&model, "<mujoco/>").unwrap();
    let relative = pathdiff(&model);
    let section = serde_json::from_value(serde_json::json!({ "model": relative })).unwrap();
    let options = catalog
        .get("cassie-stand")
        .unwrap()
        .resolve_options(&section)
        .unwrap();
    let stored = std::path::PathBuf::from(options["model"].as_str().unwrap());
    assert!(
        stored.is_absolute() && stored == std::fs::canonicalize(&model).unwrap(),
        "{stored:?}"
    );
    let env = rl_runner::spec::EnvChoice {
        name: "cassie-stand".into(),
        options,
    };
    let trained_on = rl_runner::checkpoint::TrainedOn::of(&catalog, &env).unwrap();
    assert!(trained_on.files_fnv1a.is_some());
    assert!(!trained_on.files_changed(&catalog));
    std::fs::write(&model, "<mujoco model=\"changed\"/>").unwrap();
    assert!(trained_on.files_changed(&catalog));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `path` relative to the working directory (the test's crate folder).
fn pathdiff(path: &std::path::Path) -> String {
    let cwd = std::env::current_dir().unwrap();
    let up = cwd.components().count() - 1;
    let mut relative = "../".repeat(up);
    relative.push_str(path.strip_prefix("/").unwrap().to_str().unwrap());
    relative
}

#[test]
fn the_pendulum_file_spells_out_the_built_in_settings() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/pendulum.json");
    let file = RunConfig::load(&path).unwrap();
    let bare = RunConfig::from_json_str(r#"{"env": {"name": "pendulum"}}"#, "bare").unwrap();
    let catalog = EnvCatalog::builtin();
    let from_file = RunSettings::resolve(&catalog, &file, &Overrides::default()).unwrap();
    let built_in = RunSettings::resolve(&catalog, &bare, &Overrides::default()).unwrap();
    assert_eq!(from_file.trpo, built_in.trpo);
    assert_eq!(from_file.reinforce, built_in.reinforce);
    assert_eq!(from_file.ppo, built_in.ppo);
    assert_eq!(from_file.baseline, built_in.baseline);
    assert_eq!(from_file.algorithm_baselines, built_in.algorithm_baselines);
}

/// An algorithm's `baseline` section is its own critic over the shared one: the env's
/// preset (PPO's on the pendulum) and the file both reach it, the shared section reaches
/// every algorithm, config.json gives back the same settings, and a bad field is named.
#[test]
fn an_algorithm_section_may_hold_its_own_baseline() {
    use rl_runner::config::BaselineConfig;
    let catalog = EnvCatalog::builtin();
    let resolve = |text: &str| {
        let config = RunConfig::from_json_str(text, "inline")?;
        RunSettings::resolve(&catalog, &config, &Overrides::default())
    };
    let mlp = |b: &BaselineConfig| match b {
        BaselineConfig::Mlp(c) => c.clone(),
        other => panic!("not an MLP: {other:?}"),
    };

    // The pendulum's preset: PPO's critic normalises, TRPO's and REINFORCE's share the plain one.
    let preset = resolve(r#"{"env": {"name": "pendulum"}}"#).unwrap();
    assert!(mlp(preset.baseline_of(Algorithm::Ppo)).normalize_outputs);
    assert!(!mlp(preset.baseline_of(Algorithm::Trpo)).normalize_outputs);
    assert_eq!(preset.baseline_of(Algorithm::Reinforce), &preset.baseline);

    // The shared section reaches PPO's own critic too; PPO's section reaches PPO alone.
    let both = resolve(
        r#"{"env": {"name": "pendulum"}, "baseline": {"epochs": 3},
            "ppo": {"epochs": 2, "baseline": {"minibatch_size": 32}}}"#,
    )
    .unwrap();
    let ppo = mlp(both.baseline_of(Algorithm::Ppo));
    assert_eq!(
        (ppo.epochs, ppo.minibatch_size, ppo.normalize_outputs),
        (3, 32, true)
    );
    let trpo = mlp(both.baseline_of(Algorithm::Trpo));
    assert_eq!((trpo.epochs, trpo.minibatch_size), (3, 128));
    assert_eq!(both.ppo.epochs, 2);
    let linear =
        resolve(r#"{"env": {"name": "pendulum"}, "baseline": {"kind": "linear"}}"#).unwrap();
    assert_eq!(linear.baseline_of(Algorithm::Ppo), &BaselineConfig::Linear);

    // Where neither the preset nor the file gives one, config.json has no such key.
    let point_mass = resolve(r#"{"env": {"name": "point-mass"}}"#).unwrap();
    assert!(point_mass.algorithm_baselines.is_empty());
    assert!(!point_mass.to_json().contains("algorithm_baselines"));
    let own = resolve(r#"{"env": {"name": "point-mass"}, "trpo": {"baseline": {"kind": "zero"}}}"#)
        .unwrap();
    assert_eq!(own.baseline_of(Algorithm::Trpo), &BaselineConfig::Zero);
    let back: RunSettings = serde_json::from_str(&own.to_json()).unwrap();
    assert_eq!(back, own);

    let bad = resolve(r#"{"env": {"name": "pendulum"}, "ppo": {"baseline": {"epoch": 3}}}"#)
        .unwrap_err()
        .to_string();
    assert!(
        bad.contains("ppo.baseline") && bad.contains("epoch"),
        "{bad}"
    );
    let kind = resolve(r#"{"env": {"name": "pendulum"}, "ppo": {"baseline": {"kind": "gp"}}}"#)
        .unwrap_err()
        .to_string();
    assert!(kind.contains("ppo.baseline: unknown kind \"gp\""), "{kind}");
}

/// A comparison that finds a run of its second algorithm finished (copied in, or from an
/// earlier compare) gives the uninterrupted comparison's curves and summary, in the order of
/// its algorithms and seeds, not in the order its runs were made.
#[test]
fn a_comparison_keeps_the_order_of_its_algorithms_whatever_ran_first() {
    use rl_runner::compare::{CompareSpec, compare};
    let catalog = EnvCatalog::builtin();
    let mut config = RunConfig::default();
    config.set("trpo.batch_size", "200").unwrap();
    config.set("reinforce.batch_size", "200").unwrap();
    let overrides = Overrides {
        steps: Some(400),
        threads: Some(1),
        ..Overrides::default()
    };
    let settings = RunSettings::resolve(&catalog, &config, &overrides).unwrap();
    let spec = |algorithms: Vec<Algorithm>| CompareSpec {
        algorithms,
        seeds: vec![0, 1],
        settings: settings.clone(),
    };
    let whole = compare(
        &catalog,
        &spec(vec![Algorithm::Trpo, Algorithm::Reinforce]),
        Default::default(),
        &mut (),
    )
    .unwrap();
    // REINFORCE's seed 1 alone, kept: in the CSV it comes before TRPO's runs and its seed 0.
    let reinforce_first = compare(
        &catalog,
        &CompareSpec {
            seeds: vec![1],
            ..spec(vec![Algorithm::Reinforce])
        },
        Default::default(),
        &mut (),
    )
    .unwrap();
    let resumed = compare(
        &catalog,
        &spec(vec![Algorithm::Trpo, Algorithm::Reinforce]),
        reinforce_first.curves.into(),
        &mut (),
    )
    .unwrap();
    let order = |c: &rl_runner::compare::Comparison| -> Vec<(Algorithm, u64, usize, u64)> {
        c.curves
            .iter()
            .map(|p| {
                let s = &p.stats;
                (
                    p.algorithm,
                    p.seed,
                    s.total_env_steps,
                    s.average_return.to_bits(),
                )
            })
            .collect()
    };
    assert_eq!(order(&resumed), order(&whole));
    assert_eq!(resumed.summary[0].algorithm, Algorithm::Trpo);
    assert_eq!(
        resumed.summary[1].final_eval_return,
        whole.summary[1].final_eval_return
    );
}
