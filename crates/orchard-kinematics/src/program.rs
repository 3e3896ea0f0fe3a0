//! The kinematic program: a model's joints compiled once into a flat list of specialised steps.
//!
//! [`KinematicProgram::new`] reads a [`HandModel`] and, for every joint in topological order,
//! stores the parent and child link indices, the DOF index, the joint origin as a unit quaternion
//! plus a translation (flags mark identity rotations and zero translations), and the motion kind
//! specialised by axis: rotation about `±x`, `±y`, `±z` (the sign is folded into the angle), about a
//! general axis, or translation along an axis. Forward kinematics then runs the program without
//! looking at the model's `Isometry3`s or axes again. The program is built by
//! [`crate::KinematicsData::new`] and lives in the data buffer.
//!
//! Models are immutable, so a program compiled from a model stays right for it and its clones:
//! the program records the model's [`HandModel::stamp`], and the check before every FK is one
//! comparison. A data buffer used with another model (a different stamp) falls back to
//! [`KinematicProgram::matches`], which compares the model against the copy the program keeps
//! of what it was compiled from (each joint's kind, origin, parent, child and DOF, each link's
//! parent joint); [`crate::forward_kinematics`] and [`crate::compute_joint_jacobians`] recompile
//! when that differs, so a program never runs on a model it was not compiled from.

use nalgebra::{Isometry3, Vector3};
use orchard_model::{HandModel, JointKind};

/// How a step moves its child relative to the joint frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Motion {
    /// Rotation about the joint frame's x axis by `sign * q`.
    RotX,
    /// Rotation about y by `sign * q`.
    RotY,
    /// Rotation about z by `sign * q`.
    RotZ,
    /// Rotation about a general unit axis by `q`.
    RotAxis,
    /// Translation along a unit axis by `q`.
    Slide,
    /// No motion.
    Fixed,
}

/// One compiled joint.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    pub parent: usize,
    pub child: usize,
    /// DOF index, or `usize::MAX` for fixed joints.
    pub dof: usize,
    pub motion: Motion,
    /// +1 or -1 for axis-aligned rotations (the axis was `-e_k`), else +1.
    pub sign: f64,
    /// Unit motion axis in the joint frame (general rotations and slides; also the signed
    /// `e_k` for axis-aligned ones, used by the Jacobians).
    pub axis: [f64; 3],
    /// Origin rotation (`parent_from_joint`) as a unit quaternion `[w, x, y, z]`.
    pub rot: [f64; 4],
    /// True when `rot` is the identity.
    pub rot_identity: bool,
    /// Origin translation (`parent_from_joint`), m.
    pub trans: [f64; 3],
    /// Which components of `trans` are non-zero, for a cheaper rotation of it.
    pub trans_kind: TransKind,
}

/// Shape of a step's origin translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TransKind {
    Zero,
    /// Only x is non-zero.
    X,
    /// Only y is non-zero.
    Y,
    /// Only z is non-zero.
    Z,
    General,
}

/// A model's joints compiled for fast kinematics; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct KinematicProgram {
    pub(crate) steps: Vec<Step>,
    pub(crate) link_count: usize,
    pub(crate) dof_count: usize,
    /// For each link, the DOFs on its path from the root, root first (flattened).
    pub(crate) ancestor_dofs: Vec<usize>,
    /// Start of each link's range in `ancestor_dofs` (`link_count + 1` entries).
    pub(crate) ancestor_start: Vec<usize>,
    /// For each DOF, the step (joint) that owns it.
    pub(crate) dof_step: Vec<usize>,
    /// For each DOF, the factor giving the half angle of its motion quaternion (`sign / 2`).
    pub(crate) dof_half_scale: Vec<f64>,
    /// What each step was compiled from, for [`KinematicProgram::matches`].
    compiled_from: Vec<JointSource>,
    /// Each link's parent joint when compiled (the ancestor lists come from them).
    link_parents: Vec<Option<orchard_model::JointId>>,
    /// The stamp of the model (or an equal one) the program is known to match.
    pub(crate) stamp: u64,
}

/// The parts of a joint a step is compiled from.
#[derive(Clone, Debug, PartialEq)]
struct JointSource {
    kind: JointKind,
    origin: Isometry3<f64>,
    parent: orchard_model::LinkId,
    child: orchard_model::LinkId,
    dof: Option<orchard_model::DofId>,
}

/// Tolerance for recognising axis-aligned axes and identity rotations.
const ALIGN_TOL: f64 = 1e-14;

impl KinematicProgram {
    /// Compiles `model`.
    pub fn new(model: &HandModel) -> Self {
        let mut steps = Vec::with_capacity(model.joints().len());
        let mut dof_step = vec![0usize; model.dof_count()];
        for (si, joint) in model.joints().iter().enumerate() {
            let (motion, sign, axis) = classify(&joint.kind);
            let dof = joint.dof.map_or(usize::MAX, |d| d.0);
            if dof != usize::MAX {
                dof_step[dof] = si;
            }
            let (rot, rot_identity, trans) = split_origin(&joint.origin);
            let trans_kind = match trans.map(|v| v != 0.0) {
                [false, false, false] => TransKind::Zero,
                [true, false, false] => TransKind::X,
                [false, true, false] => TransKind::Y,
                [false, false, true] => TransKind::Z,
                _ => TransKind::General,
            };
            steps.push(Step {
                parent: joint.parent.0,
                child: joint.child.0,
                dof,
                motion,
                sign,
                axis,
                rot,
                rot_identity,
                trans,
                trans_kind,
            });
        }
        let dof_half_scale = dof_step.iter().map(|&si| 0.5 * steps[si].sign).collect();
        let mut ancestor_dofs = Vec::new();
        let mut ancestor_start = Vec::with_capacity(model.links().len() + 1);
        for l in 0..model.links().len() {
            ancestor_start.push(ancestor_dofs.len());
            ancestor_dofs.extend(
                model
                    .dof_path(orchard_model::LinkId(l))
                    .into_iter()
                    .map(|d| d.0),
            );
        }
        ancestor_start.push(ancestor_dofs.len());
        let compiled_from = model
            .joints()
            .iter()
            .map(|j| JointSource {
                kind: j.kind,
                origin: j.origin,
                parent: j.parent,
                child: j.child,
                dof: j.dof,
            })
            .collect();
        let link_parents = model.links().iter().map(|l| l.parent_joint).collect();
        Self {
            compiled_from,
            link_parents,
            stamp: model.stamp(),
            steps,
            link_count: model.links().len(),
            dof_count: model.dof_count(),
            ancestor_dofs,
            ancestor_start,
            dof_step,
            dof_half_scale,
        }
    }

    /// Number of links the program computes poses for.
    pub fn link_count(&self) -> usize {
        self.link_count
    }

    /// Number of DOFs the program expects.
    pub fn dof_count(&self) -> usize {
        self.dof_count
    }

    /// The DOFs on the path from the root to link `link` (root first).
    pub fn ancestor_dofs(&self, link: usize) -> &[usize] {
        &self.ancestor_dofs[self.ancestor_start[link]..self.ancestor_start[link + 1]]
    }

    /// True when `model` has exactly the joints (kind, axis, origin, parent, child, DOF) and
    /// link parents the program was compiled from: the program computes this model's FK.
    pub fn matches(&self, model: &HandModel) -> bool {
        let joints = model.joints();
        let links = model.links();
        if self.dof_count != model.dof_count()
            || self.compiled_from.len() != joints.len()
            || self.link_parents.len() != links.len()
        {
            return false;
        }
        // Bitwise and branch free over the joints (this runs before every FK): any differing
        // bit of an origin, any other parent, child, DOF or kind makes `diff` non-zero.
        let mut diff = 0u64;
        for (s, j) in self.compiled_from.iter().zip(joints) {
            let (ta, tb) = (&s.origin.translation.vector, &j.origin.translation.vector);
            let (qa, qb) = (&s.origin.rotation.coords, &j.origin.rotation.coords);
            for k in 0..3 {
                diff |= ta[k].to_bits() ^ tb[k].to_bits();
            }
            for k in 0..4 {
                diff |= qa[k].to_bits() ^ qb[k].to_bits();
            }
            diff |= ((s.parent.0 ^ j.parent.0) | (s.child.0 ^ j.child.0)) as u64;
            diff |= u64::from(s.dof != j.dof) | u64::from(s.kind != j.kind);
        }
        for (p, l) in self.link_parents.iter().zip(links) {
            diff |= u64::from(*p != l.parent_joint);
        }
        diff == 0
    }
}

fn classify(kind: &JointKind) -> (Motion, f64, [f64; 3]) {
    match kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
            let a = axis.into_inner();
            for (k, motion) in [(0, Motion::RotX), (1, Motion::RotY), (2, Motion::RotZ)] {
                let others_zero = (0..3).filter(|&i| i != k).all(|i| a[i].abs() <= ALIGN_TOL);
                if others_zero && (a[k].abs() - 1.0).abs() <= ALIGN_TOL {
                    let sign = a[k].signum();
                    let mut e = [0.0; 3];
                    e[k] = sign;
                    return (motion, sign, e);
                }
            }
            (Motion::RotAxis, 1.0, [a.x, a.y, a.z])
        }
        JointKind::Prismatic { axis } => (Motion::Slide, 1.0, [axis.x, axis.y, axis.z]),
        JointKind::Fixed => (Motion::Fixed, 1.0, [0.0; 3]),
    }
}

fn split_origin(origin: &Isometry3<f64>) -> ([f64; 4], bool, [f64; 3]) {
    let q = origin.rotation.quaternion();
    // Canonical sign (w >= 0) so the identity test is one comparison.
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    let rot = [s * q.w, s * q.i, s * q.j, s * q.k];
    let rot_identity = (rot[0] - 1.0).abs() <= ALIGN_TOL
        && rot[1].abs() <= ALIGN_TOL
        && rot[2].abs() <= ALIGN_TOL
        && rot[3].abs() <= ALIGN_TOL;
    let t: Vector3<f64> = origin.translation.vector;
    (rot, rot_identity, [t.x, t.y, t.z])
}
