//! Grasp quality benchmarks: `cargo bench -p orchard-grasp --bench quality`.

use divan::{black_box, Bencher};
use nalgebra::{Point3, Rotation3, Vector3};
use orchard_contact::{Contact, ContactModel};
use orchard_grasp::quality::{grasp_quality, QualityOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[path = "../tests/common/citrus.rs"]
mod citrus;

fn main() {
    divan::main();
}

/// `n` contacts spread on a 40 mm sphere (Fibonacci lattice, tilted), inward normals. The
/// worst case for the epsilon search: its wrench space is nearly round, so the inner polytope
/// must take almost every primitive wrench (module docs of `orchard_hull::nearest_facet`).
fn spread(n: usize, model: ContactModel) -> Vec<Contact> {
    let rot = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            let d = rot * Vector3::new(r * a.cos(), r * a.sin(), z);
            Contact::new(Point3::from(d * 0.04), -d, model).unwrap()
        })
        .collect()
}

/// Grasps of the benchmark sets: `SET` grasps of `n` contacts drawn uniformly on a 61 mm
/// citrus within `max_polar` of the palm direction (`citrus::citrus_grasp`), seeded.
const SET: usize = 16;
fn random_set(n: usize, max_polar: f64, model: ContactModel) -> Vec<Vec<Contact>> {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    (0..SET)
        .map(|_| citrus::citrus_grasp(&mut rng, n, max_polar, model))
        .collect()
}

fn models() -> [(&'static str, ContactModel); 3] {
    citrus::benchmark_models()
}

/// epsilon_l1 and volume (the full L1 hull), 13 contacts, 8-edge cones.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_13_contacts(bencher: Bencher, model: usize) {
    let contacts = spread(13, models()[model].1);
    let opts = QualityOptions {
        compute_linf: false,
        ..Default::default()
    };
    bencher.bench(|| grasp_quality(black_box(&contacts), Point3::origin(), &opts).unwrap());
}

/// epsilon_l1 only (no full hull, no volume): the nearest-facet search, split into direction
/// cells searched in parallel when `split` (automatic: 2 cells on this 2-core machine),
/// else one search on one thread.
fn epsilon_only(split: bool) -> QualityOptions {
    QualityOptions {
        compute_linf: false,
        compute_volume: false,
        epsilon_split: if split { None } else { Some(0) },
        ..Default::default()
    }
}

/// Times `set` grasp by grasp; divan reports the time per grasp as items.
fn bench_set(bencher: Bencher, set: &[Vec<Contact>], opts: &QualityOptions) {
    bencher
        .counter(divan::counter::ItemsCount::new(set.len()))
        .bench(|| {
            for contacts in set {
                black_box(grasp_quality(black_box(contacts), Point3::origin(), opts).unwrap());
            }
        });
}

/// epsilon_l1 only, the well-spread lattice (worst case), 13 contacts, 8-edge cones, split.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_fast_13_contacts(bencher: Bencher, model: usize) {
    let contacts = spread(13, models()[model].1);
    let opts = epsilon_only(true);
    bencher.bench(|| grasp_quality(black_box(&contacts), Point3::origin(), &opts).unwrap());
}

/// As [`epsilon_l1_fast_13_contacts`], one search on one thread.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_fast_unsplit_13_contacts(bencher: Bencher, model: usize) {
    let contacts = spread(13, models()[model].1);
    let opts = epsilon_only(false);
    bencher.bench(|| grasp_quality(black_box(&contacts), Point3::origin(), &opts).unwrap());
}

/// epsilon_l1 only, 16 random grasps of 13 contacts anywhere on a 61 mm citrus, 8-edge cones
/// (point, soft, patch), split; per grasp.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_fast_13_random_contacts(bencher: Bencher, model: usize) {
    let set = random_set(13, std::f64::consts::PI, models()[model].1);
    bench_set(bencher, &set, &epsilon_only(true));
}

/// As [`epsilon_l1_fast_13_random_contacts`], one search on one thread.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_fast_unsplit_13_random_contacts(bencher: Bencher, model: usize) {
    let set = random_set(13, std::f64::consts::PI, models()[model].1);
    bench_set(bencher, &set, &epsilon_only(false));
}

/// epsilon_l1 only, 16 enveloping grasps of 13 contacts within 120 degrees of the palm
/// direction on a 61 mm citrus, 8-edge cones, split; per grasp.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_fast_13_enveloping_contacts(bencher: Bencher, model: usize) {
    let set = random_set(13, 120f64.to_radians(), models()[model].1);
    bench_set(bencher, &set, &epsilon_only(true));
}

/// Both epsilons (L1 and exact L-infinity), 13 contacts, 8-edge cones.
#[divan::bench(args = [0, 1, 2])]
fn epsilon_l1_and_linf_13_contacts(bencher: Bencher, model: usize) {
    let contacts = spread(13, models()[model].1);
    let opts = QualityOptions::default();
    bencher.bench(|| grasp_quality(black_box(&contacts), Point3::origin(), &opts).unwrap());
}
