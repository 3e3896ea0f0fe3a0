//! `orchard-hand ik`: numerical inverse kinematics of one or more fingertips to targets in H
//! (`orchard_kinematics::fingertip_ik`: `solve_ik`'s bounded Levenberg-Marquardt over the
//! actuators, so coupled joints stay coupled, with deterministic multi-start). This module
//! parses the flags (targets in mm or a file in m) and renders; the solve and the report are
//! the library's.
//!
//! Only the actuators that drive the targeted fingers' joints move; the others stay at the seed.

use std::cell::Cell;
use std::path::{Path, PathBuf};

use nalgebra::Point3;
use orchard_kinematics::fingertip_ik::{
    fingertip_ik, FingertipIkOptions, FingertipIkReport, FingertipTarget, MAX_STARTS,
};
use orchard_kinematics::IkStatus;
use orchard_model::{joint_config, ranges};
use serde::de::{DeserializeSeed, SeqAccess, Visitor};
use serde::Deserialize;

use crate::error::{bad_input, BadInputExt};
use crate::joint_config::read_actuator_config;
use crate::model_arg::ModelArgs;
use crate::output::{fmt, print_json, print_text, OutputMode, Table};

#[derive(Debug, clap::Args)]
pub struct IkArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Finger (name or role) whose tip goes to the matching `--target-mm`; repeatable.
    #[arg(long, value_name = "FINGER")]
    pub finger: Vec<String>,
    /// Target of the matching `--finger`'s tip in H, mm, as `x,y,z`; repeatable.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub target_mm: Vec<String>,
    /// JSON file of targets: `[{"finger": "index", "target": [x, y, z]}]` (m, in H).
    #[arg(long, value_name = "FILE.json")]
    pub targets: Option<PathBuf>,
    /// Starting actuator positions: JSON object actuator name -> rad (others 0, clamped into
    /// the bounds).
    #[arg(long, value_name = "FILE.json")]
    pub seed: Option<PathBuf>,
    /// Converged when the stacked residual is at most this, mm [default: the library's,
    /// 1e-4 mm].
    #[arg(long, value_name = "MM")]
    pub tolerance_mm: Option<f64>,
    /// Quasi-random starts tried after the seed (at most 1000) [default: the library's, 8].
    #[arg(long, value_name = "N")]
    pub starts: Option<usize>,
}

/// One entry of a `--targets` file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetSpec {
    finger: String,
    /// m, in H.
    target: [f64; 3],
}

/// The entries of a `--targets` array, read one by one so that an error names its entry
/// (`index`: the entry being read, `None` outside the array).
struct TargetList<'a> {
    index: &'a Cell<Option<usize>>,
}

impl<'de> DeserializeSeed<'de> for TargetList<'_> {
    type Value = Vec<TargetSpec>;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for TargetList<'_> {
    type Value = Vec<TargetSpec>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "an array of {{\"finger\": ..., \"target\": [x, y, z]}}")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        loop {
            self.index.set(Some(out.len()));
            match seq.next_element::<TargetSpec>()? {
                Some(t) => out.push(t),
                None => {
                    self.index.set(None);
                    return Ok(out);
                }
            }
        }
    }
}

fn parse_mm_triple(s: &str) -> anyhow::Result<Point3<f64>> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Option<Vec<f64>> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect();
    match nums {
        Some(v) if v.len() == 3 => {
            for x in &v {
                ranges::COORDINATE
                    .check_scaled(*x, 1e-3, "mm")
                    .map_err(|m| bad_input(format!("--target-mm '{s}': {m}")))?;
            }
            Ok(Point3::new(v[0], v[1], v[2]) * 1e-3)
        }
        _ => Err(bad_input(format!(
            "--target-mm '{s}': expected three finite numbers x,y,z (mm)"
        ))),
    }
}

fn read_targets(path: &Path) -> anyhow::Result<Vec<FingertipTarget>> {
    let text = std::fs::read_to_string(path)
        .bad_input_in(format!("{}: cannot read file", path.display()))?;
    parse_targets(&text).map_err(|m| bad_input(format!("{}: {m}", path.display())))
}

/// Parses a `--targets` file: a JSON array of `{"finger": name, "target": [x, y, z]}` (m, in H).
/// Unknown or repeated fields are errors, and every error names the entry (`[2]`) and the line;
/// a UTF-8 byte-order mark is skipped.
fn parse_targets(text: &str) -> Result<Vec<FingertipTarget>, String> {
    let index = Cell::new(None);
    let mut d = serde_json::Deserializer::from_str(joint_config::strip_bom(text));
    let specs = TargetList { index: &index }
        .deserialize(&mut d)
        .and_then(|v| d.end().map(|()| v))
        .map_err(|e| {
            let entry = index.get().map_or_else(String::new, |i| format!("[{i}] "));
            format!(
                "{entry}(line {}, column {}): {}",
                e.line(),
                e.column(),
                joint_config::json_message(&e)
            )
        })?;
    specs
        .into_iter()
        .enumerate()
        .map(|(i, t)| {
            for x in t.target {
                ranges::COORDINATE
                    .check(x)
                    .map_err(|m| format!("[{i}].target: {m}"))?;
            }
            Ok(FingertipTarget {
                finger: t.finger,
                target_h: Point3::from(t.target),
            })
        })
        .collect()
}

pub fn run(args: &IkArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load_quietly()?;
    if args.finger.len() != args.target_mm.len() {
        return Err(bad_input(format!(
            "give one --target-mm per --finger (got {} fingers, {} targets)",
            args.finger.len(),
            args.target_mm.len()
        )));
    }
    let mut targets: Vec<FingertipTarget> = args
        .finger
        .iter()
        .zip(&args.target_mm)
        .map(|(f, t)| {
            Ok(FingertipTarget {
                finger: f.clone(),
                target_h: parse_mm_triple(t)?,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    if let Some(path) = &args.targets {
        targets.extend(read_targets(path)?);
    }
    if targets.is_empty() {
        return Err(bad_input(
            "no targets: give --finger NAME --target-mm X,Y,Z or --targets FILE.json",
        ));
    }
    let defaults = FingertipIkOptions::default();
    let starts = args.starts.unwrap_or(defaults.starts);
    if starts > MAX_STARTS {
        return Err(bad_input(format!(
            "--starts: must be at most {MAX_STARTS}, got {starts}"
        )));
    }
    let tolerance_m = match args.tolerance_mm {
        Some(mm) if !(mm.is_finite() && mm > 0.0) => {
            return Err(bad_input(format!("--tolerance-mm: must be > 0, got {mm}")))
        }
        Some(mm) => mm * 1e-3,
        None => defaults.tolerance_m,
    };
    let seed = match &args.seed {
        Some(p) => Some(read_actuator_config(&model, p)?),
        None => None,
    };
    let options = FingertipIkOptions {
        seed,
        tolerance_m,
        starts,
    };
    let report = fingertip_ik(&model, &targets, &options).bad_input()?;
    if out.json {
        print_json(&report)
    } else {
        print_text(&render(&report))
    }
}

/// The text rendering (mm, deg).
pub fn render(report: &FingertipIkReport) -> String {
    let status = match report.status {
        IkStatus::Converged => "converged".to_string(),
        IkStatus::Unreachable { residual } => {
            format!("UNREACHABLE (best residual {:.3} mm)", residual * 1e3)
        }
    };
    let mut s = format!(
        "ik on '{}': {status}; residual {:.4} mm, {} iterations, {} start(s)\n",
        report.model,
        report.residual * 1e3,
        report.iterations,
        report.starts_used
    );
    let mut t = Table::new(["finger", "target_mm", "reached_mm", "residual_mm"]);
    let mm = |p: [f64; 3]| {
        format!(
            "({}, {}, {})",
            fmt(p[0] * 1e3, 2),
            fmt(p[1] * 1e3, 2),
            fmt(p[2] * 1e3, 2)
        )
    };
    for task in &report.tasks {
        t.row([
            task.finger.clone(),
            mm(task.target),
            mm(task.reached),
            fmt(task.residual * 1e3, 4),
        ]);
    }
    s.push_str(&t.render());
    s.push_str("\njoint positions\n");
    let deg = 180.0 / std::f64::consts::PI;
    let mut t = Table::new(["joint", "deg", "rad"]);
    for (name, q) in &report.joint_positions.0 {
        t.row([name.clone(), fmt(q * deg, 2), fmt(*q, 5)]);
    }
    s.push_str(&t.render());
    s
}
