//! Dynamic stability (paper section 5.1): the hand moves 0.3 m at a constant 1.8 m/s² (0.58 s)
//! along +-x, +-y and +-z of the world W, the palm in the gesture's working orientation.
//!
//! # Frames
//! W: `z_W` up (against gravity); `x_W` the hand's `x_H` projected on the horizontal plane
//! (`y_H` when `x_H` is vertical), `y_W = z_W x x_W`. The paper fixes no heading about the
//! vertical; this choice is deterministic.
//!
//! # Model
//! In the accelerating hand the object feels the inertial force `-m a` on top of its weight
//! (no rotation of the hand, so no moment about the centre of mass). It enters the held grip
//! through its linear response ([`crate::stability::held`]): the grip is not re-optimised per
//! direction, the servos keep their reference and feed-forward and yield through their loop.
//! Each direction starts from the settled hold (`settle_s` with gravity only), then the
//! acceleration acts for `sqrt(2 d / a)`; the least cone margin over the move is reported. A
//! contact leaving its cone slides onto its friction limit when the grip re-solved with
//! sliding still holds the object within the plan's motion limits (5 mm, 5 deg by default;
//! [`crate::stability::held`], "Slip"): the move goes on, and the slide is reported; otherwise
//! the object slips and the contacts and time of the slip are reported. At most
//! [`crate::stability::held::MAX_SLIDES`] slides per move (more: the grip keeps sliding, a slip).

use nalgebra::{DVector, Vector3};
use orchard_control::ControlParams;
use orchard_model::{ActuatorVector, HandModel};
use serde::Serialize;

use super::held::{leaving, servo_for, slide, HeldGrasp, SlipEvent, MAX_SLIDES};
use super::static_hold::starting_grip;
use super::ExperimentError;

/// Settings of [`dynamic_test`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DynamicOptions {
    /// m/s² (paper: 1.8).
    pub acceleration: f64,
    /// Length of the move, m (paper: 0.3).
    pub distance_m: f64,
    /// Hold before the move, s.
    pub settle_s: f64,
}

impl Default for DynamicOptions {
    fn default() -> Self {
        DynamicOptions {
            acceleration: 1.8,
            distance_m: 0.3,
            settle_s: 0.2,
        }
    }
}

/// One direction of the move.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DirectionResult {
    /// `+x_w` ... `-z_w`.
    pub label: String,
    /// m/s², H.
    pub acceleration_h: [f64; 3],
    /// Least cone margin over the move and the contacts, N (`None`: no grip to move); 0 once
    /// a contact has slid onto its friction limit.
    pub least_cone_margin_n: Option<f64>,
    pub holds: bool,
    /// The first slip during the move, if any.
    pub slip: Option<SlipEvent>,
    /// Contacts that slid onto their friction limits with the object still held, in time order.
    pub slides: Vec<SlipEvent>,
    /// Why it fails, in words.
    pub reason: Option<String>,
}

/// The result of [`dynamic_test`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DynamicReport {
    /// Every direction holds.
    pub stable: bool,
    /// Duration of the move, s.
    pub move_s: f64,
    pub acceleration: f64,
    /// `x_W`, `y_W`, `z_W` in H.
    pub world_axes_h: [[f64; 3]; 3],
    pub directions: Vec<DirectionResult>,
    /// The failing directions with their reasons.
    pub failures: Vec<String>,
}

/// `x_W`, `y_W`, `z_W` in H for gravity `gravity_h` (module docs).
pub fn world_axes_h(gravity_h: &Vector3<f64>) -> [Vector3<f64>; 3] {
    let z = -gravity_h.try_normalize(1e-12).unwrap_or(-Vector3::z());
    let mut x = Vector3::x() - z * z.x;
    if x.norm() < 1e-6 {
        x = Vector3::y() - z * z.y;
    }
    let x = x.normalize();
    let y = z.cross(&x);
    [x, y, z]
}

/// The six moves of `held` (module docs); deterministic for `seed`.
pub fn dynamic_test(
    model: &HandModel,
    held: &HeldGrasp,
    params: &ControlParams,
    options: &DynamicOptions,
    seed: u64,
) -> Result<DynamicReport, ExperimentError> {
    for (name, v) in [
        ("acceleration", options.acceleration),
        ("distance_m", options.distance_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ExperimentError::invalid(
                name,
                format!("must be finite and > 0, got {v}"),
            ));
        }
    }
    if !(options.settle_s.is_finite() && options.settle_s >= 0.0) {
        return Err(ExperimentError::invalid(
            "settle_s",
            "must be finite and >= 0",
        ));
    }
    let move_s = (2.0 * options.distance_m / options.acceleration).sqrt();
    let axes = world_axes_h(held.gravity_h());
    let r_oh = held.hand_from_object().rotation.inverse();
    let mass = held.mass();
    let reference = held.reference();
    let feedforward = held.feedforward();
    let mut directions = Vec::with_capacity(6);
    for (d, (axis, sign)) in [
        (0, 1.0),
        (0, -1.0),
        (1, 1.0),
        (1, -1.0),
        (2, 1.0),
        (2, -1.0),
    ]
    .into_iter()
    .enumerate()
    {
        let label = format!(
            "{}{}_w",
            if sign > 0.0 { '+' } else { '-' },
            ["x", "y", "z"][axis]
        );
        let a_h = axes[axis] * (sign * options.acceleration);
        let a_o = r_oh * a_h;
        let inertial = DVector::from_column_slice(&[
            -mass * a_o.x,
            -mass * a_o.y,
            -mass * a_o.z,
            0.0,
            0.0,
            0.0,
        ]);
        let mut slips = Vec::new();
        let start = starting_grip(held, &mut slips)?;
        let mut grip = match start {
            Ok(g) if slips.is_empty() => g,
            other => {
                let reason = match other {
                    Err(reason) => format!("no grip to move: {reason}"),
                    Ok(_) => format!(
                        "the grip slips before the move ({})",
                        slips[0].contacts.join(", ")
                    ),
                };
                directions.push(DirectionResult {
                    label,
                    acceleration_h: a_h.into(),
                    least_cone_margin_n: None,
                    holds: false,
                    slip: slips.into_iter().next(),
                    slides: Vec::new(),
                    reason: Some(reason),
                });
                continue;
            }
        };
        let mut servo = servo_for(model, params, seed.wrapping_add(1 + d as u64))?;
        servo.reset(&reference)?;
        let period = servo.period_s();
        let settle = (options.settle_s / period).round() as usize;
        let moving = (move_s / period).round() as usize;
        let zero = DVector::zeros(6);
        let mut load = ActuatorVector::zeros(servo.actuator_count());
        let mut least = f64::INFINITY;
        let mut slip = None;
        let mut slides = Vec::new();
        for k in 0..settle + moving {
            let w = if k < settle { &zero } else { &inertial };
            let u = servo.positions();
            grip.evaluate(u.as_slice(), w);
            if k >= settle {
                let out = leaving(&grip);
                if !out.is_empty() {
                    let time_s = (k - settle) as f64 * period;
                    let slid = if slides.len() < MAX_SLIDES {
                        slide(held, &grip, &out, time_s, u.as_slice(), w)?
                    } else {
                        Err(format!("more than {MAX_SLIDES} slides in one move"))
                    };
                    match slid {
                        Ok((new, event)) => {
                            grip = new;
                            // The sliding contacts reached their cones: margin 0.
                            least = least.min(0.0);
                            slides.push(event);
                        }
                        Err(why) => {
                            slip = Some(SlipEvent {
                                time_s,
                                contacts: out
                                    .iter()
                                    .map(|&i| grip.grip.contacts[i].name.clone())
                                    .collect(),
                                outcome: why,
                            });
                            break;
                        }
                    }
                }
                if let Some(m) = grip
                    .margins()
                    .iter()
                    .copied()
                    .filter(|m| m.is_finite())
                    .reduce(f64::min)
                {
                    least = least.min(m);
                }
            }
            load.as_mut_slice().copy_from_slice(grip.tau.as_slice());
            servo.step(&reference, &feedforward, &load);
        }
        let holds = slip.is_none();
        let reason = slip.as_ref().map(|s| {
            format!(
                "{label}: {} slips {:.3} s into the move ({})",
                s.contacts.join(", "),
                s.time_s,
                s.outcome
            )
        });
        directions.push(DirectionResult {
            label,
            acceleration_h: a_h.into(),
            least_cone_margin_n: least.is_finite().then_some(least),
            holds,
            slip,
            slides,
            reason,
        });
    }
    let mut failures: Vec<String> = directions
        .iter()
        .filter(|d| !d.holds)
        .map(|d| {
            d.reason
                .clone()
                .unwrap_or_else(|| format!("{}: fails", d.label))
        })
        .collect();
    // A grip that could not be moved at all fails every direction for the same reason.
    failures.dedup();
    Ok(DynamicReport {
        stable: failures.is_empty(),
        move_s,
        acceleration: options.acceleration,
        world_axes_h: [axes[0].into(), axes[1].into(), axes[2].into()],
        directions,
        failures,
    })
}
