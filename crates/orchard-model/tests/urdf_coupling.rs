//! `<mimic>` joints become couplings: the mimic relation `q_k = multiplier * q_j + offset` must
//! hold for every actuator position, through chains of mimics; bad mimics are errors.

use orchard_model::urdf::from_urdf_str;
use orchard_model::{ActuatorVector, ModelError, ModelSource};
use proptest::prelude::*;

/// Joints a (independent), b mimics a, c mimics b, d independent, e mimics a with defaults.
const CHAIN: &str = r#"<robot name="gripper">
  <link name="palm"/><link name="la"/><link name="lb"/><link name="lc"/><link name="ld"/><link name="le"/>
  <joint name="c" type="revolute"><parent link="lb"/><child link="lc"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="b" multiplier="-0.5" offset="0.2"/></joint>
  <joint name="a" type="revolute"><parent link="palm"/><child link="la"/>
    <limit lower="-1" upper="1" effort="0.7" velocity="1"/></joint>
  <joint name="b" type="prismatic"><parent link="la"/><child link="lb"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
    <mimic joint="a" multiplier="2" offset="0.1"/></joint>
  <joint name="d" type="continuous"><parent link="palm"/><child link="ld"/></joint>
  <joint name="e" type="revolute"><parent link="ld"/><child link="le"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="a"/></joint>
</robot>"#;

#[test]
fn independent_joints_get_one_actuator_each_named_after_them() {
    let m = from_urdf_str(CHAIN, ModelSource::Memory, None).unwrap();
    assert_eq!(m.dof_count(), 5);
    assert_eq!(m.actuator_count(), 2);
    let a = &m.actuators()[m.actuator_id("a").unwrap().0];
    assert_eq!(a.stall_torque, Some(0.7));
    assert_eq!((a.limits.lower, a.limits.upper), (-1.0, 1.0));
    let d = &m.actuators()[m.actuator_id("d").unwrap().0];
    assert_eq!(
        d.stall_torque, None,
        "continuous joint without <limit> has no effort limit"
    );
    assert!(m.actuator_id("b").is_none() && m.actuator_id("c").is_none());
    let drives_of_a: Vec<&str> = m
        .coupling()
        .dofs_of(m.actuator_id("a").unwrap())
        .map(|dof| m.dof_joint(dof).name.as_str())
        .collect();
    let mut sorted = drives_of_a.clone();
    sorted.sort();
    assert_eq!(sorted, ["a", "b", "c", "e"]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn mimic_relations_hold_through_the_chain(ua in -1.0f64..1.0, ud in -10.0f64..10.0) {
        let m = from_urdf_str(CHAIN, ModelSource::Memory, None).unwrap();
        let mut u = ActuatorVector::zeros(m.actuator_count());
        u[m.actuator_id("a").unwrap().0] = ua;
        u[m.actuator_id("d").unwrap().0] = ud;
        let q = m.joints_from_actuators(&u);
        let at = |name: &str| q[m.dof_id(name).unwrap().0];
        // The relations exactly as the XML states them.
        prop_assert!((at("a") - ua).abs() < 1e-12);
        prop_assert!((at("d") - ud).abs() < 1e-12);
        prop_assert!((at("b") - (2.0 * at("a") + 0.1)).abs() < 1e-12);
        prop_assert!((at("c") - (-0.5 * at("b") + 0.2)).abs() < 1e-12);
        prop_assert!((at("e") - at("a")).abs() < 1e-12);
    }
}

fn mimic_error(xml: &str) -> (String, String) {
    match from_urdf_str(xml, ModelSource::Memory, None).unwrap_err() {
        ModelError::Invalid {
            element, message, ..
        } => (element, message),
        other => panic!("expected Invalid, got {other:?}"),
    }
}

fn two_joints(mimic_a: &str, mimic_b: &str, b_type: &str) -> String {
    let limit = if b_type == "fixed" {
        ""
    } else {
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#
    };
    format!(
        r#"<robot name="t">
  <link name="p"/><link name="x"/><link name="y"/>
  <joint name="ja" type="revolute"><parent link="p"/><child link="x"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>{mimic_a}</joint>
  <joint name="jb" type="{b_type}"><parent link="x"/><child link="y"/>{limit}{mimic_b}</joint>
</robot>"#
    )
}

#[test]
fn mimic_cycle_is_rejected() {
    let (el, msg) = mimic_error(&two_joints(
        r#"<mimic joint="jb"/>"#,
        r#"<mimic joint="ja"/>"#,
        "revolute",
    ));
    assert!(el.ends_with("mimic"), "{el}");
    assert!(
        msg.contains("mimic cycle") && msg.contains("ja") && msg.contains("jb"),
        "{msg}"
    );
}

#[test]
fn self_mimic_is_a_cycle() {
    let (el, msg) = mimic_error(&two_joints("", r#"<mimic joint="jb"/>"#, "revolute"));
    assert_eq!(el, "joint 'jb' mimic");
    assert!(msg.contains("mimic cycle: jb -> jb"), "{msg}");
}

#[test]
fn mimic_of_unknown_joint_is_rejected() {
    let (el, msg) = mimic_error(&two_joints("", r#"<mimic joint="jz"/>"#, "revolute"));
    assert_eq!(el, "joint 'jb' mimic");
    assert!(msg.contains("unknown joint 'jz'"), "{msg}");
}

#[test]
fn mimic_of_fixed_joint_is_rejected() {
    let (el, msg) = mimic_error(&two_joints(r#"<mimic joint="jb"/>"#, "", "fixed"));
    assert_eq!(el, "joint 'ja' mimic");
    assert!(msg.contains("fixed joint 'jb'"), "{msg}");
}

#[test]
fn fixed_joint_with_mimic_is_rejected() {
    let (el, msg) = mimic_error(&two_joints("", r#"<mimic joint="ja"/>"#, "fixed"));
    assert_eq!(el, "joint 'jb' mimic");
    assert!(msg.contains("a fixed joint cannot mimic"), "{msg}");
}

#[test]
fn zero_multiplier_is_rejected() {
    let (el, msg) = mimic_error(&two_joints(
        "",
        r#"<mimic joint="ja" multiplier="0"/>"#,
        "revolute",
    ));
    assert_eq!(el, "joint 'jb' mimic");
    assert!(msg.contains("non-zero"), "{msg}");
}

#[test]
fn mimic_without_joint_attribute_is_a_syntax_error() {
    let e = from_urdf_str(
        &two_joints("", r#"<mimic multiplier="2"/>"#, "revolute"),
        ModelSource::Memory,
        None,
    )
    .unwrap_err();
    assert!(
        matches!(&e, ModelError::Syntax { element, .. } if element == "joint 'jb' mimic"),
        "{e:?}"
    );
}
