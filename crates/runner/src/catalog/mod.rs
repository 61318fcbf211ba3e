//! The envs the runner knows: each one implements [`CatalogEnv`] in its own file (its name,
//! options, presets, factory, evaluation metrics and, optionally, a renderer) and is
//! registered once in an [`EnvCatalog`]. The runner, progress.csv and the CLI know no env by
//! name: they ask the catalog.
//!
//! Adding an env is its file and one [`EnvCatalog::register`] call:
//!
//! ```
//! use rl_runner::catalog::{CatalogEnv, EnvCatalog, EnvDefaults, Factory};
//! use rl_runner::NoOptions;
//!
//! /// Pendulum-v1 again, under another name.
//! struct MyPendulum;
//!
//! impl CatalogEnv for MyPendulum {
//!     type Options = NoOptions;
//!     type Env = rl_envs::Pendulum;
//!     fn name(&self) -> &'static str { "my-pendulum" }
//!     fn about(&self) -> &'static str { "Pendulum-v1 registered by a user" }
//!     fn defaults(&self, _: &NoOptions) -> EnvDefaults {
//!         EnvDefaults::for_env(rl_envs::Pendulum::preset())
//!     }
//!     fn factory(&self, _: &NoOptions) -> rl_core::Result<Factory<rl_envs::Pendulum>> {
//!         Ok(Factory::new(rl_envs::Pendulum::new))
//!     }
//! }
//!
//! let mut catalog = EnvCatalog::builtin();
//! catalog.register(MyPendulum).unwrap();
//! assert!(catalog.get("my-pendulum").is_ok());
//! let unknown = catalog.get("ant").err().unwrap().to_string();
//! assert!(unknown.contains("my-pendulum"), "{unknown}");
//! ```

mod cassie;
mod cassie_walk;
mod entry;
mod env;
mod inverted_double_pendulum;
mod inverted_pendulum;
mod locomotion;
mod pendulum;
mod point_mass;

use std::sync::Arc;

use rl_core::{Result, RlError};

pub use crate::evaluation::{Aggregate, Metric, Success};
pub use cassie::{ActionSpace, CassieStandEnv, CassieStandOptions, PushOptions};
pub use cassie_walk::{CassieWalkEnv, CassieWalkOptions};
pub use entry::EnvEntry;
pub use env::{CatalogEnv, EnvDefaults, EnvOptions, Factory, NoOptions};
pub use inverted_double_pendulum::InvertedDoublePendulumEnv;
pub use inverted_pendulum::InvertedPendulumEnv;
pub use locomotion::{LocomotionEnv, LocomotionOptions};
pub use pendulum::PendulumEnv;
pub use point_mass::PointMassEnv;

/// The envs a runner can use, by name.
#[derive(Clone, Default)]
pub struct EnvCatalog {
    entries: Vec<Arc<dyn EnvEntry>>,
}

impl EnvCatalog {
    /// An empty catalog.
    pub fn new() -> Self {
        Self::default()
    }

    /// The envs this workspace ships: `pendulum`, `point-mass`, and with the `mujoco` feature
    /// `cassie-stand`, `cassie-walk` and Gymnasium's `inverted-pendulum`, `inverted-double-pendulum`,
    /// `hopper`, `walker2d`, `half-cheetah` and `swimmer`.
    pub fn builtin() -> Self {
        let mut catalog = Self::new();
        catalog.register(PendulumEnv).expect("a fresh name");
        catalog.register(PointMassEnv).expect("a fresh name");
        catalog.register(CassieStandEnv).expect("a fresh name");
        catalog.register(CassieWalkEnv).expect("a fresh name");
        catalog.register(InvertedPendulumEnv).expect("a fresh name");
        catalog
            .register(InvertedDoublePendulumEnv)
            .expect("a fresh name");
        for task in LocomotionEnv::all() {
            catalog.register(task).expect("a fresh name");
        }
        catalog
    }

    /// Adds `env`.
    ///
    /// # Errors
    /// If the catalog already has an env of that name.
    pub fn register<T: CatalogEnv>(&mut self, env: T) -> Result<()> {
        if self.entries.iter().any(|e| e.name() == env.name()) {
            return Err(RlError::InvalidConfig(format!(
                "the catalog already has an env named {}",
                env.name()
            )));
        }
        self.entries
            .push(Arc::new(entry::Registered(Arc::new(env))));
        Ok(())
    }

    /// The env named `name`.
    ///
    /// # Errors
    /// An unknown name, with the names it knows.
    pub fn get(&self, name: &str) -> Result<&dyn EnvEntry> {
        self.entries
            .iter()
            .find(|e| e.name() == name)
            .map(|e| e.as_ref())
            .ok_or_else(|| {
                RlError::InvalidConfig(format!(
                    "unknown env \"{name}\" (expected one of {})",
                    self.names().join(", ")
                ))
            })
    }

    /// Every name, in registration order.
    pub fn names(&self) -> Vec<&'static str> {
        self.entries.iter().map(|e| e.name()).collect()
    }

    /// Every env, in registration order.
    pub fn entries(&self) -> impl Iterator<Item = &dyn EnvEntry> {
        self.entries.iter().map(|e| e.as_ref())
    }
}

impl std::fmt::Debug for EnvCatalog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.names()).finish()
    }
}
