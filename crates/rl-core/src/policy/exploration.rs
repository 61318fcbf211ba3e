//! How a [`GaussianMlpPolicy`](super::GaussianMlpPolicy) explores: independent noise per step
//! (rllab's policy), or generalized state-dependent exploration (gSDE).
//!
//! gSDE (Raffin, Kober and Stulp 2022, "Smooth exploration for robotic reinforcement
//! learning"; Stable-Baselines3's `use_sde`) draws the noise as a linear function of the
//! policy's last hidden features `phi(s)`: `a = mu(s) + phi(s)^T E` with a matrix
//! `E[i][j] ~ N(0, sigma[i][j]^2)` that is held for `resample_every` steps of a path. Within
//! those steps the noise changes only as smoothly as the state, which is what lets a
//! pendulum be swung up with a small std (RL Zoo's Pendulum settings). Given `s`, the action
//! is Gaussian with variance `sum_i phi_i(s)^2 sigma[i][j]^2` per dimension: the policy's
//! log-std is state-dependent, its parameters the `[latent, action]` matrix `ln sigma`.
//!
//! As in Stable-Baselines3 (its default `learn_features = False`), the features enter the
//! std as constants: gradients and the Fisher-vector product do not flow from the std into
//! the mean network.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Added to every state-dependent variance so that a zero feature vector still gives a
/// positive std (Stable-Baselines3's `epsilon` of `StateDependentNoiseDistribution`).
pub const VARIANCE_EPSILON: f64 = 1e-6;

/// A policy's exploration noise.
///
/// ```
/// use rl_core::policy::Exploration;
/// let gsde: Exploration = serde_json::from_str(r#"{"kind": "state_dependent", "resample_every": 4}"#).unwrap();
/// assert_eq!(gsde, Exploration::StateDependent { resample_every: 4 });
/// assert!(Exploration::default().is_independent());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Exploration {
    /// Fresh noise `exp(log_std) * N(0, 1)` at every step, the std one learned value per
    /// action dimension (rllab's `GaussianMLPPolicy`, the default).
    #[default]
    Independent,
    /// gSDE: noise `phi(s)^T E`, `E` drawn at a path's first step and every
    /// `resample_every` steps after (Stable-Baselines3's `sde_sample_freq`).
    StateDependent {
        /// Steps a noise matrix is held (at least 1; RL Zoo's Pendulum settings use 4).
        resample_every: usize,
    },
}

impl Exploration {
    /// Whether this is [`Exploration::Independent`] (which a saved config leaves out, so that
    /// files of policies without gSDE are as they were before it existed).
    pub fn is_independent(&self) -> bool {
        matches!(self, Exploration::Independent)
    }
}

/// State-dependent variances, `[rows, action_dim]` row-major: `sigma_j(s)^2 = sum_i phi_i^2
/// exp(2 L[i][j]) + eps`, for `features` `[rows, latent]` and `log_std` `L` `[latent,
/// action_dim]`, both row-major. In `f64`, for the host paths (PPO's epochs, the Fisher
/// product's std block).
pub fn state_dependent_variances(
    features: &[f32],
    rows: usize,
    log_std: &[f32],
    action_dim: usize,
) -> Vec<f64> {
    let latent = log_std.len() / action_dim;
    debug_assert_eq!(
        features.len(),
        rows * latent,
        "features of the latent width"
    );
    let sigma_squared = sigma_squared(log_std);
    let mut variances = vec![VARIANCE_EPSILON; rows * action_dim];
    for (phi, out) in features
        .chunks_exact(latent)
        .zip(variances.chunks_exact_mut(action_dim))
    {
        for (&p, sigma_row) in phi.iter().zip(sigma_squared.chunks_exact(action_dim)) {
            let p2 = f64::from(p) * f64::from(p);
            for (v, &s) in out.iter_mut().zip(sigma_row) {
                *v += p2 * s;
            }
        }
    }
    variances
}

/// `sigma[i][j]^2 = exp(2 L[i][j])` for the log-std parameters `L`, in `f64`: what
/// [`state_dependent_variances`] and [`log_std_jacobian`] are made of, computed once per
/// parameter set rather than per row.
pub fn sigma_squared(log_std: &[f32]) -> Vec<f64> {
    log_std
        .iter()
        .map(|&l| (2.0 * f64::from(l)).exp())
        .collect()
}

/// `d ln sigma_j(s) / d L[i][j] = phi_i^2 sigma[i][j]^2 / sigma_j(s)^2` for one row: the
/// chain from a state-dependent log-std to its parameters, laid out as `L` (`[latent,
/// action_dim]`), given the row's `features`, `sigma_squared` (of [`sigma_squared`]) and the
/// row's `variances`.
pub fn log_std_jacobian(
    features: &[f32],
    sigma_squared: &[f64],
    variances: &[f64],
    into: &mut Vec<f64>,
) {
    let action_dim = variances.len();
    into.clear();
    for (&p, s_row) in features.iter().zip(sigma_squared.chunks_exact(action_dim)) {
        let p2 = f64::from(p) * f64::from(p);
        into.extend(s_row.iter().zip(variances).map(|(&s, &v)| p2 * s / v));
    }
}

/// A path's exploration state for gSDE: the noise matrix `E` (`[latent, action_dim]`),
/// drawn from `rng` when `step` is a multiple of `resample_every` (or nothing is held yet),
/// and the noise `phi^T E` it gives at `features`.
pub(crate) fn state_dependent_noise<R: Rng + ?Sized>(
    features: &[f32],
    log_std: &[f32],
    action_dim: usize,
    resample_every: usize,
    step: usize,
    held: &mut Vec<f32>,
    rng: &mut R,
) -> Vec<f32> {
    if held.len() != log_std.len() || step.is_multiple_of(resample_every.max(1)) {
        held.clear();
        held.extend(
            log_std
                .iter()
                .map(|l| l.exp() * rng.sample::<f32, _>(StandardNormal)),
        );
    }
    let mut noise = vec![0.0f32; action_dim];
    for (&p, e_row) in features.iter().zip(held.chunks_exact(action_dim)) {
        for (n, &e) in noise.iter_mut().zip(e_row) {
            *n += p * e;
        }
    }
    noise
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_noise_is_held_between_resamples_and_has_the_stated_variance() {
        let features = [0.5f32, -1.0, 0.25];
        let log_std = [-1.0f32, 0.0, -0.5, -2.0, 0.3, -0.7]; // [3, 2]
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut held = Vec::new();
        let first = state_dependent_noise(&features, &log_std, 2, 4, 0, &mut held, &mut rng);
        for step in 1..4 {
            let again = state_dependent_noise(&features, &log_std, 2, 4, step, &mut held, &mut rng);
            assert_eq!(again, first, "held at step {step}");
        }
        let fresh = state_dependent_noise(&features, &log_std, 2, 4, 4, &mut held, &mut rng);
        assert_ne!(fresh, first);

        // The empirical variance of many draws against the closed form.
        let variances = state_dependent_variances(&features, 1, &log_std, 2);
        let n = 40_000;
        let mut sums = [0.0f64; 2];
        for _ in 0..n {
            let e = state_dependent_noise(&features, &log_std, 2, 1, 0, &mut held, &mut rng);
            for j in 0..2 {
                sums[j] += f64::from(e[j]).powi(2);
            }
        }
        for j in 0..2 {
            let empirical = sums[j] / n as f64;
            assert!(
                (empirical / variances[j] - 1.0).abs() < 0.03,
                "dimension {j}: {empirical} against {}",
                variances[j]
            );
        }
    }

    #[test]
    fn the_log_std_jacobian_matches_finite_differences() {
        let features = [0.5f32, -1.0, 0.25];
        let log_std = [-1.0f32, 0.0, -0.5, -2.0, 0.3, -0.7];
        let log_sigma = |l: &[f32]| -> Vec<f64> {
            state_dependent_variances(&features, 1, l, 2)
                .iter()
                .map(|v| 0.5 * v.ln())
                .collect()
        };
        let variances = state_dependent_variances(&features, 1, &log_std, 2);
        let mut jacobian = Vec::new();
        log_std_jacobian(
            &features,
            &sigma_squared(&log_std),
            &variances,
            &mut jacobian,
        );
        for k in 0..log_std.len() {
            let h = 1e-3f32;
            let (mut up, mut down) = (log_std.to_vec(), log_std.to_vec());
            up[k] += h;
            down[k] -= h;
            let j = k % 2;
            let numeric = (log_sigma(&up)[j] - log_sigma(&down)[j]) / (2.0 * f64::from(h));
            assert!(
                (numeric - jacobian[k]).abs() < 1e-3,
                "parameter {k}: {numeric} against {}",
                jacobian[k]
            );
        }
    }
}
