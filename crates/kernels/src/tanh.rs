//! The hidden layers' tanh, as a burn operation that computes what burn's `tanh` computes, to
//! the bit, in less time.
//!
//! Two costs of burn's own `tanh` on the CPU dominated small-network training (a Pendulum run
//! spent more than half its cycles in libm's `tanh` and `expm1`): burn-ndarray evaluates an
//! `f32` tanh through `f64` libm, and burn's autodiff recomputes the tanh of the input during
//! the backward pass instead of keeping its output. [`tanh`] is a burn backend extension: on
//! ndarray its forward uses [`tanh_f32`] (the same `f32` values, see [`crate::tanh_host`]),
//! and its backward reuses the stored output with the same `1 - y^2` as burn's. On other
//! backends (flex) and in `f64` it evaluates the backend's own tanh.

use super::has_extension;
use super::tanh_host::{self as host, tanh_f32};

#[cfg(feature = "flex")]
use burn::backend::Flex;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::ndarray::NdArrayTensor;
use burn::backend::ops::FloatTensorOps;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Backend, Dispatch, NdArray, backend_extension};
use burn::prelude::*;

/// The activation operations this crate adds to burn's backends.
#[backend_extension(NdArray, Flex: cfg(feature = "flex"), Autodiff)]
pub trait ActivationOps: Backend {
    /// Element-wise tanh, equal to `float_tanh`'s result.
    fn exact_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::float_tanh(x)
    }

    /// `grad * (1 - output^2)`, the gradient through a tanh from its output, with the
    /// operations of burn's own tanh backward (`output * output`, negated, plus one, times
    /// `grad`), so the same values to the bit.
    fn tanh_backward(output: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        let square = Self::float_mul(output.clone(), output);
        let slope = Self::float_add_scalar(Self::float_neg(square), 1f32.into());
        Self::float_mul(grad, slope)
    }
}

impl ActivationOps for NdArray {
    fn exact_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        match x {
            NdArrayTensor::F32(storage) => {
                let mut values = storage.into_owned();
                match values.as_slice_memory_order_mut() {
                    Some(contiguous) => host::tanh_in_place(contiguous),
                    None => values.mapv_inplace(tanh_f32),
                }
                NdArrayTensor::F32(values.into())
            }
            other => Self::float_tanh(other),
        }
    }

    fn tanh_backward(output: FloatTensor<Self>, grad: FloatTensor<Self>) -> FloatTensor<Self> {
        // One pass instead of four, with the same f32 operations per element.
        if let (NdArrayTensor::F32(y), NdArrayTensor::F32(g)) = (&output, &grad) {
            let (y, g) = (y.view(), g.view());
            if let (Some(ys), Some(gs)) = (y.as_slice(), g.as_slice())
                && y.shape() == g.shape()
            {
                let mut values = gs.to_vec();
                tanh_backward_in_place(ys, &mut values);
                let array = ndarray::ArrayD::from_shape_vec(y.raw_dim(), values)
                    .expect("the shape of the inputs");
                return NdArrayTensor::F32(array.into_shared().into());
            }
        }
        let square = Self::float_mul(output.clone(), output);
        let slope = Self::float_add_scalar(Self::float_neg(square), 1f32.into());
        Self::float_mul(grad, slope)
    }
}

#[cfg(feature = "flex")]
impl ActivationOps for Flex {}

/// `grad = grad * (1 - output^2)` element by element, in burn's tanh-backward operations
/// (`grad * (-(y * y) + 1)`), so its values to the bit.
pub(crate) fn tanh_backward_in_place(output: &[f32], grad: &mut [f32]) {
    for (g, &y) in grad.iter_mut().zip(output) {
        *g *= -(y * y) + 1.0;
    }
}

impl<B: Backend + ActivationOps, C: CheckpointStrategy> ActivationOps for Autodiff<B, C> {
    fn exact_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        /// `d tanh(x) = (1 - tanh(x)^2) dx`, from the output kept by the forward pass.
        #[derive(Debug)]
        struct TanhBackward;

        impl<B: Backend + ActivationOps> Backward<B, 1> for TanhBackward {
            type State = FloatTensor<B>;

            fn backward(
                self,
                ops: Ops<Self::State, 1>,
                grads: &mut Gradients,
                _checkpointer: &mut Checkpointer,
            ) {
                let [parent] = ops.parents;
                let grad = grads.consume::<B>(&ops.node);
                if let Some(parent) = parent {
                    grads.register::<B>(parent.id, B::tanh_backward(ops.state, grad));
                }
            }
        }

        let (input, node) = x.into_parts();
        match TanhBackward.prepare::<C>([node]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => {
                let output = B::exact_tanh(input);
                prep.finish(output.clone(), output)
            }
            OpsKind::UnTracked(prep) => prep.finish(B::exact_tanh(input)),
        }
    }
}

/// Element-wise tanh of a tensor: the values and gradients of [`Tensor::tanh`], bit for bit,
/// computed faster on the ndarray backend (see the module documentation).
///
/// ```
/// use burn::prelude::Tensor;
/// # #[allow(deprecated)]
/// let device = burn::prelude::Device::ndarray();
/// let x = Tensor::<1>::from_floats([-2.0, 0.0, 0.5], &device);
/// let fast = rl_kernels::tanh(x.clone()).into_data();
/// fast.assert_eq(&x.tanh().into_data(), true);
/// ```
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if !has_extension(x.device()) {
        return x.tanh();
    }
    Tensor::from_dispatch(<Dispatch as ActivationOps>::exact_tanh(x.into_dispatch()))
}

/// `grad * (1 - output^2)`: the gradient through a tanh, from its output, as burn's tanh
/// backward computes it (the same values to the bit), in one pass on ndarray.
///
/// ```
/// use burn::prelude::Tensor;
/// # #[allow(deprecated)]
/// let device = burn::prelude::Device::ndarray();
/// let y = Tensor::<1>::from_floats([-0.5, 0.0, 0.9], &device);
/// let g = Tensor::<1>::from_floats([1.0, 2.0, 3.0], &device);
/// let expected = g.clone() * (y.clone().powi_scalar(2).neg() + 1.0);
/// rl_kernels::tanh_backward(y, g).into_data().assert_eq(&expected.into_data(), true);
/// ```
pub fn tanh_backward<const D: usize>(output: Tensor<D>, grad: Tensor<D>) -> Tensor<D> {
    if !has_extension(output.device()) {
        return grad * (output.powi_scalar(2).neg() + 1.0);
    }
    Tensor::from_dispatch(<Dispatch as ActivationOps>::tanh_backward(
        output.into_dispatch(),
        grad.into_dispatch(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::bits;
    use crate::test_support::{autodiff_device, cpu_device};

    fn inputs(device: &Device) -> Tensor<2> {
        let values: Vec<f32> = (0..4000).map(|i| (i as f32 - 2000.0) * 0.0137).collect();
        crate::test_support::matrix(&values, 40, 100, device)
    }

    #[test]
    fn forward_equals_burns_tanh_bit_for_bit() {
        let x = inputs(&cpu_device());
        assert_eq!(bits(tanh(x.clone())), bits(x.tanh()));
    }

    #[test]
    fn gradient_equals_burns_tanh_gradient_bit_for_bit() {
        let device = autodiff_device();
        let grad_of = |f: fn(Tensor<2>) -> Tensor<2>| {
            let x = inputs(&device).require_grad();
            let weights = inputs(&device).sin();
            let loss = (f(x.clone()) * weights).sum();
            let grads = loss.backward();
            x.grad(&grads).expect("x is tracked")
        };
        let ours = grad_of(tanh);
        let burns = grad_of(|x| x.tanh());
        assert_eq!(bits(ours), bits(burns));
    }

    #[cfg(feature = "flex")]
    #[test]
    fn on_flex_it_is_flexs_own_tanh() {
        let device = Device::flex();
        let x = inputs(&device);
        assert_eq!(bits(tanh(x.clone())), bits(x.tanh()));
        let x = inputs(&device.autodiff()).require_grad();
        let grads = tanh(x.clone()).sum().backward();
        assert!(x.grad(&grads).is_some());
    }

    #[test]
    fn the_fused_backward_equals_burns_operations_bit_for_bit() {
        let device = cpu_device();
        let y = tanh(inputs(&device));
        let g = inputs(&device).sin();
        let burns = g.clone() * (y.clone().powi_scalar(2).neg() + 1.0);
        assert_eq!(bits(tanh_backward(y, g)), bits(burns));
    }

    #[test]
    fn a_tanh_inside_a_graph_passes_gradients_through() {
        // d/dx sum(tanh(2x)) = 2 (1 - tanh(2x)^2).
        let device = autodiff_device();
        let x = Tensor::<1>::from_floats([-0.7, 0.0, 0.3], &device).require_grad();
        let grads = tanh(x.clone() * 2.0).sum().backward();
        let got = x.grad(&grads).expect("x is tracked").to_data();
        let expected: Vec<f32> = [-0.7f32, 0.0, 0.3]
            .iter()
            .map(|&v| 2.0 * (1.0 - (2.0 * v).tanh().powi(2)))
            .collect();
        for (g, e) in got.try_to_vec::<f32>().unwrap().iter().zip(&expected) {
            assert!((g - e).abs() < 1e-6, "{g} vs {e}");
        }
    }
}
