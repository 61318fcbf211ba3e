//! Paths (episodes or their pieces) and batches of them.

use burn::prelude::*;

use crate::tensor::matrix;
use crate::{Result, error::ensure_finite};

/// One trajectory: `len()` transitions, row-major observations and actions.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// Observations `s_0 .. s_{T-1}`, `T * observation_dim` values.
    pub observations: Vec<f32>,
    /// Actions as sampled (before the env clips them), `T * action_dim` values.
    pub actions: Vec<f32>,
    /// Rewards `r_0 .. r_{T-1}`.
    pub rewards: Vec<f64>,
    /// The observation after the last action, `s_T`: bootstrapped from when truncated.
    pub final_observation: Vec<f32>,
    /// The path ended in a terminal state (value of `s_T` is zero).
    pub terminated: bool,
    /// The path was cut by a time limit (the env's or the sampler's `max_path_length`):
    /// `s_T` still has a value.
    pub truncated: bool,
}

impl Path {
    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether the path has no transitions.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Sum of rewards.
    pub fn undiscounted_return(&self) -> f64 {
        self.rewards.iter().sum()
    }

    /// Observation `t` (`t == len()` gives the final observation).
    pub fn observation(&self, t: usize) -> &[f32] {
        let d = self.final_observation.len();
        if t == self.len() {
            &self.final_observation
        } else {
            &self.observations[t * d..(t + 1) * d]
        }
    }
}

/// The paths of one iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// The paths, in the order they were started.
    pub paths: Vec<Path>,
    /// Observation length.
    pub observation_dim: usize,
    /// Action length.
    pub action_dim: usize,
}

impl Batch {
    /// Total number of transitions.
    pub fn num_steps(&self) -> usize {
        self.paths.iter().map(Path::len).sum()
    }

    /// All observations stacked, `[num_steps, observation_dim]`.
    pub fn observations(&self, device: &Device) -> Tensor<2> {
        let data: Vec<f32> = self
            .paths
            .iter()
            .flat_map(|p| p.observations.iter().copied())
            .collect();
        matrix(&data, self.num_steps(), self.observation_dim, device)
    }

    /// All actions stacked, `[num_steps, action_dim]`.
    pub fn actions(&self, device: &Device) -> Tensor<2> {
        let data: Vec<f32> = self
            .paths
            .iter()
            .flat_map(|p| p.actions.iter().copied())
            .collect();
        matrix(&data, self.num_steps(), self.action_dim, device)
    }

    /// Every path's undiscounted return.
    pub fn returns(&self) -> Vec<f64> {
        self.paths.iter().map(Path::undiscounted_return).collect()
    }

    /// Rejects a batch holding NaN or infinity in rewards, observations or actions: such a
    /// batch would make the update non-finite.
    ///
    /// # Errors
    /// [`crate::RlError::NonFinite`] naming the path and the field.
    pub fn ensure_finite(&self) -> Result<()> {
        for (i, p) in self.paths.iter().enumerate() {
            ensure_finite(p.rewards.iter().copied(), &format!("rewards of path {i}"))?;
            ensure_finite(
                p.observations.iter().copied(),
                &format!("observations of path {i}"),
            )?;
            ensure_finite(
                p.final_observation.iter().copied(),
                &format!("final observation of path {i}"),
            )?;
            ensure_finite(p.actions.iter().copied(), &format!("actions of path {i}"))?;
        }
        Ok(())
    }
}
