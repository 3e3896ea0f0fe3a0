//! Contact forces of a position-controlled grasp (paper section 4.5, eqs. 23-37): the hand
//! closes past first contact by a squeeze command, and the forces follow from the compliances
//! of the contacts and the joint servos, not from an optimiser's choice.
//!
//! # Model
//! Unknowns: the object's small displacement `x = [translation (m); rotation (rad)]` (object
//! frame O, rotation about the centre of mass) and the actuators' deflection from first
//! contact `du` (rad, n_act). With the grasp matrix `G` (eqs. 16-22), the hand Jacobian `J`
//! (m x n_dof, transmitted contact components, `G`'s column order) and the coupling `A`
//! (`q = A u`, n_dof x n_act):
//!
//! - contact deformation (eq. 37): `delta = J A du - G^T x + delta0`, `delta0` the initial
//!   penetration on each normal component (0 at first contact; negative for a gap);
//! - contact force on the object (eqs. 23-26), per contact in its frame `[t tau n]`: the Hertz
//!   normal force `f_n = K_h delta_n^(3/2)` for `delta_n > 0` (eq. 13, nonlinear), zero and
//!   with every other component zero when `delta_n <= 0` (the contact separates); the other
//!   transmitted components elastic, `f_j = k_j delta_j`, with the no-slip stiffnesses of the
//!   Hertz patch at the contact's own normal force (`orchard_contact::hertz::contact_stiffness`,
//!   Mindlin tangential, torsion; rolling only with
//!   [`CompliantGripOptions::rolling_stiffness`], by default the pads roll freely);
//! - object equilibrium (eq. 22): `G lambda + w = 0`, `w` the external wrench (gravity and
//!   any extra wrench, about the centre of mass);
//! - actuator equilibrium: the torque each actuator must exert, `tau_u = A^T J^T lambda`, is
//!   what its servo gives, `K_u (s - du) + tau_ff` (`K_u` the proportional servo stiffness,
//!   `s` the squeeze command, `tau_ff` an optional feed-forward torque).
//!
//! Without sliding, the stationarity conditions of a convex energy; with
//! [`CompliantGripOptions::coulomb_sliding`], of a regularised Coulomb law (not an energy).
//! Solved by Newton's method on the residual (Jacobian `B^T K_t B + diag(0, K_u)`,
//! `B = [-G^T, J A]`, `K_t` the contacts' tangent, unsymmetric with sliding: LU, Levenberg
//! damping when it is singular; backtracking on the residual norm), with the non-normal
//! stiffnesses frozen per outer iteration and re-evaluated at the new normal forces until the
//! normal forces settle.
//!
//! **The load path.** Newton's method starts with the actuators half-way to the squeeze and
//! the object where it is. When that does not converge (a contact that has not closed has
//! neither force nor stiffness, so from that start a perturbed grasp can hang on too few
//! contacts to be restrained), the grip is solved again along the way it is loaded: the
//! squeeze alone, then the external wrench applied, starting from that solution, as the
//! fingers close on a supported object that is then let go. (Applying the wrench in quarters
//! gave the same Table 2 verdicts at a third more cost.)
//! With sliding the answer can depend on the path (the law is not an energy); the load path is
//! the physical one. The report names both failures when neither converges. On the Table 2
//! trials this made group c's plan stable and lifted group b from 1 to 2 of 3 trials
//! (docs/paper-notes.md).
//!
//! **Slip history.** The regularised Coulomb law depends on the whole deformation since first
//! contact, as if every load were applied proportionally from there. A pad that slid while the
//! squeeze built up then sits far beyond its limit (elastic load `r` times `mu f_n`, `r >> 1`),
//! and its tangent stiffness across the sliding direction is about `k / r`: a later load in
//! another direction finds it almost without friction, although a real pad that has slid
//! sticks again for any change of load except one that pushes on along the slip. So each solved
//! grip also reports the plastic slip it leaves behind ([`CompliantGrip::history`],
//! [`GripHistory`]): a contact whose elastic friction load exceeds [`SLIP_RESET_RATIO`] times
//! its limit keeps only that much as elastic load, the rest of its tangential and torsional
//! deformation is slip. [`compliant_grip_after`] solves the next load from that state (starting
//! at the earlier solution, each friction component's deformation measured from its slip): at
//! the earlier load the forces are the same to 0.03 % (the law at twice the limit gives 0.9997
//! of it), and the pads that slid keep half their elastic stiffness across the slip and a
//! stiffness of 0.2 % of it along the slip. A contact that separated starts again unloaded.
//! This is the usual elastic-plastic reading of Coulomb friction (the slip is permanent, the
//! elastic part recovers), with the smooth law kept for Newton's method.
//!
//! The solution is re-checked (force and actuator residuals) before it is reported; each
//! contact is checked against its friction constraint (cone margin with the patch limits at
//! its own force). The elastic model has no slip: a contact outside its cone is reported as
//! slipping ([`CompliantGripStatus::Slips`]); what follows (re-solving without it) is the
//! caller's.
//!
//! Frames and signs: contact quantities in the contact frames (inward normal `n` into the
//! object), object quantities in O; `lambda` is applied by the fingers to the object; a
//! positive `du` moves an actuator the way the squeeze does.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use orchard_contact::hertz::contact_stiffness;
use orchard_contact::{ContactModel, HertzPair};
use serde::Serialize;

use crate::cones::cone_margin;
use crate::problem::GraspProblem;
use crate::{GraspError, GraspMatrix};

/// Settings of [`compliant_grip`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CompliantGripOptions {
    /// Most Newton iterations per outer iteration.
    pub max_newton_iterations: usize,
    /// A solve stops as stalled when its residual has not halved over this many Newton
    /// iterations (default 60; 0: never, only `max_newton_iterations` stops it). An object that
    /// is not restrained in some direction can crawl along the regularised friction law for
    /// hundreds of iterations before the cap; in the Table 2 plans 2 of about 2,030 solves
    /// converged after such a stall, and the rule halves a plan's time.
    pub stall_window: usize,
    /// Most re-evaluations of the non-normal contact stiffnesses.
    pub max_outer_iterations: usize,
    /// Converged when the force residual `||G lambda + w||` (N) and the actuator residual
    /// (N m, divided by the grasp's length scale) are below this times
    /// `max(1 N, |w|, sum f_n)`.
    pub tolerance: f64,
    /// The stiffnesses have settled when none changes by more than this fraction in an
    /// update.
    pub stiffness_tolerance: f64,
    /// Force at which a separated contact's non-normal stiffness is evaluated, N (it carries
    /// nothing while separated; the value only shapes the iteration if it re-engages).
    pub floor_force: f64,
    /// Whether patch contacts resist rolling with the Hertz rolling stiffness. Off by default:
    /// a finger that turns while it squeezes rolls its pad on the object (the patch shifts by
    /// a fraction of its size, then the bodies roll), so the rolling moments stay zero and the
    /// contact acts as a soft finger (forces and torsion).
    pub rolling_stiffness: bool,
    /// Whether a contact may slide (Coulomb) while the load builds up. Off: the contacts are
    /// elastic in every transmitted component and a contact outside its friction constraint is
    /// reported as slipping ([`CompliantGripStatus::Slips`]). On: the friction components
    /// (`f_t`, `f_tau`, `m_n`) follow a regularised Coulomb law: the elastic friction load
    /// `L = ||(f_t, f_tau, m_n / e_n)||` is scaled by `(1 + (L / mu f_n)^8)^(-1/8)`, so the
    /// friction force never exceeds `mu f_n` and tends to it, along the direction of the
    /// contact's deformation, as the contact slides (loading taken as proportional, from first
    /// contact to the load: no history). A contact whose elastic load exceeds `mu f_n` has
    /// slid onto its limit; the grip then holds with those contacts at their limit
    /// ([`CompliantGripStatus::HoldsAtFrictionLimit`]), or finds no equilibrium.
    pub coulomb_sliding: bool,
}

impl Default for CompliantGripOptions {
    fn default() -> Self {
        CompliantGripOptions {
            max_newton_iterations: 200,
            stall_window: 60,
            max_outer_iterations: 60,
            tolerance: 1e-12,
            stiffness_tolerance: 1e-9,
            floor_force: 1e-3,
            rolling_stiffness: false,
            coulomb_sliding: false,
        }
    }
}

/// The hand side of [`compliant_grip`]: what the servos are commanded and how stiff they are.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GripCommand {
    /// Squeeze command per actuator: reference minus first-contact position, rad.
    pub squeeze: Vec<f64>,
    /// Proportional servo stiffness per actuator, N m/rad (> 0, finite).
    pub actuator_stiffness: Vec<f64>,
    /// Feed-forward torque per actuator, N m (`None`: zero).
    pub feedforward_torque: Option<Vec<f64>>,
    /// Initial penetration per contact at first contact, m (`None`: zero; negative: a gap).
    pub initial_penetration: Option<Vec<f64>>,
    /// A wrench on the object added to the problem's load (gravity), `[N; N m about the
    /// centre of mass]`, object frame.
    pub extra_wrench: [f64; 6],
}

/// The state a solved grip leaves for the next load on the same hand and contacts
/// ([module docs](self), "Slip history"; [`compliant_grip_after`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GripHistory {
    /// Per contact, the plastic slip per wrench component `[t tau n m_t m_tau m_n]` of its
    /// contact frame (m for the forces' components, rad for the moments'; only the friction
    /// components `t`, `tau` and `m_n` slip).
    pub slip: Vec<[f64; 6]>,
    /// Per contact, its normal force in the grip, N (where the next solve starts its
    /// stiffnesses).
    pub normal_force: Vec<f64>,
    /// Object displacement `[m; rad]`, O, where the next solve starts.
    pub object_displacement: [f64; 6],
    /// Actuator deflection from first contact, rad, where the next solve starts.
    pub actuator_deflection: Vec<f64>,
    /// The external wrench the grip balanced (the problem's load plus the command's extra
    /// wrench), O: the start of the next solve's load path.
    pub wrench: [f64; 6],
}

impl GripHistory {
    /// The history of the contacts `keep` only (in that order), e.g. for a grip re-solved
    /// without contacts that slipped. `None` if an index is out of range.
    pub fn subset(&self, keep: &[usize]) -> Option<GripHistory> {
        let mut slip = Vec::with_capacity(keep.len());
        let mut normal_force = Vec::with_capacity(keep.len());
        for &i in keep {
            slip.push(*self.slip.get(i)?);
            normal_force.push(*self.normal_force.get(i)?);
        }
        Some(GripHistory {
            slip,
            normal_force,
            ..self.clone()
        })
    }
}

/// Above this ratio of its elastic friction load to its limit, a contact keeps only this ratio
/// as elastic load in the history it leaves; the rest is slip ([module docs](self)). At 2 the
/// regularised law gives 0.9997 of the limit.
pub const SLIP_RESET_RATIO: f64 = 2.0;

/// What happened at one contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactState {
    /// Loaded, strictly inside its friction constraint.
    Sticks,
    /// Loaded but outside its friction constraint: it would slip (or roll, or twist).
    Slips,
    /// Loaded and resting on its friction limit after sliding while the load built up (only
    /// with [`CompliantGripOptions::coulomb_sliding`]).
    AtFrictionLimit,
    /// No normal force: the finger lost contact.
    Separated,
}

/// One contact of the solved grip.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompliantContact {
    pub name: String,
    /// `[f_t f_tau f_n m_t m_tau m_n]` on the object, contact frame, N and N m.
    pub wrench: [f64; 6],
    /// Normal force, N.
    pub normal_force: f64,
    /// Normal deformation (Hertz approach), m (negative: the gap of a separated contact).
    pub indentation_m: f64,
    /// Cone margin with the patch limits at this force, N (> 0 inside; 0 when separated).
    pub cone_margin_n: f64,
    pub state: ContactState,
}

/// The outcome of [`compliant_grip`].
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum CompliantGripStatus {
    /// Every contact loaded and inside its friction constraint.
    Holds,
    /// Equilibrium found, every loaded contact inside its friction constraint, but these
    /// contacts carry no force.
    Separated { contacts: Vec<String> },
    /// Equilibrium found, but these contacts are outside their friction constraints.
    Slips { contacts: Vec<String> },
    /// Equilibrium found with these contacts resting on their friction limit (they slid while
    /// the load built up; [`CompliantGripOptions::coulomb_sliding`]); any others stick or
    /// separated.
    HoldsAtFrictionLimit { contacts: Vec<String> },
    /// No equilibrium found within the iterations (e.g. the squeeze cannot hold the load, or
    /// the loaded contacts do not restrain the object).
    NotConverged { reason: String },
}

impl CompliantGripStatus {
    /// True for `Holds` and `Separated` (the grip holds with the contacts left).
    pub fn holds(&self) -> bool {
        matches!(
            self,
            CompliantGripStatus::Holds
                | CompliantGripStatus::Separated { .. }
                | CompliantGripStatus::HoldsAtFrictionLimit { .. }
        )
    }
}

impl std::fmt::Display for CompliantGripStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompliantGripStatus::Holds => f.write_str("holds"),
            CompliantGripStatus::Separated { contacts } => {
                write!(
                    f,
                    "holds, with separated contacts ({})",
                    contacts.join(", ")
                )
            }
            CompliantGripStatus::Slips { contacts } => {
                write!(f, "slips at {}", contacts.join(", "))
            }
            CompliantGripStatus::HoldsAtFrictionLimit { contacts } => {
                write!(
                    f,
                    "holds, with contacts at their friction limit ({})",
                    contacts.join(", ")
                )
            }
            CompliantGripStatus::NotConverged { reason } => write!(f, "not converged: {reason}"),
        }
    }
}

/// The linear response of the solved grip to small actuator motions `du` (rad) and a small
/// extra wrench `w_d` on the object (N, N m, O), the object free to move:
/// `d lambda = L_u du + L_w w_d`, actuator load change `d tau_u = M_u du + M_w w_d`, object
/// motion `dx = X_u du + X_w w_d`.
#[derive(Clone, Debug, PartialEq)]
pub struct GripLinearization {
    pub l_u: DMatrix<f64>,
    pub l_w: DMatrix<f64>,
    pub m_u: DMatrix<f64>,
    pub m_w: DMatrix<f64>,
    pub x_u: DMatrix<f64>,
    pub x_w: DMatrix<f64>,
}

/// The solved grip ([module docs](self)). SI units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompliantGrip {
    pub status: CompliantGripStatus,
    pub contacts: Vec<CompliantContact>,
    /// Object displacement `[m; rad]`, O.
    pub object_displacement: [f64; 6],
    /// Actuator deflection from first contact, rad.
    pub actuator_deflection: Vec<f64>,
    /// `A^T J^T lambda`: the torque each actuator exerts, N m.
    pub actuator_torques: Vec<f64>,
    /// `J^T lambda`: the torque each joint exerts, N m.
    pub joint_torques: Vec<f64>,
    /// `||G lambda + w||`, N and N m: the equilibrium re-checked.
    pub equilibrium_residual: f64,
    /// `||A^T J^T lambda - K_u (s - du) - tau_ff||`, N m.
    pub actuator_residual: f64,
    /// Newton iterations over all outer iterations (and both attempts, module docs).
    pub iterations: usize,
    /// Whether the grip was solved on the load path (module docs): the direct solve did not
    /// converge.
    pub load_path: bool,
    /// `lambda`, `G`'s column order.
    pub lambda: Vec<f64>,
    #[serde(skip)]
    tangent: DMatrix<f64>,
    #[serde(skip)]
    g: DMatrix<f64>,
    #[serde(skip)]
    ja: DMatrix<f64>,
    #[serde(skip)]
    models: Vec<ContactModel>,
    #[serde(skip)]
    offsets: Vec<usize>,
    #[serde(skip)]
    pairs: Vec<HertzPair>,
    /// Per contact, the slip the grip leaves ([`GripHistory::slip`]).
    #[serde(skip)]
    slip: Vec<[f64; 6]>,
    /// The external wrench the grip balanced, O.
    #[serde(skip)]
    wrench: [f64; 6],
}

impl CompliantGrip {
    /// The slip and state this grip leaves for the next load ([`compliant_grip_after`]).
    pub fn history(&self) -> GripHistory {
        GripHistory {
            slip: self.slip.clone(),
            normal_force: self.contacts.iter().map(|c| c.normal_force).collect(),
            object_displacement: self.object_displacement,
            actuator_deflection: self.actuator_deflection.clone(),
            wrench: self.wrench,
        }
    }
    /// The linear response at the solution (`None` when the loaded contacts do not restrain
    /// the object: `G K_t G^T` singular).
    pub fn linearization(&self) -> Option<GripLinearization> {
        let k = &self.tangent;
        let s = &self.g * k * self.g.transpose();
        // LU, not Cholesky: with sliding contacts the tangent is not symmetric.
        let s_inv = s.clone().try_inverse()?;
        let kgt = k * self.g.transpose();
        let kja = k * &self.ja;
        let x_u = &s_inv * (&self.g * &kja);
        let x_w = s_inv.clone();
        let l_u = &kja - &kgt * &x_u;
        let l_w = -(&kgt * &s_inv);
        let m_u = self.ja.transpose() * &l_u;
        let m_w = self.ja.transpose() * &l_w;
        Some(GripLinearization {
            l_u,
            l_w,
            m_u,
            m_w,
            x_u,
            x_w,
        })
    }
    /// Per contact, the cone margin (N) of the contact forces `lambda` (`G`'s column order,
    /// e.g. the solution plus a linear response), with the torsion and rolling limits at each
    /// contact's own normal force; `None` for a contact without normal force (separated).
    pub fn cone_margins(&self, lambda: &[f64]) -> Vec<Option<f64>> {
        self.models
            .iter()
            .zip(&self.offsets)
            .zip(&self.pairs)
            .map(|((model, &off), pair)| {
                let mut w = [0.0; 6];
                for (k, &comp) in model.components().iter().enumerate() {
                    w[comp] = lambda[off + k];
                }
                if !(w[2] > 0.0 && w[2].is_finite()) {
                    return None;
                }
                let m = crate::analysis::model_at(model, pair, w[2]).unwrap_or(*model);
                Some(cone_margin(&m, &w))
            })
            .collect()
    }
    /// The grasp matrix the grip was solved with (6 x m).
    pub fn grasp_matrix(&self) -> &DMatrix<f64> {
        &self.g
    }
}

/// What a contact's Newton solves hold fixed until the next update: the non-normal
/// stiffnesses (the model's component order) and the torsion length `e_n` of its friction
/// limit (m; 0 without torsion), from its Hertz patch at the force of the last update.
struct Frozen {
    k: Vec<f64>,
    e_n: f64,
}

/// The wrench components `[f_t f_tau f_n m_t m_tau m_n]` that friction limits: `f_t`, `f_tau`
/// and the torsion `m_n`.
const FRICTION_COMPONENTS: [usize; 3] = [0, 1, 5];

/// The exponent `p` of the regularised Coulomb law of [`CompliantGripOptions::coulomb_sliding`]:
/// at the elastic load equal to the limit the friction force is `2^(-1/p)` = 0.917 of it, at
/// twice the limit 0.9997 of the limit.
const SLIDING_SHARPNESS: f64 = 8.0;

/// Where Newton's method starts: the actuators this fraction of the way to the squeeze
/// command, the object where it is.
const START_FRACTION: f64 = 0.5;

/// `(g, dg/dr)` of the regularised Coulomb law at `r > 0`: `g = (1 + r^p)^(-1/p)` with
/// `p` = [`SLIDING_SHARPNESS`] = 8, so `r^8` by squaring and `q^(-1/8)` by three square roots
/// (`powf` was a tenth of a squeezed grip's time); `dg/dr = -r^(p-1) q^(-1/p-1)`.
fn sliding_scale(r: f64) -> (f64, f64) {
    const _: () = assert!(SLIDING_SHARPNESS == 8.0);
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q = 1.0 + r8;
    let g = 1.0 / q.sqrt().sqrt().sqrt();
    (g, -(r8 / r) * g / q)
}

struct Layout {
    /// Per contact: column offset, number of components, index of the normal component.
    contacts: Vec<(usize, usize, usize)>,
    models: Vec<ContactModel>,
}

fn check_len(field: &str, v: &[f64], n: usize) -> Result<(), GraspError> {
    if v.len() != n {
        return Err(GraspError::invalid(
            field,
            format!("{} values, expected {n}", v.len()),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(GraspError::invalid(
            format!("{field}[{i}]"),
            "non-finite value",
        ));
    }
    Ok(())
}

/// Solves the grip of `problem` (contacts with Hertz data and a hand) under `command`
/// ([module docs](self)). Errors: bad input only (no hand, a contact without Hertz data or
/// without a normal component, sizes, non-finite or non-positive values), naming the field;
/// the outcome, converged or not, is the status.
pub fn compliant_grip(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &CompliantGripOptions,
) -> Result<CompliantGrip, GraspError> {
    solve(problem, command, options, None)
}

/// The grip of `problem` under `command` reached from an earlier grip of the same hand and
/// contacts, whose slip and state `history` gives ([module docs](self), "Slip history"): a
/// new load on a grip that is already held (a move of the arm, a contact lost). Newton's method
/// starts at the earlier solution; when it does not converge there, the load goes from the
/// earlier wrench to the new one in two halves. Errors as [`compliant_grip`], and a history of
/// the wrong size or with non-finite values.
pub fn compliant_grip_after(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &CompliantGripOptions,
    history: &GripHistory,
) -> Result<CompliantGrip, GraspError> {
    solve(problem, command, options, Some(history))
}

fn solve(
    problem: &GraspProblem,
    command: &GripCommand,
    options: &CompliantGripOptions,
    history: Option<&GripHistory>,
) -> Result<CompliantGrip, GraspError> {
    let hand = problem
        .hand()
        .ok_or_else(|| GraspError::invalid("problem.hand", "a compliant grip needs the hand"))?;
    let contacts = problem.contacts();
    let names = problem.contact_names();
    let mut pairs: Vec<HertzPair> = Vec::with_capacity(contacts.len());
    for (i, h) in problem.contact_hertz().iter().enumerate() {
        let h = h.as_ref().ok_or_else(|| {
            GraspError::invalid(
                format!("problem.contacts[{i}].hertz"),
                "a compliant grip needs every contact's Hertz data",
            )
        })?;
        pairs.push(h.pair);
    }
    let n_act = hand.coupling.ncols();
    check_len("command.squeeze", &command.squeeze, n_act)?;
    check_len(
        "command.actuator_stiffness",
        &command.actuator_stiffness,
        n_act,
    )?;
    if let Some(i) = command.actuator_stiffness.iter().position(|k| *k <= 0.0) {
        return Err(GraspError::invalid(
            format!("command.actuator_stiffness[{i}]"),
            "must be > 0",
        ));
    }
    let ff = match &command.feedforward_torque {
        Some(v) => {
            check_len("command.feedforward_torque", v, n_act)?;
            v.clone()
        }
        None => vec![0.0; n_act],
    };
    let delta0 = match &command.initial_penetration {
        Some(v) => {
            check_len("command.initial_penetration", v, contacts.len())?;
            v.clone()
        }
        None => vec![0.0; contacts.len()],
    };
    check_len("command.extra_wrench", &command.extra_wrench, 6)?;
    let com = problem.object().center_of_mass();
    let grasp = GraspMatrix::new(contacts, com)?;
    let mut layout = Layout {
        contacts: Vec::new(),
        models: grasp.models().to_vec(),
    };
    for (i, model) in grasp.models().iter().enumerate() {
        let comps = model.components();
        let kn = comps.iter().position(|&c| c == 2).ok_or_else(|| {
            GraspError::invalid(
                format!("problem.contacts[{i}].model"),
                "no normal component",
            )
        })?;
        layout.contacts.push((grasp.offsets()[i], comps.len(), kn));
    }
    let g = grasp.matrix().clone();
    let ja = &hand.jacobian * &hand.coupling;
    let m = g.ncols();
    // The slip of the earlier grip per transmitted component (`G`'s column order), and the
    // wrench it balanced.
    let mut sigma = DVector::zeros(m);
    let mut w_before = Vector6::zeros();
    if let Some(h) = history {
        if h.slip.len() != contacts.len() {
            return Err(GraspError::invalid(
                "history.slip",
                format!("{} slips for {} contacts", h.slip.len(), contacts.len()),
            ));
        }
        check_len("history.actuator_deflection", &h.actuator_deflection, n_act)?;
        check_len("history.normal_force", &h.normal_force, contacts.len())?;
        check_len("history.object_displacement", &h.object_displacement, 6)?;
        check_len("history.wrench", &h.wrench, 6)?;
        for (i, slip) in h.slip.iter().enumerate() {
            check_len(&format!("history.slip[{i}]"), slip, 6)?;
            let (off, _, _) = layout.contacts[i];
            for (k, &comp) in layout.models[i].components().iter().enumerate() {
                sigma[off + k] = slip[comp];
            }
        }
        w_before = Vector6::from_column_slice(&h.wrench);
    }
    let w = problem.external_wrench().unwrap_or_else(Vector6::zeros)
        + Vector6::from_column_slice(&command.extra_wrench);
    let k_h: Vec<f64> = pairs
        .iter()
        .map(|p| p.force_for_indentation(1.0))
        .collect::<Result<_, _>>()
        .map_err(|e| GraspError::invalid("problem.contacts.hertz", e.to_string()))?;
    let length = grasp.length_scale();
    let scale = DVector::from_iterator(
        6 + n_act,
        (0..6 + n_act).map(|r| if r < 3 { 1.0 } else { 1.0 / length }),
    );
    let ku = DVector::from_column_slice(&command.actuator_stiffness);
    let s = DVector::from_column_slice(&command.squeeze);
    let ffv = DVector::from_column_slice(&ff);

    // Per contact, the non-normal stiffnesses (diagonal, transmitted components).
    // Per contact, from its Hertz patch at the force of the last update: the non-normal
    // stiffnesses, and the torsion length `e_n` of its friction limit (0: no torsion).
    let stiff_at = |i: usize, f: f64| -> Frozen {
        let f = f.max(options.floor_force);
        let patch = pairs[i].at_force(f).expect("positive force");
        let k6: Matrix6<f64> = contact_stiffness(&patch);
        let k = layout.models[i]
            .components()
            .iter()
            .map(|&c| {
                if (c == 3 || c == 4) && !options.rolling_stiffness {
                    0.0
                } else {
                    k6[(c, c)]
                }
            })
            .collect();
        let e_n = match crate::analysis::model_at_patch(&layout.models[i], &patch) {
            Ok(ContactModel::Soft { e_n, .. } | ContactModel::Patch { e_n, .. }) => e_n,
            _ => 0.0,
        };
        Frozen { k, e_n }
    };
    // Where the stiffnesses start: at 1 N, or at the earlier grip's forces.
    let first_stiff = || -> Vec<Frozen> {
        (0..contacts.len())
            .map(|i| stiff_at(i, history.map_or(1.0, |h| h.normal_force[i])))
            .collect()
    };
    let mut stiff: Vec<Frozen> = first_stiff();
    let mus: Vec<f64> = layout.models.iter().map(|m| m.mu()).collect();
    // Per contact, its friction components (index in the model's components, and whether it
    // is the torsion `m_n`).
    let friction: Vec<Vec<(usize, bool)>> = layout
        .models
        .iter()
        .map(|m| {
            m.components()
                .iter()
                .enumerate()
                .filter(|(_, c)| FRICTION_COMPONENTS.contains(c))
                .map(|(j, &c)| (j, c == 5))
                .collect()
        })
        .collect();

    // State z = [x; du]: the object where it is, the actuators [`START_FRACTION`] of the way
    // to the squeeze command; or the earlier grip's state.
    let n = 6 + n_act;
    let start = || {
        let mut z = DVector::zeros(n);
        match history {
            Some(h) => {
                for r in 0..6 {
                    z[r] = h.object_displacement[r];
                }
                for a in 0..n_act {
                    z[6 + a] = h.actuator_deflection[a];
                }
            }
            None => {
                for a in 0..n_act {
                    z[6 + a] = START_FRACTION * s[a];
                }
            }
        }
        z
    };
    let mut z = start();
    // The fraction of the way from the earlier grip's wrench (none: zero) to `w` that is
    // applied (1 but on the load path below).
    let load = std::cell::Cell::new(1.0f64);
    let applied = |r: usize| -> f64 { w_before[r] + load.get() * (w[r] - w_before[r]) };
    // The contact forces and residual at `z`; with `want_tangent`, also the contacts' tangent
    // stiffness (block diagonal, one block per contact; an empty matrix otherwise: the line
    // search needs only the residual).
    // B = [-G^T, J A] (m x n): the contact deformations per unit of the state, so that the
    // deformation is `B z` and the residual's contact part `B^T lambda`.
    let mut b = DMatrix::zeros(m, n);
    b.view_mut((0, 0), (m, 6)).copy_from(&(-g.transpose()));
    b.view_mut((0, 6), (m, n_act)).copy_from(&ja);
    let eval = |z: &DVector<f64>, stiff: &[Frozen], want_tangent: bool| {
        let du = z.rows(6, n_act);
        let mut delta = &b * z;
        for (i, &(off, _, kn)) in layout.contacts.iter().enumerate() {
            delta[off + kn] += delta0[i];
        }
        let mut lambda = DVector::zeros(m);
        let mut sliding_ratio_out = vec![0.0; layout.contacts.len()];
        let mut tangent = if want_tangent {
            DMatrix::zeros(m, m)
        } else {
            DMatrix::zeros(0, 0)
        };
        let mut set_tangent = |r: usize, c: usize, v: f64| {
            if want_tangent {
                tangent[(r, c)] = v;
            }
        };
        for (i, &(off, len, kn)) in layout.contacts.iter().enumerate() {
            let dn = delta[off + kn];
            if dn > 0.0 {
                let sq = dn.sqrt();
                let f_n = k_h[i] * dn * sq;
                let dfn = 1.5 * k_h[i] * sq;
                lambda[off + kn] = f_n;
                set_tangent(off + kn, off + kn, dfn);
                let k = &stiff[i].k;
                for j in 0..len {
                    if j != kn {
                        lambda[off + j] = k[j] * (delta[off + j] - sigma[off + j]);
                        set_tangent(off + j, off + j, k[j]);
                    }
                }
                if options.coulomb_sliding {
                    // Regularised Coulomb: the elastic friction load L = ||(f_t, f_tau,
                    // m_n / e_n)|| is scaled by g(r) = (1 + r^p)^(-1/p), r = L / (mu f_n), so
                    // that the friction force stays below mu f_n and tends to it as the
                    // contact slides (r >> 1); smooth, with its exact derivative (not
                    // symmetric), so that Newton's method converges where a sharp return
                    // mapping cycles between sticking and sliding.
                    // (component, weight): 1 for the forces, e_n for the torsion.
                    let mut fric = [(0usize, 0.0f64); 3];
                    let mut nf = 0;
                    for &(j, torsion) in &friction[i] {
                        let w = if torsion { stiff[i].e_n } else { 1.0 };
                        if w > 0.0 {
                            fric[nf] = (j, w);
                            nf += 1;
                        }
                    }
                    let fric = &fric[..nf];
                    let load = fric
                        .iter()
                        .map(|&(j, w)| (lambda[off + j] / w).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let limit = mus[i] * f_n;
                    if load > 0.0 && limit > 0.0 {
                        let r = load / limit;
                        let (g, dg) = sliding_scale(r);
                        let mut v = [0.0; 3];
                        for (b, &(l, wl)) in fric.iter().enumerate() {
                            v[b] = lambda[off + l] / wl;
                        }
                        // dr/d delta_n (through mu f_n)
                        let dr_dn = -r / f_n * dfn;
                        for (a, &(j, _)) in fric.iter().enumerate() {
                            let e_j = lambda[off + j];
                            for (b, &(l, wl)) in fric.iter().enumerate() {
                                // dr/d delta_l = (v_l k_l / w_l) / (L mu f_n)
                                let dr = v[b] * k[l] / (wl * load * limit);
                                let mut d = e_j * dg * dr;
                                if a == b {
                                    d += g * k[j];
                                }
                                set_tangent(off + j, off + l, d);
                            }
                            set_tangent(off + j, off + kn, e_j * dg * dr_dn);
                            lambda[off + j] = e_j * g;
                        }
                        sliding_ratio_out[i] = r;
                    }
                }
            }
        }
        // B^T lambda = [-G lambda; (J A)^T lambda]: the object's equilibrium and the joint
        // torques in one product.
        let mut grad = b.tr_mul(&lambda);
        for r in 0..6 {
            grad[r] -= applied(r);
        }
        for a in 0..n_act {
            grad[6 + a] -= ku[a] * (s[a] - du[a]) + ffv[a];
        }
        (delta, lambda, tangent, grad, sliding_ratio_out)
    };
    let merit = |grad: &DVector<f64>| grad.component_mul(&scale).norm();

    // Per contact, the columns of its rows of B that are not all zero (the object's six and the
    // actuators that move its finger) and those rows restricted to them: its share of the
    // Hessian `B_i^T T_i B_i` lives in those rows and columns only. The products over the
    // compact blocks are the same dot products as over the full rows, so the Hessian is the
    // same to the bit, at a fraction of the work.
    let compact: Vec<(Vec<usize>, DMatrix<f64>)> = layout
        .contacts
        .iter()
        .map(|&(off, len, _)| {
            let rows = b.rows(off, len);
            let cols: Vec<usize> = (0..n)
                .filter(|&c| rows.column(c).iter().any(|&v| v != 0.0))
                .collect();
            let block = DMatrix::<f64>::from_fn(len, cols.len(), |r, k| rows[(r, cols[k])]);
            (cols, block)
        })
        .collect();
    // T_i B_i and B_i^T T_i B_i of one contact over its columns, reused for every contact and
    // step.
    let max_len = layout.contacts.iter().map(|c| c.1).max().unwrap_or(0);
    let max_cols = compact.iter().map(|(c, _)| c.len()).max().unwrap_or(0);
    let mut tb = DMatrix::<f64>::zeros(max_len, max_cols);
    let mut hb = DMatrix::<f64>::zeros(max_cols, max_cols);
    let mut iterations = 0;
    let mut converged = false;
    let mut settled;
    let mut last_reason = String::new();
    let mut failures: Vec<String> = Vec::new();
    // Stages as (restart from the start, fraction of the load). The direct solve from the
    // start; when it does not converge, the load path (module docs): the squeeze alone from the
    // start again, then the wrench applied from that solution.
    // After an earlier grip: from its solution at once, then in two halves of the way from its
    // wrench.
    let direct: &[(bool, f64)] = &[(false, 1.0)];
    let path: &[(bool, f64)] = if history.is_some() {
        &[(true, 0.5), (false, 1.0)]
    } else {
        &[(true, 0.0), (false, 1.0)]
    };
    let attempts: &[&[(bool, f64)]] = if (w - w_before).norm() > 0.0 {
        &[direct, path]
    } else {
        &[direct]
    };
    'attempts: for (attempt, stages) in attempts.iter().enumerate() {
        for &(restart, fraction) in stages.iter() {
            if restart {
                z = start();
                stiff = first_stiff();
            }
            load.set(fraction);
            settled = false;
            last_reason.clear();
            for outer in 0..options.max_outer_iterations {
                let mut mu = 0.0_f64;
                converged = false;
                // The merit at each Newton iteration of this solve, for the stall test.
                let mut history: Vec<f64> = Vec::new();
                for k in 0..options.max_newton_iterations {
                    let (_, lambda, tangent, grad, _) = eval(&z, &stiff, true);
                    let sum_fn: f64 = layout
                        .contacts
                        .iter()
                        .map(|&(off, _, kn)| lambda[off + kn])
                        .sum();
                    let applied_norm = Vector6::from_fn(|r, _| applied(r)).norm();
                    let target = options.tolerance * 1f64.max(applied_norm).max(sum_fn);
                    let phi = merit(&grad);
                    if phi <= target {
                        converged = true;
                        break;
                    }
                    // A solve that has not halved its residual over the last `stall_window`
                    // iterations is not converging (an unrestrained direction crawls along the
                    // regularised friction law instead of failing at once).
                    let window = options.stall_window;
                    if window > 0 && k >= window && phi > 0.5 * history[k - window] {
                        last_reason = format!(
                            "stalled (residual {phi:.3e}, not halved in the last {window} Newton \
                             iterations); the loaded contacts may not restrain the object"
                        );
                        break;
                    }
                    history.push(phi);
                    iterations += 1;
                    // H = B^T K_t B, contact by contact (K_t is block diagonal).
                    let mut h = DMatrix::<f64>::zeros(n, n);
                    for (&(off, len, _), (cols, bi)) in layout.contacts.iter().zip(&compact) {
                        let nc = cols.len();
                        let ti = tangent.view((off, off), (len, len));
                        let mut tbi = tb.view_mut((0, 0), (len, nc));
                        tbi.gemm(1.0, &ti, bi, 0.0);
                        let mut hbi = hb.view_mut((0, 0), (nc, nc));
                        hbi.gemm_tr(1.0, bi, &tbi, 0.0);
                        for (q, &c) in cols.iter().enumerate() {
                            for (p, &r) in cols.iter().enumerate() {
                                h[(r, c)] += hbi[(p, q)];
                            }
                        }
                    }
                    for a in 0..n_act {
                        h[(6 + a, 6 + a)] += ku[a];
                    }
                    let hmax = h.diagonal().amax().max(1e-300);
                    let mut accepted = false;
                    for _try in 0..12 {
                        let mut hd = h.clone();
                        if mu > 0.0 {
                            for r in 0..n {
                                hd[(r, r)] += mu * hmax;
                            }
                        }
                        let Some(step) = hd.lu().solve(&grad) else {
                            mu = if mu == 0.0 { 1e-12 } else { mu * 100.0 };
                            continue;
                        };
                        let step = -step;
                        let mut t = 1.0;
                        for _ in 0..40 {
                            let zt = &z + t * &step;
                            let (_, _, _, gt, _) = eval(&zt, &stiff, false);
                            if merit(&gt) < phi * (1.0 - 1e-4 * t) {
                                z = zt;
                                accepted = true;
                                break;
                            }
                            t *= 0.5;
                        }
                        if accepted {
                            mu *= 0.1;
                            if mu < 1e-14 {
                                mu = 0.0;
                            }
                            break;
                        }
                        mu = if mu == 0.0 { 1e-12 } else { mu * 100.0 };
                    }
                    if !accepted {
                        last_reason = format!(
                    "no descent step (residual {phi:.3e}); the loaded contacts may not restrain the object"
                );
                        break;
                    }
                }
                if !converged {
                    if last_reason.is_empty() {
                        last_reason = format!(
                            "{} Newton iterations without convergence",
                            options.max_newton_iterations
                        );
                    }
                    break;
                }
                if settled {
                    break;
                }
                // Re-evaluate the non-normal stiffnesses at the new normal forces (and, with sliding,
                // scale a sliding contact's friction components onto its limit).
                let (_, lambda, _, _, _) = eval(&z, &stiff, false);
                let new: Vec<Frozen> = layout
                    .contacts
                    .iter()
                    .enumerate()
                    .map(|(i, &(off, _, kn))| stiff_at(i, lambda[off + kn]))
                    .collect();
                let change = new
                    .iter()
                    .zip(&stiff)
                    .flat_map(|(a, b)| {
                        a.k.iter()
                            .chain(std::iter::once(&a.e_n))
                            .zip(b.k.iter().chain(std::iter::once(&b.e_n)))
                            .map(|(x, y)| (x - y).abs() / y.abs().max(1e-300))
                    })
                    .fold(0.0, f64::max);
                stiff = new;
                settled = change <= options.stiffness_tolerance;
                if outer + 1 == options.max_outer_iterations {
                    converged = false;
                    last_reason = format!(
                        "{} stiffness updates without settling (last relative change {change:.1e})",
                        options.max_outer_iterations
                    );
                }
            }
            if !converged {
                failures.push(if attempt == 0 {
                    format!("directly: {last_reason}")
                } else {
                    format!(
                        "on the load path, at {:.0} % of the load: {last_reason}",
                        100.0 * fraction
                    )
                });
                continue 'attempts;
            }
        }
        break;
    }
    if !converged && failures.len() > 1 {
        last_reason = failures.join("; ");
    }
    load.set(1.0);
    // Re-check the reported solution.
    let (delta, lambda, tangent, grad, sliding_ratio) = eval(&z, &stiff, true);
    let gl = &g * &lambda;
    let equilibrium_residual = (gl + w).norm();
    let actuator_residual = grad.rows(6, n_act).norm();
    let sum_fn: f64 = layout
        .contacts
        .iter()
        .map(|&(off, _, kn)| lambda[off + kn])
        .sum();
    let target = options.tolerance * 1f64.max(w.norm()).max(sum_fn);
    if converged && merit(&grad) > 10.0 * target {
        converged = false;
        last_reason = format!(
            "residual {:.3e} above the tolerance after the stiffness update",
            merit(&grad)
        );
    }
    let mut out_contacts = Vec::with_capacity(contacts.len());
    for (i, &(off, _, kn)) in layout.contacts.iter().enumerate() {
        let mut wrench = [0.0; 6];
        for (k, &comp) in layout.models[i].components().iter().enumerate() {
            wrench[comp] = lambda[off + k];
        }
        let f_n = wrench[2];
        let (margin, state) = if f_n > 0.0 {
            let model = crate::analysis::model_at(&layout.models[i], &pairs[i], f_n)?;
            let margin = cone_margin(&model, &wrench);
            // Sliding: the elastic friction load beyond the limit (regularised law).
            let at_limit = options.coulomb_sliding && sliding_ratio[i] > 1.0;
            let state = if at_limit {
                ContactState::AtFrictionLimit
            } else if margin > 0.0 {
                ContactState::Sticks
            } else {
                ContactState::Slips
            };
            (margin, state)
        } else {
            (0.0, ContactState::Separated)
        };
        out_contacts.push(CompliantContact {
            name: names[i].clone(),
            wrench,
            normal_force: f_n,
            indentation_m: delta[off + kn],
            cone_margin_n: margin,
            state,
        });
    }
    let of_state = |s: ContactState| -> Vec<String> {
        out_contacts
            .iter()
            .filter(|c| c.state == s)
            .map(|c| c.name.clone())
            .collect()
    };
    let status = if !converged {
        CompliantGripStatus::NotConverged {
            reason: last_reason,
        }
    } else if !of_state(ContactState::Slips).is_empty() {
        CompliantGripStatus::Slips {
            contacts: of_state(ContactState::Slips),
        }
    } else if !of_state(ContactState::AtFrictionLimit).is_empty() {
        CompliantGripStatus::HoldsAtFrictionLimit {
            contacts: of_state(ContactState::AtFrictionLimit),
        }
    } else if !of_state(ContactState::Separated).is_empty() {
        CompliantGripStatus::Separated {
            contacts: of_state(ContactState::Separated),
        }
    } else {
        CompliantGripStatus::Holds
    };
    // The slip this grip leaves (module docs, "Slip history").
    let slip: Vec<[f64; 6]> = layout
        .contacts
        .iter()
        .enumerate()
        .map(|(i, &(off, _, kn))| {
            let comps = layout.models[i].components();
            let mut out = [0.0; 6];
            for (k, &comp) in comps.iter().enumerate() {
                out[comp] = sigma[off + k];
            }
            let loaded = lambda[off + kn] > 0.0;
            let r = sliding_ratio[i];
            let keep = if r > SLIP_RESET_RATIO {
                SLIP_RESET_RATIO / r
            } else {
                1.0
            };
            for &(j, torsion) in &friction[i] {
                if torsion && stiff[i].e_n <= 0.0 {
                    continue;
                }
                let elastic = delta[off + j] - sigma[off + j];
                // A separated contact starts again unloaded; a loaded one keeps `keep` of
                // its elastic deformation.
                let slid = if loaded {
                    elastic * (1.0 - keep)
                } else {
                    elastic
                };
                out[comps[j]] = sigma[off + j] + slid;
            }
            out
        })
        .collect();
    let joint_torques = hand.jacobian.transpose() * &lambda;
    let actuator_torques = ja.transpose() * &lambda;
    Ok(CompliantGrip {
        status,
        contacts: out_contacts,
        object_displacement: std::array::from_fn(|r| z[r]),
        actuator_deflection: z.rows(6, n_act).iter().copied().collect(),
        actuator_torques: actuator_torques.iter().copied().collect(),
        joint_torques: joint_torques.iter().copied().collect(),
        equilibrium_residual,
        actuator_residual,
        iterations,
        load_path: converged && failures.len() == 1,
        lambda: lambda.iter().copied().collect(),
        tangent,
        g,
        ja,
        offsets: layout.contacts.iter().map(|c| c.0).collect(),
        models: layout.models,
        pairs,
        slip,
        wrench: std::array::from_fn(|r| w[r]),
    })
}

#[cfg(test)]
mod tests;
