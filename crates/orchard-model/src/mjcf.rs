//! MJCF import: a [`HandModel`] from a MuJoCo model file, as MuJoCo itself and the MuJoCo
//! Menagerie write hands.
//!
//! ```
//! use orchard_model::mjcf::from_mjcf_str;
//! use orchard_model::ModelSource;
//!
//! let xml = r#"<mujoco model="pincher">
//!   <compiler angle="radian"/>
//!   <default><default class="finger"><joint axis="1 0 0" range="0 1.2"/>
//!     <geom type="capsule" size="0.008"/></default></default>
//!   <worldbody><body name="palm">
//!     <body name="left" pos="0 0.02 0.05" childclass="finger">
//!       <joint name="left_joint"/><geom fromto="0 0 0 0 0 0.04"/></body>
//!     <body name="right" pos="0 -0.02 0.05" childclass="finger">
//!       <joint name="right_joint" range="-1.2 0"/><geom fromto="0 0 0 0 0 0.04"/></body>
//!   </body></worldbody>
//!   <equality><joint joint1="right_joint" joint2="left_joint" polycoef="0 -1 0 0 0"/></equality>
//! </mujoco>"#;
//! let model = from_mjcf_str(xml, ModelSource::Memory)?;
//! assert_eq!((model.dof_count(), model.actuator_count()), (2, 1));
//! # Ok::<(), orchard_model::ModelError>(())
//! ```
//!
//! # What is read
//! - `<compiler angle eulerseq>` (MJCF's default unit is the degree; `eulerseq` default `xyz`,
//!   lower case intrinsic, upper case extrinsic);
//! - `<default>` classes, nested (a class inherits its parent's values; the top one is `main`),
//!   for `joint`, `geom` and the actuators; an element's class is its `class`, else the
//!   `childclass` of the nearest enclosing body (the body's own included), else `main`;
//! - the `<worldbody>` tree: every `<body>` becomes a link of its name, at `pos` and the
//!   orientation given by `quat` (w x y z), `axisangle`, `euler`, `xyaxes` or `zaxis`. The root
//!   link is the single top-level body (its placement in the world is dropped: the model frame is
//!   its frame, a warning says so when it is not the identity); with several top-level bodies, or
//!   one with joints, a root link `world` is added;
//! - `<joint>` of type `hinge` (revolute; unlimited: continuous) and `slide` (prismatic), with
//!   `pos`, `axis` (default `0 0 1`), `range`, `limited` (`auto`: limited when a range is given,
//!   MuJoCo's `autolimits`). A body with one joint at its origin is one link; a joint with a
//!   `pos`, or several joints in one body (MuJoCo applies them in order, each about its own
//!   anchor), give intermediate massless links named `<body>/<joint>` and a fixed joint
//!   `<body>/<joint>/anchor` back to the body frame, so the body's link has MuJoCo's pose.
//!   `free` and `ball` joints are errors (hand models have one-DOF joints);
//! - `<inertial mass pos>` (mass and centre of mass; the tensor is not kept, as for URDF); a
//!   body without one has mass 0 (MuJoCo would infer it from the geoms);
//! - geoms that collide (`contype` or `conaffinity` non-zero, MuJoCo's default 1; Menagerie's
//!   visual classes set both to 0 and are skipped) as collision geometry: `sphere` (the default
//!   type), `capsule` and `cylinder` (`size` radius and half-length, or `fromto`), `box` (`size`
//!   = half extents), `mesh` (kept as an unresolved [`crate::Geometry::Mesh`] reference, with a
//!   warning); other types are skipped with a warning;
//! - `<equality><joint joint1 joint2 polycoef>`: `q1 = c0 + c1 q2` becomes a coupling, exactly
//!   like URDF's `<mimic joint=joint2 multiplier=c1 offset=c0>` on joint1 (see
//!   [`crate::urdf::coupling`]); non-zero `c2..c4`, or no `joint2`, are errors;
//! - `<actuator>` elements with a `joint` (`position`, `motor`, `general`, `velocity`,
//!   `intvelocity`, `damper`): the actuator of an independent joint `J` takes the element's name,
//!   `gear` g (the actuator position is `u = g q_J`, so every joint it drives gets `ratio / g`),
//!   `ctrlrange` as its limits (else J's range times g) and the larger `|forcerange|` as its stall
//!   torque. Independent joints without an actuator element get one named after them, as for
//!   URDF. Tendon and site transmissions are skipped with a warning.
//!
//! Errors name the file, the element (`body 'ff_distal' joint`, `equality joint #2`) and, in the
//! message, the line. Fingers are inferred from the tree like URDF's
//! ([`crate::urdf::infer_fingers`]). Everything is SI already; nothing but angles is converted.

mod parse;

use std::path::Path;

use crate::error::ModelError;
use crate::model::{HandModel, ModelParts, ModelSource};

/// Loads an MJCF file.
pub fn load_mjcf(path: &Path) -> Result<HandModel, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        source_name: path.display().to_string(),
        message: e.to_string(),
    })?;
    from_mjcf_str(&text, ModelSource::File(path.to_path_buf()))
}

/// Builds a model from MJCF text (see the module docs); `source` is used in messages.
pub fn from_mjcf_str(text: &str, source: ModelSource) -> Result<HandModel, ModelError> {
    let mut parts = mjcf_parts(text, &source)?;
    let unfingered = HandModel::new(parts.clone(), source.clone())?;
    parts.fingers = crate::urdf::infer_fingers(&unfingered);
    HandModel::new(parts, source)
}

/// The unchecked [`ModelParts`] of an MJCF document, without fingers.
pub fn mjcf_parts(text: &str, source: &ModelSource) -> Result<ModelParts, ModelError> {
    let name = match source {
        ModelSource::Builtin(n) => format!("<builtin {n}>"),
        ModelSource::File(p) => p.display().to_string(),
        ModelSource::Memory => "<memory>".to_string(),
    };
    parse::parse(text, &name)
}
