//! The closed loop of every actuator: currents under load, the coupled swing, the driver's
//! limits, the sensor's quantisation in the steady state, determinism.

mod common;

use orchard_control::{HandServo, Quantity};
use orchard_model::{ActuatorVector, JointVector};

const KT_OUT: f64 = 0.3; // model file: torque_constant_nm_per_a
const I0: f64 = 0.04; // data/control.toml: no_load_current_a

/// Drives every actuator along a constant-speed ramp `u0 + w t` against `load` and returns
/// the mean current of each actuator over the last `window` seconds.
fn ramp_currents(
    servo: &mut HandServo,
    u0: &ActuatorVector,
    w: f64,
    load: &ActuatorVector,
    seconds: f64,
) -> Vec<f64> {
    servo.reset(u0).unwrap();
    let steps = servo.steps_in(seconds).unwrap();
    let trace = servo
        .simulate(steps, 1, |t, _, inp| {
            for a in 0..u0.len() {
                inp.reference[a] = u0[a] + w * t;
                inp.reference_velocity[a] = w;
            }
            inp.load_torque = load.clone();
        })
        .unwrap();
    let tail = trace.len() - trace.len() / 5;
    (0..u0.len())
        .map(|a| {
            let i = &trace.values(Quantity::Current, a)[tail..];
            let v = &trace.values(Quantity::Velocity, a)[tail..];
            // The ramp is tracked at its speed (so friction is sliding friction).
            assert!(
                v.iter().all(|x| (x - w).abs() < 0.05 * w.abs()),
                "actuator {a} does not track the ramp"
            );
            i.iter().sum::<f64>() / i.len() as f64
        })
        .collect()
}

#[test]
fn steady_current_under_a_constant_load_is_load_over_kt_plus_the_no_load_current() {
    let model = common::hand();
    let mut servo = HandServo::new(&model, &common::ideal_sensor(), 0).unwrap();
    let u0 = common::mid_range(&model);
    let n = model.actuator_count();
    // Different loads per actuator, 0.02 .. 0.09 N m.
    let load = ActuatorVector::from_vec((0..n).map(|a| 0.02 + 0.005 * a as f64).collect());
    // Moving against the load (0.2 rad/s for 0.8 s): i = tau / k_t_out + I0.
    let up = ramp_currents(&mut servo, &u0, 0.2, &load, 0.8);
    // Moving with it (friction now opposes the other way): i = tau / k_t_out - I0.
    let down = ramp_currents(&mut servo, &u0, -0.2, &load, 0.8);
    for a in 0..n {
        let base = load[a] / KT_OUT;
        assert!(
            (up[a] - (base + I0)).abs() < 1e-4,
            "{a}: {} vs {}",
            up[a],
            base + I0
        );
        assert!(
            (down[a] - (base - I0)).abs() < 1e-4,
            "{a}: {} vs {}",
            down[a],
            base - I0
        );
    }
}

#[test]
fn held_current_lies_within_the_friction_band_around_load_over_kt() {
    let model = common::hand();
    let mut servo = HandServo::new(&model, &common::ideal_sensor(), 0).unwrap();
    let u = common::mid_range(&model);
    servo.reset(&u).unwrap();
    let load = common::constant(&model, 0.06);
    let zero = model.zero_actuators();
    for _ in 0..3000 {
        servo.step(&u, &zero, &load);
    }
    for (a, i) in servo.currents().as_slice().iter().enumerate() {
        assert!((i - 0.06 / KT_OUT).abs() <= I0 + 1e-9, "{a}: {i} A");
    }
    let w = servo
        .velocities()
        .as_slice()
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    assert!(w < 1e-9, "{w} rad/s");
}

#[test]
fn coupled_swing_current_carries_both_fingers_swing_torques() {
    let model = common::hand();
    let mut servo = HandServo::new(&model, &common::ideal_sensor(), 0).unwrap();
    let swing = model.actuator_id("index_ring_swing").unwrap().0;
    let index = model.dof_id("index_swing").unwrap().0;
    let ring = model.dof_id("ring_swing").unwrap().0;
    let u0 = common::mid_range(&model);
    let current_for = |servo: &mut HandServo, ti: f64, tr: f64| {
        let mut tau_q = JointVector::zeros(model.dof_count());
        tau_q[index] = ti;
        tau_q[ring] = tr;
        let load = servo.load_from_joint_torques(&tau_q);
        ramp_currents(servo, &u0, 0.2, &load, 0.8)[swing]
    };
    // index_swing = -u, ring_swing = +u (model file): a torque resisting the index finger's
    // opening (negative joint torque needed: -0.03 N m) and one resisting the ring finger's
    // (+0.04 N m) both load the shared motor, tau_u = (-1)(-0.03) + (1)(0.04) = 0.07 N m.
    let both = current_for(&mut servo, -0.03, 0.04);
    let index_only = current_for(&mut servo, -0.03, 0.0);
    let ring_only = current_for(&mut servo, 0.0, 0.04);
    assert!((both - (0.07 / KT_OUT + I0)).abs() < 1e-4, "{both}");
    assert!(
        (index_only - (0.03 / KT_OUT + I0)).abs() < 1e-4,
        "{index_only}"
    );
    assert!(
        (ring_only - (0.04 / KT_OUT + I0)).abs() < 1e-4,
        "{ring_only}"
    );
    // The load moves both swing joints: they open by the same angle.
    let q = servo.joint_positions();
    assert!((q[index] + q[ring]).abs() < 1e-12);
}

/// Holds references offset by fractions of an LSB (no noise, `bits`-bit ADC) and returns the
/// largest |position - reference| of each actuator over the last second, in LSB.
fn quantised_hold_errors(bits: u32, ki: f64) -> Vec<f64> {
    let model = common::hand();
    let mut p = common::params();
    p.defaults.sensor.noise_std_rad = 0.0;
    p.defaults.sensor.adc_bits = Some(bits);
    p.defaults.pid.ki_v_per_rad_s = ki;
    // The claims below are about the integral itself, without the deadband that stops it near
    // the reference.
    p.defaults.pid.integral_deadband_rad = 0.0;
    let mut servo = HandServo::new(&model, &p, 0).unwrap();
    let lsb = servo.sensor(0).lsb().unwrap();
    let n = model.actuator_count();
    let start = common::constant(&model, 0.3);
    let target =
        ActuatorVector::from_vec((0..n).map(|a| 0.35 + lsb * a as f64 / n as f64).collect());
    servo.reset(&start).unwrap();
    let trace = servo
        .simulate(5000, 1, |_, _, inp| inp.reference.clone_from(&target))
        .unwrap();
    (0..n)
        .map(|a| {
            trace.values(Quantity::Position, a)[4000..]
                .iter()
                .map(|y| (y - target[a]).abs() / lsb)
                .fold(0.0, f64::max)
        })
        .collect()
}

#[test]
fn quantisation_bounds_the_steady_state_error_by_half_an_lsb_with_integral_action() {
    // With the integral, the loop settles where the reading toggles between the two ADC levels
    // around the reference: the true position is within LSB/2 of it (plus the small motion of
    // the toggling), however fine the ADC.
    for bits in [10, 14] {
        let e = quantised_hold_errors(bits, 160.0);
        let worst = e.iter().copied().fold(0.0, f64::max);
        assert!(worst <= 0.55, "{bits} bits: {e:?}");
        // ...and the quantisation is visible: references between levels are not reached.
        assert!(worst >= 0.25, "{bits} bits: {e:?}");
    }
}

#[test]
fn proportional_only_error_is_bounded_by_the_friction_band_plus_half_an_lsb() {
    // Without the integral, friction can stop the output anywhere the proportional voltage
    // cannot break it away: |y_read - r| <= R I0 / Kp, and the reading is within LSB/2.
    for bits in [10u32, 14] {
        let lsb = 333.3f64.to_radians() / f64::from(1u32 << bits);
        let band = 12.0 * I0 / 40.0 / lsb;
        let e = quantised_hold_errors(bits, 0.0);
        let worst = e.iter().copied().fold(0.0, f64::max);
        assert!(
            worst <= band + 0.5 + 1e-9,
            "{bits} bits: {worst} > {band} + 0.5"
        );
        // The step stops at the near edge of the band.
        assert!(worst >= 0.8 * band, "{bits} bits: {worst} vs band {band}");
    }
}

#[test]
fn feedforward_of_the_load_torque_removes_the_proportional_error() {
    let model = common::hand();
    let mut p = common::linear_pd(40.0, 1.0, 1e-4);
    p.defaults.pid.friction_compensation = false;
    let mut servo = HandServo::new(&model, &p, 0).unwrap();
    let u = common::mid_range(&model);
    servo.reset(&u).unwrap();
    let load = common::constant(&model, 0.05);
    let zero = model.zero_actuators();
    for _ in 0..2000 {
        servo.step(&u, &load, &load);
    }
    let e_ff = (0..14)
        .map(|a| (servo.positions()[a] - u[a]).abs())
        .fold(0.0, f64::max);
    servo.reset(&u).unwrap();
    for _ in 0..2000 {
        servo.step(&u, &zero, &load);
    }
    // Without feed-forward the proportional servo yields tau / k = 0.05 rad.
    for a in 0..14 {
        assert!((u[a] - servo.positions()[a] - 0.05).abs() < 1e-6);
    }
    assert!(e_ff < 1e-9, "{e_ff}");
}

#[test]
fn driver_saturates_the_voltage_and_caps_the_current() {
    let model = common::hand();
    let mut p = common::ideal_sensor();
    p.defaults.driver.current_limit_a = Some(0.2);
    let mut servo = HandServo::new(&model, &p, 0).unwrap();
    let u0 = common::mid_range(&model);
    servo.reset(&u0).unwrap();
    let target = ActuatorVector::from_vec(u0.as_slice().iter().map(|x| x + 0.5).collect());
    let load = common::constant(&model, 0.03);
    let trace = servo
        .simulate(1000, 1, |_, _, inp| {
            inp.reference.clone_from(&target);
            inp.load_torque.clone_from(&load);
        })
        .unwrap();
    for a in 0..model.actuator_count() {
        let cmd = trace.values(Quantity::CommandVoltage, a);
        let v = trace.values(Quantity::Voltage, a);
        let i = trace.values(Quantity::Current, a);
        assert!(
            cmd.iter().any(|c| c.abs() > 6.0),
            "the command must exceed the supply"
        );
        assert!(v.iter().all(|v| v.abs() <= 6.0 + 1e-12));
        // The averaged chopper holds (V - e_b) / R within 0.2 A; the armature current lags
        // it by L / R = 83 us.
        let peak = i.iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!(peak <= 0.2 * 1.02, "{a}: {peak} A");
        assert!(
            peak >= 0.2 * 0.98,
            "{a}: the limit must be reached, {peak} A"
        );
    }
}

#[test]
fn simulation_is_deterministic_for_a_seed() {
    let model = common::hand();
    let p = common::params();
    let run = |seed| {
        let mut servo = HandServo::new(&model, &p, seed).unwrap();
        let target = common::mid_range(&model);
        servo
            .simulate(500, 1, |_, _, inp| inp.reference.clone_from(&target))
            .unwrap()
    };
    assert_eq!(run(7), run(7));
    assert_ne!(
        run(7).matrix(Quantity::Measured),
        run(8).matrix(Quantity::Measured)
    );
}

/// Holds the mid-range position against a springy load (with the feed-forward of its preload),
/// with the shipped sensor noise, and returns each actuator's largest relative change of the 0.1 s mean
/// current from the first window after 1 s of settling, over 20 s.
fn holding_current_wander(deadband_rad: f64) -> Vec<f64> {
    let model = common::hand();
    let mut p = common::params();
    p.defaults.pid.integral_deadband_rad = deadband_rad;
    let mut servo = HandServo::new(&model, &p, 3).unwrap();
    let u = common::mid_range(&model);
    servo.reset(&u).unwrap();
    let n = model.actuator_count();
    // A held object: 0.015 N m (50 mA of load current, of the order of the held grasps'
    // currents) plus a contact spring of 2 N m/rad at the output, against the feed-forward of
    // the 0.015 N m.
    let tau0 = common::constant(&model, 0.015);
    let window = 100;
    let mut first: Option<Vec<f64>> = None;
    let mut worst = vec![0.0f64; n];
    let mut sums = vec![0.0; n];
    for k in 0..21_000 {
        let x = servo.positions();
        let load =
            ActuatorVector::from_vec((0..n).map(|a| tau0[a] + 2.0 * (x[a] - u[a])).collect());
        servo.step(&u, &tau0, &load);
        if k < 1000 {
            continue;
        }
        let i = servo.currents();
        for a in 0..n {
            sums[a] += i[a];
        }
        if (k + 1) % window == 0 {
            let means: Vec<f64> = sums.iter().map(|s| s / window as f64).collect();
            sums.iter_mut().for_each(|s| *s = 0.0);
            match &first {
                None => first = Some(means),
                Some(f) => {
                    for a in 0..n {
                        worst[a] = worst[a].max((means[a] - f[a]).abs() / f[a].abs());
                    }
                }
            }
        }
    }
    worst
}

#[test]
fn with_the_deadband_a_held_joints_current_stays_put_and_without_it_the_integral_hunts() {
    let shipped = common::params().defaults.pid.integral_deadband_rad;
    assert!(shipped > 0.0);
    let quiet = holding_current_wander(shipped);
    let hunting = holding_current_wander(0.0);
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    println!(
        "largest wander: {:.3} with the deadband, {:.3} without",
        max(&quiet),
        max(&hunting)
    );
    // The paper's static-stability band is +-20 %: with the deadband every current stays inside
    // it (measured: 9.6 % at worst); without, the integral drives stopped outputs through the
    // friction band (73 %).
    assert!(max(&quiet) < 0.2, "with the deadband: {quiet:?}");
    assert!(max(&hunting) > 0.4, "without: {hunting:?}");
}

#[test]
fn a_deadband_at_or_above_the_integral_band_is_an_error_naming_the_field() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/control.toml"
    ))
    .unwrap()
    .replace(
        "integral_deadband_deg = 0.67",
        "integral_deadband_deg = 2.0",
    );
    let e = orchard_control::ControlParams::from_toml_str(&text, "control.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("integral_deadband_deg"), "{e}");
}
