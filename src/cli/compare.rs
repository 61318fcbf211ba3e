//! `compare`: every algorithm on every seed with the same settings (the runner's
//! [`rl_runner::compare::compare`]), into a comparison directory: curves.csv (rewritten after
//! every finished run and at every checkpoint), the figures, the summary, each run's final
//! policy, and checkpoints/ with the running run's training state, from which `--resume`
//! goes on (as `train --resume` does).

use std::path::{Path, PathBuf};

use clap::Args;
use rl_algos::TrainingState;
use rl_runner::catalog::Metric;
use rl_runner::checkpoint::{RunCheckpoint, TrainedOn};
use rl_runner::compare::{CompareObserver, CompareSpec, Earlier, StoppedRun, finished_runs};
use rl_runner::config::RunConfig;
use rl_runner::run_dir::{RunDirectory, ensure_writable, write_file};
use rl_runner::training::save_policy;
use rl_runner::{Algorithm, CurvePoint, DynAgent, EnvCatalog, Overrides, RunSettings};

use super::args::{EnvArgs, command_line, default_dir, load_config};
use super::args::{positive, to_usize};
use super::output::say;

type CliResult = Result<(), Box<dyn std::error::Error>>;

/// Compare's evaluation cadence when neither the flag nor the config gives one: twice
/// `train`'s, for smoother curves.
const COMPARE_EVAL_EVERY: usize = 5;

/// A running run's training state is saved every this many iterations (`train`'s default
/// `--checkpoint-every`), and when it is stopped.
const COMPARE_CHECKPOINT_EVERY: usize = 10;

/// `compare`'s flags.
#[derive(Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// The algorithms, comma-separated or repeated.
    #[arg(long, value_enum, value_delimiter = ',', num_args = 1.., default_value = "trpo,reinforce")]
    pub algos: Vec<Algorithm>,
    /// The seeds, comma-separated or space-separated.
    #[arg(long, value_delimiter = ',', num_args = 1.., default_value = "0,1,2")]
    pub seeds: Vec<u64>,
    /// Env-step budget [default: the config's, else 100000].
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub steps: Option<u64>,
    /// Evaluate (mean action) every this many iterations [default: the config's, else 5].
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub eval_every: Option<u64>,
    /// Episodes per evaluation [default: the config's, else 10].
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub eval_episodes: Option<u64>,
    /// The CSV file to write (rewritten after every finished run); the figures and the
    /// summary go beside it [default: RUN_DIR/curves.csv].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Save each run's final policy as DIR/<algo>-seed<seed>.json [default with
    /// --run-dir: RUN_DIR/policies].
    #[arg(long)]
    pub save_dir: Option<PathBuf>,
    /// A directory for the whole comparison: config.json (the settings), command.txt,
    /// curves.csv with its figures (SVG and PNG) and summary, policies/ [default without
    /// --out: runs/compare-<env>-<unix time>].
    #[arg(long, conflicts_with = "out")]
    pub run_dir: Option<PathBuf>,
    /// Write into an existing, non-empty --run-dir (without --resume).
    #[arg(long, requires = "run_dir")]
    pub force: bool,
    /// A config file (see configs/): env, baseline and algorithm settings over the env's
    /// defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Sampler threads [default: the config's, else one per core]; any number gives the
    /// same run, bit for bit.
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// Set one config field, e.g. `--set trpo.step_size=0.01` (repeatable; over the
    /// config file's values).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Continue an interrupted compare with the same settings: keep the runs of the
    /// existing CSV that finished, go on with a stopped run from its last checkpoint, and
    /// run the others. Runs are deterministic, so the result is the one an uninterrupted
    /// compare writes (wall times aside). Other settings are refused.
    #[arg(long)]
    pub resume: bool,
}

/// Where a comparison writes.
struct Outputs {
    dir: Option<RunDirectory>,
    csv: PathBuf,
    /// The settings the CSV was written with: the run directory's config.json, or beside
    /// `--out` (`curves.config.json` for `curves.csv`).
    settings: PathBuf,
    policies: Option<PathBuf>,
    /// The running runs' checkpoints: RUN_DIR/checkpoints, or beside `--out`
    /// (`curves.checkpoints/` for `curves.csv`).
    checkpoints: PathBuf,
}

/// `compare`.
pub fn compare(args: CompareArgs, catalog: &EnvCatalog) -> CliResult {
    let config = load_config(args.config.as_deref(), false)?;
    compare_config(args, config, catalog)
}

/// `compare` on `config` (in place of the file of `--config`): what `suite` runs per task.
pub fn compare_config(args: CompareArgs, config: RunConfig, catalog: &EnvCatalog) -> CliResult {
    let settings = settings(&args, config, catalog)?;
    let outputs = outputs(&args, &settings)?;
    let trained_on = TrainedOn::of(catalog, &settings.env)?;
    let earlier = earlier_runs(&args, &settings, &outputs, &trained_on)?;
    write_file(&outputs.settings, settings.to_json().as_bytes())?;
    if let Some(dir) = &outputs.dir {
        dir.record_command(&command_line(), args.resume)?;
    }
    let entry = catalog.get(&settings.env.name)?;
    let spec = CompareSpec {
        algorithms: args.algos.clone(),
        seeds: args.seeds.clone(),
        settings,
    };
    let mut observer = Console {
        csv: &outputs.csv,
        policies: outputs.policies.as_deref(),
        metrics: entry.metrics(),
        success: entry.success().map_or("", |s| s.label),
        trained_on,
        checkpoints: &outputs.checkpoints,
        steps: spec.settings.steps,
    };
    let comparison = rl_runner::compare::compare(catalog, &spec, earlier, &mut observer)?;
    if comparison.stopped {
        say!(
            "interrupted: the finished runs and the last one so far are in {}",
            outputs.csv.display()
        );
    }
    let success = entry.success().map(|s| s.label);
    let table = rl_runner::summary::markdown(&comparison.summary, entry.metrics(), success);
    let s = &spec.settings;
    say!(
        "\nsummary over seeds {:?} ({} env steps; eval: {} mean-action episodes):\n{table}",
        spec.seeds,
        s.steps,
        s.eval_episodes
    );
    let summary_path = outputs.csv.with_extension("summary.md");
    write_file(&summary_path, table.as_bytes())?;
    say!("summary written to {}", summary_path.display());
    say!("curves written to {}", outputs.csv.display());
    figures(&comparison.curves, &spec, &outputs.csv)
}

/// The settings of the flags over the config.
fn settings(
    args: &CompareArgs,
    mut config: RunConfig,
    catalog: &EnvCatalog,
) -> rl_core::Result<RunSettings> {
    args.env.apply_with_sets(&mut config, &args.set)?;
    let eval_every = to_usize(args.eval_every)
        .or_else(|| config.eval_every().ok().flatten())
        .unwrap_or(COMPARE_EVAL_EVERY);
    let overrides = Overrides {
        env: None,
        steps: to_usize(args.steps),
        threads: to_usize(args.threads),
        eval_every: Some(eval_every),
        eval_episodes: to_usize(args.eval_episodes),
    };
    RunSettings::resolve(catalog, &config, &overrides)
}

/// The directory, CSV and policy folder of the flags, made and checked writable.
fn outputs(args: &CompareArgs, settings: &RunSettings) -> rl_core::Result<Outputs> {
    let dir = match (&args.out, &args.run_dir) {
        (None, None) => Some(default_dir(&format!("compare-{}", settings.env.name))),
        (_, dir) => dir.clone(),
    };
    let csv = match (&dir, &args.out) {
        (Some(dir), _) => dir.join("curves.csv"),
        (None, Some(out)) => out.clone(),
        (None, None) => unreachable!("a run directory when there is no --out"),
    };
    if csv.extension().is_none_or(|e| e != "csv") {
        return Err(rl_core::RlError::InvalidConfig(format!(
            "--out {}: give a .csv file (the plot goes beside it as .svg)",
            csv.display()
        )));
    }
    let dir = match dir {
        Some(d) if args.resume && d.is_dir() => Some(RunDirectory::existing(&d)),
        Some(d) => Some(RunDirectory::create(&d, args.force)?),
        None => None,
    };
    ensure_writable(&csv)?;
    let policies = args
        .save_dir
        .clone()
        .or_else(|| dir.as_ref().map(|d| d.file("policies")));
    if let Some(p) = &policies {
        ensure_writable(&p.join("policy.json"))?;
    }
    let (settings, checkpoints) = match &dir {
        Some(d) => (d.file("config.json"), d.file("checkpoints")),
        None => (
            csv.with_extension("config.json"),
            csv.with_extension("checkpoints"),
        ),
    };
    ensure_writable(&checkpoints.join("checkpoint.json"))?;
    Ok(Outputs {
        dir,
        csv,
        settings,
        policies,
        checkpoints,
    })
}

/// With `--resume`: the finished runs of the existing CSV and the stopped ones with their
/// checkpoints, once the settings are the same as the ones it was written with. Refuses
/// other settings rather than drop results.
fn earlier_runs(
    args: &CompareArgs,
    settings: &RunSettings,
    outputs: &Outputs,
    trained_on: &TrainedOn,
) -> rl_core::Result<Earlier> {
    if !args.resume || !outputs.csv.is_file() {
        return Ok(Earlier::default());
    }
    let refuse = |what: String| {
        rl_core::RlError::InvalidConfig(format!(
            "compare --resume: {what}; give the same settings, or another --run-dir/--out to \
             start a new comparison (the finished runs are kept as they are)"
        ))
    };
    let recorded = std::fs::read_to_string(&outputs.settings)
        .ok()
        .and_then(|text| serde_json::from_str::<RunSettings>(&text).ok());
    if let Some(before) = recorded {
        let before = RunSettings {
            threads: settings.threads,
            ..before
        };
        if before != *settings {
            return Err(refuse(format!(
                "{} was written for other settings (env {}, {} env steps)",
                outputs.settings.display(),
                before.env.name,
                before.steps
            )));
        }
    }
    let points = rl_runner::progress::read_csv(&outputs.csv, "")?;
    if let Some(p) = points.iter().find(|p| p.env != settings.env.name) {
        return Err(refuse(format!(
            "{} holds runs on {}, not {}",
            outputs.csv.display(),
            p.env,
            settings.env.name
        )));
    }
    let finished = finished_runs(&points, settings.steps);
    let mut stopped = Vec::new();
    for &algorithm in &args.algos {
        for &seed in &args.seeds {
            if finished
                .iter()
                .any(|p| p.algorithm == algorithm && p.seed == seed)
            {
                continue;
            }
            let path = checkpoint_path(&outputs.checkpoints, algorithm, seed);
            if !path.is_file() {
                continue;
            }
            let checkpoint = RunCheckpoint::load(&path)?;
            if checkpoint.algorithm != algorithm
                || checkpoint.seed != seed
                || checkpoint.steps != settings.steps
                || checkpoint.trained_on != *trained_on
            {
                return Err(refuse(format!(
                    "{} is not of this comparison's {algorithm} seed {seed} ({} env steps)",
                    path.display(),
                    settings.steps
                )));
            }
            let iteration = checkpoint.training.iteration;
            match StoppedRun::from_points(&points, algorithm, seed, checkpoint.training) {
                Some(run) => {
                    say!(
                        "{algorithm} seed {seed}: going on from its checkpoint after iteration {iteration}"
                    );
                    stopped.push(run);
                }
                None => say!(
                    "{algorithm} seed {seed}: {} lacks some of the {iteration} iterations before its checkpoint; the run starts again",
                    outputs.csv.display()
                ),
            }
        }
    }
    Ok(Earlier { finished, stopped })
}

/// Where a comparison keeps `algorithm`'s run on `seed` while it runs.
fn checkpoint_path(dir: &Path, algorithm: Algorithm, seed: u64) -> PathBuf {
    dir.join(format!("{algorithm}-seed{seed}.json"))
}

/// The evaluation curves and the study's figures beside the CSV.
fn figures(curves: &[CurvePoint], spec: &CompareSpec, csv: &Path) -> CliResult {
    let env = &spec.settings.env.name;
    let names: Vec<&str> = spec.algorithms.iter().map(|a| a.name()).collect();
    let svg = csv.with_extension("svg");
    super::plot::plot_eval_curves(
        curves,
        &format!("{env}: {} over seeds {:?}", names.join(" vs "), spec.seeds),
        &svg,
    )?;
    say!("plot written to {}", svg.display());
    let study = csv.with_extension("study.svg");
    super::plot::plot_study_figures(
        curves,
        &format!("{env}: the study's figures over seeds {:?}", spec.seeds),
        &study,
    )?;
    say!("study figures written to {}", study.display());
    Ok(())
}

/// The console's and the files' side of a comparison.
struct Console<'a> {
    csv: &'a Path,
    policies: Option<&'a Path>,
    metrics: &'static [Metric],
    success: &'static str,
    trained_on: TrainedOn,
    checkpoints: &'a Path,
    steps: usize,
}

impl CompareObserver for Console<'_> {
    fn on_point(&mut self, p: &CurvePoint) {
        if let Some(e) = &p.eval {
            say!(
                "{} seed {}: {:>7} steps {:>6.1}s train return {:>9.2} eval return {:>9.2} full length {:>3.0}%{}",
                p.algorithm,
                p.seed,
                p.stats.total_env_steps,
                p.stats.wall_time,
                p.stats.average_return,
                e.mean_return,
                100.0 * e.full_length_fraction,
                if e.succeeded() {
                    format!(" {}", self.success.to_uppercase())
                } else {
                    String::new()
                }
            );
        }
    }

    fn on_skipped(&mut self, algorithm: Algorithm, seed: u64) {
        say!(
            "{algorithm} seed {seed}: finished in {}, skipped",
            self.csv.display()
        );
    }

    fn on_run_finished(
        &mut self,
        curves: &[CurvePoint],
        agent: &DynAgent,
        stopped: bool,
    ) -> rl_core::Result<()> {
        rl_runner::progress::write_csv(self.csv, curves, self.metrics)?;
        let last = curves.last().expect("the run's last point");
        if let Some(dir) = self.policies {
            let path = dir.join(format!("{}-seed{}.json", last.algorithm, last.seed));
            ensure_writable(&path)?;
            save_policy(agent, last, &self.trained_on, &path)?;
        }
        if !stopped {
            // Finished: its points are in the CSV for good, its checkpoint no longer needed.
            let path = checkpoint_path(self.checkpoints, last.algorithm, last.seed);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(rl_core::RlError::Io {
                        path: path.display().to_string(),
                        source: e,
                    });
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn checkpoint_every(&self) -> usize {
        COMPARE_CHECKPOINT_EVERY
    }

    fn on_checkpoint(
        &mut self,
        curves: &[CurvePoint],
        algorithm: Algorithm,
        seed: u64,
        state: &TrainingState,
    ) -> rl_core::Result<()> {
        // The points first: a checkpoint is only used with every point before it.
        rl_runner::progress::write_csv(self.csv, curves, self.metrics)?;
        RunCheckpoint::new(
            algorithm,
            seed,
            self.steps,
            self.trained_on.clone(),
            state.clone(),
        )
        .save(&checkpoint_path(self.checkpoints, algorithm, seed))
    }

    fn should_stop(&mut self) -> bool {
        super::interrupt::requested()
    }
}
