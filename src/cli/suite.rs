//! `suite`: the Cassie benchmark suite. Every task x algorithm x seed, each task a `compare`
//! into its own folder of one suite directory, then the suite table (suite.md) from their
//! curves. Resumable as `compare` is: `--resume` keeps every run that finished, goes on with
//! a run stopped midway from its last checkpoint and runs the rest (runs are deterministic,
//! so the table is the one an uninterrupted suite writes).

use std::path::PathBuf;

use clap::Args;
use rl_runner::config::RunConfig;
use rl_runner::{Algorithm, EnvCatalog};

use rl_runner::run_dir::RunDirectory;

use super::args::positive;
use super::args::{EnvArgs, command_line, default_dir};
use super::compare::{CompareArgs, compare_config};
use super::output::say;
use super::presets::{PRESETS, QUICK_SETS, QUICK_STEPS};

type CliResult = Result<(), Box<dyn std::error::Error>>;

/// A task of the suite: a name and the preset (built into the binary) it trains on.
pub struct SuiteTask {
    /// Its name for `--tasks` and its folder.
    pub name: &'static str,
    /// What it is, for `--list`.
    pub about: &'static str,
    /// The built-in preset it trains on ([`super::presets::PRESETS`]).
    pub preset: &'static str,
}

/// The suite's tasks, easy to hard.
pub const TASKS: [SuiteTask; 5] = [
    SuiteTask {
        name: "stand-operational-space",
        about: "cassie-stand, operational-space actions, the tuned preset",
        preset: "cassie-operational-space-tuned.json",
    },
    SuiteTask {
        name: "stand-pushed",
        about: "cassie-stand, operational space, random pushes during training and evaluation",
        preset: "cassie-operational-space-pushed.json",
    },
    SuiteTask {
        name: "stand-torque",
        about: "cassie-stand, torque actions, the tuned preset",
        preset: "cassie-torque-tuned.json",
    },
    SuiteTask {
        name: "stand-torque-pushed",
        about: "cassie-stand, torque actions, random pushes during training and evaluation",
        preset: "cassie-torque-pushed.json",
    },
    SuiteTask {
        name: "walk",
        about: "cassie-walk, torque actions, commanded speeds 0.3-1.0 m/s, its presets",
        preset: "cassie-walk.json",
    },
];

/// `suite`'s flags.
#[derive(Args)]
pub struct SuiteArgs {
    /// The tasks, comma-separated [default: all; `cassie-rl suite --list` names them].
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    pub tasks: Vec<String>,
    /// The algorithms, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', num_args = 1.., default_value = "reinforce,trpo,ppo")]
    pub algos: Vec<Algorithm>,
    /// The seeds, comma-separated.
    #[arg(long, value_delimiter = ',', num_args = 1.., default_value = "0,1,2")]
    pub seeds: Vec<u64>,
    /// Env steps per run [default: each task's preset].
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub budget: Option<u64>,
    /// The suite directory: one folder per task (a `compare` run directory) and suite.md
    /// [default: runs/suite-<unix time>].
    #[arg(long)]
    pub run_dir: Option<PathBuf>,
    /// Continue a stopped suite in --run-dir with the same flags: finished runs are kept.
    #[arg(long, requires = "run_dir")]
    pub resume: bool,
    /// A smoke test of the whole suite in seconds: tiny batches and budgets (see the docs;
    /// the numbers mean nothing).
    #[arg(long)]
    pub quick: bool,
    /// Sampler threads per run [default: one per core]; any number gives the same runs.
    #[arg(long, value_parser = positive, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// List the tasks and exit.
    #[arg(long)]
    pub list: bool,
}

/// `suite`.
pub fn suite(args: SuiteArgs, catalog: &EnvCatalog) -> CliResult {
    if args.list {
        for t in &TASKS {
            say!("{:<26} {} ({})", t.name, t.about, t.preset);
        }
        return Ok(());
    }
    let tasks = chosen_tasks(&args.tasks)?;
    let dir = args.run_dir.clone().unwrap_or_else(|| default_dir("suite"));
    let suite_dir = if args.resume && dir.is_dir() {
        RunDirectory::existing(&dir)
    } else if dir.read_dir().is_ok_and(|mut d| d.next().is_some()) {
        return Err(rl_core::RlError::InvalidConfig(format!(
            "suite: {} is not empty; continue that suite with --resume (and the same flags), or give another --run-dir",
            dir.display()
        ))
        .into());
    } else {
        RunDirectory::create(&dir, false)?
    };
    suite_dir.record_command(&command_line(), args.resume)?;
    let mut rows = Vec::new();
    for task in tasks {
        say!("\n== {}: {} ==", task.name, task.about);
        let task_dir = dir.join(task.name);
        let config = RunConfig::from_embedded(&PRESETS, task.preset)?;
        let compare = CompareArgs {
            env: EnvArgs::default(),
            algos: args.algos.clone(),
            seeds: args.seeds.clone(),
            steps: if args.quick {
                Some(QUICK_STEPS)
            } else {
                args.budget
            },
            eval_every: args.quick.then_some(1),
            eval_episodes: args.quick.then_some(1),
            out: None,
            save_dir: None,
            run_dir: Some(task_dir.clone()),
            force: false,
            config: None,
            threads: args.threads,
            set: if args.quick {
                QUICK_SETS.iter().map(|s| (*s).to_string()).collect()
            } else {
                Vec::new()
            },
            resume: args.resume && task_dir.is_dir(),
        };
        compare_config(compare, config, catalog)?;
        if super::interrupt::requested() {
            say!(
                "\ninterrupted: finished runs are kept; continue with `cassie-rl suite --resume --run-dir {}` and the same flags",
                dir.display()
            );
            return Ok(());
        }
        let points = rl_runner::progress::read_csv(&task_dir.join("curves.csv"), "")?;
        rows.extend(rl_runner::suite::rows(task.name, &points));
    }
    let table = rl_runner::suite::markdown(&rows);
    let text = format!(
        "# Suite\n\nAlgorithms {}, seeds {:?}{}; each task's curves, figures and policies in its folder.\n\n{table}",
        args.algos
            .iter()
            .map(|a| a.name())
            .collect::<Vec<_>>()
            .join(", "),
        args.seeds,
        if args.quick {
            " (--quick: a smoke test, not a result)"
        } else {
            ""
        },
    );
    let path = dir.join("suite.md");
    rl_runner::run_dir::write_file(&path, text.as_bytes())?;
    say!("\n{table}\nsuite table written to {}", path.display());
    Ok(())
}

/// The tasks named (all for none), or an error naming the unknown one.
fn chosen_tasks(names: &[String]) -> rl_core::Result<Vec<&'static SuiteTask>> {
    if names.is_empty() {
        return Ok(TASKS.iter().collect());
    }
    names
        .iter()
        .map(|name| {
            TASKS.iter().find(|t| t.name == name).ok_or_else(|| {
                rl_core::RlError::InvalidConfig(format!(
                    "--tasks: no suite task {name:?} (the tasks: {})",
                    TASKS.iter().map(|t| t.name).collect::<Vec<_>>().join(", ")
                ))
            })
        })
        .collect()
}
