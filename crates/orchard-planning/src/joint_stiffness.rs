//! The joint stiffness that planning hands to the grasp stiffness (paper section 4.5,
//! `K = (K_c^-1 + J K_q^-1 J^T)^-1`): the held grip of the 1.8 m/s² dynamic test (section 5.1)
//! goes through it, so the joints yield under the inertial load as the servos let them.
//!
//! The default is the servo stiffness of the joint controllers, derived in one home: the
//! control crate (`orchard_control::ServoStiffness`, from the PID gains, the driver and the
//! motor of `data/control.toml`: `k_u = Kp k_t_out / R`, 1.0 N m/rad for the orchard hand).
//! The grasp problem takes one stiffness per DOF, so the coupled index/ring swing enters as
//! `1 / C_q[i][i]` per swing joint (`ServoStiffness::joint_stiffness_uncoupled`), exact for the
//! uncoupled joints and, for a coupled one, when the other joint on its actuator is unloaded.

use orchard_control::{ControlParams, HandServo};
use orchard_model::HandModel;
use serde::Serialize;

use crate::PlanningError;

/// Where the joint stiffness of a plan comes from.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum JointStiffness {
    /// Rigid joints: the grasp stiffness is that of the contacts alone.
    Rigid,
    /// The same stiffness at every DOF, N m/rad (> 0).
    Uniform { n_m_per_rad: f64 },
    /// The servo stiffness of the built-in joint control (`data/control.toml`) for the hand
    /// model being planned (the default).
    #[default]
    Servo,
}

impl JointStiffness {
    /// The stiffness per DOF of `model`, N m/rad (`None`: rigid joints).
    ///
    /// Errors: a non-positive or non-finite uniform stiffness; for [`JointStiffness::Servo`], a
    /// model the control data do not fit (e.g. actuators without gear data), with the control
    /// crate's located message.
    pub fn per_dof(&self, model: &HandModel) -> Result<Option<Vec<f64>>, PlanningError> {
        match self {
            JointStiffness::Rigid => Ok(None),
            JointStiffness::Uniform { n_m_per_rad } => {
                if !(n_m_per_rad.is_finite() && *n_m_per_rad > 0.0) {
                    return Err(PlanningError::invalid(
                        "joint_stiffness.n_m_per_rad",
                        format!("must be finite and > 0, got {n_m_per_rad}"),
                    ));
                }
                Ok(Some(vec![*n_m_per_rad; model.dof_count()]))
            }
            JointStiffness::Servo => {
                let servo = servo_of(model)?;
                let k = servo.servo_stiffness().joint_stiffness_uncoupled();
                positive("joint_stiffness", k.as_slice().to_vec()).map(Some)
            }
        }
    }

    /// The stiffness per actuator, N m/rad (N/m for a linear actuator), that a squeeze of the
    /// servos works against (`None`: rigid joints, where a squeeze has no finite force).
    /// [`JointStiffness::Servo`]: the servos' proportional stiffness (`k_u`, the same control
    /// data as [`JointStiffness::per_dof`]); [`JointStiffness::Uniform`]: the same value per
    /// actuator. Errors as [`JointStiffness::per_dof`].
    pub fn per_actuator(&self, model: &HandModel) -> Result<Option<Vec<f64>>, PlanningError> {
        match self {
            JointStiffness::Rigid => Ok(None),
            JointStiffness::Uniform { n_m_per_rad } => {
                self.per_dof(model)?;
                Ok(Some(vec![*n_m_per_rad; model.actuator_count()]))
            }
            JointStiffness::Servo => {
                let servo = servo_of(model)?;
                let k = servo
                    .servo_stiffness()
                    .actuator_stiffness()
                    .as_slice()
                    .to_vec();
                positive("actuator_stiffness", k).map(Some)
            }
        }
    }
}

/// `k` when every value is finite and > 0; otherwise the error naming `field[i]`.
fn positive(field: &str, k: Vec<f64>) -> Result<Vec<f64>, PlanningError> {
    match k.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        Some(i) => Err(PlanningError::invalid(
            format!("{field}[{i}]"),
            format!("the servo gives {} N m/rad; choose rigid or uniform", k[i]),
        )),
        None => Ok(k),
    }
}

/// The servos of the built-in control data for `model`.
fn servo_of(model: &HandModel) -> Result<HandServo, PlanningError> {
    HandServo::new(model, &ControlParams::builtin(), 0).map_err(|e| {
        PlanningError::invalid(
            "joint_stiffness",
            format!(
                "the servo stiffness of the built-in control data does not fit this hand \
                 ({e}); choose rigid or uniform joint stiffness"
            ),
        )
    })
}
