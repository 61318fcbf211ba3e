//! The `cassie-rl` command line: train an agent, or compare algorithms over seeds.

use std::path::PathBuf;

use cassie_rl::experiment::{
    Algorithm, CassieOptions, CurvePoint, EnvName, Overrides, RunSpec, run,
};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(version, about = "Policy-gradient RL (REINFORCE, TRPO) on burn")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Train one agent and print rllab-style statistics per iteration.
    Train {
        #[arg(long, value_enum, default_value = "trpo")]
        algo: Algorithm,
        #[arg(long, value_enum, default_value = "pendulum")]
        env: EnvName,
        #[command(flatten)]
        cassie: CassieOptions,
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Where to save the trained policy (JSON).
        #[arg(long)]
        save: Option<PathBuf>,
        /// JSON file with {"trpo": TrpoConfig, "reinforce": ReinforceConfig} replacing the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Evaluate a saved policy with its mean action.
    Evaluate {
        /// The checkpoint written by `train --save`.
        #[arg(long)]
        checkpoint: PathBuf,
        #[arg(long, value_enum, default_value = "pendulum")]
        env: EnvName,
        #[command(flatten)]
        cassie: CassieOptions,
        #[arg(long, default_value_t = 10)]
        episodes: usize,
        /// Seed of the first episode's reset (then seed + 1, ...).
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Train each algorithm on several seeds and write the learning curves as CSV.
    Compare {
        #[arg(long, value_enum, default_value = "pendulum")]
        env: EnvName,
        #[command(flatten)]
        cassie: CassieOptions,
        #[arg(long, value_delimiter = ',', default_value = "trpo,reinforce")]
        algos: Vec<Algorithm>,
        #[arg(long, value_delimiter = ',', default_values_t = vec![0, 1, 2])]
        seeds: Vec<u64>,
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        /// Evaluate (mean action) every this many iterations.
        #[arg(long, default_value_t = 5)]
        eval_every: usize,
        /// Episodes per evaluation.
        #[arg(long, default_value_t = 10)]
        eval_episodes: usize,
        /// The CSV file to write.
        #[arg(long, default_value = "results/curves.csv")]
        out: PathBuf,
        /// JSON file with {"trpo": TrpoConfig, "reinforce": ReinforceConfig} replacing the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
    },
}

fn main() {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Train {
        algo: Algorithm::Trpo,
        env: EnvName::Pendulum,
        steps: 100_000,
        seed: 0,
        save: None,
        config: None,
        cassie: CassieOptions::default(),
    });
    if let Err(e) = execute(command) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn execute(command: Command) -> Result<(), Box<dyn std::error::Error>> {
    match command {
        Command::Train {
            algo,
            env,
            cassie,
            steps,
            seed,
            save,
            config,
        } => {
            let overrides = Overrides::load_optional(config.as_deref())?;
            let spec = RunSpec {
                algorithm: algo,
                env,
                seed,
                total_env_steps: steps,
                eval_every: 10,
                eval_episodes: 10,
                overrides,
                cassie,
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
            println!("training {algo:?} on {env:?}{variant}, seed {seed}, {steps} env steps");
            let (curve, agent) = run(&spec, |p| {
                println!("{}", p.stats);
                if p.eval_return.is_finite() {
                    println!(
                        "     eval: mean deterministic return over 10 episodes {:.2}",
                        p.eval_return
                    );
                }
            })?;
            let last = curve.last().expect("at least one iteration");
            println!(
                "done: {} env steps in {:.1}s ({:.0} steps/s), final eval return {:.2}",
                last.stats.total_env_steps,
                last.stats.wall_time,
                last.stats.total_env_steps as f64 / last.stats.wall_time,
                last.eval_return
            );
            if let Some(path) = save {
                agent.save(&path)?;
                println!("policy saved to {}", path.display());
            }
        }
        Command::Evaluate {
            checkpoint,
            env,
            cassie,
            episodes,
            seed,
        } => {
            let policy = cassie_rl::core::checkpoint::PolicyCheckpoint::load(&checkpoint)?
                .policy(&cassie_rl::core::tensor::cpu_device())?;
            let returns =
                cassie_rl::experiment::evaluate_policy(env, &cassie, &policy, episodes, seed)?;
            let mean = returns.iter().sum::<f64>() / returns.len().max(1) as f64;
            let std = (returns.iter().map(|r| (r - mean).powi(2)).sum::<f64>()
                / returns.len().max(1) as f64)
                .sqrt();
            println!(
                "{episodes} episodes: mean return {mean:.2}, std {std:.2}, min {:.2}, max {:.2}",
                returns.iter().copied().fold(f64::INFINITY, f64::min),
                returns.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            );
        }
        Command::Compare {
            env,
            cassie,
            algos,
            seeds,
            steps,
            eval_every,
            eval_episodes,
            out,
            config,
        } => {
            let overrides = Overrides::load_optional(config.as_deref())?;
            let mut points: Vec<CurvePoint> = Vec::new();
            for &algorithm in &algos {
                for &seed in &seeds {
                    let spec = RunSpec {
                        algorithm,
                        env,
                        seed,
                        total_env_steps: steps,
                        eval_every,
                        eval_episodes,
                        overrides: overrides.clone(),
                        cassie: cassie.clone(),
                    };
                    let (curve, _) = run(&spec, |p| {
                        if p.eval_return.is_finite() {
                            println!(
                                "{algorithm:?} seed {seed}: {:>7} steps {:>6.1}s train return {:>9.2} eval return {:>9.2}",
                                p.stats.total_env_steps,
                                p.stats.wall_time,
                                p.stats.average_return,
                                p.eval_return
                            );
                        }
                    })?;
                    points.extend(curve);
                }
            }
            write_csv(&out, &points)?;
            println!(
                "\nsummary (final mean deterministic return over {eval_episodes} episodes, {steps} env steps):"
            );
            for &algorithm in &algos {
                let finals: Vec<f64> = seeds
                    .iter()
                    .filter_map(|&s| {
                        points
                            .iter()
                            .rev()
                            .find(|p| p.algorithm == algorithm && p.seed == s)
                    })
                    .map(|p| p.eval_return)
                    .collect();
                let mean = finals.iter().sum::<f64>() / finals.len() as f64;
                println!("  {algorithm:?}: mean {mean:.2} over seeds {seeds:?}: {finals:.2?}");
            }
            println!("curves written to {}", out.display());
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
            println!("plot written to {}", svg.display());
        }
    }
    Ok(())
}

fn write_csv(path: &std::path::Path, points: &[CurvePoint]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut text = String::from(
        "algorithm,env,seed,Iteration,TotalEnvSteps,WallTime,AverageReturn,StdReturn,AveragePolicyStd,MeanKL,ExplainedVariance,StepAccepted,EvalReturn\n",
    );
    for p in points {
        let s = &p.stats;
        text.push_str(&format!(
            "{:?},{:?},{},{},{},{:.3},{:.4},{:.4},{:.5},{:.6},{:.4},{},{}\n",
            p.algorithm,
            p.env,
            p.seed,
            s.iteration,
            s.total_env_steps,
            s.wall_time,
            s.average_return,
            s.std_return,
            s.average_policy_std,
            s.mean_kl,
            s.explained_variance,
            s.step_accepted,
            if p.eval_return.is_finite() {
                format!("{:.4}", p.eval_return)
            } else {
                String::new()
            }
        ));
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(tmp, path)
}
