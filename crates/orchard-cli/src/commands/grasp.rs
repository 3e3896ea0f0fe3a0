//! `orchard-hand grasp analyze`: the grasp analysis of a grasp file (`orchard_grasp::problem`
//! reads it, `orchard_grasp::analysis::analyze_grasp` analyses it); this module parses the
//! flags and renders the report (mm and MPa in the text, SI in `--json`).

use std::path::PathBuf;

use clap::Subcommand;
use orchard_grasp::analysis::{
    analyze_grasp, AnalysisOptions, GraspAnalysis, DEFAULT_MAX_TOTAL_NORMAL_FORCE,
};
use orchard_grasp::{GfoObjective, GraspError, GraspProblem, DEFAULT_EDGES};
use serde::Serialize;

use crate::error::bad_input;
use crate::output::{fmt, print_json, print_text, OutputMode, Table};
use crate::units::{MM_PER_M, MPA_PER_PA};

#[derive(Debug, clap::Args)]
pub struct GraspArgs {
    #[command(subcommand)]
    pub command: GraspCommand,
}

#[derive(Debug, Subcommand)]
pub enum GraspCommand {
    /// Grasp matrix rank, force closure, quality measures, minimum friction and (with a
    /// `wrench` or `gravity` in the file) the contact forces of least total normal force.
    Analyze(AnalyzeArgs),
    /// The hand's three-finger fingertip pinch of a spherical fruit: IK to the contact points,
    /// force closure, contact forces, joint torques and motor loads under its weight.
    Pinch(crate::commands::grasp_pinch::PinchArgs),
    /// Grasp synthesis: a gesture closing on an object (or `--table2`: the paper's nine
    /// groups), with the status that says why, contacts, forces and the 1.8 m/s² test.
    Plan(crate::commands::grasp_plan::PlanArgs),
}

#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// Grasp file (JSON, SI units; see the README for the format).
    #[arg(value_name = "FILE.json")]
    pub file: PathBuf,
    /// Objective of the contact-force optimisation (used when the file has a load).
    #[arg(long, value_enum, default_value_t = Objective::MinNormalForce)]
    pub objective: Objective,
    /// Bound on the total normal force for `--objective max-margin`, N [default: 10].
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub max_total_normal_force_n: Option<f64>,
    /// Friction safety factor (>= 1): the cones use mu / factor [default: 1].
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub friction_safety_factor: Option<f64>,
}

/// The force-optimisation objectives available without hand data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Objective {
    /// Least total normal force (the lightest grip that holds the load).
    MinNormalForce,
    /// Largest smallest cone margin with the total normal force bounded.
    MaxMargin,
}

/// The flag that sets an option field, for error messages.
fn flag_of(field: &str) -> &str {
    match field {
        "friction_safety_factor" => "--friction-safety-factor",
        "max_total_normal_force" => "--max-total-normal-force-n",
        other => other,
    }
}

/// A library error about the options, reworded to name the flag.
pub fn option_error(e: GraspError) -> anyhow::Error {
    match e {
        GraspError::InvalidInput { field, message } => {
            bad_input(format!("{}: {message}", flag_of(&field)))
        }
        other => bad_input(other),
    }
}

impl AnalyzeArgs {
    /// The analysis settings these arguments ask for; the library checks them.
    pub fn options(&self) -> anyhow::Result<AnalysisOptions> {
        let defaults = AnalysisOptions::default();
        let objective = match (self.objective, self.max_total_normal_force_n) {
            (Objective::MinNormalForce, None) => GfoObjective::MinTotalNormalForce,
            (Objective::MinNormalForce, Some(_)) => {
                return Err(bad_input(
                    "--max-total-normal-force-n: applies to --objective max-margin only",
                ))
            }
            (Objective::MaxMargin, b) => GfoObjective::MaxMinMargin {
                max_total_normal_force: b.unwrap_or(DEFAULT_MAX_TOTAL_NORMAL_FORCE),
            },
        };
        let options = AnalysisOptions {
            objective,
            friction_safety_factor: self
                .friction_safety_factor
                .unwrap_or(defaults.friction_safety_factor),
            ..defaults
        };
        options.validate().map_err(option_error)?;
        Ok(options)
    }
}

/// Reads a grasp file; its errors are bad input naming the file and the field. Warnings go to
/// stderr.
pub fn read_problem(path: &std::path::Path) -> anyhow::Result<GraspProblem> {
    let problem = GraspProblem::from_path(path).map_err(bad_input)?;
    for w in problem.warnings() {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(problem)
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "n/a".into(), |v| fmt(v, digits))
}

/// A status in words, as the library's `Display` writes it.
pub fn status_text<T: std::fmt::Display>(status: &T) -> String {
    status.to_string()
}

/// A status without `Display` as `name (reason)` from its serde form.
pub fn serde_status_text<T: Serialize>(status: &T) -> String {
    match serde_json::to_value(status) {
        Ok(serde_json::Value::Object(m)) => {
            let s = m
                .get("status")
                .and_then(|v| v.as_str())
                .unwrap_or("?")
                .to_string();
            match m.get("reason") {
                Some(serde_json::Value::String(r)) => format!("{s} ({r})"),
                Some(serde_json::Value::Object(r)) => match r.get("cause").and_then(|c| c.as_str())
                {
                    Some(cause) => {
                        let who = r
                            .get("actuators")
                            .and_then(|a| a.as_array())
                            .map(|a| {
                                a.iter()
                                    .filter_map(|x| x.as_str())
                                    .collect::<Vec<_>>()
                                    .join(" ")
                            })
                            .unwrap_or_default();
                        if who.is_empty() {
                            format!("{s} ({cause})")
                        } else {
                            format!("{s} ({cause}: {who})")
                        }
                    }
                    None => format!("{s} ({})", serde_json::Value::Object(r.clone())),
                },
                Some(other) => format!("{s} ({other})"),
                None => s,
            }
        }
        _ => "?".into(),
    }
}

/// The objective in words.
pub fn objective_text(o: &GfoObjective) -> String {
    match o {
        GfoObjective::MinTotalNormalForce => "min total normal force".to_string(),
        GfoObjective::MaxMinMargin {
            max_total_normal_force,
        } => format!("max smallest margin, total normal force <= {max_total_normal_force} N"),
        GfoObjective::MinPeakActuatorLoad => "min peak actuator load".to_string(),
    }
}

/// The text rendering (mm, MPa).
pub fn render(a: &GraspAnalysis) -> String {
    let mut s = format!("{} contacts\n", a.contact_count);
    let mut t = Table::new(["contact", "model", "mu", "x_mm", "y_mm", "z_mm", "normal"]);
    for c in &a.contacts {
        t.row([
            c.name.clone(),
            c.model.to_string(),
            fmt(c.friction, 2),
            fmt(c.position[0] * MM_PER_M, 2),
            fmt(c.position[1] * MM_PER_M, 2),
            fmt(c.position[2] * MM_PER_M, 2),
            format!(
                "({}, {}, {})",
                fmt(c.normal[0], 3),
                fmt(c.normal[1], 3),
                fmt(c.normal[2], 3)
            ),
        ]);
    }
    s.push_str(&t.render());
    let sv: Vec<String> = a
        .singular_values
        .iter()
        .map(|x| format!("{x:.3e}"))
        .collect();
    s.push_str(&format!(
        "\ngrasp matrix rank: {} (singular values {})\n",
        a.grasp_matrix_rank,
        sv.join(" ")
    ));
    let margin = match (a.margin, a.internal_force_margin) {
        (Some(m), _) => format!("margin {}", fmt(m, 4)),
        (None, Some(m)) => format!(
            "no closure margin (rank < 6; internal-force margin {})",
            fmt(m, 4)
        ),
        (None, None) => "margin n/a".to_string(),
    };
    s.push_str(&format!(
        "force closure (exact SOCP): {}; {margin}\n",
        status_text(&a.closure.status),
    ));
    s.push_str(&format!(
        "force closure (linearised, {} edges): {}\n",
        DEFAULT_EDGES,
        a.closure_linearised
            .as_ref()
            .map_or_else(|| "not run".into(), |r| status_text(&r.status))
    ));
    s.push_str(&format!(
        "minimum friction coefficient: {} [{}]\n",
        opt(a.min_friction, 4),
        a.min_friction_report
            .as_ref()
            .map_or_else(|| "not run".into(), |r| status_text(&r.status))
    ));
    match &a.quality {
        Some(q) => s.push_str(&format!(
            "quality (Ferrari-Canny, {} cone edges, torque scale {} mm): epsilon_L1 {}, epsilon_Linf {}, L1 volume {}\n",
            q.cone_edges,
            fmt(q.length_scale_m * MM_PER_M, 2),
            opt(a.epsilon_l1, 4),
            opt(a.epsilon_linf, 4),
            a.volume.map_or_else(|| "n/a".into(), |v| format!("{v:.3e}"))
        )),
        None => s.push_str(&format!("quality: {}\n", a.quality_outcome)),
    }
    if let (Some(w), Some(r)) = (&a.wrench, &a.force_optimization) {
        s.push_str(&format!(
            "\nexternal wrench: force ({:.3}, {:.3}, {:.3}) N, moment ({:.4}, {:.4}, {:.4}) N m\n",
            w[0], w[1], w[2], w[3], w[4], w[5]
        ));
        s.push_str(&format!(
            "contact forces ({}): {}\n",
            objective_text(&r.objective),
            status_text(&r.status)
        ));
        if let Some(l) = &a.contact_limits {
            s.push_str(&format!(
                "patch limits at each contact's own force: {} after {} solves\n",
                l.status, l.iterations
            ));
        }
        if let Some(Some(forces)) = &a.contact_forces {
            let with_hertz = forces.iter().any(|c| c.force.hertz.is_some());
            let mut header = vec![
                "contact", "f_t_N", "f_tau_N", "f_n_N", "m_n_Nmm", "mu_used", "margin_N",
            ];
            if with_hertz {
                header.extend(["a_mm", "p0_MPa", "bruise"]);
            }
            let mut t = Table::new(header);
            for c in forces {
                let w = c.force.wrench;
                let mut row = vec![
                    c.name.clone(),
                    fmt(w[0], 4),
                    fmt(w[1], 4),
                    fmt(w[2], 4),
                    fmt(w[5] * MM_PER_M, 4),
                    c.force
                        .friction_utilisation
                        .map_or_else(|| "-".into(), |u| fmt(u, 3)),
                    fmt(c.force.cone_margin, 4),
                ];
                if with_hertz {
                    let (a, p0) = c.force.hertz.map_or(("-".into(), "-".into()), |h| {
                        (
                            fmt(h.contact_radius_m * MM_PER_M, 3),
                            fmt(h.peak_pressure_pa * MPA_PER_PA, 3),
                        )
                    });
                    let bruise = c.bruise_check.map_or("-".to_string(), |b| {
                        if b.bruised {
                            "BRUISED".into()
                        } else {
                            "ok".into()
                        }
                    });
                    row.extend([a, p0, bruise]);
                }
                t.row(row);
            }
            s.push_str(&t.render());
        }
        if let Some(Some(total)) = a.total_normal_force {
            s.push_str(&format!("total normal force: {total:.4} N\n"));
        }
    }
    s.push_str(&render_load_cases(a));
    for n in &a.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s
}

/// The held grip and the load cases, when the problem has them.
pub fn render_load_cases(a: &GraspAnalysis) -> String {
    let Some(held) = &a.held_grip else {
        return String::new();
    };
    let mut s = format!(
        "\nheld grip (static, friction safety factor {}): {}{}\n",
        fmt(held.friction_safety_factor, 2),
        status_text(&held.forces.status),
        held.forces
            .forces
            .as_ref()
            .map_or_else(String::new, |f| format!(
                ", total normal force {} N",
                fmt(f.total_normal_force, 3)
            ))
    );
    let mut t = Table::new([
        "load case",
        "held grip",
        "least_margin_N",
        "peak_load_ratio",
        "reoptimised (upper bound)",
        "total_f_n_N",
    ]);
    let o = |x: Option<f64>, d| x.map_or_else(|| "-".to_string(), |v| fmt(v, d));
    for c in &a.load_cases {
        let r = c.reoptimised_upper_bound.as_ref();
        t.row([
            c.label.clone(),
            c.held_grip.verdict.to_string(),
            o(c.held_grip.least_cone_margin, 4),
            o(c.held_grip.peak_actuator_load_ratio, 3),
            r.map_or_else(|| "not evaluated".to_string(), |r| status_text(&r.status)),
            o(
                r.and_then(|r| r.forces.as_ref())
                    .map(|f| f.total_normal_force),
                2,
            ),
        ]);
    }
    s.push_str(&t.render());
    if let Some(sum) = &a.load_case_summary {
        s.push_str(&format!(
            "held through {} of {} load cases (re-optimised upper bound: {} feasible); max peak pressure {} MPa\n",
            sum.held,
            sum.cases,
            sum.upper_bound_feasible
                .map_or_else(|| "not evaluated".to_string(), |n| n.to_string()),
            sum.max_peak_pressure
                .map_or_else(|| "-".into(), |p| fmt(p * MPA_PER_PA, 3))
        ));
    }
    s
}

pub fn run(args: &GraspArgs, out: OutputMode) -> anyhow::Result<()> {
    match &args.command {
        GraspCommand::Pinch(p) => crate::commands::grasp_pinch::run(p, out),
        GraspCommand::Plan(p) => crate::commands::grasp_plan::run(p, out),
        GraspCommand::Analyze(a) => {
            let options = a.options()?;
            let problem = read_problem(&a.file)?;
            let analysis = analyze_grasp(&problem, &options).map_err(|e| match e {
                // The solver rejecting validated data is an internal failure, not bad input.
                GraspError::SolverSetup(_) => anyhow::Error::new(e),
                other => bad_input(other),
            })?;
            if out.json {
                print_json(&analysis)
            } else {
                print_text(&render(&analysis))
            }
        }
    }
}
