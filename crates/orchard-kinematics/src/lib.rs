//! Kinematics of hand models: forward kinematics, Jacobians, inverse kinematics, fingertip
//! workspaces and the Kapandji opposition test.
//!
//! Algorithms are free functions over an immutable [`orchard_model::HandModel`] and a mutable
//! per-evaluation [`KinematicsData`] (Pinocchio's Model/Data split): no allocation in the hot path.
//! All poses are expressed in the hand frame H (the model's root link), in metres.
//!
//! - [`forward_kinematics`]: every link pose (`data.hand_from_link`), from a [`KinematicProgram`]
//!   compiled once in [`KinematicsData::new`].
//! - [`FingerChain`]: position-only FK of one chain (fingertip workspace sampling).
//! - [`compute_joint_jacobians`], [`point_jacobian`], [`point_jacobian_actuators`],
//!   [`actuator_jacobian`]: geometric Jacobians, `[linear; angular]`, H-aligned.
//! - [`ik_analytic`]: the closed-form index-finger IK of paper eqs. (5)-(6) (corrected).
//! - [`solve_ik`]: numerical IK over actuator variables for [`IkTask`]s.
//! - [`fingertip_ik`](fingertip_ik::fingertip_ik): named fingertips to targets in H, the `ik`
//!   command's report.

pub mod error;
pub mod finger_chain;
pub mod fingertip_ik;
pub mod forward;
pub mod hand_jacobian;
pub mod ik_analytic;
pub mod ik_numeric;
pub mod jacobian;
pub mod kapandji;
pub mod program;
pub mod sincos;
pub mod workspace;

pub use error::KinematicsError;
pub use finger_chain::FingerChain;
pub use forward::{
    forward_kinematics, forward_kinematics_actuators, forward_kinematics_reference, joint_motion,
    KinematicsData,
};
pub use ik_numeric::{solve_ik, ActuatorBounds, IkOptions, IkReport, IkStatus, IkTask};
pub use jacobian::{
    actuator_jacobian, compute_joint_jacobians, point_jacobian, point_jacobian_actuators,
    point_jacobian_from_joint_jacobians,
};
pub use program::KinematicProgram;
