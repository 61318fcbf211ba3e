//! The algorithms the runner trains with, by the one name configs, progress.csv, checkpoints
//! and the console use.

use serde::{Deserialize, Serialize};

/// An algorithm the runner knows: its serde name (`trpo`) is its config section and how every
/// file and line spells it.
///
/// ```
/// use rl_runner::Algorithm;
/// assert_eq!(Algorithm::Ppo.name(), "ppo");
/// assert_eq!("reinforce".parse::<Algorithm>().unwrap(), Algorithm::Reinforce);
/// assert!("sac".parse::<Algorithm>().unwrap_err().contains("trpo, reinforce, ppo"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    /// Trust Region Policy Optimization.
    Trpo,
    /// Vanilla policy gradient.
    Reinforce,
    /// Proximal Policy Optimization (clipped surrogate).
    Ppo,
}

impl Algorithm {
    /// Every algorithm, in the order `compare` runs them.
    pub const ALL: [Algorithm; 3] = [Algorithm::Trpo, Algorithm::Reinforce, Algorithm::Ppo];

    /// The name configs, checkpoints, progress.csv and the command line use: its config
    /// section.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Trpo => "trpo",
            Algorithm::Reinforce => "reinforce",
            Algorithm::Ppo => "ppo",
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algorithm {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|a| a.name()).collect();
                format!(
                    "unknown algorithm \"{s}\" (expected one of {})",
                    names.join(", ")
                )
            })
    }
}
