//! The Fisher information of a [`GaussianMlpPolicy`] as an operator (`v -> F v`), for
//! TRPO's natural-gradient step: the mean block by a forward-mode pass and its reverse pass
//! at the network's activations, the log-std block in closed form.

use std::cell::RefCell;

use burn::prelude::*;

#[cfg(test)]
use super::GaussianMlpConfig;
use super::GaussianMlpPolicy;
use crate::policy::exploration::{log_std_jacobian, sigma_squared, state_dependent_variances};
use crate::policy::{
    Exploration, FisherOperator, FisherVectorProduct, HostMlp, Mlp, MlpPasses, Policy,
};
use crate::tensor::to_vec_f32;

impl FisherVectorProduct for GaussianMlpPolicy {
    fn fisher_vector_product(&self, observations: Tensor<2>, v: &[f64]) -> Vec<f64> {
        self.fisher_operator(observations)(v)
    }

    fn fisher_operator(&self, observations: Tensor<2>) -> FisherOperator {
        // KL(old || new) for diagonal Gaussians has Hessian, at new = old:
        //   mean block:    (1/N) sum_i J_i^T diag(exp(-2 log_std(s_i))) J_i   (J_i = d mean(s_i) / d theta)
        //   log-std block: (2/N) sum_i G_i^T G_i   (G_i = d log_std(s_i) / d log-std parameters;
        //                  the identity without gSDE, so 2 I), no cross terms.
        // J v comes from a forward-mode pass, J^T u from the reverse pass, both at the network's
        // activations, which are computed once for all the products of a solve.
        let input = self.network_input(observations.without_autodiff());
        if rl_kernels::is_ndarray_f32(&input) {
            self.host_fisher_operator(input)
        } else {
            self.tensor_fisher_operator(input)
        }
    }
}

impl GaussianMlpPolicy {
    /// The Fisher operator at the network's (filtered) `input` on the host ([`HostMlp`]):
    /// the same products, to the bit, as [`Self::tensor_fisher_operator`] computes on
    /// burn-ndarray, without a tensor per operation.
    fn host_fisher_operator(&self, input: Tensor<2>) -> FisherOperator {
        let rows = input.dims()[0];
        let host = HostMlp::of(&self.mean_network.layers);
        let mut passes = MlpPasses::default();
        host.forward(&to_vec_f32(input), rows, &mut passes);
        // The host pass's activations serve both the products and the gSDE features.
        let (inv_var, std_block) = self.fisher_parts(rows, || passes.layer_input(host.depth() - 1));
        let (n_mean, action_dim) = (self.mean_network.num_params(), self.action_dim());
        host_fisher_closure(host, passes, n_mean, action_dim, inv_var, std_block)
    }

    /// The Fisher operator at the network's (filtered) `input` in tensor operations, on any
    /// backend.
    fn tensor_fisher_operator(&self, input: Tensor<2>) -> FisherOperator {
        let (rows, device) = (input.dims()[0], input.device());
        let layer_inputs = self.mean_network.layer_inputs(input);
        let (inv_var, std_block) = self.fisher_parts(rows, || {
            to_vec_f32(layer_inputs.last().expect("the input is there").clone())
        });
        let action_dim = self.action_dim();
        let inv_var =
            crate::tensor::matrix(&inv_var, inv_var.len() / action_dim, action_dim, &device);
        tensor_fisher_closure(self.mean_network.clone(), layer_inputs, inv_var, std_block)
    }

    /// What the Fisher product needs beyond the network at the (filtered) input of `rows`
    /// rows: the inverse variances (one row of `action_dim`, or with gSDE one per input row)
    /// and the log-std block. `features` gives the network's last hidden features (`[rows,
    /// latent]`), asked for only with gSDE (on a device other than the host they are a copy).
    fn fisher_parts<F: AsRef<[f32]>>(
        &self,
        rows: usize,
        features: impl FnOnce() -> F,
    ) -> (Vec<f32>, StdBlock) {
        match self.config.exploration {
            Exploration::Independent => (
                to_vec_f32(self.log_std.val().without_autodiff().mul_scalar(-2.0).exp()),
                StdBlock::Identity,
            ),
            Exploration::StateDependent { .. } => {
                let features = features();
                let features = features.as_ref();
                let log_std = to_vec_f32(self.log_std.val());
                let a = self.action_dim();
                let variances = state_dependent_variances(features, rows, &log_std, a);
                let inv_var = variances.iter().map(|v| (1.0 / v) as f32).collect();
                (
                    inv_var,
                    StdBlock::state_dependent(features, &log_std, &variances, a),
                )
            }
        }
    }
}

/// The log-std block of the Fisher matrix: `2 I` for a state-independent std, `(2/N) sum_i
/// G_i^T G_i` with gSDE (`G_i[j][(k, j)] = d ln sigma_j(s_i) / d L[k][j]`, kept per row).
enum StdBlock {
    Identity,
    StateDependent {
        /// Per row, the `[latent, action]` Jacobian of the log-stds (one column per dimension).
        jacobians: Vec<f64>,
        /// The same entries by parameter: for each `(k, j)`, its entry in every row.
        by_parameter: Vec<f64>,
        rows: usize,
        action_dim: usize,
    },
}

impl StdBlock {
    fn state_dependent(features: &[f32], log_std: &[f32], variances: &[f64], a: usize) -> Self {
        let rows = variances.len() / a;
        let latent = log_std.len() / a;
        let sigma_squared = sigma_squared(log_std);
        let mut jacobians = Vec::with_capacity(rows * latent * a);
        let mut row = Vec::new();
        for i in 0..rows {
            log_std_jacobian(
                &features[i * latent..(i + 1) * latent],
                &sigma_squared,
                &variances[i * a..(i + 1) * a],
                &mut row,
            );
            jacobians.extend_from_slice(&row);
        }
        let parameters = latent * a;
        let mut by_parameter = vec![0.0; jacobians.len()];
        for (i, g) in jacobians.chunks_exact(parameters.max(1)).enumerate() {
            for (k, &gk) in g.iter().enumerate() {
                by_parameter[k * rows + i] = gk;
            }
        }
        StdBlock::StateDependent {
            jacobians,
            by_parameter,
            rows,
            action_dim: a,
        }
    }

    /// The number of log-std parameters, given the action dimension.
    fn len(&self, action_dim: usize) -> usize {
        match self {
            StdBlock::Identity => action_dim,
            StdBlock::StateDependent {
                jacobians, rows, ..
            } => jacobians.len() / (*rows).max(1),
        }
    }

    /// The block times `v` (the log-std part of a Fisher-vector product's vector).
    fn product(&self, v: &[f64]) -> Vec<f64> {
        match self {
            StdBlock::Identity => v.iter().map(|x| 2.0 * x).collect(),
            StdBlock::StateDependent {
                jacobians,
                by_parameter,
                rows,
                action_dim,
            } => {
                let (n, a, rows) = (v.len(), *action_dim, (*rows).max(1));
                // (G_i v)_j = sum_l G_i[(l, j)] v[(l, j)] for every row i, kept as
                // `g_v[j * rows + i]`. With `p = l * a + j` the flat parameter index, each sum
                // is taken in the order of p, but p outermost, so that the rows' sums
                // (independent) advance together, a vector at a time, instead of one chain
                // of additions per row.
                let mut g_v = vec![0.0; rows * a];
                for (k, (&vk, column)) in v.iter().zip(by_parameter.chunks_exact(rows)).enumerate()
                {
                    let j = k % a;
                    for (sum, &gk) in g_v[j * rows..(j + 1) * rows].iter_mut().zip(column) {
                        *sum += gk * vk;
                    }
                }
                // Then G_i^T of it, summed over the rows in order.
                let mut out = vec![0.0; n];
                for (i, g) in jacobians.chunks_exact(n).enumerate() {
                    for (o_row, g_row) in out.chunks_exact_mut(a).zip(g.chunks_exact(a)) {
                        for (j, (o, &gk)) in o_row.iter_mut().zip(g_row).enumerate() {
                            *o += gk * g_v[j * rows + i];
                        }
                    }
                }
                let scale = 2.0 / rows as f64;
                out.iter_mut().for_each(|x| *x *= scale);
                out
            }
        }
    }
}

/// The tensor Fisher operator at the network's layer inputs ([`Mlp::layer_inputs`]) with
/// `inv_var = exp(-2 log_std)` as a `[1, action_dim]` row (or `[N, action_dim]` with gSDE).
fn tensor_fisher_closure(
    network: Mlp,
    layer_inputs: Vec<Tensor<2>>,
    inv_var: Tensor<2>,
    std_block: StdBlock,
) -> FisherOperator {
    let n_mean = network.num_params();
    let [_, action_dim] = inv_var.dims();
    let n_std = std_block.len(action_dim);
    let n = layer_inputs[0].dims()[0];
    Box::new(move |v: &[f64]| {
        assert_eq!(
            v.len(),
            n_mean + n_std,
            "Fisher-vector product: wrong vector length"
        );
        let jv = network.jvp_at(&layer_inputs, &v[..n_mean]);
        let u = (jv * inv_var.clone()).div_scalar(n as f64);
        let mut fv = network.vjp_at(&layer_inputs, u);
        fv.extend(std_block.product(&v[n_mean..]));
        fv
    })
}

/// The host Fisher operator after `host`'s forward pass `passes`, with `inv_var` one row of
/// `action_dim` inverse variances (or with gSDE one per input row).
fn host_fisher_closure(
    host: HostMlp,
    passes: MlpPasses,
    n_mean: usize,
    action_dim: usize,
    inv_var: Vec<f32>,
    std_block: StdBlock,
) -> FisherOperator {
    let n = passes.rows();
    let n_std = std_block.len(action_dim);
    let scratch = RefCell::new((passes, host.gradient_buffers(), Vec::new()));
    // burn divides by the batch size as an f32 scalar.
    let count = n as f32;
    Box::new(move |v: &[f64]| {
        assert_eq!(
            v.len(),
            n_mean + n_std,
            "Fisher-vector product: wrong vector length"
        );
        let (passes, gradients, u) = &mut *scratch.borrow_mut();
        let jv = host.jvp(passes, &v[..n_mean]);
        u.clear();
        // One inverse-variance row for all rows, or (gSDE) one per row.
        u.extend(
            jv.chunks_exact(action_dim)
                .zip(inv_var.chunks_exact(action_dim).cycle())
                .flat_map(|(row, w)| row.iter().zip(w).map(|(&j, &w)| (j * w) / count)),
        );
        host.parameter_gradients(passes, u, gradients);
        let mut fv: Vec<f64> = gradients.iter().flatten().map(|&g| f64::from(g)).collect();
        fv.extend(std_block.product(&v[n_mean..]));
        fv
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensor::{cpu_device, matrix};
    use rand::{Rng, SeedableRng};

    /// `(2/N) sum_i G_i^T (G_i v)`, a row at a time, each sum in index order: what
    /// [`StdBlock::product`] must equal to the bit.
    fn std_block_row_by_row(jacobians: &[f64], rows: usize, a: usize, v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; v.len()];
        for g in jacobians.chunks_exact(v.len()) {
            let mut g_v = vec![0.0; a];
            for (k, (&gk, &vk)) in g.iter().zip(v).enumerate() {
                g_v[k % a] += gk * vk;
            }
            for (k, (o, &gk)) in out.iter_mut().zip(g).enumerate() {
                *o += gk * g_v[k % a];
            }
        }
        out.iter().map(|x| x * (2.0 / rows as f64)).collect()
    }

    #[test]
    fn the_std_block_sums_rows_side_by_side_to_the_row_by_row_bits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (rows, latent, a) in [(1, 4, 1), (37, 64, 1), (50, 8, 3)] {
            let features: Vec<f32> = (0..rows * latent)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let log_std: Vec<f32> = (0..latent * a)
                .map(|_| rng.random_range(-2.0..0.0))
                .collect();
            let variances = state_dependent_variances(&features, rows, &log_std, a);
            let block = StdBlock::state_dependent(&features, &log_std, &variances, a);
            let StdBlock::StateDependent { jacobians, .. } = &block else {
                panic!("a state-dependent block")
            };
            let v: Vec<f64> = (0..latent * a)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let bits = |x: Vec<f64>| x.iter().map(|y| y.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(block.product(&v)),
                bits(std_block_row_by_row(jacobians, rows, a, &v)),
                "{rows} rows, latent {latent}, {a} actions"
            );
        }
    }

    #[test]
    fn the_host_fisher_operator_equals_the_tensor_one_bit_for_bit() {
        let device = cpu_device();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let gsde = Exploration::StateDependent { resample_every: 4 };
        for (obs_dim, action_dim, rows, hidden, exploration) in [
            (18, 6, 300, vec![32, 32], Exploration::Independent),
            (3, 1, 1, vec![64, 64], Exploration::Independent),
            (4, 2, 17, vec![8], Exploration::Independent),
            (18, 6, 300, vec![32, 32], gsde),
            (3, 1, 5, vec![64, 64], gsde),
        ] {
            let config = GaussianMlpConfig {
                hidden_sizes: hidden,
                init_std: 0.7,
                exploration,
                ..GaussianMlpConfig::default()
            };
            let policy = GaussianMlpPolicy::new(obs_dim, action_dim, &config, 1, &device).unwrap();
            let x: Vec<f32> = (0..rows * obs_dim)
                .map(|_| rng.random_range(-2.0..2.0))
                .collect();
            let input = matrix(&x, rows, obs_dim, &device);
            let host = policy.host_fisher_operator(input.clone());
            let tensor = policy.tensor_fisher_operator(input);
            for _ in 0..3 {
                let v: Vec<f64> = (0..policy.num_params())
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect();
                let bits = |fv: Vec<f64>| fv.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(host(&v)),
                    bits(tensor(&v)),
                    "{obs_dim} -> {action_dim}, {rows} rows"
                );
            }
        }
    }
}
