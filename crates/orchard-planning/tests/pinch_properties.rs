//! Properties of fingertip pinches over a range of sphere sizes and placements around the
//! orchard layout: whenever the grasp is reached, the reference FK puts every contact on the
//! sphere and every pad touching it, and the static optimal forces balance the weight; the
//! result does not depend on the order the fingers are listed in (they share no actuator).

use nalgebra::{Point3, Vector3};
use orchard_kinematics::{forward_kinematics_reference, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_planning::*;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn reached_pinches_touch_the_sphere_and_balance_the_weight(
        radius in 0.024f64..0.036,
        dx in -0.004f64..0.004,
        dy in -0.004f64..0.004,
        mass in 0.02f64..0.15,
    ) {
        let model = orchard_hand();
        let c = PinchLayout::orchard_sphere_center_h(radius, 0.01) + Vector3::new(dx, dy, 0.0);
        let sphere = Sphere { center_h: c, radius };
        let targets = pinch_targets(&PinchLayout::orchard_three_finger()).unwrap();
        let g = fingertip_grasp(&model, &sphere, &targets, &FingertipGraspOptions::default()).unwrap();
        prop_assume!(g.is_reached());
        let mut data = KinematicsData::new(&model);
        forward_kinematics_reference(&model, &mut data, &g.joint_positions);
        for (hc, f) in g.hand_contacts.iter().zip(&g.fingers) {
            let pose = data.hand_from_link[hc.link.0];
            let p = pose * hc.point_link;
            let pad = pose * Point3::new(-f.pad_radius, 0.0, 0.0);
            prop_assert!(((p - c).norm() - radius).abs() < 1e-12);
            prop_assert!(((pad - c).norm() - radius - f.pad_radius).abs() < 2e-7);
        }
        // Reversed finger order: same joints (up to IK tolerance), same contacts reversed.
        let rev: Vec<_> = targets.iter().rev().cloned().collect();
        let g2 = fingertip_grasp(&model, &sphere, &rev, &FingertipGraspOptions::default()).unwrap();
        prop_assert!(g2.is_reached());
        for (a, b) in g.contacts.iter().zip(g2.contacts.iter().rev()) {
            prop_assert!((a.position - b.position).norm() < 1e-6);
        }
        let load = ObjectLoad::static_weight(mass, Vector3::new(0.0, -9.81, 0.0));
        let an = analyze_fingertip_grasp(&g, &load, &FingertipAnalysisOptions::default()).unwrap();
        let an = an.analysis.unwrap();
        if let Some(f) = &an.force_optimization.as_ref().unwrap().forces {
            let mut total = Vector3::zeros();
            let mut moment = Vector3::zeros();
            for (ct, cf) in g.contacts.iter().zip(&f.contacts) {
                let r = ct.frame.rotation();
                let fh = r * Vector3::new(cf.wrench[0], cf.wrench[1], cf.wrench[2]);
                total += fh;
                moment += ct.position.coords.cross(&fh) + r * Vector3::new(cf.wrench[3], cf.wrench[4], cf.wrench[5]);
            }
            prop_assert!((total + Vector3::new(0.0, -9.81, 0.0) * mass).norm() < 1e-9);
            prop_assert!(moment.norm() < 1e-9);
        }
    }
}

/// Paper Table 2, group "three fingers pinch": a small citrus, D 38 mm, 40 g. Reached, and the
/// static hold and every 1.8 m/s² case are within friction and the motor limits.
#[test]
fn paper_small_citrus_three_finger_pinch_is_reached_and_held() {
    let model = orchard_hand();
    let radius = 0.019;
    let sphere = Sphere {
        center_h: PinchLayout::orchard_sphere_center_h(radius, 0.01),
        radius,
    };
    let targets = pinch_targets(&PinchLayout::orchard_three_finger()).unwrap();
    let g = fingertip_grasp(&model, &sphere, &targets, &FingertipGraspOptions::default()).unwrap();
    assert!(g.is_reached(), "{:?}", g.reach);
    for f in &g.fingers {
        assert!(
            f.pad_facing_angle < 85f64.to_radians(),
            "{}: {}",
            f.finger,
            f.pad_facing_angle
        );
    }
    let load = ObjectLoad::with_dynamic_test(0.040, Vector3::new(0.0, -9.81, 0.0));
    let an = analyze_fingertip_grasp(&g, &load, &FingertipAnalysisOptions::default()).unwrap();
    let an = an.analysis.unwrap();
    assert!(an.force_closure == Some(true));
    let fo = an.force_optimization.as_ref().unwrap();
    assert!(fo.forces.is_some(), "{:?}", fo.status);
    for c in &an.load_cases {
        println!(
            "{:>14}: held grip {}, re-optimised {:?}, actuator safety factor {:?}",
            c.label,
            c.held_grip.verdict,
            c.reoptimised_upper_bound.as_ref().map(|u| &u.status),
            c.reoptimised_upper_bound
                .as_ref()
                .and_then(|u| u.forces.as_ref())
                .and_then(|f| f.actuator_safety_factor)
        );
    }
    // Every case is within friction and the motor limits when the grip is re-planned for it.
    let s = an.load_case_summary.as_ref().unwrap();
    assert_eq!(s.upper_bound_feasible, Some(s.cases));
}
