//! [`Gesture::validate_for`]: a gesture resolved against a hand model ([`ResolvedGesture`]).
//!
//! Resolution maps finger names to indices into `model.fingers()` and actuator names to
//! [`ActuatorId`]s, and checks what needs the model: every finger of the hand has a role; the
//! preshape and the rest posture together name every actuator once, the preshape's actuators
//! being exactly those that drive a joint of an involved finger; every angle lies within its
//! actuator's limits and drives every coupled joint within that joint's limits; synergy
//! actuators exist. The preshape, rest posture and synergy become actuator-space vectors, so the
//! joint motion follows from the coupling (`dq = A du`, [`orchard_model::Coupling`]): a coupled
//! joint such as `ring_swing` cannot be given a speed of its own.

use std::collections::BTreeSet;

use orchard_model::{ActuatorId, ActuatorVector, HandModel, JointVector};

use super::error::GestureError;
use super::types::{ActuatorAngle, Gesture, GestureRole, Segment};

/// Tolerance on limits, rad (angles are written in whole or tenth degrees).
const LIMIT_TOL: f64 = 1e-9;

/// A segment expected to touch: on a finger (index into `model.fingers()`) or the palm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ExpectedSegment {
    /// `None` for the palm.
    pub finger: Option<usize>,
    pub segment: Segment,
}

/// A gesture checked against a hand model, with everything in the model's terms.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedGesture {
    gesture: Gesture,
    preshape: ActuatorVector,
    synergy: ActuatorVector,
    preshape_joints: JointVector,
    synergy_joints: JointVector,
    roles: Vec<GestureRole>,
    involved_fingers: Vec<usize>,
    expected_segments: Vec<ExpectedSegment>,
}

impl ResolvedGesture {
    /// The gesture as read from the file.
    pub fn gesture(&self) -> &Gesture {
        &self.gesture
    }
    pub fn name(&self) -> &str {
        self.gesture.name()
    }
    /// Every actuator's starting angle (rad): the preshape of the involved fingers and the rest
    /// posture of the others.
    pub fn preshape(&self) -> &ActuatorVector {
        &self.preshape
    }
    /// Relative closing speeds per actuator, >= 0, scaled so that the largest is 1; zero for the
    /// actuators that hold still (the rest posture among them). Each actuator advances at its
    /// speed until its link, or a link distal to it on the same finger, touches the object.
    pub fn synergy(&self) -> &ActuatorVector {
        &self.synergy
    }
    /// The preshape in joint space, through the coupling (rad).
    pub fn preshape_joints(&self) -> &JointVector {
        &self.preshape_joints
    }
    /// The synergy in joint space, `A * synergy` through the coupling: the coupled swing joints
    /// move together, as their shared actuator dictates.
    pub fn synergy_joint_velocities(&self) -> &JointVector {
        &self.synergy_joints
    }
    /// The role of each finger, indexed like `model.fingers()`.
    pub fn roles(&self) -> &[GestureRole] {
        &self.roles
    }
    /// Indices into `model.fingers()` of the involved fingers, in the model's finger order.
    pub fn involved_fingers(&self) -> &[usize] {
        &self.involved_fingers
    }
    /// The segments expected to touch (the palm last, when expected).
    pub fn expected_segments(&self) -> &[ExpectedSegment] {
        &self.expected_segments
    }
    /// True when the object is expected to touch the palm.
    pub fn palm_contact(&self) -> bool {
        self.gesture.palm_contact()
    }
}

impl Gesture {
    /// Resolves and checks the gesture against `model`: finger names become indices into
    /// `model.fingers()` and every finger of the hand needs an entry; actuator names become
    /// [`ActuatorId`]s (a joint name is rejected with the actuator that drives it); the preshape
    /// and the rest posture together name every actuator once, the preshape's being exactly
    /// those that drive a joint of an involved finger; every angle lies within its actuator's
    /// limits and drives each coupled joint within that joint's limits. Errors name the
    /// gesture's file, the gesture and the field.
    pub fn validate_for(&self, model: &HandModel) -> Result<ResolvedGesture, GestureError> {
        let el = self.element();
        let bad = |field: &str, msg: String| GestureError::invalid(&self.origin, &el, field, msg);

        // Fingers: every finger of the hand has exactly one entry.
        let mut roles: Vec<Option<GestureRole>> = vec![None; model.fingers().len()];
        let mut expected_segments = Vec::new();
        for (i, f) in self.fingers.iter().enumerate() {
            let Some(index) = model.fingers().iter().position(|mf| mf.name == f.finger) else {
                return Err(bad(
                    &format!("fingers[{i}].finger"),
                    format!(
                        "the hand '{}' has no finger \"{}\" (its fingers: {})",
                        model.name(),
                        f.finger,
                        finger_names(model)
                    ),
                ));
            };
            roles[index] = Some(f.role);
            expected_segments.extend(f.segments.iter().map(|&segment| ExpectedSegment {
                finger: Some(index),
                segment,
            }));
        }
        let mut missing = model
            .fingers()
            .iter()
            .zip(&roles)
            .filter(|(_, r)| r.is_none())
            .map(|(f, _)| f.name.as_str());
        if let Some(first) = missing.next() {
            return Err(bad(
                "fingers",
                format!(
                    "the hand's finger \"{first}\" has no entry (give it a role; \
                     role = \"not_involved\" for a finger that stays out of the grasp)"
                ),
            ));
        }
        let roles: Vec<GestureRole> = roles.into_iter().map(|r| r.expect("checked")).collect();
        let involved_fingers: Vec<usize> = (0..roles.len())
            .filter(|&i| roles[i].is_involved())
            .collect();
        // Segments sorted by finger in model order, the palm last.
        expected_segments.sort_by_key(|s: &ExpectedSegment| s.finger);
        if self.palm_contact {
            expected_segments.push(ExpectedSegment {
                finger: None,
                segment: Segment::Palm,
            });
        }

        // Which fingers each actuator drives (through the coupling).
        let finger_of_joint = |joint: orchard_model::JointId| {
            model
                .fingers()
                .iter()
                .position(|f| f.joints.contains(&joint))
        };
        let driven: Vec<BTreeSet<usize>> = (0..model.actuator_count())
            .map(|a| {
                model
                    .coupling()
                    .dofs_of(ActuatorId(a))
                    .filter_map(|d| finger_of_joint(model.dofs()[d.0]))
                    .collect()
            })
            .collect();

        let mut angle_of: Vec<Option<f64>> = vec![None; model.actuator_count()];
        for (table, list, in_preshape) in [
            ("preshape_deg", &self.preshape, true),
            ("rest_deg", &self.rest, false),
        ] {
            for ActuatorAngle { actuator, angle } in list {
                let field = format!("{table}.{actuator}");
                let id = actuator_id(model, actuator).map_err(|m| bad(&field, m))?;
                let drives_involved = driven[id.0].iter().any(|&f| roles[f].is_involved());
                if in_preshape && !drives_involved {
                    return Err(bad(
                        &field,
                        format!(
                            "drives only fingers that are not involved ({}): move it to rest_deg",
                            names_of(model, &driven[id.0])
                        ),
                    ));
                }
                if !in_preshape && drives_involved {
                    return Err(bad(
                        &field,
                        format!(
                            "drives an involved finger ({}): move it to preshape_deg",
                            names_of(model, &driven[id.0])
                        ),
                    ));
                }
                check_limits(model, id, *angle).map_err(|m| bad(&field, m))?;
                angle_of[id.0] = Some(*angle);
            }
        }
        if let Some(a) = angle_of.iter().position(Option::is_none) {
            let name = &model.actuators()[a].name;
            let table = if driven[a].iter().any(|&f| roles[f].is_involved()) {
                "preshape_deg"
            } else {
                "rest_deg"
            };
            return Err(bad(
                &format!("{table}.{name}"),
                "missing: every actuator of the hand needs a starting angle".into(),
            ));
        }
        let preshape = ActuatorVector::from_vec(angle_of.into_iter().map(|a| a.unwrap()).collect());

        let mut synergy = ActuatorVector::zeros(model.actuator_count());
        for s in &self.synergy {
            let id = actuator_id(model, &s.actuator)
                .map_err(|m| bad(&format!("synergy.{}", s.actuator), m))?;
            synergy[id.0] = s.speed;
        }
        let max = synergy.as_slice().iter().cloned().fold(0.0, f64::max);
        // max > 0: the file check requires one positive speed.
        synergy.as_mut_slice().iter_mut().for_each(|v| *v /= max);

        let preshape_joints = model.joints_from_actuators(&preshape);
        let synergy_joints = model.coupling().joint_velocities(&synergy);
        Ok(ResolvedGesture {
            gesture: self.clone(),
            preshape,
            synergy,
            preshape_joints,
            synergy_joints,
            roles,
            involved_fingers,
            expected_segments,
        })
    }
}

fn finger_names(model: &HandModel) -> String {
    model
        .fingers()
        .iter()
        .map(|f| f.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn names_of(model: &HandModel, fingers: &BTreeSet<usize>) -> String {
    if fingers.is_empty() {
        return "no finger".into();
    }
    fingers
        .iter()
        .map(|&f| model.fingers()[f].name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The actuator of that name; for a joint name, the message says which actuator drives it.
fn actuator_id(model: &HandModel, name: &str) -> Result<ActuatorId, String> {
    if let Some(id) = model.actuator_id(name) {
        return Ok(id);
    }
    if let Some(dof) = model.dof_id(name) {
        let drive = &model.coupling().drives[dof.0];
        let actuator = &model.actuators()[drive.actuator.0].name;
        let shared: Vec<&str> = model
            .coupling()
            .dofs_of(drive.actuator)
            .map(|d| model.dof_joint(d).name.as_str())
            .collect();
        return Err(format!(
            "\"{name}\" is a joint, not an actuator: it is driven by actuator \"{actuator}\" \
             (which moves {}); gestures give actuator angles and speeds so that couplings hold",
            shared.join(" and ")
        ));
    }
    Err(format!(
        "unknown actuator \"{name}\" (the hand '{}' has: {})",
        model.name(),
        model
            .actuators()
            .iter()
            .map(|a| a.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// The angle within the actuator's limits, and every joint it drives within the joint's.
fn check_limits(model: &HandModel, id: ActuatorId, angle: f64) -> Result<(), String> {
    let deg = |x: f64| {
        let d = x.to_degrees();
        // Print limits like the file writes them (no float noise).
        let r = (d * 1e6).round() / 1e6;
        format!("{r}")
    };
    let lim = model.actuators()[id.0].limits;
    if angle > lim.upper + LIMIT_TOL {
        return Err(format!(
            "{} deg is above the actuator's upper limit {} deg",
            deg(angle),
            deg(lim.upper)
        ));
    }
    if angle < lim.lower - LIMIT_TOL {
        return Err(format!(
            "{} deg is below the actuator's lower limit {} deg",
            deg(angle),
            deg(lim.lower)
        ));
    }
    for dof in model.coupling().dofs_of(id) {
        let drive = &model.coupling().drives[dof.0];
        let q = drive.ratio * angle + drive.offset;
        let joint = model.dof_joint(dof);
        if !joint.limits.contains(q, LIMIT_TOL) {
            return Err(format!(
                "{} deg drives joint {} to {} deg, outside its limits [{}, {}] deg",
                deg(angle),
                joint.name,
                deg(q),
                deg(joint.limits.lower),
                deg(joint.limits.upper)
            ));
        }
    }
    Ok(())
}
