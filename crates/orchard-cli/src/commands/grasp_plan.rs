//! `orchard-hand grasp plan`: grasp synthesis of a named gesture on an object
//! (`orchard_planning::gesture_plan`), or the paper's nine Table 2 groups side by side with the
//! paper's outcome. Text in mm, N and MPa; `--json` is the library's SI report.

use std::path::PathBuf;

use orchard_figures::{grasp_figure, plan_scene, GraspFigureOptions};
use orchard_geometry::GeometryModel;
use orchard_object::Object;
use orchard_planning::gesture_plan::{plan_gesture, plan_table2, Table2Report};
use orchard_planning::plan::{GraspPlan, PlanOptions};

use crate::error::{bad_input, BadInputExt};
use crate::library_arg::{gesture_library, object_library};
use crate::model_arg::ModelArgs;
use crate::output::{fmt, print_json, print_text, OutputMode, Table};
use crate::units::{MM_PER_M, MPA_PER_PA};

#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Gesture name (`orchard-hand gestures` lists them).
    #[arg(long, value_name = "NAME", required_unless_present = "table2")]
    pub gesture: Option<String>,
    /// Object name in the object library (`orchard-hand objects` lists them).
    #[arg(long, value_name = "NAME", conflicts_with = "table2")]
    pub object: Option<String>,
    /// An object file (TOML, `[[object]]` entries): its first object, or the one named by
    /// `--object`.
    #[arg(long, value_name = "FILE")]
    pub object_file: Option<PathBuf>,
    /// A gesture file instead of the built-in `data/gestures.toml`.
    #[arg(long, value_name = "FILE")]
    pub gestures: Option<PathBuf>,
    /// Placement samples of the search (besides the nominal placement) [default: 48].
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Seed of the placement sampling [default: 0].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Plan the nine groups of the paper's Table 2.
    #[arg(long)]
    pub table2: bool,
    /// Write the grasp figure (SVG and PNG, three projections) into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Largest `--samples`.
const MAX_SAMPLES: usize = 100_000;

fn options(args: &PlanArgs) -> anyhow::Result<PlanOptions> {
    let mut o = PlanOptions::default();
    if let Some(n) = args.samples {
        if n > MAX_SAMPLES {
            return Err(bad_input(format!(
                "--samples must be at most {MAX_SAMPLES}, got {n}"
            )));
        }
        o.search.samples = n;
    }
    if let Some(s) = args.seed {
        o.search.seed = s;
    }
    Ok(o)
}

fn pick_object(args: &PlanArgs, objects: &[Object]) -> anyhow::Result<Object> {
    match (&args.object, &args.object_file) {
        (Some(name), _) => Ok(orchard_object::find_object(objects, name)
            .bad_input()?
            .clone()),
        (None, Some(_)) => objects
            .first()
            .cloned()
            .ok_or_else(|| bad_input("--object-file: no object in the file")),
        (None, None) => Err(bad_input("give --object NAME or --object-file FILE")),
    }
}

fn write_figure(
    args: &PlanArgs,
    plan: &GraspPlan,
    object: &Object,
    name: &str,
) -> anyhow::Result<()> {
    let Some(dir) = &args.out else {
        return Ok(());
    };
    std::fs::create_dir_all(dir).bad_input_in(format!("{}", dir.display()))?;
    let model = args.model.load()?;
    let geometry = GeometryModel::from_hand(&model).bad_input()?;
    let scene = plan_scene(&model, &geometry, plan, object);
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    grasp_figure(
        &scene,
        Some(&svg),
        Some(&png),
        &GraspFigureOptions::default(),
    )?;
    eprintln!("wrote {} and {}", svg.display(), png.display());
    Ok(())
}

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or_else(|| "-".into(), |v| fmt(v * scale, digits))
}

/// The text rendering of one plan.
pub fn render(p: &GraspPlan) -> String {
    let mut s = format!("{} on {}: {}\n", p.gesture, p.object, p.status);
    let mut t = Table::new(["contact", "x_mm", "y_mm", "z_mm", "f_n_N", "a_mm", "p0_MPa"]);
    for c in &p.contacts {
        let name = match &c.finger {
            Some(f) => format!("{f} {}", c.segment.name()),
            None => "palm".into(),
        };
        t.row([
            name,
            fmt(c.position_h[0] * MM_PER_M, 1),
            fmt(c.position_h[1] * MM_PER_M, 1),
            fmt(c.position_h[2] * MM_PER_M, 1),
            opt(c.normal_force, 1.0, 3),
            opt(c.patch_semi_axes.map(|a| a[0].max(a[1])), MM_PER_M, 2),
            opt(c.peak_pressure, MPA_PER_PA, 3),
        ]);
    }
    s.push_str(&t.render());
    s.push_str(&format!(
        "force closure: {}; epsilon_L1 {}; approach cosine {}\n",
        p.force_closure
            .map_or("not analysed".into(), |b| b.to_string()),
        opt(p.epsilon_l1, 1.0, 4),
        opt(p.approach_cosine, 1.0, 2)
    ));
    if !p.load_cases.is_empty() {
        let mut t = Table::new(["load case (held grip)", "verdict", "least margin N"]);
        for c in &p.load_cases {
            t.row([
                c.label.clone(),
                c.verdict.clone(),
                opt(c.least_cone_margin, 1.0, 4),
            ]);
        }
        s.push_str(&t.render());
    }
    s.push_str(&format!(
        "{} candidate placements in {:.3} s\n",
        p.evaluations, p.elapsed_s
    ));
    s
}

/// The text rendering of the Table 2 report.
pub fn render_table2(r: &Table2Report) -> String {
    let mut t = Table::new([
        "group", "gesture", "object", "model", "paper S", "agree", "reason",
    ]);
    for g in &r.groups {
        t.row([
            g.group.clone(),
            g.gesture.clone(),
            g.object.clone(),
            g.status.clone(),
            format!("{:.0} %", g.paper_success_rate * 100.0),
            if g.agrees_with_paper { "yes" } else { "no" }.to_string(),
            g.reason.clone().unwrap_or_default(),
        ]);
    }
    let mut s = t.render();
    s.push_str(&format!(
        "{} of {} groups agree with the paper ({:.1} s)\n",
        r.agreements,
        r.groups.len(),
        r.elapsed_s
    ));
    s
}

pub fn run(args: &PlanArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load_quietly()?;
    let lib = gesture_library(args.gestures.as_deref())?;
    let opts = options(args)?;
    let objects = object_library(args.object_file.as_deref())?;
    if args.table2 {
        let report = plan_table2(&model, &lib, &objects, &opts).bad_input()?;
        if args.out.is_some() {
            for g in &report.groups {
                let object = orchard_object::find_object(&objects, &g.object).bad_input()?;
                write_figure(args, &g.plan, object, &format!("table2_{}", g.group))?;
            }
        }
        return if out.json {
            print_json(&report)
        } else {
            print_text(&render_table2(&report))
        };
    }
    let object = pick_object(args, &objects)?;
    let gesture = args
        .gesture
        .as_deref()
        .ok_or_else(|| bad_input("give --gesture NAME or --table2"))?;
    let plan = plan_gesture(&model, &lib, gesture, &object, &opts).bad_input()?;
    write_figure(args, &plan, &object, "grasp")?;
    if out.json {
        print_json(&plan)
    } else {
        print_text(&render(&plan))
    }
}
