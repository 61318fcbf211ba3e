//! rllab's `LinearFeatureBaseline`.

use nalgebra::{DMatrix, DVector};

use super::Baseline;
use crate::resume::{Resumable, decode, encode, ensure};
use crate::sampler::{Batch, Path};
use crate::{Result, RlError, error::ensure_finite};

/// Ridge regression of the value on `[o, o^2, t/100, (t/100)^2, (t/100)^3, 1]`, with the
/// observation clipped to `[-10, 10]` and the ridge coefficient raised tenfold (up to five
/// times) until the solution is finite, exactly as rllab does.
///
/// ```
/// use rl_core::{Baseline, LinearFeatureBaseline};
/// let b = LinearFeatureBaseline::new(3);
/// assert_eq!(b.feature_dim(), 2 * 3 + 4);
/// ```
#[derive(Clone, Debug)]
pub struct LinearFeatureBaseline {
    observation_dim: usize,
    reg_coeff: f64,
    coefficients: Option<DVector<f64>>,
}

impl LinearFeatureBaseline {
    /// An unfitted baseline (predicting zero) for observations of length `observation_dim`.
    pub fn new(observation_dim: usize) -> Self {
        Self {
            observation_dim,
            reg_coeff: 1e-5,
            coefficients: None,
        }
    }

    /// Length of the feature vector.
    pub fn feature_dim(&self) -> usize {
        2 * self.observation_dim + 4
    }

    /// The fitted coefficients, if any.
    pub fn coefficients(&self) -> Option<&DVector<f64>> {
        self.coefficients.as_ref()
    }

    /// The feature vector of observation `obs` at time step `t`.
    pub fn features(&self, obs: &[f32], t: usize) -> Vec<f64> {
        let o = obs.iter().map(|&x| (x as f64).clamp(-10.0, 10.0));
        let al = t as f64 / 100.0;
        o.clone()
            .chain(o.map(|x| x * x))
            .chain([al, al * al, al * al * al, 1.0])
            .collect()
    }

    /// The design matrix of a set of paths (one row per transition).
    pub fn design_matrix(&self, paths: &[Path]) -> DMatrix<f64> {
        let rows: usize = paths.iter().map(Path::len).sum();
        let mut x = DMatrix::zeros(rows, self.feature_dim());
        let mut r = 0;
        for path in paths {
            for t in 0..path.len() {
                for (c, f) in self
                    .features(path.observation(t), t)
                    .into_iter()
                    .enumerate()
                {
                    x[(r, c)] = f;
                }
                r += 1;
            }
        }
        x
    }
}

impl Baseline for LinearFeatureBaseline {
    fn predict(&self, path: &Path) -> Vec<f64> {
        match &self.coefficients {
            None => vec![0.0; path.len() + 1],
            Some(w) => (0..=path.len())
                .map(|t| {
                    self.features(path.observation(t), t)
                        .iter()
                        .zip(w.iter())
                        .map(|(f, w)| f * w)
                        .sum()
                })
                .collect(),
        }
    }

    fn fit(&mut self, batch: &Batch, targets: &[Vec<f64>]) -> Result<()> {
        ensure_finite(targets.iter().flatten().copied(), "baseline targets")?;
        let x = self.design_matrix(&batch.paths);
        let y = DVector::from_iterator(x.nrows(), targets.iter().flatten().copied());
        let xtx = x.transpose() * &x;
        let xty = x.transpose() * y;
        let mut reg = self.reg_coeff;
        for _ in 0..5 {
            let a = &xtx + DMatrix::identity(xtx.nrows(), xtx.ncols()) * reg;
            if let Some(w) = a
                .lu()
                .solve(&xty)
                .filter(|w| w.iter().all(|v| v.is_finite()))
            {
                self.coefficients = Some(w);
                return Ok(());
            }
            reg *= 10.0;
        }
        Err(RlError::NonFinite {
            what: "linear baseline fit (singular even with ridge 1e-1)".into(),
        })
    }
}

/// The state of a [`LinearFeatureBaseline`]: its last fit.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct LinearFeatureState {
    observation_dim: usize,
    coefficients: Option<Vec<f64>>,
}

impl Resumable for LinearFeatureBaseline {
    fn state(&self) -> Result<serde_json::Value> {
        encode(
            &LinearFeatureState {
                observation_dim: self.observation_dim,
                coefficients: self
                    .coefficients
                    .as_ref()
                    .map(|w| w.iter().copied().collect()),
            },
            "linear feature baseline",
        )
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        let state: LinearFeatureState = decode(state, "linear feature baseline")?;
        ensure(state.observation_dim == self.observation_dim, || {
            format!(
                "linear feature baseline: saved for {} observations, this one has {}",
                state.observation_dim, self.observation_dim
            )
        })?;
        if let Some(w) = &state.coefficients {
            ensure(w.len() == self.feature_dim(), || {
                format!(
                    "linear feature baseline: {} coefficients for {} features",
                    w.len(),
                    self.feature_dim()
                )
            })?;
            ensure_finite(w.iter().copied(), "the saved linear baseline coefficients")?;
        }
        self.coefficients = state.coefficients.map(DVector::from_vec);
        Ok(())
    }
}
