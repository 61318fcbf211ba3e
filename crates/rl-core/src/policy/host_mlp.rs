//! An [`Mlp`] on the host for training on minibatches: burn-ndarray's forward and reverse
//! passes in the same `f32` operations and order, so the same values to the bit, without a
//! tensor's allocation and bookkeeping per operation.
//!
//! A value network's Adam steps on 128-row minibatches were most of a Pendulum run's time,
//! and most of each step was burn's per-operation overhead rather than arithmetic
//! (docs/performance.md). The products go to the same `ndarray::linalg::general_mat_mul` (so
//! the same matrixmultiply kernel) burn-ndarray's `matmul` calls, the tanh to
//! [`crate::kernels::tanh_in_place`] (burn-ndarray's value), and every element-wise step is
//! the one burn's autodiff takes; buffers are kept between minibatches.

use burn::module::{Param, ParamId};
use burn::nn::Linear;
use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use super::Mlp;
use crate::kernels::{column_sums_into, product_into, tanh_backward_in_place};
use crate::tensor::{matrix, to_vec_f32, vector};

/// One affine layer on the host: `y = x W + b`, `W` row-major `[fan_in, fan_out]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct HostLayer {
    pub(crate) weight: Vec<f32>,
    pub(crate) bias: Vec<f32>,
    pub(crate) fan_out: usize,
}

impl HostLayer {
    /// A copy of `layer`'s current weight and bias.
    pub(crate) fn of(layer: &Linear) -> Self {
        let w = layer.weight.val();
        let [_, fan_out] = w.dims();
        Self {
            weight: to_vec_f32(w),
            bias: to_vec_f32(layer.bias.as_ref().expect("Mlp layers have biases").val()),
            fan_out,
        }
    }

    fn fan_in(&self) -> usize {
        self.weight.len() / self.fan_out.max(1)
    }

    /// The layer at one input (a rollout's action; not burn's summation order).
    pub(crate) fn forward(&self, x: &[f32]) -> Vec<f32> {
        let mut y = self.bias.clone();
        // Rows of W in turn: contiguous, so the inner loop vectorises.
        for (xi, row) in x.iter().zip(self.weight.chunks_exact(self.fan_out)) {
            for (yj, wij) in y.iter_mut().zip(row) {
                *yj += xi * wij;
            }
        }
        y
    }
}

/// An [`Mlp`]'s weights as host vectors, trained in place ([`HostMlp::parameters_mut`]) and
/// written back with [`HostMlp::write_into`].
///
/// ```
/// use rand::SeedableRng;
/// use rl_core::policy::{HostMlp, Mlp, MlpPasses};
/// let device = rl_core::tensor::cpu_device();
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
/// let mlp = Mlp::new(&[3, 8, 1], 1.0, &mut rng, &device);
/// let host = HostMlp::of(&mlp);
/// let x = [0.1, 0.2, 0.3, -0.4, 0.5, -0.6];
/// let mut passes = MlpPasses::default();
/// let y = host.forward(&x, 2, &mut passes).to_vec();
/// // The same values as burn computes, to the bit.
/// let burn_y = rl_core::tensor::to_vec_f32(mlp.forward(rl_core::tensor::matrix(&x, 2, 3, &device)));
/// assert_eq!(y, burn_y);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct HostMlp {
    layers: Vec<HostLayer>,
    input_size: usize,
}

/// One minibatch's passes through a [`HostMlp`]: every layer's input (the batch, then each
/// hidden layer's tanh output), the output and the reverse pass's buffers, reused from one
/// minibatch to the next.
#[derive(Clone, Debug, Default)]
pub struct MlpPasses {
    rows: usize,
    inputs: Vec<Vec<f32>>,
    output: Vec<f32>,
    gradient: Vec<f32>,
    through: Vec<f32>,
    /// The forward-mode pass's: a layer's tangent weights and biases in `f32`, the product
    /// `dh W`, and the tangent of the layer's output.
    layer_tangent_f32: Vec<f32>,
    tangent_product: Vec<f32>,
    tangent: Vec<f32>,
}

impl HostMlp {
    /// A host copy of `mlp`'s current weights.
    pub fn of(mlp: &Mlp) -> Self {
        Self {
            layers: mlp.layers.iter().map(HostLayer::of).collect(),
            input_size: mlp.input_size(),
        }
    }

    /// `mlp` (of this architecture) with these weights, its parameters keeping their ids (which
    /// optimizer state refers to).
    pub fn write_into(&self, mut mlp: Mlp) -> Mlp {
        for (layer, host) in mlp.layers.iter_mut().zip(&self.layers) {
            let device = layer.weight.val().device();
            let weight = matrix(&host.weight, host.fan_in(), host.fan_out, &device);
            layer.weight = trainable(layer.weight.id, weight);
            let bias = layer.bias.take().expect("Mlp layers have biases");
            layer.bias = Some(trainable(bias.id, vector(&host.bias, &device)));
        }
        mlp
    }

    /// Each layer's weight and bias, input layer first: the parameters in the order of
    /// [`HostMlp::parameter_gradients`] and [`Mlp::recorded_parameters`].
    pub fn parameters_mut(&mut self) -> impl Iterator<Item = &mut [f32]> {
        self.layers
            .iter_mut()
            .flat_map(|l| [l.weight.as_mut_slice(), l.bias.as_mut_slice()])
    }

    /// The output for `rows` row-major inputs `x` (`[rows, input]`), `[rows, output]`
    /// row-major; `passes` keeps what [`HostMlp::parameter_gradients`] needs.
    ///
    /// # Panics
    /// If `x` is not `rows` inputs long.
    pub fn forward<'a>(&self, x: &[f32], rows: usize, passes: &'a mut MlpPasses) -> &'a [f32] {
        assert_eq!(x.len(), rows * self.input_size, "rows of the input width");
        passes.rows = rows;
        passes.inputs.resize_with(self.layers.len(), Vec::new);
        passes.inputs[0].clear();
        passes.inputs[0].extend_from_slice(x);
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            let (earlier, later) = passes.inputs.split_at_mut(i + 1);
            let out = if i < last {
                &mut later[0]
            } else {
                &mut passes.output
            };
            let h = view(&earlier[i], rows, layer.fan_in());
            product_into(h, view(&layer.weight, layer.fan_in(), layer.fan_out), out);
            // burn's Linear: h W + b, the bias broadcast over the rows.
            add_to_every_row(out, &layer.bias);
            if i < last {
                crate::kernels::tanh_in_place(out);
            }
        }
        &passes.output
    }

    /// The gradients of every weight and bias (input layer first, as
    /// [`HostMlp::parameters_mut`]) given `output_gradient`, the gradient of a loss with
    /// respect to the output of the last [`HostMlp::forward`] with `passes`: the reverse pass
    /// of burn's autodiff on these operations, as [`Mlp::parameter_gradients_at`] runs it.
    ///
    /// # Panics
    /// If `output_gradient` or `gradients` do not fit the network and the forward pass.
    pub fn parameter_gradients(
        &self,
        passes: &mut MlpPasses,
        output_gradient: &[f32],
        gradients: &mut [Vec<f32>],
    ) {
        assert_eq!(
            gradients.len(),
            2 * self.layers.len(),
            "a weight and a bias per layer"
        );
        let rows = passes.rows;
        passes.gradient.clear();
        passes.gradient.extend_from_slice(output_gradient);
        for (i, layer) in self.layers.iter().enumerate().rev() {
            let (fan_in, fan_out) = (layer.fan_in(), layer.fan_out);
            assert_eq!(passes.gradient.len(), rows * fan_out, "the layer's output");
            let h = view(&passes.inputs[i], rows, fan_in);
            let g = view(&passes.gradient, rows, fan_out);
            let (weight_gradient, rest) = gradients[2 * i..].split_at_mut(1);
            product_into(h.t(), g, &mut weight_gradient[0]);
            column_sums_into(&passes.gradient, fan_out, &mut rest[0]);
            if i > 0 {
                // Through the layer (g W^T), then through the tanh that made its input, from
                // its output.
                let w = view(&layer.weight, fan_in, fan_out);
                product_into(g, w.t(), &mut passes.through);
                tanh_backward_in_place(&passes.inputs[i], &mut passes.through);
                std::mem::swap(&mut passes.gradient, &mut passes.through);
            }
        }
    }

    /// The directional derivative of the last [`HostMlp::forward`]'s output (with `passes`)
    /// with respect to the parameters, in the direction `tangent` (laid out as
    /// [`crate::flat::flat_params`]): `J(x) tangent`, `[rows, output]` row-major, as
    /// [`Mlp::jvp_at`] computes it (the tangent rounded to `f32`, the same products and sums).
    ///
    /// # Panics
    /// If `tangent` is not one value per parameter.
    pub fn jvp<'a>(&self, passes: &'a mut MlpPasses, tangent: &[f64]) -> &'a [f32] {
        let rows = passes.rows;
        let mut offset = 0;
        for (i, layer) in self.layers.iter().enumerate() {
            let (fan_in, fan_out) = (layer.fan_in(), layer.fan_out);
            // The layer's tangent weights and biases, rounded to f32 as burn rounds them.
            let layer_tangent = &tangent[offset..offset + (fan_in + 1) * fan_out];
            offset += layer_tangent.len();
            passes.layer_tangent_f32.clear();
            passes
                .layer_tangent_f32
                .extend(layer_tangent.iter().map(|&v| v as f32));
            let (dw, db) = passes.layer_tangent_f32.split_at(fan_in * fan_out);
            let h = view(&passes.inputs[i], rows, fan_in);
            // dz = h dW + db (+ dh W below the first layer): the input does not depend on the
            // parameters.
            product_into(h, view(dw, fan_in, fan_out), &mut passes.through);
            add_to_every_row(&mut passes.through, db);
            if i > 0 {
                let w = view(&layer.weight, fan_in, fan_out);
                product_into(
                    view(&passes.tangent, rows, fan_in),
                    w,
                    &mut passes.tangent_product,
                );
                for (z, &p) in passes.through.iter_mut().zip(&passes.tangent_product) {
                    *z += p;
                }
            }
            // Through the tanh, from its output.
            if let Some(y) = passes.inputs.get(i + 1) {
                tanh_backward_in_place(y, &mut passes.through);
            }
            std::mem::swap(&mut passes.tangent, &mut passes.through);
        }
        assert_eq!(offset, tangent.len(), "a tangent value per parameter");
        &passes.tangent
    }

    /// Buffers for [`HostMlp::parameter_gradients`]: one per parameter.
    pub fn gradient_buffers(&self) -> Vec<Vec<f32>> {
        vec![Vec::new(); 2 * self.layers.len()]
    }
}

/// A trainable parameter (as [`Param::from_tensor`] makes) with the id `id`.
fn trainable<const D: usize>(
    id: ParamId,
    value: burn::prelude::Tensor<D>,
) -> Param<burn::prelude::Tensor<D>> {
    let mut param = Param::from_tensor(value);
    param.id = id;
    param
}

/// `values` as a row-major `[rows, cols]` matrix.
fn view(values: &[f32], rows: usize, cols: usize) -> ArrayView2<'_, f32> {
    ArrayView2::from_shape((rows, cols), values).expect("the buffer holds rows x cols")
}

/// `matrix[r] += row` for every row `r` of row-major `matrix` (a bias broadcast over a batch).
fn add_to_every_row(matrix: &mut [f32], row: &[f32]) {
    for target in matrix.chunks_exact_mut(row.len().max(1)) {
        for (z, &b) in target.iter_mut().zip(row) {
            *z += b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tensor::{cpu_device, to_vec_f64};
    use burn::module::Module;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn bits(values: impl IntoIterator<Item = f64>) -> Vec<u64> {
        values.into_iter().map(f64::to_bits).collect()
    }

    #[test]
    fn passes_equal_burns_bit_for_bit() {
        let device = cpu_device();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut passes = MlpPasses::default();
        for (sizes, rows) in [
            (vec![3, 64, 64, 1], 128),
            (vec![3, 64, 64, 1], 104),
            (vec![18, 32, 32, 1], 1),
            (vec![5, 7, 2], 9),
            (vec![4, 1], 6),
        ] {
            let mlp = Mlp::new(&sizes, 1.0, &mut rng, &device);
            let host = HostMlp::of(&mlp);
            let x: Vec<f32> = (0..rows * sizes[0])
                .map(|_| rng.random_range(-3.0..3.0))
                .collect();
            let out = sizes[sizes.len() - 1];
            let u: Vec<f32> = (0..rows * out)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();

            let y = host
                .forward(&x, rows, &mut passes)
                .iter()
                .map(|&v| f64::from(v));
            let inputs = mlp.layer_inputs(matrix(&x, rows, sizes[0], &device));
            let burn_y = to_vec_f64(mlp.output_at(&inputs));
            assert_eq!(bits(y), bits(burn_y), "output of {sizes:?} at {rows} rows");

            let tangent: Vec<f64> = (0..mlp.num_params())
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let jv = host
                .jvp(&mut passes, &tangent)
                .iter()
                .map(|&v| f64::from(v));
            let burn_jv = to_vec_f64(mlp.jvp_at(&inputs, &tangent));
            assert_eq!(bits(jv), bits(burn_jv), "J v of {sizes:?} at {rows} rows");

            let mut gradients = host.gradient_buffers();
            host.parameter_gradients(&mut passes, &u, &mut gradients);
            let ours = gradients.iter().flatten().map(|&v| f64::from(v));
            let theirs = mlp.vjp_at(&inputs, matrix(&u, rows, out, &device));
            assert_eq!(
                bits(ours),
                bits(theirs),
                "gradients of {sizes:?} at {rows} rows"
            );
        }
    }

    #[test]
    fn written_back_weights_keep_the_parameter_ids() {
        let device = cpu_device();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mlp = Mlp::new(&[2, 3, 1], 1.0, &mut rng, &device);
        let mut host = HostMlp::of(&mlp);
        host.parameters_mut()
            .for_each(|p| p.iter_mut().for_each(|v| *v += 1.0));
        let ids = crate::flat::param_ids(&mlp);
        let before = crate::flat::flat_params(&mlp);
        let written = host.write_into(mlp);
        assert_eq!(crate::flat::param_ids(&written), ids);
        let after = crate::flat::flat_params(&written);
        assert!(
            before
                .iter()
                .zip(&after)
                .all(|(b, a)| (*a as f32) == (*b as f32) + 1.0)
        );
        assert_eq!(HostMlp::of(&written), host);
    }
}
