//! `orchard-hand grasp pinch`: the hand's three-finger fingertip pinch of a spherical fruit
//! (`orchard_planning`): contact points on the sphere (thumb opposing index and middle), IK of
//! each fingertip pad onto its point, then the grasp pipeline of `orchard_grasp` on the result:
//! force closure and the contact forces, joint torques and motor loads that hold the fruit's
//! weight, optionally with the paper's dynamic test (1.8 m/s² along each axis of H, both signs;
//! section 5.1) as held-grip load cases.
//!
//! The pinch layout and the sphere placement are the planning crate's orchard-hand rule
//! (`PinchLayout::orchard_three_finger`, `PinchLayout::orchard_sphere_center_h`).

use std::collections::BTreeMap;

use orchard_planning::{
    analyze_fingertip_grasp, fingertip_grasp, gravity_palm_down_h, pinch_targets,
    FingertipAnalysisOptions, FingertipGrasp, FingertipGraspAnalysis, FingertipGraspOptions,
    ObjectLoad, PinchLayout, Sphere,
};
use serde::Serialize;

use crate::commands::grasp::{render_load_cases, serde_status_text, status_text};
use crate::error::{bad_input, BadInputExt};
use crate::model_arg::ModelArgs;
use crate::output::{fmt, print_json, print_text, OutputMode, Table};
use crate::units::{G_PER_KG, MA_PER_A, MM_PER_M, MPA_PER_PA};

#[derive(Debug, Clone, clap::Args)]
pub struct PinchArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Fruit diameter, mm [default: the object library's `large_citrus_61`, 61 mm (paper Table
    /// 2); 38 mm is the small citrus].
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub diameter_mm: Option<f64>,
    /// Fruit mass, g [default: the object library's `large_citrus_61`, 138 g].
    #[arg(long, value_name = "G", allow_negative_numbers = true)]
    pub mass_g: Option<f64>,
    /// Also check the dynamic test: 1.8 m/s² along each axis of H, both signs.
    #[arg(long)]
    pub dynamic: bool,
}

/// The `--json` report: the planned grasp and its analysis.
#[derive(Debug, Serialize)]
pub struct PinchReport {
    pub diameter_m: f64,
    pub mass_kg: f64,
    pub gravity_h: [f64; 3],
    /// The grasp configuration, joint name -> rad (usable as `fk --config`).
    pub configuration: BTreeMap<String, f64>,
    /// The actuator positions, actuator name -> rad.
    pub actuator_configuration: BTreeMap<String, f64>,
    pub grasp: FingertipGrasp,
    pub analysis: FingertipGraspAnalysis,
}

/// Plans and analyses the pinch (used by `demo` too).
pub fn compute(args: &PinchArgs) -> anyhow::Result<PinchReport> {
    let fruit = orchard_planning::pinch_default_fruit()?;
    let diameter_m = args.diameter_mm.map_or(fruit.diameter, |d| d / MM_PER_M);
    let mass = args.mass_g.map_or(fruit.mass, |m| m / G_PER_KG);
    if !(diameter_m.is_finite() && diameter_m > 0.0) {
        return Err(bad_input(format!(
            "--diameter-mm: must be > 0, got {}",
            diameter_m * MM_PER_M
        )));
    }
    if !(mass.is_finite() && mass > 0.0) {
        return Err(bad_input(format!(
            "--mass-g: must be > 0, got {}",
            mass * G_PER_KG
        )));
    }
    let model = args.model.load_quietly()?;
    let radius = diameter_m / 2.0;
    let layout = PinchLayout::orchard_three_finger();
    let pad_radius = model
        .finger_by_name(&layout.thumb)
        .and_then(|f| f.pad_radius)
        .ok_or_else(|| {
            bad_input(format!(
                "model '{}': the pinch needs a '{}' finger with a pad radius",
                model.name(),
                layout.thumb
            ))
        })?;
    let sphere = Sphere {
        center_h: PinchLayout::orchard_sphere_center_h(radius, pad_radius),
        radius,
    };
    let targets = pinch_targets(&layout).bad_input()?;
    let grasp = fingertip_grasp(&model, &sphere, &targets, &FingertipGraspOptions::default())
        .bad_input()?;
    let g = gravity_palm_down_h();
    let load = if args.dynamic {
        ObjectLoad::with_dynamic_test(mass, g)
    } else {
        ObjectLoad::static_weight(mass, g)
    };
    let analysis =
        analyze_fingertip_grasp(&grasp, &load, &FingertipAnalysisOptions::default()).bad_input()?;
    let configuration = model
        .dof_names()
        .iter()
        .enumerate()
        .map(|(i, n)| (n.to_string(), grasp.joint_positions[i]))
        .collect();
    let actuator_configuration = model
        .actuators()
        .iter()
        .enumerate()
        .map(|(i, a)| (a.name.clone(), grasp.actuator_positions[i]))
        .collect();
    Ok(PinchReport {
        configuration,
        actuator_configuration,
        diameter_m,
        mass_kg: mass,
        gravity_h: g.into(),
        grasp,
        analysis,
    })
}

/// The text rendering (mm, N, N mm, MPa).
pub fn render(r: &PinchReport) -> String {
    let c = r.grasp.sphere.center_h;
    let mut s = format!(
        "three-finger pinch of a {} mm, {} g sphere centred at ({}, {}, {}) mm in H: {}\n",
        fmt(r.diameter_m * MM_PER_M, 1),
        fmt(r.mass_kg * G_PER_KG, 0),
        fmt(c.x * MM_PER_M, 1),
        fmt(c.y * MM_PER_M, 1),
        fmt(c.z * MM_PER_M, 1),
        serde_status_text(&r.grasp.reach)
    );
    let mut t = Table::new(["finger", "ik_residual_mm", "gap_mm", "pad_facing_deg"]);
    for f in &r.grasp.fingers {
        t.row([
            f.finger.clone(),
            fmt(f.ik_residual * MM_PER_M, 3),
            fmt(f.gap * MM_PER_M, 3),
            fmt(f.pad_facing_angle.to_degrees(), 1),
        ]);
    }
    s.push_str(&t.render());
    let Some(a) = &r.analysis.analysis else {
        s.push_str("the pinch is not reachable: no force analysis\n");
        return s;
    };
    s.push_str(&format!(
        "force closure: {}\n",
        status_text(&a.closure.status)
    ));
    let Some(fo) = &a.force_optimization else {
        return s;
    };
    let forces = fo.forces.as_ref();
    let o = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |v| fmt(v, 2));
    s.push_str(&format!(
        "static hold: {}; total normal force {} N, friction safety factor {}, actuator safety factor {}{}\n",
        status_text(&fo.status),
        o(forces.map(|f| f.total_normal_force)),
        o(forces.and_then(|f| f.friction_safety_factor)),
        o(forces.and_then(|f| f.actuator_safety_factor)),
        a.contact_limits.as_ref().map_or_else(String::new, |l| format!(
            "; patch limits at the contact forces: {} after {} solves",
            l.status, l.iterations
        ))
    ));
    if let Some(f) = forces {
        if !f.actuators.is_empty() {
            s.push_str("motor loads (static hold)\n");
            let mut t = Table::new(["actuator", "torque_Nmm", "load_ratio", "current_mA"]);
            for act in f.actuators.iter().filter(|x| x.torque != 0.0) {
                t.row([
                    act.name.clone(),
                    fmt(act.torque * MM_PER_M, 3),
                    fmt(act.load_ratio, 3),
                    act.current
                        .map_or_else(|| "-".into(), |i| fmt(i * MA_PER_A, 1)),
                ]);
            }
            s.push_str(&t.render());
        }
        let peak = f
            .contacts
            .iter()
            .filter_map(|c| c.hertz.map(|h| h.peak_pressure_pa))
            .reduce(f64::max);
        s.push_str(&format!(
            "static peak pressure {} MPa\n",
            peak.map_or_else(|| "-".into(), |p| fmt(p * MPA_PER_PA, 3))
        ));
    }
    s.push_str(&render_load_cases(a));
    s
}

pub fn run(args: &PinchArgs, out: OutputMode) -> anyhow::Result<()> {
    let report = compute(args)?;
    if out.json {
        print_json(&report)
    } else {
        print_text(&render(&report))
    }
}
