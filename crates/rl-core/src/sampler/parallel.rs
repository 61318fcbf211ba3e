//! The multi-threaded sampler: paths on several workers, the batch of a serial sampler.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use super::{Batch, Path, Sampler, path_seed, rollout_while};
use crate::{Actor, Env, EnvFactory, Policy, Result, RlError};

/// Runs paths on `threads` workers, each with its own env (MuJoCo envs share one model), all
/// reading one [`Actor`] snapshot of the policy.
///
/// Workers claim path indices `k` in order; path `k` depends only on `(seed, k)` and the
/// policy, and the batch is the shortest prefix of paths that holds `batch_size` steps,
/// ordered by `k`. So the batch is bit-identical to [`SerialSampler`](super::SerialSampler)'s
/// for any thread count. A worker may start a path beyond the prefix before the prefix is
/// known to be complete; it is cut short as soon as it is, and thrown away (its index is run
/// again, as the first of the next batch, with the next policy).
///
/// ```
/// # use rl_core::{BoxSpace, Env, Result, Step};
/// # #[derive(Clone)] struct Walk(f32, usize, BoxSpace);
/// # impl Env for Walk {
/// #   fn observation_space(&self) -> &BoxSpace { &self.2 }
/// #   fn action_space(&self) -> &BoxSpace { &self.2 }
/// #   fn max_episode_steps(&self) -> usize { 50 }
/// #   fn reset(&mut self, s: Option<u64>) -> Vec<f32> { self.1 = 0; self.0 = s.unwrap_or(0) as f32 % 1.0; vec![self.0] }
/// #   fn step(&mut self, a: &[f32]) -> Result<Step> {
/// #     self.0 += a[0]; self.1 += 1;
/// #     Ok(Step { observation: vec![self.0], reward: -self.0.abs() as f64,
/// #               terminated: self.0.abs() > 3.0, truncated: self.1 == 50 })
/// #   }
/// # }
/// use rl_core::{GaussianMlpConfig, GaussianMlpPolicy, ParallelSampler, Sampler, SerialSampler};
/// let make = || Walk(0.0, 0, BoxSpace::symmetric(1, 1.0));
/// let policy = GaussianMlpPolicy::new(1, 1, &GaussianMlpConfig::default(), 0, &rl_core::tensor::cpu_device()).unwrap();
/// let serial = SerialSampler::new(&make, 50, 7).unwrap().obtain_samples(&policy, 500).unwrap();
/// let parallel = ParallelSampler::new(&make, 3, 50, 7).unwrap().obtain_samples(&policy, 500).unwrap();
/// assert_eq!(serial, parallel);
/// ```
pub struct ParallelSampler<E: Env + Send> {
    envs: Vec<E>,
    max_path_length: usize,
    seed: u64,
    paths_started: u64,
}

impl<E: Env + Send> ParallelSampler<E> {
    /// A sampler with `threads` workers over envs made by `factory`, paths of at most
    /// `max_path_length` steps.
    ///
    /// # Errors
    /// If `threads` or `max_path_length` is zero.
    pub fn new<F: EnvFactory<Env = E>>(
        factory: &F,
        threads: usize,
        max_path_length: usize,
        seed: u64,
    ) -> Result<Self> {
        if threads == 0 {
            return Err(RlError::InvalidConfig(
                "the sampler needs at least one thread".into(),
            ));
        }
        if max_path_length == 0 {
            return Err(RlError::InvalidConfig(
                "max_path_length must be positive".into(),
            ));
        }
        Ok(Self {
            envs: (0..threads).map(|_| factory.make()).collect(),
            max_path_length,
            seed,
            paths_started: 0,
        })
    }

    /// The number of workers.
    pub fn threads(&self) -> usize {
        self.envs.len()
    }
}

/// What the workers of one batch share.
struct Progress {
    /// The next path index to claim.
    next: u64,
    /// Finished paths by `k - first`, `None` while running.
    finished: Vec<Option<Path>>,
    /// How many paths from the first are finished with no gap, and their steps.
    prefix_paths: usize,
    prefix_steps: usize,
    /// The first failure, by path index: the one a serial sampler would have returned.
    failure: Option<(u64, RlError)>,
}

impl<E: Env + Send> Sampler for ParallelSampler<E> {
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch> {
        let actor = policy.actor();
        let target = batch_size.max(1);
        let first = self.paths_started;
        let progress = Mutex::new(Progress {
            next: first,
            finished: Vec::new(),
            prefix_paths: 0,
            prefix_steps: 0,
            failure: None,
        });
        // Paths at or past this index are not needed: u64::MAX until the prefix is complete.
        let end = AtomicU64::new(u64::MAX);
        let (seed, max_len) = (self.seed, self.max_path_length);
        let work = |env: &mut E| worker(env, &actor, seed, max_len, target, first, &progress, &end);
        match self.envs.as_mut_slice() {
            [env] => work(env),
            envs => std::thread::scope(|scope| {
                for env in envs.iter_mut() {
                    scope.spawn(|| work(env));
                }
            }),
        }

        let progress = progress.into_inner().expect("a worker panicked");
        let needed = end.load(Ordering::SeqCst);
        if let Some((k, error)) = progress.failure
            && k < needed
        {
            return Err(error);
        }
        let count = (needed - first) as usize;
        let paths: Vec<Path> = progress
            .finished
            .into_iter()
            .take(count)
            .map(|p| p.expect("the prefix is complete"))
            .collect();
        self.paths_started = needed;
        let env = &self.envs[0];
        Ok(Batch {
            paths,
            observation_dim: env.observation_space().dim(),
            action_dim: env.action_space().dim(),
        })
    }

    fn max_path_length(&self) -> usize {
        self.max_path_length
    }

    fn paths_started(&self) -> u64 {
        self.paths_started
    }

    fn set_training_env_steps(&mut self, env_steps: usize) {
        for env in &mut self.envs {
            env.set_training_env_steps(env_steps);
        }
    }
}

/// One worker's loop: claim the next index, roll it out, file it, until the batch is complete
/// or a path failed.
#[allow(clippy::too_many_arguments)] // the loop's shared state, spelled out
fn worker<E: Env, A: Actor>(
    env: &mut E,
    actor: &A,
    seed: u64,
    max_path_length: usize,
    target: usize,
    first: u64,
    progress: &Mutex<Progress>,
    end: &AtomicU64,
) {
    loop {
        let k = {
            let mut p = progress.lock().expect("a worker panicked");
            if p.failure.is_some() || end.load(Ordering::SeqCst) != u64::MAX {
                return;
            }
            p.next += 1;
            p.next - 1
        };
        let still_needed = || k < end.load(Ordering::Relaxed);
        let result = rollout_while(
            env,
            actor,
            max_path_length,
            path_seed(seed, k),
            still_needed,
        );
        let mut p = progress.lock().expect("a worker panicked");
        match result {
            Ok(None) => return, // cut short: the batch was complete without it
            Ok(Some(path)) => {
                let i = (k - first) as usize;
                if p.finished.len() <= i {
                    p.finished.resize_with(i + 1, || None);
                }
                p.finished[i] = Some(path);
                while end.load(Ordering::SeqCst) == u64::MAX {
                    let j = p.prefix_paths;
                    let Some(steps) = p.finished.get(j).and_then(|q| q.as_ref().map(Path::len))
                    else {
                        break;
                    };
                    p.prefix_paths += 1;
                    p.prefix_steps += steps;
                    if p.prefix_steps >= target {
                        end.store(first + p.prefix_paths as u64, Ordering::SeqCst);
                    }
                }
            }
            Err(error) => {
                if p.failure.as_ref().is_none_or(|(j, _)| k < *j) {
                    p.failure = Some((k, error));
                }
            }
        }
    }
}

impl<E: Env + Send> crate::resume::Resumable for ParallelSampler<E> {
    fn state(&self) -> Result<serde_json::Value> {
        super::SamplerState::of(self, self.seed).encode()
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        self.paths_started =
            super::SamplerState::paths_started(state, self.seed, self.max_path_length)?;
        Ok(())
    }
}
