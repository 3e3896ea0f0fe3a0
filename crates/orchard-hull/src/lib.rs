//! Convex hulls in `R^d` (2 <= d <= 8) and the facet of a hull nearest the origin.
//!
//! A d-dimensional quickhull (Barber, Dobkin & Huhdanpaa 1996) for point sets that are often
//! symmetric and full of coplanar subsets:
//!
//! - facets are simplicial (d vertices each); a coplanar face of the polytope comes out as
//!   several facets sharing one hyperplane ([`ConvexHull::merged_hyperplanes`] groups them);
//! - every facet stores its outward unit normal `n` and offset `b`, so the hull is
//!   `{x : n_f . x <= b_f for every facet f}`, and its `d` neighbours (`neighbors[i]` is the
//!   facet across the ridge opposite `vertices[i]`);
//! - a point counts as outside a facet only if `n . x - b > tolerance`, with the tolerance
//!   relative to the point cloud's scale ([`HullOptions::relative_tolerance`] times the bounding
//!   box's largest side, plus a round-off term proportional to the largest coordinate), so
//!   points on (or within round-off of) a facet are absorbed instead of creating slivers;
//! - point sets that span only a k-dimensional affine subspace (`k < d`) are reported as
//!   [`HullError::Degenerate`] with `rank = k`, found before any facet is built;
//! - every input point becomes an apex at most once, so construction always terminates;
//! - a new facet's normal comes from its two parent facets in `O(d)` (it lies in the span of the
//!   visible and hidden facets' normals around the horizon ridge), falling back to a Householder
//!   QR when those are nearly parallel; new facets are linked to each other through a table of
//!   their ridges, keyed on sums of fixed pseudo-random values of the ridge's vertices (two
//!   ridges on one sum are always detected, and the step is then relinked with exact keys: the
//!   packed sorted vertex indices, or, for very large point sets, a walk around the shared
//!   (d-3)-faces);
//! - the inner loops are monomorphised on the dimension (2..=8);
//! - during construction each facet is one record in a working store, dead facets' slots are
//!   reused, and the store's buffers are kept per thread between builds, so a batch of hulls
//!   allocates only its results.
//!
//! Cost: `O(n f d^3)` in the worst case with `f` the number of facets created, typically
//! `O(n log n)` for d <= 3 and up to `O(n^{floor(d/2)})` for larger d (the size of the output).
//! The output itself can be huge: for 6-D points spread over a 3-manifold (`n / 8` circles of
//! 8 points each, centred on a 2-sphere), the hull has about `380 n` facets at `n = 800` and
//! `1500 n` at `n = 8000` (1.2 10^7 facets, 4 GB), 4 to 5 facets are made per facet kept, and
//! the time grows a little faster than the facet count (memory traffic). Hence the cap
//! [`HullOptions::max_facets`], and the nearest-facet search, which for such sets needs only a
//! few hundred of the points whatever `n` (8000 or 80,000 points: about 10^5 facets).
//!
//! # Robustness
//!
//! Floating point breaks the exact-arithmetic argument of quickhull near coplanar facets, near
//! duplicate points and in thin, long facets (a point set 10^4 times longer in some directions
//! than in others). Each step (adding the apex, a point outside facet `f0`) is therefore built
//! tentatively and checked before it is kept:
//!
//! 1. the visible set is the connected set of facets the apex is above by more than the
//!    round-off scale of the points (`64 d eps max |x|`, well below the tolerance): the set
//!    exact arithmetic would give;
//! 2. the horizon is coned to the apex and the new facets linked; the step is rejected if a
//!    new ridge is not shared by exactly two new facets (the visible set is not a ball), if a
//!    new facet folds over the hidden facet across its horizon ridge (its visible parent's
//!    removed vertex must lie strictly beneath it: seen from the interior point, the horizon
//!    must be star-shaped around the apex), or if a new ridge is reflex by more than a quarter
//!    of the tolerance (a vertex of one side above the other side's hyperplane). Steps in which
//!    the apex is more than the tolerance away from every horizon facet's hyperplane cannot
//!    fail these checks and skip them;
//! 3. a rejected step is undone exactly and repaired by adding to the visible set the hidden
//!    facets at the defect (or all hidden horizon facets, for a horizon that is not a ball) that
//!    are coplanar with the apex to the tolerance, a few times; then the whole step is retried
//!    with the thick visible set of facets the apex is more than the tolerance above (which
//!    suits faces that are uneven within the tolerance), with the same repairs;
//! 4. an apex whose step cannot be repaired is deferred; when no outside points are left, the
//!    deferred points, and the points that were dropped within the tolerance of a facet
//!    (coplanar: later steps may have left them outside), are checked against every facet and
//!    queued again where they are outside;
//! 5. if that fails too ([`HullError::Topology`]), the hull is rebuilt from the points joggled
//!    by a seeded random perturbation of 1, 10 or 100 tolerances per coordinate
//!    ([`ConvexHull::joggle`]), which breaks the degeneracies; the tolerance then grows by the
//!    displacement, so that the points as given stay inside to [`ConvexHull::tolerance`].
//!
//! The result is closed (every ridge shared by exactly two facets), embedded (no overlapping
//! facets) and locally convex to a quarter of the tolerance; its vertices lie on their facets,
//! the coplanar points are checked against the final hull, and the other points were dropped
//! more than the tolerance beneath every facet around them, so every input point lies inside
//! to the tolerance (the tests check this by brute force on clouds that broke the unchecked
//! quickhull). If no such hull is found, the build fails with [`HullError::Topology`] rather
//! than return a wrong one.
//!
//! The hull can be grown after construction with [`ConvexHull::insert`], or, for a sequence
//! of small updates that keeps facet indices stable between them, with
//! [`ConvexHull::begin_updates`] and [`ConvexHull::insert_beyond`] (used to refine an inner
//! polytope of a convex set known only by its support function).
//! [`nearest_facet`] finds the least facet offset (the radius of the largest origin-centred
//! ball inside the hull) while refining only the facets near the origin, and
//! [`nearest_facet_split`] does the same over cells of directions searched in parallel.

mod arena;
mod linalg;
mod measure;
mod nearest;
mod quickhull;

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use linalg::MAX_DIM;
pub use measure::Hyperplane;
pub use nearest::{far_point_cells, nearest_facet, nearest_facet_split, NearestFacet};

/// Settings for hull construction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HullOptions {
    /// Distance tolerance as a fraction of the point cloud's largest bounding-box side
    /// (dimensionless). Points closer than that to a facet's hyperplane count as on it.
    /// Default `1e-10`.
    pub relative_tolerance: f64,
    /// Most facets a hull (or the partial hull of a nearest-facet search) may have at any time
    /// during construction; beyond it the build stops with [`HullError::FacetLimit`].
    /// `None`: no limit. Default [`DEFAULT_MAX_FACETS`].
    pub max_facets: Option<usize>,
}

/// The default cap on the facets of a hull: 5 million simplicial facets, about 0.8 GB of
/// working memory for a 6-D hull, reached after some 15 s on one core by the 6-D sets of the
/// module docs (`n = 4000` points stay below it; at `n = 8000` their hull has 1.2 10^7 facets,
/// the facet count growing like `n^1.6`).
pub const DEFAULT_MAX_FACETS: usize = 5_000_000;

impl Default for HullOptions {
    fn default() -> Self {
        HullOptions {
            relative_tolerance: 1e-10,
            max_facets: Some(DEFAULT_MAX_FACETS),
        }
    }
}

/// Why a hull could not be built.
#[derive(Debug, Error, Clone, PartialEq, Serialize)]
pub enum HullError {
    /// No points given.
    #[error("no points given")]
    Empty,
    /// The dimension is outside `2..=MAX_DIM`.
    #[error("dimension {dim} is not supported (2..={max})", max = MAX_DIM)]
    UnsupportedDimension { dim: usize },
    /// A point has another length than the first one.
    #[error("point {index}: has {found} coordinates, expected {expected}")]
    DimensionMismatch {
        index: usize,
        expected: usize,
        found: usize,
    },
    /// More points than the hull can index (`u32` indices).
    #[error("{count} points: at most {max} are supported", max = u32::MAX - 1)]
    TooManyPoints { count: usize },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index}: non-finite coordinate")]
    NonFinite { index: usize },
    /// The points span only a `rank`-dimensional affine subspace (rank < dimension), so the hull
    /// has no interior. `rank = 0` means all points coincide (within tolerance).
    #[error("points span only a {rank}-dimensional affine subspace")]
    Degenerate { rank: usize },
    /// Round-off defeated every repair, the deferral and the joggled rebuilds (module docs,
    /// "Robustness"): no hull was found that is closed, locally convex and contains every
    /// point to the tolerance. Not seen for inputs at sane scales; a larger
    /// [`HullOptions::relative_tolerance`] may help.
    #[error("numerical failure while building the hull: {message}")]
    Topology { message: String },
    /// The hull grew beyond [`HullOptions::max_facets`] facets (the output is too large, not a
    /// failure of the algorithm).
    #[error("the hull exceeds {limit} facets (HullOptions::max_facets)")]
    FacetLimit { limit: usize },
}

/// A convex hull: simplicial facets with outward unit normals, offsets and neighbours.
#[derive(Clone, Debug)]
pub struct ConvexHull {
    dim: usize,
    /// All input points, flat (`n * dim`).
    points: Vec<f64>,
    /// Facet data, flat, `dim` entries per facet.
    f_verts: Vec<usize>,
    f_neigh: Vec<usize>,
    f_normal: Vec<f64>,
    f_offset: Vec<f64>,
    /// The working store while a sequence of insertions is under way (`insert_beyond`).
    arena: Option<Box<arena::Arena>>,
    /// Facets created since construction began.
    created: usize,
    /// A point strictly inside (centroid of the initial simplex).
    interior: Vec<f64>,
    /// Hull vertices (indices into the input points), sorted.
    vertices: Vec<usize>,
    tolerance: f64,
    relative_tolerance: f64,
    /// When set, insertions keep `tolerance` instead of raising it to the grown cloud's.
    tolerance_frozen: bool,
    /// Largest coordinate displacement of the joggle the points were built with (0: none).
    joggle: f64,
    /// Raw facet indices changed by a rebuild since the last [`ConvexHull::compact_if_sparse`].
    reindexed: bool,
    /// [`HullOptions::max_facets`] (`usize::MAX`: none).
    max_facets: usize,
}

/// A borrowed view of one facet: `normal . x <= offset` on the hull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facet<'a> {
    /// The facet's `d` vertices (indices into the input points).
    pub vertices: &'a [usize],
    /// Outward unit normal.
    pub normal: &'a [f64],
    /// Offset: `normal . v = offset` for the facet's vertices; the signed distance of the origin
    /// from the facet's hyperplane is `-offset` (positive offset: origin on the inner side).
    pub offset: f64,
    /// `neighbors[i]`: index of the facet sharing every vertex but `vertices[i]`.
    pub neighbors: &'a [usize],
}

impl ConvexHull {
    /// The hull of `points` (each of the same length d, 2 <= d <= [`MAX_DIM`]) with default
    /// options.
    pub fn new<P: AsRef<[f64]>>(points: &[P]) -> Result<Self, HullError> {
        Self::with_options(points, &HullOptions::default())
    }

    /// The hull of `points` with explicit options.
    pub fn with_options<P: AsRef<[f64]>>(
        points: &[P],
        options: &HullOptions,
    ) -> Result<Self, HullError> {
        quickhull::build(points, options)
    }

    /// Adds points and updates the hull (same algorithm, starting from the current facets).
    /// Point indices continue after the existing ones.
    pub fn insert<P: AsRef<[f64]>>(&mut self, points: &[P]) -> Result<(), HullError> {
        quickhull::insert(self, points)
    }

    /// The dimension d.
    #[inline]
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of input points (inserted ones included).
    #[inline]
    pub fn num_points(&self) -> usize {
        self.points.len() / self.dim
    }

    /// Input point `i`.
    #[inline]
    pub fn point(&self, i: usize) -> &[f64] {
        &self.points[i * self.dim..(i + 1) * self.dim]
    }

    /// Facets created since construction began, the initial simplex's and those later
    /// replaced included: the work done, which for d >= 4 is typically a few times
    /// [`ConvexHull::num_facets`].
    #[inline]
    pub fn facets_created(&self) -> usize {
        self.created
    }

    /// Number of (simplicial) facets.
    #[inline]
    pub fn num_facets(&self) -> usize {
        self.f_offset.len()
    }

    /// Facet `i` (`0..num_facets()`).
    #[inline]
    pub fn facet(&self, i: usize) -> Facet<'_> {
        let d = self.dim;
        Facet {
            vertices: &self.f_verts[i * d..(i + 1) * d],
            normal: &self.f_normal[i * d..(i + 1) * d],
            offset: self.f_offset[i],
            neighbors: &self.f_neigh[i * d..(i + 1) * d],
        }
    }

    /// All facets.
    pub fn facets(&self) -> impl Iterator<Item = Facet<'_>> + '_ {
        (0..self.num_facets()).map(|i| self.facet(i))
    }

    /// Indices of the input points used as facet vertices, ascending. With coplanar inputs this
    /// can include points inside a face; [`ConvexHull::extreme_vertices`] gives only the
    /// polytope's true vertices.
    #[inline]
    pub fn vertices(&self) -> &[usize] {
        &self.vertices
    }

    /// The absolute distance tolerance (same units as the points): every input point lies
    /// within it of the hull, `max_f (n_f . x - b_f) <= tolerance`. Points closer than the
    /// classification tolerance (the same, less `joggle * sqrt(d)`, [`ConvexHull::joggle`]) to a
    /// facet's hyperplane count as on it.
    #[inline]
    pub fn tolerance(&self) -> f64 {
        self.tolerance + self.joggle * (self.dim as f64).sqrt()
    }

    /// 0, or, when round-off broke the construction (module docs, "Robustness"), the largest
    /// displacement per coordinate of the random perturbation the hull was then built from:
    /// [`ConvexHull::point`] returns the perturbed points, and [`ConvexHull::tolerance`]
    /// includes `joggle * sqrt(d)`, so that every point as given lies inside to the tolerance.
    #[inline]
    pub fn joggle(&self) -> f64 {
        self.joggle
    }

    /// A point strictly inside the hull.
    #[inline]
    pub fn interior_point(&self) -> &[f64] {
        &self.interior
    }

    /// `max_f (n_f . x - b_f)`: negative inside, ~0 on the boundary, positive outside (for
    /// points inside, its magnitude is the distance to the nearest facet hyperplane).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        let d = self.dim;
        (0..self.num_facets())
            .map(|f| linalg::dot(&self.f_normal[f * d..(f + 1) * d], x) - self.f_offset[f])
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether `x` lies in the hull, up to [`ConvexHull::tolerance`].
    pub fn contains(&self, x: &[f64]) -> bool {
        self.max_violation(x) <= self.tolerance()
    }

    /// The facet whose hyperplane is nearest to the origin on the inner side: the facet with the
    /// least offset, and that offset. If the origin is inside, the offset is the radius of the
    /// largest origin-centred ball in the hull; if outside, it is negative.
    pub fn min_offset_facet(&self) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for (i, &b) in self.f_offset.iter().enumerate() {
            if b < best.1 {
                best = (i, b);
            }
        }
        best
    }
}

/// Max-heap entry `(offset, facet)` ordered so that the least offset comes first.
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct NearFacet(pub(crate) f64, pub(crate) usize);
impl Eq for NearFacet {}
impl PartialOrd for NearFacet {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for NearFacet {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}
