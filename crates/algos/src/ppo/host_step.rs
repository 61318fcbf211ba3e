//! PPO's minibatch step on the host, for a [`GaussianMlpPolicy`] on burn-ndarray `f32` with
//! burn's Adam ([`FirstOrderOptimizer`]): the same loss and update as [`super::tensor_step`]
//! (equal up to `f32` rounding, not bit for bit), without a tensor per operation.
//!
//! Ten epochs of minibatches of 64 are hundreds of small steps per batch, and on tensors most
//! of each step is burn's per-operation overhead (docs/performance.md). Here the mean network
//! runs through [`HostMlp`] (burn-ndarray's passes), the Gaussian's log-likelihood and its
//! gradient are written out, and [`HostAdam`] takes burn's Adam steps; the optimizer's state
//! goes back into the [`FirstOrderOptimizer`] (the same record), so checkpoints do not depend
//! on which path ran.

use rl_core::optimizer::HostAdamExt;
use rl_core::policy::exploration::{log_std_jacobian, sigma_squared, state_dependent_variances};
use rl_core::resume::Resumable;
use rl_core::tensor::to_vec_f32;
use rl_core::{FirstOrderOptimizer, GaussianMlpPolicy, Policy, Result};
use rl_kernels::{HostAdam, HostMlp, MlpPasses, RecordedParameter};

use super::{Minibatch, MinibatchStep, PpoConfig};

/// The policy's parameters on the host while the epochs run.
pub(super) struct HostStep<'a> {
    policy: GaussianMlpPolicy,
    optimizer: &'a mut FirstOrderOptimizer,
    config: &'a PpoConfig,
    network: HostMlp,
    log_std: Vec<f32>,
    log_std_range: (f32, f32),
    /// gSDE: the log-std parameters are a `[latent, action]` matrix, the std per state.
    state_dependent: bool,
    adam: HostAdam,
    parameters: Vec<RecordedParameter>,
    passes: MlpPasses,
    gradients: Vec<Vec<f32>>,
    log_std_gradient: Vec<f32>,
    /// The last forward pass: `dL/d mean` and `dL/d log_std` given the ratios.
    output_gradient: Vec<f32>,
}

impl<'a> HostStep<'a> {
    /// The epochs' state for `policy`, with `optimizer`'s Adam moments.
    ///
    /// # Errors
    /// If the optimizer's state does not fit the policy's parameters.
    pub fn new(
        policy: GaussianMlpPolicy,
        optimizer: &'a mut FirstOrderOptimizer,
        config: &'a PpoConfig,
    ) -> Result<Self> {
        let network = HostMlp::of(&policy.mean_network.layers);
        let mut parameters = policy.mean_network.recorded_parameters();
        for p in &mut parameters {
            p.path = format!("mean_network.{}", p.path);
        }
        parameters.push(RecordedParameter {
            id: policy.log_std.id.val(),
            path: "log_std".into(),
            shape: vec![policy.log_std.val().dims()[0]],
        });
        let mut adam = HostAdam::new(optimizer.learning_rate(), parameters.len());
        adam.restore(&optimizer.state()?, &parameters)?;
        adam.set_learning_rate_factor(optimizer.learning_rate_factor());
        let (lo, hi) = policy.log_std_range();
        Ok(Self {
            log_std: to_vec_f32(policy.log_std.val()),
            log_std_range: (lo as f32, hi as f32),
            state_dependent: policy.has_state_dependent_std(),
            gradients: network.gradient_buffers(),
            network,
            adam,
            parameters,
            passes: MlpPasses::default(),
            log_std_gradient: Vec::new(),
            output_gradient: Vec::new(),
            policy,
            optimizer,
            config,
        })
    }
}

impl MinibatchStep for HostStep<'_> {
    type Policy = GaussianMlpPolicy;

    fn ratios(&mut self, m: &Minibatch) -> Vec<f64> {
        let (rows, ad) = (m.rows, self.policy.action_dim());
        let input = match self.policy.normalizer() {
            Some(filter) => filter.normalize(&m.observations),
            None => m.observations.clone(),
        };
        self.network.forward(&input, rows, &mut self.passes);
        let mean = self.passes.output();
        let constant = -0.5 * (2.0 * std::f64::consts::PI).ln() * ad as f64;
        let (lo, hi) = (1.0 - self.config.clip_range, 1.0 + self.config.clip_range);
        let mut ratios = Vec::with_capacity(rows);
        self.output_gradient.clear();
        // gSDE: each row's variances, from the network's last hidden features.
        let features = self.passes.layer_input(self.network.depth() - 1);
        let variances = self
            .state_dependent
            .then(|| state_dependent_variances(features, rows, &self.log_std, ad));
        // With gSDE the std and normaliser are each row's, set in the loop.
        let mut std: Vec<f64> = match variances {
            None => self.log_std.iter().map(|&l| f64::from(l).exp()).collect(),
            Some(_) => vec![0.0; ad],
        };
        let mut log_norm = constant - self.log_std.iter().map(|&l| f64::from(l)).sum::<f64>();
        let mut log_std_gradient = match variances {
            // The entropy bonus: d(-c H)/d log_std_j = -c for every j.
            None => vec![-self.config.entropy_coefficient; ad],
            Some(_) => vec![0.0; self.log_std.len()],
        };
        let (mut row_gradient, mut jacobian) = (vec![0.0; ad], Vec::new());
        let latent = self.log_std.len() / ad;
        let sigma_squared = variances.as_ref().map(|_| sigma_squared(&self.log_std));
        let mut z = vec![0.0; ad];
        for i in 0..rows {
            if let Some(variances) = &variances {
                let v = &variances[i * ad..(i + 1) * ad];
                std.iter_mut().zip(v).for_each(|(s, v)| *s = v.sqrt());
                log_norm = constant - 0.5 * v.iter().map(|v| v.ln()).sum::<f64>();
            }
            let (a, mu) = (
                &m.actions[i * ad..(i + 1) * ad],
                &mean[i * ad..(i + 1) * ad],
            );
            for j in 0..ad {
                z[j] = (f64::from(a[j]) - f64::from(mu[j])) / std[j];
            }
            let log_likelihood = log_norm - 0.5 * z.iter().map(|z| z * z).sum::<f64>();
            let ratio = (log_likelihood - m.old_log_likelihood[i]).exp();
            let advantage = m.advantages[i];
            // min(r A, clip(r) A): the gradient flows through r where the unclipped term is
            // the smaller, or where the ratio is inside the clip range.
            let flows =
                ratio * advantage <= ratio.clamp(lo, hi) * advantage || (lo..=hi).contains(&ratio);
            // d L / d log pi(a_i|s_i) for L = -mean(...).
            let weight = if flows {
                -advantage * ratio / rows as f64
            } else {
                0.0
            };
            for j in 0..ad {
                // d log pi / d mean = z / std; d log pi / d log_std = z^2 - 1.
                self.output_gradient.push((weight * z[j] / std[j]) as f32);
                match variances {
                    None => log_std_gradient[j] += weight * (z[j] * z[j] - 1.0),
                    // The entropy bonus per row: d(-c mean_n H_n)/d log_std_nj = -c / rows.
                    Some(_) => {
                        row_gradient[j] = weight * (z[j] * z[j] - 1.0)
                            - self.config.entropy_coefficient / rows as f64;
                    }
                }
            }
            if let (Some(variances), Some(sigma_squared)) = (&variances, &sigma_squared) {
                // On to the parameters: d log_std_j / d L[k][j], held features.
                log_std_jacobian(
                    &features[i * latent..(i + 1) * latent],
                    sigma_squared,
                    &variances[i * ad..(i + 1) * ad],
                    &mut jacobian,
                );
                for (k, (g, &d)) in log_std_gradient.iter_mut().zip(&jacobian).enumerate() {
                    *g += row_gradient[k % ad] * d;
                }
            }
            ratios.push(ratio);
        }
        self.log_std_gradient.clear();
        self.log_std_gradient
            .extend(log_std_gradient.iter().map(|&g| g as f32));
        ratios
    }

    fn step(&mut self) -> Result<()> {
        self.network.parameter_gradients(
            &mut self.passes,
            &self.output_gradient,
            &mut self.gradients,
        );
        // One factor for every gradient when their joint norm is above the clip.
        let squared: f64 = self
            .gradients
            .iter()
            .chain(std::iter::once(&self.log_std_gradient))
            .flatten()
            .map(|&g| f64::from(g) * f64::from(g))
            .sum();
        let coefficient = self.config.max_grad_norm / (squared.sqrt() + 1e-6);
        if self.config.max_grad_norm.is_finite() && coefficient < 1.0 {
            for g in self
                .gradients
                .iter_mut()
                .chain(std::iter::once(&mut self.log_std_gradient))
                .flatten()
            {
                *g = (f64::from(*g) * coefficient) as f32;
            }
        }
        let last = self.gradients.len();
        for (index, (values, gradient)) in self
            .network
            .parameters_mut()
            .zip(&self.gradients)
            .enumerate()
        {
            self.adam.step(index, values, gradient);
        }
        self.adam
            .step(last, &mut self.log_std, &self.log_std_gradient);
        let (lo, hi) = self.log_std_range;
        for l in &mut self.log_std {
            *l = l.clamp(lo, hi);
        }
        rl_core::error::ensure_finite(
            self.network
                .parameters_mut()
                .flat_map(|p| p.iter().map(|&x| f64::from(x)))
                .chain(self.log_std.iter().map(|&x| f64::from(x))),
            "the policy's parameters after the update",
        )
    }

    fn finish(self) -> Result<GaussianMlpPolicy> {
        let mut policy = self.policy;
        self.network.write_into(&mut policy.mean_network.layers);
        let mut flat = policy.flat_params();
        let n = flat.len() - self.log_std.len();
        for (x, &l) in flat[n..].iter_mut().zip(&self.log_std) {
            *x = f64::from(l);
        }
        let policy = policy.with_flat_params(&flat)?;
        self.optimizer
            .restore(&self.adam.state(&self.parameters)?)?;
        Ok(policy)
    }
}
