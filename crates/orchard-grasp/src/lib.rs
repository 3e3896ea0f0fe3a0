//! Grasp analysis for multi-fingered hands (paper section 4): the grasp matrix, force closure
//! (exact SOCP and linearised LP), the minimum friction coefficient, and grasp force
//! optimisation under an external load with actuator limits.
//!
//! Conventions (shared with `orchard-contact`):
//! - contact frames `[t tau n]` with the normal `n` pointing into the object, expressed in the
//!   object frame; contact wrenches ordered `[f_t f_tau f_n m_t m_tau m_n]` (N, N m), applied by
//!   the finger to the object (docs/paper-notes.md erratum 6);
//! - object wrenches `[force; moment about the centre of mass]` in the object frame;
//! - equilibrium `G lambda + w = 0` (eq. 22), `w` the external wrench on the object.
//!
//! Outcomes are statuses with typed reasons, never errors or free strings; every status enum
//! implements `Display` with a short sentence (renderers use it). Reports hold no NaN or
//! infinity for finite input: a figure that was not computed is `None`.
//!
//! Modules:
//! - [`analysis`]: the whole pipeline on a [`GraspProblem`] ([`analyze_grasp`]);
//! - [`grasp_matrix`]: `G` (eqs. 16-22), its rank and singular values;
//! - [`compliant_grip`]: contact forces of a position-controlled grasp (squeeze command, Hertz
//!   and servo compliances, the object free; section 4.5, eqs. 23-37);
//! - [`cones`]: contact constraints as second-order cones or inscribed polyhedra, margins;
//! - [`force_closure`](mod@force_closure): force closure (section 4.1, docs/paper-notes.md erratum 7), minimum friction;
//! - [`force_optimization`]: contact forces, joint and actuator torques balancing a load;
//! - [`quality`]: Ferrari-Canny epsilons (L1, L-infinity), the L1 volume and the signed
//!   distance of the origin to the L1 wrench space;
//! - [`solver`]: the `clarabel` interface and its settings;
//! - [`stiffness`]: grasp stiffness and the response to a disturbance (section 4.5, eqs. 23-37);
//! - [`wrench`]: external wrenches (gravity and inertia);
//! - [`problem`]: a grasp problem (object, contacts, load, optional hand) and the JSON grasp
//!   file.

pub mod analysis;
pub mod compliant_grip;
pub mod cones;
pub mod error;
pub mod force_closure;
pub mod force_optimization;
pub mod grasp_matrix;
pub mod problem;
pub mod quality;
pub mod solver;
pub mod stiffness;
pub mod wrench;

pub use analysis::{analyze_grasp, AnalysisOptions, ContactLimits, GraspAnalysis, QualityOutcome};
pub use compliant_grip::{
    compliant_grip, compliant_grip_after, CompliantContact, CompliantGrip, CompliantGripOptions,
    CompliantGripStatus, ContactState, GripCommand, GripHistory, GripLinearization,
};
pub use cones::{cone_margin, friction_utilisation, DEFAULT_EDGES};
pub use error::GraspError;
pub use force_closure::{
    force_closure, force_closure_linearised, force_closure_of, minimum_friction, ClosureMethod,
    ClosureStatus, ClosureVerdict, ForceClosureOptions, ForceClosureReport, MinFrictionOptions,
    MinFrictionReport, MinFrictionStatus, NeverClosesReason, NotClosureReason, UndecidedReason,
};
pub use force_optimization::{
    optimize_grasp_forces, ActuatorLimit, ActuatorLoad, ContactForce, GfoObjective, GfoOptions,
    GfoReport, GfoStatus, GfoUndecidedReason, GraspForces, GraspLoadCase, HandLoad,
    InfeasibilityReason,
};
pub use grasp_matrix::{full_contact_map, GraspMatrix, DEFAULT_RANK_RTOL};
pub use problem::{GraspProblem, ProblemError};
pub use solver::{SolverIssue, SolverOptions};
pub use stiffness::{
    disturbance_response, grasp_stiffness, DisturbanceResponse, GraspStiffness, StiffnessStatus,
};
pub use wrench::gravity_and_inertia_wrench;
