//! `rl-runner`: the experiment layer. An env catalog where each env registers its name,
//! options, presets, factory, evaluation metrics and renderer ([`catalog`]); run settings
//! resolved once from a config file against an env's defaults ([`RunSettings`]); one training
//! run with evaluation and checkpoints ([`run`], and [`training::DirectoryRun`] into a run
//! directory with progress.csv, checkpoint.json and policy.json); resume ([`run_dir`]);
//! comparisons of algorithms over seeds with their summary ([`compare::compare`]); robustness
//! sweeps ([`robustness`]).
//!
//! It knows no env by name: the `cassie-rl` CLI, a benchmark and a library user drive the same
//! code through an [`EnvCatalog`].
//!
//! ```
//! use rl_runner::{Algorithm, EnvCatalog, Overrides, RunSettings, RunSpec, config::RunConfig};
//! let catalog = EnvCatalog::builtin();
//! let config = RunConfig::from_json_str(r#"{"trpo": {"batch_size": 200}}"#, "inline").unwrap();
//! let overrides = Overrides { steps: Some(200), threads: Some(1), ..Overrides::default() };
//! let spec = RunSpec {
//!     algorithm: Algorithm::Trpo,
//!     seed: 0,
//!     settings: RunSettings::resolve(&catalog, &config, &overrides).unwrap(),
//!     checkpoint_every: 0,
//! };
//! let outcome = rl_runner::run(&catalog, &spec, None, &mut |p: &rl_runner::CurvePoint| {
//!     println!("{}", p.stats);
//! }).unwrap();
//! assert!(outcome.curve[0].eval.is_some());
//! ```

pub mod agent;
mod algorithm;
pub mod bands;
pub mod catalog;
pub mod checkpoint;
pub mod compare;
pub mod config;
pub mod curve;
pub mod evaluation;
pub mod experiment;
pub mod fingerprint;
#[cfg(feature = "mpi")]
pub mod mpi_launch;
#[cfg(feature = "mpi")]
pub mod mpi_run;
pub mod option_sweep;
pub mod progress;
pub mod render;
mod resolve;
pub mod robustness;
pub mod run_dir;
pub mod sampling;
pub mod seed_tables;
pub mod spec;
pub mod suite;
pub mod summary;
pub mod training;

pub use agent::DynAgent;
pub use algorithm::Algorithm;
pub use catalog::{CatalogEnv, EnvCatalog, NoOptions};
pub use curve::{CurvePoint, Evaluation};
pub use experiment::{RunObserver, RunOutcome, run};
pub use spec::{Overrides, RunSettings, RunSpec};
