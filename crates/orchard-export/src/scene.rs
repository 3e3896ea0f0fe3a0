//! A MuJoCo scene of a planned grasp: the hand on a free base welded to a mocap target, the
//! object on a free joint, and the plan as the initial state.
//!
//! Frames: world W has z up and gravity `-9.81 z_W` (MuJoCo's default). The hand's root body
//! (hand frame H) is placed at `base_position` with the rotation that turns the gesture's
//! gravity direction in H (`orchard_planning::gesture_plan`: its working orientation) onto
//! `-z_W`. The object body is the object frame O, placed at `W_from_H * H_from_O` of the plan,
//! with its mass, centre of mass and inertia from `orchard_object::Object` and one geom per
//! primitive of its shape (meshes are not exported).
//!
//! The base: the root body has a free joint [`HAND_BASE_JOINT`] and is held by a weld equality
//! (`solref` [`WELD_SOLREF`], relative pose the identity) to the mocap body [`HAND_TARGET`],
//! placed where H is. Moving the target (`data.mocap_pos`/`mocap_quat`) moves the hand, which
//! then has a real velocity: MuJoCo's contacts with a mocap body moved by hand miss its velocity
//! (the solver sees no motion of the hand, so friction would hold the object still in the world
//! while the hand moves away), so a hand carrying an object must not be a mocap body itself.
//!
//! Contact: the object's geoms carry `priority="1"`, so MuJoCo uses their friction for every
//! hand-object contact: the sliding coefficient of the pad/object material pair of
//! `data/materials.toml` (the planner's pair), the torsional coefficient `3 pi a / 16` (the
//! soft-finger torsion length of a patch of radius a, the largest planned patch), no rolling
//! friction, `condim="4"`, and `solref` = (2 timesteps, 1): the stiffest contact MuJoCo
//! integrates stably (its default time constant, 0.02 s, lets the servos' squeeze sink into the
//! contact and the pinched cherry tomato slide out under its weight). The `<option>` has
//! `cone="elliptic"` (the planner's circular Coulomb cone, not MuJoCo's default pyramid) and
//! `impratio` = [`IMPRATIO`] (stiffer friction constraints, less creep of a held object).
//!
//! Initial state: the keyframe `grasp` holds the base's pose (the free joint, first in `qpos`),
//! the planned joint positions (in MuJoCo's joint order, [`mujoco_joint_order`]), the object's
//! pose, the target's pose (`mpos`, `mquat`), and `ctrl` = the planned actuator positions plus
//! `squeeze` along the gesture's synergy (scaled to a largest component of 1), which is what
//! presses the fingers into the object once the simulation starts.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orchard_contact::MaterialLibrary;
use orchard_geometry::GeometryModel;
use orchard_model::{HandModel, LinkId};
use orchard_object::{Object, Shape};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_target;
use orchard_planning::plan::{plan_grasp, GraspPlan, PlanOptions};
use serde::Serialize;

use crate::mjcf::{pos_quat, write_bodies, write_header, write_sections, MjcfOptions};
use crate::xml::{nums, Xml};
use crate::{ExportError, Exported};

/// Options of a scene.
#[derive(Clone, Debug)]
pub struct SceneOptions {
    pub mjcf: MjcfOptions,
    pub plan: PlanOptions,
    /// Position of H in W, m.
    pub base_position: Vector3<f64>,
    /// Actuator command beyond the planned position along the synergy, rad (default: the
    /// squeeze of the synthesis' held grip, `orchard_planning::squeeze::SqueezeOptions`).
    pub squeeze: f64,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions {
            mjcf: MjcfOptions::default(),
            plan: PlanOptions::default(),
            base_position: Vector3::new(0.0, 0.0, 0.5),
            squeeze: orchard_planning::squeeze::SqueezeOptions::default().squeeze_rad,
        }
    }
}

/// A scene and what it was made from.
#[derive(Clone, Debug, Serialize)]
pub struct GraspScene {
    pub mjcf: Exported,
    pub plan: GraspPlan,
    /// `W_from_H` rotation, `[w, x, y, z]`.
    pub world_from_hand_rotation: [f64; 4],
    /// Sliding, torsional friction of the object's geoms.
    pub friction: [f64; 2],
}

/// Plans `gesture` of `library` on `object` with `orchard_planning::plan::plan_grasp` and writes
/// the scene (see the module docs). A plan that is not stable is still written (its status is
/// in [`GraspScene::plan`]); bad names and objects without shape or mass are errors.
pub fn gesture_scene(
    model: &HandModel,
    library: &GestureLibrary,
    gesture: &str,
    object: &Object,
    options: &SceneOptions,
) -> Result<GraspScene, ExportError> {
    let err = |field: &str| {
        let field = field.to_string();
        move |e: &dyn std::fmt::Display| ExportError::invalid(field.clone(), e.to_string())
    };
    let geometry = GeometryModel::from_hand(model).map_err(|e| err("model.collision")(&e))?;
    let g = library.gesture(gesture).map_err(|e| err("gesture")(&e))?;
    let resolved = g.validate_for(model).map_err(|e| err("gesture")(&e))?;
    let target = plan_target(&resolved, object).map_err(|e| err("object")(&e))?;
    let plan = plan_grasp(model, &geometry, &target, object, &options.plan)
        .map_err(|e| err("plan")(&e))?;
    let g_h = target.gravity_h;
    let rotation = UnitQuaternion::rotation_between(&g_h, &-Vector3::z()).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    let squeeze = orchard_planning::squeeze::squeeze_command(&target.synergy, options.squeeze);
    let ctrl: Vec<f64> = model
        .actuators()
        .iter()
        .zip(&squeeze)
        .map(|(act, s)| {
            let u = plan.actuators.get(&act.name).copied().unwrap_or(0.0);
            act.limits.clamp(u + s)
        })
        .collect();
    let lib = MaterialLibrary::builtin();
    let defaults = lib.defaults().map_err(|e| err("materials")(&e))?;
    let pad = options
        .plan
        .pad_material
        .clone()
        .unwrap_or_else(|| defaults.pad_material.clone());
    let obj_mat = object
        .material()
        .map(str::to_string)
        .unwrap_or_else(|| defaults.object_material.clone());
    let mu = lib
        .friction(&pad, &obj_mat)
        .map_err(|e| err("materials")(&e))?;
    let patch = plan
        .contacts
        .iter()
        .filter_map(|c| c.patch_semi_axes)
        .map(|[a, b]| (a * b).sqrt())
        .fold(0.0, f64::max);
    let friction = [mu, 3.0 * std::f64::consts::PI * patch / 16.0];
    let world_from_hand =
        Isometry3::from_parts(Translation3::from(options.base_position), rotation);
    let q = plan.object_orientation_h;
    let hand_from_object = Isometry3::from_parts(
        Translation3::from(Vector3::from(plan.object_position_h)),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3])),
    );
    let mjcf = scene_mjcf(
        model,
        &plan,
        object,
        &world_from_hand,
        &(world_from_hand * hand_from_object),
        &ctrl,
        friction,
        &options.mjcf,
    )?;
    let r = rotation.quaternion();
    Ok(GraspScene {
        mjcf,
        plan,
        world_from_hand_rotation: [r.w, r.i, r.j, r.k],
        friction,
    })
}

/// The joint names of `model` in MuJoCo's order (depth-first through the body tree as written by
/// [`crate::mjcf`]), movable joints only.
pub fn mujoco_joint_order(model: &HandModel) -> Vec<String> {
    fn visit(model: &HandModel, link: LinkId, out: &mut Vec<String>) {
        if let Some(j) = model.link(link).parent_joint {
            if model.joint(j).kind.is_movable() {
                out.push(model.joint(j).name.clone());
            }
        }
        for j in model.joints().iter().filter(|j| j.parent == link) {
            visit(model, j.child, out);
        }
    }
    let mut out = Vec::new();
    visit(model, LinkId(0), &mut out);
    out
}

/// `<option impratio>` of a scene: frictional over normal constraint impedance, so that the
/// soft friction constraints creep less under a sustained tangential load.
pub const IMPRATIO: f64 = 10.0;

/// The name of the hand root body's free joint in a scene.
pub const HAND_BASE_JOINT: &str = "hand_base";

/// The name of the mocap body the hand is welded to in a scene.
pub const HAND_TARGET: &str = "hand_target";

/// `solref` of the weld between the target and the hand (time constant s, damping ratio): 5 ms,
/// stiff enough that the hand tracks a 1.8 m/s² move of the target to well under 1 mm.
pub const WELD_SOLREF: [f64; 2] = [0.005, 1.0];

/// The object's contact time constant (`solref`) in timesteps: 2, MuJoCo's stable minimum.
pub const CONTACT_TIMECONST_STEPS: f64 = 2.0;

fn shape_geoms(
    x: &mut Xml,
    name: &str,
    frame: &Isometry3<f64>,
    shape: &Shape,
    friction: [f64; 2],
    timestep: f64,
    count: &mut usize,
) -> Result<(), ExportError> {
    let mut attrs = pos_quat(frame);
    let (t, size) = match shape {
        Shape::Sphere { radius } => ("sphere", vec![*radius]),
        Shape::Ellipsoid { semi_axes } => ("ellipsoid", semi_axes.iter().copied().collect()),
        Shape::Cylinder {
            radius,
            half_length,
        } => ("cylinder", vec![*radius, *half_length]),
        Shape::Capsule {
            radius,
            half_length,
        } => ("capsule", vec![*radius, *half_length]),
        Shape::Box { half_extents } => ("box", half_extents.iter().copied().collect()),
        Shape::Mesh(_) => {
            return Err(ExportError::invalid(
                "object.shape",
                "mesh objects are not exported to MJCF yet (no mesh asset writer)",
            ))
        }
        Shape::Compound(parts) => {
            for (p, s) in parts {
                shape_geoms(x, name, &(frame * p), s, friction, timestep, count)?;
            }
            return Ok(());
        }
    };
    let mut a: Vec<(&str, crate::xml::Val)> = vec![
        ("name", format!("{name}/{count}").into()),
        ("type", t.into()),
        ("size", nums(size).into()),
        ("friction", nums([friction[0], friction[1], 0.0]).into()),
        ("condim", "4".into()),
        ("priority", "1".into()),
        (
            "solref",
            nums([CONTACT_TIMECONST_STEPS * timestep, 1.0]).into(),
        ),
    ];
    a.append(&mut attrs);
    x.empty("geom", a);
    *count += 1;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn scene_mjcf(
    model: &HandModel,
    plan: &GraspPlan,
    object: &Object,
    world_from_hand: &Isometry3<f64>,
    world_from_object: &Isometry3<f64>,
    ctrl: &[f64],
    friction: [f64; 2],
    options: &MjcfOptions,
) -> Result<Exported, ExportError> {
    let shape = object
        .shape()
        .ok_or_else(|| ExportError::invalid("object.shape", "the object has no shape"))?;
    let mass = object
        .mass()
        .ok_or_else(|| ExportError::invalid("object.mass", "the object has no mass"))?;
    let inertia = object
        .inertia()
        .ok_or_else(|| ExportError::invalid("object.inertia", "the object has no inertia"))?;
    let mut x = Xml::new();
    x.open(
        "mujoco",
        vec![(
            "model",
            format!("{} {} {}", model.name(), plan.gesture, plan.object).into(),
        )],
    );
    write_header(
        &mut x,
        options,
        vec![("cone", "elliptic".into()), ("impratio", IMPRATIO.into())],
    );
    x.open("worldbody", vec![]);
    let root = pos_quat(world_from_hand);
    let mut warnings = write_bodies(&mut x, model, options, root, Some(HAND_BASE_JOINT));
    let mut body: Vec<(&str, crate::xml::Val)> = vec![("name", "object".into())];
    body.extend(pos_quat(world_from_object));
    x.open("body", body);
    x.empty("freejoint", vec![("name", "object".into())]);
    let c = object.center_of_mass();
    x.empty(
        "inertial",
        vec![
            ("pos", nums(c.coords.iter().copied()).into()),
            ("mass", mass.into()),
            (
                "fullinertia",
                nums([
                    inertia[(0, 0)],
                    inertia[(1, 1)],
                    inertia[(2, 2)],
                    inertia[(0, 1)],
                    inertia[(0, 2)],
                    inertia[(1, 2)],
                ])
                .into(),
            ),
        ],
    );
    let mut count = 0;
    shape_geoms(
        &mut x,
        "object",
        &Isometry3::identity(),
        shape,
        friction,
        options.timestep,
        &mut count,
    )?;
    x.close();
    let mut target: Vec<(&str, crate::xml::Val)> = vec![("name", HAND_TARGET.into())];
    target.extend(pos_quat(world_from_hand));
    target.push(("mocap", "true".into()));
    x.empty("body", target);
    x.close();
    warnings.extend(write_sections(&mut x, model, options));
    x.open("equality", vec![]);
    x.empty(
        "weld",
        vec![
            ("name", HAND_BASE_JOINT.into()),
            ("body1", HAND_TARGET.into()),
            ("body2", model.links()[0].name.as_str().into()),
            ("relpose", "0 0 0 1 0 0 0".into()),
            ("solref", nums(WELD_SOLREF).into()),
        ],
    );
    x.close();
    // Keyframe: the base's free joint (pos, quat w x y z), the hand joints in MuJoCo order, then
    // the object's free joint.
    let h = world_from_hand.rotation.quaternion();
    let mut qpos: Vec<f64> = world_from_hand.translation.vector.iter().copied().collect();
    qpos.extend([h.w, h.i, h.j, h.k]);
    qpos.extend(
        mujoco_joint_order(model)
            .iter()
            .map(|n| plan.configuration.get(n).copied().unwrap_or(0.0)),
    );
    qpos.extend(world_from_object.translation.vector.iter().copied());
    let r = world_from_object.rotation.quaternion();
    qpos.extend([r.w, r.i, r.j, r.k]);
    x.open("keyframe", vec![]);
    x.empty(
        "key",
        vec![
            ("name", "grasp".into()),
            ("qpos", nums(qpos).into()),
            ("ctrl", nums(ctrl.iter().copied()).into()),
            (
                "mpos",
                nums(world_from_hand.translation.vector.iter().copied()).into(),
            ),
            ("mquat", nums([h.w, h.i, h.j, h.k]).into()),
        ],
    );
    x.close();
    Ok(Exported {
        text: x.finish(),
        warnings,
    })
}
