//! `orchard-hand gestures`: the orchard gesture library (`orchard_planning::gesture`), checked
//! against the hand model. Without a name: one line per gesture (name, Feix class, fingers and
//! roles, opposition, expected segments, object class); `--json`: the list of gesture entries
//! (SI: angles in rad, placement in m). With a name: that gesture in detail (angles in deg,
//! placement in mm); `--json`: its entry. An unknown name is bad input (exit 2) and lists the
//! known names.

use std::path::PathBuf;

use orchard_model::HandModel;
use orchard_planning::gesture::{Gesture, GestureLibrary, ResolvedGesture};

use crate::error::BadInputExt;
use crate::model_arg::ModelArgs;
use crate::output::{fmt, print_json, print_text, OutputMode, Table};

#[derive(Debug, clap::Args)]
pub struct GesturesArgs {
    /// Show one gesture in detail (default: list them all).
    #[arg(value_name = "NAME")]
    pub name: Option<String>,
    /// Gesture file (format of data/gestures.toml); default: the built-in library.
    #[arg(long, value_name = "FILE")]
    pub gestures: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Loads the library and checks every gesture against the model (bad files, bad names and
/// gestures that do not fit the hand are bad input).
pub fn load(
    args: &GesturesArgs,
    model: &HandModel,
) -> anyhow::Result<(GestureLibrary, Vec<ResolvedGesture>)> {
    let library = match &args.gestures {
        None => GestureLibrary::builtin(),
        Some(path) => GestureLibrary::load(path).bad_input()?,
    };
    let resolved = library.validate_for(model).bad_input()?;
    Ok((library, resolved))
}

fn fingers_cell(g: &Gesture) -> String {
    g.involved_fingers()
        .map(|f| format!("{}:{}", f.finger, f.role))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Segment names shortened for the list table (`fingertip` -> `tip`, `proximal` -> `prox`).
fn short(segment: &str) -> &str {
    match segment {
        "fingertip" => "tip",
        "distal" => "dist",
        "middle" => "mid",
        "proximal" => "prox",
        other => other,
    }
}

fn segments_cell(g: &Gesture) -> String {
    let mut parts: Vec<String> = g
        .involved_fingers()
        .map(|f| {
            let segs: Vec<&str> = f.segments.iter().map(|s| short(s.name())).collect();
            format!("{}={}", f.finger, segs.join(","))
        })
        .collect();
    if g.palm_contact() {
        parts.push("palm".into());
    }
    parts.join(" ")
}

/// The list rendering.
pub fn render_list(library: &GestureLibrary) -> String {
    let mut s = format!(
        "{} orchard gestures ({}; Feix GRASP taxonomy classes; segments: tip = fingertip pad, \
         dist/mid/prox = distal/middle/proximal link)\n",
        library.gestures().len(),
        library.source_name()
    );
    let mut t = Table::new([
        "name",
        "feix",
        "fingers",
        "opposition",
        "segments",
        "object_class",
    ]);
    for g in library.gestures() {
        t.row([
            g.name().to_string(),
            format!("{} ({})", g.feix().class, g.feix().number),
            fingers_cell(g),
            g.opposition().to_string(),
            segments_cell(g),
            g.object_class().to_string(),
        ]);
    }
    s.push_str(&t.render());
    if !library.table2().is_empty() {
        s.push_str("\npaper Table 2 groups\n");
        let mut t = Table::new(["group", "gesture", "object", "paper_success"]);
        for g in library.table2() {
            t.row([
                g.group.clone(),
                g.gesture.clone(),
                g.object.clone(),
                format!("{}%", fmt(100.0 * g.paper_success_rate, 0)),
            ]);
        }
        s.push_str(&t.render());
    }
    s
}

/// The detailed rendering of one gesture (deg, mm).
pub fn render_one(
    library: &GestureLibrary,
    model: &HandModel,
    g: &Gesture,
    r: &ResolvedGesture,
) -> String {
    let class = library.class_of(g);
    let p = g.placement();
    let mm = |v: f64| fmt(v * 1e3, 1);
    let vec =
        |v: &nalgebra::Vector3<f64>| format!("[{}, {}, {}]", fmt(v.x, 3), fmt(v.y, 3), fmt(v.z, 3));
    let mut s = format!(
        "{} ({})\n  task {}; Feix {} ({}, {}); {} opposition, thumb {}\n  object class {} ({} {}-{} mm); working orientation {} (gravity {} in H)\n",
        g.name(),
        g.label(),
        g.task(),
        g.feix().class,
        g.feix().number,
        g.feix().grasp_type,
        g.opposition(),
        g.thumb(),
        class.name,
        class.size,
        mm(class.min_size),
        mm(class.max_size),
        g.orientation(),
        vec(&g.gravity_direction_h()),
    );
    s.push_str(&format!(
        "  placement {}: centre = [{}, {}, {}] mm + {} * size/2 * {}{}\n",
        p.approach,
        mm(p.anchor_h.x),
        mm(p.anchor_h.y),
        mm(p.anchor_h.z),
        fmt(p.size_factor, 3),
        vec(&p.direction_h),
        p.axis_h
            .map(|a| format!(", axis {}", vec(&a)))
            .unwrap_or_default()
    ));
    let mut t = Table::new(["finger", "role", "segments"]);
    for f in g.fingers() {
        let segs: Vec<&str> = f.segments.iter().map(|s| s.name()).collect();
        t.row([f.finger.clone(), f.role.to_string(), segs.join(", ")]);
    }
    t.row([
        "palm".to_string(),
        String::new(),
        if g.palm_contact() { "palm" } else { "" }.to_string(),
    ]);
    s.push('\n');
    s.push_str(&t.render());
    let mut t = Table::new(["actuator", "start_deg", "part", "synergy"]);
    for (i, a) in model.actuators().iter().enumerate() {
        let in_preshape = g.preshape().iter().any(|p| p.actuator == a.name);
        t.row([
            a.name.clone(),
            fmt(r.preshape()[i].to_degrees(), 1),
            if in_preshape { "preshape" } else { "rest" }.to_string(),
            fmt(r.synergy()[i], 2),
        ]);
    }
    s.push('\n');
    s.push_str(&t.render());
    s.push_str(&format!(
        "\nreconstruction: {}\nsource: {}\n",
        g.reconstruction(),
        g.source()
    ));
    s
}

pub fn run(args: &GesturesArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load_quietly()?;
    let (library, resolved) = load(args, &model)?;
    match &args.name {
        None if out.json => print_json(library.gestures()),
        None => print_text(&render_list(&library)),
        Some(name) => {
            let g = library.gesture(name).bad_input()?;
            if out.json {
                print_json(g)
            } else {
                let r = resolved
                    .iter()
                    .find(|r| r.name() == g.name())
                    .expect("every gesture was resolved");
                print_text(&render_one(&library, &model, g, r))
            }
        }
    }
}
