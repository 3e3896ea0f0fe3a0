//! Table 3 on the navel orange: the site forces account for every contact force, the paper's
//! numbers confirm the paper's three observations, the model's enveloping grasps show the two
//! enveloping ones, and the measured pinch forces cannot hold the 234 g orange with mu = 0.4.

use orchard_experiments::table3::table3;
use orchard_model::builtin::orchard_hand;
use orchard_object::builtin_objects;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::plan::PlanOptions;

fn report() -> orchard_experiments::table3::Table3Report {
    let mut options = PlanOptions::default();
    options.search.samples = 4;
    options.search.refine_rounds = 1;
    table3(
        &orchard_hand(),
        &GestureLibrary::builtin(),
        &builtin_objects(),
        &options,
        &|| {},
    )
    .unwrap()
}

#[test]
fn table3_reports_the_paper_numbers_confirm_its_observations_and_pinches_cannot_hold_the_weight() {
    let r = report();
    assert_eq!(r.gestures.len(), 4);
    assert_eq!(r.plans.len(), 4);

    // Every contact's normal force (of the held grip where the plan has one, else of the
    // static grip) lands in exactly one site or in `unmatched`.
    for (row, plan) in r.gestures.iter().zip(&r.plans) {
        assert_eq!(row.sites.len(), 13);
        let contacts: f64 = plan
            .contacts
            .iter()
            .filter_map(|c| c.held_normal_force.or(c.normal_force))
            .sum();
        let sites: f64 = row.sites.iter().map(|s| s.model_n).sum();
        let other: f64 = row.unmatched.iter().map(|(_, f)| f).sum();
        assert!((contacts - sites - other).abs() < 1e-9, "{}", row.gesture);
        assert!((row.model_total_n - sites).abs() < 1e-12);
        // Unstable plans say why.
        assert_eq!(row.stable, row.reason.is_none(), "{}", row.gesture);
    }

    // The paper's text (section 5.2) states all three observations; its own numbers agree.
    let o = &r.observations;
    assert!(o.thumb_tip_largest_in_pinches.paper);
    assert!(o.envelope_max_above_pinch_max.paper);
    assert!(o.envelope_total_above_pinch_total.paper);

    // The model's enveloping grasps hold the orange, and their forces show the paper's two
    // enveloping observations (the pinch observation is open: neither pinch is stable on the
    // 234 g orange, README "Where the results stand").
    for gesture in ["three_finger_grasp", "four_finger_grasp"] {
        let row = r.gestures.iter().find(|g| g.gesture == gesture).unwrap();
        assert!(row.stable, "{gesture}: {:?}", row.reason);
    }
    assert!(
        o.envelope_max_above_pinch_max.model,
        "{}",
        o.envelope_max_above_pinch_max.detail
    );
    assert!(
        o.envelope_total_above_pinch_total.model,
        "{}",
        o.envelope_total_above_pinch_total.detail
    );

    // Hand-computed from Table 3: pinches sum to 1.92 + 0.37 + 0.76 = 3.05 N and
    // 2.13 + 0.35 + 0.64 + 0.43 = 3.55 N; 0.4 times that is 1.22 N and 1.42 N, below the
    // weight 0.234 kg * g = 2.30 N. The enveloping grasps sum to 8.48 N and
    // 14.27 N (3.39 N and 5.71 N of friction at most): enough.
    let weight = 0.234 * 9.80665;
    let expected = [
        ("three_finger_pinch", 3.05, false),
        ("four_finger_pinch", 3.55, false),
        ("three_finger_grasp", 8.48, true),
        ("four_finger_grasp", 14.27, true),
    ];
    for (gesture, total, can) in expected {
        let c = r
            .weight_checks
            .iter()
            .find(|c| c.gesture == gesture)
            .unwrap();
        assert!((c.measured_total_n - total).abs() < 1e-9, "{gesture}");
        assert!((c.weight_n - weight).abs() < 5e-3, "{}", c.weight_n);
        assert!((c.friction - 0.4).abs() < 1e-12);
        assert!((c.friction_capacity_n - 0.4 * total).abs() < 1e-9);
        assert_eq!(c.can_balance, can, "{gesture}");
    }
    // Spearman only where the model touches at least two listed sites with different forces.
    for row in &r.gestures {
        if let Some(rho) = row.spearman {
            assert!((-1.0..=1.0).contains(&rho));
        }
    }
}
