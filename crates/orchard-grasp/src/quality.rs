//! Grasp quality after Ferrari & Canny (1992): the epsilon metric (radius of the largest
//! origin-centred ball in the grasp wrench space) for the L1 and L-infinity wrench spaces, and
//! the L1 wrench-space volume.
//!
//! # Wrench space coordinates
//!
//! An object wrench is `w = [f; m / L]` in the object frame: force `f` (N) and moment `m` about
//! the centre of mass (N m) divided by a length scale `L` (m), so all six coordinates are in N
//! and epsilon does not depend on the unit of length. `L` is [`QualityOptions::length_scale`]
//! when given (the CLI passes the object's size), else the largest contact distance from the
//! centre of mass (1 m if every contact is at the centre of mass, as in
//! [`crate::GraspMatrix`]). Contact wrenches map to object wrenches with the contact map of
//! eq. (19)-(20) ([`crate::full_contact_map`]).
//!
//! # Primitive wrenches (unit normal force, `k` = [`QualityOptions::cone_edges`])
//!
//! Each contact's constraint set at `f_n = 1` is replaced by an inscribed polytope whose
//! vertices, in the contact frame `[f_t, f_tau, f_n, m_t, m_tau, m_n]`, are:
//!
//! | model | vertices | count |
//! |---|---|---|
//! | frictionless | `[0, 0, 1, 0, 0, 0]` | 1 |
//! | point (`mu > 0`) | `[mu cos a_j, mu sin a_j, 1, 0, 0, 0]`, `a_j = 2 pi j / k` | k |
//! | soft | the point edges, plus the torsion edges `[0, 0, 1, 0, 0, +-mu e_n]` | k + 2 |
//! | patch | every soft vertex combined with every rolling corner `m_t, m_tau = +-rf a` | 4 (k + 2) |
//!
//! The point cone becomes the inscribed k-edge pyramid. The soft cone
//! `||(f_t, f_tau, m_n / e_n)|| <= mu f_n` becomes the bipyramid over the inscribed k-gon (its
//! ball section is approximated by the equator polygon and the two poles). The patch adds the
//! rolling box `|m_t|, |m_tau| <= rf a f_n` (docs/paper-notes.md) as a product, which is exact for the box.
//! A point or soft contact with `mu = 0` transmits only its normal force (1 vertex). All these
//! sets lie inside the exact constraint sets, so the epsilons here are lower bounds of the exact
//! ones (for the point cone, at least `cos(pi/k)` of them in the tangential directions).
//!
//! # The two wrench spaces and the sign convention
//!
//! - L1 GWS: `W_1 = conv(U_i W_i)`, the wrenches reachable with a total normal force of 1;
//! - L-infinity GWS: `W_inf = conv({0} U W_1) (+) ... (+) conv({0} U W_n)` (Minkowski sum), the
//!   wrenches reachable with every normal force at most 1. `W_1` is inside `W_inf`, so
//!   `epsilon_l1 <= epsilon_linf <= n epsilon_l1`.
//!
//! `epsilon` is the least facet offset of the hull, `min_f b_f` for facets `n_f . w <= b_f`
//! with unit normals, when the origin is strictly inside the wrench space (force closure): the
//! radius (N) of the largest ball about the origin in the wrench space, i.e. the smallest
//! wrench the grasp can resist in the worst direction per unit normal force. Following
//! Ferrari and Canny, both epsilons are **0** when the grasp is not force closure
//! ([`QualityStatus::NotForceClosure`]) or its wrench space has no interior (primitive
//! wrenches spanning less than 6 dimensions, [`QualityStatus::Degenerate`], volume 0 too), on
//! every code path.
//!
//! The signed figure is [`QualityReport::signed_distance_l1`], defined once: `+epsilon_l1`
//! for a force-closure grasp, else minus the Euclidean distance from the origin to `W_1`,
//! `-min ||W x||` over `x >= 0, sum x = 1` (`W` the primitive wrenches as columns), a small
//! second-order cone program solved with clarabel whatever the hull path. It is continuous
//! across the force-closure boundary and the same on the full-hull, fast and split paths.
//!
//! # L1 epsilon and volume: which hull is built
//!
//! With [`QualityOptions::compute_volume`] (the default) the full hull of the primitive
//! wrenches is built; it gives the volume, `epsilon_l1 = min_f b_f` and the seed of the
//! L-infinity refinement. Without it, [`orchard_hull::nearest_facet`] computes the same
//! `epsilon_l1` (exact, certified with the L1 support function `h(u) = max_ij u . w_ij`) by
//! the expanding polytope algorithm: it always refines the nearest facet of an inner polytope
//! with the support point in its normal direction, so no facet farther from the origin than
//! `epsilon_l1` is refined, and it stops as soon as a hyperplane with every primitive wrench
//! on its inner side passes within the tolerance of the origin (not force closure). The two
//! paths agree on the status and on `epsilon_l1` (0 unless force closure). For well-spread
//! grasps the inner polytope must contain the inscribed ball, which takes most primitive
//! wrenches near it (13 point contacts with 8-edge cones: 80 of 104; as patches: 96 of 520,
//! and a fifth of the full hull's facets), and the larger saving is skipping the volume.
//!
//! When the L-infinity epsilon is not wanted either, the search is also split
//! ([`orchard_hull::nearest_facet_split`], [`QualityOptions::epsilon_split`]): far points
//! added along the torque axes (where the wrench space is thinnest) shadow all directions but
//! one cell, each cell's search refines only its part of the sphere, and the cells run on
//! separate cores; the least cell result is `epsilon_l1` exactly. On this 2-core machine
//! that halves the time of a round wrench space (`quality` bench:
//! `epsilon_l1_fast_13_contacts` against `epsilon_l1_fast_unsplit_13_contacts`).
//!
//! # Exact L-infinity epsilon without enumerating the Minkowski sum
//!
//! `W_inf` has up to `(k + 1)^n` candidate vertices (`9^13` for 13 contacts), so it is never
//! built. Instead an inner polytope `P` (the full or partial L1 hull above, plus support
//! points) is refined with
//! the support function of the sum, `h(u) = sum_i max(0, max_j u . w_ij)` (exact and cheap,
//! `O(n k)` per direction): take the facet of `P` nearest the origin, normal `u`, offset `b`. If
//! `h(u) <= b` (to the hull tolerance), the hyperplane also supports `W_inf`, so
//! `epsilon(W_inf) <= b = epsilon(P) <= epsilon(W_inf)`: exact. Otherwise the support point
//! `s(u)` (a vertex of `W_inf`, outside `P`) is added and the step repeats. Each step adds at
//! least one new vertex of `W_inf`, so it terminates; it only refines `P` around the nearest
//! facets, but when the wrench space is round (many well-spread contacts) it must push the
//! whole boundary of `P` out to the inscribed ball, so the final `P` can be large: for 13 point
//! contacts with 8-edge cones about 190 rounds, 1500 added points and 10^5 simplicial facets
//! (about 0.2 s; `quality` benchmark), against about 10^4 facets for the L1 hull. Each round
//! costs one incremental hull update (the new points are known to lie beyond their facets, so
//! no global search); the nearest facets come from a short candidate list fed by the hull's
//! log of new facets, with a full scan only when it runs dry. The rounds are capped by
//! [`QualityOptions::linf_max_rounds`]; if the cap is hit, the report gives the proven bracket
//! `epsilon_linf <= epsilon(W_inf) <= epsilon_linf_upper` and `linf_exact = false`.

use nalgebra::{Point3, Vector3};
use orchard_contact::{Contact, ContactModel};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::cones::DEFAULT_EDGES;
use crate::error::GraspError;
use crate::grasp_matrix::{full_contact_map, grasp_length_scale, validate_contact};
use crate::solver::{ConeProgram, Outcome, SolverOptions};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use rayon::prelude::*;

use orchard_hull::{
    far_point_cells, nearest_facet, nearest_facet_split, ConvexHull, HullError, HullOptions,
};

/// Settings for [`grasp_quality`] (deserialisable with every field optional).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct QualityOptions {
    /// Edges of each linearised friction cone, `k >= 3` (default [`DEFAULT_EDGES`] = 8).
    pub cone_edges: usize,
    /// Length scale `L` (m) dividing moments; `None`: the largest contact distance from the
    /// centre of mass (1 m if that is 0). Must be finite and > 0 when given.
    pub length_scale: Option<f64>,
    /// Whether to compute the L-infinity epsilon (the L1 results do not need it).
    pub compute_linf: bool,
    /// Whether to compute the L1 volume, which needs the full hull of the primitive wrenches
    /// (the epsilons do not: see the module docs). Default `true`; `false` leaves
    /// `volume_l1 = None` (0 for degenerate grasps) and is faster (for 13 well-spread contacts
    /// with 8-edge cones, single-threaded, about 2.5x for point and soft and 11x for patch
    /// contacts, and up to 2x more with [`QualityOptions::epsilon_split`] on two free cores;
    /// `quality` bench).
    pub compute_volume: bool,
    /// Cap on the facets of the full L1 hull built for the volume (default
    /// [`DEFAULT_VOLUME_MAX_FACETS`]; `None`: only [`HullOptions::max_facets`]). A hull that
    /// would exceed it is abandoned: the volume is reported as not computed
    /// ([`QualityReport::volume_not_computed`]) and the epsilons come from the nearest-facet
    /// search, which needs only the facets near the origin.
    pub volume_max_facets: Option<usize>,
    /// Cap on the refinement rounds of the L-infinity epsilon (default 500).
    pub linf_max_rounds: usize,
    /// Support points added per refinement round, from the nearest unconfirmed facets
    /// (default 8).
    pub linf_points_per_round: usize,
    /// Split of the epsilon searches: the sphere of wrench directions is cut along `k` axes into
    /// `2^k` cells searched in parallel ([`orchard_hull::nearest_facet_split`]; exact, about the
    /// same total work). Used by the L-infinity refinement, and by the L1 epsilon when neither
    /// the volume nor the L-infinity epsilon is wanted (otherwise the L1 hull is needed whole
    /// or as the L-infinity seed).
    /// `None` (default): automatic, `k = floor(log2(threads))` capped at 2 for the rayon
    /// threads available, and 0 (no split) on one thread, when already running inside a
    /// rayon worker (a parallel batch of grasps gains nothing from splitting each one) or, for
    /// the L1 epsilon, with fewer than 40 primitive wrenches (a search that short does not
    /// repay the threads' start-up, about 50 us here).
    pub epsilon_split: Option<usize>,
    /// Hull tolerance settings.
    pub hull: HullOptions,
}

impl QualityOptions {
    /// The `k` the epsilon search uses ([`QualityOptions::epsilon_split`]).
    pub fn effective_epsilon_split(&self) -> usize {
        self.epsilon_split.unwrap_or_else(|| {
            let threads = rayon::current_num_threads();
            if rayon::current_thread_index().is_some() || threads < 2 {
                0
            } else {
                (usize::BITS - 1 - threads.leading_zeros()).min(2) as usize
            }
        })
    }
}

impl Default for QualityOptions {
    fn default() -> Self {
        QualityOptions {
            cone_edges: DEFAULT_EDGES,
            length_scale: None,
            compute_linf: true,
            compute_volume: true,
            volume_max_facets: Some(DEFAULT_VOLUME_MAX_FACETS),
            linf_max_rounds: 500,
            linf_points_per_round: 8,
            epsilon_split: None,
            hull: HullOptions::default(),
        }
    }
}

/// The default cap on the facets of the full L1 hull of the volume
/// ([`QualityOptions::volume_max_facets`]): a fifth of the hull crate's
/// [`orchard_hull::DEFAULT_MAX_FACETS`], so a volume out of reach costs a few seconds instead of
/// the quarter minute it takes to reach that cap. The 13-contact grasps of the benchmarks have
/// about 10^4 facets (patch: about 10^5); a hull of a thousand soft contacts would have
/// several 10^6.
pub const DEFAULT_VOLUME_MAX_FACETS: usize = 1_000_000;

/// Why a quality figure that was asked for is not computed (`None` in the report).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NotComputed {
    /// The hull behind the figure would have more than `limit` facets (the output is too
    /// large for the cap, not a failure): [`QualityOptions::volume_max_facets`] for the
    /// volume, [`HullOptions::max_facets`] for the others.
    FacetLimit {
        limit: usize,
        primitive_wrenches: usize,
    },
    /// The hull failed numerically ([`HullError::Topology`] and the like).
    HullFailure { message: String },
}

impl NotComputed {
    fn from_hull(e: &HullError, primitive_wrenches: usize) -> Self {
        match e {
            HullError::FacetLimit { limit } => NotComputed::FacetLimit {
                limit: *limit,
                primitive_wrenches,
            },
            other => NotComputed::HullFailure {
                message: other.to_string(),
            },
        }
    }
}

impl std::fmt::Display for NotComputed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotComputed::FacetLimit {
                limit,
                primitive_wrenches,
            } => write!(
                f,
                "not computed: the hull of the {primitive_wrenches} primitive wrenches exceeds {limit} facets"
            ),
            NotComputed::HullFailure { message } => write!(f, "not computed: {message}"),
        }
    }
}

/// Fewer primitive wrenches than this: the automatic split leaves the L1 epsilon search whole.
const MIN_SPLIT_WRENCHES: usize = 40;

/// Bad input to grasp quality, or a numerical failure of the hull.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum QualityError {
    /// Malformed contacts or options.
    #[error(transparent)]
    Input(#[from] GraspError),
    /// The hull construction failed numerically (not expected at sane scales).
    #[error("wrench-space hull: {0}")]
    Hull(HullError),
}

/// The primitive wrenches of a grasp: per contact, the vertices of its linearised constraint
/// set at unit normal force, as object wrenches `[f (N); m / L (N)]` (module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PrimitiveWrenches {
    /// All primitive wrenches, contact by contact.
    pub wrenches: Vec<[f64; 6]>,
    /// `offsets[i]..offsets[i + 1]` are contact `i`'s wrenches (`len = contacts + 1`).
    pub offsets: Vec<usize>,
    /// The length scale `L` used (m).
    pub length_scale: f64,
}

impl PrimitiveWrenches {
    /// Number of contacts.
    pub fn num_contacts(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Contact `i`'s primitive wrenches.
    pub fn contact(&self, i: usize) -> &[[f64; 6]] {
        &self.wrenches[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Support function of the L1 wrench space in direction `u` (not necessarily unit):
    /// `h(u) = max_ij u . w_ij`; also writes a maximising primitive wrench to `point`.
    pub fn l1_support(&self, u: &[f64; 6], point: &mut [f64; 6]) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for w in &self.wrenches {
            let s = dot6(u, w);
            if s > best {
                best = s;
                *point = *w;
            }
        }
        best
    }

    /// Support function of the L-infinity wrench space in direction `u` (not necessarily unit):
    /// `h(u) = sum_i max(0, max_j u . w_ij)`; also writes the support point to `point`.
    pub fn linf_support(&self, u: &[f64; 6], point: &mut [f64; 6]) -> f64 {
        *point = [0.0; 6];
        let mut h = 0.0;
        for i in 0..self.num_contacts() {
            let mut best = 0.0;
            let mut arg = None;
            for w in self.contact(i) {
                let s = dot6(u, w);
                if s > best {
                    best = s;
                    arg = Some(w);
                }
            }
            if let Some(w) = arg {
                h += best;
                for k in 0..6 {
                    point[k] += w[k];
                }
            }
        }
        h
    }
}

#[inline]
fn dot6(a: &[f64], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// Outcome of the quality analysis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum QualityStatus {
    /// The origin is strictly inside the wrench spaces: `epsilon_l1 > 0`.
    ForceClosure,
    /// The wrench space is full-dimensional but the origin is not strictly inside.
    NotForceClosure,
    /// The primitive wrenches span only a `rank`-dimensional affine subspace (rank < 6).
    Degenerate { rank: usize },
    /// The primitive wrenches reach `largest_coordinate` N per N of normal force (friction or
    /// capacity lengths far beyond physical values, e.g. `mu = 1e10` or `e_n = 1e8` m), so the
    /// hull tolerance `tolerance` (N per N) is coarser than [`QUALITY_RESOLUTION`] and cannot
    /// decide whether the origin is inside: not force closure, degenerate, or a failed hull
    /// at that scale is reported as this instead. `epsilon_l1` is 0 and the other figures are
    /// `None` (not computed).
    OutOfRange {
        largest_coordinate: f64,
        tolerance: f64,
    },
}

/// The coarsest hull tolerance (N per N of normal force) at which a negative quality verdict
/// (not force closure, degenerate) is reported; above it the status is
/// [`QualityStatus::OutOfRange`]. Primitive wrenches have a unit normal force, so a tolerance
/// of `1e-6` resolves epsilons down to a millionth of the normal force (with the default
/// hull tolerance, wrench coordinates up to about `5e3`).
pub const QUALITY_RESOLUTION: f64 = 1e-6;

impl std::fmt::Display for QualityStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            QualityStatus::ForceClosure => {
                f.write_str("force closure: the origin is strictly inside the wrench space")
            }
            QualityStatus::NotForceClosure => {
                f.write_str("not force closure: the origin is not strictly inside the wrench space")
            }
            QualityStatus::Degenerate { rank } => write!(
                f,
                "degenerate: the primitive wrenches span only {rank} of 6 dimensions"
            ),
            QualityStatus::OutOfRange {
                largest_coordinate,
                tolerance,
            } => write!(
                f,
                "out of range: primitive wrenches up to {largest_coordinate:.3e} N per N make the hull tolerance ({tolerance:.1e}) too coarse to decide"
            ),
        }
    }
}

/// Grasp quality report (module docs for definitions and signs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QualityReport {
    pub status: QualityStatus,
    /// Epsilon of the L1 wrench space (N per N of total normal force): positive for force
    /// closure, 0 otherwise (module docs).
    pub epsilon_l1: f64,
    /// `epsilon_l1` for a force-closure grasp, else minus the Euclidean distance from the
    /// origin to the L1 wrench space (N per N of total normal force; 0 when the origin is on
    /// its boundary). `None` only when the distance program was not solved to full accuracy.
    pub signed_distance_l1: Option<f64>,
    /// Primitive wrenches inserted into the partial L1 hull that gave `epsilon_l1`
    /// ([`orchard_hull::nearest_facet`], beyond its initial simplex; 0 when `epsilon_l1` came
    /// from the full hull, i.e. with [`QualityOptions::compute_volume`]).
    pub l1_apexes: usize,
    /// Simplicial facets of that partial L1 hull (0 when not used; summed over the cells).
    pub l1_inner_facets: usize,
    /// Direction cells of the epsilon search (1 unless split; 0 when the full hull gave it).
    pub l1_cells: usize,
    /// Epsilon of the L-infinity wrench space (N per N of largest normal force): exact when
    /// `linf_exact`, else a proven lower bound; 0 unless force closure. `None` when not
    /// computed ([`QualityOptions::compute_linf`], or [`QualityStatus::OutOfRange`]).
    pub epsilon_linf: Option<f64>,
    /// Proven upper bound of the L-infinity epsilon (equals `epsilon_linf` within tolerance when
    /// exact). `None` when not computed.
    pub epsilon_linf_upper: Option<f64>,
    /// Whether the L-infinity epsilon is exact: the refinement converged (the nearest facet of
    /// the inner polytope supports `W_inf`) or the bracket closed to the hull tolerance.
    pub linf_exact: bool,
    /// Refinement rounds used by the L-infinity epsilon (summed over the direction cells when
    /// split, [`QualityOptions::epsilon_split`]).
    pub linf_rounds: usize,
    /// Simplicial facets of the final inner polytope of the L-infinity wrench space (summed
    /// over the cells when split).
    pub linf_hull_facets: usize,
    /// Why `epsilon_linf` is `None` although it was asked for (its refinement hull exceeded
    /// the facet cap or failed); `None` otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linf_not_computed: Option<NotComputed>,
    /// Volume of the L1 wrench space (N^6, in the scaled coordinates); `None` when not computed
    /// ([`QualityOptions::compute_volume`], [`QualityReport::volume_not_computed`], or
    /// [`QualityStatus::OutOfRange`]), 0 for a degenerate grasp.
    pub volume_l1: Option<f64>,
    /// Why `volume_l1` is `None` although it was asked for (the full hull exceeded
    /// [`QualityOptions::volume_max_facets`], or failed); `None` otherwise. The epsilons are
    /// then those of the nearest-facet search (the same values).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_not_computed: Option<NotComputed>,
    /// Number of primitive wrenches.
    pub primitive_wrenches: usize,
    /// Simplicial facets of the full L1 hull (0 when it was not built).
    pub hull_facets: usize,
    /// Points used as full L1 hull facet vertices (0 when it was not built).
    pub hull_vertices: usize,
    /// Length scale `L` used (m).
    pub length_scale_m: f64,
    /// Edges per friction cone.
    pub cone_edges: usize,
    /// The hull's relative tolerance actually used: [`HullOptions::relative_tolerance`] of the
    /// options, or [`HULL_RETRY_FACTOR`] (then its square) times coarser after the hull failed
    /// numerically at the finer one (near-coplanar slivers, e.g. rolling limits a million
    /// times smaller than the other capacities).
    pub hull_relative_tolerance: f64,
}

/// Primitive wrenches of `contacts` (object frame), moments about `center_of_mass` (m), with
/// `cone_edges` edges per cone and moment scale `length_scale` (m; `None`: the largest contact
/// distance from the centre of mass, 1 m if that is 0). See the module docs for each model.
///
/// Errors: no contacts, invalid contact parameters or frames, `cone_edges < 3`, a length scale
/// that is not finite and positive, a non-finite centre of mass.
pub fn primitive_wrenches(
    contacts: &[Contact],
    center_of_mass: Point3<f64>,
    cone_edges: usize,
    length_scale: Option<f64>,
) -> Result<PrimitiveWrenches, GraspError> {
    if contacts.is_empty() {
        return Err(GraspError::NoContacts);
    }
    for (i, c) in contacts.iter().enumerate() {
        validate_contact(i, c)?;
    }
    if cone_edges < 3 {
        return Err(GraspError::invalid(
            "cone_edges",
            format!("must be at least 3, got {cone_edges}"),
        ));
    }
    if !center_of_mass.coords.iter().all(|x| x.is_finite()) {
        return Err(GraspError::invalid("center_of_mass", "non-finite value"));
    }
    let l = match length_scale {
        Some(l) if l.is_finite() && l > 0.0 => l,
        Some(l) => {
            return Err(GraspError::invalid(
                "length_scale",
                format!("must be finite and > 0 (m), got {l}"),
            ))
        }
        None => grasp_length_scale(contacts, center_of_mass)?,
    };
    let mut wrenches = Vec::new();
    let mut offsets = vec![0];
    let mut local: Vec<[f64; 6]> = Vec::new();
    for c in contacts {
        local_vertices(&c.model, cone_edges, &mut local);
        let r: Vector3<f64> = c.position - center_of_mass;
        let map = full_contact_map(&c.frame.rotation(), &r);
        for v in &local {
            let w = map * nalgebra::Vector6::from_row_slice(v);
            let w = [w[0], w[1], w[2], w[3] / l, w[4] / l, w[5] / l];
            if !w.iter().all(|x| x.is_finite()) {
                return Err(overflow_error(offsets.len() - 1, &c.model, l));
            }
            wrenches.push(w);
        }
        offsets.push(wrenches.len());
    }
    Ok(PrimitiveWrenches {
        wrenches,
        offsets,
        length_scale: l,
    })
}

/// The located error for a contact whose primitive wrenches overflow: the torsion capacity
/// `mu e_n / L` or the rolling capacity `rf a / L` (field names as in
/// [`ContactModel::validate`]), else the friction.
fn overflow_error(index: usize, model: &ContactModel, l: f64) -> GraspError {
    let mu = model.mu();
    let field = match *model {
        ContactModel::Soft { e_n, .. } | ContactModel::Patch { e_n, .. }
            if !(mu * e_n / l).is_finite() =>
        {
            "torsional_friction"
        }
        ContactModel::Patch {
            a, rolling_factor, ..
        } if !(rolling_factor * a / l).is_finite() => "patch_radius",
        _ => "friction",
    };
    GraspError::ContactModel {
        index,
        source: orchard_contact::ContactError::Invalid {
            field: field.into(),
            message: format!(
                "its wrench capacity over the grasp's length scale ({l:.3e} m) overflows: not a physical contact"
            ),
        },
    }
}

/// Vertices of a model's linearised constraint set at `f_n = 1`, in the contact frame.
fn local_vertices(model: &ContactModel, k: usize, out: &mut Vec<[f64; 6]>) {
    out.clear();
    let mu = model.mu();
    let friction = |out: &mut Vec<[f64; 6]>| {
        if mu > 0.0 {
            for j in 0..k {
                let a = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
                out.push([mu * a.cos(), mu * a.sin(), 1.0, 0.0, 0.0, 0.0]);
            }
        } else {
            out.push([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        }
    };
    match *model {
        ContactModel::Frictionless => out.push([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]),
        ContactModel::Point { .. } => friction(out),
        ContactModel::Soft { e_n, .. } => {
            friction(out);
            if mu > 0.0 {
                out.push([0.0, 0.0, 1.0, 0.0, 0.0, mu * e_n]);
                out.push([0.0, 0.0, 1.0, 0.0, 0.0, -mu * e_n]);
            }
        }
        ContactModel::Patch {
            e_n,
            a,
            rolling_factor,
            ..
        } => {
            let mut soft = Vec::new();
            local_vertices(&ContactModel::Soft { mu, e_n }, k, &mut soft);
            let r = rolling_factor * a;
            for s in &soft {
                for (mt, mtau) in [(r, r), (r, -r), (-r, r), (-r, -r)] {
                    let mut v = *s;
                    v[3] = mt;
                    v[4] = mtau;
                    out.push(v);
                }
            }
        }
    }
}

/// Ferrari-Canny quality of a grasp: L1 and L-infinity epsilons, L1 volume (module docs).
///
/// `contacts` and `center_of_mass` in the object frame (m); moments are taken about the centre
/// of mass. Errors are bad input only; force closure or its absence is the report's status.
pub fn grasp_quality(
    contacts: &[Contact],
    center_of_mass: Point3<f64>,
    options: &QualityOptions,
) -> Result<QualityReport, QualityError> {
    check_rounds(options)?;
    let prim = primitive_wrenches(
        contacts,
        center_of_mass,
        options.cone_edges,
        options.length_scale,
    )?;
    quality_of_wrenches(&prim, options)
}

fn check_rounds(options: &QualityOptions) -> Result<(), QualityError> {
    if options.linf_points_per_round == 0 {
        return Err(GraspError::invalid("linf_points_per_round", "must be at least 1").into());
    }
    Ok(())
}

/// Factor by which the hull tolerance is coarsened after a numerical failure of the hull
/// ([`QualityReport::hull_relative_tolerance`]); at most two retries.
pub const HULL_RETRY_FACTOR: f64 = 100.0;

/// [`grasp_quality`] from precomputed primitive wrenches (`options.cone_edges` and
/// `options.length_scale` are only echoed in the report: the wrenches already carry them).
///
/// A numerical failure of the hull ([`HullError::Topology`]) is retried with a coarser hull
/// tolerance ([`HULL_RETRY_FACTOR`], twice); the report says which tolerance was used, and a
/// tolerance too coarse to decide gives [`QualityStatus::OutOfRange`].
pub fn quality_of_wrenches(
    prim: &PrimitiveWrenches,
    options: &QualityOptions,
) -> Result<QualityReport, QualityError> {
    check_rounds(options)?;
    let mut opts = *options;
    let mut attempt = 0;
    loop {
        match quality_at_tolerance(prim, &opts) {
            Err(QualityError::Hull(HullError::Topology { .. })) if attempt < 2 => {
                attempt += 1;
                opts.hull.relative_tolerance *= HULL_RETRY_FACTOR;
            }
            r => return r,
        }
    }
}

fn quality_at_tolerance(
    prim: &PrimitiveWrenches,
    options: &QualityOptions,
) -> Result<QualityReport, QualityError> {
    let (largest, coarse_tol) = wrench_scale(prim, &options.hull);
    let out_of_range = |mut report: QualityReport| {
        report.status = QualityStatus::OutOfRange {
            largest_coordinate: largest,
            tolerance: coarse_tol,
        };
        report.epsilon_l1 = 0.0;
        report.signed_distance_l1 = None;
        report.epsilon_linf = None;
        report.epsilon_linf_upper = None;
        report.linf_exact = false;
        report.volume_l1 = None;
        Ok(report)
    };
    let coarse = coarse_tol > QUALITY_RESOLUTION;
    let zero_if = |computed: bool| computed.then_some(0.0);
    let mut report = QualityReport {
        status: QualityStatus::NotForceClosure,
        epsilon_l1: 0.0,
        signed_distance_l1: None,
        l1_apexes: 0,
        l1_inner_facets: 0,
        l1_cells: 0,
        epsilon_linf: zero_if(options.compute_linf),
        epsilon_linf_upper: zero_if(options.compute_linf),
        linf_exact: options.compute_linf,
        linf_rounds: 0,
        linf_hull_facets: 0,
        linf_not_computed: None,
        volume_l1: zero_if(options.compute_volume),
        volume_not_computed: None,
        primitive_wrenches: prim.wrenches.len(),
        hull_facets: 0,
        hull_vertices: 0,
        length_scale_m: prim.length_scale,
        cone_edges: options.cone_edges,
        hull_relative_tolerance: options.hull.relative_tolerance,
    };
    // With the volume wanted, the full hull is built anyway and gives epsilon for free;
    // without, the nearest-facet search avoids most of it (module docs). A full hull beyond
    // its facet cap falls back to the search, the volume not computed.
    let mut full = None;
    if options.compute_volume {
        let mut hull_options = options.hull;
        if let Some(cap) = options.volume_max_facets {
            hull_options.max_facets = Some(hull_options.max_facets.map_or(cap, |m| m.min(cap)));
        }
        match ConvexHull::with_options(&prim.wrenches, &hull_options) {
            Ok(h) => {
                report.volume_l1 = Some(h.volume());
                report.hull_facets = h.num_facets();
                report.hull_vertices = h.vertices().len();
                full = Some(h);
            }
            Err(e @ HullError::FacetLimit { .. }) => {
                report.volume_l1 = None;
                report.volume_not_computed = Some(NotComputed::from_hull(&e, prim.wrenches.len()));
            }
            Err(_) if coarse => return out_of_range(report),
            Err(HullError::Degenerate { rank }) => return degenerate(prim, report, rank),
            Err(e) => return Err(QualityError::Hull(e)),
        }
    }
    let (eps1, tol, start) = if let Some(full) = full {
        let (_, eps1) = full.min_offset_facet();
        (eps1, full.tolerance(), Some(full))
    } else {
        // Split into direction cells unless the partial hull must seed the L-infinity
        // refinement (or the search is too short to repay the threads).
        let split = if options.compute_linf
            || (options.epsilon_split.is_none() && prim.wrenches.len() < MIN_SPLIT_WRENCHES)
        {
            0
        } else {
            options.effective_epsilon_split()
        };
        let found = if split > 0 {
            nearest_facet_split(&prim.wrenches, &options.hull, split).map(|r| (r, None))
        } else {
            nearest_facet(&prim.wrenches, &options.hull).map(|(r, h)| (r, Some(h)))
        };
        let (nearest, inner) = match found {
            Ok(r) => r,
            Err(_) if coarse => return out_of_range(report),
            Err(HullError::Degenerate { rank }) => return degenerate(prim, report, rank),
            Err(e) => return Err(QualityError::Hull(e)),
        };
        report.l1_apexes = nearest.apexes;
        report.l1_inner_facets = nearest.facets;
        report.l1_cells = nearest.cells;
        // A separating hyperplane has offset <= tol, so the test below classifies it.
        (nearest.offset, nearest.tolerance, inner)
    };
    if eps1 <= tol && coarse {
        return out_of_range(report);
    }
    if eps1 <= tol {
        report.status = QualityStatus::NotForceClosure;
        report.signed_distance_l1 = distance_to_l1_set(prim).map(|d| -d);
        return Ok(report);
    }
    report.status = QualityStatus::ForceClosure;
    report.epsilon_l1 = eps1;
    report.signed_distance_l1 = Some(eps1);
    // The (full or partial) L1 hull lies inside W_1 and contains the ball of radius
    // epsilon_l1: a polytope inside W_inf containing the origin strictly, to seed the
    // refinement (always kept when the L-infinity epsilon is wanted).
    if let (true, Some(start)) = (options.compute_linf, start) {
        let linf = match epsilon_linf(prim, start, options) {
            Err(QualityError::Hull(_)) if coarse => return out_of_range(report),
            Err(QualityError::Hull(e @ HullError::FacetLimit { .. })) => {
                report.epsilon_linf = None;
                report.epsilon_linf_upper = None;
                report.linf_exact = false;
                report.linf_not_computed = Some(NotComputed::from_hull(&e, prim.wrenches.len()));
                return Ok(report);
            }
            r => r?,
        };
        report.epsilon_linf = Some(linf.lower);
        report.epsilon_linf_upper = Some(linf.upper);
        report.linf_exact = linf.exact;
        report.linf_rounds = linf.rounds;
        report.linf_hull_facets = linf.facets;
    }
    Ok(report)
}

/// The largest absolute primitive-wrench coordinate, and the hull tolerance of the primitive
/// wrenches (the formula of [`HullOptions::relative_tolerance`]: that fraction of the largest
/// bounding-box side, plus round-off on the largest coordinate).
fn wrench_scale(prim: &PrimitiveWrenches, hull: &HullOptions) -> (f64, f64) {
    let mut lo = [f64::INFINITY; 6];
    let mut hi = [f64::NEG_INFINITY; 6];
    let mut largest = 0.0_f64;
    for w in &prim.wrenches {
        for k in 0..6 {
            lo[k] = lo[k].min(w[k]);
            hi[k] = hi[k].max(w[k]);
            largest = largest.max(w[k].abs());
        }
    }
    let extent = (0..6).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let tol = hull.relative_tolerance * extent + 64.0 * 6.0 * f64::EPSILON * largest;
    (largest, tol)
}

fn degenerate(
    prim: &PrimitiveWrenches,
    mut report: QualityReport,
    rank: usize,
) -> Result<QualityReport, QualityError> {
    report.status = QualityStatus::Degenerate { rank };
    report.volume_l1 = Some(0.0);
    report.signed_distance_l1 = distance_to_l1_set(prim).map(|d| -d);
    Ok(report)
}

/// The Euclidean distance from the origin to the L1 wrench space `conv{w_j}`:
/// `min t` over `x >= 0, sum x = 1, ||W x|| <= t` (clarabel, default [`SolverOptions`]).
///
/// The solver's `x` is cleaned (negative weights dropped, renormalised) into a point `p` of
/// the set, so `||p||` is an upper bound of the distance; `u = p / ||p||` gives the lower bound
/// `min_j u . w_j` (every point `q` of the set has `||q|| >= u . q >= min_j u . w_j`). The
/// result is `||p||` when that certified bracket is narrower than [`DISTANCE_TOLERANCE`] on the
/// set's scale (`1 + max_j ||w_j||`), whatever the solver's status (a degenerate optimum, with
/// many optimal `x`, is often only "almost solved"); `None` otherwise.
pub fn distance_to_l1_set(prim: &PrimitiveWrenches) -> Option<f64> {
    let n = prim.wrenches.len();
    if n == 0 {
        return None;
    }
    let t = n;
    let mut p = ConeProgram::new(n + 1);
    let eq = p.zero_rows(1);
    p.constant(eq, -1.0);
    for j in 0..n {
        p.coef(eq, j, 1.0);
    }
    let nonneg = p.nonneg_rows(n);
    for j in 0..n {
        p.coef(nonneg + j, j, 1.0);
    }
    let soc = p.soc(7);
    p.coef(soc, t, 1.0);
    for (j, w) in prim.wrenches.iter().enumerate() {
        for (k, &v) in w.iter().enumerate() {
            p.coef(soc + 1 + k, j, v);
        }
    }
    p.q[t] = 1.0;
    let sol = p.solve(&SolverOptions::default()).ok()?;
    if sol.outcome == Outcome::Infeasible || sol.x.len() != n + 1 {
        return None;
    }
    let total: f64 = sol.x[..n].iter().map(|&v| v.max(0.0)).sum();
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let mut point = [0.0; 6];
    for (j, w) in prim.wrenches.iter().enumerate() {
        let x = sol.x[j].max(0.0) / total;
        for k in 0..6 {
            point[k] += x * w[k];
        }
    }
    let upper = dot6(&point, &point).sqrt();
    let scale = 1.0
        + prim
            .wrenches
            .iter()
            .map(|w| dot6(w, w).sqrt())
            .fold(0.0, f64::max);
    let tol = DISTANCE_TOLERANCE * scale;
    if !upper.is_finite() {
        return None;
    }
    if upper <= tol {
        return Some(upper);
    }
    let lower_along = |u: &[f64; 6]| {
        let norm = dot6(u, u).sqrt();
        prim.wrenches
            .iter()
            .map(|w| dot6(u, w) / norm)
            .fold(f64::INFINITY, f64::min)
    };
    // The solver's direction, and the (sharper) projection of the origin onto the affine hull
    // of the wrenches the solver uses: the nearest point when that is the optimal face.
    let mut lower = lower_along(&point);
    let support: Vec<usize> = (0..n).filter(|&j| sol.x[j] / total > 1e-6).collect();
    if let Some(q) = affine_projection(prim, &support) {
        if dot6(&q, &q) > 0.0 {
            lower = lower.max(lower_along(&q));
        }
    }
    (upper - lower.max(0.0) <= tol).then_some(upper)
}

/// The projection of the origin onto the affine hull of the wrenches `idx` (least squares on
/// the SVD, so affinely dependent subsets are fine).
fn affine_projection(prim: &PrimitiveWrenches, idx: &[usize]) -> Option<[f64; 6]> {
    let (&first, rest) = idx.split_first()?;
    let w0 = nalgebra::Vector6::from_row_slice(&prim.wrenches[first]);
    if rest.is_empty() {
        return Some(prim.wrenches[first]);
    }
    let mut d = nalgebra::DMatrix::zeros(6, rest.len());
    for (c, &j) in rest.iter().enumerate() {
        let wj = nalgebra::Vector6::from_row_slice(&prim.wrenches[j]);
        d.set_column(c, &(wj - w0));
    }
    let svd = nalgebra::SVD::try_new(d.clone(), true, true, f64::EPSILON, 10_000)?;
    let smax = svd.singular_values.max();
    let lambda = svd
        .solve(
            &(-nalgebra::DVector::from_column_slice(w0.as_slice())),
            1e-10 * smax,
        )
        .ok()?;
    let p = w0 + d * lambda;
    let out = [p[0], p[1], p[2], p[3], p[4], p[5]];
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Width (relative to `1 + max_j ||w_j||`) of the certified bracket within which
/// [`distance_to_l1_set`] reports a distance.
pub const DISTANCE_TOLERANCE: f64 = 1e-7;

/// Outcome of [`refine_nearest_facet`].
struct Refined {
    /// Least facet offset of the final inner polytope.
    lower: f64,
    /// Least support value seen over the examined facet normals (an upper bound of the epsilon
    /// of the true set when the origin is inside it).
    upper: f64,
    /// The nearest facet of the inner polytope supports the true set (or the bracket closed).
    exact: bool,
    rounds: usize,
    /// Stopped because `lower` exceeded the shared upper bound (split search).
    dropped: bool,
}

/// Grows the inner polytope `hull` of a convex set `S` (given by its support function
/// `support(u, s) = h_S(u)`, writing a maximiser `s` in `S`) until its nearest facet supports
/// `S` (module docs, "Exact epsilons without the full hull"): each round examines the nearest
/// facets, normal `u`, offset `b`; a facet with `h_S(u) > b + tol` gets its support point
/// inserted (up to `per_round` per round); it stops when the nearest facet has
/// `h_S(u) <= b + tol`, or after `max_rounds`. The hull is compacted on return.
///
/// With `shared` (an upper bound of the answer over several cells, as `f64` bits, lowered by
/// each), the refinement also stops, `dropped`, once `lower` exceeds it.
fn refine_nearest_facet(
    hull: &mut ConvexHull,
    mut support: impl FnMut(&[f64; 6], &mut [f64; 6]) -> f64,
    max_rounds: usize,
    per_round: usize,
    shared: Option<&AtomicU64>,
) -> Result<Refined, HullError> {
    let mut upper = f64::INFINITY;
    let mut new_points: Vec<[f64; 6]> = Vec::new();
    let mut beyond: Vec<usize> = Vec::new();
    let mut s = [0.0; 6];
    let mut rounds = 0;
    hull.begin_updates();
    hull.log_new_facets();
    // Only the nearest few facets are examined each round. They are drawn from `cand`, which
    // holds every alive facet with offset below `cut` (and possibly dead ones, dropped when
    // met): a full scan sets it to the `8 keep` nearest facets (all facets while there are
    // fewer, `cut` infinite), new facets below `cut` join it from the hull's log, and it is
    // rescanned when fewer than `keep` of its entries are still alive or it has grown past
    // `32 keep`. So the facets examined are always exactly the nearest ones, without a scan
    // of every facet each round.
    let keep = (4 * per_round).max(16);
    let mut cand: Vec<(f64, usize)> = Vec::new();
    let mut fresh: Vec<usize> = Vec::new();
    let rescan = |hull: &ConvexHull, cand: &mut Vec<(f64, usize)>| -> f64 {
        cand.clear();
        cand.extend(
            (0..hull.raw_facet_count())
                .filter(|&f| hull.is_alive(f))
                .map(|f| (hull.raw_offset(f), f)),
        );
        let target = 8 * keep;
        if cand.len() <= target {
            return f64::INFINITY;
        }
        cand.select_nth_unstable_by(target, |a, b| a.0.total_cmp(&b.0));
        let cut = cand[target].0;
        cand.truncate(target);
        cut
    };
    let mut cut = rescan(hull, &mut cand);
    loop {
        let tol = hull.tolerance();
        cand.retain(|&(b, f)| hull.is_alive(f) && hull.raw_offset(f) == b);
        // Rescan when too few are left, or when (the hull being small at the last scan) it
        // has grown much beyond its target size.
        if (cand.len() < keep && cut.is_finite()) || cand.len() > 32 * keep {
            cut = rescan(hull, &mut cand);
        }
        cand.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        new_points.clear();
        beyond.clear();
        let mut nearest_confirmed = false;
        for (rank, &(b, f)) in cand.iter().take(keep).enumerate() {
            let n = hull.raw_normal(f);
            let u = [n[0], n[1], n[2], n[3], n[4], n[5]];
            let h = support(&u, &mut s);
            upper = upper.min(h);
            if let Some(a) = shared {
                if upper >= 0.0 {
                    a.fetch_min(upper.to_bits(), Relaxed);
                }
            }
            if h <= b + tol {
                if rank == 0 {
                    nearest_confirmed = true;
                    break;
                }
                continue;
            }
            // Several facets often share a support point: insert it once.
            if !new_points.contains(&s) {
                new_points.push(s);
                beyond.push(f);
            }
            if new_points.len() >= per_round {
                break;
            }
        }
        let lower = cand[0].0;
        let dropped = !nearest_confirmed
            && shared.is_some_and(|a| lower > f64::from_bits(a.load(Relaxed)) + tol);
        if nearest_confirmed || dropped || rounds >= max_rounds || new_points.is_empty() {
            hull.finish();
            // Exact when the nearest facet supports the set, or when the proven bracket
            // [lower, upper] has closed to the tolerance.
            return Ok(Refined {
                lower,
                upper: upper.max(lower),
                exact: nearest_confirmed || upper - lower <= tol,
                rounds,
                dropped,
            });
        }
        hull.insert_beyond(&new_points, &beyond)?;
        if hull.compact_if_sparse() {
            cut = rescan(hull, &mut cand);
        } else {
            fresh.clear();
            hull.drain_new_facets(&mut fresh);
            for &f in &fresh {
                let b = hull.raw_offset(f);
                if b < cut && hull.is_alive(f) {
                    cand.push((b, f));
                }
            }
        }
        rounds += 1;
    }
}

struct LinfResult {
    lower: f64,
    upper: f64,
    exact: bool,
    rounds: usize,
    facets: usize,
}

/// Support-function refinement of the L-infinity epsilon (module docs), starting from a
/// polytope inside the L1 wrench space that contains the origin strictly.
fn epsilon_linf(
    prim: &PrimitiveWrenches,
    mut hull: ConvexHull,
    options: &QualityOptions,
) -> Result<LinfResult, QualityError> {
    // Seed with the support points in the 12 axis directions.
    let mut seeds: Vec<[f64; 6]> = Vec::with_capacity(12);
    let mut s = [0.0; 6];
    for k in 0..6 {
        for sign in [1.0, -1.0] {
            let mut u = [0.0; 6];
            u[k] = sign;
            prim.linf_support(&u, &mut s);
            seeds.push(s);
        }
    }
    hull.insert(&seeds).map_err(QualityError::Hull)?;
    let k = options.effective_epsilon_split().min(6);
    if k == 0 {
        let r = refine_nearest_facet(
            &mut hull,
            |u, s| prim.linf_support(u, s),
            options.linf_max_rounds,
            options.linf_points_per_round,
            None,
        )
        .map_err(QualityError::Hull)?;
        return Ok(LinfResult {
            lower: r.lower,
            upper: r.upper,
            exact: r.exact,
            rounds: r.rounds,
            facets: hull.num_facets(),
        });
    }
    // Split into direction cells as for the L1 epsilon (`nearest_facet_split`): each cell
    // refines `conv(W_inf + far points)`, whose support function is the larger of W_inf's and
    // the far points'; the least cell result is epsilon(W_inf). The tolerance is fixed to that
    // of a cloud spanning W_inf (radius at most the sum of the contacts' largest wrenches), so
    // the far points do not coarsen it.
    let mut extent = [0.0_f64; 6];
    for w in &prim.wrenches {
        for a in 0..6 {
            extent[a] = extent[a].max(w[a].abs());
        }
    }
    let radius: f64 = (0..prim.num_contacts())
        .map(|i| {
            prim.contact(i)
                .iter()
                .map(|w| dot6(w, w).sqrt())
                .fold(0.0, f64::max)
        })
        .sum();
    let tol = hull
        .tolerance()
        .max(options.hull.relative_tolerance * 2.0 * radius + 64.0 * 6.0 * f64::EPSILON * radius);
    let shared = AtomicU64::new(f64::INFINITY.to_bits());
    let cells: Vec<Vec<[f64; 6]>> = far_point_cells(&extent, k, radius)
        .into_iter()
        .map(|fars| {
            fars.into_iter()
                .map(|(a, x)| {
                    let mut p = [0.0; 6];
                    p[a] = x;
                    p
                })
                .collect()
        })
        .collect();
    let results: Vec<(Refined, usize)> = cells
        .par_iter()
        .map(|fars| {
            let mut h = hull.clone();
            h.freeze_tolerance(tol);
            h.insert(fars)?;
            let support = |u: &[f64; 6], s: &mut [f64; 6]| {
                let mut best = prim.linf_support(u, s);
                for p in fars {
                    let e = dot6(u, p);
                    if e > best {
                        best = e;
                        *s = *p;
                    }
                }
                best
            };
            let r = refine_nearest_facet(
                &mut h,
                support,
                options.linf_max_rounds,
                options.linf_points_per_round,
                Some(&shared),
            )?;
            Ok((r, h.num_facets()))
        })
        .collect::<Result<_, HullError>>()
        .map_err(QualityError::Hull)?;
    // Dropped cells only bound their own (larger) epsilon from below.
    let any_kept = results.iter().any(|(r, _)| !r.dropped);
    let kept = || results.iter().filter(|(r, _)| !r.dropped || !any_kept);
    let lower = kept().map(|(r, _)| r.lower).fold(f64::INFINITY, f64::min);
    let upper = results
        .iter()
        .map(|(r, _)| r.upper)
        .fold(f64::INFINITY, f64::min)
        .max(lower);
    Ok(LinfResult {
        lower,
        upper,
        exact: kept().all(|(r, _)| r.exact) || upper - lower <= tol,
        rounds: results.iter().map(|(r, _)| r.rounds).sum(),
        facets: results.iter().map(|(_, f)| f).sum(),
    })
}
