//! The two real third-party URDF files load, with the counts their XML states, warnings for their
//! missing meshes, and the expected fingers.

use std::path::PathBuf;

use orchard_model::urdf::load_urdf;
use orchard_model::{FingerRole, Geometry, HandModel, JointKind};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/urdf")
        .join(name)
}

/// Counts taken straight from the XML with roxmltree, independently of the importer.
struct XmlCounts {
    links: usize,
    joints_by_type: std::collections::BTreeMap<String, usize>,
    mimics: usize,
    distinct_meshes: std::collections::BTreeSet<String>,
}

fn xml_counts(path: &PathBuf) -> XmlCounts {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let robot = doc.root_element();
    let mut c = XmlCounts {
        links: 0,
        joints_by_type: Default::default(),
        mimics: 0,
        distinct_meshes: Default::default(),
    };
    for n in robot.children().filter(|n| n.is_element()) {
        match n.tag_name().name() {
            "link" => c.links += 1,
            "joint" => {
                *c.joints_by_type
                    .entry(n.attribute("type").unwrap().to_string())
                    .or_default() += 1;
                if n.children().any(|m| m.tag_name().name() == "mimic") {
                    c.mimics += 1;
                }
            }
            _ => {}
        }
    }
    for m in doc.descendants().filter(|n| n.tag_name().name() == "mesh") {
        c.distinct_meshes
            .insert(m.attribute("filename").unwrap().to_string());
    }
    c
}

fn check_against_xml(model: &HandModel, counts: &XmlCounts) {
    assert_eq!(model.links().len(), counts.links);
    let revolute = model
        .joints()
        .iter()
        .filter(|j| matches!(j.kind, JointKind::Revolute { .. }))
        .count();
    let fixed = model
        .joints()
        .iter()
        .filter(|j| j.kind == JointKind::Fixed)
        .count();
    assert_eq!(
        revolute,
        counts.joints_by_type.get("revolute").copied().unwrap_or(0)
    );
    assert_eq!(
        fixed,
        counts.joints_by_type.get("fixed").copied().unwrap_or(0)
    );
    assert_eq!(model.actuator_count(), model.dof_count() - counts.mimics);
    // Meshes are absent in the test data: exactly one warning per distinct mesh file.
    let mesh_warnings: Vec<_> = model
        .warnings()
        .iter()
        .filter(|w| w.element.ends_with("mesh"))
        .collect();
    assert_eq!(
        mesh_warnings.len(),
        counts.distinct_meshes.len(),
        "{:#?}",
        model.warnings()
    );
    for f in &counts.distinct_meshes {
        let n = mesh_warnings
            .iter()
            .filter(|w| w.message.contains(&format!("'{f}'")))
            .count();
        assert_eq!(n, 1, "warnings naming mesh {f}");
    }
    for l in model.links() {
        for g in &l.collision {
            if let Geometry::Mesh { resolved, .. } = g {
                assert!(
                    !resolved,
                    "link {} mesh resolved although the test data has none",
                    l.name
                );
            }
        }
    }
}

#[test]
fn allegro_loads_with_16_dofs_16_actuators_4_fingers() {
    let path = data("allegro_hand_r.urdf");
    let model = load_urdf(&path).unwrap();
    check_against_xml(&model, &xml_counts(&path));
    assert_eq!(model.dof_count(), 16);
    assert_eq!(model.actuator_count(), 16);
    assert!(model
        .dofs()
        .iter()
        .all(|j| matches!(model.joints()[j.0].kind, JointKind::Revolute { .. })));
    assert_eq!(model.links()[0].name, "base_link");
    // Each actuator is named after its joint and drives it alone, with the effort limit.
    for a in model.actuators() {
        let j = &model.joints()[model.joint_id(&a.name).unwrap().0];
        assert_eq!(a.stall_torque, j.effort_limit);
        assert_eq!(a.limits, j.limits);
    }
    assert_eq!(
        model.coupling().matrix(),
        nalgebra::DMatrix::identity(16, 16)
    );

    assert_eq!(model.fingers().len(), 4);
    for (role, tip, first_joint) in [
        (FingerRole::Index, "if5", "jif1"),
        (FingerRole::Middle, "mf5", "jmf1"),
        (FingerRole::Ring, "pf5", "jpf1"),
        (FingerRole::Thumb, "th5", "jth1"),
    ] {
        let f = model
            .finger(role)
            .unwrap_or_else(|| panic!("no {role:?} finger"));
        assert_eq!(model.links()[f.tip_link.0].name, tip);
        assert_eq!(model.links()[f.base_link.0].name, "base_link");
        assert_eq!(f.joints.len(), 4);
        assert_eq!(model.joints()[f.joints[0].0].name, first_joint);
        let lm: Vec<&str> = f.landmarks.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(lm, ["tip", "mcp", "pip", "dip"]);
    }
    // rpy origins are read: jth1 has rpy = "-0.0872665 0 0", xyz = "-0.0182 0.016958 -0.0723".
    let jth1 = &model.joints()[model.joint_id("jth1").unwrap().0];
    let (axis, angle) = jth1.origin.rotation.axis_angle().unwrap();
    assert!((angle - 0.0872665).abs() < 1e-12);
    assert!((axis.into_inner() - -nalgebra::Vector3::x()).norm() < 1e-12);
    let t = jth1.origin.translation.vector;
    assert!((t - nalgebra::Vector3::new(-0.0182, 0.016958, -0.0723)).norm() < 1e-15);
}

#[test]
fn shadow_loads_with_24_revolute_dofs_and_5_fingers() {
    let path = data("shadowhand.urdf");
    let model = load_urdf(&path).unwrap();
    let counts = xml_counts(&path);
    check_against_xml(&model, &counts);
    assert_eq!(model.dof_count(), 24);
    // The file has no <mimic>: every DOF has its own actuator.
    assert_eq!(counts.mimics, 0);
    assert_eq!(model.actuator_count(), 24);
    assert_eq!(model.links()[0].name, "forearm");

    assert_eq!(model.fingers().len(), 5);
    for (role, tip, n_joints) in [
        (FingerRole::Thumb, "thdistal", 5),
        (FingerRole::Index, "ffdistal", 4),
        (FingerRole::Middle, "mfdistal", 4),
        (FingerRole::Ring, "rfdistal", 4),
        (FingerRole::Little, "lfdistal", 5),
    ] {
        let f = model
            .finger(role)
            .unwrap_or_else(|| panic!("no {role:?} finger"));
        assert_eq!(model.links()[f.tip_link.0].name, tip);
        // The wrist joints are above the palm, so not part of any finger.
        assert_eq!(model.links()[f.base_link.0].name, "palm");
        assert_eq!(f.joints.len(), n_joints, "{role:?}");
    }
    let ff = model.finger(FingerRole::Index).unwrap();
    let mcp = ff.landmarks.iter().find(|l| l.name == "mcp").unwrap();
    assert_eq!(model.links()[mcp.link.0].name, "ffproximal");
}

#[test]
fn allegro_mesh_warning_names_link_and_file() {
    let model = load_urdf(&data("allegro_hand_r.urdf")).unwrap();
    let w = model
        .warnings()
        .iter()
        .find(|w| w.message.contains("40_10_link_f1.stl"))
        .expect("warning for the f1 mesh");
    // Used first by mf1, then by the other three fingers' first links.
    assert_eq!(w.element, "link 'mf1' mesh");
    assert!(
        w.message
            .contains("package://allegro_hand_model/meshes/40_10_link_f1.stl"),
        "{w}"
    );
    assert!(w.message.contains("allegro_hand_model"), "{w}");
}
