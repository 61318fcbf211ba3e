//! Core abstractions of `cassie-rl`: environments, policies, samplers, baselines, advantage
//! estimation and optimizers. Algorithms (`rl-algos`) compose these pieces.
//!
//! | concept | trait | implementations |
//! |---|---|---|
//! | environment | [`Env`] | `rl-envs` |
//! | policy | [`Policy`] | [`GaussianMlpPolicy`] |
//! | saving a policy | [`checkpoint::SavePolicy`] | [`GaussianMlpPolicy`] |
//! | sampler | [`Sampler`] | [`SerialSampler`], [`ParallelSampler`] (threads) |
//! | rollout copy of a policy | [`Actor`] | [`GaussianMlpActor`] |
//! | baseline | [`Baseline`] | [`LinearFeatureBaseline`], [`MlpBaseline`], [`ZeroBaseline`] |
//! | observation filter | — | [`normalizer::ObservationNormalizer`] (inside [`GaussianMlpPolicy`]) |
//! | optimizer | [`GradientOptimizer`], [`TrustRegionOptimizer`] | [`FirstOrderOptimizer`] (Adam), [`ConjugateGradientOptimizer`] |
//! | settings both algorithms share (an env's preset) | — | [`PolicyGradientConfig`] |
//! | Fisher-vector product (what a trust region needs of a policy) | [`FisherVectorProduct`] | [`GaussianMlpPolicy`] |

pub mod advantages;
pub mod baseline;
pub mod checkpoint;
pub mod env;
pub mod error;
pub mod flat;
pub mod kernels;
pub mod normalizer;
pub mod optimizer;
pub mod policy;
pub mod policy_gradient;
pub mod resume;
pub mod sampler;
mod space;
pub mod tensor;

pub use advantages::{AdvantageConfig, ProcessedSamples, process_samples};
pub use baseline::{Baseline, LinearFeatureBaseline, MlpBaseline, MlpBaselineConfig, ZeroBaseline};
pub use env::{Env, EnvFactory, Step};
pub use error::{Result, RlError};
pub use optimizer::{
    ConjugateGradientConfig, ConjugateGradientOptimizer, ConstrainedProblem, FirstOrderOptimizer,
    GradientOptimizer, LineSearchReport, TrustRegionOptimizer,
};
pub use policy::{
    Actor, DiagGaussian, FisherVectorProduct, GaussianMlpActor, GaussianMlpConfig,
    GaussianMlpPolicy, MlpActor, Policy,
};
pub use policy_gradient::PolicyGradientConfig;
pub use sampler::{Batch, ParallelSampler, Path, Sampler, SerialSampler};
pub use space::BoxSpace;
