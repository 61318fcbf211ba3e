//! Box spaces: the observation and action spaces of continuous-control envs.

use rand::Rng;
use serde::{Deserialize, Serialize};

/// A box in R^n with per-coordinate bounds (possibly infinite), as in Gymnasium's `Box`.
///
/// ```
/// use rl_core::BoxSpace;
/// let space = BoxSpace::symmetric(2, 2.0);
/// assert_eq!(space.dim(), 2);
/// assert_eq!(space.clip(&[3.0, -0.5]), vec![2.0, -0.5]);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f32>,
    /// Upper bounds.
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// A box with the given bounds.
    ///
    /// # Panics
    /// If the bounds differ in length or `low > high` somewhere: a box is built by env authors
    /// from constants, so a wrong one is a programming error.
    pub fn new(low: Vec<f32>, high: Vec<f32>) -> Self {
        assert_eq!(low.len(), high.len(), "BoxSpace bounds differ in length");
        assert!(
            low.iter().zip(&high).all(|(l, h)| l <= h),
            "BoxSpace low > high"
        );
        Self { low, high }
    }

    /// The box `[-bound, bound]^dim`.
    pub fn symmetric(dim: usize, bound: f32) -> Self {
        Self::new(vec![-bound; dim], vec![bound; dim])
    }

    /// The unbounded space R^dim.
    pub fn unbounded(dim: usize) -> Self {
        Self::symmetric(dim, f32::INFINITY)
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.low.len()
    }

    /// Whether `x` lies in the box (and has the right length).
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.low.iter().zip(&self.high))
                .all(|(v, (l, h))| *v >= *l && *v <= *h)
    }

    /// `x` clipped coordinate-wise into the box. NaN stays NaN: callers reject it first.
    pub fn clip(&self, x: &[f32]) -> Vec<f32> {
        x.iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(v, (l, h))| v.clamp(*l, *h))
            .collect()
    }

    /// A uniform sample; unbounded coordinates are sampled from [-1, 1].
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Vec<f32> {
        self.low
            .iter()
            .zip(&self.high)
            .map(|(l, h)| {
                let (l, h) = if l.is_finite() && h.is_finite() {
                    (*l, *h)
                } else {
                    (-1.0, 1.0)
                };
                if l == h { l } else { rng.random_range(l..=h) }
            })
            .collect()
    }
}
