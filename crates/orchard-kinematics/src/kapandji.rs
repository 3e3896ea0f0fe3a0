//! The Kapandji opposition test (paper section 3.3, Figure 8), made computable for a four-finger
//! hand.
//!
//! Kapandji's clinical test scores thumb opposition from 1 to 10 by the farthest landmark of a
//! fixed sequence that the thumb tip can touch. The orchard hand has no little finger, so the
//! ring finger takes the little finger's role for levels 6-9:
//!
//! | level | landmark touched by the thumb tip | point (in the named link's frame) |
//! |---|---|---|
//! | 1 | radial side of the index proximal phalanx | midpoint of the index `mcp`-`pip` segment, offset by the phalanx radius toward the thumb |
//! | 2 | radial side of the index middle phalanx | midpoint of the index `pip`-`dip` segment, offset likewise |
//! | 3 | index fingertip | the index `tip` landmark |
//! | 4 | middle fingertip | the middle `tip` landmark |
//! | 5 | ring fingertip | the ring `tip` landmark |
//! | 6 | ring distal pad (the little fingertip's role) | midpoint of the ring `dip`-`tip` segment, offset by the pad radius to the palmar side |
//! | 7 | ring DIP crease | the ring `dip` landmark, offset by the joint's radius to the palmar side |
//! | 8 | ring PIP crease | the ring `pip` landmark, offset likewise |
//! | 9 | ring MCP crease (proximal joint) | the ring `mcp` landmark, offset likewise |
//! | 10 | palm (distal palmar crease) | the `palm` landmark (on the root link, on the palm surface) |
//!
//! Definitions, per link (all read from the model, nothing orchard-specific in code):
//! - the *phalanx direction* `e` of a landmark's link runs from that landmark to the next one in the
//!   sequence `mcp, pip, dip, tip` (both expressed in the landmark's link frame at the zero
//!   configuration; exact for every configuration because each landmark is a joint centre on the
//!   joint's axis);
//! - the *palmar* direction is `a x e` normalised, where `a` is the link's parent joint axis: the
//!   direction in which positive flexion moves the phalanx, i.e. toward its pad;
//! - the *radial* direction is `±a`, the sign chosen so that it points toward the thumb's `mcp`
//!   landmark at the zero configuration (the side of the index finger facing the thumb);
//! - the *radius* of a phalanx is the largest capsule radius of its link; for a joint crease it is
//!   the largest capsule radius of the two links the joint connects (the crease is on the skin
//!   surface over the joint); for the distal pad it is the finger's pad radius (or the distal
//!   link's capsule radius). The offset puts each target on the surface the thumb actually touches;
//! - the thumb's contact point is its `tip` landmark (the D-H row-5 fingertip point, which the
//!   model places on the fingertip pad surface).
//!
//! A level passes when the numerical IK ([`crate::solve_ik`] with an [`IkTask::Coincide`] task),
//! with the thumb's actuators and the target finger's actuators free (limits and the coupling
//! honoured, multi-start from the zero configuration plus quasi-random starts), finds a
//! configuration within the joint limits that puts the thumb tip within
//! [`KapandjiOptions::tolerance`] of the landmark. The **score** is the highest `L` such that
//! levels `1..=L` all pass (0 when level 1 fails), as in the clinical test where the levels form a
//! sequence of increasing difficulty.
//!
//! Not checked: collisions between the thumb and the other links on the way to or at the target
//! (the test is about reach, as in the paper's Figure 8).

use std::collections::BTreeMap;

use nalgebra::{Point3, Unit, Vector3};
use orchard_model::{Finger, FingerRole, Geometry, HandModel, LinkId};
use serde::Serialize;
use thiserror::Error;

use crate::error::KinematicsError;
use crate::forward::{forward_kinematics, KinematicsData};
use crate::ik_numeric::{solve_ik, IkOptions, IkTask};

/// Settings of [`kapandji_test`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KapandjiOptions {
    /// A level passes when the thumb tip ends within this distance of the landmark, m
    /// (default 3 mm).
    pub tolerance: f64,
    /// Quasi-random IK starts tried after the zero configuration (default 24).
    pub extra_starts: usize,
    /// IK iterations per start (default 200).
    pub max_iterations: usize,
}

impl Default for KapandjiOptions {
    fn default() -> Self {
        Self {
            tolerance: 3e-3,
            extra_starts: 24,
            max_iterations: 200,
        }
    }
}

/// Bad input to [`kapandji_test`]: the model lacks what the test needs, or an option is invalid.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KapandjiError {
    /// No finger with this role.
    #[error("Kapandji test: the model has no {role} finger")]
    MissingFinger { role: String },
    /// A finger lacks a landmark the test needs (or, for `palm`, no finger carries it).
    #[error("Kapandji test: finger '{finger}' has no landmark '{landmark}'")]
    MissingLandmark { finger: String, landmark: String },
    /// An option out of range.
    #[error("Kapandji test: option {what}: {message}")]
    InvalidOption { what: String, message: String },
    /// The IK rejected its input (a model inconsistency).
    #[error("Kapandji test: {0}")]
    Kinematics(#[from] KinematicsError),
}

/// The outcome of one level.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KapandjiLevel {
    /// 1..=10.
    pub level: u8,
    /// Short name, e.g. `ring_mcp`.
    pub name: String,
    /// What is touched, in words.
    pub description: String,
    /// The link carrying the target point.
    pub target_link: String,
    /// The target point in `target_link`'s frame, m.
    pub target_point_link: Point3<f64>,
    /// True when the thumb tip ended within the tolerance of the target.
    pub pass: bool,
    /// Distance from the thumb tip to the target at `configuration`, m.
    pub residual: f64,
    /// The best configuration found: joint name -> position (rad), every DOF of the model.
    pub configuration: BTreeMap<String, f64>,
    /// Thumb tip at `configuration`, in H, m.
    pub thumb_tip_h: Point3<f64>,
    /// Target point at `configuration`, in H, m.
    pub target_h: Point3<f64>,
}

/// The result of [`kapandji_test`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KapandjiReport {
    /// Highest `L` with levels `1..=L` all passing (0..=10).
    pub score: u8,
    /// The tolerance used, m.
    pub tolerance: f64,
    /// All ten levels, in order (every level is evaluated, also after a failure).
    pub levels: Vec<KapandjiLevel>,
}

/// One level's target: a point on a link, and the fingers whose actuators the IK may move.
#[derive(Clone, Debug, PartialEq)]
pub struct KapandjiTarget {
    pub level: u8,
    pub name: &'static str,
    pub description: &'static str,
    pub link: LinkId,
    /// Point in `link`'s frame, m.
    pub point_link: Point3<f64>,
    /// The finger the target is on (`None` for the palm).
    pub finger: Option<FingerRole>,
}

const SEQUENCE: [&str; 4] = ["mcp", "pip", "dip", "tip"];

fn finger_of(model: &HandModel, role: FingerRole) -> Result<&Finger, KapandjiError> {
    model
        .finger(role)
        .ok_or_else(|| KapandjiError::MissingFinger {
            role: format!("{role:?}").to_lowercase(),
        })
}

fn landmark(finger: &Finger, name: &str) -> Result<(LinkId, Point3<f64>), KapandjiError> {
    finger
        .landmarks
        .iter()
        .find(|l| l.name == name)
        .map(|l| (l.link, l.point))
        .ok_or_else(|| KapandjiError::MissingLandmark {
            finger: finger.name.clone(),
            landmark: name.to_string(),
        })
}

fn link_radius(model: &HandModel, link: LinkId) -> f64 {
    model.links()[link.0]
        .collision
        .iter()
        .filter_map(|g| match g {
            Geometry::Capsule(c) => Some(c.radius),
            Geometry::Sphere { radius, .. } | Geometry::Cylinder { radius, .. } => Some(*radius),
            _ => None,
        })
        .fold(0.0, f64::max)
}

/// The axis of `link`'s parent joint in the link frame (z when the joint is fixed).
fn parent_axis(model: &HandModel, link: LinkId) -> Vector3<f64> {
    model.links()[link.0]
        .parent_joint
        .and_then(|j| model.joints()[j.0].kind.axis())
        .map_or_else(Vector3::z, Unit::into_inner)
}

/// Geometry of a landmark's phalanx at the zero configuration.
struct Phalanx {
    link: LinkId,
    /// Landmark (segment start) in the link frame.
    start: Point3<f64>,
    /// Next landmark (segment end) in the link frame.
    end: Point3<f64>,
    /// Unit palmar direction in the link frame.
    palmar: Vector3<f64>,
    /// Unit joint axis in the link frame.
    axis: Vector3<f64>,
}

fn phalanx(
    model: &HandModel,
    data0: &KinematicsData,
    finger: &Finger,
    start_name: &str,
) -> Result<Phalanx, KapandjiError> {
    let k = SEQUENCE
        .iter()
        .position(|s| *s == start_name)
        .expect("a sequence name");
    let (link, start) = landmark(finger, start_name)?;
    let (end_link, end_point) = landmark(finger, SEQUENCE[k + 1])?;
    let end = data0.hand_from(link).inverse() * (data0.hand_from(end_link) * end_point);
    let e = end - start;
    let axis = parent_axis(model, link);
    let palmar = axis.cross(&e);
    let palmar = if palmar.norm() > 1e-12 {
        palmar.normalize()
    } else {
        Vector3::zeros()
    };
    Ok(Phalanx {
        link,
        start,
        end,
        palmar,
        axis: axis.normalize(),
    })
}

/// The ten targets of the test for `model` (see the [module docs](self) for the definitions).
///
/// Errors: a missing thumb/index/middle/ring finger, a missing `mcp`/`pip`/`dip`/`tip` landmark
/// on a finger that needs it, or no `palm` landmark on any finger.
pub fn kapandji_targets(model: &HandModel) -> Result<Vec<KapandjiTarget>, KapandjiError> {
    let thumb = finger_of(model, FingerRole::Thumb)?;
    let index = finger_of(model, FingerRole::Index)?;
    let middle = finger_of(model, FingerRole::Middle)?;
    let ring = finger_of(model, FingerRole::Ring)?;
    landmark(thumb, "tip")?;
    let mut data0 = KinematicsData::new(model);
    forward_kinematics(model, &mut data0, &model.zero_joints());
    let (thumb_mcp_link, thumb_mcp_point) = landmark(thumb, "mcp")?;
    let thumb_mcp_h = data0.hand_from(thumb_mcp_link) * thumb_mcp_point;

    let radial_side = |ph: &Phalanx| -> Point3<f64> {
        let mid = Point3::from((ph.start.coords + ph.end.coords) * 0.5);
        let mid_h = data0.hand_from(ph.link) * mid;
        let axis_h = data0.hand_from(ph.link).rotation * ph.axis;
        let sign = if axis_h.dot(&(thumb_mcp_h - mid_h)) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        mid + ph.axis * (sign * link_radius(model, ph.link))
    };
    let crease = |ph: &Phalanx| -> Point3<f64> {
        let mut r = link_radius(model, ph.link);
        if let Some(j) = model.links()[ph.link.0].parent_joint {
            r = r.max(link_radius(model, model.joints()[j.0].parent));
        }
        ph.start + ph.palmar * r
    };

    let i_mcp = phalanx(model, &data0, index, "mcp")?;
    let i_pip = phalanx(model, &data0, index, "pip")?;
    let r_mcp = phalanx(model, &data0, ring, "mcp")?;
    let r_pip = phalanx(model, &data0, ring, "pip")?;
    let r_dip = phalanx(model, &data0, ring, "dip")?;
    let pad_r = ring
        .pad_radius
        .unwrap_or_else(|| link_radius(model, r_dip.link));
    let pad = Point3::from((r_dip.start.coords + r_dip.end.coords) * 0.5) + r_dip.palmar * pad_r;
    let tip = |f: &Finger| landmark(f, "tip");
    let (it_l, it_p) = tip(index)?;
    let (mt_l, mt_p) = tip(middle)?;
    let (rt_l, rt_p) = tip(ring)?;
    let (palm_l, palm_p) = model
        .fingers()
        .iter()
        .find_map(|f| f.landmarks.iter().find(|l| l.name == "palm"))
        .map(|l| (l.link, l.point))
        .ok_or_else(|| KapandjiError::MissingLandmark {
            finger: "(any)".into(),
            landmark: "palm".into(),
        })?;

    use FingerRole::*;
    let t = |level, name, description, link, point_link, finger| KapandjiTarget {
        level,
        name,
        description,
        link,
        point_link,
        finger,
    };
    Ok(vec![
        t(
            1,
            "index_proximal_radial",
            "radial side of the index proximal phalanx",
            i_mcp.link,
            radial_side(&i_mcp),
            Some(Index),
        ),
        t(
            2,
            "index_middle_radial",
            "radial side of the index middle phalanx",
            i_pip.link,
            radial_side(&i_pip),
            Some(Index),
        ),
        t(3, "index_tip", "index fingertip", it_l, it_p, Some(Index)),
        t(
            4,
            "middle_tip",
            "middle fingertip",
            mt_l,
            mt_p,
            Some(Middle),
        ),
        t(5, "ring_tip", "ring fingertip", rt_l, rt_p, Some(Ring)),
        t(
            6,
            "ring_distal_pad",
            "ring distal phalanx pad (little fingertip's role)",
            r_dip.link,
            pad,
            Some(Ring),
        ),
        t(
            7,
            "ring_dip",
            "ring DIP crease (palmar surface over the distal joint)",
            r_dip.link,
            crease(&r_dip),
            Some(Ring),
        ),
        t(
            8,
            "ring_pip",
            "ring PIP crease (palmar surface over the middle joint)",
            r_pip.link,
            crease(&r_pip),
            Some(Ring),
        ),
        t(
            9,
            "ring_mcp",
            "ring MCP crease (palmar surface over the proximal joint)",
            r_mcp.link,
            crease(&r_mcp),
            Some(Ring),
        ),
        t(
            10,
            "palm",
            "palm (palm landmark on the palm surface)",
            palm_l,
            palm_p,
            None,
        ),
    ])
}

/// Runs the Kapandji test on `model`; see the [module docs](self).
///
/// Errors only for a model without the needed finger roles or landmarks, or invalid options; a
/// level that cannot be reached is a failed level in the report.
pub fn kapandji_test(
    model: &HandModel,
    options: &KapandjiOptions,
) -> Result<KapandjiReport, KapandjiError> {
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(KapandjiError::InvalidOption {
            what: "tolerance".into(),
            message: format!("must be finite and > 0 m, got {}", options.tolerance),
        });
    }
    if options.max_iterations == 0 {
        return Err(KapandjiError::InvalidOption {
            what: "max_iterations".into(),
            message: "must be at least 1".into(),
        });
    }
    let targets = kapandji_targets(model)?;
    let thumb = finger_of(model, FingerRole::Thumb)?;
    let (thumb_link, thumb_point) = landmark(thumb, "tip")?;
    let mut data = KinematicsData::new(model);
    let seed = model.zero_actuators();
    let mut levels = Vec::with_capacity(targets.len());
    for target in &targets {
        // Free: the actuators driving any DOF on the thumb's or the target finger's chain.
        let mut dofs = model.dof_path(thumb_link);
        if target.finger.is_some() {
            dofs.extend(model.dof_path(target.link));
        }
        let mut free: Vec<_> = dofs
            .iter()
            .map(|d| model.coupling().drives[d.0].actuator)
            .collect();
        free.sort_unstable();
        free.dedup();
        let ik = IkOptions {
            free_actuators: Some(free),
            // Solve tightly; the level's pass/fail uses the (looser) Kapandji tolerance.
            tolerance: (options.tolerance * 1e-3).max(1e-9),
            max_iterations: options.max_iterations,
            extra_starts: options.extra_starts,
            ..IkOptions::default()
        };
        let task = IkTask::Coincide {
            link_a: thumb_link,
            point_a: thumb_point,
            link_b: target.link,
            point_b: target.point_link,
        };
        let report = solve_ik(model, &mut data, &[task], &seed, &ik)?;
        let q = &report.joint_positions;
        forward_kinematics(model, &mut data, q);
        let thumb_tip_h = data.hand_from(thumb_link) * thumb_point;
        let target_h = data.hand_from(target.link) * target.point_link;
        let residual = (thumb_tip_h - target_h).norm();
        let configuration = model
            .dof_names()
            .iter()
            .enumerate()
            .map(|(i, n)| (n.to_string(), q[i]))
            .collect();
        levels.push(KapandjiLevel {
            level: target.level,
            name: target.name.to_string(),
            description: target.description.to_string(),
            target_link: model.links()[target.link.0].name.clone(),
            target_point_link: target.point_link,
            pass: residual <= options.tolerance && model.within_limits(q, 1e-9),
            residual,
            configuration,
            thumb_tip_h,
            target_h,
        });
    }
    let score = levels.iter().take_while(|l| l.pass).count() as u8;
    Ok(KapandjiReport {
        score,
        tolerance: options.tolerance,
        levels,
    })
}
