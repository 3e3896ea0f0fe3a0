//! Inverse kinematics: analytic (paper eqs. (5)-(6), corrected) and numerical, against forward
//! kinematics, against each other, and on unreachable targets.

#![allow(clippy::needless_range_loop)] // index loops over DOFs read more clearly here
mod common;

use common::*;
use nalgebra::{Isometry3, Point3};
use orchard_kinematics::ik_analytic::*;
use orchard_kinematics::*;
use orchard_model::{ActuatorId, ActuatorVector, FingerRole, HandModel, JointVector, LinkId};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn index_dofs(model: &HandModel, finger: FingerRole) -> Vec<usize> {
    model
        .finger(finger)
        .unwrap()
        .joints
        .iter()
        .map(|j| model.joints()[j.0].dof.unwrap().0)
        .collect()
}

fn tip_in_base(
    model: &HandModel,
    base: &Isometry3<f64>,
    q: &JointVector,
    role: FingerRole,
) -> Point3<f64> {
    let mut data = KinematicsData::new(model);
    forward_kinematics_reference(model, &mut data, q);
    base.inverse()
        * Point3::from(
            data.hand_from(model.finger(role).unwrap().tip_link)
                .translation
                .vector,
        )
}

/// Random actuator positions within the IK bounds.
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
fn geometry_from_finger_reads_table1() {
    let model = orchard_like_hand();
    let (g, base) =
        IndexFingerGeometry::from_finger(&model, model.finger(FingerRole::Index).unwrap()).unwrap();
    assert!((g.a1 - 11.0 * MM).abs() < 1e-15);
    assert!((g.lengths[0] - 42.0 * MM).abs() < 1e-15 && (g.lengths[2] - 30.0 * MM).abs() < 1e-15);
    assert!((g.offset_d - 16.0 * MM).abs() < 1e-15);
    assert!(
        (base.translation.vector - nalgebra::Vector3::new(-3.0, 0.0, -22.0) * MM).norm() < 1e-15
    );
    let g2 = IndexFingerGeometry::from_dh_rows(&table1_rows()).unwrap();
    assert!((g.a1 - g2.a1).abs() < 1e-15 && (g.offset_d - g2.offset_d).abs() < 1e-15);
}

#[test]
fn swing_sign_convention_matches_notes_formula() {
    // docs/paper-notes.md erratum 3: theta_1 = atan2(py, px) + atan2(D, +sqrt(px^2 + py^2 - D^2)), D = 16 mm
    // in this frame (tip at y = -16 mm for theta = 0).
    let g = IndexFingerGeometry::from_dh_rows(&table1_rows()).unwrap();
    let theta = [0.25, 0.4, 0.6, 0.3];
    let p = g.tip_position(theta);
    let d = 16.0 * MM;
    let expect = p.y.atan2(p.x) + d.atan2((p.x * p.x + p.y * p.y - d * d).sqrt());
    assert!((expect - 0.25).abs() < 1e-14);
    let rep = index_finger_ik(&g, &p, 1.3, None).unwrap();
    let fwd = rep
        .solutions
        .iter()
        .find(|s| s.swing == SwingBranch::Forward)
        .unwrap();
    assert!((fwd.theta[0] - expect).abs() < 1e-14);
    // Eq. (5): -s1 px + c1 py = -D.
    let (s1, c1) = fwd.theta[0].sin_cos();
    assert!((-s1 * p.x + c1 * p.y + d).abs() < 1e-15);
}

#[test]
fn closed_form_tip_matches_model_fk() {
    let model = orchard_like_hand();
    let finger = model.finger(FingerRole::Index).unwrap();
    let (g, base) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
    let dofs = index_dofs(&model, FingerRole::Index);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..50 {
        let q = random_q(&model, &mut rng);
        let theta = [q[dofs[0]], q[dofs[1]], q[dofs[2]], q[dofs[3]]];
        let p = tip_in_base(&model, &base, &q, FingerRole::Index);
        assert!((g.tip_position(theta) - p).norm() < 1e-15);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn analytic_ik_round_trips_through_fk(seed in any::<u64>()) {
        let model = orchard_like_hand();
        let finger = model.finger(FingerRole::Index).unwrap();
        let (g, base) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
        let dofs = index_dofs(&model, FingerRole::Index);
        let q = random_q(&model, &mut ChaCha8Rng::seed_from_u64(seed));
        let theta = [q[dofs[0]], q[dofs[1]], q[dofs[2]], q[dofs[3]]];
        let target = tip_in_base(&model, &base, &q, FingerRole::Index);
        let limits: [orchard_model::JointLimits; 4] = std::array::from_fn(|k| model.joint_limits()[dofs[k]]);
        let rep = index_finger_ik(&g, &target, theta[1] + theta[2] + theta[3], Some(&limits)).unwrap();
        prop_assert_eq!(rep.status, AnalyticIkStatus::Solved);
        // Every branch reaches the target through the model's FK ...
        for s in &rep.solutions {
            let mut qs = q.clone();
            for k in 0..4 { qs[dofs[k]] = s.theta[k]; }
            let p = tip_in_base(&model, &base, &qs, FingerRole::Index);
            prop_assert!((p - target).norm() < 1e-12, "branch {:?}/{:?} misses by {:e}", s.swing, s.elbow, (p - target).norm());
            // The pitch is honoured (angles are wrapped, so modulo 2 pi).
            let dp = s.theta[1] + s.theta[2] + s.theta[3] - (theta[1] + theta[2] + theta[3]);
            let two_pi = 2.0 * std::f64::consts::PI;
            prop_assert!(((dp + 0.5 * two_pi).rem_euclid(two_pi) - 0.5 * two_pi).abs() < 1e-9);
        }
        // ... and one of them is the configuration we started from, flagged within limits.
        let orig = rep.solutions.iter().find(|s| (0..4).all(|k| (s.theta[k] - theta[k]).abs() < 1e-7));
        prop_assert!(orig.is_some(), "original configuration not among {:?}", rep.solutions);
        prop_assert!(orig.unwrap().within_limits);
    }

    #[test]
    fn numerical_ik_round_trips_through_fk(seed in any::<u64>()) {
        let model = orchard_like_hand();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let u_true = random_u(&model, &mut rng);
        let mut data = KinematicsData::new(&model);
        forward_kinematics_actuators(&model, &mut data, &u_true);
        let role = [FingerRole::Index, FingerRole::Middle, FingerRole::Ring, FingerRole::Thumb][(seed % 4) as usize];
        let tip = model.finger(role).unwrap().tip_link;
        let target_h = Point3::from(data.hand_from(tip).translation.vector);
        let task = IkTask::Position { link: tip, point: Point3::origin(), target_h };
        let rep = solve_ik(&model, &mut data, &[task], &model.zero_actuators(), &IkOptions::default()).unwrap();
        prop_assert_eq!(rep.status, IkStatus::Converged);
        prop_assert!(model.within_limits(&rep.joint_positions, 1e-12));
        // FK of the reported solution reaches the target.
        forward_kinematics(&model, &mut data, &rep.joint_positions);
        prop_assert!((Point3::from(data.hand_from(tip).translation.vector) - target_h).norm() < 1e-7);
        prop_assert_eq!(&rep.joint_positions, &model.joints_from_actuators(&rep.actuator_positions));
    }
}

#[test]
fn analytic_and_numerical_ik_agree_on_target_and_pitch() {
    // The pitch fixes the distal phalanx direction; numerically, pin the distal joint centre W
    // (origin of the distal link) as a second task. Both solvers must then land on the same joints.
    let model = orchard_like_hand();
    let finger = model.finger(FingerRole::Index).unwrap();
    let (g, base) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
    let dofs = index_dofs(&model, FingerRole::Index);
    let distal = model.link_id("index_dist").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let limits: [orchard_model::JointLimits; 4] =
        std::array::from_fn(|k| model.joint_limits()[dofs[k]]);
    let free: Vec<ActuatorId> = [
        "swing_ir",
        "index_prox_motor",
        "index_mid_motor",
        "index_dist_motor",
    ]
    .iter()
    .map(|n| model.actuator_id(n).unwrap())
    .collect();
    for _ in 0..10 {
        let target_base = Point3::new(
            rng.random_range(0.07..0.11),
            rng.random_range(-0.04..0.0),
            rng.random_range(0.01..0.06),
        );
        let pitch = rng.random_range(0.6..1.6);
        let rep = index_finger_ik(&g, &target_base, pitch, Some(&limits)).unwrap();
        let Some(sol) = rep.solutions.iter().find(|s| s.within_limits) else {
            continue;
        };
        // W in the base frame from the analytic solution.
        let mut q = model.zero_joints();
        for k in 0..4 {
            q[dofs[k]] = sol.theta[k];
        }
        let mut data = KinematicsData::new(&model);
        forward_kinematics(&model, &mut data, &q);
        let w_h = Point3::from(data.hand_from(distal).translation.vector);
        let tip_h = base * target_base;
        assert!(
            (Point3::from(data.hand_from(finger.tip_link).translation.vector) - tip_h).norm()
                < 1e-12
        );
        let tasks = [
            IkTask::Position {
                link: finger.tip_link,
                point: Point3::origin(),
                target_h: tip_h,
            },
            IkTask::Position {
                link: distal,
                point: Point3::origin(),
                target_h: w_h,
            },
        ];
        let opts = IkOptions {
            free_actuators: Some(free.clone()),
            ..Default::default()
        };
        let num = solve_ik(&model, &mut data, &tasks, &model.zero_actuators(), &opts).unwrap();
        assert_eq!(num.status, IkStatus::Converged);
        assert!((num.tasks[0].point_h - tip_h).norm() < 1e-7);
        for k in 0..4 {
            assert!(
                (num.joint_positions[dofs[k]] - sol.theta[k]).abs() < 1e-5,
                "joint {k}: {} vs {}",
                num.joint_positions[dofs[k]],
                sol.theta[k]
            );
        }
    }
}

#[test]
fn unreachable_point_200mm_along_the_finger_reports_distance_to_workspace() {
    // Target 200 mm from the index base along its x axis. The farthest reach is the straight
    // finger, whose tip sweeps a circle of radius sqrt(125^2 + 16^2) mm about the swing axis; the
    // swing needed, atan(16/125) = 7.3 deg, is within +-20 deg. So the nearest reachable point is
    // at distance 200 - sqrt(125^2 + 16^2) = 73.98 mm.
    let model = orchard_like_hand();
    let finger = model.finger(FingerRole::Index).unwrap();
    let base = Isometry3::translation(-3.0 * MM, 0.0, -22.0 * MM);
    let target_h = base * Point3::new(200.0 * MM, 0.0, 0.0);
    let mut data = KinematicsData::new(&model);
    let rep = solve_position(&model, &mut data, finger.tip_link, target_h);
    let expect = 200.0 * MM - (125.0f64.powi(2) + 16.0f64.powi(2)).sqrt() * MM;
    match rep.status {
        IkStatus::Unreachable { residual } => {
            assert!((residual - expect).abs() < 1e-6, "{residual} vs {expect}")
        }
        s => panic!("expected Unreachable, got {s:?}"),
    }
    assert!((rep.tasks[0].residual - expect).abs() < 1e-6);
    // Unreachable: every start was tried (the seed plus the default 8 quasi-random starts).
    assert_eq!(rep.starts_used, 1 + IkOptions::default().extra_starts);
    // The nearest point lies on the line from the base to the target, at the full reach.
    let reached = base.inverse() * rep.tasks[0].point_h;
    assert!((reached.coords.norm() - (200.0 * MM - expect)).abs() < 1e-6);
    assert!(
        reached.y.abs() < 1e-5 && reached.z.abs() < 1e-5,
        "{reached}"
    );
    assert!(model.within_limits(&rep.joint_positions, 1e-12));
}

#[test]
fn coincide_task_brings_two_fingers_together_and_keeps_coupling() {
    // Build a reachable coincidence: at a random configuration, take the index tip and express it
    // in the middle fingertip frame; from zero, IK must make the two points meet again.
    let model = orchard_like_hand();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut data = KinematicsData::new(&model);
    for _ in 0..5 {
        let u = random_u(&model, &mut rng);
        forward_kinematics_actuators(&model, &mut data, &u);
        let a = model.finger(FingerRole::Index).unwrap().tip_link;
        let b = model.finger(FingerRole::Middle).unwrap().tip_link;
        let pa = Point3::from(data.hand_from(a).translation.vector);
        let point_b = data.hand_from(b).inverse() * pa;
        let task = IkTask::Coincide {
            link_a: a,
            point_a: Point3::origin(),
            link_b: b,
            point_b,
        };
        let rep = solve_ik(
            &model,
            &mut data,
            &[task],
            &model.zero_actuators(),
            &IkOptions::default(),
        )
        .unwrap();
        assert_eq!(rep.status, IkStatus::Converged);
        assert!((rep.tasks[0].point_h - rep.tasks[0].other_point_h.unwrap()).norm() < 1e-7);
        let iq = &rep.joint_positions;
        assert_eq!(
            iq[model.dof_id("index_swing").unwrap().0],
            -iq[model.dof_id("ring_swing").unwrap().0]
        );
        assert!(model.within_limits(iq, 1e-12));
    }
}

#[test]
fn actuators_outside_the_free_subset_stay_at_the_seed() {
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    let mut seed = model.zero_actuators();
    for i in 0..seed.len() {
        seed[i] = 0.1;
    }
    let middle: Vec<ActuatorId> = ["middle_prox_motor", "middle_mid_motor", "middle_dist_motor"]
        .iter()
        .map(|n| model.actuator_id(n).unwrap())
        .collect();
    let tip = model.finger(FingerRole::Middle).unwrap().tip_link;
    let task = IkTask::Position {
        link: tip,
        point: Point3::origin(),
        target_h: Point3::new(0.09, -0.06, 0.0),
    };
    let opts = IkOptions {
        free_actuators: Some(middle.clone()),
        ..Default::default()
    };
    let rep = solve_ik(&model, &mut data, &[task], &seed, &opts).unwrap();
    for i in 0..seed.len() {
        if !middle.contains(&ActuatorId(i)) {
            assert_eq!(rep.actuator_positions[i], 0.1, "actuator {i} moved");
        }
    }
    assert!(matches!(
        rep.status,
        IkStatus::Converged | IkStatus::Unreachable { .. }
    ));
}

#[test]
fn limits_are_honoured_when_the_target_needs_overflexion() {
    // A target behind the palm side needs more than the joint ranges allow.
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    let tip = model.finger(FingerRole::Middle).unwrap().tip_link;
    let rep = solve_position(&model, &mut data, tip, Point3::new(-0.05, -0.01, 0.0));
    assert!(matches!(rep.status, IkStatus::Unreachable { .. }));
    assert!(model.within_limits(&rep.joint_positions, 0.0));
}

#[test]
fn bad_ik_input_is_an_error() {
    let model = orchard_like_hand();
    let mut data = KinematicsData::new(&model);
    let ok = IkTask::Position {
        link: LinkId(1),
        point: Point3::origin(),
        target_h: Point3::new(0.1, 0.0, 0.0),
    };
    let o = IkOptions::default();
    let z = model.zero_actuators();
    let e = |t: IkTask, s: &ActuatorVector, o: &IkOptions| {
        solve_ik(&model, &mut KinematicsData::new(&model), &[t], s, o).unwrap_err()
    };
    assert!(matches!(
        e(
            IkTask::Position {
                link: LinkId(99),
                point: Point3::origin(),
                target_h: Point3::new(0.1, 0.0, 0.0)
            },
            &z,
            &o
        ),
        KinematicsError::UnknownLink { .. }
    ));
    assert!(matches!(
        e(
            IkTask::Position {
                link: LinkId(1),
                point: Point3::origin(),
                target_h: Point3::new(f64::NAN, 0.0, 0.0)
            },
            &z,
            &o
        ),
        KinematicsError::NonFinite { .. }
    ));
    assert!(matches!(
        e(ok, &ActuatorVector::zeros(3), &o),
        KinematicsError::WrongLength { .. }
    ));
    let bad_free = IkOptions {
        free_actuators: Some(vec![ActuatorId(40)]),
        ..Default::default()
    };
    assert!(matches!(
        e(ok, &z, &bad_free),
        KinematicsError::UnknownActuator { .. }
    ));
    assert!(matches!(
        solve_ik(&model, &mut data, &[], &z, &o),
        Err(KinematicsError::InvalidArgument { .. })
    ));
    let g = IndexFingerGeometry::from_dh_rows(&table1_rows()).unwrap();
    assert!(matches!(
        index_finger_ik(&g, &Point3::new(0.1, f64::INFINITY, 0.0), 0.0, None),
        Err(KinematicsError::NonFinite { .. })
    ));
}

#[test]
fn analytic_ik_rejects_fingers_that_are_not_table1_chains() {
    let model = orchard_like_hand();
    // The middle finger has no swing joint: three movable joints.
    let middle = model.finger(FingerRole::Middle).unwrap();
    assert!(matches!(
        IndexFingerGeometry::from_finger(&model, middle),
        Err(KinematicsError::Unsupported { .. })
    ));
    let mut rows = table1_rows();
    rows[3].alpha = 0.2; // non-parallel flexion axes
    assert!(matches!(
        IndexFingerGeometry::from_dh_rows(&rows),
        Err(KinematicsError::Unsupported { .. })
    ));
}

#[test]
fn target_inside_the_swing_cylinder_has_no_swing_solution() {
    // |(px, py)| < D = 16 mm: eq. (5) has no root.
    let g = IndexFingerGeometry::from_dh_rows(&table1_rows()).unwrap();
    let rep = index_finger_ik(&g, &Point3::new(0.005, 0.005, 0.08), 1.0, None).unwrap();
    assert!(rep.solutions.is_empty());
    match rep.status {
        AnalyticIkStatus::InsideSwingCylinder { distance_to_axis } => {
            assert!((distance_to_axis - 0.005 * 2f64.sqrt()).abs() < 1e-15)
        }
        s => panic!("{s:?}"),
    }
    // Far beyond the reach: every pitch fails on the 2R step.
    let far = index_finger_ik(&g, &Point3::new(0.3, 0.0, 0.0), 0.0, None).unwrap();
    assert_eq!(far.status, AnalyticIkStatus::PitchUnreachable);
}

#[test]
fn regression_analytic_angles_are_wrapped_so_pitch_holds_modulo_two_pi() {
    // theta_2 near the +pi wrap: the returned angles are wrapped into (-pi, pi], so their sum may
    // differ from the requested pitch by 2 pi while the tip is the same.
    let g = IndexFingerGeometry::from_dh_rows(&table1_rows()).unwrap();
    let theta = [0.1, 2.9, 0.4, 0.3];
    let pitch = theta[1] + theta[2] + theta[3];
    let target = g.tip_position(theta);
    let rep = index_finger_ik(&g, &target, pitch, None).unwrap();
    assert!(!rep.solutions.is_empty());
    for s in &rep.solutions {
        assert!(s
            .theta
            .iter()
            .all(|t| *t > -std::f64::consts::PI && *t <= std::f64::consts::PI));
        assert!((g.tip_position(s.theta) - target).norm() < 1e-14);
        let d = s.theta[1] + s.theta[2] + s.theta[3] - pitch;
        let two_pi = 2.0 * std::f64::consts::PI;
        assert!((d / two_pi - (d / two_pi).round()).abs() < 1e-12);
    }
}
