//! Position-only forward kinematics of one serial chain, for sampling fingertip workspaces fast.
//!
//! A [`FingerChain`] is the path of joints from the root (H) to one link, compiled like the full
//! [`crate::KinematicProgram`] but keeping only that path, with its own compact DOF numbering:
//! entry `k` of the slice passed to [`FingerChain::tip_position`] is the position of
//! `chain.dofs()[k]` (chain order, root first). It needs no `KinematicsData`, allocates nothing
//! and is `Sync`, so one chain can be shared by all threads of a parallel sampler. For the orchard
//! hand a fingertip costs a few tens of ns (see `benches/kinematics.rs`).
//!
//! ```ignore
//! let chain = FingerChain::for_finger(&model, model.finger(FingerRole::Index).unwrap())?;
//! let lim = chain.limits();                  // one JointLimits per chain DOF
//! let tip_h = chain.tip_position(&[0.1, 0.2, 0.3, 0.4]); // Point3 in H, m
//! ```

use nalgebra::Point3;
use orchard_model::{DofId, Finger, HandModel, JointLimits, JointVector, LinkId};

use crate::error::{check_finite, check_link, KinematicsError};
use crate::forward::{qrot, step_pose, Quat};
use crate::program::{KinematicProgram, Step};
use crate::sincos::{sin_cos, sin_cos_batch};

/// Chains up to this many DOFs evaluate their sines in one batch on the stack.
const MAX_BATCH: usize = 16;

/// The compiled path from H to a point on a link; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct FingerChain {
    /// Path steps, root first; `dof` is re-numbered into the chain's DOF slice.
    steps: Vec<Step>,
    dofs: Vec<DofId>,
    /// Half-angle factor per chain DOF.
    half_scale: Vec<f64>,
    limits: Vec<JointLimits>,
    link: LinkId,
    point: [f64; 3],
}

impl FingerChain {
    /// The chain from H to the point `point_link` (m, in the frame of `link`).
    ///
    /// Errors: unknown link, non-finite point.
    pub fn new(
        model: &HandModel,
        link: LinkId,
        point_link: Point3<f64>,
    ) -> Result<Self, KinematicsError> {
        check_link("FingerChain link", link, model)?;
        check_finite("FingerChain point", point_link.coords.as_slice())?;
        let program = KinematicProgram::new(model);
        let path = model.joint_path(link);
        let mut steps = Vec::with_capacity(path.len());
        let mut dofs = Vec::new();
        for j in path {
            let mut s = program.steps[j.0];
            if let Some(d) = model.joints()[j.0].dof {
                s.dof = dofs.len();
                dofs.push(d);
            }
            steps.push(s);
        }
        let limits = dofs.iter().map(|d| model.dof_joint(*d).limits).collect();
        let half_scale = dofs.iter().map(|d| program.dof_half_scale[d.0]).collect();
        Ok(Self {
            steps,
            dofs,
            half_scale,
            limits,
            link,
            point: [point_link.x, point_link.y, point_link.z],
        })
    }

    /// The chain to a finger's tip link origin (the fingertip point).
    pub fn for_finger(model: &HandModel, finger: &Finger) -> Result<Self, KinematicsError> {
        Self::new(model, finger.tip_link, Point3::origin())
    }

    /// The DOFs of the chain, root first: entry `k` of a chain configuration drives `dofs()[k]`.
    pub fn dofs(&self) -> &[DofId] {
        &self.dofs
    }

    /// Joint limits of the chain's DOFs, in chain order.
    pub fn limits(&self) -> &[JointLimits] {
        &self.limits
    }

    /// The link the point is attached to.
    pub fn link(&self) -> LinkId {
        self.link
    }

    /// Position in H (m) of the chain's point for chain joint positions `q_chain`
    /// (`q_chain.len() == dofs().len()`, chain order).
    ///
    /// # Panics
    /// If `q_chain` is shorter than the chain's DOF count.
    #[inline]
    pub fn tip_position(&self, q_chain: &[f64]) -> Point3<f64> {
        let n = self.dofs.len();
        assert!(q_chain.len() >= n, "chain joint vector length");
        let (mut s, mut c) = ([0.0; MAX_BATCH], [1.0; MAX_BATCH]);
        let batched = n <= MAX_BATCH;
        if batched {
            sin_cos_batch(&q_chain[..n], &self.half_scale, &mut s[..n], &mut c[..n]);
        }
        let mut qp: Quat = [1.0, 0.0, 0.0, 0.0];
        let mut tp = [0.0; 3];
        for step in &self.steps {
            let (qj, sj, cj) = if step.dof == usize::MAX {
                (0.0, 0.0, 1.0)
            } else if batched {
                (q_chain[step.dof], s[step.dof], c[step.dof])
            } else {
                let qj = q_chain[step.dof];
                let (sj, cj) = sin_cos(qj * self.half_scale[step.dof]);
                (qj, sj, cj)
            };
            (qp, tp) = step_pose(step, qp, tp, qj, sj, cj);
        }
        let r = qrot(qp, self.point);
        Point3::new(tp[0] + r[0], tp[1] + r[1], tp[2] + r[2])
    }

    /// Like [`FingerChain::tip_position`], reading the chain's DOFs from a full joint vector.
    pub fn tip_position_full(&self, q: &JointVector) -> Point3<f64> {
        let mut buf = [0.0; 32];
        if self.dofs.len() <= buf.len() {
            for (k, d) in self.dofs.iter().enumerate() {
                buf[k] = q[d.0];
            }
            self.tip_position(&buf[..self.dofs.len()])
        } else {
            let v: Vec<f64> = self.dofs.iter().map(|d| q[d.0]).collect();
            self.tip_position(&v)
        }
    }
}
