//! The `cassie-rl` command line: train an agent, or compare algorithms over seeds.

use std::path::PathBuf;

use cassie_rl::experiment::{Algorithm, CurvePoint, EnvName, RunSpec, run};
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
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Where to save the trained policy (JSON).
        #[arg(long)]
        save: Option<PathBuf>,
    },
    /// Train each algorithm on several seeds and write the learning curves as CSV.
    Compare {
        #[arg(long, value_enum, default_value = "pendulum")]
        env: EnvName,
        #[arg(long, value_delimiter = ',', default_value = "trpo,reinforce")]
        algos: Vec<Algorithm>,
        #[arg(long, value_delimiter = ',', default_values_t = vec![0, 1, 2])]
        seeds: Vec<u64>,
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        /// Evaluate (10 mean-action episodes) every this many iterations.
        #[arg(long, default_value_t = 5)]
        eval_every: usize,
        /// The CSV file to write.
        #[arg(long, default_value = "results/curves.csv")]
        out: PathBuf,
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
    });
    if let Err(e) = execute(command) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn execute(command: Command) -> Result<(), Box<dyn std::error::Error>> {
    match command {
        Command::Train { algo, env, steps, seed, save } => {
            let spec = RunSpec { algorithm: algo, env, seed, total_env_steps: steps, eval_every: 10, eval_episodes: 10 };
            println!("training {algo:?} on {env:?}, seed {seed}, {steps} env steps");
            let (curve, agent) = run(&spec, |p| {
                println!("{}", p.stats);
                if p.eval_return.is_finite() {
                    println!("     eval: mean deterministic return over 10 episodes {:.2}", p.eval_return);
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
        Command::Compare { env, algos, seeds, steps, eval_every, out } => {
            let mut points: Vec<CurvePoint> = Vec::new();
            for &algorithm in &algos {
                for &seed in &seeds {
                    let spec = RunSpec { algorithm, env, seed, total_env_steps: steps, eval_every, eval_episodes: 10 };
                    let (curve, _) = run(&spec, |p| {
                        if p.eval_return.is_finite() {
                            println!(
                                "{algorithm:?} seed {seed}: {:>7} steps {:>6.1}s train return {:>9.2} eval return {:>9.2}",
                                p.stats.total_env_steps, p.stats.wall_time, p.stats.average_return, p.eval_return
                            );
                        }
                    })?;
                    points.extend(curve);
                }
            }
            write_csv(&out, &points)?;
            println!("\nsummary (final mean deterministic return over 10 episodes, {steps} env steps):");
            for &algorithm in &algos {
                let finals: Vec<f64> = seeds
                    .iter()
                    .filter_map(|&s| points.iter().rev().find(|p| p.algorithm == algorithm && p.seed == s))
                    .map(|p| p.eval_return)
                    .collect();
                let mean = finals.iter().sum::<f64>() / finals.len() as f64;
                println!("  {algorithm:?}: mean {mean:.2} over seeds {seeds:?}: {finals:.2?}");
            }
            println!("curves written to {}", out.display());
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
            p.algorithm, p.env, p.seed, s.iteration, s.total_env_steps, s.wall_time, s.average_return, s.std_return,
            s.average_policy_std, s.mean_kl, s.explained_variance, s.step_accepted,
            if p.eval_return.is_finite() { format!("{:.4}", p.eval_return) } else { String::new() }
        ));
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(tmp, path)
}
