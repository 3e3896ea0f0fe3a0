//! The geared DC motor in open loop against its data sheet and against closed forms.

mod common;

use orchard_control::{HandServo, MotorIntegrator, MotorState};

/// The motor of the index MCP actuator under `params`, integrated at `h`.
fn integrator(params: &orchard_control::ControlParams, h: f64) -> MotorIntegrator {
    let model = common::hand();
    let servo = HandServo::new(&model, params, 0).unwrap();
    let a = model.actuator_id("index_mcp").unwrap().0;
    MotorIntegrator::new(servo.motor(a).clone(), h).unwrap()
}

fn run(m: &MotorIntegrator, state: &mut MotorState, seconds: f64, volts: f64, load: f64) {
    let n = (seconds / m.step_s()).round() as usize;
    for _ in 0..n {
        m.substep(state, volts, load);
    }
}

#[test]
fn unloaded_motor_runs_at_the_data_sheet_no_load_speed_and_current() {
    let p = common::params();
    let m = integrator(&p, 1e-4);
    let mut s = MotorState::default();
    run(&m, &mut s, 2.0, 6.0, 0.0);
    // data/control.toml: 70 rpm at 6 V without load, drawing the no-load current 0.04 A.
    let rpm = s.velocity_rad_per_s * 30.0 / std::f64::consts::PI;
    assert!((rpm - 70.0).abs() < 1e-6, "{rpm} rpm");
    assert!((s.current_a - 0.04).abs() < 1e-8, "{} A", s.current_a);
}

#[test]
fn motor_loaded_with_the_model_stall_torque_stalls_at_the_stall_current() {
    let model = common::hand();
    let p = common::params();
    let m = integrator(&p, 1e-4);
    let act = &model.actuators()[model.actuator_id("index_mcp").unwrap().0];
    let mut s = MotorState::default();
    run(&m, &mut s, 1.0, 6.0, act.stall_torque.unwrap());
    // At rest (after yielding a few microradians while the current built up through L).
    assert_eq!(s.velocity_rad_per_s, 0.0);
    assert!(s.angle_rad.abs() < 1e-4, "{} rad", s.angle_rad);
    assert!(
        (s.current_a - act.current_limit.unwrap()).abs() < 1e-9,
        "{} A",
        s.current_a
    );
}

#[test]
fn friction_holds_a_load_below_the_coulomb_torque_and_yields_above_it() {
    let p = common::params();
    let m = integrator(&p, 1e-4);
    let fc = 0.3 * 0.04; // k_t_out I0
                         // Terminals shorted (0 V): a load of 0.9 F_c is held by friction.
    let mut s = MotorState::default();
    run(&m, &mut s, 1.0, 0.0, 0.9 * fc);
    assert_eq!(s.velocity_rad_per_s, 0.0);
    // 2 F_c back-drives it at the speed where back-EMF braking plus friction balance the
    // load: k_t_out k_e_out / R * |omega| = load - F_c.
    let mut s = MotorState::default();
    run(&m, &mut s, 2.0, 0.0, 2.0 * fc);
    let ke_out = (6.0 - 12.0 * 0.04) / (70.0 * std::f64::consts::PI / 30.0);
    let expected = -(2.0 * fc - fc) / (0.3 * ke_out / 12.0);
    assert!(
        (s.velocity_rad_per_s - expected).abs() < 1e-6 * expected.abs(),
        "{} vs {expected}",
        s.velocity_rad_per_s
    );
}

#[test]
fn exact_discretisation_reproduces_the_first_order_speed_response() {
    // No inductance, no friction: omega(t) = omega_inf (1 - exp(-t / tau_m)),
    // omega_inf = V / k_e_out, tau_m = J R / (k_t_out k_e_out).
    let model = common::hand();
    let p = common::linear_pd(0.0, 0.0, 2.0e-4);
    let a = model.actuator_id("index_mcp").unwrap().0;
    let (kt, ke, _, j, r) = common::plant_constants(&model, &p, a);
    let m = integrator(&p, 1e-3);
    let mut s = MotorState::default();
    let tau_m = j * r / (kt * ke);
    for k in 1..=100 {
        m.substep(&mut s, 3.0, 0.0);
        let t = k as f64 * 1e-3;
        let w = 3.0 / ke * (1.0 - (-t / tau_m).exp());
        assert!(
            (s.velocity_rad_per_s - w).abs() < 1e-10,
            "t {t}: {} vs {w}",
            s.velocity_rad_per_s
        );
        // theta = omega_inf (t - tau_m (1 - exp(-t / tau_m)))
        let th = 3.0 / ke * (t - tau_m * (1.0 - (-t / tau_m).exp()));
        assert!((s.angle_rad - th).abs() < 1e-10);
        assert!((s.current_a - (3.0 - ke * w) / r).abs() < 1e-10);
    }
}

#[test]
fn inductive_discretisation_agrees_with_a_fine_runge_kutta_integration() {
    // With L = 1 mH (L/R = 83 us) and 100 us sub-steps, against RK4 at 0.1 us on the same
    // linear ODE (friction off, so the ODE is linear and the exponential is exact).
    let model = common::hand();
    let mut p = common::linear_pd(0.0, 0.0, 1.0e-4);
    p.motors.get_mut("n20").unwrap().inductance_h = 1.0e-3;
    let a = model.actuator_id("index_mcp").unwrap().0;
    let (kt, ke, _, j, r) = common::plant_constants(&model, &p, a);
    let l = 1.0e-3;
    let m = integrator(&p, 1e-4);
    let (v, load) = (4.0, 0.05);
    let f = |x: [f64; 3]| [x[1], (kt * x[2] - load) / j, (v - r * x[2] - ke * x[1]) / l];
    let mut x = [0.0f64; 3];
    let h = 1e-7;
    let mut s = MotorState::default();
    for _ in 0..200 {
        m.substep(&mut s, v, load);
        for _ in 0..1000 {
            let k1 = f(x);
            let k2 = f(std::array::from_fn(|i| x[i] + 0.5 * h * k1[i]));
            let k3 = f(std::array::from_fn(|i| x[i] + 0.5 * h * k2[i]));
            let k4 = f(std::array::from_fn(|i| x[i] + h * k3[i]));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        assert!((s.angle_rad - x[0]).abs() < 1e-9);
        assert!((s.velocity_rad_per_s - x[1]).abs() < 1e-8);
        assert!(
            (s.current_a - x[2]).abs() < 1e-8,
            "{} vs {}",
            s.current_a,
            x[2]
        );
    }
}
