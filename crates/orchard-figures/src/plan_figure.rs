//! A planned grasp as a [`GraspScene`]: the hand's collision primitives at the plan's
//! configuration, the object at its planned pose, the contacts and their forces.

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use orchard_geometry::{GeometryData, GeometryModel, HandShape};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::HandModel;
use orchard_object::Object;
use orchard_planning::plan::GraspPlan;

use crate::grasp_figure::{GraspScene, SceneContact, ScenePrimitive, SceneShape};

/// The scene of `plan` for `model` (whose geometry is `geometry`) holding `object`. Joints the
/// plan does not name stay at zero.
pub fn plan_scene(
    model: &HandModel,
    geometry: &GeometryModel,
    plan: &GraspPlan,
    object: &Object,
) -> GraspScene {
    let mut q = model.zero_joints();
    for (i, name) in model.dof_names().iter().enumerate() {
        if let Some(v) = plan.configuration.get(*name) {
            q[i] = *v;
        }
    }
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, &mut kin, &q);
    let mut data = GeometryData::new(geometry);
    data.update(geometry, &kin.hand_from_link);
    let hand = geometry
        .objects()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let (a_h, b_h) = data.core_h(i);
            let kind = match &o.shape {
                HandShape::Capsule { radius, .. } => SceneShape::Capsule {
                    a_h,
                    b_h,
                    radius: *radius,
                },
                HandShape::Sphere { radius, .. } => SceneShape::Sphere {
                    center_h: a_h,
                    radius: *radius,
                },
                HandShape::Box { half_extents, .. } => SceneShape::Box {
                    pose_h: *data.hand_from_shape(i),
                    half_extents: *half_extents,
                },
                HandShape::Cylinder {
                    radius,
                    half_length,
                    ..
                } => {
                    // Drawn as the capsule of its axis (the outline differs only at the caps).
                    let pose = data.hand_from_shape(i);
                    SceneShape::Capsule {
                        a_h: pose * Point3::new(0.0, 0.0, -half_length),
                        b_h: pose * Point3::new(0.0, 0.0, *half_length),
                        radius: *radius,
                    }
                }
            };
            ScenePrimitive {
                finger: o.finger.map(|f| model.fingers()[f].role.name().to_string()),
                label: o.name.clone(),
                kind,
            }
        })
        .collect();
    let [w, x, y, z] = plan.object_orientation_h;
    let [px, py, pz] = plan.object_position_h;
    let hand_from_object = Isometry3::from_parts(
        Translation3::new(px, py, pz),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    );
    let contacts = plan
        .contacts
        .iter()
        .map(|c| SceneContact {
            position_h: Point3::from(Vector3::from(c.position_h)),
            normal_h: Vector3::from(c.normal_h),
            force_h: c.force_h.map(Vector3::from),
            label: match &c.finger {
                Some(f) => format!("{f} {}", c.segment.name()),
                None => "palm".into(),
            },
        })
        .collect();
    GraspScene {
        title: format!(
            "{} on {}: {}",
            plan.gesture,
            plan.object,
            plan.status.name()
        ),
        hand,
        object: object.shape().map(|s| (s.clone(), hand_from_object)),
        contacts,
    }
}
