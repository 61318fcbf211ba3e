//! Joining the MPI job: initialisation, the start-up handshake, and the two roles.

use std::time::{Duration, Instant};

use mpi::Threading;
use mpi::environment::Universe;
use rl_core::{Actor, EnvFactory, Result, RlError};
use serde::de::DeserializeOwned;

use crate::fingerprint::Fingerprint;
use crate::protocol::{ToRoot, ToWorker};
use crate::transport::Link;
use crate::{MpiSampler, worker};

/// How long rank 0 waits and how often it looks.
///
/// ```
/// let s = rl_mpi::Settings::default();
/// assert_eq!(s.timeout.as_secs(), 120);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The longest rank 0 waits for any one rank's next message (its fingerprint at start,
    /// its next path during a batch) before it ends the run with an error naming that rank.
    /// Must exceed the slowest path's rollout time.
    pub timeout: Duration,
    /// The sleep between two polls of an idle rank.
    pub poll: Duration,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            timeout: Duration::from_secs(120),
            poll: Duration::from_micros(200),
        }
    }
}

impl Settings {
    /// The defaults, with the timeout from the environment variable
    /// `CASSIE_RL_MPI_TIMEOUT_S` (seconds) where it is set.
    ///
    /// # Errors
    /// If the variable is set but not a positive number.
    pub fn from_env() -> Result<Self> {
        let mut settings = Self::default();
        if let Ok(text) = std::env::var("CASSIE_RL_MPI_TIMEOUT_S") {
            let secs: f64 = text
                .trim()
                .parse()
                .ok()
                .filter(|s: &f64| *s > 0.0)
                .ok_or_else(|| {
                    RlError::InvalidConfig(format!(
                        "CASSIE_RL_MPI_TIMEOUT_S={text}: expected a positive number of seconds"
                    ))
                })?;
            settings.timeout = Duration::from_secs_f64(secs);
        }
        Ok(settings)
    }
}

/// Whether this process was started by an MPI launcher (`mpirun`/`mpiexec` of Open MPI or
/// MPICH/hydra set these variables), or `CASSIE_RL_MPI=1` asks for MPI anyway.
pub fn launched_by_mpirun() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
        .iter()
        .any(|v| std::env::var_os(v).is_some())
        || std::env::var("CASSIE_RL_MPI").is_ok_and(|v| v == "1")
}

/// This process's place in the MPI job: rank 0 (the root: it runs the algorithm, through an
/// [`MpiSampler`]) or a worker (it [`serve`](Cluster::serve)s paths).
///
/// MPI is finalised only on a clean end (the root's sampler dropped, a worker told to shut
/// down): on an error the process exits without it, and `mpirun` ends the other ranks,
/// where a finalise would wait for a rank that may never answer.
///
/// A program that trains over MPI (run it as `mpirun -n 4 ./program`; without `mpirun` it
/// trains in one process, with the same result):
///
/// ```no_run
/// use rl_algos::{Agent, Trpo, TrpoConfig};
/// use rl_core::{GaussianMlpActor, LinearFeatureBaseline, ParallelSampler};
/// use rl_mpi::{Cluster, Fingerprint, Settings};
///
/// fn main() -> rl_core::Result<()> {
///     let factory = rl_envs::Pendulum::new;
///     let config = TrpoConfig::for_env(rl_envs::Pendulum::preset());
///     let baseline = LinearFeatureBaseline::new(3);
///     let Some(mut cluster) = Cluster::init(Settings::default())? else {
///         let sampler = ParallelSampler::new(&factory, 1, config.common.max_path_length, config.common.seed)?;
///         let mut agent = Trpo::with_sampler(factory, baseline, sampler, config)?;
///         agent.learn(100_000, |s| println!("{s}"))?;
///         return Ok(());
///     };
///     // Every rank: the same configuration and env, or rank 0 ends the run here.
///     cluster.handshake(&Fingerprint::new(&format!("{config:?}"), &mut factory()))?;
///     if !cluster.is_root() {
///         return cluster.serve::<_, GaussianMlpActor>(&factory, 1);
///     }
///     let sampler = cluster.sampler(&factory, 1, config.common.max_path_length, config.common.seed)?;
///     let mut agent = Trpo::with_sampler(factory, baseline, sampler, config)?;
///     agent.learn(100_000, |s| println!("{s}"))?;
///     Ok(()) // dropping the agent's sampler shuts the other ranks down
/// }
/// ```
pub struct Cluster {
    universe: Option<Universe>,
    pub(crate) link: Link,
    pub(crate) settings: Settings,
}

impl Cluster {
    /// Initialises MPI (`MPI_THREAD_FUNNELED`: only this thread calls MPI) if the process was
    /// launched by `mpirun`; `None` otherwise.
    ///
    /// # Errors
    /// If MPI was already initialised or cannot give the funneled threading level.
    pub fn init(settings: Settings) -> Result<Option<Self>> {
        if !launched_by_mpirun() {
            return Ok(None);
        }
        let (universe, threading) = mpi::initialize_with_threading(Threading::Funneled)
            .ok_or_else(|| RlError::Distributed("MPI is initialised already".into()))?;
        if threading == Threading::Single {
            return Err(RlError::Distributed(
                "this MPI library gives no thread support (MPI_THREAD_FUNNELED is needed)".into(),
            ));
        }
        Ok(Some(Self {
            universe: Some(universe),
            link: Link::new(),
            settings,
        }))
    }

    /// This process's rank.
    pub fn rank(&self) -> usize {
        self.link.rank() as usize
    }

    /// The number of ranks.
    pub fn size(&self) -> usize {
        self.link.size() as usize
    }

    /// Whether this is rank 0.
    pub fn is_root(&self) -> bool {
        self.rank() == 0
    }

    /// The start-up check: every worker sends `mine` to rank 0, which compares it with its
    /// own and answers.
    ///
    /// # Errors
    /// On rank 0: a worker whose fingerprint differs (the message names it and what
    /// differs), or that sent nothing within the timeout. A worker waits without bound: if
    /// rank 0 fails, `mpirun` ends it.
    pub fn handshake(&mut self, mine: &Fingerprint) -> Result<()> {
        let json = serde_json::to_vec(mine).expect("a fingerprint serialises");
        if !self.is_root() {
            self.link.send_to_root(&ToRoot::Hello(json));
            return match worker::wait_for_root(&mut self.link, self.settings.poll)? {
                ToWorker::Welcome => Ok(()),
                other => Err(RlError::Distributed(format!(
                    "rank 0 sent {other:?} before the handshake ended"
                ))),
            };
        }
        let size = self.size();
        let mut heard = vec![false; size];
        heard[0] = true;
        let start = Instant::now();
        while heard.iter().any(|h| !h) {
            let Some((from, tag, bytes)) = self.link.try_receive(None) else {
                if start.elapsed() > self.settings.timeout {
                    let silent: Vec<String> = (0..size)
                        .filter(|&r| !heard[r])
                        .map(|r| r.to_string())
                        .collect();
                    return Err(RlError::Distributed(format!(
                        "rank(s) {} sent no fingerprint within {:.0} s of start",
                        silent.join(", "),
                        self.settings.timeout.as_secs_f64()
                    )));
                }
                std::thread::sleep(self.settings.poll);
                continue;
            };
            let theirs = match ToRoot::decode(tag, &bytes) {
                Ok(ToRoot::Hello(json)) => serde_json::from_slice::<Fingerprint>(&json).ok(),
                _ => None,
            }
            .ok_or_else(|| {
                RlError::Distributed(format!(
                    "rank {from} sent no fingerprint but tag {tag}: is it running another program?"
                ))
            })?;
            if let Some(what) = theirs.mismatch(mine) {
                return Err(RlError::Distributed(format!(
                    "rank {from} (on {}) {what}",
                    theirs.host
                )));
            }
            heard[from as usize] = true;
        }
        for r in 1..size {
            self.link.send_to_worker(r as i32, &ToWorker::Welcome);
        }
        Ok(())
    }

    /// Rank 0's sampler: paths on `threads` local threads (each with an env from `factory`;
    /// zero threads leaves rank 0 to coordinate) and on every other rank, the batch of a
    /// serial sampler with the same seed, bit for bit.
    ///
    /// # Errors
    /// On a worker rank; with no worker and no thread; if `max_path_length` is zero.
    pub fn sampler<F: EnvFactory>(
        self,
        factory: &F,
        threads: usize,
        max_path_length: usize,
        seed: u64,
    ) -> Result<MpiSampler<F::Env>>
    where
        F::Env: Send,
    {
        if !self.is_root() {
            return Err(RlError::Distributed(
                "only rank 0 samples; the other ranks serve".into(),
            ));
        }
        MpiSampler::new(self, factory, threads, max_path_length, seed)
    }

    /// A worker's life: roll out the paths rank 0 asks for, on `threads` threads with an env
    /// from `factory` each, with the actor of type `A` rank 0 sends each batch, until it says
    /// shut down; then finalise MPI.
    ///
    /// # Errors
    /// On rank 0, or with no thread; if rank 0 sends what this worker cannot read (another
    /// actor type, a malformed message), after telling rank 0.
    pub fn serve<F: EnvFactory, A: Actor + DeserializeOwned>(
        mut self,
        factory: &F,
        threads: usize,
    ) -> Result<()>
    where
        F::Env: Send,
    {
        if self.is_root() {
            return Err(RlError::Distributed("rank 0 runs the algorithm".into()));
        }
        if threads == 0 {
            return Err(RlError::InvalidConfig(
                "a worker rank needs at least one thread".into(),
            ));
        }
        let envs = (0..threads).map(|_| factory.make()).collect();
        worker::serve::<F::Env, A>(&mut self.link, envs, self.settings.poll)?;
        self.finalize();
        Ok(())
    }

    /// Finalises MPI (a clean end).
    pub(crate) fn finalize(&mut self) {
        drop(self.universe.take());
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Not finalised: an error ended this process's part. `MPI_Finalize` would wait for
        // ranks that may never come; exiting lets `mpirun` end the job.
        if let Some(universe) = self.universe.take() {
            std::mem::forget(universe);
        }
    }
}
