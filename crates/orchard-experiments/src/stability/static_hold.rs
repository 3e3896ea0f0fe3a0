//! Static stability (paper section 5.1): the held grasp for 60 s with the control loop at the
//! control rate, gravity on the object, the sensors' noise and small seeded force
//! disturbances; the motor current of every actuator over the hold.
//!
//! # Verdict
//! The paper's rule: the grasp is statically stable when no joint motor current leaves
//! +-20 % of its initial value during the hold. Currents are judged as a current meter shows
//! them, averaged over `current_window_s` (0.1 s; the 1 kHz sensor noise alone moves the
//! instantaneous current by several mA), the initial value being the first window after
//! `settle_s`. Actuators whose initial current is below `min_current_a` carry no load (their
//! fingers do not touch or are not squeezed) and are not judged: +-20 % of nothing is a band
//! the noise alone leaves (the print gives no floor; docs/paper-notes.md, defaults). Nor, by
//! default ([`StaticHoldOptions::skip_friction_band`]), are actuators whose initial current is
//! at most their motor's no-load current: the gearbox friction (Coulomb, `k_t I0`) holds such
//! a motor at standstill, so its current may sit anywhere within `I0` of the load's
//! `tau / k_t` and drifts there with the noise and the disturbances while the load stays what
//! it was (a still thumb of the palm grasp drifts from 38 to 30 mA with no slip and no change
//! of its contact force); the rule is a test of the load, and it cannot see these.
//!
//! Next to it, the slips the model saw ([`crate::stability::held`], "Slip"): a contact
//! leaving its friction constraint first slides (the grip re-solved with sliding under the
//! load of that moment); when the object stays within the plan's motion limits it is still
//! held (reported among the slides, not a failure); otherwise the object slips, which counts as a
//! failure even when the currents stay in their band (the grip is then re-solved without the
//! sliding contacts). Order of failures: the object dropped, then slip, then the current rule.
//!
//! Disturbances: a force on the object (O frame), piecewise constant over
//! `disturbance_interval_s`, each component uniform in +-`disturbance_fraction` times the
//! weight, from a ChaCha8 stream seeded with the run's seed (the sensor noise uses the same
//! seed in its own stream).

use nalgebra::DVector;
use orchard_control::{ControlParams, Series};
use orchard_grasp::{CompliantGrip, CompliantGripStatus};
use orchard_model::{ActuatorVector, HandModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::held::{
    leaving, servo_for, slide, unusable, HeldGrasp, LinearGrip, SlipEvent, MAX_SLIDES,
};
use super::ExperimentError;

/// Settings of [`static_hold`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StaticHoldOptions {
    /// Length of the hold, s (paper: 60).
    pub duration_s: f64,
    /// Time before the hold for the loop to settle, s.
    pub settle_s: f64,
    /// Averaging window of the currents, s.
    pub current_window_s: f64,
    /// Allowed relative deviation of a current from its initial value (paper: 0.2).
    pub current_band: f64,
    /// Initial currents below this are not judged, A.
    pub min_current_a: f64,
    /// Do not judge an actuator whose initial current is at most its motor's no-load current
    /// (module docs: within the gearbox friction band the current does not follow the load).
    pub skip_friction_band: bool,
    /// Disturbance force per component, as a fraction of the weight.
    pub disturbance_fraction: f64,
    /// How long each disturbance force lasts, s.
    pub disturbance_interval_s: f64,
    /// Keep the windowed current traces in the report.
    pub record_traces: bool,
}

impl Default for StaticHoldOptions {
    fn default() -> Self {
        StaticHoldOptions {
            duration_s: 60.0,
            settle_s: 0.5,
            current_window_s: 0.1,
            current_band: 0.2,
            min_current_a: 0.01,
            skip_friction_band: true,
            disturbance_fraction: 0.05,
            disturbance_interval_s: 0.5,
            record_traces: false,
        }
    }
}

impl StaticHoldOptions {
    fn validate(&self) -> Result<(), ExperimentError> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ExperimentError::invalid(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ))
            }
        };
        pos("duration_s", self.duration_s)?;
        pos("current_window_s", self.current_window_s)?;
        pos("current_band", self.current_band)?;
        pos("disturbance_interval_s", self.disturbance_interval_s)?;
        for (name, v) in [
            ("settle_s", self.settle_s),
            ("min_current_a", self.min_current_a),
            ("disturbance_fraction", self.disturbance_fraction),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ExperimentError::invalid(
                    name,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// Why a hold failed.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum StaticFailure {
    /// No grip was left to hold the object.
    Dropped { time_s: f64, reason: String },
    /// Contacts left their friction constraints (the first slip).
    Slip { time_s: f64, contacts: Vec<String> },
    /// A motor current left its band.
    CurrentDeviation {
        actuator: String,
        time_s: f64,
        initial_a: f64,
        value_a: f64,
    },
}

impl std::fmt::Display for StaticFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StaticFailure::Dropped { time_s, reason } => {
                write!(f, "object dropped at {time_s:.3} s ({reason})")
            }
            StaticFailure::Slip { time_s, contacts } => {
                write!(f, "slip at {time_s:.3} s: {}", contacts.join(", "))
            }
            StaticFailure::CurrentDeviation {
                actuator,
                time_s,
                initial_a,
                value_a,
            } => write!(
                f,
                "{actuator} current {:.1} mA left +-20 % of its initial {:.1} mA at {time_s:.1} s",
                value_a * 1e3,
                initial_a * 1e3
            ),
        }
    }
}

/// One actuator's current over the hold (window means).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuatorCurrent {
    pub name: String,
    pub initial_a: f64,
    pub min_a: f64,
    pub max_a: f64,
    /// Largest `|I - I_initial| / |I_initial|` (judged actuators only).
    pub max_relative_deviation: Option<f64>,
    /// Whether the rule applies (initial current at least `min_current_a` and, with
    /// `skip_friction_band`, above the motor's no-load current).
    pub judged: bool,
}

/// The result of [`static_hold`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticHoldReport {
    /// No drop, no slip and every judged current within its band.
    pub stable: bool,
    pub failure: Option<StaticFailure>,
    /// The paper's rule alone (currents within +-20 %).
    pub current_rule_holds: bool,
    /// The slips the model saw (the object slipped), in time order.
    pub slips: Vec<SlipEvent>,
    /// Contacts that slid onto their friction limits with the object still held, in time
    /// order.
    pub slides: Vec<SlipEvent>,
    /// The compliant grip before the hold.
    pub initial_grip: CompliantGripStatus,
    /// Least cone margin over the hold and the contacts still held, N.
    pub least_cone_margin_n: Option<f64>,
    pub actuators: Vec<ActuatorCurrent>,
    /// Simulated time, s (settle included).
    pub simulated_s: f64,
    pub steps: usize,
    /// Window-mean motor currents (A) per actuator, when asked for.
    pub current_traces: Vec<Series>,
}

/// After `slipping` (indices into `keep`) slipped from the grip `from` (of the contacts
/// `keep`): the grip re-solved without them from the slip `from` left, repeated while the
/// re-solved grip slips; `Err(reason)` when nothing holds.
pub(crate) fn resolve_after_slip(
    held: &HeldGrasp,
    from: &CompliantGrip,
    mut keep: Vec<usize>,
    mut slipping: Vec<usize>,
) -> Result<Result<LinearGrip, String>, ExperimentError> {
    let mut history = from.history();
    loop {
        let kept: Vec<usize> = (0..keep.len()).filter(|k| !slipping.contains(k)).collect();
        keep = kept.iter().map(|&k| keep[k]).collect();
        if keep.is_empty() {
            return Ok(Err("no contact left".into()));
        }
        history = history
            .subset(&kept)
            .ok_or_else(|| ExperimentError::invalid("slipping", "a contact index out of range"))?;
        let grip = held.solve_after(&keep, [0.0; 6], &history)?;
        history = grip.history();
        match &grip.status {
            CompliantGripStatus::Slips { .. } => {
                slipping = grip
                    .contacts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.state == orchard_grasp::ContactState::Slips)
                    .map(|(k, _)| k)
                    .collect();
            }
            s if unusable(s) => return Ok(Err(format!("the remaining contacts: {s}"))),
            s => {
                let status = s.to_string();
                return Ok(LinearGrip::new(held, grip, keep).ok_or_else(|| {
                    format!("the remaining contacts ({status}) do not restrain the object")
                }));
            }
        }
    }
}

/// The grip to start from: the held grasp's, or re-solved after the slips it already has.
pub(crate) fn starting_grip(
    held: &HeldGrasp,
    slips: &mut Vec<SlipEvent>,
) -> Result<Result<LinearGrip, String>, ExperimentError> {
    let grip = held.grip().clone();
    let all: Vec<usize> = (0..grip.contacts.len()).collect();
    match &grip.status {
        s if unusable(s) => Ok(Err(format!("the squeezed grip: {s}"))),
        CompliantGripStatus::Slips { contacts } => {
            let slipping: Vec<usize> = grip
                .contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| c.state == orchard_grasp::ContactState::Slips)
                .map(|(k, _)| k)
                .collect();
            let names = contacts.clone();
            let r = resolve_after_slip(held, &grip, all, slipping)?;
            slips.push(SlipEvent {
                time_s: 0.0,
                contacts: names,
                outcome: outcome_text(&r),
            });
            Ok(r)
        }
        _ => {
            let status = grip.status.to_string();
            Ok(LinearGrip::new(held, grip, all).ok_or_else(|| {
                format!("the squeezed grip ({status}) does not restrain the object")
            }))
        }
    }
}

pub(crate) fn outcome_text(r: &Result<LinearGrip, String>) -> String {
    match r {
        Ok(g) => format!("re-solved without them ({})", g.grip.status),
        Err(reason) => format!("object dropped ({reason})"),
    }
}

/// Simulates the 60 s hold of `held` with the servos of `model` and `params` (module docs).
/// Deterministic for `seed`.
pub fn static_hold(
    model: &HandModel,
    held: &HeldGrasp,
    params: &ControlParams,
    options: &StaticHoldOptions,
    seed: u64,
) -> Result<StaticHoldReport, ExperimentError> {
    options.validate()?;
    let mut servo = servo_for(model, params, seed)?;
    let period = servo.period_s();
    let n = servo.actuator_count();
    let names = servo.actuator_names().to_vec();
    let settle_steps = (options.settle_s / period).round() as usize;
    let hold_steps = (options.duration_s / period).round() as usize;
    let window = ((options.current_window_s / period).round() as usize).max(1);
    let interval = ((options.disturbance_interval_s / period).round() as usize).max(1);
    let steps = settle_steps + hold_steps;
    let reference = held.reference();
    let feedforward = held.feedforward();
    servo.reset(&reference)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_d157_0b0e_u64);
    let weight = held.mass() * held.gravity_h().norm();
    let amplitude = options.disturbance_fraction * weight;

    let mut slips = Vec::new();
    let mut failure: Option<StaticFailure> = None;
    let mut grip = match starting_grip(held, &mut slips)? {
        Ok(g) => Some(g),
        Err(reason) => {
            failure = Some(StaticFailure::Dropped {
                time_s: 0.0,
                reason,
            });
            None
        }
    };
    if let (None, Some(s)) = (&failure, slips.first()) {
        failure = Some(StaticFailure::Slip {
            time_s: 0.0,
            contacts: s.contacts.clone(),
        });
    }
    let mut w_d = DVector::zeros(6);
    let mut least: Option<f64> = None;
    let mut sums = vec![0.0; n];
    let mut in_window = 0;
    let mut windows: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut window_times = Vec::new();
    let mut first_deviation: Option<StaticFailure> = None;
    let mut done_steps = 0;
    let mut load = ActuatorVector::zeros(n);
    let mut slides = Vec::new();
    // Per actuator, the no-load current its initial current must exceed to be judged (module
    // docs; `None`: no such floor).
    let friction_band: Vec<Option<f64>> = (0..n)
        .map(|a| {
            options
                .skip_friction_band
                .then(|| servo.motor(a).no_load_current())
        })
        .collect();
    let judged_at = |a: usize, init: f64| {
        init.abs() >= options.min_current_a && friction_band[a].is_none_or(|i0| init.abs() > i0)
    };
    for k in 0..steps {
        let Some(g) = grip.as_mut() else { break };
        let t = servo.time_s();
        if k % interval == 0 && amplitude > 0.0 {
            for r in 0..3 {
                w_d[r] = rng.random_range(-amplitude..=amplitude);
            }
        }
        let u = servo.positions();
        g.evaluate(u.as_slice(), &w_d);
        let mut slipping = leaving(g);
        if !slipping.is_empty() && slides.len() < MAX_SLIDES {
            // Slid onto the friction limit with the object still held, or slips (held.rs).
            if let Ok((new, event)) = slide(held, g, &slipping, t, u.as_slice(), &w_d)? {
                // Evaluated at (u, w_d), where no watched contact is out of its cone.
                *g = new;
                slides.push(event);
                slipping.clear();
            }
        }
        let margins = g.margins();
        if !slipping.is_empty() {
            let contacts: Vec<String> = slipping
                .iter()
                .map(|&i| g.grip.contacts[i].name.clone())
                .collect();
            let keep = g.keep.clone();
            let r = resolve_after_slip(held, &g.grip, keep, slipping)?;
            slips.push(SlipEvent {
                time_s: t,
                contacts: contacts.clone(),
                outcome: outcome_text(&r),
            });
            if failure.is_none() {
                failure = Some(StaticFailure::Slip {
                    time_s: t,
                    contacts,
                });
            }
            match r {
                Ok(new) => {
                    grip = Some(new);
                    let g = grip.as_mut().expect("just set");
                    g.evaluate(u.as_slice(), &w_d);
                }
                Err(reason) => {
                    failure = Some(StaticFailure::Dropped { time_s: t, reason });
                    break;
                }
            }
        } else if let Some(m) = margins
            .iter()
            .copied()
            .filter(|m| m.is_finite())
            .reduce(f64::min)
        {
            least = Some(least.map_or(m, |x: f64| x.min(m)));
        }
        let g = grip.as_ref().expect("still held");
        load.as_mut_slice().copy_from_slice(g.tau.as_slice());
        servo.step(&reference, &feedforward, &load);
        done_steps += 1;
        if k >= settle_steps {
            let i = servo.currents();
            for a in 0..n {
                sums[a] += i[a];
            }
            in_window += 1;
            if in_window == window {
                window_times.push(servo.time_s());
                for a in 0..n {
                    windows[a].push(sums[a] / window as f64);
                    sums[a] = 0.0;
                }
                in_window = 0;
                if first_deviation.is_none() && windows[0].len() > 1 {
                    let idx = windows[0].len() - 1;
                    for a in 0..n {
                        let init = windows[a][0];
                        let v = windows[a][idx];
                        if judged_at(a, init)
                            && (v - init).abs() > options.current_band * init.abs()
                        {
                            first_deviation = Some(StaticFailure::CurrentDeviation {
                                actuator: names[a].clone(),
                                time_s: servo.time_s(),
                                initial_a: init,
                                value_a: v,
                            });
                            break;
                        }
                    }
                }
            }
        }
    }
    let actuators: Vec<ActuatorCurrent> = (0..n)
        .map(|a| {
            let w = &windows[a];
            let init = w.first().copied().unwrap_or(0.0);
            let judged = !w.is_empty() && judged_at(a, init);
            let dev = judged.then(|| {
                w.iter()
                    .map(|v| (v - init).abs() / init.abs())
                    .fold(0.0, f64::max)
            });
            ActuatorCurrent {
                name: names[a].clone(),
                initial_a: init,
                min_a: w.iter().copied().fold(f64::INFINITY, f64::min).min(init),
                max_a: w
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max)
                    .max(init),
                max_relative_deviation: dev,
                judged,
            }
        })
        .collect();
    let current_rule_holds = first_deviation.is_none();
    let failure = failure.or(first_deviation);
    let current_traces = if options.record_traces {
        (0..n)
            .map(|a| Series {
                name: format!("{} current", names[a]),
                unit: "A",
                time_s: window_times.clone(),
                values: windows[a].clone(),
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok(StaticHoldReport {
        stable: failure.is_none(),
        failure,
        current_rule_holds,
        slips,
        slides,
        initial_grip: held.grip().status.clone(),
        least_cone_margin_n: least,
        actuators,
        simulated_s: done_steps as f64 * period,
        steps: done_steps,
        current_traces,
    })
}
