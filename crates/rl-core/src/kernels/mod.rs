//! burn operations that compute what burn computes, to the bit, in less time: the hot spots
//! of small-network training on the CPU, each found with `perf` (docs/performance.md, "What
//! was changed").
//!
//! Each is a burn backend extension with a fast kernel for the ndarray backend (in the same
//! `f32` operations and order as burn-ndarray's own, or an approximation that provably rounds
//! to burn's value, so a run's statistics do not change), burn's own computation on flex, and
//! burn's plain tensor operation on any backend the extension does not cover.
//!
//! | operation | replaces | why |
//! |---|---|---|
//! | [`tanh`], [`tanh_backward`] | `x.tanh()` and its autodiff backward | burn-ndarray's tanh goes through `f64` libm; autodiff recomputed it in the backward pass |
//! | [`column_sums`] | `x.sum_dim(0)` | a layer's bias gradient: burn-ndarray adds one row at a time, each a whole array operation |
//! | [`transpose_matmul`], [`matmul_transpose`] | `a.transpose().matmul(b)`, `a.matmul(b.transpose())` | burn-ndarray copies a transposed operand element by element before the product |

#![allow(deprecated)] // ndarray is the backend this project targets

mod column_sum;
mod tanh;
pub mod tanh_host;
mod transposed_product;

pub(crate) use column_sum::column_sums_into;
pub use column_sum::{ColumnSumOps, column_sums};
pub(crate) use tanh::tanh_backward_in_place;
pub use tanh::{ActivationOps, tanh, tanh_backward};
pub use tanh_host::{tanh_f32, tanh_in_place};
pub(crate) use transposed_product::product_into;
pub use transposed_product::{TransposedProductOps, matmul_transpose, transpose_matmul};

use burn::backend::DispatchDevice;
use burn::prelude::Device;

/// Whether this module's extensions are implemented for the device's backend (burn panics on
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

/// Whether `tensor` is an `f32` tensor of burn-ndarray, whose arithmetic the host-side passes
/// ([`crate::policy::HostMlp`], [`crate::optimizer::HostAdam`]) reproduce to the bit.
pub fn is_ndarray_f32<const D: usize>(tensor: &burn::prelude::Tensor<D>) -> bool {
    tensor.dtype() == burn::tensor::DType::F32
        && matches!(
            tensor.device().without_autodiff().as_dispatch(),
            DispatchDevice::NdArray(_)
        )
}

/// A tensor's `f32` values as bits, for the kernels' bit-for-bit tests.
#[cfg(test)]
fn test_bits<const D: usize>(t: burn::prelude::Tensor<D>) -> Vec<u32> {
    t.into_data()
        .try_to_vec::<f32>()
        .expect("f32 data")
        .iter()
        .map(|v| v.to_bits())
        .collect()
}
