//! The working facet store of the quickhull, and the quickhull step on it.
//!
//! During construction every facet is one record in each of two flat arrays (`u32` indices
//! keep the store about half the size of `usize` fields):
//!
//! - `int` (`u32`, stride `2d` rounded up to a power of two): the `d` vertices and the `d`
//!   neighbours (`neighbours[i]` is across the ridge opposite `vertices[i]`);
//! - `real` (`f64`, stride `d + 2`): the outward unit normal, the offset and the current apex's
//!   distance above the facet;
//!
//! both starting on a 64-byte boundary, so that a record of up to 8-D in `int` and of 6-D in
//! `real` is one cache line,
//!
//! and one entry in each of two dense arrays, the visit mark and the alive flag, which the
//! searches over neighbours read far more often than the records (a few bytes per facet, so
//! they stay in the first-level cache).
//!
//! Dead slots are reused by new facets; the whole store goes back to a thread-local pool when a
//! build ends, so repeated builds neither grow vectors nor touch fresh pages.
//! [`ConvexHull`](super::ConvexHull) keeps only the compacted public arrays.

use std::cell::RefCell;

use super::linalg::{dot, hyperplane_normal, MAX_DIM};
use super::HullError;

/// "No facet" in the `u32` fields.
pub(super) const NONE: u32 = u32::MAX;

/// `2d` rounded up to a power of two, so that an aligned record never straddles a cache line.
const fn int_stride(d: usize) -> usize {
    (2 * d).next_power_of_two()
}

const fn real_stride(d: usize) -> usize {
    d + 2
}

/// Attempts to repair a rejected step by widening the visible set.
const MAX_REPAIRS: usize = 8;

/// New ridges may be reflex by at most this fraction of the tolerance (module docs,
/// "Robustness").
const REFLEX_FRACTION: f64 = 0.25;

/// Times the deferred apexes of a build are offered again.
pub(super) const MAX_DEFER_ROUNDS: usize = 3;

/// Times the deferred and coplanar points of a build are checked against the whole hull.
const MAX_RECHECKS: usize = 8;

/// Outcome of one quickhull step ([`Arena::cone_apex`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Step {
    /// The apex is a vertex of the new facets.
    Coned,
    /// No locally convex, closed cone was found; the store is unchanged.
    Rejected,
}

pub(super) fn topology(message: &str) -> HullError {
    HullError::Topology {
        message: message.into(),
    }
}

/// The working facet store (module docs).
#[derive(Clone, Debug, Default)]
pub(super) struct Arena {
    pub(super) dim: usize,
    int: Vec<u32>,
    /// Unused entries before the first record of `int` (as [`Self::rb`] for `real`).
    ib: usize,
    /// Scratch of a step linked by the ridge walk: `walk_new[v * d + s]` is the new facet on
    /// visible facet `v`'s horizon ridge `s` (only the current step's entries are read).
    walk_new: Vec<u32>,
    real: Vec<f64>,
    /// Unused entries before the first record of `real`, so that the records start on a
    /// 64-byte boundary (a 6-D facet's record, eight `f64`, is then one cache line; the
    /// searches read a neighbour's normal and offset and write its apex distance there).
    rb: usize,
    /// Per slot: the visit mark of the current step.
    marks: Vec<u32>,
    /// Per slot: whether the facet is alive.
    live: Vec<bool>,
    /// Outside points of each facet slot.
    pub(super) outside: Vec<Vec<u32>>,
    free: Vec<u32>,
    /// Number of alive facets.
    alive: usize,
    stamp: u32,
    /// Facets created since the build began.
    pub(super) created: usize,
    /// Scratch of one step: visible facets, new facets `(facet, visible parent, slot)`.
    pub(super) visible: Vec<u32>,
    /// Scratch of one step: the horizon ridges `v << 8 | s` (visible facet, slot) in the order
    /// [`Self::build_cone`] cones them, noted by the first visibility search; the first
    /// `horizon_len` entries are valid, and only while `horizon_ok` (a repair that widens
    /// the visible set clears it).
    horizon: Vec<u64>,
    horizon_len: usize,
    horizon_ok: bool,
    pub(super) new_facets: Vec<(u32, u32, u32)>,
    /// Entries of `new_facets` on a horizon ridge without a clear margin (`build_cone`).
    ambiguous: Vec<u32>,
    pub(super) orphans: Vec<u32>,
    /// Scratch of [`Self::assign_orphans`]: the new facets' normals and offsets, flat.
    planes: Vec<f64>,
    /// Hidden facets to add to the visible set when a step is repaired.
    widen: Vec<u32>,
    /// Apexes whose step was rejected, to offer again when the loop runs dry.
    deferred: Vec<u32>,
    /// Points dropped within the tolerance of a facet, checked against the whole hull when the
    /// loop runs dry (module docs, "Robustness").
    pub(super) coplanar: Vec<u32>,
    /// Facets count as visible from an apex more than this above them: the round-off scale
    /// of the points, below the tolerance (module docs, "Robustness").
    pub(super) vis_tol: f64,
    /// Most alive facets allowed ([`HullOptions::max_facets`](super::HullOptions)).
    pub(super) max_facets: usize,
    /// Ridge table of one step (open addressing; an entry is live when its generation is the
    /// step's).
    ridges: Vec<RidgeEntry>,
    ridge_gen: u32,
    /// Per point index: a fixed pseudo-random 64-bit value (`splitmix64` of the index), whose
    /// sums key the ridges in [`Self::link_by_ridge_sums`]; grown on demand, kept in the pool.
    vertex_hash: Vec<u64>,
    /// Link new facets by the ridge walk only (tests compare the two ways).
    pub(super) force_walk: bool,
    /// When on, every facet made is also recorded in `log` (for callers that keep their own
    /// index of the facets between insertions).
    pub(super) logging: bool,
    pub(super) log: Vec<u32>,
    /// Tests: reject every step, as if round-off defeated every repair.
    #[cfg(test)]
    reject_all: bool,
    /// Tests: visibility attempts still to reject ([`REJECT_FIRST_ATTEMPTS`]).
    #[cfg(test)]
    reject_first: usize,
    /// Tests: every vertex hashes alike, so that every ridge-sum pass collides and the exact
    /// table relinks the step.
    #[cfg(test)]
    colliding_hashes: bool,
}

#[cfg(test)]
thread_local! {
    /// Tests: the next store taken on this thread rejects every step.
    pub(super) static REJECT_NEXT_STORE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Tests: the next store taken on this thread rejects this many visibility attempts
    /// ([`Arena::cone_apex`] makes two per step) before accepting any.
    pub(super) static REJECT_FIRST_ATTEMPTS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    /// Tests: the next store taken on this thread hashes every vertex alike.
    pub(super) static COLLIDE_NEXT_STORE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// A ridge shared by two new facets of a step: `key` packs its vertices other than the apex,
/// ascending, in fields just wide enough for the point indices; `first` is the first sharer's
/// `facet << 3 | slot` code; `meta` is `generation << 2 | seen` with `seen` 1 until the second
/// sharer links the pair, then 2.
#[derive(Clone, Copy, Debug, Default)]
struct RidgeEntry {
    key: u64,
    first: u32,
    meta: u32,
}

/// One ridge lookup of a linking pass ([`Arena::begin_ridge_pass`]): ridge `key` of the new
/// facet slot `code` (`facet << 3 | slot`). The first sharer leaves its code in the entry
/// (`Some(false)`); the second links both facets across the ridge, their neighbour slots in
/// the integer records `int` (from `ib`), and marks the entry matched (`Some(true)`); a third
/// sharer is `None` (the horizon is not a sphere, or two ridges share a key).
#[inline(always)]
fn meet_ridge<const D: usize>(
    table: &mut [RidgeEntry],
    shift: u32,
    gen: u32,
    key: u64,
    code: u32,
    int: &mut [u32],
    ib: usize,
) -> Option<bool> {
    let mask = table.len() - 1;
    let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> shift) as usize;
    loop {
        let e = &mut table[h & mask];
        if e.meta >> 2 != gen {
            *e = RidgeEntry {
                key,
                first: code,
                meta: (gen << 2) | 1,
            };
            return Some(false);
        }
        if e.key == key {
            if e.meta & 3 != 1 {
                return None;
            }
            let other = e.first;
            e.meta = (gen << 2) | 2;
            let slot = |c: u32| ib + (c >> 3) as usize * int_stride(D) + D + (c & 7) as usize;
            int[slot(code)] = other >> 3;
            int[slot(other)] = code >> 3;
            return Some(true);
        }
        h += 1;
    }
}

/// The hyperplane through `verts` by a Householder QR of their edges, its normal written to
/// `normal` and oriented away from `interior`; returns its offset (the mean over the vertices).
#[cold]
#[inline(never)]
fn qr_hyperplane<const D: usize>(
    pts: &[f64],
    interior: &[f64],
    verts: &[u32; D],
    normal: &mut [f64; D],
) -> f64 {
    let mut buf = [0.0_f64; MAX_DIM * MAX_DIM];
    for (r, &v) in verts.iter().enumerate() {
        let v = v as usize;
        buf[r * D..(r + 1) * D].copy_from_slice(&pts[v * D..(v + 1) * D]);
    }
    let mut n = [0.0_f64; MAX_DIM];
    hyperplane_normal(D, &buf, &mut n);
    normal.copy_from_slice(&n[..D]);
    let mut offset = 0.0;
    for &v in verts {
        let v = v as usize;
        offset += dot(normal, &pts[v * D..(v + 1) * D]);
    }
    offset /= D as f64;
    if dot(normal, interior) > offset {
        normal.iter_mut().for_each(|x| *x = -*x);
        offset = -offset;
    }
    offset
}

/// The first slot of `list` holding `x`, found without a branch on where (a search that
/// stops at the match mispredicts its exit almost every time).
#[inline]
fn slot_of<const D: usize>(list: &[u32; D], x: u32) -> Option<usize> {
    let mut at = D;
    for k in (0..D).rev() {
        if list[k] == x {
            at = k;
        }
    }
    (at < D).then_some(at)
}

/// splitmix64 (Steele, Lea & Flood 2014) of `i`: a fixed pseudo-random value per index.
fn splitmix64(i: u64) -> u64 {
    let mut z = i.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Bits per vertex field of a ridge key for `n` points, if `d - 2` fields fit 64 bits.
pub(super) fn ridge_key_bits(n: usize, d: usize) -> Option<u32> {
    let bits = (usize::BITS - n.leading_zeros()).max(1);
    (d >= 3 && (d as u32 - 2) * bits <= 64).then_some(bits)
}

thread_local! {
    static POOL: RefCell<Option<Box<Arena>>> = const { RefCell::new(None) };
}

impl Arena {
    /// An empty store for dimension `dim`, reusing this thread's pooled buffers if any.
    pub(super) fn take(dim: usize) -> Box<Arena> {
        let mut a = POOL.with(|p| p.borrow_mut().take()).unwrap_or_default();
        a.dim = dim;
        a.force_walk = false;
        a.logging = false;
        a.log.clear();
        a.int.clear();
        a.ib = 0;
        a.align_int();
        a.real.clear();
        a.rb = 0;
        a.align_real();
        a.marks.clear();
        a.live.clear();
        a.outside.iter_mut().for_each(Vec::clear);
        a.free.clear();
        a.alive = 0;
        a.stamp = 0;
        a.created = 0;
        a.visible.clear();
        a.new_facets.clear();
        a.ambiguous.clear();
        a.orphans.clear();
        a.widen.clear();
        a.deferred.clear();
        a.coplanar.clear();
        a.vis_tol = 0.0;
        a.max_facets = usize::MAX;
        #[cfg(test)]
        {
            a.reject_all = REJECT_NEXT_STORE.with(|c| c.replace(false));
            a.reject_first = REJECT_FIRST_ATTEMPTS.with(|c| c.replace(0));
            a.colliding_hashes = COLLIDE_NEXT_STORE.with(|c| c.replace(false));
        }
        // The cleared outside lists stay, beyond the (now zero) slot count, for new slots.
        a
    }

    /// Returns the buffers to this thread's pool.
    pub(super) fn release(self: Box<Arena>) {
        POOL.with(|p| *p.borrow_mut() = Some(self));
    }

    /// Moves the records of `real` (after a reallocation, or for an empty store) so that
    /// they start on a 64-byte boundary ([`Self::rb`]); a matter of speed only.
    fn align_real(&mut self) {
        // Room for the largest shift, so that the move below does not reallocate again.
        self.real.reserve(8);
        let misalign = (self.real.as_ptr() as usize + 8 * self.rb) % 64 / 8;
        let want = (self.rb + 8 - misalign) % 8;
        if want > self.rb {
            self.real
                .splice(0..0, std::iter::repeat_n(0.0, want - self.rb));
        } else if want < self.rb {
            self.real.drain(0..self.rb - want);
        }
        self.rb = want;
    }

    /// [`Self::align_real`] for `int` ([`Self::ib`]).
    fn align_int(&mut self) {
        self.int.reserve(16);
        let misalign = (self.int.as_ptr() as usize + 4 * self.ib) % 64 / 4;
        let want = (self.ib + 16 - misalign) % 16;
        if want > self.ib {
            self.int
                .splice(0..0, std::iter::repeat_n(NONE, want - self.ib));
        } else if want < self.ib {
            self.int.drain(0..self.ib - want);
        }
        self.ib = want;
    }

    /// Number of slots, dead ones included.
    #[inline]
    pub(super) fn slots(&self) -> usize {
        (self.real.len() - self.rb) / real_stride(self.dim)
    }

    #[inline]
    pub(super) fn alive(&self, f: usize) -> bool {
        self.live[f]
    }

    #[inline]
    pub(super) fn normal(&self, f: usize) -> &[f64] {
        let d = self.dim;
        let r = self.rb + f * real_stride(d);
        &self.real[r..r + d]
    }

    #[inline]
    pub(super) fn offset(&self, f: usize) -> f64 {
        let d = self.dim;
        self.real[self.rb + f * real_stride(d) + d]
    }

    #[inline]
    pub(super) fn vertices(&self, f: usize) -> &[u32] {
        let d = self.dim;
        let r = self.ib + f * int_stride(d);
        &self.int[r..r + d]
    }

    #[inline]
    pub(super) fn neighbors(&self, f: usize) -> &[u32] {
        let d = self.dim;
        let r = self.ib + f * int_stride(d) + d;
        &self.int[r..r + d]
    }

    #[inline]
    fn normal_d<const D: usize>(&self, f: usize) -> &[f64; D] {
        let r = self.rb + f * real_stride(D);
        self.real[r..r + D].try_into().expect("D normal entries")
    }

    #[inline]
    fn verts_d<const D: usize>(&self, f: usize) -> [u32; D] {
        let r = self.ib + f * int_stride(D);
        self.int[r..r + D].try_into().expect("D vertex slots")
    }

    #[inline]
    fn neigh_d<const D: usize>(&self, f: usize) -> [u32; D] {
        let r = self.ib + f * int_stride(D) + D;
        self.int[r..r + D].try_into().expect("D neighbour slots")
    }

    #[inline]
    fn set_neigh<const D: usize>(&mut self, f: usize, slot: usize, g: u32) {
        self.int[self.ib + f * int_stride(D) + D + slot] = g;
    }

    #[inline]
    fn neigh_at<const D: usize>(&self, f: usize, slot: usize) -> u32 {
        self.int[self.ib + f * int_stride(D) + D + slot]
    }

    #[inline]
    fn new_at<const D: usize>(&self, f: usize, slot: usize) -> u32 {
        self.walk_new[f * D + slot]
    }

    #[inline]
    fn mark<const D: usize>(&self, f: usize) -> u32 {
        self.marks[f]
    }

    #[inline]
    fn set_mark<const D: usize>(&mut self, f: usize, m: u32) {
        self.marks[f] = m;
    }

    #[inline]
    fn apex_dist(&self, f: usize) -> f64 {
        let d = self.dim;
        self.real[self.rb + f * real_stride(d) + d + 1]
    }

    #[inline]
    fn set_apex_dist(&mut self, f: usize, h: f64) {
        let d = self.dim;
        self.real[self.rb + f * real_stride(d) + d + 1] = h;
    }

    /// Signed distance of point `i` above facet `f` (`n . x - b`).
    #[inline]
    pub(super) fn dist_d<const D: usize>(&self, pts: &[f64], f: usize, i: usize) -> f64 {
        let r = self.rb + f * real_stride(D);
        let nb: &[f64; D] = self.real[r..r + D].try_into().expect("D normal entries");
        let x: &[f64; D] = pts[i * D..(i + 1) * D]
            .try_into()
            .expect("D point coordinates");
        let mut s = 0.0;
        for k in 0..D {
            s += nb[k] * x[k];
        }
        s - self.real[r + D]
    }

    /// Runtime-dimension [`Self::dist_d`].
    pub(super) fn dist(&self, pts: &[f64], f: usize, i: usize) -> f64 {
        let d = self.dim;
        dot(self.normal(f), &pts[i * d..(i + 1) * d]) - self.offset(f)
    }

    /// Stores a facet through `verts` in a free slot or a new one (neighbours unset) and
    /// returns it. `hint = (v, g, d_v, d_g, s)`: the facet replaces visible `v` next to hidden
    /// `g` (apex distances `d_v` and `d_g`, apex `verts[s]`), so its normal is
    /// `d_v n_g - d_g n_v` normalised (outward by construction when `d_v > 0 >= d_g`: the
    /// interior stays beneath; checked against `interior` when `d_g > 0`), used when `d_v > 0`
    /// unless `n_v` and `n_g` are nearly parallel. Otherwise, and without a hint, the normal is
    /// a Householder QR of the vertices, oriented away from `interior`.
    #[inline]
    pub(super) fn push_facet<const D: usize>(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        verts: &[u32; D],
        hint: Option<(usize, usize, f64, f64, usize)>,
    ) -> u32 {
        let mut normal = [0.0_f64; D];
        let mut offset = f64::NAN;
        if let Some((v, g, dv, dg, s)) = hint.filter(|h| h.2 > 0.0) {
            let (nv, ng) = (self.normal_d::<D>(v), self.normal_d::<D>(g));
            let mut len2 = 0.0;
            for k in 0..D {
                normal[k] = dv * ng[k] - dg * nv[k];
                len2 += normal[k] * normal[k];
            }
            let len = len2.sqrt();
            if len > 1e-4 * (dv + dg.abs()) {
                let apex = verts[s] as usize;
                let x: &[f64; D] = pts[apex * D..(apex + 1) * D]
                    .try_into()
                    .expect("D point coordinates");
                let mut b = 0.0;
                let inv = 1.0 / len;
                for k in 0..D {
                    normal[k] *= inv;
                    b += normal[k] * x[k];
                }
                offset = b;
                // With the apex (by round-off) above the hidden facet too, the pencil's
                // orientation is no longer implied: check it against the interior point.
                if dg > 0.0 && dot(&normal, interior) > offset {
                    normal.iter_mut().for_each(|x| *x = -*x);
                    offset = -offset;
                }
            }
        }
        if offset.is_nan() {
            offset = qr_hyperplane::<D>(pts, interior, verts, &mut normal);
        }
        self.created += 1;
        self.alive += 1;
        let (si, sr) = (int_stride(D), real_stride(D));
        let id = match self.free.pop() {
            Some(id) => id as usize,
            None => self.new_slot::<D>(),
        };
        let rec = &mut self.int[self.ib + id * si..self.ib + id * si + 2 * D];
        rec[..D].copy_from_slice(verts);
        rec[D..].fill(NONE);
        self.marks[id] = 0;
        self.live[id] = true;
        let rr = &mut self.real[self.rb + id * sr..self.rb + (id + 1) * sr];
        rr[..D].copy_from_slice(&normal);
        rr[D] = offset;
        rr[D + 1] = 0.0;
        if self.logging {
            self.log.push(id as u32);
        }
        // Killed facets' lists were drained and `take` clears the pooled ones.
        debug_assert!(self.outside[id].is_empty());
        id as u32
    }

    /// A new slot at the end of the store (for [`Self::push_facet`] when none is free).
    #[cold]
    #[inline(never)]
    fn new_slot<const D: usize>(&mut self) -> usize {
        let id = self.slots();
        let before = self.int.as_ptr();
        self.int
            .extend_from_slice(&[NONE; int_stride(MAX_DIM)][..int_stride(D)]);
        if self.int.as_ptr() != before {
            self.align_int();
        }
        let before = self.real.as_ptr();
        self.real
            .extend_from_slice(&[0.0; real_stride(MAX_DIM)][..real_stride(D)]);
        if self.real.as_ptr() != before {
            self.align_real();
        }
        self.marks.push(0);
        self.live.push(true);
        if self.outside.len() <= id {
            self.outside.push(Vec::new());
        }
        id
    }

    /// Appends a facet with known neighbours, normal and offset (rebuilding a store from a
    /// finished hull).
    pub(super) fn push_raw(&mut self, verts: &[u32], neigh: &[u32], normal: &[f64], offset: f64) {
        let d = self.dim;
        let id = self.slots();
        self.alive += 1;
        let before = self.int.as_ptr();
        self.int.extend_from_slice(verts);
        self.int.extend_from_slice(neigh);
        self.int
            .extend(std::iter::repeat_n(NONE, int_stride(d) - 2 * d));
        if self.int.as_ptr() != before {
            self.align_int();
        }
        self.marks.push(0);
        self.live.push(true);
        let before = self.real.as_ptr();
        self.real.extend_from_slice(normal);
        self.real.extend_from_slice(&[offset, 0.0]);
        if self.real.as_ptr() != before {
            self.align_real();
        }
        if self.outside.len() <= id {
            self.outside.push(Vec::new());
        }
        self.outside[id].clear();
    }

    /// Kills facet `f` (its slot becomes reusable), which has no outside points (the
    /// nearest-facet search keeps none).
    #[inline]
    pub(super) fn kill_bare(&mut self, f: usize) {
        debug_assert!(self.outside[f].is_empty());
        self.live[f] = false;
        self.alive -= 1;
        self.free.push(f as u32);
    }

    /// Kills facet `f` (its slot becomes reusable) and moves its outside points, other than
    /// those `skip` rejects, to `self.orphans`.
    pub(super) fn kill(&mut self, f: usize, skip: impl Fn(u32) -> bool) {
        self.live[f] = false;
        self.alive -= 1;
        let list = &mut self.outside[f];
        self.orphans.extend(list.drain(..).filter(|&i| !skip(i)));
        self.free.push(f as u32);
    }

    /// Gives each candidate point to the first facet (of `facets`) it is strictly above; those
    /// above none but within the tolerance of one are noted as coplanar.
    pub(super) fn assign_outside(
        &mut self,
        pts: &[f64],
        tol: f64,
        candidates: &[u32],
        facets: &[u32],
    ) {
        for &i in candidates {
            let mut best = f64::NEG_INFINITY;
            for &f in facets {
                let h = self.dist(pts, f as usize, i as usize);
                if h > tol {
                    self.outside[f as usize].push(i);
                    best = f64::INFINITY;
                    break;
                }
                best = best.max(h);
            }
            if best > -tol && best.is_finite() {
                self.coplanar.push(i);
            }
        }
    }

    /// Hands `self.orphans` to the first new facet each is strictly above (points above none
    /// are inside the new hull and dropped; those within the tolerance of a new facet are noted
    /// as coplanar, to be checked again at the end). The new facets' hyperplanes are first
    /// copied side by side (`planes`), so the scan over them for each orphan reads one
    /// contiguous block; the distances are computed as in [`Self::dist_d`].
    pub(super) fn assign_orphans<const D: usize>(&mut self, pts: &[f64], tol: f64) {
        if self.orphans.is_empty() {
            return;
        }
        let orphans = std::mem::take(&mut self.orphans);
        let mut planes = std::mem::take(&mut self.planes);
        planes.clear();
        for &(nf, _, _) in &self.new_facets {
            let r = self.rb + nf as usize * real_stride(D);
            planes.extend_from_slice(&self.real[r..r + D + 1]);
        }
        for &i in &orphans {
            let i = i as usize;
            let x: &[f64; D] = pts[i * D..(i + 1) * D]
                .try_into()
                .expect("D point coordinates");
            let mut best = f64::NEG_INFINITY;
            let mut above = None;
            for (k, plane) in planes.chunks_exact(D + 1).enumerate() {
                let mut s = 0.0;
                for j in 0..D {
                    s += plane[j] * x[j];
                }
                let h = s - plane[D];
                if h > tol {
                    above = Some(k);
                    break;
                }
                if h > best {
                    best = h;
                }
            }
            match above {
                Some(k) => self.outside[self.new_facets[k].0 as usize].push(i as u32),
                None if best > -tol && best.is_finite() => self.coplanar.push(i as u32),
                None => {}
            }
        }
        self.planes = planes;
        self.orphans = orphans;
        self.orphans.clear();
    }

    /// One quickhull step: finds the facets visible from `apex` (a point above facet `f0`) by a
    /// connected search, cones the horizon to the apex, links the new facets and checks the
    /// result (module docs, "Robustness"). On [`Step::Coned`], `self.visible` lists the
    /// visible facets (still alive: the caller kills them after taking their outside points)
    /// and `self.new_facets` the new ones. On [`Step::Rejected`] the store is as before the
    /// call. Errors only on a corrupted adjacency.
    pub(super) fn cone_apex<const D: usize>(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        tol: f64,
        f0: usize,
        apex: usize,
    ) -> Result<Step, HullError> {
        // First the visible set of exact arithmetic (up to round-off); if no repair makes
        // that one work (a hull whose faces are uneven within the tolerance), the thick one
        // that takes facets within the tolerance of the apex as hidden.
        for threshold in [self.vis_tol, tol] {
            if self.try_cone::<D>(pts, interior, tol, threshold, f0, apex)? {
                return Ok(Step::Coned);
            }
        }
        Ok(Step::Rejected)
    }

    /// [`Self::cone_apex`] with a visibility threshold; `false` (store unchanged) when every
    /// repair failed.
    fn try_cone<const D: usize>(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        tol: f64,
        threshold: f64,
        f0: usize,
        apex: usize,
    ) -> Result<bool, HullError> {
        #[cfg(test)]
        if self.reject_all {
            return Ok(false);
        }
        #[cfg(test)]
        if self.reject_first > 0 {
            self.reject_first -= 1;
            return Ok(false);
        }
        // Marks: `2 stamp + 1` visible in this step, `2 stamp` seen and hidden.
        if self.stamp >= (u32::MAX >> 1) - 1 {
            self.marks.fill(0);
            self.stamp = 0;
        }
        self.stamp += 1;
        let vis = (self.stamp << 1) | 1;
        self.visible.clear();
        self.new_facets.clear();
        self.visible.push(f0 as u32);
        self.set_mark::<D>(f0, vis);
        let h0 = self.dist_d::<D>(pts, f0, apex);
        self.set_apex_dist(f0, h0);
        self.horizon_len = 0;
        self.horizon_ok = true;
        self.grow_visible::<D>(pts, threshold, apex, 0);
        for attempt in 0..=MAX_REPAIRS {
            let log_len = self.log.len();
            let (linked, clear) = self.build_cone::<D>(pts, interior, tol, apex)?;
            let defect = if linked && !clear {
                self.first_defect::<D>(pts, REFLEX_FRACTION * tol)
            } else {
                None
            };
            if linked && defect.is_none() {
                return Ok(true);
            }
            // Hidden facets to add to the visible set before the next attempt.
            self.widen.clear();
            if let Some((f, t)) = defect {
                // The hidden facets behind the horizon ridges of the new facets on that ridge.
                for nf in [f as u32, self.neigh_at::<D>(f, t)] {
                    if nf == NONE {
                        continue;
                    }
                    let nf = nf as usize;
                    if let Some(s) = self
                        .verts_d::<D>(nf)
                        .iter()
                        .position(|&x| x as usize == apex)
                    {
                        let g = self.neigh_at::<D>(nf, s);
                        self.widen.push(g);
                    }
                }
            } else {
                // The horizon is not a sphere: every hidden facet on it.
                for k in 0..self.new_facets.len() {
                    let (nf, _, s) = self.new_facets[k];
                    let g = self.neigh_at::<D>(nf as usize, s as usize);
                    self.widen.push(g);
                }
            }
            self.undo_cone::<D>()?;
            self.log.truncate(log_len);
            if attempt == MAX_REPAIRS {
                break;
            }
            // Only facets coplanar with the apex to the tolerance may join (removing a facet
            // the apex is clearly beneath would dent the hull; the checks above reject any
            // dent or fold it makes).
            let before = self.visible.len();
            for k in 0..self.widen.len() {
                let g = self.widen[k];
                if g == NONE {
                    continue;
                }
                let g = g as usize;
                if self.alive(g) && self.mark::<D>(g) != vis && self.apex_dist(g) > -tol {
                    self.set_mark::<D>(g, vis);
                    self.visible.push(g as u32);
                }
            }
            if self.visible.len() == before {
                break;
            }
            self.horizon_ok = false;
            self.grow_visible::<D>(pts, threshold, apex, before);
        }
        Ok(false)
    }

    /// Extends `self.visible` (from its entry `k` on) to every connected facet with the apex
    /// more than `threshold` above it, and records the apex distance of every facet met.
    fn grow_visible<const D: usize>(
        &mut self,
        pts: &[f64],
        threshold: f64,
        apex: usize,
        mut k: usize,
    ) {
        let stamp = self.stamp;
        let (seen, vis) = (stamp << 1, (stamp << 1) | 1);
        let x: &[f64; D] = pts[apex * D..(apex + 1) * D]
            .try_into()
            .expect("D point coordinates");
        let mut hn = self.horizon_len;
        while k < self.visible.len() {
            let v = self.visible[k] as usize;
            k += 1;
            if self.horizon.len() < hn + D {
                self.horizon.resize(hn + D + 256, 0);
            }
            for (t, g) in self.neigh_d::<D>(v).into_iter().enumerate() {
                let g = g as usize;
                let m = self.mark::<D>(g);
                // The ridge at `t` is on the horizon when g is hidden: noted in any case, kept
                // (the count advanced) only then, without a branch on it.
                self.horizon[hn] = (v as u64) << 8 | t as u64;
                if m >> 1 == stamp {
                    hn += usize::from(m != vis);
                    continue;
                }
                // The apex's distance above g (as `dist_d`), kept in g's record.
                let r = self.rb + g * real_stride(D);
                let rec: &mut [f64] = &mut self.real[r..r + real_stride(D)];
                let mut s = 0.0;
                for j in 0..D {
                    s += rec[j] * x[j];
                }
                let h = s - rec[D];
                rec[D + 1] = h;
                if h > threshold {
                    self.set_mark::<D>(g, vis);
                    self.visible.push(g as u32);
                } else {
                    self.set_mark::<D>(g, seen);
                    hn += 1;
                }
            }
        }
        self.horizon_len = hn;
    }

    /// The new facet on horizon ridge `s` of visible facet `v` (through the apex and `v`'s
    /// other vertices), linked to the hidden facet across the ridge ([`Self::build_cone`]).
    #[inline]
    fn cone_ridge<const D: usize>(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        tol: f64,
        apex: usize,
        v: usize,
        s: usize,
    ) -> Result<(), HullError> {
        let g = self.neigh_at::<D>(v, s) as usize;
        let dv = self.apex_dist(v);
        let mut verts = self.verts_d::<D>(v);
        verts[s] = apex as u32;
        let dg = self.apex_dist(g);
        if dv <= tol || dg >= -tol {
            self.ambiguous.push(self.new_facets.len() as u32);
        }
        let nf = self.push_facet::<D>(pts, interior, &verts, Some((v, g, dv, dg, s)));
        self.set_neigh::<D>(nf as usize, s, g as u32);
        // Repoint g's link from v to nf.
        let slot = slot_of(&self.neigh_d::<D>(g), v as u32)
            .ok_or_else(|| topology("horizon facet does not link back"))?;
        self.set_neigh::<D>(g, slot, nf);
        self.new_facets.push((nf, v as u32, s as u32));
        Ok(())
    }

    /// Cones the horizon of `self.visible` to the apex and links the new facets. Returns
    /// whether the horizon is a (d-2)-sphere (every new ridge shared by exactly two new
    /// facets), and whether the step is clear: the apex is more than `tol` above every visible
    /// facet and more than `tol` beneath every hidden one on the horizon. A clear step cannot
    /// fold or dent the hull (the cone is convex in exact arithmetic, and its margins are far
    /// above round-off), so [`Self::first_defect`] is skipped for it.
    fn build_cone<const D: usize>(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        tol: f64,
        apex: usize,
    ) -> Result<(bool, bool), HullError> {
        let vis = (self.stamp << 1) | 1;
        self.new_facets.clear();
        self.ambiguous.clear();
        // Cone the horizon ridges to the apex (normals from the pencil of the two facets
        // around each horizon ridge, `push_facet`).
        if self.horizon_ok {
            // The horizon ridges noted by the visibility search, in the order of the scan below.
            for k in 0..self.horizon_len {
                let e = self.horizon[k];
                self.cone_ridge::<D>(
                    pts,
                    interior,
                    tol,
                    apex,
                    (e >> 8) as usize,
                    (e & 0xff) as usize,
                )?;
            }
        } else {
            for k in 0..self.visible.len() {
                let v = self.visible[k] as usize;
                let nb = self.neigh_d::<D>(v);
                for (s, &g) in nb.iter().enumerate() {
                    if self.mark::<D>(g as usize) != vis {
                        self.cone_ridge::<D>(pts, interior, tol, apex, v, s)?;
                    }
                }
            }
        }
        let clear = self.ambiguous.is_empty();
        if D < 3 || self.slots() >= (1 << 29) || self.force_walk {
            return Ok((self.link_by_walk::<D>()?, clear));
        }
        if self.link_by_ridge_sums::<D>(pts.len() / D) {
            return Ok((true, clear));
        }
        // Two ridges' sums collided (or the horizon is not a sphere): relink exactly.
        self.unlink_new_facets::<D>();
        if let Some(bits) = ridge_key_bits(pts.len() / D, D) {
            return Ok((self.link_by_ridge_table::<D>(bits), clear));
        }
        Ok((self.link_by_walk::<D>()?, clear))
    }

    /// Clears the links of the new facets across their ridges through the apex (before a
    /// second linking pass; the horizon ridges keep their hidden neighbours).
    fn unlink_new_facets<const D: usize>(&mut self) {
        for k in 0..self.new_facets.len() {
            let (nf, _, s) = self.new_facets[k];
            for t in 0..D {
                if t != s as usize {
                    self.set_neigh::<D>(nf as usize, t, NONE);
                }
            }
        }
    }

    /// Prepares a linking pass of `lookups` ridge lookups: the first `cap` entries of the ridge
    /// table (a power of two at least `lookups + 2`; only those are used, so a small step stays
    /// in cache) are emptied by a new generation. Returns `(cap, shift, gen)`, `shift` turning
    /// a 64-bit hash into an index below `cap`.
    fn begin_ridge_pass(&mut self, lookups: usize) -> (usize, u32, u32) {
        let cap = (lookups + 2).next_power_of_two().max(16);
        if self.ridges.len() < cap {
            self.ridges.resize(cap, RidgeEntry::default());
        }
        let shift = 64 - (cap - 1).count_ones();
        self.ridge_gen += 1;
        if self.ridge_gen >= 1 << 30 {
            self.ridges.iter_mut().for_each(|e| e.meta = 0);
            self.ridge_gen = 1;
        }
        (cap, shift, self.ridge_gen)
    }

    /// [`Self::link_by_ridge_table`] keyed on the sum (mod 2^64) of the ridge's `d - 2`
    /// non-apex vertices' fixed pseudo-random values ([`Self::vertex_hash`]): the keys of a
    /// new facet's `d - 1` ridges are its horizon vertices' total less one term each, with no
    /// sorting or packing. Equal keys of different ridges are not ruled out, but always seen:
    /// every ridge is looked up exactly twice, so two ridges on one key make a third lookup
    /// meet an entry already matched, and the pass fails; then (as for a horizon that is not a
    /// sphere) the caller relinks the step with the exact keys. `true`: every ridge met its
    /// partner and no entry was met a third time.
    fn link_by_ridge_sums<const D: usize>(&mut self, n: usize) -> bool {
        if self.vertex_hash.len() < n {
            let from = self.vertex_hash.len() as u64;
            self.vertex_hash.extend((from..n as u64).map(splitmix64));
        }
        let lookups = self.new_facets.len() * (D - 1);
        let (cap, shift, gen) = self.begin_ridge_pass(lookups);
        let table = &mut self.ridges[..cap];
        let int = &mut self.int;
        let ib = self.ib;
        let hashes = &self.vertex_hash[..n];
        #[cfg(test)]
        let colliding = self.colliding_hashes;
        let mut matched = 0usize;
        let mut bad = false;
        for &(f1, _, s) in &self.new_facets {
            let (f1, s) = (f1 as usize, s as usize);
            let base = ib + f1 * int_stride(D);
            let fv: [u32; D] = int[base..base + D].try_into().expect("D vertex slots");
            let mut hv = [0u64; D];
            let mut total = 0u64;
            for (t, &x) in fv.iter().enumerate() {
                hv[t] = hashes[x as usize];
                #[cfg(test)]
                if colliding {
                    hv[t] = 1;
                }
                total = total.wrapping_add(hv[t]);
            }
            // The apex's term out: the horizon ridge's vertices.
            total = total.wrapping_sub(hv[s]);
            // The slots but the apex's, without a branch on `s`.
            for i in 0..D - 1 {
                let t = i + usize::from(i >= s);
                let key = total.wrapping_sub(hv[t]);
                let code = ((f1 as u32) << 3) | t as u32;
                match meet_ridge::<D>(table, shift, gen, key, code, int, ib) {
                    Some(true) => matched += 1,
                    Some(false) => {}
                    None => bad = true,
                }
            }
        }
        !bad && 2 * matched == lookups
    }

    /// Links the new facets to each other: the neighbour of new facet F1 (from visible v,
    /// horizon slot s) across slot t is found by rotating around the (d-3)-face
    /// K = v \ {v[s], v[t]} through visible facets until the horizon is met. In the current
    /// facet `cur`, `cross` is the slot of the vertex left behind when moving on and `keep` the
    /// slot of the other vertex outside K. `false` when the horizon is not a sphere.
    fn link_by_walk<const D: usize>(&mut self) -> Result<bool, HullError> {
        let vis = (self.stamp << 1) | 1;
        if self.walk_new.len() < self.slots() * D {
            self.walk_new.resize(self.slots() * D, NONE);
        }
        for &(nf, v, s) in &self.new_facets {
            self.walk_new[v as usize * D + s as usize] = nf;
        }
        for k in 0..self.new_facets.len() {
            let (f1, v, s) = self.new_facets[k];
            let (f1, v, s) = (f1 as usize, v as usize, s as usize);
            for t in 0..D {
                if t == s || self.neigh_at::<D>(f1, t) != NONE {
                    continue;
                }
                let (mut cur, mut cross, mut keep) = (v, t, s);
                let mut steps = 0;
                loop {
                    let next = self.neigh_at::<D>(cur, cross) as usize;
                    if self.mark::<D>(next) != vis {
                        // The new facet on that horizon ridge replaces cur's vertex at
                        // `cross` by the apex, so cur's `keep` vertex has the same slot.
                        let f2 = self.new_at::<D>(cur, cross);
                        if f2 == NONE || self.neigh_at::<D>(f2 as usize, keep) != NONE {
                            return Ok(false);
                        }
                        self.set_neigh::<D>(f1, t, f2);
                        self.set_neigh::<D>(f2 as usize, keep, f1 as u32);
                        break;
                    }
                    let back = self
                        .neigh_d::<D>(next)
                        .iter()
                        .position(|&x| x as usize == cur)
                        .ok_or_else(|| topology("visible facet does not link back"))?;
                    let kv = self.int[self.ib + cur * int_stride(D) + keep];
                    let kslot = self
                        .verts_d::<D>(next)
                        .iter()
                        .position(|&x| x == kv)
                        .ok_or_else(|| topology("facet adjacency lost a vertex"))?;
                    (cur, cross, keep) = (next, kslot, back);
                    steps += 1;
                    if steps > self.visible.len() + 1 {
                        return Ok(false);
                    }
                }
            }
        }
        Ok(true)
    }

    /// The first defective ridge of a new facet on an ambiguous horizon ridge (`build_cone`),
    /// as `(facet, slot)`:
    ///
    /// - a fold: the new facet on horizon ridge `s` of visible facet `v` must have `v`'s vertex
    ///   at `s` strictly beneath it (otherwise it lies over the hidden facet across the ridge
    ///   instead of over `v`, and the new facets overlap: seen from the interior point, the
    ///   horizon must be star-shaped around the apex);
    /// - a reflex ridge: across `slot`, one facet has its vertex off the shared ridge more than
    ///   `reflex` above the other's hyperplane (both sides of every ridge of the facet; on the
    ///   horizon ridge, the apex is at most the visibility threshold above the hidden facet).
    fn first_defect<const D: usize>(&self, pts: &[f64], reflex: f64) -> Option<(usize, usize)> {
        for &k in &self.ambiguous {
            let (nf, v, s) = self.new_facets[k as usize];
            let nf = nf as usize;
            let w = self.verts_d::<D>(v as usize)[s as usize] as usize;
            if self.dist_d::<D>(pts, nf, w) >= 0.0 {
                return Some((nf, s as usize));
            }
            let own = self.verts_d::<D>(nf);
            for (t, g) in self.neigh_d::<D>(nf).into_iter().enumerate() {
                if g == NONE {
                    return Some((nf, t));
                }
                let g = g as usize;
                let Some(back) = self.neigh_d::<D>(g).iter().position(|&x| x as usize == nf) else {
                    return Some((nf, t));
                };
                let w = self.verts_d::<D>(g)[back] as usize;
                if self.dist_d::<D>(pts, nf, w) > reflex
                    || (t != s as usize && self.dist_d::<D>(pts, g, own[t] as usize) > reflex)
                {
                    return Some((nf, t));
                }
            }
        }
        None
    }

    /// Undoes [`Self::build_cone`]: the hidden facets link to the visible ones again and the
    /// new facets are freed.
    fn undo_cone<const D: usize>(&mut self) -> Result<(), HullError> {
        for k in 0..self.new_facets.len() {
            let (nf, v, s) = self.new_facets[k];
            let g = self.neigh_at::<D>(nf as usize, s as usize) as usize;
            let slot = self
                .neigh_d::<D>(g)
                .iter()
                .position(|&x| x == nf)
                .ok_or_else(|| topology("horizon facet lost its new neighbour"))?;
            self.set_neigh::<D>(g, slot, v);
            self.live[nf as usize] = false;
            self.alive -= 1;
            self.created -= 1;
            self.free.push(nf);
        }
        self.new_facets.clear();
        Ok(())
    }

    /// Links the new facets of a step to each other by their shared ridges. The ridge of new
    /// facet F opposite slot t is the apex plus F's other vertices but the one at t; each such
    /// ridge is shared by exactly two new facets (every (d-3)-face of the horizon lies on two
    /// horizon ridges), so a table keyed on the ridge's `d - 2` non-apex vertices links them in
    /// one pass: the first sharer leaves its code in the entry, the second links both sides.
    /// The horizon is a sphere exactly when no entry is met a third time and every entry was
    /// met twice (`2 * matched` equals the number of ridges looked up). The pass is nearly free
    /// of unpredictable branches (a sorting network on the `d - 1` horizon vertices, a sparse
    /// table), which is what makes this faster than walking around the (d-3)-faces through
    /// visible facets.
    fn link_by_ridge_table<const D: usize>(&mut self, bits: u32) -> bool {
        let per = D - 1;
        let lookups = self.new_facets.len() * per;
        let (cap, shift, gen) = self.begin_ridge_pass(lookups);
        let table = &mut self.ridges[..cap];
        let int = &mut self.int;
        let ib = self.ib;
        let mut matched = 0usize;
        let mut bad = false;
        for &(f1, _, s) in &self.new_facets {
            let (f1, s) = (f1 as usize, s as usize);
            // The horizon ridge's vertices as `vertex << 8 | slot` (the apex slot skipped,
            // branch-free), sorted by an odd-even transposition network.
            let base = ib + f1 * int_stride(D);
            let fv: [u32; D] = int[base..base + D].try_into().expect("D vertex slots");
            let mut r = [0u64; D];
            let mut c = 0;
            for (slot, &x) in fv.iter().enumerate() {
                r[c] = ((x as u64) << 8) | slot as u64;
                c += usize::from(slot != s);
            }
            for round in 0..per {
                let mut j = round & 1;
                while j + 1 < per {
                    let (a, b) = (r[j], r[j + 1]);
                    r[j] = a.min(b);
                    r[j + 1] = a.max(b);
                    j += 2;
                }
            }
            // key(skip) = the sorted vertices but r[skip], from prefix and suffix packings.
            let mut prefix = [0u64; D];
            let mut suffix = [0u64; D];
            for j in 1..per {
                prefix[j] = (prefix[j - 1] << bits) | (r[j - 1] >> 8);
            }
            for j in (0..per - 1).rev() {
                suffix[j] =
                    suffix[j + 1] | ((r[j + 1] >> 8) << (bits * (per as u32 - 2 - j as u32)));
            }
            for skip in 0..per {
                // For skip = 0 the shift can reach 64, but then the prefix is 0.
                let key = prefix[skip].wrapping_shl(bits * (per - 1 - skip) as u32) | suffix[skip];
                let code = ((f1 as u32) << 3) | (r[skip] & 0xff) as u32;
                match meet_ridge::<D>(table, shift, gen, key, code, int, ib) {
                    Some(true) => matched += 1,
                    Some(false) => {}
                    None => bad = true,
                }
            }
        }
        !bad && 2 * matched == lookups
    }

    /// The quickhull loop: while some facet of `stack` has outside points, take its farthest
    /// point, remove the facets it sees and cone the horizon to it. An apex whose step is
    /// rejected is deferred. When the loop runs dry, the deferred and the coplanar points
    /// (dropped within the tolerance of a facet, which later steps may have left outside) are
    /// checked against every facet and those above one queued again; after [`MAX_RECHECKS`]
    /// such rounds, or [`MAX_DEFER_ROUNDS`] with a deferred point still outside, the build
    /// fails with [`HullError::Topology`] (never a hull that leaves a point outside).
    pub(super) fn process<const D: usize>(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        tol: f64,
        mut stack: Vec<u32>,
    ) -> Result<(), HullError> {
        self.deferred.clear();
        let (mut rounds, mut defer_rounds) = (0, 0);
        loop {
            while let Some(f0) = stack.pop() {
                let f0 = f0 as usize;
                if !self.alive(f0) || self.outside[f0].is_empty() {
                    continue;
                }
                let apex = self.farthest_outside::<D>(pts, f0);
                match self.cone_apex::<D>(pts, interior, tol, f0, apex)? {
                    Step::Coned => {
                        let visible = std::mem::take(&mut self.visible);
                        for &v in &visible {
                            self.kill(v as usize, |i| i as usize == apex);
                        }
                        self.check_size()?;
                        self.visible = visible;
                        self.assign_orphans::<D>(pts, tol);
                        for &(nf, _, _) in &self.new_facets {
                            if !self.outside[nf as usize].is_empty() {
                                stack.push(nf);
                            }
                        }
                    }
                    Step::Rejected => {
                        self.outside[f0].retain(|&i| i as usize != apex);
                        self.deferred.push(apex as u32);
                        stack.push(f0 as u32);
                    }
                }
            }
            if self.deferred.is_empty() && self.coplanar.is_empty() {
                return Ok(());
            }
            // Offer the deferred and coplanar points to the hull as it is now.
            let had_deferred = !self.deferred.is_empty();
            let mut again = std::mem::take(&mut self.deferred);
            let mut coplanar = std::mem::take(&mut self.coplanar);
            let first_coplanar = again.len();
            again.append(&mut coplanar);
            again[first_coplanar..].sort_unstable();
            let mut keep = Vec::new();
            let mut prev = u32::MAX;
            for (k, &i) in again.iter().enumerate() {
                if k >= first_coplanar && i == prev {
                    continue;
                }
                prev = i;
                let above = (0..self.slots())
                    .find(|&f| self.alive(f) && self.dist_d::<D>(pts, f, i as usize) > tol);
                match above {
                    Some(f) => {
                        self.outside[f].push(i);
                        stack.push(f as u32);
                    }
                    // Still coplanar (or inside): later steps could move the hull again.
                    None if k >= first_coplanar => keep.push(i),
                    None => {}
                }
            }
            if stack.is_empty() {
                self.coplanar.clear();
                return Ok(());
            }
            self.coplanar = keep;
            rounds += 1;
            defer_rounds += usize::from(had_deferred);
            if rounds > MAX_RECHECKS || defer_rounds > MAX_DEFER_ROUNDS {
                self.coplanar.clear();
                return Err(topology(
                    "no convex cone for a point outside the hull (round-off near coplanar facets)",
                ));
            }
        }
    }

    /// [`HullError::FacetLimit`] when more facets are alive than allowed.
    pub(super) fn check_size(&self) -> Result<(), HullError> {
        if self.alive > self.max_facets {
            return Err(HullError::FacetLimit {
                limit: self.max_facets,
            });
        }
        Ok(())
    }

    /// The outside point of facet `f` farthest above it (its first one if all tie).
    pub(super) fn farthest_outside<const D: usize>(&self, pts: &[f64], f: usize) -> usize {
        let mut apex = self.outside[f].first().map_or(0, |&i| i as usize);
        let mut far = f64::NEG_INFINITY;
        for &i in &self.outside[f] {
            let h = self.dist_d::<D>(pts, f, i as usize);
            if h > far {
                far = h;
                apex = i as usize;
            }
        }
        apex
    }

    /// Runtime-dimension [`Self::process`].
    pub(super) fn process_dyn(
        &mut self,
        pts: &[f64],
        interior: &[f64],
        tol: f64,
        stack: Vec<u32>,
    ) -> Result<(), HullError> {
        match self.dim {
            2 => self.process::<2>(pts, interior, tol, stack),
            3 => self.process::<3>(pts, interior, tol, stack),
            4 => self.process::<4>(pts, interior, tol, stack),
            5 => self.process::<5>(pts, interior, tol, stack),
            6 => self.process::<6>(pts, interior, tol, stack),
            7 => self.process::<7>(pts, interior, tol, stack),
            _ => self.process::<8>(pts, interior, tol, stack),
        }
    }

    /// Runtime-dimension [`Self::push_facet`] without a hint.
    pub(super) fn push_facet_dyn(&mut self, pts: &[f64], interior: &[f64], verts: &[u32]) -> u32 {
        fn go<const D: usize>(a: &mut Arena, pts: &[f64], interior: &[f64], verts: &[u32]) -> u32 {
            let v: [u32; D] = verts.try_into().expect("D vertices");
            a.push_facet::<D>(pts, interior, &v, None)
        }
        match self.dim {
            2 => go::<2>(self, pts, interior, verts),
            3 => go::<3>(self, pts, interior, verts),
            4 => go::<4>(self, pts, interior, verts),
            5 => go::<5>(self, pts, interior, verts),
            6 => go::<6>(self, pts, interior, verts),
            7 => go::<7>(self, pts, interior, verts),
            _ => go::<8>(self, pts, interior, verts),
        }
    }

    /// Sets neighbour `slot` of facet `f` (runtime dimension).
    pub(super) fn link(&mut self, f: usize, slot: usize, g: u32) {
        let d = self.dim;
        self.int[self.ib + f * int_stride(d) + d + slot] = g;
    }

    /// Alive facet slots, ascending.
    pub(super) fn alive_facets(&self) -> Vec<u32> {
        (0..self.slots())
            .filter(|&f| self.alive(f))
            .map(|f| f as u32)
            .collect()
    }

    /// The number of alive facets.
    pub(super) fn alive_count(&self) -> usize {
        debug_assert_eq!(
            self.alive,
            (0..self.slots()).filter(|&f| self.alive(f)).count()
        );
        self.alive
    }

    /// Compacts the store in place: alive facets keep their order and get indices
    /// `0..alive_count()`, neighbours are renumbered, outside sets must be empty.
    pub(super) fn compact_in_place(&mut self) {
        let d = self.dim;
        let (si, sr) = (int_stride(d), real_stride(d));
        let n = self.slots();
        let mut map = vec![NONE; n];
        let mut next = 0usize;
        for (f, m) in map.iter_mut().enumerate() {
            if self.alive(f) {
                *m = next as u32;
                next += 1;
            }
        }
        let mut w = 0usize;
        for f in 0..n {
            if map[f] == NONE {
                continue;
            }
            if w != f {
                let ib = self.ib;
                self.int
                    .copy_within(ib + f * si..ib + (f + 1) * si, ib + w * si);
                let rb = self.rb;
                self.real
                    .copy_within(rb + f * sr..rb + (f + 1) * sr, rb + w * sr);
                self.outside.swap(w, f);
                self.marks[w] = self.marks[f];
                self.live[w] = true;
            }
            for slot in 0..d {
                let g = self.int[self.ib + w * si + d + slot];
                self.int[self.ib + w * si + d + slot] = map[g as usize];
            }
            w += 1;
        }
        self.int.truncate(self.ib + next * si);
        self.real.truncate(self.rb + next * sr);
        self.marks.truncate(next);
        self.live.truncate(next);
        self.free.clear();
    }
}
