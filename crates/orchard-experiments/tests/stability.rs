//! Static and dynamic stability of held grasps and the perturbed trials (issue 9, section 8).
//! Truths: the compliant grip's own torques against the motor data (current = torque / k_t +
//! no-load current), the friction the grip needs against what it is given, a bisection on the
//! friction that puts the dynamic margin's end just below the test acceleration, and
//! repetition for a seed.

use std::sync::OnceLock;

use orchard_control::ControlParams;
use orchard_experiments::stability::*;
use orchard_experiments::trials::*;
use orchard_geometry::GeometryModel;
use orchard_model::builtin::orchard_hand;
use orchard_model::HandModel;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_target;
use orchard_planning::plan::{plan_grasp, PlanOptions, PlanTarget};

struct Fixture {
    model: HandModel,
    geometry: GeometryModel,
    target: PlanTarget,
    object: orchard_object::Object,
    nominal: nalgebra::Isometry3<f64>,
    control: ControlParams,
    held: HeldGrasp,
}

/// Table 2 group a: the two-finger pinch of the 26 mm cherry tomato, planned once.
fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let model = orchard_hand();
        let lib = GestureLibrary::builtin();
        let object = orchard_object::builtin_object("cherry_tomato_26").unwrap();
        let geometry = GeometryModel::from_hand(&model).unwrap();
        let gesture = lib
            .gesture("two_finger_pinch")
            .unwrap()
            .validate_for(&model)
            .unwrap();
        let target = plan_target(&gesture, &object).unwrap();
        let plan =
            plan_grasp(&model, &geometry, &target, &object, &PlanOptions::default()).unwrap();
        assert!(plan.status.is_stable(), "{}", plan.status);
        let control = ControlParams::builtin();
        let nominal = plan.hand_from_object();
        let held = {
            let setup = TrialSetup {
                model: &model,
                geometry: &geometry,
                target: &target,
                object: &object,
                plan_options: &PlanOptions::default(),
                nominal,
                control: &control,
            };
            held_grasp(&setup, &Perturbation::NONE, &SqueezeOptions::default(), 0)
                .unwrap()
                .expect("the planned placement closes")
                .0
        };
        Fixture {
            model,
            geometry,
            target,
            object,
            nominal,
            control,
            held,
        }
    })
}

fn short_hold() -> StaticHoldOptions {
    StaticHoldOptions {
        duration_s: 3.0,
        ..StaticHoldOptions::default()
    }
}

/// The least friction factor (on every contact) the squeezed grip needs: the largest
/// `|f_t| / (mu f_n)` over the loaded contacts, from the reported wrenches.
fn friction_utilisation(held: &HeldGrasp) -> f64 {
    held.grip()
        .contacts
        .iter()
        .zip(held.problem().contacts())
        .filter(|(c, _)| c.normal_force > 0.0)
        .map(|(c, k)| c.wrench[0].hypot(c.wrench[1]) / (k.model.mu() * c.normal_force))
        .fold(0.0, f64::max)
}

#[test]
fn a_60_s_hold_judges_the_loaded_actuators_by_the_20_percent_rule_it_reports() {
    let f = fixture();
    assert_eq!(
        f.held.grip().status,
        orchard_grasp::CompliantGripStatus::Holds
    );
    let r = static_hold(
        &f.model,
        &f.held,
        &f.control,
        &StaticHoldOptions::default(),
        3,
    )
    .unwrap();
    assert!((r.simulated_s - 60.5).abs() < 1e-6);
    assert!(r.slips.is_empty(), "{:?}", r.slips);
    let judged: Vec<&ActuatorCurrent> = r.actuators.iter().filter(|a| a.judged).collect();
    assert!(judged.len() >= 4, "{judged:?}");
    // Judged exactly when the initial current reaches the floor and leaves the gearbox
    // friction band (above the no-load current); unjudged ones carry no load the rule sees.
    let i0 = f.control.motors["n20"].no_load_current_a;
    for a in &r.actuators {
        let i = a.initial_a.abs();
        assert_eq!(a.judged, i >= 0.01 && i > i0, "{a:?}");
        assert!(a.min_a <= a.initial_a && a.initial_a <= a.max_a, "{a:?}");
    }
    let within = judged
        .iter()
        .all(|a| a.max_relative_deviation.unwrap() <= 0.2);
    assert_eq!(r.current_rule_holds, within);
    assert_eq!(r.stable, within);
}

#[test]
fn without_the_friction_band_rule_every_current_above_the_floor_is_judged() {
    let f = fixture();
    let opts = StaticHoldOptions {
        skip_friction_band: false,
        ..short_hold()
    };
    let all = static_hold(&f.model, &f.held, &f.control, &opts, 3).unwrap();
    let banded = static_hold(&f.model, &f.held, &f.control, &short_hold(), 3).unwrap();
    let i0 = f.control.motors["n20"].no_load_current_a;
    for (a, b) in all.actuators.iter().zip(&banded.actuators) {
        // The same simulation (the rule only judges it).
        assert_eq!(a.initial_a, b.initial_a);
        assert_eq!(a.judged, a.initial_a.abs() >= 0.01, "{a:?}");
        assert_eq!(b.judged, a.judged && a.initial_a.abs() > i0, "{b:?}");
    }
}

#[test]
fn held_motor_current_lies_in_the_friction_band_around_the_grip_torque_over_kt() {
    // At standstill the gearbox friction (the no-load current I0 as Coulomb friction) holds
    // any current in tau / k_t +- I0; the feed-forward starts at its top, tau / k_t + I0
    // (orchard-control tests that a moving motor under a constant load draws tau / k_t + I0);
    // 5 mA more for the servo still settling when the initial current is read.
    let f = fixture();
    let r = static_hold(&f.model, &f.held, &f.control, &short_hold(), 5).unwrap();
    let i0 = f.control.motors["n20"].no_load_current_a;
    let mut checked = 0;
    for (a, actuator) in f.model.actuators().iter().enumerate() {
        let tau = f.held.grip().actuator_torques[a];
        if tau.abs() < 0.005 {
            continue;
        }
        let kt = actuator.torque_constant.unwrap();
        let expected = tau / kt;
        let measured = r.actuators[a].initial_a;
        assert!(
            (measured - expected).abs() <= i0 + 5e-3,
            "{}: {measured} A vs {expected} A (torque {tau} N m)",
            actuator.name
        );
        checked += 1;
    }
    assert!(checked >= 2, "only {checked} loaded actuators");
}

#[test]
fn halving_the_friction_of_a_held_grasp_fails_static_stability_as_slip() {
    let f = fixture();
    let need = friction_utilisation(&f.held);
    // The grip holds with its friction and needs more than half of it.
    assert!(need < 1.0 && need > 0.5, "utilisation {need}");
    let half = f.held.with_friction_scale(0.5).unwrap();
    let r = static_hold(&f.model, &half, &f.control, &short_hold(), 3).unwrap();
    assert!(!r.stable);
    assert!(
        matches!(
            r.failure,
            Some(StaticFailure::Slip { .. }) | Some(StaticFailure::Dropped { .. })
        ),
        "{:?}",
        r.failure
    );
    // A slip is reported with its contacts; a drop (no equilibrium left for the contacts:
    // with sliding pads the halved friction cannot hold the weight at all) with its reason.
    match &r.failure {
        Some(StaticFailure::Slip { .. }) => assert!(!r.slips.is_empty(), "the slip is reported"),
        other => assert!(
            matches!(other, Some(StaticFailure::Dropped { .. })),
            "{other:?}"
        ),
    }
}

#[test]
fn a_grasp_that_gives_out_just_above_an_acceleration_fails_that_direction_only_after_sliding_below_it(
) {
    let f = fixture();
    // The grip and the servos are fixed; raise the test acceleration until the object slips:
    // the grasp then holds just below it and fails just above.
    let run = |a: f64| {
        let opts = DynamicOptions {
            acceleration: a,
            ..DynamicOptions::default()
        };
        dynamic_test(&f.model, &f.held, &f.control, &opts, 11).unwrap()
    };
    let fails = run;
    let (mut hi, mut lo) = (1.8, 200.0);
    assert!(fails(hi).stable, "{:?}", fails(hi).failures);
    assert!(!fails(lo).stable);
    for _ in 0..20 {
        let mid = 0.5 * (lo + hi);
        if fails(mid).stable {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    assert!((lo - hi) / hi < 1e-4);
    let just_failing = fails(lo);
    let failed: Vec<&str> = just_failing
        .directions
        .iter()
        .filter(|d| !d.holds)
        .map(|d| d.label.as_str())
        .collect();
    assert_eq!(failed.len(), 1, "{failed:?}");
    // Just below the boundary that direction still holds, but only by sliding: a contact
    // reached its friction cone (least margin 0) and slid onto its limit with the object held
    // within the motion limits; the directions that never slid keep a positive margin.
    let holding = fails(hi);
    let same = holding
        .directions
        .iter()
        .find(|d| d.label == failed[0])
        .unwrap();
    assert!(same.holds);
    assert!(!same.slides.is_empty(), "{same:?}");
    assert_eq!(same.least_cone_margin_n, Some(0.0));
    for d in holding.directions.iter().filter(|d| d.slides.is_empty()) {
        assert!(d.least_cone_margin_n.unwrap() > 0.0, "{d:?}");
    }
}

#[test]
fn hold_and_move_repeat_exactly_for_a_seed_and_differ_for_another() {
    let f = fixture();
    let a = static_hold(&f.model, &f.held, &f.control, &short_hold(), 9).unwrap();
    let b = static_hold(&f.model, &f.held, &f.control, &short_hold(), 9).unwrap();
    let c = static_hold(&f.model, &f.held, &f.control, &short_hold(), 10).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.actuators, c.actuators);
    let d1 = dynamic_test(&f.model, &f.held, &f.control, &DynamicOptions::default(), 4).unwrap();
    let d2 = dynamic_test(&f.model, &f.held, &f.control, &DynamicOptions::default(), 4).unwrap();
    assert_eq!(d1, d2);
}

#[test]
fn perturbed_trials_repeat_for_a_seed_and_stay_within_their_ranges() {
    let f = fixture();
    let ranges = Perturbations::default();
    for k in 0..20 {
        let p = Perturbation::draw(7, k, &ranges);
        assert_eq!(p, Perturbation::draw(7, k, &ranges));
        assert!(p
            .translation_m
            .iter()
            .all(|t| t.abs() <= ranges.placement_m));
        let angle = nalgebra::Vector3::from(p.rotation_rad).norm();
        assert!(angle <= ranges.rotation_rad + 1e-12);
        assert!((p.friction_scale - 1.0).abs() <= ranges.friction);
        assert!((p.mass_scale - 1.0).abs() <= ranges.mass);
    }
    assert_ne!(
        Perturbation::draw(7, 0, &ranges),
        Perturbation::draw(7, 1, &ranges)
    );
    let setup = TrialSetup {
        model: &f.model,
        geometry: &f.geometry,
        target: &f.target,
        object: &f.object,
        plan_options: &PlanOptions::default(),
        nominal: f.nominal,
        control: &f.control,
    };
    let options = TrialOptions {
        trials: 1,
        seed: 5,
        static_hold: short_hold(),
        ..TrialOptions::default()
    };
    let a = run_trials(&setup, &options, &|_, _| {}).unwrap();
    let b = run_trials(&setup, &options, &|_, _| {}).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.trials.len(), 1);
    assert_eq!(a.success_rate, a.successes as f64);
    assert_eq!(a.failures.len(), 1 - a.successes);
    // The report serialises (results.json).
    let json = serde_json::to_value(&a).unwrap();
    assert!(json["success_rate"].is_number());
}

#[test]
fn world_frame_of_the_dynamic_test_is_right_handed_with_z_against_gravity() {
    for g in [
        nalgebra::Vector3::new(0.0, -9.81, 0.0),
        nalgebra::Vector3::new(9.81, 0.0, 0.0),
        nalgebra::Vector3::new(1.0, 2.0, -9.0),
    ] {
        let [x, y, z] = world_axes_h(&g);
        assert!((z + g.normalize()).norm() < 1e-12);
        assert!(x.dot(&z).abs() < 1e-12 && x.dot(&y).abs() < 1e-12);
        assert!((x.cross(&y) - z).norm() < 1e-12);
    }
}

#[test]
fn table2_runs_nine_groups_with_rates_reasons_and_the_paper_side_by_side() {
    use orchard_experiments::table2::{run_table2, Table2Options};
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let objects = orchard_object::builtin_objects();
    let control = ControlParams::builtin();
    let options = Table2Options {
        trials: TrialOptions {
            trials: 1,
            seed: 2,
            static_hold: StaticHoldOptions {
                duration_s: 1.0,
                ..StaticHoldOptions::default()
            },
            ..TrialOptions::default()
        },
        ..Table2Options::default()
    };
    let calls = std::cell::Cell::new(0);
    let r = run_table2(
        &model,
        &lib,
        &objects,
        &control,
        &options,
        &|done, total| {
            assert!(done <= total);
            calls.set(calls.get() + 1);
        },
    )
    .unwrap();
    assert_eq!(r.groups.len(), 9);
    assert_eq!(calls.get(), 9 * 2);
    for g in &r.groups {
        assert!((0.0..=1.0).contains(&g.success_rate));
        assert_eq!(g.trials.len(), 1);
        assert_eq!(
            g.failures.len(),
            g.trials.iter().filter(|t| !t.success).count()
        );
        assert!(g.failures.iter().all(|f| f.starts_with("trial 1: ")));
        let paper = if g.group == "g" { 0.0 } else { 1.0 };
        assert_eq!(g.paper_success_rate, paper, "{}", g.group);
    }
    let json = serde_json::to_value(&r).unwrap();
    for key in [
        "group",
        "gesture",
        "object",
        "success_rate",
        "paper_success_rate",
        "trials",
        "failures",
    ] {
        assert!(json["groups"][0].get(key).is_some(), "{key}");
    }
    eprintln!(
        "{}",
        r.groups
            .iter()
            .map(|g| format!(
                "{} {} {}: S = {} ({:?})",
                g.group, g.gesture, g.object, g.success_rate, g.failures
            ))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn a_grip_pinned_where_its_servos_settled_carries_the_same_forces() {
    // The held grip's servos settle at u_eq = first contact + deflection; the grip solved with
    // the actuators held at u_eq (the instant after a slip, `HeldGrasp::solve_at`) is the same
    // contact state: the forces agree to the pinned servos' give and the
    // slip reset (0.03 % of a pad's limit).
    let f = fixture();
    let held = &f.held;
    let all: Vec<usize> = (0..held.problem().contacts().len()).collect();
    let u = held.reference();
    let pinned = held
        .solve_at(&all, [0.0; 6], u.as_slice(), &held.grip().history())
        .unwrap();
    assert!(pinned.status.holds(), "{}", pinned.status);
    let weight = held.mass() * 9.81;
    for (a, b) in held.grip().contacts.iter().zip(&pinned.contacts) {
        for k in 0..6 {
            assert!(
                (a.wrench[k] - b.wrench[k]).abs() < 1e-3 * weight,
                "{} component {k}: {} vs {}",
                a.name,
                a.wrench[k],
                b.wrench[k]
            );
        }
    }
    // A wrong number of positions is an error naming them.
    let err = held
        .solve_at(&all, [0.0; 6], &u.as_slice()[1..], &held.grip().history())
        .unwrap_err();
    assert!(err.to_string().contains('u'), "{err}");
}
