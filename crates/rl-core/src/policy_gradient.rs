//! The settings every policy-gradient algorithm shares: how a batch is collected, how its
//! advantages are estimated, the policy network and the seed. An env's preset is one of these
//! (e.g. `rl_envs::Pendulum::preset()`), next to the env; an algorithm's config adds its own
//! optimiser settings to it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::require_sampling;
use crate::{AdvantageConfig, GaussianMlpConfig, Result};

/// Batch collection, advantage estimation and the policy: the part of `TrpoConfig` and
/// `ReinforceConfig` that does not depend on the algorithm. [`Default`] is the Cassie study's
/// (batches of 15000 steps, paths of at most 1000, discount 0.99, initial std 2.0).
///
/// In a config file its fields sit directly in the algorithm's section
/// (`"trpo": {"batch_size": 1000, "step_size": 0.01}`).
///
/// ```
/// let pendulum = rl_core::PolicyGradientConfig {
///     batch_size: 1000,
///     max_path_length: 200,
///     ..Default::default()
/// };
/// assert!(pendulum.validate().is_ok());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyGradientConfig {
    /// Minimum env steps per iteration.
    pub batch_size: usize,
    /// Longest path.
    pub max_path_length: usize,
    /// Discount, GAE lambda, advantage normalisation.
    pub advantage: AdvantageConfig,
    /// The policy network.
    pub policy: GaussianMlpConfig,
    /// Seed of the policy's initial weights, the sampler and any subsampling.
    pub seed: u64,
}

impl Default for PolicyGradientConfig {
    fn default() -> Self {
        Self {
            batch_size: 15_000,
            max_path_length: 1000,
            advantage: AdvantageConfig {
                discount: 0.99,
                gae_lambda: 1.0,
                normalize: true,
            },
            policy: GaussianMlpConfig {
                init_std: 2.0,
                ..GaussianMlpConfig::default()
            },
            seed: 0,
        }
    }
}

impl PolicyGradientConfig {
    /// The field names, as they appear in a config file.
    pub const FIELDS: [&'static str; 5] = [
        "batch_size",
        "max_path_length",
        "advantage",
        "policy",
        "seed",
    ];

    /// Checks the values.
    ///
    /// # Errors
    /// [`crate::RlError::InvalidConfig`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        require_sampling(self.batch_size, self.max_path_length)?;
        self.advantage.validate()?;
        self.policy.validate()
    }
}

/// Reads the flattened [`PolicyGradientConfig`] of an algorithm's section
/// (`#[serde(flatten, deserialize_with = "...")]`), naming the field of an error
/// ("policy.init_std: invalid type ..."), which serde's flattening would otherwise lose.
///
/// # Errors
/// The deserializer's error, prefixed with the path of the bad field.
pub fn deserialize_flattened<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> std::result::Result<PolicyGradientConfig, D::Error> {
    serde_path_to_error::deserialize(deserializer)
        .map_err(|e| serde::de::Error::custom(format!("{}: {}", e.path(), e.inner())))
}

/// Rejects the keys of an algorithm's section that no field took. An algorithm's config
/// flattens [`PolicyGradientConfig`] into its own fields, and serde cannot deny unknown fields
/// through a flattened struct, so the algorithm reads its section with a catch-all map and
/// calls this on what is left.
///
/// ```
/// use std::collections::BTreeMap;
/// let left = BTreeMap::from([("stepsize".to_string(), serde_json::json!(1))]);
/// let err = rl_core::policy_gradient::reject_unknown_fields(&left, &["step_size"]).unwrap_err();
/// assert!(err.contains("unknown field `stepsize`"));
/// ```
///
/// # Errors
/// A message naming the first unknown key and the fields expected.
pub fn reject_unknown_fields(
    left_over: &BTreeMap<String, serde_json::Value>,
    own_fields: &[&str],
) -> std::result::Result<(), String> {
    match left_over.keys().next() {
        None => Ok(()),
        Some(key) => {
            let expected: Vec<String> = PolicyGradientConfig::FIELDS
                .iter()
                .chain(own_fields)
                .map(|f| format!("`{f}`"))
                .collect();
            Err(format!(
                "unknown field `{key}`, expected one of {}",
                expected.join(", ")
            ))
        }
    }
}
