//! burn's values, to the bit, in less time: the hot spots of small-network training on the
//! CPU, each found with `perf` (docs/performance.md, "What was changed"), taken out of burn's
//! general machinery without changing a single result.
//!
//! This crate knows how burn computes (which `f32` operations, in which order); it knows
//! nothing of policies, baselines or training. `rl-core` holds those concepts and calls in
//! here (it depends on this crate, never the other way): its `Mlp` through the tensor
//! operations below; its MLP baseline's fit and TRPO's Fisher products, and `rl-algos`' PPO
//! epochs, through the host passes, on the device where they reproduce burn's arithmetic
//! ([`is_ndarray_f32`]).
//!
//! Two kinds of fast path:
//!
//! - **Tensor operations.** Each is a burn backend extension with a fast kernel for the
//!   ndarray backend (in the same `f32` operations and order as burn-ndarray's own, or an
//!   approximation that provably rounds to burn's value, so a run's statistics do not change),
//!   burn's own computation on flex (cargo feature `flex`), and burn's plain tensor operation
//!   on any backend the extension does not cover.
//!
//!   | operation | replaces | why |
//!   |---|---|---|
//!   | [`tanh`], [`tanh_backward`] | `x.tanh()` and its autodiff backward | burn-ndarray's tanh goes through `f64` libm; autodiff recomputed it in the backward pass |
//!   | [`column_sums`] | `x.sum_dim(0)` | a layer's bias gradient: burn-ndarray adds one row at a time, each a whole array operation |
//!   | [`transpose_matmul`], [`matmul_transpose`] | `a.transpose().matmul(b)`, `a.matmul(b.transpose())` | burn-ndarray copies a transposed operand element by element before the product |
//!
//!   [`tanh_f32`] and [`tanh_in_place`] are the tanh kernel itself, on host values.
//!
//! - **Host passes.** Whole training steps on plain `f32` slices, for networks small enough
//!   that a tensor's allocation and bookkeeping per operation cost more than the arithmetic:
//!
//!   | type | computes | as burn computes |
//!   |---|---|---|
//!   | [`HostMlp`], [`MlpPasses`] | a tanh MLP's batched forward pass, reverse pass (parameter gradients) and forward-mode pass (`J v`) | burn-ndarray's tensor passes over the same `Linear` layers |
//!   | [`HostLayer`] | one affine layer at one input (a rollout's action) | `Linear::forward`, up to summation order |
//!   | [`HostAdam`] | Adam's steps, with burn's optimizer record (burnpack) | burn's `Adam` on burn-ndarray |
//!
//! ```
//! use burn::prelude::{Device, Tensor};
//! # #[allow(deprecated)]
//! let device = Device::ndarray();
//! let x = Tensor::<2>::from_floats([[-2.0, 0.0], [0.5, 3.0]], &device);
//! // On ndarray f32 the host passes apply; the tensor operations work on any device.
//! assert!(rl_kernels::is_ndarray_f32(&x));
//! rl_kernels::tanh(x.clone()).into_data().assert_eq(&x.tanh().into_data(), true);
//! ```

#![warn(missing_docs)]
#![allow(deprecated)] // ndarray is the backend this project targets

mod column_sum;
pub mod host_adam;
pub mod host_mlp;
mod tanh;
pub mod tanh_host;
mod transposed_product;

pub use column_sum::{ColumnSumOps, column_sums};
pub use host_adam::{AdamMoments, HostAdam, RecordError, RecordedParameter};
pub use host_mlp::{HostLayer, HostMlp, MlpPasses};
pub use tanh::{ActivationOps, tanh, tanh_backward};
pub use tanh_host::{tanh_f32, tanh_in_place};
pub use transposed_product::{TransposedProductOps, matmul_transpose, transpose_matmul};

use burn::backend::DispatchDevice;
use burn::prelude::Device;

/// Whether this crate's extensions are implemented for the device's backend (burn panics on
/// a backend extension called elsewhere, e.g. on a GPU backend a user enabled).
fn has_extension(device: Device) -> bool {
    match device.without_autodiff().as_dispatch() {
        DispatchDevice::NdArray(_) => true,
        #[cfg(feature = "flex")]
        DispatchDevice::Flex(_) => true,
        #[allow(unreachable_patterns)]
        _ => false,
    }
}

/// Whether `tensor` is an `f32` tensor of burn-ndarray, whose arithmetic the host passes
/// ([`HostMlp`], [`HostAdam`]) reproduce to the bit: where a caller may train on the host
/// instead of in tensor operations.
///
/// ```
/// use burn::prelude::{Device, Tensor};
/// # #[allow(deprecated)]
/// let device = Device::ndarray();
/// assert!(rl_kernels::is_ndarray_f32(&Tensor::<1>::zeros([3], &device)));
/// assert!(rl_kernels::is_ndarray_f32(&Tensor::<1>::zeros([3], &device.autodiff())));
/// ```
pub fn is_ndarray_f32<const D: usize>(tensor: &burn::prelude::Tensor<D>) -> bool {
    tensor.dtype() == burn::tensor::DType::F32
        && matches!(
            tensor.device().without_autodiff().as_dispatch(),
            DispatchDevice::NdArray(_)
        )
}

/// A tensor's values as host `f32`s, row-major (as burn's `into_data` orders them).
fn to_vec_f32<const D: usize>(t: burn::prelude::Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .expect("a float tensor converts to f32")
}

/// What the tests share: the devices, tensors from host values, values as bits.
#[cfg(test)]
mod test_support {
    use burn::prelude::{Device, Tensor};
    use burn::tensor::TensorData;

    /// burn-ndarray, the backend the fast paths are for.
    pub fn cpu_device() -> Device {
        Device::ndarray()
    }

    /// [`cpu_device`] with autodiff.
    pub fn autodiff_device() -> Device {
        cpu_device().autodiff()
    }

    /// A `[rows, cols]` tensor of row-major `values`.
    pub fn matrix(values: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
        Tensor::from_data(TensorData::new(values.to_vec(), [rows, cols]), device)
    }

    /// A 1-D tensor of `values`.
    pub fn vector(values: &[f32], device: &Device) -> Tensor<1> {
        Tensor::from_data(TensorData::new(values.to_vec(), [values.len()]), device)
    }

    /// A tensor's `f32` values as bits, for the bit-for-bit tests.
    pub fn bits<const D: usize>(t: Tensor<D>) -> Vec<u32> {
        super::to_vec_f32(t).iter().map(|v| v.to_bits()).collect()
    }
}
