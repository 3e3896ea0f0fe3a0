//! The pipeline against the library calls it composes, the patch fixed point against the
//! closed-form Hertz radius, the held grip against equilibrium and the re-optimised bound, and
//! the option checks.

use super::*;
use crate::problem::{ContactHertz, LoadCase};
use nalgebra::Point3;
use orchard_contact::{MaterialLibrary, TORSION_LENGTH_PER_RADIUS};
use orchard_object::Object;

fn example(name: &str) -> GraspProblem {
    let path = format!(
        "{}/../../examples/grasps/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    GraspProblem::from_path(path).unwrap()
}

const EXAMPLES: [&str; 4] = [
    "antipodal_pinch_2f.json",
    "antipodal_pinch_point.json",
    "citrus_pinch_3f.json",
    "citrus_power_13_patch.json",
];

/// The report is the composition of the library calls on the same input, field by field
/// (what `grasp analyze` printed before the pipeline moved here).
#[test]
fn analysis_of_every_example_equals_the_library_calls_it_composes() {
    for name in EXAMPLES {
        let p = example(name);
        let a = analyze_grasp(&p, &AnalysisOptions::default()).unwrap();
        let com = p.object().center_of_mass();
        let closure = force_closure(p.contacts(), com, &ForceClosureOptions::default()).unwrap();
        assert_eq!(a.closure, closure, "{name}");
        assert_eq!(a.grasp_matrix_rank, closure.rank, "{name}");
        assert_eq!(a.force_closure, Some(closure.is_force_closure()), "{name}");
        let lin = force_closure_linearised(
            p.contacts(),
            com,
            DEFAULT_EDGES,
            &ForceClosureOptions::default(),
        )
        .unwrap();
        assert_eq!(a.closure_linearised, Some(lin), "{name}");
        let mf = minimum_friction(p.contacts(), com, &MinFrictionOptions::default()).unwrap();
        assert_eq!(a.min_friction, mf.mu_min, "{name}");
        let q = grasp_quality(
            p.contacts(),
            com,
            &QualityOptions {
                length_scale: p.object().length_scale(),
                ..QualityOptions::default()
            },
        )
        .unwrap();
        assert_eq!(
            a.epsilon_l1,
            Some(q.epsilon_l1).filter(|x| x.is_finite()),
            "{name}"
        );
        assert_eq!(a.volume, q.volume_l1.filter(|x| x.is_finite()), "{name}");
        let pairs: Vec<Option<HertzPair>> = p
            .contact_hertz()
            .iter()
            .map(|h| h.map(|h| h.pair))
            .collect();
        let w = p.external_wrench().unwrap();
        let gfo = optimize_grasp_forces(
            &GraspLoadCase {
                contacts: p.contacts(),
                center_of_mass: com,
                external_wrench: w,
                hand: None,
                hertz: pairs
                    .iter()
                    .any(Option::is_some)
                    .then_some(pairs.as_slice()),
            },
            &GfoOptions::default(),
        )
        .unwrap();
        assert_eq!(a.force_optimization.as_ref(), Some(&gfo), "{name}");
        assert_eq!(
            a.total_normal_force,
            Some(gfo.forces.as_ref().map(|f| f.total_normal_force)),
            "{name}"
        );
        assert_eq!(a.wrench, Some(w.into()));
        // Rank 6: the margin is the closure margin; below, it is named an internal-force one.
        if closure.rank == 6 {
            assert_eq!(a.margin, closure.margin, "{name}");
            assert_eq!(a.internal_force_margin, None);
        } else {
            assert_eq!(a.margin, None, "{name}");
            assert_eq!(a.internal_force_margin, closure.margin, "{name}");
        }
        serde_json::to_string(&a).unwrap();
    }
}

#[test]
fn bad_options_are_rejected_by_name() {
    let p = example("antipodal_pinch_2f.json");
    let run = |o: AnalysisOptions| analyze_grasp(&p, &o).unwrap_err().to_string();
    for b in [f64::NAN, -1.0, 0.0, f64::INFINITY, 2e6] {
        let e = run(AnalysisOptions {
            objective: GfoObjective::MaxMinMargin {
                max_total_normal_force: b,
            },
            ..AnalysisOptions::default()
        });
        assert!(e.contains("max_total_normal_force"), "{b}: {e}");
    }
    for f in [f64::NAN, 0.5, 1e3] {
        let e = run(AnalysisOptions {
            friction_safety_factor: f,
            ..AnalysisOptions::default()
        });
        assert!(e.starts_with("friction_safety_factor"), "{f}: {e}");
        let e = run(AnalysisOptions {
            held_grip: HeldGripOptions {
                friction_safety_factor: f,
            },
            ..AnalysisOptions::default()
        });
        assert!(
            e.starts_with("held_grip.friction_safety_factor"),
            "{f}: {e}"
        );
    }
    let e = run(AnalysisOptions {
        contact_limits: ContactLimits::HertzAtNormalForce {
            max_iterations: 0,
            tolerance: 1e-6,
        },
        ..AnalysisOptions::default()
    });
    assert!(e.contains("max_iterations"), "{e}");
}

/// Three patch contacts on a 61 mm citrus (resin pads, R1 = 10 mm), the thumb opposing two
/// fingers 30 degrees above and below the equator, holding its weight and a twist about the
/// vertical axis, with the patches first evaluated at a nominal 1 N.
fn pinch_with_twist() -> GraspProblem {
    let lib = MaterialLibrary::builtin();
    let pad = lib.get("resin_szuv_w8001p").unwrap().elastic;
    let peel = lib.get("citrus_peel").unwrap();
    let r = 0.0305;
    let pair = HertzPair::spheres(0.01, pad, r, peel.elastic).unwrap();
    let nominal = pair.at_force(1.0).unwrap();
    let dirs = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(-0.8, 0.5, 0.33),
        Vector3::new(-0.8, -0.5, -0.33),
    ];
    let contacts: Vec<Contact> = dirs
        .iter()
        .map(|d| {
            let d = d.normalize();
            Contact::new(
                Point3::from(d * r),
                -d,
                patch_model_from_hertz(&nominal, 0.4, 1.0).unwrap(),
            )
            .unwrap()
        })
        .collect();
    let object = Object::new("citrus")
        .with_mass(0.138)
        .unwrap()
        .with_length_scale(r)
        .unwrap();
    let hertz = ContactHertz {
        pair,
        allowable_pressure: peel.allowable_pressure,
    };
    GraspProblem::new(object, contacts)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_wrench(Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 2e-3))
        .unwrap()
        .with_contact_hertz(vec![Some(hertz); 3])
        .unwrap()
}

/// Hertz contact radius of two spheres in closed form: `a = (3 F R / (4 E*))^(1/3)`,
/// `1/R = 1/R1 + 1/R2`, `1/E* = (1 - nu1²)/E1 + (1 - nu2²)/E2` (paper eqs. 12-14).
fn hertz_radius(force: f64) -> f64 {
    let (e1, nu1, e2, nu2) = (1404.70e6, 0.30, 9.84e6, 0.47);
    let e_star = 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
    let r = 1.0 / (1.0 / 0.01 + 1.0 / 0.0305);
    (3.0 * force * r / (4.0 * e_star)).cbrt()
}

#[test]
fn followed_patches_settle_where_each_contact_has_its_hertz_patch_at_its_own_force() {
    let p = pinch_with_twist();
    let options = AnalysisOptions {
        contact_limits: ContactLimits::FOLLOW_FORCE,
        ..AnalysisOptions::default()
    };
    let a = analyze_grasp(&p, &options).unwrap();
    let limits = a.contact_limits.as_ref().unwrap();
    assert_eq!(limits.status, ContactLimitStatus::Settled, "{limits:?}");
    assert!(limits.iterations > 2, "{}", limits.iterations);
    assert_eq!(limits.following, vec![0, 1, 2]);
    let forces = a
        .force_optimization
        .as_ref()
        .unwrap()
        .forces
        .as_ref()
        .unwrap();
    for (i, (c, model)) in forces.contacts.iter().zip(&limits.models).enumerate() {
        let f = c.normal_force;
        assert!(f > 0.05, "contact {i}: {f}");
        let ContactModel::Patch { e_n, a: radius, .. } = *model else {
            panic!("{model:?}");
        };
        // The fixed point: e_n = 3 pi a(f_n) / 16 and the rolling radius a(f_n), with a(f_n)
        // the closed-form Hertz radius at this contact's own force.
        let a_f = hertz_radius(f);
        assert!(
            (radius / a_f - 1.0).abs() < 1e-5,
            "contact {i}: a {radius} vs {a_f}"
        );
        assert!(
            (e_n / (TORSION_LENGTH_PER_RADIUS * a_f) - 1.0).abs() < 1e-5,
            "contact {i}: e_n {e_n}"
        );
        // Away from 1 N (the nominal guess) the patch differs from the nominal one.
        assert!((f - 1.0).abs() > 0.05, "contact {i}: {f}");
    }
    // The twist needs torsion: with the patches at the true forces the total differs from
    // the nominal-patch solve.
    let nominal = analyze_grasp(&p, &AnalysisOptions::default()).unwrap();
    let t0 = nominal.total_normal_force.unwrap().unwrap();
    let t1 = a.total_normal_force.unwrap().unwrap();
    assert!((t1 - t0).abs() > 1e-3 * t0, "{t0} vs {t1}");
    // And the forces still balance the load.
    let g = GraspMatrix::new(&p.with_models(&limits.models), Point3::origin()).unwrap();
    let lam = DVector::from_column_slice(&forces.lambda);
    let w = p.external_wrench().unwrap();
    let r = g.matrix() * lam + DVector::from_column_slice(w.as_slice());
    assert!(r.norm() < 1e-8, "{}", r.norm());
}

#[test]
fn one_iteration_cap_reports_not_settled() {
    let p = pinch_with_twist();
    let a = analyze_grasp(
        &p,
        &AnalysisOptions {
            contact_limits: ContactLimits::HertzAtNormalForce {
                max_iterations: 2,
                tolerance: 1e-12,
            },
            ..AnalysisOptions::default()
        },
    )
    .unwrap();
    let limits = a.contact_limits.unwrap();
    assert_eq!(limits.iterations, 2);
    assert!(
        matches!(limits.status, ContactLimitStatus::NotSettled { relative_change } if relative_change > 1e-12),
        "{:?}",
        limits.status
    );
}

fn with_cases(p: GraspProblem, a: f64) -> GraspProblem {
    let mut cases = Vec::new();
    for axis in 0..3 {
        for s in [1.0, -1.0] {
            let mut v = Vector3::zeros();
            v[axis] = s * a;
            cases.push(LoadCase::from_acceleration(v));
        }
    }
    cases.push(LoadCase::from_acceleration(Vector3::zeros()));
    p.with_load_cases(cases).unwrap()
}

/// The held grip under each acceleration: the response balances the case's full wrench (an
/// equilibrium computed here from the grasp matrix), a zero acceleration leaves the grip as it
/// was, the verdict agrees with the margins, and a grip that holds is a feasible point of the
/// re-optimised program, so that bound is optimal and needs no more normal force.
#[test]
fn held_grip_balances_each_case_and_bounds_the_reoptimised_grip() {
    let p = with_cases(pinch_with_twist(), 1.8);
    let a = analyze_grasp(&p, &AnalysisOptions::default()).unwrap();
    let held = a.held_grip.as_ref().unwrap();
    assert_eq!(held.friction_safety_factor, 1.5);
    assert!(held.rigid_joints);
    let f0 = held.forces.forces.as_ref().unwrap();
    // The held grip keeps friction in reserve: every contact within mu / 1.5.
    assert!(f0.friction_safety_factor.unwrap() >= 1.5 * (1.0 - 1e-6));
    assert_eq!(a.load_cases.len(), 7);
    let g = GraspMatrix::new(p.contacts(), Point3::origin()).unwrap();
    let mut holds = 0;
    for case in &a.load_cases {
        let r = &case.held_grip;
        let lam: Vec<f64> = r
            .contact_wrenches
            .iter()
            .zip(p.contacts())
            .flat_map(|(w, c)| {
                c.model
                    .components()
                    .iter()
                    .map(|&k| w[k])
                    .collect::<Vec<_>>()
            })
            .collect();
        let resid = g.matrix() * DVector::from_column_slice(&lam)
            + DVector::from_column_slice(&case.external_wrench);
        assert!(resid.norm() < 1e-9, "{}: {}", case.label, resid.norm());
        assert!(r.equilibrium_residual.unwrap() < 1e-9);
        let least = r.least_cone_margin.unwrap();
        assert_eq!(
            least,
            r.cone_margins.iter().copied().fold(f64::INFINITY, f64::min)
        );
        match &r.verdict {
            HoldVerdict::Holds => {
                holds += 1;
                assert!(least > 0.0);
                let upper = case.reoptimised_upper_bound.as_ref().unwrap();
                assert_eq!(upper.status, GfoStatus::Optimal, "{}", case.label);
                let total: f64 = r.contact_wrenches.iter().map(|w| w[2]).sum();
                let bound = upper.forces.as_ref().unwrap().total_normal_force;
                assert!(
                    bound <= total * (1.0 + 1e-6),
                    "{}: {bound} > {total}",
                    case.label
                );
            }
            HoldVerdict::Slips { contacts } => {
                assert!(least <= 0.0 && !contacts.is_empty())
            }
            v => panic!("{}: {v:?}", case.label),
        }
        if case.acceleration == [0.0; 3] {
            for (w, c) in r.contact_wrenches.iter().zip(&f0.contacts) {
                for (a, b) in w.iter().zip(&c.wrench) {
                    assert!((a - b).abs() < 1e-12);
                }
            }
        }
    }
    let s = a.load_case_summary.as_ref().unwrap();
    assert_eq!((s.cases, s.held), (7, holds));
    assert!(holds >= 1);
}

#[test]
fn held_grip_without_hertz_data_is_not_evaluated_with_the_reason() {
    let p = with_cases(example("antipodal_pinch_2f.json"), 1.0);
    let a = analyze_grasp(&p, &AnalysisOptions::default()).unwrap();
    for case in &a.load_cases {
        match &case.held_grip.verdict {
            HoldVerdict::NotEvaluated { reason } => assert!(reason.contains("Hertz"), "{reason}"),
            v => panic!("{v:?}"),
        }
    }
    assert_eq!(a.load_case_summary.unwrap().held, 0);
}

/// The candidates' light analysis leaves out the re-optimised upper bounds and nothing else:
/// closure, the forces under the weight and every held-grip response are those of the full
/// analysis, bit for bit.
#[test]
fn forces_only_parts_keep_the_held_grip_and_drop_only_the_upper_bounds() {
    let p = with_cases(pinch_with_twist(), 1.8);
    let full = analyze_grasp(&p, &AnalysisOptions::default()).unwrap();
    let light = analyze_grasp(
        &p,
        &AnalysisOptions {
            parts: AnalysisParts::FORCES_ONLY,
            ..AnalysisOptions::default()
        },
    )
    .unwrap();
    assert_eq!(light.force_closure, full.force_closure);
    assert_eq!(light.contact_forces, full.contact_forces);
    assert_eq!(light.held_grip, full.held_grip);
    assert_eq!(light.load_cases.len(), full.load_cases.len());
    for (l, f) in light.load_cases.iter().zip(&full.load_cases) {
        assert_eq!(l.held_grip, f.held_grip, "{}", l.label);
        assert!(l.reoptimised_upper_bound.is_none(), "{}", l.label);
        assert!(f.reoptimised_upper_bound.is_some(), "{}", f.label);
    }
    let (ls, fs) = (
        light.load_case_summary.unwrap(),
        full.load_case_summary.unwrap(),
    );
    assert_eq!(ls.upper_bound_feasible, None);
    assert!(fs.upper_bound_feasible.is_some());
    assert_eq!(
        (ls.held, ls.least_cone_margin, ls.max_peak_pressure),
        (fs.held, fs.least_cone_margin, fs.max_peak_pressure)
    );
    assert!(light.quality.is_none() && light.closure_linearised.is_none());
}

/// A wrench-space hull beyond its facet cap does not fail the analysis: the quality is
/// reported as not computed with the typed reason (and a note), while closure, minimum
/// friction and the contact forces are those of the uncapped analysis.
#[test]
fn a_quality_hull_beyond_its_facet_cap_is_not_computed_and_the_rest_is_unchanged() {
    let p = example("citrus_power_13_patch.json");
    let full = analyze_grasp(&p, &AnalysisOptions::default()).unwrap();
    assert_eq!(full.quality_outcome, QualityOutcome::Computed);
    let mut options = AnalysisOptions::default();
    options.quality.hull.max_facets = Some(40);
    let a = analyze_grasp(&p, &options).unwrap();
    let QualityOutcome::NotComputed { reason } = &a.quality_outcome else {
        panic!("{:?}", a.quality_outcome);
    };
    assert_eq!(
        *reason,
        NotComputed::FacetLimit {
            limit: 40,
            primitive_wrenches: full.quality.as_ref().unwrap().primitive_wrenches
        }
    );
    assert!(a.quality.is_none() && a.epsilon_l1.is_none() && a.volume.is_none());
    assert!(
        a.notes.iter().any(|n| n.contains("quality: not computed")),
        "{:?}",
        a.notes
    );
    assert!(a.quality_outcome.to_string().contains("exceeds 40 facets"));
    assert_eq!(a.closure, full.closure);
    assert_eq!(a.min_friction, full.min_friction);
    assert_eq!(a.contact_forces, full.contact_forces);
    assert!(matches!(a.contact_forces, Some(Some(_))));
    // Without the quality asked for, it says so.
    options.parts.quality = false;
    let b = analyze_grasp(&p, &options).unwrap();
    assert_eq!(b.quality_outcome, QualityOutcome::NotRequested);
}
