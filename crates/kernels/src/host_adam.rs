//! burn's Adam on plain `f32` slices: the same values to the bit, and the same saved record.
//!
//! A small network's Adam step through burn costs far more than its arithmetic: burn's module
//! optimizer maps every parameter through a type-erased state table and runs about a dozen
//! tensor operations on each. [`HostAdam`] does the same element-wise `f32` operations, in
//! burn's order, in one loop per parameter. Its record is burn's own optimizer record
//! (burnpack, keyed by parameter id), so a state saved by either one restores into the other.

use std::collections::BTreeMap;

use burn_pack::{Bytes, DType, Reader, Scalar, Tensor as PackTensor, Writer};

/// burn's `AdamConfig` defaults, with epsilon 1e-8 (`AdamConfig::new().with_epsilon(1e-8)`,
/// as `rl-core`'s `FirstOrderOptimizer::adam` configures burn's Adam).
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
/// use rl_kernels::HostAdam;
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
    /// What the steps scale `learning_rate` by (a schedule's; not part of the record).
    learning_rate_factor: f64,
    moments: Vec<Option<AdamMoments>>,
}

impl HostAdam {
    /// Adam with the given learning rate for `parameters` parameters (indexed from 0), each
    /// without state until its first step.
    pub fn new(learning_rate: f64, parameters: usize) -> Self {
        Self {
            learning_rate,
            learning_rate_factor: 1.0,
            moments: vec![None; parameters],
        }
    }

    /// The learning rate (its own: the one its saved state records).
    pub fn learning_rate(&self) -> f64 {
        self.learning_rate
    }

    /// Scales the steps that follow: they take `factor` times the learning rate (1 until
    /// set), as a learning-rate schedule does without changing the saved state.
    pub fn set_learning_rate_factor(&mut self, factor: f64) {
        debug_assert!(factor > 0.0 && factor.is_finite(), "factor {factor}");
        self.learning_rate_factor = factor;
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
        let learning_rate = (self.learning_rate * self.learning_rate_factor) as f32;
        for ((x, &m), &v) in values.iter_mut().zip(&state.first).zip(&state.second) {
            let update = (m * factor) / (v.sqrt() + epsilon);
            *x -= update * learning_rate;
        }
    }

    /// burn's optimizer record of this state (burnpack bytes, as burn's `ModuleOptimizer`
    /// writes them: each parameter's moments and step count under its id), for `parameters`
    /// (in index order); parameters without state yet have no entry.
    ///
    /// # Errors
    /// If `parameters` does not name each parameter, or burnpack fails to write.
    pub fn to_record(&self, parameters: &[RecordedParameter]) -> Result<Vec<u8>, RecordError> {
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
        writer
            .into_bytes()
            .map_err(|e| RecordError(format!("Adam's record: {e:?}")))
            .map(|bytes| bytes.to_vec())
    }

    /// Replaces the state by the one in `record`, burn's optimizer record as
    /// [`HostAdam::to_record`] or burn's `ModuleOptimizer` writes it, for a module with these
    /// `parameters`; parameters the record has no state for start fresh.
    ///
    /// # Errors
    /// If the record is not burn's optimizer record, holds state for a parameter not among
    /// `parameters`, or a moment's shape differs from its parameter's. Nothing changes then.
    pub fn load_record(
        &mut self,
        record: Vec<u8>,
        parameters: &[RecordedParameter],
    ) -> Result<(), RecordError> {
        let bad = |e: burn_pack::Error| RecordError(format!("Adam's record: {e}"));
        let reader = Reader::from_bytes(Bytes::from_bytes_vec(record)).map_err(bad)?;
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
                .map_err(|_| RecordError(format!("Adam's record: {prefix}'s time")))?;
            let mut take = |name: &str| -> Result<Vec<f32>, RecordError> {
                let key = format!("{prefix}.momentum.{name}");
                let (shape, values) = moments
                    .remove(&key)
                    .ok_or_else(|| RecordError(format!("Adam's record: {key} is missing")))?;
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

/// A record [`HostAdam`] could not write or read, or one that does not fit its parameters: the
/// message names what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct RecordError(String);

/// `Ok` if `ok`, else a [`RecordError`] with `message`.
fn ensure(ok: bool, message: impl FnOnce() -> String) -> Result<(), RecordError> {
    if ok {
        Ok(())
    } else {
        Err(RecordError(message()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{autodiff_device, bits, matrix, vector};
    use burn::module::{Module, Param};
    use burn::nn::Linear;
    use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer, OptimizerRecord};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A network as `rl-core`'s `Mlp` is one (so burn records its parameters under the same
    /// paths, `layers.0.weight`...).
    #[derive(Module, Debug)]
    struct Net {
        layers: Vec<Linear>,
    }

    impl Net {
        /// The parameters as burn's optimizer record names them, weight and bias per layer.
        fn recorded_parameters(&self) -> Vec<RecordedParameter> {
            let mut named = Vec::new();
            for (i, layer) in self.layers.iter().enumerate() {
                let bias = layer.bias.as_ref().expect("a bias");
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

        /// Every parameter's values, weight and bias per layer.
        fn values(&self) -> Vec<Vec<f32>> {
            self.layers
                .iter()
                .flat_map(|l| {
                    let bias = l.bias.as_ref().expect("a bias").val();
                    [crate::to_vec_f32(l.weight.val()), crate::to_vec_f32(bias)]
                })
                .collect()
        }

        fn bits(&self) -> Vec<Vec<u32>> {
            self.layers
                .iter()
                .flat_map(|l| [bits(l.weight.val()), bits(l.bias.as_ref().unwrap().val())])
                .collect()
        }
    }

    /// burn's Adam as `rl-core`'s `FirstOrderOptimizer::adam` configures it.
    fn burns_adam() -> ModuleOptimizer {
        AdamConfig::new().with_epsilon(1e-8).init()
    }

    /// A `[3, 5, 4, 1]` network on the autodiff device and, per step, a gradient for each of
    /// its parameters (of varied magnitudes, some exactly zero, as a tanh network's are).
    fn network_and_gradients(steps: usize) -> (Net, Vec<Vec<Vec<f32>>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let device = autodiff_device();
        let layers = [3, 5, 4, 1]
            .windows(2)
            .map(|w| {
                let weight: Vec<f32> = (0..w[0] * w[1])
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect();
                Linear {
                    weight: Param::from_tensor(matrix(&weight, w[0], w[1], &device)),
                    bias: Some(Param::from_tensor(vector(&vec![0.0; w[1]], &device))),
                }
            })
            .collect();
        let net = Net { layers };
        let sizes: Vec<usize> = net.values().iter().map(Vec::len).collect();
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
        (net, gradients)
    }

    /// Steps burn's Adam on `net` with these gradients.
    fn burn_steps(net: Net, adam: &mut ModuleOptimizer, gradients: &[Vec<Vec<f32>>]) -> Net {
        gradients.iter().fold(net, |net, step| {
            let device = autodiff_device().without_autodiff();
            let mut grads = GradientsParams::new();
            for (pair, layer) in step.chunks(2).zip(&net.layers) {
                let [rows, cols] = layer.weight.val().dims();
                grads.register(layer.weight.id, matrix(&pair[0], rows, cols, &device));
                let bias = layer.bias.as_ref().expect("a bias");
                grads.register(bias.id, vector(&pair[1], &device));
            }
            adam.step(1e-3, net, grads)
        })
    }

    /// Steps [`HostAdam`] on a host copy of `net` with these gradients.
    fn host_steps(mut net: Net, adam: &mut HostAdam, gradients: &[Vec<Vec<f32>>]) -> Net {
        let mut host = crate::HostMlp::of(&net.layers);
        for step in gradients {
            for (index, (values, gradient)) in host.parameters_mut().zip(step).enumerate() {
                adam.step(index, values, gradient);
            }
        }
        host.write_into(&mut net.layers);
        net
    }

    fn burns_record(adam: &ModuleOptimizer) -> Vec<u8> {
        adam.to_record()
            .into_bytes()
            .expect("burn writes its record")
            .to_vec()
    }

    #[test]
    fn steps_equal_burns_adam_bit_for_bit() {
        let (net, gradients) = network_and_gradients(40);
        let by_burn = burn_steps(net.clone(), &mut burns_adam(), &gradients);
        let mut adam = HostAdam::new(1e-3, 6);
        let by_host = host_steps(net, &mut adam, &gradients);
        assert_eq!(by_host.bits(), by_burn.bits());
        assert_eq!(adam.moments(0).map(|m| m.time), Some(40));
    }

    #[test]
    fn a_record_continues_in_either_optimizer() {
        let (net, gradients) = network_and_gradients(20);
        let (first, second) = gradients.split_at(10);
        let parameters = net.recorded_parameters();
        let mut burn_adam = burns_adam();
        let by_burn = burn_steps(net.clone(), &mut burn_adam, first);
        let mut host_adam = HostAdam::new(1e-3, 6);
        let by_host = host_steps(net, &mut host_adam, first);
        let expected = burn_steps(by_burn.clone(), &mut burn_adam.clone(), second).bits();

        // burn's record into HostAdam, and HostAdam's into burn's Adam.
        let mut from_burn = HostAdam::new(1e-3, 6);
        from_burn
            .load_record(burns_record(&burn_adam), &parameters)
            .unwrap();
        assert_eq!(from_burn, host_adam);
        assert_eq!(host_steps(by_burn, &mut from_burn, second).bits(), expected);
        let record = host_adam.to_record(&parameters).unwrap();
        let record = OptimizerRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(record))
            .expect("burn reads HostAdam's record");
        let mut from_host = burns_adam().load_record(record);
        assert_eq!(burn_steps(by_host, &mut from_host, second).bits(), expected);
    }

    #[test]
    fn a_record_that_does_not_fit_is_refused_and_changes_nothing() {
        let (net, gradients) = network_and_gradients(3);
        let parameters = net.recorded_parameters();
        let mut adam = HostAdam::new(1e-3, 6);
        host_steps(net, &mut adam, &gradients);
        let record = adam.to_record(&parameters).unwrap();
        let message = |result: Result<(), RecordError>| result.unwrap_err().to_string();

        let mut reshaped = parameters.clone();
        reshaped[0].shape = vec![5, 3];
        let mut fresh = HostAdam::new(1e-3, 6);
        let error = message(fresh.load_record(record.clone(), &reshaped));
        assert!(
            error.contains("layers.0.weight") && error.contains("shape"),
            "{error}"
        );
        let mut renamed = parameters.clone();
        renamed[2].id += 1;
        let error = message(fresh.load_record(record, &renamed));
        assert!(error.contains("does not have"), "{error}");
        assert!(message(fresh.load_record(vec![0; 3], &parameters)).contains("Adam's record"));
        assert_eq!(fresh, HostAdam::new(1e-3, 6));
        let error = adam.to_record(&parameters[1..]).unwrap_err().to_string();
        assert!(error.contains("5 parameters named for 6 states"), "{error}");
    }
}
