//! Actuator reference trajectories for a gesture: open, preshape, close, squeeze, hold.
//!
//! A [`Trajectory`] passes through knots `(t_k, u_k)` (actuator positions, rad) and moves
//! between consecutive knots on a minimum-jerk profile,
//! `u(t) = u_k + (u_{k+1} - u_k) s(tau)`, `s = 10 tau^3 - 15 tau^4 + 6 tau^5`,
//! `tau = (t - t_k) / (t_{k+1} - t_k)`: zero velocity and acceleration at every knot, the
//! peak velocity `1.875 |du| / T` at mid-segment. A zero-length segment is a jump. Before the
//! first knot the trajectory rests at it, after the last at that one.
//!
//! A gesture ([`Trajectory::gesture`]) has five phases: **open** (from the start pose to the
//! open hand), **preshape** (to the preshape), **close** (to the closed pose, e.g. first
//! contact from the grasp synthesis), **squeeze** (on past the closed pose by `squeeze_rad`
//! along each actuator's closing direction `sign(closed - preshape)`; actuators that do not
//! move in the close phase are not squeezed) and **hold** (the squeezed reference kept). The
//! squeeze reference may lie past an actuator's limit (against an object it is never reached;
//! the actuators' hard stops are not modelled).

use orchard_model::{ActuatorVector, HandModel};
use serde::Serialize;

use crate::error::ControlError;

/// A phase of a gesture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GesturePhase {
    Open,
    Preshape,
    Close,
    Squeeze,
    Hold,
}

/// Durations of the gesture's phases, s (each >= 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseDurations {
    pub open_s: f64,
    pub preshape_s: f64,
    pub close_s: f64,
    pub squeeze_s: f64,
    pub hold_s: f64,
}

/// A gesture's actuator poses (rad, actuator order) and timing.
#[derive(Clone, Debug, PartialEq)]
pub struct GestureSpec {
    /// Where the hand is when the gesture starts.
    pub start: ActuatorVector,
    pub open: ActuatorVector,
    pub preshape: ActuatorVector,
    pub closed: ActuatorVector,
    /// Reference offset past the closed pose, rad (>= 0).
    pub squeeze_rad: f64,
    pub durations: PhaseDurations,
}

/// A phase and its time span `[start_s, end_s]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseSpan {
    pub phase: GesturePhase,
    pub start_s: f64,
    pub end_s: f64,
}

/// A minimum-jerk trajectory through actuator-position knots (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    times: Vec<f64>,
    knots: Vec<ActuatorVector>,
    phases: Vec<PhaseSpan>,
}

/// The minimum-jerk blend `s(tau)` and its derivative `ds/dtau`.
fn min_jerk(tau: f64) -> (f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let t2 = t * t;
    (
        t2 * t * (10.0 - 15.0 * t + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * t + t2),
    )
}

impl Trajectory {
    /// A trajectory through `knots` at `times` (s, non-decreasing, finite; equal times make a
    /// jump), all knots of one length.
    pub fn through(
        times: Vec<f64>,
        knots: Vec<ActuatorVector>,
    ) -> Result<Trajectory, ControlError> {
        if times.is_empty() || times.len() != knots.len() {
            return Err(ControlError::argument(
                "knots",
                format!(
                    "{} times for {} knots (need at least one)",
                    times.len(),
                    knots.len()
                ),
            ));
        }
        let n = knots[0].len();
        for (k, (t, u)) in times.iter().zip(&knots).enumerate() {
            if !t.is_finite() || (k > 0 && *t < times[k - 1]) {
                return Err(ControlError::argument(
                    format!("times[{k}]"),
                    format!("{t} is not finite and non-decreasing"),
                ));
            }
            if u.len() != n {
                return Err(ControlError::argument(
                    format!("knots[{k}]"),
                    format!("{} entries, knots[0] has {n}", u.len()),
                ));
            }
            if let Some(i) = u.as_slice().iter().position(|x| !x.is_finite()) {
                return Err(ControlError::argument(
                    format!("knots[{k}][{i}]"),
                    "not a finite position",
                ));
            }
        }
        Ok(Trajectory {
            times,
            knots,
            phases: Vec::new(),
        })
    }

    /// The gesture trajectory of `spec` for `model`'s actuators. Errors: vectors of the wrong
    /// length, open/preshape/closed poses outside the actuator limits (the start and the
    /// squeeze may be outside), negative or non-finite durations or squeeze.
    pub fn gesture(model: &HandModel, spec: &GestureSpec) -> Result<Trajectory, ControlError> {
        let n = model.actuator_count();
        let poses = [
            ("start", &spec.start),
            ("open", &spec.open),
            ("preshape", &spec.preshape),
            ("closed", &spec.closed),
        ];
        for (what, u) in poses {
            if u.len() != n {
                return Err(ControlError::argument(
                    format!("gesture.{what}"),
                    format!("{} entries for {n} actuators", u.len()),
                ));
            }
            if what == "start" {
                continue;
            }
            for (a, act) in model.actuators().iter().enumerate() {
                if !act.limits.contains(u[a], 1e-9) || !u[a].is_finite() {
                    return Err(ControlError::argument(
                        format!("gesture.{what}[{a}] ({})", act.name),
                        format!(
                            "{} rad is outside the actuator limits [{}, {}] rad",
                            u[a], act.limits.lower, act.limits.upper
                        ),
                    ));
                }
            }
        }
        let d = &spec.durations;
        for (what, v) in [
            ("open_s", d.open_s),
            ("preshape_s", d.preshape_s),
            ("close_s", d.close_s),
            ("squeeze_s", d.squeeze_s),
            ("hold_s", d.hold_s),
            ("squeeze_rad", spec.squeeze_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::argument(
                    format!("gesture.{what}"),
                    format!("{v} must be finite and not negative"),
                ));
            }
        }
        let squeezed = ActuatorVector::from_vec(
            (0..n)
                .map(|a| {
                    let dir = spec.closed[a] - spec.preshape[a];
                    let sign = if dir > 0.0 {
                        1.0
                    } else if dir < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    spec.closed[a] + sign * spec.squeeze_rad
                })
                .collect(),
        );
        let mut t = 0.0;
        let mut times = vec![0.0];
        let mut knots = vec![spec.start.clone()];
        let mut phases = Vec::new();
        for (phase, dur, to) in [
            (GesturePhase::Open, d.open_s, &spec.open),
            (GesturePhase::Preshape, d.preshape_s, &spec.preshape),
            (GesturePhase::Close, d.close_s, &spec.closed),
            (GesturePhase::Squeeze, d.squeeze_s, &squeezed),
            (GesturePhase::Hold, d.hold_s, &squeezed),
        ] {
            phases.push(PhaseSpan {
                phase,
                start_s: t,
                end_s: t + dur,
            });
            t += dur;
            times.push(t);
            knots.push(to.clone());
        }
        let mut traj = Trajectory::through(times, knots)?;
        traj.phases = phases;
        Ok(traj)
    }

    /// Number of actuators.
    pub fn actuator_count(&self) -> usize {
        self.knots[0].len()
    }
    /// The first knot.
    pub fn start(&self) -> ActuatorVector {
        self.knots[0].clone()
    }
    /// The last knot.
    pub fn end(&self) -> ActuatorVector {
        self.knots[self.knots.len() - 1].clone()
    }
    /// Time of the last knot, s.
    pub fn duration_s(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
    /// The gesture phases (empty for [`Trajectory::through`]).
    pub fn phases(&self) -> &[PhaseSpan] {
        &self.phases
    }
    /// The phase at `t` (the later one on a boundary; `None` outside the gesture).
    pub fn phase_at(&self, t: f64) -> Option<GesturePhase> {
        self.phases
            .iter()
            .rev()
            .find(|p| t >= p.start_s && t <= p.end_s)
            .map(|p| p.phase)
    }
    /// Weight of the hold feed-forward at `t`: 0 before the squeeze, the minimum-jerk blend
    /// over it, 1 after (1 throughout for a trajectory without phases).
    pub fn feedforward_weight(&self, t: f64) -> f64 {
        match self
            .phases
            .iter()
            .find(|p| p.phase == GesturePhase::Squeeze)
        {
            None => 1.0,
            Some(p) if t < p.start_s => 0.0,
            Some(p) if t >= p.end_s => 1.0,
            Some(p) => min_jerk((t - p.start_s) / (p.end_s - p.start_s)).0,
        }
    }
    /// Position (rad) and velocity (rad/s) at `t`.
    pub fn sample(&self, t: f64) -> (ActuatorVector, ActuatorVector) {
        let n = self.actuator_count();
        let mut p = ActuatorVector::zeros(n);
        let mut v = ActuatorVector::zeros(n);
        self.sample_into(t, &mut p, &mut v);
        (p, v)
    }
    /// Position (rad) and velocity (rad/s) at `t`, into buffers of the actuator count.
    pub fn sample_into(
        &self,
        t: f64,
        position: &mut ActuatorVector,
        velocity: &mut ActuatorVector,
    ) {
        let last = self.times.len() - 1;
        // The segment [k, k+1] containing t (the last one starting at or before t).
        let k = match self.times.iter().rposition(|&tk| tk <= t) {
            None => {
                position
                    .as_mut_slice()
                    .copy_from_slice(self.knots[0].as_slice());
                velocity.as_mut_slice().fill(0.0);
                return;
            }
            Some(k) if k >= last => {
                position
                    .as_mut_slice()
                    .copy_from_slice(self.knots[last].as_slice());
                velocity.as_mut_slice().fill(0.0);
                return;
            }
            Some(k) => k,
        };
        let dt = self.times[k + 1] - self.times[k];
        let (s, ds) = min_jerk((t - self.times[k]) / dt);
        let (a, b) = (&self.knots[k], &self.knots[k + 1]);
        for i in 0..a.len() {
            let du = b[i] - a[i];
            position[i] = a[i] + du * s;
            velocity[i] = du * ds / dt;
        }
    }
}
