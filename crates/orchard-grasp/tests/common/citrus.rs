//! The grasps of the `quality` benchmark, shared by the benchmark (`benches/quality.rs`) and the
//! tests that check its fast paths (`tests/quality.rs`), so that both use the same sets.
//! Included by path (it does not depend on the rest of `common`).

use nalgebra::{Point3, Vector3};
use orchard_contact::{Contact, ContactModel};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The benchmark's three contact models: point, soft and patch, mu 0.4 (soft and patch:
/// torsion length 4 mm; patch: 5 mm radius, rolling factor 1).
pub fn benchmark_models() -> [(&'static str, ContactModel); 3] {
    [
        ("point", ContactModel::Point { mu: 0.4 }),
        (
            "soft",
            ContactModel::Soft {
                mu: 0.4,
                e_n: 0.004,
            },
        ),
        (
            "patch",
            ContactModel::Patch {
                mu: 0.4,
                e_n: 0.004,
                a: 0.005,
                rolling_factor: 1.0,
            },
        ),
    ]
}

/// `n` contacts drawn uniformly on a 61 mm citrus (radius 30.5 mm) within `max_polar` of the
/// palm direction `-z` (`PI`: anywhere; smaller: an enveloping grasp from one side), inward
/// normals, all of one model.
pub fn citrus_grasp(
    rng: &mut ChaCha8Rng,
    n: usize,
    max_polar: f64,
    model: ContactModel,
) -> Vec<Contact> {
    (0..n)
        .map(|_| {
            let c = 1.0 - rng.random_range(0.0..1.0) * (1.0 - max_polar.cos());
            let s = (1.0 - c * c).sqrt();
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let d = Vector3::new(s * a.cos(), s * a.sin(), -c);
            Contact::new(Point3::from(d * 0.0305), -d, model).unwrap()
        })
        .collect()
}
