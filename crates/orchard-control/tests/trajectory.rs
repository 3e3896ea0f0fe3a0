//! Gesture trajectories and the servo following them.

mod common;

use orchard_control::{
    ControlError, GesturePhase, GestureSpec, HandServo, PhaseDurations, Quantity, Trajectory,
};
use orchard_model::{ActuatorVector, HandModel};

fn spec(model: &HandModel) -> GestureSpec {
    let n = model.actuator_count();
    let frac = |f: f64| {
        ActuatorVector::from_vec(
            model
                .actuators()
                .iter()
                .map(|a| a.limits.lower + f * (a.limits.upper - a.limits.lower))
                .collect(),
        )
    };
    let mut closed = frac(0.6);
    // One actuator does not move in the close phase: it must not be squeezed.
    closed[2] = frac(0.3)[2];
    GestureSpec {
        start: ActuatorVector::zeros(n),
        open: frac(0.1),
        preshape: frac(0.3),
        closed,
        squeeze_rad: 0.05,
        durations: PhaseDurations {
            open_s: 0.3,
            preshape_s: 0.4,
            close_s: 0.5,
            squeeze_s: 0.2,
            hold_s: 0.6,
        },
    }
}

#[test]
fn gesture_passes_its_poses_at_rest_at_the_phase_boundaries() {
    let model = common::hand();
    let s = spec(&model);
    let traj = Trajectory::gesture(&model, &s).unwrap();
    assert!((traj.duration_s() - 2.0).abs() < 1e-12);
    let phases = traj.phases();
    assert_eq!(
        phases.iter().map(|p| p.phase).collect::<Vec<_>>(),
        [
            GesturePhase::Open,
            GesturePhase::Preshape,
            GesturePhase::Close,
            GesturePhase::Squeeze,
            GesturePhase::Hold
        ]
    );
    for (t, pose) in [
        (0.0, &s.start),
        (0.3, &s.open),
        (0.7, &s.preshape),
        (1.2, &s.closed),
    ] {
        let (p, v) = traj.sample(t);
        for a in 0..14 {
            assert!((p[a] - pose[a]).abs() < 1e-12, "t {t}, actuator {a}");
            assert!(v[a].abs() < 1e-12);
        }
    }
    assert_eq!(traj.phase_at(0.5), Some(GesturePhase::Preshape));
    assert_eq!(traj.phase_at(1.9), Some(GesturePhase::Hold));
    assert_eq!(traj.phase_at(2.5), None);
}

#[test]
fn squeeze_goes_past_the_closed_pose_along_the_closing_direction() {
    let model = common::hand();
    let s = spec(&model);
    let traj = Trajectory::gesture(&model, &s).unwrap();
    let end = traj.end();
    for a in 0..14 {
        let dir = (s.closed[a] - s.preshape[a]).signum();
        let expected = if a == 2 {
            s.closed[a]
        } else {
            s.closed[a] + dir * 0.05
        };
        assert!((end[a] - expected).abs() < 1e-12, "actuator {a}");
        // The hold keeps it.
        assert!((traj.sample(1.5).0[a] - end[a]).abs() < 1e-12);
    }
    // The hold feed-forward ramps in over the squeeze.
    assert_eq!(traj.feedforward_weight(1.1), 0.0);
    assert!((traj.feedforward_weight(1.3) - 0.5).abs() < 1e-12);
    assert_eq!(traj.feedforward_weight(1.5), 1.0);
}

#[test]
fn trajectory_velocity_is_the_derivative_of_its_position() {
    let model = common::hand();
    let traj = Trajectory::gesture(&model, &spec(&model)).unwrap();
    let h = 1e-6;
    for k in 1..400 {
        let t = k as f64 * 0.005;
        let (p1, _) = traj.sample(t + h);
        let (p0, _) = traj.sample(t - h);
        let (_, v) = traj.sample(t);
        for a in 0..14 {
            let fd = (p1[a] - p0[a]) / (2.0 * h);
            assert!(
                (fd - v[a]).abs() < 1e-5,
                "t {t}, actuator {a}: {fd} vs {}",
                v[a]
            );
        }
    }
    // Minimum jerk: mid-segment speed 15/8 du / T (the preshape phase, 0.3 .. 0.7 s).
    let s = spec(&model);
    let (_, v) = traj.sample(0.5);
    for a in 0..14 {
        let want = 1.875 * (s.preshape[a] - s.open[a]) / 0.4;
        assert!((v[a] - want).abs() < 1e-12);
    }
}

#[test]
fn gesture_pose_outside_the_actuator_limits_is_rejected_naming_it() {
    let model = common::hand();
    let mut s = spec(&model);
    let a = model.actuator_id("middle_pip").unwrap().0;
    s.closed[a] = 2.5; // limit 100 deg = 1.745 rad
    match Trajectory::gesture(&model, &s).unwrap_err() {
        ControlError::Argument { element, message } => {
            assert!(
                element.contains("closed") && element.contains("middle_pip"),
                "{element}"
            );
            assert!(message.contains("limits"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn servo_follows_a_gesture_and_holds_the_squeezed_reference() {
    let model = common::hand();
    let mut servo = HandServo::new(&model, &common::params(), 3).unwrap();
    let s = spec(&model);
    let traj = Trajectory::gesture(&model, &s).unwrap();
    let trace = servo
        .follow(&traj, &model.zero_actuators(), 10, |_, _, load| {
            load.as_mut_slice().fill(0.0)
        })
        .unwrap();
    assert!((trace.time_s().last().unwrap() - 2.0).abs() < 0.02);
    let lsb = servo.sensor(0).lsb().unwrap();
    let last = trace.len() - 1;
    for a in 0..14 {
        let r = trace.values(Quantity::Reference, a);
        let y = trace.values(Quantity::Position, a);
        // Tracking along the way within a few degrees ...
        let worst = r
            .iter()
            .zip(y)
            .map(|(r, y)| (r - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.05, "{a}: tracking error {worst} rad");
        // ... and the held reference reached to about the sensor's resolution.
        assert!(
            (y[last] - traj.end()[a]).abs() < 2.0 * lsb,
            "{a}: {} vs {}",
            y[last],
            traj.end()[a]
        );
    }
}

#[test]
fn squeeze_against_a_spring_holds_the_series_spring_torque() {
    // A proportional servo (frictionless, ideal sensor) squeezed by delta past first contact
    // with an object of stiffness k_o: the servo and object springs in series give
    // tau = k_u k_o / (k_u + k_o) delta.
    let model = common::hand();
    let mut servo = HandServo::new(&model, &common::linear_pd(40.0, 1.0, 1e-4), 0).unwrap();
    let mut s = spec(&model);
    s.squeeze_rad = 0.04;
    let traj = Trajectory::gesture(&model, &s).unwrap();
    let contact = s.closed.clone();
    let dir: Vec<f64> = (0..14)
        .map(|a| (s.closed[a] - s.preshape[a]).signum())
        .collect();
    let k_o = 2.0; // N m/rad
    let trace = servo
        .follow(&traj, &model.zero_actuators(), 1, |_, servo, load| {
            let u = servo.positions();
            for a in 0..14 {
                let pen = (u[a] - contact[a]) * dir[a];
                load[a] = if pen > 0.0 { k_o * pen * dir[a] } else { 0.0 };
            }
        })
        .unwrap();
    let k_u = servo.servo_stiffness().actuator_stiffness()[0];
    let last = trace.len() - 1;
    for a in (0..14).filter(|&a| a != 2) {
        let pen = (trace.values(Quantity::Position, a)[last] - contact[a]) * dir[a];
        let tau = k_o * pen;
        let expected = k_u * k_o / (k_u + k_o) * 0.04;
        assert!(
            (tau - expected).abs() < 1e-3 * expected,
            "{a}: {tau} vs {expected}"
        );
        // The motor current carries it: tau / k_t_out.
        let i = trace.values(Quantity::Current, a)[last] * dir[a];
        assert!(
            (i - expected / 0.3).abs() < 1e-3 * expected / 0.3,
            "{a}: {i} A"
        );
    }
}
