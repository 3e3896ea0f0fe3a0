//! `orchard-hand view`: the page file, the scene JSON, and bad input (exit code 2). The page
//! in a browser is tested in `crates/orchard-viewer/tests/browser.rs`.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_orchard-hand"))
        .args(args)
        .output()
        .expect("run orchard-hand")
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orchard-cli-view-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn view_out_writes_one_self_contained_page_of_the_hand_at_rest() {
    let dir = scratch("out");
    let page = dir.join("hand.html");
    let o = run(&["view", "--out", page.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(
        html.contains("<title>orchard_hand at rest</title>"),
        "title"
    );
    assert!(!html.contains(" src="), "the page loads nothing");
    assert!(html.contains(r#""three":"data:text/javascript;base64,"#));
}

#[test]
fn view_json_prints_the_scene_at_a_configuration_file() {
    let dir = scratch("json");
    let config = dir.join("q.json");
    std::fs::write(&config, r#"{"index_mcp": 0.5}"#).unwrap();
    let o = run(&["view", "--json", "--config", config.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let scene: Value = serde_json::from_slice(&o.stdout).unwrap();
    let dofs = scene["dofs"].as_array().unwrap();
    let i = dofs.iter().position(|d| d == "index_mcp").unwrap();
    assert_eq!(scene["initial_joints"][i], 0.5);
    assert_eq!(scene["contacts"].as_array().unwrap().len(), 0);
}

#[test]
fn view_with_bad_input_exits_2_naming_the_problem() {
    let dir = scratch("bad");
    let config = dir.join("q.json");
    std::fs::write(&config, r#"{"no_such_joint": 0.5}"#).unwrap();
    let o = run(&[
        "view",
        "--config",
        config.to_str().unwrap(),
        "--out",
        "x.html",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no_such_joint"));
    let o = run(&["view", "--gesture", "two_finger_pinch"]);
    assert_eq!(o.status.code(), Some(2), "--gesture needs --object");
    let o = run(&[
        "view",
        "--gesture",
        "nope",
        "--object",
        "cherry_tomato_26",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope"));
    let o = run(&["view", "--workspace", "1000000", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("workspace"));
}
