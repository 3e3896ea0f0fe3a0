//! The main job with the reduced settings: deterministic for a seed, and the Table 2 section
//! in the format.

use orchard_experiments::{run_experiments, ExperimentOptions, NoProgress};
use orchard_model::builtin::orchard_hand;

#[test]
fn the_same_seed_gives_the_same_report() {
    let model = orchard_hand();
    let options = ExperimentOptions {
        seed: 7,
        ..ExperimentOptions::quick()
    };
    let mut a = run_experiments(&model, &options, &NoProgress).unwrap();
    let mut b = run_experiments(&model, &options, &NoProgress).unwrap();
    for r in [&mut a, &mut b] {
        r.timings_s.clear();
        r.elapsed_s = 0.0;
        r.table3.elapsed_s = 0.0;
        r.range.sweep.elapsed_s = 0.0;
        for p in &mut r.table3.plans {
            p.elapsed_s = 0.0;
        }
    }
    let json = |r: &orchard_experiments::ExperimentsReport| {
        let mut v = serde_json::to_value(r).unwrap();
        // Planning times inside the Table 2 plans are wall-clock.
        strip_times(&mut v);
        v
    };
    assert_eq!(json(&a), json(&b));
    assert_eq!(a.table2.groups.len(), 9);
    for g in &a.table2.groups {
        eprintln!(
            "{} {} {} S={} {:?}",
            g.group, g.status, g.trials, g.success_rate, g.failures
        );
        // Every failed trial is listed with its reason, and the rate counts the others.
        assert_eq!(g.failures.is_empty(), g.success_rate == 1.0, "{g:?}");
        let expected = (g.trials - g.failures.len()) as f64 / g.trials.max(1) as f64;
        assert!((g.success_rate - expected).abs() < 1e-12, "{g:?}");
    }
}

fn strip_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m.iter_mut() {
                if k == "elapsed_s" {
                    *x = serde_json::Value::Null;
                } else {
                    strip_times(x);
                }
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

#[test]
fn bad_options_are_errors_that_name_the_field() {
    let options = ExperimentOptions {
        workspace_samples: 10,
        ..ExperimentOptions::quick()
    };
    let e = run_experiments(&orchard_hand(), &options, &NoProgress).unwrap_err();
    assert!(e.to_string().contains("workspace_samples"), "{e}");
}
