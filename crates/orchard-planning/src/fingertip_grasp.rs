//! A fingertip grasp of a sphere: contact points on the sphere, inverse kinematics of the pads
//! onto them, object-frame contacts and the hand's side of the load.
//!
//! # Geometry (the rule, documented once)
//! - The object is a sphere of radius `R` centred at `c` in H ([`Sphere`]). Its object frame is
//!   centred at `c` with axes parallel to H (so contact frames read the same in both).
//! - Each fingertip pad is a sphere of radius `r_p` (the finger's `pad_radius`) whose centre is
//!   fixed on the tip link at `-r_p` along the tip link's `x` axis from the tip link origin. For
//!   the orchard hand the tip link origin is the fingertip point of D-H row 5 and `x` runs along
//!   the distal phalanx, so this is the centre of the rounded end of the distal capsule
//!   (`models/orchard_hand.toml`). Any orientation of the pad then touches the object with its
//!   spherical surface; [`FingerContactReport::pad_facing_angle`] says how far the touching
//!   point is from the pad's palmar side (`+y` of the tip link in the orchard convention).
//! - A contact target is a unit direction `d` from `c` ([`FingertipTarget`]); the IK goal puts
//!   the pad centre at `c + (R + r_p) d`, where the pad touches the sphere at `c + R d` with the
//!   inward normal `-d` (two spheres touch on their line of centres).
//! - [`pinch_targets`]: the thumb at `-e` and the `k` other fingers on the great circle spanned
//!   by `e` (the opposition axis, thumb toward fingers) and `s` (the spread axis), at angles
//!   spread evenly over `[-beta, beta]` from `e`, listed order first to last.
//!
//! # Inverse kinematics
//! One [`solve_ik`] per finger (position of its pad centre), over the actuators that move that
//! finger, in the listed order, each seeded with the previous solution (default first seed: the
//! midpoint of the actuator bounds). Actuators shared between fingers (the orchard hand's
//! index/ring swing) are solved with the first finger that uses them and then kept. A finger
//! that does not converge makes the grasp [`GraspReach::Unreachable`]; its contact is then built
//! from where its pad ended up (nearest point found), and [`FingerContactReport::gap`] shows how
//! far it is from touching. Collisions between links and the object are not checked.
//!
//! # Contacts and the hand load
//! After IK, for each finger the actual pad centre `p` gives the direction `u = (p - c)/|p - c|`,
//! the contact point `c + R u` (exactly on the sphere) with inward normal `-u`, an object-frame
//! [`Contact`], the same point on the tip link and the same frame in H as a [`HandContact`]. The
//! hand Jacobian ([`hand_jacobian`]) and the coupling give the [`HandLoad`] of `orchard-grasp`,
//! with each actuator's stall torque and torque constant from the model.

use nalgebra::{DMatrix, Point3, Unit, Vector3};
use orchard_contact::hertz::{patch_model_from_hertz, HertzPair};
use orchard_contact::{Contact, ContactFrame, ContactModel, MaterialLibrary};
use orchard_grasp::{ActuatorLimit, HandLoad};
use orchard_kinematics::hand_jacobian::{hand_jacobian, HandContact};
use orchard_kinematics::{
    forward_kinematics, solve_ik, ActuatorBounds, IkOptions, IkStatus, IkTask, KinematicsData,
};
use orchard_model::{ActuatorId, ActuatorVector, HandModel, JointVector, LinkId};
use serde::Serialize;

use crate::PlanningError;

/// The grasped sphere, in the hand frame H.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sphere {
    /// Centre, m, in H.
    pub center_h: Point3<f64>,
    /// Radius, m (> 0).
    pub radius: f64,
}

/// Where one finger should touch the sphere.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingertipTarget {
    /// Finger name in the model.
    pub finger: String,
    /// Unit direction in H from the sphere centre to the contact point.
    pub direction_h: Unit<Vector3<f64>>,
}

/// The pinch rule of [`pinch_targets`]: the thumb opposing the other fingers on a great circle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PinchLayout {
    /// The opposing finger (at `-opposition_h`).
    pub thumb: String,
    /// The other fingers, spread from `-spread_half_angle` (first) to `+spread_half_angle` (last)
    /// about `opposition_h`, toward `+spread_h` for later fingers.
    pub fingers: Vec<String>,
    /// Direction in H from the sphere centre toward the fingers' side (any length > 0).
    pub opposition_h: Vector3<f64>,
    /// Spread direction in H (made orthogonal to `opposition_h`; must not be parallel to it).
    pub spread_h: Vector3<f64>,
    /// Half the angle between the first and last finger's contacts, rad, in `[0, pi/2)`.
    pub spread_half_angle: f64,
}

impl PinchLayout {
    /// The three-finger pinch (thumb opposing index and middle) used for the orchard hand.
    /// Opposition axis `e = (cos 45 cos(-30), cos 45 sin(-30), sin 45)` in H: the index and
    /// middle pads touch the sphere in front (`+x_H`), away from the palm (`-y_H`) and on its
    /// ring side (`+z_H`); the thumb, whose flexion curls toward `+z_H`, touches the opposite
    /// point. Index toward `-z_H`, middle toward `+z_H`, 18 deg either side of `e` (the index
    /// and middle bases are 25 mm apart: `2 (R + r_p) sin 18 deg` is 25 mm for a 61 mm sphere
    /// and 10 mm pads). Assumption of this project, not from the paper: chosen from a grid over
    /// the axis elevation (20-60 deg), azimuth (-45-60 deg) and sphere centre (x 20-110 mm,
    /// y -90 to -30 mm) as a point inside a region where the 61 mm sphere is reachable with
    /// every contact on the palmar half of its pad (see the tests). Pair it with
    /// [`Self::orchard_sphere_center_h`].
    pub fn orchard_three_finger() -> Self {
        let (el, az) = (45f64.to_radians(), (-30f64).to_radians());
        PinchLayout {
            thumb: "thumb".into(),
            fingers: vec!["index".into(), "middle".into()],
            opposition_h: Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()),
            spread_h: Vector3::new(0.0, 0.0, 1.0),
            spread_half_angle: 18f64.to_radians(),
        }
    }

    /// A sphere centre in H for [`Self::orchard_three_finger`] and a sphere of radius `radius`
    /// with pads of radius `pad_radius` (m). `z` puts the middle pad's target in the middle
    /// finger's plane of motion, `z_H = -16 mm` (its swing is fixed; -16 mm is the sum of the
    /// D-H side offsets, docs/paper-notes.md erratum 1). `(x, y)` is an empirical rule (assumption): a grid
    /// search (x 30-70 mm, y -50 to -20 mm, 10 mm steps) found the pinch reachable with pads
    /// facing the fruit at `(50, -50) mm` for a 38 mm sphere (paper Table 2, small citrus) and
    /// `(60, -40) mm` for a 61 mm one (large citrus); this interpolates linearly in the radius
    /// between them (clamped outside). A 90 mm sphere was not reached with this layout.
    pub fn orchard_sphere_center_h(radius: f64, pad_radius: f64) -> Point3<f64> {
        let targets = pinch_targets(&Self::orchard_three_finger()).expect("valid layout");
        let middle = targets.last().expect("three targets").direction_h;
        let s = ((radius - 0.019) / (0.0305 - 0.019)).clamp(0.0, 1.0);
        Point3::new(
            0.050 + 0.010 * s,
            -0.050 + 0.010 * s,
            -0.016 - (radius + pad_radius) * middle.z,
        )
    }
}

/// The contact targets of a pinch (see the [module docs](self)).
///
/// Errors: no finger, zero or non-finite axes, parallel axes, a half angle outside `[0, pi/2)`.
pub fn pinch_targets(layout: &PinchLayout) -> Result<Vec<FingertipTarget>, PlanningError> {
    let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
    if layout.fingers.is_empty() {
        return Err(PlanningError::invalid(
            "pinch.fingers",
            "no finger opposes the thumb",
        ));
    }
    if !finite(&layout.opposition_h) || layout.opposition_h.norm() < 1e-12 {
        return Err(PlanningError::invalid(
            "pinch.opposition_h",
            "must be finite and non-zero",
        ));
    }
    let e = layout.opposition_h.normalize();
    let s = layout.spread_h - e * e.dot(&layout.spread_h);
    if !finite(&layout.spread_h) || s.norm() < 1e-9 * layout.spread_h.norm().max(1e-300) {
        return Err(PlanningError::invalid(
            "pinch.spread_h",
            "must be finite, non-zero and not parallel to opposition_h",
        ));
    }
    let s = s.normalize();
    let beta = layout.spread_half_angle;
    if !(beta.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&beta)) {
        return Err(PlanningError::invalid(
            "pinch.spread_half_angle",
            format!("must be in [0, pi/2) rad, got {beta}"),
        ));
    }
    let mut targets = vec![FingertipTarget {
        finger: layout.thumb.clone(),
        direction_h: Unit::new_normalize(-e),
    }];
    let k = layout.fingers.len();
    for (i, f) in layout.fingers.iter().enumerate() {
        let phi = if k == 1 {
            0.0
        } else {
            beta * (2.0 * i as f64 / (k - 1) as f64 - 1.0)
        };
        targets.push(FingertipTarget {
            finger: f.clone(),
            direction_h: Unit::new_normalize(e * phi.cos() + s * phi.sin()),
        });
    }
    Ok(targets)
}

/// How the contacts are modelled.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FingertipContactModel {
    /// This model for every contact.
    Fixed { model: ContactModel },
    /// The paper's friction-surface (patch) model (section 4.2) from the Hertz patch of pad and
    /// object at `nominal_normal_force` (N, > 0): `e_n`, the patch radius and `mu` from the
    /// materials (`orchard_contact::hertz::patch_model_from_hertz`), rolling limit
    /// `rolling_factor * a` (docs/paper-notes.md; in (0, 1]).
    HertzPatch {
        nominal_normal_force: f64,
        rolling_factor: f64,
    },
}

/// The normal force (N) at which [`fingertip_grasp`]'s default contact model evaluates the Hertz
/// patches: a starting guess of the order of a fingertip grip (the analysis iterates the
/// patches to the forces it finds).
pub const NOMINAL_PATCH_FORCE: f64 = 1.0;

/// Settings of [`fingertip_grasp`]. `Default`: the built-in materials library's default pad
/// and object materials (resin pads on citrus peel) and rolling factor (`data/materials.toml`
/// `[defaults]`), a Hertz patch model at a nominal 1 N (the analysis then follows each
/// contact's own force, [`crate::FingertipAnalysisOptions`]), the IK defaults with tolerance
/// 1e-7 m and 16 extra starts, the midpoint seed.
#[derive(Clone, Debug, PartialEq)]
pub struct FingertipGraspOptions {
    /// Pad material name in the materials library.
    pub pad_material: String,
    /// Object surface material name.
    pub object_material: String,
    /// The materials library (`MaterialLibrary::builtin()` by default).
    pub materials: MaterialLibrary,
    pub contact_model: FingertipContactModel,
    /// Pad radius (m) for fingers whose model has none; `None`: such a finger is an error.
    pub pad_radius_fallback: Option<f64>,
    pub ik: IkOptions,
    /// Initial actuator positions; `None`: the midpoint of the actuator bounds.
    pub seed: Option<ActuatorVector>,
}

impl Default for FingertipGraspOptions {
    fn default() -> Self {
        let materials = MaterialLibrary::builtin();
        let defaults = materials
            .defaults()
            .expect("the built-in materials file has a [defaults] table")
            .clone();
        FingertipGraspOptions {
            pad_material: defaults.pad_material,
            object_material: defaults.object_material,
            materials,
            contact_model: FingertipContactModel::HertzPatch {
                nominal_normal_force: NOMINAL_PATCH_FORCE,
                rolling_factor: defaults.rolling_factor,
            },
            pad_radius_fallback: None,
            ik: IkOptions {
                extra_starts: 16,
                ..IkOptions::default()
            },
            seed: None,
        }
    }
}

/// Whether every pad reached its target.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum GraspReach {
    /// Every finger's IK converged: each pad touches the sphere at its target (within the IK
    /// tolerance).
    Reached,
    /// These fingers' IK did not converge; `worst_residual` is the largest pad-centre distance
    /// to its target, m.
    Unreachable {
        fingers: Vec<String>,
        worst_residual: f64,
    },
}

/// One finger's part of the grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingerContactReport {
    pub finger: String,
    /// The tip link carrying the pad.
    pub link: LinkId,
    pub ik_status: IkStatus,
    /// Pad centre to its target, m.
    pub ik_residual: f64,
    pub ik_iterations: usize,
    pub ik_starts_used: usize,
    /// Pad radius used, m.
    pub pad_radius: f64,
    /// Pad centre on the tip link, m, link frame.
    pub pad_center_link: Point3<f64>,
    /// IK target of the pad centre, m, H.
    pub pad_target_h: Point3<f64>,
    /// Where the pad centre is, m, H.
    pub pad_center_h: Point3<f64>,
    /// The contact point (on the sphere), m, H.
    pub contact_point_h: Point3<f64>,
    /// The same point fixed to the tip link, m, link frame.
    pub contact_point_link: Point3<f64>,
    /// `|pad centre - sphere centre| - R - r_p`, m: 0 touching, > 0 apart, < 0 overlapping.
    pub gap: f64,
    /// Angle between the tip link's `+y` axis (the palmar side of the pad in the orchard
    /// convention) and the direction from the pad centre to the contact point, rad: near 0 the
    /// object is on the pad, above pi/2 on the back of the fingertip.
    pub pad_facing_angle: f64,
}

/// A fingertip grasp of a sphere ([`fingertip_grasp`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingertipGrasp {
    pub sphere: Sphere,
    pub reach: GraspReach,
    /// Actuator positions of the grasp (rad), in the model's actuator order (a plain array in
    /// JSON).
    #[serde(serialize_with = "actuator_array")]
    pub actuator_positions: ActuatorVector,
    /// Joint positions `A u + offset` (rad), in the model's DOF order (a plain array in JSON).
    #[serde(serialize_with = "joint_array")]
    pub joint_positions: JointVector,
    /// One per target, in target order.
    pub fingers: Vec<FingerContactReport>,
    /// Object-frame contacts (origin at the sphere centre, axes of H), target order.
    pub contacts: Vec<Contact>,
    /// The same contacts seen from the hand (frames in H).
    pub hand_contacts: Vec<HandContact>,
    /// Hertz pair (pad, object) per contact, for the patch size and peak pressure.
    pub hertz: Vec<Option<HertzPair>>,
    /// The object material's allowable (bruise) pressure, Pa, if known.
    pub object_allowable_pressure: Option<f64>,
    /// `J_h`, the coupling and the actuator limits, when every actuator has a stall torque.
    #[serde(serialize_with = "serialize_hand_load")]
    pub hand_load: Option<HandLoad>,
    /// Why `hand_load` is `None`.
    pub hand_load_note: Option<String>,
}

impl FingertipGrasp {
    /// Whether every pad reached its target.
    pub fn is_reached(&self) -> bool {
        self.reach == GraspReach::Reached
    }
}

/// The pad centre of a finger on its tip link, and its radius (see the [module docs](self)).
fn pad_of(
    model: &HandModel,
    finger: &str,
    fallback: Option<f64>,
) -> Result<(LinkId, f64, Point3<f64>), PlanningError> {
    let f = model
        .finger_by_name(finger)
        .ok_or_else(|| PlanningError::UnknownFinger(finger.to_string()))?;
    let r = f.pad_radius.or(fallback).ok_or_else(|| {
        PlanningError::invalid(
            format!("finger '{finger}' pad_radius"),
            "the model gives none and no pad_radius_fallback is set",
        )
    })?;
    if !(r.is_finite() && r > 0.0) {
        return Err(PlanningError::invalid(
            format!("finger '{finger}' pad_radius"),
            format!("must be finite and > 0, got {r} m"),
        ));
    }
    Ok((f.tip_link, r, Point3::new(-r, 0.0, 0.0)))
}

/// Places the pads of `targets`' fingers on `sphere` by IK and builds the contacts and the hand
/// load; see the [module docs](self) for the rule.
///
/// Errors: a non-positive or non-finite radius or centre, an unknown finger, a finger listed
/// twice, a target direction that is not finite, a finger without pad radius, unknown
/// materials, bad IK options or seed. Not reaching the targets is [`GraspReach::Unreachable`].
pub fn fingertip_grasp(
    model: &HandModel,
    sphere: &Sphere,
    targets: &[FingertipTarget],
    options: &FingertipGraspOptions,
) -> Result<FingertipGrasp, PlanningError> {
    if !(sphere.radius.is_finite() && sphere.radius > 0.0) {
        return Err(PlanningError::invalid(
            "sphere.radius",
            format!("must be finite and > 0, got {} m", sphere.radius),
        ));
    }
    if !sphere.center_h.iter().all(|x| x.is_finite()) {
        return Err(PlanningError::invalid(
            "sphere.center_h",
            "non-finite value",
        ));
    }
    if targets.is_empty() {
        return Err(PlanningError::invalid("targets", "no fingertip target"));
    }
    for (i, t) in targets.iter().enumerate() {
        if !t.direction_h.iter().all(|x| x.is_finite()) {
            return Err(PlanningError::invalid(
                format!("targets[{i}] ({}).direction_h", t.finger),
                "non-finite value",
            ));
        }
        if targets[..i].iter().any(|o| o.finger == t.finger) {
            return Err(PlanningError::invalid(
                format!("targets[{i}].finger"),
                format!("finger '{}' is listed twice", t.finger),
            ));
        }
    }
    let pads = targets
        .iter()
        .map(|t| pad_of(model, &t.finger, options.pad_radius_fallback))
        .collect::<Result<Vec<_>, _>>()?;

    // Materials and the contact model per finger.
    let lib = &options.materials;
    let pad_el = lib.get(&options.pad_material)?.elastic;
    let object_material = lib.get(&options.object_material)?;
    let obj_el = object_material.elastic;
    let hertz: Vec<Option<HertzPair>> = pads
        .iter()
        .map(|&(_, r, _)| HertzPair::spheres(r, pad_el, sphere.radius, obj_el).map(Some))
        .collect::<Result<_, _>>()?;
    let contact_models: Vec<ContactModel> = match options.contact_model {
        FingertipContactModel::Fixed { model } => {
            model.validate()?;
            vec![model; targets.len()]
        }
        FingertipContactModel::HertzPatch {
            nominal_normal_force,
            rolling_factor,
        } => {
            let mu = lib.friction(&options.pad_material, &options.object_material)?;
            hertz
                .iter()
                .map(|p| {
                    let patch = p.expect("built above").at_force(nominal_normal_force)?;
                    Ok(patch_model_from_hertz(&patch, mu, rolling_factor)?)
                })
                .collect::<Result<_, PlanningError>>()?
        }
    };

    // IK, finger by finger.
    let bounds = ActuatorBounds::from_model(model)?;
    let mut u = match &options.seed {
        Some(s) => s.clone(),
        None => ActuatorVector::from_vec(
            bounds
                .limits
                .iter()
                .map(orchard_model::representative_position)
                .collect(),
        ),
    };
    let mut data = KinematicsData::new(model);
    let mut solved = vec![false; model.actuator_count()];
    let mut ik_reports = Vec::with_capacity(targets.len());
    for (t, &(link, r, pad_link)) in targets.iter().zip(&pads) {
        let target_h = sphere.center_h + t.direction_h.into_inner() * (sphere.radius + r);
        let mut free: Vec<ActuatorId> = Vec::new();
        for dof in model.dof_path(link) {
            let a = model.coupling().drives[dof.0].actuator;
            if !solved[a.0] && !free.contains(&a) {
                free.push(a);
            }
        }
        if free.is_empty() {
            return Err(PlanningError::invalid(
                format!("finger '{}'", t.finger),
                "no actuator left to move it (all are driven by earlier fingers or none exists)",
            ));
        }
        let opts = IkOptions {
            free_actuators: Some(free.clone()),
            ..options.ik.clone()
        };
        let task = IkTask::Position {
            link,
            point: pad_link,
            target_h,
        };
        let rep = solve_ik(model, &mut data, &[task], &u, &opts)?;
        u = rep.actuator_positions.clone();
        for a in free {
            solved[a.0] = true;
        }
        ik_reports.push((target_h, rep));
    }

    // Contacts at the final configuration.
    let q = model.joints_from_actuators(&u);
    forward_kinematics(model, &mut data, &q);
    let mut fingers = Vec::with_capacity(targets.len());
    let mut contacts = Vec::with_capacity(targets.len());
    let mut hand_contacts = Vec::with_capacity(targets.len());
    for (i, (t, &(link, r, pad_link))) in targets.iter().zip(&pads).enumerate() {
        let pose = data.hand_from_link[link.0];
        let pad_h = pose * pad_link;
        let rel = pad_h - sphere.center_h;
        let dist = rel.norm();
        if dist < 1e-12 {
            return Err(PlanningError::invalid(
                format!("finger '{}'", t.finger),
                "its pad centre ended at the sphere centre: no contact direction",
            ));
        }
        let u_dir = rel / dist;
        let contact_h = sphere.center_h + u_dir * sphere.radius;
        let contact_link = pose.inverse_transform_point(&contact_h);
        let frame = ContactFrame::from_normal(Unit::new_unchecked(-u_dir));
        let palmar_h = pose.rotation * Vector3::y();
        let facing = palmar_h.dot(&(-u_dir)).clamp(-1.0, 1.0).acos();
        let (target_h, rep) = &ik_reports[i];
        fingers.push(FingerContactReport {
            finger: t.finger.clone(),
            link,
            ik_status: rep.status,
            ik_residual: rep.residual,
            ik_iterations: rep.iterations,
            ik_starts_used: rep.starts_used,
            pad_radius: r,
            pad_center_link: pad_link,
            pad_target_h: *target_h,
            pad_center_h: pad_h,
            contact_point_h: contact_h,
            contact_point_link: contact_link,
            gap: dist - sphere.radius - r,
            pad_facing_angle: facing,
        });
        contacts.push(Contact {
            position: Point3::from(contact_h - sphere.center_h),
            frame,
            model: contact_models[i],
        });
        hand_contacts.push(HandContact {
            link,
            point_link: contact_link,
            frame_h: frame,
            model: contact_models[i],
        });
    }
    let failed: Vec<&FingerContactReport> = fingers
        .iter()
        .filter(|f| f.ik_status != IkStatus::Converged)
        .collect();
    let reach = if failed.is_empty() {
        GraspReach::Reached
    } else {
        GraspReach::Unreachable {
            fingers: failed.iter().map(|f| f.finger.clone()).collect(),
            worst_residual: failed.iter().map(|f| f.ik_residual).fold(0.0, f64::max),
        }
    };

    let jacobian = hand_jacobian(model, &data, &hand_contacts)?;
    let (hand_load, hand_load_note) = hand_load_of(model, jacobian);
    Ok(FingertipGrasp {
        sphere: *sphere,
        reach,
        actuator_positions: u,
        joint_positions: q,
        fingers,
        contacts,
        hand_contacts,
        hertz,
        object_allowable_pressure: object_material.allowable_pressure,
        hand_load,
        hand_load_note,
    })
}

/// A nalgebra vector as a plain JSON array (nalgebra's own form is `[[...], n, null]`).
fn joint_array<S: serde::Serializer>(v: &JointVector, s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(v.as_slice())
}

/// As [`joint_array`] for actuator vectors.
fn actuator_array<S: serde::Serializer>(v: &ActuatorVector, s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(v.as_slice())
}

/// The [`HandLoad`] of a hand Jacobian: the model's coupling matrix and, per actuator, its stall
/// torque (N m) and torque constant (N m / A). `None` with a note when an actuator has no
/// (positive, finite) stall torque.
pub fn hand_load_of(
    model: &HandModel,
    jacobian: DMatrix<f64>,
) -> (Option<HandLoad>, Option<String>) {
    let mut actuators = Vec::with_capacity(model.actuator_count());
    for a in model.actuators() {
        match a.stall_torque {
            Some(s) if s.is_finite() && s > 0.0 => actuators.push(ActuatorLimit {
                name: a.name.clone(),
                stall_torque: s,
                torque_constant: a.torque_constant.filter(|k| k.is_finite() && *k > 0.0),
            }),
            _ => {
                return (
                    None,
                    Some(format!(
                        "actuator '{}' has no stall torque in the model: no actuator limits",
                        a.name
                    )),
                )
            }
        }
    }
    let load = HandLoad {
        jacobian,
        coupling: model.coupling().matrix(),
        actuators,
    };
    (Some(load), None)
}

/// `HandLoad` as `{jacobian: [[row]...], coupling: [[row]...], actuators}` (it has no Serialize
/// of its own).
fn serialize_hand_load<S: serde::Serializer>(
    load: &Option<HandLoad>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Rows<'a> {
        jacobian: Vec<Vec<f64>>,
        coupling: Vec<Vec<f64>>,
        actuators: &'a [ActuatorLimit],
    }
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        m.row_iter().map(|r| r.iter().copied().collect()).collect()
    };
    load.as_ref()
        .map(|l| Rows {
            jacobian: rows(&l.jacobian),
            coupling: rows(&l.coupling),
            actuators: &l.actuators,
        })
        .serialize(serializer)
}
