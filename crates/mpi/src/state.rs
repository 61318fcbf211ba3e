//! What rank 0's sampler carries from batch to batch, for run checkpoints: the shape the
//! one-process samplers of `rl-core` save, so a run checkpointed with MPI resumes without it
//! and back.

use rl_core::{Result, RlError};
use serde::Deserialize;

/// The saved state of a sampler with `seed`, paths of at most `max_path_length` steps, and
/// `paths_started` paths started.
///
/// ```
/// let state = rl_mpi::sampler_state(7, 1000, 42);
/// assert_eq!(rl_mpi::restored_paths_started(&state, 7, 1000).unwrap(), 42);
/// // Another seed would not continue the same run.
/// assert!(rl_mpi::restored_paths_started(&state, 8, 1000).is_err());
/// ```
pub fn sampler_state(seed: u64, max_path_length: usize, paths_started: u64) -> serde_json::Value {
    serde_json::json!({
        "seed": seed,
        "max_path_length": max_path_length,
        "paths_started": paths_started,
    })
}

/// The path counter saved in `state`, for a sampler with `seed` and `max_path_length`.
///
/// # Errors
/// If `state` is not a sampler state, or was saved with another seed or path length.
pub fn restored_paths_started(
    state: &serde_json::Value,
    seed: u64,
    max_path_length: usize,
) -> Result<u64> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Saved {
        seed: u64,
        max_path_length: usize,
        paths_started: u64,
    }
    let saved = Saved::deserialize(state)
        .map_err(|e| RlError::InvalidConfig(format!("sampler state: {e}")))?;
    if saved.seed != seed || saved.max_path_length != max_path_length {
        return Err(RlError::InvalidConfig(format!(
            "sampler: saved with seed {} and paths of {} steps, this one has seed {seed} and \
             {max_path_length}",
            saved.seed, saved.max_path_length
        )));
    }
    Ok(saved.paths_started)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_of_other_shapes_are_errors() {
        assert!(restored_paths_started(&serde_json::json!({"seed": 1}), 1, 10).is_err());
        let mut extra = sampler_state(1, 10, 3);
        extra["threads"] = 2.into();
        assert!(restored_paths_started(&extra, 1, 10).is_err());
        assert!(restored_paths_started(&sampler_state(1, 20, 3), 1, 10).is_err());
        assert_eq!(
            restored_paths_started(&sampler_state(1, 10, 3), 1, 10).unwrap(),
            3
        );
    }
}
