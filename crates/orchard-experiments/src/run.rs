//! The main job: every experiment of the paper's sections 3 and 5 in simulation, one report.
//!
//! [`run_experiments`] runs, in order: the Kapandji test and the fingertip workspaces
//! (`orchard-kinematics`), Table 2 ([`crate::table2::run_table2`]: one plan per group, then
//! the seeded static-hold and dynamic-test trials), Table 3 ([`crate::table3`]), the
//! graspable range ([`crate::range`]) and the joint-control responses ([`crate::control`]);
//! with an output directory it writes `results.json` (the [`ExperimentsReport`], SI units),
//! `report.md`, a self-contained `report.html` (figures inline as SVG) and every figure as SVG
//! and PNG. The same seed gives the same report (the timings aside).

use std::collections::BTreeMap;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::table2::{run_table2, Table2Options};
use crate::trials::TrialOptions;
use orchard_control::ControlParams;
use orchard_kinematics::kapandji::{kapandji_test, KapandjiOptions, KapandjiReport};
use orchard_kinematics::workspace::{
    planned_sample_count, sample_workspaces, Sampling, VolumeReport, WorkspaceOptions, Workspaces,
};
use orchard_model::{ActuatorVector, HandModel};
use orchard_object::Object;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::plan::{GraspPlan, PlanOptions};
use orchard_planning::range::RangeOptions;
use serde::Serialize;

use crate::control::{control_experiment, ControlOptions, ControlReport};
use crate::range::{range_experiment, RangeSection};
use crate::table3::{table3, Table3Report};

/// Why the experiments could not run: bad input or options (`Input`), or files that could not
/// be written (`Io`). Outcomes of the experiments themselves are in the report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Input(String),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

impl RunError {
    /// A bad-input error from any message.
    pub fn input(e: impl Display) -> RunError {
        RunError::Input(e.to_string())
    }
    fn io(path: &Path, e: impl Display) -> RunError {
        RunError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// Settings of [`run_experiments`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentOptions {
    /// Trials per Table 2 group (paper: 3; it replaces `table2.trials.trials`).
    pub trials: usize,
    /// Seed of every sampled quantity (placement search, sensor noise).
    pub seed: u64,
    /// Where to write the files (`None`: compute only).
    pub out_dir: Option<PathBuf>,
    /// Workspace samples per finger.
    pub workspace_samples: u64,
    /// Workspace voxel edge, m.
    pub workspace_resolution_m: f64,
    /// Settings of every grasp plan (its search seed is replaced by `seed`).
    pub plan: PlanOptions,
    pub range: RangeOptions,
    pub control: ControlOptions,
    /// Settings of the Table 2 stability trials ([`crate::table2::run_table2`]; its plan
    /// options, trial count and seed are replaced by `plan`, `trials` and `seed`).
    pub table2: TrialOptions,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        ExperimentOptions {
            trials: 3,
            seed: 0,
            out_dir: None,
            workspace_samples: 200_000,
            workspace_resolution_m: 0.002,
            plan: PlanOptions::default(),
            range: RangeOptions::default(),
            control: ControlOptions::default(),
            table2: TrialOptions::default(),
        }
    }
}

impl ExperimentOptions {
    /// Reduced settings for a quick check (tests, a first look): 5000 workspace samples per
    /// finger at 4 mm, a small placement search, three range sizes (30, 60, 90 mm) with two
    /// gestures, 0.5 s step responses and a short gesture trace.
    pub fn quick() -> ExperimentOptions {
        let mut plan = PlanOptions::default();
        plan.search.samples = 4;
        plan.search.refine_rounds = 1;
        let mut control = ControlOptions::default();
        control.step.duration_s = 0.5;
        control.step.steady_window_s = 0.2;
        control.durations.hold_s = 0.3;
        control.record_every = 10;
        let mut table2 = TrialOptions::default();
        table2.static_hold.duration_s = 2.0;
        ExperimentOptions {
            table2,
            workspace_samples: 5_000,
            workspace_resolution_m: 0.004,
            range: RangeOptions {
                min_diameter_m: 0.030,
                max_diameter_m: 0.090,
                step_m: 0.030,
                gestures: Some(vec![
                    "three_finger_pinch".into(),
                    "four_finger_grasp".into(),
                ]),
                plan: plan.clone(),
            },
            plan,
            control,
            ..ExperimentOptions::default()
        }
    }

    /// Checks the options (each error names the field).
    pub fn validate(&self) -> Result<(), RunError> {
        if !(1..=1000).contains(&self.trials) {
            return Err(RunError::Input(format!(
                "trials: must be in [1, 1000], got {}",
                self.trials
            )));
        }
        if !(1000..=100_000_000).contains(&self.workspace_samples) {
            return Err(RunError::Input(format!(
                "workspace_samples: must be in [1000, 1e8], got {}",
                self.workspace_samples
            )));
        }
        let r = self.workspace_resolution_m;
        if !(r.is_finite() && (1e-4..=0.05).contains(&r)) {
            return Err(RunError::Input(format!(
                "workspace_resolution_m: must be in [0.0001, 0.05] m, got {r}"
            )));
        }
        self.range.diameters().map_err(RunError::input)?;
        Ok(())
    }
}

/// Progress of the run: a stage starts with its number of steps, steps advance.
pub trait Progress: Sync {
    fn stage(&self, name: &str, total: u64);
    fn advance(&self, steps: u64);
}

/// No progress display.
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
}

/// The workspace section.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorkspaceSection {
    pub samples_per_finger: u64,
    pub volumes: VolumeReport,
}

/// One Table 2 group in the format.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Group {
    pub group: String,
    pub gesture: String,
    pub object: String,
    /// Successes over trials, 0..=1.
    pub success_rate: f64,
    pub paper_success_rate: f64,
    pub trials: usize,
    /// The reasons of the failed trials.
    pub failures: Vec<String>,
    pub status: String,
    pub dynamic_margin: Option<f64>,
    pub agrees_with_paper: bool,
}

/// The Table 2 section.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Section {
    /// How the rates were obtained.
    pub method: String,
    pub groups: Vec<Table2Group>,
    pub agreements: usize,
}

/// Everything [`run_experiments`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentsReport {
    pub hand: String,
    pub seed: u64,
    pub trials: usize,
    pub kapandji: KapandjiReport,
    pub workspace: WorkspaceSection,
    pub table2: Table2Section,
    pub table3: Table3Report,
    pub range: RangeSection,
    pub control: ControlReport,
    /// Files written, relative to the output directory.
    pub files: Vec<String>,
    /// Seconds per stage.
    pub timings_s: BTreeMap<String, f64>,
    pub elapsed_s: f64,
}

/// Figures of the run: (file stem, title, SVG text), written and inlined by the report.
pub(crate) struct Figures {
    pub svg: Vec<(String, String)>,
}

/// The plan whose gesture trace the control section shows: the Table 3 four-finger enveloping
/// grasp when it has a static grip, else the first Table 3 plan with one; with its preshape.
fn control_plan<'a>(
    model: &HandModel,
    library: &GestureLibrary,
    t3: &'a Table3Report,
) -> Result<Option<(&'a GraspPlan, ActuatorVector)>, RunError> {
    let has_grip = |p: &GraspPlan| {
        p.analysis
            .as_ref()
            .and_then(|a| a.force_optimization.as_ref())
            .is_some_and(|f| f.forces.is_some())
    };
    let plan = t3
        .plans
        .iter()
        .filter(|p| has_grip(p))
        .find(|p| p.gesture == "four_finger_grasp")
        .or_else(|| t3.plans.iter().find(|p| has_grip(p)));
    let Some(plan) = plan else {
        return Ok(None);
    };
    let resolved = library
        .gesture(&plan.gesture)
        .and_then(|g| g.validate_for(model))
        .map_err(RunError::input)?;
    Ok(Some((plan, resolved.preshape().clone())))
}

/// The least cone margin over the dynamic tests of the trials that got that far, N.
fn least_dynamic_margin(trials: &[crate::trials::Trial]) -> Option<f64> {
    trials
        .iter()
        .filter_map(|t| t.dynamic.as_ref())
        .flat_map(|d| d.directions.iter().filter_map(|r| r.least_cone_margin_n))
        .reduce(f64::min)
}

fn write(path: &Path, text: &str) -> Result<(), RunError> {
    std::fs::write(path, text).map_err(|e| RunError::io(path, e))
}

/// Runs every experiment on `model` (see the module docs). Errors: bad options, data files
/// that do not fit the model, files that cannot be written.
pub fn run_experiments(
    model: &HandModel,
    options: &ExperimentOptions,
    progress: &dyn Progress,
) -> Result<ExperimentsReport, RunError> {
    let start = Instant::now();
    options.validate()?;
    let mut timings = BTreeMap::new();
    let library = GestureLibrary::builtin();
    let objects: Vec<Object> = orchard_object::builtin_objects();
    let mut plan_options = options.plan.clone();
    plan_options.search.seed = options.seed;

    // Kapandji.
    let t = Instant::now();
    progress.stage("kapandji", 1);
    let kapandji = kapandji_test(model, &KapandjiOptions::default()).map_err(RunError::input)?;
    progress.advance(1);
    timings.insert("kapandji".to_string(), t.elapsed().as_secs_f64());

    // Workspace.
    let t = Instant::now();
    let ws_options = WorkspaceOptions {
        sampling: Sampling::Halton {
            samples_per_finger: options.workspace_samples,
        },
        ..WorkspaceOptions::default()
    };
    progress.stage(
        "workspace",
        planned_sample_count(model, &ws_options).map_err(RunError::input)?,
    );
    let workspaces: Workspaces =
        sample_workspaces(model, &ws_options, &|n| progress.advance(n)).map_err(RunError::input)?;
    let volumes = workspaces
        .volumes(options.workspace_resolution_m)
        .map_err(RunError::input)?;
    timings.insert("workspace".to_string(), t.elapsed().as_secs_f64());

    // Table 2: one plan per group, then the stability trials (eq. 38).
    let t = Instant::now();
    let groups = library.table2().len();
    progress.stage("table 2", (groups * (1 + options.trials)) as u64);
    let t2 = run_table2(
        model,
        &library,
        &objects,
        &ControlParams::builtin(),
        &Table2Options {
            plan: plan_options.clone(),
            trials: TrialOptions {
                trials: options.trials,
                seed: options.seed,
                ..options.table2.clone()
            },
        },
        &|_, _| progress.advance(1),
    )
    .map_err(RunError::input)?;
    let table2 = Table2Section {
        method: format!(
            "one grasp plan per group, then {} seeded trials of the held grasp (placement, \
             friction and mass perturbed): success = the {} s static hold and the 1.8 m/s² \
             dynamic test both pass; success_rate = N_s / N (eq. 38)",
            options.trials, options.table2.static_hold.duration_s
        ),
        agreements: t2.agreements,
        groups: t2
            .groups
            .iter()
            .map(|g| Table2Group {
                group: g.group.clone(),
                gesture: g.gesture.clone(),
                object: g.object.clone(),
                success_rate: g.success_rate,
                paper_success_rate: g.paper_success_rate,
                trials: g.trials.len(),
                failures: g.failures.clone(),
                status: g.plan_status.clone(),
                dynamic_margin: least_dynamic_margin(&g.trials),
                agrees_with_paper: g.agrees_with_paper,
            })
            .collect(),
    };
    timings.insert("table2".to_string(), t.elapsed().as_secs_f64());

    // Table 3.
    let t = Instant::now();
    let columns = library.table3().map_or(0, |t| t.columns().len());
    progress.stage("table 3", columns as u64);
    let t3 = table3(model, &library, &objects, &plan_options, &|| {
        progress.advance(1)
    })?;
    timings.insert("table3".to_string(), t.elapsed().as_secs_f64());

    // Range.
    let t = Instant::now();
    let mut range_options = options.range.clone();
    range_options.plan.search.seed = options.seed;
    let sizes = range_options.diameters().map_err(RunError::input)?.len();
    let gestures = range_options
        .gestures
        .as_ref()
        .map_or(library.gestures().len(), |g| g.len());
    progress.stage("range", (sizes * gestures) as u64);
    let range = range_experiment(model, &library, &objects, &range_options, &|n| {
        progress.advance(n as u64)
    })?;
    timings.insert("range".to_string(), t.elapsed().as_secs_f64());

    // Control: step responses and the trace of the Table 3 four-finger grasp (or the first
    // Table 3 gesture with a static grip).
    let t = Instant::now();
    progress.stage("control", 1);
    let params = ControlParams::builtin();
    let control_plan = control_plan(model, &library, &t3)?;
    let control_run = control_experiment(
        model,
        &params,
        control_plan.as_ref().map(|(p, u)| (*p, u)),
        &options.control,
        options.seed,
    )?;
    progress.advance(1);
    timings.insert("control".to_string(), t.elapsed().as_secs_f64());

    let mut report = ExperimentsReport {
        hand: model.name().to_string(),
        seed: options.seed,
        trials: options.trials,
        kapandji,
        workspace: WorkspaceSection {
            samples_per_finger: options.workspace_samples,
            volumes,
        },
        table2,
        table3: t3,
        range,
        control: control_run.report.clone(),
        files: Vec::new(),
        timings_s: timings,
        elapsed_s: 0.0,
    };

    if let Some(dir) = &options.out_dir {
        progress.stage("report", 1);
        std::fs::create_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
        let figures = crate::report::figures(model, &report, &workspaces, &control_run, dir)?;
        let mut files: Vec<String> = figures
            .svg
            .iter()
            .flat_map(|(stem, _)| [format!("{stem}.svg"), format!("{stem}.png")])
            .collect();
        files.extend(["results.json", "report.md", "report.html"].map(String::from));
        report.files = files;
        report.elapsed_s = start.elapsed().as_secs_f64();
        let md = crate::report::markdown::render(&report);
        write(&dir.join("report.md"), &md)?;
        write(
            &dir.join("report.html"),
            &crate::report::html::render(&md, &figures.svg),
        )?;
        let json = serde_json::to_string_pretty(&report).map_err(RunError::input)?;
        write(&dir.join("results.json"), &(json + "\n"))?;
        progress.advance(1);
    }
    report.elapsed_s = start.elapsed().as_secs_f64();
    Ok(report)
}
