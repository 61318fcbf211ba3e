//! TRPO's optimizer: a conjugate-gradient step scaled to a trust region, then a backtracking
//! line search that keeps the constraint.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::{Result, RlError};

/// Solves `A x = b` for symmetric positive-definite `A`, given only `v -> A v`, in at most
/// `iterations` steps (stops early once `|r|^2 < residual_tol`). Returns `x`.
///
/// ```
/// use nalgebra::{dmatrix, dvector};
/// let a = dmatrix![4.0, 1.0; 1.0, 3.0];
/// let b = dvector![1.0, 2.0];
/// let x = rl_core::optimizer::conjugate_gradient(|v| &a * v, &b, 10, 1e-12);
/// assert!((&a * &x - &b).norm() < 1e-9);
/// ```
pub fn conjugate_gradient<F>(
    mut a_times: F,
    b: &DVector<f64>,
    iterations: usize,
    residual_tol: f64,
) -> DVector<f64>
where
    F: FnMut(&DVector<f64>) -> DVector<f64>,
{
    let mut x = DVector::zeros(b.len());
    let mut r = b.clone();
    let mut p = b.clone();
    let mut r_dot_r = r.dot(&r);
    for _ in 0..iterations {
        if r_dot_r < residual_tol {
            break;
        }
        let z = a_times(&p);
        let alpha = r_dot_r / p.dot(&z);
        x.axpy(alpha, &p, 1.0);
        r.axpy(-alpha, &z, 1.0);
        let new_r_dot_r = r.dot(&r);
        p = &r + &p * (new_r_dot_r / r_dot_r);
        r_dot_r = new_r_dot_r;
    }
    x
}

/// A problem for [`ConjugateGradientOptimizer`]: minimise a loss subject to a constraint
/// `c(theta) <= delta`, where `c` is locally quadratic with Hessian `H` at the current point
/// (TRPO: the surrogate loss and the mean KL from the old policy).
pub trait ConstrainedProblem {
    /// The current parameters.
    fn parameters(&self) -> Vec<f64>;
    /// Moves to `params`. May project them onto a valid set; the loss and constraint are then
    /// evaluated at the projected point.
    ///
    /// # Errors
    /// On a wrong length or non-finite values.
    fn set_parameters(&mut self, params: &[f64]) -> Result<()>;
    /// The loss and its gradient at the current parameters.
    fn loss_and_gradient(&mut self) -> (f64, Vec<f64>);
    /// The loss and the constraint value at the current parameters.
    fn loss_and_constraint(&mut self) -> (f64, f64);
    /// `H v`, the constraint's Hessian at the starting point times `v`.
    fn constraint_hessian_product(&mut self, v: &[f64]) -> Vec<f64>;
}

/// Settings of [`ConjugateGradientOptimizer`] (defaults: rllab's, with garage's damping).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConjugateGradientConfig {
    /// Conjugate-gradient iterations.
    pub cg_iterations: usize,
    /// Damping added to the Hessian: `(H + damping I) x = g`.
    pub damping: f64,
    /// Each backtrack multiplies the step by this factor.
    pub backtrack_ratio: f64,
    /// Number of step sizes tried.
    pub max_backtracks: usize,
}

impl Default for ConjugateGradientConfig {
    fn default() -> Self {
        Self {
            cg_iterations: 10,
            damping: 1e-5,
            backtrack_ratio: 0.8,
            max_backtracks: 15,
        }
    }
}

/// What one [`ConjugateGradientOptimizer::optimize`] call did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineSearchReport {
    /// Loss at the starting point.
    pub loss_before: f64,
    /// Loss at the end point (the start when the step was rejected).
    pub loss_after: f64,
    /// Constraint at the end point (0 when rejected: the start is the old policy).
    pub constraint_after: f64,
    /// Step sizes tried.
    pub steps_tried: usize,
    /// Whether a step was accepted; if not, the parameters are exactly the starting ones.
    pub accepted: bool,
}

/// The step of TRPO (Schulman et al. 2015, appendix C): solve `H x = g` by conjugate gradient,
/// scale `x` so the quadratic model of the constraint equals `delta`, then shrink the step until
/// the loss improves **and** the constraint holds exactly; if no step qualifies, restore the
/// starting parameters (rllab does not; garage and Stable-Baselines do).
///
/// ```
/// use rl_core::{ConjugateGradientOptimizer, ConstrainedProblem};
/// /// Minimise x0 + x1 subject to |x|^2 / 2 <= delta.
/// struct P(Vec<f64>);
/// impl ConstrainedProblem for P {
///     fn parameters(&self) -> Vec<f64> { self.0.clone() }
///     fn set_parameters(&mut self, p: &[f64]) -> rl_core::Result<()> { self.0 = p.to_vec(); Ok(()) }
///     fn loss_and_gradient(&mut self) -> (f64, Vec<f64>) { (self.0[0] + self.0[1], vec![1.0, 1.0]) }
///     fn loss_and_constraint(&mut self) -> (f64, f64) {
///         (self.0[0] + self.0[1], 0.5 * (self.0[0].powi(2) + self.0[1].powi(2)))
///     }
///     fn constraint_hessian_product(&mut self, v: &[f64]) -> Vec<f64> { v.to_vec() }
/// }
/// let mut p = P(vec![0.0, 0.0]);
/// let report = ConjugateGradientOptimizer::default().optimize(&mut p, 0.01).unwrap();
/// assert!(report.accepted && report.constraint_after <= 0.01);
/// assert!(p.0[0] < 0.0);
/// ```
#[derive(Clone, Debug, Default)]
pub struct ConjugateGradientOptimizer {
    /// Settings.
    pub config: ConjugateGradientConfig,
}

impl ConjugateGradientOptimizer {
    /// An optimizer with the given settings.
    pub fn new(config: ConjugateGradientConfig) -> Self {
        Self { config }
    }

    /// One constrained step on `problem` with trust-region radius `max_constraint`.
    ///
    /// # Errors
    /// [`RlError::NonFinite`] when the gradient or the search direction is not finite; the
    /// parameters are then unchanged.
    pub fn optimize<P: ConstrainedProblem>(
        &self,
        problem: &mut P,
        max_constraint: f64,
    ) -> Result<LineSearchReport> {
        let c = &self.config;
        let start = DVector::from_vec(problem.parameters());
        let (loss_before, gradient) = problem.loss_and_gradient();
        let gradient = DVector::from_vec(gradient);
        if !loss_before.is_finite() || gradient.iter().any(|g| !g.is_finite()) {
            return Err(RlError::NonFinite {
                what: "loss or gradient of the TRPO surrogate".into(),
            });
        }
        let mut damped_hvp = |v: &DVector<f64>| {
            DVector::from_vec(problem.constraint_hessian_product(v.as_slice())) + v * c.damping
        };
        let direction = conjugate_gradient(&mut damped_hvp, &gradient, c.cg_iterations, 1e-10);
        let curvature = direction.dot(&damped_hvp(&direction));
        let scale = (2.0 * max_constraint / (curvature + 1e-8)).sqrt();
        let full_step = direction * scale;
        if full_step.iter().any(|x| !x.is_finite()) {
            return Err(RlError::NonFinite {
                what: "conjugate-gradient search direction".into(),
            });
        }
        let mut report = LineSearchReport {
            loss_before,
            loss_after: loss_before,
            constraint_after: 0.0,
            steps_tried: 0,
            accepted: false,
        };
        for k in 0..c.max_backtracks {
            let candidate = &start - &full_step * c.backtrack_ratio.powi(k as i32);
            problem.set_parameters(candidate.as_slice())?;
            let (loss, constraint) = problem.loss_and_constraint();
            report.steps_tried = k + 1;
            if loss.is_finite()
                && constraint.is_finite()
                && loss < loss_before
                && constraint <= max_constraint
            {
                report.loss_after = loss;
                report.constraint_after = constraint;
                report.accepted = true;
                return Ok(report);
            }
        }
        problem.set_parameters(start.as_slice())?;
        Ok(report)
    }
}

/// The conjugate-gradient optimizer keeps nothing between updates.
impl crate::resume::Resumable for ConjugateGradientOptimizer {
    fn state(&self) -> Result<serde_json::Value> {
        Ok(serde_json::Value::Null)
    }

    fn restore(&mut self, state: &serde_json::Value) -> Result<()> {
        crate::resume::restore_stateless(state, "the conjugate-gradient optimizer")
    }
}
