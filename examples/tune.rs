use rl_algos::{Trpo, TrpoConfig};
use rl_core::{MlpBaseline, MlpBaselineConfig, ConjugateGradientConfig, AdvantageConfig};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let (delta, batch, lam, gamma, damping, epochs) = (args[0], args[1] as usize, args[2], args[3], args[4], args[5] as usize);
    let mut finals = vec![];
    let base = args.get(6).copied().unwrap_or(0.0) as u64;
    for seed in base..base + 3 {
        let cfg = TrpoConfig { step_size: delta, batch_size: batch, advantage: AdvantageConfig { discount: gamma, gae_lambda: lam, normalize: true },
            optimizer: ConjugateGradientConfig { damping, ..Default::default() }, seed, ..TrpoConfig::pendulum() };
        let b = MlpBaseline::new(3, MlpBaselineConfig { epochs, ..Default::default() }, seed);
        let mut agent = Trpo::with_baseline(rl_envs::Pendulum::new, b, cfg).unwrap();
        let mut evals = vec![];
        while agent.total_env_steps() < 100_000 {
            agent.train_iteration().unwrap();
            if agent.total_env_steps() >= 60_000 { let r = agent.evaluate(10, 99).unwrap(); evals.push(r.iter().sum::<f64>() / 10.0); }
        }
        finals.push(*evals.last().unwrap());
        print!("seed {seed}: {:?}  ", evals.iter().map(|x| *x as i64).collect::<Vec<_>>());
    }
    println!("\nmean final {:.1}", finals.iter().sum::<f64>() / 3.0);
}
