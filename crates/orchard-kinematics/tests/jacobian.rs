//! Jacobians against central finite differences of forward kinematics (linear part from point
//! positions, angular part from the log of the relative rotation), in joint and actuator space.

#![allow(clippy::needless_range_loop)] // index loops over DOFs read more clearly here
mod common;

use common::*;
use nalgebra::{Matrix6xX, Point3};
use orchard_kinematics::*;
use orchard_model::{ActuatorVector, HandModel, JointVector, LinkId};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn check_model_at(
    model: &HandModel,
    q: &JointVector,
    point: &Point3<f64>,
) -> Result<(), TestCaseError> {
    let mut data = KinematicsData::new(model);
    let mut j = Matrix6xX::zeros(0);
    let mut j2 = Matrix6xX::zeros(0);
    compute_joint_jacobians(model, &mut data, q);
    for l in 0..model.links().len() {
        let link = LinkId(l);
        point_jacobian(model, &data, link, point, &mut j).unwrap();
        point_jacobian_from_joint_jacobians(model, &data, link, point, &mut j2).unwrap();
        let fd = fd_joint_jacobian(model, q, link, point);
        let err = (&j - &fd).abs().max();
        prop_assert!(err < 1e-7, "link {} max error {:e}", l, err);
        prop_assert!(
            (&j - &j2).abs().max() < 1e-14,
            "two point-Jacobian routes differ on link {}",
            l
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn point_jacobian_matches_finite_differences_orchard_like(seed in any::<u64>(), px in -0.02f64..0.02, py in -0.02f64..0.02) {
        let model = orchard_like_hand();
        let q = random_q(&model, &mut ChaCha8Rng::seed_from_u64(seed));
        check_model_at(&model, &q, &Point3::new(px, py, 0.003))?;
    }

    #[test]
    fn point_jacobian_matches_finite_differences_random_trees(seed in 0u64..1000, px in -0.02f64..0.02) {
        let model = random_tree(seed);
        let q = random_q(&model, &mut ChaCha8Rng::seed_from_u64(seed + 1));
        check_model_at(&model, &q, &Point3::new(px, 0.01, -0.004))?;
    }

    #[test]
    fn actuator_jacobian_matches_finite_differences_in_actuator_space(seed in any::<u64>()) {
        for model in [orchard_like_hand(), random_tree(seed % 50)] {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let u = ActuatorVector::from_vec((0..model.actuator_count()).map(|_| rand::Rng::random_range(&mut rng, -0.5..0.5)).collect());
            let mut data = KinematicsData::new(&model);
            forward_kinematics_actuators(&model, &mut data, &u);
            let point = Point3::new(0.004, 0.0, -0.002);
            let mut ju = Matrix6xX::zeros(0);
            for l in 0..model.links().len() {
                point_jacobian_actuators(&model, &data, LinkId(l), &point, &mut ju).unwrap();
                let fd = fd_actuator_jacobian(&model, &u, LinkId(l), &point);
                let err = (&ju - &fd).abs().max();
                prop_assert!(err < 1e-7, "link {} error {:e}", l, err);
            }
        }
    }
}

#[test]
fn actuator_jacobian_equals_dense_coupling_product() {
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    let q = random_q(&model, &mut ChaCha8Rng::seed_from_u64(9));
    forward_kinematics(&model, &mut data, &q);
    let tip = model
        .finger(orchard_model::FingerRole::Ring)
        .unwrap()
        .tip_link;
    let mut jq = Matrix6xX::zeros(0);
    let mut ju = Matrix6xX::zeros(0);
    point_jacobian(&model, &data, tip, &Point3::origin(), &mut jq).unwrap();
    actuator_jacobian(&model, &jq, &mut ju).unwrap();
    let dense = &jq * model.coupling().matrix();
    assert!((ju - dense).abs().max() < 1e-15);
}

#[test]
fn point_jacobian_rejects_bad_input() {
    let model = orchard_like_hand();
    let data = KinematicsData::new(&model);
    let mut j = Matrix6xX::zeros(0);
    assert!(matches!(
        point_jacobian(&model, &data, LinkId(500), &Point3::origin(), &mut j),
        Err(KinematicsError::UnknownLink { .. })
    ));
    assert!(matches!(
        point_jacobian(
            &model,
            &data,
            LinkId(1),
            &Point3::new(f64::NAN, 0.0, 0.0),
            &mut j
        ),
        Err(KinematicsError::NonFinite { .. })
    ));
    let wrong = Matrix6xX::zeros(3);
    assert!(matches!(
        actuator_jacobian(&model, &wrong, &mut j),
        Err(KinematicsError::WrongLength { .. })
    ));
}

#[test]
fn jacobian_columns_of_non_ancestors_are_zero() {
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    compute_joint_jacobians(&model, &mut data, &model.zero_joints());
    let mut j = Matrix6xX::zeros(0);
    let tip = model
        .finger(orchard_model::FingerRole::Index)
        .unwrap()
        .tip_link;
    point_jacobian(&model, &data, tip, &Point3::origin(), &mut j).unwrap();
    let ancestors = model.dof_path(tip);
    for d in 0..model.dof_count() {
        let nonzero = j.column(d).norm() > 0.0;
        assert_eq!(
            nonzero,
            ancestors.contains(&orchard_model::DofId(d)),
            "dof {d}"
        );
    }
}
