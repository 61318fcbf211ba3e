//! Samplers: collect batches of paths from envs with a policy.

mod parallel;
mod path;
mod serial;

pub use parallel::ParallelSampler;
pub use path::{Batch, Path};
pub use serial::SerialSampler;

use crate::{Actor, Env, Policy, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Collects at least `batch_size` transitions per call, in paths of at most
/// `max_path_length` steps (rllab's semantics: the last path is finished, not cut).
///
/// Path `k` of a sampler's life (counting from 0 across calls) is a pure function of the
/// sampler's seed, `k` and the policy: its env reset seed and action noise come from
/// [`path_seed`]. A parallel sampler that runs paths on several workers and orders them by `k`
/// therefore returns the very batch a serial one does, for any thread count.
///
/// A batch is the shortest prefix of paths `k0, k0 + 1, ...` (`k0` = paths of earlier batches)
/// that holds `batch_size` steps. Any sampler that keeps to that rule, on threads, processes or
/// machines, can stand in for another without changing an algorithm's results
/// (`docs/architecture.md`, "Samplers").
pub trait Sampler {
    /// Collects a batch with `policy` (rolled out through its [`Actor`], taken once).
    ///
    /// # Errors
    /// If the env rejects an action (e.g. the policy produced NaN).
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch>;

    /// The longest path this sampler collects.
    fn max_path_length(&self) -> usize;

    /// Paths started so far: the index `k` of the next batch's first path.
    fn paths_started(&self) -> u64;

    /// Passes the env steps training has taken so far to every env of the sampler
    /// ([`Env::set_training_env_steps`]) before the next batch. The training loop calls it
    /// before each [`obtain_samples`](Sampler::obtain_samples). The default ignores it, which
    /// is right only for a sampler whose envs have no curriculum: the built-in samplers, and a
    /// wrapper around one, pass it on.
    fn set_training_env_steps(&mut self, env_steps: usize) {
        let _ = env_steps;
    }
}

/// What a sampler carries from batch to batch, as its [`Resumable`](crate::resume::Resumable)
/// state: its seed and path length (checked on restore) and the index of the next path. Envs
/// are reset from each path's seed, so nothing else survives a batch. Every sampler that keeps
/// to the batch rule (threads, processes) saves this shape, so a run saved by one resumes on
/// another.
///
/// ```
/// use rl_core::sampler::SamplerState;
/// let state = SamplerState { seed: 7, max_path_length: 1000, paths_started: 42 }.encode().unwrap();
/// assert_eq!(SamplerState::paths_started(&state, 7, 1000).unwrap(), 42);
/// // Another seed would not continue the same run.
/// assert!(SamplerState::paths_started(&state, 8, 1000).is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplerState {
    /// The sampler's seed.
    pub seed: u64,
    /// Its longest path.
    pub max_path_length: usize,
    /// Paths started so far.
    pub paths_started: u64,
}

impl SamplerState {
    /// The state of `sampler`, whose paths are seeded from `seed`: its path length and
    /// counter come from the [`Sampler`] trait.
    pub fn of<S: Sampler + ?Sized>(sampler: &S, seed: u64) -> Self {
        Self {
            seed,
            max_path_length: sampler.max_path_length(),
            paths_started: sampler.paths_started(),
        }
    }

    /// As JSON.
    ///
    /// # Errors
    /// Never in practice (plain integers).
    pub fn encode(self) -> Result<serde_json::Value> {
        crate::resume::encode(&self, "sampler")
    }

    /// The saved path counter, if the saved sampler had this one's seed and path length.
    ///
    /// # Errors
    /// [`RlError::State`](crate::RlError::State) for another shape, seed or path length.
    pub fn paths_started(
        state: &serde_json::Value,
        seed: u64,
        max_path_length: usize,
    ) -> Result<u64> {
        let saved: Self = crate::resume::decode(state, "sampler")?;
        crate::resume::ensure(
            saved.seed == seed && saved.max_path_length == max_path_length,
            || {
                format!(
                    "sampler: saved with seed {} and paths of {} steps, this one has seed {seed} and {max_path_length}",
                    saved.seed, saved.max_path_length
                )
            },
        )?;
        Ok(saved.paths_started)
    }
}

/// The seed of path `k` for a sampler seeded with `seed` (SplitMix64 of the pair).
///
/// ```
/// assert_ne!(rl_core::sampler::path_seed(0, 1), rl_core::sampler::path_seed(0, 2));
/// ```
pub fn path_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Runs one path of at most `max_path_length` steps from a reset with seed `seed`, sampling
/// actions from `actor` with noise seeded from `seed` too. The building block of every sampler.
///
/// # Errors
/// If the env rejects an action.
pub fn rollout<E: Env, A: Actor>(
    env: &mut E,
    actor: &A,
    max_path_length: usize,
    seed: u64,
) -> Result<Path> {
    let path = rollout_while(env, actor, max_path_length, seed, || true)?;
    Ok(path.expect("never cut short"))
}

/// [`rollout`], abandoned (`Ok(None)`) as soon as `wanted()` turns false: checked before every
/// step, so a parallel sampler stops a path its batch turned out not to need.
///
/// # Errors
/// If the env rejects an action.
pub fn rollout_while<E: Env, A: Actor>(
    env: &mut E,
    actor: &A,
    max_path_length: usize,
    seed: u64,
    wanted: impl Fn() -> bool,
) -> Result<Option<Path>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1); // noise stream distinct from anything the env derives from `seed`
    let (od, ad) = (env.observation_space().dim(), env.action_space().dim());
    let mut obs = env.reset(Some(seed));
    let mut path = Path {
        observations: Vec::with_capacity(max_path_length * od),
        actions: Vec::with_capacity(max_path_length * ad),
        rewards: Vec::with_capacity(max_path_length),
        final_observation: Vec::new(),
        terminated: false,
        truncated: false,
    };
    let mut noise = Vec::new(); // the path's exploration state (gSDE's held noise matrix)
    for t in 0..max_path_length {
        if !wanted() {
            return Ok(None);
        }
        let action = actor.sample_action_in_path(&obs, t, &mut noise, &mut rng);
        let step = env.step(&action)?;
        path.observations.extend_from_slice(&obs);
        path.actions.extend_from_slice(&action);
        path.rewards.push(step.reward);
        obs = step.observation;
        if step.terminated || step.truncated {
            path.terminated = step.terminated;
            path.truncated = step.truncated && !step.terminated;
            break;
        }
    }
    if !path.terminated && !path.truncated {
        path.truncated = true; // cut by max_path_length
    }
    path.final_observation = obs;
    Ok(Some(path))
}

/// Runs `episodes` episodes with the policy's mean action (no exploration noise), from resets
/// seeded `seed, seed + 1, ...`, and returns each episode's undiscounted return.
///
/// # Errors
/// If the env rejects an action.
pub fn evaluate<E: Env, P: Policy>(
    env: &mut E,
    policy: &P,
    episodes: usize,
    seed: u64,
) -> Result<Vec<f64>> {
    let policy = policy.actor();
    (0..episodes as u64)
        .map(|i| {
            let mut obs = env.reset(Some(seed.wrapping_add(i)));
            let mut total = 0.0;
            loop {
                let step = env.step(&policy.deterministic_action(&obs))?;
                total += step.reward;
                obs = step.observation;
                if step.terminated || step.truncated {
                    return Ok(total);
                }
            }
        })
        .collect()
}
