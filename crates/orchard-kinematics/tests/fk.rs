//! Forward kinematics: the compiled program against the plain nalgebra composition, Table 1
//! values, the position-only chain, and the fast sin_cos against std.

#![allow(clippy::needless_range_loop)] // index loops over DOFs read more clearly here
mod common;

use common::*;
use nalgebra::{Isometry3, Point3};
use orchard_kinematics::*;
use orchard_model::{ActuatorVector, FingerRole, JointVector};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn iso_close(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() < tol
        && a.rotation.angle_to(&b.rotation) < tol
}

#[test]
fn compiled_fk_matches_reference_on_random_trees() {
    for seed in 0..20 {
        let model = random_tree(seed);
        let mut fast = KinematicsData::new(&model);
        let mut slow = KinematicsData::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            forward_kinematics(&model, &mut fast, &q);
            forward_kinematics_reference(&model, &mut slow, &q);
            for (l, (a, b)) in fast
                .hand_from_link
                .iter()
                .zip(&slow.hand_from_link)
                .enumerate()
            {
                assert!(iso_close(a, b, 1e-13), "seed {seed} link {l}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn compiled_fk_handles_continuous_joints_far_from_zero() {
    let model = random_tree(7);
    let mut fast = KinematicsData::new(&model);
    let mut slow = KinematicsData::new(&model);
    let q = JointVector::from_vec(
        (0..model.dof_count())
            .map(|i| {
                if model.joint_limits()[i].upper.is_infinite() {
                    1234.5 + i as f64
                } else {
                    0.3
                }
            })
            .collect(),
    );
    forward_kinematics(&model, &mut fast, &q);
    forward_kinematics_reference(&model, &mut slow, &q);
    for (a, b) in fast.hand_from_link.iter().zip(&slow.hand_from_link) {
        assert!(iso_close(a, b, 1e-11));
    }
}

#[test]
fn table1_tip_at_zero_is_125_minus16_0_mm_in_finger_base() {
    // docs/paper-notes.md erratum 1: at zero angles the tip is at (125, -16, 0) mm in the base frame.
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    forward_kinematics(&model, &mut data, &model.zero_joints());
    let index = model.finger(FingerRole::Index).unwrap();
    let base = Isometry3::translation(-3.0 * MM, 0.0, -22.0 * MM); // index base in H (test layout)
    let tip_base =
        (base.inverse() * Point3::from(data.hand_from(index.tip_link).translation.vector)).coords;
    assert!(
        (tip_base - nalgebra::Vector3::new(125.0, -16.0, 0.0) * MM).norm() < 1e-15,
        "{tip_base}"
    );
}

#[test]
fn fully_flexed_distal_points_the_tip_along_the_flexion_direction() {
    // theta_2 = 90 deg: proximal, middle and distal phalanges all along +z1 -> tip at
    // (a1, -D, 42+42+30) in frame 1, i.e. (11, -16, 114) mm in frame 0 at zero swing.
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    let mut q = model.zero_joints();
    q[model.dof_id("middle_prox").unwrap().0] = 90.0 * DEG;
    forward_kinematics(&model, &mut data, &q);
    let tip = data
        .hand_from(model.finger(FingerRole::Middle).unwrap().tip_link)
        .translation
        .vector;
    assert!(
        (tip - nalgebra::Vector3::new(11.0, -16.0, 114.0) * MM).norm() < 1e-15,
        "{tip}"
    );
}

#[test]
fn actuator_fk_couples_index_and_ring_swing() {
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    let mut u = ActuatorVector::zeros(model.actuator_count());
    u[model.actuator_id("swing_ir").unwrap().0] = 0.2;
    let q = forward_kinematics_actuators(&model, &mut data, &u);
    assert_eq!(q[model.dof_id("index_swing").unwrap().0], 0.2);
    assert_eq!(q[model.dof_id("ring_swing").unwrap().0], -0.2);
}

#[test]
fn finger_chain_matches_full_fk() {
    for model in [orchard_like_hand(), random_tree(3)] {
        let mut data = KinematicsData::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let point = Point3::new(0.01, -0.02, 0.005);
        let chains: Vec<FingerChain> = (0..model.links().len())
            .map(|l| FingerChain::new(&model, orchard_model::LinkId(l), point).unwrap())
            .collect();
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            forward_kinematics_reference(&model, &mut data, &q);
            for (l, chain) in chains.iter().enumerate() {
                let qc: Vec<f64> = chain.dofs().iter().map(|d| q[d.0]).collect();
                let p = chain.tip_position(&qc);
                let e = data.hand_from_link[l] * point;
                assert!((p - e).norm() < 1e-13, "link {l}");
                assert!((chain.tip_position_full(&q) - e).norm() < 1e-13);
            }
        }
    }
}

#[test]
fn finger_chain_rejects_unknown_link() {
    let model = orchard_like_hand();
    let err = FingerChain::new(&model, orchard_model::LinkId(999), Point3::origin()).unwrap_err();
    assert!(matches!(
        err,
        KinematicsError::UnknownLink { link: 999, .. }
    ));
}

#[test]
#[should_panic(expected = "joint vector length")]
fn fk_with_wrong_length_is_a_programming_error() {
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    forward_kinematics(&model, &mut data, &JointVector::zeros(3));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn sin_cos_matches_std(x in -1.0e4f64..1.0e4) {
        let (s, c) = sincos::sin_cos(x);
        let (s0, c0) = x.sin_cos();
        prop_assert!((s - s0).abs() <= 1e-15 && (c - c0).abs() <= 1e-15, "x = {}", x);
    }

    #[test]
    fn sin_cos_near_quadrant_boundaries(k in -2000i64..2000, e in -1.0e-6f64..1.0e-6) {
        let x = k as f64 * std::f64::consts::FRAC_PI_4 + e;
        let (s, c) = sincos::sin_cos(x);
        let (s0, c0) = x.sin_cos();
        prop_assert!((s - s0).abs() <= 1e-15 && (c - c0).abs() <= 1e-15, "x = {}", x);
    }
}
