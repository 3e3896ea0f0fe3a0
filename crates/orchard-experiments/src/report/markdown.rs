//! The Markdown report (`report.md`): every section of an
//! [`ExperimentsReport`](crate::ExperimentsReport) as headings, tables and figure links
//! (`![title](stem.svg)`, files beside the report). Lengths in mm, masses in g, volumes in cm³.

use std::fmt::Write;

use super::{figure16_stem, RANGE_STEM, STEP_STEM, TRACE_STEM, WORKSPACE_STEM};
use crate::ExperimentsReport;

const MM: f64 = 1e3;
const G: f64 = 1e3;
const CM3: f64 = 1e6;

fn opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{:.*}", digits, x * scale))
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// Renders `r` as Markdown.
pub fn render(r: &ExperimentsReport) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "# Orchard hand experiments in simulation\n");
    let _ = writeln!(
        w,
        "Hand `{}`, seed {}, {} trials per Table 2 group requested; {:.1} s in all ({}).\n",
        r.hand,
        r.seed,
        r.trials,
        r.elapsed_s,
        r.timings_s
            .iter()
            .map(|(k, v)| format!("{k} {v:.1} s"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(w, "Machine-readable results (SI units): `results.json`.\n");

    // Kapandji.
    let _ = writeln!(w, "## Kapandji opposition test\n");
    let _ = writeln!(
        w,
        "Score **{}/10** (the paper claims 9), tolerance {:.1} mm.\n",
        r.kapandji.score,
        r.kapandji.tolerance * MM
    );
    let _ = writeln!(
        w,
        "| level | target | pass | residual (mm) |\n|---|---|---|---|"
    );
    for l in &r.kapandji.levels {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {:.2} |",
            l.level,
            l.name,
            yes(l.pass),
            l.residual * MM
        );
    }

    // Workspace.
    let _ = writeln!(w, "\n## Fingertip workspaces (paper Figure 7)\n");
    let v = &r.workspace.volumes;
    let _ = writeln!(
        w,
        "{} quasi-random samples per finger, {:.1} mm voxels.\n",
        r.workspace.samples_per_finger,
        v.resolution_m * MM
    );
    let _ = writeln!(w, "| finger | volume (cm³) |\n|---|---|");
    for f in &v.fingers {
        let _ = writeln!(w, "| {} | {:.1} |", f.finger, f.volume_m3 * CM3);
    }
    for o in &v.thumb_overlaps {
        let _ = writeln!(
            w,
            "| {} ∩ {} | {:.2} |",
            o.thumb,
            o.finger,
            o.volume_m3 * CM3
        );
    }
    let _ = writeln!(w, "\n![Fingertip workspaces]({WORKSPACE_STEM}.svg)\n");

    // Table 2.
    let _ = writeln!(w, "## Table 2: gesture groups\n");
    let _ = writeln!(
        w,
        "{}. The model agrees with the paper's outcome in {} of {} groups.\n",
        r.table2.method,
        r.table2.agreements,
        r.table2.groups.len()
    );
    let _ = writeln!(
        w,
        "| group | gesture | object | model S | paper S | status | margin (N) | failure |\n|---|---|---|---|---|---|---|---|"
    );
    for g in &r.table2.groups {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {:.0} % | {:.0} % | {} | {} | {} |",
            g.group,
            g.gesture,
            g.object,
            g.success_rate * 100.0,
            g.paper_success_rate * 100.0,
            g.status,
            opt(g.dynamic_margin, 1.0, 3),
            g.failures.join("; ")
        );
    }

    // Table 3.
    let t = &r.table3;
    let _ = writeln!(w, "\n## Table 3: contact forces on the navel orange\n");
    let _ = writeln!(
        w,
        "`{}`, {:.0} g; measured values: {}. Model forces: {}.\n",
        t.object,
        t.mass_kg * G,
        t.source,
        t.force_source
    );
    let _ = write!(w, "| site |");
    for g in &t.gestures {
        let _ = write!(w, " {} model (N) | paper (N) |", g.gesture);
    }
    let _ = write!(w, "\n|---|");
    for _ in &t.gestures {
        let _ = write!(w, "---|---|");
    }
    let _ = writeln!(w);
    if let Some(first) = t.gestures.first() {
        for (i, site) in first.sites.iter().enumerate() {
            let label = match &site.finger {
                Some(f) => format!("{} {f} {}", site.number, site.site),
                None => format!("{} palm", site.number),
            };
            let _ = write!(w, "| {label} |");
            for g in &t.gestures {
                let s = &g.sites[i];
                let _ = write!(w, " {:.2} | {} |", s.model_n, opt(s.paper_n, 1.0, 2));
            }
            let _ = writeln!(w);
        }
    }
    let _ = writeln!(
        w,
        "\n| gesture | type | status | sites model / paper | total model / paper (N) | max model / paper (N) | Spearman (listed sites) | Spearman (all 13, blank = 0) | other contacts |\n|---|---|---|---|---|---|---|---|---|"
    );
    for g in &t.gestures {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} / {} | {:.2} / {:.2} | {:.2} / {:.2} | {} | {} | {} |",
            g.gesture,
            g.grasp_type,
            g.reason.as_deref().unwrap_or(&g.status),
            g.model_sites_touched,
            g.paper_sites,
            g.model_total_n,
            g.paper_total_n,
            g.model_max_n,
            g.paper_max_n,
            opt(g.spearman, 1.0, 2),
            opt(g.spearman_all_sites, 1.0, 2),
            g.unmatched
                .iter()
                .map(|(k, f)| format!("{k} {f:.2} N"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let o = &t.observations;
    let _ = writeln!(w, "\nThe paper's observations, as the model finds them:\n");
    for (name, ob) in [
        (
            "thumb_tip_largest_in_pinches",
            &o.thumb_tip_largest_in_pinches,
        ),
        (
            "envelope_max_above_pinch_max",
            &o.envelope_max_above_pinch_max,
        ),
        (
            "envelope_total_above_pinch_total",
            &o.envelope_total_above_pinch_total,
        ),
    ] {
        let _ = writeln!(
            w,
            "- `{name}`: model **{}**, paper {}; {}",
            ob.model, ob.paper, ob.detail
        );
    }
    let _ = writeln!(
        w,
        "\nCan the measured forces hold the weight (docs/paper-notes.md erratum 9)?\n"
    );
    for c in &t.weight_checks {
        let _ = writeln!(w, "- {}", c.detail);
    }
    let _ = writeln!(w);
    for g in &t.gestures {
        let _ = writeln!(
            w,
            "![Figure 16: {}]({}.svg)\n",
            g.paper_label,
            figure16_stem(&g.gesture)
        );
    }

    // Range.
    let rs = &r.range;
    let sw = &rs.sweep;
    let _ = writeln!(w, "## Graspable range of citrus spheres\n");
    let _ = writeln!(
        w,
        "Citrus density {:.0} kg/m³: {}.\n",
        sw.density.density_kg_m3, sw.density.method
    );
    let _ = writeln!(
        w,
        "The model grasps spheres of **{} to {} mm** ({} to {} g) with at least one stable gesture; the paper: {:.0}-{:.0} mm, {:.0}-{:.0} g. Reaches the paper's smallest: {}, its largest: {}, every swept size in the paper's range graspable: {}{}.\n",
        opt(sw.min_diameter_m, MM, 0),
        opt(sw.max_diameter_m, MM, 0),
        opt(sw.min_mass_kg, G, 0),
        opt(sw.max_mass_kg, G, 0),
        sw.paper_diameter_range_m[0] * MM,
        sw.paper_diameter_range_m[1] * MM,
        sw.paper_mass_range_kg[0] * G,
        sw.paper_mass_range_kg[1] * G,
        yes(rs.reaches_paper_min),
        yes(rs.reaches_paper_max),
        yes(rs.covers_paper_range),
        if sw.gaps_m.is_empty() {
            String::new()
        } else {
            format!(
                "; sizes inside the model's range without a stable gesture: {} mm",
                sw.gaps_m
                    .iter()
                    .map(|d| format!("{:.0}", d * MM))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    );
    let _ = writeln!(
        w,
        "{} plans ({} gestures x {} sizes) in {:.1} s.\n",
        sw.plans,
        sw.gestures.len(),
        sw.points.len(),
        sw.elapsed_s
    );
    let _ = writeln!(
        w,
        "| diameter (mm) | mass (g) | best gesture | status | margin (N) | stable gestures |\n|---|---|---|---|---|---|"
    );
    for p in &sw.points {
        let _ = writeln!(
            w,
            "| {:.0} | {:.1} | {} | {} | {} | {} |",
            p.diameter_m * MM,
            p.mass_kg * G,
            p.best_gesture,
            p.best_status,
            opt(p.best_margin, 1.0, 3),
            if p.stable_gestures.is_empty() {
                "-".to_string()
            } else {
                p.stable_gestures.join(", ")
            }
        );
    }
    if sw.points.iter().any(|p| p.best_margin.is_some()) {
        let _ = writeln!(w, "\n![Graspable range]({RANGE_STEM}.svg)\n");
    }

    // Control.
    let c = &r.control;
    let _ = writeln!(w, "## Joint control\n");
    let _ = writeln!(
        w,
        "Feed-forward PID per actuator at {:.0} Hz (data/control.toml). Step responses from mid-range:\n",
        c.control_rate_hz
    );
    let _ = writeln!(
        w,
        "| actuator | step (rad) | rise time (ms) | overshoot (%) | settling (ms) | steady-state error (mrad) | peak current (A) |\n|---|---|---|---|---|---|---|"
    );
    for st in &c.steps {
        let m = &st.metrics;
        let _ = writeln!(
            w,
            "| {} | {:.3} | {} | {:.1} | {} | {:.2} | {:.3} |",
            st.actuator,
            st.step_rad,
            opt(m.rise_time_s, 1e3, 1),
            m.overshoot * 100.0,
            opt(m.settling_time_s, 1e3, 1),
            m.steady_state_error_rad * 1e3,
            st.peak_current_a
        );
    }
    let _ = writeln!(w, "\n![Step responses]({STEP_STEM}.svg)\n");
    match &c.gesture {
        Some(g) => {
            let _ = writeln!(
                w,
                "Gesture trace: `{}` on `{}`, {:.1} s; hold torque from the plan's static grip, applied as feed-forward and as load.\n",
                g.gesture, g.object, g.duration_s
            );
            let _ = writeln!(
                w,
                "| actuator | hold torque (mN m) | final current (A) | peak current (A) | final tracking error (mrad) |\n|---|---|---|---|---|"
            );
            for a in &g.actuators {
                let _ = writeln!(
                    w,
                    "| {} | {:.2} | {:.3} | {:.3} | {:.2} |",
                    a.actuator,
                    a.hold_torque_nm * 1e3,
                    a.final_current_a,
                    a.peak_current_a,
                    a.final_tracking_error_rad * 1e3
                );
            }
            let _ = writeln!(w, "\n![Gesture currents]({TRACE_STEM}.svg)\n");
        }
        None => {
            let _ = writeln!(
                w,
                "No gesture trace: {}.\n",
                c.gesture_note.as_deref().unwrap_or("no plan")
            );
        }
    }

    let _ = writeln!(w, "## Files\n");
    for f in &r.files {
        let _ = writeln!(w, "- `{f}`");
    }
    s
}
