//! Distributed sampling over MPI: one training run's paths rolled out on many processes and
//! machines, with the batch, and so the whole run, bit-identical to a one-process run.
//!
//! Rank 0 runs the algorithm with an `MpiSampler` (it implements [`rl_core::Sampler`]);
//! every other rank runs `Cluster::serve`, rolling out the paths rank 0 assigns it with the
//! policy snapshot ([`rl_core::Actor`]) rank 0 sends each batch. Path `k` of the run is
//! `rollout(env, actor, max_path_length, path_seed(seed, k))` on whichever rank it runs, and
//! rank 0 keeps the shortest prefix of paths `k0, k0 + 1, ...` holding the batch's steps,
//! ordered by `k`: the rule of the `Sampler` trait (`docs/architecture.md`, "Samplers").
//!
//! The MPI parts need the cargo feature `mpi` (and an MPI library: Open MPI's
//! `libopenmpi-dev`, with `libclang-dev` for the bindings). Without it the crate holds only
//! what needs no MPI: the [`protocol`] and the [`Fingerprint`] the ranks compare at start. The
//! sampler's state in run checkpoints is the one-process samplers'
//! ([`rl_core::sampler::SamplerState`]).
//!
//! | piece | what it does |
//! |---|---|
//! | `Cluster` (feature `mpi`) | joins the job (`mpirun`), the start-up handshake, the two roles; its documentation has an example program |
//! | `MpiSampler` (feature `mpi`) | rank 0's sampler; reports what each batch cost (`BatchReport`) |
//! | [`protocol`] | the messages and their tags |
//! | [`Fingerprint`] | the configuration and env identity every rank must share |
//! | `Settings` (feature `mpi`) | how long rank 0 waits for a rank before it gives up on it |

mod codec;
mod fingerprint;
#[cfg(any(feature = "mpi", test))]
mod prefix;
pub mod protocol;

#[cfg(feature = "mpi")]
mod cluster;
#[cfg(feature = "mpi")]
mod root;
#[cfg(feature = "mpi")]
mod transport;
#[cfg(feature = "mpi")]
mod worker;

pub use codec::DecodeError;
pub use fingerprint::Fingerprint;

#[cfg(feature = "mpi")]
pub use cluster::{Cluster, Settings, launched_by_mpirun};
#[cfg(feature = "mpi")]
pub use root::{BatchReport, MpiSampler};
#[cfg(feature = "mpi")]
pub use transport::Traffic;
