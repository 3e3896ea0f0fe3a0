//! Errors of the viewer: bad input, named by field, and I/O of the server.

use thiserror::Error;

/// Why a scene or page could not be built, or the server could not run.
#[derive(Debug, Error)]
pub enum ViewerError {
    /// A field of the request or of its data is unusable.
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// Grasp planning failed on bad input (unknown gesture, object without a shape, ...).
    #[error("planning: {0}")]
    Planning(#[from] orchard_planning::PlanningError),
    /// The hand's collision geometry is invalid.
    #[error("model collision geometry: {0}")]
    Geometry(#[from] orchard_geometry::GeometryError),
    /// The model's actuator ranges are unusable.
    #[error("model: {0}")]
    Model(#[from] orchard_model::ModelError),
    /// Workspace sampling failed.
    #[error("workspace: {0}")]
    Workspace(#[from] orchard_kinematics::workspace::WorkspaceError),
    /// The scene could not be serialised (a non-finite number).
    #[error("scene JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The server could not bind or serve.
    #[error("server: {0}")]
    Io(#[from] std::io::Error),
}

impl ViewerError {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ViewerError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}
