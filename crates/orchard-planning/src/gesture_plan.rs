//! A named gesture on a named object: the gesture library, the object library and
//! [`crate::plan::plan_grasp`] put together, and the paper's Table 2 groups planned side by
//! side with the paper's outcome.
//!
//! # From a gesture to a [`PlanTarget`] (the rule)
//! - preshape and synergy: the resolved gesture's actuator vectors;
//! - required contacts: each involved finger with the segments the gesture expects it to touch
//!   (at least one must touch); the palm when the gesture expects it; fingers not involved must
//!   not touch;
//! - placement: the gesture's rule puts the object's centre at
//!   `anchor + size_factor * size / 2 * direction` (H), `size` the object's extent along the
//!   approach direction (a sphere's diameter); the object's long axis (a cylinder's or
//!   capsule's axis, an ellipsoid's longest semi-axis, a box's or compound's longest bounding-box
//!   side) is turned onto the gesture's `axis` when it gives one;
//! - gravity: the gesture's working orientation, at standard gravity.

use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orchard_geometry::{GeometryModel, Segment};
use orchard_model::HandModel;
use orchard_object::{Object, Shape};
use serde::Serialize;

use crate::fingertip_analysis::STANDARD_GRAVITY;
use crate::gesture::{GestureLibrary, ResolvedGesture};
use crate::plan::{plan_grasp, GraspPlan, PlanOptions, PlanTarget};
use crate::PlanningError;

/// The unit long axis of a shape in its own frame (see the module docs).
pub fn long_axis(shape: &Shape) -> Vector3<f64> {
    let argmax = |v: &Vector3<f64>| {
        let mut e = Vector3::zeros();
        e[v.iamax()] = 1.0;
        e
    };
    match shape {
        Shape::Cylinder { .. } | Shape::Capsule { .. } => Vector3::z(),
        Shape::Ellipsoid { semi_axes } => argmax(semi_axes),
        Shape::Box { half_extents } => argmax(half_extents),
        Shape::Sphere { .. } => Vector3::x(),
        other => argmax(&other.aabb(&Isometry3::identity()).size()),
    }
}

/// The plan target of `gesture` (resolved for `model`) on `object` (see the module docs).
pub fn plan_target(
    gesture: &ResolvedGesture,
    object: &Object,
) -> Result<PlanTarget, PlanningError> {
    let g = gesture.gesture();
    let shape = object.shape().ok_or_else(|| {
        PlanningError::invalid("object.shape", "an object to grasp needs a shape")
    })?;
    let placement = g.placement();
    let rotation = match placement.axis_h {
        Some(axis) => {
            let from = long_axis(shape);
            UnitQuaternion::rotation_between(&from, &axis.into_inner()).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
            })
        }
        None => UnitQuaternion::identity(),
    };
    // Extent of the rotated object along the approach direction.
    let dir = placement.direction_h.into_inner();
    let aabb = shape.aabb(&Isometry3::from_parts(Translation3::identity(), rotation));
    let size = aabb.size().component_mul(&dir.abs()).sum().max(1e-6);
    let center = placement.object_center_h(size);
    // Centre the object's centroid (its shape frame origin) at the placement point.
    let nominal = Isometry3::from_parts(Translation3::from(center.coords), rotation);
    let mut required = Vec::new();
    let mut palm_contact = false;
    for f in gesture.involved_fingers() {
        let segments: Vec<Segment> = gesture
            .expected_segments()
            .iter()
            .filter(|e| e.finger == Some(*f))
            .map(|e| e.segment)
            .collect();
        if !segments.is_empty() {
            required.push((*f, segments));
        }
    }
    if gesture.palm_contact() {
        palm_contact = true;
    }
    let n_fingers = gesture.roles().len();
    let not_involved = (0..n_fingers)
        .filter(|f| !gesture.involved_fingers().contains(f))
        .collect();
    Ok(PlanTarget {
        gesture: g.name().to_string(),
        preshape: gesture.preshape().clone(),
        synergy: gesture.synergy().clone(),
        required,
        not_involved,
        palm_contact,
        nominal_hand_from_object: nominal,
        gravity_h: g.orientation().gravity_direction_h().into_inner() * STANDARD_GRAVITY,
    })
}

/// Plans the gesture `gesture` of `library` on `object`. Unknown names are errors that list the
/// known ones.
pub fn plan_gesture(
    model: &HandModel,
    library: &GestureLibrary,
    gesture: &str,
    object: &Object,
    options: &PlanOptions,
) -> Result<GraspPlan, PlanningError> {
    let geometry = GeometryModel::from_hand(model)
        .map_err(|e| PlanningError::invalid("model.collision", e.to_string()))?;
    let g = library
        .gesture(gesture)
        .map_err(|e| PlanningError::invalid("gesture", e.to_string()))?;
    let resolved = g
        .validate_for(model)
        .map_err(|e| PlanningError::invalid("gesture", e.to_string()))?;
    let target = plan_target(&resolved, object)?;
    plan_grasp(model, &geometry, &target, object, options)
}

/// One Table 2 group planned.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Row {
    pub group: String,
    pub paper_label: String,
    pub gesture: String,
    pub object: String,
    /// The plan's status name.
    pub status: String,
    /// Why, when not stable.
    pub reason: Option<String>,
    pub stable: bool,
    /// Success rate the paper reports (eq. 38), in [0, 1].
    pub paper_success_rate: f64,
    /// Whether the model's outcome (stable or not) matches the paper's (100 % or 0 %).
    pub agrees_with_paper: bool,
    pub contacts: usize,
    pub dynamic_margin: Option<f64>,
    pub evaluations: usize,
    pub elapsed_s: f64,
    pub plan: GraspPlan,
}

/// The nine Table 2 groups.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Report {
    pub groups: Vec<Table2Row>,
    /// Groups whose outcome matches the paper's.
    pub agreements: usize,
    pub elapsed_s: f64,
}

/// Plans every Table 2 group of `library` with the objects of `objects` (see
/// [`orchard_object::builtin_objects`]).
pub fn plan_table2(
    model: &HandModel,
    library: &GestureLibrary,
    objects: &[Object],
    options: &PlanOptions,
) -> Result<Table2Report, PlanningError> {
    let start = Instant::now();
    let mut groups = Vec::new();
    for row in library.table2() {
        let object = orchard_object::find_object(objects, &row.object)
            .map_err(|e| PlanningError::invalid("object", e.to_string()))?;
        let plan = plan_gesture(model, library, &row.gesture, object, options)?;
        let stable = plan.status.is_stable();
        let reason = (!stable).then(|| plan.status.to_string());
        let paper_stable = row.paper_success_rate >= 0.5;
        groups.push(Table2Row {
            group: row.group.clone(),
            paper_label: row.paper_label.clone(),
            gesture: row.gesture.clone(),
            object: row.object.clone(),
            status: plan.status.name().to_string(),
            reason,
            stable,
            paper_success_rate: row.paper_success_rate,
            agrees_with_paper: stable == paper_stable,
            contacts: plan.contacts.len(),
            dynamic_margin: plan.dynamic_margin,
            evaluations: plan.evaluations,
            elapsed_s: plan.elapsed_s,
            plan,
        });
    }
    let agreements = groups.iter().filter(|g| g.agrees_with_paper).count();
    Ok(Table2Report {
        groups,
        agreements,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
