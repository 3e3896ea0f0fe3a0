//! The servo stiffness that follows from the gains, against simulated static deflections, and
//! its map to the joints through the coupling.

mod common;

use nalgebra::{DMatrix, DVector};
use orchard_control::HandServo;
use orchard_model::{ActuatorVector, JointVector};

/// Proportional-only servos on a frictionless plant with an ideal sensor.
fn p_servo(kp: f64) -> HandServo {
    HandServo::new(&common::hand(), &common::linear_pd(kp, 1.0, 1e-4), 0).unwrap()
}

/// Holds `u` under the actuator loads until at rest; returns the deflections `u_final - u`.
fn static_deflection(
    servo: &mut HandServo,
    u: &ActuatorVector,
    load: &ActuatorVector,
) -> ActuatorVector {
    servo.reset(u).unwrap();
    let zero = ActuatorVector::zeros(u.len());
    for _ in 0..3000 {
        servo.step(u, &zero, load);
    }
    let w = servo
        .velocities()
        .as_slice()
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    assert!(w < 1e-9, "not at rest: {w} rad/s");
    ActuatorVector::from_vec(
        servo
            .positions()
            .as_slice()
            .iter()
            .zip(u.as_slice())
            .map(|(p, r)| p - r)
            .collect(),
    )
}

#[test]
fn servo_stiffness_is_the_simulated_load_per_deflection() {
    let model = common::hand();
    for kp in [20.0, 40.0, 100.0] {
        let mut servo = p_servo(kp);
        let k = servo.servo_stiffness();
        let u = common::mid_range(&model);
        let load = ActuatorVector::from_vec((0..14).map(|a| 0.01 + 0.002 * a as f64).collect());
        let du = static_deflection(&mut servo, &u, &load);
        for a in 0..14 {
            // Kp k_t_out / R, with the model's 0.3 N m/A and the file's 12 ohm.
            assert!((k.actuator_stiffness()[a] - kp * 0.3 / 12.0).abs() < 1e-12);
            // The load pushes the output back: du = -load / k.
            let measured = -load[a] / du[a];
            assert!(
                (measured - k.actuator_stiffness()[a]).abs() < 1e-6 * measured,
                "{a}: {measured}"
            );
            assert_eq!(
                servo.controller(a).servo_stiffness(),
                k.actuator_stiffness()[a]
            );
        }
    }
}

#[test]
fn joint_compliance_predicts_the_simulated_joint_deflections_of_the_coupled_hand() {
    let model = common::hand();
    let mut servo = p_servo(40.0);
    let k = servo.servo_stiffness();
    let n = model.dof_count();
    // Joint torques (N m) on both swing joints, a flexion joint of each finger and the thumb.
    let mut tau_q = JointVector::zeros(n);
    for (joint, t) in [
        ("index_swing", -0.02),
        ("ring_swing", 0.05),
        ("index_mcp", 0.03),
        ("middle_pip", -0.01),
        ("thumb_swing", 0.04),
    ] {
        tau_q[model.dof_id(joint).unwrap().0] = t;
    }
    let u = common::mid_range(&model);
    let q0 = servo.coupling().joint_positions(&u);
    // A joint torque is the torque the joint must exert: the actuators carry A^T tau_q.
    let load = servo.load_from_joint_torques(&tau_q);
    static_deflection(&mut servo, &u, &load);
    let dq: Vec<f64> = (0..n).map(|i| servo.joint_positions()[i] - q0[i]).collect();
    // The joints yield against the torques they exert: dq = -C_q tau_q.
    let predicted = k.joint_deflection(&tau_q);
    for i in 0..n {
        assert!(
            (dq[i] + predicted[i]).abs() < 1e-8,
            "dof {i}: {} vs {}",
            dq[i],
            -predicted[i]
        );
    }
    // The two swings, loaded unequally, still move as the coupling says: dq_ring = -dq_index,
    // each by (0.02 + 0.05) / k_u.
    let (i, r) = (
        model.dof_id("index_swing").unwrap().0,
        model.dof_id("ring_swing").unwrap().0,
    );
    let ku = k.actuator_stiffness()[0];
    assert!((dq[r] + 0.07 / ku).abs() < 1e-8 && (dq[i] - 0.07 / ku).abs() < 1e-8);
}

#[test]
fn coupled_swing_compliance_blocks_symmetric_motion_and_pinv_is_the_stiffness_on_allowed_motions() {
    let model = common::hand();
    let k = p_servo(40.0).servo_stiffness();
    let c = k.joint_compliance();
    let n = model.dof_count();
    let (i, r) = (
        model.dof_id("index_swing").unwrap().0,
        model.dof_id("ring_swing").unwrap().0,
    );
    let ku = k.actuator_stiffness()[0];
    // 2 x 2 block (1 / k_u) [[1, -1], [-1, 1]].
    assert!((c[(i, i)] - 1.0 / ku).abs() < 1e-12 && (c[(r, r)] - 1.0 / ku).abs() < 1e-12);
    assert!((c[(i, r)] + 1.0 / ku).abs() < 1e-12);
    // Equal torques on both swings (ratios -1 and +1) cancel at the actuator: no motion.
    let mut sym = DVector::zeros(n);
    sym[i] = 1.0;
    sym[r] = 1.0;
    assert!((&c * &sym).norm() < 1e-12);
    // Opposite unit torques add at the actuator (tau_u = 2): tau . dq = 4 / k_u, where two
    // independent joint springs k_u would give 2 / k_u.
    let mut anti = DVector::zeros(n);
    anti[i] = -1.0;
    anti[r] = 1.0;
    assert!((anti.dot(&(&c * &anti)) - 4.0 / ku).abs() < 1e-12);
    // Uncoupled joints: r^2 / k_u on the diagonal, nothing off it.
    let mcp = model.dof_id("thumb_mcp").unwrap().0;
    assert!((c[(mcp, mcp)] - 1.0 / ku).abs() < 1e-12);
    assert_eq!(c.row(mcp).iter().filter(|x| **x != 0.0).count(), 1);
    // K_q = pinv(C_q): C K C = C and K C K = K, and C has rank 14 of 15.
    let kq = k.joint_stiffness_matrix();
    assert!((&c * &kq * &c - &c).norm() < 1e-9 * c.norm());
    assert!((&kq * &c * &kq - &kq).norm() < 1e-9 * kq.norm());
    let rank = c
        .clone()
        .svd(false, false)
        .singular_values
        .iter()
        .filter(|s| **s > 1e-9)
        .count();
    assert_eq!(rank, model.actuator_count());
    // For motions the coupling allows, dq = A du, the joint torque is K_q dq = A^+T K_u du.
    let a: DMatrix<f64> = model.coupling().matrix();
    let du = DVector::from_fn(14, |j, _| 0.01 * (j as f64 + 1.0));
    let tau = &kq * (&a * &du);
    let tau_u = a.transpose() * tau;
    for j in 0..14 {
        assert!((tau_u[j] - k.actuator_stiffness()[j] * du[j]).abs() < 1e-12);
    }
    // The uncoupled diagonal stiffness is k_u for every joint (ratios +-1 here).
    assert!(k
        .joint_stiffness_uncoupled()
        .as_slice()
        .iter()
        .all(|x| (x - ku).abs() < 1e-9));
}

#[test]
fn integral_removes_a_load_error_with_the_time_constant_kp_over_ki() {
    // PI on the frictionless plant: a load step first deflects by tau / k_u, then the integral
    // pulls the error back as exp(-t / T_i), T_i = Kp / Ki (the slow closed-loop pole, here
    // 10 times slower than the loop; the first-order estimate is good to about 10 %).
    let model = common::hand();
    let mut p = common::linear_pd(40.0, 1.0, 1e-4);
    p.defaults.pid.ki_v_per_rad_s = 40.0; // T_i = 1 s
    let mut servo = HandServo::new(&model, &p, 0).unwrap();
    let ti = servo.servo_stiffness().integral_time_constant()[0];
    assert!((ti - 1.0).abs() < 1e-12);
    let u = common::mid_range(&model);
    servo.reset(&u).unwrap();
    let load = common::constant(&model, 0.01); // 0.01 rad deflection, within the integral band
    let zero = model.zero_actuators();
    let error_at = |seconds: f64, servo: &mut HandServo| {
        while servo.time_s() < seconds - 1e-9 {
            servo.step(&u, &zero, &load);
        }
        u[3] - servo.positions()[3]
    };
    let e0 = 0.01 / servo.servo_stiffness().actuator_stiffness()[3];
    let e1 = error_at(1.0, &mut servo);
    let e2 = error_at(2.0, &mut servo);
    assert!(
        (e1 / e0 - (-1.0f64).exp()).abs() < 0.1 * (-1.0f64).exp(),
        "{e1} of {e0}"
    );
    assert!(
        (e2 / e0 - (-2.0f64).exp()).abs() < 0.2 * (-2.0f64).exp(),
        "{e2} of {e0}"
    );
    // Its authority is k_t_out I_max / R.
    assert!(
        (servo.servo_stiffness().integral_torque_authority()[3] - 0.3 * 1.0 / 12.0).abs() < 1e-12
    );
}
