//! Adam's training state as a checkpoint keeps it, `{"learning_rate", "record"}` with burn's
//! optimizer record as base64: the one form of [`FirstOrderOptimizer`](crate::FirstOrderOptimizer)'s
//! state and [`HostAdam`]'s, so a state saved by either one restores into the other.

use rl_kernels::{HostAdam, RecordedParameter};

use crate::Result;
use crate::resume::{ensure, from_base64, to_base64};

/// [`HostAdam`]'s state in checkpoints: the [`Resumable`](crate::resume::Resumable) form of
/// [`FirstOrderOptimizer`](crate::FirstOrderOptimizer)'s Adam, given the parameters the record
/// names (a host-trained network's [`Mlp::recorded_parameters`](crate::policy::Mlp::recorded_parameters)).
///
/// ```
/// use rl_core::optimizer::{HostAdam, HostAdamExt, RecordedParameter};
/// use rl_core::resume::Resumable;
/// let x = RecordedParameter { id: 7, path: "x".into(), shape: vec![1] };
/// let mut adam = HostAdam::new(0.1, 1);
/// adam.step(0, &mut [3.0], &[6.0]);
/// // Into burn's Adam and back.
/// let mut burns = rl_core::FirstOrderOptimizer::adam(0.1);
/// burns.restore(&adam.state(&[x.clone()]).unwrap()).unwrap();
/// let mut back = HostAdam::new(0.1, 1);
/// back.restore(&burns.state().unwrap(), &[x]).unwrap();
/// assert_eq!(back, adam);
/// ```
pub trait HostAdamExt {
    /// The state as JSON, `{"learning_rate", "record"}` with burn's optimizer record (burnpack,
    /// base64): the form [`FirstOrderOptimizer`](crate::FirstOrderOptimizer)'s state takes, for
    /// `parameters` (in index order).
    ///
    /// # Errors
    /// [`RlError::State`](crate::RlError::State) if `parameters` does not name each parameter,
    /// or burnpack fails to write.
    fn state(&self, parameters: &[RecordedParameter]) -> Result<serde_json::Value>;

    /// Restores a state saved by [`HostAdamExt::state`] or by
    /// [`FirstOrderOptimizer`](crate::FirstOrderOptimizer) on a module with these
    /// `parameters`; parameters the record has no state for start fresh.
    ///
    /// # Errors
    /// [`RlError::State`](crate::RlError::State) if the learning rate differs, the record is not
    /// burn's optimizer record, holds state for a parameter not among `parameters`, or a
    /// moment's shape differs from its parameter's. Nothing changes then.
    fn restore(
        &mut self,
        state: &serde_json::Value,
        parameters: &[RecordedParameter],
    ) -> Result<()>;
}

impl HostAdamExt for HostAdam {
    fn state(&self, parameters: &[RecordedParameter]) -> Result<serde_json::Value> {
        let record = self.to_record(parameters)?;
        Ok(saved_state(self.learning_rate(), &record))
    }

    fn restore(
        &mut self,
        state: &serde_json::Value,
        parameters: &[RecordedParameter],
    ) -> Result<()> {
        let record = saved_record(state, self.learning_rate())?;
        Ok(self.load_record(record, parameters)?)
    }
}

/// `{"learning_rate", "record"}`, burn's optimizer record as base64: how both [`HostAdam`]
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
    fn host_steps(mut mlp: Mlp, adam: &mut HostAdam, gradients: &[Vec<Vec<f32>>]) -> Mlp {
        let mut host = HostMlp::of(&mlp.layers);
        for step in gradients {
            for (index, (values, gradient)) in host.parameters_mut().zip(step).enumerate() {
                adam.step(index, values, gradient);
            }
        }
        host.write_into(&mut mlp.layers);
        mlp
    }

    fn bits(mlp: &Mlp) -> Vec<u64> {
        flat_params(mlp).iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn steps_equal_first_order_adams_bit_for_bit() {
        let (mlp, gradients) = network_and_gradients(40);
        let by_burn = burn_steps(
            mlp.clone(),
            &mut FirstOrderOptimizer::adam(1e-3),
            &gradients,
        );
        let mut adam = HostAdam::new(1e-3, 6);
        let by_host = host_steps(mlp, &mut adam, &gradients);
        assert_eq!(bits(&by_host), bits(&by_burn));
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
        HostAdamExt::restore(&mut from_burn, &burn_adam.state().unwrap(), &parameters).unwrap();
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
            error.starts_with("training state: Adam's record: layers.0.weight")
                && error.contains("shape"),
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
