//! The task-space controller behind `cassie-stand`'s operational-space action space.
//!
//! The policy asks for seven accelerations: the x and z accelerations of the left foot, the
//! right foot and the robot's centre of mass, and the pelvis pitch acceleration. This
//! controller turns them into the six sagittal motor torques with the robot's rigid-body model
//! (MuJoCo's mass matrix and Jacobians), solved with nalgebra.
//!
//! # Control law
//! With `M` the joint-space mass matrix, `h = qfrc_bias - qfrc_passive` (Coriolis, gravity,
//! springs and dampers), `S` the selection of the six motor joints and `C` the Jacobian of
//! every constraint the controller treats as rigid, the constrained dynamics are
//!
//! ```text
//! M qdd + h = S^T tau + C^T lambda,    C qdd = 0
//! =>  qdd = N (S^T tau - h),   N = M^-1 - M^-1 C^T (C M^-1 C^T)^-1 C M^-1
//! ```
//!
//! `C` stacks the four closed-chain `connect` constraints of the legs, the hip roll and yaw
//! joints (held by the env's stiff servo), the shin and heel springs (rigid for the
//! controller, as in Cassie's model-based controllers: their ~30 Hz modes are faster than a
//! torque held for 5 ms can follow), a planted foot for every foot that touches the ground
//! (x, z and pitch of its foot-mid site held: flat on the ground; with only point contacts the
//! foot could roll about one point and its commands would fight the centre of mass), and, on
//! a test rig that holds the pelvis, the three pelvis joints. The held joints' rows are unit
//! rows (`qdd_k = 0`); rather than carried in `C`, they are eliminated exactly: the system is
//! solved in the remaining free joints, with the free block of `M` (dense, by Cholesky) and
//! the free columns of the other constraints, and the held joints' rows of `N` are zero.
//! The task accelerations are then affine in the torques, `xdd = G tau + b` with
//! `G = J N S^T` and `b = -J N h + Jdot qdot` (`J`: the 7 task Jacobian rows; `Jdot qdot` by
//! differencing `J` over the last control step). The torques minimise
//!
//! ```text
//! sum_i w_i (G tau + b - xdd_cmd)_i^2 + w_p |qdd_m(tau) - qdd_posture|^2 + mu |tau|^2
//! ```
//!
//! a weighted least-squares fit of the commanded accelerations, plus a weak joint-space PD
//! posture term (`qdd_posture = kp (q_stand - q) - kd qdot` on the motor joints) that settles
//! the directions no task constrains, such as a planted foot's commands or a swinging foot's
//! pitch. A planted foot cannot accelerate, so its rows of `G` vanish and its commands cost
//! nothing; in the air the centre of mass follows gravity whatever the torques. The torques
//! are divided by the gears and clipped to the control ranges.
//!
//! The controller runs at the policy's 200 Hz and its torques are held for the 10 physics
//! steps; contacts are treated as bilateral (the controller may ask the ground to pull, in
//! which case the foot lifts and the physics, not the model, decides).

use std::sync::Arc;

use mujoco_rs::mujoco_c::{mj_jac, mj_jacSite};
use mujoco_rs::prelude::*;
use nalgebra::{DMatrix, DVector};
use rl_core::{Result, RlError};

type Data = MjData<Arc<MjModel>>;

/// Scale from a policy action in [-1, 1] to the commanded acceleration, per component:
/// left foot x, z; right foot x, z (m/s^2); centre of mass x, z (m/s^2); pelvis pitch
/// (rad/s^2).
pub const OPERATIONAL_SPACE_SCALE: [f64; 7] = [5.0, 5.0, 5.0, 5.0, 2.0, 2.0, 5.0];

/// Gains and weights of the [`OperationalSpaceController`].
///
/// ```
/// # #[cfg(feature = "mujoco")] {
/// let gains = rl_envs::cassie::OperationalSpaceGains::default();
/// assert_eq!(gains.task_weights[0], 1.0);
/// # }
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct OperationalSpaceGains {
    /// Weight of each task row (feet x, z, centre of mass x, z, pitch): where tasks conflict
    /// (a swinging foot against the centre of mass) the feet win.
    pub task_weights: [f64; 7],
    /// Posture stiffness (1/s^2) toward the standing joint angles.
    pub posture_kp: f64,
    /// Posture damping (1/s).
    pub posture_kd: f64,
    /// Weight of the posture rows against the task rows.
    pub posture_weight: f64,
    /// Torque regularisation, relative to the mean diagonal of `G^T W G`.
    pub torque_damping: f64,
}

impl Default for OperationalSpaceGains {
    fn default() -> Self {
        Self {
            task_weights: [1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1],
            posture_kp: 100.0,
            posture_kd: 20.0,
            posture_weight: 1e-3,
            torque_damping: 1e-6,
        }
    }
}

/// A `connect` equality constraint: two anchors, one on each body, kept together.
#[derive(Clone, Copy, Debug)]
struct Connect {
    bodies: [usize; 2],
    anchors: [[f64; 3]; 2],
}

/// The model indices the controller needs, in the env's motor order.
#[derive(Clone, Debug)]
pub(crate) struct ControllerIndices {
    /// Degrees of freedom of the six sagittal motors (hip pitch, knee, foot; left then right).
    pub motor_dofs: [usize; 6],
    /// Joint positions of those motors.
    pub motor_qpos: [usize; 6],
    /// Degrees of freedom the controller treats as rigid: the hip roll and yaw joints (held
    /// by the env's servo) and the leaf springs (shin, heel).
    pub locked_dofs: Vec<usize>,
    /// The foot-mid sites (left, right).
    pub foot_sites: [usize; 2],
    /// The foot bodies (left, right): one that touches the ground is planted.
    pub foot_bodies: [usize; 2],
    /// The pelvis: its subtree is the whole robot.
    pub pelvis: usize,
}

/// Turns commanded task-space accelerations into motor torques (see the module docs).
#[derive(Clone, Debug)]
pub struct OperationalSpaceController {
    gains: OperationalSpaceGains,
    indices: ControllerIndices,
    connects: Vec<Connect>,
    posture: [f64; 6],
    nv: usize,
    /// The joints the dynamics are solved in, without and with the pelvis held.
    free: [FreeJoints; 2],
    /// The task Jacobian and the time at which it was taken, for `Jdot qdot`.
    previous: Option<(f64, DMatrix<f64>)>,
    /// MuJoCo's outputs, reused from call to call.
    scratch: Scratch,
}

/// Buffers for what MuJoCo writes (Jacobians: 3 x nv each, row-major; the dense mass
/// matrix) and the constraint rows, reused from one control step to the next.
#[derive(Clone, Debug)]
struct Scratch {
    anchors: [Vec<f64>; 2],
    feet: [[Vec<f64>; 2]; 2],
    com: Vec<f64>,
    rows: Vec<f64>,
    full_mass: Vec<f64>,
}

impl Scratch {
    fn new(nv: usize) -> Self {
        let jacobian = || vec![0.0; 3 * nv];
        Self {
            anchors: [jacobian(), jacobian()],
            feet: [[jacobian(), jacobian()], [jacobian(), jacobian()]],
            com: jacobian(),
            rows: Vec::with_capacity(32 * nv),
            full_mass: vec![0.0; nv * nv],
        }
    }
}

/// The translational Jacobian of `point` (world frame) on `body`, into `jacp` (3 x nv).
fn point_jacobian(data: &Data, point: &[f64; 3], body: usize, jacp: &mut [f64]) {
    assert_eq!(jacp.len(), 3 * data.model().ffi().nv as usize);
    assert!(body < data.model().ffi().nbody as usize);
    // SAFETY: `jacp` holds the 3 nv values mj_jac writes (it writes nothing through the null
    // rotation pointer) and `body` is one of the model's bodies.
    unsafe {
        mj_jac(
            data.model().ffi(),
            data.ffi(),
            jacp.as_mut_ptr(),
            std::ptr::null_mut(),
            point,
            body as i32,
        );
    }
}

/// The translational and rotational Jacobians of `site` into `jac` (3 x nv each).
fn site_jacobian(data: &Data, site: usize, jac: &mut [Vec<f64>; 2]) {
    let nv = data.model().ffi().nv as usize;
    assert!(jac.iter().all(|j| j.len() == 3 * nv));
    assert!(site < data.model().ffi().nsite as usize);
    let [jacp, jacr] = jac;
    // SAFETY: both buffers hold the 3 nv values mj_jacSite writes; `site` is the model's.
    unsafe {
        mj_jacSite(
            data.model().ffi(),
            data.ffi(),
            jacp.as_mut_ptr(),
            jacr.as_mut_ptr(),
            site as i32,
        );
    }
}

/// The degrees of freedom the controller solves the dynamics in: all but the ones it holds
/// fixed (qdd = 0: the locked joints and springs, and on a rig the pelvis). Their constraint
/// rows would be unit rows; they are eliminated instead.
#[derive(Clone, Debug)]
struct FreeJoints {
    dofs: Vec<usize>,
    /// Where each motor's dof is in `dofs`.
    motor_columns: [usize; 6],
}

impl FreeJoints {
    fn new(nv: usize, indices: &ControllerIndices, pelvis_held: bool) -> Self {
        let held = |k: &usize| indices.locked_dofs.contains(k) || (pelvis_held && *k < 3);
        let dofs: Vec<usize> = (0..nv).filter(|k| !held(k)).collect();
        let motor_columns = indices.motor_dofs.map(|m| {
            dofs.iter()
                .position(|&d| d == m)
                .expect("the motors are not held")
        });
        Self {
            dofs,
            motor_columns,
        }
    }
}

impl OperationalSpaceController {
    /// A controller for `model`; its posture is zero until [`set_posture`](Self::set_posture).
    pub(crate) fn new(
        model: &MjModel,
        indices: ControllerIndices,
        gains: OperationalSpaceGains,
    ) -> Self {
        let connects = (0..model.ffi().neq as usize)
            .filter(|&e| model.eq_type()[e] == MjtEq::mjEQ_CONNECT)
            .map(|e| {
                let d = model.eq_data()[e];
                Connect {
                    bodies: [model.eq_obj1id()[e] as usize, model.eq_obj2id()[e] as usize],
                    anchors: [[d[0], d[1], d[2]], [d[3], d[4], d[5]]],
                }
            })
            .collect();
        let nv = model.ffi().nv as usize;
        Self {
            gains,
            free: [false, true].map(|held| FreeJoints::new(nv, &indices, held)),
            indices,
            connects,
            posture: [0.0; 6],
            nv,
            previous: None,
            scratch: Scratch::new(nv),
        }
    }

    /// The controller's gains.
    pub fn gains(&self) -> &OperationalSpaceGains {
        &self.gains
    }

    /// The posture term's targets: the motor joints' angles in `qpos`.
    pub(crate) fn set_posture(&mut self, qpos: &[f64]) {
        self.posture = self.indices.motor_qpos.map(|i| qpos[i]);
    }

    /// Forgets the previous task Jacobian (call at every reset).
    pub fn reset(&mut self) {
        self.previous = None;
    }

    /// Motor torques (N m, before gears and clipping; left hip pitch, knee, foot, then the
    /// right) that realise `command` (see [`OPERATIONAL_SPACE_SCALE`] for its order) in the
    /// current state. `pelvis_held` adds the three pelvis joints to the rigid constraints.
    ///
    /// # Errors
    /// [`RlError::NonFinite`] if the mass matrix or the constraint inertia is not positive
    /// definite (a diverged state).
    pub fn torques(
        &mut self,
        data: &mut Data,
        command: &[f64; 7],
        pelvis_held: bool,
    ) -> Result<[f64; 6]> {
        let singular = |what: &str| RlError::NonFinite {
            what: format!("operational-space controller: {what} is not positive definite"),
        };
        let (nv, idx) = (self.nv, &self.indices);

        let h = DVector::from_iterator(
            nv,
            data.qfrc_bias()
                .iter()
                .zip(data.qfrc_passive())
                .map(|(b, p)| b - p),
        );

        let free = &self.free[usize::from(pelvis_held)];
        let nf = free.dofs.len();

        // The other rigid constraints C.
        let scratch = &mut self.scratch;
        let rows = &mut scratch.rows;
        rows.clear();
        for c in &self.connects {
            // World positions of the anchors: body position + rotation x local anchor.
            let p: [[f64; 3]; 2] = std::array::from_fn(|s| {
                let (x, r) = (data.xpos()[c.bodies[s]], data.xmat()[c.bodies[s]]);
                let a = c.anchors[s];
                std::array::from_fn(|i| {
                    x[i] + r[3 * i] * a[0] + r[3 * i + 1] * a[1] + r[3 * i + 2] * a[2]
                })
            });
            let [j1, j2] = &mut scratch.anchors;
            point_jacobian(data, &p[0], c.bodies[0], j1);
            point_jacobian(data, &p[1], c.bodies[1], j2);
            rows.extend(j1.iter().zip(j2.iter()).map(|(a, b)| a - b));
        }
        // The feet's site Jacobians (translation, rotation): task rows, and constraint rows
        // for a foot that touches the ground, which is planted flat (x, z and pitch held).
        for (site, jac) in idx.foot_sites.iter().zip(&mut scratch.feet) {
            site_jacobian(data, *site, jac);
        }
        let feet = &scratch.feet;
        let geom_body = data.model().geom_bodyid();
        for (f, [jacp, jacr]) in feet.iter().enumerate() {
            let touching = data.contact().iter().any(|con| {
                con.geom
                    .iter()
                    .any(|&g| geom_body[g as usize] as usize == idx.foot_bodies[f])
            });
            if touching {
                rows.extend_from_slice(&jacp[..nv]);
                rows.extend_from_slice(&jacp[2 * nv..]);
                rows.extend_from_slice(&jacr[nv..2 * nv]);
            }
        }
        let m = rows.len() / nv;

        // Task Jacobian J: feet (x, z), centre of mass (x, z), pelvis pitch.
        let mut task = DMatrix::zeros(7, nv);
        for (f, [jacp, _]) in feet.iter().enumerate() {
            for k in 0..nv {
                task[(2 * f, k)] = jacp[k];
                task[(2 * f + 1, k)] = jacp[2 * nv + k];
            }
        }
        let com = &mut scratch.com;
        data.jac_subtree_com_into(idx.pelvis, com);
        for k in 0..nv {
            task[(4, k)] = com[k];
            task[(5, k)] = com[2 * nv + k];
        }
        task[(6, 2)] = 1.0;

        // In the free joints F: N = M^-1 - M^-1 C^T (C M^-1 C^T + eps I)^-1 C M^-1 with M the
        // free block of the mass matrix and C the constraints' free columns (eps: in case rows
        // are redundant); the held joints do not move, so their rows of N are zero. Only
        // N R^T is needed, for R = the 7 task rows and the 6 motor joints' unit rows: N is
        // symmetric, so its columns give the rows R N. With M = L L^T, A = L^-1 C^T and
        // B = L^-1 R^T: N R^T = L^-T (B - A (A^T A + eps I)^-1 A^T B).
        let full_mass = &mut scratch.full_mass;
        data.full_m(full_mass)
            .map_err(|e| RlError::Dimension(format!("operational-space controller: {e:?}")))?;
        let dofs = &free.dofs;
        let mass = DMatrix::from_fn(nf, nf, |r, c| full_mass[dofs[r] * nv + dofs[c]]);
        let mass = mass.cholesky().ok_or_else(|| singular("the mass matrix"))?;
        let mut rhs = DMatrix::zeros(nf, m + 13);
        for (c, &dof) in dofs.iter().enumerate() {
            for r in 0..m {
                rhs[(c, r)] = rows[r * nv + dof];
            }
            for r in 0..7 {
                rhs[(c, m + r)] = task[(r, dof)];
            }
        }
        for (motor, &c) in free.motor_columns.iter().enumerate() {
            rhs[(c, m + 7 + motor)] = 1.0;
        }
        substitute_mut(mass.l_dirty(), &mut rhs, Substitution::Forward);
        if rhs.as_slice().iter().any(|x| !x.is_finite()) {
            return Err(singular("the mass matrix"));
        }
        let (a, b) = (rhs.columns(0, m), rhs.columns(m, 13));
        // (nalgebra's `tr_mul` runs dot products one entry at a time; a transposed copy and
        // a product are several times faster here.)
        let a_t = a.transpose();
        let mut phi = &a_t * a;
        let eps = 1e-9 * phi.diagonal().mean().max(1e-12);
        for i in 0..m {
            phi[(i, i)] += eps;
        }
        let phi = phi
            .cholesky()
            .ok_or_else(|| singular("the constraint inertia"))?;
        let mut t = &a_t * b;
        substitute_mut(phi.l_dirty(), &mut t, Substitution::Both);
        let mut n_rt_free = b - a * t;
        substitute_mut(mass.l_dirty(), &mut n_rt_free, Substitution::Backward);
        let mut n_rt = DMatrix::zeros(nv, 13);
        for (r, &dof) in dofs.iter().enumerate() {
            n_rt.row_mut(dof).copy_from(&n_rt_free.row(r));
        }
        let rnh = n_rt.tr_mul(&h);

        // Task map G = J N S^T, offset b = -J N h + Jdot qdot.
        let qvel = DVector::from_column_slice(data.qvel());
        let time = data.time();
        let jdot_qdot = match &self.previous {
            Some((t0, j0)) if time > *t0 => (&task - j0) * &qvel / (time - t0),
            _ => DVector::zeros(7),
        };
        self.previous = Some((time, task));
        let g = DMatrix::from_fn(7, 6, |r, c| n_rt[(idx.motor_dofs[c], r)]);
        let residual = DVector::from_fn(7, |r, _| command[r] + rnh[r] - jdot_qdot[r]);

        // Posture rows: qdd of the motor joints.
        let q = data.qpos();
        let p = DMatrix::from_fn(6, 6, |r, c| n_rt[(idx.motor_dofs[c], 7 + r)]);
        let posture_residual = DVector::from_fn(6, |r, _| {
            let (qi, vi) = (q[idx.motor_qpos[r]], qvel[idx.motor_dofs[r]]);
            self.gains.posture_kp * (self.posture[r] - qi) - self.gains.posture_kd * vi + rnh[7 + r]
        });

        // Normal equations of the weighted, damped least-squares problem.
        let w = DMatrix::from_diagonal(&DVector::from_column_slice(&self.gains.task_weights));
        let gtw = g.transpose() * &w;
        let mut lhs = &gtw * &g;
        let wp = self.gains.posture_weight;
        lhs += wp * p.transpose() * &p;
        let mu = self.gains.torque_damping * lhs.diagonal().mean().max(1e-12);
        for i in 0..6 {
            lhs[(i, i)] += mu;
        }
        let rhs = &gtw * &residual + wp * p.transpose() * posture_residual;
        let tau = lhs
            .cholesky()
            .ok_or_else(|| singular("the task-space normal matrix"))?
            .solve(&rhs);
        if tau.iter().any(|t| !t.is_finite()) {
            return Err(singular("the task-space solve"));
        }
        Ok(std::array::from_fn(|i| tau[i]))
    }
}

/// Which triangular systems [`substitute_mut`] solves, for `L` lower triangular.
#[derive(Clone, Copy, PartialEq)]
enum Substitution {
    /// `L y = b`.
    Forward,
    /// `L^T x = b`.
    Backward,
    /// `L L^T x = b` (both, forward first): a Cholesky solve.
    Both,
}

/// Solves `which` system for every column of `b` in place, `L` the lower triangle of `l`
/// (as nalgebra's `Cholesky::l_dirty` holds it). nalgebra's own solves go one column after
/// another with short strided loops, which made them most of the controller's time; this
/// applies each step to all columns at once, with the CPU's widest vectors.
fn substitute_mut(l: &DMatrix<f64>, b: &mut DMatrix<f64>, which: Substitution) {
    let (n, k) = b.shape();
    // Row-major, each row padded with zero columns to whole vectors of 8 (zero columns stay
    // zero and touch no other column), so that a row's values are contiguous.
    let width = k.div_ceil(8) * 8;
    let mut x = vec![0.0; n * width];
    for (c, values) in b.as_slice().chunks_exact(n.max(1)).enumerate() {
        for (x, &v) in x[c..].iter_mut().step_by(width).zip(values) {
            *x = v;
        }
    }
    let (forward, backward) = (
        which != Substitution::Backward,
        which != Substitution::Forward,
    );
    let job = Substitutions {
        l: l.as_slice(),
        n,
        width,
        forward,
        backward,
    };
    job.run(&mut x);
    for (c, values) in b.as_mut_slice().chunks_exact_mut(n.max(1)).enumerate() {
        for (v, &x) in values.iter_mut().zip(x[c..].iter().step_by(width)) {
            *v = x;
        }
    }
}

/// The substitutions of [`substitute_mut`] on a row-major `x` of `n` rows of `width`, `l`
/// the factor (column-major, `n x n`).
struct Substitutions<'a> {
    l: &'a [f64],
    n: usize,
    width: usize,
    forward: bool,
    backward: bool,
}

impl Substitutions<'_> {
    /// Runs them with the CPU's widest vectors. Products, differences and quotients only,
    /// never fused, so every path gives the same values.
    fn run(&self, x: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports the features the function is compiled for.
            return unsafe { self.run_avx512(x) };
        }
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") {
            // SAFETY: as above.
            return unsafe { self.run_avx2(x) };
        }
        self.run_portable(x);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_avx512(&self, x: &mut [f64]) {
        self.run_portable(x);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&self, x: &mut [f64]) {
        self.run_portable(x);
    }

    #[inline(always)]
    fn run_portable(&self, x: &mut [f64]) {
        let (l, n, width) = (self.l, self.n, self.width);
        // Column i of L (column-major, n x n), from the diagonal down.
        let column = |i: usize| &l[i * n + i..(i + 1) * n];
        // L y = b, top down: y_i = b_i / L_ii, then b_j -= y_i L_ji below.
        for i in (0..n).filter(|_| self.forward) {
            let (diagonal, below_diagonal) = column(i).split_first().expect("a square factor");
            let (above, below) = x.split_at_mut((i + 1) * width);
            let row = &mut above[i * width..];
            row.iter_mut().for_each(|v| *v /= diagonal);
            for (target, &factor) in below.chunks_exact_mut(width).zip(below_diagonal) {
                for (t, &v) in target.iter_mut().zip(row.iter()) {
                    *t -= v * factor;
                }
            }
        }
        // L^T x = y, bottom up: x_i = (y_i - sum_j L_ji x_j) / L_ii over j > i.
        let mut dot = vec![0.0; width];
        for i in (0..n).rev().filter(|_| self.backward) {
            let (diagonal, below_diagonal) = column(i).split_first().expect("a square factor");
            let (head, rest) = x.split_at_mut((i + 1) * width);
            dot.iter_mut().for_each(|d| *d = 0.0);
            for (row, &factor) in rest.chunks_exact(width).zip(below_diagonal) {
                for (d, &v) in dot.iter_mut().zip(row) {
                    *d += factor * v;
                }
            }
            for (v, &d) in head[i * width..].iter_mut().zip(&dot) {
                *v = (*v - d) / diagonal;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_substitutions_solve_their_systems() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [1, 2, 7, 8, 9, 21, 26] {
            for k in [1, 5, 13, 27] {
                let a = DMatrix::from_fn(n, n + 3, |_, _| rng.random_range(-1.0..1.0));
                let spd = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
                let b = DMatrix::from_fn(n, k, |_, _| rng.random_range(-10.0..10.0));
                let cholesky = spd.clone().cholesky().expect("positive definite");
                let l = cholesky.l();
                for (which, system) in [
                    (Substitution::Forward, l.clone()),
                    (Substitution::Backward, l.transpose()),
                    (Substitution::Both, spd.clone()),
                ] {
                    let mut x = b.clone();
                    substitute_mut(cholesky.l_dirty(), &mut x, which);
                    let residual = (&system * &x - &b).abs().max();
                    assert!(
                        residual < 1e-9,
                        "{n} x {n}, {k} columns: residual {residual:e}"
                    );
                }
            }
        }
    }
}
