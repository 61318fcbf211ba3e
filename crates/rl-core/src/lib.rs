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
pub mod normalizer;
pub mod optimizer;
pub mod policy;
pub mod policy_gradient;
pub mod resume;
pub mod sampler;
mod space;
pub mod step_ramp;
pub mod tensor;

/// The fast paths that compute burn's values to the bit (the `rl-kernels` crate, under the
/// name it had when it was this crate's module): [`policy::Mlp`] runs on its tensor
/// operations; the MLP baseline, TRPO's Fisher products and PPO's epochs on its host passes.
pub use rl_kernels as kernels;

pub use advantages::{AdvantageConfig, ProcessedSamples, process_samples};
pub use baseline::{Baseline, LinearFeatureBaseline, MlpBaseline, MlpBaselineConfig, ZeroBaseline};
pub use env::{Env, EnvFactory, Step};
pub use error::{Result, RlError};
pub use optimizer::{
    ConjugateGradientConfig, ConjugateGradientOptimizer, ConstrainedProblem, FirstOrderOptimizer,
    GradientOptimizer, LearningRateSchedule, LineSearchReport, TrustRegionOptimizer,
};
pub use policy::{
    Actor, DiagGaussian, FisherVectorProduct, GaussianMlpActor, GaussianMlpConfig,
    GaussianMlpPolicy, MlpActor, Policy,
};
pub use policy_gradient::PolicyGradientConfig;
pub use sampler::{Batch, ParallelSampler, Path, Sampler, SerialSampler};
pub use space::BoxSpace;
