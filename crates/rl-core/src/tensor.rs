//! Moving data between host vectors and burn tensors.
//!
//! Host-side values that must be exact (flat parameters, conjugate-gradient vectors, line-search
//! values) are `f64`; tensors use whatever float dtype their device is configured with (`f32`
//! by default, `f64` in the gradient-check tests).

use burn::prelude::*;
use burn::tensor::TensorData;

/// The default device for plain (non-differentiable) computation: burn's ndarray CPU backend,
/// or burn's flex CPU backend with the cargo feature `flex-default`. Every default part
/// (policies, baselines) is built on it; the algorithms compute on their policy's device.
#[allow(deprecated)] // ndarray is the backend this project targets; flex is its successor
pub fn cpu_device() -> Device {
    #[cfg(feature = "flex-default")]
    return Device::flex();
    #[cfg(not(feature = "flex-default"))]
    Device::ndarray()
}

/// burn's ndarray CPU backend (the default device unless `flex-default`).
#[allow(deprecated)]
pub fn ndarray_device() -> Device {
    Device::ndarray()
}

/// burn's flex CPU backend (cargo feature `flex`), e.g. to build a policy and baseline on it
/// and compare (`crates/bench/benches/backends.rs`).
#[cfg(feature = "flex")]
pub fn flex_device() -> Device {
    Device::flex()
}

/// [`cpu_device`] with autodiff enabled, for losses that are differentiated.
pub fn autodiff_device() -> Device {
    cpu_device().autodiff()
}

/// Makes the CPU devices (plain and autodiff) compute in `f64`, for checks that must be exact
/// (gradient tests). Must run before any tensor exists in the process; later calls do nothing.
///
/// # Panics
/// If a tensor was already created on the CPU device with the default `f32`.
pub fn configure_f64() {
    static INIT: std::sync::Once = std::sync::Once::new();
    INIT.call_once(|| {
        cpu_device()
            .configure(burn::tensor::FloatDType::F64)
            .expect("configure_f64 runs before any tensor is created");
        // The autodiff device shares the settings on some backends; configuring it again then
        // reports "already initialized", which is fine.
        let _ = autodiff_device().configure(burn::tensor::FloatDType::F64);
    });
}

/// A `[rows, cols]` tensor from row-major `f32` data.
pub fn matrix(data: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    assert_eq!(data.len(), rows * cols, "matrix data has the wrong length");
    Tensor::from_data(TensorData::new(data.to_vec(), [rows, cols]), device)
}

/// A 1-D tensor from `f64` data (converted to the device's dtype).
pub fn vector_f64(data: &[f64], device: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(data.to_vec(), [data.len()]), device)
}

/// A 1-D tensor from `f32` data.
pub fn vector(data: &[f32], device: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(data.to_vec(), [data.len()]), device)
}

/// The tensor's values as `f64`, row-major.
pub fn to_vec_f64<const D: usize>(t: Tensor<D>) -> Vec<f64> {
    t.into_data()
        .convert::<f64>()
        .try_into_vec::<f64>()
        .expect("a float tensor converts to f64")
}

/// The tensor's values as `f32`, row-major.
pub fn to_vec_f32<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .expect("a float tensor converts to f32")
}

/// The single value of a one-element tensor.
pub fn scalar(t: Tensor<1>) -> f64 {
    to_vec_f64(t)[0]
}
