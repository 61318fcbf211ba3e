//! An env that exists only in this test, registered in a catalog: train into a run
//! directory, stop, resume, compare and read the curves back, through the same code the
//! `cassie-rl` CLI runs. Nothing in the runner knows this env.

use rl_core::env::check_action;
use rl_core::{BoxSpace, Env, Result, Step};
use rl_runner::catalog::{CatalogEnv, EnvDefaults, Factory, Metric, Success};
use rl_runner::compare::{CompareSpec, compare};
use rl_runner::config::RunConfig;
use rl_runner::evaluation::EvalSummary;
use rl_runner::run_dir::{RunDirectory, prepare_resume};
use rl_runner::training::DirectoryRun;
use rl_runner::{Algorithm, CurvePoint, EnvCatalog, Overrides, RunObserver, RunSettings, RunSpec};
use serde::{Deserialize, Serialize};

/// A cart on a rail to be brought to the origin: state (position, velocity), a force in
/// [-1, 1], `horizon` steps of 0.1 s.
struct Cart {
    state: [f64; 2],
    steps: usize,
    horizon: usize,
    rng: u64,
    observation_space: BoxSpace,
    action_space: BoxSpace,
}

impl Cart {
    fn new(horizon: usize) -> Self {
        Self {
            state: [0.0; 2],
            steps: 0,
            horizon,
            rng: 1,
            observation_space: BoxSpace::unbounded(2),
            action_space: BoxSpace::new(vec![-1.0], vec![1.0]),
        }
    }

    fn observation(&self) -> Vec<f32> {
        self.state.iter().map(|&x| x as f32).collect()
    }
}

impl Env for Cart {
    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn max_episode_steps(&self) -> usize {
        self.horizon
    }

    fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        if let Some(seed) = seed {
            self.rng = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        }
        self.rng = self
            .rng
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let u = (self.rng >> 11) as f64 / (1u64 << 53) as f64;
        self.state = [2.0 * u - 1.0, 0.0];
        self.steps = 0;
        self.observation()
    }

    fn step(&mut self, action: &[f32]) -> Result<Step> {
        check_action(&self.action_space, action)?;
        let force = f64::from(action[0]).clamp(-1.0, 1.0);
        let [x, v] = self.state;
        self.state = [x + 0.1 * v, v + 0.1 * force];
        self.steps += 1;
        Ok(Step {
            observation: self.observation(),
            reward: -(x * x) - 0.01 * force * force,
            terminated: false,
            truncated: self.steps >= self.horizon,
        })
    }
}

/// The cart's options.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CartOptions {
    /// Episode length (0: 40).
    #[serde(default)]
    horizon: usize,
}

impl CartOptions {
    fn horizon(&self) -> usize {
        if self.horizon == 0 { 40 } else { self.horizon }
    }
}

struct CartEnv;

fn close(summary: &EvalSummary) -> bool {
    summary.mean_metric("Distance").is_some_and(|d| d < 0.1)
}

impl CatalogEnv for CartEnv {
    type Options = CartOptions;
    type Env = Cart;

    fn name(&self) -> &'static str {
        "cart"
    }

    fn about(&self) -> &'static str {
        "a cart to bring to the origin (this test's own)"
    }

    fn defaults(&self, options: &CartOptions) -> EnvDefaults {
        EnvDefaults::for_env(rl_core::PolicyGradientConfig {
            batch_size: 200,
            max_path_length: options.horizon(),
            ..rl_envs::PointMass::preset()
        })
    }

    fn factory(&self, options: &CartOptions) -> Result<Factory<Cart>> {
        let horizon = options.horizon();
        Ok(Factory::new(move || Cart::new(horizon)))
    }

    fn metrics(&self) -> &'static [Metric] {
        const METRICS: &[Metric] = &[Metric::mean("Distance", "distance (m)")];
        METRICS
    }

    fn measure(&self, env: &Cart, values: &mut [f64]) {
        values[0] = env.state[0].abs();
    }

    fn success(&self) -> Option<Success> {
        Some(Success {
            label: "arrives",
            criterion: "mean distance below 0.1 m",
            test: close,
        })
    }
}

fn catalog() -> EnvCatalog {
    let mut catalog = EnvCatalog::builtin();
    catalog.register(CartEnv).unwrap();
    assert!(catalog.register(CartEnv).is_err(), "one name, one env");
    catalog
}

fn settings(catalog: &EnvCatalog) -> RunSettings {
    let config =
        RunConfig::from_json_str(r#"{"env": {"name": "cart", "horizon": 25}}"#, "inline").unwrap();
    let overrides = Overrides {
        steps: Some(1000),
        threads: Some(2),
        eval_every: Some(2),
        eval_episodes: Some(3),
        ..Overrides::default()
    };
    RunSettings::resolve(catalog, &config, &overrides).unwrap()
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rl-runner-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Stops the run after `after` iterations.
struct StopAfter(usize);

impl RunObserver for StopAfter {
    fn on_point(&mut self, _: &CurvePoint) {
        self.0 = self.0.saturating_sub(1);
    }

    fn should_stop(&mut self) -> bool {
        self.0 <= 1
    }
}

fn rows(path: &std::path::Path) -> Vec<String> {
    // The CSV without its timing columns (WallTime, Time*, ItrTime).
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| {
            !header[i].starts_with("Time") && !["WallTime", "ItrTime"].contains(&header[i])
        })
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i]).collect::<Vec<_>>().join(",")
        })
        .collect()
}

#[test]
fn a_registered_env_trains_resumes_and_compares_like_a_built_in_one() {
    let catalog = catalog();
    let settings = settings(&catalog);
    assert_eq!(settings.env.options["horizon"], 25);
    let spec = RunSpec {
        algorithm: Algorithm::Trpo,
        seed: 5,
        settings: settings.clone(),
        checkpoint_every: 1,
    };
    // The whole run.
    let whole = temp_dir("cart-whole");
    let dir = RunDirectory::create(&whole, false).unwrap();
    let run = DirectoryRun::fresh(&catalog, dir, spec.clone(), vec!["test".into()]).unwrap();
    let finished = run.execute(&catalog, &mut |_: &CurvePoint| {}).unwrap();
    assert_eq!(finished.curve.len(), 5);
    let header = std::fs::read_to_string(whole.join("progress.csv")).unwrap();
    assert!(
        header.lines().next().unwrap().ends_with("EvalDistance"),
        "{header}"
    );
    let last = finished.curve.last().unwrap().eval.as_ref().unwrap();
    assert_eq!(last.metrics[0].0, "Distance");
    assert!(last.success.is_some());

    // Stopped after 2 iterations, then resumed to the end: the same rows.
    let stopped = temp_dir("cart-stopped");
    let dir = RunDirectory::create(&stopped, false).unwrap();
    let run = DirectoryRun::fresh(&catalog, dir, spec, vec!["test".into()]).unwrap();
    let partial = run.execute(&catalog, &mut StopAfter(2)).unwrap();
    assert!(partial.stopped);
    assert_eq!(partial.curve.len(), 2);
    let resumption = prepare_resume(&catalog, &stopped, None, Some(1), 1).unwrap();
    let resumed = DirectoryRun::resumed(resumption, vec!["test".into()])
        .execute(&catalog, &mut |_: &CurvePoint| {})
        .unwrap();
    assert_eq!(resumed.curve.len(), 5);
    let (a, b) = (
        rows(&whole.join("progress.csv")),
        rows(&stopped.join("progress.csv")),
    );
    // Iteration 2 of the stopped run was evaluated when it stopped; the rest is identical.
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        if i != 1 {
            assert_eq!(x, y, "row {i}");
        }
    }
    let read = rl_runner::progress::read_csv(&stopped.join("progress.csv"), "").unwrap();
    assert_eq!(read.len(), 5);
    assert_eq!(
        read[4].eval,
        resumed.curve[4].eval.clone().map(|mut e| {
            e.seconds = read[4].eval.as_ref().unwrap().seconds;
            e
        })
    );

    // A comparison on it, with its metric in the summary.
    let comparison = compare(
        &catalog,
        &CompareSpec {
            algorithms: vec![Algorithm::Trpo, Algorithm::Ppo],
            seeds: vec![0, 1],
            settings,
        },
        Default::default(),
        &mut (),
    )
    .unwrap();
    assert_eq!(comparison.curves.len(), 20);
    let table =
        rl_runner::summary::markdown(&comparison.summary, CartEnv.metrics(), Some("arrives"));
    assert!(
        table.contains("distance (m)") && table.contains("seeds: arrives"),
        "{table}"
    );
    assert!(
        table.contains("| trpo | 0,1 |") && table.contains("| ppo | 0,1 |"),
        "{table}"
    );
    for dir in [whole, stopped] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn a_resume_with_another_envs_checkpoint_is_refused_before_anything_is_written() {
    let catalog = catalog();
    let cart = temp_dir("cart-a");
    let pendulum = temp_dir("cart-b");
    for (dir, json) in [
        (
            &cart,
            r#"{"env": {"name": "cart"}, "trpo": {"batch_size": 200}}"#,
        ),
        (
            &pendulum,
            r#"{"env": {"name": "pendulum"}, "trpo": {"batch_size": 200}}"#,
        ),
    ] {
        let config = RunConfig::from_json_str(json, "inline").unwrap();
        let overrides = Overrides {
            steps: Some(1000),
            threads: Some(1),
            ..Overrides::default()
        };
        let spec = RunSpec {
            algorithm: Algorithm::Trpo,
            seed: 0,
            settings: RunSettings::resolve(&catalog, &config, &overrides).unwrap(),
            checkpoint_every: 1,
        };
        let run = DirectoryRun::fresh(
            &catalog,
            RunDirectory::create(dir, false).unwrap(),
            spec,
            vec![],
        )
        .unwrap();
        run.execute(&catalog, &mut StopAfter(3)).unwrap();
    }
    std::fs::copy(
        pendulum.join("checkpoint.json"),
        cart.join("checkpoint.json"),
    )
    .unwrap();
    let before: Vec<Vec<u8>> = ["config.json", "progress.csv", "command.txt"]
        .iter()
        .map(|f| std::fs::read(cart.join(f)).unwrap())
        .collect();
    let err = prepare_resume(&catalog, &cart, Some(2000), None, 1)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("pendulum") && err.contains("cart") && err.contains("not the same run"),
        "{err}"
    );
    let after: Vec<Vec<u8>> = ["config.json", "progress.csv", "command.txt"]
        .iter()
        .map(|f| std::fs::read(cart.join(f)).unwrap())
        .collect();
    assert_eq!(before, after);
    for dir in [cart, pendulum] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}
