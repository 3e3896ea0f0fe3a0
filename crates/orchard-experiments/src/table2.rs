//! The paper's Table 2 in simulation: the nine groups (gesture on object), each planned once
//! (`orchard_planning::plan::plan_grasp` on the gesture's target) and then tried `N` times
//! with seeded perturbations ([`crate::trials`]); the success rate per group next to the
//! paper's (eq. 38: a-f, h, i 100 %, g 0 %), with the reason of every failure.
//!
//! Deterministic for a seed: group `k` uses the seed `seed + k`.

use orchard_control::ControlParams;
use orchard_geometry::GeometryModel;
use orchard_model::HandModel;
use orchard_object::Object;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_target;
use orchard_planning::plan::{plan_grasp, PlanOptions};
use serde::Serialize;

use crate::stability::ExperimentError;
use crate::trials::{run_trial, summarise, Trial, TrialOptions, TrialSetup};

/// One Table 2 group.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Group {
    /// `a` to `i`.
    pub group: String,
    pub gesture: String,
    pub object: String,
    /// `N_s / N` of the model, in [0, 1].
    pub success_rate: f64,
    /// The paper's success rate, in [0, 1].
    pub paper_success_rate: f64,
    pub trials: Vec<Trial>,
    /// `trial k: reason` for each failed trial.
    pub failures: Vec<String>,
    /// The plan's status (the nominal placement the trials perturb), in words.
    pub plan_status: String,
    /// The model's rate on the same side of 50 % as the paper's.
    pub agrees_with_paper: bool,
}

/// The Table 2 experiment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Report {
    pub groups: Vec<Table2Group>,
    pub trials_per_group: usize,
    pub seed: u64,
    /// Groups whose outcome agrees with the paper's.
    pub agreements: usize,
    pub elapsed_s: f64,
}

/// Settings of [`run_table2`].
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Table2Options {
    pub plan: PlanOptions,
    pub trials: TrialOptions,
}

/// Runs the Table 2 groups of `library` on `objects` (module docs). `progress(done, total)`
/// counts plans and trials (`total = groups * (1 + trials)`).
pub fn run_table2(
    model: &HandModel,
    library: &GestureLibrary,
    objects: &[Object],
    control: &ControlParams,
    options: &Table2Options,
    progress: &dyn Fn(usize, usize),
) -> Result<Table2Report, ExperimentError> {
    let start = std::time::Instant::now();
    let geometry = GeometryModel::from_hand(model)
        .map_err(|e| ExperimentError::invalid("model.collision", e.to_string()))?;
    let rows = library.table2();
    let total = rows.len() * (1 + options.trials.trials);
    let mut done = 0;
    let mut groups = Vec::with_capacity(rows.len());
    for (k, row) in rows.iter().enumerate() {
        let object = orchard_object::find_object(objects, &row.object)
            .map_err(|e| ExperimentError::invalid("objects", e.to_string()))?;
        let gesture = library
            .gesture(&row.gesture)
            .map_err(|e| ExperimentError::invalid("gesture", e.to_string()))?
            .validate_for(model)
            .map_err(|e| ExperimentError::invalid("gesture", e.to_string()))?;
        let target = plan_target(&gesture, object)?;
        let plan = plan_grasp(model, &geometry, &target, object, &options.plan)?;
        done += 1;
        progress(done, total);
        let setup = TrialSetup {
            model,
            geometry: &geometry,
            target: &target,
            object,
            plan_options: &options.plan,
            nominal: plan.hand_from_object(),
            control,
        };
        let trial_options = TrialOptions {
            seed: options.trials.seed.wrapping_add(k as u64),
            ..options.trials.clone()
        };
        let mut trials = Vec::with_capacity(trial_options.trials);
        for t in 0..trial_options.trials {
            trials.push(run_trial(&setup, &trial_options, t)?);
            done += 1;
            progress(done, total);
        }
        let summary = summarise(trials);
        let agrees = (summary.success_rate >= 0.5) == (row.paper_success_rate >= 0.5);
        groups.push(Table2Group {
            group: row.group.clone(),
            gesture: row.gesture.clone(),
            object: row.object.clone(),
            success_rate: summary.success_rate,
            paper_success_rate: row.paper_success_rate,
            trials: summary.trials,
            failures: summary.failures,
            plan_status: plan.status.to_string(),
            agrees_with_paper: agrees,
        });
    }
    let agreements = groups.iter().filter(|g| g.agrees_with_paper).count();
    Ok(Table2Report {
        groups,
        trials_per_group: options.trials.trials,
        seed: options.trials.seed,
        agreements,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
