//! The grasp analysis pipeline: one function, [`analyze_grasp`], from a [`GraspProblem`] to a
//! serialisable SI report ([`GraspAnalysis`]). Both `orchard-hand grasp analyze` and
//! `orchard-planning` call it.
//!
//! # What it computes
//! 1. Grasp matrix rank and singular values, exact (SOCP) force closure with its linearised
//!    (LP) cross-check ([`crate::force_closure`]), the minimum friction coefficient, and the
//!    Ferrari-Canny quality ([`crate::quality`]), all for the contacts as given.
//! 2. With a load (a given wrench or gravity): the contact forces of the chosen objective
//!    (eq. 22, `G lambda + w = 0`, [`crate::optimize_grasp_forces`]), with the hand's joint and
//!    actuator loads when the problem has a hand, and each contact's Hertz patch and bruise
//!    check when it has Hertz data.
//! 3. With [`ContactLimits::HertzAtNormalForce`]: the torsion and rolling limits of soft and
//!    patch contacts follow their own normal force. The forces are solved, each such
//!    contact's Hertz patch is recomputed at its force (`e_n`, and `a` for patches), and the
//!    forces are solved again, until the normal forces settle (the largest difference between
//!    a contact's force and the force its patch was evaluated at below `tolerance` times the
//!    total normal force) or `max_iterations` solves; the [`ContactLimitReport`] says which and
//!    how many. The next patch force is the last force (a plain fixed-point step) or, once two
//!    followed solves are known and the last such step reduced the difference, a secant
//!    estimate of the fixed point in log force (fewer solves: a twisted pinch's torsion limit
//!    makes the plain step converge by only a factor 3 per solve). A contact carrying less than
//!    [`FORCE_FLOOR_FRACTION`] of the total normal force gets its patch at that floor (a
//!    patch at zero force has no size; its limits are zero anyway since they scale with
//!    `f_n`).
//! 4. With load cases (accelerations of the held object, e.g. the paper's 1.8 m/s² dynamic
//!    test, section 5.1): a position-servoed hand does not re-plan its grip during a move. The
//!    *held grip* is the static grip optimised under the main load with the friction safety
//!    factor [`HeldGripOptions::friction_safety_factor`] (default 1.5, so that the grip keeps
//!    a third of its friction in reserve for the disturbance); each case's inertial wrench
//!    `-m a` is then applied through the grasp stiffness (`K_G`, section 4.5,
//!    [`crate::stiffness::disturbance_response`]) with the contact stiffnesses of the held
//!    grip's Hertz patches and the hand's joint stiffnesses (rigid joints unless the problem
//!    gives servo stiffnesses), and the resulting forces are checked against the cones: the
//!    least cone margin and a verdict ([`HoldVerdict`]). The contact forces re-optimised for
//!    each case's full wrench (every contact on its slip boundary with the default
//!    objective) are kept only as the named upper bound `reoptimised_upper_bound`: what a hand
//!    that re-planned its grip for the case could at best do.
//!
//! Errors are bad input only (options out of range, or what the lower layers reject); every
//! outcome is a status in the report. SI units throughout (m, N, N m, Pa, kg, rad).

use std::fmt;

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use orchard_contact::hertz::{contact_stiffness, patch_model_from_hertz, soft_model_from_hertz};
use orchard_contact::{BruiseCheck, Contact, ContactModel, HertzPair};
use serde::Serialize;

use crate::cones::cone_margin;
use crate::force_closure::{
    force_closure, force_closure_linearised, minimum_friction, ClosureVerdict, ForceClosureOptions,
    ForceClosureReport, MinFrictionOptions, MinFrictionReport,
};
use crate::force_optimization::{
    optimize_grasp_forces, ContactForce, GfoObjective, GfoOptions, GfoReport, GfoStatus,
    GraspLoadCase,
};
use crate::problem::GraspProblem;
use crate::quality::{
    grasp_quality, primitive_wrenches, NotComputed, QualityError, QualityOptions, QualityReport,
};
use crate::stiffness::{disturbance_response, grasp_stiffness, GraspStiffness, ResponseStatus};
use crate::{GraspError, GraspMatrix, DEFAULT_EDGES};

/// Largest friction safety factor accepted.
pub const MAX_FRICTION_SAFETY_FACTOR: f64 = 100.0;
/// Default bound on the total normal force of the max-margin objective, N: a firm fingertip
/// grip of a fruit (several times the 3.4 N that holds the 138 g citrus with mu = 0.4) and
/// well below the pads' bruise force.
pub const DEFAULT_MAX_TOTAL_NORMAL_FORCE: f64 = 10.0;
/// Largest bound on the total normal force of the max-margin objective, N.
pub const MAX_TOTAL_NORMAL_FORCE: f64 = 1e6;
/// A contact below this fraction of the total normal force gets its Hertz patch at the
/// fraction (see the [module docs](self)).
pub const FORCE_FLOOR_FRACTION: f64 = 1e-6;

/// Where the torsion and rolling limits of soft and patch contacts come from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ContactLimits {
    /// The contact models as given.
    AsGiven,
    /// Contacts with Hertz data follow their own normal force ([module docs](self), item 3).
    HertzAtNormalForce {
        /// Most force solves (>= 1).
        max_iterations: usize,
        /// Settled when the largest difference between a following contact's normal force
        /// and the force its patch was evaluated at is below `tolerance` times the total
        /// normal force (in (0, 1)).
        tolerance: f64,
    },
}

impl ContactLimits {
    /// Follow the force, up to 50 solves, settled at a relative change of 1e-6.
    pub const FOLLOW_FORCE: ContactLimits = ContactLimits::HertzAtNormalForce {
        max_iterations: 50,
        tolerance: 1e-6,
    };
}

/// Settings of the held grip of the load cases.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HeldGripOptions {
    /// Friction safety factor of the static grip that is held through the load cases (>= 1;
    /// default 1.5: the grip uses at most two thirds of the available friction before the
    /// move starts).
    pub friction_safety_factor: f64,
}

impl Default for HeldGripOptions {
    fn default() -> Self {
        HeldGripOptions {
            friction_safety_factor: 1.5,
        }
    }
}

/// Settings of [`analyze_grasp`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AnalysisOptions {
    /// Objective of the contact-force optimisation.
    pub objective: GfoObjective,
    /// The cones of the force optimisation use `mu / friction_safety_factor` (in
    /// `[1, MAX_FRICTION_SAFETY_FACTOR]`).
    pub friction_safety_factor: f64,
    /// Whether the hand's actuator torque limits are constraints (with a hand).
    pub enforce_actuator_limits: bool,
    pub closure: ForceClosureOptions,
    pub min_friction: MinFrictionOptions,
    /// Quality settings; the length scale is the object's (when it has one).
    pub quality: QualityOptions,
    pub contact_limits: ContactLimits,
    pub held_grip: HeldGripOptions,
    /// Which of the secondary analyses run (all by default; grasp synthesis scores its
    /// candidates without them and analyses the chosen grasp in full).
    pub parts: AnalysisParts,
}

/// The analyses besides the exact closure test and the forces.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AnalysisParts {
    /// The linearised (LP) closure cross-check.
    pub linearised_check: bool,
    /// The minimum friction coefficient.
    pub min_friction: bool,
    /// The Ferrari-Canny quality (epsilons, volume).
    pub quality: bool,
    /// The forces re-optimised for each load case (`reoptimised_upper_bound`); the held grip
    /// of the load cases is always evaluated.
    pub load_case_upper_bounds: bool,
}

impl AnalysisParts {
    /// Every analysis.
    pub const ALL: AnalysisParts = AnalysisParts {
        linearised_check: true,
        min_friction: true,
        quality: true,
        load_case_upper_bounds: true,
    };
    /// Closure, the forces and the held grip of the load cases only (no re-optimised upper
    /// bounds: one force solve per case fewer, the costliest part of a candidate's analysis).
    pub const FORCES_ONLY: AnalysisParts = AnalysisParts {
        linearised_check: false,
        min_friction: false,
        quality: false,
        load_case_upper_bounds: false,
    };
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            objective: GfoObjective::MinTotalNormalForce,
            friction_safety_factor: 1.0,
            enforce_actuator_limits: true,
            closure: ForceClosureOptions::default(),
            min_friction: MinFrictionOptions::default(),
            quality: QualityOptions::default(),
            contact_limits: ContactLimits::AsGiven,
            held_grip: HeldGripOptions::default(),
            parts: AnalysisParts::ALL,
        }
    }
}

fn safety_factor(field: &str, f: f64) -> Result<(), GraspError> {
    if f.is_finite() && (1.0..=MAX_FRICTION_SAFETY_FACTOR).contains(&f) {
        Ok(())
    } else {
        Err(GraspError::invalid(
            field,
            format!("must be in [1, {MAX_FRICTION_SAFETY_FACTOR}], got {f}"),
        ))
    }
}

impl AnalysisOptions {
    /// Checks the settings; errors name the field. NaN is rejected everywhere.
    pub fn validate(&self) -> Result<(), GraspError> {
        safety_factor("friction_safety_factor", self.friction_safety_factor)?;
        safety_factor(
            "held_grip.friction_safety_factor",
            self.held_grip.friction_safety_factor,
        )?;
        if let GfoObjective::MaxMinMargin {
            max_total_normal_force: b,
        } = self.objective
        {
            if !(b.is_finite() && b > 0.0 && b <= MAX_TOTAL_NORMAL_FORCE) {
                return Err(GraspError::invalid(
                    "max_total_normal_force",
                    format!("must be in (0, {MAX_TOTAL_NORMAL_FORCE}] N, got {b}"),
                ));
            }
        }
        if let ContactLimits::HertzAtNormalForce {
            max_iterations,
            tolerance,
        } = self.contact_limits
        {
            if !(1..=1000).contains(&max_iterations) {
                return Err(GraspError::invalid(
                    "contact_limits.max_iterations",
                    format!("must be in [1, 1000], got {max_iterations}"),
                ));
            }
            if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
                return Err(GraspError::invalid(
                    "contact_limits.tolerance",
                    format!("must be in (0, 1), got {tolerance}"),
                ));
            }
        }
        Ok(())
    }

    fn gfo(&self, friction_safety_factor: f64) -> GfoOptions {
        GfoOptions {
            objective: self.objective,
            friction_safety_factor,
            enforce_actuator_limits: self.enforce_actuator_limits,
            ..GfoOptions::default()
        }
    }
}

/// The object as analysed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectSummary {
    pub name: String,
    /// m, object frame.
    pub center_of_mass: [f64; 3],
    /// kg.
    pub mass: Option<f64>,
    /// Torque length scale of the quality measures, m.
    pub length_scale: Option<f64>,
}

/// A contact as given.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactSummary {
    pub name: String,
    pub model: &'static str,
    /// m, object frame.
    pub position: [f64; 3],
    /// Unit inward normal `n`, object frame.
    pub normal: [f64; 3],
    /// Contact-frame tangent `t` (object frame); `t x tau = n`.
    pub tangent_t: [f64; 3],
    /// Contact-frame tangent `tau` (object frame).
    pub tangent_tau: [f64; 3],
    pub friction: f64,
    /// The full model with its parameters (m).
    pub parameters: ContactModel,
}

/// Forces at one contact, with its name.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NamedContactForce {
    pub name: String,
    #[serde(flatten)]
    pub force: ContactForce,
    /// With Hertz data: the peak pressure against the object material's allowable pressure
    /// (`null` when unknown or without normal force).
    pub bruise_check: Option<BruiseCheck>,
}

/// Whether the contact limits settled ([`ContactLimits::HertzAtNormalForce`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum ContactLimitStatus {
    /// The normal forces changed by less than the tolerance in the last solve.
    Settled,
    /// `max_iterations` solves without settling; `relative_change` is the last change.
    NotSettled { relative_change: f64 },
    /// A solve was not optimal, so there was no force to follow.
    Stopped { reason: String },
}

impl fmt::Display for ContactLimitStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ContactLimitStatus::Settled => write!(f, "settled"),
            ContactLimitStatus::NotSettled { relative_change } => {
                write!(
                    f,
                    "not settled (last relative change {relative_change:.1e})"
                )
            }
            ContactLimitStatus::Stopped { reason } => write!(f, "stopped ({reason})"),
        }
    }
}

/// The fixed point of patch size and normal force.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactLimitReport {
    pub status: ContactLimitStatus,
    /// Force solves made (the first with the models as given).
    pub iterations: usize,
    /// Indices of the contacts whose limits follow their force.
    pub following: Vec<usize>,
    /// The models of the reported solve, per contact.
    pub models: Vec<ContactModel>,
    /// The normal force (N) each following contact's patch was evaluated at for that solve
    /// (`null` for the others and for the models as given).
    pub evaluated_at: Vec<Option<f64>>,
}

/// The outcome of one force solve, with the contact models it used.
struct Solve {
    report: GfoReport,
    contacts: Vec<Contact>,
    limits: Option<ContactLimitReport>,
}

/// Per contact, its Hertz pair when its limits follow the force.
fn following(problem: &GraspProblem, limits: &ContactLimits) -> Vec<Option<HertzPair>> {
    match limits {
        ContactLimits::AsGiven => vec![None; problem.contacts().len()],
        ContactLimits::HertzAtNormalForce { .. } => problem
            .contacts()
            .iter()
            .zip(problem.contact_hertz())
            .map(|(c, h)| match (c.model, h) {
                (ContactModel::Soft { .. } | ContactModel::Patch { .. }, Some(h)) => Some(h.pair),
                _ => None,
            })
            .collect(),
    }
}

/// `model`'s limits recomputed from the Hertz patch of `pair` at `force` (also used by
/// [`crate::compliant_grip`]).
pub(crate) fn model_at(
    model: &ContactModel,
    pair: &HertzPair,
    force: f64,
) -> Result<ContactModel, GraspError> {
    let patch = pair
        .at_force(force)
        .map_err(|e| GraspError::invalid("hertz", e.to_string()))?;
    model_at_patch(model, &patch)
}

/// `model` (a soft or patch contact) with its torsion and rolling limits from `patch`; other
/// models as they are.
pub(crate) fn model_at_patch(
    model: &ContactModel,
    patch: &orchard_contact::HertzPatch,
) -> Result<ContactModel, GraspError> {
    let m = match *model {
        ContactModel::Soft { mu, .. } => soft_model_from_hertz(patch, mu),
        ContactModel::Patch {
            mu, rolling_factor, ..
        } => patch_model_from_hertz(patch, mu, rolling_factor),
        other => Ok(other),
    };
    m.map_err(|e| GraspError::invalid("contact_limits", e.to_string()))
}

fn solve_forces(
    problem: &GraspProblem,
    wrench: Vector6<f64>,
    gfo: &GfoOptions,
    limits: &ContactLimits,
) -> Result<Solve, GraspError> {
    let hertz: Vec<Option<HertzPair>> = problem
        .contact_hertz()
        .iter()
        .map(|h| h.map(|h| h.pair))
        .collect();
    let any_hertz = hertz.iter().any(Option::is_some);
    let com = problem.object().center_of_mass();
    let solve = |contacts: &[Contact]| {
        optimize_grasp_forces(
            &GraspLoadCase {
                contacts,
                center_of_mass: com,
                external_wrench: wrench,
                hand: problem.hand(),
                hertz: any_hertz.then_some(hertz.as_slice()),
            },
            gfo,
        )
    };
    let follow = following(problem, limits);
    let indices: Vec<usize> = (0..follow.len()).filter(|&i| follow[i].is_some()).collect();
    let ContactLimits::HertzAtNormalForce {
        max_iterations,
        tolerance,
    } = *limits
    else {
        let contacts = problem.contacts().to_vec();
        return Ok(Solve {
            report: solve(&contacts)?,
            contacts,
            limits: None,
        });
    };
    let mut models: Vec<ContactModel> = problem.contacts().iter().map(|c| c.model).collect();
    let mut evaluated_at: Vec<Option<f64>> = vec![None; models.len()];
    // The last solve whose patches followed a force: (forces evaluated at, forces found), for
    // the secant step; and the previous residual, to fall back to plain steps.
    let mut last_pair: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut last_residual = f64::INFINITY;
    let mut iterations = 0;
    loop {
        let contacts = problem.with_models(&models);
        let report = solve(&contacts)?;
        iterations += 1;
        let done = |status: ContactLimitStatus, report: GfoReport, contacts: Vec<Contact>| {
            Ok(Solve {
                report,
                contacts,
                limits: Some(ContactLimitReport {
                    status,
                    iterations,
                    following: indices.clone(),
                    models: models.clone(),
                    evaluated_at: evaluated_at.clone(),
                }),
            })
        };
        let forces: Vec<f64> = match (&report.status, &report.forces) {
            (GfoStatus::Optimal, Some(f)) => f.contacts.iter().map(|c| c.normal_force).collect(),
            (status, _) => {
                let reason = gfo_status_text(status);
                return done(
                    ContactLimitStatus::Stopped {
                        reason: format!("force solve {iterations}: {reason}"),
                    },
                    report,
                    contacts,
                );
            }
        };
        let total: f64 = forces.iter().map(|f| f.max(0.0)).sum();
        if indices.is_empty() {
            return done(ContactLimitStatus::Settled, report, contacts);
        }
        // The fixed-point residual: how far each following contact's force is from the force
        // its patch was evaluated at (none on the first solve, with the models as given).
        let residual = indices.iter().all(|&i| evaluated_at[i].is_some()).then(|| {
            indices
                .iter()
                .map(|&i| (forces[i] - evaluated_at[i].unwrap_or(0.0)).abs())
                .fold(0.0, f64::max)
                / total.max(f64::MIN_POSITIVE)
        });
        if let Some(c) = residual {
            if c <= tolerance {
                return done(ContactLimitStatus::Settled, report, contacts);
            }
            if iterations >= max_iterations {
                return done(
                    ContactLimitStatus::NotSettled { relative_change: c },
                    report,
                    contacts,
                );
            }
        } else if iterations >= max_iterations {
            return done(
                ContactLimitStatus::NotSettled {
                    relative_change: f64::INFINITY,
                },
                report,
                contacts,
            );
        }
        let floor = FORCE_FLOOR_FRACTION * total.max(f64::MIN_POSITIVE);
        // Plain step (each patch at its last force), or a secant step on the fixed point once
        // two followed solves are known and the last secant step did not make things worse.
        let use_secant = residual.is_some_and(|c| c < last_residual);
        let current: Option<(Vec<f64>, Vec<f64>)> = residual.map(|_| {
            let at = indices
                .iter()
                .map(|&i| evaluated_at[i].unwrap_or(floor))
                .collect();
            let found = indices.iter().map(|&i| forces[i]).collect();
            (at, found)
        });
        for (k, &i) in indices.iter().enumerate() {
            let plain = forces[i].max(floor);
            let f = match (&last_pair, &current) {
                (Some((e0, f0)), Some((e1, f1))) if use_secant => {
                    secant_fixed_point(e0[k], f0[k], e1[k], f1[k], floor).unwrap_or(plain)
                }
                _ => plain,
            };
            let pair = follow[i].as_ref().expect("following contacts have a pair");
            models[i] = model_at(&problem.contacts()[i].model, pair, f)?;
            evaluated_at[i] = Some(f);
        }
        if let Some(c) = residual {
            last_residual = c;
        }
        if current.is_some() {
            last_pair = current;
        }
    }
}

/// The secant estimate of the fixed point `e = F(e)` of one contact's force from two solves
/// (patch at `e0` gave `f0`, at `e1` gave `f1`), in log space (the patch limits are powers of
/// the force, so `ln F` is nearly linear in `ln e`), limited to a factor 10 from `f1`. `None`
/// when the slope is undefined, not below 0.9, or a force is at the floor.
fn secant_fixed_point(e0: f64, f0: f64, e1: f64, f1: f64, floor: f64) -> Option<f64> {
    if [e0, f0, e1, f1]
        .iter()
        .any(|&x| !(x > floor && x.is_finite()))
    {
        return None;
    }
    let (x0, y0, x1, y1) = (e0.ln(), f0.ln(), e1.ln(), f1.ln());
    let dx = x1 - x0;
    if dx.abs() < 1e-12 {
        return None;
    }
    let slope = (y1 - y0) / dx;
    if !(slope.is_finite() && slope < 0.9) {
        return None;
    }
    let x = x1 + (y1 - x1) / (1.0 - slope);
    let limit = std::f64::consts::LN_10;
    Some(x.clamp(y1 - limit, y1 + limit).exp())
}

fn named_forces(problem: &GraspProblem, forces: &[ContactForce]) -> Vec<NamedContactForce> {
    forces
        .iter()
        .zip(problem.contact_names())
        .zip(problem.contact_hertz())
        .map(|((c, n), h)| NamedContactForce {
            name: n.clone(),
            force: c.clone(),
            bruise_check: match (&c.hertz, h.and_then(|h| h.allowable_pressure)) {
                (Some(patch), Some(p)) => patch.bruise_check(p).ok(),
                _ => None,
            },
        })
        .collect()
}

/// The verdict of a held grip under one load case.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum HoldVerdict {
    /// Every contact stays strictly inside its cone (and, with a hand, every actuator within
    /// its torque limit).
    Holds,
    /// These contacts leave their cones (slip, roll or separate).
    Slips { contacts: Vec<String> },
    /// The cones hold but these actuators exceed their torque limits.
    ActuatorLimits { actuators: Vec<String> },
    /// No response could be computed.
    NotEvaluated { reason: String },
}

impl fmt::Display for HoldVerdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HoldVerdict::Holds => write!(f, "holds"),
            HoldVerdict::Slips { contacts } => write!(f, "slips ({})", contacts.join(" ")),
            HoldVerdict::ActuatorLimits { actuators } => {
                write!(f, "actuator limits ({})", actuators.join(" "))
            }
            HoldVerdict::NotEvaluated { reason } => write!(f, "not evaluated ({reason})"),
        }
    }
}

/// The held grip under one load case ([module docs](self), item 4).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeldGripResponse {
    pub verdict: HoldVerdict,
    /// Smallest cone margin over the contacts, N (negative: outside).
    pub least_cone_margin: Option<f64>,
    /// Cone margin per contact, N.
    pub cone_margins: Vec<f64>,
    /// Per contact `[f_t f_tau f_n m_t m_tau m_n]` (N, N m, contact frame) of the held grip
    /// plus the stiffness response.
    pub contact_wrenches: Vec<[f64; 6]>,
    /// Object displacement `[translation (m); rotation (rad)]` under the disturbance.
    pub object_displacement: Option<[f64; 6]>,
    /// Largest `|tau_u| / stall` over the actuators (with a hand).
    pub peak_actuator_load_ratio: Option<f64>,
    /// `||G lambda + w||` of the case's full wrench (N, N m): the response re-checked.
    pub equilibrium_residual: Option<f64>,
    /// Largest Hertz peak pressure over the contacts, Pa (with Hertz data).
    pub max_peak_pressure: Option<f64>,
}

impl HeldGripResponse {
    fn not_evaluated(reason: impl Into<String>) -> Self {
        HeldGripResponse {
            verdict: HoldVerdict::NotEvaluated {
                reason: reason.into(),
            },
            least_cone_margin: None,
            cone_margins: Vec::new(),
            contact_wrenches: Vec::new(),
            object_displacement: None,
            peak_actuator_load_ratio: None,
            equilibrium_residual: None,
            max_peak_pressure: None,
        }
    }
}

/// The static grip held through the load cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeldGrip {
    pub friction_safety_factor: f64,
    /// The grip: forces optimised under the main load with that safety factor.
    pub forces: GfoReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_limits: Option<ContactLimitReport>,
    /// Whether the joints were taken as rigid (no servo stiffness in the problem).
    pub rigid_joints: bool,
    /// Eigenvalues of the length-normalised grasp stiffness, N/m, ascending (when computed).
    pub stiffness_eigenvalues: Option<[f64; 6]>,
}

/// One load case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadCaseReport {
    pub label: String,
    /// m/s², object frame.
    pub acceleration: [f64; 3],
    /// The case's full external wrench `[force (N); moment about the centre (N m)]`.
    pub external_wrench: [f64; 6],
    /// The held grip under this case.
    pub held_grip: HeldGripResponse,
    /// Forces re-optimised for this case's wrench: an upper bound of what the grip can hold,
    /// not what a position-servoed hand does (`None`: not evaluated,
    /// [`AnalysisParts::load_case_upper_bounds`] off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reoptimised_upper_bound: Option<GfoReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reoptimised_contact_limits: Option<ContactLimitReport>,
}

/// Over the load cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadCaseSummary {
    pub cases: usize,
    /// Cases the held grip holds.
    pub held: usize,
    /// Cases whose re-optimised upper bound is optimal (`None`: not evaluated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_bound_feasible: Option<usize>,
    /// Smallest held-grip cone margin over the cases, N.
    pub least_cone_margin: Option<f64>,
    /// Largest Hertz peak pressure of the held grip over the cases, Pa.
    pub max_peak_pressure: Option<f64>,
}

/// The report of [`analyze_grasp`]: headline fields first, the full sub-reports after. SI.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraspAnalysis {
    pub object: ObjectSummary,
    pub contact_count: usize,
    pub contacts: Vec<ContactSummary>,
    /// Rank of the (normalised) grasp matrix.
    pub grasp_matrix_rank: usize,
    /// Singular values of the normalised grasp matrix (moment rows divided by the grasp's
    /// length scale, torsion/rolling columns by their capacity lengths), descending.
    pub singular_values: Vec<f64>,
    /// Exact (SOCP) force closure: `true`, `false`, or `null` when the test was undecided
    /// (see `force_closure_verdict` and `closure.status`).
    pub force_closure: Option<bool>,
    /// The same as a word: `yes`, `no` or `undecided`.
    pub force_closure_verdict: ClosureVerdict,
    /// Closure margin, as a fraction of the total normal force (> 0 iff force closure), when
    /// rank G = 6 and the program was solved; `null` otherwise.
    pub margin: Option<f64>,
    /// With rank G < 6: the program's margin, which measures internal forces only and says
    /// nothing about closure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub internal_force_margin: Option<f64>,
    /// Ferrari-Canny epsilon of the L1 grasp wrench space; `null` when not available.
    pub epsilon_l1: Option<f64>,
    /// Ferrari-Canny epsilon of the L-infinity grasp wrench space; `null` when not available.
    pub epsilon_linf: Option<f64>,
    /// Volume of the L1 grasp wrench space (N^6 in the scaled coordinates); `null` when not
    /// available.
    pub volume: Option<f64>,
    /// Smallest common friction coefficient giving force closure; `null` if it never closes.
    pub min_friction: Option<f64>,
    /// With a load: per-contact forces of the chosen objective; `null` when not optimal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_forces: Option<Option<Vec<NamedContactForce>>>,
    /// With a load: the total normal force of that solution, N; `null` when not optimal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_normal_force: Option<Option<f64>>,
    /// The external wrench of the main load `[fx fy fz mx my mz]`, N and N m about the centre
    /// of mass.
    pub wrench: Option<[f64; 6]>,
    pub closure: ForceClosureReport,
    /// The linearised cross-check (`null` when not asked for).
    pub closure_linearised: Option<ForceClosureReport>,
    /// The minimum friction search (`null` when not asked for).
    pub min_friction_report: Option<MinFrictionReport>,
    /// Whether the quality below was computed, and why not.
    pub quality_outcome: QualityOutcome,
    /// Ferrari-Canny quality (torques divided by the object's `length_scale`); `null` when not
    /// requested or not computed (`quality_outcome` says why). Within it, a figure that could
    /// not be computed (e.g. the volume of a hull beyond its facet cap) is `null` with its own
    /// reason (`volume_not_computed`, `linf_not_computed`).
    pub quality: Option<QualityReport>,
    pub force_optimization: Option<GfoReport>,
    /// With [`ContactLimits::HertzAtNormalForce`]: the fixed point of the main solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_limits: Option<ContactLimitReport>,
    /// With load cases: the static grip held through them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_grip: Option<HeldGrip>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub load_cases: Vec<LoadCaseReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_case_summary: Option<LoadCaseSummary>,
    /// Remarks on the input (e.g. a normal pointing away from the centre of mass).
    pub warnings: Vec<String>,
    /// Why a field above is `null` although it was asked for.
    pub notes: Vec<String>,
}

/// Whether [`GraspAnalysis::quality`] was computed.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum QualityOutcome {
    /// Computed (some figures may still be `null` with their reason, see
    /// [`QualityReport::volume_not_computed`]).
    Computed,
    /// Not asked for ([`AnalysisParts::quality`]).
    NotRequested,
    /// Asked for but not computed: the wrench-space hull exceeded its facet cap or failed
    /// numerically. Closure, minimum friction and contact forces do not depend on it.
    NotComputed { reason: NotComputed },
}

impl fmt::Display for QualityOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            QualityOutcome::Computed => f.write_str("computed"),
            QualityOutcome::NotRequested => f.write_str("not requested"),
            QualityOutcome::NotComputed { reason } => write!(f, "{reason}"),
        }
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// A force-optimisation status in words (for the reasons of other statuses).
fn gfo_status_text(status: &GfoStatus) -> String {
    status.to_string()
}

/// The held grip's grasp matrix and stiffness, or why there is none.
struct HeldSetup {
    g: GraspMatrix,
    stiffness: GraspStiffness,
    lambda0: Vec<f64>,
}

fn held_setup(
    problem: &GraspProblem,
    held: &Solve,
) -> Result<Result<HeldSetup, String>, GraspError> {
    let Some(forces) = held.report.forces.as_ref() else {
        return Ok(Err(format!(
            "no held grip: {}",
            gfo_status_text(&held.report.status)
        )));
    };
    let names = problem.contact_names();
    let mut k_c = Vec::with_capacity(forces.contacts.len());
    for (i, (c, h)) in forces
        .contacts
        .iter()
        .zip(problem.contact_hertz())
        .enumerate()
    {
        let Some(h) = h else {
            return Ok(Err(format!(
                "contact '{}' has no Hertz data for its stiffness",
                names[i]
            )));
        };
        let Ok(patch) = h.pair.at_force(c.normal_force) else {
            return Ok(Err(format!(
                "contact '{}' carries no normal force in the held grip: no stiffness",
                names[i]
            )));
        };
        k_c.push(contact_stiffness(&patch));
    }
    let com = problem.object().center_of_mass();
    let g = GraspMatrix::new(&held.contacts, com)?;
    let m = g.cols();
    let (jacobian, joint_k) = match problem.hand() {
        Some(hand) => {
            let n = hand.jacobian.ncols();
            let k = problem
                .joint_stiffness()
                .map(<[f64]>::to_vec)
                .unwrap_or_else(|| vec![f64::INFINITY; n]);
            (hand.jacobian.clone(), k)
        }
        None => (DMatrix::zeros(m, 0), Vec::new()),
    };
    let stiffness = grasp_stiffness(&g, &k_c, &jacobian, &joint_k)?;
    Ok(Ok(HeldSetup {
        g,
        stiffness,
        lambda0: forces.lambda.clone(),
    }))
}

/// The held grip's response to the case acceleration `a` (full case wrench `case_wrench`).
fn held_response(
    problem: &GraspProblem,
    setup: &HeldSetup,
    a: &Vector3<f64>,
    case_wrench: &Vector6<f64>,
) -> Result<HeldGripResponse, GraspError> {
    let (g, stiffness) = (&setup.g, &setup.stiffness);
    let names = problem.contact_names();
    let mass = problem.object().mass().unwrap_or(0.0);
    let w_d = Vector6::new(-mass * a.x, -mass * a.y, -mass * a.z, 0.0, 0.0, 0.0);
    let r = disturbance_response(g, stiffness, &setup.lambda0, &w_d)?;
    if let ResponseStatus::Singular { rank } = r.status {
        return Ok(HeldGripResponse::not_evaluated(format!(
            "the grasp stiffness is singular (rank {rank}): the disturbance is not resisted"
        )));
    }
    let lambda = r.lambda.expect("solved response has forces");
    let mut wrenches = Vec::with_capacity(g.num_contacts());
    let mut margins = Vec::with_capacity(g.num_contacts());
    let mut peak_pressure: Option<f64> = None;
    for (i, model) in g.models().iter().enumerate() {
        let mut w = [0.0; 6];
        for (k, &comp) in model.components().iter().enumerate() {
            w[comp] = lambda[g.offsets()[i] + k];
        }
        margins.push(cone_margin(model, &w));
        if let Some(Ok(p)) = problem.contact_hertz()[i].map(|h| h.pair.at_force(w[2])) {
            peak_pressure =
                Some(peak_pressure.map_or(p.peak_pressure_pa, |x| x.max(p.peak_pressure_pa)));
        }
        wrenches.push(w);
    }
    let lam = DVector::from_column_slice(&lambda);
    let residual = (g.matrix() * &lam + DVector::from_column_slice(case_wrench.as_slice())).norm();
    let (peak_ratio, over) = match problem.hand() {
        Some(hand) => {
            let tau_u = hand.coupling.transpose() * (hand.jacobian.transpose() * &lam);
            let ratios: Vec<f64> = tau_u
                .iter()
                .zip(&hand.actuators)
                .map(|(t, a)| t.abs() / a.stall_torque)
                .collect();
            let over: Vec<String> = ratios
                .iter()
                .zip(&hand.actuators)
                .filter(|(r, _)| **r > 1.0)
                .map(|(_, a)| a.name.clone())
                .collect();
            (Some(ratios.iter().copied().fold(0.0, f64::max)), over)
        }
        None => (None, Vec::new()),
    };
    let slipping: Vec<String> = margins
        .iter()
        .zip(names)
        .filter(|(m, _)| **m <= 0.0)
        .map(|(_, n)| n.clone())
        .collect();
    let verdict = if !slipping.is_empty() {
        HoldVerdict::Slips { contacts: slipping }
    } else if !over.is_empty() {
        HoldVerdict::ActuatorLimits { actuators: over }
    } else {
        HoldVerdict::Holds
    };
    Ok(HeldGripResponse {
        verdict,
        least_cone_margin: margins.iter().copied().reduce(f64::min),
        cone_margins: margins,
        contact_wrenches: wrenches,
        object_displacement: r.dx,
        peak_actuator_load_ratio: peak_ratio,
        equilibrium_residual: Some(residual),
        max_peak_pressure: peak_pressure,
    })
}

/// Runs every analysis of `problem` ([module docs](self)).
///
/// Errors: options out of range ([`AnalysisOptions::validate`]) and malformed data rejected
/// by the lower layers (e.g. the `min_peak_actuator_load` objective without a hand).
pub fn analyze_grasp(
    problem: &GraspProblem,
    options: &AnalysisOptions,
) -> Result<GraspAnalysis, GraspError> {
    options.validate()?;
    let contacts = problem.contacts();
    let object = problem.object();
    let com = object.center_of_mass();
    let closure = force_closure(contacts, com, &options.closure)?;
    let closure_linearised = if options.parts.linearised_check {
        Some(force_closure_linearised(
            contacts,
            com,
            DEFAULT_EDGES,
            &options.closure,
        )?)
    } else {
        None
    };
    let min_friction_report = if options.parts.min_friction {
        Some(minimum_friction(contacts, com, &options.min_friction)?)
    } else {
        None
    };
    let mut notes = Vec::new();
    let (quality, quality_outcome) = if options.parts.quality {
        let q = grasp_quality(
            contacts,
            com,
            &QualityOptions {
                length_scale: object.length_scale(),
                ..options.quality
            },
        );
        match q {
            Ok(q) => (Some(q), QualityOutcome::Computed),
            Err(QualityError::Input(e)) => return Err(e),
            Err(QualityError::Hull(e)) => {
                let reason = match e {
                    orchard_hull::HullError::FacetLimit { limit } => NotComputed::FacetLimit {
                        limit,
                        primitive_wrenches: primitive_wrenches(
                            contacts,
                            com,
                            options.quality.cone_edges,
                            object.length_scale(),
                        )
                        .map_or(0, |p| p.wrenches.len()),
                    },
                    other => NotComputed::HullFailure {
                        message: other.to_string(),
                    },
                };
                notes.push(format!("quality: {reason}"));
                (None, QualityOutcome::NotComputed { reason })
            }
        }
    } else {
        (None, QualityOutcome::NotRequested)
    };
    if let Some(q) = &quality {
        if let Some(r) = &q.volume_not_computed {
            notes.push(format!("volume: {r}"));
        }
        if let Some(r) = &q.linf_not_computed {
            notes.push(format!("epsilon_linf: {r}"));
        }
        if let (false, Some(lo), Some(hi)) = (q.linf_exact, q.epsilon_linf, q.epsilon_linf_upper) {
            notes.push(format!(
                "epsilon_linf: refinement capped; the exact value lies in [{lo}, {hi}]"
            ));
        }
    }
    let full_rank = closure.rank == 6;

    let wrench = problem.external_wrench();
    let gfo = options.gfo(options.friction_safety_factor);
    let main = wrench
        .map(|w| solve_forces(problem, w, &gfo, &options.contact_limits))
        .transpose()?;
    let (contact_forces, total_normal_force) = match &main {
        None => (None, None),
        Some(s) => match (&s.report.status, &s.report.forces) {
            (GfoStatus::Optimal, Some(f)) => (
                Some(Some(named_forces(problem, &f.contacts))),
                Some(Some(f.total_normal_force)),
            ),
            (status, _) => {
                notes.push(format!(
                    "contact_forces: no admissible contact forces ({})",
                    gfo_status_text(status)
                ));
                (Some(None), Some(None))
            }
        },
    };

    // Load cases: the held grip and the re-optimised upper bound.
    let mut held_grip = None;
    let mut load_cases = Vec::new();
    let mut summary = None;
    if !problem.load_cases().is_empty() {
        let base = wrench.unwrap_or_else(Vector6::zeros);
        let held = solve_forces(
            problem,
            base,
            &options.gfo(options.held_grip.friction_safety_factor),
            &options.contact_limits,
        )?;
        let setup = held_setup(problem, &held)?;
        let eigenvalues = setup
            .as_ref()
            .ok()
            .map(|s| s.stiffness.normalised_eigenvalues);
        let (mut n_held, mut n_upper) = (0, 0);
        let (mut least, mut peak): (Option<f64>, Option<f64>) = (None, None);
        for case in problem.load_cases() {
            let w = problem
                .wrench_with_acceleration(Some(case.acceleration))
                .expect("load cases need a mass, so the wrench exists");
            let response = match &setup {
                Ok(setup) => held_response(problem, setup, &case.acceleration, &w)?,
                Err(reason) => HeldGripResponse::not_evaluated(reason.clone()),
            };
            if response.verdict == HoldVerdict::Holds {
                n_held += 1;
            }
            if let Some(m) = response.least_cone_margin {
                least = Some(least.map_or(m, |x| x.min(m)));
            }
            if let Some(p) = response.max_peak_pressure {
                peak = Some(peak.map_or(p, |x| x.max(p)));
            }
            let upper = if options.parts.load_case_upper_bounds {
                let upper = solve_forces(problem, w, &gfo, &options.contact_limits)?;
                if upper.report.status == GfoStatus::Optimal {
                    n_upper += 1;
                }
                Some(upper)
            } else {
                None
            };
            let (upper_report, upper_limits) = match upper {
                Some(u) => (Some(u.report), u.limits),
                None => (None, None),
            };
            load_cases.push(LoadCaseReport {
                label: case.label.clone(),
                acceleration: case.acceleration.into(),
                external_wrench: w.into(),
                held_grip: response,
                reoptimised_upper_bound: upper_report,
                reoptimised_contact_limits: upper_limits,
            });
        }
        summary = Some(LoadCaseSummary {
            cases: load_cases.len(),
            held: n_held,
            upper_bound_feasible: options.parts.load_case_upper_bounds.then_some(n_upper),
            least_cone_margin: least,
            max_peak_pressure: peak,
        });
        held_grip = Some(HeldGrip {
            friction_safety_factor: options.held_grip.friction_safety_factor,
            forces: held.report,
            contact_limits: held.limits,
            rigid_joints: problem.joint_stiffness().is_none(),
            stiffness_eigenvalues: eigenvalues,
        });
    }

    let contacts_out = contacts
        .iter()
        .zip(problem.contact_names())
        .map(|(c, n)| ContactSummary {
            name: n.clone(),
            model: c.model.name(),
            position: c.position.coords.into(),
            normal: c.frame.n.into_inner().into(),
            tangent_t: c.frame.t.into_inner().into(),
            tangent_tau: c.frame.tau.into_inner().into(),
            friction: c.model.mu(),
            parameters: c.model,
        })
        .collect();
    let (force_optimization, contact_limits) = match main {
        Some(s) => (Some(s.report), s.limits),
        None => (None, None),
    };
    Ok(GraspAnalysis {
        object: ObjectSummary {
            name: object.name().to_string(),
            center_of_mass: com.coords.into(),
            mass: object.mass(),
            length_scale: object.length_scale(),
        },
        contact_count: contacts.len(),
        contacts: contacts_out,
        grasp_matrix_rank: closure.rank,
        singular_values: closure.singular_values.clone(),
        force_closure: match closure.verdict() {
            ClosureVerdict::Yes => Some(true),
            ClosureVerdict::No => Some(false),
            ClosureVerdict::Undecided => None,
        },
        force_closure_verdict: closure.verdict(),
        margin: closure.margin.filter(|_| full_rank),
        internal_force_margin: closure.margin.filter(|_| !full_rank),
        epsilon_l1: quality.as_ref().and_then(|q| finite(q.epsilon_l1)),
        epsilon_linf: quality
            .as_ref()
            .and_then(|q| q.epsilon_linf.filter(|x| x.is_finite())),
        volume: quality
            .as_ref()
            .and_then(|q| q.volume_l1.filter(|x| x.is_finite())),
        quality_outcome,
        quality,
        min_friction: min_friction_report.as_ref().and_then(|r| r.mu_min),
        contact_forces,
        total_normal_force,
        wrench: wrench.map(|w| w.into()),
        closure,
        closure_linearised,
        min_friction_report,
        force_optimization,
        contact_limits,
        held_grip,
        load_cases,
        load_case_summary: summary,
        warnings: problem.warnings().to_vec(),
        notes,
    })
}

#[cfg(test)]
mod tests;
