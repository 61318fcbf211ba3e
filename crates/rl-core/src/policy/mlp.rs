//! A multilayer perceptron with tanh hidden layers and a linear output, with a hand-written
//! forward-mode derivative (JVP) for exact Fisher-vector products.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::optim::GradientsParams;
use burn::prelude::*;
use rand::Rng;

use rl_kernels::RecordedParameter;

use crate::tensor::{to_vec_f64, vector_f64};

/// `x -> tanh(x W1 + b1) -> ... -> x Wn + bn`.
///
/// ```
/// use rand::SeedableRng;
/// let device = rl_core::tensor::cpu_device();
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
/// let mlp = rl_core::policy::Mlp::new(&[3, 8, 2], 1.0, &mut rng, &device);
/// let y = mlp.forward(burn::prelude::Tensor::zeros([5, 3], &device));
/// assert_eq!(y.dims(), [5, 2]);
/// ```
#[derive(Module, Debug)]
pub struct Mlp {
    /// The affine layers, input first.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// A network with layer widths `sizes` (input, hidden..., output). Weights are drawn from
    /// Glorot's uniform distribution with `rng` (so the same seed gives the same network), the
    /// output layer's scaled by `output_scale` (small values start a policy near mean zero);
    /// biases start at zero.
    pub fn new<R: Rng + ?Sized>(
        sizes: &[usize],
        output_scale: f32,
        rng: &mut R,
        device: &Device,
    ) -> Self {
        assert!(sizes.len() >= 2, "an MLP needs an input and an output size");
        let last = sizes.len() - 2;
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let (fan_in, fan_out) = (w[0], w[1]);
                let limit = (6.0 / (fan_in + fan_out) as f32).sqrt();
                let scale = if i == last { output_scale } else { 1.0 };
                let weights: Vec<f32> = (0..fan_in * fan_out)
                    .map(|_| scale * rng.random_range(-limit..=limit))
                    .collect();
                Linear {
                    weight: Param::from_tensor(crate::tensor::matrix(
                        &weights, fan_in, fan_out, device,
                    )),
                    bias: Some(Param::from_tensor(Tensor::zeros([fan_out], device))),
                }
            })
            .collect();
        Self { layers }
    }

    /// The network's output for a `[batch, input]` tensor.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.forward_with_features(x).0
    }

    /// [`forward`](Mlp::forward), and the last layer's input (the last hidden layer's tanh
    /// output: the features of state-dependent exploration), both differentiable.
    pub fn forward_with_features(&self, x: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let (last, hidden) = self.layers.split_last().expect("at least one layer");
        let features = hidden
            .iter()
            .fold(x, |h, layer| rl_kernels::tanh(layer.forward(h)));
        (last.forward(features.clone()), features)
    }

    /// Every layer's input for a `[batch, input]` tensor, plain (no autodiff): the input
    /// itself, then each hidden layer's tanh output. What [`Mlp::jvp_at`] and [`Mlp::vjp_at`]
    /// need, computed once for many products at the same parameters.
    pub fn layer_inputs(&self, x: Tensor<2>) -> Vec<Tensor<2>> {
        let mut inputs = vec![x.without_autodiff()];
        for layer in &self.layers[..self.layers.len() - 1] {
            let h = inputs.last().expect("the input is there").clone();
            inputs.push(rl_kernels::tanh(plain_affine(layer, h)));
        }
        inputs
    }

    /// The directional derivative of [`forward`](Mlp::forward) at `x` with respect to the
    /// parameters, in the direction `tangent` (laid out as [`crate::flat::flat_params`]):
    /// `J(x) tangent`, shape `[batch, output]`. Computed in forward mode on plain tensors, since
    /// burn's autodiff is reverse mode and first order only.
    pub fn jvp(&self, x: Tensor<2>, tangent: &[f64]) -> Tensor<2> {
        self.jvp_at(&self.layer_inputs(x), tangent)
    }

    /// [`Mlp::jvp`] at the inputs `layer_inputs` (from [`Mlp::layer_inputs`]).
    pub fn jvp_at(&self, layer_inputs: &[Tensor<2>], tangent: &[f64]) -> Tensor<2> {
        let device = layer_inputs[0].device();
        let mut offset = 0;
        let mut take = |len: usize| {
            let t = vector_f64(&tangent[offset..offset + len], &device);
            offset += len;
            t
        };
        let mut dh: Option<Tensor<2>> = None; // the input does not depend on the parameters
        for (i, layer) in self.layers.iter().enumerate() {
            let (w, _) = plain_weight_and_bias(layer);
            let [fan_in, fan_out] = w.dims();
            let dw = take(fan_in * fan_out).reshape([fan_in, fan_out]);
            let db = take(fan_out).reshape([1, fan_out]);
            let mut dz = layer_inputs[i].clone().matmul(dw) + db;
            if let Some(dh) = dh {
                dz = dz + dh.matmul(w);
            }
            dh = Some(match layer_inputs.get(i + 1) {
                Some(a) => rl_kernels::tanh_backward(a.clone(), dz),
                None => dz,
            });
        }
        debug_assert_eq!(
            offset,
            tangent.len(),
            "tangent length matches the parameters"
        );
        dh.expect("at least one layer")
    }

    /// The output for the inputs `layer_inputs` (from [`Mlp::layer_inputs`]), plain.
    pub fn output_at(&self, layer_inputs: &[Tensor<2>]) -> Tensor<2> {
        let layer = self.layers.last().expect("at least one layer");
        let h = layer_inputs.last().expect("the input is there").clone();
        plain_affine(layer, h)
    }

    /// `J(x)^T u` at the inputs `layer_inputs` (from [`Mlp::layer_inputs`]), laid out as
    /// [`crate::flat::flat_params`]: the gradient of `sum(forward(x) * u)`.
    pub fn vjp_at(&self, layer_inputs: &[Tensor<2>], u: Tensor<2>) -> Vec<f64> {
        let mut flat = Vec::with_capacity(self.num_params());
        for (grad_w, grad_b) in self.parameter_gradients_at(layer_inputs, u) {
            flat.extend(to_vec_f64(grad_w));
            flat.extend(to_vec_f64(grad_b));
        }
        flat
    }

    /// The gradients of each layer's weight and bias (input layer first) given the gradient
    /// `output_grad` of a loss with respect to the network's output, at the inputs
    /// `layer_inputs` (from [`Mlp::layer_inputs`]): the reverse pass burn's autodiff would run
    /// (the same operations, so the same values to the bit), without building its graph.
    pub fn parameter_gradients_at(
        &self,
        layer_inputs: &[Tensor<2>],
        output_grad: Tensor<2>,
    ) -> Vec<(Tensor<2>, Tensor<1>)> {
        let mut per_layer = Vec::with_capacity(self.layers.len());
        let mut grad = output_grad.without_autodiff();
        for (i, layer) in self.layers.iter().enumerate().rev() {
            let (w, _) = plain_weight_and_bias(layer);
            let [_, fan_out] = w.dims();
            let h = layer_inputs[i].clone();
            let grad_w = rl_kernels::transpose_matmul(h.clone(), grad.clone());
            let grad_b = rl_kernels::column_sums(grad.clone()).reshape([fan_out]);
            per_layer.push((grad_w, grad_b));
            if i > 0 {
                // Through the layer, then through the tanh that made its input (burn's tanh
                // backward: grad * (1 - y^2)).
                grad = rl_kernels::tanh_backward(h, rl_kernels::matmul_transpose(grad, w));
            }
        }
        per_layer.reverse();
        per_layer
    }

    /// [`Mlp::parameter_gradients_at`] as burn's optimizers take gradients (by parameter id).
    pub fn gradients_params(&self, gradients: Vec<(Tensor<2>, Tensor<1>)>) -> GradientsParams {
        let mut params = GradientsParams::new();
        for (layer, (grad_w, grad_b)) in self.layers.iter().zip(gradients) {
            params.register(layer.weight.id, grad_w);
            let bias = layer.bias.as_ref().expect("Mlp layers have biases");
            params.register(bias.id, grad_b);
        }
        params
    }

    /// The parameters as burn's optimizer record names them (id, module path and shape), in
    /// the order of [`HostMlp::parameters_mut`](super::HostMlp::parameters_mut): what
    /// [`HostAdam`](crate::optimizer::HostAdam) saves its state under.
    ///
    /// ```
    /// use rand::SeedableRng;
    /// use rl_core::optimizer::{HostAdam, HostAdamExt};
    /// use rl_core::policy::{HostMlp, Mlp};
    /// let device = rl_core::tensor::cpu_device();
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    /// let mlp = Mlp::new(&[3, 4, 1], 1.0, &mut rng, &device);
    /// let named = mlp.recorded_parameters();
    /// assert_eq!((named[0].path.as_str(), named[0].shape.as_slice()), ("layers.0.weight", &[3, 4][..]));
    ///
    /// let mut host = HostMlp::of(&mlp.layers);
    /// let mut adam = HostAdam::new(1e-3, named.len());
    /// for (i, values) in host.parameters_mut().enumerate() {
    ///     let gradient = vec![1.0; values.len()];
    ///     adam.step(i, values, &gradient);
    /// }
    /// let mut restored = HostAdam::new(1e-3, named.len());
    /// restored.restore(&adam.state(&named).unwrap(), &named).unwrap();
    /// assert_eq!(restored, adam);
    /// ```
    pub fn recorded_parameters(&self) -> Vec<RecordedParameter> {
        let mut named = Vec::with_capacity(2 * self.layers.len());
        for (i, layer) in self.layers.iter().enumerate() {
            let bias = layer.bias.as_ref().expect("Mlp layers have biases");
            named.push(RecordedParameter {
                id: layer.weight.id.val(),
                path: format!("layers.{i}.weight"),
                shape: layer.weight.val().dims().to_vec(),
            });
            named.push(RecordedParameter {
                id: bias.id.val(),
                path: format!("layers.{i}.bias"),
                shape: bias.val().dims().to_vec(),
            });
        }
        named
    }

    /// The output layer's width.
    pub fn output_size(&self) -> usize {
        self.layers
            .last()
            .expect("at least one layer")
            .weight
            .val()
            .dims()[1]
    }

    /// The input width.
    pub fn input_size(&self) -> usize {
        self.layers[0].weight.val().dims()[0]
    }
}

/// A layer's weight and bias as plain tensors.
fn plain_weight_and_bias(layer: &Linear) -> (Tensor<2>, Tensor<1>) {
    let bias = layer.bias.as_ref().expect("Mlp layers have biases");
    (
        layer.weight.val().without_autodiff(),
        bias.val().without_autodiff(),
    )
}

/// `h W + b` of a layer on plain tensors (the operations of burn's `Linear::forward`).
fn plain_affine(layer: &Linear, h: Tensor<2>) -> Tensor<2> {
    let (w, b) = plain_weight_and_bias(layer);
    let [_, fan_out] = w.dims();
    h.matmul(w) + b.reshape([1, fan_out])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{HostMlp, MlpPasses};
    use crate::tensor::{cpu_device, matrix};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn bits(values: impl IntoIterator<Item = f64>) -> Vec<u64> {
        values.into_iter().map(f64::to_bits).collect()
    }

    /// What the MLP baseline and TRPO's Fisher products rely on: on the default device the
    /// host passes ([`HostMlp`]) and this network's tensor passes give the same values.
    #[test]
    fn the_host_passes_equal_the_tensor_passes_bit_for_bit() {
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
            let host = HostMlp::of(&mlp.layers);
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
            let tensor_y = to_vec_f64(mlp.output_at(&inputs));
            assert_eq!(
                bits(y),
                bits(tensor_y),
                "output of {sizes:?} at {rows} rows"
            );

            let tangent: Vec<f64> = (0..mlp.num_params())
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let jv = host
                .jvp(&mut passes, &tangent)
                .iter()
                .map(|&v| f64::from(v));
            let tensor_jv = to_vec_f64(mlp.jvp_at(&inputs, &tangent));
            assert_eq!(bits(jv), bits(tensor_jv), "J v of {sizes:?} at {rows} rows");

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
    fn weights_written_back_from_the_host_keep_the_parameter_ids() {
        let device = cpu_device();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mlp = Mlp::new(&[2, 3, 1], 1.0, &mut rng, &device);
        let mut host = HostMlp::of(&mlp.layers);
        host.parameters_mut()
            .for_each(|p| p.iter_mut().for_each(|v| *v += 1.0));
        let ids = crate::flat::param_ids(&mlp);
        let before = crate::flat::flat_params(&mlp);
        let mut written = mlp;
        host.write_into(&mut written.layers);
        assert_eq!(crate::flat::param_ids(&written), ids);
        let after = crate::flat::flat_params(&written);
        assert!(
            before
                .iter()
                .zip(&after)
                .all(|(b, a)| (*a as f32) == (*b as f32) + 1.0)
        );
        assert_eq!(HostMlp::of(&written.layers), host);
    }
}
