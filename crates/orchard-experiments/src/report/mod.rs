//! Rendering an [`ExperimentsReport`](crate::ExperimentsReport): the figures (SVG and PNG,
//! through `orchard-figures`), the Markdown report ([`markdown`]) and the self-contained HTML
//! report ([`html`], the Markdown with every figure inlined as SVG). Renderers are the only
//! place where mm, g and cm³ appear.

pub mod html;
pub mod markdown;

use std::path::Path;

use orchard_figures::ChartOptions;
use orchard_kinematics::workspace::Workspaces;
use orchard_model::HandModel;

use crate::control::{step_panels, trace_panels, ControlRun};
use crate::range::range_chart;
use crate::run::{Figures, RunError};
use crate::table3::figure16_chart;
use crate::ExperimentsReport;

/// The file stem of a Table 3 gesture's Figure 16 panel.
pub fn figure16_stem(gesture: &str) -> String {
    format!("figure16_{gesture}")
}

/// File stems of the other figures.
pub const WORKSPACE_STEM: &str = "workspace";
pub const RANGE_STEM: &str = "range";
pub const STEP_STEM: &str = "step_responses";
pub const TRACE_STEM: &str = "gesture_currents";

/// Writes every figure of `report` as `<stem>.svg` and `<stem>.png` in `dir` and returns the
/// SVG texts by stem (for the HTML report).
pub(crate) fn figures(
    model: &HandModel,
    report: &ExperimentsReport,
    workspaces: &Workspaces,
    control: &ControlRun,
    dir: &Path,
) -> Result<Figures, RunError> {
    let fig_err = |e: orchard_figures::FigureError| RunError::Input(format!("figure: {e}"));
    let paths = |stem: &str| {
        (
            dir.join(format!("{stem}.svg")),
            dir.join(format!("{stem}.png")),
        )
    };
    let mut stems: Vec<String> = Vec::new();

    let (svg, png) = paths(WORKSPACE_STEM);
    orchard_figures::workspace_figure(workspaces, &svg, &png).map_err(fig_err)?;
    stems.push(WORKSPACE_STEM.into());

    let chart_options = ChartOptions::default();
    for row in &report.table3.gestures {
        let stem = figure16_stem(&row.gesture);
        let (svg, png) = paths(&stem);
        orchard_figures::bar_chart(&figure16_chart(row), Some(&svg), Some(&png), &chart_options)
            .map_err(fig_err)?;
        stems.push(stem);
    }

    let chart = range_chart(&report.range);
    if chart.series.iter().any(|s| !s.points.is_empty()) {
        let (svg, png) = paths(RANGE_STEM);
        orchard_figures::line_chart(&chart, Some(&svg), Some(&png), &chart_options)
            .map_err(fig_err)?;
        stems.push(RANGE_STEM.into());
    }

    let (svg, png) = paths(STEP_STEM);
    orchard_figures::time_series_figure(
        "Step responses of the joint servos (0.1 rad from mid-range)",
        &step_panels(&control.responses),
        Some(&svg),
        Some(&png),
    )
    .map_err(fig_err)?;
    stems.push(STEP_STEM.into());

    if let (Some(trace), Some(g)) = (&control.trace, &control.report.gesture) {
        let (svg, png) = paths(TRACE_STEM);
        orchard_figures::time_series_figure(
            &format!(
                "{} on {}: open, preshape, close, squeeze, hold",
                g.gesture, g.object
            ),
            &trace_panels(model, trace),
            Some(&svg),
            Some(&png),
        )
        .map_err(fig_err)?;
        stems.push(TRACE_STEM.into());
    }

    let svg = stems
        .into_iter()
        .map(|stem| {
            let path = dir.join(format!("{stem}.svg"));
            std::fs::read_to_string(&path)
                .map(|text| (stem, text))
                .map_err(|e| RunError::Io {
                    path: path.display().to_string(),
                    message: e.to_string(),
                })
        })
        .collect::<Result<_, _>>()?;
    Ok(Figures { svg })
}
