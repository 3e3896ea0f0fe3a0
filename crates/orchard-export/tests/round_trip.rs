//! Export then import gives the same hand: joints (names, kinds, axes, limits), the coupling,
//! and forward kinematics of every link to 1e-12 m at random configurations; for the orchard,
//! Allegro and Shadow hands, through URDF and through MJCF.

use std::path::PathBuf;

use nalgebra::Isometry3;
use orchard_export::mjcf::{to_mjcf, MjcfOptions};
use orchard_export::urdf::to_urdf;
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::mjcf::from_mjcf_str;
use orchard_model::urdf::from_urdf_str;
use orchard_model::{HandModel, JointVector, ModelSource};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/urdf")
        .join(name)
}

fn hands() -> Vec<HandModel> {
    vec![
        orchard_model::orchard_hand(),
        orchard_model::urdf::load_urdf(&fixture("allegro_hand_r.urdf")).unwrap(),
        orchard_model::urdf::load_urdf(&fixture("shadowhand.urdf")).unwrap(),
    ]
}

/// Random joint positions within the limits (continuous joints in [-pi, pi]), respecting the
/// coupling (drawn in actuator space).
fn random_config(model: &HandModel, rng: &mut ChaCha8Rng) -> JointVector {
    let u = orchard_model::ActuatorVector::from_vec(
        model
            .actuators()
            .iter()
            .map(|a| {
                let lo = a.limits.lower.max(-std::f64::consts::PI);
                let hi = a.limits.upper.min(std::f64::consts::PI);
                if hi > lo {
                    rng.random_range(lo..=hi)
                } else {
                    lo
                }
            })
            .collect(),
    );
    model.joints_from_actuators(&u)
}

fn max_pose_gap(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    let dt = (a.translation.vector - b.translation.vector).amax();
    let dr = (a.rotation.to_rotation_matrix().matrix() - b.rotation.to_rotation_matrix().matrix())
        .amax();
    dt.max(dr)
}

/// Joints, limits, couplings and FK of `back` equal those of `model` (links compared by name).
fn assert_same_hand(model: &HandModel, back: &HandModel, how: &str) {
    let name = format!("{} via {how}", model.name());
    assert_eq!(model.dof_names(), back.dof_names(), "{name}: DOF names");
    for &j in model.dofs() {
        let a = model.joint(j);
        let b = back.joint(back.joint_id(&a.name).unwrap());
        assert_eq!(a.limits, b.limits, "{name}: limits of {}", a.name);
        match (a.kind.axis(), b.kind.axis()) {
            (Some(x), Some(y)) => assert!(
                (x.into_inner() - y.into_inner()).amax() < 1e-15,
                "{name}: axis of {}",
                a.name
            ),
            _ => panic!("{name}: {} lost its axis", a.name),
        }
        assert_eq!(
            std::mem::discriminant(&a.kind),
            std::mem::discriminant(&b.kind),
            "{name}: kind of {}",
            a.name
        );
    }
    // The joint-to-joint coupling: A (dq/du) spans the same relations. Compare the projector
    // onto the range of A, which does not depend on how the actuators are scaled or named.
    let proj = |m: &HandModel| {
        let a = m.coupling().matrix();
        let pinv = a.clone().pseudo_inverse(1e-12).unwrap();
        &a * pinv
    };
    assert!(
        (proj(model) - proj(back)).amax() < 1e-12,
        "{name}: coupling relations"
    );
    assert_eq!(
        model.actuator_count(),
        back.actuator_count(),
        "{name}: actuator count"
    );

    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut da, mut db) = (KinematicsData::new(model), KinematicsData::new(back));
    for _ in 0..20 {
        let q = random_config(model, &mut rng);
        forward_kinematics(model, &mut da, &q);
        // Same DOF order, checked above.
        forward_kinematics(back, &mut db, &q);
        for (i, link) in model.links().iter().enumerate() {
            let j = back
                .link_id(&link.name)
                .unwrap_or_else(|| panic!("{name}: link {} lost", link.name));
            let gap = max_pose_gap(&da.hand_from_link[i], &db.hand_from_link[j.0]);
            assert!(gap < 1e-12, "{name}: link {} off by {gap:e}", link.name);
        }
    }
}

#[test]
fn urdf_export_reads_back_as_the_same_hand() {
    for model in hands() {
        let urdf = to_urdf(&model).unwrap();
        let back = from_urdf_str(&urdf.text, ModelSource::Memory, None).unwrap();
        assert_same_hand(&model, &back, "URDF");
    }
}

#[test]
fn mjcf_export_reads_back_as_the_same_hand() {
    for model in hands() {
        let mjcf = to_mjcf(&model, &MjcfOptions::default()).unwrap();
        let back = from_mjcf_str(&mjcf.text, ModelSource::Memory).unwrap();
        assert_same_hand(&model, &back, "MJCF");
    }
}

#[test]
fn mjcf_export_keeps_the_orchard_actuators_and_their_ratios() {
    let model = orchard_model::orchard_hand();
    let mjcf = to_mjcf(&model, &MjcfOptions::default()).unwrap();
    let back = from_mjcf_str(&mjcf.text, ModelSource::Memory).unwrap();
    let names = |m: &HandModel| {
        m.actuators()
            .iter()
            .map(|a| a.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&model), names(&back));
    assert!((model.coupling().matrix() - back.coupling().matrix()).amax() < 1e-15);
    for (a, b) in model.actuators().iter().zip(back.actuators()) {
        assert_eq!(a.limits, b.limits, "limits of actuator {}", a.name);
        assert_eq!(a.stall_torque, b.stall_torque, "stall torque of {}", a.name);
    }
    // Masses and centres of mass survive too.
    for l in model.links() {
        let m = back.link(back.link_id(&l.name).unwrap());
        assert_eq!(
            (l.mass, l.center_of_mass),
            (m.mass, m.center_of_mass),
            "link {}",
            l.name
        );
    }
}

#[test]
fn the_coupled_swing_is_a_mimic_in_urdf_and_an_equality_in_mjcf() {
    let model = orchard_model::orchard_hand();
    let urdf = to_urdf(&model).unwrap().text;
    assert!(
        urdf.contains(r#"<mimic joint="index_swing" multiplier="-1" offset="0"/>"#),
        "{urdf}"
    );
    let mjcf = to_mjcf(&model, &MjcfOptions::default()).unwrap().text;
    assert!(
        mjcf.contains(r#"<joint joint1="ring_swing" joint2="index_swing" polycoef="0 -1 0 0 0"/>"#)
    );
    assert!(mjcf.contains(r#"<position name="index_ring_swing" joint="index_swing" gear="-1""#));
}
