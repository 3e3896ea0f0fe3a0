//! `orchard-hand experiments`: the main job. Parses the flags, calls
//! `orchard_experiments::run_experiments` (which computes and writes every file) with a
//! progress bar, and prints a summary (or the report as JSON).

use std::path::PathBuf;

use indicatif::ProgressBar;
use orchard_experiments::{run_experiments, ExperimentOptions, ExperimentsReport, Progress};

use crate::error::bad_input;
use crate::output::{print_json, print_text, OutputMode};
use crate::progress::progress_bar;
use crate::units::MM_PER_M;

#[derive(Debug, clap::Args)]
pub struct ExperimentsArgs {
    /// Output directory: report.md, report.html, results.json and the figures.
    #[arg(long, value_name = "DIR", default_value = "out/experiments")]
    pub out: PathBuf,
    /// Trials per Table 2 group (library default: 3, as in the paper).
    #[arg(long, value_name = "N")]
    pub trials: Option<usize>,
    /// Seed of the placement search and the sensor noise (library default: 0).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Reduced settings for a quick check (`ExperimentOptions::quick`).
    #[arg(long)]
    pub quick: bool,
}

/// The run's stages on one indicatif bar.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn stage(&self, name: &str, total: u64) {
        self.0.set_length(total.max(1));
        self.0.set_position(0);
        self.0.set_message(name.to_string());
    }
    fn advance(&self, steps: u64) {
        self.0.inc(steps);
    }
}

fn options(args: &ExperimentsArgs) -> ExperimentOptions {
    let mut o = if args.quick {
        ExperimentOptions::quick()
    } else {
        ExperimentOptions::default()
    };
    if let Some(n) = args.trials {
        o.trials = n;
    }
    if let Some(s) = args.seed {
        o.seed = s;
    }
    o.out_dir = Some(args.out.clone());
    o
}

fn mm(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |d| format!("{:.0}", d * MM_PER_M))
}

/// The text summary.
pub fn render(r: &ExperimentsReport, out: &std::path::Path) -> String {
    let t3 = &r.table3;
    let o = &t3.observations;
    let rs = &r.range.sweep;
    let mut s = format!(
        "orchard hand experiments ({}, seed {}, {:.1} s)\n  Kapandji score: {}/10 (paper: 9)\n  workspace volumes (cm3): {}\n  Table 2: {} of {} groups agree with the paper ({})\n",
        r.hand,
        r.seed,
        r.elapsed_s,
        r.kapandji.score,
        r.workspace
            .volumes
            .fingers
            .iter()
            .map(|f| format!("{} {:.1}", f.finger, f.volume_m3 * 1e6))
            .collect::<Vec<_>>()
            .join(", "),
        r.table2.agreements,
        r.table2.groups.len(),
        r.table2
            .groups
            .iter()
            .map(|g| format!("{} {}", g.group, g.status))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += "  Table 3 (navel orange): ";
    s += &t3
        .gestures
        .iter()
        .map(|g| {
            format!(
                "{} {} total {:.2} N (paper {:.2}), rho {}",
                g.gesture,
                g.status,
                g.model_total_n,
                g.paper_total_n,
                g.spearman.map_or_else(|| "-".into(), |x| format!("{x:.2}"))
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    s += &format!(
        "\n  observations (model/paper): thumb_tip_largest_in_pinches {}/{}, envelope_max_above_pinch_max {}/{}, envelope_total_above_pinch_total {}/{}\n",
        o.thumb_tip_largest_in_pinches.model,
        o.thumb_tip_largest_in_pinches.paper,
        o.envelope_max_above_pinch_max.model,
        o.envelope_max_above_pinch_max.paper,
        o.envelope_total_above_pinch_total.model,
        o.envelope_total_above_pinch_total.paper
    );
    for c in t3.weight_checks.iter().filter(|c| !c.can_balance) {
        s += &format!("    {}\n", c.detail);
    }
    s += &format!(
        "  graspable range: {}-{} mm (paper 26-90 mm), {} plans\n",
        mm(rs.min_diameter_m),
        mm(rs.max_diameter_m),
        rs.plans
    );
    let worst_rise = r
        .control
        .steps
        .iter()
        .filter_map(|st| st.metrics.rise_time_s)
        .fold(0.0, f64::max);
    let worst_overshoot = r
        .control
        .steps
        .iter()
        .map(|st| st.metrics.overshoot)
        .fold(0.0, f64::max);
    s +=
        &format!(
        "  joint control: {} step responses, slowest rise {:.1} ms, largest overshoot {:.1} %{}\n",
        r.control.steps.len(),
        worst_rise * 1e3,
        worst_overshoot * 100.0,
        r.control
            .gesture
            .as_ref()
            .map_or_else(String::new, |g| format!(", currents of {} on {}", g.gesture, g.object))
    );
    s += &format!("  files in {}: {}\n", out.display(), r.files.join(", "));
    s
}

pub fn run(args: &ExperimentsArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = orchard_model::builtin::orchard_hand();
    let options = options(args);
    let bar = Bar(progress_bar(1, "experiments", out.json));
    let report = run_experiments(&model, &options, &bar).map_err(bad_input)?;
    bar.0.finish_and_clear();
    if out.json {
        print_json(&report)
    } else {
        print_text(&render(&report, &args.out))
    }
}
