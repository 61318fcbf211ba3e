//! The `cassie-rl` command line: train an agent, or compare algorithms over seeds.

use std::path::PathBuf;

use cassie_rl::config::RunConfig;
use cassie_rl::core as rl_core;
use cassie_rl::evaluation::{Evaluator, Perturbation};
use cassie_rl::experiment::{
    ActionSpace, Algorithm, CassieOptions, CurvePoint, EnvName, RunSpec, run,
};
use cassie_rl::progress::{ProgressCsv, read_csv, write_csv};
use cassie_rl::run_checkpoint::RunCheckpoint;
use cassie_rl::trained_on::TrainedOn;
use clap::{Args, Parser, Subcommand};

/// Standard output that never panics: silent under `--quiet`, and once stdout is closed
/// (`cassie-rl train | head`), later lines are dropped while the run goes on and saves
/// everything; `say!` is `println!` through it.
mod output {
    use std::io::Write;
    use std::sync::atomic::{AtomicBool, Ordering};

    static SILENT: AtomicBool = AtomicBool::new(false);

    /// Whether output is off (`--quiet`, or stdout closed).
    pub fn is_silent() -> bool {
        SILENT.load(Ordering::Relaxed)
    }

    /// Stops all further output.
    pub fn silence() {
        SILENT.store(true, Ordering::Relaxed);
    }

    /// Writes one line, unless silenced or stdout is gone.
    pub fn line(args: std::fmt::Arguments<'_>) {
        if SILENT.load(Ordering::Relaxed) {
            return;
        }
        let mut out = std::io::stdout().lock();
        if writeln!(out, "{args}").and_then(|()| out.flush()).is_err() {
            silence();
        }
    }
}

macro_rules! say {
    ($($arg:tt)*) => { output::line(format_args!($($arg)*)) };
}

/// The main job's preset: what `train` runs when neither `--config` nor `--env` is given,
/// built into the binary with the preset it extends.
const DEFAULT_CONFIG: [(&str, &str); 2] = [
    (
        "cassie-operational-space-tuned.json",
        include_str!("../configs/cassie-operational-space-tuned.json"),
    ),
    (
        "cassie-operational-space-study.json",
        include_str!("../configs/cassie-operational-space-study.json"),
    ),
];

/// Which env: flags win over the config file's `env` section, which wins over the defaults
/// (pendulum; torque actions and the built-in model for cassie-stand).
#[derive(Args, Clone, Debug, Default)]
struct EnvArgs {
    /// The env [default: the config's, else pendulum].
    #[arg(long, value_enum)]
    env: Option<EnvName>,
    /// Action space of cassie-stand [default: the config's, else torque].
    #[arg(long, value_enum)]
    action_space: Option<ActionSpace>,
    /// A Cassie MJCF file for cassie-stand (free-floating, like MuJoCo Menagerie's
    /// cassie.xml, or planar) instead of the built-in model.
    #[arg(long)]
    model: Option<PathBuf>,
}

impl EnvArgs {
    fn resolve(&self, config: &RunConfig) -> (EnvName, CassieOptions) {
        let file = config.env();
        let env = self.env.or(file.name).unwrap_or(EnvName::Pendulum);
        let cassie = CassieOptions {
            action_space: self.action_space.or(file.action_space).unwrap_or_default(),
            model: self.model.clone().or_else(|| file.model.clone()),
        };
        (env, cassie)
    }
}

/// Harder starts for `evaluate` (cassie-stand only).
#[derive(Args, Clone, Debug)]
struct PerturbationArgs {
    /// Reset noise as a multiple of the task's default (1 mrad per joint).
    #[arg(long, default_value_t = 1.0)]
    reset_noise_scale: f64,
    /// Push the pelvis along +x with this impulse (N s; negative: backwards).
    #[arg(long, allow_negative_numbers = true)]
    push_impulse: Option<f64>,
    /// The control step of the push.
    #[arg(long, default_value_t = 200)]
    push_step: usize,
}

impl PerturbationArgs {
    fn get(&self) -> Perturbation {
        Perturbation {
            reset_noise_scale: self.reset_noise_scale,
            push: self.push_impulse.map(|i| (self.push_step, i)),
        }
    }
}

/// `render`: one episode of a checkpoint (on the env it was trained on, unless the flags say
/// otherwise) or of Cassie's scripted controller, as a filmstrip (`out`, SVG, and PNG beside
/// it) and an animation (`.anim.svg` beside it).
fn render(
    checkpoint: Option<&std::path::Path>,
    env: &EnvArgs,
    seed: u64,
    every: usize,
    out: &std::path::Path,
    perturbation: &PerturbationArgs,
) -> rl_core::Result<()> {
    use cassie_rl::render::{draw_filmstrip, write_animation};
    ensure_writable(out)?;
    let (policy, name, cassie) = match checkpoint {
        Some(path) => {
            let (policy, name, cassie) = policy_and_env(env, path)?;
            (Some(policy), name, cassie)
        }
        None => {
            let (name, cassie) = env.resolve(&RunConfig::default());
            let name = if env.env.is_none() {
                EnvName::CassieStand
            } else {
                name
            };
            (None, name, cassie)
        }
    };
    let who = match checkpoint {
        Some(file) => format!(
            "policy {}",
            file.file_name()
                .map_or(file, std::path::Path::new)
                .display()
        ),
        None => "scripted standing controller".to_string(),
    };
    // Every 10th step for the animation (20 frames a second for Cassie's 200 Hz control).
    let (film, what) = match (name, &policy) {
        (EnvName::Pendulum, Some(policy)) => (
            cassie_rl::render::pendulum_episode(policy, seed, 1)?,
            "pendulum".to_string(),
        ),
        (EnvName::Pendulum, None) => {
            return Err(rl_core::RlError::InvalidConfig(
                "the pendulum has no scripted controller: give --checkpoint".into(),
            ));
        }
        (EnvName::CassieStand, policy) => (
            cassie_film(&cassie, policy.as_ref(), &perturbation.get(), seed)?,
            format!("cassie-stand ({:?} actions)", cassie.action_space),
        ),
        (other, _) => {
            return Err(rl_core::RlError::InvalidConfig(format!(
                "render draws cassie-stand and pendulum, not {other:?}"
            )));
        }
    };
    let last = film.frames.last().expect("at least the first frame");
    let title = format!(
        "{what}, {who}: {} steps, final height {:.3} m",
        last.step, last.height
    );
    draw_filmstrip(&film.every(every), &title, out)?;
    let animation = out.with_extension("anim.svg");
    write_animation(
        &film.every(if name == EnvName::Pendulum { 1 } else { 10 }),
        &title,
        &animation,
    )?;
    say!(
        "{title}\nfilmstrip written to {} (and .png), animation to {}",
        out.display(),
        animation.display()
    );
    Ok(())
}

/// Every step of a cassie-stand episode.
#[cfg(feature = "mujoco")]
fn cassie_film(
    cassie: &CassieOptions,
    policy: Option<&rl_core::GaussianMlpPolicy>,
    perturbation: &Perturbation,
    seed: u64,
) -> rl_core::Result<cassie_rl::render::Film> {
    use cassie_rl::render::Driver;
    let driver = policy.map_or(Driver::Scripted, Driver::Policy);
    cassie_rl::render::cassie_episode(cassie, &driver, perturbation, seed, 1)
}

#[cfg(not(feature = "mujoco"))]
fn cassie_film(
    _cassie: &CassieOptions,
    _policy: Option<&rl_core::GaussianMlpPolicy>,
    _perturbation: &Perturbation,
    _seed: u64,
) -> rl_core::Result<cassie_rl::render::Film> {
    Err(rl_core::RlError::InvalidConfig(
        "cassie-stand needs MuJoCo: build with --features mujoco (cargo xtask does)".into(),
    ))
}

/// The policy of a loaded checkpoint; errors name the file `path`.
fn policy_of(
    checkpoint: &rl_core::checkpoint::PolicyCheckpoint,
    path: &std::path::Path,
) -> rl_core::Result<rl_core::GaussianMlpPolicy> {
    checkpoint
        .policy(&rl_core::tensor::cpu_device())
        .map_err(|e| rl_core::RlError::Checkpoint {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
}

/// A progress bar over `steps` env steps with the iteration, the step rate, the average
/// return and the time left, drawn on stderr only when it is a terminal (and not under
/// `--quiet`); otherwise it draws nothing.
fn progress_bar(steps: usize) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if output::is_silent() || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} env steps, ETA {eta} | {msg}",
        )
        .expect("a valid template"),
    );
    bar
}

/// Applies every `--set KEY=VALUE` to the config, in order.
fn apply_sets(config: &mut RunConfig, sets: &[String]) -> rl_core::Result<()> {
    for item in sets {
        let (key, value) = item.split_once('=').ok_or_else(|| {
            rl_core::RlError::InvalidConfig(format!(
                "--set {item}: expected KEY=VALUE, e.g. trpo.step_size=0.01"
            ))
        })?;
        config.set(key.trim(), value.trim())?;
    }
    Ok(())
}

/// Sampler threads: the flag, else the config's, else one per core.
fn resolve_threads(flag: Option<usize>, config: &RunConfig) -> rl_core::Result<usize> {
    match flag.map_or_else(|| config.threads(), |s| Ok(Some(s)))? {
        Some(0) => Err(rl_core::RlError::InvalidConfig(
            "--threads must be positive".into(),
        )),
        Some(t) => Ok(t),
        None => Ok(cassie_rl::experiment::default_threads()),
    }
}

/// Saves the agent's policy at `path` (one atomic write), recording which env it was
/// trained on and where training stood at `last` (the run's last iteration).
fn save_policy(
    agent: &cassie_rl::experiment::DynAgent,
    last: &CurvePoint,
    trained_on: &TrainedOn,
    path: &std::path::Path,
) -> rl_core::Result<()> {
    let name = serde_json::to_value(last.algorithm).expect("an algorithm name serialises");
    let mut checkpoint = rl_core::checkpoint::PolicyCheckpoint::new(
        name.as_str().unwrap_or_default(),
        agent.policy(),
        last.stats.iteration + 1,
        last.stats.total_env_steps,
    );
    checkpoint.env = Some(serde_json::to_value(trained_on).expect("serialises"));
    checkpoint.save(path)
}

/// The policy of the checkpoint at `checkpoint` and the env to evaluate it on: the flags
/// where given, else what the checkpoint says it was trained on, else the defaults. Warns
/// when the model file changed since.
fn policy_and_env(
    flags: &EnvArgs,
    checkpoint: &std::path::Path,
) -> rl_core::Result<(rl_core::GaussianMlpPolicy, EnvName, CassieOptions)> {
    let saved = rl_core::checkpoint::PolicyCheckpoint::load(checkpoint)?;
    let policy = policy_of(&saved, checkpoint)?;
    let trained_on: Option<TrainedOn> = saved.env.and_then(|v| serde_json::from_value(v).ok());
    let Some(t) = trained_on else {
        let (env, cassie) = flags.resolve(&RunConfig::default());
        return Ok((policy, env, cassie));
    };
    let changed = t.model_changed();
    let env = flags.env.unwrap_or(t.name);
    let cassie = CassieOptions {
        action_space: flags.action_space.or(t.action_space).unwrap_or_default(),
        model: flags.model.clone().or(t.model),
    };
    if flags.model.is_none() && changed {
        eprintln!(
            "warning: {} changed since {} was trained on it",
            cassie.model.as_ref().expect("a model file").display(),
            checkpoint.display()
        );
    }
    Ok((policy, env, cassie))
}

/// The budget: `--steps`, else the config's `steps`, else 100000; zero is an error.
fn resolve_steps(flag: Option<usize>, config: &RunConfig) -> rl_core::Result<usize> {
    match flag.map_or_else(|| config.steps(), |s| Ok(Some(s)))? {
        Some(0) => Err(rl_core::RlError::InvalidConfig(
            "--steps must be positive".into(),
        )),
        Some(s) => Ok(s),
        None => Ok(100_000),
    }
}

/// The config of `--config FILE`; without one, none (the env's defaults), or the built-in
/// main-job preset when `builtin` is set.
fn load_config(path: Option<&std::path::Path>, builtin: bool) -> rl_core::Result<RunConfig> {
    match path {
        Some(path) => RunConfig::load(path),
        None if builtin => {
            RunConfig::from_embedded(&DEFAULT_CONFIG, "cassie-operational-space-tuned.json")
        }
        None => Ok(RunConfig::default()),
    }
}

#[derive(Parser)]
#[command(version, about = "Policy-gradient RL (REINFORCE, TRPO) on burn")]
struct Cli {
    /// Print nothing on stdout but what was asked for (`--print-config`); errors still go to
    /// stderr.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

/// `train`'s flags.
#[derive(Args)]
struct TrainArgs {
    #[arg(long, value_enum, default_value = "trpo")]
    algo: Algorithm,
    #[command(flatten)]
    env: EnvArgs,
    /// Env-step budget [default: the config's, else 100000]; with --resume, a new budget
    /// for the resumed run (e.g. to train a finished run for longer).
    #[arg(long)]
    steps: Option<usize>,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where to save the trained policy (JSON), besides the run directory's policy.json.
    #[arg(long)]
    save: Option<PathBuf>,
    /// A config file (see configs/): env, baseline and algorithm settings over the env's
    /// defaults. Without it and without --env: the built-in main-job preset
    /// (configs/cassie-operational-space-tuned.json).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print the resolved configuration (env, baseline, both algorithms) as JSON and exit.
    #[arg(long)]
    print_config: bool,
    /// The run directory: config.json, command.txt, progress.csv (one row per iteration,
    /// written as it goes), checkpoint.json (to resume from), policy.json, curves.svg and for
    /// Cassie stance.svg [default: runs/<env>-<algo>-seed<seed>-<unix time>].
    #[arg(long)]
    run_dir: Option<PathBuf>,
    /// Write into an existing, non-empty run directory (its files are replaced).
    #[arg(long)]
    force: bool,
    /// Sampler threads [default: the config's, else one per core]; any number gives the
    /// same run, bit for bit.
    #[arg(long)]
    threads: Option<usize>,
    /// Set one config field, e.g. `--set trpo.step_size=0.01` (repeatable; over the
    /// config file's values).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Write checkpoint.json every this many iterations (0: only at the end and when
    /// stopped by Ctrl-C or SIGTERM, which it always is).
    #[arg(long, default_value_t = 10)]
    checkpoint_every: usize,
    /// Continue the run in RUN_DIR from its checkpoint.json, with its config, algorithm,
    /// seed and env: the rows it adds to progress.csv are those the uninterrupted run would
    /// have written, bit for bit (wall times aside). Only --steps, --threads, --save and
    /// --checkpoint-every may be given with it.
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = [
        "algo", "env", "action_space", "model", "seed", "config", "print_config", "run_dir",
        "force", "set",
    ])]
    resume: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Train one agent and print rllab-style statistics per iteration, into a run directory
    /// (checkpointed as it goes; `--resume RUN_DIR` continues a stopped run).
    Train(TrainArgs),
    /// Evaluate a saved policy with its mean action.
    Evaluate {
        /// The checkpoint written by `train` (policy.json) or `train --save`; it records the env
        /// it was trained on, so the env flags are needed only to evaluate it elsewhere.
        #[arg(long)]
        checkpoint: PathBuf,
        #[command(flatten)]
        env: EnvArgs,
        #[arg(long, default_value_t = 10)]
        episodes: usize,
        /// Seed of the first episode's reset (then seed + 1, ...).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[command(flatten)]
        perturbation: PerturbationArgs,
    },
    /// Draw one episode as a stick figure: a saved policy's mean action on the env it was
    /// trained on (cassie-stand or pendulum), or Cassie's scripted standing controller
    /// without --checkpoint. Writes a filmstrip (OUT, SVG, and OUT with .png) and an animation
    /// (OUT with .anim.svg, which a browser plays).
    Render {
        /// The policy (a run's policy.json or `train --save`'s file); it records its env.
        /// Omit for Cassie's scripted controller.
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        #[command(flatten)]
        env: EnvArgs,
        /// Seed of the episode's reset.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// A filmstrip frame every this many control steps (Cassie: 5 ms each; pendulum: 50 ms).
        #[arg(long, default_value_t = 100)]
        every: usize,
        /// The filmstrip to write (SVG; the PNG and the animation go beside it).
        #[arg(long, default_value = "results/stance.svg")]
        out: PathBuf,
        #[command(flatten)]
        perturbation: PerturbationArgs,
    },
    /// Draw learning curves from CSV files written by `compare` or `train` (progress.csv):
    /// the evaluation curves (OUT.svg), the study's figures (OUT.study.svg) and the summary
    /// table (OUT.summary.md).
    Plot {
        /// The CSV files (their rows are pooled: e.g. one file per algorithm).
        #[arg(long, num_args = 1.., required = true)]
        csv: Vec<PathBuf>,
        /// The plot to write (.svg); the study's figures go beside it as .study.svg.
        #[arg(long)]
        out: PathBuf,
        /// The plots' title.
        #[arg(long, default_value = "learning curves")]
        title: String,
    },
    /// Robustness of a saved Cassie policy: survival from resets with 1x, 10x and 100x the
    /// reset noise, and the largest push on the pelvis it survives in 9 of 10 episodes.
    Robustness {
        /// The checkpoint written by `train` (policy.json) or `train --save`; it records the env
        /// it was trained on, so the env flags are needed only to evaluate it elsewhere.
        #[arg(long)]
        checkpoint: PathBuf,
        #[command(flatten)]
        env: EnvArgs,
        #[arg(long, default_value_t = 10)]
        episodes: usize,
        /// Seed of the first episode's reset (then seed + 1, ...).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The control step at which the pelvis is pushed.
        #[arg(long, default_value_t = 200)]
        push_step: usize,
        /// The largest impulse tried (N s), in both directions.
        #[arg(long, default_value_t = 60.0)]
        max_impulse: f64,
        /// The impulse increment (N s).
        #[arg(long, default_value_t = 2.0)]
        impulse_step: f64,
    },
    /// Train each algorithm on several seeds and write the learning curves as CSV.
    Compare {
        #[command(flatten)]
        env: EnvArgs,
        #[arg(long, value_delimiter = ',', default_value = "trpo,reinforce")]
        algos: Vec<Algorithm>,
        #[arg(long, value_delimiter = ',', default_values_t = vec![0, 1, 2])]
        seeds: Vec<u64>,
        /// Env-step budget [default: the config's, else 100000].
        #[arg(long)]
        steps: Option<usize>,
        /// Evaluate (mean action) every this many iterations.
        #[arg(long, default_value_t = 5)]
        eval_every: usize,
        /// Episodes per evaluation.
        #[arg(long, default_value_t = 10)]
        eval_episodes: usize,
        /// The CSV file to write (rewritten after every finished run); the figures and the
        /// summary go beside it [default: RUN_DIR/curves.csv].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Save each run's final policy as DIR/<algo>-seed<seed>.json [default with
        /// --run-dir: RUN_DIR/policies].
        #[arg(long)]
        save_dir: Option<PathBuf>,
        /// A run directory for the whole comparison: config.json (resolved), command.txt,
        /// curves.csv with its figures (SVG and PNG) and summary, policies/ [default without
        /// --out: runs/compare-<env>-<unix time>].
        #[arg(long, conflicts_with = "out")]
        run_dir: Option<PathBuf>,
        /// Write into an existing, non-empty --run-dir (without --resume).
        #[arg(long, requires = "run_dir")]
        force: bool,
        /// A config file (see configs/): env, baseline and algorithm settings over the env's
        /// defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Sampler threads [default: the config's, else one per core]; any number gives the
        /// same run, bit for bit.
        #[arg(long)]
        threads: Option<usize>,
        /// Set one config field, e.g. `--set trpo.step_size=0.01` (repeatable; over the
        /// config file's values).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Continue an interrupted compare: keep the runs of the existing --out CSV that
        /// finished (same env, algorithm, seed and --steps) and run only the others. Runs are
        /// deterministic, so the result is the one an uninterrupted compare writes.
        #[arg(long)]
        resume: bool,
    },
}

fn main() {
    let cli = Cli::parse();
    if cli.quiet {
        output::silence();
    }
    let Some(command) = cli.command else {
        use clap::CommandFactory;
        Cli::command().print_help().expect("help prints");
        return;
    };
    if let Err(e) = cassie_rl::sampling::check_mpi_launch(matches!(command, Command::Train(_))) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    if matches!(command, Command::Train(_) | Command::Compare { .. })
        && let Err(e) = cassie_rl::interrupt::install()
    {
        eprintln!("warning: {e}");
    }
    if let Err(e) = execute(command) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    if cassie_rl::interrupt::requested() {
        eprintln!("interrupted: what ran so far is saved");
        std::process::exit(130);
    }
}

fn execute(command: Command) -> Result<(), Box<dyn std::error::Error>> {
    match command {
        Command::Train(args) => train(args)?,
        Command::Evaluate {
            checkpoint,
            env,
            episodes,
            seed,
            perturbation,
        } => {
            let (policy, env, cassie) = policy_and_env(&env, &checkpoint)?;
            let mut evaluator = Evaluator::new(env, &cassie, &perturbation.get())?;
            let summary = evaluator.evaluate(&policy, episodes, seed)?;
            say!("episode  seed      return  length  height error (m)");
            for (i, e) in summary.episodes.iter().enumerate() {
                say!(
                    "{i:>7}  {:>4}  {:>10.2}  {:>6}  {}",
                    seed + i as u64,
                    e.episode_return,
                    e.length,
                    e.mean_height_error
                        .map_or("-".into(), |h| format!("{h:.4}"))
                );
            }
            let returns: Vec<f64> = summary.episodes.iter().map(|e| e.episode_return).collect();
            let mean = summary.mean_return();
            let std = (returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>()
                / returns.len() as f64)
                .sqrt();
            say!(
                "{episodes} episodes: mean return {mean:.2}, std {std:.2}, min {:.2}, max {:.2}; \
                 full length {:.0}%",
                returns.iter().copied().fold(f64::INFINITY, f64::min),
                returns.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                100.0 * summary.full_length_fraction(),
            );
            if let Some(h) = summary.mean_height_error() {
                say!(
                    "mean height error {h:.4} m; stands (>= 90% full length, error <= 5 cm): {}",
                    if summary.stands() { "yes" } else { "no" }
                );
            }
        }
        Command::Plot { csv, out, title } => {
            let mut points = Vec::new();
            for path in &csv {
                points.extend(read_csv(path)?);
            }
            ensure_writable(&out)?;
            let figures = out.with_extension("study.svg");
            if points.iter().any(|p| p.eval_return.is_finite()) {
                cassie_rl::plot::plot_eval_curves(&points, &title, &out)?;
                say!("evaluation curves written to {}", out.display());
            }
            cassie_rl::plot::plot_study_figures(&points, &title, &figures)?;
            say!("study figures written to {}", figures.display());
            let table = cassie_rl::summary::markdown(&cassie_rl::summary::summarize(&points));
            let summary_path = out.with_extension("summary.md");
            write_file(&summary_path, table.as_bytes())?;
            say!("{table}summary written to {}", summary_path.display());
        }
        Command::Render {
            checkpoint,
            env,
            seed,
            every,
            out,
            perturbation,
        } => render(
            checkpoint.as_deref(),
            &env,
            seed,
            every,
            &out,
            &perturbation,
        )?,
        Command::Robustness {
            checkpoint,
            env,
            episodes,
            seed,
            push_step,
            max_impulse,
            impulse_step,
        } => {
            let (policy, env, cassie) = policy_and_env(&env, &checkpoint)?;
            let report = cassie_rl::robustness::measure(
                env,
                &cassie,
                &policy,
                &cassie_rl::robustness::Sweep {
                    episodes,
                    seed,
                    noise_scales: vec![1.0, 10.0, 100.0],
                    push_step,
                    max_impulse,
                    impulse_step,
                },
            )?;
            say!("{report}");
        }
        Command::Compare {
            env,
            algos,
            seeds,
            steps,
            eval_every,
            eval_episodes,
            out,
            save_dir,
            run_dir,
            force,
            config,
            threads,
            set,
            resume,
        } => {
            let mut config = load_config(config.as_deref(), false)?;
            apply_sets(&mut config, &set)?;
            let (env, cassie) = env.resolve(&config);
            let steps = resolve_steps(steps, &config)?;
            let threads = resolve_threads(threads, &config)?;
            // Without --out, the comparison gets a run directory (by default a new one).
            let run_dir = match (&out, run_dir) {
                (None, None) => Some(default_compare_dir(env)),
                (_, dir) => dir,
            };
            let out = match (&run_dir, out) {
                (Some(dir), _) => dir.join("curves.csv"),
                (None, Some(out)) => out,
                (None, None) => unreachable!("a run directory when there is no --out"),
            };
            let save_dir = save_dir.or_else(|| run_dir.as_ref().map(|d| d.join("policies")));
            if let Some(dir) = &run_dir
                && !resume
            {
                prepare_run_dir(dir, force)?;
            }
            if out.extension().is_none_or(|e| e != "csv") {
                return Err(format!(
                    "--out {}: give a .csv file (the plot goes beside it as .svg)",
                    out.display()
                )
                .into());
            }
            ensure_writable(&out)?;
            if let Some(dir) = &save_dir {
                ensure_writable(&dir.join("policy.json"))?;
            }
            if let Some(dir) = &run_dir {
                let resolved = resolved_config(&config, env, &cassie, steps, threads)?;
                write_file(&dir.join("config.json"), resolved.as_bytes())?;
                record_command(dir, resume)?;
            }
            let mut points: Vec<CurvePoint> = Vec::new();
            if resume && out.is_file() {
                points = finished_runs(read_csv(&out)?, env, steps);
            }
            for &algorithm in &algos {
                for &seed in &seeds {
                    if points
                        .iter()
                        .any(|p| p.algorithm == algorithm && p.seed == seed)
                    {
                        say!(
                            "{algorithm:?} seed {seed}: finished in {}, skipped",
                            out.display()
                        );
                        continue;
                    }
                    let spec = RunSpec {
                        algorithm,
                        env,
                        seed,
                        total_env_steps: steps,
                        eval_every,
                        eval_episodes,
                        config: config.clone(),
                        cassie: cassie.clone(),
                        threads,
                        checkpoint_every: 0,
                    };
                    let on_point = |p: &CurvePoint| {
                        if p.eval_return.is_finite() {
                            say!(
                                "{algorithm:?} seed {seed}: {:>7} steps {:>6.1}s train return {:>9.2} eval return {:>9.2} full length {:>3.0}%{}",
                                p.stats.total_env_steps,
                                p.stats.wall_time,
                                p.stats.average_return,
                                p.eval_return,
                                100.0 * p.eval_full_length_fraction,
                                if p.eval_stands { " STANDS" } else { "" }
                            );
                        }
                    };
                    // compare keeps finished runs, not checkpoints (`--resume` reruns the rest).
                    let (curve, agent) = run(&spec, None, on_point, |_| Ok(()))?;
                    let last = curve.last().expect("at least one iteration").clone();
                    points.extend(curve);
                    write_csv(&out, &points)?;
                    if let Some(dir) = &save_dir {
                        let path =
                            dir.join(format!("{algorithm:?}-seed{seed}.json").to_lowercase());
                        ensure_writable(&path)?;
                        save_policy(&agent, &last, &TrainedOn::of(env, &cassie)?, &path)?;
                    }
                    if cassie_rl::interrupt::requested() {
                        break;
                    }
                }
                if cassie_rl::interrupt::requested() {
                    say!(
                        "interrupted: the finished runs and this one so far are in {}",
                        out.display()
                    );
                    break;
                }
            }
            let table = cassie_rl::summary::markdown(&cassie_rl::summary::summarize(&points));
            say!(
                "\nsummary over seeds {seeds:?} ({steps} env steps; eval: {eval_episodes} mean-action episodes):\n{table}"
            );
            let summary_path = out.with_extension("summary.md");
            std::fs::write(&summary_path, &table).map_err(|source| rl_core::RlError::Io {
                path: summary_path.display().to_string(),
                source,
            })?;
            say!("summary written to {}", summary_path.display());
            say!("curves written to {}", out.display());
            let svg = out.with_extension("svg");
            cassie_rl::plot::plot_eval_curves(
                &points,
                &format!(
                    "{env:?}: {} over seeds {seeds:?}",
                    algos
                        .iter()
                        .map(|a| format!("{a:?}"))
                        .collect::<Vec<_>>()
                        .join(" vs ")
                ),
                &svg,
            )?;
            say!("plot written to {}", svg.display());
            let figures = out.with_extension("study.svg");
            cassie_rl::plot::plot_study_figures(
                &points,
                &format!("{env:?}: the study's figures over seeds {seeds:?}"),
                &figures,
            )?;
            say!("study figures written to {}", figures.display());
        }
    }
    Ok(())
}

/// The points of the runs in `points` that finished a budget of exactly `steps` env steps
/// on `env` (their last iteration is the first to reach it, and was evaluated); an
/// interrupted run's points are dropped, to be run again.
fn finished_runs(points: Vec<CurvePoint>, env: EnvName, steps: usize) -> Vec<CurvePoint> {
    let finished = |algorithm: Algorithm, seed: u64| {
        let run: Vec<&CurvePoint> = points
            .iter()
            .filter(|p| p.env == env && p.algorithm == algorithm && p.seed == seed)
            .collect();
        match run.as_slice() {
            [.., before, last] => {
                last.stats.total_env_steps >= steps
                    && before.stats.total_env_steps < steps
                    && last.eval_return.is_finite()
            }
            [last] => last.stats.total_env_steps >= steps && last.eval_return.is_finite(),
            [] => false,
        }
    };
    points
        .iter()
        .filter(|p| p.env == env && finished(p.algorithm, p.seed))
        .cloned()
        .collect()
}

/// `runs/compare-<env>-<unix time>`; `--env` alone names it (the config's env is read later).
fn default_compare_dir(env: EnvName) -> PathBuf {
    let time = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let env = serde_json::to_value(env).expect("an env name serialises");
    PathBuf::from("runs").join(format!(
        "compare-{}-{time}",
        env.as_str().unwrap_or_default()
    ))
}

/// `runs/<env>-<algo>-seed<seed>-<unix time>`.
fn default_run_dir(env: EnvName, algo: Algorithm, seed: u64) -> PathBuf {
    let time = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    // The names as the command line spells them (`cassie-stand`, `trpo`).
    let spelled = |v: serde_json::Value| v.as_str().unwrap_or_default().to_string();
    let (env, algo) = (
        spelled(serde_json::to_value(env).expect("an env name serialises")),
        spelled(serde_json::to_value(algo).expect("an algorithm name serialises")),
    );
    let name = format!("{env}-{algo}-seed{seed}-{time}");
    PathBuf::from("runs").join(name)
}

/// Creates the run directory; an existing non-empty one is an error unless `force`.
fn prepare_run_dir(dir: &std::path::Path, force: bool) -> rl_core::Result<()> {
    let io = |source| rl_core::RlError::Io {
        path: dir.display().to_string(),
        source,
    };
    if dir.exists() {
        if !dir.is_dir() {
            return Err(io(std::io::Error::other("exists and is not a directory")));
        }
        let non_empty = std::fs::read_dir(dir).map_err(io)?.next().is_some();
        if non_empty && !force {
            return Err(io(std::io::Error::other(
                "the run directory exists and is not empty (give --force to overwrite it, or another --run-dir)",
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(io)?;
    ensure_writable(&dir.join("progress.csv"))
}

/// Writes a whole file atomically (temporary file, then rename).
fn write_file(path: &std::path::Path, bytes: &[u8]) -> rl_core::Result<()> {
    let io = |source| rl_core::RlError::Io {
        path: path.display().to_string(),
        source,
    };
    rl_core::checkpoint::write_atomically(path, bytes).map_err(io)
}

/// Creates the parent folder of `path` and checks that a file can be written there, before
/// any training: a bad output path is an error naming it, not lost hours.
fn ensure_writable(path: &std::path::Path) -> rl_core::Result<()> {
    let io = |source| rl_core::RlError::Io {
        path: path.display().to_string(),
        source,
    };
    if path.is_dir() {
        return Err(io(std::io::Error::other("is a directory, not a file")));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let probe = path.with_extension("write-test.tmp");
    std::fs::write(&probe, b"").map_err(io)?;
    std::fs::remove_file(&probe).map_err(io)
}

/// `train`: a fresh run into a new run directory, or `--resume` of a stopped one.
fn train(args: TrainArgs) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(dir) = &args.resume {
        return resume(dir, &args);
    }
    let mut config = load_config(args.config.as_deref(), args.env.env.is_none())?;
    apply_sets(&mut config, &args.set)?;
    let (env, cassie) = args.env.resolve(&config);
    let steps = resolve_steps(args.steps, &config)?;
    let threads = resolve_threads(args.threads, &config)?;
    let resolved = resolved_config(&config, env, &cassie, steps, threads)?;
    if args.print_config {
        println!("{resolved}");
        return Ok(());
    }
    let (algo, seed) = (args.algo, args.seed);
    for unused in Algorithm::ALL
        .iter()
        .filter(|a| **a != algo)
        .map(|a| a.name())
    {
        if config.has_section(unused) {
            eprintln!(
                "note: {}'s {unused} section does not apply to a {} run (it is kept for compare)",
                config.source(),
                algo.name()
            );
        }
    }
    let run_dir = args
        .run_dir
        .clone()
        .unwrap_or_else(|| default_run_dir(env, algo, seed));
    #[cfg(feature = "mpi")]
    if cassie_rl::mpi_run::join(env, &cassie, &resolved, &run_dir)? {
        return Ok(()); // a worker rank: it served rank 0's paths until the run ended
    }
    prepare_run_dir(&run_dir, args.force)?;
    if let Some(path) = &args.save {
        ensure_writable(path)?;
    }
    write_file(&run_dir.join("config.json"), resolved.as_bytes())?;
    record_command(&run_dir, false)?;
    let progress = ProgressCsv::create(&run_dir.join("progress.csv"))?;
    say!(
        "config: {}",
        if config.source().is_empty() {
            "the env's defaults"
        } else {
            config.source()
        }
    );
    let spec = RunSpec {
        algorithm: algo,
        env,
        seed,
        total_env_steps: steps,
        eval_every: 10,
        eval_episodes: 10,
        config,
        cassie: cassie.clone(),
        threads,
        checkpoint_every: args.checkpoint_every,
    };
    let run = TrainingRun {
        trained_on: TrainedOn::of(env, &cassie)?,
        spec,
        run_dir,
        progress,
        earlier: Vec::new(),
    };
    run.execute(None, args.save.as_deref())
}

/// `train --resume RUN_DIR`: the run's own config, algorithm, seed and env, from its
/// checkpoint; the flags that may differ (budget, threads) from the command line.
fn resume(dir: &std::path::Path, args: &TrainArgs) -> Result<(), Box<dyn std::error::Error>> {
    let checkpoint_path = dir.join("checkpoint.json");
    let checkpoint = RunCheckpoint::load(&checkpoint_path)?;
    let config = RunConfig::load(&dir.join("config.json"))?;
    let trained_on = checkpoint.trained_on.clone();
    let cassie = trained_on.cassie_options();
    if trained_on.model_changed() {
        return Err(format!(
            "{}: the model file {} changed since the run started; a resumed run would not be the same run",
            checkpoint_path.display(),
            cassie.model.as_ref().expect("a model file").display()
        )
        .into());
    }
    let steps = args.steps.unwrap_or(checkpoint.steps);
    if steps <= checkpoint.training.total_env_steps {
        return Err(format!(
            "{}: the run has taken {} env steps of its budget of {steps}; give a larger --steps to train it further",
            checkpoint_path.display(),
            checkpoint.training.total_env_steps
        )
        .into());
    }
    let threads = resolve_threads(args.threads, &config)?;
    let resolved = resolved_config(&config, trained_on.name, &cassie, steps, threads)?;
    // Under mpirun every rank reads the run directory; only rank 0 goes on to write it.
    #[cfg(feature = "mpi")]
    if cassie_rl::mpi_run::join(trained_on.name, &cassie, &resolved, dir)? {
        return Ok(()); // a worker rank: it served rank 0's paths until the run ended
    }
    if steps != checkpoint.steps {
        write_file(&dir.join("config.json"), resolved.as_bytes())?;
    }
    if let Some(path) = &args.save {
        ensure_writable(path)?;
    }
    record_command(dir, true)?;
    let (progress, earlier) =
        ProgressCsv::resume(&dir.join("progress.csv"), checkpoint.training.iteration)?;
    say!(
        "resuming {} from iteration {} ({} env steps)",
        dir.display(),
        checkpoint.training.iteration,
        checkpoint.training.total_env_steps
    );
    let spec = RunSpec {
        algorithm: checkpoint.algorithm,
        env: trained_on.name,
        seed: checkpoint.seed,
        total_env_steps: steps,
        eval_every: checkpoint.eval_every,
        eval_episodes: checkpoint.eval_episodes,
        config,
        cassie,
        threads,
        checkpoint_every: args.checkpoint_every,
    };
    let run = TrainingRun {
        trained_on,
        spec,
        run_dir: dir.to_path_buf(),
        progress,
        earlier,
    };
    run.execute(Some(&checkpoint.training), args.save.as_deref())
}

/// The resolved config as `config.json` holds it: the config file's settings over the env's
/// defaults, with the env, budget and threads.
fn resolved_config(
    config: &RunConfig,
    env: EnvName,
    cassie: &CassieOptions,
    steps: usize,
    threads: usize,
) -> rl_core::Result<String> {
    let d = cassie_rl::experiment::env_defaults(env);
    let mut resolved = config.resolved_json(d)?;
    resolved["env"] = serde_json::json!({
        "name": env,
        "action_space": cassie.action_space,
        "model": cassie.model,
    });
    resolved["steps"] = steps.into();
    resolved["threads"] = threads.into();
    Ok(serde_json::to_string_pretty(&resolved).expect("JSON prints"))
}

/// Records the command line in the run directory's command.txt (appended on a resume).
fn record_command(run_dir: &std::path::Path, append: bool) -> rl_core::Result<()> {
    let path = run_dir.join("command.txt");
    let mut text = if append {
        std::fs::read_to_string(&path).unwrap_or_default()
    } else {
        String::new()
    };
    let command_line: Vec<String> = std::env::args().collect();
    text.push_str(&command_line.join(" "));
    text.push('\n');
    write_file(&path, text.as_bytes())
}

/// A run being trained into its run directory.
struct TrainingRun {
    spec: RunSpec,
    trained_on: TrainedOn,
    run_dir: PathBuf,
    progress: ProgressCsv,
    /// The rows of progress.csv from before a resume.
    earlier: Vec<CurvePoint>,
}

impl TrainingRun {
    /// Trains (from `resume` if given), writing progress.csv as it goes and checkpoint.json
    /// every `checkpoint_every` iterations, at the end and when stopped; then the policy,
    /// the plots and for Cassie the stance filmstrip.
    fn execute(
        self,
        resume: Option<&rl_algos::TrainingState>,
        save: Option<&std::path::Path>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let Self {
            spec,
            trained_on,
            run_dir,
            mut progress,
            earlier,
        } = self;
        let (algo, env, seed, steps) = (spec.algorithm, spec.env, spec.seed, spec.total_env_steps);
        let variant = match (&spec.env, &spec.cassie.model) {
            (EnvName::CassieStand, model) => format!(
                " ({:?} actions, {})",
                spec.cassie.action_space,
                model
                    .as_ref()
                    .map_or("built-in model".into(), |p| p.display().to_string())
            ),
            _ => String::new(),
        };
        say!("training {algo:?} on {env:?}{variant}, seed {seed}, {steps} env steps");
        let checkpoint_path = run_dir.join("checkpoint.json");
        let bar = progress_bar(steps);
        let on_point = |p: &CurvePoint| {
            progress.append(p);
            bar.set_position(p.stats.total_env_steps.min(steps) as u64);
            bar.set_message(format!(
                "iter {} | {:.0} steps/s | AverageReturn {:.1}",
                p.stats.iteration,
                p.stats.total_env_steps as f64 / p.stats.wall_time.max(1e-9),
                p.stats.average_return
            ));
            bar.suspend(|| say!("{}", p.stats));
            if p.eval_return.is_finite() {
                bar.suspend(|| say!("     eval: {}", eval_line(p)));
            }
        };
        let on_checkpoint = |state: &rl_algos::TrainingState| {
            RunCheckpoint {
                format: cassie_rl::run_checkpoint::FORMAT.into(),
                version: cassie_rl::run_checkpoint::VERSION,
                algorithm: algo,
                seed,
                steps,
                eval_every: spec.eval_every,
                eval_episodes: spec.eval_episodes,
                trained_on: trained_on.clone(),
                training: state.clone(),
            }
            .save(&checkpoint_path)
        };
        let (new, agent) = run(&spec, resume, on_point, on_checkpoint)?;
        bar.finish_and_clear();
        progress.finish()?;
        let curve: Vec<CurvePoint> = earlier.into_iter().chain(new).collect();
        let last = curve.last().expect("at least one iteration");
        say!(
            "{}: {} env steps in {:.1}s ({:.0} steps/s), final eval return {:.2}",
            if cassie_rl::interrupt::requested() {
                "interrupted (resume with --resume)"
            } else {
                "done"
            },
            last.stats.total_env_steps,
            last.stats.wall_time,
            last.stats.total_env_steps as f64 / last.stats.wall_time,
            last.eval_return
        );
        let policy_path = run_dir.join("policy.json");
        save_policy(&agent, last, &trained_on, &policy_path)?;
        if let Some(path) = save {
            save_policy(&agent, last, &trained_on, path)?;
            say!("policy saved to {}", path.display());
        }
        cassie_rl::plot::plot_study_figures(
            &curve,
            &format!("{env:?}, {algo:?}, seed {seed}"),
            &run_dir.join("curves.svg"),
        )?;
        if env == EnvName::CassieStand {
            render(
                Some(&policy_path),
                &EnvArgs {
                    env: Some(env),
                    action_space: Some(spec.cassie.action_space),
                    model: spec.cassie.model.clone(),
                },
                0,
                100,
                &run_dir.join("stance.svg"),
                &PerturbationArgs {
                    reset_noise_scale: 1.0,
                    push_impulse: None,
                    push_step: 200,
                },
            )?;
        }
        say!("run directory: {}", run_dir.display());
        Ok(())
    }
}

/// An evaluation's console line.
fn eval_line(p: &CurvePoint) -> String {
    format!(
        "mean deterministic return over 10 episodes {:.2}, full length {:.0}%{}",
        p.eval_return,
        100.0 * p.eval_full_length_fraction,
        if p.eval_height_error.is_finite() {
            format!(
                ", height error {:.4} m, stands: {}",
                p.eval_height_error,
                if p.eval_stands { "yes" } else { "no" }
            )
        } else {
            String::new()
        }
    )
}
