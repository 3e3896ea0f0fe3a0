//! The fingertip pinch of a 61 mm citrus (paper Table 2: large citrus, D 61 mm, 138 g) by the
//! built-in orchard hand, checked against independent truths: the contact points recomputed by
//! the reference forward kinematics lie on the sphere and on the pads; the optimal contact forces
//! balance the load (`G lambda + w = 0`, with `G lambda` summed here from the contact wrenches);
//! the joint torques equal the moments of the contact wrenches about the FK joint axes; actuator
//! torques and currents follow from the coupling and the torque constants; the Hertz peak
//! pressure follows the closed form of docs/paper-notes.md erratum 5.

use nalgebra::{Point3, Unit, Vector3};
use orchard_contact::ContactModel;
use orchard_grasp::analysis::{AnalysisOptions, ContactLimits, HoldVerdict};
use orchard_grasp::{GfoObjective, GfoReport, GfoStatus, InfeasibilityReason};
use orchard_kinematics::{forward_kinematics_reference, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_model::{DofId, HandModel};
use orchard_planning::*;

const RADIUS: f64 = 0.0305;
const MASS: f64 = 0.138;
const PAD: f64 = 0.010;

fn gravity_palm_down() -> Vector3<f64> {
    Vector3::new(0.0, -9.81, 0.0)
}

fn citrus_pinch(model: &HandModel) -> FingertipGrasp {
    let sphere = Sphere {
        center_h: PinchLayout::orchard_sphere_center_h(RADIUS, PAD),
        radius: RADIUS,
    };
    let targets = pinch_targets(&PinchLayout::orchard_three_finger()).unwrap();
    fingertip_grasp(model, &sphere, &targets, &FingertipGraspOptions::default()).unwrap()
}

#[test]
fn citrus_61mm_three_finger_pinch_is_reachable_with_pads_facing_the_fruit() {
    let model = orchard_hand();
    let g = citrus_pinch(&model);
    assert_eq!(g.reach, GraspReach::Reached, "{:#?}", g.fingers);
    assert!(model.within_limits(&g.joint_positions, 1e-12));
    let names: Vec<&str> = g.fingers.iter().map(|f| f.finger.as_str()).collect();
    assert_eq!(names, ["thumb", "index", "middle"]);
    for f in &g.fingers {
        assert!(f.ik_residual <= 1e-7, "{}: {}", f.finger, f.ik_residual);
        assert_eq!(f.pad_radius, PAD);
        // The fruit touches the palmar half of every pad, not the back of the fingertip.
        assert!(
            f.pad_facing_angle < 80f64.to_radians(),
            "{}: {}",
            f.finger,
            f.pad_facing_angle
        );
    }
}

/// Identity: the reference FK at the returned joint positions puts every hand contact point on
/// the sphere, at the pad surface, with the inward normal along the line of centres; the
/// object-frame contacts are the same points relative to the centre.
#[test]
fn contact_points_recomputed_by_fk_lie_on_the_sphere_and_the_pads() {
    let model = orchard_hand();
    let g = citrus_pinch(&model);
    let c = g.sphere.center_h;
    let mut data = KinematicsData::new(&model);
    forward_kinematics_reference(&model, &mut data, &g.joint_positions);
    for ((f, hc), oc) in g.fingers.iter().zip(&g.hand_contacts).zip(&g.contacts) {
        let pose = data.hand_from_link[hc.link.0];
        let p = pose * hc.point_link;
        let pad = pose * Point3::new(-PAD, 0.0, 0.0);
        assert!(((p - c).norm() - RADIUS).abs() < 1e-12, "{}", f.finger);
        assert!(
            ((pad - c).norm() - RADIUS - PAD).abs() < 2e-7,
            "{}",
            f.finger
        );
        assert!(((p - pad).norm() - PAD).abs() < 2e-7, "{}", f.finger);
        assert!((hc.frame_h.n.into_inner() - (c - p) / RADIUS).norm() < 1e-9);
        assert!((oc.position.coords - (p - c)).norm() < 1e-12);
        assert_eq!(oc.frame, hc.frame_h);
        assert!((f.contact_point_h - p).norm() < 1e-12);
        assert!(f.gap.abs() < 2e-7);
    }
}

/// `G lambda` summed directly from the contact wrenches: `sum R f`, `sum r x R f + R m`.
fn object_wrench(g: &FingertipGrasp, wrenches: &[[f64; 6]]) -> [f64; 6] {
    let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
    for (c, w) in g.contacts.iter().zip(wrenches) {
        let r = c.frame.rotation();
        let fc = r * Vector3::new(w[0], w[1], w[2]);
        let mc = r * Vector3::new(w[3], w[4], w[5]);
        f += fc;
        m += c.position.coords.cross(&fc) + mc;
    }
    [f.x, f.y, f.z, m.x, m.y, m.z]
}

/// The static hold and every load case's re-optimised forces, with their accelerations.
fn solved_cases(a: &orchard_grasp::GraspAnalysis) -> Vec<(String, Vector3<f64>, &GfoReport)> {
    let mut out = vec![(
        "static".to_string(),
        Vector3::zeros(),
        a.force_optimization.as_ref().unwrap(),
    )];
    for c in &a.load_cases {
        out.push((
            c.label.clone(),
            Vector3::from(c.acceleration),
            c.reoptimised_upper_bound
                .as_ref()
                .expect("the full analysis re-optimises every case"),
        ));
    }
    out
}

#[test]
fn optimal_forces_balance_weight_and_dynamic_loads_and_load_the_joints_by_virtual_work() {
    let model = orchard_hand();
    let g = citrus_pinch(&model);
    let load = ObjectLoad::with_dynamic_test(MASS, gravity_palm_down());
    let a = analyze_fingertip_grasp(&g, &load, &FingertipAnalysisOptions::default()).unwrap();
    assert!(a.reachable);
    let a = a.analysis.unwrap();
    assert!(a.force_closure == Some(true), "{:?}", a.closure);
    assert_eq!(a.load_cases.len(), 6);
    assert_eq!(a.load_cases[0].label, "+x 1.8 m/s^2");
    let names: Vec<&str> = a.contacts.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["thumb", "index", "middle"]);

    let mut data = KinematicsData::new(&model);
    forward_kinematics_reference(&model, &mut data, &g.joint_positions);
    let load_hand = g.hand_load.as_ref().unwrap();
    // The static hold must be feasible; a dynamic case may exceed the motors (checked in
    // `infeasible_dynamic_cases_fail_only_on_actuator_limits`).
    assert_eq!(
        a.force_optimization.as_ref().unwrap().status,
        GfoStatus::Optimal
    );
    let cases = solved_cases(&a);
    let mut optimal = 0;
    for (label, acceleration, report) in &cases {
        let Some(forces) = report.forces.as_ref() else {
            assert!(
                matches!(
                    report.status,
                    GfoStatus::Infeasible {
                        reason: InfeasibilityReason::ActuatorLimits { .. }
                    }
                ),
                "{label}: {:?}",
                report.status
            );
            continue;
        };
        assert_eq!(report.status, GfoStatus::Optimal);
        optimal += 1;
        // Equilibrium: G lambda + w = 0, w = m (g - a).
        let wrenches: Vec<[f64; 6]> = forces.contacts.iter().map(|c| c.wrench).collect();
        let gl = object_wrench(&g, &wrenches);
        let w_force = (gravity_palm_down() - acceleration) * MASS;
        for k in 0..3 {
            assert!(
                (gl[k] + w_force[k]).abs() < 1e-9,
                "{label} force {k}: {}",
                gl[k] + w_force[k]
            );
            assert!(gl[k + 3].abs() < 1e-9, "{label} moment {k}: {}", gl[k + 3]);
        }
        // Joint torques: tau_i = sum_c ((p_c - o_i) x F_c + M_c) . a_i over the contacts whose
        // link the joint moves, from the FK axes (not from any Jacobian code).
        let tau = forces.joint_torques.as_ref().unwrap();
        assert_eq!(tau.len(), model.dof_count());
        for (dof, &tau_dof) in tau.iter().enumerate() {
            let joint = model.dof_joint(DofId(dof));
            let pose = data.hand_from_link[joint.child.0];
            let axis = pose.rotation * joint.kind.axis().unwrap().into_inner();
            let origin = Point3::from(pose.translation.vector);
            let mut expected = 0.0;
            for (hc, w) in g.hand_contacts.iter().zip(&wrenches) {
                if !model.dof_path(hc.link).contains(&DofId(dof)) {
                    continue;
                }
                let r = hc.frame_h.rotation();
                let f_h = r * Vector3::new(w[0], w[1], w[2]);
                let m_h = r * Vector3::new(w[3], w[4], w[5]);
                let p = data.hand_from_link[hc.link.0] * hc.point_link;
                expected += ((p - origin).cross(&f_h) + m_h).dot(&axis);
            }
            assert!(
                (tau_dof - expected).abs() < 1e-9,
                "{label} dof {dof}: {tau_dof} vs {expected}"
            );
        }
        // Actuator torques A^T tau, currents tau_u / k_t, safety factor stall / |tau_u|.
        let tau_u = model
            .coupling()
            .actuator_efforts(&orchard_model::JointVector::from_slice(tau));
        let mut asf = f64::INFINITY;
        for (k, act) in forces.actuators.iter().enumerate() {
            assert_eq!(act.name, model.actuators()[k].name);
            assert!((act.torque - tau_u[k]).abs() < 1e-12);
            let kt = model.actuators()[k].torque_constant.unwrap();
            assert!((act.current.unwrap() - tau_u[k] / kt).abs() < 1e-12);
            assert!(act.torque.abs() <= load_hand.actuators[k].stall_torque * (1.0 + 1e-9));
            if act.torque.abs() > 0.0 {
                asf = asf.min(load_hand.actuators[k].stall_torque / act.torque.abs());
            }
        }
        let reported = forces.actuator_safety_factor.unwrap();
        assert!((reported - asf).abs() <= 1e-9 * asf, "{reported} vs {asf}");
        // Hertz peak pressure p0 = (6 F E*^2 / (pi^3 R^2))^(1/3), 1/R = 1/r_pad + 1/R_fruit.
        for (c, pair) in forces.contacts.iter().zip(&g.hertz) {
            let e_star = pair.unwrap().e_star_pa;
            let r_eff = 1.0 / (1.0 / PAD + 1.0 / RADIUS);
            let p0 = (6.0 * c.normal_force * e_star * e_star
                / (std::f64::consts::PI.powi(3) * r_eff * r_eff))
                .cbrt();
            let h = c.hertz.as_ref().unwrap();
            assert!((h.peak_pressure_pa - p0).abs() < 1e-9 * p0);
        }
    }
    assert!(optimal >= 1);
    let s = a.load_case_summary.as_ref().unwrap();
    assert_eq!(s.upper_bound_feasible.map(|n| n + 1), Some(optimal));
    let static_forces = a
        .force_optimization
        .as_ref()
        .unwrap()
        .forces
        .as_ref()
        .unwrap();
    assert!(static_forces
        .contacts
        .iter()
        .all(|c| c.hertz.is_some_and(|h| h.peak_pressure_pa > 0.0)));
}

/// The patches of the static hold are those of the contacts' own forces (the fixed point),
/// not of the nominal 1 N the grasp was built with: e_n = 3 pi a(f_n) / 16 with the
/// closed-form Hertz radius a(f_n) = (3 f_n R / (4 E*))^(1/3) at each contact.
#[test]
fn static_hold_patches_are_evaluated_at_their_own_normal_force() {
    let model = orchard_hand();
    let g = citrus_pinch(&model);
    let load = ObjectLoad::static_weight(MASS, gravity_palm_down());
    let a = analyze_fingertip_grasp(&g, &load, &FingertipAnalysisOptions::default())
        .unwrap()
        .analysis
        .unwrap();
    let limits = a.contact_limits.as_ref().unwrap();
    assert_eq!(
        limits.status,
        orchard_grasp::analysis::ContactLimitStatus::Settled,
        "{limits:?}"
    );
    println!("patch limits settled after {} solves", limits.iterations);
    let forces = a
        .force_optimization
        .as_ref()
        .unwrap()
        .forces
        .as_ref()
        .unwrap();
    let e_star = g.hertz[0].unwrap().e_star_pa;
    let r_eff = 1.0 / (1.0 / PAD + 1.0 / RADIUS);
    let mut off_nominal = 0;
    for (c, m) in forces.contacts.iter().zip(&limits.models) {
        let f = c.normal_force;
        let a_f = (3.0 * f * r_eff / (4.0 * e_star)).cbrt();
        let ContactModel::Patch { e_n, a, .. } = *m else {
            panic!("{m:?}")
        };
        assert!((a / a_f - 1.0).abs() < 1e-5, "a {a} vs {a_f} at {f} N");
        assert!(
            (e_n / (3.0 * std::f64::consts::PI * a_f / 16.0) - 1.0).abs() < 1e-5,
            "e_n {e_n} at {f} N"
        );
        if (f - 1.0).abs() > 0.1 {
            off_nominal += 1;
        }
    }
    assert!(off_nominal >= 1, "every force is near the nominal 1 N");
}

#[test]
fn sphere_out_of_reach_is_reported_unreachable_and_not_analysed() {
    let model = orchard_hand();
    let sphere = Sphere {
        center_h: Point3::new(0.4, -0.3, 0.0),
        radius: RADIUS,
    };
    let targets = pinch_targets(&PinchLayout::orchard_three_finger()).unwrap();
    let mut opts = FingertipGraspOptions::default();
    opts.ik.extra_starts = 2;
    let g = fingertip_grasp(&model, &sphere, &targets, &opts).unwrap();
    match &g.reach {
        GraspReach::Unreachable {
            fingers,
            worst_residual,
        } => {
            assert_eq!(fingers.len(), 3);
            // The pads are at least 0.5 m - 0.125 m finger - 0.1 m palm offsets away.
            assert!(*worst_residual > 0.2, "{worst_residual}");
        }
        r => panic!("expected unreachable, got {r:?}"),
    }
    for f in &g.fingers {
        assert!(f.gap > 0.1, "{}: gap {}", f.finger, f.gap);
        assert!(((f.contact_point_h - sphere.center_h).norm() - RADIUS).abs() < 1e-12);
    }
    let a = analyze_fingertip_grasp(
        &g,
        &ObjectLoad::static_weight(MASS, gravity_palm_down()),
        &Default::default(),
    )
    .unwrap();
    assert!(!a.reachable && a.analysis.is_none());
}

#[test]
fn pinch_targets_put_the_thumb_opposite_and_the_fingers_on_the_great_circle() {
    let layout = PinchLayout {
        thumb: "thumb".into(),
        fingers: vec!["index".into(), "middle".into(), "ring".into()],
        opposition_h: Vector3::new(2.0, 0.0, 0.0),
        spread_h: Vector3::new(1.0, 0.0, 3.0),
        spread_half_angle: 0.4,
    };
    let t = pinch_targets(&layout).unwrap();
    assert_eq!(t.len(), 4);
    assert!((t[0].direction_h.into_inner() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
    let angles: Vec<f64> = t[1..].iter().map(|x| x.direction_h.x.acos()).collect();
    for (got, want) in angles.iter().zip([0.4, 0.0, 0.4]) {
        assert!((got - want).abs() < 1e-12);
    }
    // On the great circle of x and z, index toward -z, ring toward +z.
    assert!(t[1..].iter().all(|x| x.direction_h.y.abs() < 1e-15));
    assert!(t[1].direction_h.z < 0.0 && t[3].direction_h.z > 0.0);
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let model = orchard_hand();
    let sphere = Sphere {
        center_h: PinchLayout::orchard_sphere_center_h(RADIUS, PAD),
        radius: RADIUS,
    };
    let opts = FingertipGraspOptions::default();
    let target = |finger: &str| FingertipTarget {
        finger: finger.into(),
        direction_h: Unit::new_normalize(Vector3::new(1.0, 0.0, 0.0)),
    };
    let e = fingertip_grasp(&model, &sphere, &[target("pinky")], &opts).unwrap_err();
    assert_eq!(e, PlanningError::UnknownFinger("pinky".into()));
    let e = fingertip_grasp(
        &model,
        &Sphere {
            radius: 0.0,
            ..sphere
        },
        &[target("index")],
        &opts,
    )
    .unwrap_err();
    assert!(e.to_string().contains("sphere.radius"), "{e}");
    let e =
        fingertip_grasp(&model, &sphere, &[target("index"), target("index")], &opts).unwrap_err();
    assert!(e.to_string().contains("listed twice"), "{e}");
    let e = fingertip_grasp(&model, &sphere, &[], &opts).unwrap_err();
    assert!(e.to_string().contains("targets"), "{e}");
    let bad_model = FingertipGraspOptions {
        contact_model: FingertipContactModel::Fixed {
            model: ContactModel::Point { mu: -1.0 },
        },
        ..FingertipGraspOptions::default()
    };
    assert!(matches!(
        fingertip_grasp(&model, &sphere, &[target("index")], &bad_model),
        Err(PlanningError::Contact(_))
    ));
    let mut layout = PinchLayout::orchard_three_finger();
    layout.spread_h = layout.opposition_h * 2.0;
    let e = pinch_targets(&layout).unwrap_err();
    assert!(e.to_string().contains("pinch.spread_h"), "{e}");
    layout = PinchLayout::orchard_three_finger();
    layout.spread_half_angle = 2.0;
    assert!(pinch_targets(&layout)
        .unwrap_err()
        .to_string()
        .contains("spread_half_angle"));
    let g = citrus_pinch(&model);
    let e = analyze_fingertip_grasp(
        &g,
        &ObjectLoad::static_weight(-1.0, gravity_palm_down()),
        &Default::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("load.mass"), "{e}");
}

/// The report serialises (the CLI prints it as JSON), with the hand load as row lists.
#[test]
fn grasp_and_analysis_serialise_to_json() {
    let model = orchard_hand();
    let g = citrus_pinch(&model);
    let v = serde_json::to_value(&g).unwrap();
    let jac = v["hand_load"]["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 18); // three patch contacts x 6 components
    assert_eq!(jac[0].as_array().unwrap().len(), model.dof_count());
    assert_eq!(v["reach"]["status"], "reached");
    let a = analyze_fingertip_grasp(
        &g,
        &ObjectLoad::static_weight(MASS, gravity_palm_down()),
        &Default::default(),
    )
    .unwrap();
    let v = serde_json::to_value(&a).unwrap();
    assert_eq!(v["force_optimization"]["status"]["status"], "optimal");
    // Joint positions are plain arrays, one number per DOF.
    let v = serde_json::to_value(&g).unwrap();
    assert_eq!(
        v["joint_positions"].as_array().unwrap().len(),
        model.dof_count()
    );
}

/// A load case the motors cannot hold is feasible by friction alone (actuator limits off), and
/// the smallest peak actuator load ratio without limits (`MinPeakActuatorLoad`) is the
/// `required_load_ratio` of the diagnosis, above 1. The contact models are kept as built so
/// that the three runs solve the same cones. Prints the per-case summary.
#[test]
fn infeasible_dynamic_cases_fail_only_on_actuator_limits() {
    let model = orchard_hand();
    let g = citrus_pinch(&model);
    let load = ObjectLoad::with_dynamic_test(MASS, gravity_palm_down());
    let with = |objective: GfoObjective, limits: bool| {
        let options = FingertipAnalysisOptions {
            analysis: AnalysisOptions {
                objective,
                enforce_actuator_limits: limits,
                contact_limits: ContactLimits::AsGiven,
                ..AnalysisOptions::default()
            },
        };
        analyze_fingertip_grasp(&g, &load, &options)
            .unwrap()
            .analysis
            .unwrap()
    };
    let limited = with(GfoObjective::MinTotalNormalForce, true);
    let unlimited = with(GfoObjective::MinTotalNormalForce, false);
    let min_peak = with(GfoObjective::MinPeakActuatorLoad, false);
    let (limited, unlimited, min_peak) = (
        solved_cases(&limited),
        solved_cases(&unlimited),
        solved_cases(&min_peak),
    );
    for ((l, u), p) in limited.iter().zip(&unlimited).zip(&min_peak) {
        assert_eq!(u.2.status, GfoStatus::Optimal, "{}", u.0);
        assert_eq!(p.2.status, GfoStatus::Optimal, "{}", p.0);
        let best_ratio = p.2.objective_value.unwrap();
        let f = u.2.forces.as_ref().unwrap();
        println!(
            "{:>14}: {:?}; min-force grip sum f_n {:.3} N, friction sf {:?}, actuator sf {:?}; min peak load ratio {:.3}",
            l.0,
            l.2.status,
            f.total_normal_force,
            f.friction_safety_factor,
            f.actuator_safety_factor,
            best_ratio
        );
        match &l.2.status {
            GfoStatus::Optimal => assert!(best_ratio <= 1.0 + 1e-6, "{}: {best_ratio}", l.0),
            GfoStatus::Infeasible {
                reason:
                    InfeasibilityReason::ActuatorLimits {
                        required_load_ratio,
                        actuators,
                    },
            } => {
                assert!(!actuators.is_empty());
                assert!(*required_load_ratio > 1.0);
                assert!(
                    (required_load_ratio - best_ratio).abs() < 1e-5 * best_ratio,
                    "{required_load_ratio} vs {best_ratio}"
                );
            }
            s => panic!("{}: unexpected {s:?}", l.0),
        }
    }
}

/// The dynamic test as a position-servoed hand meets it, on the small citrus of paper Table 2
/// (38 mm, 40 g; for the 61 mm one the static grip with safety factor 1.5 already exceeds the
/// thumb's motor): the static grip, chosen with a friction safety factor of 1.5, is held
/// through each 1.8 m/s² case; the response balances each case's full wrench, the verdict
/// agrees with the margins, and a case the held grip survives is also feasible for the
/// re-optimised upper bound with no more total normal force.
#[test]
fn held_grip_through_the_dynamic_test_is_balanced_and_bounded_by_the_reoptimised_grip() {
    let model = orchard_hand();
    let radius = 0.019;
    let sphere = Sphere {
        center_h: PinchLayout::orchard_sphere_center_h(radius, PAD),
        radius,
    };
    let targets = pinch_targets(&PinchLayout::orchard_three_finger()).unwrap();
    let g = fingertip_grasp(&model, &sphere, &targets, &FingertipGraspOptions::default()).unwrap();
    assert!(g.is_reached());
    let load = ObjectLoad::with_dynamic_test(0.040, gravity_palm_down());
    let a = analyze_fingertip_grasp(&g, &load, &FingertipAnalysisOptions::default())
        .unwrap()
        .analysis
        .unwrap();
    let held = a.held_grip.as_ref().unwrap();
    assert_eq!(held.friction_safety_factor, 1.5);
    for case in &a.load_cases {
        let r = &case.held_grip;
        println!(
            "{:>14}: held grip {} (least margin {:?} N, peak load ratio {:?}); re-optimised {:?}",
            case.label,
            r.verdict,
            r.least_cone_margin,
            r.peak_actuator_load_ratio,
            case.reoptimised_upper_bound.as_ref().map(|u| &u.status)
        );
        assert!(
            !matches!(r.verdict, HoldVerdict::NotEvaluated { .. }),
            "{}: {}",
            case.label,
            r.verdict
        );
        let least = r.least_cone_margin.unwrap();
        assert_eq!(
            r.verdict == HoldVerdict::Holds,
            least > 0.0 && r.peak_actuator_load_ratio.unwrap() <= 1.0,
            "{}",
            case.label
        );
        let gl = object_wrench(&g, &r.contact_wrenches);
        let w = case.external_wrench;
        for k in 0..6 {
            assert!((gl[k] + w[k]).abs() < 1e-9, "{} {k}", case.label);
        }
        if r.verdict == HoldVerdict::Holds {
            let upper = case
                .reoptimised_upper_bound
                .as_ref()
                .and_then(|u| u.forces.as_ref());
            let total: f64 = r.contact_wrenches.iter().map(|w| w[2]).sum();
            assert!(upper.is_some(), "{}", case.label);
            assert!(upper.unwrap().total_normal_force <= total * (1.0 + 1e-6));
        }
    }
}
