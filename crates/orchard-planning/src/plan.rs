//! Grasp synthesis: a gesture closing on an object, analysed by the one grasp pipeline
//! (`orchard_grasp::analysis::analyze_grasp`).
//!
//! # Steps ([`plan_grasp`])
//! 1. **Placement.** The object's centre goes where the gesture's placement rule puts it
//!    ([`PlanTarget::nominal_hand_from_object`]); the search ([`crate::search`]) then tries
//!    small rigid offsets of it (translations within `offset_range_m`, rotations within
//!    `rotation_range_rad`, both in H about the object's centre; no rotation for a sphere),
//!    deterministic for a seed and evaluated in parallel. Every candidate is then moved onto
//!    the parts of the hand that do not move while the fingers close, because contacts there
//!    can only come from the placement: onto the palm for a gesture that needs the palm, and
//!    onto every still finger (one the synergy does not move) that must touch, along the
//!    normal of its nearest expected segment at the preshape.
//! 2. **Closing** ([`crate::closing`]): from the gesture's preshape along its synergy until the
//!    links touch (penetration at most 0.1 mm), joint limits and the coupled swing respected.
//! 3. **Contacts** ([`crate::hand_object`]): every hand geometry object within `touch_band` of
//!    the object, with its segment, point, inward normal and relative curvature; one Hertz
//!    pair per contact (pad and object materials from `data/materials.toml`).
//! 4. **Checks, in order, each giving the status that says why**: no contact at all or a
//!    preshape inside the object (`unreachable`); hand links of different fingers or a finger
//!    and the palm penetrating each other (`collision`); an involved finger touching with none
//!    of its expected segments, or the palm not touching where the gesture needs it
//!    (`insufficient_contact`); no force closure (`not_force_closure`); no contact forces that
//!    hold the weight within friction and the actuators' stall torques, a bruising peak
//!    pressure, or a held grip that slips under the weight or under one of the paper's 1.8
//!    m/s² accelerations (`infeasible`, with the reason).
//! 5. **The held grip** ([`HeldGripModel`]): by default the servos' squeeze
//!    ([`crate::squeeze`]: 0.05 rad past first contact along the synergy, the feed-forward of
//!    the grip the analysis expects, the compliant grip of the contacts and the servos, pads
//!    sliding onto their friction limit where the squeeze pushes them obliquely). It must hold
//!    under the weight within the stall torques and the bruise limit, and through each
//!    1.8 m/s² case with the same command (the hand does not re-plan during the move), the
//!    object moving at most 5 mm and 5 deg under each load. [`HeldGripModel::LightestGrip`]
//!    keeps the analysis' held grip instead (the lightest grip through the grasp stiffness,
//!    [`JointStiffness`]).
//! 6. **Score** ([`PlanObjective`]): by default the least cone margin (N) of the held grip
//!    through the six cases, ties broken by epsilon_L1 (margins closer than 1e-9 N tie: a pad
//!    that the squeeze slides onto its friction limit leaves a margin of round-off size, and
//!    round-off does not choose; a stable candidate's epsilon_L1 is computed for the tie, the
//!    light analysis below leaving the quality out). A failing candidate ranks below any
//!    stable one, and failures rank among themselves by how far they got (the order above).
//!    Among candidates of one status, those whose fingers all close firmly onto the object
//!    rank first ([`PlanOptions::min_approach_cosine`]): per finger the contact that its
//!    closing drives most directly into the surface, `cos = v . n / |v|` with `v` the contact
//!    point's velocity along the synergy and `n` the inward normal; a finger whose best contact
//!    only grazes the object (its pad sweeps along the surface) touches at this placement and
//!    misses it a fraction of a millimetre away, so the placement errors of a real grasp
//!    (the trials' ±2 mm) lose it.
//!
//! Candidates are scored with a light analysis (force closure, the forces under the weight and
//! the held grip through the load cases: `AnalysisParts::FORCES_ONLY`, which leaves out the
//! forces re-optimised per case, unused by the score); the chosen one is analysed again in full
//! (quality, minimum friction, the linearised cross-check, the re-optimised upper bounds) for
//! the report. [`CandidateEvaluator`] runs one candidate alone (benchmarks:
//! `benches/synthesis.rs`).
//!
//! Frames and units: SI; `_h` fields are in the hand frame H. The object frame O is the
//! object's own; the grasp problem handed to the analysis is in O.

use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};
use orchard_contact::hertz::{patch_model_from_hertz, HertzBody, HertzPair, Surface};
use orchard_contact::{BruiseCheck, Contact, ContactFrame, HertzPatch, MaterialLibrary};
use orchard_geometry::{self_collisions, GeometryModel, ObjectGeometry, Proximity, Segment};
use orchard_grasp::analysis::{
    analyze_grasp, AnalysisOptions, AnalysisParts, ContactLimits, GraspAnalysis,
};
use orchard_grasp::problem::{ContactHertz, GraspProblem, LoadCase};
use orchard_grasp::quality::QualityOptions;
use orchard_grasp::{CompliantGrip, GfoStatus, InfeasibilityReason};
use orchard_kinematics::hand_jacobian::{hand_jacobian, HandContact};
use orchard_kinematics::{forward_kinematics, point_jacobian_actuators, KinematicsData};
use orchard_model::{ActuatorVector, HandModel};
use orchard_object::{Object, Shape};
use serde::Serialize;

use crate::closing::{
    close_hand, Closing, ClosingModel, ClosingOptions, ClosingStatus, ProximityOracle,
};
use crate::fingertip_analysis::{dynamic_test_accelerations, DYNAMIC_TEST_ACCELERATION};
use crate::hand_object::{touch_contacts, GeometryOracle, HandSurface, TouchContact};
pub use crate::joint_stiffness::JointStiffness;
use crate::search::{search, SearchOptions};
use crate::squeeze::{self, SqueezeOptions};
use crate::PlanningError;

/// What a gesture asks of the hand, resolved for one hand model and one object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanTarget {
    /// Gesture name.
    pub gesture: String,
    /// Actuator positions before closing (rad or m).
    pub preshape: ActuatorVector,
    /// Relative closing speeds (>= 0).
    pub synergy: ActuatorVector,
    /// Fingers (indices into the model's fingers) that must touch, each with the segments it is
    /// expected to touch with (at least one of them must touch).
    pub required: Vec<(usize, Vec<Segment>)>,
    /// Fingers that must not touch the object.
    pub not_involved: Vec<usize>,
    /// Whether the palm must touch.
    pub palm_contact: bool,
    /// Object frame O in H before the search's offsets.
    pub nominal_hand_from_object: Isometry3<f64>,
    /// Gravity in H, m/s² (the gesture's working orientation).
    pub gravity_h: Vector3<f64>,
}

/// What [`plan_grasp`] maximises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanObjective {
    /// The least cone margin of the held grip over the dynamic-test cases (N), ties by
    /// epsilon_L1.
    DynamicMargin,
    /// epsilon_L1 of the grasp (ties by the dynamic margin).
    Epsilon,
}

/// The grip that is judged under the weight and held through the dynamic-test cases.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum HeldGripModel {
    /// The servos squeeze past first contact along the gesture's synergy, with the feed-forward
    /// of the grip the analysis expects ([`crate::squeeze`]; the default). Needs a finite joint
    /// stiffness ([`JointStiffness::Servo`] or [`JointStiffness::Uniform`]).
    Squeeze(SqueezeOptions),
    /// The analysis' held grip: the lightest grip under the weight with the held-grip friction
    /// safety factor, each case's inertial wrench applied through the grasp stiffness
    /// (`orchard_grasp::analysis`, linear; contacts the lightest grip leaves unloaded carry no
    /// preload).
    LightestGrip,
}

impl Default for HeldGripModel {
    fn default() -> Self {
        HeldGripModel::Squeeze(SqueezeOptions::default())
    }
}

/// Settings of [`plan_grasp`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanOptions {
    pub search: SearchOptions,
    pub closing: ClosingOptions,
    /// A hand object within this distance of the object is a contact, m.
    pub touch_band: f64,
    /// Contacts of one link closer than this are one contact, m.
    pub merge_distance: f64,
    /// Translation range of the placement search, m, per axis of H.
    pub offset_range_m: f64,
    /// Rotation range of the placement search, rad, per axis of H (not for spheres).
    pub rotation_range_rad: f64,
    pub hand_surface: HandSurface,
    /// Acceleration of the paper's dynamic test, m/s² (section 5.1: 1.8).
    pub dynamic_acceleration: f64,
    /// The joint stiffness of the grasp stiffness behind the held grip (default: the servo
    /// stiffness of the joint control, [`JointStiffness::Servo`]).
    pub joint_stiffness: JointStiffness,
    /// The held grip of the static and dynamic checks (default: the servos' squeeze).
    pub held_grip: HeldGripModel,
    pub objective: PlanObjective,
    /// Settings of the final analysis (the candidates' light analysis uses the same ones with
    /// the quality, minimum friction and linearised check left out, and the patch forces
    /// settled to 0.1 %). Default: patches that follow their own force
    /// ([`ContactLimits::FOLLOW_FORCE`]) and the quality without the L1 volume, whose full hull
    /// of the primitive wrenches took about two thirds of the final analysis (35 of 50 ms for
    /// the palm grasp); both epsilons come from the nearest-facet search at the same accuracy.
    /// Set `analysis.quality.compute_volume` to have it.
    pub analysis: AnalysisOptions,
    /// Pad material name (`None`: the material library's default).
    pub pad_material: Option<String>,
    /// Candidates whose every moving finger has a contact with at least this approach cosine
    /// rank above those of the same status that do not (module docs, step 6; in [0, 1], 0:
    /// no preference). Default 0.5: the contact point moves within 60 deg of the normal.
    pub min_approach_cosine: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            search: SearchOptions::default(),
            closing: ClosingOptions::default(),
            touch_band: 5e-4,
            merge_distance: 5e-3,
            offset_range_m: 0.006,
            rotation_range_rad: 10f64.to_radians(),
            hand_surface: HandSurface::default(),
            dynamic_acceleration: DYNAMIC_TEST_ACCELERATION,
            joint_stiffness: JointStiffness::Servo,
            held_grip: HeldGripModel::default(),
            objective: PlanObjective::DynamicMargin,
            analysis: AnalysisOptions {
                contact_limits: ContactLimits::FOLLOW_FORCE,
                quality: QualityOptions {
                    compute_volume: false,
                    ..QualityOptions::default()
                },
                ..AnalysisOptions::default()
            },
            pad_material: None,
            min_approach_cosine: 0.5,
        }
    }
}

/// Why a plan is not stable.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum InfeasibleCause {
    /// No contact forces hold the weight within the friction cones.
    Friction { detail: String },
    /// An actuator would need more than its stall torque.
    Actuator { actuator: String },
    /// A contact's Hertz peak pressure exceeds the object's allowable pressure.
    Bruising {
        contact: String,
        peak_pressure: f64,
        allowable: f64,
    },
    /// The held grip slips under a dynamic-test acceleration.
    DynamicSlip { case: String, contacts: Vec<String> },
    /// The squeezed grip slips (or finds no equilibrium) under the weight alone.
    StaticSlip { detail: String },
}

/// The outcome of a plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum PlanStatus {
    Stable,
    Unreachable {
        reason: String,
    },
    Collision {
        reason: String,
    },
    InsufficientContact {
        reason: String,
        touched: Vec<String>,
        required: Vec<String>,
    },
    NotForceClosure {
        reason: String,
    },
    Infeasible {
        reason: String,
        cause: InfeasibleCause,
    },
}

impl PlanStatus {
    /// How far the grasp got: 5 stable, 4 infeasible, 3 not force closure, 2 insufficient
    /// contact, 1 collision, 0 unreachable.
    pub fn rank(&self) -> u8 {
        match self {
            PlanStatus::Stable => 5,
            PlanStatus::Infeasible { .. } => 4,
            PlanStatus::NotForceClosure { .. } => 3,
            PlanStatus::InsufficientContact { .. } => 2,
            PlanStatus::Collision { .. } => 1,
            PlanStatus::Unreachable { .. } => 0,
        }
    }
    /// The snake_case name.
    pub fn name(&self) -> &'static str {
        match self {
            PlanStatus::Stable => "stable",
            PlanStatus::Unreachable { .. } => "unreachable",
            PlanStatus::Collision { .. } => "collision",
            PlanStatus::InsufficientContact { .. } => "insufficient_contact",
            PlanStatus::NotForceClosure { .. } => "not_force_closure",
            PlanStatus::Infeasible { .. } => "infeasible",
        }
    }
    /// True for [`PlanStatus::Stable`].
    pub fn is_stable(&self) -> bool {
        matches!(self, PlanStatus::Stable)
    }
}

impl std::fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanStatus::Stable => write!(f, "stable"),
            PlanStatus::Unreachable { reason }
            | PlanStatus::Collision { reason }
            | PlanStatus::InsufficientContact { reason, .. }
            | PlanStatus::NotForceClosure { reason }
            | PlanStatus::Infeasible { reason, .. } => write!(f, "{}: {reason}", self.name()),
        }
    }
}

/// One contact of the plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannedContact {
    /// Link name.
    pub link: String,
    /// Finger name (`None`: palm).
    pub finger: Option<String>,
    pub segment: Segment,
    /// Contact point, m, H.
    pub position_h: [f64; 3],
    /// Inward normal (into the object), H.
    pub normal_h: [f64; 3],
    /// Signed distance at the final configuration, m.
    pub gap: f64,
    /// Object surface curvatures at the point, 1/m.
    pub object_curvature: [f64; 2],
    /// Normal force of the static grip under the weight, N.
    pub normal_force: Option<f64>,
    /// Hertz patch semi-axes at that force, m.
    pub patch_semi_axes: Option<[f64; 2]>,
    /// Hertz peak pressure at that force, Pa.
    pub peak_pressure: Option<f64>,
    /// The contact force on the object in H, N (for drawing).
    pub force_h: Option<[f64; 3]>,
    /// Normal force of the held (squeezed) grip under the weight, N (`None`: not evaluated,
    /// e.g. with [`HeldGripModel::LightestGrip`]).
    pub held_normal_force: Option<f64>,
    /// Hertz peak pressure of the held grip under the weight, Pa.
    pub held_peak_pressure: Option<f64>,
}

/// The held grip of a plan under the weight ([`HeldGripModel`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannedHeldGrip {
    /// `"squeeze"` or `"lightest_grip"`.
    pub model: &'static str,
    /// Under the weight: the compliant grip's status (`"holds"`, ...) or why the object slipped, as
    /// the plan judges it (squeeze); the force optimisation's status (lightest grip).
    pub verdict: String,
    /// Squeeze command per actuator (name to rad), for [`HeldGripModel::Squeeze`].
    pub squeeze: std::collections::BTreeMap<String, f64>,
    /// Sum of the normal forces under the weight, N.
    pub total_normal_force: Option<f64>,
    /// Least cone margin under the weight, N.
    pub least_cone_margin: Option<f64>,
    /// The most loaded actuator and its torque over its stall torque.
    pub peak_actuator: Option<String>,
    pub peak_actuator_load: Option<f64>,
}

/// One dynamic-test case of the plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannedLoadCase {
    pub label: String,
    /// m/s², H.
    pub acceleration_h: [f64; 3],
    pub verdict: String,
    pub holds: bool,
    /// Least cone margin of the held grip, N.
    pub least_cone_margin: Option<f64>,
}

/// The result of [`plan_grasp`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraspPlan {
    pub status: PlanStatus,
    pub gesture: String,
    pub object: String,
    /// Joint name to position (rad or m), readable by `fk --config`.
    pub configuration: std::collections::BTreeMap<String, f64>,
    /// Actuator name to position.
    pub actuators: std::collections::BTreeMap<String, f64>,
    /// Object frame O in H: translation (m) and rotation (unit quaternion `[w, x, y, z]`).
    pub object_position_h: [f64; 3],
    pub object_orientation_h: [f64; 4],
    pub contacts: Vec<PlannedContact>,
    /// Exact force closure of the contacts (`None`: not analysed).
    pub force_closure: Option<bool>,
    pub epsilon_l1: Option<f64>,
    /// Least cone margin of the held grip over the dynamic cases, N.
    pub dynamic_margin: Option<f64>,
    /// How firmly the fingers close onto the object: over the fingers the synergy moves, the
    /// least of each finger's best contact's approach cosine (module docs, step 6; `None`:
    /// no moving finger touches).
    pub approach_cosine: Option<f64>,
    /// The held grip under the weight (`None`: the candidate failed before it).
    pub held_grip: Option<PlannedHeldGrip>,
    pub load_cases: Vec<PlannedLoadCase>,
    /// Why each actuator stopped.
    pub closing: Closing,
    /// Candidate placements evaluated.
    pub evaluations: usize,
    pub elapsed_s: f64,
    /// The full analysis of the chosen grasp.
    pub analysis: Option<GraspAnalysis>,
}

/// Everything that stays fixed while candidates are evaluated.
struct Context<'a> {
    model: &'a HandModel,
    geometry: &'a GeometryModel,
    closing_model: ClosingModel,
    object: &'a Object,
    object_geometry: ObjectGeometry,
    target: &'a PlanTarget,
    options: &'a PlanOptions,
    pad: HertzBody,
    object_body: HertzBody,
    mu: f64,
    allowable: Option<f64>,
    rolling_factor: f64,
    light: AnalysisOptions,
    /// Joint stiffness per DOF, N m/rad (`None`: rigid).
    joint_stiffness: Option<Vec<f64>>,
    /// Servo stiffness per actuator and the squeeze settings, for [`HeldGripModel::Squeeze`].
    squeeze: Option<(Vec<f64>, SqueezeOptions)>,
    /// Per still finger expected to touch (no actuator of the synergy moves any of its links):
    /// its geometry objects on the expected segments.
    still_objects: Vec<Vec<usize>>,
    /// Link placements at the preshape (the palm placement rule reads them for every
    /// candidate).
    preshape_hand_from_link: Vec<Isometry3<f64>>,
}

/// One candidate's evaluation.
struct Evaluation {
    status: PlanStatus,
    score: f64,
    tie: f64,
    /// [`GraspPlan::approach_cosine`] (NaN: not closed).
    approach: f64,
    /// Whether `approach` reaches [`PlanOptions::min_approach_cosine`] (or no moving finger
    /// touches).
    firm: bool,
    hand_from_object: Isometry3<f64>,
    closing: Closing,
    contacts: Vec<TouchContact>,
    analysis: Option<GraspAnalysis>,
    held: Option<Held>,
}

/// The squeezed grip of a candidate under the weight and through the load cases.
struct Held {
    command: orchard_grasp::GripCommand,
    /// The squeeze alone (no load, no feed-forward).
    reference: CompliantGrip,
    weight: CompliantGrip,
    /// Each contact's Hertz patch under the weight (`None`: unloaded or no Hertz data).
    patches: Vec<Option<HertzPatch>>,
    /// The most loaded actuator under the weight and its torque over its stall torque.
    peak_actuator: Option<(usize, f64)>,
    cases: Vec<CompliantGrip>,
}

/// Scores (N for the dynamic margin, dimensionless for epsilon) closer than this are equal:
/// a held grip whose pads slide onto their friction limit has a least cone margin of round-off
/// size (1e-15 to 1e-11 N), and round-off is not a reason to prefer one placement; the tie
/// decides instead.
const SCORE_RESOLUTION: f64 = 1e-9;

/// The settling tolerance of the patch-force iteration in the candidates' light analysis
/// (relative to the total normal force; the chosen candidate is analysed again at the plan's
/// own tolerance, [`ContactLimits::FOLLOW_FORCE`] by default). A candidate is ranked on patches
/// within 0.1 % of their own forces.
const LIGHT_PATCH_TOLERANCE: f64 = 1e-3;

fn better(a: &Evaluation, b: &Evaluation) -> bool {
    let (ra, rb) = (a.status.rank(), b.status.rank());
    if ra != rb {
        return ra > rb;
    }
    if a.firm != b.firm {
        return a.firm;
    }
    // (-inf against -inf gives NaN: equal.)
    if (a.score - b.score).abs() > SCORE_RESOLUTION {
        return a.score > b.score;
    }
    a.tie > b.tie
}

/// `nominal` moved by the offset `o` (translation m, then rotation vector rad; both in H, the
/// rotation about the object's centre).
pub(crate) fn offset_pose(nominal: &Isometry3<f64>, o: &Vector6<f64>) -> Isometry3<f64> {
    let rot = UnitQuaternion::from_scaled_axis(Vector3::new(o[3], o[4], o[5]));
    let t = nominal.translation.vector + Vector3::new(o[0], o[1], o[2]);
    Isometry3::from_parts(Translation3::from(t), rot * nominal.rotation)
}

/// One candidate of [`plan_grasp`] evaluated on its own: the closing, contacts, checks and light
/// analysis the search runs per placement (for benchmarks and for tests of the fast paths).
#[doc(hidden)]
pub struct CandidateEvaluator<'a> {
    ctx: Context<'a>,
}

/// What [`CandidateEvaluator::evaluate`] found for one placement.
#[doc(hidden)]
#[derive(Clone, Debug, PartialEq)]
pub struct CandidateOutcome {
    pub status: PlanStatus,
    /// The objective's value (`-inf` for a failing candidate).
    pub score: f64,
    pub closing: Closing,
    pub contacts: Vec<TouchContact>,
}

impl<'a> CandidateEvaluator<'a> {
    /// The evaluator of [`plan_grasp`] for these inputs (same errors).
    pub fn new(
        model: &'a HandModel,
        geometry: &'a GeometryModel,
        target: &'a PlanTarget,
        object: &'a Object,
        options: &'a PlanOptions,
    ) -> Result<Self, PlanningError> {
        Ok(Self {
            ctx: context(model, geometry, target, object, options)?,
        })
    }

    /// Evaluates the object placed at `hand_from_object` (before the palm placement rule).
    pub fn evaluate(&self, hand_from_object: &Isometry3<f64>) -> CandidateOutcome {
        let e = evaluate(&self.ctx, hand_from_object, false);
        CandidateOutcome {
            status: e.status,
            score: e.score,
            closing: e.closing,
            contacts: e.contacts,
        }
    }

    /// The placement of the search's nominal candidate.
    pub fn nominal(&self) -> Isometry3<f64> {
        self.ctx.target.nominal_hand_from_object
    }
}

/// The fixed part of an evaluation (materials, Hertz bodies, closing model), checked.
fn context<'a>(
    model: &'a HandModel,
    geometry: &'a GeometryModel,
    target: &'a PlanTarget,
    object: &'a Object,
    options: &'a PlanOptions,
) -> Result<Context<'a>, PlanningError> {
    options.analysis.validate().map_err(PlanningError::Grasp)?;
    if !(0.0..=1.0).contains(&options.min_approach_cosine) {
        return Err(PlanningError::invalid(
            "min_approach_cosine",
            format!("must be in [0, 1], got {}", options.min_approach_cosine),
        ));
    }
    let shape = object.shape().ok_or_else(|| {
        PlanningError::invalid("object.shape", "an object to grasp needs a shape")
    })?;
    if object.mass().is_none() {
        return Err(PlanningError::invalid(
            "object.mass",
            "an object to grasp needs a mass",
        ));
    }
    let object_geometry = ObjectGeometry::new(shape)
        .map_err(|e| PlanningError::invalid("object.shape", e.to_string()))?;
    let lib = MaterialLibrary::builtin();
    let defaults = lib.defaults()?;
    let pad_name = options
        .pad_material
        .clone()
        .unwrap_or_else(|| defaults.pad_material.clone());
    let object_name = object
        .material()
        .map(str::to_string)
        .unwrap_or_else(|| defaults.object_material.clone());
    let pad_mat = lib.get(&pad_name)?;
    let obj_mat = lib.get(&object_name)?;
    let mu = lib.friction(&pad_name, &object_name)?;
    let n_act = model.actuator_count();
    if target.preshape.len() != n_act || target.synergy.len() != n_act {
        return Err(PlanningError::invalid(
            "target.preshape/synergy",
            format!(
                "{} and {} entries for {n_act} actuators",
                target.preshape.len(),
                target.synergy.len()
            ),
        ));
    }
    let mut preshape_kin = KinematicsData::new(model);
    forward_kinematics(
        model,
        &mut preshape_kin,
        &model.joints_from_actuators(&target.preshape),
    );
    Ok(Context {
        model,
        geometry,
        closing_model: ClosingModel::new(model)?,
        object,
        object_geometry,
        target,
        options,
        pad: HertzBody {
            surface: Surface::flat(),
            elastic: pad_mat.elastic,
        },
        object_body: HertzBody {
            surface: Surface::flat(),
            elastic: obj_mat.elastic,
        },
        mu,
        allowable: obj_mat.allowable_pressure,
        rolling_factor: defaults.rolling_factor,
        light: AnalysisOptions {
            parts: AnalysisParts::FORCES_ONLY,
            contact_limits: match options.analysis.contact_limits {
                ContactLimits::HertzAtNormalForce {
                    max_iterations,
                    tolerance,
                } => ContactLimits::HertzAtNormalForce {
                    max_iterations,
                    tolerance: tolerance.max(LIGHT_PATCH_TOLERANCE),
                },
                other => other,
            },
            ..options.analysis
        },
        joint_stiffness: options.joint_stiffness.per_dof(model)?,
        squeeze: match options.held_grip {
            HeldGripModel::LightestGrip => None,
            HeldGripModel::Squeeze(sq) => {
                sq.validate()?;
                let k = options
                    .joint_stiffness
                    .per_actuator(model)?
                    .ok_or_else(|| {
                        PlanningError::invalid(
                            "held_grip",
                            "a squeeze needs a finite joint stiffness (servo or uniform); with \
                         rigid joints choose the lightest grip",
                        )
                    })?;
                Some((k, sq))
            }
        },
        still_objects: still_finger_objects(model, geometry, target)?,
        preshape_hand_from_link: preshape_kin.hand_from_link,
    })
}

/// Plans `target` on `object` with `model` (see the module docs).
///
/// Errors: bad input (an object without shape or mass, unknown materials, a target of the
/// wrong size, invalid options). Every outcome of the planning itself is a status.
pub fn plan_grasp(
    model: &HandModel,
    geometry: &GeometryModel,
    target: &PlanTarget,
    object: &Object,
    options: &PlanOptions,
) -> Result<GraspPlan, PlanningError> {
    let start = Instant::now();
    let ctx = context(model, geometry, target, object, options)?;
    let shape = object.shape().expect("checked by context");
    let symmetric = matches!(shape, Shape::Sphere { .. });
    let r = options.offset_range_m;
    let a = if symmetric {
        0.0
    } else {
        options.rotation_range_rad
    };
    let range = Vector6::new(r, r, r, a, a, a);
    if options.search.samples == 0 && options.search.refine_rounds == 0 {
        // Nothing to search: the nominal placement is the plan. Analysed once, in full, rather
        // than once light to rank it among no others and again in full (the same plan).
        let best = evaluate(
            &ctx,
            &offset_pose(&target.nominal_hand_from_object, &Vector6::zeros()),
            true,
        );
        return Ok(report(&ctx, best, 1, start));
    }
    let result = search(
        &range,
        &options.search,
        |o| {
            evaluate(
                &ctx,
                &offset_pose(&target.nominal_hand_from_object, o),
                false,
            )
        },
        better,
    );
    // Full analysis of the chosen grasp.
    let best = evaluate(&ctx, &result.best.hand_from_object, true);
    Ok(report(&ctx, best, result.evaluations + 1, start))
}

/// The geometry objects, on their expected segments, of every finger that must touch but that
/// the synergy does not move (a side stop such as the palm grasp's adducted thumb).
fn still_finger_objects(
    model: &HandModel,
    geometry: &GeometryModel,
    target: &PlanTarget,
) -> Result<Vec<Vec<usize>>, PlanningError> {
    let closing_model = ClosingModel::new(model)?;
    let moving = |link| {
        (0..model.actuator_count()).any(|a| target.synergy[a] > 0.0 && closing_model.moves(a, link))
    };
    let mut out = Vec::new();
    for (f, segments) in &target.required {
        let objects: Vec<usize> = geometry
            .objects()
            .iter()
            .enumerate()
            .filter(|(_, o)| o.finger == Some(*f))
            .map(|(i, _)| i)
            .collect();
        if objects.iter().any(|&i| moving(geometry.objects()[i].link)) {
            continue;
        }
        let expected: Vec<usize> = objects
            .into_iter()
            .filter(|&i| segments.contains(&geometry.objects()[i].segment))
            .collect();
        if !expected.is_empty() {
            out.push(expected);
        }
    }
    Ok(out)
}

/// The placement rules that read the hand at its preshape. The palm and a still finger do not
/// move while the fingers close, so their contacts can only come from the placement: for a
/// gesture that holds the object against the palm, the object moves along the palm's normal
/// until it touches the palm; for every still finger expected to touch, along that finger's
/// normal until it touches it (then onto the palm again, twice, so that both hold within the
/// touch band when the normals are not orthogonal). An object moved onto the palm rests on
/// whatever it meets there: one centred past the palm's edge is moved along the edge's
/// oblique normal and can end inside a finger's proximal phalanx, so it is pushed back out of
/// every link of the open hand ([`clear_of_preshape`]) and rests on the hand.
fn place(ctx: &Context<'_>, hand_from_object: &Isometry3<f64>) -> Isometry3<f64> {
    let mut pose = *hand_from_object;
    let palm = ctx.target.palm_contact;
    if palm {
        pose = onto(ctx, &pose, ctx.geometry.palm_objects());
    }
    for _ in 0..2 {
        for still in &ctx.still_objects {
            pose = onto(ctx, &pose, still);
            if palm {
                pose = onto(ctx, &pose, ctx.geometry.palm_objects());
            }
        }
    }
    if palm {
        pose = clear_of_preshape(ctx, &pose);
    }
    pose
}

/// A hand closed on the object at one placement, without a search: what the experiments
/// re-close for their perturbed trials.
#[derive(Clone, Debug)]
pub struct ClosedGrasp {
    /// `None` when the hand closed on the object and its contacts could be analysed; otherwise
    /// why not (unreachable, collision, contacts that cannot be analysed).
    pub failure: Option<PlanStatus>,
    /// The gesture's expected contacts that the closing did not make (the `insufficient_contact`
    /// a plan would report); the problem is built from the contacts there are, because whether
    /// they hold the object is for the stability tests to say.
    pub formation: Option<PlanStatus>,
    /// How far the placement was moved out of the open hand first (m; 0 when the object was
    /// clear of the preshape).
    pub cleared_m: f64,
    /// Object frame O in H (moved onto the palm for a gesture with palm contact).
    pub hand_from_object: Isometry3<f64>,
    pub closing: Closing,
    /// Contact names (`"index fingertip"`, `"palm"`), in the problem's order.
    pub contact_names: Vec<String>,
    /// Signed distance of each contact at the closed configuration, m (negative: penetration).
    pub contact_gaps: Vec<f64>,
    /// The grasp problem in O (gravity of the target, the hand Jacobian at the closed
    /// configuration, the dynamic-test load cases), when the contacts were built.
    pub problem: Option<GraspProblem>,
}

/// Closes `target`'s gesture on `object` placed at `hand_from_object` (O in H) and builds the
/// grasp problem of the contacts, as one candidate of [`plan_grasp`] (same checks, same
/// contact models) but without judging the mechanics, and with two differences that follow
/// from a real placement: an object placed into the open hand is first pushed out of it (a
/// placement cannot overlap the hand: along the normal of the deepest penetrating link at the
/// preshape until it is within half the touch band of it, [`ClosedGrasp::cleared_m`]), and a
/// missing expected contact is reported ([`ClosedGrasp::formation`]) instead of stopping the
/// analysis. Errors: bad input, as [`plan_grasp`].
pub fn close_at(
    model: &HandModel,
    geometry: &GeometryModel,
    target: &PlanTarget,
    object: &Object,
    options: &PlanOptions,
    hand_from_object: &Isometry3<f64>,
) -> Result<ClosedGrasp, PlanningError> {
    let ctx = context(model, geometry, target, object, options)?;
    let cleared = clear_of_preshape(&ctx, hand_from_object);
    let cleared_m = (cleared.translation.vector - hand_from_object.translation.vector).norm();
    Ok(match close_and_build(&ctx, &cleared, false) {
        Ok(b) => ClosedGrasp {
            failure: None,
            formation: b.formation,
            cleared_m,
            hand_from_object: b.hand_from_object,
            contact_names: b.contacts.iter().map(|t| contact_name(model, t)).collect(),
            contact_gaps: b.contacts.iter().map(|t| t.gap).collect(),
            closing: b.closing,
            problem: Some(b.problem),
        },
        Err(e) => ClosedGrasp {
            failure: Some(e.status),
            formation: None,
            cleared_m,
            hand_from_object: e.hand_from_object,
            contact_names: e.contacts.iter().map(|t| contact_name(model, t)).collect(),
            contact_gaps: e.contacts.iter().map(|t| t.gap).collect(),
            closing: e.closing,
            problem: None,
        },
    })
}

impl GraspPlan {
    /// The chosen placement, object frame O in H.
    pub fn hand_from_object(&self) -> Isometry3<f64> {
        let [w, x, y, z] = self.object_orientation_h;
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        Isometry3::from_parts(Translation3::from(Vector3::from(self.object_position_h)), q)
    }
}

/// The nearest of `objects` to the object placed at `hand_from_object`, the hand at its
/// preshape (`None`: none at a finite distance).
fn nearest_at_preshape(
    ctx: &Context<'_>,
    hand_from_object: &Isometry3<f64>,
    objects: &[usize],
) -> Option<Proximity> {
    let mut oracle = GeometryOracle::new(ctx.geometry, &ctx.object_geometry, *hand_from_object);
    ProximityOracle::update(&mut oracle, &ctx.preshape_hand_from_link);
    objects
        .iter()
        .map(|&i| oracle.proximity(i))
        .filter(|p| p.distance().is_finite())
        .min_by(|a, b| a.distance().total_cmp(&b.distance()))
}

/// The placement moved along the normal of `p` until the object is within half the touch band
/// of that hand object (toward it across a gap, away from it out of a penetration).
fn moved_to_touch(
    ctx: &Context<'_>,
    hand_from_object: &Isometry3<f64>,
    p: &Proximity,
) -> Isometry3<f64> {
    let mut moved = *hand_from_object;
    moved.translation.vector -= p.normal_h() * (p.distance() - 0.5 * ctx.options.touch_band);
    moved
}

/// The placement moved along the normal of the nearest of `objects` (hand geometry at the
/// preshape) until the object is within half the touch band of it.
fn onto(ctx: &Context<'_>, hand_from_object: &Isometry3<f64>, objects: &[usize]) -> Isometry3<f64> {
    nearest_at_preshape(ctx, hand_from_object, objects).map_or(*hand_from_object, |p| {
        moved_to_touch(ctx, hand_from_object, &p)
    })
}

/// The placement pushed out of the hand at its preshape: while a geometry object penetrates
/// the object, the placement moves along that object's normal until it is within half the
/// touch band of it (the deepest first; at most 8 moves, then as it is: the closing reports a
/// placement it cannot clear as unreachable).
fn clear_of_preshape(ctx: &Context<'_>, hand_from_object: &Isometry3<f64>) -> Isometry3<f64> {
    let all: Vec<usize> = (0..ctx.geometry.objects().len()).collect();
    let mut pose = *hand_from_object;
    for _ in 0..8 {
        match nearest_at_preshape(ctx, &pose, &all) {
            Some(p) if p.distance() < 0.0 => pose = moved_to_touch(ctx, &pose, &p),
            _ => break,
        }
    }
    pose
}

/// A hand closed on the object with its grasp problem, before the mechanics are judged.
struct Built {
    hand_from_object: Isometry3<f64>,
    closing: Closing,
    contacts: Vec<TouchContact>,
    problem: GraspProblem,
    /// The expected contacts that the closing did not make (only when they were not required:
    /// otherwise their absence is the failure).
    formation: Option<PlanStatus>,
    /// The hand's kinematics at the closed configuration.
    kin: KinematicsData,
}

fn evaluate(ctx: &Context<'_>, hand_from_object: &Isometry3<f64>, full: bool) -> Evaluation {
    let Built {
        hand_from_object,
        closing,
        contacts,
        problem,
        kin,
        ..
    } = match close_and_build(ctx, hand_from_object, true) {
        Ok(b) => b,
        Err(failed) => return *failed,
    };
    let (approach, firm) = approach(ctx, &kin, &contacts);
    let fail = |status: PlanStatus, closing: Closing, contacts: Vec<TouchContact>| Evaluation {
        status,
        score: f64::NEG_INFINITY,
        tie: f64::NEG_INFINITY,
        approach,
        firm,
        hand_from_object,
        closing,
        contacts,
        analysis: None,
        held: None,
    };
    let options = if full {
        &ctx.options.analysis
    } else {
        &ctx.light
    };
    let analysis = match analyze_grasp(&problem, options) {
        Ok(a) => a,
        Err(e) => {
            return fail(
                PlanStatus::NotForceClosure {
                    reason: format!("analysis failed: {e}"),
                },
                closing,
                contacts,
            )
        }
    };
    let (status, score, tie, held) = judge(ctx, &problem, &contacts, &analysis);
    Evaluation {
        status,
        score,
        tie,
        approach,
        firm,
        hand_from_object,
        closing,
        contacts,
        analysis: Some(analysis),
        held,
    }
}

/// The approach of the closing onto the object (module docs, step 6): over the fingers with a
/// contact that the synergy moves, the least of each finger's best `v . n / |v|` (`v` the
/// contact point's velocity in H per unit of synergy, `n` the inward normal), and whether it
/// reaches [`PlanOptions::min_approach_cosine`] (true when no moving finger touches).
fn approach(ctx: &Context<'_>, kin: &KinematicsData, contacts: &[TouchContact]) -> (f64, bool) {
    let model = ctx.model;
    let synergy = ctx.target.synergy.as_dvector();
    let mut jac = nalgebra::Matrix6xX::zeros(model.actuator_count());
    let mut best: Vec<Option<f64>> = vec![None; model.fingers().len()];
    for c in contacts {
        let Some(f) = c.finger else { continue };
        if point_jacobian_actuators(model, kin, c.link, &c.point_link, &mut jac).is_err() {
            continue;
        }
        let v = jac.fixed_rows::<3>(0) * synergy;
        let speed = v.norm();
        // A still finger (or one the synergy barely moves at the contact) has no approach.
        if speed.is_nan() || speed <= 1e-9 {
            continue;
        }
        let cos = v.dot(&c.frame_h.n.into_inner()) / speed;
        best[f] = Some(best[f].map_or(cos, |b: f64| b.max(cos)));
    }
    let least = best.into_iter().flatten().reduce(f64::min);
    match least {
        Some(a) => (a, a >= ctx.options.min_approach_cosine),
        None => (f64::NAN, true),
    }
}

/// Closes the hand at the placement and builds the grasp problem, or the failed evaluation
/// that says why not (unreachable, collision, insufficient contact).
///
/// With `formation_required` false, an involved finger touching with none of its expected
/// segments (or a palm that does not touch) does not stop it: the problem is built from the
/// contacts there are and [`Built::formation`] says what is missing.
fn close_and_build(
    ctx: &Context<'_>,
    hand_from_object: &Isometry3<f64>,
    formation_required: bool,
) -> Result<Built, Box<Evaluation>> {
    let placed = place(ctx, hand_from_object);
    let hand_from_object = &placed;
    let fail = |status: PlanStatus,
                closing: Closing,
                contacts: Vec<TouchContact>|
     -> Result<Built, Box<Evaluation>> {
        Err(Box::new(Evaluation {
            status,
            score: f64::NEG_INFINITY,
            tie: f64::NEG_INFINITY,
            approach: f64::NAN,
            firm: false,
            hand_from_object: *hand_from_object,
            closing,
            contacts,
            analysis: None,
            held: None,
        }))
    };
    let model = ctx.model;
    let mut kin = KinematicsData::new(model);
    let mut oracle = GeometryOracle::new(ctx.geometry, &ctx.object_geometry, *hand_from_object);
    let closing = match close_hand(
        model,
        &ctx.closing_model,
        &mut kin,
        &mut oracle,
        &ctx.target.preshape,
        &ctx.target.synergy,
        &ctx.options.closing,
    ) {
        Ok(c) => c,
        Err(e) => {
            let reason = format!("closing failed: {e}");
            let c = Closing::empty(model, reason.clone());
            return fail(PlanStatus::Unreachable { reason }, c, Vec::new());
        }
    };
    match &closing.status {
        ClosingStatus::Closed => {}
        s => {
            let reason = s.to_string();
            return fail(PlanStatus::Unreachable { reason }, closing, Vec::new());
        }
    }
    forward_kinematics(model, &mut kin, &closing.joint_positions);
    ProximityOracle::update(&mut oracle, &kin.hand_from_link);
    let contacts = touch_contacts(
        &oracle,
        &kin.hand_from_link,
        ctx.options.touch_band,
        ctx.options.merge_distance,
        &ctx.options.hand_surface,
    );
    if contacts.is_empty() {
        return fail(
            PlanStatus::Unreachable {
                reason: "the closed hand does not touch the object".into(),
            },
            closing,
            contacts,
        );
    }
    // Finger-finger and finger-palm collisions.
    let collisions = self_collisions(
        ctx.geometry,
        oracle.data(),
        -ctx.options.closing.penetration_tolerance,
    );
    if let Some((i, j, p)) = collisions.first() {
        let names = ctx.geometry.objects();
        let reason = format!(
            "{} and {} penetrate by {:.2} mm",
            names[*i].name,
            names[*j].name,
            -p.distance() * 1e3
        );
        return fail(PlanStatus::Collision { reason }, closing, contacts);
    }
    // Expected segments.
    let formation = segment_check(ctx, &contacts);
    if formation_required {
        if let Some(status) = formation {
            return fail(status, closing, contacts);
        }
    }
    // Mechanics.
    let problem = match build_problem(ctx, &kin, hand_from_object, &contacts) {
        Ok(p) => p,
        Err(e) => {
            return fail(
                PlanStatus::NotForceClosure {
                    reason: format!("contacts could not be analysed: {e}"),
                },
                closing,
                contacts,
            )
        }
    };
    Ok(Built {
        hand_from_object: *hand_from_object,
        closing,
        contacts,
        problem,
        formation,
        kin,
    })
}

fn segment_check(ctx: &Context<'_>, contacts: &[TouchContact]) -> Option<PlanStatus> {
    let fingers = &ctx.model.fingers();
    let label = |c: &TouchContact| match c.finger {
        Some(f) => format!("{} {}", fingers[f].name, c.segment.name()),
        None => "palm".to_string(),
    };
    let touched: Vec<String> = contacts.iter().map(label).collect();
    let mut required = Vec::new();
    let mut missing = Vec::new();
    for (f, segments) in &ctx.target.required {
        let names: Vec<&str> = segments.iter().map(|s| s.name()).collect();
        required.push(format!("{} ({})", fingers[*f].name, names.join("|")));
        let ok = contacts
            .iter()
            .any(|c| c.finger == Some(*f) && segments.contains(&c.segment));
        if !ok {
            missing.push(fingers[*f].name.clone());
        }
    }
    if ctx.target.palm_contact {
        required.push("palm".into());
        if !contacts.iter().any(|c| c.finger.is_none()) {
            missing.push("palm".into());
        }
    }
    let intruders: Vec<String> = ctx
        .target
        .not_involved
        .iter()
        .filter(|f| contacts.iter().any(|c| c.finger == Some(**f)))
        .map(|f| fingers[*f].name.clone())
        .collect();
    if missing.is_empty() && intruders.is_empty() {
        return None;
    }
    let mut reason = String::new();
    if !missing.is_empty() {
        reason.push_str(&format!("no expected contact for {}", missing.join(", ")));
    }
    if !intruders.is_empty() {
        if !reason.is_empty() {
            reason.push_str("; ");
        }
        reason.push_str(&format!(
            "fingers not involved touch the object: {}",
            intruders.join(", ")
        ));
    }
    Some(PlanStatus::InsufficientContact {
        reason,
        touched,
        required,
    })
}

fn build_problem(
    ctx: &Context<'_>,
    kin: &KinematicsData,
    hand_from_object: &Isometry3<f64>,
    touches: &[TouchContact],
) -> Result<GraspProblem, PlanningError> {
    let object_from_hand = hand_from_object.inverse();
    let r_oh = object_from_hand.rotation;
    let mut contacts = Vec::with_capacity(touches.len());
    let mut hertz = Vec::with_capacity(touches.len());
    let mut hand_contacts = Vec::with_capacity(touches.len());
    let mut names = Vec::with_capacity(touches.len());
    for (i, t) in touches.iter().enumerate() {
        let body = HertzBody {
            surface: t.relative_surface(),
            elastic: ctx.object_body.elastic,
        };
        let pair = HertzPair::new(&ctx.pad, &body)
            .map_err(|e| PlanningError::invalid(format!("contacts[{i}].hertz"), e.to_string()))?;
        let nominal = pair.at_force(1.0)?;
        let contact_model = patch_model_from_hertz(&nominal, ctx.mu, ctx.rolling_factor)?;
        let frame_o = ContactFrame {
            t: r_oh * t.frame_h.t,
            tau: r_oh * t.frame_h.tau,
            n: r_oh * t.frame_h.n,
        };
        contacts.push(Contact {
            position: object_from_hand * t.position_h,
            frame: frame_o,
            model: contact_model,
        });
        hertz.push(Some(ContactHertz {
            pair,
            allowable_pressure: ctx.allowable,
        }));
        hand_contacts.push(HandContact {
            link: t.link,
            point_link: t.point_link,
            frame_h: t.frame_h,
            model: contact_model,
        });
        names.push(contact_name(ctx.model, t));
    }
    let jacobian = hand_jacobian(ctx.model, kin, &hand_contacts)?;
    let hand = crate::fingertip_grasp::hand_load_of(ctx.model, jacobian).0;
    let g_o = r_oh * ctx.target.gravity_h;
    let mut problem = GraspProblem::new(ctx.object.clone(), contacts)
        .and_then(|p| p.with_contact_names(names))
        .and_then(|p| p.with_gravity(g_o))
        .and_then(|p| p.with_contact_hertz(hertz))
        .map_err(|e| PlanningError::invalid("grasp problem", e.to_string()))?;
    if let Some(hand) = hand {
        problem = problem
            .with_hand(hand)
            .map_err(|e| PlanningError::invalid("grasp problem", e.to_string()))?;
        if let Some(k) = &ctx.joint_stiffness {
            problem = problem
                .with_joint_stiffness(k.clone())
                .map_err(|e| PlanningError::invalid("grasp problem", e.to_string()))?;
        }
    }
    let a = ctx.options.dynamic_acceleration;
    let cases = dynamic_test_accelerations(a)
        .into_iter()
        .map(|a_h| {
            let mut c = LoadCase::from_acceleration(r_oh * a_h);
            c.label = axis_label(&a_h);
            c
        })
        .collect();
    problem
        .with_load_cases(cases)
        .map_err(|e| PlanningError::invalid("grasp problem", e.to_string()))
}

fn axis_label(a_h: &Vector3<f64>) -> String {
    let i = (0..3)
        .max_by(|&i, &j| a_h[i].abs().total_cmp(&a_h[j].abs()))
        .unwrap_or(0);
    format!(
        "{}{}_h {} m/s^2",
        if a_h[i] >= 0.0 { '+' } else { '-' },
        ["x", "y", "z"][i],
        a_h[i].abs()
    )
}

/// A status in words (the library's `Display`).
fn status_text<T: std::fmt::Display>(status: &T) -> String {
    status.to_string()
}

fn contact_name(model: &HandModel, t: &TouchContact) -> String {
    match t.finger {
        Some(f) => format!("{} {}", model.fingers()[f].name, t.segment.name()),
        None => "palm".into(),
    }
}

/// The status, score and tie of a candidate, and its squeezed grip when it got that far.
fn judge(
    ctx: &Context<'_>,
    problem: &GraspProblem,
    contacts: &[TouchContact],
    a: &GraspAnalysis,
) -> (PlanStatus, f64, f64, Option<Held>) {
    let eps = a.epsilon_l1.unwrap_or(0.0);
    if let Some(status) = static_checks(problem, a) {
        return (status, f64::NEG_INFINITY, eps, None);
    }
    let (status, least, held) = match &ctx.squeeze {
        None => {
            let (status, least) = lightest_grip_cases(a);
            (status, least, None)
        }
        Some((stiffness, options)) => match hold(
            problem,
            contacts,
            a,
            &ctx.target.synergy,
            stiffness,
            options,
        ) {
            Ok(held) => {
                let (status, least) = squeezed_checks(ctx, problem, options, &held);
                (status, least, Some(held))
            }
            Err(e) => {
                let detail = format!("the squeezed grip could not be solved: {e}");
                let status = PlanStatus::Infeasible {
                    reason: detail.clone(),
                    cause: InfeasibleCause::StaticSlip { detail },
                };
                (status, f64::NEG_INFINITY, None)
            }
        },
    };
    // A failure keeps its least margin as its score (`-inf` where none was reached), so that
    // failures of the lightest grip rank by how near they came to holding.
    // The light analysis leaves the quality out; a stable candidate gets its epsilon_L1 here,
    // because the objective needs it (the tie of the dynamic margin, or the score itself).
    let eps = match (status.is_stable(), a.epsilon_l1) {
        (true, None) => candidate_epsilon(problem),
        _ => eps,
    };
    let (score, tie) = match (status.is_stable(), ctx.options.objective) {
        (false, _) => (least, eps),
        (true, PlanObjective::DynamicMargin) => (least, eps),
        (true, PlanObjective::Epsilon) => (eps, least),
    };
    (status, score, tie, held)
}

/// epsilon_L1 of a candidate's contacts (the analysis' torque length scale; no L-infinity
/// epsilon, no volume), 0 when the hull cannot give it.
fn candidate_epsilon(problem: &GraspProblem) -> f64 {
    let object = problem.object();
    orchard_grasp::quality::grasp_quality(
        problem.contacts(),
        object.center_of_mass(),
        &orchard_grasp::quality::QualityOptions {
            length_scale: object.length_scale(),
            compute_linf: false,
            compute_volume: false,
            ..Default::default()
        },
    )
    .ok()
    .map_or(0.0, |q| q.epsilon_l1.max(0.0))
}

/// The servos' squeeze of the candidate: the command, and its grip alone, under the weight and
/// (when that holds) through each load case.
fn hold(
    problem: &GraspProblem,
    contacts: &[TouchContact],
    a: &GraspAnalysis,
    synergy: &ActuatorVector,
    stiffness: &[f64],
    options: &SqueezeOptions,
) -> Result<Held, PlanningError> {
    let gaps: Vec<f64> = contacts.iter().map(|t| t.gap).collect();
    let command = squeeze::grip_command(
        synergy,
        &gaps,
        stiffness,
        squeeze::expected_actuator_torques(a),
        options,
    )?;
    let reference = squeeze::squeeze_only(problem, &command, options)?;
    let weight = squeeze::squeeze(problem, &command, options)?;
    let cases = if slip(&weight, &reference, options).is_none() {
        squeeze::hold_cases(problem, &command, &weight, options)?
    } else {
        Vec::new()
    };
    let patches = weight
        .contacts
        .iter()
        .zip(problem.contact_hertz())
        .map(|(c, h)| {
            let h = h.as_ref().filter(|_| c.normal_force > 0.0)?;
            h.pair.at_force(c.normal_force).ok()
        })
        .collect();
    Ok(Held {
        command,
        reference,
        peak_actuator: squeeze::peak_actuator_load(problem, &weight),
        weight,
        patches,
        cases,
    })
}

/// Why a squeezed grip has let the object slip: no equilibrium, a contact outside its friction
/// constraint, or the object moved beyond the limits from where it was in `reference`.
fn slip(
    grip: &CompliantGrip,
    reference: &CompliantGrip,
    options: &SqueezeOptions,
) -> Option<String> {
    if !grip.status.holds() {
        return Some(format!("the squeezed grip {}", grip.status));
    }
    options
        .moved_too_far(grip, reference)
        .map(|m| format!("the squeezed grip slips: {m}"))
}

/// The checks of the squeezed grip: under the weight (it holds, within the stall torques,
/// without bruising), then through each load case; the status and the least cone margin (N).
fn squeezed_checks(
    ctx: &Context<'_>,
    problem: &GraspProblem,
    options: &SqueezeOptions,
    held: &Held,
) -> (PlanStatus, f64) {
    let fail = |status| (status, f64::NEG_INFINITY);
    if let Some(detail) = slip(&held.weight, &held.reference, options) {
        return fail(PlanStatus::Infeasible {
            reason: format!("under the weight, {detail}"),
            cause: InfeasibleCause::StaticSlip { detail },
        });
    }
    if let Some((k, load)) = held.peak_actuator.filter(|(_, load)| *load > 1.0) {
        let actuator = ctx.model.actuators()[k].name.clone();
        return fail(PlanStatus::Infeasible {
            reason: format!(
                "the squeezed grip needs {load:.2} times the stall torque of {actuator}"
            ),
            cause: InfeasibleCause::Actuator { actuator },
        });
    }
    for ((patch, h), name) in held
        .patches
        .iter()
        .zip(problem.contact_hertz())
        .zip(problem.contact_names())
    {
        let allowable = h.as_ref().and_then(|h| h.allowable_pressure);
        let (Some(patch), Some(allowable)) = (patch, allowable) else {
            continue;
        };
        if let Some(b) = patch.bruise_check(allowable).ok().filter(|b| b.bruised) {
            return fail(bruising(name, &b, " of the squeezed grip"));
        }
    }
    let mut least = f64::INFINITY;
    for (grip, case) in held.cases.iter().zip(problem.load_cases()) {
        least = least.min(squeeze::least_margin(grip).unwrap_or(f64::NEG_INFINITY));
        if let Some(detail) = slip(grip, &held.weight, options) {
            let contacts = match &grip.status {
                orchard_grasp::CompliantGripStatus::Slips { contacts }
                | orchard_grasp::CompliantGripStatus::HoldsAtFrictionLimit { contacts } => {
                    contacts.clone()
                }
                _ => Vec::new(),
            };
            return fail(PlanStatus::Infeasible {
                reason: format!("{}: {detail}", case.label),
                cause: InfeasibleCause::DynamicSlip {
                    case: case.label.clone(),
                    contacts,
                },
            });
        }
    }
    (PlanStatus::Stable, least)
}

/// The bruising status of contact `name` (`what`: which grip, for the reason).
fn bruising(name: &str, b: &BruiseCheck, what: &str) -> PlanStatus {
    PlanStatus::Infeasible {
        reason: format!(
            "{name}: peak pressure {:.3} MPa{what} above the allowable {:.3} MPa",
            b.p0_pa * 1e-6,
            b.allowable_pa * 1e-6
        ),
        cause: InfeasibleCause::Bruising {
            contact: name.to_string(),
            peak_pressure: b.p0_pa,
            allowable: b.allowable_pa,
        },
    }
}

/// The checks of the analysis itself, in order: closure, the forces under the weight,
/// bruising at those forces (`None`: all pass).
fn static_checks(problem: &GraspProblem, a: &GraspAnalysis) -> Option<PlanStatus> {
    if a.force_closure != Some(true) {
        let reason = status_text(&a.closure.status);
        return Some(PlanStatus::NotForceClosure { reason });
    }
    // Static grip under the weight.
    let Some(Some(forces)) = &a.contact_forces else {
        let detail = a
            .force_optimization
            .as_ref()
            .map(|r| status_text(&r.status))
            .unwrap_or_else(|| "no force optimisation".into());
        let limiting = a.force_optimization.as_ref().and_then(|r| match &r.status {
            GfoStatus::Infeasible {
                reason: InfeasibilityReason::ActuatorLimits { actuators, .. },
            } => actuators.first().cloned(),
            _ => None,
        });
        let cause = match limiting {
            Some(actuator) => InfeasibleCause::Actuator { actuator },
            None => InfeasibleCause::Friction {
                detail: detail.clone(),
            },
        };
        return Some(PlanStatus::Infeasible {
            reason: format!("no contact forces hold the weight ({detail})"),
            cause,
        });
    };
    forces
        .iter()
        .zip(problem.contact_names())
        .find_map(|(c, name)| {
            let b = c.bruise_check.as_ref().filter(|b| b.bruised)?;
            Some(bruising(name, b, ""))
        })
}

/// [`HeldGripModel::LightestGrip`]: the analysis' held grip through the load cases; the status
/// and the least cone margin (N).
fn lightest_grip_cases(a: &GraspAnalysis) -> (PlanStatus, f64) {
    let mut least = f64::INFINITY;
    for case in &a.load_cases {
        let m = case
            .held_grip
            .least_cone_margin
            .unwrap_or(f64::NEG_INFINITY);
        least = least.min(m);
        if !matches!(
            case.held_grip.verdict,
            orchard_grasp::analysis::HoldVerdict::Holds
        ) {
            let contacts = match &case.held_grip.verdict {
                orchard_grasp::analysis::HoldVerdict::Slips { contacts } => contacts.clone(),
                _ => Vec::new(),
            };
            let status = PlanStatus::Infeasible {
                reason: format!("{}: the held grip {}", case.label, case.held_grip.verdict),
                cause: InfeasibleCause::DynamicSlip {
                    case: case.label.clone(),
                    contacts,
                },
            };
            return (status, least);
        }
    }
    (PlanStatus::Stable, least)
}

/// The held grip of an evaluation under the weight, for the report.
fn held_summary(ctx: &Context<'_>, e: &Evaluation) -> Option<PlannedHeldGrip> {
    if let (Some(h), Some((_, options))) = (&e.held, &ctx.squeeze) {
        let actuators = ctx.model.actuators();
        let peak = h.peak_actuator;
        return Some(PlannedHeldGrip {
            model: "squeeze",
            verdict: slip(&h.weight, &h.reference, options)
                .unwrap_or_else(|| h.weight.status.to_string()),
            squeeze: actuators
                .iter()
                .zip(&h.command.squeeze)
                .map(|(a, s)| (a.name.clone(), *s))
                .collect(),
            total_normal_force: Some(h.weight.contacts.iter().map(|c| c.normal_force).sum()),
            least_cone_margin: squeeze::least_margin(&h.weight),
            peak_actuator: peak.map(|(i, _)| actuators[i].name.clone()),
            peak_actuator_load: peak.map(|(_, l)| l),
        });
    }
    if ctx.squeeze.is_some() {
        return None;
    }
    let held = e.analysis.as_ref()?.held_grip.as_ref()?;
    let forces = held.forces.forces.as_ref();
    let peak = forces.and_then(|f| {
        f.actuators
            .iter()
            .map(|a| (a.name.clone(), a.load_ratio))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    });
    Some(PlannedHeldGrip {
        model: "lightest_grip",
        verdict: held.forces.status.to_string(),
        squeeze: Default::default(),
        total_normal_force: forces.map(|f| f.total_normal_force),
        least_cone_margin: None,
        peak_actuator: peak.as_ref().map(|p| p.0.clone()),
        peak_actuator_load: peak.map(|p| p.1),
    })
}

fn report(ctx: &Context<'_>, e: Evaluation, evaluations: usize, start: Instant) -> GraspPlan {
    let model = ctx.model;
    let configuration = model
        .dof_names()
        .into_iter()
        .zip(e.closing.joint_positions.as_slice())
        .map(|(n, q)| (n.to_string(), *q))
        .collect();
    let actuators = model
        .actuators()
        .iter()
        .zip(e.closing.actuator_positions.as_slice())
        .map(|(a, u)| (a.name.clone(), *u))
        .collect();
    let forces: Option<&Vec<orchard_grasp::analysis::NamedContactForce>> = e
        .analysis
        .as_ref()
        .and_then(|a| a.contact_forces.as_ref())
        .and_then(|f| f.as_ref());
    let contacts = e
        .contacts
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let f = forces.and_then(|f| f.get(i));
            let normal_force = f.map(|f| f.force.wrench[2]);
            let patch = f.and_then(|f| f.force.hertz.as_ref());
            let force_h = f.map(|f| {
                let w = f.force.wrench;
                let v = t.frame_h.t.into_inner() * w[0]
                    + t.frame_h.tau.into_inner() * w[1]
                    + t.frame_h.n.into_inner() * w[2];
                [v.x, v.y, v.z]
            });
            let held_normal_force = e
                .held
                .as_ref()
                .and_then(|h| h.weight.contacts.get(i))
                .map(|c| c.normal_force);
            let held_peak_pressure = e.held.as_ref().map(|h| {
                h.patches
                    .get(i)
                    .copied()
                    .flatten()
                    .map_or(0.0, |p| p.peak_pressure_pa)
            });
            PlannedContact {
                held_normal_force,
                held_peak_pressure,
                link: model.links()[t.link.0].name.clone(),
                finger: t.finger.map(|f| model.fingers()[f].name.clone()),
                segment: t.segment,
                position_h: t.position_h.coords.into(),
                normal_h: t.frame_h.n.into_inner().into(),
                gap: t.gap,
                object_curvature: t.object_curvature,
                normal_force,
                patch_semi_axes: patch.map(|p| [p.semi_axis_x_m, p.semi_axis_y_m]),
                peak_pressure: patch.map(|p| p.peak_pressure_pa),
                force_h,
            }
        })
        .collect();
    let held_grip = held_summary(ctx, &e);
    let accelerations = dynamic_test_accelerations(ctx.options.dynamic_acceleration);
    let load_cases: Vec<PlannedLoadCase> = match (&ctx.squeeze, &e.held, &e.analysis) {
        // The squeezed grip through the cases, judged as the plan judges them (empty when the
        // candidate failed before them).
        (Some((_, options)), Some(h), Some(a)) => h
            .cases
            .iter()
            .zip(&a.load_cases)
            .zip(accelerations)
            .map(|((g, c), a_h)| {
                let slipped = slip(g, &h.weight, options);
                PlannedLoadCase {
                    label: c.label.clone(),
                    acceleration_h: a_h.into(),
                    holds: slipped.is_none(),
                    verdict: slipped.unwrap_or_else(|| g.status.to_string()),
                    least_cone_margin: squeeze::least_margin(g),
                }
            })
            .collect(),
        (Some(_), _, _) => Vec::new(),
        (None, _, Some(a)) => a
            .load_cases
            .iter()
            .zip(accelerations)
            .map(|(c, a_h)| PlannedLoadCase {
                label: c.label.clone(),
                acceleration_h: a_h.into(),
                verdict: c.held_grip.verdict.to_string(),
                holds: matches!(
                    c.held_grip.verdict,
                    orchard_grasp::analysis::HoldVerdict::Holds
                ),
                least_cone_margin: c.held_grip.least_cone_margin,
            })
            .collect(),
        (None, _, None) => Vec::new(),
    };
    let dynamic_margin = if ctx.squeeze.is_some() {
        load_cases
            .iter()
            .map(|c| c.least_cone_margin.unwrap_or(f64::NEG_INFINITY))
            .reduce(f64::min)
    } else {
        e.analysis
            .as_ref()
            .and_then(|a| a.load_case_summary.as_ref())
            .and_then(|s| s.least_cone_margin)
    };
    let q = e.hand_from_object.rotation;
    GraspPlan {
        status: e.status,
        gesture: ctx.target.gesture.clone(),
        object: ctx.object.name().to_string(),
        configuration,
        actuators,
        object_position_h: e.hand_from_object.translation.vector.into(),
        object_orientation_h: [q.w, q.i, q.j, q.k],
        contacts,
        force_closure: e.analysis.as_ref().and_then(|a| a.force_closure),
        epsilon_l1: e.analysis.as_ref().and_then(|a| a.epsilon_l1),
        dynamic_margin,
        approach_cosine: e.approach.is_finite().then_some(e.approach),
        held_grip,
        load_cases,
        closing: e.closing,
        evaluations,
        elapsed_s: start.elapsed().as_secs_f64(),
        analysis: e.analysis,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gesture::GestureLibrary;
    use crate::gesture_plan::plan_target;
    use orchard_model::builtin::orchard_hand;
    use orchard_object::builtin_object;

    fn stable(score: f64, tie: f64) -> Evaluation {
        let model = orchard_hand();
        Evaluation {
            status: PlanStatus::Stable,
            score,
            tie,
            approach: 1.0,
            firm: true,
            hand_from_object: Isometry3::identity(),
            closing: Closing::empty(&model, "test"),
            contacts: Vec::new(),
            analysis: None,
            held: None,
        }
    }

    #[test]
    fn a_candidate_whose_fingers_close_onto_the_object_ranks_above_a_grazing_one_of_its_status() {
        let firm = stable(0.001, 0.01);
        let mut grazing = stable(0.5, 0.09);
        grazing.approach = 0.05;
        grazing.firm = false;
        assert!(better(&firm, &grazing) && !better(&grazing, &firm));
        // The status still comes first: a firm failure ranks below a grazing stable grasp.
        let mut failed = stable(f64::NEG_INFINITY, 0.0);
        failed.status = PlanStatus::NotForceClosure { reason: "x".into() };
        assert!(better(&grazing, &failed) && !better(&failed, &grazing));
    }

    #[test]
    fn scores_that_differ_by_round_off_tie_and_the_larger_epsilon_wins() {
        // Least cone margins of pads sliding on their friction limit: 1e-15 N apart.
        let (a, b) = (stable(1e-15, 0.03), stable(5e-15, 0.05));
        assert!(better(&b, &a) && !better(&a, &b));
        let (a, b) = (stable(5e-15, 0.05), stable(1e-15, 0.03));
        assert!(better(&a, &b) && !better(&b, &a));
        // A real difference in the score decides, whatever the tie.
        let (a, b) = (stable(0.02, 0.01), stable(0.01, 0.09));
        assert!(better(&a, &b) && !better(&b, &a));
        // Failures with no score rank by their tie.
        let mut f = stable(f64::NEG_INFINITY, 0.02);
        f.status = PlanStatus::NotForceClosure { reason: "x".into() };
        let mut g = stable(f64::NEG_INFINITY, 0.01);
        g.status = f.status.clone();
        assert!(better(&f, &g) && !better(&g, &f));
    }

    /// The tie of a stable candidate (its light analysis has no quality) is the epsilon_L1 of
    /// the full analysis, which takes it from the whole hull with the volume and the
    /// L-infinity epsilon (another path of the hull code).
    #[test]
    fn a_candidates_epsilon_is_the_full_analysis_epsilon() {
        let model = orchard_hand();
        let geometry = GeometryModel::from_hand(&model).unwrap();
        let lib = GestureLibrary::builtin();
        for (gesture, object) in [
            ("two_finger_pinch", "cherry_tomato_26"),
            ("three_finger_grasp", "large_citrus_61"),
        ] {
            let object = builtin_object(object).unwrap();
            let resolved = lib.gesture(gesture).unwrap().validate_for(&model).unwrap();
            let target = plan_target(&resolved, &object).unwrap();
            let options = PlanOptions::default();
            let plan = plan_grasp(&model, &geometry, &target, &object, &options).unwrap();
            assert!(plan.status.is_stable(), "{gesture}: {}", plan.status);
            let closed = close_at(
                &model,
                &geometry,
                &target,
                &object,
                &options,
                &plan.hand_from_object(),
            )
            .unwrap();
            let problem = closed.problem.unwrap();
            let full = analyze_grasp(&problem, &options.analysis).unwrap();
            let eps = full.epsilon_l1.expect("computed");
            assert!(eps > 0.0, "{gesture}: {eps}");
            let fast = candidate_epsilon(&problem);
            assert!(
                (fast - eps).abs() <= 1e-9 * eps.max(1.0),
                "{gesture}: {fast} against {eps}"
            );
        }
    }
}
