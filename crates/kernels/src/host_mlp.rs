//! A tanh MLP of burn [`Linear`] layers on the host, for training on minibatches:
//! burn-ndarray's forward and reverse passes in the same `f32` operations and order, so the
//! same values to the bit, without a tensor's allocation and bookkeeping per operation.
//!
//! A value network's Adam steps on 128-row minibatches were most of a Pendulum run's time,
//! and most of each step was burn's per-operation overhead rather than arithmetic
//! (docs/performance.md). The products go to the same `ndarray::linalg::general_mat_mul` (so
//! the same matrixmultiply kernel) burn-ndarray's `matmul` calls, the tanh to
//! [`crate::tanh_in_place`] (burn-ndarray's value), and every element-wise step is the one
//! burn's autodiff takes; buffers are kept between minibatches.

use burn::module::{Param, ParamId};
use burn::nn::Linear;
use burn::prelude::Tensor;
use burn::tensor::TensorData;
use ndarray::ArrayView2;
use serde::{Deserialize, Serialize};

use crate::column_sum::column_sums_into;
use crate::tanh::tanh_backward_in_place;
use crate::to_vec_f32;
use crate::transposed_product::product_into;

/// One affine layer on the host: `y = x W + b`, `W` row-major `[fan_in, fan_out]`, a copy of
/// a burn [`Linear`]'s weight and bias.
///
/// Serialisable (serde): JSON round-trips it exactly (every `f32` in its shortest exact form),
/// so a host copy of a network can be shipped to other processes.
///
/// ```
/// use burn::module::Param;
/// use burn::nn::Linear;
/// use burn::prelude::{Device, Tensor};
/// # #[allow(deprecated)]
/// let device = Device::ndarray();
/// let linear = Linear {
///     weight: Param::from_tensor(Tensor::from_floats([[1.0, 2.0], [3.0, 4.0]], &device)),
///     bias: Some(Param::from_tensor(Tensor::from_floats([0.5, -0.5], &device))),
/// };
/// let layer = rl_kernels::HostLayer::of(&linear);
/// assert_eq!((layer.fan_in(), layer.fan_out()), (2, 2));
/// assert_eq!(layer.forward(&[1.0, -1.0]), vec![-1.5, -2.5]);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HostLayer {
    weight: Vec<f32>,
    bias: Vec<f32>,
    fan_out: usize,
}

impl HostLayer {
    /// A copy of `layer`'s current weight and bias.
    ///
    /// # Panics
    /// If the layer has no bias.
    pub fn of(layer: &Linear) -> Self {
        let w = layer.weight.val();
        let [_, fan_out] = w.dims();
        Self {
            weight: to_vec_f32(w),
            bias: to_vec_f32(layer.bias.as_ref().expect(BIASES).val()),
            fan_out,
        }
    }

    /// `layer` (of this shape) with these weight and bias, its parameters keeping their ids
    /// (which optimizer state refers to).
    ///
    /// # Panics
    /// If the layer has no bias.
    pub fn write_into(&self, layer: &mut Linear) {
        let device = layer.weight.val().device();
        let weight = matrix(&self.weight, self.fan_in(), self.fan_out, &device);
        layer.weight = trainable(layer.weight.id, weight);
        let bias = layer.bias.take().expect(BIASES);
        layer.bias = Some(trainable(bias.id, vector(&self.bias, &device)));
    }

    /// The input width.
    pub fn fan_in(&self) -> usize {
        self.weight.len() / self.fan_out.max(1)
    }

    /// The output width.
    pub fn fan_out(&self) -> usize {
        self.fan_out
    }

    /// The layer at one input (a rollout's action; not burn's summation order).
    pub fn forward(&self, x: &[f32]) -> Vec<f32> {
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

/// The weights of a tanh MLP, `x -> tanh(x W1 + b1) -> ... -> x Wn + bn` over burn [`Linear`]
/// layers (`rl-core`'s `Mlp`), as host vectors: trained in place ([`HostMlp::parameters_mut`])
/// and written back with [`HostMlp::write_into`].
///
/// ```
/// use burn::nn::LinearConfig;
/// use burn::prelude::{Device, Tensor};
/// use rl_kernels::{HostMlp, MlpPasses};
/// # #[allow(deprecated)]
/// let device = Device::ndarray();
/// let layers = [LinearConfig::new(3, 8).init(&device), LinearConfig::new(8, 1).init(&device)];
/// let host = HostMlp::of(&layers);
/// let x = [0.1, 0.2, 0.3, -0.4, 0.5, -0.6];
/// let mut passes = MlpPasses::default();
/// let y = host.forward(&x, 2, &mut passes).to_vec();
/// // The same values as burn computes, to the bit.
/// let input = Tensor::<1>::from_floats(x, &device).reshape([2, 3]);
/// let burn_y = layers[1].forward(layers[0].forward(input).tanh());
/// assert_eq!(y, burn_y.into_data().to_vec::<f32>().unwrap());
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

impl MlpPasses {
    /// The number of rows of the last forward pass.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The input of layer `i` in the last forward pass, `[rows, fan_in]` row-major: the batch
    /// for `i = 0`, then each hidden layer's tanh output (for the last layer: the network's
    /// last hidden features).
    ///
    /// # Panics
    /// If no forward pass reached layer `i`.
    pub fn layer_input(&self, i: usize) -> &[f32] {
        &self.inputs[i]
    }

    /// The output of the last forward pass, `[rows, output]` row-major.
    pub fn output(&self) -> &[f32] {
        &self.output
    }
}

impl HostMlp {
    /// The number of layers (hidden and output).
    pub fn depth(&self) -> usize {
        self.layers.len()
    }

    /// A host copy of the current weights of `layers` (input layer first), with a tanh after
    /// every layer but the last.
    ///
    /// # Panics
    /// If there are no layers or a layer has no bias.
    pub fn of(layers: &[Linear]) -> Self {
        let first = layers.first().expect("an MLP has at least one layer");
        Self {
            layers: layers.iter().map(HostLayer::of).collect(),
            input_size: first.weight.val().dims()[0],
        }
    }

    /// Writes these weights into `layers` (of this architecture), their parameters keeping
    /// their ids (which optimizer state refers to).
    ///
    /// # Panics
    /// If `layers` are not as many as this network's, or a layer has no bias.
    pub fn write_into(&self, layers: &mut [Linear]) {
        assert_eq!(layers.len(), self.layers.len(), "a layer per layer");
        for (layer, host) in layers.iter_mut().zip(&self.layers) {
            host.write_into(layer);
        }
    }

    /// Each layer's weight and bias, input layer first: the parameters in the order of
    /// [`HostMlp::parameter_gradients`] (and of `rl-core`'s `Mlp::recorded_parameters`).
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
                crate::tanh_in_place(out);
            }
        }
        &passes.output
    }

    /// The gradients of every weight and bias (input layer first, as
    /// [`HostMlp::parameters_mut`]) given `output_gradient`, the gradient of a loss with
    /// respect to the output of the last [`HostMlp::forward`] with `passes`: the reverse pass
    /// of burn's autodiff on these operations (as `rl-core`'s `Mlp::parameter_gradients_at`
    /// runs it on tensors).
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
    /// with respect to the parameters, in the direction `tangent` (each layer's weight,
    /// row-major, then its bias, input layer first: `rl-core`'s `flat_params`): `J(x) tangent`,
    /// `[rows, output]` row-major, as `rl-core`'s `Mlp::jvp_at` computes it on tensors (the
    /// tangent rounded to `f32`, the same products and sums).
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

/// What [`HostLayer::of`] and [`HostLayer::write_into`] ask of a layer.
const BIASES: &str = "HostMlp layers have biases";

/// A trainable parameter (as [`Param::from_tensor`] makes) with the id `id`.
fn trainable<const D: usize>(id: ParamId, value: Tensor<D>) -> Param<Tensor<D>> {
    let mut param = Param::from_tensor(value);
    param.id = id;
    param
}

/// A `[rows, cols]` tensor of row-major `values`.
fn matrix(values: &[f32], rows: usize, cols: usize, device: &burn::prelude::Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values.to_vec(), [rows, cols]), device)
}

/// A 1-D tensor of `values`.
fn vector(values: &[f32], device: &burn::prelude::Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(values.to_vec(), [values.len()]), device)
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
    use crate::test_support::{autodiff_device, bits, cpu_device};
    use burn::prelude::Device;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Layers of widths `sizes` (input, hidden..., output) on `device`, with random weights
    /// and biases.
    fn random_layers(sizes: &[usize], rng: &mut ChaCha8Rng, device: &Device) -> Vec<Linear> {
        sizes
            .windows(2)
            .map(|w| {
                let (fan_in, fan_out) = (w[0], w[1]);
                let weight: Vec<f32> = (0..fan_in * fan_out)
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect();
                let bias: Vec<f32> = (0..fan_out).map(|_| rng.random_range(-0.5..0.5)).collect();
                Linear {
                    weight: Param::from_tensor(matrix(&weight, fan_in, fan_out, device)),
                    bias: Some(Param::from_tensor(vector(&bias, device))),
                }
            })
            .collect()
    }

    /// Every layer's input (the batch, then each hidden layer's tanh), burn's output, and
    /// burn's autodiff gradients of `sum(output * u)` with respect to every weight and bias
    /// (input layer first), as bits: burn's `Linear::forward` and `tanh` on an autodiff device.
    fn burn_passes(
        layers: &[Linear],
        x: Tensor<2>,
        u: Tensor<2>,
    ) -> (Vec<Tensor<2>>, Vec<u32>, Vec<Vec<u32>>) {
        let mut inputs = vec![x.clone().without_autodiff()];
        let mut h = x;
        for (i, layer) in layers.iter().enumerate() {
            h = layer.forward(h);
            if i + 1 < layers.len() {
                h = h.tanh();
                inputs.push(h.clone().without_autodiff());
            }
        }
        let grads = (h.clone() * u).sum().backward();
        let mut gradients = Vec::new();
        for layer in layers {
            gradients.push(bits(layer.weight.val().grad(&grads).expect("tracked")));
            let bias = layer.bias.as_ref().expect("a bias");
            gradients.push(bits(bias.val().grad(&grads).expect("tracked")));
        }
        (inputs, bits(h), gradients)
    }

    /// `J(x) tangent` in burn's tensor operations (plain tensors, forward mode, the tangent
    /// rounded to `f32`): `dz = h dW + db + dh W`, then through each tanh from its output,
    /// `dz * (1 - y^2)` in the operations of burn's tanh backward.
    fn burn_jvp(layers: &[Linear], inputs: &[Tensor<2>], tangent: &[f64]) -> Tensor<2> {
        let device = inputs[0].device();
        let mut offset = 0;
        let mut take = |len: usize| {
            let values: Vec<f32> = tangent[offset..offset + len]
                .iter()
                .map(|&v| v as f32)
                .collect();
            offset += len;
            vector(&values, &device)
        };
        let mut dh: Option<Tensor<2>> = None;
        for (i, layer) in layers.iter().enumerate() {
            let w = layer.weight.val().without_autodiff();
            let [fan_in, fan_out] = w.dims();
            let dw = take(fan_in * fan_out).reshape([fan_in, fan_out]);
            let db = take(fan_out).reshape([1, fan_out]);
            let mut dz = inputs[i].clone().matmul(dw) + db;
            if let Some(dh) = dh {
                dz = dz + dh.matmul(w);
            }
            dh = Some(match inputs.get(i + 1) {
                Some(y) => dz * (y.clone().powi_scalar(2).neg() + 1.0),
                None => dz,
            });
        }
        dh.expect("at least one layer")
    }

    #[test]
    fn passes_equal_burns_bit_for_bit() {
        let device = autodiff_device();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut passes = MlpPasses::default();
        for (sizes, rows) in [
            (vec![3, 64, 64, 1], 128),
            (vec![3, 64, 64, 1], 104),
            (vec![18, 32, 32, 1], 1),
            (vec![5, 7, 2], 9),
            (vec![4, 1], 6),
        ] {
            let layers = random_layers(&sizes, &mut rng, &device);
            let host = HostMlp::of(&layers);
            let x: Vec<f32> = (0..rows * sizes[0])
                .map(|_| rng.random_range(-3.0..3.0))
                .collect();
            let out = sizes[sizes.len() - 1];
            let u: Vec<f32> = (0..rows * out)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let (inputs, burn_y, burn_gradients) = burn_passes(
                &layers,
                matrix(&x, rows, sizes[0], &device),
                matrix(&u, rows, out, &device),
            );

            let y: Vec<u32> = host
                .forward(&x, rows, &mut passes)
                .iter()
                .map(|v| v.to_bits())
                .collect();
            assert_eq!(y, burn_y, "output of {sizes:?} at {rows} rows");

            let parameters: usize = sizes.windows(2).map(|w| (w[0] + 1) * w[1]).sum();
            let tangent: Vec<f64> = (0..parameters)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let jv: Vec<u32> = host
                .jvp(&mut passes, &tangent)
                .iter()
                .map(|v| v.to_bits())
                .collect();
            let burn_jv = bits(burn_jvp(&layers, &inputs, &tangent));
            assert_eq!(jv, burn_jv, "J v of {sizes:?} at {rows} rows");

            let mut gradients = host.gradient_buffers();
            host.parameter_gradients(&mut passes, &u, &mut gradients);
            let ours: Vec<Vec<u32>> = gradients
                .iter()
                .map(|g| g.iter().map(|v| v.to_bits()).collect())
                .collect();
            assert_eq!(
                ours, burn_gradients,
                "gradients of {sizes:?} at {rows} rows"
            );
        }
    }

    #[test]
    fn written_back_weights_keep_the_parameter_ids() {
        let device = cpu_device();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut layers = random_layers(&[2, 3, 1], &mut rng, &device);
        let ids = |layers: &[Linear]| -> Vec<ParamId> {
            layers
                .iter()
                .flat_map(|l| [l.weight.id, l.bias.as_ref().expect("a bias").id])
                .collect()
        };
        let before_ids = ids(&layers);
        let before = HostMlp::of(&layers);
        let mut host = before.clone();
        host.parameters_mut()
            .for_each(|p| p.iter_mut().for_each(|v| *v += 1.0));
        host.write_into(&mut layers);
        assert_eq!(ids(&layers), before_ids);
        let written = HostMlp::of(&layers);
        assert_eq!(written, host);
        let (mut old, mut new) = (before, written);
        assert!(
            old.parameters_mut()
                .zip(new.parameters_mut())
                .all(|(b, a)| b.iter().zip(a.iter()).all(|(b, a)| *a == *b + 1.0))
        );
    }

    #[test]
    fn a_layer_round_trips_through_json_in_its_wire_form() {
        let device = cpu_device();
        let linear = Linear {
            weight: Param::from_tensor(matrix(&[0.1, -2.5], 2, 1, &device)),
            bias: Some(Param::from_tensor(vector(&[1e-7], &device))),
        };
        let layer = HostLayer::of(&linear);
        // The form another process reads (rl-mpi ships actors as JSON).
        let json = serde_json::to_string(&layer).expect("serialises");
        assert_eq!(json, r#"{"weight":[0.1,-2.5],"bias":[1e-7],"fan_out":1}"#);
        assert_eq!(
            serde_json::from_str::<HostLayer>(&json).expect("parses"),
            layer
        );
    }
}
