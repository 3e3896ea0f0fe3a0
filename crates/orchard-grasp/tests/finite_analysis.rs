//! Property test (issue 7 §4): for grasp files with finite values inside the documented
//! plausible ranges (`orchard_grasp::problem` docs), [`analyze_grasp`] succeeds and its report,
//! serialised to JSON as `grasp analyze --json` prints it, holds no NaN or infinity and no
//! `null` where a number is due. Every contact model (frictionless, point, soft, patch) is
//! drawn, with and without Hertz data, with a load, with zero load (zero gravity) and with the
//! held-grip load cases.
//!
//! Non-finite floats are caught in the report's `Debug` text (serde_json would write them as
//! `null`, indistinguishable from an absent value); the `null`s of the JSON are then checked
//! against what the report says: each headline figure is a number whenever the analysis it
//! comes from ran and succeeded.

use nalgebra::Vector3;
use orchard_grasp::analysis::{analyze_grasp, AnalysisOptions, ContactLimits, QualityOutcome};
use orchard_grasp::problem::LoadCase;
use orchard_grasp::{ClosureVerdict, GfoStatus, GraspProblem};
use proptest::prelude::*;
use serde_json::{json, Value};

/// The first `NaN` or `inf` token of `debug` (not inside a word such as `epsilon_linf`).
fn non_finite_token(debug: &str) -> Option<String> {
    let bytes = debug.as_bytes();
    for token in ["NaN", "inf"] {
        let mut from = 0;
        while let Some(k) = debug[from..].find(token) {
            let at = from + k;
            let word = |i: Option<usize>| {
                i.and_then(|i| bytes.get(i))
                    .is_some_and(|&b| b.is_ascii_alphanumeric() || b == b'_')
            };
            if !word(at.checked_sub(1)) && !word(Some(at + token.len())) {
                return Some(debug[at.saturating_sub(80)..(at + 10).min(debug.len())].to_string());
            }
            from = at + token.len();
        }
    }
    None
}

#[test]
fn the_token_check_sees_non_finite_floats_but_not_words() {
    assert!(non_finite_token(&format!("{:?}", Some(f64::NAN))).is_some());
    assert!(non_finite_token(&format!("{:?}", [0.5, f64::INFINITY])).is_some());
    assert!(non_finite_token("epsilon_linf: Some(0.5), Infeasible, info").is_none());
}

/// A log-uniform value in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.log10()..=hi.log10()).prop_map(|e| 10f64.powf(e))
}

fn unit() -> impl Strategy<Value = [f64; 3]> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-2)
        .prop_map(|(x, y, z)| {
            let n = (x * x + y * y + z * z).sqrt();
            [x / n, y / n, z / n]
        })
}

/// One contact on a sphere of `radius` about the origin, normal towards the centre tilted by
/// up to about 30 degrees, any model with values in the plausible ranges (friction in [0, 10],
/// lengths in [1e-6, 0.1] m).
fn contact(radius: f64) -> impl Strategy<Value = Value> {
    (
        unit(),
        unit(),
        0usize..4,
        0.0f64..=10.0,
        log_uniform(1e-6, 0.1),
        0.01f64..=1.0,
        any::<bool>(),
    )
        .prop_map(move |(d, tilt, kind, mu, len, rf, by_radius)| {
            let position: Vec<f64> = d.iter().map(|x| x * radius).collect();
            let normal: Vec<f64> = (0..3).map(|k| -d[k] + 0.5 * tilt[k]).collect();
            let mut c = json!({"position": position, "normal": normal});
            let length_key = if by_radius {
                "patch_radius"
            } else {
                "torsional_friction"
            };
            match kind {
                0 => c["model"] = json!("frictionless"),
                1 => {
                    c["model"] = json!("point");
                    c["friction"] = json!(mu);
                }
                2 => {
                    c["model"] = json!("soft");
                    c["friction"] = json!(mu);
                    c[length_key] = json!(len);
                }
                _ => {
                    c["model"] = json!("patch");
                    c["friction"] = json!(mu);
                    c[length_key] = json!(len);
                    c["rolling_factor"] = json!(rf);
                }
            }
            c
        })
}

/// A grasp file: 1-5 contacts on an object of radius 5 mm to 0.3 m, mass 1 g to 10 kg,
/// gravity of 0 (zero load) up to 100 m/s² or a given wrench, optionally Hertz data.
fn problem_json() -> impl Strategy<Value = (Value, bool)> {
    (log_uniform(0.005, 0.3), 1usize..6)
        .prop_flat_map(|(radius, n)| {
            (
                Just(radius),
                proptest::collection::vec(contact(radius), n),
                log_uniform(1e-3, 10.0),
                prop_oneof![Just(0.0), log_uniform(0.1, 100.0)],
                unit(),
                0usize..3,
                any::<bool>(),
            )
        })
        .prop_map(|(radius, contacts, mass, g, dir, load, hertz)| {
            let mut p = json!({
                "object": {"center_of_mass": [0.0, 0.0, 0.0], "mass": mass, "length_scale": radius},
                "contacts": contacts,
            });
            match load {
                0 => p["gravity"] = json!([g * dir[0], g * dir[1], g * dir[2]]),
                1 => p["wrench"] = json!([g * dir[0], g * dir[1], g * dir[2], 0.0, 0.0, 0.01 * g]),
                _ => {}
            }
            if hertz {
                p["hertz"] = json!({"pad_radius": 0.01, "object_radius": radius});
            }
            (p, load == 0)
        })
}

proptest! {
    // Each case runs the whole pipeline (SOCPs, hull, force solves): few, small cases.
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn grasp_analysis_json_has_a_finite_number_wherever_one_is_due(
        (file, gravity) in problem_json(),
        follow in any::<bool>(),
        cases in any::<bool>(),
    ) {
        let mut problem = GraspProblem::from_json_str(&file.to_string())
            .map_err(|e| TestCaseError::fail(format!("valid file rejected: {e}\n{file}")))?;
        if cases && gravity {
            let a = (0..3)
                .map(|k| {
                    let mut v = Vector3::zeros();
                    v[k] = 1.8;
                    LoadCase::from_acceleration(v)
                })
                .collect();
            problem = problem.with_load_cases(a).expect("mass given");
        }
        let options = AnalysisOptions {
            contact_limits: if follow { ContactLimits::FOLLOW_FORCE } else { ContactLimits::AsGiven },
            ..AnalysisOptions::default()
        };
        let a = analyze_grasp(&problem, &options)
            .map_err(|e| TestCaseError::fail(format!("analysis failed: {e}\n{file}")))?;
        let debug = format!("{a:?}");
        prop_assert!(
            non_finite_token(&debug).is_none(),
            "non-finite value near {:?}\n{file}",
            non_finite_token(&debug)
        );
        let v = serde_json::to_value(&a).expect("serialises");
        let number = |key: &str| v[key].as_f64().is_some_and(f64::is_finite);
        prop_assert!(v["grasp_matrix_rank"].is_u64());
        prop_assert_eq!(v["singular_values"].as_array().map(Vec::len), Some(6));
        prop_assert!(v["singular_values"].as_array().unwrap().iter().all(Value::is_f64));
        // Closure: a verdict unless the exact test was undecided; a margin with full rank.
        prop_assert_eq!(v["force_closure"].is_null(), a.force_closure_verdict == ClosureVerdict::Undecided);
        if a.grasp_matrix_rank == 6 && a.closure.margin.is_some() {
            prop_assert!(number("margin"), "{}", v["margin"]);
        }
        // Quality: computed on every valid input here, epsilon_l1 always a number.
        prop_assert_eq!(&a.quality_outcome, &QualityOutcome::Computed);
        prop_assert!(number("epsilon_l1"), "{}\n{file}", v["epsilon_l1"]);
        let q = a.quality.as_ref().unwrap();
        if q.volume_not_computed.is_none() && q.epsilon_linf.is_some() {
            prop_assert!(number("volume") && number("epsilon_linf"), "{file}");
        }
        // Forces: with a load (zero included) and an optimal solution, every force is a number.
        if let Some(r) = &a.force_optimization {
            if r.status == GfoStatus::Optimal {
                prop_assert!(number("total_normal_force"), "{file}");
                let forces = v["contact_forces"].as_array().expect("optimal forces listed");
                prop_assert_eq!(forces.len(), a.contact_count);
                for f in forces {
                    let w = f["wrench"].as_array().expect("a wrench per contact");
                    prop_assert!(w.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
                    prop_assert!(f["normal_force"].is_f64() && f["cone_margin"].is_f64(), "{f}");
                }
            }
        }
    }
}
