//! The grasp scene's base: the hand's root is a free body that starts on its mocap target, held
//! by a weld, and the keyframe's `qpos` is laid out as MuJoCo reads it (the base, the hand
//! joints in body-tree order, the object).

use orchard_export::scene::{
    gesture_scene, mujoco_joint_order, SceneOptions, HAND_BASE_JOINT, HAND_TARGET, WELD_SOLREF,
};
use orchard_model::builtin::orchard_hand;
use orchard_object::{builtin_objects, find_object};
use orchard_planning::gesture::GestureLibrary;

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|v| v.parse().unwrap()).collect()
}

#[test]
fn the_hand_base_is_a_free_body_welded_to_a_mocap_target_at_its_own_pose() {
    let model = orchard_hand();
    let objects = builtin_objects();
    let object = find_object(&objects, "cherry_tomato_26").unwrap();
    let options = SceneOptions::default();
    let scene = gesture_scene(
        &model,
        &GestureLibrary::builtin(),
        "two_finger_pinch",
        object,
        &options,
    )
    .unwrap();
    let doc = roxmltree::Document::parse(&scene.mjcf.text).unwrap();
    let worldbody = doc
        .descendants()
        .find(|n| n.has_tag_name("worldbody"))
        .unwrap();
    let bodies: Vec<_> = worldbody.children().filter(|n| n.is_element()).collect();
    let root_name = model.links()[0].name.as_str();
    let root = bodies
        .iter()
        .find(|b| b.attribute("name") == Some(root_name))
        .unwrap();
    assert_eq!(
        root.attribute("mocap"),
        None,
        "the hand itself is not mocap"
    );
    let first = root.children().find(|n| n.is_element()).unwrap();
    assert!(first.has_tag_name("freejoint"));
    assert_eq!(first.attribute("name"), Some(HAND_BASE_JOINT));
    let target = bodies
        .iter()
        .find(|b| b.attribute("name") == Some(HAND_TARGET))
        .unwrap();
    assert_eq!(target.attribute("mocap"), Some("true"));
    assert_eq!(target.attribute("pos"), root.attribute("pos"));
    assert_eq!(target.attribute("quat"), root.attribute("quat"));
    let weld = doc.descendants().find(|n| n.has_tag_name("weld")).unwrap();
    assert_eq!(weld.attribute("body1"), Some(HAND_TARGET));
    assert_eq!(weld.attribute("body2"), Some(root_name));
    assert_eq!(
        nums(weld.attribute("solref").unwrap()),
        WELD_SOLREF.to_vec()
    );
    // The keyframe: base (7), the hand's joints, the object (7); the target where the base is.
    let key = doc.descendants().find(|n| n.has_tag_name("key")).unwrap();
    let qpos = nums(key.attribute("qpos").unwrap());
    let order = mujoco_joint_order(&model);
    assert_eq!(qpos.len(), 7 + order.len() + 7);
    let base_position = nums(root.attribute("pos").unwrap());
    let base_rotation = nums(root.attribute("quat").unwrap());
    assert_eq!(&qpos[..3], &base_position[..]);
    assert_eq!(&qpos[3..7], &base_rotation[..]);
    assert_eq!(nums(key.attribute("mpos").unwrap()), base_position);
    assert_eq!(nums(key.attribute("mquat").unwrap()), base_rotation);
    let base = options.base_position;
    assert_eq!(base_position, vec![base.x, base.y, base.z]);
    for (name, value) in order.iter().zip(&qpos[7..]) {
        assert_eq!(
            scene.plan.configuration.get(name).copied().unwrap_or(0.0),
            *value,
            "{name}"
        );
    }
    let object_body = bodies
        .iter()
        .find(|b| b.attribute("name") == Some("object"))
        .unwrap();
    assert_eq!(
        &qpos[7 + order.len()..][..3],
        &nums(object_body.attribute("pos").unwrap())[..]
    );
}
