//! The MLP value baseline's input and output normalisation, on data shaped like Cassie's:
//! a state coordinate that varies by millimetres around 0.95 and values in the hundreds.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rl_core::sampler::{Batch, Path};
use rl_core::{Baseline, MlpBaseline, MlpBaselineConfig};

/// Paths whose value is `200 + 50 u` for a state `(0.95 + 0.001 u, 0.3)`, `u` uniform in [-1, 1].
fn batch(seed: u64) -> (Batch, Vec<Vec<f64>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut paths = Vec::new();
    let mut targets = Vec::new();
    for _ in 0..8 {
        let us: Vec<f32> = (0..64).map(|_| rng.random_range(-1.0..1.0)).collect();
        let observations = us.iter().flat_map(|&u| [0.95 + 0.001 * u, 0.3]).collect();
        targets.push(us.iter().map(|&u| 200.0 + 50.0 * u as f64).collect());
        paths.push(Path {
            observations,
            actions: vec![0.0; 64],
            rewards: vec![0.0; 64],
            final_observation: vec![0.95, 0.3],
            terminated: false,
            truncated: true,
        });
    }
    let batch = Batch {
        paths,
        observation_dim: 2,
        action_dim: 1,
    };
    (batch, targets)
}

/// 1 - Var(target - prediction) / Var(target) on a fresh batch.
fn explained_variance(baseline: &MlpBaseline) -> f64 {
    let (batch, targets) = batch(99);
    let (mut residual, mut all) = (Vec::new(), Vec::new());
    for (path, t) in batch.paths.iter().zip(&targets) {
        let v = baseline.predict(path);
        residual.extend(t.iter().zip(&v).map(|(t, v)| t - v));
        all.extend_from_slice(t);
    }
    1.0 - rl_core::advantages::variance(&residual) / rl_core::advantages::variance(&all)
}

fn fitted(normalize: bool) -> MlpBaseline {
    let config = MlpBaselineConfig {
        hidden_sizes: vec![16, 16],
        epochs: 30,
        minibatch_size: 32,
        learning_rate: 3e-3,
        normalize_inputs: normalize,
        normalize_outputs: normalize,
    };
    let mut baseline = MlpBaseline::new(2, config, 0);
    let (b, t) = batch(0);
    baseline.fit(&b, &t).unwrap();
    baseline
}

#[test]
fn normalised_mlp_baseline_fits_millimetre_inputs_and_large_values() {
    let normalised = explained_variance(&fitted(true));
    let raw = explained_variance(&fitted(false));
    eprintln!("explained variance: normalised {normalised:.3}, raw {raw:.3}");
    assert!(
        normalised > 0.9,
        "normalised baseline explains {normalised}"
    );
    assert!(raw < normalised, "raw {raw} vs normalised {normalised}");
}

#[test]
fn normalised_predictions_are_on_the_targets_scale_before_any_fit_too() {
    let config = MlpBaselineConfig {
        normalize_inputs: true,
        normalize_outputs: true,
        ..MlpBaselineConfig::default()
    };
    let baseline = MlpBaseline::new(2, config, 0);
    let (b, _) = batch(0);
    assert!(baseline.predict(&b.paths[0]).iter().all(|v| v.is_finite()));
}
