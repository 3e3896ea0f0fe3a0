//! The MJCF importer (orchard_model::mjcf) on files of the Menagerie's style and on the MJCF that
//! MuJoCo itself writes from the Allegro and Shadow URDFs (`python/tools/make_mjcf_fixtures.py`),
//! checked against MuJoCo's own body positions and against the URDF importer.

use std::path::PathBuf;

use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::mjcf::{from_mjcf_str, load_mjcf};
use orchard_model::{HandModel, JointKind, JointVector, ModelError, ModelSource};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn menagerie() -> HandModel {
    load_mjcf(&data(
        "crates/orchard-model/tests/data/mjcf/menagerie_style.xml",
    ))
    .unwrap()
}

fn config(model: &HandModel, values: &[(&str, f64)]) -> JointVector {
    let mut q = model.zero_joints();
    for (n, v) in values {
        q[model.dof_id(n).unwrap_or_else(|| panic!("joint {n}")).0] = *v;
    }
    q
}

#[test]
fn menagerie_style_classes_childclass_and_joint_anchors_give_mujocos_body_positions() {
    let m = menagerie();
    let q = config(
        &m,
        &[
            ("finger_swing", 0.2),
            ("finger_flex", 0.7),
            ("finger_dip", 0.35),
            ("thumb_slide", 0.004),
        ],
    );
    let mut d = KinematicsData::new(&m);
    forward_kinematics(&m, &mut d, &q);
    // MuJoCo 3.3.7's xpos for the same file (mesh geom removed) and the same qpos.
    let mujoco = [
        ("finger_base", [0.0, 0.0, 0.05]),
        (
            "finger_distal",
            [
                0.017639023488070785,
                0.015583287289386129,
                0.08326639888530715,
            ],
        ),
        (
            "finger_tip",
            [
                0.03714115817759196,
                0.03281254988596032,
                0.09819353032205895,
            ],
        ),
        ("thumb_base", [0.03, 0.0, -0.004000000000000001]),
    ];
    for (name, p) in mujoco {
        let t = d.hand_from(m.link_id(name).unwrap()).translation.vector;
        let gap = (t - nalgebra::Vector3::from(p)).amax();
        assert!(gap < 1e-12, "{name}: off by {gap:e}");
    }
}

#[test]
fn menagerie_style_defaults_reach_joints_geoms_and_actuators() {
    let m = menagerie();
    // Degrees converted; the swing class overrides the hand class's axis and range.
    let swing = m.joint(m.joint_id("finger_swing").unwrap());
    assert_eq!(
        swing.kind.axis().unwrap().into_inner(),
        nalgebra::Vector3::z()
    );
    assert!((swing.limits.upper - 20f64.to_radians()).abs() < 1e-15);
    let flex = m.joint(m.joint_id("finger_flex").unwrap());
    assert!((flex.limits.upper - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!(matches!(
        m.joint(m.joint_id("thumb_slide").unwrap()).kind,
        JointKind::Prismatic { .. }
    ));
    // The visual-class mesh is not collision geometry; the box is.
    assert_eq!(m.link(m.link_id("palm").unwrap()).collision.len(), 1);
    assert_eq!(
        m.link(m.link_id("finger_distal").unwrap()).collision.len(),
        2
    );
    // Actuators: named, in file order; the class's ctrlrange and forcerange; gear 2 halves the
    // ratio; the equality drives finger_dip from the flex actuator at half its ratio.
    let names: Vec<_> = m.actuators().iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["flex", "swing", "thumb_slide"]);
    let flex_act = &m.actuators()[0];
    assert_eq!((flex_act.limits.lower, flex_act.limits.upper), (0.0, 1.5));
    assert_eq!(flex_act.stall_torque, Some(0.5));
    assert_eq!(
        (m.actuators()[1].limits.lower, m.actuators()[1].limits.upper),
        (-0.6, 0.6)
    );
    let a = m.coupling().matrix();
    let dof = |n: &str| m.dof_id(n).unwrap().0;
    assert_eq!(a[(dof("finger_flex"), 0)], 1.0);
    assert_eq!(a[(dof("finger_dip"), 0)], 0.5);
    assert_eq!(a[(dof("finger_swing"), 1)], 0.5);
    // The root body's name; visual geoms and the world's floor are not collision geometry of
    // the hand, so they are left out without warnings.
    assert_eq!(m.link(m.root()).name, "palm");
    assert!(m.warnings().is_empty(), "{:?}", m.warnings());
}

fn error_of(xml: &str) -> String {
    match from_mjcf_str(xml, ModelSource::Memory) {
        Err(e @ (ModelError::Syntax { .. } | ModelError::Invalid { .. })) => e.to_string(),
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn mjcf_errors_name_the_element_and_the_line() {
    let ball = "<mujoco>\n<worldbody>\n<body name=\"palm\">\n<body name=\"f\">\n<joint name=\"j\" type=\"ball\"/>\n</body></body></worldbody></mujoco>";
    let e = error_of(ball);
    assert!(
        e.contains("body 'f' joint 'j'") && e.contains("line 5") && e.contains("ball"),
        "{e}"
    );
    let eq = "<mujoco><worldbody><body name=\"palm\"><body name=\"f\"><joint name=\"j\" range=\"0 1\"/></body></body></worldbody>\n<equality>\n<joint joint1=\"k\" joint2=\"j\"/></equality></mujoco>";
    let e = error_of(eq);
    assert!(
        e.contains("equality joint #0") && e.contains("line 3") && e.contains("unknown joint1 'k'"),
        "{e}"
    );
    let poly = "<mujoco><worldbody><body name=\"palm\"><body name=\"f\"><joint name=\"j\"/></body><body name=\"g\"><joint name=\"k\"/></body></body></worldbody><equality><joint joint1=\"k\" joint2=\"j\" polycoef=\"0 1 0.5 0 0\"/></equality></mujoco>";
    assert!(error_of(poly).contains("only linear couplings"));
    let nan = "<mujoco><worldbody><body name=\"palm\"><body name=\"f\" pos=\"0 nan 0\"/></body></worldbody></mujoco>";
    assert!(error_of(nan).contains("body 'f'"), "{}", error_of(nan));
    let range = "<mujoco><worldbody><body name=\"palm\"><body name=\"f\"><joint name=\"j\" range=\"2 1\"/></body></body></worldbody></mujoco>";
    assert!(error_of(range).contains("greater than upper"));
}

/// MuJoCo's own MJCF of a URDF (fixed links kept as bodies) is the same hand as our URDF import:
/// joint names and ranges, and FK of every link at random configurations, to the 6 significant
/// digits MuJoCo writes.
fn mujoco_written_matches_urdf(urdf: &str, mjcf: &str) {
    let a = orchard_model::urdf::load_urdf(&data(&format!("tests/data/urdf/{urdf}"))).unwrap();
    let b = load_mjcf(&data(&format!(
        "crates/orchard-model/tests/data/mjcf/{mjcf}"
    )))
    .unwrap();
    assert_eq!(a.dof_names(), b.dof_names());
    for (la, lb) in a.joint_limits().iter().zip(b.joint_limits()) {
        assert!((la.lower - lb.lower).abs() < 1e-5 && (la.upper - lb.upper).abs() < 1e-5);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut da, mut db) = (KinematicsData::new(&a), KinematicsData::new(&b));
    for _ in 0..20 {
        let q = JointVector::from_vec(
            a.joint_limits()
                .iter()
                .map(|l| rng.random_range(l.lower..=l.upper))
                .collect(),
        );
        forward_kinematics(&a, &mut da, &q);
        forward_kinematics(&b, &mut db, &q);
        for (i, link) in a.links().iter().enumerate() {
            let j = b
                .link_id(&link.name)
                .unwrap_or_else(|| panic!("link {} missing", link.name));
            let gap = (da.hand_from_link[i].translation.vector
                - db.hand_from_link[j.0].translation.vector)
                .amax();
            assert!(gap < 2e-5, "{urdf}: link {} off by {gap:e}", link.name);
        }
    }
}

#[test]
fn mujocos_mjcf_of_the_allegro_urdf_is_the_same_hand() {
    mujoco_written_matches_urdf("allegro_hand_r.urdf", "allegro_hand_r_mujoco.xml");
}

#[test]
fn mujocos_mjcf_of_the_shadow_urdf_is_the_same_hand() {
    mujoco_written_matches_urdf("shadowhand.urdf", "shadowhand_mujoco.xml");
}
