//! Forward kinematics (paper eqs. (1)-(3)): the pose of every link frame in the hand frame H.
//!
//! [`forward_kinematics`] runs the model's [`KinematicProgram`] (compiled once by
//! [`KinematicsData::new`]) in two passes: first the sines and cosines of all DOFs' half angles
//! in one vectorised batch ([`crate::sincos::sin_cos_batch`]), then one walk over the joints in
//! topological order with, per joint, a specialised quaternion product for the motion (about
//! `±x/±y/±z` or a general axis), one quaternion product with the parent (skipped when the origin
//! rotation is the identity) and a rotation of the origin translation (cheaper when it lies on one
//! axis). Poses are unit quaternions plus translations, written straight into
//! `data.hand_from_link` (no quaternion/matrix conversions). [`forward_kinematics_reference`] is
//! the plain `parent * origin * motion(q)` composition with nalgebra types, kept as the
//! independent truth for tests.

use nalgebra::{Isometry3, Matrix6xX, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use orchard_model::{ActuatorVector, HandModel, JointKind, JointVector, LinkId};

use crate::program::{KinematicProgram, Motion, TransKind};

/// Per-evaluation buffers for kinematics algorithms, plus the model's compiled
/// [`KinematicProgram`]. Create once per model with [`KinematicsData::new`] and reuse. A data
/// buffer used with another model (one its program was not compiled from) is
/// rebuilt for that model by [`forward_kinematics`] and [`crate::compute_joint_jacobians`], so a
/// stale program never runs.
#[derive(Clone, Debug)]
pub struct KinematicsData {
    /// Pose of each link frame in H, indexed by [`LinkId`]. Valid after [`forward_kinematics`].
    pub hand_from_link: Vec<Isometry3<f64>>,
    /// Unit motion axis of each DOF in H (rotation axis or slide direction), indexed by DOF.
    /// Valid after [`crate::compute_joint_jacobians`].
    pub joint_axis_h: Vec<Vector3<f64>>,
    /// Origin of each DOF's joint frame in H, m, indexed by DOF. Valid after
    /// [`crate::compute_joint_jacobians`].
    pub joint_origin_h: Vec<Point3<f64>>,
    /// Spatial Jacobian of every joint (Pinocchio's `computeJointJacobians`), 6 x n_dof, rows
    /// `[linear; angular]`, expressed in H at the origin of H: column `i` is the twist of the
    /// child link of DOF `i` per unit joint velocity, `[o_i x w_i; w_i]` for a revolute joint
    /// with axis `w_i` through `o_i`, `[w_i; 0]` for a prismatic one. Valid after
    /// [`crate::compute_joint_jacobians`].
    pub joint_jacobians: Matrix6xX<f64>,
    pub(crate) program: KinematicProgram,
    /// Sine and cosine of each DOF's half angle (scratch for [`forward_kinematics`]).
    pub(crate) half_sin: Vec<f64>,
    pub(crate) half_cos: Vec<f64>,
}

impl KinematicsData {
    /// Buffers sized for `model`, and its compiled kinematic program.
    pub fn new(model: &HandModel) -> Self {
        let n = model.dof_count();
        Self {
            hand_from_link: vec![Isometry3::identity(); model.links().len()],
            joint_axis_h: vec![Vector3::zeros(); n],
            joint_origin_h: vec![Point3::origin(); n],
            joint_jacobians: Matrix6xX::zeros(n),
            program: KinematicProgram::new(model),
            half_sin: vec![0.0; n],
            half_cos: vec![0.0; n],
        }
    }
    /// Pose of a link in H (after [`forward_kinematics`]).
    pub fn hand_from(&self, link: LinkId) -> &Isometry3<f64> {
        &self.hand_from_link[link.0]
    }
    /// The compiled program.
    pub fn program(&self) -> &KinematicProgram {
        &self.program
    }

    /// Rebuilds the buffers and the program for `model` unless the program was compiled from it
    /// (or one of its clones: same [`HandModel::stamp`]) or from an equal model
    /// ([`KinematicProgram::matches`]). Returns true when it rebuilt.
    #[inline]
    pub fn ensure_model(&mut self, model: &HandModel) -> bool {
        if self.program.stamp == model.stamp() {
            return false;
        }
        self.ensure_other_model(model)
    }

    #[cold]
    fn ensure_other_model(&mut self, model: &HandModel) -> bool {
        if self.program.matches(model) {
            self.program.stamp = model.stamp();
            return false;
        }
        *self = KinematicsData::new(model);
        true
    }

    /// Runs the program for joint positions `q` (length checked by the callers).
    #[inline]
    pub(crate) fn run(&mut self, q: &[f64]) {
        crate::sincos::sin_cos_batch(
            q,
            &self.program.dof_half_scale,
            &mut self.half_sin,
            &mut self.half_cos,
        );
        run_program(
            &self.program,
            &mut self.hand_from_link,
            q,
            &self.half_sin,
            &self.half_cos,
        );
    }
}

/// The motion of a joint for position `q`: rotation about / translation along its axis.
pub fn joint_motion(kind: &JointKind, q: f64) -> Isometry3<f64> {
    match kind {
        JointKind::Revolute { axis } | JointKind::Continuous { axis } => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(axis, q),
        ),
        JointKind::Prismatic { axis } => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * q),
            UnitQuaternion::identity(),
        ),
        JointKind::Fixed => Isometry3::identity(),
    }
}

/// Computes `data.hand_from_link` for joint positions `q` (one entry per DOF), eqs. (1)-(3):
/// `hand_from_child = hand_from_parent * origin * motion(q)` along the tree.
///
/// `data` is rebuilt for `model` first if its program does not match the model
/// ([`KinematicsData::ensure_model`]).
///
/// # Panics
/// If `q.len() != model.dof_count()` (a programming error, not bad input).
pub fn forward_kinematics(model: &HandModel, data: &mut KinematicsData, q: &JointVector) {
    assert_eq!(q.len(), model.dof_count(), "joint vector length");
    data.ensure_model(model);
    data.run(q.as_slice());
}

/// Forward kinematics from actuator positions: `q = A u + offset` through the model's coupling,
/// then [`forward_kinematics`]. Returns the joint positions used.
///
/// # Panics
/// If `u.len() != model.actuator_count()`.
pub fn forward_kinematics_actuators(
    model: &HandModel,
    data: &mut KinematicsData,
    u: &ActuatorVector,
) -> JointVector {
    assert_eq!(u.len(), model.actuator_count(), "actuator vector length");
    let q = model.joints_from_actuators(u);
    forward_kinematics(model, data, &q);
    q
}

/// The unoptimised composition `parent * origin * joint_motion(q)` with nalgebra types: the
/// reference the fast version is tested against. Same contract as [`forward_kinematics`].
pub fn forward_kinematics_reference(model: &HandModel, data: &mut KinematicsData, q: &JointVector) {
    assert_eq!(q.len(), model.dof_count(), "joint vector length");
    data.hand_from_link[0] = Isometry3::identity();
    for joint in model.joints() {
        let qj = joint.dof.map_or(0.0, |d| q[d.0]);
        let parent = data.hand_from_link[joint.parent.0];
        data.hand_from_link[joint.child.0] = parent * joint.origin * joint_motion(&joint.kind, qj);
    }
}

/// Quaternion `[w, x, y, z]` (Hamilton product convention).
pub(crate) type Quat = [f64; 4];

#[inline(always)]
pub(crate) fn qmul(a: Quat, b: Quat) -> Quat {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// `a * (c, s e_x)`.
#[inline(always)]
fn qmul_x(a: Quat, c: f64, s: f64) -> Quat {
    [
        a[0] * c - a[1] * s,
        a[0] * s + a[1] * c,
        a[2] * c + a[3] * s,
        a[3] * c - a[2] * s,
    ]
}

/// `a * (c, s e_y)`.
#[inline(always)]
fn qmul_y(a: Quat, c: f64, s: f64) -> Quat {
    [
        a[0] * c - a[2] * s,
        a[1] * c - a[3] * s,
        a[0] * s + a[2] * c,
        a[3] * c + a[1] * s,
    ]
}

/// `a * (c, s e_z)`.
#[inline(always)]
fn qmul_z(a: Quat, c: f64, s: f64) -> Quat {
    [
        a[0] * c - a[3] * s,
        a[1] * c + a[2] * s,
        a[2] * c - a[1] * s,
        a[0] * s + a[3] * c,
    ]
}

/// Rotates `v` by the unit quaternion `q`: `v + w t + u x t` with `t = 2 u x v`.
#[inline(always)]
pub(crate) fn qrot(q: Quat, v: [f64; 3]) -> [f64; 3] {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let tx = 2.0 * (y * v[2] - z * v[1]);
    let ty = 2.0 * (z * v[0] - x * v[2]);
    let tz = 2.0 * (x * v[1] - y * v[0]);
    [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]
}

#[inline(always)]
pub(crate) fn quat_of(iso: &Isometry3<f64>) -> Quat {
    let c = &iso.rotation.coords; // [i, j, k, w]
    [c[3], c[0], c[1], c[2]]
}

#[inline(always)]
pub(crate) fn trans_of(iso: &Isometry3<f64>) -> [f64; 3] {
    let t = &iso.translation.vector;
    [t[0], t[1], t[2]]
}

#[inline(always)]
pub(crate) fn make_iso(q: Quat, t: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

/// `R(q) * (a e_k)` for a unit quaternion `q`: `a` times column `k` of its rotation matrix.
#[inline(always)]
pub(crate) fn rotate_axis_scaled(q: Quat, k: usize, a: f64) -> [f64; 3] {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let a2 = 2.0 * a;
    match k {
        0 => [
            a - a2 * (y * y + z * z),
            a2 * (x * y + w * z),
            a2 * (x * z - w * y),
        ],
        1 => [
            a2 * (x * y - w * z),
            a - a2 * (x * x + z * z),
            a2 * (y * z + w * x),
        ],
        _ => [
            a2 * (x * z + w * y),
            a2 * (y * z - w * x),
            a - a2 * (x * x + y * y),
        ],
    }
}

/// The pose of `step.child` in H given the pose of its parent.
///
/// Rotation: `qp * (o * m)` with `o * m` computed off the parent's dependency chain (a
/// specialised product for axis-aligned joints). Translation: `tp + qp (t_o)` with the origin
/// translation's zero components skipped.
#[inline(always)]
pub(crate) fn step_pose(
    step: &crate::program::Step,
    qp: Quat,
    tp: [f64; 3],
    qj: f64,
    s: f64,
    c: f64,
) -> (Quat, [f64; 3]) {
    let r = match step.trans_kind {
        TransKind::Zero => [0.0; 3],
        TransKind::X => rotate_axis_scaled(qp, 0, step.trans[0]),
        TransKind::Y => rotate_axis_scaled(qp, 1, step.trans[1]),
        TransKind::Z => rotate_axis_scaled(qp, 2, step.trans[2]),
        TransKind::General => qrot(qp, step.trans),
    };
    let mut t = [tp[0] + r[0], tp[1] + r[1], tp[2] + r[2]];
    let o = step.rot;
    let q = if step.rot_identity {
        match step.motion {
            Motion::RotX => qmul_x(qp, c, s),
            Motion::RotY => qmul_y(qp, c, s),
            Motion::RotZ => qmul_z(qp, c, s),
            Motion::RotAxis => {
                let a = step.axis;
                qmul(qp, [c, s * a[0], s * a[1], s * a[2]])
            }
            Motion::Slide => {
                let a = step.axis;
                let d = qrot(qp, [a[0] * qj, a[1] * qj, a[2] * qj]);
                t = [t[0] + d[0], t[1] + d[1], t[2] + d[2]];
                qp
            }
            Motion::Fixed => qp,
        }
    } else {
        let local = match step.motion {
            Motion::RotX => qmul_x(o, c, s),
            Motion::RotY => qmul_y(o, c, s),
            Motion::RotZ => qmul_z(o, c, s),
            Motion::RotAxis => {
                let a = step.axis;
                qmul(o, [c, s * a[0], s * a[1], s * a[2]])
            }
            Motion::Slide => {
                let a = step.axis;
                let d = qrot(qmul(qp, o), [a[0] * qj, a[1] * qj, a[2] * qj]);
                t = [t[0] + d[0], t[1] + d[1], t[2] + d[2]];
                o
            }
            Motion::Fixed => o,
        };
        qmul(qp, local)
    };
    (q, t)
}

/// Runs the program: fills `poses` (one per link) for joint positions `q`, given the sine and
/// cosine of every DOF's half angle (`q * dof_half_scale`).
#[inline]
pub(crate) fn run_program(
    program: &KinematicProgram,
    poses: &mut [Isometry3<f64>],
    q: &[f64],
    half_sin: &[f64],
    half_cos: &[f64],
) {
    poses[0] = Isometry3::identity();
    for step in &program.steps {
        let (qj, s, c) = if step.dof == usize::MAX {
            (0.0, 0.0, 1.0)
        } else {
            (q[step.dof], half_sin[step.dof], half_cos[step.dof])
        };
        let parent = &poses[step.parent];
        let (qc, tc) = step_pose(step, quat_of(parent), trans_of(parent), qj, s, c);
        poses[step.child] = make_iso(qc, tc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn to_quat(q: &UnitQuaternion<f64>) -> Quat {
        [q.w, q.i, q.j, q.k]
    }

    #[test]
    fn specialised_products_match_nalgebra() {
        let a = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
        for (axis, f) in [
            (Vector3::x_axis(), qmul_x as fn(Quat, f64, f64) -> Quat),
            (Vector3::y_axis(), qmul_y),
            (Vector3::z_axis(), qmul_z),
        ] {
            let ang: f64 = 0.77;
            let b = UnitQuaternion::from_axis_angle(&axis, ang);
            let expect = to_quat(&(a * b));
            let (s, c) = (0.5 * ang).sin_cos();
            let got = f(to_quat(&a), c, s);
            let general = qmul(to_quat(&a), to_quat(&b));
            for k in 0..4 {
                assert!((got[k] - expect[k]).abs() < 1e-15);
                assert!((general[k] - expect[k]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn rotation_matches_nalgebra() {
        let q = UnitQuaternion::from_euler_angles(-0.4, 0.9, 2.5);
        let v = Vector3::new(0.3, -2.0, 1.5);
        let e = q * v;
        let r = qrot(to_quat(&q), [v.x, v.y, v.z]);
        for k in 0..3 {
            assert!((r[k] - e[k]).abs() < 1e-14);
        }
    }
}
