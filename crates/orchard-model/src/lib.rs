//! Hand models for dexterous-grasp analysis.
//!
//! A [`HandModel`] is an immutable description of a hand: a tree of [`Link`]s connected by
//! [`Joint`]s, the [`Actuator`]s that drive the joints through a [`Coupling`], the fingers and their
//! roles, link collision geometry and masses. Algorithms (kinematics, contact, grasping) take a
//! `&HandModel` plus their own per-evaluation buffers, in the style of Pinocchio's `Model`/`Data`.
//!
//! Conventions:
//! - SI units everywhere inside (m, rad, kg, N m, A). Files may use mm/deg/g, with the unit in the
//!   field name; loaders convert at the edge.
//! - The root link is the hand frame H of the paper (section 3.1): origin at the middle finger's
//!   base joint, x along the fingers, z from the middle finger's base toward the ring finger's,
//!   y = z x x.
//! - Joint positions and actuator positions are different vector types ([`JointVector`],
//!   [`ActuatorVector`]); the coupling maps one to the other.

pub mod actuator_range;
pub mod builtin;
pub mod dh;
pub mod error;
pub mod joint_config;
pub mod mjcf;
pub mod model;
pub mod model_file;
pub mod ranges;
pub mod urdf;
pub mod vectors;
mod xml;

pub use actuator_range::{
    feasible_actuator_range, feasible_actuator_ranges, representative_position,
};
pub use error::{ModelError, ModelWarning};
pub use model::*;
pub use vectors::{ActuatorVector, JointVector};

pub use builtin::{orchard_hand, ORCHARD_HAND_TOML};
pub use model_file::from_toml_str;

/// Loads a hand model from a file, by extension: `.toml` (the model file format, see
/// [`model_file`]), `.urdf` (see [`urdf::load_urdf`]) or `.xml`/`.mjcf` (MJCF, see
/// [`mjcf::load_mjcf`]). Any other extension is
/// [`ModelError::UnknownFormat`].
pub fn load_model(path: &std::path::Path) -> Result<HandModel, ModelError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("toml") => model_file::load_toml(path),
        Some("urdf") => urdf::load_urdf(path),
        Some("xml") | Some("mjcf") => mjcf::load_mjcf(path),
        _ => Err(ModelError::UnknownFormat {
            source_name: path.display().to_string(),
        }),
    }
}
