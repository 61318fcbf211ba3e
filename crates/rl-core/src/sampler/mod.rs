//! Samplers: collect batches of paths from envs with a policy.

mod path;
mod serial;

pub use path::{Batch, Path};
pub use serial::SerialSampler;

use crate::{Env, Policy, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Collects at least `batch_size` transitions per call, in paths of at most
/// `max_path_length` steps (rllab's semantics: the last path is finished, not cut).
///
/// Path `k` of a sampler's life (counting from 0 across calls) is a pure function of the
/// sampler's seed, `k` and the policy: its env reset seed and action noise come from
/// [`path_seed`]. A parallel sampler that runs paths on several workers and orders them by `k`
/// therefore returns the very batch a serial one does, for any thread count.
pub trait Sampler {
    /// Collects a batch with `policy` (use a plain-device copy, `policy.valid()`, for speed).
    ///
    /// # Errors
    /// If the env rejects an action (e.g. the policy produced NaN).
    fn obtain_samples<P: Policy>(&mut self, policy: &P, batch_size: usize) -> Result<Batch>;

    /// The longest path this sampler collects.
    fn max_path_length(&self) -> usize;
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
/// actions from `policy` with noise seeded from `seed` too. The building block of every sampler.
///
/// # Errors
/// If the env rejects an action.
pub fn rollout<E: Env, P: Policy>(
    env: &mut E,
    policy: &P,
    max_path_length: usize,
    seed: u64,
) -> Result<Path> {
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
    for _ in 0..max_path_length {
        let action = policy.sample_action(&obs, &mut rng);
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
    Ok(path)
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
