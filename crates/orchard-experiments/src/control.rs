//! Joint control of the experiments (paper section 5): the step response of every actuator's
//! feed-forward PID loop (rise time, overshoot, steady-state error) and the motor currents of
//! a gesture's trajectory (open, preshape, close, squeeze, hold), both simulated by
//! `orchard-control` with the parameters of `data/control.toml`.
//!
//! # The gesture trace
//! The trajectory runs from the actuator zero (clamped into the limits) through the gesture's
//! preshape to the closed pose of a grasp plan (the plan's actuator positions), then squeezes
//! on by `squeeze_rad` and holds. The feed-forward at hold is the actuator torque the plan's
//! analysis expects for the static grip; the object's reaction is applied as a load torque of
//! the same size, ramped in with the feed-forward (off until the squeeze, full at hold). This
//! is the contact load as the analysis finds it, not a contact simulation: the currents show
//! what the loop draws to hold it (about `tau / k_t` plus the no-load current at hold).
//!
//! Units SI (s, rad, A, V, N m); actuator order of the model.

use std::collections::BTreeMap;

use orchard_control::{
    step_responses, ControlParams, GestureSpec, HandServo, PhaseDurations, Quantity, StepMetrics,
    StepOptions, StepResponse, Trace, Trajectory,
};
use orchard_model::{ActuatorVector, HandModel};
use orchard_planning::plan::GraspPlan;
use serde::Serialize;

use crate::run::RunError;

/// Settings of [`control_experiment`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlOptions {
    pub step: StepOptions,
    /// Squeeze past the closed pose, rad.
    pub squeeze_rad: f64,
    pub durations: PhaseDurations,
    /// Record every n-th control step of the gesture trace.
    pub record_every: usize,
}

impl Default for ControlOptions {
    fn default() -> Self {
        ControlOptions {
            step: StepOptions::default(),
            squeeze_rad: 0.05,
            durations: PhaseDurations {
                open_s: 0.3,
                preshape_s: 0.5,
                close_s: 0.7,
                squeeze_s: 0.3,
                hold_s: 1.2,
            },
            record_every: 5,
        }
    }
}

/// One actuator's step response metrics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    pub actuator: String,
    pub step_rad: f64,
    pub metrics: StepMetrics,
    /// Largest |current| during the response, A.
    pub peak_current_a: f64,
}

/// One actuator in the gesture trace.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorTrace {
    pub actuator: String,
    /// The hold torque (feed-forward and load), N m.
    pub hold_torque_nm: f64,
    /// Current at the end of the hold, A.
    pub final_current_a: f64,
    /// Largest |current| over the trace, A.
    pub peak_current_a: f64,
    /// |reference - position| at the end, rad.
    pub final_tracking_error_rad: f64,
}

/// The gesture trace of a plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GestureTrace {
    pub gesture: String,
    pub object: String,
    pub duration_s: f64,
    pub actuators: Vec<ActuatorTrace>,
}

/// The result of [`control_experiment`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlReport {
    pub control_rate_hz: f64,
    pub steps: Vec<StepSummary>,
    pub gesture: Option<GestureTrace>,
    /// Why there is no gesture trace, if there is none.
    pub gesture_note: Option<String>,
}

/// What [`control_experiment`] computes, with the series for the figures (not serialised).
pub struct ControlRun {
    pub report: ControlReport,
    pub responses: Vec<StepResponse>,
    pub trace: Option<Trace>,
}

fn actuator_vector(model: &HandModel, values: &BTreeMap<String, f64>) -> ActuatorVector {
    ActuatorVector::from_vec(
        model
            .actuators()
            .iter()
            .map(|a| values.get(&a.name).copied().unwrap_or(0.0))
            .collect(),
    )
}

fn clamp_into_limits(model: &HandModel, u: &ActuatorVector) -> ActuatorVector {
    ActuatorVector::from_vec(
        model
            .actuators()
            .iter()
            .zip(u.as_slice())
            .map(|(a, &x)| x.clamp(a.limits.lower, a.limits.upper))
            .collect(),
    )
}

/// The step responses of every actuator and, when `plan` has a static grip, the gesture
/// trace of `plan` from `preshape` (see the module docs).
pub fn control_experiment(
    model: &HandModel,
    params: &ControlParams,
    plan: Option<(&GraspPlan, &ActuatorVector)>,
    options: &ControlOptions,
    seed: u64,
) -> Result<ControlRun, RunError> {
    let responses = step_responses(model, params, &options.step, seed).map_err(RunError::input)?;
    let steps = responses
        .iter()
        .map(|r| StepSummary {
            actuator: r.actuator.clone(),
            step_rad: r.target_rad - r.start_rad,
            metrics: r.metrics,
            peak_current_a: r.current_a.iter().fold(0.0, |m, c| f64::max(m, c.abs())),
        })
        .collect();
    let mut report = ControlReport {
        control_rate_hz: 1.0 / params.period_s(),
        steps,
        gesture: None,
        gesture_note: None,
    };
    let mut trace_out = None;
    match plan {
        None => report.gesture_note = Some("no plan given".into()),
        Some((plan, preshape)) => {
            let forces = plan
                .analysis
                .as_ref()
                .and_then(|a| a.force_optimization.as_ref())
                .and_then(|f| f.forces.as_ref());
            match forces {
                None => {
                    report.gesture_note = Some(format!(
                        "{} on {}: no static grip ({}), no hold torques",
                        plan.gesture, plan.object, plan.status
                    ))
                }
                Some(forces) => {
                    let torques: BTreeMap<String, f64> = forces
                        .actuators
                        .iter()
                        .map(|a| (a.name.clone(), a.torque))
                        .collect();
                    let hold = actuator_vector(model, &torques);
                    let start = clamp_into_limits(model, &model.zero_actuators());
                    let spec = GestureSpec {
                        start: start.clone(),
                        open: start,
                        preshape: clamp_into_limits(model, preshape),
                        closed: clamp_into_limits(model, &actuator_vector(model, &plan.actuators)),
                        squeeze_rad: options.squeeze_rad,
                        durations: options.durations,
                    };
                    let trajectory = Trajectory::gesture(model, &spec).map_err(RunError::input)?;
                    let mut servo = HandServo::new(model, params, seed).map_err(RunError::input)?;
                    let trace = servo
                        .follow(&trajectory, &hold, options.record_every, |t, _, load| {
                            let w = trajectory.feedforward_weight(t);
                            for (l, h) in load.as_mut_slice().iter_mut().zip(hold.as_slice()) {
                                *l = w * h;
                            }
                        })
                        .map_err(RunError::input)?;
                    let last = trace.len().saturating_sub(1);
                    let actuators = model
                        .actuators()
                        .iter()
                        .enumerate()
                        .map(|(a, act)| {
                            let current = trace.values(Quantity::Current, a);
                            ActuatorTrace {
                                actuator: act.name.clone(),
                                hold_torque_nm: hold[a],
                                final_current_a: current[last],
                                peak_current_a: current
                                    .iter()
                                    .fold(0.0, |m, c| f64::max(m, c.abs())),
                                final_tracking_error_rad: (trace.values(Quantity::Reference, a)
                                    [last]
                                    - trace.values(Quantity::Position, a)[last])
                                    .abs(),
                            }
                        })
                        .collect();
                    report.gesture = Some(GestureTrace {
                        gesture: plan.gesture.clone(),
                        object: plan.object.clone(),
                        duration_s: trajectory.duration_s(),
                        actuators,
                    });
                    trace_out = Some(trace);
                }
            }
        }
    }
    Ok(ControlRun {
        report,
        responses,
        trace: trace_out,
    })
}

/// The step-response figure: the angle change after the step and the current, per actuator.
pub fn step_panels(responses: &[StepResponse]) -> Vec<orchard_figures::TimePanel> {
    let series = |f: &dyn Fn(&StepResponse) -> Vec<f64>| {
        responses
            .iter()
            .map(|r| orchard_figures::TimeSeries {
                label: r.actuator.clone(),
                time_s: r.time_s.clone(),
                values: f(r),
            })
            .collect()
    };
    vec![
        orchard_figures::TimePanel {
            y_label: "angle - start (rad)".into(),
            series: series(&|r| r.angle_rad.iter().map(|y| y - r.start_rad).collect()),
        },
        orchard_figures::TimePanel {
            y_label: "motor current (A)".into(),
            series: series(&|r| r.current_a.clone()),
        },
    ]
}

/// The gesture-trace figure: the actuator positions and the motor currents of the actuators
/// that move or carry load.
pub fn trace_panels(model: &HandModel, trace: &Trace) -> Vec<orchard_figures::TimePanel> {
    let active: Vec<usize> = (0..model.actuator_count())
        .filter(|&a| {
            let p = trace.values(Quantity::Position, a);
            let c = trace.values(Quantity::Current, a);
            let span = p.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v))
                - p.iter().fold(f64::INFINITY, |m, v| m.min(*v));
            span > 1e-3 || c.iter().any(|v| v.abs() > 1e-3)
        })
        .collect();
    let series = |q: Quantity| {
        active
            .iter()
            .map(|&a| orchard_figures::TimeSeries {
                label: model.actuators()[a].name.clone(),
                time_s: trace.time_s().to_vec(),
                values: trace.values(q, a).to_vec(),
            })
            .collect()
    };
    vec![
        orchard_figures::TimePanel {
            y_label: "actuator position (rad)".into(),
            series: series(Quantity::Position),
        },
        orchard_figures::TimePanel {
            y_label: "motor current (A)".into(),
            series: series(Quantity::Current),
        },
    ]
}
