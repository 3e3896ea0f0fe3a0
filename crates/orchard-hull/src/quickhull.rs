//! Quickhull construction and incremental insertion for [`ConvexHull`].

use super::arena::{Arena, NONE};
use super::linalg::{dot, MAX_DIM};
use super::{ConvexHull, HullError, HullOptions};

/// Checks the points and appends them, flat, to `out`. Returns the dimension.
pub(super) fn gather<P: AsRef<[f64]>>(
    points: &[P],
    expected: Option<usize>,
    first_index: usize,
    out: &mut Vec<f64>,
) -> Result<usize, HullError> {
    let dim = match expected {
        Some(d) => d,
        None => {
            let first = points.first().ok_or(HullError::Empty)?;
            first.as_ref().len()
        }
    };
    if !(2..=MAX_DIM).contains(&dim) {
        return Err(HullError::UnsupportedDimension { dim });
    }
    let count = first_index + points.len();
    if count >= u32::MAX as usize {
        return Err(HullError::TooManyPoints { count });
    }
    out.reserve(points.len() * dim);
    for (i, p) in points.iter().enumerate() {
        let p = p.as_ref();
        if p.len() != dim {
            return Err(HullError::DimensionMismatch {
                index: first_index + i,
                expected: dim,
                found: p.len(),
            });
        }
        if !p.iter().all(|x| x.is_finite()) {
            return Err(HullError::NonFinite {
                index: first_index + i,
            });
        }
        out.extend_from_slice(p);
    }
    Ok(dim)
}

/// Absolute tolerance for a flat point cloud: `rel * largest bbox side + round-off term`.
pub(super) fn tolerance_of(dim: usize, pts: &[f64], rel: f64) -> f64 {
    let mut lo = [f64::INFINITY; MAX_DIM];
    let mut hi = [f64::NEG_INFINITY; MAX_DIM];
    let mut max_abs = 0.0_f64;
    for p in pts.chunks_exact(dim) {
        for k in 0..dim {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
            max_abs = max_abs.max(p[k].abs());
        }
    }
    let extent = (0..dim).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    rel * extent + 64.0 * dim as f64 * f64::EPSILON * max_abs
}

/// The round-off scale of a flat point cloud, `64 d eps max |x_k|`: the error bound, with a
/// wide margin, of a facet distance `n . x - b` (the visibility threshold of a step).
pub(super) fn roundoff_of(dim: usize, pts: &[f64]) -> f64 {
    let max_abs = pts.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    64.0 * dim as f64 * f64::EPSILON * max_abs
}

/// A seeded random perturbation of every coordinate by at most `factor` times the tolerance
/// (the last resort of a build that met round-off trouble, module docs "Robustness").
#[derive(Clone, Copy, Debug)]
pub(super) struct Joggle {
    factor: f64,
    seed: u64,
}

/// The joggles tried, in tolerances, after a build without one failed.
const JOGGLE_FACTORS: [f64; 3] = [1.0, 10.0, 100.0];

impl Joggle {
    /// Perturbs `flat` by at most `delta` per coordinate (splitmix64 stream, reproducible).
    fn apply(&self, flat: &mut [f64], delta: f64) {
        let mut state = self.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        for x in flat.iter_mut() {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            *x += delta * (2.0 * u - 1.0);
        }
    }
}

/// Runs `attempt` without a joggle, and if round-off broke it ([`HullError::Topology`]), with
/// growing joggles until one succeeds; other errors are returned at once.
pub(super) fn with_joggle<T>(
    mut attempt: impl FnMut(Option<Joggle>) -> Result<T, HullError>,
) -> Result<T, HullError> {
    let mut message = match attempt(None) {
        Err(HullError::Topology { message }) => message,
        other => return other,
    };
    for (k, &factor) in JOGGLE_FACTORS.iter().enumerate() {
        match attempt(Some(Joggle {
            factor,
            seed: k as u64 + 1,
        })) {
            Err(HullError::Topology { message: m }) => message = m,
            other => return other,
        }
    }
    Err(HullError::Topology {
        message: format!(
            "{message} (also with the points joggled by up to {} tolerances)",
            JOGGLE_FACTORS[JOGGLE_FACTORS.len() - 1]
        ),
    })
}

pub(super) fn build<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
) -> Result<ConvexHull, HullError> {
    build_linking(points, options, false)
}

/// [`build`], linking new facets by the ridge walk only when `walk` (tests compare the two).
fn build_linking<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
    walk: bool,
) -> Result<ConvexHull, HullError> {
    with_joggle(|joggle| build_once(points, options, walk, joggle))
}

/// One attempt of [`build_linking`].
fn build_once<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
    walk: bool,
    joggle: Option<Joggle>,
) -> Result<ConvexHull, HullError> {
    let (mut hull, mut arena, candidates) =
        simplex_hull_with_tolerance(points, options, None, joggle)?;
    arena.force_walk = walk;
    let facets: Vec<u32> = (0..=hull.dim as u32).collect();
    arena.assign_outside(&hull.points, hull.tolerance, &candidates, &facets);
    let done = arena.process_dyn(&hull.points, &hull.interior, hull.tolerance, facets);
    if done.is_ok() {
        hull.export(&arena);
    }
    arena.release();
    done.map(|()| hull)
}

/// The initial simplex of the points as a hull (facet `j` omits simplex vertex `j`, no outside
/// sets assigned) with its working store, and the indices of the other points; the hull's
/// public arrays are left empty. With the absolute tolerance given instead of taken from the
/// points (a given
/// tolerance is kept through later insertions, [`ConvexHull::freeze_tolerance`]), and the
/// points joggled if asked ([`ConvexHull::joggle`]).
pub(super) fn simplex_hull_with_tolerance<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
    tolerance: Option<f64>,
    joggle: Option<Joggle>,
) -> Result<(ConvexHull, Box<Arena>, Vec<u32>), HullError> {
    let mut flat = Vec::new();
    let d = gather(points, None, 0, &mut flat)?;
    let n = flat.len() / d;
    let rel = options.relative_tolerance;
    let tol = tolerance.unwrap_or_else(|| tolerance_of(d, &flat, rel));
    let mut delta = 0.0;
    if let Some(j) = joggle {
        delta = j.factor * tol;
        j.apply(&mut flat, delta);
    }
    let simplex = initial_simplex(d, &flat, tol)?;

    let mut interior = vec![0.0; d];
    for &i in &simplex {
        for k in 0..d {
            interior[k] += flat[i * d + k] / (d + 1) as f64;
        }
    }
    let hull = ConvexHull {
        dim: d,
        points: flat,
        f_verts: Vec::new(),
        f_neigh: Vec::new(),
        f_normal: Vec::new(),
        f_offset: Vec::new(),
        arena: None,
        created: 0,
        interior,
        vertices: Vec::new(),
        tolerance: tol,
        relative_tolerance: rel,
        tolerance_frozen: tolerance.is_some(),
        joggle: delta,
        reindexed: false,
        max_facets: options.max_facets.unwrap_or(usize::MAX),
    };
    let mut arena = Arena::take(d);
    arena.vis_tol = roundoff_of(d, &hull.points);
    arena.max_facets = hull.max_facets;
    // Facet j omits simplex[j]; its neighbour opposite vertex v is the facet omitting v.
    let mut verts = [0u32; MAX_DIM];
    for j in 0..=d {
        let mut c = 0;
        for (k, &v) in simplex.iter().enumerate() {
            if k != j {
                verts[c] = v as u32;
                c += 1;
            }
        }
        let f = arena.push_facet_dyn(&hull.points, &hull.interior, &verts[..d]);
        debug_assert_eq!(f as usize, j);
    }
    for j in 0..=d {
        for s in 0..d {
            let v = arena.vertices(j)[s] as usize;
            let pos = simplex.iter().position(|&x| x == v).unwrap_or(0);
            arena.link(j, s, pos as u32);
        }
    }
    let candidates: Vec<u32> = (0..n as u32)
        .filter(|&i| !simplex.contains(&(i as usize)))
        .collect();
    Ok((hull, arena, candidates))
}

/// Appends checked points to the hull and raises its tolerance to the grown cloud's.
fn append_points<P: AsRef<[f64]>>(hull: &mut ConvexHull, points: &[P]) -> Result<usize, HullError> {
    let first = hull.num_points();
    let mut flat = Vec::new();
    gather(points, Some(hull.dim), first, &mut flat)?;
    hull.points.extend_from_slice(&flat);
    if !hull.tolerance_frozen {
        let tol = tolerance_of(hull.dim, &hull.points, hull.relative_tolerance);
        hull.tolerance = hull.tolerance.max(tol);
    }
    Ok(first)
}

pub(super) fn insert<P: AsRef<[f64]>>(
    hull: &mut ConvexHull,
    points: &[P],
) -> Result<(), HullError> {
    let first = append_points(hull, points)?;
    let mut arena = hull.take_arena();
    let candidates: Vec<u32> = (first as u32..hull.num_points() as u32).collect();
    let facets = arena.alive_facets();
    arena.assign_outside(&hull.points, hull.tolerance, &candidates, &facets);
    let done = arena.process_dyn(&hull.points, &hull.interior, hull.tolerance, facets);
    if done.is_ok() {
        hull.export(&arena);
    }
    arena.release();
    match done {
        Err(HullError::Topology { .. }) => hull.rebuild_joggled(None),
        other => other,
    }
}

/// [`ConvexHull::insert_beyond`].
fn insert_beyond<P: AsRef<[f64]>>(
    hull: &mut ConvexHull,
    points: &[P],
    beyond: &[usize],
) -> Result<(), HullError> {
    let first = append_points(hull, points)?;
    let mut arena = hull.take_arena();
    let tol = hull.tolerance;
    let pts = &hull.points;
    let mut stack = Vec::new();
    for (k, &f) in beyond.iter().enumerate() {
        let i = first + k;
        let target = if f < arena.slots() && arena.alive(f) && arena.dist(pts, f, i) > tol {
            Some(f)
        } else {
            (0..arena.slots()).find(|&g| arena.alive(g) && arena.dist(pts, g, i) > tol)
        };
        if let Some(g) = target {
            arena.outside[g].push(i as u32);
            stack.push(g as u32);
        }
    }
    let done = arena.process_dyn(pts, &hull.interior, tol, stack);
    match done {
        Err(HullError::Topology { .. }) => {
            let logging = arena.logging;
            arena.release();
            hull.rebuild_joggled(Some(logging))
        }
        other => {
            hull.arena = Some(arena);
            other
        }
    }
}

/// d+1 affinely independent points, greedily far apart: the extremes of the widest axis, then
/// repeatedly the point farthest from the affine hull of those chosen (modified Gram-Schmidt
/// residual). Each point's residual is kept and only the newest basis direction is projected
/// out per round, so a round costs `O(n d)` (the same operations, in the same order, as
/// projecting out every direction afresh).
pub(super) fn initial_simplex(d: usize, pts: &[f64], tol: f64) -> Result<Vec<usize>, HullError> {
    let n = pts.len() / d;
    let p = |i: usize| &pts[i * d..(i + 1) * d];
    let (mut best_ext, mut i0, mut i1) = (-1.0, 0, 0);
    for k in 0..d {
        let (mut lo, mut hi) = (0, 0);
        for i in 1..n {
            if p(i)[k] < p(lo)[k] {
                lo = i;
            }
            if p(i)[k] > p(hi)[k] {
                hi = i;
            }
        }
        let ext = p(hi)[k] - p(lo)[k];
        if ext > best_ext {
            (best_ext, i0, i1) = (ext, lo, hi);
        }
    }
    if best_ext <= tol {
        return Err(HullError::Degenerate { rank: 0 });
    }
    let mut chosen = vec![i0, i1];
    // Residuals of every point from the affine hull of the chosen ones, flat.
    let mut res: Vec<f64> = Vec::with_capacity(n * d);
    for i in 0..n {
        for k in 0..d {
            res.push(p(i)[k] - p(i0)[k]);
        }
    }
    // The new basis direction: the chosen point's offset from the first, orthogonalised
    // against the basis so far (twice), normalised.
    let mut basis: Vec<[f64; MAX_DIM]> = Vec::with_capacity(d);
    let push_dir = |basis: &mut Vec<[f64; MAX_DIM]>, i: usize| {
        let mut v = [0.0; MAX_DIM];
        for (k, x) in v[..d].iter_mut().enumerate() {
            *x = p(i)[k] - p(i0)[k];
        }
        for _ in 0..2 {
            for b in basis.iter() {
                let c = dot(&v[..d], &b[..d]);
                for k in 0..d {
                    v[k] -= c * b[k];
                }
            }
        }
        let nv = dot(&v[..d], &v[..d]).sqrt();
        for x in v[..d].iter_mut() {
            *x /= nv;
        }
        basis.push(v);
    };
    push_dir(&mut basis, i1);
    while chosen.len() < d + 1 {
        let b = basis[basis.len() - 1];
        let (best, best_dist) = match d {
            2 => residual_round::<2>(&mut res, &b),
            3 => residual_round::<3>(&mut res, &b),
            4 => residual_round::<4>(&mut res, &b),
            5 => residual_round::<5>(&mut res, &b),
            6 => residual_round::<6>(&mut res, &b),
            7 => residual_round::<7>(&mut res, &b),
            _ => residual_round::<8>(&mut res, &b),
        };
        if best_dist <= tol {
            return Err(HullError::Degenerate {
                rank: chosen.len() - 1,
            });
        }
        chosen.push(best);
        push_dir(&mut basis, best);
    }
    Ok(chosen)
}

/// One round of [`initial_simplex`]: projects the basis direction `b` out of every residual
/// (flat, `D` per point) and returns the point of largest residual and that residual's length
/// (the first one on ties; `(usize::MAX, -1)` for no points).
fn residual_round<const D: usize>(res: &mut [f64], b: &[f64; MAX_DIM]) -> (usize, f64) {
    let b: &[f64; D] = b[..D].try_into().expect("D basis entries");
    let (mut best, mut best_dist) = (usize::MAX, -1.0);
    for (i, r) in res.chunks_exact_mut(D).enumerate() {
        let r: &mut [f64; D] = r.try_into().expect("D residual entries");
        let c = dot(r, b);
        for k in 0..D {
            r[k] -= c * b[k];
        }
        let dist = dot(r, r).sqrt();
        if dist > best_dist {
            best_dist = dist;
            best = i;
        }
    }
    (best, best_dist)
}

impl ConvexHull {
    /// The working store: the one kept by [`insert_beyond`], or one rebuilt from the public
    /// arrays.
    fn take_arena(&mut self) -> Box<Arena> {
        if let Some(a) = self.arena.take() {
            return a;
        }
        let d = self.dim;
        let mut a = Arena::take(d);
        let mut verts = [0u32; MAX_DIM];
        let mut neigh = [0u32; MAX_DIM];
        for f in 0..self.num_facets() {
            for k in 0..d {
                verts[k] = self.f_verts[f * d + k] as u32;
                neigh[k] = self.f_neigh[f * d + k] as u32;
            }
            a.push_raw(
                &verts[..d],
                &neigh[..d],
                &self.f_normal[f * d..(f + 1) * d],
                self.f_offset[f],
            );
        }
        a.created = self.created;
        a.vis_tol = roundoff_of(d, &self.points);
        a.max_facets = self.max_facets;
        a
    }

    /// Rebuilds the hull from all its points, joggled (the fallback of an insertion that met
    /// round-off trouble; module docs "Robustness"), with the working store kept in the hull
    /// when `keep_store` is given (and the facet log on if it says so). Raw facet indices
    /// change: [`Self::compact_if_sparse`] says so next.
    fn rebuild_joggled(&mut self, keep_store: Option<bool>) -> Result<(), HullError> {
        let d = self.dim;
        let points = std::mem::take(&mut self.points);
        let rows: Vec<&[f64]> = points.chunks_exact(d).collect();
        let options = HullOptions {
            relative_tolerance: self.relative_tolerance,
            max_facets: Some(self.max_facets),
        };
        let base = self.tolerance;
        let mut last = None;
        for (k, &factor) in JOGGLE_FACTORS.iter().enumerate() {
            let joggle = Joggle {
                factor,
                seed: 101 + k as u64,
            };
            let (mut hull, mut arena, candidates) =
                simplex_hull_with_tolerance(&rows, &options, Some(base), Some(joggle))?;
            let facets: Vec<u32> = (0..=d as u32).collect();
            arena.assign_outside(&hull.points, hull.tolerance, &candidates, &facets);
            match arena.process_dyn(&hull.points, &hull.interior, hull.tolerance, facets) {
                Ok(()) => {
                    hull.tolerance_frozen = self.tolerance_frozen;
                    hull.joggle += self.joggle;
                    hull.created += self.created;
                    arena.created = hull.created;
                    if let Some(logging) = keep_store {
                        arena.logging = logging;
                        arena.log.clear();
                        hull.arena = Some(arena);
                        hull.reindexed = true;
                    } else {
                        hull.finish_with(arena);
                    }
                    *self = hull;
                    return Ok(());
                }
                Err(e @ HullError::Topology { .. }) => {
                    arena.release();
                    last = Some(e);
                }
                Err(e) => {
                    arena.release();
                    return Err(e);
                }
            }
        }
        Err(last.unwrap_or_else(|| HullError::Topology {
            message: "rebuild failed".into(),
        }))
    }

    /// Rebuilds the public arrays from the alive facets of `arena` (in slot order) and the
    /// vertex list.
    fn export(&mut self, arena: &Arena) {
        let d = self.dim;
        let slots = arena.slots();
        let mut map = vec![usize::MAX; slots];
        let mut next = 0;
        for (f, m) in map.iter_mut().enumerate() {
            if arena.alive(f) {
                *m = next;
                next += 1;
            }
        }
        let mut verts = Vec::with_capacity(next * d);
        let mut neigh = Vec::with_capacity(next * d);
        let mut normal = Vec::with_capacity(next * d);
        let mut offset = Vec::with_capacity(next);
        for f in 0..slots {
            if map[f] == usize::MAX {
                continue;
            }
            verts.extend(arena.vertices(f).iter().map(|&v| v as usize));
            neigh.extend(arena.neighbors(f).iter().map(|&g| {
                if g == NONE {
                    usize::MAX
                } else {
                    map[g as usize]
                }
            }));
            normal.extend_from_slice(arena.normal(f));
            offset.push(arena.offset(f));
        }
        self.f_verts = verts;
        self.f_neigh = neigh;
        self.f_normal = normal;
        self.f_offset = offset;
        self.created = arena.created;
        let mut used = vec![false; self.num_points()];
        for &v in &self.f_verts {
            used[v] = true;
        }
        self.vertices = (0..used.len()).filter(|&i| used[i]).collect();
    }

    /// Exports `arena` into the public arrays and returns it to the pool.
    pub(super) fn finish_with(&mut self, arena: Box<Arena>) {
        self.export(&arena);
        arena.release();
    }

    /// Adds points each known to lie beyond a given facet (`beyond[k]` a raw facet index of an
    /// alive facet for `points[k]`), keeping the working store in the hull (between
    /// [`Self::begin_updates`] and [`Self::finish`]; read facets with the raw accessors
    /// meanwhile). A point not beyond its facet (within tolerance) is offered to every alive
    /// facet instead. Point indices continue after the existing ones.
    pub fn insert_beyond<P: AsRef<[f64]>>(
        &mut self,
        points: &[P],
        beyond: &[usize],
    ) -> Result<(), HullError> {
        insert_beyond(self, points, beyond)
    }

    /// Sets the absolute tolerance and keeps it through later insertions (for point sets whose
    /// far auxiliary points must not coarsen it).
    pub fn freeze_tolerance(&mut self, tolerance: f64) {
        self.tolerance = tolerance;
        self.tolerance_frozen = true;
    }

    /// Starts a sequence of [`Self::insert_beyond`] calls: the working store is kept in the hull
    /// until [`Self::finish`].
    pub fn begin_updates(&mut self) {
        let a = self.take_arena();
        self.arena = Some(a);
    }

    /// Number of facet slots, dead ones included (between [`Self::begin_updates`] and
    /// [`Self::finish`]; otherwise the number of facets).
    #[inline]
    pub fn raw_facet_count(&self) -> usize {
        self.arena.as_ref().map_or(self.num_facets(), |a| a.slots())
    }

    /// Whether raw facet slot `f` is alive.
    #[inline]
    pub fn is_alive(&self, f: usize) -> bool {
        self.arena.as_ref().is_none_or(|a| a.alive(f))
    }

    /// Offset of raw facet slot `f`.
    #[inline]
    pub fn raw_offset(&self, f: usize) -> f64 {
        self.arena
            .as_ref()
            .map_or_else(|| self.f_offset[f], |a| a.offset(f))
    }

    /// Outward unit normal of raw facet slot `f`.
    #[inline]
    pub fn raw_normal(&self, f: usize) -> &[f64] {
        let d = self.dim;
        match &self.arena {
            Some(a) => a.normal(f),
            None => &self.f_normal[f * d..(f + 1) * d],
        }
    }

    /// Compacts the working store when more than half of its slots are dead (amortised
    /// `O(1)` per facet); raw indices change, and then `true` is returned (the facet log is
    /// cleared too). Also `true` after an insertion that had to rebuild the hull
    /// ([`Self::joggle`]).
    pub fn compact_if_sparse(&mut self) -> bool {
        if std::mem::take(&mut self.reindexed) {
            return true;
        }
        if let Some(a) = self.arena.as_mut() {
            if 2 * a.alive_count() < a.slots() {
                a.compact_in_place();
                a.log.clear();
                return true;
            }
        }
        false
    }

    /// Records the raw index of every facet made from now until [`Self::finish`] (between
    /// [`Self::begin_updates`] and [`Self::finish`]).
    pub fn log_new_facets(&mut self) {
        if let Some(a) = self.arena.as_mut() {
            a.logging = true;
            a.log.clear();
        }
    }

    /// Moves the logged facet indices (possibly dead by now) to `out`.
    pub fn drain_new_facets(&mut self, out: &mut Vec<usize>) {
        if let Some(a) = self.arena.as_mut() {
            out.extend(a.log.drain(..).map(|f| f as usize));
        }
    }

    /// Ends a sequence of updates: the public accessors see the current facets.
    pub fn finish(&mut self) {
        if let Some(a) = self.arena.take() {
            self.finish_with(a);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Facets as sorted vertex lists with their sorted neighbours' vertex lists.
    fn signature(h: &ConvexHull) -> Vec<(Vec<usize>, Vec<Vec<usize>>)> {
        let sorted = |f: usize| {
            let mut v = h.facet(f).vertices.to_vec();
            v.sort_unstable();
            v
        };
        let mut out: Vec<_> = (0..h.num_facets())
            .map(|f| {
                let mut nb: Vec<Vec<usize>> =
                    h.facet(f).neighbors.iter().map(|&g| sorted(g)).collect();
                nb.sort();
                (sorted(f), nb)
            })
            .collect();
        out.sort();
        out
    }

    #[test]
    fn ridge_table_and_ridge_walk_link_the_same_facets() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (d, n) in [(3, 200), (4, 120), (5, 60), (6, 50), (7, 30)] {
            let pts: Vec<Vec<f64>> = (0..n).map(|_| (0..d).map(|_| rnd()).collect()).collect();
            let opts = HullOptions::default();
            let table = build_linking(&pts, &opts, false).unwrap();
            let walk = build_linking(&pts, &opts, true).unwrap();
            assert!(
                table.num_facets() > 2 * d,
                "{d}-D hull too small to compare"
            );
            assert_eq!(signature(&table), signature(&walk), "{d}-D");
            assert_eq!(table.facets_created(), walk.facets_created());
        }
    }

    #[test]
    fn ridge_keys_fit_or_fall_back_to_the_walk() {
        assert_eq!(ridge_key_bits_for_test(104, 6), Some(7));
        assert_eq!(ridge_key_bits_for_test(65_535, 6), Some(16));
        assert_eq!(ridge_key_bits_for_test(65_536, 6), None);
        assert_eq!(ridge_key_bits_for_test(1_000, 8), Some(10));
        assert_eq!(ridge_key_bits_for_test(100, 2), None);
    }

    fn ridge_key_bits_for_test(n: usize, d: usize) -> Option<u32> {
        super::super::arena::ridge_key_bits(n, d)
    }

    fn cloud(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..n).map(|_| (0..d).map(|_| rnd()).collect()).collect()
    }

    /// The greedy simplex computed the direct way: every point's residual recomputed from
    /// scratch against the whole basis each round (the reference for [`initial_simplex`]).
    fn initial_simplex_from_scratch(d: usize, pts: &[f64], tol: f64) -> Option<Vec<usize>> {
        let n = pts.len() / d;
        let p = |i: usize| &pts[i * d..(i + 1) * d];
        let (mut best_ext, mut i0, mut i1) = (-1.0, 0, 0);
        for k in 0..d {
            let (mut lo, mut hi) = (0, 0);
            for i in 1..n {
                if p(i)[k] < p(lo)[k] {
                    lo = i;
                }
                if p(i)[k] > p(hi)[k] {
                    hi = i;
                }
            }
            if p(hi)[k] - p(lo)[k] > best_ext {
                (best_ext, i0, i1) = (p(hi)[k] - p(lo)[k], lo, hi);
            }
        }
        if best_ext <= tol {
            return None;
        }
        let mut chosen = vec![i0, i1];
        let diff = |i: usize| -> Vec<f64> { (0..d).map(|k| p(i)[k] - p(i0)[k]).collect() };
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let push_dir = |basis: &mut Vec<Vec<f64>>, mut v: Vec<f64>| {
            for _ in 0..2 {
                for b in basis.iter() {
                    let c = dot(&v, b);
                    for k in 0..d {
                        v[k] -= c * b[k];
                    }
                }
            }
            let nv = dot(&v, &v).sqrt();
            v.iter_mut().for_each(|x| *x /= nv);
            basis.push(v);
        };
        push_dir(&mut basis, diff(i1));
        while chosen.len() < d + 1 {
            let (mut best, mut best_dist) = (usize::MAX, -1.0);
            for i in 0..n {
                let mut r = diff(i);
                for b in &basis {
                    let c = dot(&r, b);
                    for k in 0..d {
                        r[k] -= c * b[k];
                    }
                }
                let dist = dot(&r, &r).sqrt();
                if dist > best_dist {
                    (best_dist, best) = (dist, i);
                }
            }
            if best_dist <= tol {
                return None;
            }
            chosen.push(best);
            push_dir(&mut basis, diff(best));
        }
        Some(chosen)
    }

    /// Keeping each point's residual between rounds picks exactly the points of the direct
    /// computation, ties included: random clouds, and symmetric ones (cones of 8 edges about
    /// lattice directions, as the primitive wrenches of a grasp) full of equal residuals.
    #[test]
    fn the_incremental_initial_simplex_picks_the_points_of_the_direct_one() {
        let mut clouds: Vec<(usize, Vec<f64>)> = Vec::new();
        for (d, n, seed) in [(3, 50, 1), (4, 80, 2), (6, 120, 3), (6, 520, 4), (8, 60, 5)] {
            clouds.push((d, cloud(n, d, seed).concat()));
        }
        let mut sym = Vec::new();
        for c in 0..13 {
            let a = c as f64 * 2.399_963;
            let z = 1.0 - 2.0 * (c as f64 + 0.5) / 13.0;
            let r = (1.0 - z * z).sqrt();
            for j in 0..8 {
                let b = std::f64::consts::TAU * j as f64 / 8.0;
                sym.extend_from_slice(&[
                    r * a.cos() + 0.4 * b.cos(),
                    r * a.sin() + 0.4 * b.sin(),
                    z,
                    0.1 * b.cos(),
                    0.1 * b.sin(),
                    if j % 2 == 0 { 0.05 } else { -0.05 },
                ]);
            }
        }
        clouds.push((6, sym));
        for (d, pts) in &clouds {
            let tol = tolerance_of(*d, pts, 1e-10);
            let fast = initial_simplex(*d, pts, tol).unwrap();
            assert_eq!(
                Some(fast),
                initial_simplex_from_scratch(*d, pts, tol),
                "{d}-D"
            );
        }
        // A flat cloud is degenerate both ways.
        let flat: Vec<f64> = cloud(40, 4, 6)
            .into_iter()
            .flat_map(|p| [p[0], p[1], p[0] + p[1], 0.5])
            .collect();
        let tol = tolerance_of(4, &flat, 1e-10);
        assert_eq!(
            initial_simplex(4, &flat, tol),
            Err(HullError::Degenerate { rank: 2 })
        );
        assert_eq!(initial_simplex_from_scratch(4, &flat, tol), None);
    }

    fn max_violation(h: &ConvexHull, pts: &[Vec<f64>]) -> f64 {
        pts.iter()
            .map(|p| h.max_violation(p))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// A build whose every step is rejected (as if round-off defeated every repair) fails
    /// over to a joggled rebuild: the smallest joggle, one tolerance, and a hull that contains
    /// the points as given to its widened tolerance and has nearly the exact volume.
    #[test]
    fn a_build_broken_by_round_off_is_rebuilt_joggled() {
        let pts = cloud(60, 4, 3);
        let exact = ConvexHull::new(&pts).unwrap();
        assert_eq!(exact.joggle(), 0.0);
        super::super::arena::REJECT_NEXT_STORE.with(|c| c.set(true));
        let h = ConvexHull::new(&pts).unwrap();
        assert!(
            (h.joggle() - exact.tolerance()).abs() <= 1e-12 * exact.tolerance(),
            "joggle {} tolerance {}",
            h.joggle(),
            exact.tolerance()
        );
        assert!(h.tolerance() > exact.tolerance());
        assert!(max_violation(&h, &pts) <= h.tolerance());
        assert!((h.volume() - exact.volume()).abs() <= 1e-6 * exact.volume());
    }

    /// The same for the nearest-facet search: its answer, from the joggled points, agrees with
    /// the exact one to the widened tolerance it reports.
    #[test]
    fn a_nearest_facet_search_broken_by_round_off_is_rerun_joggled() {
        let pts = cloud(70, 5, 4);
        let options = HullOptions::default();
        let (exact, _) = crate::nearest_facet(&pts, &options).unwrap();
        super::super::arena::REJECT_NEXT_STORE.with(|c| c.set(true));
        let (near, part) = crate::nearest_facet(&pts, &options).unwrap();
        assert!(part.joggle() > 0.0);
        assert!(near.tolerance > exact.tolerance);
        assert_eq!(near.separating, exact.separating);
        assert!((near.offset - exact.offset).abs() <= near.tolerance);
    }

    /// Steps rejected by round-off (here the first few, every repair included) only defer
    /// their apexes: the nearest-facet search offers each again, or takes the next point, and
    /// ends with the exact answer, without a joggle.
    #[test]
    fn a_nearest_facet_search_defers_rejected_apexes_and_stays_exact() {
        for (d, n, seed) in [(4, 60, 11), (5, 70, 4), (6, 90, 12)] {
            let pts = cloud(n, d, seed);
            let options = HullOptions::default();
            let (exact, _) = crate::nearest_facet(&pts, &options).unwrap();
            for rejected in [1, 2, 5, 9] {
                super::super::arena::REJECT_FIRST_ATTEMPTS.with(|c| c.set(2 * rejected));
                let (near, part) = crate::nearest_facet(&pts, &options).unwrap();
                assert_eq!(part.joggle(), 0.0, "{d}-D, {rejected} rejected");
                assert_eq!(near.separating, exact.separating);
                assert!(
                    (near.offset - exact.offset).abs() <= 1e-12,
                    "{d}-D, {rejected} rejected: {} vs {}",
                    near.offset,
                    exact.offset
                );
            }
        }
    }

    /// Two ridges whose vertex-value sums collide make the fast linking pass fail; the step is
    /// then relinked with the exact keys, and the hull is the one the ridge walk links (here
    /// every vertex has the same value, so every step collides).
    #[test]
    fn colliding_ridge_sums_are_relinked_with_the_exact_keys() {
        for (d, n, seed) in [(3, 80, 1), (4, 60, 2), (6, 40, 3)] {
            let pts = cloud(n, d, seed);
            let opts = HullOptions::default();
            let walk = build_linking(&pts, &opts, true).unwrap();
            super::super::arena::COLLIDE_NEXT_STORE.with(|c| c.set(true));
            let collided = build_linking(&pts, &opts, false).unwrap();
            assert_eq!(collided.joggle(), 0.0);
            assert_eq!(signature(&collided), signature(&walk), "{d}-D");
            assert_eq!(collided.facets_created(), walk.facets_created());
        }
    }

    /// The same for an insertion between [`ConvexHull::begin_updates`] and
    /// [`ConvexHull::finish`]: the hull is rebuilt from all its points, says that raw facet
    /// indices changed, keeps logging new facets, and ends as the hull of all the points.
    #[test]
    fn an_insertion_broken_by_round_off_is_rebuilt_joggled() {
        let pts = cloud(80, 5, 9);
        let exact = ConvexHull::new(&pts).unwrap();
        let mut h = ConvexHull::new(&pts[..30]).unwrap();
        super::super::arena::REJECT_NEXT_STORE.with(|c| c.set(true));
        h.begin_updates();
        h.log_new_facets();
        h.insert_beyond(&pts[30..60], &[0; 30]).unwrap();
        assert!(h.joggle() > 0.0);
        assert!(h.compact_if_sparse(), "indices changed");
        assert!(!h.compact_if_sparse(), "said once");
        h.insert_beyond(&pts[60..], &[0; 20]).unwrap();
        let mut logged = Vec::new();
        h.drain_new_facets(&mut logged);
        assert!(!logged.is_empty(), "the rebuilt store still logs");
        h.finish();
        assert!(max_violation(&h, &pts) <= h.tolerance());
        assert!((h.volume() - exact.volume()).abs() <= 1e-6 * exact.volume());
    }
}
