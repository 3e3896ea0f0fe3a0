//! FK, Jacobians and IK on the shipped orchard hand model and the third-party URDFs (Allegro,
//! Shadow) from `tests/data/urdf/`.

#![allow(clippy::needless_range_loop)] // index loops over DOFs read more clearly here
mod common;

use common::*;
use nalgebra::{Isometry3, Matrix6xX, Point3};
use orchard_kinematics::ik_analytic::*;
use orchard_kinematics::*;
use orchard_model::{ActuatorVector, FingerRole, HandModel};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn orchard() -> HandModel {
    orchard_model::builtin::orchard_hand()
}

fn allegro() -> HandModel {
    let m = orchard_model::urdf::load_urdf(&urdf_path("allegro_hand_r.urdf")).unwrap();
    assert_eq!(
        (m.dof_count(), m.fingers().len()),
        (16, 4),
        "Allegro: 16 DOF, 4 fingers"
    );
    m
}

fn shadow() -> HandModel {
    let m = orchard_model::urdf::load_urdf(&urdf_path("shadowhand.urdf")).unwrap();
    assert!(m.fingers().len() >= 5, "Shadow: five fingers");
    m
}

fn random_u(model: &HandModel, rng: &mut impl Rng) -> ActuatorVector {
    let b = ActuatorBounds::from_model(model).unwrap();
    ActuatorVector::from_vec(
        b.limits
            .iter()
            .map(|l| rng.random_range(l.lower..=l.upper))
            .collect(),
    )
}

#[test]
fn compiled_fk_matches_reference_on_shipped_and_urdf_models() {
    for model in [orchard(), allegro(), shadow()] {
        let mut fast = KinematicsData::new(&model);
        let mut slow = KinematicsData::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..50 {
            let q = random_q(&model, &mut rng);
            forward_kinematics(&model, &mut fast, &q);
            forward_kinematics_reference(&model, &mut slow, &q);
            for (a, b) in fast.hand_from_link.iter().zip(&slow.hand_from_link) {
                assert!(
                    (a.translation.vector - b.translation.vector).norm() < 1e-14,
                    "{}",
                    model.name()
                );
                assert!(a.rotation.angle_to(&b.rotation) < 1e-14, "{}", model.name());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn fingertip_jacobians_match_finite_differences_orchard_and_allegro(seed in any::<u64>()) {
        for model in [orchard(), allegro()] {
            let q = random_q(&model, &mut ChaCha8Rng::seed_from_u64(seed));
            let mut data = KinematicsData::new(&model);
            compute_joint_jacobians(&model, &mut data, &q);
            let mut j = Matrix6xX::zeros(0);
            let point = Point3::new(0.003, -0.002, 0.001);
            for f in model.fingers() {
                point_jacobian(&model, &data, f.tip_link, &point, &mut j).unwrap();
                let fd = fd_joint_jacobian(&model, &q, f.tip_link, &point);
                let err = (&j - &fd).abs().max();
                prop_assert!(err < 1e-7, "{} finger {}: {:e}", model.name(), f.name, err);
            }
        }
    }

    #[test]
    fn orchard_actuator_jacobian_matches_finite_differences(seed in any::<u64>()) {
        let model = orchard();
        let u = random_u(&model, &mut ChaCha8Rng::seed_from_u64(seed));
        let mut data = KinematicsData::new(&model);
        forward_kinematics_actuators(&model, &mut data, &u);
        let mut ju = Matrix6xX::zeros(0);
        let h = 1e-6;
        for f in model.fingers() {
            point_jacobian_actuators(&model, &data, f.tip_link, &Point3::origin(), &mut ju).unwrap();
            let mut d2 = KinematicsData::new(&model);
            for a in 0..model.actuator_count() {
                let (mut up, mut um) = (u.clone(), u.clone());
                up[a] += h;
                um[a] -= h;
                forward_kinematics_actuators(&model, &mut d2, &up);
                let pp = d2.hand_from(f.tip_link).translation.vector;
                let rp = d2.hand_from(f.tip_link).rotation;
                forward_kinematics_actuators(&model, &mut d2, &um);
                let pm = d2.hand_from(f.tip_link).translation.vector;
                let rm = d2.hand_from(f.tip_link).rotation;
                let v = (pp - pm) / (2.0 * h);
                let w = (rp * rm.inverse()).scaled_axis() / (2.0 * h);
                let col = ju.column(a);
                prop_assert!((col.fixed_rows::<3>(0) - v).norm() < 1e-7 && (col.fixed_rows::<3>(3) - w).norm() < 1e-7,
                    "finger {} actuator {}", f.name, model.actuators()[a].name);
            }
        }
    }

    #[test]
    fn numerical_ik_round_trips_on_every_orchard_and_allegro_fingertip(seed in any::<u64>()) {
        for model in [orchard(), allegro()] {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let u_true = random_u(&model, &mut rng);
            let mut data = KinematicsData::new(&model);
            forward_kinematics_actuators(&model, &mut data, &u_true);
            for f in model.fingers() {
                let target_h = Point3::from(data.hand_from(f.tip_link).translation.vector);
                let task = IkTask::Position { link: f.tip_link, point: Point3::origin(), target_h };
                let mut d2 = KinematicsData::new(&model);
                let rep = solve_ik(&model, &mut d2, &[task], &model.zero_actuators(), &IkOptions::default()).unwrap();
                prop_assert_eq!(rep.status, IkStatus::Converged, "{} {}", model.name(), f.name);
                prop_assert!(model.within_limits(&rep.joint_positions, 1e-12));
                forward_kinematics(&model, &mut d2, &rep.joint_positions);
                prop_assert!((Point3::from(d2.hand_from(f.tip_link).translation.vector) - target_h).norm() < 1e-7);
            }
        }
    }

    #[test]
    fn analytic_ik_round_trips_on_the_shipped_index_finger(seed in any::<u64>()) {
        let model = orchard();
        let finger = model.finger(FingerRole::Index).unwrap();
        let (g, base) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
        let dofs: Vec<usize> = finger.joints.iter().map(|j| model.joints()[j.0].dof.unwrap().0).collect();
        let u = random_u(&model, &mut ChaCha8Rng::seed_from_u64(seed));
        let mut data = KinematicsData::new(&model);
        let q = forward_kinematics_actuators(&model, &mut data, &u);
        let theta: [f64; 4] = std::array::from_fn(|k| q[dofs[k]]);
        let target = base.inverse() * Point3::from(data.hand_from(finger.tip_link).translation.vector);
        prop_assert!((g.tip_position(theta) - target).norm() < 1e-14);
        let rep = index_finger_ik(&g, &target, theta[1] + theta[2] + theta[3], None).unwrap();
        let found = rep.solutions.iter().any(|s| (0..4).all(|k| (s.theta[k] - theta[k]).abs() < 1e-7));
        prop_assert!(found, "{:?} not in {:?}", theta, rep.solutions);
    }
}

#[test]
fn shipped_index_tip_at_zero_is_125_minus16_0_mm_in_its_base_frame() {
    let model = orchard();
    let finger = model.finger(FingerRole::Index).unwrap();
    let (_, base) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
    let mut data = KinematicsData::new(&model);
    forward_kinematics(&model, &mut data, &model.zero_joints());
    let tip = base.inverse() * Point3::from(data.hand_from(finger.tip_link).translation.vector);
    assert!(
        (tip - Point3::new(125.0, -16.0, 0.0) * MM).norm() < 1e-14,
        "{tip}"
    );
}

#[test]
fn shipped_hand_unreachable_target_200mm_along_index_reports_distance_to_workspace() {
    let model = orchard();
    let finger = model.finger(FingerRole::Index).unwrap();
    let (_, base): (_, Isometry3<f64>) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
    let target_h = base * Point3::new(200.0 * MM, 0.0, 0.0);
    let mut data = KinematicsData::new(&model);
    let rep = solve_position(&model, &mut data, finger.tip_link, target_h);
    let expect = (200.0 - (125.0f64.powi(2) + 16.0f64.powi(2)).sqrt()) * MM;
    match rep.status {
        IkStatus::Unreachable { residual } => {
            assert!((residual - expect).abs() < 1e-6, "{residual} vs {expect}")
        }
        s => panic!("expected Unreachable, got {s:?}"),
    }
    let q = &rep.joint_positions;
    assert_eq!(
        q[model.dof_id("index_swing").unwrap().0],
        -q[model.dof_id("ring_swing").unwrap().0]
    );
    assert!(model.within_limits(q, 1e-12));
}

#[test]
fn finger_chain_matches_full_fk_on_urdf_models() {
    for model in [allegro(), shadow(), orchard()] {
        let mut data = KinematicsData::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let chains: Vec<FingerChain> = model
            .fingers()
            .iter()
            .map(|f| FingerChain::for_finger(&model, f).unwrap())
            .collect();
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            forward_kinematics(&model, &mut data, &q);
            for (f, c) in model.fingers().iter().zip(&chains) {
                let e = Point3::from(data.hand_from(f.tip_link).translation.vector);
                assert!((c.tip_position_full(&q) - e).norm() < 1e-14);
            }
        }
    }
}

#[test]
fn regression_multistart_covers_every_actuator_in_16_dimensions() {
    // With Halton starts (prime bases up to 53 for 16 actuators) the Allegro thumb actuators got
    // start values within a few percent of their lower bounds, and all 9 starts fell into the same
    // constrained local minimum 1.02 mm from this reachable target. Kronecker starts find it.
    let model = allegro();
    let mut rng = ChaCha8Rng::seed_from_u64(15541680806560529078);
    let u_true = random_u(&model, &mut rng);
    let mut data = KinematicsData::new(&model);
    forward_kinematics_actuators(&model, &mut data, &u_true);
    let thumb = model.finger(FingerRole::Thumb).unwrap().tip_link;
    let target_h = Point3::from(data.hand_from(thumb).translation.vector);
    let rep = solve_position(&model, &mut data, thumb, target_h);
    assert_eq!(rep.status, IkStatus::Converged);
}
