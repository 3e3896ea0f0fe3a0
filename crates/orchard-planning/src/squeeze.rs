//! The squeeze of a closed hand, the one definition of the held grip that grasp synthesis
//! judges and that the experiments hold.
//!
//! A position-servoed hand does not choose its contact forces: past first contact its servos
//! are commanded a little further along the gesture's synergy (the fastest actuator of the
//! synergy by [`SqueezeOptions::squeeze_rad`], the others in proportion), each servo adds the
//! feed-forward torque of the grip the analysis expects under the weight (the held grip of
//! `orchard_grasp::analysis`, optimised with its friction safety factor), and the contact forces
//! follow from the compliances of the contacts (Hertz normal, Mindlin tangential, torsion) and
//! of the servos (`orchard_grasp::compliant_grip`, paper section 4.5, eqs. 23-37). Every
//! contact the fingers press on carries a preload, so the grip survives a disturbance that the
//! lightest grip (every unneeded contact at zero force) would not.
//!
//! [`hold_cases`] applies each load case (the paper's 1.8 m/s² dynamic test, section 5.1) as
//! the extra inertial wrench `-m a` on the same command: the servos do not re-plan during the
//! move. Each case starts from the grip under the weight and the slip that grip left
//! (`orchard_grasp::compliant_grip_after`): a pad the squeeze slid onto its friction limit
//! sticks again under a load that does not push it on along its slip. A case holds when the
//! compliant grip finds an equilibrium with every loaded contact inside its friction
//! constraint (contacts may separate).
//!
//! Frames and units: SI; the problem and the wrenches are in the object frame O; squeeze and
//! deflections in rad (m for a linear actuator) per actuator, positive the way the synergy
//! closes.

use nalgebra::Vector6;
use orchard_grasp::analysis::GraspAnalysis;
use orchard_grasp::problem::GraspProblem;
use orchard_grasp::{
    compliant_grip, compliant_grip_after, CompliantGrip, CompliantGripOptions, GripCommand,
};
use orchard_model::ActuatorVector;
use serde::Serialize;

use crate::PlanningError;

/// How a closed hand squeezes its object.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SqueezeOptions {
    /// The squeeze command past first contact, rad: the actuator with the fastest closing
    /// speed of the gesture's synergy moves this far, the others in proportion (in [0, 10]).
    /// Default 0.05 rad: at the orchard hand's servo stiffness (1.0 N m/rad, `data/control.toml`)
    /// a spring torque of at most 0.05 N m, a third of the N20's 0.15 N m stall torque, the rest
    /// left for the load.
    pub squeeze_rad: f64,
    /// The object has slipped in the hand when a load moves it more than this, m: under the
    /// weight, from where the squeeze alone put it; under a dynamic case, from where it rests
    /// under the weight (motion from the fingers' compliance and from contacts sliding; the
    /// motion that the squeeze itself causes while the hand closes is grasp formation, not
    /// slip). Default 5 mm, and 5 deg for the turn: the held criterion of the MuJoCo hold test
    /// (README, the MuJoCo cross-check), so that both judge the same motion.
    pub max_object_shift_m: f64,
    /// The same for its rotation, rad.
    pub max_object_turn_rad: f64,
    /// Settings of the compliant grip (default: Coulomb sliding on, so that a pad pushed
    /// obliquely by the squeeze slides onto its friction limit instead of being reported as
    /// slipping at once).
    pub grip: CompliantGripOptions,
}

impl Default for SqueezeOptions {
    fn default() -> Self {
        SqueezeOptions {
            squeeze_rad: 0.05,
            max_object_shift_m: 0.005,
            max_object_turn_rad: 5f64.to_radians(),
            grip: CompliantGripOptions {
                coulomb_sliding: true,
                stiffness_tolerance: 1e-5,
                max_outer_iterations: 200,
                max_newton_iterations: 300,
                tolerance: 1e-8,
                ..CompliantGripOptions::default()
            },
        }
    }
}

impl SqueezeOptions {
    /// Checks the settings; errors name the field.
    pub fn validate(&self) -> Result<(), PlanningError> {
        if !(self.squeeze_rad.is_finite() && self.squeeze_rad >= 0.0 && self.squeeze_rad <= 10.0) {
            return Err(PlanningError::invalid(
                "squeeze.squeeze_rad",
                format!("must be in [0, 10] rad, got {}", self.squeeze_rad),
            ));
        }
        for (field, v) in [
            ("squeeze.max_object_shift_m", self.max_object_shift_m),
            ("squeeze.max_object_turn_rad", self.max_object_turn_rad),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanningError::invalid(
                    field,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// Why the object of `grip` has slipped in the hand (it moved or turned more than the
    /// limits from where it was in `reference`), or `None`.
    pub fn moved_too_far(&self, grip: &CompliantGrip, reference: &CompliantGrip) -> Option<String> {
        let (shift, turn) = object_motion(grip, reference);
        if shift > self.max_object_shift_m {
            Some(format!(
                "the object moves {:.2} mm in the hand (limit {:.2} mm)",
                shift * 1e3,
                self.max_object_shift_m * 1e3
            ))
        } else if turn > self.max_object_turn_rad {
            Some(format!(
                "the object turns {:.2} deg in the hand (limit {:.2} deg)",
                turn.to_degrees(),
                self.max_object_turn_rad.to_degrees()
            ))
        } else {
            None
        }
    }
}

/// How far the object of `grip` is from where it was in `reference`: shift (m) and turn (rad)
/// of the object displacement's difference.
pub fn object_motion(grip: &CompliantGrip, reference: &CompliantGrip) -> (f64, f64) {
    let d: [f64; 6] =
        std::array::from_fn(|k| grip.object_displacement[k] - reference.object_displacement[k]);
    (
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        (d[3] * d[3] + d[4] * d[4] + d[5] * d[5]).sqrt(),
    )
}

/// The squeeze command per actuator (rad): `squeeze_rad` times the synergy scaled to a largest
/// speed of 1 (all zero for an all-zero synergy).
pub fn squeeze_command(synergy: &ActuatorVector, squeeze_rad: f64) -> Vec<f64> {
    let top = synergy
        .as_slice()
        .iter()
        .fold(0.0_f64, |a, b| a.max(b.abs()));
    synergy
        .as_slice()
        .iter()
        .map(|v| {
            if top > 0.0 {
                squeeze_rad * v / top
            } else {
                0.0
            }
        })
        .collect()
}

/// The actuator torques (N m) of the grip the analysis expects under the weight: its held grip
/// (with the held-grip friction safety factor) when it has one and it is feasible, else the
/// main contact forces; `None` without hand data or without admissible forces.
pub fn expected_actuator_torques(analysis: &GraspAnalysis) -> Option<Vec<f64>> {
    let forces = analysis
        .held_grip
        .as_ref()
        .and_then(|h| h.forces.forces.as_ref())
        .or(analysis
            .force_optimization
            .as_ref()
            .and_then(|r| r.forces.as_ref()))?;
    if forces.actuators.is_empty() {
        return None;
    }
    Some(forces.actuators.iter().map(|a| a.torque).collect())
}

/// The servo command of a squeeze: `synergy` the closing speeds, `gaps` each contact's signed
/// distance at first contact (m; its negative is the initial penetration), `actuator_stiffness`
/// the servos' proportional stiffness (N m/rad), `feedforward` the expected actuator torques
/// (N m; `None`: zero).
pub fn grip_command(
    synergy: &ActuatorVector,
    gaps: &[f64],
    actuator_stiffness: &[f64],
    feedforward: Option<Vec<f64>>,
    options: &SqueezeOptions,
) -> Result<GripCommand, PlanningError> {
    // The sizes are checked, by field, where the command is solved (`compliant_grip`).
    options.validate()?;
    Ok(GripCommand {
        squeeze: squeeze_command(synergy, options.squeeze_rad),
        actuator_stiffness: actuator_stiffness.to_vec(),
        feedforward_torque: feedforward,
        initial_penetration: Some(gaps.iter().map(|g| -g).collect()),
        extra_wrench: [0.0; 6],
    })
}

/// The grip of the squeeze alone (no load, no feed-forward): where the closing hand puts the
/// object, the reference of the slip under the weight.
pub fn squeeze_only(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &SqueezeOptions,
) -> Result<CompliantGrip, PlanningError> {
    let base = problem.external_wrench().unwrap_or_else(Vector6::zeros);
    let mut c = command.clone();
    c.feedforward_torque = None;
    for k in 0..6 {
        c.extra_wrench[k] -= base[k];
    }
    squeeze(problem, &c, options)
}

/// The grip of `command` on `problem` (a problem with a hand and every contact's Hertz data)
/// under its main load (the weight).
pub fn squeeze(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &SqueezeOptions,
) -> Result<CompliantGrip, PlanningError> {
    Ok(compliant_grip(problem, command, &options.grip)?)
}

/// The same command held through each of the problem's load cases: per case, the grip with
/// the case's inertial wrench (the case's full wrench minus the main one) added, reached from
/// `weight`, the grip of `command` under the weight (module docs).
pub fn hold_cases(
    problem: &GraspProblem,
    command: &GripCommand,
    weight: &CompliantGrip,
    options: &SqueezeOptions,
) -> Result<Vec<CompliantGrip>, PlanningError> {
    let base = problem.external_wrench().unwrap_or_else(Vector6::zeros);
    let history = weight.history();
    problem
        .load_cases()
        .iter()
        .map(|case| {
            let w = problem
                .wrench_with_acceleration(Some(case.acceleration))
                .ok_or_else(|| {
                    PlanningError::invalid("problem.object.mass", "load cases need a mass")
                })?;
            let extra = w - base;
            let mut c = command.clone();
            for k in 0..6 {
                c.extra_wrench[k] += extra[k];
            }
            Ok(compliant_grip_after(problem, &c, &options.grip, &history)?)
        })
        .collect()
}

/// The least cone margin (N) over the loaded contacts of a grip (`None`: none loaded).
pub fn least_margin(grip: &CompliantGrip) -> Option<f64> {
    grip.contacts
        .iter()
        .filter(|c| c.normal_force > 0.0)
        .map(|c| c.cone_margin_n)
        .reduce(f64::min)
}

/// The largest actuator load of a grip as a fraction of the stall torque, with the actuator's
/// index (`None` without actuator limits).
pub fn peak_actuator_load(problem: &GraspProblem, grip: &CompliantGrip) -> Option<(usize, f64)> {
    let hand = problem.hand()?;
    grip.actuator_torques
        .iter()
        .zip(&hand.actuators)
        .enumerate()
        .map(|(i, (t, a))| (i, t.abs() / a.stall_torque))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fastest_actuator_of_the_synergy_moves_by_the_squeeze_and_the_others_in_proportion() {
        let s = ActuatorVector::from_slice(&[0.0, 2.0, 1.0, -0.5]);
        let c = squeeze_command(&s, 0.1);
        assert_eq!(c, vec![0.0, 0.1, 0.05, -0.025]);
        assert_eq!(
            squeeze_command(&ActuatorVector::from_slice(&[0.0, 0.0]), 0.1),
            vec![0.0, 0.0]
        );
    }

    #[test]
    fn a_squeeze_out_of_range_is_rejected_by_name() {
        for bad in [f64::NAN, -0.1, 11.0, f64::INFINITY] {
            let o = SqueezeOptions {
                squeeze_rad: bad,
                ..SqueezeOptions::default()
            };
            let e = o.validate().unwrap_err().to_string();
            assert!(e.contains("squeeze_rad"), "{e}");
        }
    }
}
