//! The shipped orchard hand model (`models/orchard_hand.toml`) against independent truths:
//! the hand-computed zero-angle fingertip (docs/paper-notes.md erratum 1), Table 1 D-H products, counts,
//! flexion sense, and the index/ring swing coupling symmetry.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orchard_model::dh::DhRow;
use orchard_model::*;
use proptest::prelude::*;

/// Plain forward kinematics (parent * origin * motion), written here so that the test does not
/// depend on the kinematics crate.
fn hand_from_links(m: &HandModel, q: &JointVector) -> Vec<Isometry3<f64>> {
    let mut out = vec![Isometry3::identity(); m.links().len()];
    for j in m.joints() {
        let qj = j.dof.map_or(0.0, |d| q[d.0]);
        let motion = match j.kind {
            JointKind::Revolute { axis } | JointKind::Continuous { axis } => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&axis, qj),
            ),
            JointKind::Prismatic { axis } => {
                Isometry3::translation(axis.x * qj, axis.y * qj, axis.z * qj)
            }
            JointKind::Fixed => Isometry3::identity(),
        };
        out[j.child.0] = out[j.parent.0] * j.origin * motion;
    }
    out
}

fn point_h(m: &HandModel, q: &JointVector, link: &str, p: Point3<f64>) -> Point3<f64> {
    hand_from_links(m, q)[m.link_id(link).unwrap().0] * p
}

fn tip_h(m: &HandModel, q: &JointVector, finger: &str) -> Point3<f64> {
    point_h(m, q, &format!("{finger}_tip"), Point3::origin())
}

fn assert_close(a: &Point3<f64>, b: &Point3<f64>, tol: f64, what: &str) {
    assert!((a - b).norm() < tol, "{what}: {a:?} vs {b:?}");
}

#[test]
fn builtin_model_parses_and_has_15_joints_14_actuators() {
    let m = orchard_hand();
    assert_eq!(m.name(), "orchard_hand");
    assert_eq!(m.dof_count(), 15);
    assert_eq!(m.actuator_count(), 14);
    assert_eq!(m.fingers().len(), 4);
    for (name, role) in [
        ("thumb", FingerRole::Thumb),
        ("index", FingerRole::Index),
        ("middle", FingerRole::Middle),
        ("ring", FingerRole::Ring),
    ] {
        let f = m.finger_by_name(name).unwrap();
        assert_eq!(f.role, role);
        assert_eq!(f.base_link, m.root());
        assert_eq!(m.links()[f.tip_link.0].name, format!("{name}_tip"));
        let expected_joints = if name == "middle" { 3 } else { 4 };
        assert_eq!(f.joints.len(), expected_joints, "{name} movable joints");
        assert_eq!(f.pad_radius, Some(0.010));
        for lm in ["mcp", "pip", "dip", "tip"] {
            assert!(
                f.landmarks.iter().any(|l| l.name == lm),
                "{name} landmark {lm}"
            );
        }
    }
    // The middle finger's row 1 is fixed: no swing DOF.
    assert!(m.dof_id("middle_swing").is_none());
    assert!(matches!(
        m.joints()[m.joint_id("middle_swing").unwrap().0].kind,
        JointKind::Fixed
    ));
    // Palm landmark on the root, on the palm box's palm-side face.
    let palm = m
        .fingers()
        .iter()
        .flat_map(|f| &f.landmarks)
        .find(|l| l.name == "palm")
        .unwrap();
    assert_eq!(palm.link, m.root());
    let Some(Geometry::Box { pose, half_extents }) = m.links()[0].collision.first() else {
        panic!("palm box missing");
    };
    let local = pose.inverse() * palm.point;
    assert!(
        (local.y + half_extents.y).abs() < 1e-12,
        "palm landmark on the -y face"
    );
    assert!(local.x.abs() < half_extents.x && local.z.abs() < half_extents.z);
}

#[test]
fn builtin_joint_limits_follow_notes() {
    let m = orchard_hand();
    let lim = |j: &str| {
        let l = m.joints()[m.joint_id(j).unwrap().0].limits;
        (l.lower.to_degrees(), l.upper.to_degrees())
    };
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
    for f in ["index", "middle", "ring"] {
        assert!(close(lim(&format!("{f}_mcp")), (0.0, 90.0)));
        assert!(close(lim(&format!("{f}_pip")), (0.0, 100.0)));
        assert!(close(lim(&format!("{f}_dip")), (0.0, 80.0)));
    }
    assert!(close(lim("index_swing"), (-20.0, 20.0)));
    assert!(close(lim("ring_swing"), (-20.0, 20.0)));
    // Thumb: 60 deg CMC abduction span, MCP 0-50, IP -15-80 (docs/paper-notes.md).
    let s = lim("thumb_swing");
    assert!((s.1 - s.0 - 60.0).abs() < 1e-9);
    assert!(close(lim("thumb_pip"), (0.0, 50.0)));
    assert!(close(lim("thumb_dip"), (-15.0, 80.0)));
}

#[test]
fn builtin_actuators_are_n20_with_data_sheet_values() {
    let m = orchard_hand();
    for a in m.actuators() {
        let stall = a.stall_torque.unwrap();
        let current = a.current_limit.unwrap();
        assert!(
            (0.07..=0.2).contains(&stall),
            "{}: stall torque {stall}",
            a.name
        );
        assert!(
            (0.36..=0.75).contains(&current),
            "{}: current {current}",
            a.name
        );
        assert!(a.gear_ratio.unwrap() > 1.0);
        // Torque constant consistent with stall torque / stall current.
        assert!((a.torque_constant.unwrap() * current - stall).abs() < 1e-12);
    }
    let u = m.actuator_id("index_ring_swing").unwrap();
    let dofs: Vec<_> = m.coupling().dofs_of(u).collect();
    assert_eq!(dofs.len(), 2);
}

#[test]
fn builtin_links_have_mass_and_capsules() {
    let m = orchard_hand();
    let total: f64 = m.links().iter().map(|l| l.mass).sum();
    // Four fingers of ~60 g plus a ~110 g palm: a few hundred grams.
    assert!((0.2..0.6).contains(&total), "total mass {total} kg");
    for f in ["thumb", "index", "middle", "ring"] {
        for (link, r) in [("proximal", 0.012), ("middle", 0.012), ("distal", 0.010)] {
            let l = &m.links()[m.link_id(&format!("{f}_{link}")).unwrap().0];
            assert!(l.mass > 0.0);
            let Some(Geometry::Capsule(c)) = l.collision.first() else {
                panic!("{f}_{link}: no capsule");
            };
            assert_eq!(c.radius, r);
        }
    }
}

/// docs/paper-notes.md erratum 1: at zero angles the tip is at (125, -16, 0) mm in the finger's base frame.
/// For the index finger, the base pose in the file is (-5, 0, -25) mm with rpy (90, 0, 0), i.e.
/// base x -> H x, base y -> H z, base z -> H -y; so the tip is at
/// (-5 + 125, 0, -25 - 16) = (120, 0, -41) mm in H.
#[test]
fn index_tip_at_zero_angles_matches_erratum_1() {
    let m = orchard_hand();
    let tip = tip_h(&m, &m.zero_joints(), "index");
    assert_close(&tip, &Point3::new(0.120, 0.0, -0.041), 1e-12, "index tip");
    // Middle finger at H's origin: (125, 0, -16) mm.
    let tip = tip_h(&m, &m.zero_joints(), "middle");
    assert_close(&tip, &Point3::new(0.125, 0.0, -0.016), 1e-12, "middle tip");
}

/// The model's chain equals the product of the Table 1 rows (physical reading) through eq. (1),
/// for random joint angles.
#[test]
fn index_chain_equals_table1_dh_product() {
    let m = orchard_hand();
    let rows = [
        (0.0, 0.0, 0.0),
        (90.0, 11.0, 4.0),
        (0.0, 42.0, 5.5),
        (0.0, 42.0, 1.0),
        (0.0, 30.0, 5.5),
    ]
    .map(|(alpha, a, d): (f64, f64, f64)| DhRow {
        alpha: alpha.to_radians(),
        a: a * 1e-3,
        d: d * 1e-3,
        theta_offset: 0.0,
    });
    let base = Isometry3::from_parts(
        Translation3::new(-0.005, 0.0, -0.025),
        UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    );
    let names = ["index_swing", "index_mcp", "index_pip", "index_dip"];
    for k in 0..5 {
        let mut q = m.zero_joints();
        let mut theta = [0.0; 5];
        for (i, n) in names.iter().enumerate() {
            theta[i] = 0.3 * (k as f64 + 1.0) * (i as f64 * 0.7 + 0.2).sin();
            q[m.dof_id(n).unwrap().0] = theta[i];
        }
        let mut t = base;
        for (row, th) in rows.iter().zip(theta) {
            t *= row.transform(th);
        }
        let tip = tip_h(&m, &q, "index");
        assert_close(
            &tip,
            &Point3::from(t.translation.vector),
            1e-12,
            "DH product",
        );
    }
}

/// Positive flexion curls index, middle and ring toward the palm side, -y_H.
#[test]
fn flexion_curls_toward_palm_side() {
    let m = orchard_hand();
    for f in ["index", "middle", "ring"] {
        for j in ["mcp", "pip", "dip"] {
            let mut q = m.zero_joints();
            let y0 = tip_h(&m, &q, f).y;
            q[m.dof_id(&format!("{f}_{j}")).unwrap().0] = 0.5;
            let y1 = tip_h(&m, &q, f).y;
            assert!(y1 < y0 - 1e-3, "{f}_{j}: tip y {y0} -> {y1}");
        }
    }
    // Index MCP at 90 deg, the rest straight: the finger points along the base z axis (-y_H), so
    // the tip is at (11, -16, 114) mm in the base frame, i.e. (-5 + 11, -114, -25 - 16) mm in H.
    let mut q = m.zero_joints();
    q[m.dof_id("index_mcp").unwrap().0] = std::f64::consts::FRAC_PI_2;
    assert_close(
        &tip_h(&m, &q, "index"),
        &Point3::new(0.006, -0.114, -0.041),
        1e-12,
        "index mcp 90",
    );
    // The thumb's flexion brings its tip toward the ring finger's side of the palm (+z_H).
    let mut q = m.zero_joints();
    let z0 = tip_h(&m, &q, "thumb").z;
    q[m.dof_id("thumb_mcp").unwrap().0] = 0.5;
    assert!(tip_h(&m, &q, "thumb").z > z0 + 1e-2);
}

fn mirror(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, v.y, -v.z)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// One actuator drives both swings: for any actuator position and equal flexion angles, every
    /// index phalanx direction is the mirror image of the ring's about the middle finger's plane
    /// (z_H = 0), and u > 0 opens both fingers away from the middle finger by the same angle.
    #[test]
    fn index_ring_swing_coupling_is_symmetric(
        u in -0.349f64..0.349,
        flex in proptest::array::uniform3(0.0f64..1.5),
    ) {
        let m = orchard_hand();
        let mut act = m.zero_actuators();
        act[m.actuator_id("index_ring_swing").unwrap().0] = u;
        for f in ["index", "ring"] {
            for (j, a) in ["mcp", "pip", "dip"].iter().zip(flex) {
                act[m.actuator_id(&format!("{f}_{j}")).unwrap().0] = a;
            }
        }
        let q = m.joints_from_actuators(&act);
        prop_assert!((q[m.dof_id("index_swing").unwrap().0] + q[m.dof_id("ring_swing").unwrap().0]).abs() < 1e-15);
        let poses = hand_from_links(&m, &q);
        for link in ["knuckle", "proximal", "middle", "distal"] {
            let ri = poses[m.link_id(&format!("index_{link}")).unwrap().0].rotation;
            let rr = poses[m.link_id(&format!("ring_{link}")).unwrap().0].rotation;
            let xi = ri * Vector3::x();
            let xr = rr * Vector3::x();
            prop_assert!((mirror(xi) - xr).norm() < 1e-12, "{link}: {xi:?} vs {xr:?}");
        }
        // Swing angle in the palm plane, measured from +x_H toward the finger's own outside.
        let kn = |f: &str| poses[m.link_id(&format!("{f}_knuckle")).unwrap().0].rotation * Vector3::x();
        let (ki, kr) = (kn("index"), kn("ring"));
        let open_index = (-ki.z).atan2(ki.x);
        let open_ring = kr.z.atan2(kr.x);
        prop_assert!((open_index - u).abs() < 1e-12 && (open_ring - u).abs() < 1e-12);
    }
}

/// Every numeric value in the shipped file carries a provenance comment on its line.
#[test]
fn shipped_file_every_value_has_a_provenance_comment() {
    for (i, line) in ORCHARD_HAND_TOML.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let code = t.split('#').next().unwrap();
        let has_number = code
            .split_once('=')
            .is_some_and(|(_, v)| v.chars().any(|c| c.is_ascii_digit()));
        if has_number {
            assert!(
                t.contains('#'),
                "line {}: value without a provenance comment: {line}",
                i + 1
            );
        }
    }
}

#[test]
fn builtin_is_parsed_once_and_equal_to_a_fresh_parse() {
    let fresh = from_toml_str(
        ORCHARD_HAND_TOML,
        ModelSource::Builtin("orchard_hand".into()),
    )
    .unwrap();
    assert_eq!(orchard_hand(), fresh);
}
