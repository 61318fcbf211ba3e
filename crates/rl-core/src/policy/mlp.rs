//! A multilayer perceptron with tanh hidden layers and a linear output, with a hand-written
//! forward-mode derivative (JVP) for exact Fisher-vector products.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::prelude::*;
use rand::Rng;

use crate::tensor::vector_f64;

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
        let n = self.layers.len();
        self.layers.iter().enumerate().fold(x, |h, (i, layer)| {
            let z = layer.forward(h);
            if i + 1 < n {
                crate::activation::tanh(z)
            } else {
                z
            }
        })
    }

    /// The directional derivative of [`forward`](Mlp::forward) at `x` with respect to the
    /// parameters, in the direction `tangent` (laid out as [`crate::flat::flat_params`]):
    /// `J(x) tangent`, shape `[batch, output]`. Computed in forward mode on plain tensors, since
    /// burn's autodiff is reverse mode and first order only.
    pub fn jvp(&self, x: Tensor<2>, tangent: &[f64]) -> Tensor<2> {
        let x = x.without_autodiff();
        let device = x.device();
        let n = self.layers.len();
        let mut offset = 0;
        let mut take = |len: usize| {
            let t = vector_f64(&tangent[offset..offset + len], &device);
            offset += len;
            t
        };
        let mut h = x;
        let mut dh: Option<Tensor<2>> = None; // the input does not depend on the parameters
        for (i, layer) in self.layers.iter().enumerate() {
            let w = layer.weight.val().without_autodiff();
            let [fan_in, fan_out] = w.dims();
            let dw = take(fan_in * fan_out).reshape([fan_in, fan_out]);
            let db = take(fan_out).reshape([1, fan_out]);
            let b = layer
                .bias
                .as_ref()
                .expect("Mlp layers have biases")
                .val()
                .without_autodiff();
            let z = h.clone().matmul(w.clone()) + b.reshape([1, fan_out]);
            let mut dz = h.matmul(dw) + db;
            if let Some(dh) = dh {
                dz = dz + dh.matmul(w);
            }
            if i + 1 < n {
                let a = crate::activation::tanh(z);
                dh = Some((a.clone().powi_scalar(2).neg() + 1.0) * dz);
                h = a;
            } else {
                h = z;
                dh = Some(dz);
            }
        }
        debug_assert_eq!(
            offset,
            tangent.len(),
            "tangent length matches the parameters"
        );
        dh.expect("at least one layer")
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
