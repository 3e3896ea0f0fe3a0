//! The native part of the Python package `orchard_hand` (PyO3, abi3).
//!
//! A thin layer over the libraries: every function converts its arguments, calls one library
//! function with the GIL released, and hands the library's own serde output to Python as JSON
//! text (the pure-Python wrapper in `python/orchard_hand` turns it into dicts and numpy arrays),
//! so the field names and values are exactly those of the CLI's `--json`. Bad input raises
//! `InputError` (a `ValueError`) with the library's located message.
//!
//! Frames and units: SI; link poses, IK targets and reached points in the hand frame H;
//! Jacobian rows `[v; w]` in H.

use std::path::PathBuf;

use nalgebra::{Matrix6xX, Point3};
use orchard_contact::ElasticConstants;
use orchard_experiments::{run_experiments, ExperimentOptions, NoProgress};
use orchard_grasp::analysis::{analyze_grasp, AnalysisOptions};
use orchard_grasp::GraspProblem;
use orchard_kinematics::fingertip_ik::{fingertip_ik, FingertipIkOptions, FingertipTarget};
use orchard_kinematics::{
    compute_joint_jacobians, forward_kinematics, point_jacobian, KinematicsData,
};
use orchard_model::{ActuatorVector, HandModel, JointVector};
use orchard_object::Object;
use orchard_planning::batch::{self, BatchSpec, Shard};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_gesture;
use orchard_planning::hertz::{hertz_contact, BodyElastic, HertzBodySpec, HertzSpec};
use orchard_planning::plan::PlanOptions;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

create_exception!(
    _native,
    OrchardError,
    PyException,
    "Base class of the errors of orchard_hand."
);
create_exception!(
    _native,
    InputError,
    PyValueError,
    "Bad input: an unreadable or invalid file, an unknown name, a value out of range. The message names the file or field."
);

fn input_error(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

fn json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| OrchardError::new_err(e.to_string()))
}

/// A hand model (immutable).
#[pyclass(frozen, module = "orchard_hand._native")]
struct Model {
    model: HandModel,
}

impl Model {
    fn joints(&self, q: Vec<f64>) -> PyResult<JointVector> {
        let nq = self.model.dof_count();
        if q.len() != nq {
            return Err(input_error(format!(
                "q: {} values for {nq} joints (model '{}')",
                q.len(),
                self.model.name()
            )));
        }
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            return Err(input_error(format!("q[{i}]: not finite")));
        }
        Ok(JointVector::from_vec(q))
    }
}

#[pymethods]
impl Model {
    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// Number of joint coordinates (degrees of freedom).
    #[getter]
    fn nq(&self) -> usize {
        self.model.dof_count()
    }

    /// Names of the joints of q, in order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model
            .dofs()
            .iter()
            .map(|j| self.model.joints()[j.0].name.clone())
            .collect()
    }

    /// Link names, in model order (the keys of fk).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.links().iter().map(|l| l.name.clone()).collect()
    }

    /// Actuator names, in order.
    #[getter]
    fn actuator_names(&self) -> Vec<String> {
        self.model
            .actuators()
            .iter()
            .map(|a| a.name.clone())
            .collect()
    }

    /// Link poses in H for joint positions q (rad or m): link name -> row-major 4x4.
    fn fk(&self, py: Python<'_>, q: Vec<f64>) -> PyResult<Vec<(String, Vec<f64>)>> {
        let q = self.joints(q)?;
        let model = &self.model;
        Ok(py.allow_threads(|| {
            let mut data = KinematicsData::new(model);
            forward_kinematics(model, &mut data, &q);
            model
                .links()
                .iter()
                .zip(&data.hand_from_link)
                .map(|(l, pose)| {
                    let m = pose.to_homogeneous();
                    let rows: Vec<f64> = (0..4)
                        .flat_map(|r| (0..4).map(move |c| (r, c)))
                        .map(|(r, c)| m[(r, c)])
                        .collect();
                    (l.name.clone(), rows)
                })
                .collect()
        }))
    }

    /// The 6 x nq Jacobian (rows: linear velocity then angular velocity, both in H) of the point
    /// `point_link` (m, in the link's frame) of `link` at q.
    #[pyo3(signature = (q, link, point_link=(0.0, 0.0, 0.0)))]
    fn jacobian(&self, q: Vec<f64>, link: &str, point_link: (f64, f64, f64)) -> PyResult<Vec<f64>> {
        let q = self.joints(q)?;
        let model = &self.model;
        let id = model
            .link_id(link)
            .ok_or_else(|| input_error(format!("link: unknown link '{link}'")))?;
        let mut data = KinematicsData::new(model);
        compute_joint_jacobians(model, &mut data, &q);
        let mut jac = Matrix6xX::zeros(model.dof_count());
        let p = Point3::new(point_link.0, point_link.1, point_link.2);
        point_jacobian(model, &data, id, &p, &mut jac).map_err(input_error)?;
        Ok((0..6)
            .flat_map(|r| (0..jac.ncols()).map(move |c| (r, c)))
            .map(|(r, c)| jac[(r, c)])
            .collect())
    }

    /// `orchard_kinematics::fingertip_ik::fingertip_ik`: the tip of each `fingers[i]` (a finger
    /// or role name) to `targets[i]` (m, in H), from the actuator positions `seed` (default all
    /// zero); `tolerance_m` (m) and `starts` default to the library's. The report as JSON text
    /// (the CLI's `ik --json`); not converging is its `status`, not an error.
    #[pyo3(signature = (fingers, targets, seed=None, tolerance_m=None, starts=None))]
    fn ik_json(
        &self,
        py: Python<'_>,
        fingers: Vec<String>,
        targets: Vec<(f64, f64, f64)>,
        seed: Option<Vec<f64>>,
        tolerance_m: Option<f64>,
        starts: Option<i64>,
    ) -> PyResult<String> {
        // Taken as a signed integer so that a negative count is bad input like any other, not
        // a conversion error.
        let starts = starts
            .map(|n| {
                usize::try_from(n)
                    .map_err(|_| input_error(format!("starts: must be >= 0, got {n}")))
            })
            .transpose()?;
        if fingers.len() != targets.len() {
            return Err(input_error(format!(
                "targets: {} fingers for {} targets",
                fingers.len(),
                targets.len()
            )));
        }
        let targets: Vec<FingertipTarget> = fingers
            .into_iter()
            .zip(targets)
            .map(|(finger, (x, y, z))| FingertipTarget {
                finger,
                target_h: Point3::new(x, y, z),
            })
            .collect();
        let defaults = FingertipIkOptions::default();
        let options = FingertipIkOptions {
            seed: seed.map(ActuatorVector::from_vec),
            tolerance_m: tolerance_m.unwrap_or(defaults.tolerance_m),
            starts: starts.unwrap_or(defaults.starts),
        };
        let model = &self.model;
        let report = py
            .allow_threads(|| fingertip_ik(model, &targets, &options))
            .map_err(input_error)?;
        json(&report)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, nq={}, links={})",
            self.model.name(),
            self.model.dof_count(),
            self.model.links().len()
        )
    }
}

/// The built-in orchard hand.
#[pyfunction]
fn builtin_hand() -> Model {
    Model {
        model: orchard_model::builtin::orchard_hand(),
    }
}

/// A hand model from a `.toml` or `.urdf` file.
#[pyfunction]
fn load_model(path: PathBuf) -> PyResult<Model> {
    orchard_model::load_model(&path)
        .map(|model| Model { model })
        .map_err(input_error)
}

fn model_or_builtin(model: Option<&Model>) -> HandModel {
    model.map_or_else(orchard_model::builtin::orchard_hand, |m| m.model.clone())
}

/// `orchard_grasp::analysis::analyze_grasp` with the default options on a grasp given as JSON
/// text (`text`) or a file (`path`); the report as JSON text.
#[pyfunction]
#[pyo3(signature = (text=None, path=None))]
fn analyze_grasp_json(
    py: Python<'_>,
    text: Option<String>,
    path: Option<PathBuf>,
) -> PyResult<String> {
    let problem = match (text, path) {
        (Some(t), None) => GraspProblem::from_json_str(&t),
        (None, Some(p)) => GraspProblem::from_path(&p),
        _ => return Err(input_error("grasp: give exactly one of text and path")),
    }
    .map_err(input_error)?;
    let report = py
        .allow_threads(|| analyze_grasp(&problem, &AnalysisOptions::default()))
        .map_err(input_error)?;
    json(&report)
}

fn objects_of(path: Option<PathBuf>) -> PyResult<Vec<Object>> {
    match path {
        Some(p) => orchard_object::load_objects(&p).map_err(input_error),
        None => Ok(orchard_object::builtin_objects()),
    }
}

fn library_of(path: Option<PathBuf>) -> PyResult<GestureLibrary> {
    match path {
        Some(p) => GestureLibrary::load(&p).map_err(input_error),
        None => Ok(GestureLibrary::builtin()),
    }
}

/// `orchard_kinematics::kapandji::kapandji_test`: the Kapandji opposition test of the thumb
/// (`tolerance_m`: the distance at which the thumb tip touches a landmark, m); the report as
/// JSON text (the CLI's `kapandji --json`).
#[pyfunction]
#[pyo3(signature = (model=None, tolerance_m=None))]
fn kapandji_json(
    py: Python<'_>,
    model: Option<&Model>,
    tolerance_m: Option<f64>,
) -> PyResult<String> {
    let model = model_or_builtin(model);
    let mut options = orchard_kinematics::kapandji::KapandjiOptions::default();
    if let Some(t) = tolerance_m {
        if !(t.is_finite() && t > 0.0) {
            return Err(input_error(format!("tolerance_m: must be > 0, got {t}")));
        }
        options.tolerance = t;
    }
    let report = py
        .allow_threads(|| orchard_kinematics::kapandji::kapandji_test(&model, &options))
        .map_err(input_error)?;
    json(&report)
}

/// `orchard_kinematics::workspace`: the fingertip workspaces sampled with `samples_per_finger`
/// Halton samples per finger and their voxel volumes at `resolution_m` (m); the volume report
/// as JSON text (the CLI's `workspace --json` field `volumes`).
#[pyfunction]
#[pyo3(signature = (model=None, samples_per_finger=100_000, resolution_m=0.002))]
fn workspace_volumes_json(
    py: Python<'_>,
    model: Option<&Model>,
    samples_per_finger: u64,
    resolution_m: f64,
) -> PyResult<String> {
    use orchard_kinematics::workspace::{sample_workspaces, Sampling, WorkspaceOptions};
    let model = model_or_builtin(model);
    if samples_per_finger == 0 || samples_per_finger > 100_000_000 {
        return Err(input_error(format!(
            "samples_per_finger: must be in [1, 1e8], got {samples_per_finger}"
        )));
    }
    let options = WorkspaceOptions {
        sampling: Sampling::Halton { samples_per_finger },
        ..WorkspaceOptions::default()
    };
    let volumes = py
        .allow_threads(|| {
            sample_workspaces(&model, &options, &|_| {}).and_then(|w| w.volumes(resolution_m))
        })
        .map_err(input_error)?;
    json(&volumes)
}

/// One body of `hertz_json`: a material name, or Young's modulus (Pa) and Poisson's ratio, or
/// neither (the library's default); `n` names the body in the messages.
fn hertz_body(
    n: u8,
    radius_m: Option<f64>,
    material: Option<String>,
    e_pa: Option<f64>,
    nu: Option<f64>,
) -> PyResult<HertzBodySpec> {
    let elastic = match (material, e_pa, nu) {
        (None, None, None) => BodyElastic::LibraryDefault,
        (Some(m), None, None) => BodyElastic::Material(m),
        (None, Some(e), Some(nu)) => BodyElastic::Constants(ElasticConstants {
            youngs_modulus: e,
            poisson_ratio: nu,
        }),
        (Some(_), _, _) => {
            return Err(input_error(format!(
                "material{n}: give either material{n} or e{n}_pa and nu{n}, not both"
            )))
        }
        (None, _, _) => return Err(input_error(format!("e{n}_pa/nu{n}: give both or neither"))),
    };
    Ok(HertzBodySpec { radius_m, elastic })
}

/// `orchard_planning::hertz::hertz_contact`: one Hertz contact of a fingertip pad (body 1) and
/// a fruit (body 2) under `force_n` (N); radii m (`inf` for a flat), moduli and pressures Pa;
/// the report as JSON text (the CLI's `hertz --json`).
#[pyfunction]
#[pyo3(signature = (force_n, r1_m=None, r2_m=None, material1=None, material2=None, e1_pa=None, nu1=None, e2_pa=None, nu2=None, mu=None, allowable_pressure_pa=None))]
#[allow(clippy::too_many_arguments)]
fn hertz_json(
    py: Python<'_>,
    force_n: f64,
    r1_m: Option<f64>,
    r2_m: Option<f64>,
    material1: Option<String>,
    material2: Option<String>,
    e1_pa: Option<f64>,
    nu1: Option<f64>,
    e2_pa: Option<f64>,
    nu2: Option<f64>,
    mu: Option<f64>,
    allowable_pressure_pa: Option<f64>,
) -> PyResult<String> {
    let spec = HertzSpec {
        force_n,
        body1: hertz_body(1, r1_m, material1, e1_pa, nu1)?,
        body2: hertz_body(2, r2_m, material2, e2_pa, nu2)?,
        mu,
        allowable_pressure_pa,
    };
    let report = py
        .allow_threads(|| hertz_contact(&spec))
        .map_err(input_error)?;
    json(&report)
}

/// `orchard_experiments::run_experiments` on the built-in hand: the default settings, or
/// `ExperimentOptions::quick()` with `quick`; `trials` and `seed` replace the settings' own;
/// with `out_dir` the files are written there too. The report as JSON text (the CLI's
/// `experiments --json`).
#[pyfunction]
#[pyo3(signature = (quick=false, trials=None, seed=None, out_dir=None))]
fn experiments_json(
    py: Python<'_>,
    quick: bool,
    trials: Option<usize>,
    seed: Option<u64>,
    out_dir: Option<PathBuf>,
) -> PyResult<String> {
    let mut options = if quick {
        ExperimentOptions::quick()
    } else {
        ExperimentOptions::default()
    };
    if let Some(n) = trials {
        options.trials = n;
    }
    if let Some(s) = seed {
        options.seed = s;
    }
    options.out_dir = out_dir;
    let model = orchard_model::builtin::orchard_hand();
    let report = py
        .allow_threads(|| run_experiments(&model, &options, &NoProgress))
        .map_err(input_error)?;
    json(&report)
}

/// Summaries of the objects of a file (default: the built-in `data/objects.toml`), JSON text.
#[pyfunction]
#[pyo3(signature = (path=None))]
fn objects_json(path: Option<PathBuf>) -> PyResult<String> {
    json(&orchard_object::object_summaries(path.as_deref()).map_err(input_error)?)
}

/// The gestures of a file (default: the built-in `data/gestures.toml`), JSON text.
#[pyfunction]
#[pyo3(signature = (path=None))]
fn gestures_json(path: Option<PathBuf>) -> PyResult<String> {
    json(&library_of(path)?.gestures())
}

/// `orchard_planning::gesture_plan::plan_gesture`: a named gesture on a named object with the
/// default planner settings (search seed `seed`); the plan as JSON text.
#[pyfunction]
#[pyo3(signature = (gesture, object, model=None, objects=None, gestures=None, seed=0))]
fn plan_gesture_json(
    py: Python<'_>,
    gesture: &str,
    object: &str,
    model: Option<&Model>,
    objects: Option<PathBuf>,
    gestures: Option<PathBuf>,
    seed: u64,
) -> PyResult<String> {
    let model = model_or_builtin(model);
    let objects = objects_of(objects)?;
    let library = library_of(gestures)?;
    let object = orchard_object::find_object(&objects, object).map_err(input_error)?;
    let mut options = PlanOptions::default();
    options.search.seed = seed;
    let plan = py
        .allow_threads(|| plan_gesture(&model, &library, gesture, object, &options))
        .map_err(input_error)?;
    json(&plan)
}

#[allow(clippy::too_many_arguments)]
fn spec_of(
    library: &GestureLibrary,
    objects: Option<PathBuf>,
    gesture_names: Vec<String>,
    poses: usize,
    seed: u64,
    shard: &str,
) -> PyResult<BatchSpec> {
    Ok(BatchSpec {
        objects: objects_of(objects)?,
        gestures: batch::gesture_names(library, &gesture_names).map_err(input_error)?,
        poses,
        seed,
        shard: Shard::parse(shard).map_err(input_error)?,
        options: PlanOptions::default(),
    })
}

/// `orchard_planning::batch::batch_rows`: the rows of a batch (in memory), JSON text.
#[pyfunction]
#[pyo3(signature = (objects=None, gestures=vec!["all".to_string()], poses=1, seed=0, shard="0/1", model=None, gesture_file=None))]
#[allow(clippy::too_many_arguments)]
fn batch_rows_json(
    py: Python<'_>,
    objects: Option<PathBuf>,
    gestures: Vec<String>,
    poses: usize,
    seed: u64,
    shard: &str,
    model: Option<&Model>,
    gesture_file: Option<PathBuf>,
) -> PyResult<String> {
    let model = model_or_builtin(model);
    let library = library_of(gesture_file)?;
    let spec = spec_of(&library, objects, gestures, poses, seed, shard)?;
    let rows = py
        .allow_threads(|| batch::batch_rows(&model, &library, &spec))
        .map_err(input_error)?;
    json(&rows)
}

/// `orchard_planning::batch::run_batch`: a batch into a CSV, JSON-lines or Parquet file (resumable); the
/// summary as JSON text.
#[pyfunction]
#[pyo3(signature = (out, objects=None, gestures=vec!["all".to_string()], poses=1, seed=0, shard="0/1", model=None, gesture_file=None))]
#[allow(clippy::too_many_arguments)]
fn run_batch_json(
    py: Python<'_>,
    out: PathBuf,
    objects: Option<PathBuf>,
    gestures: Vec<String>,
    poses: usize,
    seed: u64,
    shard: &str,
    model: Option<&Model>,
    gesture_file: Option<PathBuf>,
) -> PyResult<String> {
    let model = model_or_builtin(model);
    let library = library_of(gesture_file)?;
    let spec = spec_of(&library, objects, gestures, poses, seed, shard)?;
    let summary = py
        .allow_threads(|| batch::run_batch(&model, &library, &spec, &out, |_, _| {}))
        .map_err(input_error)?;
    json(&summary)
}

/// Reads a batch output file (CSV, JSON lines or Parquet), rows as JSON text.
#[pyfunction]
fn read_batch_json(path: PathBuf) -> PyResult<String> {
    json(&batch::read_batch_rows(&path).map_err(input_error)?)
}

/// Writes rows (JSON text of a list of batch rows) to a CSV, JSON-lines or Parquet file.
#[pyfunction]
fn write_batch_json(path: PathBuf, rows: &str) -> PyResult<()> {
    let rows: Vec<batch::BatchRow> = serde_json::from_str(rows).map_err(input_error)?;
    batch::write_batch_rows(&path, &rows).map_err(input_error)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OrchardError", m.py().get_type::<OrchardError>())?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(builtin_hand, m)?)?;
    m.add_function(wrap_pyfunction!(load_model, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_grasp_json, m)?)?;
    m.add_function(wrap_pyfunction!(objects_json, m)?)?;
    m.add_function(wrap_pyfunction!(kapandji_json, m)?)?;
    m.add_function(wrap_pyfunction!(workspace_volumes_json, m)?)?;
    m.add_function(wrap_pyfunction!(hertz_json, m)?)?;
    m.add_function(wrap_pyfunction!(experiments_json, m)?)?;
    m.add_function(wrap_pyfunction!(gestures_json, m)?)?;
    m.add_function(wrap_pyfunction!(plan_gesture_json, m)?)?;
    m.add_function(wrap_pyfunction!(batch_rows_json, m)?)?;
    m.add_function(wrap_pyfunction!(run_batch_json, m)?)?;
    m.add_function(wrap_pyfunction!(read_batch_json, m)?)?;
    m.add_function(wrap_pyfunction!(write_batch_json, m)?)?;
    Ok(())
}
