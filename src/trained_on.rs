//! Which env a policy or a run was trained on, as the CLI records it in checkpoints: enough
//! to evaluate a policy or resume a run without naming the env again, and to notice a model
//! file that changed since.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::experiment::{ActionSpace, CassieOptions, EnvName};
use rl_core::{Result, RlError};

/// The env's name and, for `cassie-stand`, its action space and model file (with a
/// fingerprint of the file's bytes).
///
/// ```
/// use cassie_rl::experiment::{CassieOptions, EnvName};
/// use cassie_rl::trained_on::TrainedOn;
/// let t = TrainedOn::of(EnvName::Pendulum, &CassieOptions::default()).unwrap();
/// assert_eq!(t.name, EnvName::Pendulum);
/// assert!(t.action_space.is_none() && !t.model_changed());
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrainedOn {
    /// The env.
    pub name: EnvName,
    /// `cassie-stand`'s action space.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action_space: Option<ActionSpace>,
    /// `cassie-stand`'s model file (none: the built-in model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<PathBuf>,
    /// FNV-1a (64 bit) of the model file's bytes, to notice a file changed since.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_fnv1a: Option<String>,
}

impl TrainedOn {
    /// The identity of `env` with `cassie`'s options (read for `cassie-stand` only).
    ///
    /// # Errors
    /// [`RlError::Io`] if the model file cannot be read.
    pub fn of(env: EnvName, cassie: &CassieOptions) -> Result<Self> {
        let is_cassie = env == EnvName::CassieStand;
        let model = cassie.model.clone().filter(|_| is_cassie);
        let model_fnv1a = match &model {
            Some(path) => Some(fnv1a(&std::fs::read(path).map_err(|source| {
                RlError::Io {
                    path: path.display().to_string(),
                    source,
                }
            })?)),
            None => None,
        };
        Ok(Self {
            name: env,
            action_space: is_cassie.then_some(cassie.action_space),
            model,
            model_fnv1a,
        })
    }

    /// The env options this identity names.
    pub fn cassie_options(&self) -> CassieOptions {
        CassieOptions {
            action_space: self.action_space.unwrap_or_default(),
            model: self.model.clone(),
        }
    }

    /// Whether the model file now holds other bytes than when this was recorded (a file
    /// that cannot be read counts as unchanged: opening it will say what is wrong).
    pub fn model_changed(&self) -> bool {
        match (&self.model, &self.model_fnv1a) {
            (Some(model), Some(expected)) => {
                std::fs::read(model).is_ok_and(|bytes| fnv1a(&bytes) != *expected)
            }
            _ => false,
        }
    }
}

/// FNV-1a, 64 bit, as 16 hex digits: a stable fingerprint of a model file (not a security
/// hash).
///
/// ```
/// assert_eq!(cassie_rl::trained_on::fnv1a(b""), "cbf29ce484222325");
/// ```
pub fn fnv1a(bytes: &[u8]) -> String {
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}
