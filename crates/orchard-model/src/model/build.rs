//! Checking and ordering the parts of a model.

use std::collections::HashMap;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use crate::error::ModelError;
use crate::model::*;
use crate::ranges::{self, PlausibleRange};

fn source_name(source: &ModelSource) -> String {
    match source {
        ModelSource::Builtin(n) => format!("<builtin {n}>"),
        ModelSource::File(p) => p.display().to_string(),
        ModelSource::Memory => "<memory>".to_string(),
    }
}

fn check_finite_iso(src: &str, element: &str, iso: &Isometry3<f64>) -> Result<(), ModelError> {
    let ok = iso.translation.vector.iter().all(|x| x.is_finite())
        && iso.rotation.coords.iter().all(|x| x.is_finite());
    if ok {
        Ok(())
    } else {
        Err(ModelError::invalid(
            src,
            element,
            "origin has a non-finite value (NaN or infinity)",
        ))
    }
}

/// `x` within `range`, else an error naming `element`.
fn in_range(src: &str, element: &str, range: &PlausibleRange, x: f64) -> Result<(), ModelError> {
    range
        .check(x)
        .map(|_| ())
        .map_err(|m| ModelError::invalid(src, element, m))
}

/// Every coordinate of a point or translation within [`ranges::COORDINATE`].
fn coords_in_range(src: &str, element: &str, v: &Vector3<f64>) -> Result<(), ModelError> {
    for x in v.iter() {
        in_range(src, element, &ranges::COORDINATE, *x)?;
    }
    Ok(())
}

/// A unit quaternion's coordinates are finite and of norm 1 (a hand-built `Isometry3` may carry
/// any quaternion through `Unit::new_unchecked`).
fn check_rotation(src: &str, element: &str, q: &UnitQuaternion<f64>) -> Result<(), ModelError> {
    if !q.coords.iter().all(|x| x.is_finite()) {
        return Err(ModelError::invalid(
            src,
            element,
            "rotation has a non-finite value (NaN or infinity)",
        ));
    }
    let n = q.coords.norm();
    if (n - 1.0).abs() > 1e-9 {
        return Err(ModelError::invalid(
            src,
            element,
            format!("rotation quaternion has norm {n}, expected 1"),
        ));
    }
    Ok(())
}

fn check_pose(src: &str, element: &str, iso: &Isometry3<f64>) -> Result<(), ModelError> {
    check_finite_iso(src, element, iso)?;
    check_rotation(src, element, &iso.rotation)?;
    coords_in_range(src, element, &iso.translation.vector)
}

fn check_geometry(src: &str, link: &str, g: &Geometry) -> Result<(), ModelError> {
    let el = |what: &str| format!("link '{link}' collision {what}");
    match g {
        Geometry::Capsule(c) => {
            coords_in_range(src, &el("capsule a"), &c.a.coords)?;
            coords_in_range(src, &el("capsule b"), &c.b.coords)?;
            in_range(src, &el("capsule radius"), &ranges::RADIUS, c.radius)?;
            in_range(
                src,
                &el("capsule length"),
                &ranges::SIZE,
                (c.b - c.a).norm(),
            )
        }
        Geometry::Sphere { center, radius } => {
            coords_in_range(src, &el("sphere center"), &center.coords)?;
            in_range(src, &el("sphere radius"), &ranges::RADIUS, *radius)
        }
        Geometry::Box { pose, half_extents } => {
            check_pose(src, &el("box pose"), pose)?;
            for h in half_extents.iter() {
                in_range(src, &el("box half extents"), &ranges::SIZE, *h)?;
            }
            Ok(())
        }
        Geometry::Cylinder {
            pose,
            radius,
            length,
        } => {
            check_pose(src, &el("cylinder pose"), pose)?;
            in_range(src, &el("cylinder radius"), &ranges::RADIUS, *radius)?;
            in_range(src, &el("cylinder length"), &ranges::SIZE, *length)
        }
        Geometry::Mesh { pose, scale, .. } => {
            check_pose(src, &el("mesh pose"), pose)?;
            for s in scale.iter() {
                in_range(src, &el("mesh scale"), &ranges::MESH_SCALE, *s)?;
            }
            Ok(())
        }
    }
}

pub(crate) fn build(parts: ModelParts, source: ModelSource) -> Result<HandModel, ModelError> {
    let src = source_name(&source);
    let ModelParts {
        name,
        links,
        joints,
        actuators,
        drives,
        fingers,
        warnings,
    } = parts;

    if links.is_empty() {
        return Err(ModelError::invalid(&src, "links", "the model has no links"));
    }

    // Unique link names.
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in links.iter().enumerate() {
        if l.name.is_empty() {
            return Err(ModelError::invalid(
                &src,
                format!("link #{i}"),
                "empty link name",
            ));
        }
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::invalid(
                &src,
                format!("link '{}'", l.name),
                "duplicate link name",
            ));
        }
        in_range(
            &src,
            &format!("link '{}' mass", l.name),
            &ranges::MASS,
            l.mass,
        )?;
        coords_in_range(
            &src,
            &format!("link '{}' center of mass", l.name),
            &l.center_of_mass.coords,
        )?;
        for g in &l.collision {
            check_geometry(&src, &l.name, g)?;
        }
    }

    // Joints: names, endpoints, numbers.
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()]; // joint index per child link
    let mut resolved: Vec<(usize, usize)> = Vec::with_capacity(joints.len());
    for (i, (j, parent, child)) in joints.iter().enumerate() {
        let el = format!("joint '{}'", j.name);
        if j.name.is_empty() {
            return Err(ModelError::invalid(
                &src,
                format!("joint #{i}"),
                "empty joint name",
            ));
        }
        if joint_names.insert(j.name.as_str(), i).is_some() {
            return Err(ModelError::invalid(&src, el, "duplicate joint name"));
        }
        let p = *link_index.get(parent.as_str()).ok_or_else(|| {
            ModelError::invalid(&src, &el, format!("unknown parent link '{parent}'"))
        })?;
        let c = *link_index.get(child.as_str()).ok_or_else(|| {
            ModelError::invalid(&src, &el, format!("unknown child link '{child}'"))
        })?;
        if p == c {
            return Err(ModelError::invalid(
                &src,
                el,
                "parent and child are the same link",
            ));
        }
        if let Some(prev) = parent_of[c] {
            return Err(ModelError::invalid(
                &src,
                el,
                format!(
                    "link '{child}' already has parent joint '{}'",
                    joints[prev].0.name
                ),
            ));
        }
        parent_of[c] = Some(i);
        check_pose(&src, &format!("{el} origin"), &j.origin)?;
        if let Some(axis) = j.kind.axis() {
            if !axis.iter().all(|x| x.is_finite()) {
                return Err(ModelError::invalid(&src, el, "axis has a non-finite value"));
            }
            let n = axis.norm();
            if (n - 1.0).abs() > 1e-9 {
                return Err(ModelError::invalid(
                    &src,
                    format!("{el} axis"),
                    format!("axis has norm {n}, expected a unit vector"),
                ));
            }
        }
        let lim = j.limits;
        if lim.lower.is_nan() || lim.upper.is_nan() {
            return Err(ModelError::invalid(&src, el, "limit is NaN"));
        }
        if lim.lower > lim.upper {
            return Err(ModelError::invalid(
                &src,
                el,
                format!(
                    "lower limit {} is greater than upper limit {}",
                    lim.lower, lim.upper
                ),
            ));
        }
        if matches!(
            j.kind,
            JointKind::Revolute { .. } | JointKind::Prismatic { .. }
        ) && !(lim.lower.is_finite() && lim.upper.is_finite())
        {
            return Err(ModelError::invalid(
                &src,
                el,
                "a revolute or prismatic joint needs finite limits",
            ));
        }
        let linear = matches!(j.kind, JointKind::Prismatic { .. });
        match j.kind {
            JointKind::Revolute { .. } => {
                in_range(
                    &src,
                    &format!("{el} lower limit"),
                    &ranges::ANGLE,
                    lim.lower,
                )?;
                in_range(
                    &src,
                    &format!("{el} upper limit"),
                    &ranges::ANGLE,
                    lim.upper,
                )?;
            }
            JointKind::Prismatic { .. } => {
                in_range(
                    &src,
                    &format!("{el} lower limit"),
                    &ranges::COORDINATE,
                    lim.lower,
                )?;
                in_range(
                    &src,
                    &format!("{el} upper limit"),
                    &ranges::COORDINATE,
                    lim.upper,
                )?;
            }
            _ => {}
        }
        let (effort_range, velocity_range) = if linear {
            (&ranges::EFFORT_FORCE, &ranges::LINEAR_VELOCITY)
        } else {
            (&ranges::EFFORT_TORQUE, &ranges::ANGULAR_VELOCITY)
        };
        for (what, v, r) in [
            ("effort limit", j.effort_limit, effort_range),
            ("velocity limit", j.velocity_limit, velocity_range),
        ] {
            if let Some(v) = v {
                in_range(&src, &format!("{el} {what}"), r, v)?;
            }
        }
        resolved.push((p, c));
    }

    // Exactly one root.
    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| parent_of[i].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots.iter().map(|&i| links[i].name.as_str()).collect();
        return Err(ModelError::invalid(
            &src,
            "links",
            if roots.is_empty() {
                "no root link: the joints form a cycle".to_string()
            } else {
                format!(
                    "expected one root link, found {}: {}",
                    roots.len(),
                    names.join(", ")
                )
            },
        ));
    }
    let root = roots[0];

    // Topological order (breadth first from the root); links not reached lie on a cycle.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (ji, &(p, _)) in resolved.iter().enumerate() {
        children[p].push(ji);
    }
    let mut link_order = vec![root];
    let mut joint_order = Vec::with_capacity(joints.len());
    let mut k = 0;
    while k < link_order.len() {
        let l = link_order[k];
        for &ji in &children[l] {
            joint_order.push(ji);
            link_order.push(resolved[ji].1);
        }
        k += 1;
    }
    if link_order.len() != links.len() {
        let stuck: Vec<&str> = (0..links.len())
            .filter(|i| !link_order.contains(i))
            .map(|i| links[i].name.as_str())
            .collect();
        return Err(ModelError::invalid(
            &src,
            "joints",
            format!(
                "cycle: links not reachable from root '{}': {}",
                links[root].name,
                stuck.join(", ")
            ),
        ));
    }
    let mut new_link = vec![0usize; links.len()];
    for (new, &old) in link_order.iter().enumerate() {
        new_link[old] = new;
    }
    let mut new_joint = vec![0usize; joints.len()];
    for (new, &old) in joint_order.iter().enumerate() {
        new_joint[old] = new;
    }

    let mut out_links: Vec<Link> = link_order.iter().map(|&i| links[i].clone()).collect();
    let mut out_joints: Vec<Joint> = Vec::with_capacity(joints.len());
    let mut dofs = Vec::new();
    for &old in &joint_order {
        let (mut j, _, _) = joints[old].clone();
        let (p, c) = resolved[old];
        j.parent = LinkId(new_link[p]);
        j.child = LinkId(new_link[c]);
        j.dof = if j.kind.is_movable() {
            dofs.push(JointId(out_joints.len()));
            Some(DofId(dofs.len() - 1))
        } else {
            None
        };
        out_links[new_link[c]].parent_joint = Some(JointId(out_joints.len()));
        out_joints.push(j);
    }
    out_links[0].parent_joint = None;
    let _ = new_joint;

    // Actuators.
    let mut act_index: HashMap<&str, usize> = HashMap::new();
    for (i, a) in actuators.iter().enumerate() {
        let el = format!("actuator '{}'", a.name);
        if act_index.insert(a.name.as_str(), i).is_some() {
            return Err(ModelError::invalid(&src, el, "duplicate actuator name"));
        }
        if a.name.is_empty() {
            return Err(ModelError::invalid(
                &src,
                format!("actuator #{i}"),
                "empty actuator name",
            ));
        }
        for (what, v, r) in [
            ("gear_ratio", a.gear_ratio, &ranges::GEAR_RATIO),
            (
                "torque_constant",
                a.torque_constant,
                &ranges::TORQUE_CONSTANT,
            ),
            ("stall_torque", a.stall_torque, &ranges::TORQUE),
            ("current_limit", a.current_limit, &ranges::CURRENT),
        ] {
            if let Some(v) = v {
                in_range(&src, &format!("{el} {what}"), r, v)?;
            }
        }
        if a.limits.lower.is_nan() || a.limits.upper.is_nan() || a.limits.lower > a.limits.upper {
            return Err(ModelError::invalid(
                &src,
                el,
                format!(
                    "bad limits: lower {} upper {}",
                    a.limits.lower, a.limits.upper
                ),
            ));
        }
    }

    // Drives: one per DOF.
    let mut drive_of: Vec<Option<JointDrive>> = vec![None; dofs.len()];
    for (jname, aname, ratio, offset) in &drives {
        let el = format!("joint '{jname}' drive");
        let ji = *joint_names
            .get(jname.as_str())
            .ok_or_else(|| ModelError::invalid(&src, &el, format!("unknown joint '{jname}'")))?;
        let dof = out_joints[new_joint_of(&joint_order, ji)]
            .dof
            .ok_or_else(|| ModelError::invalid(&src, &el, "a fixed joint cannot be driven"))?;
        let ai = *act_index
            .get(aname.as_str())
            .ok_or_else(|| ModelError::invalid(&src, &el, format!("unknown actuator '{aname}'")))?;
        in_range(&src, &format!("{el} ratio"), &ranges::DRIVE_RATIO, *ratio)?;
        let offset_range = if matches!(
            out_joints[new_joint_of(&joint_order, ji)].kind,
            JointKind::Prismatic { .. }
        ) {
            &ranges::COORDINATE
        } else {
            &ranges::ANGLE
        };
        in_range(&src, &format!("{el} offset"), offset_range, *offset)?;
        if drive_of[dof.0].is_some() {
            return Err(ModelError::invalid(&src, el, "joint is driven twice"));
        }
        drive_of[dof.0] = Some(JointDrive {
            actuator: ActuatorId(ai),
            ratio: *ratio,
            offset: *offset,
        });
    }
    let mut out_drives = Vec::with_capacity(dofs.len());
    for (i, d) in drive_of.into_iter().enumerate() {
        match d {
            Some(d) => out_drives.push(d),
            None => {
                return Err(ModelError::invalid(
                    &src,
                    format!("joint '{}'", out_joints[dofs[i].0].name),
                    "movable joint is driven by no actuator",
                ))
            }
        }
    }
    let mut used = vec![false; actuators.len()];
    for d in &out_drives {
        used[d.actuator.0] = true;
    }
    if let Some(i) = used.iter().position(|u| !u) {
        return Err(ModelError::invalid(
            &src,
            format!("actuator '{}'", actuators[i].name),
            "drives no joint",
        ));
    }

    // Fingers.
    let link_id = |name: &str| {
        link_order
            .iter()
            .position(|&old| links[old].name == name)
            .map(LinkId)
    };
    let mut out_fingers = Vec::with_capacity(fingers.len());
    let mut finger_names: HashMap<&str, usize> = HashMap::new();
    for (i, f) in fingers.iter().enumerate() {
        let el = format!("finger '{}'", f.name);
        if f.name.is_empty() {
            return Err(ModelError::invalid(
                &src,
                format!("finger #{i}"),
                "empty finger name",
            ));
        }
        if finger_names.insert(f.name.as_str(), i).is_some() {
            return Err(ModelError::invalid(&src, el, "duplicate finger name"));
        }
        let base = link_id(&f.base_link).ok_or_else(|| {
            ModelError::invalid(&src, &el, format!("unknown base link '{}'", f.base_link))
        })?;
        let tip = link_id(&f.tip_link).ok_or_else(|| {
            ModelError::invalid(&src, &el, format!("unknown tip link '{}'", f.tip_link))
        })?;
        // Walk from tip to base.
        let mut chain = Vec::new();
        let mut cur = tip;
        while cur != base {
            let j = out_links[cur.0].parent_joint.ok_or_else(|| {
                ModelError::invalid(
                    &src,
                    &el,
                    format!(
                        "tip link '{}' is not below base link '{}'",
                        f.tip_link, f.base_link
                    ),
                )
            })?;
            if out_joints[j.0].kind.is_movable() {
                chain.push(j);
            }
            cur = out_joints[j.0].parent;
        }
        chain.reverse();
        if let Some(r) = f.pad_radius {
            in_range(&src, &format!("{el} pad radius"), &ranges::RADIUS, r)?;
        }
        let mut landmarks: Vec<Landmark> = Vec::new();
        for (lname, llink, p) in &f.landmarks {
            if landmarks.iter().any(|l| &l.name == lname) {
                return Err(ModelError::invalid(
                    &src,
                    format!("{el} landmark '{lname}'"),
                    "duplicate landmark name in this finger",
                ));
            }
            let l = link_id(llink).ok_or_else(|| {
                ModelError::invalid(
                    &src,
                    format!("{el} landmark '{lname}'"),
                    format!("unknown link '{llink}'"),
                )
            })?;
            coords_in_range(&src, &format!("{el} landmark '{lname}' point"), &p.coords)?;
            landmarks.push(Landmark {
                name: lname.clone(),
                link: l,
                point: *p,
            });
        }
        out_fingers.push(Finger {
            name: f.name.clone(),
            role: f.role,
            base_link: base,
            tip_link: tip,
            joints: chain,
            pad_radius: f.pad_radius,
            landmarks,
        });
    }

    Ok(HandModel {
        name,
        source,
        links: out_links,
        joints: out_joints,
        dofs,
        actuators,
        coupling: Coupling {
            drives: out_drives,
            actuator_count: used.len(),
        },
        fingers: out_fingers,
        warnings,
        stamp: crate::model::ModelStamp::fresh(),
    })
}

fn new_joint_of(joint_order: &[usize], old: usize) -> usize {
    joint_order
        .iter()
        .position(|&o| o == old)
        .expect("every joint is ordered")
}
