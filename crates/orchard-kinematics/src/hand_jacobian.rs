//! The hand Jacobian at a set of contacts: joint velocities to the contact-frame velocities of the
//! wrench components each contact transmits, and, by virtual work, contact wrenches to joint
//! torques.
//!
//! For contact `i` on link `L_i` at the point `p_i` (on the link), with contact frame
//! `R_i = [t_i tau_i n_i]` expressed in H, the finger link's velocity at the contact is
//! `[v_i; w_i] = J_p,i qdot` ([`crate::point_jacobian`], H-aligned, `[linear; angular]`). Its
//! contact-frame components, in the wrench order `[t, tau, n, rot_t, rot_tau, rot_n]`, are
//! `[R_i^T v_i; R_i^T w_i]`; the rows kept are those of
//! [`orchard_contact::ContactModel::components`] (1 for frictionless, 3 for a hard finger, 4 for a
//! soft finger, 6 for a patch), stacked in contact order. This is the same column layout as the
//! grasp matrix `G` of `orchard-grasp`, so that
//!
//! ```text
//! tau_q = J_h^T lambda        (N m per joint)
//! tau_u = A^T J_h^T lambda    (N m per actuator, A = dq/du the coupling)
//! ```
//!
//! where `lambda` stacks the transmitted components `[f_t f_tau f_n m_t m_tau m_n]` (N, N m) of
//! the wrench *the finger applies to the object* at each contact, in the contact frame: the power
//! the fingers deliver to the object, `lambda . (J_h qdot)`, equals the power the joints deliver,
//! `tau_q . qdot`. `tau_q` is the joint torque the motors must supply to press with `lambda`
//! (quasi-static, gravity of the hand ignored). In the paper's notation (section 4.2) the rows
//! are the finger-side contact twist `C_fi X_dot_C_fi` of eq. (8), in the contact frame, written
//! as a function of the joint velocities; the normal row is the one eq. (9) constrains.
//!
//! The normal `n_i` points into the object (the `orchard-contact` convention): a positive `f_n`
//! pushes the object away from the finger, and a finger link velocity with positive `n`
//! component moves the finger into the object.

use nalgebra::{DMatrix, Matrix6xX, Point3};
use orchard_contact::{ContactFrame, ContactModel};
use orchard_model::{HandModel, LinkId};
use serde::Serialize;

use crate::error::{check_finite, check_link, KinematicsError};
use crate::forward::KinematicsData;
use crate::jacobian::point_jacobian;

/// A contact between a hand link and an object, seen from the hand.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HandContact {
    /// The hand link that touches the object (a fingertip link for a pinch).
    pub link: LinkId,
    /// The contact point on the link (patch centre), m, in the link frame.
    pub point_link: Point3<f64>,
    /// The contact frame expressed in H; `n` points into the object.
    pub frame_h: ContactFrame,
    /// What the contact transmits (selects the rows of the Jacobian).
    pub model: ContactModel,
}

/// The number of rows of the hand Jacobian of `contacts`: the sum of the transmitted components.
pub fn hand_jacobian_rows(contacts: &[HandContact]) -> usize {
    contacts.iter().map(|c| c.model.dim()).sum()
}

/// The hand Jacobian `J_h` (m x n_dof) of `contacts` (see the [module docs](self)): row block `i`
/// holds the contact-frame components `[t, tau, n, rot_t, rot_tau, rot_n]` of the velocity of
/// contact `i`'s link at its contact point (m/s and rad/s per unit joint velocity, rad/s or m/s),
/// restricted to its model's components. Needs [`crate::forward_kinematics`] to have run on
/// `data` for the configuration of interest.
///
/// Errors: an unknown link, a non-finite point or frame.
pub fn hand_jacobian(
    model: &HandModel,
    data: &KinematicsData,
    contacts: &[HandContact],
) -> Result<DMatrix<f64>, KinematicsError> {
    let n = model.dof_count();
    let mut j_h = DMatrix::zeros(hand_jacobian_rows(contacts), n);
    let mut j_p = Matrix6xX::zeros(n);
    let mut row = 0;
    for (i, c) in contacts.iter().enumerate() {
        check_link(&format!("hand contact {i} link"), c.link, model)?;
        check_finite(
            &format!("hand contact {i} point_link"),
            c.point_link.coords.as_slice(),
        )?;
        let r = c.frame_h.rotation();
        check_finite(&format!("hand contact {i} frame_h"), r.as_slice())?;
        point_jacobian(model, data, c.link, &c.point_link, &mut j_p)?;
        // [R^T v; R^T w] for every column at once.
        let lin = r.transpose() * j_p.fixed_rows::<3>(0);
        let ang = r.transpose() * j_p.fixed_rows::<3>(3);
        for &comp in c.model.components() {
            let src = if comp < 3 {
                lin.row(comp)
            } else {
                ang.row(comp - 3)
            };
            j_h.row_mut(row).copy_from(&src);
            row += 1;
        }
    }
    Ok(j_h)
}

/// The actuator-space hand Jacobian `J_h A` (m x n_actuators), `A` the model's coupling
/// (`qdot = A udot`): actuator velocities to contact-frame velocities, so
/// `tau_u = (J_h A)^T lambda`.
///
/// Errors: `j_h` does not have one column per DOF.
pub fn hand_jacobian_actuators(
    model: &HandModel,
    j_h: &DMatrix<f64>,
) -> Result<DMatrix<f64>, KinematicsError> {
    crate::error::check_len(
        "hand_jacobian_actuators joint Jacobian columns",
        model.dof_count(),
        j_h.ncols(),
    )?;
    let mut j_u = DMatrix::zeros(j_h.nrows(), model.actuator_count());
    for (dof, drive) in model.coupling().drives.iter().enumerate() {
        let mut dst = j_u.column_mut(drive.actuator.0);
        dst.axpy(drive.ratio, &j_h.column(dof), 1.0);
    }
    Ok(j_u)
}
