//! Batch evaluation: a grid of objects x gestures x sampled placements, each cell one call of
//! [`crate::plan::plan_grasp`] at one fixed placement (no search, so one evaluation), in
//! parallel with rayon. The analysis is cut to what a row reports (closure, forces, the held
//! grip, epsilon_L1 without the L1 hull, one epsilon search per cell: [`BatchContext::new`]).
//!
//! # The grid ([`BatchSpec`])
//! Cells are numbered in the order object (outer), gesture, pose (inner). Pose 0 is the
//! gesture's nominal placement ([`crate::gesture_plan::plan_target`]); pose `k >= 1` is that
//! placement offset by the `k`-th point of the scrambled Halton sequence of
//! [`crate::search::halton_offset`] for the seed, within `[-offset_range_m, offset_range_m]` per
//! axis of H (translation) and `[-rotation_range_rad, rotation_range_rad]` (rotation vector in
//! H about the object's centre; zero for a sphere) of [`PlanOptions`]. The same seed gives the
//! same cells and the same rows, whatever the thread count or the sharding.
//!
//! # Shards
//! Shard `i/n` holds the cells whose index is `i` modulo `n` ([`Shard`]); the `n` shards of a
//! grid partition it, so merging their rows in cell order gives the unsharded batch.
//!
//! # Output ([`run_batch`])
//! One row ([`BatchRow`]) per cell, as CSV (`.csv`), JSON lines (`.jsonl`/`.ndjson`) or Parquet
//! (`.parquet`) chosen by the extension; the columns are the row's fields, in order. Rows are
//! written in chunks so that an interrupted run keeps what it finished: CSV and JSON lines are
//! appended to, a Parquet output is rewritten once at the end from a journal (see [`parquet`]).
//! A rerun on the same file skips the cells whose rows are already there (keyed by object,
//! gesture and pose; a cut-off last line is dropped first).
//!
//! Units SI: N, Pa, s; offsets in m and rad, frame H.

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::Vector6;
use orchard_geometry::GeometryModel;
use orchard_grasp::analysis::AnalysisParts;
use orchard_model::HandModel;
use orchard_object::{Object, Shape};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::gesture::{GestureLibrary, ResolvedGesture};
use crate::gesture_plan::plan_target;
use crate::plan::{offset_pose, plan_grasp, GraspPlan, PlanOptions};
use crate::search::{halton_offset, SearchOptions};
use crate::PlanningError;

pub mod parquet;
mod text;

use text::Text;

/// Shard `index` of `count` (0-based): the cells whose index is `index` modulo `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; errors unless `count >= 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, PlanningError> {
        if count == 0 || index >= count {
            return Err(PlanningError::invalid(
                "shard",
                format!("shard {index}/{count}: need count >= 1 and 0 <= index < count"),
            ));
        }
        Ok(Shard { index, count })
    }

    /// Parses `i/n` (e.g. `0/4`).
    pub fn parse(text: &str) -> Result<Self, PlanningError> {
        let bad = || {
            PlanningError::invalid(
                "shard",
                format!("'{text}': expected i/n with 0 <= i < n, e.g. 0/4"),
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n).map_err(|_| bad())
    }

    pub fn index(&self) -> usize {
        self.index
    }

    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether grid cell `cell` belongs to this shard.
    pub fn holds(&self, cell: usize) -> bool {
        cell % self.count == self.index
    }
}

/// What to evaluate.
#[derive(Clone, Debug)]
pub struct BatchSpec {
    pub objects: Vec<Object>,
    /// Gesture names of the library.
    pub gestures: Vec<String>,
    /// Poses per object and gesture (pose 0 is the nominal placement), >= 1.
    pub poses: usize,
    /// Seed of the pose sampling.
    pub seed: u64,
    pub shard: Shard,
    /// Planner settings; the search is switched off (one placement per cell).
    pub options: PlanOptions,
}

/// One cell of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchCell {
    /// Index in the whole grid.
    pub cell: usize,
    pub object: usize,
    pub gesture: usize,
    pub pose: usize,
    /// Offset from the nominal placement: translation (m, H) then rotation vector (rad, H).
    pub offset_h: Vector6<f64>,
}

/// One evaluated cell. Every field but `elapsed_s` is deterministic for the seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchRow {
    pub cell: usize,
    pub object: String,
    pub gesture: String,
    pub pose: usize,
    pub offset_x_m: f64,
    pub offset_y_m: f64,
    pub offset_z_m: f64,
    pub rotation_x_rad: f64,
    pub rotation_y_rad: f64,
    pub rotation_z_rad: f64,
    /// The plan status name (`stable`, `unreachable`, ...), or `error` for bad input.
    pub status: String,
    /// Why, when not stable.
    pub reason: Option<String>,
    pub contacts: usize,
    pub force_closure: Option<bool>,
    /// Closure margin (fraction of the total normal force).
    pub closure_margin: Option<f64>,
    pub epsilon_l1: Option<f64>,
    /// Least cone margin of the held grip over the dynamic-test cases, N.
    pub dynamic_margin: Option<f64>,
    /// Static grip under the weight: total and largest contact normal force, N.
    pub total_normal_force: Option<f64>,
    pub max_normal_force: Option<f64>,
    /// Largest Hertz peak pressure of the static grip, Pa.
    pub peak_pressure: Option<f64>,
    /// Wall time of the cell, s (not deterministic).
    pub elapsed_s: f64,
}

impl BatchRow {
    /// The resume key.
    pub fn key(&self) -> RowKey {
        (self.object.clone(), self.gesture.clone(), self.pose)
    }

    /// The same row with the timing zeroed (for comparing runs).
    pub fn without_timing(&self) -> BatchRow {
        BatchRow {
            elapsed_s: 0.0,
            ..self.clone()
        }
    }
}

/// The output format, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BatchFormat {
    Csv,
    JsonLines,
    Parquet,
}

impl BatchFormat {
    /// `.csv`, `.jsonl`/`.ndjson` or `.parquet`; anything else is an error naming the path.
    pub fn from_path(path: &Path) -> Result<Self, PlanningError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => Ok(BatchFormat::Csv),
            Some("jsonl") | Some("ndjson") => Ok(BatchFormat::JsonLines),
            Some("parquet") => Ok(BatchFormat::Parquet),
            _ => Err(PlanningError::invalid(
                "out",
                format!(
                    "{}: unknown output format (use .csv, .jsonl or .parquet)",
                    path.display()
                ),
            )),
        }
    }
}

/// What [`run_batch`] did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BatchSummary {
    pub out: PathBuf,
    pub format: BatchFormat,
    /// Cells of the shard.
    pub cells: usize,
    /// Of them, already in the output (skipped).
    pub skipped: usize,
    /// Evaluated now.
    pub evaluated: usize,
    /// Of those, stable.
    pub stable: usize,
    pub elapsed_s: f64,
    /// Evaluated cells per second of wall time.
    pub rate_per_s: f64,
}

/// The gestures of `library` named by `names`, or all of them for `["all"]`.
pub fn gesture_names(
    library: &GestureLibrary,
    names: &[String],
) -> Result<Vec<String>, PlanningError> {
    if names.len() == 1 && names[0] == "all" {
        return Ok(library
            .gestures()
            .iter()
            .map(|g| g.name().to_string())
            .collect());
    }
    for n in names {
        library
            .gesture(n)
            .map_err(|e| PlanningError::invalid("gestures", e.to_string()))?;
    }
    Ok(names.to_vec())
}

fn validate(spec: &BatchSpec) -> Result<(), PlanningError> {
    if spec.objects.is_empty() {
        return Err(PlanningError::invalid("objects", "no objects"));
    }
    if spec.gestures.is_empty() {
        return Err(PlanningError::invalid("gestures", "no gestures"));
    }
    if spec.poses == 0 {
        return Err(PlanningError::invalid("poses", "need at least 1 pose"));
    }
    let r = spec.options.offset_range_m;
    let a = spec.options.rotation_range_rad;
    if !(r.is_finite() && r >= 0.0 && a.is_finite() && a >= 0.0) {
        return Err(PlanningError::invalid(
            "options.offset_range_m/rotation_range_rad",
            "must be finite and >= 0",
        ));
    }
    Ok(())
}

/// The cells of the spec's shard, in grid order (see the module docs).
pub fn batch_cells(spec: &BatchSpec) -> Result<Vec<BatchCell>, PlanningError> {
    validate(spec)?;
    let r = spec.options.offset_range_m;
    let mut cells = Vec::new();
    let per_object = spec.gestures.len() * spec.poses;
    for (oi, object) in spec.objects.iter().enumerate() {
        let symmetric = matches!(object.shape(), Some(Shape::Sphere { .. }));
        let a = if symmetric {
            0.0
        } else {
            spec.options.rotation_range_rad
        };
        let range = Vector6::new(r, r, r, a, a, a);
        for gi in 0..spec.gestures.len() {
            for pose in 0..spec.poses {
                let cell = oi * per_object + gi * spec.poses + pose;
                if !spec.shard.holds(cell) {
                    continue;
                }
                let offset_h = if pose == 0 {
                    Vector6::zeros()
                } else {
                    halton_offset(pose as u64, spec.seed, &range)
                };
                cells.push(BatchCell {
                    cell,
                    object: oi,
                    gesture: gi,
                    pose,
                    offset_h,
                });
            }
        }
    }
    Ok(cells)
}

fn row_of(cell: &BatchCell, object: &str, gesture: &str, elapsed_s: f64) -> BatchRow {
    let o = &cell.offset_h;
    BatchRow {
        cell: cell.cell,
        object: object.to_string(),
        gesture: gesture.to_string(),
        pose: cell.pose,
        offset_x_m: o[0],
        offset_y_m: o[1],
        offset_z_m: o[2],
        rotation_x_rad: o[3],
        rotation_y_rad: o[4],
        rotation_z_rad: o[5],
        status: "error".into(),
        reason: None,
        contacts: 0,
        force_closure: None,
        closure_margin: None,
        epsilon_l1: None,
        dynamic_margin: None,
        total_normal_force: None,
        max_normal_force: None,
        peak_pressure: None,
        elapsed_s,
    }
}

fn fill(row: &mut BatchRow, plan: &GraspPlan) {
    row.status = plan.status.name().to_string();
    row.reason = (!plan.status.is_stable()).then(|| plan.status.to_string());
    row.contacts = plan.contacts.len();
    row.force_closure = plan.force_closure;
    row.epsilon_l1 = plan.epsilon_l1;
    row.dynamic_margin = plan.dynamic_margin;
    row.closure_margin = plan.analysis.as_ref().and_then(|a| a.margin);
    let forces: Vec<f64> = plan
        .contacts
        .iter()
        .filter_map(|c| c.normal_force)
        .collect();
    if !forces.is_empty() {
        row.total_normal_force = Some(forces.iter().sum());
        row.max_normal_force = forces.iter().copied().reduce(f64::max);
    }
    row.peak_pressure = plan
        .contacts
        .iter()
        .filter_map(|c| c.peak_pressure)
        .reduce(f64::max);
}

/// The resolved gestures and the hand geometry, shared by every cell.
pub struct BatchContext<'a> {
    model: &'a HandModel,
    geometry: GeometryModel,
    gestures: Vec<ResolvedGesture>,
    spec: &'a BatchSpec,
    options: PlanOptions,
}

impl<'a> BatchContext<'a> {
    /// Resolves the spec's gestures for `model`; unknown gestures are errors.
    pub fn new(
        model: &'a HandModel,
        library: &GestureLibrary,
        spec: &'a BatchSpec,
    ) -> Result<Self, PlanningError> {
        validate(spec)?;
        let geometry = GeometryModel::from_hand(model)
            .map_err(|e| PlanningError::invalid("model.collision", e.to_string()))?;
        let gestures = spec
            .gestures
            .iter()
            .map(|name| {
                library
                    .gesture(name)
                    .and_then(|g| g.validate_for(model))
                    .map_err(|e| PlanningError::invalid("gestures", e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut options = PlanOptions {
            search: SearchOptions {
                samples: 0,
                refine_rounds: 0,
                seed: spec.seed,
            },
            ..spec.options.clone()
        };
        // Only the analyses a row reports: closure and forces (always), and of the quality
        // epsilon_L1 alone; not the minimum friction, the linearised cross-check, the per-case
        // re-optimised upper bounds, epsilon_L-infinity or the L1 volume.
        options.analysis.parts = AnalysisParts {
            quality: true,
            ..AnalysisParts::FORCES_ONLY
        };
        options.analysis.quality.compute_linf = false;
        options.analysis.quality.compute_volume = false;
        // One search per cell (the cells already fill the threads), so that epsilon_L1 does not
        // depend on the thread count.
        options.analysis.quality.epsilon_split = Some(0);
        options.analysis.validate().map_err(PlanningError::Grasp)?;
        Ok(BatchContext {
            model,
            geometry,
            gestures,
            spec,
            options,
        })
    }

    /// Evaluates one cell. Bad input of one object (no shape, no mass, unknown material) is a
    /// row with status `error` and the message as its reason.
    pub fn evaluate(&self, cell: &BatchCell) -> BatchRow {
        let start = Instant::now();
        let object = &self.spec.objects[cell.object];
        let gesture = &self.gestures[cell.gesture];
        let mut row = row_of(cell, object.name(), gesture.gesture().name(), 0.0);
        let result = plan_target(gesture, object).and_then(|mut target| {
            target.nominal_hand_from_object =
                offset_pose(&target.nominal_hand_from_object, &cell.offset_h);
            plan_grasp(self.model, &self.geometry, &target, object, &self.options)
        });
        match result {
            Ok(plan) => fill(&mut row, &plan),
            Err(e) => row.reason = Some(e.to_string()),
        }
        row.elapsed_s = start.elapsed().as_secs_f64();
        row
    }

    /// Evaluates cells in parallel, rows in the cells' order.
    pub fn evaluate_all(&self, cells: &[BatchCell]) -> Vec<BatchRow> {
        cells.par_iter().map(|c| self.evaluate(c)).collect()
    }
}

/// Evaluates the spec's shard in memory (no file), rows in grid order.
pub fn batch_rows(
    model: &HandModel,
    library: &GestureLibrary,
    spec: &BatchSpec,
) -> Result<Vec<BatchRow>, PlanningError> {
    let ctx = BatchContext::new(model, library, spec)?;
    Ok(ctx.evaluate_all(&batch_cells(spec)?))
}

/// The resume key of a row: object, gesture, pose.
pub type RowKey = (String, String, usize);

/// How a column is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ColumnKind {
    /// A non-negative integer.
    Count,
    Real,
    Text,
    Flag,
}

/// One value of a row, typed as its column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Cell<'a> {
    Count(Option<usize>),
    Real(Option<f64>),
    Text(Option<&'a str>),
    Flag(Option<bool>),
}

/// A column of the output: its name (the [`BatchRow`] field), kind, whether it can be absent,
/// and its value in a row.
pub(crate) struct Column {
    pub(crate) name: &'static str,
    pub(crate) kind: ColumnKind,
    pub(crate) optional: bool,
    pub(crate) get: for<'a> fn(&'a BatchRow) -> Cell<'a>,
}

macro_rules! column {
    ($name:ident, Count) => {
        Column {
            name: stringify!($name),
            kind: ColumnKind::Count,
            optional: false,
            get: |r| Cell::Count(Some(r.$name)),
        }
    };
    ($name:ident, Real) => {
        Column {
            name: stringify!($name),
            kind: ColumnKind::Real,
            optional: false,
            get: |r| Cell::Real(Some(r.$name)),
        }
    };
    ($name:ident, Real?) => {
        Column {
            name: stringify!($name),
            kind: ColumnKind::Real,
            optional: true,
            get: |r| Cell::Real(r.$name),
        }
    };
    ($name:ident, Text) => {
        Column {
            name: stringify!($name),
            kind: ColumnKind::Text,
            optional: false,
            get: |r| Cell::Text(Some(&r.$name)),
        }
    };
    ($name:ident, Text?) => {
        Column {
            name: stringify!($name),
            kind: ColumnKind::Text,
            optional: true,
            get: |r| Cell::Text(r.$name.as_deref()),
        }
    };
    ($name:ident, Flag?) => {
        Column {
            name: stringify!($name),
            kind: ColumnKind::Flag,
            optional: true,
            get: |r| Cell::Flag(r.$name),
        }
    };
}

/// The columns of every output format, in [`BatchRow`]'s field order: the one home of the
/// row schema (CSV header and fields, Parquet schema).
pub(crate) const COLUMNS: [Column; 21] = [
    column!(cell, Count),
    column!(object, Text),
    column!(gesture, Text),
    column!(pose, Count),
    column!(offset_x_m, Real),
    column!(offset_y_m, Real),
    column!(offset_z_m, Real),
    column!(rotation_x_rad, Real),
    column!(rotation_y_rad, Real),
    column!(rotation_z_rad, Real),
    column!(status, Text),
    column!(reason, Text?),
    column!(contacts, Count),
    column!(force_closure, Flag?),
    column!(closure_margin, Real?),
    column!(epsilon_l1, Real?),
    column!(dynamic_margin, Real?),
    column!(total_normal_force, Real?),
    column!(max_normal_force, Real?),
    column!(peak_pressure, Real?),
    column!(elapsed_s, Real),
];

fn io_error(path: &Path, e: impl std::fmt::Display) -> PlanningError {
    PlanningError::invalid("out", format!("{}: {e}", path.display()))
}

impl BatchFormat {
    /// Where rows are appended during a run, and in which text format: the output itself for
    /// CSV and JSON lines, the journal for Parquet ([`parquet::journal_path`]).
    fn sink(self, out: &Path) -> (PathBuf, Text) {
        match self {
            BatchFormat::Csv => (out.to_path_buf(), Text::Csv),
            BatchFormat::JsonLines => (out.to_path_buf(), Text::JsonLines),
            BatchFormat::Parquet => (parquet::journal_path(out), Text::JsonLines),
        }
    }
}

/// The keys of the complete rows already in `path` (none if it does not exist). For CSV and
/// JSON lines a last line without its newline (a cut-off write) is removed from the file; for
/// Parquet the rows of the file and of its journal count (see [`parquet`]).
pub fn existing_keys(path: &Path, format: BatchFormat) -> Result<HashSet<RowKey>, PlanningError> {
    Ok(existing(path, format)?.0)
}

/// [`existing_keys`], and the rows of a Parquet output (read once: a run rewrites them).
fn existing(
    path: &Path,
    format: BatchFormat,
) -> Result<(HashSet<RowKey>, Vec<BatchRow>), PlanningError> {
    let (sink, text) = format.sink(path);
    let mut keys = text.keys_after_repair(&sink)?;
    let rows = if format == BatchFormat::Parquet && path.exists() {
        parquet::read(path)?
    } else {
        Vec::new()
    };
    keys.extend(rows.iter().map(BatchRow::key));
    Ok((keys, rows))
}

/// Runs the spec's shard into `out` (CSV, JSON lines or Parquet by extension), skipping the
/// cells whose rows are already there; `progress(done, total)` is called after each chunk
/// (total: the cells to evaluate now).
pub fn run_batch(
    model: &HandModel,
    library: &GestureLibrary,
    spec: &BatchSpec,
    out: &Path,
    mut progress: impl FnMut(usize, usize),
) -> Result<BatchSummary, PlanningError> {
    let start = Instant::now();
    let format = BatchFormat::from_path(out)?;
    let ctx = BatchContext::new(model, library, spec)?;
    let cells = batch_cells(spec)?;
    let (done, mut kept) = existing(out, format)?;
    let todo: Vec<BatchCell> = cells
        .iter()
        .filter(|c| {
            let key = (
                spec.objects[c.object].name().to_string(),
                spec.gestures[c.gesture].clone(),
                c.pose,
            );
            !done.contains(&key)
        })
        .cloned()
        .collect();
    let (sink, text) = format.sink(out);
    let fresh = std::fs::metadata(&sink).map_or(true, |m| m.len() == 0);
    let mut file: File = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&sink)
        .map_err(|e| io_error(&sink, e))?;
    if fresh {
        file.write_all(text.preamble().as_bytes())
            .map_err(|e| io_error(&sink, e))?;
    }
    let chunk = (rayon::current_num_threads() * 8).max(8);
    let mut evaluated = 0;
    let mut stable = 0;
    progress(0, todo.len());
    for part in todo.chunks(chunk) {
        let rows = ctx.evaluate_all(part);
        let mut lines = String::new();
        for r in &rows {
            stable += usize::from(r.status == "stable");
            lines.push_str(&text.line(r, &sink)?);
        }
        file.write_all(lines.as_bytes())
            .and_then(|_| file.flush())
            .map_err(|e| io_error(&sink, e))?;
        evaluated += rows.len();
        progress(evaluated, todo.len());
    }
    drop(file);
    if format == BatchFormat::Parquet {
        let journal = std::fs::read_to_string(&sink).map_err(|e| io_error(&sink, e))?;
        kept.extend(text.parse(&journal, &sink)?);
        kept.sort_by_key(|r| r.cell);
        parquet::write(out, &kept)?;
        std::fs::remove_file(&sink).map_err(|e| io_error(&sink, e))?;
    }
    let elapsed_s = start.elapsed().as_secs_f64();
    Ok(BatchSummary {
        out: out.to_path_buf(),
        format,
        cells: cells.len(),
        skipped: cells.len() - todo.len(),
        evaluated,
        stable,
        elapsed_s,
        rate_per_s: if elapsed_s > 0.0 {
            evaluated as f64 / elapsed_s
        } else {
            0.0
        },
    })
}

/// Writes `rows` to `path` (CSV, JSON lines or Parquet by extension), replacing the file: the
/// writer of merged shards.
pub fn write_batch_rows(path: &Path, rows: &[BatchRow]) -> Result<(), PlanningError> {
    let text = match BatchFormat::from_path(path)? {
        BatchFormat::Parquet => return parquet::write(path, rows),
        BatchFormat::Csv => Text::Csv,
        BatchFormat::JsonLines => Text::JsonLines,
    };
    let mut out = text.preamble();
    for r in rows {
        out.push_str(&text.line(r, path)?);
    }
    std::fs::write(path, out).map_err(|e| io_error(path, e))
}

/// Reads the rows of a batch output file (CSV, JSON lines or Parquet by extension), in file
/// order.
pub fn read_batch_rows(path: &Path) -> Result<Vec<BatchRow>, PlanningError> {
    let text = match BatchFormat::from_path(path)? {
        BatchFormat::Parquet => return parquet::read(path),
        BatchFormat::Csv => Text::Csv,
        BatchFormat::JsonLines => Text::JsonLines,
    };
    let content = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
    text.parse(&content, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_is_a_row_field_of_its_kind_and_optionality_in_field_order() {
        let cell = BatchCell {
            cell: 1,
            object: 0,
            gesture: 0,
            pose: 2,
            offset_h: Vector6::zeros(),
        };
        // The row of a cell not yet evaluated: every optional field is None.
        let row = row_of(&cell, "o", "g", 0.0);
        let json = serde_json::to_value(&row).unwrap();
        assert_eq!(json.as_object().unwrap().len(), COLUMNS.len());
        // serde writes a struct's fields in declaration order.
        let line = serde_json::to_string(&row).unwrap();
        let at: Vec<usize> = COLUMNS
            .iter()
            .map(|c| line.find(&format!("\"{}\":", c.name)).expect(c.name))
            .collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{line}");
        for c in &COLUMNS {
            let cell = (c.get)(&row);
            let kind = match cell {
                Cell::Count(_) => ColumnKind::Count,
                Cell::Real(_) => ColumnKind::Real,
                Cell::Text(_) => ColumnKind::Text,
                Cell::Flag(_) => ColumnKind::Flag,
            };
            assert_eq!(kind, c.kind, "{}", c.name);
            let absent = matches!(
                cell,
                Cell::Count(None) | Cell::Real(None) | Cell::Text(None) | Cell::Flag(None)
            );
            // In this row every optional field is None and every other one is present.
            assert_eq!(absent, c.optional, "{}", c.name);
            assert_eq!(json[c.name].is_null(), c.optional, "{}", c.name);
        }
    }
}
