//! Products with a transposed operand (`a^T b`, `a b^T`), the two products of a layer's
//! backward pass.
//!
//! burn-ndarray's product first copies a transposed (strided) operand into row-major order,
//! element by element through ndarray's general iterator: in the hand-written backward passes
//! those copies cost a third as much as the products. matrixmultiply, the kernel under both,
//! takes any strides and packs its operands into the same panels whatever their layout, so
//! [`transpose_matmul`] and [`matmul_transpose`] hand it the transposed view directly and get
//! the same product, to the bit, without the copy.

#[cfg(feature = "flex")]
use burn::backend::Flex;
use burn::backend::ndarray::NdArrayTensor;
use burn::backend::ops::FloatTensorOps;
use burn::backend::tensor::FloatTensor;
use burn::backend::{Backend, Dispatch, NdArray, backend_extension};
use burn::prelude::*;
use ndarray::{Array2, ArrayView2, Ix2};

/// The products this crate adds to burn's backends (not differentiable: they serve
/// hand-written backward passes on plain tensors).
#[backend_extension(NdArray, Flex: cfg(feature = "flex"))]
pub trait TransposedProductOps: Backend {
    /// `a^T b`, equal to `float_matmul(float_transpose(a), b)`.
    fn transpose_matmul(a: FloatTensor<Self>, b: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::float_matmul(Self::float_transpose(a), b)
    }

    /// `a b^T`, equal to `float_matmul(a, float_transpose(b))`.
    fn matmul_transpose(a: FloatTensor<Self>, b: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::float_matmul(a, Self::float_transpose(b))
    }
}

/// Two `f32` matrices of `a` and `b`, if both are 2-D `f32` arrays.
fn matrices<'a>(
    a: &'a NdArrayTensor,
    b: &'a NdArrayTensor,
) -> Option<(ArrayView2<'a, f32>, ArrayView2<'a, f32>)> {
    match (a, b) {
        (NdArrayTensor::F32(a), NdArrayTensor::F32(b)) => Some((
            a.view().into_dimensionality::<Ix2>().ok()?,
            b.view().into_dimensionality::<Ix2>().ok()?,
        )),
        _ => None,
    }
}

/// `lhs rhs` into a fresh row-major matrix, as burn-ndarray calls the kernel.
fn product(lhs: ArrayView2<'_, f32>, rhs: ArrayView2<'_, f32>) -> NdArrayTensor {
    let (rows, cols) = (lhs.nrows(), rhs.ncols());
    let mut out = Vec::new();
    product_into(lhs, rhs, &mut out);
    let out = Array2::from_shape_vec((rows, cols), out).expect("rows x cols values");
    NdArrayTensor::F32(out.into_dyn().into_shared().into())
}

/// `lhs rhs` into `out` (row-major, resized), through the call burn-ndarray's matmul makes
/// (`general_mat_mul` into zeros), so its product to the bit.
pub(crate) fn product_into(lhs: ArrayView2<'_, f32>, rhs: ArrayView2<'_, f32>, out: &mut Vec<f32>) {
    let (rows, cols) = (lhs.nrows(), rhs.ncols());
    out.clear();
    out.resize(rows * cols, 0.0);
    let mut c = ndarray::ArrayViewMut2::from_shape((rows, cols), out.as_mut_slice())
        .expect("the buffer holds rows x cols");
    ndarray::linalg::general_mat_mul(1.0, &lhs, &rhs, 0.0, &mut c);
}

impl TransposedProductOps for NdArray {
    fn transpose_matmul(a: FloatTensor<Self>, b: FloatTensor<Self>) -> FloatTensor<Self> {
        if let Some((x, y)) = matrices(&a, &b)
            && x.nrows() == y.nrows()
        {
            return product(x.t(), y);
        }
        Self::float_matmul(Self::float_transpose(a), b)
    }

    fn matmul_transpose(a: FloatTensor<Self>, b: FloatTensor<Self>) -> FloatTensor<Self> {
        if let Some((x, y)) = matrices(&a, &b)
            && x.ncols() == y.ncols()
        {
            return product(x, y.t());
        }
        Self::float_matmul(a, Self::float_transpose(b))
    }
}

#[cfg(feature = "flex")]
impl TransposedProductOps for Flex {}

/// `a.transpose().matmul(b)` for plain (not autodiff) matrices, the same values to the bit.
///
/// ```
/// use burn::prelude::Tensor;
/// # #[allow(deprecated)]
/// let device = burn::prelude::Device::ndarray();
/// let a = Tensor::<2>::from_floats([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], &device);
/// let b = Tensor::<2>::from_floats([[1.0], [-1.0]], &device);
/// let p = rl_kernels::transpose_matmul(a.clone(), b.clone());
/// p.into_data().assert_eq(&a.transpose().matmul(b).into_data(), true);
/// ```
pub fn transpose_matmul(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    if !super::has_extension(a.device()) {
        return a.transpose().matmul(b);
    }
    Tensor::from_dispatch(<Dispatch as TransposedProductOps>::transpose_matmul(
        a.into_dispatch(),
        b.into_dispatch(),
    ))
}

/// `a.matmul(b.transpose())` for plain (not autodiff) matrices, the same values to the bit.
///
/// ```
/// use burn::prelude::Tensor;
/// # #[allow(deprecated)]
/// let device = burn::prelude::Device::ndarray();
/// let a = Tensor::<2>::from_floats([[1.0, 2.0], [3.0, 4.0]], &device);
/// let b = Tensor::<2>::from_floats([[0.5, -1.0], [2.0, 0.0], [1.0, 1.0]], &device);
/// let p = rl_kernels::matmul_transpose(a.clone(), b.clone());
/// p.into_data().assert_eq(&a.matmul(b.transpose()).into_data(), true);
/// ```
pub fn matmul_transpose(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    if !super::has_extension(a.device()) {
        return a.matmul(b.transpose());
    }
    Tensor::from_dispatch(<Dispatch as TransposedProductOps>::matmul_transpose(
        a.into_dispatch(),
        b.into_dispatch(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::bits;
    use crate::test_support::{cpu_device, matrix};

    #[test]
    fn the_products_equal_burns_bit_for_bit() {
        let device = cpu_device();
        let filled = |rows: usize, cols: usize, salt: usize| {
            let values: Vec<f32> = (0..rows * cols)
                .map(|i| (((i + salt) * 7919) % 1013) as f32 * 0.0037 - 1.8)
                .collect();
            matrix(&values, rows, cols, &device)
        };
        // The backward passes' shapes: x^T g over a batch, g W^T through a layer.
        for (n, a, b) in [
            (128, 3, 64),
            (128, 64, 64),
            (128, 64, 1),
            (1000, 64, 1),
            (7, 5, 3),
        ] {
            let (x, g) = (filled(n, a, 1), filled(n, b, 2));
            assert_eq!(
                bits(transpose_matmul(x.clone(), g.clone())),
                bits(x.transpose().matmul(g.clone())),
                "x^T g, {n} x {a} and {n} x {b}"
            );
            let w = filled(a, b, 3);
            assert_eq!(
                bits(matmul_transpose(g.clone(), w.clone())),
                bits(g.matmul(w.transpose())),
                "g W^T, {n} x {b} and {a} x {b}"
            );
        }
    }
}
