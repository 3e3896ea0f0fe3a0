//! URDF export of a hand model.
//!
//! - one `<link>` per model link, named as in the model, with an `<inertial>` from
//!   [`crate::inertia::link_inertia`] (origin at the centre of mass, axes of the link frame) and
//!   a `<collision>` per primitive: boxes, cylinders and spheres as URDF has them, capsules as the
//!   widely read `<capsule radius length>` extension (along z of its origin, which the workspace's
//!   importer reads too), meshes by reference; pad spheres that the geometry model adds to
//!   fingers without a tip primitive are written on their tip links;
//! - one `<joint>` per model joint, `<origin xyz rpy>` with URDF's fixed-axis roll-pitch-yaw
//!   (`R = Rz(yaw) Ry(pitch) Rx(roll)`), `<axis>`, `<limit lower upper effort velocity>`
//!   (effort: the joint's limit, else the stall torque of its actuator divided by the drive
//!   ratio, else 0 for "unknown"; velocity: the joint's limit, else 0);
//! - the coupling as `<mimic joint multiplier offset>`: every joint driven by an actuator other
//!   than the actuator's first joint (DOF order) mimics that first joint. URDF has no actuator
//!   variable, so an importer names the actuators after the leading joints and drives them with
//!   ratio 1: the joint-to-joint relations are exact, the actuator scaling and names are not kept
//!   (the MJCF export keeps them).
//!
//! Numbers are written in the shortest form that reads back to the same `f64`.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use orchard_geometry::GeometryModel;
use orchard_model::{Geometry, HandModel, JointKind};

use crate::inertia::link_inertia;
use crate::xml::{nums, Xml};
use crate::{coupling_terms, extra_pads, ExportError, Exported};

/// URDF's roll, pitch, yaw of a rotation (`R = Rz(yaw) Ry(pitch) Rx(roll)`): the pitch from
/// `atan2` (well conditioned near +-90 deg, where `asin` loses half the digits), the yaw from
/// the first column, and the roll from what remains,
/// `Rx(roll) = (Rz(yaw) Ry(pitch))^T R`, whose entries are of order 1 even near the lock.
pub fn rpy(q: &UnitQuaternion<f64>) -> [f64; 3] {
    let m = q.to_rotation_matrix().into_inner();
    let c = m[(0, 0)].hypot(m[(1, 0)]);
    let pitch = (-m[(2, 0)]).atan2(c);
    // atan2(0, 0) = 0 at the exact lock; near it the roll below absorbs the yaw's error.
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    let rest = (UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch))
    .inverse()
        * q;
    let r = rest.to_rotation_matrix().into_inner();
    [r[(2, 1)].atan2(r[(1, 1)]), pitch, yaw]
}

/// `xyz` and `rpy` of a placement.
pub(crate) fn xyz_rpy(p: &Isometry3<f64>) -> (String, String) {
    let [r, pt, y] = rpy(&p.rotation);
    (nums(p.translation.vector.iter().copied()), nums([r, pt, y]))
}

/// The placement of a z-aligned primitive whose axis runs from `a` to `b`.
pub(crate) fn z_to(a: &nalgebra::Point3<f64>, b: &nalgebra::Point3<f64>) -> Isometry3<f64> {
    let d = b - a;
    let rot = UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
        if d.z < 0.0 {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        } else {
            UnitQuaternion::identity()
        }
    });
    Isometry3::from_parts(nalgebra::Translation3::from(a.coords + d / 2.0), rot)
}

fn origin(x: &mut Xml, p: &Isometry3<f64>) {
    let (xyz, rpy) = xyz_rpy(p);
    x.empty("origin", vec![("xyz", xyz.into()), ("rpy", rpy.into())]);
}

fn collision(
    x: &mut Xml,
    name: &str,
    pose: &Isometry3<f64>,
    shape: &str,
    attrs: Vec<(&str, crate::xml::Val)>,
) {
    x.open("collision", vec![("name", name.into())]);
    origin(x, pose);
    x.open("geometry", vec![]);
    x.empty(shape, attrs);
    x.close();
    x.close();
}

/// The URDF of `model` (see the module docs).
pub fn to_urdf(model: &HandModel) -> Result<Exported, ExportError> {
    let mut warnings = Vec::new();
    let pads = match GeometryModel::from_hand(model) {
        Ok(g) => extra_pads(model, &g),
        Err(e) => {
            warnings.push(format!("no pads added: the geometry model failed: {e}"));
            Vec::new()
        }
    };
    let mut x = Xml::new();
    x.open("robot", vec![("name", model.name().into())]);
    x.comment("written by orchard-export from the orchard-hand model; SI units");
    for (li, link) in model.links().iter().enumerate() {
        x.open("link", vec![("name", link.name.as_str().into())]);
        let m = link_inertia(link);
        if m.mass > 0.0 {
            x.open("inertial", vec![]);
            origin(
                &mut x,
                &Isometry3::translation(m.center_of_mass.x, m.center_of_mass.y, m.center_of_mass.z),
            );
            x.empty("mass", vec![("value", m.mass.into())]);
            let i = m.inertia;
            x.empty(
                "inertia",
                vec![
                    ("ixx", i[(0, 0)].into()),
                    ("ixy", i[(0, 1)].into()),
                    ("ixz", i[(0, 2)].into()),
                    ("iyy", i[(1, 1)].into()),
                    ("iyz", i[(1, 2)].into()),
                    ("izz", i[(2, 2)].into()),
                ],
            );
            x.close();
        }
        for (gi, g) in link.collision.iter().enumerate() {
            let name = format!("{}/{gi}", link.name);
            match g {
                Geometry::Capsule(c) => {
                    let l = (c.b - c.a).norm();
                    if l > 0.0 {
                        collision(
                            &mut x,
                            &name,
                            &z_to(&c.a, &c.b),
                            "capsule",
                            vec![("radius", c.radius.into()), ("length", l.into())],
                        );
                    } else {
                        collision(
                            &mut x,
                            &name,
                            &Isometry3::translation(c.a.x, c.a.y, c.a.z),
                            "sphere",
                            vec![("radius", c.radius.into())],
                        );
                    }
                }
                Geometry::Sphere { center, radius } => collision(
                    &mut x,
                    &name,
                    &Isometry3::translation(center.x, center.y, center.z),
                    "sphere",
                    vec![("radius", (*radius).into())],
                ),
                Geometry::Box { pose, half_extents } => collision(
                    &mut x,
                    &name,
                    pose,
                    "box",
                    vec![("size", nums((half_extents * 2.0).iter().copied()).into())],
                ),
                Geometry::Cylinder {
                    pose,
                    radius,
                    length,
                } => collision(
                    &mut x,
                    &name,
                    pose,
                    "cylinder",
                    vec![("radius", (*radius).into()), ("length", (*length).into())],
                ),
                Geometry::Mesh {
                    pose,
                    filename,
                    scale,
                    ..
                } => collision(
                    &mut x,
                    &name,
                    pose,
                    "mesh",
                    vec![
                        ("filename", filename.as_str().into()),
                        ("scale", nums(scale.iter().copied()).into()),
                    ],
                ),
            }
        }
        for p in pads.iter().filter(|p| p.link.0 == li) {
            collision(
                &mut x,
                &format!("{}/pad", link.name),
                &Isometry3::translation(p.center.x, p.center.y, p.center.z),
                "sphere",
                vec![("radius", p.radius.into())],
            );
        }
        x.close();
    }
    let terms = coupling_terms(model);
    for joint in model.joints() {
        let kind = match joint.kind {
            JointKind::Revolute { .. } => "revolute",
            JointKind::Continuous { .. } => "continuous",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::Fixed => "fixed",
        };
        x.open(
            "joint",
            vec![("name", joint.name.as_str().into()), ("type", kind.into())],
        );
        x.empty(
            "parent",
            vec![("link", model.link(joint.parent).name.as_str().into())],
        );
        x.empty(
            "child",
            vec![("link", model.link(joint.child).name.as_str().into())],
        );
        origin(&mut x, &joint.origin);
        if let Some(axis) = joint.kind.axis() {
            x.empty("axis", vec![("xyz", nums(axis.iter().copied()).into())]);
            let effort = joint.effort_limit.or_else(|| {
                let d = joint.dof?;
                let drive = model.coupling().drives[d.0];
                let stall = model.actuator(drive.actuator).stall_torque?;
                Some(stall / drive.ratio.abs())
            });
            let mut attrs = vec![];
            if !matches!(joint.kind, JointKind::Continuous { .. }) {
                attrs.push(("lower", joint.limits.lower.into()));
                attrs.push(("upper", joint.limits.upper.into()));
            }
            attrs.push(("effort", effort.unwrap_or(0.0).into()));
            attrs.push(("velocity", joint.velocity_limit.unwrap_or(0.0).into()));
            x.empty("limit", attrs);
            let id = model.joint_id(&joint.name).expect("joint of the model");
            if let Some(t) = terms.iter().find(|t| t.joint == id) {
                x.empty(
                    "mimic",
                    vec![
                        ("joint", model.joint(t.leader).name.as_str().into()),
                        ("multiplier", t.multiplier.into()),
                        ("offset", t.offset.into()),
                    ],
                );
            }
        }
        x.close();
    }
    Ok(Exported {
        text: x.finish(),
        warnings,
    })
}
