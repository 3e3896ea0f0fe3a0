//! Export of hand models to URDF and MJCF, and MuJoCo scenes of planned grasps.
//!
//! - [`urdf::to_urdf`]: a URDF of any loaded hand (links named as in the model, inertias,
//!   collision capsules and pads, joint limits, the coupling as `<mimic>`);
//! - [`mjcf::to_mjcf`]: an MJCF of the hand (the same body tree, hinge/slide joints, the
//!   coupling as `<equality><joint polycoef>`, position actuators with the servo gains and the
//!   stall torque);
//! - [`scene::grasp_scene`]: the hand on a mocap base and an object with the planned grasp of a
//!   gesture as the initial state (a keyframe);
//! - [`inertia`]: link inertia tensors from masses and collision geometry.
//!
//! Frames: the model's root link is the hand frame H; in the hand exports the root body sits at
//! the world origin, so world = H and MuJoCo's body positions compare with the model's forward
//! kinematics name by name. Units are SI throughout (m, rad, kg, N m).
//!
//! Both importers of the workspace read these files back (`orchard_model::urdf`,
//! `orchard_model::mjcf`), which the round-trip tests use.

pub mod inertia;
pub mod mjcf;
pub mod scene;
pub mod urdf;
mod xml;

use nalgebra::Point3;
use orchard_geometry::{GeometryModel, HandShape, Segment};
use orchard_model::{DofId, HandModel, JointId, LinkId};
use serde::Serialize;

/// Bad input to an export (the field or element at fault, and why).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
}

impl ExportError {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ExportError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// An exported document and what could not be expressed in it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Exported {
    /// The XML text.
    pub text: String,
    /// What was left out or approximated (a mesh geom, an actuator offset, ...), one line each.
    pub warnings: Vec<String>,
}

/// A pad sphere that the geometry model adds to a finger without a primitive at its tip
/// (`orchard_geometry::model` docs): exported as collision geometry of its link so that the
/// exported hand has the same pads.
pub(crate) struct ExtraPad {
    pub link: LinkId,
    pub center: Point3<f64>,
    pub radius: f64,
}

/// The pads of `geometry` that are not a primitive (or part of one) of the model's links.
pub(crate) fn extra_pads(model: &HandModel, geometry: &GeometryModel) -> Vec<ExtraPad> {
    geometry
        .objects()
        .iter()
        .filter(|o| o.segment == Segment::Fingertip)
        .filter_map(|o| match &o.shape {
            HandShape::Sphere { center, radius } => {
                let link = model.link(o.link);
                let own = link.collision.iter().any(|g| {
                    matches!(g, orchard_model::Geometry::Sphere { center: c, radius: r }
                        if c == center && r == radius)
                });
                (!own).then_some(ExtraPad {
                    link: o.link,
                    center: *center,
                    radius: *radius,
                })
            }
            _ => None,
        })
        .collect()
}

/// One dependent joint of a coupling: `q[joint] = multiplier * q[leader] + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointCouplingTerm {
    pub joint: JointId,
    pub leader: JointId,
    pub multiplier: f64,
    pub offset: f64,
}

/// For each actuator, its leader (the first DOF it drives, in DOF order) with the drive's ratio
/// and offset; `None` for an actuator that drives nothing.
pub(crate) fn leaders(model: &HandModel) -> Vec<Option<(DofId, f64, f64)>> {
    let c = model.coupling();
    (0..model.actuator_count())
        .map(|a| {
            c.dofs_of(orchard_model::ActuatorId(a)).next().map(|d| {
                let dr = c.drives[d.0];
                (d, dr.ratio, dr.offset)
            })
        })
        .collect()
}

/// The joint-to-joint relations of the coupling: every DOF that is not its actuator's leader,
/// relative to the leader (`q_d = r_d u + o_d`, `q_l = r_l u + o_l`, so
/// `q_d = (r_d / r_l) q_l + o_d - (r_d / r_l) o_l`).
pub(crate) fn coupling_terms(model: &HandModel) -> Vec<JointCouplingTerm> {
    let leaders = leaders(model);
    let mut out = Vec::new();
    for (d, drive) in model.coupling().drives.iter().enumerate() {
        let Some((lead, rl, ol)) = leaders[drive.actuator.0] else {
            continue;
        };
        if lead.0 == d {
            continue;
        }
        let m = drive.ratio / rl;
        out.push(JointCouplingTerm {
            joint: model.dofs()[d],
            leader: model.dofs()[lead.0],
            multiplier: m,
            offset: drive.offset - m * ol,
        });
    }
    out
}
