//! The agent of a run spec: its algorithm on its env's factory, with its baseline, sampler
//! (threads or MPI ranks) and seed.

use rl_algos::{Ppo, Reinforce, ResumableAgent, Trpo};
use rl_core::{
    Baseline, Env, GaussianMlpPolicy, LinearFeatureBaseline, MlpBaseline, Result, ZeroBaseline,
    resume::Resumable,
};

use crate::Algorithm;
use crate::config::BaselineConfig;
use crate::spec::RunSpec;

/// An agent picked at run time: any algorithm training a [`GaussianMlpPolicy`], with a
/// training state to checkpoint and resume.
pub type DynAgent = Box<dyn ResumableAgent<Policy = GaussianMlpPolicy>>;

/// The agent of `spec` on envs made by `factory`.
///
/// # Errors
/// On an invalid configuration.
pub(crate) fn build<E: Env + Send + 'static>(
    factory: impl Fn() -> E + Send + Sync + 'static,
    spec: &RunSpec,
) -> Result<DynAgent> {
    let od = factory().observation_space().dim();
    match spec.settings.baseline_of(spec.algorithm) {
        BaselineConfig::Linear => with_baseline(factory, LinearFeatureBaseline::new(od), spec),
        BaselineConfig::Mlp(c) => {
            with_baseline(factory, MlpBaseline::new(od, c.clone(), spec.seed), spec)
        }
        BaselineConfig::Zero => with_baseline(factory, ZeroBaseline, spec),
    }
}

fn with_baseline<E: Env + Send + 'static, B: Baseline + Resumable + 'static>(
    factory: impl Fn() -> E + Send + Sync + 'static,
    baseline: B,
    spec: &RunSpec,
) -> Result<DynAgent> {
    let (seed, settings) = (spec.seed, &spec.settings);
    let sampler = |max_path_length| {
        crate::sampling::sampler(&factory, settings.threads, max_path_length, seed)
    };
    Ok(match spec.algorithm {
        Algorithm::Trpo => {
            let mut config = settings.trpo.clone();
            config.common.seed = seed;
            config.validate()?;
            let sampler = sampler(config.common.max_path_length)?;
            Box::new(Trpo::with_sampler(factory, baseline, sampler, config)?)
        }
        Algorithm::Reinforce => {
            let mut config = settings.reinforce.clone();
            config.common.seed = seed;
            config.validate()?;
            let sampler = sampler(config.common.max_path_length)?;
            Box::new(Reinforce::with_sampler(factory, baseline, sampler, config)?)
        }
        Algorithm::Ppo => {
            let mut config = settings.ppo.clone();
            config.common.seed = seed;
            config.validate()?;
            let sampler = sampler(config.common.max_path_length)?;
            Box::new(Ppo::with_sampler(factory, baseline, sampler, config)?)
        }
    })
}
