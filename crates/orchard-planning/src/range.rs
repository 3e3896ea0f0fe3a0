//! The graspable range (paper section 5.1: "spherical fruit of 26-90 mm and 11-238 g"): every
//! gesture of a library planned on spheres of a sweep of diameters, the best outcome per size,
//! and the smallest and largest diameter the model finds at least one gesture `stable` for.
//!
//! # The spheres
//! Sphere `k` has diameter `d_k = min + k * step` (m) up to `max`, the material `citrus_peel`
//! and the mass `rho * pi d^3 / 6` with the **citrus density** `rho` of the paper's Table 2
//! ([`citrus_density`]): the pooled density `sum m_i / sum V_i` of the Table 2 objects that are
//! citrus, i.e. spheres of the material `citrus_peel` (with `data/objects.toml`: the 38, 61,
//! 90 and 58 mm citrus, 593 g in 631 cm³, about 939 kg/m³). The pooled ratio weighs every fruit
//! by its volume, as one bag of fruit weighed at once would; the single fruits range from
//! 741 kg/m³ (the 90 mm "ugly orange") to 1392 kg/m³ (the 38 mm citrus).
//!
//! # What is reported
//! Per size: every gesture's status (with its reason) and dynamic margin, the best gesture by
//! the plan ranking of [`crate::plan`] (status rank first, then the least cone margin of the
//! held grip through the 1.8 m/s² cases), and the gestures that are `stable`. Over the sweep:
//! `min_diameter_m` and `max_diameter_m`, the extremes of the sizes with at least one stable
//! gesture (`None` when there is none), and the sizes between them with none (`gaps_m`):
//! what the model finds, nothing listed by hand. The paper's range is kept alongside.
//!
//! Frames and units: SI (m, kg, N); the spheres are placed by each gesture's own rule
//! ([`crate::gesture_plan::plan_target`]), in the hand frame H.

use std::time::Instant;

use orchard_geometry::GeometryModel;
use orchard_model::HandModel;
use orchard_object::{Object, Shape};
use rayon::prelude::*;
use serde::Serialize;

use crate::gesture::{GestureLibrary, ResolvedGesture};
use crate::gesture_plan::plan_target;
use crate::plan::{plan_grasp, GraspPlan, PlanOptions, PlanStatus};
use crate::PlanningError;

/// The material of the swept spheres (a name in `data/materials.toml`).
pub const CITRUS_MATERIAL: &str = "citrus_peel";

/// The paper's graspable sphere diameters, m (section 5.1 and the conclusions: 26-90 mm).
pub const PAPER_DIAMETER_RANGE_M: [f64; 2] = [0.026, 0.090];
/// The paper's graspable sphere masses, kg (the abstract's 11-238 g; Table 2's heaviest fruit
/// is 283 g, docs/paper-notes.md erratum 8).
pub const PAPER_MASS_RANGE_KG: [f64; 2] = [0.011, 0.238];

/// The citrus density of Table 2 and where it comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CitrusDensity {
    /// Pooled density `sum m / sum V`, kg/m³.
    pub density_kg_m3: f64,
    /// The Table 2 objects it pools (citrus-peel spheres), with their own densities.
    pub fruit: Vec<FruitDensity>,
    /// How it was derived, in words.
    pub method: String,
}

/// One Table 2 fruit in the density estimate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FruitDensity {
    pub object: String,
    pub diameter_m: f64,
    pub mass_kg: f64,
    pub volume_m3: f64,
    pub density_kg_m3: f64,
}

/// The citrus density of the Table 2 objects of `library` found in `objects` (see the module
/// docs). Errors: a Table 2 object missing from `objects`, or no citrus sphere among them.
pub fn citrus_density(
    library: &GestureLibrary,
    objects: &[Object],
) -> Result<CitrusDensity, PlanningError> {
    let mut fruit: Vec<FruitDensity> = Vec::new();
    for row in library.table2() {
        let object = orchard_object::find_object(objects, &row.object)
            .map_err(|e| PlanningError::invalid("table2.object", e.to_string()))?;
        if fruit.iter().any(|f| f.object == object.name()) {
            continue;
        }
        let (Some(Shape::Sphere { radius }), Some(mass)) = (object.shape(), object.mass()) else {
            continue;
        };
        if object.material() != Some(CITRUS_MATERIAL) {
            continue;
        }
        let volume = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        fruit.push(FruitDensity {
            object: object.name().to_string(),
            diameter_m: 2.0 * radius,
            mass_kg: mass,
            volume_m3: volume,
            density_kg_m3: mass / volume,
        });
    }
    if fruit.is_empty() {
        return Err(PlanningError::invalid(
            "table2",
            format!(
                "no Table 2 object is a sphere of material {CITRUS_MATERIAL}: no citrus density"
            ),
        ));
    }
    let mass: f64 = fruit.iter().map(|f| f.mass_kg).sum();
    let volume: f64 = fruit.iter().map(|f| f.volume_m3).sum();
    Ok(CitrusDensity {
        density_kg_m3: mass / volume,
        method: format!(
            "pooled density sum(m) / sum(V) of the {} Table 2 objects that are spheres of {CITRUS_MATERIAL} ({})",
            fruit.len(),
            fruit
                .iter()
                .map(|f| f.object.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        fruit,
    })
}

/// Settings of [`graspable_range`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RangeOptions {
    /// Smallest diameter, m (default 15 mm).
    pub min_diameter_m: f64,
    /// Largest diameter, m (default 110 mm).
    pub max_diameter_m: f64,
    /// Diameter step, m (default 5 mm).
    pub step_m: f64,
    /// Gestures to plan (`None`: every gesture of the library).
    pub gestures: Option<Vec<String>>,
    /// Settings of every plan.
    pub plan: PlanOptions,
}

impl Default for RangeOptions {
    fn default() -> Self {
        RangeOptions {
            min_diameter_m: 0.015,
            max_diameter_m: 0.110,
            step_m: 0.005,
            gestures: None,
            plan: PlanOptions::default(),
        }
    }
}

impl RangeOptions {
    /// The swept diameters, m.
    pub fn diameters(&self) -> Result<Vec<f64>, PlanningError> {
        let (lo, hi, step) = (self.min_diameter_m, self.max_diameter_m, self.step_m);
        if !(lo.is_finite() && (1e-3..=1.0).contains(&lo)) {
            return Err(PlanningError::invalid(
                "min_diameter_m",
                format!("must be in [0.001, 1] m, got {lo}"),
            ));
        }
        if !(hi.is_finite() && lo <= hi && hi <= 1.0) {
            return Err(PlanningError::invalid(
                "max_diameter_m",
                format!("must be in [min_diameter_m = {lo}, 1] m, got {hi}"),
            ));
        }
        if !(step.is_finite() && step >= 1e-4) {
            return Err(PlanningError::invalid(
                "step_m",
                format!("must be finite and >= 0.0001 m, got {step}"),
            ));
        }
        let n = ((hi - lo) / step + 1e-9).floor() as usize + 1;
        if n > 2000 {
            return Err(PlanningError::invalid(
                "step_m",
                format!("{n} sizes: at most 2000 (a larger step)"),
            ));
        }
        Ok((0..n).map(|k| lo + k as f64 * step).collect())
    }
}

/// One gesture on one sphere.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GestureOutcome {
    pub gesture: String,
    /// The status name (`stable`, `infeasible`, ...).
    pub status: String,
    /// Why, when not stable.
    pub reason: Option<String>,
    pub stable: bool,
    /// Least cone margin of the held grip over the dynamic cases, N.
    pub dynamic_margin: Option<f64>,
    pub contacts: usize,
    /// The plan's status rank (5 stable ... 0 unreachable, [`PlanStatus::rank`]).
    #[serde(skip)]
    rank: u8,
}

/// One size of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RangePoint {
    pub diameter_m: f64,
    pub mass_kg: f64,
    /// The best gesture by the plan ranking (status, then margin).
    pub best_gesture: String,
    pub best_status: String,
    /// The best gesture's dynamic margin, N.
    pub best_margin: Option<f64>,
    /// The gestures that plan to `stable`.
    pub stable_gestures: Vec<String>,
    /// Every gesture, in library order.
    pub outcomes: Vec<GestureOutcome>,
}

impl RangePoint {
    /// At least one gesture is stable.
    pub fn graspable(&self) -> bool {
        !self.stable_gestures.is_empty()
    }
}

/// The result of [`graspable_range`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RangeReport {
    pub density: CitrusDensity,
    /// The smallest diameter with a stable gesture, m.
    pub min_diameter_m: Option<f64>,
    /// The largest diameter with a stable gesture, m.
    pub max_diameter_m: Option<f64>,
    /// The masses of those two spheres, kg.
    pub min_mass_kg: Option<f64>,
    pub max_mass_kg: Option<f64>,
    /// Sizes between the two with no stable gesture, m.
    pub gaps_m: Vec<f64>,
    pub paper_diameter_range_m: [f64; 2],
    pub paper_mass_range_kg: [f64; 2],
    pub gestures: Vec<String>,
    pub points: Vec<RangePoint>,
    /// Plans made.
    pub plans: usize,
    pub elapsed_s: f64,
}

impl RangeReport {
    /// The point of diameter `d` (within 1 µm), if swept.
    pub fn point(&self, diameter_m: f64) -> Option<&RangePoint> {
        self.points
            .iter()
            .find(|p| (p.diameter_m - diameter_m).abs() < 1e-6)
    }
}

/// A citrus sphere of diameter `d` (m) at `density` (kg/m³), named `sphere_<d in mm>mm`.
pub fn citrus_sphere(diameter_m: f64, density_kg_m3: f64) -> Result<Object, PlanningError> {
    let radius = 0.5 * diameter_m;
    let mass = density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let bad = |e: orchard_object::ObjectError| PlanningError::invalid("sphere", e.to_string());
    Object::new(format!("sphere_{:.1}mm", diameter_m * 1e3))
        .with_material(CITRUS_MATERIAL)
        .with_shape(Shape::Sphere { radius })
        .map_err(bad)?
        .with_mass(mass)
        .map_err(bad)
}

fn outcome(plan: &GraspPlan) -> GestureOutcome {
    let stable = plan.status.is_stable();
    GestureOutcome {
        gesture: plan.gesture.clone(),
        status: plan.status.name().to_string(),
        reason: match &plan.status {
            PlanStatus::Stable => None,
            s => Some(s.to_string()),
        },
        stable,
        dynamic_margin: plan.dynamic_margin,
        contacts: plan.contacts.len(),
        rank: plan.status.rank(),
    }
}

/// Better by the plan ranking: status rank, then dynamic margin (a margin beats none).
fn better(a: &GestureOutcome, b: &GestureOutcome) -> bool {
    if a.rank != b.rank {
        return a.rank > b.rank;
    }
    match (a.dynamic_margin, b.dynamic_margin) {
        (Some(x), Some(y)) => x > y,
        (Some(_), None) => true,
        _ => false,
    }
}

/// Sweeps the sphere sizes of `options` with the gestures of `library` (see the module docs).
/// The sizes are planned in parallel (rayon); `progress(n)` is called as sizes finish, with
/// the number of plans done. Errors: bad options, an unknown gesture name, a gesture that does
/// not fit `model`, a Table 2 object missing from `objects`.
pub fn graspable_range(
    model: &HandModel,
    library: &GestureLibrary,
    objects: &[Object],
    options: &RangeOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RangeReport, PlanningError> {
    let start = Instant::now();
    let diameters = options.diameters()?;
    let density = citrus_density(library, objects)?;
    let names: Vec<String> = match &options.gestures {
        Some(list) => list.clone(),
        None => library.names().into_iter().map(String::from).collect(),
    };
    if names.is_empty() {
        return Err(PlanningError::invalid("gestures", "no gesture to plan"));
    }
    let resolved: Vec<ResolvedGesture> = names
        .iter()
        .map(|n| {
            library
                .gesture(n)
                .and_then(|g| g.validate_for(model))
                .map_err(|e| PlanningError::invalid("gestures", e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let geometry = GeometryModel::from_hand(model)
        .map_err(|e| PlanningError::invalid("model.collision", e.to_string()))?;

    let points: Vec<RangePoint> = diameters
        .par_iter()
        .map(|&d| -> Result<RangePoint, PlanningError> {
            let sphere = citrus_sphere(d, density.density_kg_m3)?;
            let mut outcomes = Vec::with_capacity(resolved.len());
            for g in &resolved {
                let target = plan_target(g, &sphere)?;
                let plan = plan_grasp(model, &geometry, &target, &sphere, &options.plan)?;
                outcomes.push(outcome(&plan));
            }
            progress(outcomes.len());
            let mut best = 0;
            for (i, o) in outcomes.iter().enumerate() {
                if better(o, &outcomes[best]) {
                    best = i;
                }
            }
            Ok(RangePoint {
                diameter_m: d,
                mass_kg: sphere.mass().unwrap_or(0.0),
                best_gesture: outcomes[best].gesture.clone(),
                best_status: outcomes[best].status.clone(),
                best_margin: outcomes[best].dynamic_margin,
                stable_gestures: outcomes
                    .iter()
                    .filter(|o| o.stable)
                    .map(|o| o.gesture.clone())
                    .collect(),
                outcomes,
            })
        })
        .collect::<Result<_, _>>()?;

    let graspable: Vec<&RangePoint> = points.iter().filter(|p| p.graspable()).collect();
    let (min_p, max_p) = (graspable.first().copied(), graspable.last().copied());
    let gaps_m = match (min_p, max_p) {
        (Some(lo), Some(hi)) => points
            .iter()
            .filter(|p| p.diameter_m > lo.diameter_m && p.diameter_m < hi.diameter_m)
            .filter(|p| !p.graspable())
            .map(|p| p.diameter_m)
            .collect(),
        _ => Vec::new(),
    };
    Ok(RangeReport {
        min_diameter_m: min_p.map(|p| p.diameter_m),
        max_diameter_m: max_p.map(|p| p.diameter_m),
        min_mass_kg: min_p.map(|p| p.mass_kg),
        max_mass_kg: max_p.map(|p| p.mass_kg),
        gaps_m,
        paper_diameter_range_m: PAPER_DIAMETER_RANGE_M,
        paper_mass_range_kg: PAPER_MASS_RANGE_KG,
        gestures: names,
        plans: points.len() * resolved.len(),
        points,
        density,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
