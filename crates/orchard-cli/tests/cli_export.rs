//! `orchard-hand export`: the files it writes read back through `--model`, and bad input exits
//! with code 2.

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_orchard-hand"))
        .args(args)
        .output()
        .expect("run orchard-hand")
}

fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("orchard-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn exported_urdf_and_mjcf_load_back_as_the_orchard_hand() {
    let dir = scratch("export");
    for (format, file) in [("urdf", "hand.urdf"), ("mjcf", "hand.xml")] {
        let path = dir.join(file);
        let o = run(&["export", format, "--out", path.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let o = run(&["model", "--model", path.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["name"], "orchard_hand");
        assert_eq!(v["dof_count"], 15);
        assert_eq!(v["actuator_count"], 14);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_prints_to_stdout_without_out() {
    let o = run(&["export", "urdf"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("<robot name=\"orchard_hand\">"));
}

#[test]
fn a_urdf_scene_or_an_unknown_gesture_is_bad_input() {
    let o = run(&[
        "export",
        "urdf",
        "--gesture",
        "two_finger_pinch",
        "--object",
        "cherry_tomato_26",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("MJCF only"));
    let o = run(&[
        "export",
        "mjcf",
        "--gesture",
        "no_such_gesture",
        "--object",
        "cherry_tomato_26",
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("gesture"));
}
