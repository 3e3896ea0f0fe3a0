//! Closed-loop step responses against the closed-form second-order response, and the metrics
//! themselves against analytic responses.
//!
//! With no inductance, no friction, an ideal sensor and no integral, each actuator under PD
//! control obeys `J y'' + (b + k_t_out Kd / R) y' + (k_t_out Kp / R) y = (k_t_out Kp / R) r`
//! with the back-EMF damping `b = k_t_out k_e_out / R`: a second-order system with
//! `omega_n = sqrt(k / J)`, `zeta = c / (2 sqrt(k J))`, overshoot `exp(-pi zeta / sqrt(1 - zeta^2))`,
//! peak time `pi / (omega_n sqrt(1 - zeta^2))`. The sampled loop departs from it by the
//! zero-order hold (the voltage computed from `y(t_k)` is held over the period: a delay of `T/2`,
//! which to first order takes `k T / 2` off the damping, `dzeta = -omega_n T / 4`) and the
//! backward-difference derivative (a further `T/2`: `c_d y'(t - T) ~ c_d y' - c_d T y''`, the
//! inertia seen becomes `J - c_d T`). The tolerances are twice these first-order effects plus
//! one sample period on times, so they shrink with `T`; the test runs at 1 ms and 0.1 ms.

mod common;

use orchard_control::{step_metrics, step_responses, StepOptions};

/// Normalised underdamped step response `x(t)` (from 0 to 1).
fn second_order(t: f64, wn: f64, zeta: f64) -> f64 {
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    1.0 - (-zeta * wn * t).exp()
        * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
}

/// Time at which `x` first reaches `level` (bisection on the first rise, before the peak).
fn crossing(level: f64, wn: f64, zeta: f64) -> f64 {
    let tp = std::f64::consts::PI / (wn * (1.0 - zeta * zeta).sqrt());
    let (mut lo, mut hi) = (0.0, tp);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if second_order(mid, wn, zeta) < level {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

struct Analytic {
    rise: f64,
    peak_time: f64,
    overshoot: f64,
}

fn analytic(wn: f64, zeta: f64) -> Analytic {
    Analytic {
        rise: crossing(0.9, wn, zeta) - crossing(0.1, wn, zeta),
        peak_time: std::f64::consts::PI / (wn * (1.0 - zeta * zeta).sqrt()),
        overshoot: (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp(),
    }
}

fn check_against_second_order(kp: f64, kd: f64, rate_hz: f64, substeps: usize) {
    let model = common::hand();
    let mut p = common::linear_pd(kp, kd, 1.0e-4);
    p.control_rate_hz = rate_hz;
    p.electrical_substeps = substeps;
    // Vary the load inertia over the actuators: 0.5e-4 .. 7e-4 kg m^2.
    for (a, act) in model.actuators().iter().enumerate() {
        let mut ap = p.defaults.clone();
        ap.load_inertia_kg_m2 = Some(0.5e-4 * (1.0 + a as f64));
        p.actuators.insert(act.name.clone(), ap);
    }
    let t = 1.0 / rate_hz;
    let amplitude = 0.02; // Kp * 0.02 rad stays below the 6 V supply
    let responses = step_responses(
        &model,
        &p,
        &StepOptions {
            amplitude_rad: amplitude,
            duration_s: 1.5,
            ..StepOptions::default()
        },
        0,
    )
    .unwrap();
    for (a, r) in responses.iter().enumerate() {
        let (kt, ke, _, j, res) = common::plant_constants(&model, &p, a);
        let k = kp * kt / res;
        let cd = kd * kt / res;
        let c = kt * ke / res + cd;
        let wn = (k / j).sqrt();
        let zeta = c / (2.0 * (k * j).sqrt());
        assert!(zeta < 0.9, "the case must overshoot (zeta {zeta})");
        let want = analytic(wn, zeta);
        // First-order effects of the sampling (module docs).
        let dzeta = wn * t / 4.0;
        let dj_rel = cd * t / j;
        let d = 1e-4;
        let (plus, minus) = (analytic(wn, zeta + d), analytic(wn, zeta - d));
        let dmp = (plus.overshoot - minus.overshoot).abs() / (2.0 * d);
        let drise = (plus.rise - minus.rise).abs() / (2.0 * d);
        let dpeak = (plus.peak_time - minus.peak_time).abs() / (2.0 * d);
        let zeta_shift = dzeta + zeta * dj_rel / 2.0;
        let tol_mp = 2.0 * dmp * zeta_shift + 1e-4;
        let tol_rise = 2.0 * (drise * zeta_shift + want.rise * dj_rel / 2.0) + t;
        let tol_peak = 2.0 * (dpeak * zeta_shift + want.peak_time * dj_rel / 2.0) + t;
        let m = &r.metrics;
        let (rise, peak) = (m.rise_time_s.unwrap(), m.peak_time_s.unwrap());
        let ctx = format!(
            "{} (T {t}, wn {wn:.1}, zeta {zeta:.3}): rise {rise:.5} vs {:.5} (tol {tol_rise:.5}), \
             overshoot {:.4} vs {:.4} (tol {tol_mp:.4}), peak {peak:.5} vs {:.5} (tol {tol_peak:.5})",
            r.actuator, want.rise, m.overshoot, want.overshoot, want.peak_time
        );
        assert!((m.overshoot - want.overshoot).abs() <= tol_mp, "{ctx}");
        assert!((rise - want.rise).abs() <= tol_rise, "{ctx}");
        assert!((peak - want.peak_time).abs() <= tol_peak, "{ctx}");
        // No integral, no friction, no load: the steady state is the target (the envelope
        // exp(-zeta wn t) is below 1e-4 after 1.4 s for every case here).
        assert!(m.steady_state_error_rad.abs() < 1e-3 * amplitude, "{ctx}");
    }
}

#[test]
fn proportional_step_response_matches_the_closed_form_second_order_response() {
    check_against_second_order(40.0, 0.0, 1000.0, 10);
    check_against_second_order(40.0, 0.0, 10_000.0, 1);
}

#[test]
fn pd_step_response_matches_the_closed_form_second_order_response() {
    check_against_second_order(40.0, 0.4, 1000.0, 10);
    check_against_second_order(40.0, 0.4, 10_000.0, 1);
}

#[test]
fn metrics_of_a_sampled_analytic_response_are_its_closed_form_values() {
    let (wn, zeta) = (30.0, 0.4);
    let t: Vec<f64> = (0..=20_000).map(|k| k as f64 * 1e-4).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| 0.3 + 0.2 * second_order(t, wn, zeta))
        .collect();
    let m = step_metrics(&t, &y, 0.3, 0.5, 0.02, 0.1).unwrap();
    let want = analytic(wn, zeta);
    assert!((m.rise_time_s.unwrap() - want.rise).abs() < 1e-6);
    assert!((m.overshoot - want.overshoot).abs() < 1e-6);
    assert!((m.peak_time_s.unwrap() - want.peak_time).abs() <= 1e-4);
    // The 2 % settling time of the envelope exp(-zeta wn t) / sqrt(1 - zeta^2) bounds it.
    let envelope = -(0.02 * (1.0f64 - zeta * zeta).sqrt()).ln() / (zeta * wn);
    assert!(m.settling_time_s.unwrap() <= envelope + 1e-4);
    assert!(m.steady_state_error_rad.abs() < 1e-9);
    // A first-order response 1 - exp(-t / tau): rise time tau ln 9, no overshoot.
    let tau = 0.05;
    let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t / tau).exp()).collect();
    let m = step_metrics(&t, &y, 0.0, 1.0, 0.02, 0.1).unwrap();
    assert!((m.rise_time_s.unwrap() - tau * 9f64.ln()).abs() < 1e-6);
    assert_eq!(m.overshoot, 0.0);
    assert_eq!(m.peak_time_s, None);
    assert!((m.settling_time_s.unwrap() - tau * 50f64.ln()).abs() <= 1e-4);
}

#[test]
fn step_metrics_reject_a_zero_step() {
    let t = [0.0, 1.0];
    assert!(step_metrics(&t, &[0.0, 0.0], 0.2, 0.2, 0.02, 0.1).is_err());
}
