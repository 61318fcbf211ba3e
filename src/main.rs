//! The `cassie-rl` command line: train an agent, or compare algorithms over seeds.

use std::path::PathBuf;

use cassie_rl::config::RunConfig;
use cassie_rl::core as rl_core;
use cassie_rl::evaluation::{Evaluator, Perturbation};
use cassie_rl::experiment::{
    ActionSpace, Algorithm, CassieOptions, CurvePoint, EnvName, RunSpec, run,
};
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

#[cfg(feature = "mujoco")]
fn render(
    checkpoint: Option<&std::path::Path>,
    env: &EnvArgs,
    seed: u64,
    every: usize,
    out: &std::path::Path,
    perturbation: &PerturbationArgs,
) -> rl_core::Result<()> {
    use cassie_rl::render::{Driver, cassie_episode, draw_filmstrip};
    let (name, cassie) = env.resolve(&RunConfig::default());
    if name != EnvName::CassieStand && env.env.is_some() {
        return Err(rl_core::RlError::InvalidConfig(
            "render draws cassie-stand only".into(),
        ));
    }
    ensure_writable(out)?;
    let policy = checkpoint.map(load_policy).transpose()?;
    let (driver, who) = match &policy {
        Some(p) => {
            let file = checkpoint.expect("a policy comes from a checkpoint");
            let name = file.file_name().map_or(file, std::path::Path::new);
            (Driver::Policy(p), format!("policy {}", name.display()))
        }
        None => (Driver::Scripted, "scripted standing controller".to_string()),
    };
    let frames = cassie_episode(&cassie, &driver, &perturbation.get(), seed, every)?;
    let last = frames.last().expect("at least the first frame");
    let title = format!(
        "cassie-stand ({:?} actions), {who}: {} steps, final pelvis height {:.3} m",
        cassie.action_space, last.step, last.height
    );
    draw_filmstrip(&frames, &title, out)?;
    say!("{title}\nfilmstrip written to {}", out.display());
    Ok(())
}

#[cfg(not(feature = "mujoco"))]
fn render(
    _checkpoint: Option<&std::path::Path>,
    _env: &EnvArgs,
    _seed: u64,
    _every: usize,
    _out: &std::path::Path,
    _perturbation: &PerturbationArgs,
) -> rl_core::Result<()> {
    Err(rl_core::RlError::InvalidConfig(
        "render needs MuJoCo: build with --features mujoco (cargo xtask render does)".into(),
    ))
}

/// A policy from a checkpoint, on the CPU.
fn load_policy(path: &std::path::Path) -> rl_core::Result<rl_core::GaussianMlpPolicy> {
    policy_of(&rl_core::checkpoint::PolicyCheckpoint::load(path)?, path)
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

/// The env a policy was trained on, as `train` and `compare` write it into checkpoints
/// (`PolicyCheckpoint::env`), so `evaluate` and `robustness` need no `--env`.
#[derive(serde::Serialize, serde::Deserialize)]
struct TrainedOn {
    name: EnvName,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    action_space: Option<ActionSpace>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    model: Option<PathBuf>,
    /// FNV-1a (64 bit) of the model file's bytes, to notice a file changed since.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    model_fnv1a: Option<String>,
}

/// FNV-1a, 64 bit, as 16 hex digits: a stable fingerprint of a model file (not a security
/// hash).
fn fnv1a(bytes: &[u8]) -> String {
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// Records in the checkpoint at `path` which env it was trained on.
fn stamp_env(path: &std::path::Path, env: EnvName, cassie: &CassieOptions) -> rl_core::Result<()> {
    let mut checkpoint = rl_core::checkpoint::PolicyCheckpoint::load(path)?;
    let model_fnv1a = match &cassie.model {
        Some(model) => Some(fnv1a(&std::fs::read(model).map_err(|source| {
            rl_core::RlError::Io {
                path: model.display().to_string(),
                source,
            }
        })?)),
        None => None,
    };
    let trained_on = TrainedOn {
        name: env,
        action_space: (env == EnvName::CassieStand).then_some(cassie.action_space),
        model: cassie.model.clone(),
        model_fnv1a,
    };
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
    let env = flags.env.unwrap_or(t.name);
    let cassie = CassieOptions {
        action_space: flags.action_space.or(t.action_space).unwrap_or_default(),
        model: flags.model.clone().or(t.model),
    };
    if let (Some(model), Some(expected)) = (&cassie.model, &t.model_fnv1a)
        && flags.model.is_none()
        && std::fs::read(model).is_ok_and(|bytes| fnv1a(&bytes) != *expected)
    {
        eprintln!(
            "warning: {} changed since {} was trained on it",
            model.display(),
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

#[derive(Subcommand)]
enum Command {
    /// Train one agent and print rllab-style statistics per iteration.
    Train {
        #[arg(long, value_enum, default_value = "trpo")]
        algo: Algorithm,
        #[command(flatten)]
        env: EnvArgs,
        /// Env-step budget [default: the config's, else 100000].
        #[arg(long)]
        steps: Option<usize>,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Where to save the trained policy (JSON).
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
        /// written as it goes), policy.json, curves.svg and for Cassie stance.svg
        /// [default: runs/<env>-<algo>-seed<seed>-<unix time>].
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
    },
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
    /// Draw one episode of cassie-stand as a stick-figure filmstrip (SVG): a saved policy's
    /// mean action, or the scripted standing controller without --checkpoint.
    Render {
        /// The checkpoint written by `train --save` (omit for the scripted controller).
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        #[command(flatten)]
        env: EnvArgs,
        /// Seed of the episode's reset.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// A frame every this many control steps (5 ms each).
        #[arg(long, default_value_t = 100)]
        every: usize,
        /// The SVG file to write.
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
        /// The CSV file to write (rewritten after every finished run).
        #[arg(long, default_value = "results/curves.csv")]
        out: PathBuf,
        /// Save each run's final policy as DIR/<algo>-seed<seed>.json.
        #[arg(long)]
        save_dir: Option<PathBuf>,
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
    if let Err(e) = cassie_rl::sampling::check_mpi_launch(matches!(command, Command::Train { .. }))
    {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    if matches!(command, Command::Train { .. } | Command::Compare { .. })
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
        Command::Train {
            algo,
            env,
            steps,
            seed,
            save,
            config,
            print_config,
            run_dir,
            force,
            threads,
            set,
        } => {
            let mut config = load_config(config.as_deref(), env.env.is_none())?;
            apply_sets(&mut config, &set)?;
            let (env, cassie) = env.resolve(&config);
            let steps = resolve_steps(steps, &config)?;
            let threads = resolve_threads(threads, &config)?;
            let d = cassie_rl::experiment::env_defaults(env);
            let mut resolved = config.resolved_json(d.trpo, d.reinforce, d.baseline)?;
            resolved["env"] = serde_json::json!({
                "name": env,
                "action_space": cassie.action_space,
                "model": cassie.model,
            });
            resolved["steps"] = steps.into();
            resolved["threads"] = threads.into();
            let resolved = serde_json::to_string_pretty(&resolved).expect("JSON prints");
            if print_config {
                println!("{resolved}");
                return Ok(());
            }
            let run_dir = run_dir.unwrap_or_else(|| default_run_dir(env, algo, seed));
            #[cfg(feature = "mpi")]
            if cassie_rl::mpi_run::join(env, &cassie, &resolved, &run_dir)? {
                return Ok(()); // a worker rank: it served rank 0's paths until the run ended
            }
            prepare_run_dir(&run_dir, force)?;
            write_file(&run_dir.join("config.json"), resolved.as_bytes())?;
            let command_line: Vec<String> = std::env::args().collect();
            write_file(
                &run_dir.join("command.txt"),
                format!("{}\n", command_line.join(" ")).as_bytes(),
            )?;
            let progress_path = run_dir.join("progress.csv");
            let mut progress = ProgressCsv::create(&progress_path)?;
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
            };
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
            if let Some(path) = &save {
                ensure_writable(path)?;
            }
            say!("training {algo:?} on {env:?}{variant}, seed {seed}, {steps} env steps");
            let bar = progress_bar(steps);
            let (curve, agent) = run(&spec, |p| {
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
                    bar.suspend(|| say!(
                        "     eval: mean deterministic return over 10 episodes {:.2}, full length {:.0}%{}",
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
                    ));
                }
            })?;
            bar.finish_and_clear();
            let last = curve.last().expect("at least one iteration");
            say!(
                "{}: {} env steps in {:.1}s ({:.0} steps/s), final eval return {:.2}",
                if cassie_rl::interrupt::requested() {
                    "interrupted"
                } else {
                    "done"
                },
                last.stats.total_env_steps,
                last.stats.wall_time,
                last.stats.total_env_steps as f64 / last.stats.wall_time,
                last.eval_return
            );
            progress.finish()?;
            let policy_path = run_dir.join("policy.json");
            agent.save(&policy_path)?;
            stamp_env(&policy_path, env, &cassie)?;
            if let Some(path) = save {
                agent.save(&path)?;
                stamp_env(&path, env, &cassie)?;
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
                        action_space: Some(cassie.action_space),
                        model: cassie.model.clone(),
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
        }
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
            config,
            threads,
            set,
            resume,
        } => {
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
            let mut config = load_config(config.as_deref(), false)?;
            apply_sets(&mut config, &set)?;
            let (env, cassie) = env.resolve(&config);
            let steps = resolve_steps(steps, &config)?;
            let threads = resolve_threads(threads, &config)?;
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
                    };
                    let (curve, agent) = run(&spec, |p| {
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
                    })?;
                    points.extend(curve);
                    write_csv(&out, &points)?;
                    if let Some(dir) = &save_dir {
                        let path =
                            dir.join(format!("{algorithm:?}-seed{seed}.json").to_lowercase());
                        ensure_writable(&path)?;
                        agent.save(&path)?;
                        stamp_env(&path, env, &cassie)?;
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

/// `progress.csv`, one row per iteration, flushed as it goes (an interrupted run keeps the
/// rows it finished). The first write error is kept and reported by `finish`.
struct ProgressCsv {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    error: Option<std::io::Error>,
}

impl ProgressCsv {
    fn create(path: &std::path::Path) -> rl_core::Result<Self> {
        use std::io::Write;
        let io = |source| rl_core::RlError::Io {
            path: path.display().to_string(),
            source,
        };
        let mut file = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        file.write_all(CSV_HEADER.as_bytes()).map_err(io)?;
        file.flush().map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            error: None,
        })
    }

    fn append(&mut self, point: &CurvePoint) {
        use std::io::Write;
        if self.error.is_none()
            && let Err(e) = self
                .file
                .write_all(csv_line(point).as_bytes())
                .and_then(|()| self.file.flush())
        {
            self.error = Some(e);
        }
    }

    fn finish(self) -> rl_core::Result<()> {
        match self.error {
            Some(source) => Err(rl_core::RlError::Io {
                path: self.path.display().to_string(),
                source,
            }),
            None => Ok(()),
        }
    }
}

/// The columns of `progress.csv` and of `compare`'s curves: rllab's names for the iteration
/// statistics, then the evaluation's.
const CSV_HEADER: &str = "algorithm,env,seed,Iteration,TotalEnvSteps,WallTime,AverageReturn,StdReturn,MaxReturn,MinReturn,NumTrajs,AveragePolicyStd,Entropy,MeanKL,ExplainedVariance,LineSearchSteps,StepAccepted,EvalReturn,EvalFullLength,EvalHeightError,EvalStands,TimeSampling,TimeBaseline,TimeUpdate,TimeEvaluation,ItrTime\n";

fn csv_line(p: &CurvePoint) -> String {
    let s = &p.stats;
    format!(
        "{:?},{:?},{},{},{},{:.3},{:.4},{:.4},{:.4},{:.4},{},{:.5},{:.5},{:.6},{:.4},{},{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4}\n",
        p.algorithm,
        p.env,
        p.seed,
        s.iteration,
        s.total_env_steps,
        s.wall_time,
        s.average_return,
        s.std_return,
        s.max_return,
        s.min_return,
        s.num_trajs,
        s.average_policy_std,
        s.entropy,
        s.mean_kl,
        s.explained_variance,
        s.line_search_steps,
        s.step_accepted,
        optional(p.eval_return),
        optional(p.eval_full_length_fraction),
        optional(p.eval_height_error),
        if p.eval_return.is_finite() {
            p.eval_stands.to_string()
        } else {
            String::new()
        },
        s.times.time_sampling,
        s.times.time_baseline,
        s.times.time_update,
        p.time_evaluation,
        s.times.itr_time,
    )
}

/// Reads the rows of a CSV written by [`write_csv`] or `progress.csv` (the columns are found
/// by name, so files from before a column was added still read).
fn read_csv(path: &std::path::Path) -> rl_core::Result<Vec<CurvePoint>> {
    let name = path.display().to_string();
    let bad = |msg: String| rl_core::RlError::InvalidConfig(format!("{name}: {msg}"));
    let text = std::fs::read_to_string(path).map_err(|source| rl_core::RlError::Io {
        path: name.clone(),
        source,
    })?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| bad("empty file".into()))?
        .split(',')
        .collect();
    let col = |n: &str| header.iter().position(|h| *h == n);
    let need = |n: &str| col(n).ok_or_else(|| bad(format!("no column {n}")));
    let (algo, env_c, seed_c, it, steps, wall, ret) = (
        need("algorithm")?,
        need("env")?,
        need("seed")?,
        need("Iteration")?,
        need("TotalEnvSteps")?,
        need("WallTime")?,
        need("AverageReturn")?,
    );
    let mut points = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let get = |c: Option<usize>| -> f64 {
            c.and_then(|c| f.get(c))
                .and_then(|v| v.parse().ok())
                .unwrap_or(f64::NAN)
        };
        let row = |msg: &str| bad(format!("row {}: {msg}", n + 2));
        let algorithm = match f.get(algo).copied() {
            Some("Trpo") => Algorithm::Trpo,
            Some("Reinforce") => Algorithm::Reinforce,
            _ => return Err(row("unknown algorithm")),
        };
        let env = match f.get(env_c).copied() {
            Some("Pendulum") => EnvName::Pendulum,
            Some("PointMass") => EnvName::PointMass,
            Some("CassieStand") => EnvName::CassieStand,
            _ => return Err(row("unknown env")),
        };
        let int = |c: usize| {
            f.get(c)
                .and_then(|v| v.parse::<usize>().ok())
                .ok_or_else(|| row("not a number"))
        };
        let stats = cassie_rl::algos::IterationStats {
            iteration: int(it)?,
            average_return: get(Some(ret)),
            std_return: get(col("StdReturn")),
            max_return: get(col("MaxReturn")),
            min_return: get(col("MinReturn")),
            average_discounted_return: f64::NAN,
            num_trajs: col("NumTrajs").map_or(Ok(0), int)?,
            average_policy_std: get(col("AveragePolicyStd")),
            entropy: get(col("Entropy")),
            mean_kl: get(col("MeanKL")),
            explained_variance: get(col("ExplainedVariance")),
            line_search_steps: col("LineSearchSteps").map_or(Ok(0), int)?,
            step_accepted: col("StepAccepted").and_then(|c| f.get(c)) == Some(&"true"),
            total_env_steps: int(steps)?,
            wall_time: get(Some(wall)),
            times: cassie_rl::algos::IterationTimes {
                time_sampling: get(col("TimeSampling")),
                time_baseline: get(col("TimeBaseline")),
                time_update: get(col("TimeUpdate")),
                itr_time: get(col("ItrTime")),
            },
        };
        points.push(CurvePoint {
            algorithm,
            env,
            seed: int(seed_c)? as u64,
            stats,
            eval_return: get(col("EvalReturn")),
            time_evaluation: get(col("TimeEvaluation")),
            eval_full_length_fraction: get(col("EvalFullLength")),
            eval_height_error: get(col("EvalHeightError")),
            eval_stands: col("EvalStands").and_then(|c| f.get(c)) == Some(&"true"),
        });
    }
    Ok(points)
}

/// Writes every point to `path`, atomically (a temporary file renamed over it).
fn write_csv(path: &std::path::Path, points: &[CurvePoint]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut text = String::from(CSV_HEADER);
    for p in points {
        text.push_str(&csv_line(p));
    }
    rl_core::checkpoint::write_atomically(path, text.as_bytes())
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

/// A value for the CSV: empty when NaN (not measured).
fn optional(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        String::new()
    }
}
