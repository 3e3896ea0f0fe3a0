//! The Kapandji test on the built-in orchard hand: the paper's level-9 claim, and every passing
//! level re-checked with the reference forward kinematics against hand-derived landmark points.

use nalgebra::Point3;
use orchard_kinematics::kapandji::*;
use orchard_kinematics::{forward_kinematics_reference, KinematicsData};
use orchard_model::*;

/// The ten targets of the module docs, derived by hand for the shipped model (mm, link frame):
/// phalanx segments run along x with the D-H offsets (Table 1 physical reading), the palmar side
/// is +y, the radial (thumb) side of the index is +z (the flexion axis points toward -z_H),
/// phalanx radius 12 mm, pad radius 10 mm.
fn expected_targets() -> Vec<(u8, &'static str, [f64; 3])> {
    vec![
        (1, "index_proximal", [21.0, 0.0, 2.75 + 12.0]), // mid of (0,0,0)-(42,0,5.5) + radius
        (2, "index_middle", [21.0, 0.0, 0.5 + 12.0]),    // mid of (0,0,0)-(42,0,1) + radius
        (3, "index_tip", [0.0, 0.0, 0.0]),
        (4, "middle_tip", [0.0, 0.0, 0.0]),
        (5, "ring_tip", [0.0, 0.0, 0.0]),
        (6, "ring_distal", [15.0, 10.0, 2.75]), // mid of (0,0,0)-(30,0,5.5) + pad radius
        (7, "ring_distal", [0.0, 12.0, 0.0]),   // DIP + max(12, 10)
        (8, "ring_middle", [0.0, 12.0, 0.0]),   // PIP + 12
        (9, "ring_proximal", [0.0, 12.0, 0.0]), // MCP + max(12, knuckle 8)
        (10, "palm", [-47.5, -12.0, -8.0]),     // palm landmark
    ]
}

fn joints_of(model: &HandModel, config: &std::collections::BTreeMap<String, f64>) -> JointVector {
    assert_eq!(config.len(), model.dof_count());
    let mut q = model.zero_joints();
    for (name, v) in config {
        q[model.dof_id(name).unwrap().0] = *v;
    }
    q
}

#[test]
fn targets_match_hand_derived_definitions() {
    let m = orchard_hand();
    let t = kapandji_targets(&m).unwrap();
    assert_eq!(t.len(), 10);
    for ((level, link, p), target) in expected_targets().into_iter().zip(&t) {
        assert_eq!(target.level, level);
        assert_eq!(m.links()[target.link.0].name, link, "level {level}");
        let p = Point3::new(p[0], p[1], p[2]) * 1e-3;
        assert!(
            (target.point_link - p).norm() < 1e-12,
            "level {level}: {:?} vs {p:?}",
            target.point_link
        );
    }
}

#[test]
fn builtin_hand_scores_at_least_9() {
    let m = orchard_hand();
    let r = kapandji_test(&m, &KapandjiOptions::default()).unwrap();
    assert!(
        r.score >= 9,
        "score {}: {:?}",
        r.score,
        r.levels
            .iter()
            .map(|l| (l.level, l.pass, l.residual))
            .collect::<Vec<_>>()
    );
    assert_eq!(r.levels.len(), 10);
    assert_eq!(r.tolerance, 3e-3);
}

/// Identity check: each passing level's configuration, run through the reference FK, puts the
/// thumb tip within the tolerance of the hand-derived target; the configuration is within the
/// joint limits and honours the index/ring coupling. Failing levels really are farther away.
#[test]
fn passing_levels_put_thumb_tip_on_target_by_fk() {
    let m = orchard_hand();
    let opts = KapandjiOptions::default();
    let r = kapandji_test(&m, &opts).unwrap();
    let mut data = KinematicsData::new(&m);
    let thumb_tip = m.link_id("thumb_tip").unwrap();
    for (level, (lvl, link, p)) in r.levels.iter().zip(expected_targets()) {
        assert_eq!(level.level, lvl);
        let q = joints_of(&m, &level.configuration);
        assert!(m.within_limits(&q, 1e-9), "level {lvl} outside limits");
        let swing_sum =
            q[m.dof_id("index_swing").unwrap().0] + q[m.dof_id("ring_swing").unwrap().0];
        assert!(swing_sum.abs() < 1e-12, "level {lvl}: coupling broken");
        forward_kinematics_reference(&m, &mut data, &q);
        let tip = data.hand_from_link[thumb_tip.0] * Point3::origin();
        let target = data.hand_from_link[m.link_id(link).unwrap().0]
            * (Point3::new(p[0], p[1], p[2]) * 1e-3);
        let d = (tip - target).norm();
        assert!(
            (d - level.residual).abs() < 1e-9,
            "level {lvl}: residual {} vs FK {d}",
            level.residual
        );
        assert_eq!(
            level.pass,
            d <= opts.tolerance,
            "level {lvl}: pass {} but FK distance {d}",
            level.pass
        );
    }
}

/// Regression (score semantics): a thumb mounted pointing straight along x_H passes later levels
/// but fails level 1; the score counts only the unbroken prefix of passing levels, so it is 0.
#[test]
fn score_counts_only_the_unbroken_prefix_of_levels() {
    let text = ORCHARD_HAND_TOML.replace(
        "base = { xyz_mm = [-75.0, -12.0, -50.0], rpy_deg = [-20.0, 30.0, 0.0] }",
        "base = { xyz_mm = [-60.0, -12.0, -50.0], rpy_deg = [0.0, 0.0, 0.0] }",
    );
    assert_ne!(text, ORCHARD_HAND_TOML);
    let m = from_toml_str(&text, ModelSource::Memory).unwrap();
    let r = kapandji_test(&m, &KapandjiOptions::default()).unwrap();
    assert!(!r.levels[0].pass);
    assert!(r.levels.iter().any(|l| l.pass), "some later level passes");
    assert_eq!(r.score, 0);
}

#[test]
fn model_without_thumb_is_an_error() {
    let text = ORCHARD_HAND_TOML.replace(
        "name = \"thumb\"\nrole = \"thumb\"",
        "name = \"thumb\"\nrole = \"other\"",
    );
    assert_ne!(text, ORCHARD_HAND_TOML);
    let m = from_toml_str(&text, ModelSource::Memory).unwrap();
    let e = kapandji_test(&m, &KapandjiOptions::default()).unwrap_err();
    assert!(
        matches!(e, KapandjiError::MissingFinger { ref role } if role == "thumb"),
        "{e}"
    );
}

#[test]
fn model_without_palm_landmark_is_an_error() {
    let text = ORCHARD_HAND_TOML.replace(
        "{ name = \"palm\", link = \"palm\"",
        "{ name = \"palm_centre\", link = \"palm\"",
    );
    assert_ne!(text, ORCHARD_HAND_TOML);
    let m = from_toml_str(&text, ModelSource::Memory).unwrap();
    let e = kapandji_test(&m, &KapandjiOptions::default()).unwrap_err();
    assert!(
        matches!(e, KapandjiError::MissingLandmark { ref landmark, .. } if landmark == "palm"),
        "{e}"
    );
}

#[test]
fn invalid_tolerance_is_an_error() {
    let m = orchard_hand();
    for tol in [0.0, -1.0, f64::NAN] {
        let e = kapandji_test(
            &m,
            &KapandjiOptions {
                tolerance: tol,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, KapandjiError::InvalidOption { .. }));
    }
}

#[test]
fn report_serialises_to_json() {
    let m = orchard_hand();
    let r = kapandji_test(
        &m,
        &KapandjiOptions {
            extra_starts: 2,
            ..Default::default()
        },
    )
    .unwrap();
    let v: serde_json::Value = serde_json::to_value(&r).unwrap();
    assert_eq!(v["score"].as_u64(), Some(r.score as u64));
    assert_eq!(v["levels"][8]["name"], "ring_mcp");
    assert!(v["levels"][8]["configuration"]["thumb_mcp"].is_number());
}
