//! Errors for bad input to kinematics functions (an algorithm's outcome is a status, not an error).

use thiserror::Error;

/// Bad input to a kinematics function: the message names the argument and the problem.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KinematicsError {
    /// A link index outside the model.
    #[error("{what}: unknown link #{link} (the model has {link_count} links)")]
    UnknownLink {
        what: String,
        link: usize,
        link_count: usize,
    },
    /// An actuator index outside the model.
    #[error("{what}: unknown actuator #{actuator} (the model has {actuator_count} actuators)")]
    UnknownActuator {
        what: String,
        actuator: usize,
        actuator_count: usize,
    },
    /// A finger index or name the model does not have.
    #[error("unknown finger '{finger}'")]
    UnknownFinger { finger: String },
    /// A vector with the wrong number of entries.
    #[error("{what}: expected {expected} entries, got {got}")]
    WrongLength {
        what: String,
        expected: usize,
        got: usize,
    },
    /// A NaN or infinite value where a finite number is needed.
    #[error("{what}: non-finite value (NaN or infinity)")]
    NonFinite { what: String },
    /// An option or argument outside its valid range.
    #[error("{what}: {message}")]
    InvalidArgument { what: String, message: String },
    /// The model does not have the structure an algorithm needs (e.g. the analytic index-finger
    /// IK on a finger that is not a Table-1 chain).
    #[error("{what}: unsupported structure: {message}")]
    Unsupported { what: String, message: String },
}

pub(crate) fn check_link(
    what: &str,
    link: orchard_model::LinkId,
    model: &orchard_model::HandModel,
) -> Result<(), KinematicsError> {
    if link.0 < model.links().len() {
        Ok(())
    } else {
        Err(KinematicsError::UnknownLink {
            what: what.to_string(),
            link: link.0,
            link_count: model.links().len(),
        })
    }
}

pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<(), KinematicsError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(KinematicsError::NonFinite {
            what: what.to_string(),
        })
    }
}

pub(crate) fn check_len(what: &str, expected: usize, got: usize) -> Result<(), KinematicsError> {
    if expected == got {
        Ok(())
    } else {
        Err(KinematicsError::WrongLength {
            what: what.to_string(),
            expected,
            got,
        })
    }
}
