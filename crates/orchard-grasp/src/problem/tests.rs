//! The grasp file: located errors, strictness (duplicates, unknown fields, null), the byte-order
//! mark, bare non-finite tokens, the plausible ranges, and a write-read round trip.

use super::*;
use serde_json::Value;

const GOOD: &str = r#"{"object": {"center_of_mass": [0, 0, 0], "mass": 0.1},
    "contacts": [
      {"position": [0.03, 0, 0], "normal": [-2, 0, 0], "model": "soft", "friction": 0.4, "patch_radius": 0.002},
      {"position": [-0.03, 0, 0], "normal": [1, 0, 0], "model": "patch", "friction": 0.4, "torsional_friction": 0.001},
      {"position": [0, 0.03, 0], "normal": [0, -1, 0], "model": "frictionless"}],
    "gravity": [0, 0, -10],
    "hertz": {"pad_radius": 0.01}}"#;

fn parse(text: &str) -> Result<GraspProblem, ProblemError> {
    GraspProblem::from_json_str(text)
}

fn bad(text: &str) -> ProblemError {
    parse(text).expect_err("input should be rejected")
}

fn with_contact(contact: &str) -> String {
    format!(
        r#"{{"object": {{"center_of_mass": [0, 0, 0]}}, "contacts": [
           {{"position": [0.03, 0, 0], "normal": [-1, 0, 0], "model": "point", "friction": 0.4}},
           {contact}]}}"#
    )
}

#[test]
fn good_file_parses_with_derived_parameters() {
    let g = parse(GOOD).unwrap();
    assert_eq!(g.contacts().len(), 3);
    // Normal normalised.
    assert!((g.contacts()[0].frame.n.into_inner() - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
    match g.contacts()[0].model {
        ContactModel::Soft { mu, e_n } => {
            assert_eq!(mu, 0.4);
            assert!((e_n - 3.0 * std::f64::consts::PI / 16.0 * 0.002).abs() < 1e-15);
        }
        m => panic!("{m:?}"),
    }
    match g.contacts()[1].model {
        ContactModel::Patch {
            e_n,
            a,
            rolling_factor,
            ..
        } => {
            assert_eq!(e_n, 0.001);
            // e_n = 3 pi a / 16 inverted.
            assert!((3.0 * std::f64::consts::PI * a / 16.0 - 0.001).abs() < 1e-15);
            // The materials file's default rolling factor.
            assert_eq!(
                rolling_factor,
                MaterialLibrary::builtin()
                    .defaults()
                    .unwrap()
                    .rolling_factor
            );
        }
        m => panic!("{m:?}"),
    }
    // Weight 0.1 kg * -10 m/s² along z.
    let w = g.external_wrench().unwrap();
    assert_eq!(w.as_slice(), &[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]);
    assert!(g.warnings().is_empty());
    let h = g.hertz_spec().unwrap();
    assert_eq!(h.pad_radius, 0.01);
    assert_eq!(h.object_radius, None);
    assert_eq!(h.object_material, "citrus_peel");
    assert_eq!(h.pad_material, "resin_szuv_w8001p");
    assert!(g.contact_hertz().iter().all(|h| h.is_some()));
    assert_eq!(g.contact_names()[2], "contact 2");
}

#[test]
fn hertz_block_needs_a_pad_radius_in_range() {
    let text = GOOD.replace(r#""pad_radius": 0.01"#, r#""pad_radius": -0.01"#);
    assert_eq!(bad(&text).path, "hertz.pad_radius");
    let text = GOOD.replace(r#""pad_radius": 0.01"#, r#""object_radius": 0.01"#);
    assert_eq!(bad(&text).to_string(), "hertz.pad_radius: missing field");
    let text = GOOD.replace(
        r#""pad_radius": 0.01"#,
        r#""pad_radius": 0.01, "pad_material": "unobtainium""#,
    );
    let e = bad(&text);
    assert_eq!(e.path, "hertz.pad_material");
    assert!(e.message.contains("unobtainium"), "{e}");
}

#[test]
fn zero_length_normal_names_contact_and_field() {
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,0], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(e.to_string(), "contacts[1].normal: zero-length normal");
}

#[test]
fn huge_normal_components_are_normalised_without_overflow() {
    let g = parse(&with_contact(
        r#"{"position": [0,0,0.03], "normal": [0, 1e308, -1e308], "model": "point", "friction": 0.4}"#,
    ))
    .unwrap();
    let n = g.contacts()[1].frame.n.into_inner();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((n - Vector3::new(0.0, h, -h)).norm() < 1e-15, "{n:?}");
}

#[test]
fn bare_nan_token_names_the_element() {
    let e = bad(&with_contact(
        r#"{"position": [0, NaN, 0], "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].position[1]");
    assert!(e.message.contains("NaN"), "{e}");
    let e = bad(&with_contact(
        r#"{"position": [0, 0, 0], "normal": [0,0,1], "model": "point", "friction": -Infinity}"#,
    ));
    assert_eq!(e.path, "contacts[1].friction");
    assert!(e.message.contains("-Infinity"), "{e}");
    let e = bad(&with_contact(
        r#"{"name": NaN, "position": [0, 0, 0], "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].name");
}

#[test]
fn nan_inside_a_string_is_not_rewritten() {
    let e = bad(&with_contact(
        r#"{"name": "NaN", "position": [0, "NaN", 0], "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].position[1]");
    assert!(e.message.contains("string"), "{e}");
}

#[test]
fn negative_friction_is_rejected() {
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "point", "friction": -0.1}"#,
    ));
    assert_eq!(e.path, "contacts[1].friction");
}

#[test]
fn unknown_model_is_rejected() {
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "hard", "friction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].model");
    assert!(e.message.contains("\"hard\""), "{e}");
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": 3, "friction": 0.4}"#,
    ));
    assert_eq!(
        e.to_string(),
        "contacts[1].model: expected a string, got a number"
    );
}

#[test]
fn wrong_array_length_is_rejected() {
    let e = bad(&with_contact(
        r#"{"position": [0,0], "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(
        e.to_string(),
        "contacts[1].position: expected an array of 3 numbers, got 2"
    );
    let e = bad(&with_contact(
        r#"{"position": [0,0,0,0,0], "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(
        e.to_string(),
        "contacts[1].position: expected an array of 3 numbers, got 5"
    );
    let e = bad(&with_contact(
        r#"{"position": "here", "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(
        e.to_string(),
        r#"contacts[1].position: expected an array of 3 numbers, got the string "here""#
    );
}

#[test]
fn missing_field_names_contact_index() {
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "model": "point", "friction": 0.4}"#,
    ));
    assert_eq!(e.to_string(), "contacts[1].normal: missing field");
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "point"}"#,
    ));
    assert_eq!(e.path, "contacts[1].friction");
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "soft", "friction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].torsional_friction");
    let e = bad(&with_contact(r#"{"position": [0,0,0], "normal": [0,0,1]}"#));
    assert_eq!(e.path, "contacts[1].model");
    let e = bad(r#"{"contacts": []}"#);
    assert_eq!(e.to_string(), "object: missing field");
}

#[test]
fn unknown_field_is_rejected_and_named() {
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "point", "frction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].frction");
    assert!(e.message.contains("friction"), "{e}");
    let e = bad(r#"{"object": {"center_of_mass": [0,0,0], "masss": 1}, "contacts": []}"#);
    assert_eq!(e.path, "object.masss");
    let e = bad(r#"{"objects": {}}"#);
    assert_eq!(e.path, "objects");
}

#[test]
fn duplicate_keys_are_rejected_at_their_path() {
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "point", "friction": -5, "friction": 0.4}"#,
    ));
    assert_eq!(e.path, "contacts[1].friction");
    assert!(e.message.contains("duplicate"), "{e}");
    // The other order, where the last value would be the bad one, is rejected the same way.
    let e = bad(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,1], "model": "point", "friction": 0.4, "friction": -5}"#,
    ));
    assert_eq!(e.path, "contacts[1].friction");
    let e = bad(
        r#"{"object": {"center_of_mass": [0,0,0]}, "object": {"center_of_mass": [1,0,0]}, "contacts": []}"#,
    );
    assert_eq!(e.path, "object");
    assert!(e.message.contains("duplicate"), "{e}");
}

#[test]
fn null_is_not_an_absent_field() {
    let e = bad(
        r#"{"object": {"center_of_mass": [0,0,0], "mass": null}, "contacts": [{"position": [0,0,0], "normal": [0,0,1], "model": "frictionless"}]}"#,
    );
    assert_eq!(e.to_string(), "object.mass: expected a number, got null");
}

#[test]
fn byte_order_mark_is_skipped() {
    let with_bom = format!("\u{feff}{GOOD}");
    assert_eq!(parse(&with_bom).unwrap(), parse(GOOD).unwrap());
}

#[test]
fn syntax_error_reports_line_and_column() {
    let e = bad("{\"object\": \n  [}");
    assert!(e.message.contains("line 2"), "{e}");
    assert_eq!(e.path, "");
    // Trailing garbage after the document is a syntax error too.
    let e = bad(&format!("{GOOD} x"));
    assert!(e.message.starts_with("invalid JSON"), "{e}");
}

#[test]
fn wrench_needs_six_numbers_in_range() {
    let doc = |w: &str| {
        format!(
            r#"{{"object": {{"center_of_mass": [0,0,0]}}, "contacts": [{{"position": [0,0,0], "normal": [0,0,1], "model": "frictionless"}}], "wrench": {w}}}"#
        )
    };
    assert_eq!(bad(&doc("[1,2,3]")).path, "wrench");
    let e = bad(&doc("[0, 0, 2e6, 0, 0, 0]"));
    assert_eq!(e.path, "wrench[2]");
}

/// Every range of the module docs, at a value just outside, is an error at its field; the
/// values of the old hangs (1e308) among them.
#[test]
fn values_outside_the_plausible_ranges_are_rejected_by_name() {
    let base: Value = serde_json::from_str(GOOD).unwrap();
    let cases: &[(&str, &[&str], Value)] = &[
        (
            "object.center_of_mass[1]",
            &["object", "center_of_mass", "1"],
            10.5.into(),
        ),
        ("object.mass", &["object", "mass"], 1e300.into()),
        ("object.mass", &["object", "mass"], 1e-300.into()),
        (
            "object.length_scale",
            &["object", "length_scale"],
            1e200.into(),
        ),
        (
            "object.length_scale",
            &["object", "length_scale"],
            1e-300.into(),
        ),
        (
            "contacts[0].position[0]",
            &["contacts", "0", "position", "0"],
            1e308.into(),
        ),
        (
            "contacts[0].patch_radius",
            &["contacts", "0", "patch_radius"],
            1e308.into(),
        ),
        (
            "contacts[0].patch_radius",
            &["contacts", "0", "patch_radius"],
            0.11.into(),
        ),
        (
            "contacts[1].torsional_friction",
            &["contacts", "1", "torsional_friction"],
            1e308.into(),
        ),
        (
            "contacts[1].torsional_friction",
            &["contacts", "1", "torsional_friction"],
            1000.into(),
        ),
        (
            "contacts[0].friction",
            &["contacts", "0", "friction"],
            1e10.into(),
        ),
        (
            "contacts[1].rolling_factor",
            &["contacts", "1", "rolling_factor"],
            1.5.into(),
        ),
        ("gravity", &["gravity", "2"], (-1e4).into()),
        ("hertz.pad_radius", &["hertz", "pad_radius"], 1e300.into()),
    ];
    for (path, pointer, value) in cases {
        let mut doc = base.clone();
        let mut slot = &mut doc;
        for key in *pointer {
            slot = match key.parse::<usize>() {
                Ok(i) => &mut slot[i],
                Err(_) => &mut slot[*key],
            };
        }
        *slot = value.clone();
        let e = bad(&doc.to_string());
        assert_eq!(&e.path, path, "{value}: {e}");
    }
    // The edges themselves are accepted.
    let mut doc = base.clone();
    doc["contacts"][0]["patch_radius"] = 0.1.into();
    doc["contacts"][0]["friction"] = 10.into();
    doc["object"]["mass"] = 1000.into();
    doc["gravity"] = serde_json::json!([0, 0, -1000]);
    parse(&doc.to_string()).unwrap();
}

#[test]
fn gravity_needs_a_mass() {
    let e = bad(
        r#"{"object": {"center_of_mass": [0,0,0]}, "contacts": [{"position": [0,0,0], "normal": [0,0,1], "model": "frictionless"}], "gravity": [0,0,-9.81]}"#,
    );
    assert_eq!(
        e.to_string(),
        "object.mass: missing field (needed with gravity)"
    );
}

#[test]
fn outward_normal_gives_a_warning() {
    let g = parse(&with_contact(
        r#"{"position": [0,0,0.03], "normal": [0,0,1], "model": "point", "friction": 0.4}"#,
    ))
    .unwrap();
    assert_eq!(g.warnings().len(), 1);
    assert!(g.warnings()[0].starts_with("contacts[1].normal"));
}

#[test]
fn from_path_names_the_file() {
    let e = GraspProblem::from_path("no/such/grasp.json").unwrap_err();
    assert_eq!(e.file.as_deref(), Some("no/such/grasp.json"));
    assert!(
        e.to_string()
            .starts_with("no/such/grasp.json: cannot read file"),
        "{e}"
    );
}

#[test]
fn written_problem_reads_back_equal() {
    let g = parse(GOOD).unwrap();
    let text = serde_json::to_string(&g).unwrap();
    let back = parse(&text).unwrap();
    assert_eq!(back.contacts(), g.contacts());
    assert_eq!(back.external_wrench(), g.external_wrench());
    assert_eq!(back.hertz_spec(), g.hertz_spec());
    assert_eq!(back.contact_hertz(), g.contact_hertz());
    assert_eq!(back.object(), g.object());
    // And through serde's Deserialize impl.
    let again: GraspProblem = serde_json::from_str(&text).unwrap();
    assert_eq!(again, back);
}

#[test]
fn deserialize_impl_reports_the_located_message() {
    let e = serde_json::from_str::<GraspProblem>(&with_contact(
        r#"{"position": [0,0,0], "normal": [0,0,0], "model": "point", "friction": 0.4}"#,
    ))
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("contacts[1].normal: zero-length normal"),
        "{e}"
    );
}

#[test]
fn built_problems_obey_the_same_ranges() {
    let object = Object::new("ball").with_mass(0.1).unwrap();
    let c = Contact::new(
        Point3::new(0.01, 0.0, 0.0),
        Vector3::new(-1.0, 0.0, 0.0),
        ContactModel::Soft { mu: 0.4, e_n: 1.0 },
    )
    .unwrap();
    let e = GraspProblem::new(object.clone(), vec![c]).unwrap_err();
    assert_eq!(e.path, "contacts[0].torsional_friction");
    let c = Contact {
        model: ContactModel::Point { mu: 0.4 },
        ..c
    };
    let p = GraspProblem::new(object, vec![c]).unwrap();
    assert_eq!(
        p.clone()
            .with_gravity(Vector3::new(0.0, 0.0, 2e3))
            .unwrap_err()
            .path,
        "gravity"
    );
    assert_eq!(
        p.clone()
            .with_load_cases(vec![LoadCase::from_acceleration(Vector3::new(
                f64::NAN,
                0.0,
                0.0
            ))])
            .unwrap_err()
            .path,
        "load_cases[0].acceleration"
    );
    assert_eq!(
        p.with_contact_names(vec![]).unwrap_err().path,
        "contact_names"
    );
}

#[test]
fn load_case_labels_name_the_axis_and_sign() {
    assert_eq!(
        LoadCase::from_acceleration(Vector3::new(0.0, -1.8, 0.0)).label,
        "-y 1.8 m/s^2"
    );
    assert_eq!(
        LoadCase::from_acceleration(Vector3::new(1.0, 0.0, 2.0)).label,
        "(1, 0, 2) m/s^2"
    );
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    const MODELS: [&str; 4] = ["frictionless", "point", "soft", "patch"];

    /// A valid contact as JSON, with all fields any model may need.
    fn contact_json(p: [f64; 3], n: [f64; 3], model: usize, mu: f64) -> Value {
        serde_json::json!({"position": p, "normal": n, "model": MODELS[model],
                           "friction": mu, "patch_radius": 0.001})
    }

    fn coords() -> impl Strategy<Value = [f64; 3]> {
        prop::array::uniform3(-0.1f64..0.1)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// What serde_json writes, the parser reads back: positions (to an ulp), normals
        /// normalised, friction per model, in file order.
        #[test]
        fn written_grasps_read_back(
            contacts in prop::collection::vec((coords(), coords(), 0usize..4, 0.0f64..1.0), 1..6)
        ) {
            prop_assume!(contacts.iter().all(|(_, n, _, _)| Vector3::from(*n).norm() > 1e-6));
            let doc = serde_json::json!({
                "object": {"center_of_mass": [0.0, 0.0, 0.0]},
                "contacts": contacts.iter().map(|(p, n, m, mu)| contact_json(*p, *n, *m, *mu)).collect::<Vec<_>>(),
            });
            let g = parse(&doc.to_string()).unwrap();
            prop_assert_eq!(g.contacts().len(), contacts.len());
            for (c, (p, n, m, mu)) in g.contacts().iter().zip(&contacts) {
                // serde_json's default float parser may be off by one ulp.
                prop_assert!((c.position.coords - Vector3::from(*p)).norm() < 1e-15);
                let n = Vector3::from(*n).normalize();
                prop_assert!((c.frame.n.into_inner() - n).norm() < 1e-12);
                prop_assert_eq!(c.model.name(), MODELS[*m]);
                let expected_mu = if *m == 0 { 0.0 } else { *mu };
                prop_assert!((c.model.mu() - expected_mu).abs() < 1e-15);
            }
        }

        /// A NaN put into any numeric field of any contact is reported at that field.
        #[test]
        fn nan_anywhere_is_reported_at_its_path(
            count in 1usize..5, victim in 0usize..5, field in 0usize..4, element in 0usize..3
        ) {
            let victim = victim % count;
            let contacts: Vec<Value> = (0..count)
                .map(|i| contact_json([0.01 * i as f64, 0.0, 0.02], [0.0, 0.0, -1.0], 3, 0.4))
                .collect();
            let doc = serde_json::json!({"object": {"center_of_mass": [0.0, 0.0, 0.0]}, "contacts": contacts});
            // Replace the chosen value by a bare NaN token in the JSON text.
            let marker = 12345.678;
            let mut doc = doc;
            let (key, expected) = match field {
                0 => { doc["contacts"][victim]["position"][element] = marker.into();
                       ("position", format!("contacts[{victim}].position[{element}]")) }
                1 => { doc["contacts"][victim]["normal"][element] = marker.into();
                       ("normal", format!("contacts[{victim}].normal[{element}]")) }
                2 => { doc["contacts"][victim]["friction"] = marker.into();
                       ("friction", format!("contacts[{victim}].friction")) }
                _ => { doc["contacts"][victim]["patch_radius"] = marker.into();
                       ("patch_radius", format!("contacts[{victim}].patch_radius")) }
            };
            let text = doc.to_string().replace("12345.678", "NaN");
            let e = parse(&text).expect_err(key);
            prop_assert_eq!(e.path, expected);
            prop_assert!(e.message.contains("NaN"));
        }

        /// A key repeated anywhere in a contact is an error at that contact's key, whatever
        /// the two values.
        #[test]
        fn any_repeated_contact_key_is_an_error(key in 0usize..5, a in -1.0f64..1.0, b in -1.0f64..1.0) {
            let keys = ["friction", "patch_radius", "position", "model", "name"];
            let value = |x: f64| match keys[key] {
                "position" => format!("[{x}, 0, 0]"),
                "model" => "\"point\"".to_string(),
                "name" => format!("\"n{x}\""),
                _ => format!("{}", x.abs() * 0.01 + 0.001),
            };
            let text = with_contact(&format!(
                r#"{{"position": [0,0,0.02], "normal": [0,0,-1], "model": "patch", "friction": 0.4, "patch_radius": 0.001, "name": "c", "{k}": {va}, "{k}": {vb}}}"#,
                k = keys[key], va = value(a), vb = value(b)
            ));
            // The key now appears three times (once in the base contact): still an error.
            let e = parse(&text).expect_err("duplicate");
            prop_assert_eq!(e.path, format!("contacts[1].{}", keys[key]));
        }
    }
}

/// A value far out of range is echoed in exponent form, not as hundreds of digits.
#[test]
fn an_out_of_range_value_is_echoed_short() {
    let text = r#"{"object": {"center_of_mass": [0, 0, 0]},
        "contacts": [{"position": [0.03, 0, 0], "normal": [-1, 0, 0], "model": "soft",
                      "friction": 0.4, "torsional_friction": 1e308}]}"#;
    let e = GraspProblem::from_json_str(text).unwrap_err().to_string();
    assert!(
        e.contains("contacts[0].torsional_friction") && e.contains("got 1e308"),
        "{e}"
    );
    assert!(e.len() < 200, "{e}");
}
