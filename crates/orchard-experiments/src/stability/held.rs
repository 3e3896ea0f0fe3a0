//! A held grasp: the compliant grip of a closed hand squeezed past first contact
//! (`orchard_grasp::compliant_grip`), and the simulation of its servos at the control rate
//! with the grip's linear response as the motors' load.
//!
//! # The loop (one control step)
//! The actuators' positions `u` come from `orchard_control::HandServo` (motor, driver, noisy
//! quantised sensor, feed-forward PID). The servo reference is the grip's equilibrium
//! `u_eq = u_contact + du_eq` and the feed-forward the torques the grip solution expects,
//! `tau0 = A^T J^T lambda0` (so the servo law is the solver's `K_u (s - du) + tau_ff`, see
//! `orchard_grasp::compliant_grip`). Contact forces and actuator loads follow linearly from
//! the actuators' deviation and the extra wrench on the object (object free to move):
//! `lambda = lambda0 + L_u (u - u_eq) + L_w w_d`, `tau_load = tau0 + M_u (u - u_eq) + M_w w_d`
//! (`orchard_grasp::GripLinearization`). Every step, every contact is checked against its
//! friction constraint (cone margin, limits at its own force).
//!
//! # Slip
//! A contact whose margin drops to zero starts to slide (a contact that rests on its friction
//! limit in the held grip, after sliding while the squeeze built up, is not watched: see
//! the linear grip's `margins`). The grip is then re-solved in full, with Coulomb sliding,
//! under the load of that moment, with the actuators where the loop has put them (pinned:
//! the object and its contacts settle much faster than the servos move; before, the re-solve
//! found the equilibrium the servos would settle to, and a grip that held there could still
//! be out of its cones at the servos' positions of that moment) and from the slip the grip
//! had left (`slide`, `HeldGrasp::solve_at`): the same judge as the grasp plan's
//! (`orchard_planning::squeeze`): when the re-solved grip holds and the object has moved at
//! most `max_object_shift_m` and turned at most `max_object_turn_rad` from where the held grip
//! put it, the contact has slid onto its friction limit and the object is still held (the loop
//! goes on with the re-solved grip, linearised there). Otherwise the object slips: in the
//! static hold the grip is then re-solved without the sliding contacts (the other contacts
//! take their load; the servo reference and feed-forward stay what the controller was given),
//! repeatedly while the re-solved grip has slipping contacts; a grip that cannot be re-solved,
//! or has no contact left, drops the object. The dynamic test ends the move there.

use nalgebra::{DMatrix, DVector, Isometry3, Vector3};
use orchard_control::{ControlParams, HandServo};
use orchard_grasp::problem::GraspProblem;
use orchard_grasp::{
    compliant_grip, compliant_grip_after, CompliantGrip, CompliantGripOptions, CompliantGripStatus,
    ContactState, GripCommand, GripHistory, GripLinearization,
};
use orchard_model::{ActuatorVector, HandModel};
use serde::Serialize;

use super::ExperimentError;

/// How a closed hand squeezes its object: the one definition, in grasp synthesis
/// (`orchard_planning::squeeze`), so that the experiments hold the grip the plan judged.
pub use orchard_planning::squeeze::SqueezeOptions;

/// A closed hand holding its object: the grasp problem, where the actuators first touched and
/// the squeeze, and the compliant grip that results.
#[derive(Clone, Debug)]
pub struct HeldGrasp {
    problem: GraspProblem,
    first_contact: ActuatorVector,
    squeeze: Vec<f64>,
    initial_penetration: Vec<f64>,
    actuator_stiffness: Vec<f64>,
    feedforward: Option<Vec<f64>>,
    hand_from_object: Isometry3<f64>,
    gravity_h: Vector3<f64>,
    grip: CompliantGrip,
    options: SqueezeOptions,
}

impl HeldGrasp {
    /// Squeezes the closed hand of `problem` (a problem with a hand and Hertz data, in O):
    /// `first_contact` the actuator positions at first contact (rad), `synergy` the closing
    /// speeds (the squeeze direction), `gaps` each contact's signed distance at first contact
    /// (m; its negative is the initial penetration), `servo` the hand's servos (their
    /// proportional stiffness), `hand_from_object` O in H and `gravity_h` gravity in H
    /// (m/s², the working orientation), `feedforward` the actuator torques the grasp analysis
    /// expects (N m; the controller's feed-forward, `None`: zero).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        problem: GraspProblem,
        first_contact: ActuatorVector,
        synergy: &ActuatorVector,
        gaps: &[f64],
        servo: &HandServo,
        feedforward: Option<Vec<f64>>,
        hand_from_object: Isometry3<f64>,
        gravity_h: Vector3<f64>,
        options: &SqueezeOptions,
    ) -> Result<HeldGrasp, ExperimentError> {
        let n = servo.actuator_count();
        if first_contact.len() != n || synergy.len() != n {
            return Err(ExperimentError::invalid(
                "first_contact/synergy",
                format!(
                    "{} and {} values for {n} actuators",
                    first_contact.len(),
                    synergy.len()
                ),
            ));
        }
        let actuator_stiffness = servo
            .servo_stiffness()
            .actuator_stiffness()
            .as_slice()
            .to_vec();
        let command = orchard_planning::squeeze::grip_command(
            synergy,
            gaps,
            &actuator_stiffness,
            feedforward.clone(),
            options,
        )?;
        let squeeze = command.squeeze.clone();
        let initial_penetration = command.initial_penetration.clone().unwrap_or_default();
        let all: Vec<usize> = (0..problem.contacts().len()).collect();
        let grip = settled(
            &problem,
            &command,
            &options.grip,
            solve_grip(&problem, &command, &options.grip, &all, 1.0, None)?,
        )?;
        Ok(HeldGrasp {
            problem,
            first_contact,
            squeeze,
            initial_penetration,
            actuator_stiffness,
            feedforward,
            hand_from_object,
            gravity_h,
            grip,
            options: *options,
        })
    }

    /// The grip solved with the contacts `keep` only and every friction coefficient times
    /// `friction_scale`.
    pub fn solve(
        &self,
        keep: &[usize],
        friction_scale: f64,
    ) -> Result<CompliantGrip, ExperimentError> {
        solve_grip(
            &self.problem,
            &self.command([0.0; 6]),
            &self.options.grip,
            keep,
            friction_scale,
            None,
        )
    }

    /// The grip of the contacts `keep` under the extra wrench `extra_wrench` (O), reached from
    /// an earlier grip of the same contacts whose slip and state `history` gives
    /// (`orchard_grasp::compliant_grip_after`: a load change on a grip already held).
    pub fn solve_after(
        &self,
        keep: &[usize],
        extra_wrench: [f64; 6],
        history: &GripHistory,
    ) -> Result<CompliantGrip, ExperimentError> {
        solve_grip(
            &self.problem,
            &self.command(extra_wrench),
            &self.options.grip,
            keep,
            1.0,
            Some(history),
        )
    }

    /// The grip of the contacts `keep` under the extra wrench `extra_wrench` (O) with the
    /// actuators held where they are, at `u` (rad; a servo as stiff as [`PINNED_STIFFNESS`]:
    /// the object and its contacts settle much faster than the servos move), reached from
    /// the earlier grip whose slip and state `history` gives.
    pub fn solve_at(
        &self,
        keep: &[usize],
        extra_wrench: [f64; 6],
        u: &[f64],
        history: &GripHistory,
    ) -> Result<CompliantGrip, ExperimentError> {
        if u.len() != self.first_contact.len() {
            return Err(ExperimentError::invalid(
                "u",
                format!(
                    "{} positions for {} actuators",
                    u.len(),
                    self.first_contact.len()
                ),
            ));
        }
        let command = GripCommand {
            squeeze: u
                .iter()
                .zip(self.first_contact.as_slice())
                .map(|(u, c)| u - c)
                .collect(),
            actuator_stiffness: vec![PINNED_STIFFNESS; u.len()],
            feedforward_torque: None,
            initial_penetration: Some(self.initial_penetration.clone()),
            extra_wrench,
        };
        solve_grip(
            &self.problem,
            &command,
            &self.options.grip,
            keep,
            1.0,
            Some(history),
        )
    }

    /// The servo command of the hold with `extra_wrench` on the object.
    fn command(&self, extra_wrench: [f64; 6]) -> GripCommand {
        GripCommand {
            squeeze: self.squeeze.clone(),
            actuator_stiffness: self.actuator_stiffness.clone(),
            feedforward_torque: self.feedforward.clone(),
            initial_penetration: Some(self.initial_penetration.clone()),
            extra_wrench,
        }
    }

    /// The same held grasp with every friction coefficient times `scale` (re-solved).
    pub fn with_friction_scale(&self, scale: f64) -> Result<HeldGrasp, ExperimentError> {
        let all: Vec<usize> = (0..self.problem.contacts().len()).collect();
        let mut held = self.clone();
        held.problem = subset_problem(&self.problem, &all, scale)?;
        let command = held.command([0.0; 6]);
        held.grip = settled(
            &held.problem,
            &command,
            &held.options.grip,
            held.solve(&all, 1.0)?,
        )?;
        Ok(held)
    }

    pub fn problem(&self) -> &GraspProblem {
        &self.problem
    }
    /// The grip with every contact.
    pub fn grip(&self) -> &CompliantGrip {
        &self.grip
    }
    /// Actuator positions at first contact, rad.
    pub fn first_contact(&self) -> &ActuatorVector {
        &self.first_contact
    }
    /// The squeeze command per actuator, rad.
    pub fn squeeze(&self) -> &[f64] {
        &self.squeeze
    }
    /// Proportional servo stiffness per actuator, N m/rad.
    pub fn actuator_stiffness(&self) -> &[f64] {
        &self.actuator_stiffness
    }
    /// O in H.
    pub fn hand_from_object(&self) -> &Isometry3<f64> {
        &self.hand_from_object
    }
    /// Gravity in H, m/s².
    pub fn gravity_h(&self) -> &Vector3<f64> {
        &self.gravity_h
    }
    /// The object's mass, kg.
    pub fn mass(&self) -> f64 {
        self.problem.object().mass().unwrap_or(0.0)
    }
    /// The servo reference of the hold: the grip's equilibrium `u_contact + du_eq`, rad.
    pub fn reference(&self) -> ActuatorVector {
        let mut u = self.first_contact.clone();
        for (a, d) in self.grip.actuator_deflection.iter().enumerate() {
            u[a] += d;
        }
        u
    }
    /// The feed-forward of the hold: the grip's actuator torques, N m (the analysis' torques
    /// plus the squeeze's spring torques at the equilibrium).
    pub fn feedforward(&self) -> ActuatorVector {
        ActuatorVector::from_slice(&self.grip.actuator_torques)
    }
}

/// `problem` with the contacts `keep` (in that order) and friction times `friction_scale`.
pub fn subset_problem(
    problem: &GraspProblem,
    keep: &[usize],
    friction_scale: f64,
) -> Result<GraspProblem, ExperimentError> {
    if !(friction_scale.is_finite() && friction_scale >= 0.0) {
        return Err(ExperimentError::invalid(
            "friction_scale",
            format!("must be finite and >= 0, got {friction_scale}"),
        ));
    }
    let hand = problem
        .hand()
        .ok_or_else(|| ExperimentError::invalid("problem.hand", "a held grasp needs the hand"))?;
    let contacts = problem.contacts();
    let mut offsets = Vec::with_capacity(contacts.len());
    let mut off = 0;
    for c in contacts {
        offsets.push(off);
        off += c.model.dim();
    }
    let mut rows = Vec::new();
    let mut kept = Vec::with_capacity(keep.len());
    for &i in keep {
        let c = contacts.get(i).ok_or_else(|| {
            ExperimentError::invalid("keep", format!("no contact {i} of {}", contacts.len()))
        })?;
        let mut c = *c;
        c.model = c.model.with_mu(c.model.mu() * friction_scale);
        kept.push(c);
        rows.extend(offsets[i]..offsets[i] + c.model.dim());
    }
    let jacobian = DMatrix::from_fn(rows.len(), hand.jacobian.ncols(), |r, c| {
        hand.jacobian[(rows[r], c)]
    });
    let mut hand = hand.clone();
    hand.jacobian = jacobian;
    let mut p = GraspProblem::new(problem.object().clone(), kept)?
        .with_contact_names(
            keep.iter()
                .map(|&i| problem.contact_names()[i].clone())
                .collect(),
        )?
        .with_contact_hertz(keep.iter().map(|&i| problem.contact_hertz()[i]).collect())?
        .with_hand(hand)?;
    if let Some(g) = problem.gravity() {
        p = p.with_gravity(g)?;
    }
    Ok(p)
}

/// The held grip `grip` (every contact of `problem`, under `command`) solved once more from the
/// slip it left (`orchard_grasp::compliant_grip_after`): the pads the squeeze slid onto their
/// friction limits keep only twice their limit as elastic load, so the grip's linear response
/// sees them stick across their slip as a pad that has slid does. Forces change by at most
/// 0.03 %. A grip that does not hold, or whose settled solve does not, is returned as it is.
fn settled(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &CompliantGripOptions,
    grip: CompliantGrip,
) -> Result<CompliantGrip, ExperimentError> {
    if !grip.status.holds() {
        return Ok(grip);
    }
    let again = compliant_grip_after(problem, command, options, &grip.history())?;
    Ok(if again.status.holds() { again } else { grip })
}

/// `command` holds every contact's initial penetration; the grip of the contacts `keep`
/// (from `history`, of those contacts, when given).
fn solve_grip(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &CompliantGripOptions,
    keep: &[usize],
    friction_scale: f64,
    history: Option<&GripHistory>,
) -> Result<CompliantGrip, ExperimentError> {
    let sub = subset_problem(problem, keep, friction_scale)?;
    let all = command.initial_penetration.as_deref().unwrap_or(&[]);
    let command = GripCommand {
        initial_penetration: Some(
            keep.iter()
                .map(|&i| all.get(i).copied().unwrap_or(0.0))
                .collect(),
        ),
        ..command.clone()
    };
    Ok(match history {
        Some(h) => compliant_grip_after(&sub, &command, options, h)?,
        None => compliant_grip(&sub, &command, options)?,
    })
}

/// A slip the simulation saw.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlipEvent {
    pub time_s: f64,
    /// The contacts that left their friction constraints.
    pub contacts: Vec<String>,
    /// What the grip did: `re-solved without them (status)` or `object dropped (why)`.
    pub outcome: String,
}

/// The linearised grip the loop runs on.
pub(crate) struct LinearGrip {
    pub keep: Vec<usize>,
    pub grip: CompliantGrip,
    lin: GripLinearization,
    lambda0: DVector<f64>,
    tau0: DVector<f64>,
    u_eq: DVector<f64>,
    /// The extra wrench the grip was solved under (O).
    w0: DVector<f64>,
    w_rel: DVector<f64>,
    // Buffers.
    du: DVector<f64>,
    pub lambda: DVector<f64>,
    pub tau: DVector<f64>,
}

impl LinearGrip {
    /// `None` when the grip does not restrain the object (no linear response).
    pub fn new(held: &HeldGrasp, grip: CompliantGrip, keep: Vec<usize>) -> Option<LinearGrip> {
        Self::new_at(held, grip, keep, DVector::zeros(6))
    }

    /// The grip `grip`, solved under the extra wrench `w0` (O), linearised there.
    pub fn new_at(
        held: &HeldGrasp,
        grip: CompliantGrip,
        keep: Vec<usize>,
        w0: DVector<f64>,
    ) -> Option<LinearGrip> {
        let lin = grip.linearization()?;
        let mut u_eq = held.first_contact.as_dvector().clone();
        for (a, d) in grip.actuator_deflection.iter().enumerate() {
            u_eq[a] += d;
        }
        let n = u_eq.len();
        Some(LinearGrip {
            lambda0: DVector::from_column_slice(&grip.lambda),
            tau0: DVector::from_column_slice(&grip.actuator_torques),
            lambda: DVector::zeros(grip.lambda.len()),
            tau: DVector::zeros(n),
            du: DVector::zeros(n),
            u_eq,
            w0,
            w_rel: DVector::zeros(6),
            lin,
            grip,
            keep,
        })
    }

    /// Contact forces and actuator loads at actuator positions `u` under the extra wrench
    /// `w_d` (O), into `self.lambda`, `self.tau`.
    pub fn evaluate(&mut self, u: &[f64], w_d: &DVector<f64>) {
        for (k, x) in self.du.iter_mut().enumerate() {
            *x = u[k] - self.u_eq[k];
        }
        self.w_rel.copy_from(w_d);
        self.w_rel -= &self.w0;
        self.lambda.copy_from(&self.lambda0);
        self.lambda.gemv(1.0, &self.lin.l_u, &self.du, 1.0);
        self.lambda.gemv(1.0, &self.lin.l_w, &self.w_rel, 1.0);
        self.tau.copy_from(&self.tau0);
        self.tau.gemv(1.0, &self.lin.m_u, &self.du, 1.0);
        self.tau.gemv(1.0, &self.lin.m_w, &self.w_rel, 1.0);
    }

    /// The loaded contacts' margins (N) at the last evaluation; a separated contact (no
    /// normal force) counts as margin 0 when it carried load in the solution. A contact that
    /// rests on its friction limit in the solution (it slid while the squeeze built up,
    /// `ContactState::AtFrictionLimit`) slides with its friction force on the limit (the
    /// regularised law's tangent is in the linear response): it is not watched for slip while it stays
    /// loaded (margin `+inf`); the others are, and the object must stay held.
    pub fn margins(&self) -> Vec<f64> {
        self.grip
            .cone_margins(self.lambda.as_slice())
            .into_iter()
            .zip(&self.grip.contacts)
            .map(|(m, c)| match m {
                Some(_) if c.state == ContactState::AtFrictionLimit => f64::INFINITY,
                Some(m) => m,
                None if c.normal_force > 0.0 => 0.0,
                None => f64::INFINITY,
            })
            .collect()
    }
}

/// The contacts of `grip` that are watched and out of their cones (margins <= 0), by index.
pub(crate) fn leaving(grip: &LinearGrip) -> Vec<usize> {
    grip.margins()
        .iter()
        .enumerate()
        .filter(|(_, m)| **m <= 0.0)
        .map(|(i, _)| i)
        .collect()
}

/// The most slides onto friction limits one hold or move may have; more count as a slip.
pub const MAX_SLIDES: usize = 8;

/// The stiffness of an actuator held where it is ([`HeldGrasp::solve_at`]), N m/rad: 10^6
/// times the servos' 1 N m/rad, so that the grip's torques (at most the 0.15 N m stall
/// torque) move it by at most 1.5e-7 rad, and a pad's force gives by about 1e-4 of itself
/// (its Hertz stiffness through a 50 mm lever is some 10-100 N m/rad).
pub const PINNED_STIFFNESS: f64 = 1e6;

/// After the watched contacts `out` of `grip` left their cones at time `time_s` under the
/// extra wrench `w_d` (O), the actuators at `u`: the grip re-solved with Coulomb sliding under
/// that load with the actuators held at `u`, from `grip`'s slip (module docs, "Slip"). `Ok((grip, event))`: the contacts slid onto their friction
/// limits and the object is still held; the new grip is linearised at `w_d` and evaluated at
/// `(u, w_d)`, where no watched contact is out of its cone. `Err(why)`: the object slips.
pub(crate) fn slide(
    held: &HeldGrasp,
    grip: &LinearGrip,
    out: &[usize],
    time_s: f64,
    u: &[f64],
    w_d: &DVector<f64>,
) -> Result<Result<(LinearGrip, SlipEvent), String>, ExperimentError> {
    let extra: [f64; 6] = std::array::from_fn(|k| w_d[k]);
    let new = held.solve_at(&grip.keep, extra, u, &grip.grip.history())?;
    if !new.status.holds() {
        return Ok(Err(format!(
            "re-solved with sliding, the grip {}",
            new.status
        )));
    }
    if let Some(m) = held.options.moved_too_far(&new, held.grip()) {
        return Ok(Err(m));
    }
    let status = new.status.to_string();
    let Some(mut lin) = LinearGrip::new_at(held, new, grip.keep.clone(), w_d.clone()) else {
        return Ok(Err(format!(
            "the re-solved grip ({status}) does not restrain the object"
        )));
    };
    // Solved at the servos' positions, so this is the solution itself (a check of the
    // linearisation's start).
    lin.evaluate(u, w_d);
    let still = leaving(&lin);
    if !still.is_empty() {
        let names: Vec<&str> = still
            .iter()
            .map(|&i| lin.grip.contacts[i].name.as_str())
            .collect();
        return Ok(Err(format!(
            "re-solved with sliding, {} still out of the friction cone at the servos' positions",
            names.join(", ")
        )));
    }
    let (shift, turn) = orchard_planning::squeeze::object_motion(&lin.grip, held.grip());
    let event = SlipEvent {
        time_s,
        contacts: out
            .iter()
            .map(|&i| grip.grip.contacts[i].name.clone())
            .collect(),
        outcome: format!(
            "slid onto the friction limit; held (the object moved {:.2} mm, turned {:.2} deg)",
            shift * 1e3,
            turn.to_degrees()
        ),
    };
    Ok(Ok((lin, event)))
}

/// Builds the servos of `model` with `params`, noise seeded with `seed`.
pub fn servo_for(
    model: &HandModel,
    params: &ControlParams,
    seed: u64,
) -> Result<HandServo, ExperimentError> {
    Ok(HandServo::new(model, params, seed)?)
}

/// A grip status that is no equilibrium for the loop.
pub(crate) fn unusable(status: &CompliantGripStatus) -> bool {
    matches!(status, CompliantGripStatus::NotConverged { .. })
}
