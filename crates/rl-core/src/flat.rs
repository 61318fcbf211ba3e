//! Flat parameter vectors for any burn [`Module`]: what second-order optimizers work on.
//!
//! The order is the module's field order, each tensor row-major. Reading and writing round-trip
//! exactly (up to the dtype of the tensors).

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::prelude::*;
use burn::tensor::{Gradients, TensorData};

use crate::tensor::to_vec_f64;
use crate::{Result, RlError};

/// All float parameters of `module`, concatenated.
///
/// ```
/// use burn::module::Param;
/// use burn::prelude::*;
/// let device = rl_core::tensor::cpu_device();
/// let p: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([1.0, 2.0], &device));
/// assert_eq!(rl_core::flat::flat_params(&p), vec![1.0, 2.0]);
/// ```
pub fn flat_params<M: Module>(module: &M) -> Vec<f64> {
    struct Collect(Vec<f64>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.extend(to_vec_f64(param.val()));
        }
    }
    let mut c = Collect(Vec::with_capacity(module.num_params()));
    module.visit(&mut c);
    c.0
}

/// The gradient of every float parameter of `module` in `grads`, concatenated in the order of
/// [`flat_params`]; parameters the loss does not depend on get zeros.
pub fn flat_gradient<M: Module>(module: &M, grads: &Gradients) -> Vec<f64> {
    struct Collect<'a>(Vec<f64>, &'a Gradients);
    impl ModuleVisitor for Collect<'_> {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let value = param.val();
            match value.grad(self.1) {
                Some(g) => self.0.extend(to_vec_f64(g)),
                None => self
                    .0
                    .extend(std::iter::repeat_n(0.0, value.shape().num_elements())),
            }
        }
    }
    let mut c = Collect(Vec::with_capacity(module.num_params()), grads);
    module.visit(&mut c);
    c.0
}

/// `module` with its float parameters replaced by `params` (same order as [`flat_params`]).
/// Parameter ids and require-grad flags are kept, so optimizer state stays attached.
///
/// # Errors
/// [`RlError::Dimension`] if `params` has the wrong length; [`RlError::NonFinite`] if it holds
/// NaN or infinity (the module is never given non-finite values).
pub fn with_flat_params<M: Module>(module: M, params: &[f64]) -> Result<M> {
    let expected = module.num_params();
    if params.len() != expected {
        return Err(RlError::Dimension(format!(
            "flat parameter vector has {} values, the module has {expected}",
            params.len()
        )));
    }
    crate::error::ensure_finite(params.iter().copied(), "flat parameter vector")?;
    struct Write<'a> {
        params: &'a [f64],
        offset: usize,
    }
    impl ModuleMapper for Write<'_> {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let (id, tensor, _) = param.consume();
            let shape = tensor.shape();
            let n = shape.num_elements();
            let device = tensor.device();
            let require_grad = tensor.is_require_grad();
            let values = self.params[self.offset..self.offset + n].to_vec();
            self.offset += n;
            let new = Tensor::<D>::from_data(TensorData::new(values, shape), &device)
                .set_require_grad(require_grad);
            Param::initialized(id, new)
        }
    }
    Ok(module.map(&mut Write { params, offset: 0 }))
}

/// The ids of `module`'s float parameters, in the order of [`flat_params`]. burn's optimizers
/// key their per-parameter state by these ids, so a checkpoint of an optimizer's state keeps
/// them beside the parameters (see [`with_param_ids`]).
///
/// ```
/// use burn::module::Param;
/// use burn::prelude::*;
/// let device = rl_core::tensor::cpu_device();
/// let p: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([1.0, 2.0], &device));
/// assert_eq!(rl_core::flat::param_ids(&p), vec![p.id.val()]);
/// ```
pub fn param_ids<M: Module>(module: &M) -> Vec<u64> {
    struct Collect(Vec<u64>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0.push(param.id.val());
        }
    }
    let mut c = Collect(Vec::new());
    module.visit(&mut c);
    c.0
}

/// `module` with its float parameters' ids set to `ids` (order of [`param_ids`]), values and
/// require-grad flags kept: a restored module then matches the optimizer state saved with
/// the original.
///
/// # Errors
/// [`RlError::Dimension`] if `ids` does not have one id per float parameter.
pub fn with_param_ids<M: Module>(module: M, ids: &[u64]) -> Result<M> {
    let expected = param_ids(&module).len();
    if ids.len() != expected {
        return Err(RlError::Dimension(format!(
            "{} parameter ids for a module with {expected} parameters",
            ids.len()
        )));
    }
    struct Rename<'a>(&'a [u64], usize);
    impl ModuleMapper for Rename<'_> {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let (_, tensor, _) = param.consume();
            let id = burn::module::ParamId::from(self.0[self.1]);
            self.1 += 1;
            Param::initialized(id, tensor)
        }
    }
    Ok(module.map(&mut Rename(ids, 0)))
}

/// A module's trained state for a checkpoint: its flat parameters and their ids.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleState {
    /// [`flat_params`].
    pub parameters: Vec<f64>,
    /// [`param_ids`].
    pub param_ids: Vec<u64>,
}

impl ModuleState {
    /// The state of `module`.
    pub fn of<M: Module>(module: &M) -> Self {
        Self {
            parameters: flat_params(module),
            param_ids: param_ids(module),
        }
    }

    /// `module` (of the same architecture) with this state's parameters and ids.
    ///
    /// ```
    /// use burn::module::Param;
    /// use burn::prelude::*;
    /// use rl_core::flat::{ModuleState, flat_params};
    /// let device = rl_core::tensor::cpu_device();
    /// let a: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([1.0, 2.0], &device));
    /// let b: Param<Tensor<1>> = Param::from_tensor(Tensor::from_floats([0.0, 0.0], &device));
    /// let b = ModuleState::of(&a).apply(b).unwrap();
    /// assert_eq!((flat_params(&b), b.id), (vec![1.0, 2.0], a.id));
    /// ```
    ///
    /// # Errors
    /// If the parameter or id count does not fit, or a parameter is not finite.
    pub fn apply<M: Module>(&self, module: M) -> Result<M> {
        with_param_ids(with_flat_params(module, &self.parameters)?, &self.param_ids)
    }
}
