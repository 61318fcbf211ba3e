//! [`EnvEntry`]: a [`CatalogEnv`] behind a trait object, its options as JSON, so that one
//! catalog holds envs of different types and the runner picks one by name at run time.

use std::sync::Arc;

use rl_core::{Env, Result, RlError};
use serde_json::{Map, Value};

use super::env::{CatalogEnv, EnvDefaults};
use crate::agent::DynAgent;
use crate::evaluation::{Evaluator, Metric, Perturbation, Success};
use crate::render::{Driver, Film};
use crate::spec::RunSpec;

/// A registered env as the runner uses it: the [`CatalogEnv`] methods with the options as
/// JSON (the config's `env` section without `name`).
pub trait EnvEntry: Send + Sync {
    /// Its name ([`CatalogEnv::name`]).
    fn name(&self) -> &'static str;

    /// One line on what it is.
    fn about(&self) -> &'static str;

    /// The options of `section` checked against the env's options type, missing fields
    /// filled with their defaults and files made absolute (against the working directory):
    /// what a run records.
    ///
    /// # Errors
    /// An unknown or mistyped option, named; a file that does not exist.
    fn resolve_options(&self, section: &Map<String, Value>) -> Result<Map<String, Value>>;

    /// Its defaults for `options` (resolved).
    ///
    /// # Errors
    /// If `options` do not fit the env.
    fn defaults(&self, options: &Map<String, Value>) -> Result<EnvDefaults>;

    /// The agent of `spec` (whose env is this one).
    ///
    /// # Errors
    /// If the env cannot be built or the configuration is invalid.
    fn agent(&self, spec: &RunSpec) -> Result<DynAgent>;

    /// The observation and action lengths of its envs with `options`.
    ///
    /// # Errors
    /// If the env cannot be built.
    fn dims(&self, options: &Map<String, Value>) -> Result<(usize, usize)>;

    /// An evaluator on an env with `options`, perturbed by `perturbation`.
    ///
    /// # Errors
    /// If the env cannot be built or has no such perturbation.
    fn evaluator(
        &self,
        options: &Map<String, Value>,
        perturbation: &Perturbation,
    ) -> Result<Evaluator>;

    /// What evaluations measure ([`CatalogEnv::metrics`]).
    fn metrics(&self) -> &'static [Metric];

    /// Its success criterion ([`CatalogEnv::success`]).
    fn success(&self) -> Option<Success>;

    /// FNV-1a of the bytes of the files `options` name (none: `None`).
    ///
    /// # Errors
    /// If a file cannot be read.
    fn fingerprint(&self, options: &Map<String, Value>) -> Result<Option<String>>;

    /// Whether it can be drawn ([`CatalogEnv::renderer`]).
    fn can_render(&self) -> bool;

    /// One episode from a reset seeded `seed`, drawn every `every` steps (and the last).
    ///
    /// # Errors
    /// If it cannot be drawn, the policy does not fit, or `every` is zero.
    fn film(
        &self,
        options: &Map<String, Value>,
        driver: Driver<'_>,
        perturbation: &Perturbation,
        seed: u64,
        every: usize,
    ) -> Result<Film>;

    /// Joins an MPI job on envs with `options` ([`crate::mpi_run::join`]).
    ///
    /// # Errors
    /// As [`crate::mpi_run::join`].
    #[cfg(feature = "mpi")]
    fn join_mpi(
        &self,
        joining: crate::mpi_run::Joining,
        options: &Map<String, Value>,
    ) -> Result<bool>;
}

/// A [`CatalogEnv`] as an [`EnvEntry`].
pub(super) struct Registered<T>(pub(super) Arc<T>);

impl<T: CatalogEnv> Registered<T> {
    fn options(&self, options: &Map<String, Value>) -> Result<T::Options> {
        serde_path_to_error::deserialize(Value::Object(options.clone())).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." {
                String::new()
            } else {
                format!(".{path}")
            };
            RlError::InvalidConfig(format!(
                "env {}: options{field}: {}",
                self.0.name(),
                e.inner()
            ))
        })
    }
}

impl<T: CatalogEnv> EnvEntry for Registered<T> {
    fn name(&self) -> &'static str {
        self.0.name()
    }

    fn about(&self) -> &'static str {
        self.0.about()
    }

    fn resolve_options(&self, section: &Map<String, Value>) -> Result<Map<String, Value>> {
        let mut options = self.options(section)?;
        for file in self.0.files(&mut options) {
            *file = std::fs::canonicalize(&*file)
                .ok()
                .filter(|p| p.is_file())
                .ok_or_else(|| RlError::Io {
                    path: file.display().to_string(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        "no such file (the env option names it)",
                    ),
                })?;
        }
        match serde_json::to_value(options).expect("options serialise") {
            Value::Object(map) => Ok(map),
            Value::Null => Ok(Map::new()),
            other => Err(RlError::InvalidConfig(format!(
                "env {}: its options must serialise as an object, not {other}",
                self.0.name()
            ))),
        }
    }

    fn defaults(&self, options: &Map<String, Value>) -> Result<EnvDefaults> {
        Ok(self.0.defaults(&self.options(options)?))
    }

    fn agent(&self, spec: &RunSpec) -> Result<DynAgent> {
        let factory = self.0.factory(&self.options(&spec.settings.env.options)?)?;
        crate::agent::build(move || factory.make(), spec)
    }

    fn dims(&self, options: &Map<String, Value>) -> Result<(usize, usize)> {
        let env = self.0.factory(&self.options(options)?)?.make();
        Ok((env.observation_space().dim(), env.action_space().dim()))
    }

    fn evaluator(
        &self,
        options: &Map<String, Value>,
        perturbation: &Perturbation,
    ) -> Result<Evaluator> {
        let (options, perturbation) = (self.options(options)?, *perturbation);
        // One env now (so that a bad option fails here); more when an evaluation runs on more
        // threads, kept for the next ones (work done when an env is made, such as Cassie's
        // stance search, is done once per env).
        let mut envs = vec![self.0.perturbed(&options, &perturbation)?];
        let catalog_env = Arc::clone(&self.0);
        Ok(Evaluator::new(
            self.0.metrics(),
            self.0.success(),
            Box::new(move |policy, episodes, seed, actions, threads| {
                let wanted = threads.min(episodes).max(1);
                while envs.len() < wanted {
                    envs.push(catalog_env.perturbed(&options, &perturbation)?);
                }
                crate::evaluation::run_episodes(
                    &mut envs[..wanted],
                    &|env: &T::Env, values: &mut [f64]| catalog_env.measure(env, values),
                    catalog_env.metrics(),
                    catalog_env.success(),
                    policy,
                    episodes,
                    seed,
                    actions,
                )
            }),
        ))
    }

    fn metrics(&self) -> &'static [Metric] {
        self.0.metrics()
    }

    fn success(&self) -> Option<Success> {
        self.0.success()
    }

    fn fingerprint(&self, options: &Map<String, Value>) -> Result<Option<String>> {
        let mut options = self.options(options)?;
        let files = self.0.files(&mut options);
        if files.is_empty() {
            return Ok(None);
        }
        let mut bytes = Vec::new();
        for file in files {
            bytes.extend(std::fs::read(&*file).map_err(|source| RlError::Io {
                path: file.display().to_string(),
                source,
            })?);
        }
        Ok(Some(crate::fingerprint::fnv1a(&bytes)))
    }

    fn can_render(&self) -> bool {
        self.0.renderer().is_some()
    }

    fn film(
        &self,
        options: &Map<String, Value>,
        driver: Driver<'_>,
        perturbation: &Perturbation,
        seed: u64,
        every: usize,
    ) -> Result<Film> {
        let renderer = self
            .0
            .renderer()
            .ok_or_else(|| RlError::InvalidConfig(format!("{} has no renderer", self.0.name())))?;
        let mut env = self.0.perturbed(&self.options(options)?, perturbation)?;
        crate::render::record(&mut env, renderer, driver, seed, every)
    }

    #[cfg(feature = "mpi")]
    fn join_mpi(
        &self,
        joining: crate::mpi_run::Joining,
        options: &Map<String, Value>,
    ) -> Result<bool> {
        let factory = self.0.factory(&self.options(options)?)?;
        joining.with_factory(move || factory.make())
    }
}
