//! The graspable range in the report: `orchard_planning::range::graspable_range` (every
//! gesture on citrus spheres of 15-110 mm, masses from the Table 2 citrus density) with the
//! model's range next to the paper's 26-90 mm and 11-238 g, and its figure (the best dynamic
//! margin per size).
//!
//! Units SI (m, kg, N); the figure's axes are in mm and N.

use orchard_model::HandModel;
use orchard_object::Object;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::range::{graspable_range, RangeOptions, RangeReport};
use serde::Serialize;

use crate::run::RunError;

/// The range section of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RangeSection {
    #[serde(flatten)]
    pub sweep: RangeReport,
    /// The model grasps down to the paper's smallest sphere (26 mm) or smaller.
    pub reaches_paper_min: bool,
    /// The model grasps up to the paper's largest sphere (90 mm) or larger.
    pub reaches_paper_max: bool,
    /// Every swept size within the paper's range has a stable gesture.
    pub covers_paper_range: bool,
}

/// Runs the sweep of `options` (see the module docs); `progress(n)` after each size with the
/// number of plans it made.
pub fn range_experiment(
    model: &HandModel,
    library: &GestureLibrary,
    objects: &[Object],
    options: &RangeOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RangeSection, RunError> {
    let sweep =
        graspable_range(model, library, objects, options, progress).map_err(RunError::input)?;
    let [lo, hi] = sweep.paper_diameter_range_m;
    let tol = 1e-9;
    let within: Vec<_> = sweep
        .points
        .iter()
        .filter(|p| p.diameter_m >= lo - tol && p.diameter_m <= hi + tol)
        .collect();
    Ok(RangeSection {
        reaches_paper_min: sweep.min_diameter_m.is_some_and(|d| d <= lo + tol),
        reaches_paper_max: sweep.max_diameter_m.is_some_and(|d| d >= hi - tol),
        covers_paper_range: !within.is_empty() && within.iter().all(|p| p.graspable()),
        sweep,
    })
}

/// The range figure: the best gesture's dynamic margin per sphere diameter, with the paper's
/// range and the model's marked. Margins are drawn to 1 µN: a grip whose pads rest on their
/// friction limit has a margin of round-off size (1e-8 N), drawn at 0.
pub fn range_chart(section: &RangeSection) -> orchard_figures::LineChart {
    let mm = 1e3;
    let s = &section.sweep;
    let drawn = |m: f64| if m.abs() < 1e-6 { 0.0 } else { m };
    let stable: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter(|p| p.graspable())
        .filter_map(|p| p.best_margin.map(|m| (p.diameter_m * mm, drawn(m))))
        .collect();
    let other: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter(|p| !p.graspable())
        .filter_map(|p| p.best_margin.map(|m| (p.diameter_m * mm, drawn(m))))
        .collect();
    let mut series = vec![orchard_figures::LineSeries {
        label: "best margin, a gesture stable".into(),
        points: stable,
        colour: None,
        markers: true,
    }];
    if !other.is_empty() {
        series.push(orchard_figures::LineSeries {
            label: "best margin, none stable".into(),
            points: other,
            colour: Some([214, 39, 40]),
            markers: true,
        });
    }
    let mut x_refs = vec![
        orchard_figures::RefLine {
            value: s.paper_diameter_range_m[0] * mm,
            label: "paper 26 mm".into(),
        },
        orchard_figures::RefLine {
            value: s.paper_diameter_range_m[1] * mm,
            label: "paper 90 mm".into(),
        },
    ];
    for (d, what) in [
        (s.min_diameter_m, "model min"),
        (s.max_diameter_m, "model max"),
    ] {
        if let Some(d) = d {
            x_refs.push(orchard_figures::RefLine {
                value: d * mm,
                label: format!("{what} {:.0} mm", d * mm),
            });
        }
    }
    orchard_figures::LineChart {
        title: "Graspable range: citrus spheres, every gesture".into(),
        x_label: "sphere diameter (mm)".into(),
        y_label: "best dynamic margin of the held grip (N)".into(),
        series,
        x_refs,
        y_refs: Vec::new(),
    }
}
