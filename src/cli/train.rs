//! `train`: one run into its run directory, or `--resume` of a stopped one; then its figures.

use std::path::{Path, PathBuf};

use clap::Args;
use rl_runner::checkpoint::describe_options;
use rl_runner::run_dir::{RunDirectory, ensure_writable, prepare_resume};
use rl_runner::training::{DirectoryRun, FinishedRun, save_policy};
use rl_runner::{Algorithm, EnvCatalog, Overrides, RunSettings, RunSpec};

use super::args::{EnvArgs, command_line, default_dir, load_config, positive, to_usize};
use super::console::Console;
use super::output::say;

type CliResult = Result<(), Box<dyn std::error::Error>>;

/// `train`'s flags.
#[derive(Args)]
pub struct TrainArgs {
    #[arg(long, value_enum, default_value = "trpo")]
    pub algo: Algorithm,
    #[command(flatten)]
    pub env: EnvArgs,
    /// Env-step budget [default: the config's, else 100000]; with --resume, a new budget
    /// for the resumed run (e.g. to train a finished run for longer).
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub steps: Option<u64>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Where to save the trained policy (JSON), besides the run directory's policy.json.
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// A config file (see configs/): env, baseline and algorithm settings over the env's
    /// defaults. Without it and without --env: the built-in main-job preset
    /// (configs/cassie-operational-space-tuned.json).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the resolved settings (what config.json will hold) as JSON and exit.
    #[arg(long)]
    pub print_config: bool,
    /// The run directory: config.json, command.txt, progress.csv (one row per iteration,
    /// written as it goes), checkpoint.json (to resume from), policy.json, curves.svg and,
    /// for an env with a renderer, a picture of the final policy [default:
    /// runs/<env>-<algo>-seed<seed>-<unix time>].
    #[arg(long)]
    pub run_dir: Option<PathBuf>,
    /// Write into an existing, non-empty run directory (the run files and figures of the
    /// earlier run there are removed first).
    #[arg(long)]
    pub force: bool,
    /// Sampler threads [default: the config's, else one per core]; any number gives the
    /// same run, bit for bit.
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// Evaluate (mean action) every this many iterations [default: the config's, else 10].
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub eval_every: Option<u64>,
    /// Episodes per evaluation [default: the config's, else 10].
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub eval_episodes: Option<u64>,
    /// Set one config field, e.g. `--set trpo.step_size=0.01` or
    /// `--set env.action_space=torque` (repeatable; over the config file's values).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Write checkpoint.json every this many iterations (0: only at the end and when
    /// stopped by Ctrl-C or SIGTERM, which it always is).
    #[arg(long, default_value_t = 10)]
    pub checkpoint_every: usize,
    /// Continue the run in RUN_DIR from its checkpoint.json, with its settings, algorithm,
    /// seed and env: the rows it adds to progress.csv are those the uninterrupted run would
    /// have written, bit for bit (wall times aside). Only --steps, --threads, --save and
    /// --checkpoint-every may be given with it.
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = [
        "algo", "env", "action_space", "model", "seed", "config", "print_config", "run_dir",
        "force", "set", "eval_every", "eval_episodes",
    ])]
    pub resume: Option<PathBuf>,
}

/// `train`.
pub fn train(args: TrainArgs, catalog: &EnvCatalog) -> CliResult {
    if let Some(dir) = &args.resume {
        return resume(dir, &args, catalog);
    }
    let mut config = load_config(args.config.as_deref(), args.env.env.is_none())?;
    args.env.apply_with_sets(&mut config, &args.set)?;
    let overrides = Overrides {
        env: None,
        steps: to_usize(args.steps),
        threads: to_usize(args.threads),
        eval_every: to_usize(args.eval_every),
        eval_episodes: to_usize(args.eval_episodes),
    };
    let settings = RunSettings::resolve(catalog, &config, &overrides)?;
    if args.print_config {
        super::output::requested(&settings.to_json());
        return Ok(());
    }
    for unused in Algorithm::ALL.iter().filter(|a| **a != args.algo) {
        if config.has_section(unused.name()) {
            eprintln!(
                "note: {}'s {unused} section does not apply to a {} run (it is kept for compare)",
                config.source(),
                args.algo
            );
        }
    }
    settings.check(catalog, args.algo)?;
    let name = format!("{}-{}-seed{}", settings.env.name, args.algo, args.seed);
    let run_dir = args.run_dir.clone().unwrap_or_else(|| default_dir(&name));
    #[cfg(feature = "mpi")]
    if rl_runner::mpi_launch::join(catalog, &settings, &run_dir, crate::cli::build::COMMIT)? {
        return Ok(()); // a worker rank: it served rank 0's paths until the run ended
    }
    let dir = RunDirectory::create(&run_dir, args.force)?;
    if let Some(path) = &args.save {
        ensure_writable(path)?;
    }
    let source = config.source();
    say!(
        "config: {}",
        if source.is_empty() {
            "the env's defaults"
        } else {
            source
        }
    );
    let spec = RunSpec {
        algorithm: args.algo,
        seed: args.seed,
        settings,
        checkpoint_every: args.checkpoint_every,
    };
    let run = DirectoryRun::fresh(catalog, dir, spec, command_line())?;
    execute(run, catalog, args.save.as_deref())
}

/// `train --resume RUN_DIR`: checked in full before anything is written.
fn resume(dir: &Path, args: &TrainArgs, catalog: &EnvCatalog) -> CliResult {
    let resumption = prepare_resume(
        catalog,
        dir,
        to_usize(args.steps),
        to_usize(args.threads),
        args.checkpoint_every,
    )?;
    // Under mpirun every rank reads the run directory; only rank 0 goes on to write it.
    #[cfg(feature = "mpi")]
    if rl_runner::mpi_launch::join(
        catalog,
        &resumption.spec.settings,
        dir,
        crate::cli::build::COMMIT,
    )? {
        return Ok(()); // a worker rank: it served rank 0's paths until the run ended
    }
    if let Some(path) = &args.save {
        ensure_writable(path)?;
    }
    let state = &resumption.checkpoint.training;
    say!(
        "resuming {} from iteration {} ({} env steps)",
        dir.display(),
        state.iteration,
        state.total_env_steps
    );
    execute(
        DirectoryRun::resumed(resumption, command_line()),
        catalog,
        args.save.as_deref(),
    )
}

/// Trains `run` with the console watching, then writes the extra policy and the figures.
fn execute(run: DirectoryRun, catalog: &EnvCatalog, save: Option<&Path>) -> CliResult {
    let spec = run.spec().clone();
    let dir = run.dir().clone();
    let settings = &spec.settings;
    let entry = catalog.get(&settings.env.name)?;
    let options = describe_options(&settings.env.options);
    say!(
        "training {} on {}{}, seed {}, {} env steps",
        spec.algorithm,
        settings.env.name,
        if options.is_empty() {
            String::new()
        } else {
            format!(" ({options})")
        },
        spec.seed,
        settings.steps
    );
    let mut console = Console::new(settings.steps, entry.success().map_or("", |s| s.label));
    let finished = run.execute(catalog, &mut console)?;
    console.finish();
    report(&finished);
    if let Some(path) = save {
        let last = finished.curve.last().expect("at least one iteration");
        save_policy(&finished.agent, last, &finished.trained_on, path)?;
        say!("policy saved to {}", path.display());
    }
    super::plot::plot_study_figures(
        &finished.curve,
        &format!(
            "{}, {}, seed {}",
            settings.env.name, spec.algorithm, spec.seed
        ),
        &dir.file("curves.svg"),
    )?;
    if entry.can_render() {
        let path =
            super::render::draw_episode(catalog, &dir.file("policy.json"), &settings.env, &dir)?;
        say!("final policy drawn in {}", path.display());
    }
    say!("run directory: {}", dir.path().display());
    Ok(())
}

/// The run's closing line.
fn report(finished: &FinishedRun) {
    let last = finished.curve.last().expect("at least one iteration");
    say!(
        "{}: {} env steps in {:.1}s ({:.0} steps/s), final eval return {:.2}",
        if finished.stopped {
            "interrupted (resume with --resume)"
        } else {
            "done"
        },
        last.stats.total_env_steps,
        last.stats.wall_time,
        last.stats.total_env_steps as f64 / last.stats.wall_time,
        last.eval_return()
    );
}
