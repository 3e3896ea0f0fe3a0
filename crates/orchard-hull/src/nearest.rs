//! The facet of a convex hull nearest the origin, with an exactness certificate and an early
//! exit when the origin is outside.
//!
//! For a point set `X` with hull `W` and support function `h(u) = max_{x in X} u . x`,
//! `eps(W) = min_f b_f` (least facet offset; the radius of the largest origin-centred ball in
//! `W` when the origin is inside, and then also `min_{|u| = 1} h(u)`). [`nearest_facet`] grows
//! an inner polytope `P ⊂ W` (the hull of the initial simplex and the points inserted so far,
//! built with the quickhull step of the full hull) as in the expanding polytope algorithm
//! (EPA):
//!
//! 1. **always the nearest facet**: a heap holds every alive facet of `P` whose offset was
//!    `<= U + tolerance` when it was made, `U` being the least support value `h(u)` seen so
//!    far over unit directions (the `2d` axis directions and every facet normal examined), an
//!    upper bound of `eps(W)` whenever the origin is inside `W`. Since `P ⊂ W`,
//!    `eps(P) <= eps(W) <= U` and `U` only decreases, so a nearest facet of `P` is always in
//!    the heap and the first alive entry popped is one;
//! 2. **certificate**: the popped facet `f` is checked with the support function: if
//!    `h(n_f) <= b_f + tolerance`, its hyperplane supports `W`, so
//!    `eps(W) <= b_f = eps(P) <= eps(W)` and `b_f` is exact (to the tolerance): the search
//!    ends. Otherwise the support point (beyond `f` by `h(n_f) - b_f > tolerance`, the point
//!    farthest beyond it) is the apex of a quickhull step on `f`, and the loop goes on; every
//!    step inserts a new point, so it terminates.
//!
//! The support function alone decides which facet is refined and with which point, so no
//! outside sets are kept (the points are not partitioned among the facets, which for many
//! points cost more than the steps), and no facet farther than `eps(W)` is ever refined. An
//! apex whose step round-off rejects (module docs of the crate, "Robustness") is deferred:
//! its facet takes the farthest other point beyond it, or the deferred point again, a few
//! times, before the search fails with [`HullError::Topology`] (and is rerun joggled).
//!
//! If some `h(u) <= tolerance`, the hyperplane `u . x = h(u)` has every point on its inner
//! side and the origin is not strictly inside `W`: the search stops there
//! ([`NearestFacet::separating`]).
//!
//! Cost: when `W` is "round" (points spread evenly around the origin) `P` must contain the
//! ball of radius `eps(W)`, which takes most of the points near that ball, so the saving over
//! the full hull is modest for few points (the 6-D primitive wrenches of 13 point contacts on
//! a sphere with 8-edge cones, 104 points: 80 of them inserted, 7,000 facets against the full
//! hull's 10,000) and large for many (the same contacts as patches, 520 points: 96 inserted,
//! 10,000 facets against 54,000); also when the origin is outside (early exit).

use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use rayon::prelude::*;

use super::arena::{topology, Arena, Step, MAX_DEFER_ROUNDS};
use super::quickhull::{
    gather, initial_simplex, simplex_hull_with_tolerance, tolerance_of, with_joggle,
};
use super::NearFacet;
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
    /// Simplicial facets of the partial hull when the search stopped (summed over the cells).
    pub facets: usize,
    /// Points inserted as apexes (beyond the initial simplex), summed over the cells.
    pub apexes: usize,
    /// Direction cells searched ([`nearest_facet_split`]; 1 for [`nearest_facet`]).
    pub cells: usize,
    /// The absolute tolerance used (the full hull's, [`ConvexHull::tolerance`]).
    pub tolerance: f64,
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
    with_joggle(|joggle| {
        let (mut hull, mut arena, candidates) =
            simplex_hull_with_tolerance(points, options, None, joggle)?;
        let out = nearest_dyn(&hull, &mut arena, &candidates, None);
        match out {
            Ok((mut report, _)) => {
                for list in arena.outside.iter_mut() {
                    list.clear();
                }
                hull.finish_with(arena);
                report.facets = hull.num_facets();
                Ok((report, hull))
            }
            Err(e) => {
                arena.release();
                Err(e)
            }
        }
    })
}

/// [`nearest_facet`] with the unit sphere of directions split into `2^k` cells searched in
/// parallel (rayon), without the partial hull. Same result (offset, separation and, for the
/// minimising cell, the facet normal) up to the tolerance.
///
/// Why it is exact: pick `k` coordinate axes `a_j` and signs `s_j`, and add to the points the
/// far points `-s_j M e_{a_j}` (`M > 0`). The augmented hull contains the original one, so its
/// least facet offset is at least `eps(W)`; and the nearest facet of `W`, with normal `u*`,
/// stays a facet of every augmented hull whose signs satisfy `s_j u*_{a_j} >= 0`, since each far
/// point is then beneath it (`-s_j M u*_{a_j} <= 0 < b*`). Hence `eps(W)` is the least of the
/// cells' results. Likewise a hyperplane with `W` on its inner side and offset `<= 0` does so
/// for the cell containing its normal, so separation is found too. Each cell only refines the
/// facets in its part of the sphere (the far points push the rest away), so the cells' work
/// adds up to about that of one search and the wall-clock time drops with the cores. `M` is 8
/// times the largest point norm (measured: 1.5 to 4 times leave more of the shadowed half to
/// refine, 32 times starts to cost again) and the axes are those along which the points extend
/// least (there a far point shadows most). The cells keep the original points' tolerance, and
/// share their best upper bound so that a cell which cannot hold the answer stops early.
///
/// `k = 0` runs [`nearest_facet`]; `k` is capped at the dimension. Same input errors as
/// [`nearest_facet`] (a degenerate point set is reported as such, not hidden by the far points).
pub fn nearest_facet_split<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
    k: usize,
) -> Result<NearestFacet, HullError> {
    let mut flat = Vec::new();
    let d = gather(points, None, 0, &mut flat)?;
    let k = k.min(d);
    if k == 0 {
        return nearest_facet(points, options).map(|(r, _)| r);
    }
    // The original points' tolerance (the far points must not coarsen it), and their rank.
    let tol = tolerance_of(d, &flat, options.relative_tolerance);
    initial_simplex(d, &flat, tol)?;
    let extent: Vec<f64> = (0..d)
        .map(|a| flat.chunks_exact(d).map(|p| p[a].abs()).fold(0.0, f64::max))
        .collect();
    let radius = flat
        .chunks_exact(d)
        .map(|p| p.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    // Each cell's far points, flat.
    let cells: Vec<Vec<f64>> = far_point_cells(&extent, k, radius)
        .into_iter()
        .map(|fars| {
            let mut pts = vec![0.0; fars.len() * d];
            for (j, (a, x)) in fars.into_iter().enumerate() {
                pts[j * d + a] = x;
            }
            pts
        })
        .collect();
    // The cells share their best upper bound (a support value, so an upper bound of eps(W)):
    // a cell whose inner polytope is already farther is dropped early.
    let shared = AtomicU64::new(f64::INFINITY.to_bits());
    let results: Vec<(NearestFacet, bool)> = cells
        .par_iter()
        .map(|fars| {
            let rows: Vec<&[f64]> = flat.chunks_exact(d).chain(fars.chunks_exact(d)).collect();
            nearest_cell(&rows, options, tol, &shared)
        })
        .collect::<Result<_, _>>()?;
    let (facets, apexes) = results
        .iter()
        .fold((0, 0), |(f, a), (r, _)| (f + r.facets, a + r.apexes));
    // Dropped cells only carry lower bounds above the answer; keep them only if, by
    // round-off, every cell was dropped.
    let any_kept = results.iter().any(|(_, dropped)| !dropped);
    let results: Vec<NearestFacet> = results
        .into_iter()
        .filter(|(_, dropped)| !dropped || !any_kept)
        .map(|(r, _)| r)
        .collect();
    // A separating cell decides; otherwise the least exact offset.
    let best = results
        .into_iter()
        .min_by(|x, y| {
            y.separating
                .cmp(&x.separating)
                .then(x.offset.total_cmp(&y.offset))
        })
        .ok_or(HullError::Empty)?;
    Ok(NearestFacet {
        facets,
        apexes,
        cells: 1 << k,
        ..best
    })
}

/// The far points of the `2^k` direction cells of a split search, each as `(axis, coordinate)`
/// pairs: the `k` axes along which the points extend least (`extent[a]`, ties to the lower
/// axis), every sign pattern, at `8 radius` (`radius` bounding the points' norms).
pub fn far_point_cells(extent: &[f64], k: usize, radius: f64) -> Vec<Vec<(usize, f64)>> {
    let mut axes: Vec<usize> = (0..extent.len()).collect();
    axes.sort_by(|&x, &y| extent[x].total_cmp(&extent[y]).then(x.cmp(&y)));
    axes.truncate(k);
    let far = 8.0 * radius;
    (0..1usize << axes.len())
        .map(|signs| {
            axes.iter()
                .enumerate()
                .map(|(j, &a)| (a, if signs >> j & 1 == 1 { -far } else { far }))
                .collect()
        })
        .collect()
}

/// [`nearest_d`] dispatched on the dimension.
fn nearest_dyn(
    hull: &ConvexHull,
    arena: &mut Arena,
    candidates: &[u32],
    shared: Option<&AtomicU64>,
) -> Result<(NearestFacet, bool), HullError> {
    match hull.dim {
        2 => nearest_d::<2>(hull, arena, candidates, shared),
        3 => nearest_d::<3>(hull, arena, candidates, shared),
        4 => nearest_d::<4>(hull, arena, candidates, shared),
        5 => nearest_d::<5>(hull, arena, candidates, shared),
        6 => nearest_d::<6>(hull, arena, candidates, shared),
        7 => nearest_d::<7>(hull, arena, candidates, shared),
        _ => nearest_d::<8>(hull, arena, candidates, shared),
    }
}

/// One cell of [`nearest_facet_split`]: the search on an augmented point set with a shared
/// upper bound; `true` when the cell was dropped (its result is then only a lower bound).
fn nearest_cell(
    rows: &[&[f64]],
    options: &HullOptions,
    tol: f64,
    shared: &AtomicU64,
) -> Result<(NearestFacet, bool), HullError> {
    with_joggle(|joggle| {
        let (hull, mut arena, candidates) =
            simplex_hull_with_tolerance(rows, options, Some(tol), joggle)?;
        let out = nearest_dyn(&hull, &mut arena, &candidates, Some(shared));
        let alive = arena.alive_count();
        arena.release();
        out.map(|(mut r, dropped)| {
            r.facets = alive;
            (r, dropped)
        })
    })
}

/// Support value `max_x u . x` over the points (flat, `D` per point), and a maximising point
/// (the first one on ties). Four points at a time, each point's products summed in order as
/// one at a time would, so that the four sums run side by side.
fn support_d<const D: usize>(pts: &[f64], u: &[f64]) -> (f64, usize) {
    let u: &[f64; D] = u.try_into().expect("D direction entries");
    let dot = |x: &[f64]| {
        let mut s = 0.0;
        for k in 0..D {
            s += u[k] * x[k];
        }
        s
    };
    let mut best = (f64::NEG_INFINITY, 0);
    let blocks = pts.chunks_exact(4 * D);
    let rest = blocks.remainder();
    for (b, x) in blocks.enumerate() {
        let s = [
            dot(&x[..D]),
            dot(&x[D..2 * D]),
            dot(&x[2 * D..3 * D]),
            dot(&x[3 * D..]),
        ];
        for (j, &s) in s.iter().enumerate() {
            if s > best.0 {
                best = (s, 4 * b + j);
            }
        }
    }
    let first = (pts.len() - rest.len()) / D;
    for (i, x) in rest.chunks_exact(D).enumerate() {
        let s = dot(x);
        if s > best.0 {
            best = (s, first + i);
        }
    }
    best
}

/// The search of [`nearest_facet`] on the working store (`facets` of the report is filled in
/// by the caller; module docs for the algorithm and why it is exact). With `shared` (an upper
/// bound of the answer over all cells, as `f64` bits, lowered by every cell), the search stops,
/// returning `true` (dropped) with a lower bound of this cell's offset, once its nearest facet
/// lies beyond that bound.
fn nearest_d<const D: usize>(
    hull: &ConvexHull,
    arena: &mut Arena,
    candidates: &[u32],
    shared: Option<&AtomicU64>,
) -> Result<(NearestFacet, bool), HullError> {
    let pts = &hull.points;
    let interior = &hull.interior;
    let tol = hull.tolerance;
    // The tolerance reported: the full hull's, widened by a joggle if one was needed.
    let reported = hull.tolerance();
    let n = hull.num_points();
    let mut upper = f64::INFINITY;
    let mut upper_normal = vec![0.0; D];
    let mut apexes = 0;
    let report = |offset: f64, normal: Vec<f64>, separating: bool, apexes: usize, dropped| {
        Ok((
            NearestFacet {
                offset,
                normal,
                separating,
                facets: 0,
                apexes,
                cells: 1,
                tolerance: reported,
            },
            dropped,
        ))
    };
    // Non-negative f64s order like their bit patterns.
    let publish = |upper: f64| {
        if let Some(a) = shared {
            if upper >= 0.0 {
                a.fetch_min(upper.to_bits(), Relaxed);
            }
        }
    };
    // Upper bound from the 2d axis directions.
    for k in 0..D {
        for sign in [1.0, -1.0] {
            let mut u = vec![0.0; D];
            u[k] = sign;
            let (h, _) = support_d::<D>(pts, &u);
            if h < upper {
                upper = h;
                upper_normal = u;
            }
            publish(upper);
        }
    }
    if upper <= tol {
        return report(upper, upper_normal, true, 0, false);
    }
    // `done`: a vertex of the partial hull (the initial simplex's and every apex), or an apex
    // whose step was rejected (`deferred` too, with the count of its rejections).
    let mut done = vec![true; n];
    let mut deferred = vec![false; n];
    let mut retries = vec![0u8; n];
    for &i in candidates {
        done[i as usize] = false;
    }
    // Every alive facet with offset <= upper + tol when it was made (module docs, 1).
    let mut heap: BinaryHeap<NearFacet> = (0..=D).map(|f| NearFacet(arena.offset(f), f)).collect();
    loop {
        let Some(NearFacet(b, f0)) = heap.pop() else {
            // Only round-off could leave every facet beyond the bound: go on from the nearest.
            let f = nearest_alive(arena);
            heap.push(NearFacet(arena.offset(f), f));
            continue;
        };
        if !arena.alive(f0) || arena.offset(f0) != b {
            // Dead, or a reused slot (its own entry was pushed when it was made).
            continue;
        }
        if let Some(a) = shared {
            if b > f64::from_bits(a.load(Relaxed)) + tol {
                // Another cell has a support value below this cell's nearest facet: this cell
                // cannot hold the answer (its offset is at least b).
                return report(b, arena.normal(f0).to_vec(), false, apexes, true);
            }
        }
        let (h, s) = support_d::<D>(pts, arena.normal(f0));
        if h < upper {
            upper = h;
            publish(upper);
            upper_normal = arena.normal(f0).to_vec();
            if upper <= tol {
                return report(upper, upper_normal, true, apexes, false);
            }
        }
        if h <= b + tol {
            if b > upper + tol {
                // Round-off only: a facet left out of the heap could be nearer; if so, take it.
                let f = nearest_alive(arena);
                if arena.offset(f) < b {
                    heap.push(NearFacet(b, f0));
                    heap.push(NearFacet(arena.offset(f), f));
                    continue;
                }
            }
            // The nearest facet of the partial hull supports the whole set (module docs, 2).
            return report(b, arena.normal(f0).to_vec(), b <= tol, apexes, false);
        }
        // The apex: the support point, beyond f0 by h - b > tol.
        let apex = if !done[s] {
            s
        } else if !deferred[s] {
            // A vertex of the partial hull beyond one of its facets.
            return Err(topology("the partial hull is not convex"));
        } else if let Some(i) = farthest_beyond::<D>(arena, pts, f0, tol, &done) {
            i
        } else if retries[s] as usize <= MAX_DEFER_ROUNDS {
            // Only deferred points are beyond f0: offer the support point again.
            s
        } else {
            return Err(topology(
                "no convex cone for a point outside the hull (round-off near coplanar facets)",
            ));
        };
        done[apex] = true;
        if arena.cone_apex::<D>(pts, interior, tol, f0, apex)? == Step::Rejected {
            deferred[apex] = true;
            retries[apex] = retries[apex].saturating_add(1);
            heap.push(NearFacet(b, f0));
            continue;
        }
        deferred[apex] = false;
        apexes += 1;
        let visible = std::mem::take(&mut arena.visible);
        for &v in &visible {
            arena.kill_bare(v as usize);
        }
        arena.visible = visible;
        arena.check_size()?;
        for &(nf, _, _) in &arena.new_facets {
            let nf = nf as usize;
            if arena.offset(nf) <= upper + tol {
                heap.push(NearFacet(arena.offset(nf), nf));
            }
        }
    }
}

/// The alive facet of least offset (a full scan).
fn nearest_alive(arena: &Arena) -> usize {
    let mut best = (usize::MAX, f64::INFINITY);
    for f in 0..arena.slots() {
        if arena.alive(f) && arena.offset(f) < best.1 {
            best = (f, arena.offset(f));
        }
    }
    best.0
}

/// The point not yet `done` farthest beyond facet `f`, if one is beyond it by more than `tol`.
fn farthest_beyond<const D: usize>(
    arena: &Arena,
    pts: &[f64],
    f: usize,
    tol: f64,
    done: &[bool],
) -> Option<usize> {
    let mut best = (None, tol);
    for (i, &d) in done.iter().enumerate() {
        if !d {
            let h = arena.dist_d::<D>(pts, f, i);
            if h > best.1 {
                best = (Some(i), h);
            }
        }
    }
    best.0
}
