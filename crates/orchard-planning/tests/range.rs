//! The graspable range sweep (`orchard_planning::range`).

use orchard_model::builtin::orchard_hand;
use orchard_object::builtin_objects;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::range::{citrus_density, citrus_sphere, graspable_range, RangeOptions};

#[test]
fn the_citrus_density_pools_the_four_table2_citrus() {
    let d = citrus_density(&GestureLibrary::builtin(), &builtin_objects()).unwrap();
    let mut names: Vec<&str> = d.fruit.iter().map(|f| f.object.as_str()).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "large_citrus_61",
            "small_citrus_38",
            "small_citrus_58",
            "ugly_orange_90"
        ]
    );
    // Independently from Table 2: 40 + 138 + 283 + 132 g in spheres of 38, 61, 90, 58 mm.
    let volume: f64 = [0.038f64, 0.061, 0.090, 0.058]
        .iter()
        .map(|d| std::f64::consts::PI * d.powi(3) / 6.0)
        .sum();
    let expected = (0.040 + 0.138 + 0.283 + 0.132) / volume;
    assert!((d.density_kg_m3 - expected).abs() < 1e-9 * expected);
    assert!(
        (900.0..980.0).contains(&d.density_kg_m3),
        "{}",
        d.density_kg_m3
    );
}

#[test]
fn a_swept_sphere_weighs_its_volume_times_the_density() {
    let s = citrus_sphere(0.061, 939.0).unwrap();
    let v = std::f64::consts::PI * 0.061f64.powi(3) / 6.0;
    assert!((s.mass().unwrap() - 939.0 * v).abs() < 1e-12);
    assert_eq!(s.material(), Some("citrus_peel"));
}

#[test]
fn the_default_sweep_runs_from_15_to_110_mm_in_5_mm_steps_and_bad_steps_are_named() {
    let d = RangeOptions::default().diameters().unwrap();
    assert_eq!(d.len(), 20);
    assert!((d[0] - 0.015).abs() < 1e-12 && (d[19] - 0.110).abs() < 1e-12);
    let bad = RangeOptions {
        step_m: 0.0,
        ..RangeOptions::default()
    };
    assert!(bad.diameters().unwrap_err().to_string().contains("step_m"));
    let bad = RangeOptions {
        max_diameter_m: 0.01,
        ..RangeOptions::default()
    };
    assert!(bad
        .diameters()
        .unwrap_err()
        .to_string()
        .contains("max_diameter_m"));
}

#[test]
fn the_reported_range_is_the_span_of_the_sizes_with_a_stable_gesture() {
    let mut options = RangeOptions {
        min_diameter_m: 0.030,
        max_diameter_m: 0.110,
        step_m: 0.040,
        gestures: Some(vec!["two_finger_pinch".into(), "three_finger_pinch".into()]),
        ..RangeOptions::default()
    };
    options.plan.search.samples = 4;
    options.plan.search.refine_rounds = 1;
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let r = graspable_range(
        &orchard_hand(),
        &GestureLibrary::builtin(),
        &builtin_objects(),
        &options,
        &|n| {
            calls.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        },
    )
    .unwrap();
    assert_eq!(r.points.len(), 3);
    assert_eq!(r.plans, 6);
    assert_eq!(calls.into_inner(), 6);
    for p in &r.points {
        assert_eq!(p.outcomes.len(), 2);
        assert_eq!(p.graspable(), p.outcomes.iter().any(|o| o.stable));
        // The best gesture is stable whenever any is.
        if p.graspable() {
            assert_eq!(p.best_status, "stable");
        }
        // Unstable outcomes say why.
        assert!(p.outcomes.iter().all(|o| o.stable || o.reason.is_some()));
    }
    let graspable: Vec<f64> = r
        .points
        .iter()
        .filter(|p| p.graspable())
        .map(|p| p.diameter_m)
        .collect();
    assert_eq!(r.min_diameter_m, graspable.first().copied());
    assert_eq!(r.max_diameter_m, graspable.last().copied());
    // A 110 mm sphere is wider than any fingertip pinch opening of this hand.
    assert!(!r.points[2].graspable());
}

#[test]
fn every_sphere_from_26_to_90_mm_is_graspable_by_at_least_one_gesture() {
    let options = RangeOptions {
        min_diameter_m: 0.026,
        max_diameter_m: 0.090,
        step_m: 0.008,
        ..RangeOptions::default()
    };
    let r = graspable_range(
        &orchard_hand(),
        &GestureLibrary::builtin(),
        &builtin_objects(),
        &options,
        &|_| {},
    )
    .unwrap();
    let failing: Vec<String> = r
        .points
        .iter()
        .filter(|p| !p.graspable())
        .map(|p| {
            format!(
                "{:.0} mm: best {} ({})",
                p.diameter_m * 1e3,
                p.best_gesture,
                p.best_status
            )
        })
        .collect();
    assert!(failing.is_empty(), "not graspable: {failing:?}");
}
