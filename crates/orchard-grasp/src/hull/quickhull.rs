//! Quickhull construction and incremental insertion for [`ConvexHull`].

use super::linalg::{dot, hyperplane_normal, MAX_DIM};
use super::{ConvexHull, HullError, HullOptions};

/// Construction buffers kept between builds on one thread (see [`ConvexHull::compact_with`]).
struct Spare {
    verts: Vec<usize>,
    neigh: Vec<usize>,
    normal: Vec<f64>,
    offset: Vec<f64>,
    alive: Vec<bool>,
    outside: Vec<Vec<usize>>,
    mark: Vec<u32>,
    new: Vec<usize>,
    dist: Vec<f64>,
    free: Vec<usize>,
    map: Vec<usize>,
}

thread_local! {
    static SPARE: std::cell::RefCell<Option<Spare>> = const { std::cell::RefCell::new(None) };
}

fn topology(message: &str) -> HullError {
    HullError::Topology {
        message: message.into(),
    }
}

/// Checks the points and appends them, flat, to `out`. Returns the dimension.
fn gather<P: AsRef<[f64]>>(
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
fn tolerance_of(dim: usize, pts: &[f64], rel: f64) -> f64 {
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

pub(super) fn build<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
) -> Result<ConvexHull, HullError> {
    let (mut hull, candidates) = simplex_hull(points, options)?;
    let facets: Vec<usize> = (0..=hull.dim).collect();
    hull.assign_outside(&candidates, &facets);
    hull.process(facets)?;
    hull.compact_with(true);
    Ok(hull)
}

/// The initial simplex of the points as a hull (facet `j` omits simplex vertex `j`, no outside
/// sets assigned), and the indices of the other points.
pub(super) fn simplex_hull<P: AsRef<[f64]>>(
    points: &[P],
    options: &HullOptions,
) -> Result<(ConvexHull, Vec<usize>), HullError> {
    let mut flat = Vec::new();
    let d = gather(points, None, 0, &mut flat)?;
    let n = flat.len() / d;
    let rel = options.relative_tolerance;
    let tol = tolerance_of(d, &flat, rel);
    let simplex = initial_simplex(d, &flat, tol)?;

    let mut interior = vec![0.0; d];
    for &i in &simplex {
        for k in 0..d {
            interior[k] += flat[i * d + k] / (d + 1) as f64;
        }
    }
    let mut hull = ConvexHull {
        dim: d,
        points: flat,
        f_verts: Vec::new(),
        f_neigh: Vec::new(),
        f_normal: Vec::new(),
        f_offset: Vec::new(),
        f_alive: Vec::new(),
        f_outside: Vec::new(),
        f_mark: Vec::new(),
        f_new: Vec::new(),
        f_dist: Vec::new(),
        free: Vec::new(),
        spare_outside: Vec::new(),
        f_map: Vec::new(),
        stamp: 0,
        created: 0,
        interior,
        vertices: Vec::new(),
        tolerance: tol,
        relative_tolerance: rel,
    };
    hull.adopt_spare();
    // Facet j omits simplex[j]; its neighbour opposite vertex v is the facet omitting v.
    let mut verts = [0usize; MAX_DIM];
    for j in 0..=d {
        let mut c = 0;
        for (k, &v) in simplex.iter().enumerate() {
            if k != j {
                verts[c] = v;
                c += 1;
            }
        }
        let f = hull.push_facet_dyn(&verts[..d]);
        debug_assert_eq!(f, j);
    }
    for j in 0..=d {
        for s in 0..d {
            let v = hull.f_verts[j * d + s];
            let pos = simplex.iter().position(|&x| x == v).unwrap_or(0);
            hull.f_neigh[j * d + s] = pos;
        }
    }
    let in_simplex = |i: usize| simplex.contains(&i);
    let candidates: Vec<usize> = (0..n).filter(|&i| !in_simplex(i)).collect();
    Ok((hull, candidates))
}

pub(super) fn insert<P: AsRef<[f64]>>(
    hull: &mut ConvexHull,
    points: &[P],
) -> Result<(), HullError> {
    let d = hull.dim;
    let first = hull.num_points();
    let mut flat = Vec::new();
    gather(points, Some(d), first, &mut flat)?;
    if hull.f_alive.len() != hull.f_offset.len() {
        hull.ensure_work();
    }
    hull.points.extend_from_slice(&flat);
    let tol = tolerance_of(d, &hull.points, hull.relative_tolerance);
    hull.tolerance = hull.tolerance.max(tol);
    let candidates: Vec<usize> = (first..hull.num_points()).collect();
    let facets: Vec<usize> = (0..hull.f_offset.len()).collect();
    hull.assign_outside(&candidates, &facets);
    hull.process(facets)?;
    hull.compact();
    Ok(())
}

/// Adds points each known to lie beyond a given facet (raw facet index, alive), without
/// compacting: the caller must call [`ConvexHull::compact_if_sparse`] or
/// [`ConvexHull::finish`] before using the public accessors. A point not beyond its facet
/// (within tolerance) is offered to every alive facet instead.
pub(crate) fn insert_beyond<P: AsRef<[f64]>>(
    hull: &mut ConvexHull,
    points: &[P],
    beyond: &[usize],
) -> Result<(), HullError> {
    let d = hull.dim;
    let first = hull.num_points();
    let mut flat = Vec::new();
    gather(points, Some(d), first, &mut flat)?;
    if hull.f_alive.len() != hull.f_offset.len() {
        hull.ensure_work();
    }
    hull.points.extend_from_slice(&flat);
    let tol = hull.tolerance.max(tolerance_of(d, &hull.points, hull.relative_tolerance));
    hull.tolerance = tol;
    let mut stack = Vec::new();
    for (k, &f) in beyond.iter().enumerate() {
        let i = first + k;
        if hull.f_alive[f] && hull.dist(f, i) > tol {
            hull.f_outside[f].push(i);
            stack.push(f);
        } else if let Some(g) =
            (0..hull.f_offset.len()).find(|&g| hull.f_alive[g] && hull.dist(g, i) > tol)
        {
            hull.f_outside[g].push(i);
            stack.push(g);
        }
    }
    hull.process(stack)
}

/// d+1 affinely independent points, greedily far apart: the extremes of the widest axis, then
/// repeatedly the point farthest from the affine hull of those chosen (Gram-Schmidt residual).
fn initial_simplex(d: usize, pts: &[f64], tol: f64) -> Result<Vec<usize>, HullError> {
    let n = pts.len() / d;
    let p = |i: usize| &pts[i * d..(i + 1) * d];
    let (mut best_axis, mut best_ext, mut i0, mut i1) = (0, -1.0, 0, 0);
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
            (best_axis, best_ext, i0, i1) = (k, ext, lo, hi);
        }
    }
    let _ = best_axis;
    if best_ext <= tol {
        return Err(HullError::Degenerate { rank: 0 });
    }
    let mut chosen = vec![i0, i1];
    let origin = p(i0).to_vec();
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(d);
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
        for x in v.iter_mut() {
            *x /= nv;
        }
        basis.push(v);
    };
    let diff = |i: usize| -> Vec<f64> { (0..d).map(|k| p(i)[k] - origin[k]).collect() };
    push_dir(&mut basis, diff(i1));
    let mut r = vec![0.0; d];
    while chosen.len() < d + 1 {
        let (mut best, mut best_dist) = (usize::MAX, -1.0);
        for i in 0..n {
            for k in 0..d {
                r[k] = p(i)[k] - origin[k];
            }
            for b in &basis {
                let c = dot(&r, b);
                for k in 0..d {
                    r[k] -= c * b[k];
                }
            }
            let dist = dot(&r, &r).sqrt();
            if dist > best_dist {
                best_dist = dist;
                best = i;
            }
        }
        if best_dist <= tol {
            return Err(HullError::Degenerate {
                rank: chosen.len() - 1,
            });
        }
        chosen.push(best);
        push_dir(&mut basis, diff(best));
    }
    Ok(chosen)
}

impl ConvexHull {
    #[inline]
    pub(super) fn dist_d<const D: usize>(&self, f: usize, i: usize) -> f64 {
        let n: &[f64; D] = self.f_normal[f * D..(f + 1) * D]
            .try_into()
            .unwrap_or(&[0.0; D]);
        let x: &[f64; D] = self.points[i * D..(i + 1) * D]
            .try_into()
            .unwrap_or(&[0.0; D]);
        let mut s = 0.0;
        for k in 0..D {
            s += n[k] * x[k];
        }
        s - self.f_offset[f]
    }

    /// The quickhull loop, dispatched on the dimension so the inner loops have fixed length.
    fn process(&mut self, stack: Vec<usize>) -> Result<(), HullError> {
        match self.dim {
            2 => self.process_d::<2>(stack),
            3 => self.process_d::<3>(stack),
            4 => self.process_d::<4>(stack),
            5 => self.process_d::<5>(stack),
            6 => self.process_d::<6>(stack),
            7 => self.process_d::<7>(stack),
            _ => self.process_d::<8>(stack),
        }
    }

    /// [`Self::push_facet`] for a runtime dimension.
    fn push_facet_dyn(&mut self, verts: &[usize]) -> usize {
        match self.dim {
            2 => self.push_facet::<2>(verts, None),
            3 => self.push_facet::<3>(verts, None),
            4 => self.push_facet::<4>(verts, None),
            5 => self.push_facet::<5>(verts, None),
            6 => self.push_facet::<6>(verts, None),
            7 => self.push_facet::<7>(verts, None),
            _ => self.push_facet::<8>(verts, None),
        }
    }

    #[inline]
    fn dist(&self, f: usize, i: usize) -> f64 {
        let d = self.dim;
        dot(
            &self.f_normal[f * d..(f + 1) * d],
            &self.points[i * d..(i + 1) * d],
        ) - self.f_offset[f]
    }

    /// Stores a facet through `verts`, oriented away from the interior point, in a free slot
    /// or a new one; neighbours are left for the caller to fill. `hint = (v, g, d_v, d_g, s)`:
    /// the facet replaces visible `v` next to hidden `g` (apex distances `d_v > 0`, `d_g`; the
    /// apex is `verts[s]`), so its normal is `d_v n_g - d_g n_v` normalised, used when `n_v`
    /// and `n_g` are not nearly parallel (else, and without a hint, a Householder QR of the
    /// vertices).
    fn push_facet<const D: usize>(
        &mut self,
        verts: &[usize],
        hint: Option<(usize, usize, f64, f64, usize)>,
    ) -> usize {
        let d = D;
        let mut normal = [0.0_f64; MAX_DIM];
        let mut offset = f64::NAN;
        if let Some((v, g, dv, dg, s)) = hint {
            let (nv, ng) = (
                &self.f_normal[v * d..(v + 1) * d],
                &self.f_normal[g * d..(g + 1) * d],
            );
            for k in 0..d {
                normal[k] = dv * ng[k] - dg * nv[k];
            }
            let len = dot(&normal[..d], &normal[..d]).sqrt();
            if len > 1e-4 * (dv + dg.abs()) {
                normal[..d].iter_mut().for_each(|x| *x /= len);
                // Outward by construction (d_v > 0 >= d_g keeps the interior beneath);
                // the hyperplane is anchored at the apex.
                let apex = verts[s];
                offset = dot(&normal[..d], &self.points[apex * d..(apex + 1) * d]);
            }
        }
        if offset.is_nan() {
            let mut buf = [0.0_f64; MAX_DIM * MAX_DIM];
            for (r, &v) in verts.iter().enumerate() {
                buf[r * d..(r + 1) * d].copy_from_slice(&self.points[v * d..(v + 1) * d]);
            }
            hyperplane_normal(d, &buf, &mut normal);
            offset = 0.0;
            for &v in verts {
                offset += dot(&normal[..d], &self.points[v * d..(v + 1) * d]);
            }
            offset /= d as f64;
            if dot(&normal[..d], &self.interior) > offset {
                for x in normal[..d].iter_mut() {
                    *x = -*x;
                }
                offset = -offset;
            }
        }
        self.created += 1;
        if let Some(id) = self.free.pop() {
            self.f_verts[id * d..(id + 1) * d].copy_from_slice(verts);
            self.f_neigh[id * d..(id + 1) * d].fill(usize::MAX);
            self.f_normal[id * d..(id + 1) * d].copy_from_slice(&normal[..d]);
            self.f_offset[id] = offset;
            self.f_alive[id] = true;
            self.f_outside[id].clear();
            self.f_mark[id] = 0;
            self.f_new[id * d..(id + 1) * d].fill(usize::MAX);
            return id;
        }
        let id = self.f_offset.len();
        self.f_verts.extend_from_slice(verts);
        self.f_neigh.extend(std::iter::repeat_n(usize::MAX, d));
        self.f_normal.extend_from_slice(&normal[..d]);
        self.f_offset.push(offset);
        self.f_alive.push(true);
        let list = self.spare_outside.pop().unwrap_or_default();
        self.f_outside.push(list);
        self.f_mark.push(0);
        self.f_new.extend(std::iter::repeat_n(usize::MAX, d));
        self.f_dist.push(0.0);
        id
    }

    /// Kills facet `f` (its slot becomes reusable) and moves its outside points, other than
    /// those `skip` rejects, to `orphans`.
    pub(super) fn kill_facet(
        &mut self,
        f: usize,
        orphans: &mut Vec<usize>,
        skip: impl Fn(usize) -> bool,
    ) {
        self.f_alive[f] = false;
        orphans.extend(self.f_outside[f].drain(..).filter(|&i| !skip(i)));
        self.free.push(f);
    }

    /// Gives each candidate point to the first facet (of `facets`) it is strictly above.
    pub(super) fn assign_outside(&mut self, candidates: &[usize], facets: &[usize]) {
        let tol = self.tolerance;
        for &i in candidates {
            for &f in facets {
                if self.dist(f, i) > tol {
                    self.f_outside[f].push(i);
                    break;
                }
            }
        }
    }

    /// The quickhull loop: while some facet has outside points, take its farthest point, remove
    /// the facets it sees and cone the horizon to it.
    fn process_d<const D: usize>(&mut self, mut stack: Vec<usize>) -> Result<(), HullError> {
        let tol = self.tolerance;
        let mut visible: Vec<usize> = Vec::new();
        let mut new_facets: Vec<(usize, usize, usize)> = Vec::new();

        let mut orphans: Vec<usize> = Vec::new();
        while let Some(f0) = stack.pop() {
            if !self.f_alive[f0] || self.f_outside[f0].is_empty() {
                continue;
            }
            // Farthest outside point.
            let mut apex = self.f_outside[f0][0];
            let mut far = f64::NEG_INFINITY;
            for &i in &self.f_outside[f0] {
                let h = self.dist_d::<D>(f0, i);
                if h > far {
                    far = h;
                    apex = i;
                }
            }
            self.cone_apex_d::<D>(f0, apex, &mut visible, &mut new_facets)?;
            // Hand the visible facets' outside points to the new facets.
            orphans.clear();
            for &v in &visible {
                self.kill_facet(v, &mut orphans, |i| i == apex);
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
                if !self.f_outside[nf].is_empty() {
                    stack.push(nf);
                }
            }
        }
        Ok(())
    }

    /// One quickhull step: finds the facets visible from `apex` (a point above facet `f0`) by a
    /// connected search, cones the horizon to the apex and links the new facets. On return
    /// `visible` lists the visible facets (still flagged alive: the caller kills them after
    /// taking their outside points) and `new_facets` the new ones as `(facet, visible parent,
    /// horizon slot)`.
    pub(super) fn cone_apex_d<const D: usize>(
        &mut self,
        f0: usize,
        apex: usize,
        visible: &mut Vec<usize>,
        new_facets: &mut Vec<(usize, usize, usize)>,
    ) -> Result<(), HullError> {
        let tol = self.tolerance;
        // `f_mark[f] = 2 stamp + 1`: visible in this step; `2 stamp`: seen, hidden.
        if self.stamp >= (u32::MAX >> 1) - 1 {
            self.f_mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 0;
        }
        self.stamp += 1;
        let stamp = self.stamp;
        let (seen, vis) = (stamp << 1, (stamp << 1) | 1);
        // Visible facets: connected search from f0.
        visible.clear();
        visible.push(f0);
        self.f_mark[f0] = vis;
        self.f_dist[f0] = self.dist_d::<D>(f0, apex);
        let mut k = 0;
        while k < visible.len() {
            let v = visible[k];
            k += 1;
            let nb = *self.neigh_d::<D>(v);
            for g in nb {
                if self.f_mark[g] >> 1 == stamp {
                    continue;
                }
                let h = self.dist_d::<D>(g, apex);
                self.f_dist[g] = h;
                if h > tol {
                    self.f_mark[g] = vis;
                    visible.push(g);
                } else {
                    self.f_mark[g] = seen;
                }
            }
        }
        // Cone the horizon ridges to the apex. The new facet on the ridge between visible
        // v and hidden g has its normal in span(n_v, n_g) (both are orthogonal to the ridge)
        // and orthogonal to apex - ridge: n = d_v n_g - d_g n_v, O(d) instead of a QR.
        new_facets.clear();
        for &v in visible.iter() {
            let dv = self.f_dist[v];
            let nb = *self.neigh_d::<D>(v);
            for (s, &g) in nb.iter().enumerate() {
                if self.f_mark[g] == vis {
                    continue;
                }
                let mut verts = *self.verts_d::<D>(v);
                verts[s] = apex;
                let dg = self.f_dist[g];
                let nf = self.push_facet::<D>(&verts, Some((v, g, dv, dg, s)));
                self.f_neigh[nf * D + s] = g;
                self.f_new[v * D + s] = nf;
                // Repoint g's link from v to nf.
                let slot = self
                    .neigh_d::<D>(g)
                    .iter()
                    .position(|&x| x == v)
                    .ok_or_else(|| topology("horizon facet does not link back"))?;
                self.f_neigh[g * D + slot] = nf;
                new_facets.push((nf, v, s));
            }
        }
        // Link new facets to each other: the neighbour of new facet F1 (from visible v,
        // horizon slot s) across slot t is found by rotating around the (d-3)-face
        // K = v \ {v[s], v[t]} through visible facets until the horizon is met. In the
        // current facet `cur`, `cross` is the slot of the vertex left behind when moving on
        // and `keep` the slot of the other vertex outside K.
        for &(f1, v, s) in new_facets.iter() {
            for t in 0..D {
                if t == s || self.f_neigh[f1 * D + t] != usize::MAX {
                    continue;
                }
                let (mut cur, mut cross, mut keep) = (v, t, s);
                let mut steps = 0;
                loop {
                    let next = self.f_neigh[cur * D + cross];
                    if self.f_mark[next] != vis {
                        // The new facet on that horizon ridge replaces cur's vertex at
                        // `cross` by the apex, so cur's `keep` vertex has the same slot.
                        let f2 = self.f_new[cur * D + cross];
                        if f2 == usize::MAX || self.f_neigh[f2 * D + keep] != usize::MAX {
                            return Err(topology("horizon ridge walk found no free new facet"));
                        }
                        self.f_neigh[f1 * D + t] = f2;
                        self.f_neigh[f2 * D + keep] = f1;
                        break;
                    }
                    let back = self
                        .neigh_d::<D>(next)
                        .iter()
                        .position(|&x| x == cur)
                        .ok_or_else(|| topology("visible facet does not link back"))?;
                    let kv = self.f_verts[cur * D + keep];
                    let kslot = self
                        .verts_d::<D>(next)
                        .iter()
                        .position(|&x| x == kv)
                        .ok_or_else(|| topology("facet adjacency lost a vertex"))?;
                    (cur, cross, keep) = (next, kslot, back);
                    steps += 1;
                    if steps > visible.len() + 1 {
                        return Err(topology("horizon ridge walk did not close"));
                    }
                }
            }
        }
        Ok(())
    }

    /// Facet `f`'s vertices as a fixed-size array.
    #[inline]
    fn verts_d<const D: usize>(&self, f: usize) -> &[usize; D] {
        self.f_verts[f * D..(f + 1) * D]
            .try_into()
            .expect("D vertex slots per facet")
    }

    /// Facet `f`'s neighbours as a fixed-size array.
    #[inline]
    fn neigh_d<const D: usize>(&self, f: usize) -> &[usize; D] {
        self.f_neigh[f * D..(f + 1) * D]
            .try_into()
            .expect("D neighbour slots per facet")
    }

    /// Number of facet slots, dead ones included (valid between `insert_beyond` calls).
    pub(crate) fn raw_facet_count(&self) -> usize {
        self.f_offset.len()
    }

    /// Whether raw facet slot `f` is alive.
    pub(crate) fn is_alive(&self, f: usize) -> bool {
        self.f_alive[f]
    }

    /// Compacts when more than half of the facet slots are dead (amortised `O(1)` per facet).
    pub(crate) fn compact_if_sparse(&mut self) {
        let alive = self.f_alive.iter().filter(|&&a| a).count();
        if 2 * alive < self.f_alive.len() {
            self.compact();
        }
    }

    /// Compacts so that the public accessors see only live facets.
    pub(crate) fn finish(&mut self) {
        self.compact();
    }

    /// Drops dead facets, renumbers neighbours, recomputes the vertex list. With `release`,
    /// the construction buffers go back to this thread's spare pool (the next build reuses
    /// them, so it neither grows vectors nor touches fresh pages) and are left empty here;
    /// [`Self::ensure_work`] recreates them before an insertion.
    pub(super) fn compact_with(&mut self, release: bool) {
        let d = self.dim;
        let total = self.f_offset.len();
        let mut map = std::mem::take(&mut self.f_map);
        map.clear();
        map.resize(total, usize::MAX);
        let mut next = 0;
        for (f, m) in map.iter_mut().enumerate() {
            if self.f_alive[f] {
                *m = next;
                next += 1;
            }
        }
        let mut verts = Vec::with_capacity(next * d);
        let mut neigh = Vec::with_capacity(next * d);
        let mut normal = Vec::with_capacity(next * d);
        let mut offset = Vec::with_capacity(next);
        for f in 0..total {
            if !self.f_alive[f] {
                continue;
            }
            verts.extend_from_slice(&self.f_verts[f * d..(f + 1) * d]);
            neigh.extend(self.f_neigh[f * d..(f + 1) * d].iter().map(|&g| map[g]));
            normal.extend_from_slice(&self.f_normal[f * d..(f + 1) * d]);
            offset.push(self.f_offset[f]);
        }
        let old = Spare {
            verts: std::mem::replace(&mut self.f_verts, verts),
            neigh: std::mem::replace(&mut self.f_neigh, neigh),
            normal: std::mem::replace(&mut self.f_normal, normal),
            offset: std::mem::replace(&mut self.f_offset, offset),
            alive: std::mem::take(&mut self.f_alive),
            outside: {
                let mut all = std::mem::take(&mut self.f_outside);
                all.append(&mut self.spare_outside);
                all
            },
            mark: std::mem::take(&mut self.f_mark),
            new: std::mem::take(&mut self.f_new),
            dist: std::mem::take(&mut self.f_dist),
            free: std::mem::take(&mut self.free),
            map,
        };
        let mut used = vec![false; self.num_points()];
        for &v in &self.f_verts {
            used[v] = true;
        }
        self.vertices = (0..used.len()).filter(|&i| used[i]).collect();
        if release {
            SPARE.with(|cell| *cell.borrow_mut() = Some(old));
        } else {
            self.f_alive = old.alive;
            self.f_outside = old.outside;
            self.f_mark = old.mark;
            self.f_new = old.new;
            self.f_dist = old.dist;
            self.free = old.free;
            self.f_map = old.map;
            self.ensure_work();
        }
    }

    /// Drops dead facets and keeps the construction buffers (for further insertions).
    pub(super) fn compact(&mut self) {
        self.compact_with(false);
    }

    /// Sizes the construction buffers to the current facets (after a released compaction).
    pub(super) fn ensure_work(&mut self) {
        let (d, nf) = (self.dim, self.f_offset.len());
        self.f_alive.clear();
        self.f_alive.resize(nf, true);
        self.f_outside.truncate(nf);
        self.f_outside.iter_mut().for_each(Vec::clear);
        self.f_outside.resize_with(nf, Vec::new);
        self.f_mark.clear();
        self.f_mark.resize(nf, 0);
        self.f_new.clear();
        self.f_new.resize(nf * d, usize::MAX);
        self.f_dist.clear();
        self.f_dist.resize(nf, 0.0);
        self.free.clear();
        self.stamp = 0;
    }

    /// Takes this thread's spare construction buffers, if any (empty hull only).
    pub(super) fn adopt_spare(&mut self) {
        debug_assert!(self.f_offset.is_empty());
        if let Some(mut sp) = SPARE.with(|cell| cell.borrow_mut().take()) {
            sp.verts.clear();
            sp.neigh.clear();
            sp.normal.clear();
            sp.offset.clear();
            sp.alive.clear();
            sp.outside.iter_mut().for_each(Vec::clear);
            sp.mark.clear();
            sp.new.clear();
            sp.dist.clear();
            sp.free.clear();
            self.f_verts = sp.verts;
            self.f_neigh = sp.neigh;
            self.f_normal = sp.normal;
            self.f_offset = sp.offset;
            self.f_alive = sp.alive;
            self.spare_outside = sp.outside;
            self.f_mark = sp.mark;
            self.f_new = sp.new;
            self.f_dist = sp.dist;
            self.free = sp.free;
            self.f_map = sp.map;
        }
    }
}
