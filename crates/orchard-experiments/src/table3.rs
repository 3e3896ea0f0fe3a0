//! The paper's Table 3 (section 5.2) in simulation: the navel orange (`navel_orange` of
//! `data/objects.toml`, a 79 x 71 mm spheroid of 234 g) under the four Table 3 gestures, the
//! normal force at each of the 13 sensor sites next to the measured values (kept with their
//! source in the `[table3]` section of `data/gestures.toml`), Spearman's rank correlation per
//! gesture and the paper's three observations checked on the model's forces.
//!
//! # Placement
//! Each gesture places the orange by its own rule ([`plan_target`]); the paper's "long
//! diameter axis pointing to the palm" then turns the orange's long axis onto y_H (the palm
//! faces -y_H) and the centre is re-placed for the orange's extent along the approach. The
//! planner's placement search works from there.
//!
//! # Forces per site
//! [`site_forces`] is the one place the model's forces per Table 3 site come from: the normal
//! forces of the plan's held grip under the weight (the squeezed, servo-held grip that the
//! plan judges, `orchard_planning::squeeze`: what a force sensor under a pad of a real
//! position-servoed hand reads), summed per finger and segment over the contacts of that site;
//! a plan without a held grip (the lightest-grip model, or a grasp that was not held) gives
//! its static grip's forces (least total normal force) instead. Contacts on segments without
//! a sensor (the knuckle, the index middle phalanx, ...) are
//! reported as `unmatched`. A site the model does not touch carries 0 N.
//!
//! # Comparison
//! - `spearman`: rank correlation over the sites the table lists for the gesture (blank
//!   cells left out); `spearman_all_sites`: over all 13 sites with blanks as 0 N.
//! - Pinches are the gestures of Feix type `precision`, enveloping grasps those of type
//!   `power`. `thumb_tip_largest_in_pinches`: in every pinch the thumb tip (site 1) carries
//!   more than any other site; `envelope_max_above_pinch_max`: the largest site force of the
//!   enveloping grasps exceeds that of the pinches; `envelope_total_above_pinch_total`: every
//!   enveloping grasp has a larger total than every pinch. Each is evaluated on the model's
//!   forces and, as a check of the reading, on the paper's.
//! - `weight_checks`: whether the measured normal forces could hold the orange's weight by
//!   friction at all: the tangential force available is at most `mu * sum f_n` (all friction
//!   aligned against gravity), to compare with `m g` (docs/paper-notes.md erratum 9).
//!
//! Units SI (N, kg, m); positions in the hand frame H.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orchard_contact::MaterialLibrary;
use orchard_geometry::GeometryModel;
use orchard_model::HandModel;
use orchard_object::Object;
use orchard_planning::gesture::{GestureLibrary, GraspType, Table3};
use orchard_planning::gesture_plan::{long_axis, plan_target};
use orchard_planning::plan::{plan_grasp, GraspPlan, PlanOptions};
use orchard_planning::STANDARD_GRAVITY;
use serde::Serialize;

use crate::run::RunError;
use crate::spearman::spearman;

/// The model's normal forces per Table 3 site.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SiteForces {
    /// N, in the table's site order.
    pub per_site: Vec<f64>,
    /// Contacts on segments without a sensor: `(finger/segment, N)`.
    pub unmatched: Vec<(String, f64)>,
}

/// The normal force of `plan` at each site of `table` (see the module docs).
pub fn site_forces(plan: &GraspPlan, table: &Table3) -> SiteForces {
    let mut per_site = vec![0.0; table.sites().len()];
    let mut unmatched = Vec::new();
    for c in &plan.contacts {
        let f = c.held_normal_force.or(c.normal_force).unwrap_or(0.0);
        let site = table.sites().iter().position(|s| {
            s.finger.as_deref() == c.finger.as_deref() && s.segment.name() == c.segment.name()
        });
        match site {
            Some(i) => per_site[i] += f,
            None => unmatched.push((
                format!(
                    "{}/{}",
                    c.finger.as_deref().unwrap_or("palm"),
                    c.segment.name()
                ),
                f,
            )),
        }
    }
    SiteForces {
        per_site,
        unmatched,
    }
}

/// One site of one gesture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SiteRow {
    /// The table's serial number, 1..=13.
    pub number: u32,
    /// `None`: the palm.
    pub finger: Option<String>,
    /// The table's label (fingertip, distal, proximal, palm).
    pub site: String,
    /// The model segment read as that site.
    pub segment: String,
    /// The model's normal force, N.
    pub model_n: f64,
    /// The measured value, N (`None`: blank in the table).
    pub paper_n: Option<f64>,
}

/// Whether measured normal forces can hold the weight by friction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WeightCheck {
    pub gesture: String,
    pub weight_n: f64,
    pub friction: f64,
    pub measured_total_n: f64,
    /// `mu * measured_total_n`, N: an upper bound of the friction the grip can give.
    pub friction_capacity_n: f64,
    /// `weight / mu`, N: the least total normal force that could hold the weight.
    pub required_total_n: f64,
    pub can_balance: bool,
    pub detail: String,
}

/// One Table 3 gesture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table3Gesture {
    pub gesture: String,
    pub paper_label: String,
    /// `precision` (a pinch) or `power` (an enveloping grasp), Feix's type.
    pub grasp_type: String,
    pub status: String,
    pub reason: Option<String>,
    pub stable: bool,
    pub sites: Vec<SiteRow>,
    pub unmatched: Vec<(String, f64)>,
    pub model_total_n: f64,
    pub paper_total_n: f64,
    pub model_max_n: f64,
    pub paper_max_n: f64,
    /// Sites with a model force above 1 mN.
    pub model_sites_touched: usize,
    /// Sites with a measured value.
    pub paper_sites: usize,
    pub spearman: Option<f64>,
    pub spearman_all_sites: Option<f64>,
    pub dynamic_margin: Option<f64>,
}

/// One observation of the paper, on the model's forces and on the paper's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observation {
    pub model: bool,
    pub paper: bool,
    pub detail: String,
}

/// The paper's three observations of section 5.2.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observations {
    pub thumb_tip_largest_in_pinches: Observation,
    pub envelope_max_above_pinch_max: Observation,
    pub envelope_total_above_pinch_total: Observation,
}

/// The result of [`table3`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table3Report {
    pub object: String,
    pub mass_kg: f64,
    pub source: String,
    /// How the model's forces were obtained.
    pub force_source: String,
    pub gestures: Vec<Table3Gesture>,
    /// Gesture name to rho (the listed sites).
    pub spearman: BTreeMap<String, Option<f64>>,
    pub observations: Observations,
    pub weight_checks: Vec<WeightCheck>,
    pub elapsed_s: f64,
    /// The plans, in column order (not serialised: their forces are in `gestures`).
    #[serde(skip)]
    pub plans: Vec<GraspPlan>,
}

impl Table3Report {
    /// A gesture's row by name.
    pub fn gesture(&self, name: &str) -> Option<&Table3Gesture> {
        self.gestures.iter().find(|g| g.gesture == name)
    }
}

/// What the model's forces are, in words (the report's `force_source`).
pub const FORCE_SOURCE: &str = "normal forces of each plan's held (squeezed) grip under the weight, or of its static grip (least total normal force within friction and stall torques) where the plan has no held grip, summed per Table 3 site";

/// Places `object` for `gesture` with its long axis along y_H (toward the palm; see the module
/// docs) and plans it.
fn plan_orange(
    model: &HandModel,
    geometry: &GeometryModel,
    library: &GestureLibrary,
    gesture: &str,
    object: &Object,
    options: &PlanOptions,
) -> Result<(GraspPlan, GraspType), RunError> {
    let g = library.gesture(gesture).map_err(RunError::input)?;
    let resolved = g.validate_for(model).map_err(RunError::input)?;
    let mut target = plan_target(&resolved, object).map_err(RunError::input)?;
    let shape = object
        .shape()
        .ok_or_else(|| RunError::Input(format!("object {}: no shape", object.name())))?;
    let rotation = UnitQuaternion::rotation_between(&long_axis(shape), &Vector3::y())
        .unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5 * std::f64::consts::PI)
        });
    let placement = g.placement();
    let dir = placement.direction_h.into_inner();
    let extent = shape
        .aabb(&Isometry3::from_parts(Translation3::identity(), rotation))
        .size()
        .component_mul(&dir.abs())
        .sum();
    let center = placement.object_center_h(extent);
    target.nominal_hand_from_object =
        Isometry3::from_parts(Translation3::from(center.coords), rotation);
    let plan = plan_grasp(model, geometry, &target, object, options).map_err(RunError::input)?;
    Ok((plan, g.feix().grasp_type))
}

fn observations(rows: &[Table3Gesture]) -> Observations {
    let pinches: Vec<&Table3Gesture> = rows
        .iter()
        .filter(|r| r.grasp_type == "precision")
        .collect();
    let envelopes: Vec<&Table3Gesture> = rows.iter().filter(|r| r.grasp_type == "power").collect();
    let force = |r: &Table3Gesture, i: usize, model: bool| {
        if model {
            r.sites[i].model_n
        } else {
            r.sites[i].paper_n.unwrap_or(0.0)
        }
    };
    let thumb = |model: bool| {
        !pinches.is_empty()
            && pinches.iter().all(|r| {
                let t = force(r, 0, model);
                t > 0.0 && (1..r.sites.len()).all(|i| force(r, i, model) < t)
            })
    };
    let max_of = |set: &[&Table3Gesture], model: bool| {
        set.iter()
            .map(|r| if model { r.model_max_n } else { r.paper_max_n })
            .fold(0.0, f64::max)
    };
    let total = |r: &Table3Gesture, model: bool| {
        if model {
            r.model_total_n
        } else {
            r.paper_total_n
        }
    };
    let totals = |model: bool| {
        !pinches.is_empty()
            && !envelopes.is_empty()
            && envelopes
                .iter()
                .all(|e| pinches.iter().all(|p| total(e, model) > total(p, model)))
    };
    let list = |set: &[&Table3Gesture], f: &dyn Fn(&Table3Gesture) -> String| {
        set.iter().map(|r| f(r)).collect::<Vec<_>>().join(", ")
    };
    let both = |f: &dyn Fn(&Table3Gesture) -> String| {
        format!(
            "pinches: {}; enveloping: {}",
            list(&pinches, f),
            list(&envelopes, f)
        )
    };
    let unstable: Vec<&str> = rows
        .iter()
        .filter(|r| !r.stable)
        .map(|r| r.gesture.as_str())
        .collect();
    let caveat = if unstable.is_empty() {
        String::new()
    } else {
        format!(" (not stable in the model: {})", unstable.join(", "))
    };
    Observations {
        thumb_tip_largest_in_pinches: Observation {
            model: thumb(true),
            paper: thumb(false),
            detail: format!(
                "thumb tip vs the largest other site, model (paper), N: {}{caveat}",
                list(&pinches, &|r| {
                    let other = |m: bool| (1..r.sites.len()).map(|i| force(r, i, m)).fold(0.0, f64::max);
                    format!(
                        "{} {:.2} vs {:.2} ({:.2} vs {:.2})",
                        r.gesture,
                        force(r, 0, true),
                        other(true),
                        force(r, 0, false),
                        other(false)
                    )
                })
            ),
        },
        envelope_max_above_pinch_max: Observation {
            model: max_of(&envelopes, true) > max_of(&pinches, true),
            paper: max_of(&envelopes, false) > max_of(&pinches, false),
            detail: format!(
                "largest site force, model (paper), N: enveloping {:.2} ({:.2}), pinches {:.2} ({:.2}){caveat}",
                max_of(&envelopes, true),
                max_of(&envelopes, false),
                max_of(&pinches, true),
                max_of(&pinches, false)
            ),
        },
        envelope_total_above_pinch_total: Observation {
            model: totals(true),
            paper: totals(false),
            detail: format!(
                "total normal force and sites touched, model (paper): {}{caveat}",
                both(&|r| format!(
                    "{} {:.2} N on {} ({:.2} N on {})",
                    r.gesture, r.model_total_n, r.model_sites_touched, r.paper_total_n, r.paper_sites
                ))
            ),
        },
    }
}

/// Runs Table 3 (see the module docs) with `library`'s Table 3 and the objects of `objects`.
/// `progress()` is called after each gesture.
pub fn table3(
    model: &HandModel,
    library: &GestureLibrary,
    objects: &[Object],
    options: &PlanOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Table3Report, RunError> {
    let start = Instant::now();
    let table = library
        .table3()
        .ok_or_else(|| RunError::Input("the gesture library has no [table3]".into()))?;
    let object = orchard_object::find_object(objects, table.object()).map_err(RunError::input)?;
    let mass = object
        .mass()
        .ok_or_else(|| RunError::Input(format!("object {}: no mass", object.name())))?;
    let geometry = GeometryModel::from_hand(model).map_err(RunError::input)?;
    let materials = MaterialLibrary::builtin();
    let pad = options
        .pad_material
        .clone()
        .map_or_else(|| materials.defaults().map(|d| d.pad_material.clone()), Ok)
        .map_err(RunError::input)?;
    let peel = object.material().unwrap_or("citrus_peel");
    let mu = materials.friction(&pad, peel).map_err(RunError::input)?;
    let weight = mass * STANDARD_GRAVITY;

    let mut rows = Vec::new();
    let mut plans = Vec::new();
    let mut weight_checks = Vec::new();
    for column in table.columns() {
        let (plan, grasp_type) =
            plan_orange(model, &geometry, library, &column.gesture, object, options)?;
        progress();
        let forces = site_forces(&plan, table);
        let sites: Vec<SiteRow> = table
            .sites()
            .iter()
            .zip(&forces.per_site)
            .zip(&column.forces)
            .map(|((s, &m), &p)| SiteRow {
                number: s.number,
                finger: s.finger.clone(),
                site: s.site.name().to_string(),
                segment: s.segment.name().to_string(),
                model_n: m,
                paper_n: p,
            })
            .collect();
        let listed: Vec<&SiteRow> = sites.iter().filter(|s| s.paper_n.is_some()).collect();
        let rho = spearman(
            &listed.iter().map(|s| s.model_n).collect::<Vec<_>>(),
            &listed
                .iter()
                .map(|s| s.paper_n.unwrap_or(0.0))
                .collect::<Vec<_>>(),
        );
        let rho_all = spearman(
            &sites.iter().map(|s| s.model_n).collect::<Vec<_>>(),
            &sites
                .iter()
                .map(|s| s.paper_n.unwrap_or(0.0))
                .collect::<Vec<_>>(),
        );
        let paper_total: f64 = listed.iter().filter_map(|s| s.paper_n).sum();
        let capacity = mu * paper_total;
        let can = capacity >= weight;
        weight_checks.push(WeightCheck {
            gesture: column.gesture.clone(),
            weight_n: weight,
            friction: mu,
            measured_total_n: paper_total,
            friction_capacity_n: capacity,
            required_total_n: weight / mu,
            can_balance: can,
            detail: format!(
                "{}: the measured normal forces sum to {paper_total:.2} N; with mu = {mu:.2} friction gives at most {capacity:.2} N against the {weight:.2} N weight (at least {:.2} N of normal force needed){}",
                column.gesture,
                weight / mu,
                if can { "" } else { ": the measured forces cannot hold the orange" }
            ),
        });
        let status = plan.status.name().to_string();
        let stable = plan.status.is_stable();
        rows.push(Table3Gesture {
            gesture: column.gesture.clone(),
            paper_label: column.paper_label.clone(),
            grasp_type: grasp_type.name().to_string(),
            reason: (!stable).then(|| plan.status.to_string()),
            status,
            stable,
            model_total_n: forces.per_site.iter().sum(),
            paper_total_n: paper_total,
            model_max_n: forces.per_site.iter().copied().fold(0.0, f64::max),
            paper_max_n: listed.iter().filter_map(|s| s.paper_n).fold(0.0, f64::max),
            model_sites_touched: forces.per_site.iter().filter(|f| **f > 1e-3).count(),
            paper_sites: listed.len(),
            spearman: rho,
            spearman_all_sites: rho_all,
            dynamic_margin: plan.dynamic_margin,
            unmatched: forces.unmatched,
            sites,
        });
        plans.push(plan);
    }
    Ok(Table3Report {
        object: object.name().to_string(),
        mass_kg: mass,
        source: table.source().to_string(),
        force_source: FORCE_SOURCE.to_string(),
        spearman: rows
            .iter()
            .map(|r| (r.gesture.clone(), r.spearman))
            .collect(),
        observations: observations(&rows),
        gestures: rows,
        weight_checks,
        elapsed_s: start.elapsed().as_secs_f64(),
        plans,
    })
}

/// Figure 16: per gesture, grouped bars of the model's and the measured force at each site.
pub fn figure16_chart(row: &Table3Gesture) -> orchard_figures::BarChart {
    orchard_figures::BarChart {
        title: format!(
            "Table 3 / Figure 16: {} on the navel orange",
            row.paper_label
        ),
        x_label: "contact site (Table 3 serial number)".into(),
        y_label: "normal force (N)".into(),
        groups: row
            .sites
            .iter()
            .map(|s| {
                format!(
                    "{} {}",
                    s.number,
                    match &s.finger {
                        Some(f) => format!("{f} {}", s.site),
                        None => "palm".into(),
                    }
                )
            })
            .collect(),
        series: vec![
            orchard_figures::BarSeries {
                label: "model".into(),
                values: row.sites.iter().map(|s| Some(s.model_n)).collect(),
                colour: None,
            },
            orchard_figures::BarSeries {
                label: "measured (paper)".into(),
                values: row.sites.iter().map(|s| s.paper_n).collect(),
                colour: None,
            },
        ],
    }
}
