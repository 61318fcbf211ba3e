//! `keep_actions_on_filter_update`: a filter update rescales the first layer so that every
//! action stays what it was; without it the same update moves the actions.

use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, Policy};

/// Observations `dim` wide of the given offset and spread, deterministic.
fn observations(n: usize, dim: usize, offset: f32, spread: f32) -> Vec<f32> {
    (0..n * dim)
        .map(|i| {
            offset + spread * ((((i * 37) % 101) as f32) / 50.0 - 1.0) + 0.01 * (i % dim) as f32
        })
        .collect()
}

fn policy(keep: bool) -> GaussianMlpPolicy {
    let config = GaussianMlpConfig {
        hidden_sizes: vec![16, 16],
        normalize_observations: true,
        keep_actions_on_filter_update: keep,
        output_scale: 1.0,
        ..GaussianMlpConfig::default()
    };
    GaussianMlpPolicy::new(5, 3, &config, 7, &rl_core::tensor::cpu_device()).unwrap()
}

fn largest_change(before: &GaussianMlpPolicy, after: &GaussianMlpPolicy, probes: &[f32]) -> f32 {
    probes
        .chunks(5)
        .flat_map(|o| {
            let (a, b) = (
                before.deterministic_action(o),
                after.deterministic_action(o),
            );
            a.into_iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f32::max)
}

#[test]
fn a_filter_update_keeps_the_actions_when_asked_and_moves_them_otherwise() {
    // Probes inside the range both filters have seen (away from the clip at 10 std).
    let probes = observations(50, 5, 1.0, 2.0);
    for keep in [true, false] {
        let mut policy = policy(keep);
        // The first batch sets the filter up from the identity: never undone.
        policy.update_normalizer(&observations(200, 5, 1.0, 3.0));
        let before = policy.clone();
        // A batch of another offset and a narrower spread: a large shift of mean and std.
        policy.update_normalizer(&observations(400, 5, 2.0, 0.5));
        assert_ne!(before.normalizer(), policy.normalizer());
        let change = largest_change(&before, &policy, &probes);
        eprintln!("keep {keep}: largest action change {change:e}");
        if keep {
            assert!(change < 1e-5, "the actions moved by {change}");
        } else {
            assert!(
                change > 1e-2,
                "the plain update should move the actions, moved {change}"
            );
        }
    }
}

#[test]
fn the_first_filter_update_is_not_undone() {
    let probes = observations(50, 5, 1.0, 2.0);
    let mut kept = policy(true);
    let mut plain = policy(false);
    let batch = observations(200, 5, 1.0, 3.0);
    kept.update_normalizer(&batch);
    plain.update_normalizer(&batch);
    assert_eq!(largest_change(&kept, &plain, &probes), 0.0);
}

#[test]
fn keeping_actions_without_a_filter_is_refused() {
    let config = GaussianMlpConfig {
        keep_actions_on_filter_update: true,
        ..GaussianMlpConfig::default()
    };
    let err = config.validate().unwrap_err().to_string();
    assert!(
        err.contains("keep_actions_on_filter_update") && err.contains("normalize_observations"),
        "{err}"
    );
}
