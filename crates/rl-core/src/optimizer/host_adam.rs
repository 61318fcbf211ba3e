//! burn's Adam on plain `f32` slices: the same values to the bit, and the same saved record.
//!
//! A small network's Adam step through burn costs far more than its arithmetic: burn's module
//! optimizer maps every parameter through a type-erased state table and runs about a dozen
//! tensor operations on each. [`HostAdam`] does the same element-wise `f32` operations, in
//! burn's order, in one loop per parameter. Its saved state is burn's own optimizer record
//! (burnpack, keyed by parameter id), so a state saved by either one restores into the other.

use std::collections::BTreeMap;

use burn_pack::{Bytes, DType, Reader, Scalar, Tensor as PackTensor, Writer};

use crate::Result;
use crate::resume::{ensure, from_base64, to_base64};

/// burn's `AdamConfig` defaults, with the epsilon this crate uses ([`crate::FirstOrderOptimizer::adam`]).
const BETA_1: f32 = 0.9;
const BETA_2: f32 = 0.999;
const EPSILON: f32 = 1e-8;

/// One parameter's Adam state: burn's `AdaptiveMomentumState` (step count, first and second
/// moments) as host vectors.
#[derive(Clone, Debug, PartialEq)]
pub struct AdamMoments {
    /// Steps taken.
    pub time: usize,
    /// The running mean of the gradient.
    pub first: Vec<f32>,
    /// The running mean of the squared gradient.
    pub second: Vec<f32>,
}

/// What [`HostAdam`]'s record needs to know of a parameter: the id and module path burn's
/// record stores it under, and its shape.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedParameter {
    /// The parameter's id (`ParamId::val()`).
    pub id: u64,
    /// Its path in the module, as burn's optimizer records it (e.g. `layers.0.weight`).
    pub path: String,
    /// Its shape.
    pub shape: Vec<usize>,
}

/// Adam (beta 0.9 / 0.999, epsilon 1e-8) over a fixed list of `f32` parameters, computing
/// exactly what burn's `Adam` computes on the ndarray backend.
///
/// ```
/// use rl_core::optimizer::HostAdam;
/// let mut adam = HostAdam::new(0.1, 1);
/// let mut x = [3.0f32];
/// for _ in 0..200 {
///     let gradient = [2.0 * x[0]]; // of x^2
///     adam.step(0, &mut x, &gradient);
/// }
/// assert!(x[0].abs() < 0.05);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct HostAdam {
    learning_rate: f64,
    moments: Vec<Option<AdamMoments>>,
}

impl HostAdam {
    /// Adam with the given learning rate for `parameters` parameters (indexed from 0), each
    /// without state until its first step.
    pub fn new(learning_rate: f64, parameters: usize) -> Self {
        Self {
            learning_rate,
            moments: vec![None; parameters],
        }
    }

    /// The learning rate.
    pub fn learning_rate(&self) -> f64 {
        self.learning_rate
    }

    /// Parameter `index`'s state (`None` before its first step).
    pub fn moments(&self, index: usize) -> Option<&AdamMoments> {
        self.moments[index].as_ref()
    }

    /// One step of parameter `index` (`values`) along `gradient`: burn's `Adam::step` with
    /// its `AdaptiveMomentum::transform`, operation by operation (each product and sum
    /// rounded to `f32` on its own, no fused multiply-add).
    ///
    /// # Panics
    /// If `index` is out of range or the lengths differ from each other or from the state's.
    pub fn step(&mut self, index: usize, values: &mut [f32], gradient: &[f32]) {
        assert_eq!(values.len(), gradient.len(), "a gradient per value");
        let (keep_1, keep_2) = (1.0 - BETA_1, 1.0 - BETA_2);
        let state = match &mut self.moments[index] {
            Some(state) => {
                assert_eq!(state.first.len(), gradient.len(), "the state's length");
                for ((m, v), &g) in state.first.iter_mut().zip(&mut state.second).zip(gradient) {
                    *m = *m * BETA_1 + g * keep_1;
                    *v = *v * BETA_2 + (g * g) * keep_2;
                }
                state
            }
            // burn's first step starts the moments from the gradient alone.
            slot @ None => slot.insert(AdamMoments {
                time: 0,
                first: gradient.iter().map(|&g| g * keep_1).collect(),
                second: gradient.iter().map(|&g| (g * g) * keep_2).collect(),
            }),
        };
        state.time += 1;
        let time = state.time as i32;
        let correction_2 = (1.0 - BETA_2.powi(time)).sqrt();
        let factor = correction_2 / (1.0 - BETA_1.powi(time));
        let epsilon = EPSILON * correction_2;
        // burn multiplies by the learning rate as a tensor scalar: rounded to f32.
        let learning_rate = self.learning_rate as f32;
        for ((x, &m), &v) in values.iter_mut().zip(&state.first).zip(&state.second) {
            let update = (m * factor) / (v.sqrt() + epsilon);
            *x -= update * learning_rate;
        }
    }

    /// The state as JSON, `{"learning_rate", "record"}` with burn's optimizer record (burnpack,
    /// base64): the form [`crate::FirstOrderOptimizer`]'s state takes, for `parameters` (in
    /// index order).
    ///
    /// # Errors
    /// If `parameters` does not name each parameter, or burnpack fails to write.
    pub fn state(&self, parameters: &[RecordedParameter]) -> Result<serde_json::Value> {
        ensure(parameters.len() == self.moments.len(), || {
            format!(
                "Adam: {} parameters named for {} states",
                parameters.len(),
                self.moments.len()
            )
        })?;
        let mut tensors = Vec::new();
        let mut scalars = BTreeMap::new();
        let mut paths = BTreeMap::new();
        for (parameter, state) in parameters.iter().zip(&self.moments) {
            let Some(state) = state else { continue };
            let prefix = parameter.id.to_string();
            for (name, values) in [("moment_1", &state.first), ("moment_2", &state.second)] {
                let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
                tensors.push(PackTensor::new(
                    format!("{prefix}.momentum.{name}"),
                    DType::F32,
                    parameter.shape.clone(),
                    Some(parameter.id),
                    Bytes::from_bytes_vec(bytes),
                ));
            }
            let time = Scalar::UInt(state.time as u64);
            scalars.insert(format!("{prefix}.momentum.time"), time);
            let rank = Scalar::UInt(parameter.shape.len() as u64);
            scalars.insert(format!("{prefix}.__rank"), rank);
            paths.insert(prefix, parameter.path.clone());
        }
        let mut writer = Writer::new(tensors);
        for (key, value) in &scalars {
            writer = writer.with_scalar(key, *value);
        }
        for (key, value) in &paths {
            writer = writer.with_metadata(key, value);
        }
        let bytes = writer
            .into_bytes()
            .map_err(|e| crate::RlError::State(format!("Adam's record: {e:?}")))?;
        Ok(saved_state(self.learning_rate, &bytes))
    }

    /// Restores a state saved by [`HostAdam::state`] or by [`crate::FirstOrderOptimizer`] on
    /// a module with these `parameters`; parameters the record has no state for start fresh.
    ///
    /// # Errors
    /// If the learning rate differs, the record is not burn's optimizer record, holds state
    /// for a parameter not among `parameters`, or a moment's shape differs from its
    /// parameter's. Nothing changes then.
    pub fn restore(
        &mut self,
        state: &serde_json::Value,
        parameters: &[RecordedParameter],
    ) -> Result<()> {
        let bytes = saved_record(state, self.learning_rate)?;
        let bad = |e: burn_pack::Error| crate::RlError::State(format!("Adam's record: {e}"));
        let reader = Reader::from_bytes(Bytes::from_bytes_vec(bytes)).map_err(bad)?;
        let times = reader.scalars().clone();
        let mut moments: BTreeMap<String, (Vec<usize>, Vec<f32>)> = BTreeMap::new();
        for tensor in reader.into_tensors().map_err(bad)? {
            let (name, dtype, shape, _, bytes) = tensor.into_parts().map_err(bad)?;
            ensure(dtype == DType::F32, || {
                format!("Adam's record: {name} is {dtype:?}, not f32")
            })?;
            let values = bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect();
            moments.insert(name, (shape.to_vec(), values));
        }
        let mut restored = vec![None; parameters.len()];
        for (parameter, slot) in parameters.iter().zip(&mut restored) {
            let prefix = parameter.id.to_string();
            let Some(time) = times.get(&format!("{prefix}.momentum.time")) else {
                continue;
            };
            let time = u64::try_from(*time)
                .map_err(|_| crate::RlError::State(format!("Adam's record: {prefix}'s time")))?;
            let mut take = |name: &str| -> Result<Vec<f32>> {
                let key = format!("{prefix}.momentum.{name}");
                let (shape, values) = moments.remove(&key).ok_or_else(|| {
                    crate::RlError::State(format!("Adam's record: {key} is missing"))
                })?;
                ensure(shape == parameter.shape, || {
                    format!(
                        "Adam's record: {} ({key}) has shape {shape:?}, the parameter {:?}",
                        parameter.path, parameter.shape
                    )
                })?;
                Ok(values)
            };
            *slot = Some(AdamMoments {
                time: time as usize,
                first: take("moment_1")?,
                second: take("moment_2")?,
            });
        }
        ensure(moments.is_empty(), || {
            let names: Vec<&String> = moments.keys().collect();
            format!("Adam's record: state for parameters this network does not have: {names:?}")
        })?;
        self.moments = restored;
        Ok(())
    }
}

/// `{"learning_rate", "record"}`, burn's optimizer record as base64: how both this module's
/// and [`crate::FirstOrderOptimizer`]'s Adam save their state.
pub(super) fn saved_state(learning_rate: f64, record: &[u8]) -> serde_json::Value {
    serde_json::json!({
        "learning_rate": learning_rate,
        "record": to_base64(record),
    })
}

/// The record bytes of a state saved by [`saved_state`], which must be for `learning_rate`.
pub(super) fn saved_record(state: &serde_json::Value, learning_rate: f64) -> Result<Vec<u8>> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Saved {
        learning_rate: f64,
        record: String,
    }
    let saved: Saved = crate::resume::decode(state, "Adam")?;
    ensure(saved.learning_rate == learning_rate, || {
        format!(
            "Adam: saved with learning rate {}, this run has {learning_rate}",
            saved.learning_rate
        )
    })?;
    from_base64(&saved.record, "Adam's record")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FirstOrderOptimizer;
    use crate::flat::flat_params;
    use crate::policy::{HostMlp, Mlp};
    use crate::resume::Resumable;
    use crate::tensor::{autodiff_device, matrix};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A network and, per step, a gradient for each of its parameters (of varied magnitudes,
    /// some exactly zero, as a tanh network's are).
    fn network_and_gradients(steps: usize) -> (Mlp, Vec<Vec<Vec<f32>>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mlp = Mlp::new(&[3, 5, 4, 1], 1.0, &mut rng, &autodiff_device());
        let sizes: Vec<usize> = mlp
            .recorded_parameters()
            .iter()
            .map(|p| p.shape.iter().product())
            .collect();
        let gradients = (0..steps)
            .map(|_| {
                sizes
                    .iter()
                    .map(|&n| {
                        (0..n)
                            .map(|i| {
                                let scale = 10f32.powi(rng.random_range(-6..3));
                                if i % 7 == 3 {
                                    0.0
                                } else {
                                    scale * rng.random_range(-1.0..1.0)
                                }
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        (mlp, gradients)
    }

    /// Steps burn's Adam (through [`FirstOrderOptimizer`]) on `mlp` with these gradients.
    fn burn_steps(mlp: Mlp, adam: &mut FirstOrderOptimizer, gradients: &[Vec<Vec<f32>>]) -> Mlp {
        gradients.iter().fold(mlp, |mlp, step| {
            let device = autodiff_device().without_autodiff();
            let per_layer = step
                .chunks(2)
                .zip(&mlp.layers)
                .map(|(pair, layer)| {
                    let [rows, cols] = layer.weight.val().dims();
                    let w = matrix(&pair[0], rows, cols, &device);
                    (w, crate::tensor::vector(&pair[1], &device))
                })
                .collect();
            let grads = mlp.gradients_params(per_layer);
            adam.step_with_gradients(mlp, grads)
        })
    }

    /// Steps [`HostAdam`] on a host copy of `mlp` with these gradients.
    fn host_steps(mlp: Mlp, adam: &mut HostAdam, gradients: &[Vec<Vec<f32>>]) -> Mlp {
        let mut host = HostMlp::of(&mlp);
        for step in gradients {
            for (index, (values, gradient)) in host.parameters_mut().zip(step).enumerate() {
                adam.step(index, values, gradient);
            }
        }
        host.write_into(mlp)
    }

    fn bits(mlp: &Mlp) -> Vec<u64> {
        flat_params(mlp).iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn steps_equal_burns_adam_bit_for_bit() {
        let (mlp, gradients) = network_and_gradients(40);
        let by_burn = burn_steps(
            mlp.clone(),
            &mut FirstOrderOptimizer::adam(1e-3),
            &gradients,
        );
        let mut adam = HostAdam::new(1e-3, 6);
        let by_host = host_steps(mlp, &mut adam, &gradients);
        assert_eq!(bits(&by_host), bits(&by_burn));
        assert_eq!(adam.moments(0).map(|m| m.time), Some(40));
    }

    #[test]
    fn a_saved_state_continues_in_either_optimizer() {
        let (mlp, gradients) = network_and_gradients(20);
        let (first, second) = gradients.split_at(10);
        let parameters = mlp.recorded_parameters();
        let mut burn_adam = FirstOrderOptimizer::adam(1e-3);
        let by_burn = burn_steps(mlp.clone(), &mut burn_adam, first);
        let mut host_adam = HostAdam::new(1e-3, 6);
        let by_host = host_steps(mlp.clone(), &mut host_adam, first);
        let expected = bits(&burn_steps(by_burn.clone(), &mut burn_adam.clone(), second));

        // burn's record into HostAdam, and HostAdam's into burn's Adam.
        let mut from_burn = HostAdam::new(1e-3, 6);
        from_burn
            .restore(&burn_adam.state().unwrap(), &parameters)
            .unwrap();
        assert_eq!(from_burn, host_adam);
        assert_eq!(bits(&host_steps(by_burn, &mut from_burn, second)), expected);
        let mut from_host = FirstOrderOptimizer::adam(1e-3);
        from_host
            .restore(&host_adam.state(&parameters).unwrap())
            .unwrap();
        assert_eq!(bits(&burn_steps(by_host, &mut from_host, second)), expected);
    }

    #[test]
    fn a_state_that_does_not_fit_is_refused_and_changes_nothing() {
        let (mlp, gradients) = network_and_gradients(3);
        let parameters = mlp.recorded_parameters();
        let mut adam = HostAdam::new(1e-3, 6);
        host_steps(mlp, &mut adam, &gradients);
        let saved = adam.state(&parameters).unwrap();
        let message = |result: Result<()>| result.unwrap_err().to_string();

        let mut other_rate = HostAdam::new(1e-2, 6);
        assert!(message(other_rate.restore(&saved, &parameters)).contains("learning rate"));
        let mut reshaped = parameters.clone();
        reshaped[0].shape = vec![5, 3];
        let mut fresh = HostAdam::new(1e-3, 6);
        let error = message(fresh.restore(&saved, &reshaped));
        assert!(
            error.contains("layers.0.weight") && error.contains("shape"),
            "{error}"
        );
        let mut renamed = parameters.clone();
        renamed[2].id += 1;
        let error = message(fresh.restore(&saved, &renamed));
        assert!(error.contains("does not have"), "{error}");
        let garbled = serde_json::json!({"learning_rate": 1e-3, "record": "AAAA"});
        assert!(message(fresh.restore(&garbled, &parameters)).contains("Adam's record"));
        assert_eq!(fresh, HostAdam::new(1e-3, 6));
    }
}
