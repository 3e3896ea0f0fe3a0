//! Reading MJCF XML into [`ModelParts`] (see the [`super`] docs for what is read).

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use roxmltree::{Document, Node};

use crate::error::{ModelError, ModelWarning};
use crate::model::{unit_axis, Capsule, Geometry, Joint, JointKind, JointLimits, Link, ModelParts};
use crate::urdf::coupling::{resolve_drives, MimicSpec, MovableJoint};

/// A default class: its parent and its attribute values per element tag.
struct Class {
    parent: Option<String>,
    values: HashMap<String, HashMap<String, String>>,
}

struct Ctx<'a, 'input> {
    src: &'a str,
    doc: &'a Document<'input>,
    classes: HashMap<String, Class>,
    degrees: bool,
    eulerseq: String,
    warnings: Vec<ModelWarning>,
}

fn elements<'a, 'input>(node: Node<'a, 'input>) -> impl Iterator<Item = Node<'a, 'input>> {
    node.children().filter(|c| c.is_element())
}

impl<'a, 'input> Ctx<'a, 'input> {
    fn line(&self, node: Node) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }
    fn syntax(&self, node: Node, element: &str, msg: impl std::fmt::Display) -> ModelError {
        ModelError::syntax(
            self.src,
            element,
            format!("line {}: {msg}", self.line(node)),
        )
    }
    fn invalid(&self, node: Node, element: &str, msg: impl std::fmt::Display) -> ModelError {
        ModelError::invalid(
            self.src,
            element,
            format!("line {}: {msg}", self.line(node)),
        )
    }
    fn warn(&mut self, node: Node, element: &str, msg: impl std::fmt::Display) {
        let line = self.line(node);
        self.warnings.push(ModelWarning {
            element: element.to_string(),
            message: format!("line {line}: {msg}"),
        });
    }

    /// The value of `attr` of `node` (tag `tag`): its own, else from its class chain.
    fn get(&self, node: Node<'a, 'input>, class: &str, attr: &str) -> Option<String> {
        if let Some(v) = node.attribute(attr) {
            return Some(v.to_string());
        }
        let tag = node.tag_name().name();
        let mut cur = Some(class.to_string());
        while let Some(c) = cur {
            let Some(cls) = self.classes.get(&c) else {
                break;
            };
            if let Some(v) = cls.values.get(tag).and_then(|m| m.get(attr)) {
                return Some(v.clone());
            }
            cur = cls.parent.clone();
        }
        None
    }

    fn numbers(
        &self,
        node: Node,
        element: &str,
        attr: &str,
        text: &str,
    ) -> Result<Vec<f64>, ModelError> {
        text.split_whitespace()
            .map(|w| {
                let v: f64 = w.parse().map_err(|_| {
                    self.syntax(
                        node,
                        element,
                        format!("attribute '{attr}' = '{text}': '{w}' is not a number"),
                    )
                })?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(self.invalid(
                        node,
                        element,
                        format!("attribute '{attr}' has a non-finite value: '{text}'"),
                    ))
                }
            })
            .collect()
    }

    /// `attr` as exactly `n` numbers (own or from the class), if present.
    fn fixed(
        &self,
        node: Node<'a, 'input>,
        class: &str,
        element: &str,
        attr: &str,
        n: usize,
    ) -> Result<Option<Vec<f64>>, ModelError> {
        let Some(text) = self.get(node, class, attr) else {
            return Ok(None);
        };
        let v = self.numbers(node, element, attr, &text)?;
        if v.len() != n {
            return Err(self.syntax(
                node,
                element,
                format!("attribute '{attr}' = '{text}' must have exactly {n} numbers"),
            ));
        }
        Ok(Some(v))
    }

    fn vec3(
        &self,
        node: Node<'a, 'input>,
        class: &str,
        element: &str,
        attr: &str,
    ) -> Result<Option<Vector3<f64>>, ModelError> {
        Ok(self
            .fixed(node, class, element, attr, 3)?
            .map(|v| Vector3::new(v[0], v[1], v[2])))
    }

    fn angle(&self, x: f64) -> f64 {
        if self.degrees {
            x.to_radians()
        } else {
            x
        }
    }

    /// The orientation of an element (MJCF's alternatives; identity when none is given).
    fn orientation(
        &self,
        node: Node<'a, 'input>,
        class: &str,
        element: &str,
    ) -> Result<UnitQuaternion<f64>, ModelError> {
        if let Some(q) = self.fixed(node, class, element, "quat", 4)? {
            let quat = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
            if quat.norm() == 0.0 {
                return Err(self.invalid(node, element, "quat is zero"));
            }
            return Ok(UnitQuaternion::from_quaternion(quat));
        }
        if let Some(v) = self.fixed(node, class, element, "axisangle", 4)? {
            let axis = unit_axis(&Vector3::new(v[0], v[1], v[2]))
                .ok_or_else(|| self.invalid(node, element, "axisangle has a zero axis"))?;
            return Ok(UnitQuaternion::from_axis_angle(&axis, self.angle(v[3])));
        }
        if let Some(e) = self.vec3(node, class, element, "euler")? {
            let seq: Vec<char> = self.eulerseq.chars().collect();
            let mut q = UnitQuaternion::identity();
            for (i, c) in seq.iter().enumerate() {
                let axis = match c.to_ascii_lowercase() {
                    'x' => Vector3::x_axis(),
                    'y' => Vector3::y_axis(),
                    _ => Vector3::z_axis(),
                };
                let r = UnitQuaternion::from_axis_angle(&axis, self.angle(e[i]));
                // Lower case: intrinsic (rotating axes, post-multiply); upper: extrinsic.
                q = if c.is_ascii_lowercase() { q * r } else { r * q };
            }
            return Ok(q);
        }
        if let Some(v) = self.fixed(node, class, element, "xyaxes", 6)? {
            let x = Vector3::new(v[0], v[1], v[2]);
            let y0 = Vector3::new(v[3], v[4], v[5]);
            let x = unit_axis(&x).ok_or_else(|| self.invalid(node, element, "xyaxes: zero x"))?;
            let y = unit_axis(&(y0 - x.into_inner() * x.dot(&y0)))
                .ok_or_else(|| self.invalid(node, element, "xyaxes: y parallel to x"))?;
            let z = x.cross(&y);
            let m = Matrix3::from_columns(&[x.into_inner(), y.into_inner(), z]);
            return Ok(UnitQuaternion::from_rotation_matrix(
                &Rotation3::from_matrix_unchecked(m),
            ));
        }
        if let Some(z) = self.vec3(node, class, element, "zaxis")? {
            let z = unit_axis(&z).ok_or_else(|| self.invalid(node, element, "zaxis is zero"))?;
            return Ok(
                UnitQuaternion::rotation_between(&Vector3::z(), &z).unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                }),
            );
        }
        Ok(UnitQuaternion::identity())
    }

    fn pose(
        &self,
        node: Node<'a, 'input>,
        class: &str,
        element: &str,
    ) -> Result<Isometry3<f64>, ModelError> {
        let pos = self
            .vec3(node, class, element, "pos")?
            .unwrap_or_else(Vector3::zeros);
        Ok(Isometry3::from_parts(
            Translation3::from(pos),
            self.orientation(node, class, element)?,
        ))
    }
}

/// Reads the `<default>` tree below `node` into `classes`.
fn read_defaults(node: Node, parent: Option<&str>, classes: &mut HashMap<String, Class>) {
    let name = node
        .attribute("class")
        .map(str::to_string)
        // MuJoCo's top default is `main`; nested ones must be named.
        .unwrap_or_else(|| "main".into());
    let mut values: HashMap<String, HashMap<String, String>> = HashMap::new();
    for c in elements(node) {
        if c.tag_name().name() == "default" {
            continue;
        }
        let m = values.entry(c.tag_name().name().to_string()).or_default();
        for a in c.attributes() {
            m.insert(a.name().to_string(), a.value().to_string());
        }
    }
    classes.insert(
        name.clone(),
        Class {
            parent: parent.map(str::to_string),
            values,
        },
    );
    for c in elements(node).filter(|c| c.tag_name().name() == "default") {
        read_defaults(c, Some(&name), classes);
    }
}

struct Builder {
    links: Vec<Link>,
    joints: Vec<(Joint, String, String)>,
    movable: Vec<MovableJoint>,
    /// Joint name to line of its element.
    joint_lines: HashMap<String, u32>,
}

fn link(name: String, mass: f64, com: Point3<f64>, collision: Vec<Geometry>) -> Link {
    Link {
        name,
        parent_joint: None,
        mass,
        center_of_mass: com,
        collision,
    }
}

fn fixed_joint(name: String, origin: Isometry3<f64>) -> Joint {
    Joint {
        name,
        kind: JointKind::Fixed,
        parent: crate::LinkId(0),
        child: crate::LinkId(0),
        origin,
        limits: JointLimits {
            lower: 0.0,
            upper: 0.0,
        },
        effort_limit: None,
        velocity_limit: None,
        dof: None,
    }
}

pub(super) fn parse(text: &str, src: &str) -> Result<ModelParts, ModelError> {
    let doc = crate::xml::parse_document(text, src)?;
    let root = doc.root_element();
    let mut ctx = Ctx {
        src,
        doc: &doc,
        classes: HashMap::new(),
        degrees: true,
        eulerseq: "xyz".into(),
        warnings: Vec::new(),
    };
    if root.tag_name().name() != "mujoco" {
        return Err(ctx.syntax(
            root,
            "mujoco",
            format!(
                "the root element is <{}>, expected <mujoco>",
                root.tag_name().name()
            ),
        ));
    }
    for c in elements(root) {
        match c.tag_name().name() {
            "include" => {
                return Err(ctx.invalid(
                    c,
                    "include",
                    "<include> is not supported: merge the files first",
                ))
            }
            "compiler" => {
                if let Some(a) = c.attribute("angle") {
                    ctx.degrees = match a {
                        "degree" => true,
                        "radian" => false,
                        other => {
                            return Err(ctx.invalid(
                                c,
                                "compiler",
                                format!("angle must be 'degree' or 'radian', got '{other}'"),
                            ))
                        }
                    };
                }
                if let Some(s) = c.attribute("eulerseq") {
                    if s.len() != 3 || !s.chars().all(|ch| "xyzXYZ".contains(ch)) {
                        return Err(ctx.invalid(
                            c,
                            "compiler",
                            format!("eulerseq must be 3 of xyzXYZ, got '{s}'"),
                        ));
                    }
                    ctx.eulerseq = s.to_string();
                }
            }
            "default" => read_defaults(c, None, &mut ctx.classes),
            _ => {}
        }
    }
    let name = root.attribute("model").unwrap_or("mjcf").to_string();
    let world = elements(root)
        .find(|c| c.tag_name().name() == "worldbody")
        .ok_or_else(|| ctx.syntax(root, "mujoco", "missing required element <worldbody>"))?;
    if let Some(f) = world
        .descendants()
        .find(|n| n.is_element() && n.tag_name().name() == "frame")
    {
        return Err(ctx.invalid(f, "frame", "<frame> is not supported"));
    }
    let tops: Vec<Node> = elements(world)
        .filter(|c| c.tag_name().name() == "body")
        .collect();
    let mut b = Builder {
        links: Vec::new(),
        joints: Vec::new(),
        movable: Vec::new(),
        joint_lines: HashMap::new(),
    };
    let has_joints =
        |n: &Node| elements(*n).any(|c| matches!(c.tag_name().name(), "joint" | "freejoint"));
    match tops.as_slice() {
        [] => return Err(ctx.syntax(world, "worldbody", "no <body> in <worldbody>")),
        [only] if !has_joints(only) => {
            let class = only.attribute("childclass").unwrap_or("main").to_string();
            let el = format!("body '{}'", only.attribute("name").unwrap_or(""));
            let pose = ctx.pose(*only, &class, &el)?;
            if pose.translation.vector.norm() > 0.0 || pose.rotation.angle() > 0.0 {
                ctx.warn(*only, &el, "the root body's placement in the world is dropped (the model frame is the root body's frame)");
            }
            body(&mut ctx, &mut b, *only, None, "main")?;
        }
        _ => {
            b.links
                .push(link("world".into(), 0.0, Point3::origin(), Vec::new()));
            for t in &tops {
                body(&mut ctx, &mut b, *t, Some("world"), "main")?;
            }
        }
    }

    // Equality couplings, as mimics.
    let mut mimics: HashMap<String, MimicSpec> = HashMap::new();
    for eq in elements(root).filter(|c| c.tag_name().name() == "equality") {
        for (i, e) in elements(eq).enumerate() {
            let el = format!("equality {} #{i}", e.tag_name().name());
            if e.tag_name().name() != "joint" {
                ctx.warn(e, &el, "only joint equalities are read; skipped");
                continue;
            }
            let class = e.attribute("class").unwrap_or("main").to_string();
            let j1 = ctx
                .get(e, &class, "joint1")
                .ok_or_else(|| ctx.syntax(e, &el, "missing required attribute 'joint1'"))?;
            let j2 = ctx.get(e, &class, "joint2").ok_or_else(|| {
                ctx.invalid(
                    e,
                    &el,
                    format!("joint '{j1}' locked to a constant (no joint2) is not supported"),
                )
            })?;
            let c = ctx
                .fixed(e, &class, &el, "polycoef", 5)?
                .unwrap_or_else(|| vec![0.0, 1.0, 0.0, 0.0, 0.0]);
            if c[2..].iter().any(|&x| x != 0.0) {
                return Err(ctx.invalid(
                    e,
                    &el,
                    "polycoef: only linear couplings (c2 = c3 = c4 = 0) are supported",
                ));
            }
            if ctx.get(e, &class, "active").as_deref() == Some("false") {
                ctx.warn(e, &el, "inactive equality skipped");
                continue;
            }
            if !b.joint_lines.contains_key(&j1) {
                return Err(ctx.invalid(e, &el, format!("unknown joint1 '{j1}'")));
            }
            if mimics.contains_key(&j1) {
                return Err(ctx.invalid(e, &el, format!("joint '{j1}' is coupled twice")));
            }
            mimics.insert(
                j1,
                MimicSpec {
                    joint: j2,
                    multiplier: c[1],
                    offset: c[0],
                    line: ctx.line(e),
                },
            );
        }
    }
    for m in &mut b.movable {
        m.mimic = mimics.remove(&m.name);
    }
    let fixed: Vec<&str> = b
        .joints
        .iter()
        .filter(|(j, _, _)| !j.kind.is_movable())
        .map(|(j, _, _)| j.name.as_str())
        .collect();
    let (mut actuators, mut drives) = resolve_drives(src, &b.movable, &fixed)?;

    // Actuator elements on independent joints: name, gear, limits, force range.
    let mut ordered = Vec::new();
    for act in elements(root).filter(|c| c.tag_name().name() == "actuator") {
        for (i, a) in elements(act).enumerate() {
            let tag = a.tag_name().name();
            let el = format!("actuator {tag} #{i}");
            if !matches!(
                tag,
                "position" | "motor" | "general" | "velocity" | "intvelocity" | "damper"
            ) {
                ctx.warn(a, &el, "actuator type not read; skipped");
                continue;
            }
            let class = a.attribute("class").unwrap_or("main").to_string();
            let Some(joint) = ctx.get(a, &class, "joint") else {
                ctx.warn(
                    a,
                    &el,
                    "no joint transmission (tendon, site, body); skipped",
                );
                continue;
            };
            let Some(k) = actuators
                .iter()
                .position(|x| x.name == joint && !ordered.contains(&x.name))
            else {
                ctx.warn(
                    a,
                    &el,
                    format!(
                        "joint '{joint}' is coupled to another joint or already actuated; skipped"
                    ),
                );
                continue;
            };
            let gear = match ctx.get(a, &class, "gear") {
                Some(t) => {
                    let v = ctx.numbers(a, &el, "gear", &t)?;
                    *v.first()
                        .ok_or_else(|| ctx.syntax(a, &el, "gear is empty"))?
                }
                None => 1.0,
            };
            if gear == 0.0 {
                return Err(ctx.invalid(a, &el, "gear must be non-zero"));
            }
            let name = a
                .attribute("name")
                .map(str::to_string)
                .unwrap_or_else(|| joint.clone());
            let flag = |attr: &str, range: &str| match ctx.get(a, &class, attr).as_deref() {
                Some("true") => true,
                Some("false") => false,
                _ => ctx.get(a, &class, range).is_some(),
            };
            let ctrl = if flag("ctrllimited", "ctrlrange") {
                ctx.fixed(a, &class, &el, "ctrlrange", 2)?
            } else {
                None
            };
            let force = if flag("forcelimited", "forcerange") {
                ctx.fixed(a, &class, &el, "forcerange", 2)?
            } else {
                None
            };
            let actuator = &mut actuators[k];
            let lim = actuator.limits;
            actuator.limits = match ctrl {
                Some(r) if r[0] <= r[1] => JointLimits {
                    lower: r[0],
                    upper: r[1],
                },
                Some(r) => {
                    return Err(ctx.invalid(
                        a,
                        &el,
                        format!("ctrlrange lower {} > upper {}", r[0], r[1]),
                    ))
                }
                None => {
                    let (x, y) = (lim.lower * gear, lim.upper * gear);
                    JointLimits {
                        lower: x.min(y),
                        upper: x.max(y),
                    }
                }
            };
            if let Some(f) = force {
                let s = f[0].abs().max(f[1].abs());
                actuator.stall_torque = (s > 0.0).then_some(s);
            }
            for d in drives.iter_mut().filter(|d| d.1 == joint) {
                d.1 = name.clone();
                d.2 /= gear;
            }
            actuator.name = name.clone();
            ordered.push(name);
        }
    }
    // Actuator elements first, in file order; the others after, in joint order.
    actuators.sort_by_key(|a| {
        ordered
            .iter()
            .position(|n| *n == a.name)
            .unwrap_or(usize::MAX)
    });

    Ok(ModelParts {
        name,
        links: b.links,
        joints: b.joints,
        actuators,
        drives,
        fingers: Vec::new(),
        warnings: ctx.warnings,
    })
}

/// Reads a `<body>` and its subtree; `parent` is the parent link (`None` for the root body).
fn body<'a, 'input>(
    ctx: &mut Ctx<'a, 'input>,
    b: &mut Builder,
    node: Node<'a, 'input>,
    parent: Option<&str>,
    inherited: &str,
) -> Result<(), ModelError> {
    let name = node
        .attribute("name")
        .ok_or_else(|| {
            ctx.syntax(
                node,
                "body",
                "a body needs a name (links are named after bodies)",
            )
        })?
        .to_string();
    let el = format!("body '{name}'");
    let class = node
        .attribute("childclass")
        .unwrap_or(inherited)
        .to_string();
    // The body's own pose uses no defaults (MJCF has none for bodies).
    let origin = if parent.is_some() {
        ctx.pose(node, "__none__", &el)?
    } else {
        Isometry3::identity()
    };

    let (mut mass, mut com) = (0.0, Point3::origin());
    if let Some(i) = elements(node).find(|c| c.tag_name().name() == "inertial") {
        let iel = format!("{el} inertial");
        mass = ctx
            .fixed(i, "__none__", &iel, "mass", 1)?
            .ok_or_else(|| ctx.syntax(i, &iel, "missing required attribute 'mass'"))?[0];
        if mass < 0.0 {
            return Err(ctx.invalid(i, &iel, format!("mass must be >= 0, got {mass}")));
        }
        com = Point3::from(
            ctx.vec3(i, "__none__", &iel, "pos")?
                .ok_or_else(|| ctx.syntax(i, &iel, "missing required attribute 'pos'"))?,
        );
    }
    let mut collision = Vec::new();
    for (gi, g) in elements(node)
        .filter(|c| c.tag_name().name() == "geom")
        .enumerate()
    {
        let gclass = g.attribute("class").unwrap_or(&class).to_string();
        let gel = format!("{el} geom #{gi}");
        if let Some(geom) = geometry(ctx, g, &gclass, &gel)? {
            collision.push(geom);
        }
    }

    // Joints: a chain of links for a joint off the origin or several joints.
    let mut joints = Vec::new();
    for (ji, j) in elements(node)
        .filter(|c| matches!(c.tag_name().name(), "joint" | "freejoint"))
        .enumerate()
    {
        let jel = format!("{el} joint #{ji}");
        if j.tag_name().name() == "freejoint" {
            return Err(ctx.invalid(
                j,
                &jel,
                "free joints are not supported (hand models have one-DOF joints)",
            ));
        }
        let jclass = j.attribute("class").unwrap_or(&class).to_string();
        let jname = j
            .attribute("name")
            .ok_or_else(|| ctx.syntax(j, &jel, "a joint needs a name"))?
            .to_string();
        let jel = format!("{el} joint '{jname}'");
        let t = ctx
            .get(j, &jclass, "type")
            .unwrap_or_else(|| "hinge".into());
        let axis_v = ctx
            .vec3(j, &jclass, &jel, "axis")?
            .unwrap_or_else(Vector3::z);
        let axis = unit_axis(&axis_v)
            .ok_or_else(|| ctx.invalid(j, &jel, format!("axis is zero: {axis_v:?}")))?;
        let pos = ctx
            .vec3(j, &jclass, &jel, "pos")?
            .unwrap_or_else(Vector3::zeros);
        let range = ctx.fixed(j, &jclass, &jel, "range", 2)?;
        let limited = match ctx.get(j, &jclass, "limited").as_deref() {
            Some("true") => true,
            Some("false") => false,
            Some("auto") | None => range.is_some(),
            Some(other) => {
                return Err(ctx.invalid(
                    j,
                    &jel,
                    format!("limited must be true, false or auto, got '{other}'"),
                ))
            }
        };
        let hinge = match t.as_str() {
            "hinge" => true,
            "slide" => false,
            other => {
                return Err(ctx.invalid(j, &jel, format!(
                    "joint type '{other}' is not supported (hinge and slide only: hand models have one-DOF joints)"
                )))
            }
        };
        let limits = if limited {
            let r = range.ok_or_else(|| ctx.syntax(j, &jel, "limited joint without a range"))?;
            let (lo, hi) = if hinge {
                (ctx.angle(r[0]), ctx.angle(r[1]))
            } else {
                (r[0], r[1])
            };
            if lo > hi {
                return Err(ctx.invalid(
                    j,
                    &jel,
                    format!("range lower {lo} is greater than upper {hi}"),
                ));
            }
            JointLimits {
                lower: lo,
                upper: hi,
            }
        } else {
            JointLimits::UNBOUNDED
        };
        let kind = match (hinge, limited) {
            (true, true) => JointKind::Revolute { axis },
            (true, false) => JointKind::Continuous { axis },
            (false, _) => JointKind::Prismatic { axis },
        };
        if let Some(prev) = b.joint_lines.insert(jname.clone(), ctx.line(j)) {
            return Err(ctx.invalid(
                j,
                &jel,
                format!("joint name '{jname}' used twice (first at line {prev})"),
            ));
        }
        joints.push((jname, kind, limits, pos, axis));
    }
    let mut prev_link = parent.map(str::to_string);
    let mut prev_anchor = Vector3::zeros();
    let n = joints.len();
    let mut first_origin = Some(origin);
    for (k, (jname, kind, limits, pos, _)) in joints.into_iter().enumerate() {
        let last_at_origin = k + 1 == n && pos == Vector3::zeros();
        let child = if last_at_origin {
            name.clone()
        } else {
            format!("{name}/{jname}")
        };
        let step = Isometry3::translation(
            pos.x - prev_anchor.x,
            pos.y - prev_anchor.y,
            pos.z - prev_anchor.z,
        );
        let jorigin = match first_origin.take() {
            Some(o) => o * step,
            None => step,
        };
        b.movable.push(MovableJoint {
            name: jname.clone(),
            limits,
            effort_limit: None,
            mimic: None,
        });
        b.joints.push((
            Joint {
                name: jname.clone(),
                kind,
                parent: crate::LinkId(0),
                child: crate::LinkId(0),
                origin: jorigin,
                limits,
                effort_limit: None,
                velocity_limit: None,
                dof: None,
            },
            prev_link
                .clone()
                .ok_or_else(|| ctx.invalid(node, &el, "the root body cannot have joints"))?,
            child.clone(),
        ));
        if !last_at_origin {
            b.links
                .push(link(child.clone(), 0.0, Point3::origin(), Vec::new()));
        }
        prev_link = Some(child);
        prev_anchor = pos;
        if k + 1 == n && !last_at_origin {
            b.joints.push((
                fixed_joint(
                    format!("{name}/{jname}/anchor"),
                    Isometry3::translation(-pos.x, -pos.y, -pos.z),
                ),
                prev_link.clone().expect("set above"),
                name.clone(),
            ));
        }
    }
    if n == 0 {
        if let Some(p) = parent {
            b.joints.push((
                fixed_joint(format!("{name}/fixed"), origin),
                p.to_string(),
                name.clone(),
            ));
        }
    }
    b.links.push(link(name.clone(), mass, com, collision));
    for c in elements(node).filter(|c| c.tag_name().name() == "body") {
        body(ctx, b, c, Some(&name), &class)?;
    }
    Ok(())
}

/// The collision geometry of a geom (`None`: not colliding or not a supported type).
fn geometry<'a, 'input>(
    ctx: &mut Ctx<'a, 'input>,
    g: Node<'a, 'input>,
    class: &str,
    el: &str,
) -> Result<Option<Geometry>, ModelError> {
    let int = |attr: &str| {
        ctx.get(g, class, attr)
            .map(|v| v.trim() != "0")
            .unwrap_or(true)
    };
    if !int("contype") && !int("conaffinity") {
        return Ok(None);
    }
    let t = ctx.get(g, class, "type").unwrap_or_else(|| "sphere".into());
    let size = match ctx.get(g, class, "size") {
        Some(s) => ctx.numbers(g, el, "size", &s)?,
        None => Vec::new(),
    };
    let need = |k: usize| -> Result<(), ModelError> {
        if size.len() < k {
            Err(ctx.syntax(
                g,
                el,
                format!("a {t} geom needs {k} size value(s), got {}", size.len()),
            ))
        } else if size[..k].iter().any(|&x| x <= 0.0) {
            Err(ctx.invalid(g, el, format!("size values must be > 0, got {size:?}")))
        } else {
            Ok(())
        }
    };
    let fromto = ctx.fixed(g, class, el, "fromto", 6)?;
    let ends = fromto
        .as_ref()
        .map(|f| (Point3::new(f[0], f[1], f[2]), Point3::new(f[3], f[4], f[5])));
    let pose = ctx.pose(g, class, el)?;
    let geom = match t.as_str() {
        "sphere" => {
            need(1)?;
            Geometry::Sphere {
                center: Point3::from(pose.translation.vector),
                radius: size[0],
            }
        }
        "capsule" => {
            need(1)?;
            let (a, bb) = match ends {
                Some(e) => e,
                None => {
                    need(2)?;
                    (
                        pose * Point3::new(0.0, 0.0, -size[1]),
                        pose * Point3::new(0.0, 0.0, size[1]),
                    )
                }
            };
            Geometry::Capsule(Capsule {
                a,
                b: bb,
                radius: size[0],
            })
        }
        "cylinder" => {
            need(1)?;
            match ends {
                Some((a, bb)) => {
                    let d = bb - a;
                    let rot =
                        UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
                            UnitQuaternion::from_axis_angle(
                                &Vector3::x_axis(),
                                std::f64::consts::PI,
                            )
                        });
                    Geometry::Cylinder {
                        pose: Isometry3::from_parts(Translation3::from(a.coords + d / 2.0), rot),
                        radius: size[0],
                        length: d.norm(),
                    }
                }
                None => {
                    need(2)?;
                    Geometry::Cylinder {
                        pose,
                        radius: size[0],
                        length: 2.0 * size[1],
                    }
                }
            }
        }
        "box" => {
            if ends.is_some() {
                ctx.warn(g, el, "box fromto not read; skipped");
                return Ok(None);
            }
            need(3)?;
            Geometry::Box {
                pose,
                half_extents: Vector3::new(size[0], size[1], size[2]),
            }
        }
        "mesh" => {
            let mesh = ctx.get(g, class, "mesh").unwrap_or_default();
            ctx.warn(
                g,
                el,
                format!("mesh '{mesh}' is kept by name only (meshes are not read)"),
            );
            Geometry::Mesh {
                pose,
                filename: mesh,
                scale: Vector3::repeat(1.0),
                resolved: false,
            }
        }
        other => {
            ctx.warn(g, el, format!("geom type '{other}' is not read; skipped"));
            return Ok(None);
        }
    };
    Ok(Some(geom))
}
