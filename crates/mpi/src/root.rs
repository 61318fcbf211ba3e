//! Rank 0's sampler: local threads and remote ranks fill one batch by the serial rule.

use std::cell::RefCell;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use mpi::Rank;
use rl_core::sampler::{path_seed, rollout_while};
use rl_core::{Actor, Batch, Env, EnvFactory, Policy, Result, RlError, Sampler};
use serde::Serialize;

use crate::cluster::Cluster;
use crate::prefix::{End, Prefix};
use crate::protocol::{ToRoot, ToWorker};
use crate::transport::{Link, Traffic};

/// What one batch cost in communication, seen from rank 0.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct BatchReport {
    /// The batch's number, from 1.
    pub epoch: u64,
    /// Ranks in the job (rank 0 included).
    pub ranks: usize,
    /// Rank 0's own rollout threads.
    pub local_threads: usize,
    /// Paths in the batch.
    pub paths: usize,
    /// Steps in the batch.
    pub steps: usize,
    /// Paths the workers finished and sent (kept or not).
    pub paths_from_workers: u64,
    /// Paths rank 0's threads finished (kept or not).
    pub paths_local: u64,
    /// What went through rank 0's links during the batch: bytes and messages each way
    /// (actors to every worker and path assignments out, paths in), and the seconds inside
    /// MPI calls, of which empty probes.
    pub traffic: Traffic,
    /// Seconds the whole batch took.
    pub seconds: f64,
}

/// A worker as rank 0 tracks it during a batch.
#[derive(Clone, Copy, Debug)]
struct Remote {
    /// Paths assigned and not yet answered.
    outstanding: u64,
    stop_sent: bool,
    done: bool,
    last_heard: Instant,
}

/// The [`Sampler`] of rank 0 in an MPI job: every other rank rolls out the paths rank 0
/// assigns it (the next unclaimed index `k`, one at a time), rank 0's own threads claim from
/// the same counter, and the batch is the shortest prefix of paths `k0, k0 + 1, ...` holding
/// `batch_size` steps, ordered by `k`. Path `k` is `rollout(env, actor, max_path_length,
/// path_seed(seed, k))` wherever it runs, so the batch is bit-identical to
/// [`SerialSampler`](rl_core::SerialSampler)'s for any number of ranks and threads.
///
/// Each batch sends the policy's [`Actor`] to every worker (JSON, a few tens of kB). Paths
/// past the prefix are abandoned at their next step and thrown away, as in
/// [`ParallelSampler`](rl_core::ParallelSampler). Every wait is bounded by
/// [`Settings::timeout`](crate::Settings): a rank silent for longer ends the batch with an
/// error naming it (then the sampler refuses further batches).
///
/// Dropping it shuts the workers down and finalises MPI.
///
/// Built by [`Cluster::sampler`] on rank 0 (its documentation has an example program; the
/// CLI's `tests/mpi.rs` runs `cassie-rl train` under `mpirun` against one process).
pub struct MpiSampler<E: Env + Send> {
    cluster: Cluster,
    envs: Vec<E>,
    observation_dim: usize,
    action_dim: usize,
    max_path_length: usize,
    seed: u64,
    paths_started: u64,
    training_env_steps: u64,
    epoch: u64,
    healthy: bool,
    last_report: Option<BatchReport>,
    on_batch: Option<BatchCallback>,
}

/// What [`MpiSampler::on_batch`] keeps.
type BatchCallback = Box<dyn FnMut(&BatchReport)>;

impl<E: Env + Send> MpiSampler<E> {
    pub(crate) fn new<F: EnvFactory<Env = E>>(
        cluster: Cluster,
        factory: &F,
        threads: usize,
        max_path_length: usize,
        seed: u64,
    ) -> Result<Self> {
        if max_path_length == 0 {
            return Err(RlError::InvalidConfig(
                "max_path_length must be positive".into(),
            ));
        }
        if threads == 0 && cluster.size() == 1 {
            return Err(RlError::InvalidConfig(
                "one rank and no sampler thread: nothing would roll out".into(),
            ));
        }
        let env = factory.make();
        let (observation_dim, action_dim) =
            (env.observation_space().dim(), env.action_space().dim());
        let mut envs = vec![env];
        envs.extend((1..threads).map(|_| factory.make()));
        envs.truncate(threads);
        Ok(Self {
            cluster,
            envs,
            observation_dim,
            action_dim,
            max_path_length,
            seed,
            paths_started: 0,
            training_env_steps: 0,
            epoch: 0,
            healthy: true,
            last_report: None,
            on_batch: None,
        })
    }

    /// Calls `report` after every batch with what it cost (e.g. to log it).
    pub fn on_batch(&mut self, report: impl FnMut(&BatchReport) + 'static) {
        self.on_batch = Some(Box::new(report));
    }

    /// The last batch's report.
    pub fn last_report(&self) -> Option<&BatchReport> {
        self.last_report.as_ref()
    }

    /// The number of ranks.
    pub fn ranks(&self) -> usize {
        self.cluster.size()
    }
}

/// The one-process samplers' state ([`rl_core::sampler::SamplerState`]), so a run saved
/// with MPI resumes without it, and back.
impl<E: Env + Send> rl_core::resume::Resumable for MpiSampler<E> {
    fn state(&self) -> Result<serde_json::Value> {
        rl_core::sampler::SamplerState::of(self, self.seed).encode()
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        self.paths_started =
            rl_core::sampler::SamplerState::paths_started(state, self.seed, self.max_path_length)?;
        Ok(())
    }
}

impl<E: Env + Send> Sampler for MpiSampler<E> {
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch> {
        if !self.healthy {
            return Err(RlError::Distributed(
                "an earlier batch failed to complete across the ranks".into(),
            ));
        }
        let start = Instant::now();
        let before = self.cluster.link.traffic;
        let actor = policy.actor();
        let actor_json = serde_json::to_vec(&actor)
            .map_err(|e| RlError::Distributed(format!("the actor does not serialise: {e}")))?;
        self.epoch += 1;
        let epoch = self.epoch;
        let first = self.paths_started;
        let (seed, max_path_length) = (self.seed, self.max_path_length);
        let message = ToWorker::Batch {
            epoch,
            seed,
            max_path_length: max_path_length as u64,
            training_env_steps: self.training_env_steps,
            actor_type: std::any::type_name::<P::Actor>().to_string(),
            actor: actor_json,
        };
        let (tag, bytes) = message.encode();
        let size = self.cluster.size();
        let settings = self.cluster.settings;
        let sent = self.cluster.link.send_to_all(
            (1..size).map(|r| r as Rank),
            tag,
            bytes,
            settings.timeout,
            settings.poll,
        );
        if let Err(rank) = sent {
            self.healthy = false;
            return Err(RlError::Distributed(format!(
                "rank {rank} did not take batch {epoch}'s policy within {:.0} s (dead, stopped \
                 or stuck?)",
                settings.timeout.as_secs_f64()
            )));
        }

        let prefix = Mutex::new(Prefix::new(first, batch_size));
        let end = End::new();
        let local_paths = AtomicU64::new(0);
        let coordinator = RefCell::new(Coordinator {
            link: &mut self.cluster.link,
            epoch,
            remotes: vec![
                Remote {
                    outstanding: 0,
                    stop_sent: false,
                    done: false,
                    last_heard: Instant::now(),
                };
                size - 1
            ],
            timeout: settings.timeout,
            from_workers: 0,
            prefix: &prefix,
            end: &end,
        });
        // Rank 0's main thread rolls out with the first env, serving messages between its
        // steps; the other envs get threads of their own.
        let (main_env, thread_envs) = match self.envs.split_first_mut() {
            Some((env, rest)) => (Some(env), rest),
            None => (None, &mut [][..]),
        };
        let coordinated = std::thread::scope(|scope| {
            for env in thread_envs.iter_mut() {
                let (actor, prefix, end, local_paths) = (&actor, &prefix, &end, &local_paths);
                scope.spawn(move || {
                    roll_out_locally(env, actor, seed, max_path_length, prefix, end, local_paths);
                });
            }
            let result = serve_and_roll_out(
                &coordinator,
                main_env,
                &actor,
                seed,
                max_path_length,
                settings.poll,
                &local_paths,
            );
            if result.is_err() {
                end.halt(); // local threads stop at their next step
            }
            result
        });
        let from_workers = coordinator.into_inner().from_workers;
        if let Err(e) = coordinated {
            self.healthy = false;
            return Err(e);
        }
        let prefix = prefix.into_inner().expect("a sampler thread panicked");
        let (paths, next) = prefix.into_paths(&end)?;
        self.paths_started = next;
        let batch = Batch {
            paths,
            observation_dim: self.observation_dim,
            action_dim: self.action_dim,
        };
        let report = BatchReport {
            epoch,
            ranks: size,
            local_threads: self.envs.len(),
            paths: batch.paths.len(),
            steps: batch.num_steps(),
            paths_from_workers: from_workers,
            paths_local: local_paths.load(Ordering::SeqCst),
            traffic: self.cluster.link.traffic.since(&before),
            seconds: start.elapsed().as_secs_f64(),
        };
        if let Some(callback) = self.on_batch.as_mut() {
            callback(&report);
        }
        self.last_report = Some(report);
        Ok(batch)
    }

    fn max_path_length(&self) -> usize {
        self.max_path_length
    }

    fn paths_started(&self) -> u64 {
        self.paths_started
    }

    /// Rank 0's envs now; the other ranks' with the next batch's message.
    fn set_training_env_steps(&mut self, env_steps: usize) {
        self.training_env_steps = env_steps as u64;
        for env in &mut self.envs {
            env.set_training_env_steps(env_steps);
        }
    }
}

impl<E: Env + Send> Drop for MpiSampler<E> {
    fn drop(&mut self) {
        if self.healthy {
            for r in 1..self.cluster.size() {
                self.cluster
                    .link
                    .send_to_worker(r as Rank, &ToWorker::Shutdown);
            }
            self.cluster.finalize();
        }
    }
}

/// One of rank 0's threads: claim, roll out, file, until the batch needs no more paths.
fn roll_out_locally<E: Env, A: Actor>(
    env: &mut E,
    actor: &A,
    seed: u64,
    max_path_length: usize,
    prefix: &Mutex<Prefix>,
    end: &End,
    local_paths: &AtomicU64,
) {
    loop {
        let Some(k) = prefix.lock().expect("a sampler thread panicked").claim(end) else {
            return;
        };
        let result = rollout_while(env, actor, max_path_length, path_seed(seed, k), || {
            end.needs(k)
        });
        let mut p = prefix.lock().expect("a sampler thread panicked");
        match result {
            Ok(None) => return,
            Ok(Some(path)) => {
                local_paths.fetch_add(1, Ordering::Relaxed);
                p.file(k, path, end);
            }
            Err(error) => p.fail(k, error),
        }
    }
}

/// Rank 0's main thread during a batch: serve the workers' messages and, while paths are
/// left to claim, roll them out in `env` (serving messages between steps), until no more
/// paths will be claimed and every worker has answered `Done`.
fn serve_and_roll_out<E: Env, A: Actor>(
    coordinator: &RefCell<Coordinator<'_>>,
    mut env: Option<&mut E>,
    actor: &A,
    seed: u64,
    max_path_length: usize,
    poll: Duration,
    local_paths: &AtomicU64,
) -> Result<()> {
    loop {
        let mut c = coordinator.borrow_mut();
        c.pump()?;
        if c.settled() {
            return Ok(());
        }
        let (prefix, end) = (c.prefix, c.end);
        drop(c);
        let claimed = match env.as_deref_mut() {
            Some(env) => lock(prefix).claim(end).map(|k| (k, env)),
            None => None,
        };
        let Some((k, env)) = claimed else {
            std::thread::sleep(poll);
            continue;
        };
        let failure = RefCell::new(None);
        let result = rollout_while(env, actor, max_path_length, path_seed(seed, k), || {
            let mut failure = failure.borrow_mut();
            if failure.is_none() {
                *failure = coordinator.borrow_mut().pump().err();
            }
            failure.is_none() && end.needs(k)
        });
        if let Some(e) = failure.into_inner() {
            return Err(e);
        }
        match result {
            Ok(None) => {}
            Ok(Some(path)) => {
                local_paths.fetch_add(1, Ordering::Relaxed);
                lock(prefix).file(k, path, end);
            }
            Err(error) => lock(prefix).fail(k, error),
        }
    }
}

fn lock(prefix: &Mutex<Prefix>) -> std::sync::MutexGuard<'_, Prefix> {
    prefix.lock().expect("a sampler thread panicked")
}

/// Rank 0's side of the protocol during one batch.
struct Coordinator<'a> {
    link: &'a mut Link,
    epoch: u64,
    remotes: Vec<Remote>,
    timeout: Duration,
    from_workers: u64,
    prefix: &'a Mutex<Prefix>,
    end: &'a End,
}

impl Coordinator<'_> {
    /// Handles every message that has arrived: answers each worker's `Ready`/`Finished`/
    /// `Failed` with the next path or `Stop`, and stops the busy workers once the prefix is
    /// complete. Cheap when nothing has arrived (one `MPI_Improbe`).
    ///
    /// # Errors
    /// A worker that broke the protocol, reported a fatal error, or was silent too long.
    fn pump(&mut self) -> Result<()> {
        let epoch = self.epoch;
        let protocol = |from: Rank, what: String| {
            RlError::Distributed(format!("rank {from} broke the protocol: {what}"))
        };
        let mut heard_any = false;
        while let Some((from, tag, bytes)) = self.link.try_receive(None) {
            heard_any = true;
            let Some(remote) = (from as usize)
                .checked_sub(1)
                .and_then(|i| self.remotes.get_mut(i))
            else {
                return Err(protocol(from, "a message from an unknown rank".into()));
            };
            remote.last_heard = Instant::now();
            let message = ToRoot::decode(tag, &bytes).map_err(|e| protocol(from, e.to_string()))?;
            if let Some(e) = message.epoch()
                && e != epoch
            {
                return Err(protocol(from, format!("batch {e} during batch {epoch}")));
            }
            match message {
                ToRoot::Fatal(why) => return Err(RlError::Distributed(why)),
                ToRoot::Hello(_) => return Err(protocol(from, "a second fingerprint".into())),
                ToRoot::Done { .. } if remote.stop_sent => remote.done = true,
                ToRoot::Done { .. } => return Err(protocol(from, "done before stop".into())),
                ToRoot::Ready { .. } | ToRoot::Finished { .. } | ToRoot::Failed { .. } => {
                    // How many paths to assign now: one per slot at first, then one for
                    // each path that comes back.
                    let wanted = match message {
                        ToRoot::Ready { slots, .. } => slots.max(1),
                        ToRoot::Finished { k, path, .. } => {
                            self.from_workers += 1;
                            remote.outstanding = remote.outstanding.saturating_sub(1);
                            lock(self.prefix).file(k, path, self.end);
                            1
                        }
                        ToRoot::Failed { k, message, .. } => {
                            remote.outstanding = remote.outstanding.saturating_sub(1);
                            lock(self.prefix).fail(
                                k,
                                RlError::Distributed(format!("rank {from}, path {k}: {message}")),
                            );
                            1
                        }
                        _ => unreachable!("matched above"),
                    };
                    if remote.stop_sent {
                        continue;
                    }
                    for _ in 0..wanted {
                        let next = lock(self.prefix).claim(self.end);
                        let Some(k) = next else { break };
                        self.link.send_to_worker(from, &ToWorker::Work { epoch, k });
                        remote.outstanding += 1;
                    }
                    // No more paths for it: stop it once its last one is in (a path it
                    // still runs may be needed, to find the earliest failure).
                    if remote.outstanding == 0 {
                        self.link.send_to_worker(from, &ToWorker::Stop { epoch });
                        remote.stop_sent = true;
                    }
                }
            }
        }
        if self.end.is_known() {
            for (i, remote) in self.remotes.iter_mut().enumerate() {
                if !remote.stop_sent {
                    self.link
                        .send_to_worker(i as Rank + 1, &ToWorker::Stop { epoch });
                    remote.stop_sent = true;
                }
            }
        }
        if !heard_any {
            let now = Instant::now();
            if let Some((i, r)) = self
                .remotes
                .iter()
                .enumerate()
                .find(|(_, r)| !r.done && now - r.last_heard > self.timeout)
            {
                return Err(RlError::Distributed(format!(
                    "rank {} sent nothing for {:.0} s during batch {epoch} (dead, stopped or \
                     stuck? set CASSIE_RL_MPI_TIMEOUT_S above the slowest path's time if its \
                     paths are that slow)",
                    i + 1,
                    (now - r.last_heard).as_secs_f64()
                )));
            }
        }
        Ok(())
    }

    /// Whether the batch is over for the workers: no more paths will be claimed (the prefix
    /// is complete, or a path failed) and every worker has answered `Stop`.
    fn settled(&self) -> bool {
        (self.end.is_known() || lock(self.prefix).has_failed())
            && self.remotes.iter().all(|r| r.done)
    }
}
