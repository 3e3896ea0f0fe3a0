//! A `KinematicsData` never runs a program compiled from a different model: another model (here
//! the orchard hand built from its file with one base moved, or with one joint axis changed) makes
//! FK recompile, and the poses are those of the plain composition on the model actually passed.
//! Clones and equal models reuse the program. (Built models cannot be edited: their fields are
//! private.)

use orchard_kinematics::{
    compute_joint_jacobians, forward_kinematics, forward_kinematics_reference, KinematicsData,
};
use orchard_model::{from_toml_str, orchard_hand, HandModel, JointVector, ModelSource};

fn some_q(model: &HandModel) -> JointVector {
    JointVector::from_vec(
        (0..model.dof_count())
            .map(|i| 0.1 + 0.05 * i as f64)
            .collect(),
    )
}

fn max_pose_gap(a: &KinematicsData, b: &KinematicsData) -> f64 {
    a.hand_from_link
        .iter()
        .zip(&b.hand_from_link)
        .map(|(x, y)| {
            (x.translation.vector - y.translation.vector)
                .norm()
                .max((x.rotation.coords - y.rotation.coords).norm())
        })
        .fold(0.0, f64::max)
}

const ORCHARD_TOML: &str = include_str!("../../../models/orchard_hand.toml");

/// The orchard hand with one text substitution in its model file (which must apply).
fn edited(from: &str, to: &str) -> HandModel {
    assert!(ORCHARD_TOML.contains(from), "the model file holds {from:?}");
    from_toml_str(&ORCHARD_TOML.replacen(from, to, 1), ModelSource::Memory).unwrap()
}

/// The ring finger's base moved 1 mm along x.
fn moved_ring_base() -> HandModel {
    edited(
        "base = { xyz_mm = [-5.0, 0.0, 25.0]",
        "base = { xyz_mm = [-4.0, 0.0, 25.0]",
    )
}

#[test]
fn fk_on_another_model_uses_that_models_origins() {
    let original = orchard_hand();
    let mut data = KinematicsData::new(&original);
    let q = some_q(&original);
    forward_kinematics(&original, &mut data, &q);

    let moved = moved_ring_base();
    assert_ne!(moved.stamp(), original.stamp());
    assert!(!data.program().matches(&moved));
    forward_kinematics(&moved, &mut data, &q);
    assert!(data.program().matches(&moved));

    let mut truth = KinematicsData::new(&moved);
    forward_kinematics_reference(&moved, &mut truth, &q);
    assert!(max_pose_gap(&data, &truth) < 1e-12);
    // And the move did move something (the check above is not vacuous).
    let mut before = KinematicsData::new(&original);
    forward_kinematics_reference(&original, &mut before, &q);
    assert!(max_pose_gap(&truth, &before) > 5e-4);
}

#[test]
fn joint_jacobians_on_another_model_match_a_fresh_data_buffer() {
    let original = orchard_hand();
    let mut data = KinematicsData::new(&original);
    let moved = moved_ring_base();
    let q = some_q(&moved);
    compute_joint_jacobians(&moved, &mut data, &q);
    let mut fresh = KinematicsData::new(&moved);
    compute_joint_jacobians(&moved, &mut fresh, &q);
    assert!((&data.joint_jacobians - &fresh.joint_jacobians).amax() < 1e-15);
}

#[test]
fn clones_and_equal_models_reuse_the_program_and_others_rebuild_it() {
    let a = orchard_hand();
    let mut data = KinematicsData::new(&a);
    assert!(!data.ensure_model(&a));
    let clone = a.clone();
    assert_eq!(clone.stamp(), a.stamp());
    assert!(!data.ensure_model(&clone));
    // Built again from the same file: another stamp, the same joints, no rebuild.
    let again = from_toml_str(ORCHARD_TOML, ModelSource::Memory).unwrap();
    assert_ne!(again.stamp(), a.stamp());
    assert_eq!(again.joints(), a.joints());
    assert!(!data.ensure_model(&again));
    let b = moved_ring_base();
    assert!(data.ensure_model(&b));
    assert!(!data.ensure_model(&b));
    assert!(data.ensure_model(&a));
}
