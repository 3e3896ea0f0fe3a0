//! URDF import: a [`HandModel`] from a ROS Unified Robot Description Format file.
//!
//! ```
//! use orchard_model::urdf::from_urdf_str;
//! use orchard_model::ModelSource;
//!
//! let xml = r#"<robot name="pincher">
//!   <link name="palm"/><link name="left"/><link name="right"/>
//!   <joint name="left_joint" type="revolute">
//!     <parent link="palm"/><child link="left"/>
//!     <origin xyz="0 0.02 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/>
//!     <limit lower="0" upper="1.2" effort="0.15" velocity="2"/>
//!   </joint>
//!   <joint name="right_joint" type="revolute">
//!     <parent link="palm"/><child link="right"/>
//!     <origin xyz="0 -0.02 0.05"/><axis xyz="1 0 0"/>
//!     <limit lower="-1.2" upper="0" effort="0.15" velocity="2"/>
//!     <mimic joint="left_joint" multiplier="-1"/>
//!   </joint>
//! </robot>"#;
//! let model = from_urdf_str(xml, ModelSource::Memory, None)?;
//! assert_eq!((model.dof_count(), model.actuator_count()), (2, 1));
//! assert_eq!(model.fingers().len(), 2); // two leaves below the branching palm, roles `Other`
//! # Ok::<(), orchard_model::ModelError>(())
//! ```
//!
//! For a file, [`load_urdf`] resolves meshes against the file's directory and names the file in
//! errors; model warnings (missing meshes) are in [`HandModel::warnings`].
//!
//! # Parser
//! The XML is read with `roxmltree`, not `urdf-rs`. `urdf-rs` 0.10 fills a missing `<limit>` with
//! zeros (so a revolute joint without limits, which URDF forbids, loads silently as a joint locked
//! at 0), re-serialises the document before parsing (so line numbers are lost), and reports
//! serde-xml-rs messages that do not name the link or joint at fault. Here every error names the
//! file, the element (`joint 'joint_3.0' limit`) and, in the message, the line of the element.
//!
//! # What is read
//! - `<joint>`: types `revolute`, `continuous`, `prismatic`, `fixed` (`floating` and `planar` are
//!   rejected: a hand model has one-DOF joints only). `<origin xyz rpy>` with URDF's fixed-axis
//!   roll-pitch-yaw, `R = Rz(yaw) Ry(pitch) Rx(roll)`; `<axis xyz>` (default `1 0 0`, normalised;
//!   a zero axis is an error); `<limit lower upper effort velocity>` (required for revolute and
//!   prismatic joints; `effort` and `velocity` are required attributes, `lower`/`upper` default to
//!   0 as in the URDF specification); `<mimic joint multiplier offset>`.
//! - `<link>`: `<inertial>` mass (kg) and origin (centre of mass; the inertia tensor and the
//!   inertial frame's rotation are not kept, [`crate::Link`] has no field for them); `<collision>`
//!   geometry: `box` (size = full extents), `cylinder` (along z of its origin), `sphere`, `mesh`
//!   and the non-standard `capsule` (radius, length along z). `<visual>` geometry is checked and
//!   its meshes are looked for, but it is not stored (collision geometry only).
//! - Everything else (`material`, `transmission`, `gazebo`, `dynamics`, ...) is ignored. Files
//!   that still contain `xacro:` macros are rejected with a hint to run xacro first.
//!
//! # Actuators and couplings
//! Every movable joint without `<mimic>` gets its own [`crate::Actuator`] named after the joint,
//! with the joint's limits and `stall_torque` = the joint's effort limit (when > 0), and drives it
//! with ratio 1, offset 0. A mimic joint `q_m = multiplier * q_j + offset` is driven by the
//! actuator of the joint it mimics; chains of mimics are composed. A mimic cycle, a mimic of an
//! unknown or fixed joint, or a zero multiplier is an error (see [`coupling`]).
//!
//! # Meshes
//! Mesh files are looked for (see [`mesh`]): `package://pkg/rest` by searching upwards from the
//! URDF's directory for a directory named `pkg`, `file://` and absolute paths as they are,
//! relative paths against the URDF's directory. A mesh that is found becomes a
//! [`crate::Geometry::Mesh`] with `resolved: true` and `filename` = the path where it was found;
//! one that cannot be found keeps the file's reference in `filename`, has `resolved: false`, and
//! gives one [`crate::ModelWarning`] per distinct reference, naming the first link that uses it
//! (and how many others do). Meshes are not read: their scale and pose are kept for a consumer.
//!
//! # Fingers
//! URDF has no notion of fingers; [`infer_fingers`] guesses them from the tree and names (see
//! [`fingers`] for the rule). To choose fingers yourself, call [`urdf_parts`], fill
//! `parts.fingers`, and call [`HandModel::new`].
//!
//! # Frames and units
//! URDF is SI already (m, rad, kg, N, N m); nothing is converted. The model's root link is the
//! URDF's root link, so its frame is the hand frame of the model (for the Allegro and Shadow files
//! it is not the paper's frame H).

pub mod coupling;
pub mod fingers;
pub mod mesh;
mod parse;

use std::path::Path;

use crate::error::ModelError;
use crate::model::{HandModel, ModelParts, ModelSource};

pub use fingers::{finger_role_from_name, infer_fingers};

/// Loads a URDF file. Mesh paths are resolved against the file's directory.
///
/// Errors: the file cannot be read ([`ModelError::Io`]), is malformed XML or misses a required
/// element/attribute ([`ModelError::Syntax`], with line and column), or describes an invalid
/// model ([`ModelError::Invalid`]: unknown link, cycle, two parents, NaN, lower > upper, ...).
pub fn load_urdf(path: &Path) -> Result<HandModel, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        source_name: path.display().to_string(),
        message: e.to_string(),
    })?;
    let base_dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    from_urdf_str(
        &text,
        ModelSource::File(path.to_path_buf()),
        Some(&base_dir),
    )
}

/// Builds a model from URDF text. `source` is used in messages; `base_dir` is the directory that
/// relative and `package://` mesh paths are resolved against (`None`: meshes other than absolute
/// paths are reported unresolved). Fingers are inferred with [`infer_fingers`].
pub fn from_urdf_str(
    text: &str,
    source: ModelSource,
    base_dir: Option<&Path>,
) -> Result<HandModel, ModelError> {
    let mut parts = urdf_parts(text, &source, base_dir)?;
    // Validate the topology first; finger inference works on the checked, ordered tree.
    let unfingered = HandModel::new(parts.clone(), source.clone())?;
    parts.fingers = infer_fingers(&unfingered);
    // Actuators in DOF order (they are named after their joints), so that without mimics the
    // coupling matrix is the identity.
    let dof_names = unfingered.dof_names();
    parts
        .actuators
        .sort_by_key(|a| dof_names.iter().position(|&n| n == a.name));
    HandModel::new(parts, source)
}

/// The unchecked [`ModelParts`] of a URDF document, without fingers (`parts.fingers` is empty).
///
/// Use this to supply your own fingers (or change anything else) before [`HandModel::new`],
/// which checks the whole tree. Errors are as for [`from_urdf_str`], except cycles and a missing
/// or second root link, which only [`HandModel::new`] finds. Actuators are in file order here
/// ([`from_urdf_str`] puts them in DOF order).
pub fn urdf_parts(
    text: &str,
    source: &ModelSource,
    base_dir: Option<&Path>,
) -> Result<ModelParts, ModelError> {
    parse::parse(text, &source_name(source), base_dir)
}

/// The name of a source as it appears in messages (same form as [`HandModel::new`]'s).
fn source_name(source: &ModelSource) -> String {
    match source {
        ModelSource::Builtin(n) => format!("<builtin {n}>"),
        ModelSource::File(p) => p.display().to_string(),
        ModelSource::Memory => "<memory>".to_string(),
    }
}
