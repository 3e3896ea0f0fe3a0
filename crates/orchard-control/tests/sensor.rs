//! The angle sensor's oversampled reading (`samples_per_reading`). Truths: the standard
//! deviation of a mean of `N` independent Gaussian samples, `sigma / sqrt(N)`; a noiseless
//! reading does not depend on `N`; the quantisation grid bounds a single conversion.

use orchard_control::sensor::AngleSensor;
use orchard_control::ControlParams;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn sensor(noise_deg: f64, bits: Option<u32>, samples: u32) -> AngleSensor {
    let mut p = ControlParams::builtin().defaults.sensor;
    p.noise_std_rad = noise_deg.to_radians();
    p.adc_bits = bits;
    p.samples_per_reading = samples;
    AngleSensor::new(&p)
}

fn spread(s: &AngleSensor, angle: f64, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let r: Vec<f64> = (0..n).map(|_| s.read(angle, &mut rng)).collect();
    let mean = r.iter().sum::<f64>() / n as f64;
    let var = r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

#[test]
fn an_unquantised_mean_of_n_conversions_has_the_noise_over_root_n() {
    let sigma = 0.1f64.to_radians();
    for n in [1u32, 2, 3, 16, 31] {
        let (mean, std) = spread(&sensor(0.1, None, n), 0.2, 40_000, u64::from(n));
        let expected = sigma / f64::from(n).sqrt();
        // The sample standard deviation of 40,000 readings is within 2 % of the true one with
        // overwhelming probability (its relative standard error is 1 / sqrt(2 * 40,000) = 0.35 %).
        assert!(
            (std / expected - 1.0).abs() < 0.02,
            "N = {n}: std {std:e}, expected {expected:e}"
        );
        assert!(
            (mean - 0.2).abs() < 5.0 * expected / 200.0,
            "N = {n}: mean {mean}"
        );
    }
}

#[test]
fn oversampling_a_quantised_reading_resolves_angles_between_the_levels() {
    // 10-bit, 0.1 deg noise (0.3 LSB): a true angle a quarter LSB above a level. One
    // conversion reads that level or the next, so its readings never lie between them; the
    // mean of 16 does, and its average over many readings moves toward the true angle.
    let one = sensor(0.1, Some(10), 1);
    let lsb = one.lsb().unwrap();
    let angle = 100.0 * lsb + 0.25 * lsb;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..1000 {
        let r = one.read(angle, &mut rng) / lsb;
        assert!(
            (r - r.round()).abs() < 1e-9,
            "a single conversion is on the grid: {r}"
        );
    }
    let sixteen = sensor(0.1, Some(10), 16);
    let between = (0..1000)
        .map(|_| sixteen.read(angle, &mut rng) / lsb)
        .filter(|r| (r - r.round()).abs() > 1e-9)
        .count();
    assert!(
        between > 500,
        "{between} of 1000 means lie between the levels"
    );
    let (mean, std) = spread(&sixteen, angle, 20_000, 3);
    let (_, std_one) = spread(&one, angle, 20_000, 3);
    assert!(
        std < 0.5 * std_one,
        "spread {std:e} against one conversion's {std_one:e}"
    );
    assert!(
        (mean - angle).abs() < 0.25 * lsb,
        "mean off by {} LSB",
        (mean - angle) / lsb
    );
}

#[test]
fn a_noiseless_reading_is_the_same_for_any_number_of_conversions() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for angle in [-1.0, 0.0, 0.123_456, 1.3] {
        let r1 = sensor(0.0, Some(10), 1).read(angle, &mut rng);
        let r16 = sensor(0.0, Some(10), 16).read(angle, &mut rng);
        assert_eq!(r1, r16, "angle {angle}");
    }
}
