//! `mpirun -n R cassie-rl train ...`: a run's side of an MPI job (feature `mpi`).
//!
//! Every rank parses the same command line. [`crate::mpi_launch::join`] (called by `train` once the
//! configuration is resolved, before anything is written) initialises MPI and checks that
//! every rank runs the same build, resolved the same configuration and built the same env
//! ([`Fingerprint`]).
//! Then rank 0 goes on as a normal run, its sampler being an [`MpiSampler`]
//! ([`crate::sampling::sampler`] asks [`root_sampler`]); it alone writes the run directory,
//! plus `mpi.csv` there: one row per batch with what it cost in communication
//! ([`BatchReport`]). The other ranks serve paths until rank 0's run ends, and write nothing.
//!
//! Launched without `mpirun`, [`crate::mpi_launch::join`] does nothing and the run is the usual one.

use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};

use rl_core::{Env, EnvFactory, GaussianMlpActor, Result, RlError};
use rl_mpi::{BatchReport, Cluster, Fingerprint, MpiSampler};

thread_local! {
    /// Rank 0's cluster between [`crate::mpi_launch::join`] and the sampler that takes it, with where to log.
    static ROOT: RefCell<Option<(Cluster, PathBuf)>> = const { RefCell::new(None) };
}

/// What [`crate::mpi_launch::join`] hands the env's catalog entry, which knows how to build the env
/// ([`crate::catalog::EnvEntry::join_mpi`]).
pub struct Joining {
    pub(crate) cluster: Cluster,
    pub(crate) config: String,
    pub(crate) build: String,
    pub(crate) threads: usize,
    pub(crate) log: PathBuf,
}

impl Joining {
    /// The handshake on envs made by `factory`, then rank 0 keeps the cluster for its
    /// sampler (`Ok(false)`: train) and the other ranks serve paths until the run ends
    /// (`Ok(true)`: exit).
    ///
    /// # Errors
    /// As [`crate::mpi_launch::join`].
    pub fn with_factory<E: Env + Send>(self, factory: impl EnvFactory<Env = E>) -> Result<bool> {
        let Self {
            mut cluster,
            config,
            build,
            threads,
            log,
        } = self;
        cluster.handshake(&Fingerprint::new(&config, &mut factory.make()).with_build(&build))?;
        if cluster.is_root() {
            ROOT.with(|root| *root.borrow_mut() = Some((cluster, log)));
            return Ok(false);
        }
        // The CLI's policy is a GaussianMlpPolicy: its actor is what rank 0 sends.
        cluster.serve::<_, GaussianMlpActor>(&factory, threads)?;
        Ok(true)
    }
}

/// Rank 0's MPI sampler, if [`crate::mpi_launch::join`] made this process rank 0 of an MPI job (once: the
/// cluster goes to the first sampler asked for).
///
/// # Errors
/// As [`Cluster::sampler`].
pub fn root_sampler<F: EnvFactory>(
    factory: &F,
    threads: usize,
    max_path_length: usize,
    seed: u64,
) -> Result<Option<MpiSampler<F::Env>>>
where
    F::Env: Send,
{
    let Some((cluster, log)) = ROOT.with(|root| root.borrow_mut().take()) else {
        return Ok(None);
    };
    let mut sampler = cluster.sampler(factory, threads, max_path_length, seed)?;
    let mut csv = CommLog::create(&log)?;
    sampler.on_batch(move |report| csv.append(report));
    Ok(Some(sampler))
}

/// `mpi.csv`: one row per batch, flushed as it goes; a write error is reported once.
struct CommLog {
    path: PathBuf,
    file: Option<std::fs::File>,
}

const COMM_HEADER: &str = "Epoch,Ranks,LocalThreads,Paths,Steps,PathsFromWorkers,PathsLocal,BytesSent,BytesReceived,MessagesSent,MessagesReceived,MpiSeconds,MpiPollSeconds,Seconds\n";

impl CommLog {
    fn create(path: &Path) -> Result<Self> {
        let io = |source| RlError::Io {
            path: path.display().to_string(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut file = std::fs::File::create(path).map_err(io)?;
        file.write_all(COMM_HEADER.as_bytes()).map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            file: Some(file),
        })
    }

    fn append(&mut self, r: &BatchReport) {
        let Some(file) = self.file.as_mut() else {
            return;
        };
        let line = format!(
            "{},{},{},{},{},{},{},{},{},{},{},{:.6},{:.6},{:.6}\n",
            r.epoch,
            r.ranks,
            r.local_threads,
            r.paths,
            r.steps,
            r.paths_from_workers,
            r.paths_local,
            r.traffic.bytes_sent,
            r.traffic.bytes_received,
            r.traffic.messages_sent,
            r.traffic.messages_received,
            r.traffic.mpi_seconds,
            r.traffic.poll_seconds,
            r.seconds
        );
        if let Err(e) = file.write_all(line.as_bytes()).and_then(|()| file.flush()) {
            eprintln!(
                "warning: {}: {e}; no more rows are written",
                self.path.display()
            );
            self.file = None;
        }
    }
}
