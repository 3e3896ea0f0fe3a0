//! Reading the URDF XML into [`ModelParts`] (links, joints, actuators, drives, warnings).
//!
//! Checked here, with line numbers: syntax and per-element checks (attributes present, numbers
//! finite, limits ordered, axes non-zero, mimic targets valid), unknown parent/child links and
//! links with two parent joints. Cycles and the single root are left to
//! [`crate::HandModel::new`], which checks the whole tree again.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use roxmltree::{Document, Node};

use crate::error::ModelError;
use crate::model::{unit_axis, Capsule, Geometry, Joint, JointKind, JointLimits, Link, ModelParts};
use crate::ranges::{self, PlausibleRange};

use super::coupling::{resolve_drives, MimicSpec, MovableJoint};
use super::mesh::{MeshRegistry, Resolution};

/// Parsing context: the document (for line numbers) and the source name (for messages).
pub(super) struct Ctx<'a, 'input> {
    pub src: &'a str,
    pub doc: &'a Document<'input>,
}

impl Ctx<'_, '_> {
    /// 1-based line of a node.
    pub fn line(&self, node: Node) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }
    pub fn syntax(&self, node: Node, element: &str, msg: impl std::fmt::Display) -> ModelError {
        ModelError::syntax(
            self.src,
            element,
            format!("line {}: {msg}", self.line(node)),
        )
    }
    pub fn invalid(&self, node: Node, element: &str, msg: impl std::fmt::Display) -> ModelError {
        ModelError::invalid(
            self.src,
            element,
            format!("line {}: {msg}", self.line(node)),
        )
    }

    /// A required attribute.
    fn attr<'n>(
        &self,
        node: Node<'n, '_>,
        element: &str,
        name: &str,
    ) -> Result<&'n str, ModelError> {
        node.attribute(name).ok_or_else(|| {
            self.syntax(
                node,
                element,
                format!("missing required attribute '{name}'"),
            )
        })
    }

    /// An optional finite number attribute.
    fn f64_attr(&self, node: Node, element: &str, name: &str) -> Result<Option<f64>, ModelError> {
        let Some(text) = node.attribute(name) else {
            return Ok(None);
        };
        let v: f64 = text.trim().parse().map_err(|_| {
            self.syntax(
                node,
                element,
                format!("attribute '{name}' is not a number: '{text}'"),
            )
        })?;
        if !v.is_finite() {
            return Err(self.invalid(
                node,
                element,
                format!("attribute '{name}' has a non-finite value: '{text}'"),
            ));
        }
        Ok(Some(v))
    }

    /// `v`, the value of attribute `name`, within `range`.
    fn ranged(
        &self,
        node: Node,
        element: &str,
        name: &str,
        v: f64,
        range: &PlausibleRange,
    ) -> Result<f64, ModelError> {
        range
            .check(v)
            .map_err(|m| self.invalid(node, element, format!("attribute '{name}' {m}")))
    }

    /// An optional attribute of three numbers, each within `range`.
    fn vec3_ranged(
        &self,
        node: Node,
        element: &str,
        name: &str,
        range: &PlausibleRange,
    ) -> Result<Option<Vector3<f64>>, ModelError> {
        let v = self.vec3_attr(node, element, name)?;
        if let Some(v) = &v {
            for x in v.iter() {
                self.ranged(node, element, name, *x, range)?;
            }
        }
        Ok(v)
    }

    /// A required finite number attribute.
    fn f64_required(&self, node: Node, element: &str, name: &str) -> Result<f64, ModelError> {
        self.f64_attr(node, element, name)?.ok_or_else(|| {
            self.syntax(
                node,
                element,
                format!("missing required attribute '{name}'"),
            )
        })
    }

    /// An optional attribute of three finite numbers separated by white space.
    fn vec3_attr(
        &self,
        node: Node,
        element: &str,
        name: &str,
    ) -> Result<Option<Vector3<f64>>, ModelError> {
        let Some(text) = node.attribute(name) else {
            return Ok(None);
        };
        let mut out = [0.0f64; 3];
        let mut count = 0;
        for word in text.split_whitespace() {
            if count == 3 {
                count += 1;
                break;
            }
            out[count] = word.parse().map_err(|_| {
                self.syntax(
                    node,
                    element,
                    format!("attribute '{name}' = '{text}': '{word}' is not a number"),
                )
            })?;
            count += 1;
        }
        if count != 3 {
            return Err(self.syntax(
                node,
                element,
                format!("attribute '{name}' = '{text}' must have exactly 3 numbers"),
            ));
        }
        if !out.iter().all(|x| x.is_finite()) {
            return Err(self.invalid(
                node,
                element,
                format!("attribute '{name}' has a non-finite value (NaN or infinity): '{text}'"),
            ));
        }
        Ok(Some(Vector3::from(out)))
    }

    /// The placement given by an optional `<origin xyz rpy>` child of `parent` (identity if
    /// absent). `element` names the parent, e.g. `joint 'j1'`.
    fn origin(&self, parent: Node, element: &str) -> Result<Isometry3<f64>, ModelError> {
        let Some(node) = child(parent, "origin") else {
            return Ok(Isometry3::identity());
        };
        let el = format!("{element} origin");
        let xyz = self
            .vec3_ranged(node, &el, "xyz", &ranges::COORDINATE)?
            .unwrap_or_else(Vector3::zeros);
        let rpy = self
            .vec3_ranged(node, &el, "rpy", &ranges::ANGLE)?
            .unwrap_or_else(Vector3::zeros);
        Ok(Isometry3::from_parts(
            Translation3::from(xyz),
            rotation_from_rpy(&rpy),
        ))
    }
}

/// URDF's fixed-axis roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub(super) fn rotation_from_rpy(rpy: &Vector3<f64>) -> UnitQuaternion<f64> {
    let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rpy.x);
    let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), rpy.y);
    let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rpy.z);
    rz * ry * rx
}

/// The first child element named `name`.
fn child<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

fn children<'a, 'input>(
    node: Node<'a, 'input>,
    name: &'a str,
) -> impl Iterator<Item = Node<'a, 'input>> + 'a {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// True for elements of the xacro namespace or with an `xacro:` prefix in their name.
fn is_xacro(node: Node) -> bool {
    node.tag_name()
        .namespace()
        .is_some_and(|ns| ns.contains("xacro"))
}

pub(super) fn parse(
    text: &str,
    src: &str,
    base_dir: Option<&Path>,
) -> Result<ModelParts, ModelError> {
    let doc = crate::xml::parse_document(text, src)?;
    let ctx = Ctx { src, doc: &doc };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(ctx.syntax(
            robot,
            "robot",
            format!(
                "the root element is <{}>, expected <robot>",
                robot.tag_name().name()
            ),
        ));
    }
    if let Some(x) = robot.descendants().find(|n| n.is_element() && is_xacro(*n)) {
        return Err(ctx.syntax(
            x,
            &format!("<xacro:{}>", x.tag_name().name()),
            "xacro macros are not URDF: expand the file with `xacro` first",
        ));
    }
    let name = robot.attribute("name").unwrap_or("urdf").to_string();

    let mut meshes = MeshRegistry::new(base_dir);
    let mut links = Vec::new();
    for node in children(robot, "link") {
        links.push(parse_link(&ctx, node, &mut meshes)?);
    }

    let link_names: HashSet<&str> = links.iter().map(|l| l.name.as_str()).collect();
    // For each child link: its parent joint's name and line.
    let mut parent_joint: HashMap<String, (String, u32)> = HashMap::new();
    let mut joints = Vec::new();
    let mut movable = Vec::new();
    for node in children(robot, "joint") {
        let (joint, parent, child, mimic) = parse_joint(&ctx, node)?;
        if joint.kind.is_movable() {
            movable.push(MovableJoint {
                name: joint.name.clone(),
                limits: joint.limits,
                effort_limit: joint.effort_limit,
                mimic,
            });
        } else if let Some(m) = mimic {
            return Err(ctx.invalid(
                node,
                &format!("joint '{}' mimic", joint.name),
                format!("a fixed joint cannot mimic joint '{}'", m.joint),
            ));
        }
        check_endpoints(
            &ctx,
            node,
            &joint.name,
            &parent,
            &child,
            &link_names,
            &mut parent_joint,
        )?;
        joints.push((joint, parent, child));
    }
    let fixed: Vec<&str> = joints
        .iter()
        .filter(|(j, _, _)| !j.kind.is_movable())
        .map(|(j, _, _)| j.name.as_str())
        .collect();
    let (actuators, drives) = resolve_drives(src, &movable, &fixed)?;

    Ok(ModelParts {
        name,
        links,
        joints,
        actuators,
        drives,
        fingers: Vec::new(),
        warnings: meshes.into_warnings(),
    })
}

/// Unknown parent/child links and links with two parent joints, reported with lines here (the
/// same checks in [`crate::HandModel::new`] cannot know lines).
fn check_endpoints(
    ctx: &Ctx,
    node: Node,
    joint: &str,
    parent: &str,
    child: &str,
    links: &HashSet<&str>,
    parent_joint: &mut HashMap<String, (String, u32)>,
) -> Result<(), ModelError> {
    let el = format!("joint '{joint}'");
    for (what, link) in [("parent", parent), ("child", child)] {
        if !links.contains(link) {
            return Err(ctx.invalid(node, &el, format!("unknown {what} link '{link}'")));
        }
    }
    if let Some((other, line)) = parent_joint.get(child) {
        return Err(ctx.invalid(
            node,
            &el,
            format!("link '{child}' already has parent joint '{other}' (line {line})"),
        ));
    }
    parent_joint.insert(child.to_string(), (joint.to_string(), ctx.line(node)));
    Ok(())
}

fn parse_link(ctx: &Ctx, node: Node, meshes: &mut MeshRegistry) -> Result<Link, ModelError> {
    let name = ctx.attr(node, "link", "name")?.to_string();
    let el = format!("link '{name}'");

    let (mut mass, mut center_of_mass) = (0.0, Point3::origin());
    if let Some(inertial) = child(node, "inertial") {
        let iel = format!("{el} inertial");
        let m = child(inertial, "mass")
            .ok_or_else(|| ctx.syntax(inertial, &iel, "missing required element <mass>"))?;
        mass = ctx.f64_required(m, &format!("{iel} mass"), "value")?;
        if mass < 0.0 {
            return Err(ctx.invalid(
                m,
                &format!("{iel} mass"),
                format!("mass must be >= 0, got {mass}"),
            ));
        }
        ctx.ranged(m, &format!("{iel} mass"), "value", mass, &ranges::MASS)?;
        center_of_mass = Point3::from(ctx.origin(inertial, &iel)?.translation.vector);
    }

    let mut collision = Vec::new();
    for (i, c) in children(node, "collision").enumerate() {
        let cel = format!("{el} collision #{i}");
        if let Some(g) = parse_geometry(ctx, c, &cel, &name, meshes)? {
            collision.push(g);
        }
    }
    for (i, v) in children(node, "visual").enumerate() {
        let vel = format!("{el} visual #{i}");
        parse_geometry(ctx, v, &vel, &name, meshes)?;
    }

    Ok(Link {
        name,
        parent_joint: None,
        mass,
        center_of_mass,
        collision,
    })
}

/// The geometry of a `<collision>` or `<visual>` element (`None` for an unknown shape, which is
/// skipped with a warning).
fn parse_geometry(
    ctx: &Ctx,
    node: Node,
    element: &str,
    link: &str,
    meshes: &mut MeshRegistry,
) -> Result<Option<Geometry>, ModelError> {
    let pose = ctx.origin(node, element)?;
    let g = child(node, "geometry")
        .ok_or_else(|| ctx.syntax(node, element, "missing required element <geometry>"))?;
    let Some(shape) = g.children().find(|c| c.is_element()) else {
        return Err(ctx.syntax(g, element, "<geometry> has no shape element"));
    };
    let sel = format!("{element} {}", shape.tag_name().name());
    let positive_in = |v: f64, what: &str, range: &PlausibleRange| -> Result<f64, ModelError> {
        if v > 0.0 {
            ctx.ranged(shape, &sel, what, v, range)
        } else {
            Err(ctx.invalid(shape, &sel, format!("{what} must be > 0, got {v}")))
        }
    };
    let positive = |v: f64, what: &str| {
        positive_in(
            v,
            what,
            if what == "radius" {
                &ranges::RADIUS
            } else {
                &ranges::SIZE
            },
        )
    };
    let geometry = match shape.tag_name().name() {
        "box" => {
            let size = ctx
                .vec3_attr(shape, &sel, "size")?
                .ok_or_else(|| ctx.syntax(shape, &sel, "missing required attribute 'size'"))?;
            if size.iter().any(|&x| x < 0.0) {
                return Err(ctx.invalid(shape, &sel, format!("size must be >= 0, got {size:?}")));
            }
            for x in size.iter() {
                ctx.ranged(shape, &sel, "size", x / 2.0, &ranges::SIZE)?;
            }
            Geometry::Box {
                pose,
                half_extents: size / 2.0,
            }
        }
        "cylinder" => Geometry::Cylinder {
            pose,
            radius: positive(ctx.f64_required(shape, &sel, "radius")?, "radius")?,
            length: positive(ctx.f64_required(shape, &sel, "length")?, "length")?,
        },
        "sphere" => Geometry::Sphere {
            center: Point3::from(pose.translation.vector),
            radius: positive(ctx.f64_required(shape, &sel, "radius")?, "radius")?,
        },
        "capsule" => {
            let radius = positive(ctx.f64_required(shape, &sel, "radius")?, "radius")?;
            let length = positive(ctx.f64_required(shape, &sel, "length")?, "length")?;
            Geometry::Capsule(Capsule {
                a: pose * Point3::new(0.0, 0.0, -length / 2.0),
                b: pose * Point3::new(0.0, 0.0, length / 2.0),
                radius,
            })
        }
        "mesh" => {
            let filename = ctx.attr(shape, &sel, "filename")?;
            let scale = ctx
                .vec3_ranged(shape, &sel, "scale", &ranges::MESH_SCALE)?
                .unwrap_or_else(|| Vector3::repeat(1.0));
            let (filename, resolved) = match meshes.resolve(filename, link) {
                Resolution::Found(path) => (path.display().to_string(), true),
                Resolution::Missing => (filename.to_string(), false),
            };
            Geometry::Mesh {
                pose,
                filename,
                scale,
                resolved,
            }
        }
        other => {
            meshes.warn(
                format!("{element} geometry"),
                format!("line {}: unknown shape <{other}> skipped", ctx.line(shape)),
            );
            return Ok(None);
        }
    };
    Ok(Some(geometry))
}

/// A joint, its parent and child link names, and its mimic element if any.
fn parse_joint(
    ctx: &Ctx,
    node: Node,
) -> Result<(Joint, String, String, Option<MimicSpec>), ModelError> {
    let name = ctx.attr(node, "joint", "name")?.to_string();
    let el = format!("joint '{name}'");
    let kind_name = ctx.attr(node, &el, "type")?;

    let link_of = |tag: &str| -> Result<String, ModelError> {
        let n = child(node, tag)
            .ok_or_else(|| ctx.syntax(node, &el, format!("missing required element <{tag}>")))?;
        Ok(ctx.attr(n, &format!("{el} {tag}"), "link")?.to_string())
    };
    let parent = link_of("parent")?;
    let child_link = link_of("child")?;
    let origin = ctx.origin(node, &el)?;

    let axis = || -> Result<Unit<Vector3<f64>>, ModelError> {
        let (v, at) = match child(node, "axis") {
            Some(a) => (
                ctx.vec3_attr(a, &format!("{el} axis"), "xyz")?
                    .unwrap_or_else(Vector3::x),
                a,
            ),
            None => (Vector3::x(), node),
        };
        unit_axis(&v)
            .ok_or_else(|| ctx.invalid(at, &format!("{el} axis"), format!("axis is zero: {v:?}")))
    };

    let lel = format!("{el} limit");
    let limit = child(node, "limit");
    let linear = kind_name == "prismatic";
    let (effort_range, velocity_range, position_range) = if linear {
        (
            &ranges::EFFORT_FORCE,
            &ranges::LINEAR_VELOCITY,
            &ranges::COORDINATE,
        )
    } else {
        (
            &ranges::EFFORT_TORQUE,
            &ranges::ANGULAR_VELOCITY,
            &ranges::ANGLE,
        )
    };
    let (effort_limit, velocity_limit) = match limit {
        Some(l) => {
            let effort = nonneg(ctx, l, &lel, "effort", ctx.f64_required(l, &lel, "effort")?)?;
            let velocity = nonneg(
                ctx,
                l,
                &lel,
                "velocity",
                ctx.f64_required(l, &lel, "velocity")?,
            )?;
            (
                Some(ctx.ranged(l, &lel, "effort", effort, effort_range)?),
                Some(ctx.ranged(l, &lel, "velocity", velocity, velocity_range)?),
            )
        }
        None => (None, None),
    };
    let bounded_limits = || -> Result<JointLimits, ModelError> {
        let l = limit.ok_or_else(|| {
            ctx.syntax(
                node,
                &el,
                format!(
                    "missing required element <limit> (URDF requires it for {kind_name} joints)"
                ),
            )
        })?;
        let lower = ctx.f64_attr(l, &lel, "lower")?.unwrap_or(0.0);
        let upper = ctx.f64_attr(l, &lel, "upper")?.unwrap_or(0.0);
        ctx.ranged(l, &lel, "lower", lower, position_range)?;
        ctx.ranged(l, &lel, "upper", upper, position_range)?;
        if lower > upper {
            return Err(ctx.invalid(
                l,
                &lel,
                format!("lower limit {lower} is greater than upper limit {upper}"),
            ));
        }
        Ok(JointLimits { lower, upper })
    };

    let (kind, limits) = match kind_name {
        "revolute" => (JointKind::Revolute { axis: axis()? }, bounded_limits()?),
        "prismatic" => (JointKind::Prismatic { axis: axis()? }, bounded_limits()?),
        "continuous" => (
            JointKind::Continuous { axis: axis()? },
            JointLimits::UNBOUNDED,
        ),
        "fixed" => (
            JointKind::Fixed,
            JointLimits {
                lower: 0.0,
                upper: 0.0,
            },
        ),
        "floating" | "planar" => {
            return Err(ctx.invalid(
                node,
                &el,
                format!(
                    "joint type '{kind_name}' is not supported (hand models have revolute, \
                     continuous, prismatic and fixed joints only)"
                ),
            ))
        }
        other => {
            return Err(ctx.invalid(
                node,
                &el,
                format!(
                    "unknown joint type '{other}' (expected revolute, continuous, prismatic, \
                     fixed, floating or planar)"
                ),
            ))
        }
    };

    let mimic = match child(node, "mimic") {
        Some(m) => {
            let mel = format!("{el} mimic");
            let multiplier = ctx.f64_attr(m, &mel, "multiplier")?.unwrap_or(1.0);
            if multiplier != 0.0 {
                // Zero is reported by the coupling resolver, with its own explanation.
                ctx.ranged(m, &mel, "multiplier", multiplier, &ranges::DRIVE_RATIO)?;
            }
            let offset = ctx.f64_attr(m, &mel, "offset")?.unwrap_or(0.0);
            ctx.ranged(m, &mel, "offset", offset, position_range)?;
            Some(MimicSpec {
                joint: ctx.attr(m, &mel, "joint")?.to_string(),
                multiplier,
                offset,
                line: ctx.line(m),
            })
        }
        None => None,
    };

    let joint = Joint {
        name,
        kind,
        parent: crate::LinkId(0),
        child: crate::LinkId(0),
        origin,
        limits,
        effort_limit,
        velocity_limit,
        dof: None,
    };
    Ok((joint, parent, child_link, mimic))
}

fn nonneg(ctx: &Ctx, node: Node, element: &str, what: &str, v: f64) -> Result<f64, ModelError> {
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(ctx.invalid(node, element, format!("{what} must be >= 0, got {v}")))
    }
}
