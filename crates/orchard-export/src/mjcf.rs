//! MJCF (MuJoCo) export of a hand model.
//!
//! - the body tree of the model: one `<body>` per link, named as in the model, at its joint's
//!   origin (`pos`, `quat` in MuJoCo's `w x y z` order) in its parent body; the joint as a
//!   `hinge` (revolute, continuous: `limited="false"`) or `slide` (prismatic) at the body origin
//!   with the model's axis and `range`; fixed joints give a body without a joint. The root body
//!   (hand frame H) is a child of the world at the origin (world = H), or in a scene
//!   ([`crate::scene`]) a free body welded to a mocap target;
//! - `<inertial>` from [`crate::inertia::link_inertia`] (`fullinertia` about the centre of mass in
//!   the link axes); the compiler's `inertiafromgeom="false"`, so geoms add no mass;
//! - geoms: every collision primitive (capsules by `fromto`, spheres, boxes, cylinders) named
//!   `<link>/<i>`, and the pad spheres the geometry model adds named `<link>/pad`; mesh
//!   references are left out (MuJoCo needs the files), with a warning;
//! - `<contact><exclude>` for every pair of bodies that the geometry model never tests
//!   (`orchard_geometry::model`: same rigid body, adjacent links, palm against knuckles and
//!   proximal phalanges), so that MuJoCo's contacts are the ones the planner considers;
//! - the coupling: `<equality><joint joint1=dependent joint2=leader polycoef="o m 0 0 0">`
//!   (`q1 = o + m q2`), the leader being the actuator's first joint in DOF order;
//! - one `<position>` actuator per model actuator, named as in the model, on its leader joint
//!   with `gear = 1 / ratio` (so the actuator length is the actuator position `u`), `kp` the
//!   servo's proportional stiffness `Kp k_t_out / R` and `kv` its damping
//!   `(Kd k_t_out + k_t_out k_e_out) / R` at the actuator output (orchard-control), `forcerange`
//!   the stall torque and `ctrlrange` the actuator limits. The joint's `armature` is the motor's
//!   reflected rotor inertia `eta N² J_rotor / ratio²`. For a hand whose actuators have no motor
//!   data (URDF hands) the servo cannot be built: the [`MjcfOptions::fallback`] gains are used,
//!   with a warning.
//!
//! A drive offset (`q = r u + o` with `o != 0`) cannot be expressed by a position actuator's
//! gear: it is left out with a warning (the orchard hand has none).

use std::collections::BTreeSet;

use nalgebra::{Isometry3, Point3};
use orchard_control::{ControlParams, HandServo};
use orchard_geometry::GeometryModel;
use orchard_model::{Geometry, HandModel, JointKind, LinkId};
use serde::Serialize;

use crate::inertia::link_inertia;
use crate::xml::{num, nums, Val, Xml};
use crate::{coupling_terms, extra_pads, leaders, ExportError, Exported};

/// Servo gains for actuators without motor data, at the actuator output.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FallbackGains {
    /// N m/rad (or N/m).
    pub kp: f64,
    /// N m s/rad (or N s/m).
    pub kv: f64,
}

/// Options of the MJCF export.
#[derive(Clone, Debug)]
pub struct MjcfOptions {
    /// The control parameters the servo gains come from (default: the shipped
    /// `data/control.toml`).
    pub control: ControlParams,
    /// Gains for hands whose actuators lack motor data. Default: the orchard hand's servo
    /// (1.0 N m/rad, 0.031 N m s/rad with `data/control.toml`).
    pub fallback: FallbackGains,
    /// Simulation time step, s.
    pub timestep: f64,
}

impl Default for MjcfOptions {
    fn default() -> Self {
        MjcfOptions {
            control: ControlParams::builtin(),
            fallback: FallbackGains { kp: 1.0, kv: 0.031 },
            timestep: 0.001,
        }
    }
}

/// Where an actuator's gains came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GainSource {
    /// The joint controller and motor of orchard-control.
    Servo,
    /// [`MjcfOptions::fallback`].
    Fallback,
}

/// The position actuator of one model actuator, at its output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorGains {
    pub name: String,
    /// N m/rad.
    pub kp: f64,
    /// N m s/rad.
    pub kv: f64,
    /// The stall torque, N m, if known.
    pub force_limit: Option<f64>,
    /// Reflected rotor inertia at the output, kg m².
    pub rotor_inertia: f64,
    pub source: GainSource,
}

/// The gains of every actuator of `model` (module docs), and a warning when the fallback was
/// used.
pub fn actuator_gains(
    model: &HandModel,
    options: &MjcfOptions,
) -> (Vec<ActuatorGains>, Vec<String>) {
    match HandServo::new(model, &options.control, 0) {
        Ok(servo) => {
            let gains = model
                .actuators()
                .iter()
                .enumerate()
                .map(|(a, act)| {
                    let motor = servo.motor(a);
                    let c = servo.controller(a);
                    let r = motor.resistance();
                    ActuatorGains {
                        name: act.name.clone(),
                        kp: c.servo_stiffness(),
                        kv: c.gains().kd_v_s_per_rad * motor.output_torque_constant() / r
                            + motor.back_emf_damping(),
                        force_limit: act.stall_torque,
                        rotor_inertia: motor.total_inertia() - motor.load_inertia(),
                        source: GainSource::Servo,
                    }
                })
                .collect();
            (gains, Vec::new())
        }
        Err(e) => {
            let gains = model
                .actuators()
                .iter()
                .map(|act| ActuatorGains {
                    name: act.name.clone(),
                    kp: options.fallback.kp,
                    kv: options.fallback.kv,
                    force_limit: act.stall_torque,
                    rotor_inertia: 0.0,
                    source: GainSource::Fallback,
                })
                .collect();
            (
                gains,
                vec![format!(
                    "actuators: the joint servo cannot be built for this hand ({e}); fallback \
                     gains kp = {} N m/rad, kv = {} N m s/rad",
                    options.fallback.kp, options.fallback.kv
                )],
            )
        }
    }
}

/// `pos` and `quat` (w x y z) of a placement.
pub(crate) fn pos_quat(p: &Isometry3<f64>) -> Vec<(&'static str, Val<'static>)> {
    let q = p.rotation.quaternion();
    vec![
        ("pos", nums(p.translation.vector.iter().copied()).into()),
        ("quat", nums([q.w, q.i, q.j, q.k]).into()),
    ]
}

fn point(p: &Point3<f64>) -> String {
    nums(p.coords.iter().copied())
}

/// Writes the hand's `<body>` tree (the root body and everything below it); `root_attrs` are
/// added to the root body (its `pos`/`quat`, `mocap`), and `root_free_joint` names a free joint
/// of the root body (a hand that moves as a whole). Returns warnings.
pub(crate) fn write_bodies(
    x: &mut Xml,
    model: &HandModel,
    options: &MjcfOptions,
    root_attrs: Vec<(&'static str, Val<'static>)>,
    root_free_joint: Option<&str>,
) -> Vec<String> {
    let mut warnings = Vec::new();
    let pads = match GeometryModel::from_hand(model) {
        Ok(g) => extra_pads(model, &g),
        Err(e) => {
            warnings.push(format!("no pads added: the geometry model failed: {e}"));
            Vec::new()
        }
    };
    let (gains, w) = actuator_gains(model, options);
    warnings.extend(w);
    // Armature per joint: the rotor inertia on the actuator's leader joint.
    let mut armature = vec![0.0; model.joints().len()];
    for (a, lead) in leaders(model).iter().enumerate() {
        if let Some((d, r, _)) = lead {
            armature[model.dofs()[d.0].0] = gains[a].rotor_inertia / (r * r);
        }
    }
    let mut meshes = 0usize;
    write_body(
        x,
        model,
        LinkId(0),
        root_attrs,
        root_free_joint,
        &pads,
        &armature,
        &mut meshes,
    );
    if meshes > 0 {
        warnings.push(format!(
            "{meshes} mesh geometries left out (MJCF needs the mesh files as assets)"
        ));
    }
    warnings
}

#[allow(clippy::too_many_arguments)]
fn write_body(
    x: &mut Xml,
    model: &HandModel,
    link_id: LinkId,
    attrs: Vec<(&'static str, Val<'static>)>,
    free_joint: Option<&str>,
    pads: &[crate::ExtraPad],
    armature: &[f64],
    meshes: &mut usize,
) {
    let link = model.link(link_id);
    let mut head: Vec<(&str, Val)> = vec![("name", link.name.as_str().into())];
    head.extend(attrs);
    x.open("body", head);
    if let Some(name) = free_joint {
        x.empty("freejoint", vec![("name", name.into())]);
    }
    if let Some(j) = link.parent_joint {
        let joint = model.joint(j);
        let axis = |a: &nalgebra::Unit<nalgebra::Vector3<f64>>| nums(a.iter().copied());
        let mut ja: Vec<(&str, Val)> = vec![("name", joint.name.as_str().into())];
        match joint.kind {
            JointKind::Revolute { axis: a } | JointKind::Prismatic { axis: a } => {
                let t = if matches!(joint.kind, JointKind::Revolute { .. }) {
                    "hinge"
                } else {
                    "slide"
                };
                ja.push(("type", t.into()));
                ja.push(("axis", axis(&a).into()));
                ja.push(("limited", "true".into()));
                ja.push((
                    "range",
                    nums([joint.limits.lower, joint.limits.upper]).into(),
                ));
            }
            JointKind::Continuous { axis: a } => {
                ja.push(("type", "hinge".into()));
                ja.push(("axis", axis(&a).into()));
                ja.push(("limited", "false".into()));
            }
            JointKind::Fixed => {}
        }
        if joint.kind.is_movable() {
            if armature[j.0] > 0.0 {
                ja.push(("armature", num(armature[j.0]).into()));
            }
            x.empty("joint", ja);
        }
    }
    let m = link_inertia(link);
    if m.mass > 0.0 {
        let i = m.inertia;
        x.empty(
            "inertial",
            vec![
                ("pos", point(&m.center_of_mass).into()),
                ("mass", m.mass.into()),
                (
                    "fullinertia",
                    nums([
                        i[(0, 0)],
                        i[(1, 1)],
                        i[(2, 2)],
                        i[(0, 1)],
                        i[(0, 2)],
                        i[(1, 2)],
                    ])
                    .into(),
                ),
            ],
        );
    }
    for (gi, g) in link.collision.iter().enumerate() {
        let name = format!("{}/{gi}", link.name);
        let mut ga: Vec<(&str, Val)> = vec![("name", name.into())];
        match g {
            Geometry::Capsule(c) => {
                if c.a == c.b {
                    ga.push(("type", "sphere".into()));
                    ga.push(("pos", point(&c.a).into()));
                } else {
                    ga.push(("type", "capsule".into()));
                    ga.push(("fromto", format!("{} {}", point(&c.a), point(&c.b)).into()));
                }
                ga.push(("size", c.radius.into()));
            }
            Geometry::Sphere { center, radius } => {
                ga.push(("type", "sphere".into()));
                ga.push(("pos", point(center).into()));
                ga.push(("size", (*radius).into()));
            }
            Geometry::Box { pose, half_extents } => {
                ga.push(("type", "box".into()));
                ga.extend(pos_quat(pose));
                ga.push(("size", nums(half_extents.iter().copied()).into()));
            }
            Geometry::Cylinder {
                pose,
                radius,
                length,
            } => {
                ga.push(("type", "cylinder".into()));
                ga.extend(pos_quat(pose));
                ga.push(("size", nums([*radius, length / 2.0]).into()));
            }
            Geometry::Mesh { .. } => {
                *meshes += 1;
                continue;
            }
        }
        x.empty("geom", ga);
    }
    for p in pads.iter().filter(|p| p.link == link_id) {
        x.empty(
            "geom",
            vec![
                ("name", format!("{}/pad", link.name).into()),
                ("type", "sphere".into()),
                ("pos", point(&p.center).into()),
                ("size", p.radius.into()),
            ],
        );
    }
    for joint in model.joints().iter().filter(|j| j.parent == link_id) {
        let child = joint.child;
        write_body(
            x,
            model,
            child,
            pos_quat(&joint.origin),
            None,
            pads,
            armature,
            meshes,
        );
    }
    x.close();
}

/// Writes `<contact>`, `<equality>` and `<actuator>` of the hand. Returns warnings.
pub(crate) fn write_sections(x: &mut Xml, model: &HandModel, options: &MjcfOptions) -> Vec<String> {
    let mut warnings = Vec::new();
    // Contact exclusions: body pairs with geoms that the geometry model never tests.
    if let Ok(g) = GeometryModel::from_hand(model) {
        let mut allowed = BTreeSet::new();
        for &(i, j) in g.pairs() {
            let (a, b) = (g.objects()[i].link.0, g.objects()[j].link.0);
            allowed.insert((a.min(b), a.max(b)));
        }
        let with_geoms: Vec<usize> = (0..model.links().len())
            .filter(|&l| g.objects().iter().any(|o| o.link.0 == l))
            .collect();
        let mut excludes = Vec::new();
        for (k, &a) in with_geoms.iter().enumerate() {
            for &b in &with_geoms[k + 1..] {
                if !allowed.contains(&(a, b)) {
                    excludes.push((a, b));
                }
            }
        }
        if !excludes.is_empty() {
            x.open("contact", vec![]);
            for (a, b) in excludes {
                x.empty(
                    "exclude",
                    vec![
                        ("body1", model.links()[a].name.as_str().into()),
                        ("body2", model.links()[b].name.as_str().into()),
                    ],
                );
            }
            x.close();
        }
    }
    let terms = coupling_terms(model);
    if !terms.is_empty() {
        x.open("equality", vec![]);
        for t in &terms {
            x.empty(
                "joint",
                vec![
                    ("joint1", model.joint(t.joint).name.as_str().into()),
                    ("joint2", model.joint(t.leader).name.as_str().into()),
                    (
                        "polycoef",
                        nums([t.offset, t.multiplier, 0.0, 0.0, 0.0]).into(),
                    ),
                ],
            );
        }
        x.close();
    }
    let (gains, _) = actuator_gains(model, options);
    let leads = leaders(model);
    if model.actuator_count() > 0 {
        x.open("actuator", vec![]);
        for (a, act) in model.actuators().iter().enumerate() {
            let Some((d, r, o)) = leads[a] else {
                warnings.push(format!(
                    "actuator '{}': drives no joint, left out",
                    act.name
                ));
                continue;
            };
            if o != 0.0 {
                warnings.push(format!(
                    "actuator '{}': drive offset {o} of joint '{}' left out (a position \
                     actuator's length is gear * q)",
                    act.name,
                    model.dof_joint(d).name
                ));
            }
            let g = &gains[a];
            let mut aa: Vec<(&str, Val)> = vec![
                ("name", act.name.as_str().into()),
                ("joint", model.dof_joint(d).name.as_str().into()),
                ("gear", (1.0 / r).into()),
                ("kp", g.kp.into()),
                ("kv", g.kv.into()),
            ];
            if act.limits.lower.is_finite() && act.limits.upper.is_finite() {
                aa.push(("ctrllimited", "true".into()));
                aa.push((
                    "ctrlrange",
                    nums([act.limits.lower, act.limits.upper]).into(),
                ));
            } else {
                aa.push(("ctrllimited", "false".into()));
            }
            if let Some(s) = g.force_limit {
                aa.push(("forcelimited", "true".into()));
                aa.push(("forcerange", nums([-s, s]).into()));
            }
            x.empty("position", aa);
        }
        x.close();
    }
    warnings
}

/// The `<compiler>` and `<option>` of every export; `option_attrs` are added to `<option>`.
pub(crate) fn write_header(
    x: &mut Xml,
    options: &MjcfOptions,
    option_attrs: Vec<(&'static str, Val<'static>)>,
) {
    x.comment("written by orchard-export from the orchard-hand model; SI units, radians");
    x.empty(
        "compiler",
        vec![
            ("angle", "radian".into()),
            ("autolimits", "true".into()),
            ("inertiafromgeom", "false".into()),
        ],
    );
    let mut attrs = vec![("timestep", options.timestep.into())];
    attrs.extend(option_attrs);
    x.empty("option", attrs);
}

/// The MJCF of `model` fixed at the world origin (see the module docs).
pub fn to_mjcf(model: &HandModel, options: &MjcfOptions) -> Result<Exported, ExportError> {
    if !(options.timestep.is_finite() && options.timestep > 0.0 && options.timestep <= 0.1) {
        return Err(ExportError::invalid(
            "timestep",
            format!("must be in (0, 0.1] s, got {}", options.timestep),
        ));
    }
    let mut x = Xml::new();
    x.open("mujoco", vec![("model", model.name().into())]);
    write_header(&mut x, options, vec![]);
    x.open("worldbody", vec![]);
    let mut warnings = write_bodies(&mut x, model, options, vec![], None);
    x.close();
    warnings.extend(write_sections(&mut x, model, options));
    Ok(Exported {
        text: x.finish(),
        warnings,
    })
}
