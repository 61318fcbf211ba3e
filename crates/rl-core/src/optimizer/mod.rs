//! Optimizers in rllab's sense: what turns a batch and a loss into new parameters.

mod conjugate_gradient;
mod first_order;

pub use conjugate_gradient::{
    ConjugateGradientConfig, ConjugateGradientOptimizer, ConstrainedProblem, LineSearchReport,
    conjugate_gradient,
};
pub use first_order::FirstOrderOptimizer;
