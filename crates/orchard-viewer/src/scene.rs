//! The [`ViewerScene`]: everything the page draws, as serde JSON, in SI units.
//!
//! Frames: hand primitives in their link frame (the page places the links by its own forward
//! kinematics from [`ViewerScene::joints`], see the crate docs); the object, contacts, arrows,
//! cones and workspace clouds in the hand frame H. Poses are `parent_from_child` as a
//! translation (m) and a unit quaternion `[w, x, y, z]`.
//!
//! Signs: a contact's `normal_h` points into the object, its `force_h` is the force of the hand
//! on the object. The page draws the object translucent, the force as an arrow from the contact
//! point into the object (`p` to `p + force_scale * force_h`) and the friction cone of
//! half-angle `atan(mu)` with its apex at the contact point, opening into the object (axis
//! `normal_h`), so that an arrow inside its cone is a force inside the Coulomb cone.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use orchard_geometry::{GeometryModel, HandShape, Segment};
use orchard_kinematics::workspace::{role_colour, sample_workspaces, WorkspaceOptions};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::{
    feasible_actuator_ranges, representative_position, ActuatorVector, HandModel, JointKind,
    JointVector,
};
use orchard_object::{Object, Shape};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_gesture;
use orchard_planning::plan::{GraspPlan, PlanOptions};
use serde::Serialize;

use crate::ViewerError;

/// A rigid placement: translation, m, and unit quaternion `[w, x, y, z]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pose {
    pub translation: [f64; 3],
    pub rotation_wxyz: [f64; 4],
}

impl From<&Isometry3<f64>> for Pose {
    fn from(p: &Isometry3<f64>) -> Self {
        let t = p.translation.vector;
        let q = p.rotation.quaternion();
        Pose {
            translation: [t.x, t.y, t.z],
            rotation_wxyz: [q.w, q.i, q.j, q.k],
        }
    }
}

impl Pose {
    /// The isometry of this pose.
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.translation;
        let [w, i, j, k] = self.rotation_wxyz;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(Quaternion::new(w, i, j, k)),
        )
    }
}

/// A shape of the scene in its own frame (link frame for hand primitives, O for the object).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SceneShape {
    /// The segment `a`-`b` swept by a ball.
    Capsule {
        a: [f64; 3],
        b: [f64; 3],
        radius: f64,
    },
    Sphere {
        center: [f64; 3],
        radius: f64,
    },
    /// A box `[-h, h]` per axis of `pose`.
    Box {
        pose: Pose,
        half_extents: [f64; 3],
    },
    /// A solid cylinder along the z axis of `pose`, `[-half_length, half_length]`.
    Cylinder {
        pose: Pose,
        radius: f64,
        half_length: f64,
    },
    /// `x²/a² + y²/b² + z²/c² <= 1` in the frame `pose`.
    Ellipsoid {
        pose: Pose,
        semi_axes: [f64; 3],
    },
    /// Triangles (counter-clockwise seen from outside) indexing `vertices`.
    Mesh {
        vertices: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
    },
    /// Parts placed in this frame.
    Compound {
        parts: Vec<SceneShape>,
    },
}

fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The scene shape of an object shape, in the object frame O (compound parts placed, mesh
/// triangles kept).
pub fn object_scene_shape(shape: &Shape) -> SceneShape {
    object_shape(shape, &Isometry3::identity())
}

/// The scene shape of an object shape placed by `frame_from_shape`.
fn object_shape(shape: &Shape, frame_from_shape: &Isometry3<f64>) -> SceneShape {
    let pose = Pose::from(frame_from_shape);
    let along_z = |radius: f64, half_length: f64, capsule: bool| {
        if capsule {
            SceneShape::Capsule {
                a: p3(&(frame_from_shape * Point3::new(0.0, 0.0, -half_length))),
                b: p3(&(frame_from_shape * Point3::new(0.0, 0.0, half_length))),
                radius,
            }
        } else {
            SceneShape::Cylinder {
                pose,
                radius,
                half_length,
            }
        }
    };
    match shape {
        Shape::Sphere { radius } => SceneShape::Sphere {
            center: p3(&(frame_from_shape * Point3::origin())),
            radius: *radius,
        },
        Shape::Ellipsoid { semi_axes } => SceneShape::Ellipsoid {
            pose,
            semi_axes: v3(semi_axes),
        },
        Shape::Cylinder {
            radius,
            half_length,
        } => along_z(*radius, *half_length, false),
        Shape::Capsule {
            radius,
            half_length,
        } => along_z(*radius, *half_length, true),
        Shape::Box { half_extents } => SceneShape::Box {
            pose,
            half_extents: v3(half_extents),
        },
        Shape::Mesh(mesh) => SceneShape::Mesh {
            vertices: mesh
                .vertices
                .iter()
                .map(|v| p3(&(frame_from_shape * v)))
                .collect(),
            triangles: mesh.triangles.clone(),
        },
        Shape::Compound(parts) => SceneShape::Compound {
            parts: parts
                .iter()
                .map(|(frame_from_part, part)| {
                    object_shape(part, &(frame_from_shape * frame_from_part))
                })
                .collect(),
        },
    }
}

fn hand_shape(shape: &HandShape) -> SceneShape {
    match shape {
        HandShape::Capsule { a, b, radius } => SceneShape::Capsule {
            a: p3(a),
            b: p3(b),
            radius: *radius,
        },
        HandShape::Sphere { center, radius } => SceneShape::Sphere {
            center: p3(center),
            radius: *radius,
        },
        HandShape::Box {
            link_from_box,
            half_extents,
        } => SceneShape::Box {
            pose: Pose::from(link_from_box),
            half_extents: v3(half_extents),
        },
        HandShape::Cylinder {
            link_from_cylinder,
            radius,
            half_length,
        } => SceneShape::Cylinder {
            pose: Pose::from(link_from_cylinder),
            radius: *radius,
            half_length: *half_length,
        },
    }
}

/// A link of the tree.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneLink {
    pub name: String,
}

/// A joint of the tree, in topological order (the parent link's pose is known before the child's).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneJoint {
    pub name: String,
    /// `revolute`, `continuous`, `prismatic` or `fixed`.
    pub kind: &'static str,
    /// Parent and child link indices into [`ViewerScene::links`].
    pub parent: usize,
    pub child: usize,
    /// `parent_from_joint`.
    pub origin: Pose,
    /// Unit motion axis in the joint frame (`None` for fixed joints).
    pub axis: Option<[f64; 3]>,
    /// `[lower, upper]`, rad or m (`None` for fixed and continuous joints).
    pub limits: Option<[f64; 2]>,
    /// The DOF index of the joint (`None` for fixed joints).
    pub dof: Option<usize>,
}

/// An actuator with the range its slider covers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneActuator {
    pub name: String,
    /// The feasible range `[lower, upper]` (`orchard_model::feasible_actuator_range`), with an
    /// unbounded side replaced by ±pi around the representative position (continuous joints).
    pub range: [f64; 2],
    /// The joints it drives, by name.
    pub joints: Vec<String>,
}

/// `q[dof] = ratio * u[actuator] + offset`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SceneDrive {
    pub dof: usize,
    pub actuator: usize,
    pub ratio: f64,
    pub offset: f64,
}

/// One collision primitive of the hand, in its link's frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneHandShape {
    /// The geometry crate's object name (`<link>/pad` for a pad).
    pub name: String,
    /// Link index into [`ViewerScene::links`].
    pub link: usize,
    /// Finger name, `None` for the palm.
    pub finger: Option<String>,
    pub segment: Segment,
    pub shape: SceneShape,
}

/// The grasped object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneObject {
    pub name: String,
    /// O in H.
    pub hand_from_object: Pose,
    /// The shape in O.
    pub shape: SceneShape,
}

/// One contact of a planned grasp, in H.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneContact {
    pub label: String,
    pub position_h: [f64; 3],
    /// Unit inward normal (into the object).
    pub normal_h: [f64; 3],
    /// Force of the hand on the object, N (`None` when not solved).
    pub force_h: Option<[f64; 3]>,
    /// Friction coefficient of the contact in the grasp analysis (`None`: not analysed).
    pub mu: Option<f64>,
}

/// One finger's sampled fingertip workspace, in H.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneCloud {
    pub finger: String,
    /// 8-bit sRGB (the workspace figures' colour of the finger's role).
    pub colour: [u8; 3],
    pub points_h: Vec<[f64; 3]>,
}

/// Link poses of the Rust forward kinematics at an actuator vector, for the page to check its own.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FkSample {
    pub actuators: Vec<f64>,
    /// `hand_from_link`, one per link.
    pub hand_from_link: Vec<Pose>,
}

/// Display scales (chosen here so that the page holds no constants of its own).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SceneDisplay {
    /// Arrow length per newton, m/N: the largest force is drawn 0.8 times the object's mean
    /// half-size long, within 10-40 mm.
    pub force_scale_m_per_n: f64,
    /// Height of the friction cones, m.
    pub cone_height_m: f64,
    /// Radius of the contact-point markers, m.
    pub contact_radius_m: f64,
}

/// Everything the page draws (module docs for frames and signs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewerScene {
    pub title: String,
    pub model: String,
    pub links: Vec<SceneLink>,
    pub joints: Vec<SceneJoint>,
    /// DOF names in DOF order.
    pub dofs: Vec<String>,
    pub actuators: Vec<SceneActuator>,
    /// One drive per DOF.
    pub coupling: Vec<SceneDrive>,
    /// The configuration shown first: joint positions (DOF order)...
    pub initial_joints: Vec<f64>,
    /// ...and the actuator positions the sliders start at (see [`actuators_for`]).
    pub initial_actuators: Vec<f64>,
    pub shapes: Vec<SceneHandShape>,
    pub object: Option<SceneObject>,
    pub contacts: Vec<SceneContact>,
    pub workspaces: Vec<SceneCloud>,
    pub fk_check: Vec<FkSample>,
    pub display: SceneDisplay,
}

/// What to show.
#[derive(Clone, Debug)]
pub enum ViewContent {
    /// The hand at its zero configuration (clamped into the joint limits).
    Rest,
    /// The hand at a joint configuration (DOF order).
    Joints(JointVector),
    /// A gesture of `library` planned on `object` by `orchard_planning::plan_gesture`.
    Gesture {
        library: Box<GestureLibrary>,
        gesture: String,
        object: Box<Object>,
        options: Box<PlanOptions>,
    },
}

/// A request for [`view_scene`].
#[derive(Clone, Debug)]
pub struct ViewRequest {
    pub content: ViewContent,
    /// Sample and show the fingertip workspaces with these options (`None`: no clouds).
    pub workspace: Option<WorkspaceOptions>,
}

impl ViewRequest {
    /// `content` without workspace clouds.
    pub fn new(content: ViewContent) -> Self {
        ViewRequest {
            content,
            workspace: None,
        }
    }
}

/// Largest number of workspace points per finger put into a page (each costs about 60 bytes of
/// JSON; 4 fingers at this limit make a page of about 50 MB).
pub const MAX_CLOUD_POINTS: u64 = 200_000;

/// The scene of a request: the model at rest or at a configuration, or the planned grasp, plus
/// the workspace clouds when asked. Errors name the field (a joint vector of the wrong length,
/// an unknown gesture, too many workspace samples, ...).
pub fn view_scene(model: &HandModel, request: &ViewRequest) -> Result<ViewerScene, ViewerError> {
    let mut scene = match &request.content {
        ViewContent::Rest => {
            let q =
                JointVector::from_vec(model.joint_limits().iter().map(|l| l.clamp(0.0)).collect());
            scene_at(model, &q, &format!("{} at rest", model.name()))?
        }
        ViewContent::Joints(q) => scene_at(
            model,
            q,
            &format!("{} at the given configuration", model.name()),
        )?,
        ViewContent::Gesture {
            library,
            gesture,
            object,
            options,
        } => {
            let plan = plan_gesture(model, library, gesture, object, options)?;
            scene_from_plan(model, &plan, object)?
        }
    };
    if let Some(options) = &request.workspace {
        let planned = orchard_kinematics::workspace::planned_sample_count(model, options)?;
        let per_finger = planned / (model.fingers().len().max(1) as u64);
        if per_finger > MAX_CLOUD_POINTS {
            return Err(ViewerError::invalid(
                "workspace.samples_per_finger",
                format!("at most {MAX_CLOUD_POINTS} points per finger in a page, got {per_finger}"),
            ));
        }
        let ws = sample_workspaces(model, options, &|_| {})?;
        scene.workspaces = ws
            .fingers
            .iter()
            .map(|f| SceneCloud {
                finger: f.finger.clone(),
                colour: role_colour(f.role),
                points_h: f.points_h.iter().map(p3).collect(),
            })
            .collect();
    }
    Ok(scene)
}

/// Actuator positions for joint positions `q`: for each actuator, the mean over the joints it
/// drives of `(q - offset) / ratio`, clamped into its slider range. Exact (`coupling(u) = q`)
/// when `q` obeys the coupling; otherwise the page still shows `q` first and the sliders take
/// over from `u`.
pub fn actuators_for(model: &HandModel, q: &JointVector, ranges: &[[f64; 2]]) -> ActuatorVector {
    let mut sum = vec![0.0; model.actuator_count()];
    let mut count = vec![0usize; model.actuator_count()];
    for (dof, d) in model.coupling().drives.iter().enumerate() {
        sum[d.actuator.0] += (q[dof] - d.offset) / d.ratio;
        count[d.actuator.0] += 1;
    }
    ActuatorVector::from_vec(
        sum.iter()
            .zip(&count)
            .zip(ranges)
            .map(|((s, &n), r)| {
                let u = if n > 0 { s / n as f64 } else { 0.0 };
                u.clamp(r[0], r[1])
            })
            .collect(),
    )
}

fn link_poses(model: &HandModel, kin: &mut KinematicsData, q: &JointVector) -> Vec<Pose> {
    forward_kinematics(model, kin, q);
    kin.hand_from_link.iter().map(Pose::from).collect()
}

/// The hand at joint positions `q` (DOF order), with no object. Errors: `q` of the wrong length
/// or not finite, invalid collision geometry or actuator ranges.
pub fn scene_at(
    model: &HandModel,
    q: &JointVector,
    title: &str,
) -> Result<ViewerScene, ViewerError> {
    if q.len() != model.dof_count() {
        return Err(ViewerError::invalid(
            "joints",
            format!(
                "{} values for the {} joints of '{}'",
                q.len(),
                model.dof_count(),
                model.name()
            ),
        ));
    }
    if let Some(i) = q.as_slice().iter().position(|x| !x.is_finite()) {
        return Err(ViewerError::invalid(
            format!("joints.{}", model.dof_names()[i]),
            "must be finite",
        ));
    }
    let geometry = GeometryModel::from_hand(model)?;
    let ranges: Vec<[f64; 2]> = feasible_actuator_ranges(model)?
        .iter()
        .map(|r| {
            let mid = representative_position(r);
            let lo = if r.lower.is_finite() {
                r.lower
            } else {
                mid - std::f64::consts::PI
            };
            let hi = if r.upper.is_finite() {
                r.upper
            } else {
                mid + std::f64::consts::PI
            };
            [lo, hi]
        })
        .collect();
    let links = model
        .links()
        .iter()
        .map(|l| SceneLink {
            name: l.name.clone(),
        })
        .collect();
    let joints = model
        .joints()
        .iter()
        .map(|j| SceneJoint {
            name: j.name.clone(),
            kind: match j.kind {
                JointKind::Revolute { .. } => "revolute",
                JointKind::Continuous { .. } => "continuous",
                JointKind::Prismatic { .. } => "prismatic",
                JointKind::Fixed => "fixed",
            },
            parent: j.parent.0,
            child: j.child.0,
            origin: Pose::from(&j.origin),
            axis: j.kind.axis().map(|a| v3(&a.into_inner())),
            limits: match j.kind {
                JointKind::Revolute { .. } | JointKind::Prismatic { .. } => {
                    Some([j.limits.lower, j.limits.upper])
                }
                _ => None,
            },
            dof: j.dof.map(|d| d.0),
        })
        .collect();
    let dof_names: Vec<String> = model.dof_names().iter().map(|s| s.to_string()).collect();
    let actuators = model
        .actuators()
        .iter()
        .enumerate()
        .map(|(a, act)| SceneActuator {
            name: act.name.clone(),
            range: ranges[a],
            joints: model
                .coupling()
                .dofs_of(orchard_model::ActuatorId(a))
                .map(|d| dof_names[d.0].clone())
                .collect(),
        })
        .collect();
    let coupling = model
        .coupling()
        .drives
        .iter()
        .enumerate()
        .map(|(dof, d)| SceneDrive {
            dof,
            actuator: d.actuator.0,
            ratio: d.ratio,
            offset: d.offset,
        })
        .collect();
    let shapes = geometry
        .objects()
        .iter()
        .map(|o| SceneHandShape {
            name: o.name.clone(),
            link: o.link.0,
            finger: o.finger.map(|f| model.fingers()[f].name.clone()),
            segment: o.segment,
            shape: hand_shape(&o.shape),
        })
        .collect();
    let u0 = actuators_for(model, q, &ranges);
    // FK samples: the initial sliders, each slider range's ends and midpoints, and two mixed
    // vectors (every actuator at a different fraction of its range).
    let mut kin = KinematicsData::new(model);
    let mut samples: Vec<Vec<f64>> = vec![u0.as_slice().to_vec()];
    for t in [0.0, 0.5, 1.0, 0.21] {
        samples.push(ranges.iter().map(|r| r[0] + t * (r[1] - r[0])).collect());
    }
    samples.push(
        ranges
            .iter()
            .enumerate()
            .map(|(i, r)| r[0] + ((0.37 + 0.29 * i as f64) % 1.0) * (r[1] - r[0]))
            .collect(),
    );
    let fk_check = samples
        .into_iter()
        .map(|u| {
            let qs = model.joints_from_actuators(&ActuatorVector::from_vec(u.clone()));
            FkSample {
                hand_from_link: link_poses(model, &mut kin, &qs),
                actuators: u,
            }
        })
        .collect();
    Ok(ViewerScene {
        title: title.to_string(),
        model: model.name().to_string(),
        links,
        joints,
        dofs: dof_names,
        actuators,
        coupling,
        initial_joints: q.as_slice().to_vec(),
        initial_actuators: u0.as_slice().to_vec(),
        shapes,
        object: None,
        contacts: Vec::new(),
        workspaces: Vec::new(),
        fk_check,
        display: SceneDisplay {
            force_scale_m_per_n: 0.0,
            cone_height_m: 0.012,
            contact_radius_m: 0.0015,
        },
    })
}

/// The grasp of `plan` (from `orchard_planning::plan_grasp` / `plan_gesture`) on `object`: the
/// hand at the plan's configuration (joints the plan does not name at zero), the object at its
/// planned pose, the contacts with their forces and the friction coefficients of the plan's
/// analysis. Errors: a plan joint or contact that is not finite, a plan for a different model
/// (a joint name it does not know).
pub fn scene_from_plan(
    model: &HandModel,
    plan: &GraspPlan,
    object: &Object,
) -> Result<ViewerScene, ViewerError> {
    let names = model.dof_names();
    if let Some(unknown) = plan
        .configuration
        .keys()
        .find(|k| !names.contains(&k.as_str()))
    {
        return Err(ViewerError::invalid(
            format!("plan.configuration.{unknown}"),
            format!("no such joint in model '{}'", model.name()),
        ));
    }
    let q = JointVector::from_vec(
        names
            .iter()
            .map(|n| plan.configuration.get(*n).copied().unwrap_or(0.0))
            .collect(),
    );
    let title = format!(
        "{} on {}: {}",
        plan.gesture,
        plan.object,
        plan.status.name()
    );
    let mut scene = scene_at(model, &q, &title)?;
    // The plan's actuator positions, where it gives them, are the sliders' start.
    let by_name: BTreeMap<&str, usize> = model
        .actuators()
        .iter()
        .enumerate()
        .map(|(i, a)| (a.name.as_str(), i))
        .collect();
    for (name, u) in &plan.actuators {
        if let Some(&i) = by_name.get(name.as_str()) {
            if u.is_finite() {
                let r = scene.actuators[i].range;
                scene.initial_actuators[i] = u.clamp(r[0], r[1]);
            }
        }
    }
    let pose = Pose {
        translation: plan.object_position_h,
        rotation_wxyz: plan.object_orientation_h,
    };
    let finite = pose
        .translation
        .iter()
        .chain(&pose.rotation_wxyz)
        .all(|x| x.is_finite());
    if !finite {
        return Err(ViewerError::invalid("plan.object_pose", "must be finite"));
    }
    let hand_from_object = pose.isometry();
    scene.object = object.shape().map(|s| SceneObject {
        name: object.name().to_string(),
        hand_from_object: Pose::from(&hand_from_object),
        shape: object_scene_shape(s),
    });
    // The analysis lists the plan's contacts in the same order.
    let friction: Option<Vec<f64>> = plan
        .analysis
        .as_ref()
        .filter(|a| a.contacts.len() == plan.contacts.len())
        .map(|a| a.contacts.iter().map(|c| c.friction).collect());
    let mut largest = 0.0f64;
    for (i, c) in plan.contacts.iter().enumerate() {
        let all = c
            .position_h
            .iter()
            .chain(&c.normal_h)
            .chain(c.force_h.iter().flatten());
        if let Some(x) = all.into_iter().find(|x| !x.is_finite()) {
            return Err(ViewerError::invalid(
                format!("plan.contacts[{i}]"),
                format!("non-finite value {x}"),
            ));
        }
        if let Some(f) = c.force_h {
            largest = largest.max(Vector3::from(f).norm());
        }
        scene.contacts.push(SceneContact {
            label: match &c.finger {
                Some(f) => format!("{f} {}", c.segment.name()),
                None => "palm".into(),
            },
            position_h: c.position_h,
            normal_h: c.normal_h,
            force_h: c.force_h,
            mu: friction.as_ref().map(|f| f[i]),
        });
    }
    let half_size = object
        .bounding_box()
        .map_or(0.02, |b| b.size().mean() * 0.5);
    let longest = (0.8 * half_size).clamp(0.010, 0.040);
    scene.display.force_scale_m_per_n = if largest > 0.0 {
        longest / largest
    } else {
        0.0
    };
    Ok(scene)
}
