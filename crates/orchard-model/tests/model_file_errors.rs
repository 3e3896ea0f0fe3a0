//! Bad model files give a typed error naming the file, the element and the problem (regression
//! tests named after the problem), and the general and modular forms mean what they say.

use nalgebra::{Point3, Vector3};
use orchard_model::*;

const SRC: &str = "hand.toml";

fn parse(text: &str) -> Result<HandModel, ModelError> {
    from_toml_str(text, ModelSource::File(SRC.into()))
}

/// A small general-form hand: palm -> (revolute, xyz/rpy origin) l1 -> (D-H) l2 -> (prismatic) l3.
const SMALL: &str = r#"
format = "orchard-hand-model"
format_version = 1
name = "small"

[motors.m]
gear_ratio = 100.0
stall_torque_nm = 0.1
current_limit_a = 0.5
torque_constant_nm_per_a = 0.2

[[links]]
name = "palm"
mass_g = 100.0
com_mm = [1.0, 2.0, 3.0]
boxes = [{ center_mm = [0, 0, 0], half_extents_mm = [10, 20, 30] }]

[[links]]
name = "l1"
mass_g = 10.0
capsules = [{ a_mm = [0, 0, 0], b_mm = [40, 0, 0], radius_mm = 12.0 }]

[[links]]
name = "l2"

[[links]]
name = "l3"
spheres = [{ center_mm = [0, 0, 0], radius_mm = 5.0 }]

[[joints]]
name = "j1"
type = "revolute"
parent = "palm"
child = "l1"
origin = { xyz_mm = [10.0, 0.0, 0.0], rpy_deg = [0.0, 0.0, 90.0] }
axis = [0, 1, 0]
lower_deg = -10.0
upper_deg = 45.0
effort_limit_nm = 0.1
velocity_limit_deg_per_s = 180.0

[[joints]]
name = "j2"
type = "revolute"
parent = "l1"
child = "l2"
dh = { alpha_deg = 90.0, a_mm = 11.0, d_mm = 4.0 }
lower_deg = 0.0
upper_deg = 90.0

[[joints]]
name = "j3"
type = "prismatic"
parent = "l2"
child = "l3"
axis = [1, 0, 0]
lower_mm = 0.0
upper_mm = 20.0

[[actuators]]
name = "a1"
motor = "m"
drives = [{ joint = "j1", ratio = 1.0 }, { joint = "j2", ratio = 2.0, offset_deg = 10.0 }]

[[actuators]]
name = "a3"
stall_torque_nm = 0.05
drives = [{ joint = "j3" }]

[[fingers]]
name = "f"
role = "index"
base_link = "palm"
tip_link = "l3"
pad_radius_mm = 8.0
landmarks = [{ name = "tip", link = "l3", point_mm = [1.0, 2.0, 3.0] }]
"#;

fn expect_err(text: &str, needles: &[&str]) -> ModelError {
    let e = parse(text).expect_err("the file must be rejected");
    let msg = e.to_string();
    assert!(msg.starts_with(SRC), "message must name the file: {msg}");
    for n in needles {
        assert!(msg.contains(n), "message must contain {n:?}: {msg}");
    }
    e
}

#[test]
fn general_form_converts_units_to_si() {
    let m = parse(SMALL).unwrap();
    assert_eq!(m.dof_count(), 3);
    assert_eq!(m.actuator_count(), 2);
    let palm = &m.links()[0];
    assert_eq!(palm.name, "palm");
    assert!((palm.mass - 0.1).abs() < 1e-15);
    assert!((palm.center_of_mass - Point3::new(0.001, 0.002, 0.003)).norm() < 1e-15);
    let j1 = &m.joints()[m.joint_id("j1").unwrap().0];
    assert!((j1.origin.translation.vector - Vector3::new(0.01, 0.0, 0.0)).norm() < 1e-15);
    // rpy yaw 90 deg: x -> y.
    assert!((j1.origin.rotation * Vector3::x() - Vector3::y()).norm() < 1e-12);
    assert_eq!(j1.kind.axis().unwrap().into_inner(), Vector3::y());
    assert!((j1.limits.lower - (-10f64).to_radians()).abs() < 1e-15);
    assert!((j1.limits.upper - 45f64.to_radians()).abs() < 1e-15);
    assert_eq!(j1.effort_limit, Some(0.1));
    assert!((j1.velocity_limit.unwrap() - std::f64::consts::PI).abs() < 1e-12);
    // D-H origin: Rx(90) Dx(11 mm) Dz(4 mm): translation (0.011, -0.004, 0).
    let j2 = &m.joints()[m.joint_id("j2").unwrap().0];
    assert!((j2.origin.translation.vector - Vector3::new(0.011, -0.004, 0.0)).norm() < 1e-15);
    assert_eq!(j2.kind.axis().unwrap().into_inner(), Vector3::z());
    let j3 = &m.joints()[m.joint_id("j3").unwrap().0];
    assert!(matches!(j3.kind, JointKind::Prismatic { .. }));
    assert!((j3.limits.upper - 0.02).abs() < 1e-15);
    // Coupling: q2 = 2 u1 + 10 deg.
    let a1 = m.actuator_id("a1").unwrap();
    let mut u = m.zero_actuators();
    u[a1.0] = 0.1;
    let q = m.joints_from_actuators(&u);
    assert!((q[m.dof_id("j2").unwrap().0] - (0.2 + 10f64.to_radians())).abs() < 1e-15);
    // Actuator a1 inherits the motor type; its implied limits intersect j1 and j2 mapped back.
    let a = &m.actuators()[a1.0];
    assert_eq!(a.gear_ratio, Some(100.0));
    assert_eq!(a.torque_constant, Some(0.2));
    assert!((a.limits.lower - (-5f64).to_radians()).abs() < 1e-12); // j2: (0 - 10)/2 deg
    assert!((a.limits.upper - 40f64.to_radians()).abs() < 1e-12); // j2: (90 - 10)/2 deg
    let f = m.finger_by_name("f").unwrap();
    assert_eq!(f.pad_radius, Some(0.008));
    assert!((f.landmarks[0].point - Point3::new(0.001, 0.002, 0.003)).norm() < 1e-15);
}

#[test]
fn malformed_toml_names_the_line() {
    let text = SMALL.replace("mass_g = 10.0", "mass_g = = 10.0");
    let e = expect_err(&text, &["line 20"]);
    assert!(matches!(e, ModelError::Syntax { .. }));
}

#[test]
fn missing_field_is_named() {
    let text = SMALL.replace("child = \"l2\"\n", "");
    expect_err(&text, &["child", "joint 'j2'", "line"]);
}

#[test]
fn unknown_field_is_rejected() {
    let text = SMALL.replace("upper_deg = 45.0", "upper_deg = 45.0\nstiffness = 3.0");
    expect_err(&text, &["unknown field `stiffness`", "joint 'j1'"]);
}

#[test]
fn unknown_unit_a_in_is_reported_as_a_unit_error() {
    let text = SMALL.replace("a_mm = 11.0", "a_in = 0.43");
    expect_err(&text, &["unknown unit 'in'", "a_in", "a_mm", "joint"]);
    let text = SMALL.replace("lower_deg = -10.0", "lower_rad = -0.17");
    expect_err(&text, &["unknown unit 'rad'", "lower_deg", "joint 'j1'"]);
}

#[test]
fn nan_limit_is_rejected_with_element_and_field() {
    let text = SMALL.replace("lower_deg = -10.0", "lower_deg = nan");
    let e = expect_err(&text, &["joint 'j1' lower_deg", "finite"]);
    assert!(matches!(e, ModelError::Invalid { .. }));
    let text = SMALL.replace("mass_g = 10.0", "mass_g = inf");
    expect_err(&text, &["link 'l1' mass_g", "finite"]);
    let text = SMALL.replace("a_mm = 11.0", "a_mm = nan");
    expect_err(&text, &["a_mm", "finite"]);
}

#[test]
fn lower_greater_than_upper_is_rejected() {
    let text = SMALL.replace("lower_deg = -10.0", "lower_deg = 50.0");
    expect_err(
        &text,
        &["joint 'j1' lower_deg", "greater than the upper limit"],
    );
}

#[test]
fn unknown_parent_is_rejected() {
    let text = SMALL.replace("parent = \"l1\"", "parent = \"nowhere\"");
    expect_err(&text, &["joint 'j2'", "unknown parent link 'nowhere'"]);
}

#[test]
fn joint_cycle_is_rejected() {
    // l1 -> l2 -> l3 -> l1 and palm is left alone: a second root and a cycle.
    let text = SMALL.replace(
        "parent = \"palm\"\nchild = \"l1\"",
        "parent = \"l3\"\nchild = \"l1\"",
    );
    let e = expect_err(&text, &["cycle"]);
    assert!(matches!(e, ModelError::Invalid { .. }));
}

#[test]
fn angle_limit_on_prismatic_joint_is_rejected() {
    let text = SMALL.replace("lower_mm = 0.0", "lower_deg = 0.0");
    expect_err(&text, &["joint 'j3' lower_deg", "does not rotate"]);
}

#[test]
fn origin_and_dh_together_are_rejected() {
    let text = SMALL.replace(
        "dh = { alpha_deg = 90.0, a_mm = 11.0, d_mm = 4.0 }",
        "dh = { alpha_deg = 90.0, a_mm = 11.0, d_mm = 4.0 }\norigin = { xyz_mm = [0, 0, 0] }",
    );
    expect_err(&text, &["joint 'j2' origin", "not both"]);
}

#[test]
fn unknown_motor_type_is_rejected() {
    let text = SMALL.replace("motor = \"m\"", "motor = \"n30\"");
    expect_err(&text, &["actuator 'a1' motor", "unknown motor type 'n30'"]);
}

#[test]
fn wrong_format_name_is_rejected() {
    let text = SMALL.replace("format = \"orchard-hand-model\"", "format = \"urdf\"");
    expect_err(&text, &["format", "orchard-hand-model"]);
}

#[test]
fn undriven_joint_is_rejected() {
    let text = SMALL.replace("drives = [{ joint = \"j3\" }]", "drives = []");
    expect_err(&text, &["joint 'j3'", "driven by no actuator"]);
}

/// The modular form expands exactly into the general form: the same two-row finger written both
/// ways gives the same model.
#[test]
fn modular_finger_expands_into_the_general_form() {
    let modular = r#"
format = "orchard-hand-model"
format_version = 1
name = "h"
[motors.m]
stall_torque_nm = 0.1
[[links]]
name = "palm"
[[actuators]]
name = "shared"
[[finger_modules]]
name = "mod"
tip_link = "tip"
pad_radius_mm = 10.0
landmarks = [{ name = "mcp", link = "prox", point_mm = [0, 0, 0] }, { name = "palm", link = "palm", point_mm = [1, 2, 3] }]
[[finger_modules.rows]]
joint = "swing"
link = "knuckle"
alpha_deg = 0.0
a_mm = 0.0
d_mm = 0.0
lower_deg = -20.0
upper_deg = 20.0
motor = "m"
mass_g = 4.0
[[finger_modules.rows]]
joint = "mcp"
link = "prox"
alpha_deg = 90.0
a_mm = 11.0
d_mm = 4.0
lower_deg = 0.0
upper_deg = 90.0
motor = "m"
capsules = [{ a_mm = [0, 0, 0], b_mm = [42, 0, 5.5], radius_mm = 12.0 }]
[[finger_modules.rows]]
joint = "tipj"
link = "tip"
type = "fixed"
alpha_deg = 0.0
a_mm = 30.0
d_mm = 5.5
[[modular_fingers]]
name = "f"
role = "index"
module = "mod"
parent = "palm"
base = { xyz_mm = [-5.0, 0.0, -25.0], rpy_deg = [90.0, 0.0, 0.0] }
limits = { mcp = { upper_deg = 80.0 } }
drives = { swing = { actuator = "shared", ratio = -1.0 } }
"#;
    let general = r#"
format = "orchard-hand-model"
format_version = 1
name = "h"
[[links]]
name = "palm"
[[links]]
name = "f_knuckle"
mass_g = 4.0
[[links]]
name = "f_prox"
capsules = [{ a_mm = [0, 0, 0], b_mm = [42, 0, 5.5], radius_mm = 12.0 }]
[[links]]
name = "f_tip"
[[joints]]
name = "f_swing"
type = "revolute"
parent = "palm"
child = "f_knuckle"
origin = { xyz_mm = [-5.0, 0.0, -25.0], rpy_deg = [90.0, 0.0, 0.0] }
lower_deg = -20.0
upper_deg = 20.0
[[joints]]
name = "f_mcp"
type = "revolute"
parent = "f_knuckle"
child = "f_prox"
dh = { alpha_deg = 90.0, a_mm = 11.0, d_mm = 4.0 }
lower_deg = 0.0
upper_deg = 80.0
[[joints]]
name = "f_tipj"
type = "fixed"
parent = "f_prox"
child = "f_tip"
dh = { alpha_deg = 0.0, a_mm = 30.0, d_mm = 5.5 }
[[actuators]]
name = "shared"
drives = [{ joint = "f_swing", ratio = -1.0 }]
[[actuators]]
name = "f_mcp"
stall_torque_nm = 0.1
drives = [{ joint = "f_mcp" }]
[[fingers]]
name = "f"
role = "index"
base_link = "palm"
tip_link = "f_tip"
pad_radius_mm = 10.0
landmarks = [{ name = "mcp", link = "f_prox", point_mm = [0, 0, 0] }, { name = "palm", link = "palm", point_mm = [1, 2, 3] }]
"#;
    let a = from_toml_str(modular, ModelSource::Memory).unwrap();
    let b = from_toml_str(general, ModelSource::Memory).unwrap();
    assert_eq!(a.links(), b.links());
    assert_eq!(a.joints().len(), b.joints().len());
    for (ja, jb) in a.joints().iter().zip(b.joints()) {
        assert_eq!(ja.name, jb.name);
        assert_eq!(ja.kind, jb.kind);
        assert_eq!((ja.parent, ja.child, ja.dof), (jb.parent, jb.child, jb.dof));
        assert_eq!(ja.limits, jb.limits);
        assert!((ja.origin.translation.vector - jb.origin.translation.vector).norm() < 1e-15);
        assert!(ja.origin.rotation.angle_to(&jb.origin.rotation) < 1e-12);
    }
    assert_eq!(a.actuators(), b.actuators());
    assert_eq!(a.coupling(), b.coupling());
    assert_eq!(a.fingers(), b.fingers());
}

#[test]
fn modular_finger_with_unknown_row_name_is_rejected() {
    let text =
        orchard_model::ORCHARD_HAND_TOML.replace("fixed = [\"swing\"]", "fixed = [\"sway\"]");
    let e = from_toml_str(&text, ModelSource::File(SRC.into()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("modular finger 'middle'") && e.contains("no joint row 'sway'"),
        "{e}"
    );
}

#[test]
fn load_model_dispatches_on_extension() {
    let dir = std::env::temp_dir().join(format!("orchard_model_file_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml_path = dir.join("small.toml");
    std::fs::write(&toml_path, SMALL).unwrap();
    let m = load_model(&toml_path).unwrap();
    assert_eq!(m.name(), "small");
    assert_eq!(m.source(), &ModelSource::File(toml_path.clone()));
    // A broken file names its path.
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "format = ").unwrap();
    let e = load_model(&bad).unwrap_err().to_string();
    assert!(e.starts_with(&bad.display().to_string()), "{e}");
    // Unknown extension.
    let e = load_model(&dir.join("hand.sdf")).unwrap_err();
    assert!(matches!(e, ModelError::UnknownFormat { .. }));
    // Missing file: an Io error, not a panic.
    let e = load_model(&dir.join("missing.toml")).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
    // .urdf goes to the URDF loader (the Allegro test file parses to a model with joints).
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/urdf");
    if let Some(p) = std::fs::read_dir(&urdf).ok().and_then(|mut d| {
        d.find_map(|e| {
            e.ok()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        })
    }) {
        let r = load_model(&p);
        assert!(
            !matches!(r, Err(ModelError::UnknownFormat { .. })),
            "{p:?}: {r:?}"
        );
    }
}
