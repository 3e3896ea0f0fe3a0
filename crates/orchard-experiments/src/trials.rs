//! Perturbed trials of one grasp and the success rate of eq. (38), `S = N_s / N`.
//!
//! Each trial perturbs, from a ChaCha8 stream seeded with the run's seed and the trial's
//! index: the object's placement (translation uniform in +-`placement_m` per axis of H,
//! rotation about a uniformly random axis through the object's centre by an angle uniform in
//! +-`rotation_rad`), every friction coefficient (times a factor uniform in
//! `1 +- friction`) and the mass (times `1 +- mass`). The hand then closes again from the
//! gesture's preshape on the perturbed placement (`orchard_planning::plan::close_at`, no
//! search; a draw that puts the object into the open hand is first pushed out of it, since a
//! placement cannot overlap the hand), the analysis gives the actuator torques that hold the
//! weight (the held grip of `orchard_grasp::analysis`, the controller's feed-forward), the hand
//! squeezes ([`crate::stability::HeldGrasp`]) and is tested: success is static and dynamic
//! stability (section 5.1), judged on the contacts the hand made. An expected contact the
//! closing missed is not a failure by itself: it is noted with the trial
//! ([`PlacementNotes`]) and named in its failure reason when the trial fails. A failure says
//! why (the closing, the contacts, the hold or the move).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orchard_control::ControlParams;
use orchard_geometry::GeometryModel;
use orchard_grasp::analysis::{analyze_grasp, AnalysisOptions, AnalysisParts};
use orchard_model::HandModel;
use orchard_object::Object;
use orchard_planning::plan::{close_at, PlanOptions, PlanTarget};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::stability::{
    dynamic_test, static_hold, subset_problem, DynamicOptions, DynamicReport, ExperimentError,
    HeldGrasp, SqueezeOptions, StaticHoldOptions, StaticHoldReport,
};

/// Ranges of the perturbations (paper: not given; the issue's +-2 mm, +-5 deg, +-20 %, +-5 %).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Perturbations {
    pub placement_m: f64,
    pub rotation_rad: f64,
    /// Relative range of the friction coefficient.
    pub friction: f64,
    /// Relative range of the mass.
    pub mass: f64,
}

impl Default for Perturbations {
    fn default() -> Self {
        Perturbations {
            placement_m: 0.002,
            rotation_rad: 5f64.to_radians(),
            friction: 0.2,
            mass: 0.05,
        }
    }
}

/// Settings of the trials.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrialOptions {
    /// Trials per grasp (paper: 3).
    pub trials: usize,
    pub seed: u64,
    pub perturbations: Perturbations,
    pub squeeze: SqueezeOptions,
    pub static_hold: StaticHoldOptions,
    pub dynamic: DynamicOptions,
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions {
            trials: 3,
            seed: 0,
            perturbations: Perturbations::default(),
            squeeze: SqueezeOptions::default(),
            static_hold: StaticHoldOptions::default(),
            dynamic: DynamicOptions::default(),
        }
    }
}

/// One trial's draw.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Perturbation {
    /// m, H.
    pub translation_m: [f64; 3],
    /// Rotation vector (axis times angle), rad, H.
    pub rotation_rad: [f64; 3],
    pub friction_scale: f64,
    pub mass_scale: f64,
}

impl Perturbation {
    /// No perturbation.
    pub const NONE: Perturbation = Perturbation {
        translation_m: [0.0; 3],
        rotation_rad: [0.0; 3],
        friction_scale: 1.0,
        mass_scale: 1.0,
    };

    /// The draw of trial `index` for `seed` (module docs).
    pub fn draw(seed: u64, index: usize, ranges: &Perturbations) -> Perturbation {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64 + 1);
        let mut sym = |r: f64| {
            if r > 0.0 {
                rng.random_range(-r..=r)
            } else {
                0.0
            }
        };
        let translation_m = [
            sym(ranges.placement_m),
            sym(ranges.placement_m),
            sym(ranges.placement_m),
        ];
        let angle = sym(ranges.rotation_rad);
        let friction_scale = 1.0 + sym(ranges.friction);
        let mass_scale = 1.0 + sym(ranges.mass);
        // A uniformly random axis: a point drawn uniformly in the unit ball (by rejection from
        // the cube), normalised.
        let axis = loop {
            let v = Vector3::new(sym(1.0), sym(1.0), sym(1.0));
            let n = v.norm();
            if n > 1e-3 && n <= 1.0 {
                break v / n;
            }
        };
        Perturbation {
            translation_m,
            rotation_rad: (axis * angle).into(),
            friction_scale,
            mass_scale,
        }
    }

    /// The perturbed placement: `nominal` moved by the translation and turned about the
    /// object's centre, both in H.
    pub fn apply(&self, nominal: &Isometry3<f64>) -> Isometry3<f64> {
        let rot = UnitQuaternion::from_scaled_axis(Vector3::from(self.rotation_rad));
        let t = nominal.translation.vector + Vector3::from(self.translation_m);
        Isometry3::from_parts(Translation3::from(t), rot * nominal.rotation)
    }
}

/// What the perturbed placement did to the grasp before it was tested.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlacementNotes {
    /// How far the object was pushed out of the open hand, m (0: the draw was clear of it).
    pub cleared_m: f64,
    /// The gesture's expected contacts the closing did not make (`None`: all made). Not a
    /// failure by itself: success is static and dynamic stability (section 5.1).
    pub missing_contacts: Option<String>,
}

/// One trial.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trial {
    pub index: usize,
    pub perturbation: Perturbation,
    /// `None` when the hand did not close on the object.
    pub placement: Option<PlacementNotes>,
    pub success: bool,
    /// Why not, when it failed.
    pub reason: Option<String>,
    /// `None` when the hand did not get to hold the object.
    pub static_hold: Option<StaticHoldReport>,
    pub dynamic: Option<DynamicReport>,
}

/// The trials of one grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrialsReport {
    pub trials: Vec<Trial>,
    pub successes: usize,
    /// `N_s / N` (eq. 38), in [0, 1].
    pub success_rate: f64,
    /// `trial k: reason` for every failed trial.
    pub failures: Vec<String>,
}

/// What stays fixed over the trials of one grasp.
pub struct TrialSetup<'a> {
    pub model: &'a HandModel,
    pub geometry: &'a GeometryModel,
    pub target: &'a PlanTarget,
    pub object: &'a Object,
    pub plan_options: &'a PlanOptions,
    /// The planned placement, O in H.
    pub nominal: Isometry3<f64>,
    pub control: &'a ControlParams,
}

/// Closes the hand on the perturbed placement and squeezes: the held grasp and what the
/// placement did (`orchard_planning::plan::close_at`: an object placed into the open hand is
/// pushed out of it first; a missing expected contact is noted, not a failure), or why not.
pub fn held_grasp(
    setup: &TrialSetup<'_>,
    p: &Perturbation,
    squeeze: &SqueezeOptions,
    seed: u64,
) -> Result<Result<(HeldGrasp, PlacementNotes), String>, ExperimentError> {
    let mass = setup
        .object
        .mass()
        .ok_or_else(|| ExperimentError::invalid("object.mass", "an object to hold needs a mass"))?;
    let object = setup
        .object
        .clone()
        .with_mass(mass * p.mass_scale)
        .map_err(|e| ExperimentError::invalid("object.mass", e.to_string()))?;
    let pose = p.apply(&setup.nominal);
    let closed = close_at(
        setup.model,
        setup.geometry,
        setup.target,
        &object,
        setup.plan_options,
        &pose,
    )?;
    if let Some(f) = closed.failure {
        return Ok(Err(f.to_string()));
    }
    let notes = PlacementNotes {
        cleared_m: closed.cleared_m,
        missing_contacts: closed.formation.as_ref().map(|f| f.to_string()),
    };
    let problem = closed.problem.expect("built when there is no failure");
    let all: Vec<usize> = (0..problem.contacts().len()).collect();
    let problem = subset_problem(&problem, &all, p.friction_scale)?;
    let servo = crate::stability::held::servo_for(setup.model, setup.control, seed)?;
    // The feed-forward: the actuator torques of the held grip the analysis expects (the grip
    // optimised under the weight with the held-grip friction safety factor).
    let analysis = analyze_grasp(
        &problem,
        &AnalysisOptions {
            parts: AnalysisParts::FORCES_ONLY,
            ..setup.plan_options.analysis
        },
    )?;
    let Some(feedforward) = orchard_planning::squeeze::expected_actuator_torques(&analysis) else {
        let missing = notes
            .missing_contacts
            .as_ref()
            .map(|m| format!("; closing: {m}"))
            .unwrap_or_default();
        return Ok(Err(format!(
            "the analysis finds no contact forces that hold the weight ({}){missing}",
            analysis
                .force_optimization
                .as_ref()
                .map(|r| r.status.to_string())
                .unwrap_or_default()
        )));
    };
    let held = HeldGrasp::new(
        problem,
        closed.closing.actuator_positions.clone(),
        &setup.target.synergy,
        &closed.contact_gaps,
        &servo,
        (feedforward.len() == servo.actuator_count()).then_some(feedforward),
        closed.hand_from_object,
        setup.target.gravity_h,
        squeeze,
    )?;
    Ok(Ok((held, notes)))
}

/// Runs trial `index` (module docs).
pub fn run_trial(
    setup: &TrialSetup<'_>,
    options: &TrialOptions,
    index: usize,
) -> Result<Trial, ExperimentError> {
    let p = Perturbation::draw(options.seed, index, &options.perturbations);
    let seed = options.seed.wrapping_mul(1000).wrapping_add(index as u64);
    let (held, placement) = match held_grasp(setup, &p, &options.squeeze, seed)? {
        Ok(h) => h,
        Err(reason) => {
            return Ok(Trial {
                index,
                perturbation: p,
                placement: None,
                success: false,
                reason: Some(format!("no grasp: {reason}")),
                static_hold: None,
                dynamic: None,
            })
        }
    };
    let hold = static_hold(
        setup.model,
        &held,
        setup.control,
        &options.static_hold,
        seed,
    )?;
    let dynamic = dynamic_test(setup.model, &held, setup.control, &options.dynamic, seed)?;
    let mut reasons = Vec::new();
    if let Some(f) = &hold.failure {
        reasons.push(format!("static: {f}"));
    }
    if !dynamic.stable {
        reasons.push(format!("dynamic: {}", dynamic.failures.join("; ")));
    }
    // A missing contact explains a failure; it is not one by itself.
    if let Some(missing) = placement
        .missing_contacts
        .as_ref()
        .filter(|_| !reasons.is_empty())
    {
        reasons.push(format!("closing: {missing}"));
    }
    Ok(Trial {
        index,
        perturbation: p,
        placement: Some(placement),
        success: reasons.is_empty(),
        reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
        static_hold: Some(hold),
        dynamic: Some(dynamic),
    })
}

/// Runs `options.trials` trials; `progress(done, total)` after each.
pub fn run_trials(
    setup: &TrialSetup<'_>,
    options: &TrialOptions,
    progress: &dyn Fn(usize, usize),
) -> Result<TrialsReport, ExperimentError> {
    let mut trials = Vec::with_capacity(options.trials);
    for k in 0..options.trials {
        trials.push(run_trial(setup, options, k)?);
        progress(k + 1, options.trials);
    }
    Ok(summarise(trials))
}

/// Successes, `S` and the failure list of `trials`.
pub fn summarise(trials: Vec<Trial>) -> TrialsReport {
    let successes = trials.iter().filter(|t| t.success).count();
    let failures = trials
        .iter()
        .filter_map(|t| {
            t.reason
                .as_ref()
                .map(|r| format!("trial {}: {r}", t.index + 1))
        })
        .collect();
    TrialsReport {
        success_rate: if trials.is_empty() {
            0.0
        } else {
            successes as f64 / trials.len() as f64
        },
        successes,
        failures,
        trials,
    }
}
