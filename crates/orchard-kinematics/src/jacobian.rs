//! Geometric Jacobians: all joint Jacobians at once, the Jacobian of a point on a link, and the
//! same with respect to actuators through the coupling.
//!
//! Every Jacobian here is 6 x n, rows `[linear; angular]`, expressed in H-aligned axes (H is the
//! world frame of the hand): for a point `p` on a link, `[v_p; w] = J qdot` where `v_p` is the
//! point's velocity in H (m/s) and `w` the link's angular velocity in H (rad/s). A revolute DOF `i`
//! with unit axis `w_i` through `o_i` (both in H) contributes the column `[w_i x (p - o_i); w_i]`
//! to the links below it, a prismatic one `[w_i; 0]`; columns of DOFs that are not ancestors of the
//! link are zero.

use nalgebra::{Matrix6xX, Point3, Vector3};
use orchard_model::{HandModel, JointVector, LinkId};

use crate::error::{check_finite, check_link, KinematicsError};
use crate::forward::{qrot, quat_of, rotate_axis_scaled, trans_of, KinematicsData};
use crate::program::{Motion, Step};

/// The motion axis of `step` in H, given its child link's pose rotation (the axis is fixed in the
/// child frame): a signed column of the rotation matrix for axis-aligned joints.
#[inline(always)]
fn axis_in_hand(step: &Step, q: [f64; 4]) -> [f64; 3] {
    match step.motion {
        Motion::RotX => rotate_axis_scaled(q, 0, step.sign),
        Motion::RotY => rotate_axis_scaled(q, 1, step.sign),
        Motion::RotZ => rotate_axis_scaled(q, 2, step.sign),
        _ => qrot(q, step.axis),
    }
}

/// Forward kinematics plus every DOF's axis and origin in H and the spatial joint Jacobians
/// (`data.joint_axis_h`, `data.joint_origin_h`, `data.joint_jacobians`; see [`KinematicsData`]),
/// like Pinocchio's `computeJointJacobians`. Any point Jacobian is then a cheap column selection
/// ([`point_jacobian_from_joint_jacobians`]).
///
/// `data` is rebuilt for `model` first if its program does not match the model
/// ([`KinematicsData::ensure_model`]).
///
/// # Panics
/// If `q.len() != model.dof_count()`.
pub fn compute_joint_jacobians(model: &HandModel, data: &mut KinematicsData, q: &JointVector) {
    assert_eq!(q.len(), model.dof_count(), "joint vector length");
    data.ensure_model(model);
    data.run(q.as_slice());
    let program = &data.program;
    for (dof, &si) in program.dof_step.iter().enumerate() {
        let step = &program.steps[si];
        let pose = &data.hand_from_link[step.child];
        let a = axis_in_hand(step, quat_of(pose));
        let o = trans_of(pose);
        data.joint_axis_h[dof] = Vector3::new(a[0], a[1], a[2]);
        data.joint_origin_h[dof] = Point3::new(o[0], o[1], o[2]);
        let mut col = data.joint_jacobians.column_mut(dof);
        if step.motion == Motion::Slide {
            col[0] = a[0];
            col[1] = a[1];
            col[2] = a[2];
            col[3] = 0.0;
            col[4] = 0.0;
            col[5] = 0.0;
        } else {
            // o x w: linear velocity at the origin of H of a rotation about the axis.
            col[0] = o[1] * a[2] - o[2] * a[1];
            col[1] = o[2] * a[0] - o[0] * a[2];
            col[2] = o[0] * a[1] - o[1] * a[0];
            col[3] = a[0];
            col[4] = a[1];
            col[5] = a[2];
        }
    }
}

/// Shared start of the point Jacobians: checks the inputs, zeroes (and sizes) `jac` to
/// 6 x n_dof, and returns the point in H.
fn start_point_jacobian(
    model: &HandModel,
    data: &KinematicsData,
    link: LinkId,
    point_link: &Point3<f64>,
    jac: &mut Matrix6xX<f64>,
) -> Result<Point3<f64>, KinematicsError> {
    check_link("point_jacobian link", link, model)?;
    check_finite("point_jacobian point", point_link.coords.as_slice())?;
    let n = model.dof_count();
    if jac.ncols() != n {
        *jac = Matrix6xX::zeros(n);
    } else {
        jac.fill(0.0);
    }
    let p = data.hand_from_link[link.0] * point_link;
    Ok(p)
}

/// The geometric Jacobian (6 x n_dof, `[linear; angular]`, H-aligned) of the point `point_link`
/// (m, in the frame of `link`) rigidly attached to `link`. Needs only [`crate::forward_kinematics`]
/// to have run (axes are computed from the link poses). `jac` is resized to 6 x n_dof if needed.
///
/// Errors: unknown link, non-finite point.
pub fn point_jacobian(
    model: &HandModel,
    data: &KinematicsData,
    link: LinkId,
    point_link: &Point3<f64>,
    jac: &mut Matrix6xX<f64>,
) -> Result<(), KinematicsError> {
    let p = start_point_jacobian(model, data, link, point_link, jac)?;
    let program = &data.program;
    for &dof in program.ancestor_dofs(link.0) {
        let step = &program.steps[program.dof_step[dof]];
        let pose = &data.hand_from_link[step.child];
        let a = axis_in_hand(step, quat_of(pose));
        let mut col = jac.column_mut(dof);
        if step.motion == Motion::Slide {
            col[0] = a[0];
            col[1] = a[1];
            col[2] = a[2];
        } else {
            let o = trans_of(pose);
            let r = [p.x - o[0], p.y - o[1], p.z - o[2]];
            col[0] = a[1] * r[2] - a[2] * r[1];
            col[1] = a[2] * r[0] - a[0] * r[2];
            col[2] = a[0] * r[1] - a[1] * r[0];
            col[3] = a[0];
            col[4] = a[1];
            col[5] = a[2];
        }
    }
    Ok(())
}

/// The same Jacobian as [`point_jacobian`], taken from the spatial joint Jacobians of
/// [`compute_joint_jacobians`] (which must have run): the columns of the link's ancestors, with
/// the linear part shifted from the origin of H to the point, `v_p = v_0 + w x p`.
pub fn point_jacobian_from_joint_jacobians(
    model: &HandModel,
    data: &KinematicsData,
    link: LinkId,
    point_link: &Point3<f64>,
    jac: &mut Matrix6xX<f64>,
) -> Result<(), KinematicsError> {
    let p = start_point_jacobian(model, data, link, point_link, jac)?;
    for &dof in data.program.ancestor_dofs(link.0) {
        let s = data.joint_jacobians.column(dof);
        let mut col = jac.column_mut(dof);
        col[0] = s[0] + s[4] * p.z - s[5] * p.y;
        col[1] = s[1] + s[5] * p.x - s[3] * p.z;
        col[2] = s[2] + s[3] * p.y - s[4] * p.x;
        col[3] = s[3];
        col[4] = s[4];
        col[5] = s[5];
    }
    Ok(())
}

/// `J_u = J_q A`: a joint-space Jacobian (6 x n_dof) mapped to actuator space (6 x n_actuators)
/// through the coupling, sparsely: each DOF column, times its drive ratio, is added to its
/// actuator's column (`qdot = A udot`; offsets do not enter). `j_u` is resized if needed.
///
/// Errors: `j_q` does not have n_dof columns.
pub fn actuator_jacobian(
    model: &HandModel,
    j_q: &Matrix6xX<f64>,
    j_u: &mut Matrix6xX<f64>,
) -> Result<(), KinematicsError> {
    crate::error::check_len(
        "actuator_jacobian joint Jacobian columns",
        model.dof_count(),
        j_q.ncols(),
    )?;
    let na = model.actuator_count();
    if j_u.ncols() != na {
        *j_u = Matrix6xX::zeros(na);
    } else {
        j_u.fill(0.0);
    }
    for (dof, drive) in model.coupling().drives.iter().enumerate() {
        let src = j_q.column(dof);
        let mut dst = j_u.column_mut(drive.actuator.0);
        for r in 0..6 {
            dst[r] += drive.ratio * src[r];
        }
    }
    Ok(())
}

/// The Jacobian of a point on a link with respect to the actuators (6 x n_actuators,
/// `[linear; angular]`, H-aligned): [`point_jacobian`] followed by [`actuator_jacobian`]. Needs
/// [`crate::forward_kinematics`] (e.g. via [`crate::forward_kinematics_actuators`]).
pub fn point_jacobian_actuators(
    model: &HandModel,
    data: &KinematicsData,
    link: LinkId,
    point_link: &Point3<f64>,
    jac_u: &mut Matrix6xX<f64>,
) -> Result<(), KinematicsError> {
    let mut j_q = Matrix6xX::zeros(model.dof_count());
    point_jacobian(model, data, link, point_link, &mut j_q)?;
    actuator_jacobian(model, &j_q, jac_u)
}
