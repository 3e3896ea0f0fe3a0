//! The orchard gesture library (`data/gestures.toml`) against independent truths: the paper's
//! Table 2 and Table 3 as typed here from the paper, the model's joint limits reached through
//! the coupling matrix, forward kinematics and closed-form capsule distances for the preshapes,
//! and located errors for broken files.

use nalgebra::{Point3, Vector3};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_model::{Geometry, HandModel, JointVector};
use orchard_planning::gesture::*;

/// Paper Table 2, in the table's order: (group, gesture, object, object size in mm in its
/// class's measure, success rate).
const TABLE2: [(&str, &str, &str, f64, f64); 9] = [
    ("a", "two_finger_pinch", "cherry_tomato_26", 26.0, 1.0),
    ("b", "three_finger_pinch", "small_citrus_38", 38.0, 1.0),
    ("c", "four_finger_pinch", "large_citrus_61", 61.0, 1.0),
    ("d", "three_finger_grasp", "large_citrus_61", 61.0, 1.0),
    ("e", "four_finger_grasp", "ugly_orange_90", 90.0, 1.0),
    ("f", "palm_grasp", "small_citrus_58", 58.0, 1.0),
    ("g", "branch_grasp", "branch_8", 8.0, 0.0),
    ("h", "three_finger_tool_grasp", "scissors", 12.0, 1.0),
    ("i", "four_finger_tool_grasp", "pruning_shears", 19.0, 1.0),
];

fn library() -> GestureLibrary {
    GestureLibrary::builtin()
}

#[test]
fn builtin_library_has_13_uniquely_named_gestures_that_validate_against_the_builtin_hand() {
    let lib = library();
    let model = orchard_hand();
    assert_eq!(lib.gestures().len(), 13);
    let mut names = lib.names();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 13, "names are not unique: {:?}", lib.names());
    for g in lib.gestures() {
        let r = g
            .validate_for(&model)
            .unwrap_or_else(|e| panic!("{}: {e}", g.name()));
        assert_eq!(r.preshape().len(), model.actuator_count());
        assert_eq!(r.roles().len(), model.fingers().len());
        assert!(lib.object_class(g.object_class()).is_some());
    }
    assert_eq!(lib.validate_for(&model).unwrap().len(), 13);
}

#[test]
fn gestures_cover_two_three_and_four_fingers_and_all_three_oppositions() {
    let lib = library();
    let count = |n: usize| {
        lib.gestures()
            .iter()
            .filter(|g| g.involved_fingers().count() == n)
            .count()
    };
    assert!(count(2) >= 2 && count(3) >= 3 && count(4) >= 4);
    for o in [Opposition::Pad, Opposition::Palm, Opposition::Side] {
        assert!(lib.gestures().iter().any(|g| g.opposition() == o), "{o}");
    }
}

#[test]
fn table2_groups_a_to_i_map_to_the_papers_gestures_objects_and_success_rates() {
    let lib = library();
    let t2 = lib.table2();
    assert_eq!(t2.len(), TABLE2.len());
    for (row, (group, gesture, object, size_mm, rate)) in t2.iter().zip(TABLE2) {
        assert_eq!(row.group, group);
        assert_eq!(row.gesture, gesture, "group {group}");
        assert_eq!(row.object, object, "group {group}");
        assert_eq!(row.paper_success_rate, rate, "group {group}");
        assert_eq!(row.paper_trials, 3, "group {group}");
        // The gesture exists and serves a class whose size range holds the paper's object.
        let g = lib.get(gesture).expect("gesture exists");
        let class = lib.class_of(g);
        let size = size_mm * 1e-3;
        assert!(
            class.min_size <= size && size <= class.max_size,
            "group {group}: {object} ({size_mm} mm) is outside class {} [{}, {}] m",
            class.name,
            class.min_size,
            class.max_size
        );
    }
}

#[test]
fn table3_holds_the_papers_four_navel_orange_columns_with_its_blanks() {
    let lib = library();
    let t3 = lib.table3().expect("table 3");
    assert_eq!(t3.object(), "navel_orange");
    assert_eq!(t3.sites().len(), 13);
    let gestures: Vec<&str> = t3.columns().iter().map(|c| c.gesture.as_str()).collect();
    assert_eq!(
        gestures,
        [
            "three_finger_pinch",
            "four_finger_pinch",
            "three_finger_grasp",
            "four_finger_grasp"
        ]
    );
    for g in gestures {
        assert!(lib.get(g).is_some(), "{g}");
    }
    // Entries per column in the printed table: 3, 4, 10 and 13.
    let filled: Vec<usize> = t3
        .columns()
        .iter()
        .map(|c| c.forces.iter().flatten().count())
        .collect();
    assert_eq!(filled, [3, 4, 10, 13]);
    // Spot values of the printed table.
    assert_eq!(t3.force("three_finger_pinch", 1), Some(1.92));
    assert_eq!(t3.force("four_finger_pinch", 10), Some(0.43));
    assert_eq!(t3.force("three_finger_grasp", 13), Some(1.21));
    assert_eq!(t3.force("four_finger_grasp", 3), Some(3.64));
    assert_eq!(t3.force("four_finger_grasp", 13), Some(2.20));
    assert_eq!(t3.force("three_finger_pinch", 2), None);
    // Sites: 1-12 thumb/index/middle/ring x fingertip/distal/proximal, 13 palm.
    for (i, s) in t3.sites().iter().enumerate() {
        let finger = ["thumb", "index", "middle", "ring"].get(i / 3).copied();
        assert_eq!(s.finger.as_deref(), finger, "site {}", s.number);
        let site = if i == 12 {
            Segment::Palm
        } else {
            [Segment::Fingertip, Segment::Distal, Segment::Proximal][i % 3]
        };
        assert_eq!(s.site, site, "site {}", s.number);
    }
}

#[test]
fn every_table3_force_falls_on_a_segment_its_gesture_expects_to_touch() {
    let lib = library();
    let t3 = lib.table3().unwrap();
    for col in t3.columns() {
        let g = lib.get(&col.gesture).unwrap();
        for (site, force) in t3.sites().iter().zip(&col.forces) {
            if force.is_none() {
                continue;
            }
            let expected = match &site.finger {
                None => g.palm_contact(),
                Some(f) => g
                    .fingers()
                    .iter()
                    .find(|s| &s.finger == f)
                    .is_some_and(|s| s.segments.contains(&site.segment)),
            };
            assert!(
                expected,
                "{}: Table 3 site {} ({:?} {}) carries a force but the gesture does not expect {} there",
                g.name(),
                site.number,
                site.finger,
                site.site,
                site.segment
            );
        }
    }
}

#[test]
fn preshapes_and_rest_postures_lie_within_every_joint_limit_through_the_coupling() {
    let lib = library();
    let model = orchard_hand();
    let a = model.coupling().matrix();
    for g in lib.gestures() {
        let r = g.validate_for(&model).unwrap();
        // q = A u + offset, recomputed with the dense coupling matrix.
        let offsets = nalgebra::DVector::from_iterator(
            model.dof_count(),
            model.coupling().drives.iter().map(|d| d.offset),
        );
        let q = JointVector::from_dvector(&a * r.preshape().as_dvector() + offsets);
        assert!(model.within_limits(&q, 1e-12), "{}: {:?}", g.name(), q);
        for (i, lim) in model.joint_limits().iter().enumerate() {
            assert!(
                lim.lower <= q[i] && q[i] <= lim.upper,
                "{} dof {i}",
                g.name()
            );
        }
        // And each actuator within its own limits.
        for (i, act) in model.actuators().iter().enumerate() {
            let u = r.preshape()[i];
            assert!(act.limits.contains(u, 1e-12), "{}: {}", g.name(), act.name);
        }
    }
}

#[test]
fn resolved_preshape_takes_each_angle_from_the_file_in_radians() {
    let lib = library();
    let model = orchard_hand();
    for g in lib.gestures() {
        let r = g.validate_for(&model).unwrap();
        for a in g.preshape().iter().chain(g.rest_posture()) {
            let id = model.actuator_id(&a.actuator).unwrap();
            assert_eq!(r.preshape()[id.0], a.angle);
        }
    }
    // One value read back against the file's degrees.
    let pinch = lib.get("four_finger_pinch").unwrap();
    let swing = pinch
        .preshape()
        .iter()
        .find(|a| a.actuator == "thumb_swing")
        .unwrap();
    assert!((swing.angle - (-45f64).to_radians()).abs() < 1e-15);
}

#[test]
fn synergies_are_non_negative_normalised_and_hold_the_rest_posture_still() {
    let lib = library();
    let model = orchard_hand();
    for g in lib.gestures() {
        let r = g.validate_for(&model).unwrap();
        let s = r.synergy().as_slice();
        assert!(s.iter().all(|v| v.is_finite() && *v >= 0.0), "{}", g.name());
        let max = s.iter().cloned().fold(0.0, f64::max);
        assert!((max - 1.0).abs() < 1e-15, "{}", g.name());
        for a in g.rest_posture() {
            let id = model.actuator_id(&a.actuator).unwrap();
            assert_eq!(s[id.0], 0.0, "{}: {}", g.name(), a.actuator);
        }
        // The ratios are the file's.
        let file_max = g.synergy().iter().map(|a| a.speed).fold(0.0, f64::max);
        for a in g.synergy() {
            let id = model.actuator_id(&a.actuator).unwrap();
            assert!((s[id.0] - a.speed / file_max).abs() < 1e-15);
        }
    }
}

#[test]
fn the_synergy_moves_the_coupled_swings_only_together_through_their_actuator() {
    let model = orchard_hand();
    let index = model.dof_id("index_swing").unwrap().0;
    let ring = model.dof_id("ring_swing").unwrap().0;
    let a = model.coupling().matrix();
    // A synergy that opens the swing: the resolution goes through the coupling matrix, so the
    // two joints move by the same amount in opposite senses (ratios -1 and +1), never alone.
    let text = edit(
        "four_finger_pinch",
        "synergy = { thumb_mcp = 1.0,",
        "synergy = { index_ring_swing = 0.5, thumb_mcp = 1.0,",
    );
    let lib = GestureLibrary::from_toml_str(&text, "test.toml").unwrap();
    let r = lib
        .get("four_finger_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap();
    let dq = r.synergy_joint_velocities();
    assert_eq!(dq.as_dvector(), &(&a * r.synergy().as_dvector()));
    assert!(dq[index] < 0.0 && dq[ring] > 0.0);
    assert_eq!(dq[index], -dq[ring]);
    // Every built-in gesture: joint velocities are A u, hence the swings move as one.
    for g in library().gestures() {
        let r = g.validate_for(&model).unwrap();
        let dq = r.synergy_joint_velocities();
        assert_eq!(dq.as_dvector(), &(&a * r.synergy().as_dvector()));
        assert_eq!(dq[index], -dq[ring], "{}", g.name());
        let q = r.preshape_joints();
        assert_eq!(q[index], -q[ring], "{}", g.name());
    }
}

#[test]
fn a_synergy_that_names_a_coupled_joint_is_rejected_and_points_to_its_actuator() {
    let model = orchard_hand();
    let text = edit(
        "four_finger_pinch",
        "synergy = { thumb_mcp = 1.0,",
        "synergy = { ring_swing = 1.0, thumb_mcp = 1.0,",
    );
    // The file check rejects a synergy actuator that has no preshape angle...
    let err = GestureLibrary::from_toml_str(&text, "test.toml").unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("synergy.ring_swing"), "{msg}");
    // ...and naming the joint in the preshape too is caught by the model check.
    let text = edit_all(
        "four_finger_pinch",
        &[
            (
                "preshape_deg = { thumb_swing",
                "preshape_deg = { ring_swing = 0.0, thumb_swing",
            ),
            (
                "synergy = { thumb_mcp",
                "synergy = { ring_swing = 1.0, thumb_mcp",
            ),
        ],
    );
    let lib = GestureLibrary::from_toml_str(&text, "test.toml").unwrap();
    let err = lib
        .get("four_finger_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("preshape_deg.ring_swing")
            && msg.contains("is a joint")
            && msg.contains("index_ring_swing"),
        "{msg}"
    );
}

#[test]
fn placements_put_the_papers_objects_clear_of_every_link_at_the_preshape() {
    // The Table 2 objects as spheres and cylinders (tools as a cylinder of their width W) at
    // the gesture's placement rule, against the link capsules posed by forward kinematics:
    // no capsule penetrates the object before closing. Closed-form distances.
    let lib = library();
    let model = orchard_hand();
    let mut data = KinematicsData::new(&model);
    for (group, gesture, _, size_mm, _) in TABLE2 {
        let g = lib.get(gesture).unwrap();
        let r = g.validate_for(&model).unwrap();
        forward_kinematics(&model, &mut data, r.preshape_joints());
        let size = size_mm * 1e-3;
        let center = g.placement().object_center_h(size);
        let radius = 0.5 * size;
        for (link, a, b, rc) in capsules_h(&model, &data) {
            let d = match g.placement().axis_h {
                None => point_segment_distance(&center, &a, &b) - radius - rc,
                Some(axis) => {
                    let half = 0.1 * axis.into_inner();
                    segment_segment_distance(&a, &b, &(center - half), &(center + half))
                        - radius
                        - rc
                }
            };
            assert!(
                d > 0.0,
                "group {group} ({gesture}): link {link} penetrates the object by {:.2} mm",
                -d * 1e3
            );
        }
    }
}

#[test]
fn no_two_fingers_overlap_at_any_preshape() {
    // At the preshape (rest postures included) no two fingers' capsules overlap (the hand's own
    // layout leaves 0.6-1 mm between neighbouring knuckles): closing never starts in a collision.
    let lib = library();
    let model = orchard_hand();
    let mut data = KinematicsData::new(&model);
    let finger_of = |link: &str| {
        model
            .fingers()
            .iter()
            .position(|f| link.starts_with(&format!("{}_", f.name)))
    };
    for g in lib.gestures() {
        let r = g.validate_for(&model).unwrap();
        forward_kinematics(&model, &mut data, r.preshape_joints());
        let caps = capsules_h(&model, &data);
        for (i, (li, ai, bi, ri)) in caps.iter().enumerate() {
            for (lj, aj, bj, rj) in &caps[i + 1..] {
                let (fi, fj) = (finger_of(li), finger_of(lj));
                if fi.is_none() || fj.is_none() || fi == fj {
                    continue;
                }
                let d = segment_segment_distance(ai, bi, aj, bj) - ri - rj;
                assert!(
                    d > 0.0,
                    "{}: {li} and {lj} overlap by {:.2} mm",
                    g.name(),
                    -d * 1e3
                );
            }
        }
    }
}

#[test]
fn unknown_gesture_names_list_the_known_ones() {
    let lib = library();
    let err = lib.gesture("quadpod").unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("unknown gesture 'quadpod'"), "{msg}");
    for name in lib.names() {
        assert!(msg.contains(name), "{msg}");
    }
    assert_eq!(lib.gesture("palm_grasp").unwrap().name(), "palm_grasp");
}

#[test]
fn an_unknown_field_is_a_syntax_error_with_line_and_gesture() {
    let text = edit(
        "tip_pinch",
        "palm_contact = false",
        "palm_contact = false\ngrip = 3",
    );
    let err = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap_err();
    let line = text
        .lines()
        .position(|l| l.starts_with("grip = 3"))
        .unwrap()
        + 1;
    match &err {
        GestureError::Syntax {
            source_name,
            location,
            message,
        } => {
            assert_eq!(source_name, "gestures.toml");
            assert!(location.contains(&format!("line {line}")), "{location}");
            assert!(location.contains("gesture \"tip_pinch\""), "{location}");
            assert!(message.contains("unknown field `grip`"), "{message}");
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn an_unknown_actuator_is_located_and_lists_the_hands_actuators() {
    let model = orchard_hand();
    let text = edit_all(
        "three_finger_pinch",
        &[
            ("index_mcp = 0.0,", "index_mpc = 0.0,"),
            ("index_mcp = 0.4,", "index_mpc = 0.4,"),
        ],
    );
    let lib = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap();
    let err = lib
        .get("three_finger_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with("gestures.toml: gesture \"three_finger_pinch\": preshape_deg.index_mpc: unknown actuator"),
        "{msg}"
    );
    for a in model.actuators() {
        assert!(msg.contains(&a.name), "{msg}");
    }
}

#[test]
fn an_out_of_range_preshape_angle_names_the_actuator_and_its_limit() {
    let model = orchard_hand();
    let text = edit(
        "three_finger_pinch",
        "index_mcp = 0.0,",
        "index_mcp = 120.0,",
    );
    let lib = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap();
    let err = lib
        .get("three_finger_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "gestures.toml: gesture \"three_finger_pinch\": preshape_deg.index_mcp: 120 deg is above the actuator's upper limit 90 deg"
    );
    // A swing angle inside the actuator's range is also checked on each coupled joint.
    let text = edit(
        "three_finger_pinch",
        "index_ring_swing = 12.0",
        "index_ring_swing = -25.0",
    );
    let lib = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap();
    let msg = lib
        .get("three_finger_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("preshape_deg.index_ring_swing: -25 deg is below"),
        "{msg}"
    );
}

#[test]
fn a_negative_synergy_speed_is_located() {
    let text = edit(
        "two_finger_pinch",
        "index_mcp = 0.4, index_pip = 1.0",
        "index_mcp = -0.4, index_pip = 1.0",
    );
    let err = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap_err();
    assert_eq!(
        err.to_string(),
        "gestures.toml: gesture \"two_finger_pinch\": synergy.index_mcp: closing speeds must be finite and >= 0, got -0.4"
    );
}

#[test]
fn a_duplicate_gesture_name_is_located() {
    let text = GestureLibrary::builtin_toml().replacen(
        "name = \"tip_pinch\"",
        "name = \"two_finger_pinch\"",
        1,
    );
    let err = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap_err();
    assert_eq!(
        err.to_string(),
        "gestures.toml: gesture \"two_finger_pinch\": name: listed twice (gesture names must be unique)"
    );
}

#[test]
fn file_checks_locate_inconsistent_entries() {
    let cases = [
        // (gesture, old, new, expected message part)
        (
            "tip_pinch",
            "{ finger = \"middle\", role = \"not_involved\" }",
            "{ finger = \"middle\", role = \"not_involved\", segments = [\"distal\"] }",
            "gesture \"tip_pinch\": fingers[2].segments: a not_involved finger must not touch",
        ),
        (
            "tip_pinch",
            "object_class = \"stalk\"",
            "object_class = \"melon\"",
            "gesture \"tip_pinch\": object_class: unknown object class \"melon\"",
        ),
        (
            "palm_grasp",
            "direction = [0.0, -1.0, 0.65]",
            "direction = [0.0, 0.0, 0.0]",
            "gesture \"palm_grasp\": placement.direction: must be a finite non-zero vector",
        ),
        (
            "palm_grasp",
            "feix = { class = \"Palmar\", number = 30,",
            "feix = { class = \"Palmar\", number = 34,",
            "gesture \"palm_grasp\": feix.number: the Feix taxonomy numbers its classes 1-33",
        ),
        (
            "tip_pinch",
            "axis = [0.0, 1.0, 0.0] }",
            "}",
            "gesture \"tip_pinch\": placement.axis: a cylinder object (class \"stalk\") needs an axis",
        ),
    ];
    for (gesture, old, new, expected) in cases {
        let text = edit(gesture, old, new);
        let msg = GestureLibrary::from_toml_str(&text, "gestures.toml")
            .unwrap_err()
            .to_string();
        assert!(msg.contains(expected), "{msg}\nexpected: {expected}");
    }
    // Table 2 must name gestures of the file.
    let text = GestureLibrary::builtin_toml().replacen(
        "gesture = \"palm_grasp\"\nobject",
        "gesture = \"cupped_hand\"\nobject",
        1,
    );
    let msg = GestureLibrary::from_toml_str(&text, "gestures.toml")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("table2 group \"f\": gesture: unknown gesture \"cupped_hand\""),
        "{msg}"
    );
}

#[test]
fn a_finger_the_hand_lacks_or_a_missing_actuator_is_a_located_model_error() {
    let model = orchard_hand();
    let text = edit(
        "tip_pinch",
        "{ finger = \"ring\", role = \"not_involved\" },",
        "{ finger = \"ring\", role = \"not_involved\" },\n  { finger = \"little\", role = \"not_involved\" },",
    );
    let lib = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap();
    let msg = lib
        .get("tip_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("fingers[4].finger: the hand 'orchard_hand' has no finger \"little\""),
        "{msg}"
    );

    let text = edit(
        "tip_pinch",
        "ring_pip = 90.0, ring_dip = 80.0 }",
        "ring_pip = 90.0 }",
    );
    let lib = GestureLibrary::from_toml_str(&text, "gestures.toml").unwrap();
    let msg = lib
        .get("tip_pinch")
        .unwrap()
        .validate_for(&model)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("rest_deg.ring_dip: missing"), "{msg}");
}

#[test]
fn gestures_serialize_to_json_in_si_units() {
    let lib = library();
    let g = lib.get("two_finger_pinch").unwrap();
    let v = serde_json::to_value(g).unwrap();
    assert_eq!(v["name"], "two_finger_pinch");
    assert_eq!(v["feix"]["class"], "Palmar Pinch");
    assert_eq!(v["feix"]["number"], 9);
    let swing = v["preshape"]["thumb_swing"].as_f64().unwrap();
    assert!((swing - (-23f64).to_radians()).abs() < 1e-15);
    let anchor = v["placement"]["anchor_h"].as_array().unwrap();
    assert!((anchor[0].as_f64().unwrap() - 0.0338).abs() < 1e-12);
    assert_eq!(
        v["gravity_direction_h"],
        serde_json::json!([0.0, -1.0, 0.0])
    );
}

#[test]
fn the_builtin_file_read_from_disk_gives_the_same_library() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/gestures.toml");
    let from_disk = GestureLibrary::load(&path).unwrap();
    let builtin = library();
    assert_eq!(from_disk.names(), builtin.names());
    for (a, b) in from_disk.gestures().iter().zip(builtin.gestures()) {
        assert_eq!(a.preshape(), b.preshape());
        assert_eq!(a.synergy(), b.synergy());
        assert_eq!(a.placement(), b.placement());
        assert_eq!(a.origin(), path.display().to_string());
    }
    assert_eq!(from_disk.table2(), builtin.table2());
    assert_eq!(from_disk.table3(), builtin.table3());
    let missing = path.with_file_name("no_such_gestures.toml");
    let msg = GestureLibrary::load(&missing).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("{}: cannot read file", missing.display())),
        "{msg}"
    );
}

// ---------------------------------------------------------------------------------------------
// helpers

/// The built-in file with `old` replaced by `new` inside the block of gesture `name`.
fn edit(name: &str, old: &str, new: &str) -> String {
    edit_all(name, &[(old, new)])
}

/// The built-in file with each `(old, new)` replaced once inside the block of gesture `name`.
fn edit_all(name: &str, replacements: &[(&str, &str)]) -> String {
    let text = GestureLibrary::builtin_toml();
    let start = text
        .find(&format!("name = \"{name}\""))
        .unwrap_or_else(|| panic!("no gesture {name}"));
    let end = text[start..].find("[[").map_or(text.len(), |i| start + i);
    let mut block = text[start..end].to_string();
    for (old, new) in replacements {
        assert!(block.contains(old), "{name}: {old:?} not in its block");
        block = block.replacen(old, new, 1);
    }
    format!("{}{}{}", &text[..start], block, &text[end..])
}

/// Every capsule of the hand posed in H: (link name, a, b, radius).
fn capsules_h(
    model: &HandModel,
    data: &KinematicsData,
) -> Vec<(String, Point3<f64>, Point3<f64>, f64)> {
    let mut out = Vec::new();
    for (i, link) in model.links().iter().enumerate() {
        let pose = data.hand_from(orchard_model::LinkId(i));
        for g in &link.collision {
            if let Geometry::Capsule(c) = g {
                out.push((link.name.clone(), pose * c.a, pose * c.b, c.radius));
            }
        }
    }
    out
}

fn point_segment_distance(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// Closest distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision
/// Detection, 5.1.9).
fn segment_segment_distance(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> f64 {
    let d1: Vector3<f64> = q1 - p1;
    let d2: Vector3<f64> = q2 - p2;
    let r = p1 - p2;
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let c = d1.dot(&r);
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-300 {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}
