//! Bad URDF input gives a typed error naming the file, the element and the problem; never a panic.

use std::path::PathBuf;

use orchard_model::urdf::from_urdf_str;
use orchard_model::{ModelError, ModelSource};

#[derive(Debug, PartialEq)]
enum Kind {
    Syntax,
    Invalid,
}

/// Loads `xml` as if from the file `bad.urdf` and returns the error's parts.
fn error_of(xml: &str) -> (Kind, String, String, String) {
    let e = from_urdf_str(xml, ModelSource::File(PathBuf::from("bad.urdf")), None)
        .expect_err("the URDF should be rejected");
    let shown = e.to_string();
    match e {
        ModelError::Syntax {
            source_name,
            element,
            message,
        } => {
            assert!(shown.contains(&element) && shown.contains(&message));
            (Kind::Syntax, source_name, element, message)
        }
        ModelError::Invalid {
            source_name,
            element,
            message,
        } => {
            assert!(shown.contains(&element) && shown.contains(&message));
            (Kind::Invalid, source_name, element, message)
        }
        other => panic!("unexpected error kind: {other:?}"),
    }
}

/// A two-link hand with one revolute joint; `joint_body` replaces the joint's inner XML.
fn one_joint(joint_attrs: &str, joint_body: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="t">
  <link name="palm"/>
  <link name="finger"/>
  <joint {joint_attrs}>
    {joint_body}
  </joint>
</robot>"#
    )
}

const OK_BODY: &str = r#"<parent link="palm"/><child link="finger"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

#[test]
fn the_reference_input_of_these_tests_is_valid() {
    let xml = one_joint(r#"name="joint_3.0" type="revolute""#, OK_BODY);
    let m = from_urdf_str(&xml, ModelSource::Memory, None).unwrap();
    assert_eq!(m.dof_count(), 1);
}

#[test]
fn malformed_xml_reports_line_and_column() {
    let xml = "<robot name=\"t\">\n  <link name=\"palm\">\n</robot>\n";
    let (kind, src, el, msg) = error_of(xml);
    assert_eq!(kind, Kind::Syntax);
    assert_eq!(src, "bad.urdf");
    assert_eq!(el, "XML");
    assert!(msg.contains("line 3, column"), "{msg}");
}

#[test]
fn root_element_other_than_robot_is_rejected() {
    let (kind, _, el, msg) = error_of("<model name='x'><link name='a'/></model>");
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "robot"));
    assert!(msg.contains("<model>"), "{msg}");
}

#[test]
fn unknown_parent_link_names_joint_and_link() {
    let body = OK_BODY.replace(r#"<parent link="palm"/>"#, r#"<parent link="plam"/>"#);
    let (kind, src, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!(
        (kind, src.as_str(), el.as_str()),
        (Kind::Invalid, "bad.urdf", "joint 'j'")
    );
    assert!(
        msg.contains("unknown parent link 'plam'") && msg.contains("line 5"),
        "{msg}"
    );
}

#[test]
fn unknown_child_link_names_joint_and_link() {
    let body = OK_BODY.replace(r#"<child link="finger"/>"#, r#"<child link="fingr"/>"#);
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'j'"));
    assert!(msg.contains("unknown child link 'fingr'"), "{msg}");
}

#[test]
fn joint_cycle_is_rejected() {
    // a -> b -> c -> b: b would have two parents; make a real cycle b -> c -> b with a the root.
    let xml = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="ca" type="fixed"><parent link="c"/><child link="a"/></joint>
</robot>"#;
    let (kind, _, _, msg) = error_of(xml);
    assert_eq!(kind, Kind::Invalid);
    assert!(msg.contains("cycle"), "{msg}");
}

#[test]
fn detached_cycle_below_a_root_is_rejected() {
    let xml = r#"<robot name="t">
  <link name="root"/><link name="b"/><link name="c"/>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>
</robot>"#;
    let (kind, _, _, msg) = error_of(xml);
    assert_eq!(kind, Kind::Invalid);
    assert!(
        msg.contains("cycle") && msg.contains('b') && msg.contains('c'),
        "{msg}"
    );
}

#[test]
fn link_with_two_parents_is_rejected() {
    let xml = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>"#;
    let (kind, _, el, msg) = error_of(xml);
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'bc'"));
    assert!(
        msg.contains("link 'c' already has parent joint 'ac' (line 3)"),
        "{msg}"
    );
    assert!(msg.starts_with("line 4:"), "{msg}");
}

#[test]
fn nan_in_origin_xyz_is_rejected() {
    let body = OK_BODY.replace(r#"xyz="0 0 0.1""#, r#"xyz="0 nan 0.1""#);
    let (kind, src, el, msg) = error_of(&one_joint(r#"name="joint_3.0" type="revolute""#, &body));
    assert_eq!(
        (kind, src.as_str(), el.as_str()),
        (Kind::Invalid, "bad.urdf", "joint 'joint_3.0' origin")
    );
    assert!(
        msg.contains("non-finite") && msg.contains("xyz") && msg.contains("line 7"),
        "{msg}"
    );
}

#[test]
fn infinite_rpy_is_rejected() {
    let body = OK_BODY.replace(r#"rpy="0 0 0""#, r#"rpy="0 inf 0""#);
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'j' origin"));
    assert!(msg.contains("rpy"), "{msg}");
}

#[test]
fn nan_limit_is_rejected() {
    let body = OK_BODY.replace(r#"lower="-1""#, r#"lower="NaN""#);
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'j' limit"));
    assert!(msg.contains("'lower'"), "{msg}");
}

#[test]
fn lower_greater_than_upper_names_joint_limit() {
    let body = OK_BODY.replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    let (kind, src, el, msg) = error_of(&one_joint(r#"name="joint_3.0" type="revolute""#, &body));
    assert_eq!(
        (kind, src.as_str(), el.as_str()),
        (Kind::Invalid, "bad.urdf", "joint 'joint_3.0' limit")
    );
    assert!(
        msg.contains("lower limit 1 is greater than upper limit -1"),
        "{msg}"
    );
}

#[test]
fn revolute_without_limit_names_the_joint() {
    let body = OK_BODY.replace(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        "",
    );
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="joint_3.0" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'joint_3.0'"));
    assert!(msg.contains("<limit>") && msg.contains("revolute"), "{msg}");
}

#[test]
fn prismatic_without_limit_is_rejected() {
    let body = OK_BODY.replace(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        "",
    );
    let (kind, _, el, _) = error_of(&one_joint(r#"name="slide" type="prismatic""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'slide'"));
}

#[test]
fn continuous_without_limit_is_fine() {
    let body = OK_BODY.replace(
        r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        "",
    );
    let xml = one_joint(r#"name="spin" type="continuous""#, &body);
    let m = from_urdf_str(&xml, ModelSource::Memory, None).unwrap();
    assert!(!m.joints()[0].limits.lower.is_finite() && !m.joints()[0].limits.upper.is_finite());
}

#[test]
fn missing_effort_attribute_names_joint_limit() {
    let body = OK_BODY.replace(r#" effort="1""#, "");
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'j' limit"));
    assert!(msg.contains("missing required attribute 'effort'"), "{msg}");
}

#[test]
fn missing_joint_type_attribute_is_rejected() {
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j""#, OK_BODY));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'j'"));
    assert!(msg.contains("missing required attribute 'type'"), "{msg}");
}

#[test]
fn missing_joint_name_attribute_is_rejected() {
    let (kind, _, el, msg) = error_of(&one_joint(r#"type="revolute""#, OK_BODY));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint"));
    assert!(
        msg.contains("missing required attribute 'name'") && msg.contains("line 5"),
        "{msg}"
    );
}

#[test]
fn missing_parent_link_attribute_is_rejected() {
    let body = OK_BODY.replace(r#"<parent link="palm"/>"#, "<parent/>");
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'j' parent"));
    assert!(msg.contains("missing required attribute 'link'"), "{msg}");
}

#[test]
fn missing_child_element_is_rejected() {
    let body = OK_BODY.replace(r#"<child link="finger"/>"#, "");
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'j'"));
    assert!(msg.contains("<child>"), "{msg}");
}

#[test]
fn missing_mesh_filename_is_rejected() {
    let xml = r#"<robot name="t"><link name="palm">
  <collision><geometry><mesh scale="1 1 1"/></geometry></collision>
</link></robot>"#;
    let (kind, _, el, msg) = error_of(xml);
    assert_eq!(
        (kind, el.as_str()),
        (Kind::Syntax, "link 'palm' collision #0 mesh")
    );
    assert!(msg.contains("'filename'"), "{msg}");
}

#[test]
fn missing_link_name_is_rejected() {
    let (kind, _, el, msg) = error_of("<robot name='t'><link/></robot>");
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "link"));
    assert!(msg.contains("'name'"), "{msg}");
}

#[test]
fn non_numeric_attribute_is_rejected() {
    let body = OK_BODY.replace(r#"upper="1""#, r#"upper="one""#);
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'j' limit"));
    assert!(msg.contains("'upper'") && msg.contains("'one'"), "{msg}");
}

#[test]
fn xyz_with_two_numbers_is_rejected() {
    let body = OK_BODY.replace(r#"xyz="0 0 0.1""#, r#"xyz="0 0.1""#);
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "joint 'j' origin"));
    assert!(msg.contains("exactly 3 numbers"), "{msg}");
}

#[test]
fn zero_axis_is_rejected() {
    let body = OK_BODY.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'j' axis"));
    assert!(msg.contains("zero"), "{msg}");
}

#[test]
fn floating_joint_is_rejected_clearly() {
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="free" type="floating""#, OK_BODY));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'free'"));
    assert!(msg.contains("'floating' is not supported"), "{msg}");
}

#[test]
fn planar_joint_is_rejected_clearly() {
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="p" type="planar""#, OK_BODY));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'p'"));
    assert!(msg.contains("'planar' is not supported"), "{msg}");
}

#[test]
fn unknown_joint_type_is_rejected() {
    let (kind, _, el, msg) = error_of(&one_joint(r#"name="h" type="helical""#, OK_BODY));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'h'"));
    assert!(msg.contains("unknown joint type 'helical'"), "{msg}");
}

#[test]
fn negative_mass_is_rejected() {
    let xml = r#"<robot name="t"><link name="palm"><inertial><mass value="-0.1"/></inertial></link></robot>"#;
    let (kind, _, el, msg) = error_of(xml);
    assert_eq!(
        (kind, el.as_str()),
        (Kind::Invalid, "link 'palm' inertial mass")
    );
    assert!(msg.contains("-0.1"), "{msg}");
}

#[test]
fn duplicate_link_name_is_rejected() {
    let (kind, _, el, msg) = error_of("<robot name='t'><link name='a'/><link name='a'/></robot>");
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "link 'a'"));
    assert!(msg.contains("duplicate"), "{msg}");
}

#[test]
fn xacro_file_is_rejected_with_a_hint() {
    let xml = r#"<robot name="t" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="finger"/><link name="palm"/></robot>"#;
    let (kind, _, _, msg) = error_of(xml);
    assert_eq!(kind, Kind::Syntax);
    assert!(msg.contains("xacro"), "{msg}");
}

#[test]
fn empty_robot_is_rejected() {
    let (kind, _, _, msg) = error_of("<robot name='t'/>");
    assert_eq!(kind, Kind::Invalid);
    assert!(msg.contains("no links"), "{msg}");
}

#[test]
fn missing_file_error_names_the_file() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/definitely_missing.urdf");
    let e = orchard_model::urdf::load_urdf(&p).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(e.to_string().contains("definitely_missing.urdf"));
}

#[test]
fn nan_mass_is_rejected() {
    let xml = r#"<robot name="t"><link name="palm"><inertial><mass value="nan"/></inertial></link></robot>"#;
    let (kind, _, el, msg) = error_of(xml);
    assert_eq!(
        (kind, el.as_str()),
        (Kind::Invalid, "link 'palm' inertial mass")
    );
    assert!(msg.contains("non-finite"), "{msg}");
}

#[test]
fn nan_axis_is_rejected() {
    let body = OK_BODY.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 NaN 1"/>"#);
    let (kind, _, el, _) = error_of(&one_joint(r#"name="j" type="revolute""#, &body));
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'j' axis"));
}

#[test]
fn duplicate_joint_name_is_rejected() {
    let xml = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j" type="fixed"><parent link="b"/><child link="c"/></joint>
</robot>"#;
    let (kind, _, el, msg) = error_of(xml);
    assert_eq!((kind, el.as_str()), (Kind::Invalid, "joint 'j'"));
    assert!(msg.contains("duplicate"), "{msg}");
}

#[test]
fn two_root_links_are_rejected() {
    let (kind, _, _, msg) = error_of("<robot name='t'><link name='a'/><link name='b'/></robot>");
    assert_eq!(kind, Kind::Invalid);
    assert!(
        msg.contains("one root link") && msg.contains("a, b"),
        "{msg}"
    );
}

#[test]
fn zero_sphere_radius_is_rejected() {
    let xml = r#"<robot name="t"><link name="palm">
  <collision><geometry><sphere radius="0"/></geometry></collision></link></robot>"#;
    let (kind, _, el, msg) = error_of(xml);
    assert_eq!(
        (kind, el.as_str()),
        (Kind::Invalid, "link 'palm' collision #0 sphere")
    );
    assert!(msg.contains("radius must be > 0"), "{msg}");
}

#[test]
fn geometry_without_shape_is_rejected() {
    let xml = r#"<robot name="t"><link name="palm"><visual><geometry/></visual></link></robot>"#;
    let (kind, _, el, _) = error_of(xml);
    assert_eq!((kind, el.as_str()), (Kind::Syntax, "link 'palm' visual #0"));
}

mod garbled {
    use super::*;
    use proptest::prelude::*;

    fn allegro() -> String {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/urdf/allegro_hand_r.urdf");
        std::fs::read_to_string(p).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]
        /// Cutting, deleting or overwriting part of a real file gives Ok or a typed error, never
        /// a panic.
        #[test]
        fn garbled_allegro_never_panics(
            at in 0.0f64..1.0,
            len in 0usize..40,
            junk in "[<>/=\" a-z0-9.\\-]{0,12}",
            truncate in any::<bool>(),
        ) {
            let text = allegro();
            let mut cut = ((text.len() as f64) * at) as usize;
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            let garbled = if truncate {
                text[..cut].to_string()
            } else {
                let mut end = (cut + len).min(text.len());
                while !text.is_char_boundary(end) {
                    end -= 1;
                }
                format!("{}{}{}", &text[..cut], junk, &text[end..])
            };
            match from_urdf_str(&garbled, ModelSource::Memory, None) {
                Ok(m) => prop_assert!(m.links().len() <= 21),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
