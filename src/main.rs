//! The `cassie-rl` command line: train an agent, compare algorithms over seeds, evaluate,
//! render and plot. It parses, calls the runner (`rl_runner`) and prints; the commands are
//! in `cli/`, one file each.

mod cli;

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use cli::args::{EnvArgs, EvalThreadsArgs, PerturbationArgs};
use cli::output::say;
use rl_runner::EnvCatalog;
use rl_runner::evaluation::EvalActions;

#[derive(Parser)]
#[command(
    version = cli::build::BUILD,
    about = "Policy-gradient RL (REINFORCE, TRPO, PPO) on burn"
)]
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
    /// Train one agent and print rllab-style statistics per iteration, into a run directory
    /// (checkpointed as it goes; `--resume RUN_DIR` continues a stopped run).
    Train(cli::train::TrainArgs),
    /// Evaluate a saved policy with its mean action (`--sampled`: with its exploring noise).
    Evaluate {
        /// A policy written by `train` (a run's policy.json) or `train --save`; it records
        /// the env it was trained on, so the env flags are needed only to evaluate it
        /// elsewhere.
        #[arg(long)]
        checkpoint: PathBuf,
        #[command(flatten)]
        env: EnvArgs,
        #[arg(long, default_value_t = 10, value_parser = cli::args::positive, allow_negative_numbers = true)]
        episodes: u64,
        /// Seed of the first episode's reset (then seed + 1, ...).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Sample the actions as in training (the policy's noise, seeded per episode from
        /// its reset seed) instead of taking the mean: the exploring policy's episodes.
        #[arg(long)]
        sampled: bool,
        #[command(flatten)]
        perturbation: PerturbationArgs,
        #[command(flatten)]
        threads: EvalThreadsArgs,
    },
    /// Draw one episode as a stick figure: a saved policy's mean action on the env it was
    /// trained on, or the env's scripted controller (`--env`, no --checkpoint). Writes a
    /// filmstrip (OUT, SVG, and OUT with .png) and an animation (OUT with .anim.svg, which a
    /// browser plays).
    Render {
        /// The policy (a run's policy.json or `train --save`'s file); it records its env.
        #[arg(long)]
        checkpoint: Option<PathBuf>,
        #[command(flatten)]
        env: EnvArgs,
        /// Seed of the episode's reset.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// A filmstrip frame every this many control steps (Cassie: 5 ms each; pendulum:
        /// 50 ms).
        #[arg(long, default_value_t = 100, value_parser = cli::args::positive, allow_negative_numbers = true)]
        every: u64,
        /// The filmstrip to write (SVG; the PNG and the animation go beside it).
        #[arg(long, default_value = "results/stance.svg")]
        out: PathBuf,
        #[command(flatten)]
        perturbation: PerturbationArgs,
    },
    /// Draw learning curves from CSV files written by `compare` (curves.csv) or `train`
    /// (progress.csv): the evaluation curves (OUT.svg), the study's figures (OUT.study.svg)
    /// and the summary table (OUT.summary.md). Runs of one algorithm and seed from several
    /// directories are told apart by their directory.
    Plot {
        /// The CSV files (pooled: e.g. one run directory per algorithm).
        #[arg(long, num_args = 1.., required = true)]
        csv: Vec<PathBuf>,
        /// The plot to write (.svg); the study's figures go beside it as .study.svg.
        #[arg(long)]
        out: PathBuf,
        /// The plots' title.
        #[arg(long, default_value = "learning curves")]
        title: String,
    },
    /// Robustness of a saved policy on an env with perturbations (cassie-stand): survival
    /// from resets with 1x, 10x and 100x the reset noise, and the largest push it survives
    /// in 9 of 10 episodes.
    Robustness {
        /// The policy written by `train` (policy.json) or `train --save`, or a run's
        /// checkpoint.json (its latest policy).
        #[arg(long)]
        checkpoint: PathBuf,
        #[command(flatten)]
        env: EnvArgs,
        #[arg(long, default_value_t = 10, value_parser = cli::args::positive, allow_negative_numbers = true)]
        episodes: u64,
        /// Seed of the first episode's reset (then seed + 1, ...).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The control step at which the push comes.
        #[arg(long, default_value_t = 200)]
        push_step: usize,
        /// The largest impulse tried (N s), in both directions.
        #[arg(long, default_value_t = 60.0)]
        max_impulse: f64,
        /// The impulse increment (N s).
        #[arg(long, default_value_t = 2.0)]
        impulse_step: f64,
        #[command(flatten)]
        threads: EvalThreadsArgs,
    },
    /// A saved policy evaluated at several values of one numeric env option, e.g.
    /// cassie-walk's speed against its command: `sweep --checkpoint policy.json --option
    /// command --values 0.3,0.5,0.7,1.0 --metric ForwardSpeed --diagonal --out speeds.svg`.
    Sweep {
        /// The policy written by `train` (policy.json) or `train --save`, or a run's
        /// checkpoint.json (its latest policy).
        #[arg(long)]
        checkpoint: PathBuf,
        #[command(flatten)]
        env: EnvArgs,
        /// The env option swept (a key of the config's `env` section).
        #[arg(long)]
        option: String,
        /// Its values, comma-separated.
        #[arg(long, value_delimiter = ',', num_args = 1.., required = true, allow_negative_numbers = true)]
        values: Vec<f64>,
        #[arg(long, default_value_t = 10, value_parser = cli::args::positive, allow_negative_numbers = true)]
        episodes: u64,
        /// Seed of the first episode's reset at each value (then seed + 1, ...).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The metric drawn against the option (with --out).
        #[arg(long, default_value = "ForwardSpeed")]
        metric: String,
        /// Draw the diagonal y = x (the metric should equal the option).
        #[arg(long)]
        diagonal: bool,
        /// Write the figure here (SVG, with a PNG beside it).
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        threads: EvalThreadsArgs,
    },
    /// Train each algorithm on several seeds and write the learning curves as CSV, with
    /// figures and a summary.
    Compare(cli::compare::CompareArgs),
    /// The Cassie benchmark suite: every task x algorithm x seed into one resumable
    /// directory (a `compare` per task), and the suite table (suite.md): success over seeds,
    /// env steps and wall time to first success, final evaluation and its metrics.
    Suite(cli::suite::SuiteArgs),
    /// Rerun the experiments behind docs/results.md from the built-in presets and write each
    /// one's tables and figure into docs/results/, stamped with machine, build and date.
    Results(cli::results::ResultsArgs),
    /// List the envs of the catalog.
    Envs,
}

/// The command line, or exit: help and version as clap prints them, a bad argument as one
/// line naming it.
fn parse() -> Cli {
    use clap::error::ErrorKind;
    match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            e.exit()
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        Err(e) => {
            let text = e.to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error: bad arguments"));
            std::process::exit(2);
        }
    }
}

fn main() {
    let cli = parse();
    if cli.quiet {
        cli::output::silence();
    }
    let Some(command) = cli.command else {
        use clap::CommandFactory;
        let _ = Cli::command().print_help();
        return;
    };
    if let Err(e) = rl_runner::sampling::check_mpi_launch(matches!(command, Command::Train(_))) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    if matches!(
        command,
        Command::Train(_) | Command::Compare(_) | Command::Suite(_) | Command::Results(_)
    ) && let Err(e) = cli::interrupt::install()
    {
        eprintln!("warning: {e}");
    }
    if let Err(e) = execute(command, &EnvCatalog::builtin()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    if cli::interrupt::requested() {
        eprintln!("interrupted: what ran so far is saved");
        std::process::exit(130);
    }
}

fn execute(command: Command, catalog: &EnvCatalog) -> Result<(), Box<dyn std::error::Error>> {
    let count = |n: u64| usize::try_from(n).unwrap_or(usize::MAX);
    match command {
        Command::Train(args) => cli::train::train(args, catalog)?,
        Command::Compare(args) => cli::compare::compare(args, catalog)?,
        Command::Suite(args) => cli::suite::suite(args, catalog)?,
        Command::Results(args) => cli::results::results(args, catalog)?,
        Command::Evaluate {
            checkpoint,
            env,
            episodes,
            seed,
            sampled,
            perturbation,
            threads,
        } => cli::evaluate::evaluate(
            catalog,
            &checkpoint,
            &env,
            (count(episodes), seed, threads.get()),
            if sampled {
                EvalActions::Sampled
            } else {
                EvalActions::Mean
            },
            &perturbation,
        )?,
        Command::Render {
            checkpoint,
            env,
            seed,
            every,
            out,
            perturbation,
        } => cli::render::render(
            catalog,
            &cli::render::RenderRequest {
                checkpoint: checkpoint.as_deref(),
                env: &env,
                seed,
                every: count(every),
                out: &out,
                perturbation: &perturbation,
            },
        )?,
        Command::Plot { csv, out, title } => cli::plot::command::plot(catalog, &csv, &out, &title)?,
        Command::Robustness {
            checkpoint,
            env,
            episodes,
            seed,
            push_step,
            max_impulse,
            impulse_step,
            threads,
        } => {
            let sweep = rl_runner::robustness::Sweep {
                episodes: count(episodes),
                seed,
                noise_scales: rl_runner::robustness::NOISE_SCALES.to_vec(),
                push_step,
                max_impulse,
                impulse_step,
                threads: threads.get(),
            };
            cli::evaluate::robustness(catalog, &checkpoint, &env, &sweep)?;
        }
        Command::Sweep {
            checkpoint,
            env,
            option,
            values,
            episodes,
            seed,
            metric,
            diagonal,
            out,
            threads,
        } => {
            let sweep = rl_runner::option_sweep::OptionSweep {
                key: option,
                values,
                episodes: count(episodes),
                seed,
                threads: threads.get(),
            };
            let figure = out.as_deref().map(|out| (metric.as_str(), diagonal, out));
            cli::evaluate::sweep(catalog, &checkpoint, &env, &sweep, figure)?;
        }
        Command::Envs => {
            for entry in catalog.entries() {
                say!("{:<26} {}", entry.name(), entry.about());
            }
        }
    }
    Ok(())
}
