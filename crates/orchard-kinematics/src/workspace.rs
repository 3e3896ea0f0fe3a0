//! Fingertip workspaces (paper section 3.3, Figure 7): sampled point clouds of every fingertip in
//! the hand frame H, their voxel volumes and overlaps, and CSV/PLY export.
//!
//! # Sampling
//! Each finger is sampled in the space of the actuators that drive the joints on its path from H
//! to its tip (palm joints included), not in joint space, so that a coupling is honoured: the
//! orchard hand's index and ring swing share one motor (docs/paper-notes.md, "lateral swing range"), and a
//! sample of the index finger sets the swing motor, which then sets the index swing angle through
//! `q = ratio * u + offset` ([`orchard_model::Coupling`]). Each actuator is sampled over its
//! *feasible interval*: its own limits intersected with the pre-image of the limits of every
//! joint it drives anywhere in the hand (a motor stops when any joint it drives reaches a limit).
//! The sampled set is therefore exactly the set of actuator positions that keep every joint in
//! its limits. Two schemes, both deterministic (same model and options, same cloud, whatever the
//! thread count):
//! - [`Sampling::Halton`]: the first `samples_per_finger` points of the Halton sequence (bases 2,
//!   3, 5, ... one per actuator) scaled to the actuator box: quasi-random, fills the box evenly at
//!   any sample count;
//! - [`Sampling::Grid`]: a full tensor grid with `grid_steps` positions per actuator, both limits
//!   included (`grid_steps^k` samples for k actuators; an actuator whose interval has zero width
//!   gets one step).
//!
//! Samples are evaluated in parallel (rayon) in fixed-size chunks with the position-only
//! [`crate::FingerChain`] evaluator.
//!
//! # Volume estimator
//! See [`VoxelSet`] and [`Workspaces::volumes`]: the volume is the number of occupied voxels of a
//! grid anchored at the origin of H times the voxel volume.

mod export;
mod sequence;
mod volume;

pub use export::{role_colour, PlyFormat};
pub use sequence::MAX_HALTON_DIM;
pub use volume::{FingerVolume, OverlapVolume, VolumeReport, VoxelSet, DEFAULT_RESOLUTION_M};

use nalgebra::Point3;
use orchard_model::{ActuatorId, FingerRole, HandModel, JointKind};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::{FingerChain, KinematicsError};
use sequence::{Grid, Halton};

/// Samples evaluated per parallel task (also the progress-report granularity).
const CHUNK: usize = 8192;

/// Largest number of samples per finger accepted (24 bytes each: 2.4 GB at the limit).
pub const MAX_SAMPLES_PER_FINGER: u64 = 100_000_000;

/// How each finger's actuator box is sampled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "scheme", rename_all = "snake_case")]
pub enum Sampling {
    /// The first `samples_per_finger` Halton points (index 0, the box's lower corner, included).
    Halton { samples_per_finger: u64 },
    /// A full grid with `grid_steps` (>= 2) positions per actuator, both limits included.
    Grid { grid_steps: u32 },
}

/// Options of [`sample_workspaces`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceOptions {
    pub sampling: Sampling,
    /// Sample only these fingers (by name); `None` samples every finger of the model.
    #[serde(default)]
    pub fingers: Option<Vec<String>>,
}

impl Default for WorkspaceOptions {
    /// Halton sampling, 1 000 000 samples per finger: the 2 mm voxel volumes of the orchard
    /// hand's four-actuator fingers are then within about 5 % of their converged values (see
    /// [`VoxelSet`] for the sampling density a volume needs).
    fn default() -> Self {
        Self {
            sampling: Sampling::Halton {
                samples_per_finger: 1_000_000,
            },
            fingers: None,
        }
    }
}

/// Bad input to the workspace functions.
#[derive(Debug, Error)]
pub enum WorkspaceError {
    /// An option is out of range.
    #[error("workspace options: {field}: {message}")]
    InvalidOptions { field: String, message: String },
    /// A finger named in the options does not exist.
    #[error("workspace options: fingers: unknown finger '{0}'")]
    UnknownFinger(String),
    /// The model has no finger to sample.
    #[error("model '{0}' has no fingers")]
    NoFingers(String),
    /// An actuator's feasible interval (its limits intersected with its joints' limits) is
    /// empty or unbounded.
    #[error("finger '{finger}': actuator '{actuator}': {message}")]
    ActuatorRange {
        finger: String,
        actuator: String,
        message: String,
    },
    /// A point is not finite or lies outside the voxel grid's index range.
    #[error("voxelising finger '{finger}': {message}")]
    Voxel { finger: String, message: String },
    /// The finger's chain could not be compiled.
    #[error("finger '{finger}': {source}")]
    Kinematics {
        finger: String,
        source: KinematicsError,
    },
    /// Writing a file failed.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

/// One finger's sampled fingertip workspace.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingerWorkspace {
    /// The finger's name in the model.
    pub finger: String,
    pub role: FingerRole,
    /// The actuators that were sampled (those driving the joints from H to the tip).
    pub actuators: Vec<ActuatorId>,
    /// The sampled interval `[lower, upper]` of each entry of `actuators` (actuator units).
    pub actuator_ranges: Vec<[f64; 2]>,
    /// Fingertip positions in H, m, one per sample in sampling order.
    pub points_h: Vec<Point3<f64>>,
}

/// The sampled fingertip workspaces of a hand, in the model's finger order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Workspaces {
    pub model_name: String,
    pub sampling: Sampling,
    pub fingers: Vec<FingerWorkspace>,
}

impl Workspaces {
    /// The first finger with `role`.
    pub fn finger(&self, role: FingerRole) -> Option<&FingerWorkspace> {
        self.fingers.iter().find(|f| f.role == role)
    }
    /// A finger by name.
    pub fn finger_by_name(&self, name: &str) -> Option<&FingerWorkspace> {
        self.fingers.iter().find(|f| f.finger == name)
    }
    /// Total number of samples over all fingers.
    pub fn sample_count(&self) -> u64 {
        self.fingers.iter().map(|f| f.points_h.len() as u64).sum()
    }
}

/// The sampling interval of an actuator: its feasible range
/// ([`orchard_model::feasible_actuator_range`]), and where that is unbounded (continuous
/// joints) one turn of the fastest driven joint (`2 pi / max |ratio|`, centred on the offset's
/// pre-image), which covers every angle.
fn actuator_interval(
    model: &HandModel,
    finger: &str,
    a: ActuatorId,
) -> Result<[f64; 2], WorkspaceError> {
    let act = &model.actuators()[a.0];
    let err = |message: String| WorkspaceError::ActuatorRange {
        finger: finger.to_string(),
        actuator: act.name.clone(),
        message,
    };
    let range = orchard_model::feasible_actuator_range(model, a).map_err(|e| err(e.to_string()))?;
    let (mut lo, mut hi) = (range.lower, range.upper);
    // A sampling window for unbounded (continuous) ranges: one turn of the fastest driven joint.
    let mut all_rotary = true;
    let mut max_ratio: f64 = 0.0;
    let mut centre = 0.0;
    for dof in model.coupling().dofs_of(a) {
        let joint = model.dof_joint(dof);
        let drive = model.coupling().drives[dof.0];
        all_rotary &= matches!(
            joint.kind,
            JointKind::Revolute { .. } | JointKind::Continuous { .. }
        );
        if drive.ratio.abs() > max_ratio {
            max_ratio = drive.ratio.abs();
            centre = -drive.offset / drive.ratio;
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        if !all_rotary || max_ratio == 0.0 {
            return Err(err(format!(
                "feasible range [{lo}, {hi}] is unbounded; give the actuator or its joints finite limits"
            )));
        }
        let half = std::f64::consts::PI / max_ratio;
        if !lo.is_finite() {
            lo = if hi.is_finite() {
                hi - 2.0 * half
            } else {
                centre - half
            };
        }
        if !hi.is_finite() {
            hi = lo + 2.0 * half;
        }
    }
    Ok([lo, hi])
}

/// How entry `k` of a chain configuration follows from the finger's actuator samples:
/// `q_chain[k] = ratio * u[slot] + offset` (the model's coupling, restricted to the chain).
#[derive(Clone, Copy, Debug)]
struct ChainDrive {
    slot: usize,
    ratio: f64,
    offset: f64,
}

/// What is needed to sample one finger.
struct FingerPlan {
    index: usize,
    chain: FingerChain,
    /// The distinct actuators driving the chain, in order of first use from the root.
    actuators: Vec<ActuatorId>,
    drives: Vec<ChainDrive>,
    ranges: Vec<[f64; 2]>,
    /// Grid steps per actuator (grid scheme only).
    steps: Vec<u64>,
    samples: u64,
}

fn plan(model: &HandModel, options: &WorkspaceOptions) -> Result<Vec<FingerPlan>, WorkspaceError> {
    if model.fingers().is_empty() {
        return Err(WorkspaceError::NoFingers(model.name().to_string()));
    }
    let indices: Vec<usize> = match &options.fingers {
        None => (0..model.fingers().len()).collect(),
        Some(names) => {
            if names.is_empty() {
                return Err(WorkspaceError::InvalidOptions {
                    field: "fingers".into(),
                    message: "the list is empty (omit it to sample every finger)".into(),
                });
            }
            names
                .iter()
                .map(|n| {
                    model
                        .fingers()
                        .iter()
                        .position(|f| &f.name == n)
                        .ok_or_else(|| WorkspaceError::UnknownFinger(n.clone()))
                })
                .collect::<Result<_, _>>()?
        }
    };
    let mut plans = Vec::with_capacity(indices.len());
    for index in indices {
        let finger = &model.fingers()[index];
        let chain = FingerChain::for_finger(model, finger).map_err(|source| {
            WorkspaceError::Kinematics {
                finger: finger.name.clone(),
                source,
            }
        })?;
        let mut actuators: Vec<ActuatorId> = Vec::new();
        let drives = chain
            .dofs()
            .iter()
            .map(|d| {
                let drive = model.coupling().drives[d.0];
                let slot = match actuators.iter().position(|&a| a == drive.actuator) {
                    Some(s) => s,
                    None => {
                        actuators.push(drive.actuator);
                        actuators.len() - 1
                    }
                };
                ChainDrive {
                    slot,
                    ratio: drive.ratio,
                    offset: drive.offset,
                }
            })
            .collect();
        let ranges = actuators
            .iter()
            .map(|&a| actuator_interval(model, &finger.name, a))
            .collect::<Result<Vec<_>, _>>()?;
        let dim = actuators.len();
        let (samples, steps) = match options.sampling {
            Sampling::Halton { samples_per_finger } => {
                if samples_per_finger == 0 || samples_per_finger > MAX_SAMPLES_PER_FINGER {
                    return Err(WorkspaceError::InvalidOptions {
                        field: "samples_per_finger".into(),
                        message: format!(
                            "must be in 1..={MAX_SAMPLES_PER_FINGER}, got {samples_per_finger}"
                        ),
                    });
                }
                if dim > MAX_HALTON_DIM {
                    return Err(WorkspaceError::InvalidOptions {
                        field: "sampling".into(),
                        message: format!(
                            "finger '{}' has {dim} actuators; Halton sampling supports at most {MAX_HALTON_DIM}, use the grid",
                            finger.name
                        ),
                    });
                }
                (samples_per_finger, Vec::new())
            }
            Sampling::Grid { grid_steps } => {
                if grid_steps < 2 {
                    return Err(WorkspaceError::InvalidOptions {
                        field: "grid_steps".into(),
                        message: format!("must be at least 2 (both limits), got {grid_steps}"),
                    });
                }
                let steps: Vec<u64> = ranges
                    .iter()
                    .map(|r| {
                        if r[1] > r[0] {
                            u64::from(grid_steps)
                        } else {
                            1
                        }
                    })
                    .collect();
                let total = steps
                    .iter()
                    .try_fold(1u64, |acc, &s| acc.checked_mul(s))
                    .filter(|&t| t <= MAX_SAMPLES_PER_FINGER)
                    .ok_or_else(|| WorkspaceError::InvalidOptions {
                        field: "grid_steps".into(),
                        message: format!(
                            "{grid_steps}^{dim} samples for finger '{}' exceed {MAX_SAMPLES_PER_FINGER}",
                            finger.name
                        ),
                    })?;
                (total, steps)
            }
        };
        plans.push(FingerPlan {
            index,
            chain,
            actuators,
            drives,
            ranges,
            steps,
            samples,
        });
    }
    Ok(plans)
}

/// The number of samples [`sample_workspaces`] will evaluate (for a progress bar), after
/// checking the options.
pub fn planned_sample_count(
    model: &HandModel,
    options: &WorkspaceOptions,
) -> Result<u64, WorkspaceError> {
    Ok(plan(model, options)?.iter().map(|p| p.samples).sum())
}

/// Samples the fingertip workspace of every finger (or of `options.fingers`).
///
/// `progress` is called, from worker threads, with the number of samples just finished (an
/// increment; the increments add up to [`planned_sample_count`]). Pass `&|_| {}` to ignore it.
///
/// Errors: bad options, unknown finger names, an actuator whose feasible interval is empty or
/// unbounded (see the module docs).
pub fn sample_workspaces(
    model: &HandModel,
    options: &WorkspaceOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Workspaces, WorkspaceError> {
    let plans = plan(model, options)?;
    let fingers = plans
        .iter()
        .map(|p| {
            let finger = &model.fingers()[p.index];
            FingerWorkspace {
                finger: finger.name.clone(),
                role: finger.role,
                actuators: p.actuators.clone(),
                actuator_ranges: p.ranges.clone(),
                points_h: sample_finger(p, &options.sampling, progress),
            }
        })
        .collect();
    Ok(Workspaces {
        model_name: model.name().to_string(),
        sampling: options.sampling.clone(),
        fingers,
    })
}

fn sample_finger(
    p: &FingerPlan,
    sampling: &Sampling,
    progress: &(dyn Fn(u64) + Sync),
) -> Vec<Point3<f64>> {
    let n = p.samples as usize;
    let mut points = vec![Point3::origin(); n];
    points
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, out)| {
            let start = (c * CHUNK) as u64;
            let dim = p.actuators.len();
            match sampling {
                Sampling::Halton { .. } => {
                    let mut h = Halton::new(dim, start);
                    fill_chunk(p, out, |x| h.next_into(x));
                }
                Sampling::Grid { .. } => {
                    let mut g = Grid::new(&p.steps, start);
                    fill_chunk(p, out, |x| g.next_into(x));
                }
            }
            progress(out.len() as u64);
        });
    points
}

/// Evaluates one chunk: unit-box point -> actuator positions -> chain joint positions -> tip.
fn fill_chunk(p: &FingerPlan, out: &mut [Point3<f64>], mut next: impl FnMut(&mut [f64])) {
    let dim = p.actuators.len();
    let mut unit = vec![0.0; dim];
    let mut u = vec![0.0; dim];
    let mut q = vec![0.0; p.drives.len()];
    for o in out.iter_mut() {
        next(&mut unit);
        for ((uj, xj), r) in u.iter_mut().zip(&unit).zip(&p.ranges) {
            *uj = r[0] + (r[1] - r[0]) * xj;
        }
        for (qk, d) in q.iter_mut().zip(&p.drives) {
            *qk = d.ratio * u[d.slot] + d.offset;
        }
        *o = p.chain.tip_position(&q);
    }
}
