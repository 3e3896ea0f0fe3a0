//! End-to-end test of `orchard-hand experiments` with the reduced settings (`--quick`): the
//! files are written, `results.json` parses with one key per experiment, the HTML report is
//! self-contained, and bad options exit with code 2.

use std::process::Command;

use serde_json::Value;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_orchard-hand"))
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("orchard-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn quick_experiments_write_the_report_figures_and_results_json() {
    let dir = temp_dir("experiments");
    let o = bin()
        .args([
            "experiments",
            "--quick",
            "--seed",
            "3",
            "--trials",
            "2",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let printed: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let results: Value = serde_json::from_str(&text).expect("results.json is JSON");
    for key in [
        "kapandji",
        "workspace",
        "control",
        "table2",
        "table3",
        "range",
    ] {
        assert!(results.get(key).is_some(), "results.json lacks {key}");
        assert_eq!(
            results[key], printed[key],
            "{key} differs between stdout and the file"
        );
    }
    assert_eq!(results["seed"], 3);
    assert_eq!(results["trials"], 2);
    let groups = results["table2"]["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 9);
    for g in groups {
        for k in [
            "group",
            "gesture",
            "object",
            "success_rate",
            "paper_success_rate",
            "trials",
            "failures",
        ] {
            assert!(g.get(k).is_some(), "table2 group lacks {k}: {g}");
        }
        let s = g["success_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&s));
    }
    let t3 = &results["table3"];
    assert_eq!(t3["gestures"].as_array().unwrap().len(), 4);
    assert!(t3["spearman"].is_object());
    for k in [
        "thumb_tip_largest_in_pinches",
        "envelope_max_above_pinch_max",
        "envelope_total_above_pinch_total",
    ] {
        assert!(t3["observations"][k]["model"].is_boolean(), "{k}");
    }
    let range = &results["range"];
    assert!(range.get("min_diameter_m").is_some() && range.get("max_diameter_m").is_some());
    assert_eq!(range["points"].as_array().unwrap().len(), 3);

    for f in results["files"].as_array().unwrap() {
        let path = dir.join(f.as_str().unwrap());
        let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} missing or empty", path.display());
    }
    for f in [
        "report.md",
        "report.html",
        "figure16_four_finger_grasp.svg",
        "step_responses.png",
    ] {
        assert!(dir.join(f).exists(), "{f} not written");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("<svg"), "figures are not inline");
    assert!(!html.contains(".svg)"), "a figure link was left as a link");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## Table 3"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_trial_count_exits_2_naming_the_option() {
    let dir = temp_dir("experiments-bad");
    let o = bin()
        .args(["experiments", "--quick", "--trials", "0", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("trials"));
}
