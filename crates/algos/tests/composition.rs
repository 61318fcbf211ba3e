//! The pieces compose: a policy, a baseline and a sampler written here, through the public
//! API only, plug into TRPO and REINFORCE, which train them on the point mass (whose optimal
//! policy is linear, so a linear Gaussian policy can learn it).

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use burn::module::{Module, Param};
use burn::prelude::*;
use rl_algos::{Agent, Reinforce, ReinforceConfig, Trpo, TrpoConfig};
use rl_core::checkpoint::SavePolicy;
use rl_core::tensor::{autodiff_device, to_vec_f32, to_vec_f64, vector_f64};
use rl_core::{
    Actor, Baseline, Batch, ConjugateGradientConfig, ConjugateGradientOptimizer, DiagGaussian,
    FirstOrderOptimizer, FisherVectorProduct, Path, Policy, Result, Sampler, SerialSampler,
};
use rl_envs::PointMass;

/// `a ~ N(W s + b, diag(exp(log_std))^2)`.
#[derive(Module, Debug)]
struct LinearGaussian {
    weight: Param<Tensor<2>>, // [observations, actions]
    bias: Param<Tensor<1>>,
    log_std: Param<Tensor<1>>,
}

impl LinearGaussian {
    fn new(od: usize, ad: usize) -> Self {
        let device = autodiff_device();
        Self {
            weight: Param::from_tensor(Tensor::zeros([od, ad], &device)),
            bias: Param::from_tensor(Tensor::zeros([ad], &device)),
            log_std: Param::from_tensor(vector_f64(&vec![0.0; ad], &device)),
        }
    }
    fn dims(&self) -> [usize; 2] {
        self.weight.val().dims()
    }
}

/// Its host-side copy.
#[derive(serde::Serialize, serde::Deserialize)]
struct LinearActor {
    weight: Vec<f32>,
    bias: Vec<f32>,
    log_std: Vec<f32>,
}

impl Actor for LinearActor {
    fn observation_dim(&self) -> usize {
        self.weight.len() / self.bias.len()
    }
    fn action_dim(&self) -> usize {
        self.bias.len()
    }
    fn mean_and_log_std(&self, observation: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let ad = self.bias.len();
        let mut mean = self.bias.clone();
        for (x, row) in observation.iter().zip(self.weight.chunks_exact(ad)) {
            for (m, w) in mean.iter_mut().zip(row) {
                *m += x * w;
            }
        }
        (mean, self.log_std.clone())
    }
}

impl Policy for LinearGaussian {
    type Actor = LinearActor;
    fn actor(&self) -> LinearActor {
        LinearActor {
            weight: to_vec_f32(self.weight.val()),
            bias: to_vec_f32(self.bias.val()),
            log_std: to_vec_f32(self.log_std.val()),
        }
    }
    fn observation_dim(&self) -> usize {
        self.dims()[0]
    }
    fn action_dim(&self) -> usize {
        self.dims()[1]
    }
    fn device(&self) -> Device {
        self.weight.val().device()
    }
    fn distribution(&self, observations: Tensor<2>) -> DiagGaussian {
        let ad = self.action_dim();
        DiagGaussian {
            mean: observations.matmul(self.weight.val()) + self.bias.val().reshape([1, ad]),
            log_std: self.log_std.val().reshape([1, ad]),
        }
    }
    fn with_flat_params(self, params: &[f64]) -> Result<Self> {
        rl_core::flat::with_flat_params(self, params)
    }
}

impl FisherVectorProduct for LinearGaussian {
    /// Analytic: the mean is linear in (W, b), so `J v = s dW + db` per row, and
    /// `F v = (1/N) J^T diag(exp(-2 log_std)) J v`; the log-std block is `2 v`.
    fn fisher_vector_product(&self, observations: Tensor<2>, v: &[f64]) -> Vec<f64> {
        let [od, ad] = self.dims();
        let n = observations.dims()[0];
        let obs = to_vec_f64(observations);
        let inv_var: Vec<f64> = to_vec_f64(self.log_std.val())
            .iter()
            .map(|l| (-2.0 * l).exp())
            .collect();
        let (dw, rest) = v.split_at(od * ad);
        let (db, dlog) = rest.split_at(ad);
        let mut out = vec![0.0; v.len()];
        for s in obs.chunks_exact(od) {
            for j in 0..ad {
                let jv = db[j] + (0..od).map(|i| s[i] * dw[i * ad + j]).sum::<f64>();
                let u = inv_var[j] * jv / n as f64;
                for i in 0..od {
                    out[i * ad + j] += s[i] * u;
                }
                out[od * ad + j] += u;
            }
        }
        for (o, d) in out[od * ad + ad..].iter_mut().zip(dlog) {
            *o = 2.0 * d;
        }
        out
    }
}

impl SavePolicy for LinearGaussian {
    fn save_checkpoint(&self, _: &str, _: usize, _: usize, path: &std::path::Path) -> Result<()> {
        let json = serde_json_like(&self.flat_params());
        std::fs::write(path, json).map_err(|source| rl_core::RlError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

fn serde_json_like(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
    format!("[{}]", items.join(","))
}

/// `V(s) = c`: the mean value target of the last batch.
#[derive(Default)]
struct MeanTarget(f64);

impl Baseline for MeanTarget {
    fn predict(&self, path: &Path) -> Vec<f64> {
        vec![self.0; path.len() + 1]
    }
    fn fit(&mut self, _: &Batch, targets: &[Vec<f64>]) -> Result<()> {
        let all: Vec<f64> = targets.iter().flatten().copied().collect();
        self.0 = all.iter().sum::<f64>() / all.len().max(1) as f64;
        Ok(())
    }
}

/// A serial sampler that counts the batches it was asked for.
struct Counting<S> {
    inner: S,
    batches: Arc<AtomicUsize>,
}

impl<S: Sampler> Sampler for Counting<S> {
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch> {
        self.batches.fetch_add(1, Ordering::Relaxed);
        self.inner.obtain_samples(policy, batch_size)
    }
    fn max_path_length(&self) -> usize {
        self.inner.max_path_length()
    }
    fn paths_started(&self) -> u64 {
        self.inner.paths_started()
    }
    fn set_training_env_steps(&mut self, env_steps: usize) {
        self.inner.set_training_env_steps(env_steps);
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn trpo_trains_a_policy_baseline_and_sampler_written_outside_the_project() {
    let config = TrpoConfig {
        step_size: 0.05,
        ..TrpoConfig::for_env(rl_envs::PointMass::preset())
    };
    let batches = Arc::new(AtomicUsize::new(0));
    let sampler = Counting {
        inner: SerialSampler::new(
            &PointMass::new,
            config.common.max_path_length,
            config.common.seed,
        )
        .unwrap(),
        batches: batches.clone(),
    };
    let optimizer = ConjugateGradientOptimizer::new(ConjugateGradientConfig::default());
    let mut agent = Trpo::with_parts(
        PointMass::new,
        LinearGaussian::new(4, 2),
        MeanTarget::default(),
        sampler,
        optimizer,
        config,
    )
    .unwrap();
    let before = mean(&agent.evaluate(10, 5).unwrap());
    let stats = agent.learn(20_000, |_| {}).unwrap();
    let after = mean(&agent.evaluate(10, 5).unwrap());
    eprintln!("composed TRPO on the point mass: {before:.2} -> {after:.2}");
    assert_eq!(batches.load(Ordering::Relaxed), stats.len());
    assert!(stats.iter().all(|s| s.mean_kl <= 0.05 * (1.0 + 1e-4)));
    assert!(after > before + 1.0, "{before} -> {after}");
    let path = std::env::temp_dir().join("composition-linear-policy.json");
    agent.save(&path).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().starts_with('['));
}

#[test]
fn reinforce_trains_the_same_parts() {
    let config = ReinforceConfig {
        learning_rate: 0.02,
        ..ReinforceConfig::for_env(rl_envs::PointMass::preset())
    };
    let sampler = Counting {
        inner: SerialSampler::new(
            &PointMass::new,
            config.common.max_path_length,
            config.common.seed,
        )
        .unwrap(),
        batches: Arc::new(AtomicUsize::new(0)),
    };
    let mut agent = Reinforce::with_parts(
        PointMass::new,
        LinearGaussian::new(4, 2),
        MeanTarget::default(),
        sampler,
        FirstOrderOptimizer::adam(0.02),
        config,
    )
    .unwrap();
    let before = mean(&agent.evaluate(10, 5).unwrap());
    agent.learn(20_000, |_| {}).unwrap();
    let after = mean(&agent.evaluate(10, 5).unwrap());
    eprintln!("composed REINFORCE on the point mass: {before:.2} -> {after:.2}");
    assert!(after > before + 1.0, "{before} -> {after}");
    // A policy that does not fit the env is refused when the agent is built.
    let wrong = Reinforce::with_parts(
        PointMass::new,
        LinearGaussian::new(3, 2),
        MeanTarget::default(),
        SerialSampler::new(&PointMass::new, 50, 0).unwrap(),
        FirstOrderOptimizer::adam(0.02),
        ReinforceConfig::for_env(rl_envs::PointMass::preset()),
    );
    assert!(wrong.is_err());
}
