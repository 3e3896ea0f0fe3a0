//! A thin builder around `clarabel` for the linear-objective conic programs of this crate.
//!
//! Clarabel solves `min q^T x  s.t.  A x + s = b, s in K`. Constraints are written here in the
//! readable form `s = b + C x in K` (so `A = -C`): `ConeProgram::coef` adds to `C`,
//! `ConeProgram::constant` sets `b`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use serde::Serialize;

use crate::GraspError;

/// Interior-point settings shared by every analysis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SolverOptions {
    /// Iteration limit (hitting it is reported as undecided).
    pub max_iter: u32,
    /// Feasibility and relative/absolute duality-gap tolerance.
    pub tolerance: f64,
    /// Clarabel's iterative refinement of each KKT solve. Off by default: the programs here are
    /// small and pre-scaled, and refinement costs about 30 % of the solve time; turn it on if
    /// ill-conditioned grasps come back undecided.
    pub iterative_refinement: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            max_iter: 100,
            tolerance: 1e-8,
            iterative_refinement: false,
        }
    }
}

impl SolverOptions {
    pub(crate) fn validate(&self) -> Result<(), GraspError> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1e-2) {
            return Err(GraspError::invalid(
                "solver.tolerance",
                format!("must be in (0, 1e-2), got {}", self.tolerance),
            ));
        }
        if self.max_iter == 0 {
            return Err(GraspError::invalid("solver.max_iter", "must be > 0"));
        }
        Ok(())
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Zero,
    Nonneg,
    Soc,
}

/// Why the conic solver stopped without a certified answer (clarabel's status).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverIssue {
    /// Solved only to reduced accuracy.
    AlmostSolved,
    /// Infeasible only to reduced accuracy.
    AlmostInfeasible,
    /// The program was found (nearly) unbounded (dual infeasible).
    Unbounded,
    /// The iteration limit ([`SolverOptions::max_iter`]) was reached.
    MaxIterations,
    /// The time limit was reached.
    MaxTime,
    /// A numerical error (e.g. a failed factorisation).
    NumericalError,
    /// The iterates stopped making progress.
    InsufficientProgress,
    /// Any other status.
    Other,
}

impl std::fmt::Display for SolverIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SolverIssue::AlmostSolved => "the solver reached only reduced accuracy",
            SolverIssue::AlmostInfeasible => {
                "the solver found the program infeasible only to reduced accuracy"
            }
            SolverIssue::Unbounded => "the solver found the program unbounded",
            SolverIssue::MaxIterations => "the solver hit its iteration limit",
            SolverIssue::MaxTime => "the solver hit its time limit",
            SolverIssue::NumericalError => "the solver failed numerically",
            SolverIssue::InsufficientProgress => "the solver stopped making progress",
            SolverIssue::Other => "the solver stopped without an answer",
        })
    }
}

/// What the solver concluded.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Outcome {
    /// Solved to full accuracy.
    Solved,
    /// Certified primal infeasible.
    Infeasible,
    /// Anything else (reduced accuracy, iteration limit, numerical trouble ...).
    Undecided(SolverIssue),
}

pub(crate) struct Solution {
    pub outcome: Outcome,
    pub x: Vec<f64>,
    pub objective: f64,
    pub iterations: u32,
}

/// A conic program under construction.
pub(crate) struct ConeProgram {
    n: usize,
    pub q: Vec<f64>,
    entries: Vec<(usize, usize, f64)>, // (col, row, value of A = -C)
    b: Vec<f64>,
    blocks: Vec<(Kind, usize)>,
}

impl ConeProgram {
    pub fn new(n: usize) -> Self {
        ConeProgram {
            n,
            q: vec![0.0; n],
            entries: Vec::with_capacity(8 * n),
            b: Vec::with_capacity(2 * n),
            blocks: Vec::new(),
        }
    }

    fn push(&mut self, kind: Kind, k: usize) -> usize {
        let first = self.b.len();
        self.b.resize(first + k, 0.0);
        match self.blocks.last_mut() {
            Some((last, dim)) if *last == kind && kind != Kind::Soc => *dim += k,
            _ => self.blocks.push((kind, k)),
        }
        first
    }

    /// `k` rows with `s = 0`; returns the first row index.
    pub fn zero_rows(&mut self, k: usize) -> usize {
        self.push(Kind::Zero, k)
    }

    /// `k` rows with `s >= 0`.
    pub fn nonneg_rows(&mut self, k: usize) -> usize {
        self.push(Kind::Nonneg, k)
    }

    /// One second-order cone of dimension `k`: `s_0 >= ||s_1..k||`.
    pub fn soc(&mut self, k: usize) -> usize {
        self.push(Kind::Soc, k)
    }

    /// `s_row += c * x_col`.
    pub fn coef(&mut self, row: usize, col: usize, c: f64) {
        if c != 0.0 {
            self.entries.push((col, row, -c));
        }
    }

    /// `s_row`'s constant term.
    pub fn constant(&mut self, row: usize, c: f64) {
        self.b[row] = c;
    }

    pub fn solve(mut self, opts: &SolverOptions) -> Result<Solution, GraspError> {
        let m = self.b.len();
        let n = self.n;
        // CSC by sorting (col, row); merge duplicates.
        self.entries.sort_unstable_by_key(|e| (e.0, e.1));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(self.entries.len());
        let mut nzval: Vec<f64> = Vec::with_capacity(self.entries.len());
        let mut last: Option<(usize, usize)> = None;
        for &(c, r, v) in &self.entries {
            if last == Some((c, r)) {
                *nzval.last_mut().expect("entry exists") += v;
                continue;
            }
            last = Some((c, r));
            rowval.push(r);
            nzval.push(v);
            colptr[c + 1] += 1;
        }
        for j in 0..n {
            colptr[j + 1] += colptr[j];
        }
        let key = ProgramShape {
            m,
            n,
            colptr,
            rowval,
            blocks: self.blocks,
            settings: *opts,
            equilibrate: coefficient_spread(&nzval) > EQUILIBRATE_ABOVE_SPREAD,
        };
        if !key.reusable() {
            let mut solver = new_solver(&key, nzval, &self.q, &self.b)?;
            solver.solve();
            return Ok(read_solution(&solver.solution));
        }
        SOLVERS.with_borrow_mut(|cache| -> Result<Solution, GraspError> {
            let solver = cache.solver_for(key, nzval, &self.q, &self.b)?;
            solver.solve();
            Ok(read_solution(&solver.solution))
        })
    }
}

/// What fixes a program's solver setup: its dimensions, the sparsity pattern of `A`, the cones
/// and the settings. Two programs of the same shape differ only in the values of `A`, `b` and
/// `q`, which clarabel can overwrite in a solver built for the first (its data updates).
#[derive(PartialEq)]
struct ProgramShape {
    m: usize,
    n: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    blocks: Vec<(Kind, usize)>,
    settings: SolverOptions,
    /// Whether clarabel equilibrates the data (see [`EQUILIBRATE_ABOVE_SPREAD`]).
    equilibrate: bool,
}

/// Programs whose constraint coefficients spread over more than this ratio (largest to
/// smallest magnitude) are equilibrated by clarabel. The analyses' programs are pre-scaled
/// (normalised grasp-matrix columns, forces in N, friction and capacity ratios of order 1),
/// and for them equilibration costs about 6 % of a solve and saves no iteration; an absurd
/// input (a friction coefficient of 1e10) needs it to converge at all.
const EQUILIBRATE_ABOVE_SPREAD: f64 = 1e4;

/// Coefficients below this are round-off of the pre-scaled data (a rotated grasp matrix's
/// zeros come out as 1e-17) and do not count in [`coefficient_spread`].
const NEGLIGIBLE_COEFFICIENT: f64 = 1e-12;

/// Largest over smallest magnitude of the values, counting as zero those below
/// [`NEGLIGIBLE_COEFFICIENT`] (1 for no such value).
fn coefficient_spread(values: &[f64]) -> f64 {
    let (lo, hi) = values
        .iter()
        .map(|v| v.abs())
        .filter(|&v| v > NEGLIGIBLE_COEFFICIENT)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if hi > 0.0 {
        hi / lo
    } else {
        1.0
    }
}

/// The solvers of the last few program shapes solved on this thread, most recent first.
///
/// Building a clarabel solver (checks, the KKT pattern, its AMD ordering and symbolic
/// factorisation) costs about a fifth of a small program's solve, and the analyses solve
/// programs of the same shape over and over (one closure test per candidate of a gesture, the
/// bisection of the minimum friction). A solver of the same shape is reused with its data
/// overwritten; the interior-point iterations restart from clarabel's default start, so the
/// answer is the one a fresh solver gives (a test checks that bit for bit).
struct SolverCache {
    entries: Vec<(ProgramShape, DefaultSolver<f64>)>,
}

impl ProgramShape {
    /// Whether a solver of this shape may be reused: not when it is large (a thread does not
    /// keep a big solver around; its setup is a small part of its solve) nor when clarabel
    /// equilibrates it (its data updates keep the first program's scaling, so a reused solver
    /// would iterate on differently scaled data and not give a fresh solver's answer).
    fn reusable(&self) -> bool {
        !self.equilibrate && self.n <= MAX_CACHED_VARIABLES
    }
}

/// Shapes kept per thread.
const CACHED_SHAPES: usize = 8;

/// Programs with more variables than this (hundreds of contacts) get a solver of their own that
/// is dropped after the solve, so a thread never keeps a large one.
const MAX_CACHED_VARIABLES: usize = 2000;

thread_local! {
    static SOLVERS: std::cell::RefCell<SolverCache> =
        const { std::cell::RefCell::new(SolverCache { entries: Vec::new() }) };
}

#[cfg(test)]
thread_local! {
    /// Solves on this thread that reused a cached solver.
    static REUSED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Drops this thread's cached solvers (tests: the next solve builds a fresh one).
#[cfg(test)]
pub(crate) fn forget_solvers() {
    SOLVERS.with_borrow_mut(|c| c.entries.clear());
}

/// Solves on this thread so far that reused a cached solver.
#[cfg(test)]
pub(crate) fn reused_solves() -> usize {
    REUSED.get()
}

impl SolverCache {
    /// A solver for the reusable `shape` holding the data `nzval` (of `A`, in the shape's
    /// pattern), `q` and `b`: a cached one with its data overwritten, else a new one (cached in
    /// place of the least recently used).
    #[allow(clippy::ptr_arg)] // clarabel's data updates take sized data (`Vec`)
    fn solver_for(
        &mut self,
        shape: ProgramShape,
        nzval: Vec<f64>,
        q: &Vec<f64>,
        b: &Vec<f64>,
    ) -> Result<&mut DefaultSolver<f64>, GraspError> {
        if let Some(k) = self.entries.iter().position(|(s, _)| *s == shape) {
            #[cfg(test)]
            REUSED.set(REUSED.get() + 1);
            let entry = self.entries.remove(k);
            self.entries.insert(0, entry);
            let solver = &mut self.entries[0].1;
            let updated = solver
                .update_A(&nzval)
                .and_then(|()| solver.update_q(q))
                .and_then(|()| solver.update_b(b));
            match updated {
                Ok(()) => return Ok(&mut self.entries[0].1),
                // Not expected with presolve off; fall back to a new solver.
                Err(_) => {
                    self.entries.remove(0);
                }
            }
        }
        let solver = new_solver(&shape, nzval, q, b)?;
        self.entries.truncate(CACHED_SHAPES - 1);
        self.entries.insert(0, (shape, solver));
        Ok(&mut self.entries[0].1)
    }
}

/// A new clarabel solver for `shape` holding the data `nzval` (of `A`), `q` and `b`.
fn new_solver(
    shape: &ProgramShape,
    nzval: Vec<f64>,
    q: &[f64],
    b: &[f64],
) -> Result<DefaultSolver<f64>, GraspError> {
    let a = CscMatrix::new(
        shape.m,
        shape.n,
        shape.colptr.clone(),
        shape.rowval.clone(),
        nzval,
    );
    let p = CscMatrix::zeros((shape.n, shape.n));
    let cones: Vec<SupportedConeT<f64>> = shape
        .blocks
        .iter()
        .map(|&(k, d)| match k {
            Kind::Zero => SupportedConeT::ZeroConeT(d),
            Kind::Nonneg => SupportedConeT::NonnegativeConeT(d),
            Kind::Soc => SupportedConeT::SecondOrderConeT(d),
        })
        .collect();
    let opts = &shape.settings;
    let settings = DefaultSettings {
        verbose: false,
        max_iter: opts.max_iter,
        tol_feas: opts.tolerance,
        tol_gap_abs: opts.tolerance,
        tol_gap_rel: opts.tolerance,
        iterative_refinement_enable: opts.iterative_refinement,
        presolve_enable: false,
        equilibrate_enable: shape.equilibrate,
        ..DefaultSettings::default()
    };
    DefaultSolver::new(&p, q, &a, b, &cones, settings)
        .map_err(|e| GraspError::SolverSetup(e.to_string()))
}

fn read_solution(sol: &clarabel::solver::DefaultSolution<f64>) -> Solution {
    let outcome = match sol.status {
        SolverStatus::Solved => Outcome::Solved,
        SolverStatus::PrimalInfeasible => Outcome::Infeasible,
        SolverStatus::AlmostSolved => Outcome::Undecided(SolverIssue::AlmostSolved),
        SolverStatus::AlmostPrimalInfeasible => Outcome::Undecided(SolverIssue::AlmostInfeasible),
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            Outcome::Undecided(SolverIssue::Unbounded)
        }
        SolverStatus::MaxIterations => Outcome::Undecided(SolverIssue::MaxIterations),
        SolverStatus::MaxTime => Outcome::Undecided(SolverIssue::MaxTime),
        SolverStatus::NumericalError => Outcome::Undecided(SolverIssue::NumericalError),
        SolverStatus::InsufficientProgress => Outcome::Undecided(SolverIssue::InsufficientProgress),
        _ => Outcome::Undecided(SolverIssue::Other),
    };
    Solution {
        outcome,
        x: sol.x.clone(),
        objective: sol.obj_val,
        iterations: sol.iterations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{force_closure, minimum_friction, ForceClosureOptions, MinFrictionOptions};
    use nalgebra::{Point3, Vector3};
    use orchard_contact::{Contact, ContactModel};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Random grasps of `n` contacts on a 30 mm sphere, normals through its centre, all within
    /// `spread` rad of one direction (small spreads are not force closure).
    fn grasps(model: ContactModel, n: usize, count: usize) -> Vec<Vec<Contact>> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        (0..count)
            .map(|k| {
                let spread = if k % 3 == 2 {
                    0.8
                } else {
                    std::f64::consts::PI
                };
                (0..n)
                    .map(|_| {
                        let c: f64 = 1.0 - rng.random_range(0.0..1.0) * (1.0 - spread.cos());
                        let s = (1.0 - c * c).sqrt();
                        let a = rng.random_range(0.0..std::f64::consts::TAU);
                        let d = Vector3::new(s * a.cos(), s * a.sin(), c);
                        Contact::new(Point3::from(d * 0.015), -d, model).unwrap()
                    })
                    .collect()
            })
            .collect()
    }

    /// Everything a closure test and a minimum-friction search report, floats as bits.
    fn answers(g: &[Contact]) -> (String, Option<u64>, Vec<u64>, u32, String) {
        let r = force_closure(g, Point3::origin(), &ForceClosureOptions::default()).unwrap();
        let mf = minimum_friction(g, Point3::origin(), &MinFrictionOptions::default()).unwrap();
        (
            format!("{:?}", r.status),
            r.internal_force_margin.map(f64::to_bits),
            r.internal_force
                .unwrap_or_default()
                .into_iter()
                .map(f64::to_bits)
                .collect(),
            r.iterations,
            format!("{mf:?}"),
        )
    }

    #[test]
    fn a_reused_solver_gives_the_answers_of_a_fresh_one_bit_for_bit() {
        let models = [
            ContactModel::Soft {
                mu: 0.4,
                e_n: 0.002,
            },
            ContactModel::Patch {
                mu: 0.5,
                e_n: 0.0015,
                a: 0.004,
                rolling_factor: 0.8,
            },
        ];
        let mut all = Vec::new();
        for m in models {
            all.extend(grasps(m, 4, 9));
        }
        let fresh: Vec<_> = all
            .iter()
            .map(|g| {
                forget_solvers();
                answers(g)
            })
            .collect();
        assert!(
            fresh.iter().any(|a| a.0 == "ForceClosure")
                && fresh.iter().any(|a| a.0.starts_with("NotForceClosure")),
            "the set mixes closing and non-closing grasps: {:?}",
            fresh.iter().map(|a| &a.0).collect::<Vec<_>>()
        );
        forget_solvers();
        let before = reused_solves();
        let reused: Vec<_> = all.iter().map(|g| answers(g)).collect();
        assert!(
            reused_solves() - before >= all.len(),
            "the second pass reused cached solvers ({} reuses)",
            reused_solves() - before
        );
        for (k, (a, b)) in fresh.iter().zip(&reused).enumerate() {
            assert_eq!(a, b, "grasp {k}");
        }
    }
}
