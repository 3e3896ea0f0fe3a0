//! Shared test fixtures: the built-in hand and control file, and idealised variants of the
//! control parameters whose closed-loop behaviour has a closed form.
#![allow(dead_code)]

use orchard_control::ControlParams;
use orchard_model::{ActuatorVector, HandModel};

pub fn hand() -> HandModel {
    orchard_model::orchard_hand()
}

pub fn params() -> ControlParams {
    ControlParams::builtin()
}

/// The built-in parameters with a noiseless, unquantised sensor.
pub fn ideal_sensor() -> ControlParams {
    let mut p = params();
    p.defaults.sensor.noise_std_rad = 0.0;
    p.defaults.sensor.adc_bits = None;
    p
}

/// A linear plant under pure PD control: no inductance, no friction, ideal sensor, no
/// integral (and no integral deadband, for tests that add an integral), no derivative filter,
/// no current limit, the given load inertia.
pub fn linear_pd(kp: f64, kd: f64, load_inertia: f64) -> ControlParams {
    let mut p = ideal_sensor();
    for m in p.motors.values_mut() {
        m.inductance_h = 0.0;
        m.no_load_current_a = 0.0;
    }
    let d = &mut p.defaults;
    d.pid.kp_v_per_rad = kp;
    d.pid.kd_v_s_per_rad = kd;
    d.pid.ki_v_per_rad_s = 0.0;
    d.pid.integral_deadband_rad = 0.0;
    d.pid.derivative_filter_s = 0.0;
    d.driver.current_limit_a = None;
    d.load_inertia_kg_m2 = Some(load_inertia);
    p
}

/// Output-side constants computed here from the parameters and the model (independently of
/// the crate's derivation): (k_t_out, k_e_out, eta, J_total, R).
pub fn plant_constants(
    model: &HandModel,
    p: &ControlParams,
    actuator: usize,
) -> (f64, f64, f64, f64, f64) {
    let act = &model.actuators()[actuator];
    let ap = p.for_actuator(&act.name);
    let m = &p.motors[&ap.motor];
    let kt_out = act.torque_constant.unwrap();
    let n = act.gear_ratio.unwrap();
    let ke_out =
        (m.rated_voltage_v - m.resistance_ohm * m.no_load_current_a) / m.no_load_speed_rad_per_s;
    let eta = kt_out / ke_out;
    let j =
        eta * n * n * m.rotor_inertia_kg_m2 + ap.load_inertia_kg_m2.expect("set in the fixture");
    (kt_out, ke_out, eta, j, m.resistance_ohm)
}

pub fn constant(model: &HandModel, value: f64) -> ActuatorVector {
    ActuatorVector::from_vec(vec![value; model.actuator_count()])
}

/// The middle of every actuator's range.
pub fn mid_range(model: &HandModel) -> ActuatorVector {
    ActuatorVector::from_vec(
        model
            .actuators()
            .iter()
            .map(|a| 0.5 * (a.limits.lower + a.limits.upper))
            .collect(),
    )
}
