//! Column sums of a matrix (a layer's bias gradient: the output gradient summed over the
//! batch), as burn computes them, in one pass.
//!
//! burn-ndarray sums a row-major `[rows, cols]` tensor over its rows by adding the rows to a
//! zero row one at a time, each addition a whole ndarray operation; for the batches here that
//! bookkeeping cost more than the sums. [`column_sums`] adds in the same order (from zero, row
//! 0 first), so every sum is the same to the bit, in a single loop.

#[cfg(feature = "flex")]
use burn::backend::Flex;
use burn::backend::ndarray::NdArrayTensor;
use burn::backend::ops::FloatTensorOps;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Backend, Dispatch, NdArray, backend_extension};
use burn::prelude::*;

/// The reduction this crate adds to burn's backends (not differentiable: it serves
/// hand-written backward passes on plain tensors).
#[backend_extension(NdArray, Flex: cfg(feature = "flex"))]
pub trait ColumnSumOps: Backend {
    /// `[rows, cols] -> [1, cols]`, equal to `float_sum_dim(x, 0)`.
    fn column_sums(x: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::float_sum_dim(x, 0)
    }
}

impl ColumnSumOps for NdArray {
    fn column_sums(x: FloatTensor<Self>) -> FloatTensor<Self> {
        if let NdArrayTensor::F32(storage) = &x {
            let view = storage.view();
            // ndarray sums row by row unless the columns are its smallest stride (then it
            // sums each column on its own, in another order): only a row-major matrix takes
            // the loop below.
            if let (2, Some(values)) = (view.ndim(), view.as_slice()) {
                let cols = view.shape()[1];
                let mut sums = Vec::new();
                column_sums_into(values, cols, &mut sums);
                let array = ndarray::ArrayD::from_shape_vec(vec![1, cols], sums)
                    .expect("one row of the input's width");
                return NdArrayTensor::F32(array.into_shared().into());
            }
        }
        Self::float_sum_dim(x, 0)
    }
}

#[cfg(feature = "flex")]
impl ColumnSumOps for Flex {}

/// The column sums of row-major `values` (rows of `cols`) into `sums`, added from zero, row 0
/// first: burn-ndarray's order, so its sums to the bit.
pub(crate) fn column_sums_into(values: &[f32], cols: usize, sums: &mut Vec<f32>) {
    sums.clear();
    sums.resize(cols, 0.0);
    for row in values.chunks_exact(cols.max(1)) {
        for (s, &v) in sums.iter_mut().zip(row) {
            *s += v;
        }
    }
}

/// The sums of the columns of a plain (not autodiff) `[rows, cols]` tensor, shape `[1, cols]`:
/// `x.sum_dim(0)`, the same values to the bit.
///
/// ```
/// use burn::prelude::Tensor;
/// # #[allow(deprecated)]
/// let device = burn::prelude::Device::ndarray();
/// let x = Tensor::<2>::from_floats([[1.0, 2.0], [3.0, 4.0], [5.0, 6.5]], &device);
/// let sums = rl_kernels::column_sums(x.clone());
/// sums.into_data().assert_eq(&x.sum_dim(0).into_data(), true);
/// ```
pub fn column_sums(x: Tensor<2>) -> Tensor<2> {
    if !super::has_extension(x.device()) {
        return x.sum_dim(0);
    }
    Tensor::from_dispatch(<Dispatch as ColumnSumOps>::column_sums(x.into_dispatch()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::bits;
    use crate::test_support::{cpu_device, matrix};

    #[test]
    fn equals_burns_sum_bit_for_bit_for_every_shape() {
        let device = cpu_device();
        for (rows, cols) in [(1, 1), (128, 1), (7, 64), (1000, 64), (104, 3)] {
            let values: Vec<f32> = (0..rows * cols)
                .map(|i| ((i * 7919) % 1013) as f32 * 0.37 - 180.0)
                .collect();
            let x = matrix(&values, rows, cols, &device);
            assert_eq!(
                bits(column_sums(x.clone())),
                bits(x.clone().sum_dim(0)),
                "{rows} x {cols}"
            );
            // A transposed (column-major) view takes burn's own path.
            let t = x.transpose();
            assert_eq!(bits(column_sums(t.clone())), bits(t.sum_dim(0)));
        }
    }
}
