//! The Gymnasium locomotion tasks through the runner: every catalog feature on them (the
//! presets, resume bit for bit on another thread count, films, robustness sweeps where an
//! episode can fail).

#![cfg(feature = "mujoco")]

use rl_runner::catalog::EnvCatalog;
use rl_runner::config::RunConfig;
use rl_runner::render::Driver;
use rl_runner::{Algorithm, CurvePoint, Overrides, RunObserver, RunSettings, RunSpec, run};

const TASKS: [&str; 4] = ["hopper", "walker2d", "half-cheetah", "swimmer"];

/// The task's preset on small batches.
fn small_spec(task: &str, algorithm: Algorithm, threads: usize) -> RunSpec {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(format!("{task}.json"));
    let mut config = RunConfig::load(&path).unwrap();
    let section = algorithm.to_string();
    config.set(&format!("{section}.batch_size"), "300").unwrap();
    config
        .set(&format!("{section}.max_path_length"), "120")
        .unwrap();
    let overrides = Overrides {
        steps: Some(1200),
        threads: Some(threads),
        eval_every: Some(2),
        eval_episodes: Some(1),
        ..Overrides::default()
    };
    RunSpec {
        algorithm,
        seed: 5,
        settings: RunSettings::resolve(&EnvCatalog::builtin(), &config, &overrides).unwrap(),
        checkpoint_every: 1,
    }
}

#[test]
fn every_locomotion_task_trains_and_resumes_bit_for_bit_with_trpo_and_ppo() {
    struct Checkpoints(Vec<String>);
    impl RunObserver for Checkpoints {
        fn on_checkpoint(&mut self, state: &rl_algos::TrainingState) -> rl_core::Result<()> {
            self.0.push(serde_json::to_string(state).unwrap());
            Ok(())
        }
    }
    let catalog = EnvCatalog::builtin();
    let rows = |curve: &[CurvePoint]| -> Vec<_> {
        curve.iter().map(|p| p.stats.without_times()).collect()
    };
    for task in TASKS {
        for algorithm in [Algorithm::Trpo, Algorithm::Ppo] {
            let mut states = Checkpoints(Vec::new());
            let whole = run(&catalog, &small_spec(task, algorithm, 1), None, &mut states)
                .unwrap()
                .curve;
            assert!(
                whole.len() >= 4,
                "{task} {algorithm}: {} iterations",
                whole.len()
            );
            assert!(whole.iter().all(|p| p.stats.average_return.is_finite()));
            let evaluated = whole.iter().filter_map(|p| p.eval.as_ref()).count();
            assert!(
                evaluated >= 2,
                "{task} {algorithm}: {evaluated} evaluations"
            );
            let state = serde_json::from_str(&states.0[1]).unwrap();
            let rest = run(
                &catalog,
                &small_spec(task, algorithm, 2),
                Some(&state),
                &mut |_: &CurvePoint| {},
            )
            .unwrap()
            .curve;
            assert_eq!(rows(&rest), rows(&whole[2..]), "{task} {algorithm} resumed");
            for (a, b) in rest.iter().zip(&whole[2..]) {
                assert_eq!(a.eval_return().to_bits(), b.eval_return().to_bits());
            }
        }
    }
}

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

#[test]
fn films_draw_every_capsule_from_the_side_and_the_swimmer_from_above() {
    let catalog = EnvCatalog::builtin();
    let policy = fresh_policy(11, 3);
    let hopper = catalog.get("hopper").unwrap();
    let film = hopper
        .film(
            &Default::default(),
            Driver::Policy(&policy),
            &Default::default(),
            0,
            5,
        )
        .unwrap();
    let first = &film.frames[0];
    // Torso, thigh, leg, foot; the torso's top at about 1.45 m, the foot near the floor.
    assert_eq!(first.segments.len(), 4);
    assert!((first.segments[0][0][1] - 1.45).abs() < 0.02, "{first:?}");
    assert!(first.height > 1.2 && !first.fallen);
    assert!(film.style.floor);
    let swimmer = catalog.get("swimmer").unwrap();
    let film = swimmer
        .film(
            &Default::default(),
            Driver::Policy(&fresh_policy(8, 2)),
            &Default::default(),
            0,
            100,
        )
        .unwrap();
    assert_eq!(film.frames[0].segments.len(), 3);
    assert!(!film.style.floor && film.frames.len() >= 10);
    // From above: the three links lie along x at the start, within the reset noise.
    assert!(
        film.frames[0]
            .segments
            .iter()
            .all(|[a, b]| (a[1] - b[1]).abs() < 0.5)
    );
}

#[test]
fn robustness_sweeps_push_the_legged_tasks_and_refuse_the_others() {
    let catalog = EnvCatalog::builtin();
    let sweep = rl_runner::robustness::Sweep {
        episodes: 3,
        seed: 0,
        noise_scales: vec![1.0, 400.0],
        push_step: 10,
        max_impulse: 60.0,
        impulse_step: 30.0,
        threads: 2,
    };
    let walker = catalog.get("walker2d").unwrap();
    let report =
        rl_runner::robustness::measure(walker, &Default::default(), &fresh_policy(17, 6), &sweep)
            .unwrap();
    assert_eq!(report.reset_noise.len(), 2);
    // 400x Gymnasium's reset noise (+-2 on every position) starts most episodes outside the
    // healthy ranges: they end at once.
    let (calm, wild) = (&report.reset_noise[0], &report.reset_noise[1]);
    assert!(wild.mean_return < calm.mean_return - 5.0, "{report}");
    // A fresh policy falls anyway: the sweep stops at the first impulse, each way.
    assert_eq!(report.pushes.len(), 2, "{report}");
    let cheetah = catalog.get("half-cheetah").unwrap();
    let err =
        rl_runner::robustness::measure(cheetah, &Default::default(), &fresh_policy(17, 6), &sweep)
            .unwrap_err()
            .to_string();
    assert!(
        err.contains("half-cheetah never ends an episode early"),
        "{err}"
    );
}
