//! Stability of a held grasp (paper section 5.1): the 60 s static hold with the control loop
//! ([`static_hold`](mod@static_hold)) and the 1.8 m/s² dynamic test ([`dynamic`]), both on a
//! [`HeldGrasp`] (the compliant grip of a closed hand squeezed past first contact, see
//! [`held`]).

pub mod dynamic;
pub mod held;
pub mod static_hold;

pub use dynamic::{dynamic_test, world_axes_h, DirectionResult, DynamicOptions, DynamicReport};
pub use held::{subset_problem, HeldGrasp, SlipEvent, SqueezeOptions};
pub use static_hold::{
    static_hold, ActuatorCurrent, StaticFailure, StaticHoldOptions, StaticHoldReport,
};

/// Bad input to an experiment (errors name the field); outcomes are statuses in the reports.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    #[error("grasp: {0}")]
    Grasp(#[from] orchard_grasp::GraspError),
    #[error("grasp problem: {0}")]
    Problem(#[from] orchard_grasp::ProblemError),
    #[error("control: {0}")]
    Control(#[from] orchard_control::ControlError),
    #[error("planning: {0}")]
    Planning(#[from] orchard_planning::PlanningError),
}

impl ExperimentError {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ExperimentError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}
