//! `point-mass`: the LQR-solvable point mass, a sanity check with a known optimum.

use rl_algos::TrpoConfig;
use rl_core::Result;
use rl_envs::PointMass;

use super::env::{CatalogEnv, EnvDefaults, Factory, NoOptions};

/// The point mass ([`PointMass`]).
pub struct PointMassEnv;

impl CatalogEnv for PointMassEnv {
    type Options = NoOptions;
    type Env = PointMass;

    fn name(&self) -> &'static str {
        "point-mass"
    }

    fn about(&self) -> &'static str {
        "a point mass driven to the origin (LQR-solvable)"
    }

    /// Its preset ([`PointMass::preset`]: 50-step episodes), a larger KL radius (0.05) for
    /// TRPO, an MLP value baseline.
    fn defaults(&self, _: &NoOptions) -> EnvDefaults {
        let defaults = EnvDefaults::for_env(PointMass::preset());
        EnvDefaults {
            trpo: TrpoConfig {
                step_size: 0.05,
                ..defaults.trpo.clone()
            },
            ..defaults
        }
    }

    fn factory(&self, _: &NoOptions) -> Result<Factory<PointMass>> {
        Ok(Factory::new(PointMass::new))
    }
}
