//! Step responses and their figures of merit: rise time (10-90 %), peak time, overshoot,
//! settling time and steady-state error.
//!
//! Metrics are measured on the true actuator position `y(t)` of a step from `start` to
//! `target`, normalised as `x = (y - start) / (target - start)`:
//! - rise time: from the first time `x` reaches 0.1 to the first time it reaches 0.9 (crossings
//!   interpolated linearly between samples); `None` if 0.9 is never reached;
//! - overshoot: `max(0, max x - 1)` (a fraction of the step); peak time: the time of `max x`
//!   when it exceeds 1, else `None`;
//! - settling time: the time after which `|x - 1|` stays within the band (e.g. 2 %), from the
//!   last sample outside it (`None` if the last sample is outside, 0 if none is);
//! - steady-state error: `target - mean(y)` over the final window, and the largest
//!   `|target - y|` in it (the spread: quantisation, noise, friction hunting).

use orchard_model::{ActuatorVector, HandModel};
use serde::Serialize;

use crate::error::ControlError;
use crate::params::ControlParams;
use crate::servo::{HandServo, Quantity, Series, ServoInputs};

/// Figures of merit of one step response (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepMetrics {
    pub rise_time_s: Option<f64>,
    pub peak_time_s: Option<f64>,
    /// Fraction of the step (0.1 = 10 %).
    pub overshoot: f64,
    pub settling_time_s: Option<f64>,
    /// `target - mean(y)` over the final window, rad.
    pub steady_state_error_rad: f64,
    /// `max |target - y|` over the final window, rad.
    pub steady_state_spread_rad: f64,
}

/// The first time `x` reaches `level` (rising), linearly interpolated.
fn first_crossing(time: &[f64], x: &[f64], level: f64) -> Option<f64> {
    if x.first().is_some_and(|&x0| x0 >= level) {
        return time.first().copied();
    }
    (1..x.len()).find_map(|k| {
        (x[k - 1] < level && x[k] >= level).then(|| {
            let f = (level - x[k - 1]) / (x[k] - x[k - 1]);
            time[k - 1] + f * (time[k] - time[k - 1])
        })
    })
}

/// The metrics of the response `y` (rad) sampled at `time` (s) to a step from `start` to
/// `target` at time `time[0]`, with the settling band (a fraction, e.g. 0.02) and the final
/// window (s) for the steady state.
pub fn step_metrics(
    time: &[f64],
    y: &[f64],
    start: f64,
    target: f64,
    settling_band: f64,
    steady_window_s: f64,
) -> Result<StepMetrics, ControlError> {
    if time.len() != y.len() || time.len() < 2 {
        return Err(ControlError::argument(
            "step_metrics",
            format!(
                "{} times and {} values (need 2 or more of each)",
                time.len(),
                y.len()
            ),
        ));
    }
    let step = target - start;
    if step == 0.0 || !step.is_finite() {
        return Err(ControlError::argument(
            "step_metrics",
            "the step is zero or not finite",
        ));
    }
    if !(settling_band > 0.0 && steady_window_s >= 0.0) {
        return Err(ControlError::argument(
            "step_metrics",
            "the settling band must be positive and the window not negative",
        ));
    }
    let t0 = time[0];
    let x: Vec<f64> = y.iter().map(|v| (v - start) / step).collect();
    let rise = match (first_crossing(time, &x, 0.1), first_crossing(time, &x, 0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let (k_max, x_max) = x
        .iter()
        .copied()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |m, (k, v)| if v > m.1 { (k, v) } else { m },
        );
    let overshoot = (x_max - 1.0).max(0.0);
    let peak_time = (x_max > 1.0).then(|| time[k_max] - t0);
    let settling = match x.iter().rposition(|v| (v - 1.0).abs() > settling_band) {
        None => Some(0.0),
        Some(k) if k + 1 == x.len() => None,
        Some(k) => Some(time[k + 1] - t0),
    };
    let t_end = time[time.len() - 1];
    let window: Vec<f64> = time
        .iter()
        .zip(y)
        .filter(|(t, _)| **t >= t_end - steady_window_s)
        .map(|(_, v)| *v)
        .collect();
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    let spread = window.iter().fold(0.0f64, |m, v| m.max((target - v).abs()));
    Ok(StepMetrics {
        rise_time_s: rise.map(|r| r.max(0.0)),
        peak_time_s: peak_time,
        overshoot,
        settling_time_s: settling,
        steady_state_error_rad: target - mean,
        steady_state_spread_rad: spread,
    })
}

/// Options of [`step_responses`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepOptions {
    /// Step size, rad (from the middle of each actuator's range; sign kept).
    pub amplitude_rad: f64,
    /// Simulated time after the step, s.
    pub duration_s: f64,
    /// Settling band, a fraction of the step.
    pub settling_band: f64,
    /// Final window for the steady state, s.
    pub steady_window_s: f64,
    /// Record every n-th control step.
    pub record_every: usize,
}

impl Default for StepOptions {
    /// 0.1 rad for 2 s, a 5 % settling band (the 2 % band of this step, 2 mrad, is finer than
    /// half the shipped sensor's 5.7 mrad LSB), the last 0.5 s as steady state, every step
    /// recorded. 0.1 rad stays below the driver's saturation at Kp = 40 V/rad (4 V).
    fn default() -> Self {
        StepOptions {
            amplitude_rad: 0.1,
            duration_s: 2.0,
            settling_band: 0.05,
            steady_window_s: 0.5,
            record_every: 1,
        }
    }
}

/// One actuator's step response: series (s, rad, A, V) and metrics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepResponse {
    pub actuator: String,
    pub start_rad: f64,
    pub target_rad: f64,
    pub time_s: Vec<f64>,
    /// True position, rad.
    pub angle_rad: Vec<f64>,
    /// Sensor reading, rad.
    pub measured_rad: Vec<f64>,
    pub current_a: Vec<f64>,
    pub voltage_v: Vec<f64>,
    pub metrics: StepMetrics,
}

impl StepResponse {
    /// The angle series (rad), for plotting.
    pub fn angle_series(&self) -> Series {
        Series {
            name: format!("{} angle", self.actuator),
            unit: "rad",
            time_s: self.time_s.clone(),
            values: self.angle_rad.clone(),
        }
    }
    /// The current series (A), for plotting.
    pub fn current_series(&self) -> Series {
        Series {
            name: format!("{} current", self.actuator),
            unit: "A",
            time_s: self.time_s.clone(),
            values: self.current_a.clone(),
        }
    }
}

/// The step response of every actuator of `model` under `params`: all actuators step at once
/// (they are independent without load) from the middle of their ranges by
/// `options.amplitude_rad`, with sensor noise from `seed`.
pub fn step_responses(
    model: &HandModel,
    params: &ControlParams,
    options: &StepOptions,
    seed: u64,
) -> Result<Vec<StepResponse>, ControlError> {
    if !(options.amplitude_rad.is_finite() && options.amplitude_rad != 0.0) {
        return Err(ControlError::argument(
            "amplitude_rad",
            "must be finite and not zero",
        ));
    }
    let mut servo = HandServo::new(model, params, seed)?;
    let start = ActuatorVector::from_vec(
        model
            .actuators()
            .iter()
            .map(|a| {
                let (lo, hi) = (a.limits.lower, a.limits.upper);
                if lo.is_finite() && hi.is_finite() {
                    0.5 * (lo + hi)
                } else {
                    0.0
                }
            })
            .collect(),
    );
    let target = ActuatorVector::from_vec(
        start
            .as_slice()
            .iter()
            .map(|s| s + options.amplitude_rad)
            .collect(),
    );
    servo.reset(&start)?;
    let steps = servo.steps_in(options.duration_s)?;
    let inputs = ServoInputs::holding(&target);
    let trace = servo.simulate(steps, options.record_every, |_, _, buf| {
        buf.clone_from(&inputs);
    })?;
    (0..model.actuator_count())
        .map(|a| {
            let y = trace.values(Quantity::Position, a);
            Ok(StepResponse {
                actuator: model.actuators()[a].name.clone(),
                start_rad: start[a],
                target_rad: target[a],
                time_s: trace.time_s().to_vec(),
                angle_rad: y.to_vec(),
                measured_rad: trace.values(Quantity::Measured, a).to_vec(),
                current_a: trace.values(Quantity::Current, a).to_vec(),
                voltage_v: trace.values(Quantity::Voltage, a).to_vec(),
                metrics: step_metrics(
                    trace.time_s(),
                    y,
                    start[a],
                    target[a],
                    options.settling_band,
                    options.steady_window_s,
                )?,
            })
        })
        .collect()
}
