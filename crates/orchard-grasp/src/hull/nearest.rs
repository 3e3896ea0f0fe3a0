//! The facet of a convex hull nearest the origin, with an exactness certificate and an early
//! exit when the origin is outside.
//!
//! For a point set `X` with hull `W` and support function `h(u) = max_{x in X} u . x`,
//! `eps(W) = min_f b_f` (least facet offset; the radius of the largest origin-centred ball in
//! `W` when the origin is inside, and then also `min_{|u| = 1} h(u)`). [`nearest_facet`] runs
//! quickhull on `X` with two changes:
//!
//! 1. **nearest first, far facets left alone**: facets are processed in order of increasing
//!    offset, and only while their offset is `<= U`, the least support value `h(u)` seen so
//!    far over unit directions (the `2d` axis directions and every processed facet normal),
//!    an upper bound of `eps(W)` whenever the origin is inside `W`;
//! 2. **certificate (EPA-style)**: when no facet with offset `<= U` has outside points left,
//!    the nearest facet `f` of the current polytope `P` (the hull of the points processed so
//!    far, `P ⊂ W`) is checked with the support function: if `h(n_f) <= b_f + tolerance`, its
//!    hyperplane supports `W`, so `eps(W) <= b_f = eps(P) <= eps(W)` and `b_f` is exact (to
//!    the tolerance). Otherwise the support point (beyond `f`) is queued on `f` and the loop
//!    goes on; every round inserts a new point, so it terminates.
//!
//! If some `h(u) <= tolerance`, the hyperplane `u . x = h(u)` has every point on its inner
//! side and the origin is not strictly inside `W`: the search stops there
//! ([`NearestFacet::separating`]).
//!
//! Cost: when `W` is "round" (well-spread grasps) `P` must contain the ball of radius
//! `eps(W)`, which takes most of the points, so the saving over the full hull is modest (13
//! point contacts with 8-edge cones: about 95 of the 104 points, 80 % of the facets). It is
//! large when many points lie far from the origin relative to `eps(W)` (13 patch contacts:
//! about 110 of 520 points, 20 % of the facets) and when the origin is outside (early exit).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::quickhull::simplex_hull;
use super::{ConvexHull, HullError, HullOptions};

/// Result of [`nearest_facet`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NearestFacet {
    /// When `separating = false`: the least facet offset `min_f b_f` of the full hull, i.e.
    /// the radius of the largest origin-centred ball inside it (units of the points), exact to
    /// the tolerance. When `separating = true`: the offset (`<= tolerance`) of a hyperplane
    /// supporting the hull with the hull on its inner side, so `-offset` is a lower bound of
    /// the distance from the origin to the hull (not necessarily the least facet offset).
    pub offset: f64,
    /// Outward unit normal of that facet or supporting hyperplane.
    pub normal: Vec<f64>,
    /// Whether the origin is not strictly inside the hull (a supporting hyperplane with offset
    /// `<= tolerance` was found).
    pub separating: bool,
    /// Simplicial facets of the partial hull when the search stopped.
    pub facets: usize,
    /// Points inserted as apexes (beyond the initial simplex).
    pub apexes: usize,
    /// The absolute tolerance used (the full hull's).
    pub tolerance: f64,
}

/// Heap entry ordered by increasing offset.
#[derive(Clone, Copy, PartialEq)]
struct Near(f64, usize);
impl Eq for Near {}
impl PartialOrd for Near {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Near {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The least facet offset of the hull of `points` (module docs), computed without refining
/// the facets farther from the origin than it. Also returns the partial hull `P` (the hull of
/// the points processed so far, inside the full hull; when the origin is strictly inside the
/// full hull, `P` contains the origin-centred ball of radius `offset`). Same input errors as
/// [`ConvexHull::new`] (including [`HullError::Degenerate`] for point sets without interior).
pub fn nearest_facet<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
) -> Result<(NearestFacet, ConvexHull), HullError> {
    let (mut hull, candidates) = simplex_hull(points, options)?;
    let out = match hull.dim {
        2 => hull.nearest_d::<2>(&candidates),
        3 => hull.nearest_d::<3>(&candidates),
        4 => hull.nearest_d::<4>(&candidates),
        5 => hull.nearest_d::<5>(&candidates),
        6 => hull.nearest_d::<6>(&candidates),
        7 => hull.nearest_d::<7>(&candidates),
        _ => hull.nearest_d::<8>(&candidates),
    }?;
    Ok((out, hull))
}

impl ConvexHull {
    /// Support value `max_x u . x` over all points, and a maximising point's index.
    fn support_d<const D: usize>(&self, u: &[f64]) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for (i, x) in self.points.chunks_exact(D).enumerate() {
            let mut s = 0.0;
            for k in 0..D {
                s += u[k] * x[k];
            }
            if s > best.0 {
                best = (s, i);
            }
        }
        best
    }

    fn nearest_d<const D: usize>(
        &mut self,
        candidates: &[usize],
    ) -> Result<NearestFacet, HullError> {
        let d = D;
        let tol = self.tolerance;
        let n = self.num_points();
        let mut upper = f64::INFINITY;
        let mut upper_normal = vec![0.0; d];
        let mut apexes = 0;
        let finish = |hull: &mut ConvexHull,
                      offset: f64,
                      normal: Vec<f64>,
                      separating: bool,
                      apexes: usize| {
            hull.compact_with(true);
            NearestFacet {
                offset,
                normal,
                separating,
                facets: hull.num_facets(),
                apexes,
                tolerance: tol,
            }
        };
        // Upper bound from the 2d axis directions.
        for k in 0..d {
            for sign in [1.0, -1.0] {
                let mut u = vec![0.0; d];
                u[k] = sign;
                let (h, _) = self.support_d::<D>(&u);
                if h < upper {
                    upper = h;
                    upper_normal = u;
                }
            }
        }
        if upper <= tol {
            return Ok(finish(self, upper, upper_normal, true, 0));
        }
        let mut done = vec![true; n];
        for &i in candidates {
            done[i] = false;
        }
        let simplex_facets: Vec<usize> = (0..=d).collect();
        self.assign_outside(candidates, &simplex_facets);
        let mut heap: BinaryHeap<Near> = simplex_facets
            .iter()
            .filter(|&&f| !self.f_outside[f].is_empty())
            .map(|&f| Near(self.f_offset[f], f))
            .collect();
        let mut visible = Vec::new();
        let mut new_facets = Vec::new();
        let mut orphans = Vec::new();
        loop {
            // Quickhull restricted to the facets with offset <= upper, nearest first.
            while let Some(Near(b, f0)) = heap.pop() {
                if b > upper {
                    heap.push(Near(b, f0));
                    break;
                }
                if !self.f_alive[f0] || self.f_offset[f0] != b {
                    // Dead, or a reused slot (its own entry was pushed when it was made).
                    continue;
                }
                self.f_outside[f0].retain(|&i| !done[i]);
                if self.f_outside[f0].is_empty() {
                    continue;
                }
                // Tighten the bound with the support value in this facet's normal direction.
                let (h, s) = self.support_d::<D>(&self.f_normal[f0 * d..(f0 + 1) * d]);
                if h < upper {
                    upper = h;
                    upper_normal = self.f_normal[f0 * d..(f0 + 1) * d].to_vec();
                    if upper <= tol {
                        return Ok(finish(self, upper, upper_normal, true, apexes));
                    }
                }
                // The apex: the support point (the farthest of all points beyond this facet,
                // not only of its outside set), else the farthest outside point.
                let mut apex = s;
                if done[s] || self.dist_d::<D>(f0, s) <= tol {
                    let mut far = f64::NEG_INFINITY;
                    for &i in &self.f_outside[f0] {
                        let e = self.dist_d::<D>(f0, i);
                        if e > far {
                            far = e;
                            apex = i;
                        }
                    }
                }
                done[apex] = true;
                apexes += 1;
                self.cone_apex_d::<D>(f0, apex, &mut visible, &mut new_facets)?;
                orphans.clear();
                for &v in &visible {
                    self.kill_facet(v, &mut orphans, |i| done[i]);
                }
                for &i in &orphans {
                    for &(nf, _, _) in &new_facets {
                        if self.dist_d::<D>(nf, i) > tol {
                            self.f_outside[nf].push(i);
                            break;
                        }
                    }
                }
                for &(nf, _, _) in &new_facets {
                    if !self.f_outside[nf].is_empty() && self.f_offset[nf] <= upper {
                        heap.push(Near(self.f_offset[nf], nf));
                    }
                }
            }
            // Certify the nearest facet with the support function (module docs, 2).
            let mut best = (usize::MAX, f64::INFINITY);
            for f in 0..self.f_offset.len() {
                if self.f_alive[f] && self.f_offset[f] < best.1 {
                    best = (f, self.f_offset[f]);
                }
            }
            let (f, b) = best;
            let (h, s) = self.support_d::<D>(&self.f_normal[f * d..(f + 1) * d]);
            if h < upper {
                upper = h;
                upper_normal = self.f_normal[f * d..(f + 1) * d].to_vec();
            }
            if upper <= tol {
                return Ok(finish(self, upper, upper_normal, true, apexes));
            }
            if h <= b + tol || done[s] {
                // `done[s]` (a processed point beyond a facet) only happens by round-off.
                let normal = self.f_normal[f * d..(f + 1) * d].to_vec();
                for list in self.f_outside.iter_mut() {
                    list.clear();
                }
                return Ok(finish(self, b, normal, b <= tol, apexes));
            }
            self.f_outside[f].push(s);
            heap.push(Near(b, f));
        }
    }
}
