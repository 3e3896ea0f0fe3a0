//! Numerical inverse kinematics over actuator variables: bounded Levenberg-Marquardt with
//! deterministic multi-start.
//!
//! The unknowns are actuator positions `u` (so coupled joints, like the orchard hand's index/ring
//! swing, stay coupled), optionally only a subset of them (the others stay at the seed). Each task
//! contributes a 3-vector residual in H: `target_h - p` for [`IkTask::Position`], `p_b - p_a` for
//! [`IkTask::Coincide`]. One iteration solves `(J^T J + lambda I) du = J^T r` with
//! `J = d(residual)/du` from the geometric joint Jacobians mapped through the coupling
//! (`J_u = J_q A`), then projects `u + du` onto the actuator bounds ([`ActuatorBounds`]: actuator
//! limits intersected with the joint limits mapped back through each drive). Variables that sit on
//! a bound and whose gradient points outward are frozen for that iteration (a projected active
//! set), so the solver converges to a constrained minimum on the boundary. `lambda` starts at
//! `initial_damping * max diag(J^T J)`, shrinks by 3 after a step that lowers the cost and grows
//! by 4 after one that does not.
//!
//! Starts: the seed (clamped into the bounds), then `extra_starts` points of the `R_d` Kronecker
//! sequence inside the bounds of the free actuators (an unbounded actuator uses seed ± pi). The solver
//! stops at the first start that converges; otherwise it reports the best one as
//! [`IkStatus::Unreachable`], whose residual is the distance to the reachable set found (for one
//! [`IkTask::Position`], the distance from the target to the nearest reachable point, if that
//! minimum was found from one of the starts).

use nalgebra::Point3;
use orchard_model::{ActuatorId, ActuatorVector, HandModel, JointLimits, JointVector, LinkId};
use serde::Serialize;

use crate::error::{check_finite, check_len, check_link, KinematicsError};
use crate::forward::KinematicsData;
use crate::jacobian::compute_joint_jacobians;

/// One inverse-kinematics goal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum IkTask {
    /// A point on a link (m, link frame) goes to a target in H (m).
    Position {
        link: LinkId,
        point: Point3<f64>,
        target_h: Point3<f64>,
    },
    /// Two points on two links coincide (e.g. thumb tip on a finger landmark). Points in their
    /// links' frames, m.
    Coincide {
        link_a: LinkId,
        point_a: Point3<f64>,
        link_b: LinkId,
        point_b: Point3<f64>,
    },
}

impl IkTask {
    /// After FK: `(link, p_h, goal_h, goal_link)`, the task's moving point `p_h` on `link` and
    /// the point it must reach, both in H; `goal_link` is the link the goal moves with
    /// (`Coincide`), `None` for a fixed target (`Position`). The residual is `goal_h - p_h`.
    fn points_h(
        &self,
        data: &KinematicsData,
    ) -> (LinkId, Point3<f64>, Point3<f64>, Option<LinkId>) {
        match *self {
            IkTask::Position {
                link,
                point,
                target_h,
            } => (link, data.hand_from_link[link.0] * point, target_h, None),
            IkTask::Coincide {
                link_a,
                point_a,
                link_b,
                point_b,
            } => (
                link_a,
                data.hand_from_link[link_a.0] * point_a,
                data.hand_from_link[link_b.0] * point_b,
                Some(link_b),
            ),
        }
    }
}

/// Solver settings. `Default` gives all actuators free, tolerance 1e-7 m, 100 iterations per start
/// and 8 extra starts.
#[derive(Clone, Debug, PartialEq)]
pub struct IkOptions {
    /// The actuators the solver may move; `None` for all. Others stay at the seed.
    pub free_actuators: Option<Vec<ActuatorId>>,
    /// Converged when the stacked residual norm is at most this, m.
    pub tolerance: f64,
    /// Iteration budget per start.
    pub max_iterations: usize,
    /// Number of quasi-random starts tried after the seed.
    pub extra_starts: usize,
    /// Initial damping relative to the largest diagonal entry of `J^T J`.
    pub initial_damping: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            free_actuators: None,
            tolerance: 1e-7,
            max_iterations: 100,
            extra_starts: 8,
            initial_damping: 1e-3,
        }
    }
}

/// Outcome of a solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IkStatus {
    /// The residual norm is within the tolerance.
    Converged,
    /// No start converged; `residual` (m) is the best stacked residual norm found.
    Unreachable { residual: f64 },
}

/// Per-task outcome at the returned solution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IkTaskResult {
    /// Residual norm of this task, m.
    pub residual: f64,
    /// Where the task's (first) point ended up, in H, m: the nearest reachable point found.
    pub point_h: Point3<f64>,
    /// For [`IkTask::Coincide`], where the second point ended up, in H, m.
    pub other_point_h: Option<Point3<f64>>,
}

/// The result of [`solve_ik`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IkReport {
    pub status: IkStatus,
    /// Actuator positions of the best solution (within the bounds).
    pub actuator_positions: ActuatorVector,
    /// Joint positions `A u + offset` of the best solution (within the joint limits).
    pub joint_positions: JointVector,
    /// Stacked residual norm, m.
    pub residual: f64,
    /// One entry per task, in task order.
    pub tasks: Vec<IkTaskResult>,
    /// Iterations over all starts.
    pub iterations: usize,
    /// Starts tried (1 = the seed only).
    pub starts_used: usize,
}

/// Per-actuator position bounds: the actuator's own limits intersected with every driven joint's
/// limits mapped back through its drive (`q = r u + o` within `[lo, hi]` gives
/// `u` within `[(lo - o)/r, (hi - o)/r]`, swapped for `r < 0`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorBounds {
    pub limits: Vec<JointLimits>,
}

impl ActuatorBounds {
    /// The bounds of `model`'s actuators.
    ///
    /// Errors: an actuator whose joint limits leave no admissible position.
    pub fn from_model(model: &HandModel) -> Result<Self, KinematicsError> {
        let limits = orchard_model::feasible_actuator_ranges(model).map_err(|e| {
            KinematicsError::InvalidArgument {
                what: "actuator bounds".into(),
                message: e.to_string(),
            }
        })?;
        Ok(Self { limits })
    }

    /// `u` clamped into the bounds.
    pub fn clamp(&self, u: &mut ActuatorVector) {
        for (x, l) in u.as_mut_slice().iter_mut().zip(&self.limits) {
            *x = l.clamp(*x);
        }
    }
}

/// Solves `tasks` over the actuators from `seed`; see the [module docs](self).
///
/// Errors: no task, unknown link or actuator, `seed` of the wrong length, non-finite seed,
/// point or target, non-positive tolerance. Not reaching the tasks is an
/// [`IkStatus::Unreachable`] report, not an error.
pub fn solve_ik(
    model: &HandModel,
    data: &mut KinematicsData,
    tasks: &[IkTask],
    seed: &ActuatorVector,
    options: &IkOptions,
) -> Result<IkReport, KinematicsError> {
    validate(model, tasks, seed, options)?;
    let bounds = ActuatorBounds::from_model(model)?;
    let free: Vec<usize> = match &options.free_actuators {
        Some(f) => {
            let mut v: Vec<usize> = f.iter().map(|a| a.0).collect();
            v.sort_unstable();
            v.dedup();
            v
        }
        None => (0..model.actuator_count()).collect(),
    };
    let mut solver = Solver::new(model, tasks, &free, &bounds);
    let mut u0 = seed.clone();
    bounds.clamp(&mut u0);

    let mut best: Option<(f64, ActuatorVector)> = None;
    let mut iterations = 0;
    let mut starts_used = 0;
    let alphas = kronecker_alphas(free.len());
    for start in 0..=options.extra_starts {
        let mut u = u0.clone();
        if start > 0 {
            for (k, &a) in free.iter().enumerate() {
                let l = bounds.limits[a];
                let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
                    (l.lower, l.upper)
                } else {
                    (
                        (u0[a] - std::f64::consts::PI).max(l.lower),
                        (u0[a] + std::f64::consts::PI).min(l.upper),
                    )
                };
                let x = (0.5 + start as f64 * alphas[k]).fract();
                u[a] = lo + (hi - lo) * x;
            }
        }
        starts_used += 1;
        let (res, its) = solver.run(model, data, &mut u, options);
        iterations += its;
        if best.as_ref().is_none_or(|(r, _)| res < *r) {
            best = Some((res, u));
        }
        if res <= options.tolerance {
            break;
        }
    }
    let (residual, u) = best.expect("at least one start");
    let q = model.joints_from_actuators(&u);
    compute_joint_jacobians(model, data, &q);
    let task_results = tasks
        .iter()
        .map(|t| {
            let (_, p, goal, goal_link) = t.points_h(data);
            IkTaskResult {
                residual: (goal - p).norm(),
                point_h: p,
                other_point_h: goal_link.map(|_| goal),
            }
        })
        .collect();
    let status = if residual <= options.tolerance {
        IkStatus::Converged
    } else {
        IkStatus::Unreachable { residual }
    };
    Ok(IkReport {
        status,
        actuator_positions: u,
        joint_positions: q,
        residual,
        tasks: task_results,
        iterations,
        starts_used,
    })
}

fn validate(
    model: &HandModel,
    tasks: &[IkTask],
    seed: &ActuatorVector,
    options: &IkOptions,
) -> Result<(), KinematicsError> {
    if tasks.is_empty() {
        return Err(KinematicsError::InvalidArgument {
            what: "solve_ik tasks".into(),
            message: "no task given".into(),
        });
    }
    check_len(
        "solve_ik seed (actuator vector)",
        model.actuator_count(),
        seed.len(),
    )?;
    check_finite("solve_ik seed", seed.as_slice())?;
    for (i, t) in tasks.iter().enumerate() {
        match t {
            IkTask::Position {
                link,
                point,
                target_h,
            } => {
                check_link(&format!("solve_ik task {i} link"), *link, model)?;
                check_finite(&format!("solve_ik task {i} point"), point.coords.as_slice())?;
                check_finite(
                    &format!("solve_ik task {i} target_h"),
                    target_h.coords.as_slice(),
                )?;
            }
            IkTask::Coincide {
                link_a,
                point_a,
                link_b,
                point_b,
            } => {
                check_link(&format!("solve_ik task {i} link_a"), *link_a, model)?;
                check_link(&format!("solve_ik task {i} link_b"), *link_b, model)?;
                check_finite(
                    &format!("solve_ik task {i} point_a"),
                    point_a.coords.as_slice(),
                )?;
                check_finite(
                    &format!("solve_ik task {i} point_b"),
                    point_b.coords.as_slice(),
                )?;
            }
        }
    }
    if let Some(f) = &options.free_actuators {
        for a in f {
            if a.0 >= model.actuator_count() {
                return Err(KinematicsError::UnknownActuator {
                    what: "solve_ik free_actuators".into(),
                    actuator: a.0,
                    actuator_count: model.actuator_count(),
                });
            }
        }
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(KinematicsError::InvalidArgument {
            what: "solve_ik tolerance".into(),
            message: format!("must be finite and > 0, got {}", options.tolerance),
        });
    }
    if !(options.initial_damping.is_finite() && options.initial_damping > 0.0) {
        return Err(KinematicsError::InvalidArgument {
            what: "solve_ik initial_damping".into(),
            message: format!("must be finite and > 0, got {}", options.initial_damping),
        });
    }
    Ok(())
}

/// The additive recurrence ("R_d" Kronecker sequence, Roberts 2018) for `d` dimensions: point `k`
/// is `frac(0.5 + k alpha_j)` with `alpha_j = phi_d^-(j+1)` and `phi_d` the real root of
/// `x^(d+1) = x + 1`. Unlike Halton, every coordinate is well spread from the first few points
/// on, whatever the dimension.
fn kronecker_alphas(d: usize) -> Vec<f64> {
    let mut phi: f64 = 2.0;
    for _ in 0..60 {
        // Newton on f(x) = x^(d+1) - x - 1.
        let f = phi.powi(d as i32 + 1) - phi - 1.0;
        let df = (d as f64 + 1.0) * phi.powi(d as i32) - 1.0;
        phi -= f / df;
    }
    (0..d).map(|j| phi.powi(-(j as i32 + 1)).fract()).collect()
}

/// Reusable buffers of one solve.
struct Solver<'a> {
    tasks: &'a [IkTask],
    free: &'a [usize],
    bounds: &'a ActuatorBounds,
    /// For each DOF: (free index, drive ratio) if its actuator is free.
    dof_free: Vec<Option<(usize, f64)>>,
    m: usize,
    n: usize,
    /// Residual (m).
    r: Vec<f64>,
    /// d(residual)/du_free, row-major m x n.
    jac: Vec<f64>,
    a: Vec<f64>,
    g: Vec<f64>,
    du: Vec<f64>,
    q: JointVector,
}

impl<'a> Solver<'a> {
    fn new(
        model: &HandModel,
        tasks: &'a [IkTask],
        free: &'a [usize],
        bounds: &'a ActuatorBounds,
    ) -> Self {
        let mut free_index = vec![None; model.actuator_count()];
        for (k, &a) in free.iter().enumerate() {
            free_index[a] = Some(k);
        }
        let dof_free = model
            .coupling()
            .drives
            .iter()
            .map(|d| free_index[d.actuator.0].map(|k| (k, d.ratio)))
            .collect();
        let m = 3 * tasks.len();
        let n = free.len();
        Self {
            tasks,
            free,
            bounds,
            dof_free,
            m,
            n,
            r: vec![0.0; m],
            jac: vec![0.0; m * n],
            a: vec![0.0; n * n],
            g: vec![0.0; n],
            du: vec![0.0; n],
            q: model.zero_joints(),
        }
    }

    /// Residual at `u` (FK + joint Jacobians); fills `r` and, if `with_jacobian`, `jac`.
    /// Returns the residual norm.
    fn evaluate(
        &mut self,
        model: &HandModel,
        data: &mut KinematicsData,
        u: &ActuatorVector,
        with_jacobian: bool,
    ) -> f64 {
        for (i, d) in model.coupling().drives.iter().enumerate() {
            self.q[i] = d.ratio * u[d.actuator.0] + d.offset;
        }
        compute_joint_jacobians(model, data, &self.q);
        if with_jacobian {
            self.jac.iter_mut().for_each(|x| *x = 0.0);
        }
        for (ti, task) in self.tasks.iter().enumerate() {
            let row = 3 * ti;
            let (link, p, goal, goal_link) = task.points_h(data);
            self.r[row..row + 3].copy_from_slice((goal - p).as_slice());
            if with_jacobian {
                self.add_point_jacobian(data, link, &p, row, 1.0);
                if let Some(goal_link) = goal_link {
                    self.add_point_jacobian(data, goal_link, &goal, row, -1.0);
                }
            }
        }
        self.r.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// Adds `sign * d p / d u_free` (linear rows) of the point `p_h` on `link` to rows
    /// `row..row+3` of `jac`.
    fn add_point_jacobian(
        &mut self,
        data: &KinematicsData,
        link: LinkId,
        p: &Point3<f64>,
        row: usize,
        sign: f64,
    ) {
        let n = self.n;
        for &dof in data.program.ancestor_dofs(link.0) {
            let Some((k, ratio)) = self.dof_free[dof] else {
                continue;
            };
            let s = data.joint_jacobians.column(dof);
            let v = [
                s[0] + s[4] * p.z - s[5] * p.y,
                s[1] + s[5] * p.x - s[3] * p.z,
                s[2] + s[3] * p.y - s[4] * p.x,
            ];
            for (c, vc) in v.iter().enumerate() {
                self.jac[(row + c) * n + k] += sign * ratio * vc;
            }
        }
    }

    /// Levenberg-Marquardt from `u` (updated in place). Returns (residual norm, iterations).
    fn run(
        &mut self,
        model: &HandModel,
        data: &mut KinematicsData,
        u: &mut ActuatorVector,
        options: &IkOptions,
    ) -> (f64, usize) {
        let (m, n) = (self.m, self.n);
        let mut res = self.evaluate(model, data, u, true);
        if n == 0 {
            return (res, 0);
        }
        let mut lambda = -1.0;
        let mut trial = u.clone();
        let mut frozen = vec![false; n];
        let mut iterations = 0;
        while iterations < options.max_iterations && res > options.tolerance {
            iterations += 1;
            // Gradient direction g = J^T r and normal matrix J^T J.
            let mut max_diag: f64 = 0.0;
            for i in 0..n {
                let mut gi = 0.0;
                for k in 0..m {
                    gi += self.jac[k * n + i] * self.r[k];
                }
                self.g[i] = gi;
                for j in 0..=i {
                    let mut s = 0.0;
                    for k in 0..m {
                        s += self.jac[k * n + i] * self.jac[k * n + j];
                    }
                    self.a[i * n + j] = s;
                    self.a[j * n + i] = s;
                }
                max_diag = max_diag.max(self.a[i * n + i]);
            }
            if max_diag <= 0.0 {
                break; // no free actuator moves any task point
            }
            if lambda < 0.0 {
                lambda = options.initial_damping * max_diag;
            }
            // Active set: on a bound with the descent direction pointing outward.
            let mut any_free = false;
            for (i, &a) in self.free.iter().enumerate() {
                let l = self.bounds.limits[a];
                let span = 1e-12 * (1.0 + u[a].abs());
                frozen[i] = (u[a] <= l.lower + span && self.g[i] < 0.0)
                    || (u[a] >= l.upper - span && self.g[i] > 0.0);
                any_free |= !frozen[i];
            }
            let proj_grad: f64 = (0..n)
                .filter(|&i| !frozen[i])
                .map(|i| self.g[i] * self.g[i])
                .sum::<f64>()
                .sqrt();
            if !any_free || proj_grad <= 1e-15 * max_diag.sqrt().max(1e-300) * res.max(1e-300) {
                break; // constrained stationary point
            }
            // Damped step on the free set.
            let mut accepted = false;
            while !accepted {
                if !self.solve_damped(lambda, &frozen) {
                    lambda *= 4.0;
                    if lambda > 1e12 * max_diag {
                        return (res, iterations);
                    }
                    continue;
                }
                trial.as_mut_slice().copy_from_slice(u.as_slice());
                for (i, &a) in self.free.iter().enumerate() {
                    trial[a] = self.bounds.limits[a].clamp(u[a] + self.du[i]);
                }
                let step: f64 = self
                    .free
                    .iter()
                    .map(|&a| (trial[a] - u[a]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let new_res = self.evaluate(model, data, &trial, false);
                if new_res < res {
                    accepted = true;
                    u.as_mut_slice().copy_from_slice(trial.as_slice());
                    let old = res;
                    res = self.evaluate(model, data, u, true);
                    lambda = (lambda / 3.0).max(1e-15 * max_diag);
                    if res > options.tolerance && (old - res) <= 1e-14 * old && step <= 1e-13 {
                        return (res, iterations);
                    }
                } else {
                    lambda *= 4.0;
                    if lambda > 1e12 * max_diag || step <= 1e-15 {
                        // Restore r and J at u for the caller's bookkeeping.
                        let r = self.evaluate(model, data, u, true);
                        return (r, iterations);
                    }
                    iterations += 1;
                    if iterations >= options.max_iterations {
                        let r = self.evaluate(model, data, u, true);
                        return (r, iterations);
                    }
                }
            }
        }
        (res, iterations)
    }

    /// Solves `(A + lambda I) du = g` on the non-frozen variables (Cholesky); frozen ones get 0.
    /// Returns false if the damped matrix is not positive definite.
    fn solve_damped(&mut self, lambda: f64, frozen: &[bool]) -> bool {
        let n = self.n;
        let idx: Vec<usize> = (0..n).filter(|&i| !frozen[i]).collect();
        let k = idx.len();
        let mut l = vec![0.0; k * k];
        for (ii, &i) in idx.iter().enumerate() {
            for (jj, &j) in idx.iter().enumerate().take(ii + 1) {
                let mut s = self.a[i * n + j] + if ii == jj { lambda } else { 0.0 };
                for p in 0..jj {
                    s -= l[ii * k + p] * l[jj * k + p];
                }
                if ii == jj {
                    if s <= 0.0 || !s.is_finite() {
                        return false;
                    }
                    l[ii * k + ii] = s.sqrt();
                } else {
                    l[ii * k + jj] = s / l[jj * k + jj];
                }
            }
        }
        let mut y = vec![0.0; k];
        for ii in 0..k {
            let mut s = self.g[idx[ii]];
            for p in 0..ii {
                s -= l[ii * k + p] * y[p];
            }
            y[ii] = s / l[ii * k + ii];
        }
        for ii in (0..k).rev() {
            let mut s = y[ii];
            for p in ii + 1..k {
                s -= l[p * k + ii] * y[p];
            }
            y[ii] = s / l[ii * k + ii];
        }
        self.du.iter_mut().for_each(|x| *x = 0.0);
        for (ii, &i) in idx.iter().enumerate() {
            self.du[i] = y[ii];
        }
        true
    }
}
