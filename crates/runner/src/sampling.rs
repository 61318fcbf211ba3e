//! The sampler of a run: sampler threads in this process, or, in a binary built with the
//! `mpi` feature and launched by `mpirun`, the MPI ranks of `crate::mpi_run`. Either gives
//! the same batches, bit for bit.

use rl_core::{Batch, Env, EnvFactory, ParallelSampler, Policy, Result, RlError, Sampler};

/// A [`ParallelSampler`], or on rank 0 of an MPI job an `rl_mpi::MpiSampler` (feature `mpi`).
pub enum RunSampler<E: Env + Send> {
    /// Threads in this process.
    Threads(ParallelSampler<E>),
    /// MPI ranks (and rank 0's threads).
    #[cfg(feature = "mpi")]
    Mpi(Box<rl_mpi::MpiSampler<E>>),
}

/// The run's sampler over `factory`'s envs: the MPI sampler if this process is rank 0 of an
/// MPI job (`crate::mpi_run::join` said so), else `threads` sampler threads.
///
/// ```
/// use rl_core::Sampler;
/// let sampler = rl_runner::sampling::sampler(&rl_envs::Pendulum::new, 2, 200, 0).unwrap();
/// assert_eq!(sampler.max_path_length(), 200);
/// ```
///
/// # Errors
/// If `threads` or `max_path_length` is zero.
pub fn sampler<F: EnvFactory>(
    factory: &F,
    threads: usize,
    max_path_length: usize,
    seed: u64,
) -> Result<RunSampler<F::Env>>
where
    F::Env: Send,
{
    #[cfg(feature = "mpi")]
    if let Some(s) = crate::mpi_run::root_sampler(factory, threads, max_path_length, seed)? {
        return Ok(RunSampler::Mpi(Box::new(s)));
    }
    Ok(RunSampler::Threads(ParallelSampler::new(
        factory,
        threads,
        max_path_length,
        seed,
    )?))
}

impl<E: Env + Send> Sampler for RunSampler<E> {
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch> {
        match self {
            Self::Threads(s) => s.obtain_samples(policy, batch_size),
            #[cfg(feature = "mpi")]
            Self::Mpi(s) => s.obtain_samples(policy, batch_size),
        }
    }

    fn max_path_length(&self) -> usize {
        match self {
            Self::Threads(s) => s.max_path_length(),
            #[cfg(feature = "mpi")]
            Self::Mpi(s) => s.max_path_length(),
        }
    }

    fn paths_started(&self) -> u64 {
        match self {
            Self::Threads(s) => s.paths_started(),
            #[cfg(feature = "mpi")]
            Self::Mpi(s) => s.paths_started(),
        }
    }

    fn set_training_env_steps(&mut self, env_steps: usize) {
        match self {
            Self::Threads(s) => s.set_training_env_steps(env_steps),
            #[cfg(feature = "mpi")]
            Self::Mpi(s) => s.set_training_env_steps(env_steps),
        }
    }
}

/// The ranks an MPI launcher (`mpirun`) started this process among: 1 when there is none.
pub fn launched_ranks() -> usize {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"]
        .iter()
        .find_map(|v| std::env::var(v).ok()?.parse::<usize>().ok())
        .unwrap_or(1)
}

/// Refuses a launch by `mpirun` with several ranks that would not be one distributed run:
/// a command other than `train` (every rank would run it in full and write the same files),
/// or a binary built without the `mpi` feature (every rank would train alone).
///
/// ```
/// // Not started by mpirun: anything goes.
/// assert!(rl_runner::sampling::check_mpi_launch(false).is_ok());
/// ```
///
/// # Errors
/// In those two cases, saying what to do instead.
pub fn check_mpi_launch(is_train: bool) -> Result<()> {
    let ranks = launched_ranks();
    if ranks <= 1 {
        return Ok(());
    }
    if !cfg!(feature = "mpi") {
        return Err(RlError::InvalidConfig(format!(
            "started by mpirun with {ranks} ranks, but this binary was built without the `mpi` \
             feature, so each rank would train alone: build it with `cargo xtask build-mpi`"
        )));
    }
    if !is_train {
        return Err(RlError::InvalidConfig(format!(
            "only `train` runs across MPI ranks ({ranks} were started): run this command \
             without mpirun"
        )));
    }
    Ok(())
}

/// Either sampler's state: the same shape ([`rl_core::sampler::SamplerState`]), so a run
/// checkpointed on threads resumes over MPI and back.
impl<E: Env + Send> rl_core::resume::Resumable for RunSampler<E> {
    fn state(&self) -> Result<serde_json::Value> {
        match self {
            Self::Threads(s) => s.state(),
            #[cfg(feature = "mpi")]
            Self::Mpi(s) => s.state(),
        }
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        match self {
            Self::Threads(s) => s.restore(state),
            #[cfg(feature = "mpi")]
            Self::Mpi(s) => s.restore(state),
        }
    }
}
