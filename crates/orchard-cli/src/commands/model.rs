//! `orchard-hand model`: a summary of a hand model (fingers, joints, actuators, couplings).
//! Model load warnings (e.g. missing meshes) go to stderr.

use orchard_model::{HandModel, JointKind};
use serde::Serialize;

use crate::model_arg::ModelArgs;
use crate::output::{fmt, print_json, print_text, OutputMode, Table};

#[derive(Debug, clap::Args)]
pub struct SummaryArgs {
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The model summary printed by `--json` (SI: rad, m, N m, A).
#[derive(Debug, Serialize)]
pub struct ModelSummary {
    pub name: String,
    pub source: String,
    pub link_count: usize,
    pub joint_count: usize,
    pub dof_count: usize,
    pub actuator_count: usize,
    pub fingers: Vec<FingerSummary>,
    pub joints: Vec<JointSummary>,
    pub actuators: Vec<ActuatorSummary>,
    /// Actuators that drive more than one joint.
    pub couplings: Vec<CouplingSummary>,
    pub warnings: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct FingerSummary {
    pub name: String,
    pub role: orchard_model::FingerRole,
    pub base_link: String,
    pub tip_link: String,
    pub joints: Vec<String>,
    pub pad_radius_m: Option<f64>,
    pub landmarks: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct JointSummary {
    pub name: String,
    /// `revolute`, `continuous`, `prismatic` or `fixed`.
    pub kind: &'static str,
    pub parent: String,
    pub child: String,
    /// Limits in rad (m for prismatic); `null` when unbounded or fixed.
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// The driving actuator, `q = ratio * u + offset`.
    pub actuator: Option<String>,
    pub ratio: Option<f64>,
    pub offset: Option<f64>,
}

#[derive(Debug, Serialize)]
pub struct ActuatorSummary {
    pub name: String,
    pub gear_ratio: Option<f64>,
    pub torque_constant_nm_per_a: Option<f64>,
    pub stall_torque_nm: Option<f64>,
    pub current_limit_a: Option<f64>,
    pub joints: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct CouplingSummary {
    pub actuator: String,
    /// (joint, ratio, offset) for each driven joint.
    pub joints: Vec<(String, f64, f64)>,
}

fn kind_name(kind: &JointKind) -> &'static str {
    match kind {
        JointKind::Revolute { .. } => "revolute",
        JointKind::Continuous { .. } => "continuous",
        JointKind::Prismatic { .. } => "prismatic",
        JointKind::Fixed => "fixed",
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Builds the summary of a model.
pub fn summarize(model: &HandModel) -> ModelSummary {
    let link_name = |id: orchard_model::LinkId| model.links()[id.0].name.clone();
    let joints = model
        .joints()
        .iter()
        .map(|j| {
            let drive = j.dof.map(|d| model.coupling().drives[d.0]);
            let movable = j.kind.is_movable();
            JointSummary {
                name: j.name.clone(),
                kind: kind_name(&j.kind),
                parent: link_name(j.parent),
                child: link_name(j.child),
                lower: if movable {
                    finite(j.limits.lower)
                } else {
                    None
                },
                upper: if movable {
                    finite(j.limits.upper)
                } else {
                    None
                },
                actuator: drive.map(|d| model.actuators()[d.actuator.0].name.clone()),
                ratio: drive.map(|d| d.ratio),
                offset: drive.map(|d| d.offset),
            }
        })
        .collect();
    let actuators: Vec<ActuatorSummary> = model
        .actuators()
        .iter()
        .enumerate()
        .map(|(i, a)| ActuatorSummary {
            name: a.name.clone(),
            gear_ratio: a.gear_ratio,
            torque_constant_nm_per_a: a.torque_constant,
            stall_torque_nm: a.stall_torque,
            current_limit_a: a.current_limit,
            joints: model
                .coupling()
                .dofs_of(orchard_model::ActuatorId(i))
                .map(|d| model.dof_joint(d).name.clone())
                .collect(),
        })
        .collect();
    let couplings = model
        .actuators()
        .iter()
        .enumerate()
        .filter_map(|(i, a)| {
            let driven: Vec<(String, f64, f64)> = model
                .coupling()
                .dofs_of(orchard_model::ActuatorId(i))
                .map(|d| {
                    let drive = model.coupling().drives[d.0];
                    (model.dof_joint(d).name.clone(), drive.ratio, drive.offset)
                })
                .collect();
            (driven.len() > 1).then(|| CouplingSummary {
                actuator: a.name.clone(),
                joints: driven,
            })
        })
        .collect();
    let fingers = model
        .fingers()
        .iter()
        .map(|f| FingerSummary {
            name: f.name.clone(),
            role: f.role,
            base_link: link_name(f.base_link),
            tip_link: link_name(f.tip_link),
            joints: f
                .joints
                .iter()
                .map(|j| model.joints()[j.0].name.clone())
                .collect(),
            pad_radius_m: f.pad_radius,
            landmarks: f.landmarks.iter().map(|l| l.name.clone()).collect(),
        })
        .collect();
    ModelSummary {
        name: model.name().to_string(),
        source: source_text(model.source()),
        link_count: model.links().len(),
        joint_count: model.joints().len(),
        dof_count: model.dof_count(),
        actuator_count: model.actuator_count(),
        fingers,
        joints,
        actuators,
        couplings,
        warnings: model.warnings().iter().map(ToString::to_string).collect(),
    }
}

fn source_text(source: &orchard_model::ModelSource) -> String {
    match source {
        orchard_model::ModelSource::Builtin(n) => format!("built-in {n}"),
        orchard_model::ModelSource::File(p) => p.display().to_string(),
        orchard_model::ModelSource::Memory => "memory".into(),
    }
}

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or_else(|| "-".into(), |v| fmt(v * scale, digits))
}

/// The text rendering of a summary (units: deg, mm, N m, A).
pub fn render(s: &ModelSummary) -> String {
    let deg = 180.0 / std::f64::consts::PI;
    let mut text = format!(
        "model {} ({})\n{} links, {} joints, {} degrees of freedom, {} actuators\n\nfingers\n",
        s.name, s.source, s.link_count, s.joint_count, s.dof_count, s.actuator_count
    );
    let mut t = Table::new(["finger", "role", "base", "tip", "pad_mm", "joints"]);
    for f in &s.fingers {
        t.row([
            f.name.clone(),
            serde_json::to_value(f.role)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            f.base_link.clone(),
            f.tip_link.clone(),
            opt(f.pad_radius_m, 1e3, 1),
            f.joints.join(" "),
        ]);
    }
    text.push_str(&t.render());
    text.push_str("\njoints (limits in deg; mm for prismatic)\n");
    let mut t = Table::new([
        "joint", "kind", "parent", "child", "lower", "upper", "actuator", "ratio",
    ]);
    for j in s.joints.iter().filter(|j| j.kind != "fixed") {
        let scale = if j.kind == "prismatic" { 1e3 } else { deg };
        t.row([
            j.name.clone(),
            j.kind.to_string(),
            j.parent.clone(),
            j.child.clone(),
            opt(j.lower, scale, 1),
            opt(j.upper, scale, 1),
            j.actuator.clone().unwrap_or_default(),
            opt(j.ratio, 1.0, 3),
        ]);
    }
    text.push_str(&t.render());
    let fixed = s.joints.iter().filter(|j| j.kind == "fixed").count();
    if fixed > 0 {
        text.push_str(&format!("(+ {fixed} fixed joints)\n"));
    }
    text.push_str("\nactuators\n");
    let mut t = Table::new([
        "actuator",
        "gear_ratio",
        "stall_Nm",
        "k_t_Nm_per_A",
        "i_max_A",
        "joints",
    ]);
    for a in &s.actuators {
        t.row([
            a.name.clone(),
            opt(a.gear_ratio, 1.0, 1),
            opt(a.stall_torque_nm, 1.0, 3),
            opt(a.torque_constant_nm_per_a, 1.0, 3),
            opt(a.current_limit_a, 1.0, 2),
            a.joints.join(" "),
        ]);
    }
    text.push_str(&t.render());
    if !s.couplings.is_empty() {
        text.push_str("\ncouplings (q = ratio * u + offset)\n");
        for c in &s.couplings {
            let parts: Vec<String> = c
                .joints
                .iter()
                .map(|(j, r, o)| {
                    format!(
                        "{j} = {r:+} u{}",
                        if *o != 0.0 {
                            format!(" {o:+} rad")
                        } else {
                            String::new()
                        }
                    )
                })
                .collect();
            text.push_str(&format!("  {}: {}\n", c.actuator, parts.join(", ")));
        }
    }
    text
}

pub fn run(args: &SummaryArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load()?;
    for w in model.warnings() {
        eprintln!("warning: {w}");
    }
    let summary = summarize(&model);
    if out.json {
        print_json(&summary)
    } else {
        print_text(&render(&summary))
    }
}
