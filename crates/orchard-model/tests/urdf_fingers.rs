//! Finger inference for URDF models: palm = first branching link, fingers = leaves with movable
//! joints, roles from names; and the override path through `urdf_parts`.

use orchard_model::urdf::{finger_role_from_name, from_urdf_str, urdf_parts};
use orchard_model::{FingerParts, FingerRole, HandModel, ModelSource};

#[test]
fn role_keywords_match_only_at_word_starts() {
    use FingerRole::*;
    for (name, role) in [
        ("thumb_tip", Some(Thumb)),
        ("THJ1", Some(Thumb)),
        ("rh_thdistal", Some(Thumb)),
        ("index_link_3", Some(Index)),
        ("ffmiddle", Some(Index)),
        ("first_finger", Some(Index)),
        ("MiddleFinger", Some(Middle)),
        ("mfknuckle", Some(Middle)),
        ("ring_2", Some(Ring)),
        ("RFJ4", Some(Ring)),
        ("little", Some(Little)),
        ("pinky-tip", Some(Little)),
        ("lfmetacarpal", Some(Little)),
        ("spring_link", None),
        ("length", None),
        ("half", None),
        ("base_link", None),
        ("palm", None),
    ] {
        assert_eq!(finger_role_from_name(name), role, "{name}");
    }
}

/// forearm -(wrist, revolute)- palm; palm carries a camera (fixed, leaf), and four chains:
/// thumb (2 joints), index (3 joints + fixed tip), `claw` (1 joint, no role in its names) and
/// a second `claw2` chain.
const HAND: &str = r#"<robot name="test_hand">
  <link name="forearm"/><link name="palm"/><link name="camera"/>
  <link name="thumb_base"/><link name="thumb_tip"/>
  <link name="index_1"/><link name="index_2"/><link name="index_3"/><link name="index_tip"/>
  <link name="claw"/><link name="claw2"/>
  <joint name="wrist" type="revolute"><parent link="forearm"/><child link="palm"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="cam" type="fixed"><parent link="palm"/><child link="camera"/></joint>
  <joint name="t1" type="revolute"><parent link="palm"/><child link="thumb_base"/>
    <origin xyz="0 -0.02 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="t2" type="revolute"><parent link="thumb_base"/><child link="thumb_tip"/>
    <origin xyz="0.03 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="i1" type="revolute"><parent link="palm"/><child link="index_1"/>
    <origin xyz="0.05 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="i2" type="revolute"><parent link="index_1"/><child link="index_2"/>
    <origin xyz="0.04 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="i3" type="revolute"><parent link="index_2"/><child link="index_3"/>
    <origin xyz="0.03 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="itip" type="fixed"><parent link="index_3"/><child link="index_tip"/>
    <origin xyz="0.02 0 0"/></joint>
  <joint name="c1" type="continuous"><parent link="palm"/><child link="claw"/></joint>
  <joint name="c2" type="prismatic"><parent link="palm"/><child link="claw2"/>
    <limit lower="0" upper="0.01" effort="1" velocity="1"/></joint>
</robot>"#;

fn names(m: &HandModel, f: &orchard_model::Finger) -> (String, String, Vec<String>) {
    (
        m.links()[f.base_link.0].name.clone(),
        m.links()[f.tip_link.0].name.clone(),
        f.joints
            .iter()
            .map(|j| m.joints()[j.0].name.clone())
            .collect(),
    )
}

#[test]
fn fingers_are_leaves_with_movable_joints_below_the_first_branching_link() {
    let m = from_urdf_str(HAND, ModelSource::Memory, None).unwrap();
    assert_eq!(
        m.fingers().len(),
        4,
        "the camera has no movable joint: not a finger"
    );
    let thumb = m.finger(FingerRole::Thumb).unwrap();
    assert_eq!(thumb.name, "thumb");
    assert_eq!(
        names(&m, thumb),
        (
            "palm".into(),
            "thumb_tip".into(),
            vec!["t1".into(), "t2".into()]
        )
    );
    let index = m.finger(FingerRole::Index).unwrap();
    assert_eq!(
        names(&m, index),
        (
            "palm".into(),
            "index_tip".into(),
            vec!["i1".into(), "i2".into(), "i3".into()]
        )
    );
    // Landmarks: the tip link origin and the last three movable joints' centres.
    let lm: Vec<(&str, &str)> = index
        .landmarks
        .iter()
        .map(|l| (l.name.as_str(), m.links()[l.link.0].name.as_str()))
        .collect();
    assert_eq!(
        lm,
        [
            ("tip", "index_tip"),
            ("mcp", "index_1"),
            ("pip", "index_2"),
            ("dip", "index_3")
        ]
    );
    assert!(index
        .landmarks
        .iter()
        .all(|l| l.point == nalgebra::Point3::origin()));
    assert_eq!(thumb.landmarks.len(), 1, "fewer than 3 joints: tip only");
    // Unrecognised names: role Other, named after the tip link.
    let others: Vec<&str> = m
        .fingers()
        .iter()
        .filter(|f| f.role == FingerRole::Other)
        .map(|f| f.name.as_str())
        .collect();
    assert_eq!(others.len(), 2);
    assert!(
        others.contains(&"claw") && others.contains(&"claw2"),
        "{others:?}"
    );
}

#[test]
fn duplicate_roles_are_named_after_their_tips() {
    let xml = HAND
        .replace("\"claw\"", "\"index_b\"")
        .replace("\"claw2\"", "\"index_c\"");
    let m = from_urdf_str(&xml, ModelSource::Memory, None).unwrap();
    let mut idx: Vec<&str> = m
        .fingers()
        .iter()
        .filter(|f| f.role == FingerRole::Index)
        .map(|f| f.name.as_str())
        .collect();
    idx.sort();
    assert_eq!(idx, ["index_b", "index_c", "index_tip"]);
}

#[test]
fn a_single_chain_is_one_finger_from_the_root() {
    let xml = r#"<robot name="arm"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="ab" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    let m = from_urdf_str(xml, ModelSource::Memory, None).unwrap();
    assert_eq!(m.fingers().len(), 1);
    assert_eq!(
        names(&m, &m.fingers()[0]),
        ("a".into(), "c".into(), vec!["ab".into()])
    );
}

#[test]
fn allegro_wonik_link_numbers_give_roles() {
    // The original allegro_hand_description naming: link_0.0..link_15.0 with *_tip leaves.
    let mut links = String::from(r#"<link name="palm_link"/>"#);
    let mut joints = String::new();
    for f in 0..4 {
        let mut parent = "palm_link".to_string();
        for k in 0..4 {
            let i = 4 * f + k;
            links += &format!(r#"<link name="link_{i}.0"/>"#);
            joints += &format!(
                r#"<joint name="joint_{i}.0" type="revolute"><parent link="{parent}"/><child link="link_{i}.0"/>
                   <limit lower="-0.5" upper="1.5" effort="0.7" velocity="7"/></joint>"#
            );
            parent = format!("link_{i}.0");
        }
        let tip = 4 * f + 3;
        links += &format!(r#"<link name="link_{tip}.0_tip"/>"#);
        joints += &format!(
            r#"<joint name="joint_{tip}.0_tip" type="fixed"><parent link="{parent}"/><child link="link_{tip}.0_tip"/></joint>"#
        );
    }
    let xml = format!(r#"<robot name="allegro_hand_right">{links}{joints}</robot>"#);
    let m = from_urdf_str(&xml, ModelSource::Memory, None).unwrap();
    assert_eq!(
        (m.dof_count(), m.actuator_count(), m.fingers().len()),
        (16, 16, 4)
    );
    for (role, tip) in [
        (FingerRole::Index, "link_3.0_tip"),
        (FingerRole::Middle, "link_7.0_tip"),
        (FingerRole::Ring, "link_11.0_tip"),
        (FingerRole::Thumb, "link_15.0_tip"),
    ] {
        let f = m.finger(role).unwrap_or_else(|| panic!("{role:?}"));
        assert_eq!(m.links()[f.tip_link.0].name, tip);
    }
}

#[test]
fn fingers_can_be_overridden_through_urdf_parts() {
    let mut parts = urdf_parts(HAND, &ModelSource::Memory, None).unwrap();
    assert!(parts.fingers.is_empty());
    parts.fingers.push(FingerParts {
        name: "pointer".into(),
        role: FingerRole::Index,
        base_link: "forearm".into(),
        tip_link: "index_3".into(),
        pad_radius: Some(0.01),
        landmarks: vec![],
    });
    let m = HandModel::new(parts, ModelSource::Memory).unwrap();
    assert_eq!(m.fingers().len(), 1);
    let f = &m.fingers()[0];
    assert_eq!(names(&m, f).2, ["wrist", "i1", "i2", "i3"]);
}
