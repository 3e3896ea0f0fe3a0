//! Grasp quality tests: an analytic 6-D case, brute-force hulls of the explicit wrench sets,
//! invariances (contact order, rigid motion, scale), non-force-closure, degeneracy, and the
//! ordering `epsilon_l1 <= epsilon_linf <= n epsilon_l1`.

use nalgebra::{Point3, Rotation3, Unit, Vector3};
use orchard_contact::{Contact, ContactFrame, ContactModel};
use orchard_grasp::quality::{
    distance_to_l1_set, grasp_quality, primitive_wrenches, quality_of_wrenches, NotComputed,
    PrimitiveWrenches, QualityError, QualityOptions, QualityStatus,
};
use orchard_grasp::GraspError;
use orchard_hull::ConvexHull;
use proptest::prelude::*;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[path = "../../orchard-hull/tests/hull_support/mod.rs"]
mod hull_support;
use hull_support::{brute_force_min_offset, Pt};
#[path = "common/citrus.rs"]
mod citrus;
use citrus::{benchmark_models, citrus_grasp};

const R: f64 = 0.04;

/// A contact on a sphere of radius `R` about the origin, at direction `dir`, inward normal.
fn on_sphere(dir: Vector3<f64>, model: ContactModel) -> Contact {
    let d = dir.normalize();
    Contact::new(Point3::from(d * R), -d, model).unwrap()
}

fn point(mu: f64) -> ContactModel {
    ContactModel::Point { mu }
}

fn tetra_plus_one(model: ContactModel) -> Vec<Contact> {
    [
        Vector3::new(1.0, 1.0, 1.0),
        Vector3::new(1.0, -1.0, -1.0),
        Vector3::new(-1.0, 1.0, -1.0),
        Vector3::new(-1.0, -1.0, 1.0),
        Vector3::new(0.2, 0.9, -0.3),
    ]
    .into_iter()
    .map(|d| on_sphere(d, model))
    .collect()
}

fn equator3(model: ContactModel) -> Vec<Contact> {
    (0..3)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 3.0;
            on_sphere(Vector3::new(a.cos(), a.sin(), 0.0), model)
        })
        .collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-3)
}

/// Two patch contacts pinching at the centre of mass with opposite normals +-z. With `r = 0` the
/// wrench space splits into orthogonal blocks, and the support function of the L1 space is
/// `h(u) = |a_z| + max(mu rho(a_xy), k |b_z|) + c_r (|b_x| + |b_y|)` (`a` force, `b` scaled
/// moment part of `u`; `rho` the support of the unit octagon, whose minimum on the unit circle is
/// `cos(pi/8)`; `k = mu e_n / L`; `c_r = rf a / L`). Its minimum on the unit sphere is the least
/// block minimum: `eps_1 = min(1, c_m, c_r)` with
/// `c_m = mu cos(pi/8) k / sqrt((mu cos(pi/8))^2 + k^2)`. For the L-infinity space
/// `h(u) = X + max(X, |a_z|)` with `X` the non-`a_z` part, whose minimum is
/// `min(1, 2c / sqrt(1 + c^2))`, `c = min(c_m, c_r)`.
#[test]
fn patch_pinch_at_the_com_has_the_analytic_epsilons() {
    let (mu, e_n, a, rf, l) = (0.5, 0.004, 0.01, 1.0, 0.05);
    let model = ContactModel::Patch {
        mu,
        e_n,
        a,
        rolling_factor: rf,
    };
    let contacts = [
        Contact::new(Point3::origin(), Vector3::z(), model).unwrap(),
        Contact::new(Point3::origin(), -Vector3::z(), model).unwrap(),
    ];
    let opts = QualityOptions {
        length_scale: Some(l),
        ..Default::default()
    };
    let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
    let c8 = (std::f64::consts::PI / 8.0).cos();
    let k = mu * e_n / l;
    let c_m = mu * c8 * k / ((mu * c8).powi(2) + k * k).sqrt();
    let c_r = rf * a / l;
    let c = c_m.min(c_r);
    let eps1 = c.min(1.0);
    let epsinf = (2.0 * c / (1.0 + c * c).sqrt()).min(1.0);
    assert_eq!(rep.status, QualityStatus::ForceClosure);
    assert_eq!(rep.primitive_wrenches, 2 * 4 * (8 + 2));
    assert!(
        close(rep.epsilon_l1, eps1, 1e-9),
        "{} vs {eps1}",
        rep.epsilon_l1
    );
    assert!(rep.linf_exact);
    assert!(
        close(rep.epsilon_linf.unwrap(), epsinf, 1e-9),
        "{} vs {epsinf}",
        rep.epsilon_linf.unwrap()
    );
    assert!(rep.volume_l1.unwrap() > 0.0);

    // Same with the rolling limit binding instead (small patch): c = c_r.
    let small = ContactModel::Patch {
        mu,
        e_n: 0.02,
        a: 0.001,
        rolling_factor: 0.5,
    };
    let contacts = [
        Contact::new(Point3::origin(), Vector3::z(), small).unwrap(),
        Contact::new(Point3::origin(), -Vector3::z(), small).unwrap(),
    ];
    let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
    let c_r = 0.5 * 0.001 / l;
    let k = mu * 0.02 / l;
    let c_m = mu * c8 * k / ((mu * c8).powi(2) + k * k).sqrt();
    assert!(c_r < c_m);
    assert!(close(rep.epsilon_l1, c_r, 1e-9));
    assert!(close(
        rep.epsilon_linf.unwrap(),
        2.0 * c_r / (1.0 + c_r * c_r).sqrt(),
        1e-9
    ));
}

#[test]
fn point_pinch_at_the_com_is_degenerate_with_rank_3() {
    // Hard fingers at the COM transmit no moment: the wrenches span a 3-D affine subspace.
    let contacts = [
        Contact::new(Point3::origin(), Vector3::z(), point(0.5)).unwrap(),
        Contact::new(Point3::origin(), -Vector3::z(), point(0.5)).unwrap(),
    ];
    let rep = grasp_quality(&contacts, Point3::origin(), &QualityOptions::default()).unwrap();
    assert_eq!(rep.status, QualityStatus::Degenerate { rank: 3 });
    assert_eq!(rep.epsilon_l1, 0.0);
    assert_eq!(rep.volume_l1.unwrap(), 0.0);
}

#[test]
fn contacts_pushing_only_upward_are_not_force_closure() {
    // Four contacts on the lower cap (z = -0.8 R): every force has f_z >= 0.8 - 0.3 * 0.6 > 0,
    // so no downward force can be resisted.
    let contacts: Vec<Contact> = (0..4)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64;
            on_sphere(Vector3::new(0.6 * a.cos(), 0.6 * a.sin(), -0.8), point(0.3))
        })
        .collect();
    let rep = grasp_quality(&contacts, Point3::origin(), &QualityOptions::default()).unwrap();
    assert_eq!(rep.status, QualityStatus::NotForceClosure);
    assert_eq!(rep.epsilon_l1, 0.0);
    assert_eq!(rep.epsilon_linf.unwrap(), 0.0);
    assert!(rep.signed_distance_l1.unwrap() < 0.0);
}

/// The L1 epsilon equals the least brute-force facet offset of the primitive wrenches, and the
/// L-infinity epsilon equals that of the explicit Minkowski sum (all `(k + 1)^n` sums).
#[test]
fn epsilons_match_explicit_wrench_sets() {
    let cases: Vec<(Vec<Contact>, usize)> = vec![
        (equator3(point(0.5)), 4),
        (tetra_plus_one(point(0.4))[..4].to_vec(), 3),
        (
            equator3(ContactModel::Soft {
                mu: 0.6,
                e_n: 0.005,
            }),
            3,
        ),
    ];
    for (contacts, k) in cases {
        let opts = QualityOptions {
            cone_edges: k,
            ..Default::default()
        };
        let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
        assert_eq!(rep.status, QualityStatus::ForceClosure);
        let prim = primitive_wrenches(&contacts, Point3::origin(), k, None).unwrap();
        let pts: Vec<Pt> = prim.wrenches.iter().map(|w| w.to_vec()).collect();
        if pts.len() <= 12 {
            let brute = brute_force_min_offset(&pts, 1e-12);
            assert!(
                close(rep.epsilon_l1, brute, 1e-9),
                "{} vs {brute}",
                rep.epsilon_l1
            );
        }
        let mut sums: Vec<[f64; 6]> = vec![[0.0; 6]];
        for i in 0..prim.num_contacts() {
            let mut next = Vec::new();
            for s in &sums {
                next.push(*s);
                for w in prim.contact(i) {
                    next.push(std::array::from_fn(|j| s[j] + w[j]));
                }
            }
            sums = next;
        }
        let h = ConvexHull::new(&sums).unwrap();
        let explicit = h.min_offset_facet().1;
        assert!(rep.linf_exact);
        assert!(
            close(rep.epsilon_linf.unwrap(), explicit, 1e-8),
            "{} vs {explicit}",
            rep.epsilon_linf.unwrap()
        );
        assert!(rep.epsilon_linf_upper.unwrap() >= rep.epsilon_linf.unwrap() - 1e-12);
        assert!(close(rep.epsilon_linf_upper.unwrap(), explicit, 1e-8));
    }
}

fn mixed_grasp() -> Vec<Contact> {
    let mut c = tetra_plus_one(point(0.5));
    c[1].model = ContactModel::Soft {
        mu: 0.4,
        e_n: 0.003,
    };
    c[3].model = ContactModel::Patch {
        mu: 0.4,
        e_n: 0.003,
        a: 0.004,
        rolling_factor: 0.8,
    };
    c
}

#[test]
fn quality_is_invariant_to_contact_order() {
    let contacts = mixed_grasp();
    let opts = QualityOptions::default();
    let a = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..3 {
        let mut shuffled = contacts.clone();
        shuffled.shuffle(&mut rng);
        let b = grasp_quality(&shuffled, Point3::origin(), &opts).unwrap();
        assert!(close(a.epsilon_l1, b.epsilon_l1, 1e-9));
        assert!(close(
            a.epsilon_linf.unwrap(),
            b.epsilon_linf.unwrap(),
            1e-9
        ));
        assert!(close(a.volume_l1.unwrap(), b.volume_l1.unwrap(), 1e-9));
        assert_eq!(a.primitive_wrenches, b.primitive_wrenches);
    }
}

fn moved(c: &Contact, rot: &Rotation3<f64>, t: &Vector3<f64>) -> Contact {
    let f = &c.frame;
    Contact {
        position: rot * c.position + t,
        frame: ContactFrame {
            t: Unit::new_unchecked(rot * f.t.into_inner()),
            tau: Unit::new_unchecked(rot * f.tau.into_inner()),
            n: Unit::new_unchecked(rot * f.n.into_inner()),
        },
        model: c.model,
    }
}

#[test]
fn quality_is_invariant_under_rigid_motion_of_the_grasp() {
    let contacts = mixed_grasp();
    let com = Point3::new(0.003, -0.002, 0.001);
    let opts = QualityOptions::default();
    let a = grasp_quality(&contacts, com, &opts).unwrap();
    assert_eq!(a.status, QualityStatus::ForceClosure);
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(0.3, -1.0, 0.5)), 1.1);
    let t = Vector3::new(0.2, -0.5, 0.9);
    let m: Vec<Contact> = contacts.iter().map(|c| moved(c, &rot, &t)).collect();
    let b = grasp_quality(&m, rot * com + t, &opts).unwrap();
    assert!(close(a.length_scale_m, b.length_scale_m, 1e-12));
    assert!(
        close(a.epsilon_l1, b.epsilon_l1, 1e-9),
        "{} {}",
        a.epsilon_l1,
        b.epsilon_l1
    );
    assert!(close(
        a.epsilon_linf.unwrap(),
        b.epsilon_linf.unwrap(),
        1e-9
    ));
    assert!(close(a.volume_l1.unwrap(), b.volume_l1.unwrap(), 1e-8));
}

#[test]
fn quality_is_invariant_to_object_scale_with_the_default_length_scale() {
    // Point contacts have no length parameters: scaling the grasp by s scales moments and the
    // default length scale alike.
    let contacts = tetra_plus_one(point(0.5));
    let opts = QualityOptions::default();
    let a = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
    let big: Vec<Contact> = contacts
        .iter()
        .map(|c| Contact {
            position: c.position * 7.5,
            ..*c
        })
        .collect();
    let b = grasp_quality(&big, Point3::origin(), &opts).unwrap();
    assert!(close(b.length_scale_m, 7.5 * a.length_scale_m, 1e-12));
    assert!(close(a.epsilon_l1, b.epsilon_l1, 1e-9));
    assert!(close(
        a.epsilon_linf.unwrap(),
        b.epsilon_linf.unwrap(),
        1e-9
    ));
}

#[test]
fn more_friction_never_lowers_epsilon() {
    // The mu-scaled pyramids are nested, so the wrench spaces are too.
    let mut last = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for mu in [0.2, 0.35, 0.5, 0.8] {
        let rep = grasp_quality(
            &tetra_plus_one(point(mu)),
            Point3::origin(),
            &QualityOptions::default(),
        )
        .unwrap();
        assert!(rep.epsilon_l1 >= last.0 - 1e-12 && rep.epsilon_linf.unwrap() >= last.1 - 1e-12);
        last = (rep.epsilon_l1, rep.epsilon_linf.unwrap());
    }
}

#[test]
fn thirteen_contact_grasp_converges_exactly() {
    // The paper's 13-contact configuration size (section 4.4), point contacts spread on a sphere.
    let contacts = spread(13, point(0.4), 17);
    let rep = grasp_quality(&contacts, Point3::origin(), &QualityOptions::default()).unwrap();
    assert_eq!(rep.status, QualityStatus::ForceClosure);
    assert_eq!(rep.primitive_wrenches, 13 * 8);
    assert!(rep.linf_exact);
    assert!(rep.epsilon_l1 <= rep.epsilon_linf.unwrap() + 1e-12);
    assert!(rep.epsilon_linf.unwrap() <= 13.0 * rep.epsilon_l1 + 1e-12);
    assert!((rep.epsilon_linf_upper.unwrap() - rep.epsilon_linf.unwrap()).abs() < 1e-9);
}

/// `n` contacts at roughly even spots on the sphere (Fibonacci lattice, rotated by a seed).
fn spread(n: usize, model: ContactModel, seed: u64) -> Vec<Contact> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rot = Rotation3::from_euler_angles(
        rng.random_range(-3.0..3.0),
        rng.random_range(-1.5..1.5),
        rng.random_range(-3.0..3.0),
    );
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            on_sphere(rot * Vector3::new(r * a.cos(), r * a.sin(), z), model)
        })
        .collect()
}

#[test]
fn bad_input_is_a_typed_error() {
    let c = tetra_plus_one(point(0.5));
    let o = QualityOptions::default();
    assert!(matches!(
        grasp_quality(&[], Point3::origin(), &o),
        Err(QualityError::Input(GraspError::NoContacts))
    ));
    let bad_k = QualityOptions { cone_edges: 2, ..o };
    assert!(matches!(
        grasp_quality(&c, Point3::origin(), &bad_k),
        Err(QualityError::Input(GraspError::InvalidInput { ref field, .. })) if field == "cone_edges"
    ));
    let bad_l = QualityOptions {
        length_scale: Some(-1.0),
        ..o
    };
    assert!(matches!(
        grasp_quality(&c, Point3::origin(), &bad_l),
        Err(QualityError::Input(GraspError::InvalidInput { ref field, .. })) if field == "length_scale"
    ));
    let mut bad_mu = c.clone();
    bad_mu[2].model = point(-0.1);
    assert!(matches!(
        grasp_quality(&bad_mu, Point3::origin(), &o),
        Err(QualityError::Input(GraspError::ContactModel {
            index: 2,
            ..
        }))
    ));
}

#[test]
fn report_serialises_to_json() {
    let rep = grasp_quality(
        &tetra_plus_one(point(0.5)),
        Point3::origin(),
        &QualityOptions::default(),
    )
    .unwrap();
    let v: serde_json::Value = serde_json::to_value(&rep).unwrap();
    assert_eq!(v["status"]["kind"], "force_closure");
    assert!(v["epsilon_l1"].as_f64().unwrap() > 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// L1 GWS inside L-infinity GWS inside n times the L1 GWS, for random grasps; the
    /// L-infinity refinement converges.
    #[test]
    fn l1_epsilon_never_exceeds_linf_epsilon(seed in 0u64..100_000, n in 3usize..9, soft in any::<bool>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let contacts: Vec<Contact> = (0..n)
            .map(|_| {
                let d = Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                let mu = rng.random_range(0.2..0.9);
                let model = if soft {
                    ContactModel::Soft { mu, e_n: 0.004 }
                } else {
                    point(mu)
                };
                on_sphere(d + Vector3::new(1e-3, 0.0, 0.0), model)
            })
            .collect();
        let rep = grasp_quality(&contacts, Point3::origin(), &QualityOptions::default()).unwrap();
        prop_assert!(rep.epsilon_l1 <= rep.epsilon_linf.unwrap() + 1e-12);
        if rep.status == QualityStatus::ForceClosure {
            prop_assert!(rep.linf_exact);
            prop_assert!(rep.epsilon_linf.unwrap() <= n as f64 * rep.epsilon_l1 + 1e-12);
        } else {
            prop_assert!(rep.epsilon_l1 <= 1e-9);
            prop_assert_eq!(rep.epsilon_linf.unwrap(), 0.0);
        }
    }
}

/// Symmetric grasps produce exactly coplanar and repeated wrenches (contacts at cube face
/// centres and edge midpoints, every model, various edge counts): the hull must neither fail
/// nor lose force closure, and the epsilons must keep their order.
#[test]
fn symmetric_cube_grasps_do_not_break_the_hull() {
    let h = 0.03;
    let faces = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ];
    let models = [
        ContactModel::Frictionless,
        point(0.5),
        ContactModel::Soft {
            mu: 0.5,
            e_n: 0.003,
        },
        ContactModel::Patch {
            mu: 0.5,
            e_n: 0.003,
            a: 0.004,
            rolling_factor: 1.0,
        },
    ];
    for model in models {
        for k in [4, 8] {
            // Face centres, plus offset points so torques appear.
            let mut contacts = Vec::new();
            for n in faces {
                contacts.push(Contact::new(Point3::from(n * h), -n, model).unwrap());
                let t = if n.x.abs() > 0.5 {
                    Vector3::y()
                } else {
                    Vector3::x()
                };
                contacts.push(Contact::new(Point3::from(n * h + t * 0.01), -n, model).unwrap());
            }
            let opts = QualityOptions {
                cone_edges: k,
                length_scale: Some(h),
                ..Default::default()
            };
            let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
            assert!(
                rep.epsilon_l1 <= rep.epsilon_linf.unwrap() + 1e-12,
                "{model:?} {k}: {rep:?}"
            );
            if model != ContactModel::Frictionless {
                assert_eq!(rep.status, QualityStatus::ForceClosure, "{model:?} {k}");
                assert!(rep.linf_exact);
            }
        }
    }
}

fn random_model(rng: &mut ChaCha8Rng) -> ContactModel {
    let mu = rng.random_range(0.1..0.9);
    match rng.random_range(0..4) {
        0 => ContactModel::Frictionless,
        1 => point(mu),
        2 => ContactModel::Soft {
            mu,
            e_n: rng.random_range(0.001..0.008),
        },
        _ => ContactModel::Patch {
            mu,
            e_n: rng.random_range(0.001..0.008),
            a: rng.random_range(0.001..0.008),
            rolling_factor: rng.random_range(0.2..1.0),
        },
    }
}

/// `n` random contacts with random models, on the whole sphere or (`cap`) only where `z < 0.2 R`
/// (often not force closure).
fn random_grasp(rng: &mut ChaCha8Rng, n: usize, cap: bool) -> Vec<Contact> {
    (0..n)
        .map(|_| {
            let mut d = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if cap && d.z > 0.2 {
                d.z = -d.z;
            }
            let m = random_model(rng);
            on_sphere(d + Vector3::new(1e-3, 0.0, 0.0), m)
        })
        .collect()
}

/// The fast path (`compute_volume = false`: nearest-facet search, unsplit and split into 2 and
/// 4 direction cells) against the full hull, on seeded random grasps of 2 to 13 contacts with
/// mixed models: same status always, same epsilon_l1 (1e-9 relative) under force closure,
/// epsilon_l1 <= 0 (to the tolerance) otherwise.
#[test]
fn fast_epsilon_equals_full_hull_epsilon_on_random_grasps() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let full_opts = QualityOptions {
        compute_linf: false,
        ..Default::default()
    };
    let (mut closure, mut open) = (0, 0);
    for case in 0..60 {
        let n = rng.random_range(2..14);
        let contacts = random_grasp(&mut rng, n, case % 3 == 2);
        let full = grasp_quality(&contacts, Point3::origin(), &full_opts).unwrap();
        for split in 0..3 {
            let fast_opts = QualityOptions {
                compute_volume: false,
                epsilon_split: Some(split),
                ..full_opts
            };
            let fast = grasp_quality(&contacts, Point3::origin(), &fast_opts).unwrap();
            let case = format!("{case} split {split}");
            if !matches!(full.status, QualityStatus::Degenerate { .. }) {
                assert_eq!(fast.l1_cells, 1 << split, "case {case}");
            }
            assert_eq!(fast.status, full.status, "case {case}");
            assert!(
                fast.volume_l1.is_none()
                    == !matches!(fast.status, QualityStatus::Degenerate { .. })
            );
            match full.status {
                QualityStatus::ForceClosure => {
                    closure += 1;
                    assert!(
                        close(fast.epsilon_l1, full.epsilon_l1, 1e-9),
                        "case {case}: {} vs {}",
                        fast.epsilon_l1,
                        full.epsilon_l1
                    );
                    assert!(fast.l1_inner_facets > 0);
                }
                QualityStatus::NotForceClosure => {
                    open += 1;
                    assert_eq!(fast.epsilon_l1, 0.0, "case {case}");
                    assert_eq!(full.epsilon_l1, 0.0);
                    let (a, b) = (
                        fast.signed_distance_l1.unwrap(),
                        full.signed_distance_l1.unwrap(),
                    );
                    assert!(a <= 0.0 && (a - b).abs() < 1e-12, "case {case}: {a} vs {b}");
                }
                QualityStatus::Degenerate { .. } => {
                    assert_eq!(fast.epsilon_l1, 0.0);
                }
                QualityStatus::OutOfRange { .. } => panic!("case {case}: out of range"),
            }
        }
    }
    assert!(
        closure >= 30 && open >= 30,
        "{closure} closure, {open} open"
    );
}

/// The absolute tolerance of the L1 hull of a grasp's primitive wrenches (8-edge cones).
fn hull_tolerance(contacts: &[Contact]) -> f64 {
    let prim = primitive_wrenches(contacts, Point3::origin(), 8, None).unwrap();
    ConvexHull::new(&prim.wrenches).unwrap().tolerance()
}

/// The nearest-facet search (the expanding polytope of `orchard_hull::nearest_facet`, whole
/// and split into 2 and 4 direction cells) gives the full hull's epsilon_l1 for every contact
/// model, the patch's four-fold product wrench sets included (also with a rolling square a
/// thousandth of the patch, whose four corners nearly coincide): the benchmark's lattice of 13
/// contacts, random
/// grasps of 3 to 13 contacts anywhere on a citrus, within 120 degrees of one side (often not
/// force closure) and within 60 degrees (rarely), and a pinch at the centre of mass
/// (degenerate for point contacts). Same status always; under force closure the same
/// epsilon_l1 to 1e-9 relative (or to the hull's absolute tolerance, which both paths are
/// exact to, for an epsilon as small as the little rolling's pinch: 5e-6 N per N), and
/// otherwise 0 with the same signed distance.
#[test]
fn nearest_facet_epsilon_equals_the_full_hull_epsilon_for_every_contact_model() {
    // The benchmark's three models, and two more patches.
    let [point_model, soft_model, patch_model] = benchmark_models();
    let models = [
        point_model,
        soft_model,
        patch_model,
        (
            "patch, low friction",
            ContactModel::Patch {
                mu: 0.15,
                e_n: 0.002,
                a: 0.008,
                rolling_factor: 0.5,
            },
        ),
        (
            "patch, little rolling",
            ContactModel::Patch {
                mu: 0.4,
                e_n: 0.004,
                a: 0.005,
                rolling_factor: 1e-3,
            },
        ),
    ];
    let full_opts = QualityOptions {
        compute_linf: false,
        ..Default::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    for (name, model) in models {
        let mut grasps = vec![
            spread(13, model, 1),
            spread(13, model, 2),
            vec![
                Contact::new(Point3::origin(), Vector3::z(), model).unwrap(),
                Contact::new(Point3::origin(), -Vector3::z(), model).unwrap(),
            ],
        ];
        for polar in [180f64, 120.0, 60.0] {
            for _ in 0..4 {
                let n = rng.random_range(3..=13);
                grasps.push(citrus_grasp(&mut rng, n, polar.to_radians(), model));
            }
        }
        let (mut closure, mut open) = (0, 0);
        for (g, contacts) in grasps.iter().enumerate() {
            let full = grasp_quality(contacts, Point3::origin(), &full_opts).unwrap();
            for split in 0..3 {
                let fast_opts = QualityOptions {
                    compute_volume: false,
                    epsilon_split: Some(split),
                    ..full_opts
                };
                let fast = grasp_quality(contacts, Point3::origin(), &fast_opts).unwrap();
                let what = format!("{name}, grasp {g}, split {split}");
                assert_eq!(fast.status, full.status, "{what}");
                match full.status {
                    QualityStatus::ForceClosure => {
                        // Exact to the hull tolerance (absolute): 1e-9 relative unless the
                        // epsilon is within a few thousand tolerances of 0.
                        let tol = hull_tolerance(contacts);
                        assert!(
                            close(fast.epsilon_l1, full.epsilon_l1, 1e-9)
                                || (fast.epsilon_l1 - full.epsilon_l1).abs() <= tol,
                            "{what}: {} vs {} (tolerance {tol:e})",
                            fast.epsilon_l1,
                            full.epsilon_l1
                        );
                        closure += 1;
                    }
                    QualityStatus::NotForceClosure => {
                        assert_eq!(fast.epsilon_l1, 0.0, "{what}");
                        // The same distance program on both paths (None: not solved to full
                        // accuracy, as for the nearly coinciding rolling corners).
                        match (fast.signed_distance_l1, full.signed_distance_l1) {
                            (Some(a), Some(b)) => {
                                assert!(a <= 0.0 && (a - b).abs() < 1e-12, "{what}: {a} vs {b}")
                            }
                            (a, b) => assert_eq!(a, b, "{what}"),
                        }
                        open += 1;
                    }
                    QualityStatus::Degenerate { .. } => assert_eq!(fast.epsilon_l1, 0.0),
                    QualityStatus::OutOfRange { .. } => panic!("{what}: out of range"),
                }
            }
        }
        assert!(
            closure >= 15 && open >= 6,
            "{name}: {closure} closure, {open} open"
        );
    }
}

/// Both paths seed the L-infinity refinement (full hull or partial hull): the exact
/// L-infinity epsilon must not depend on which.
#[test]
fn linf_epsilon_does_not_depend_on_the_l1_path() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for _ in 0..12 {
        let contacts = random_grasp(&mut rng, 6, false);
        let a = grasp_quality(&contacts, Point3::origin(), &QualityOptions::default()).unwrap();
        let b = grasp_quality(
            &contacts,
            Point3::origin(),
            &QualityOptions {
                compute_volume: false,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(a.status, b.status);
        if a.status == QualityStatus::ForceClosure && a.linf_exact && b.linf_exact {
            checked += 1;
            assert!(
                close(a.epsilon_linf.unwrap(), b.epsilon_linf.unwrap(), 1e-8),
                "{} vs {}",
                a.epsilon_linf.unwrap(),
                b.epsilon_linf.unwrap()
            );
        }
    }
    assert!(checked >= 3);
}

/// The fast epsilon is a minimum of the L1 support function over unit directions: no random
/// direction may give a smaller support value (independent check of the certificate), and
/// small sets match the brute-force least facet offset.
#[test]
fn fast_epsilon_is_below_every_support_value_and_matches_brute_force() {
    let opts = QualityOptions {
        compute_volume: false,
        compute_linf: false,
        ..Default::default()
    };
    let contacts = spread(13, point(0.4), 3);
    let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
    assert_eq!(rep.status, QualityStatus::ForceClosure);
    let prim = primitive_wrenches(&contacts, Point3::origin(), 8, None).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..2000 {
        let u: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        let h = prim
            .wrenches
            .iter()
            .map(|w| (0..6).map(|k| u[k] * w[k]).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max)
            / norm;
        assert!(h >= rep.epsilon_l1 - 1e-12, "{h} < {}", rep.epsilon_l1);
    }
    for (contacts, k) in [(equator3(point(0.5)), 4), (tetra_plus_one(point(0.4)), 3)] {
        let opts = QualityOptions {
            cone_edges: k,
            ..opts
        };
        let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
        let prim = primitive_wrenches(&contacts, Point3::origin(), k, None).unwrap();
        let pts: Vec<Pt> = prim.wrenches.iter().map(|w| w.to_vec()).collect();
        let brute = brute_force_min_offset(&pts, 1e-12);
        assert!(
            close(rep.epsilon_l1, brute, 1e-9),
            "{} vs {brute}",
            rep.epsilon_l1
        );
    }
}

#[test]
fn fast_path_reports_degenerate_and_not_force_closure_grasps() {
    let opts = QualityOptions {
        compute_volume: false,
        ..Default::default()
    };
    let pinch = [
        Contact::new(Point3::origin(), Vector3::z(), point(0.5)).unwrap(),
        Contact::new(Point3::origin(), -Vector3::z(), point(0.5)).unwrap(),
    ];
    let rep = grasp_quality(&pinch, Point3::origin(), &opts).unwrap();
    assert_eq!(rep.status, QualityStatus::Degenerate { rank: 3 });
    assert_eq!(rep.volume_l1.unwrap(), 0.0);
    let upward: Vec<Contact> = (0..4)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64;
            on_sphere(Vector3::new(0.6 * a.cos(), 0.6 * a.sin(), -0.8), point(0.3))
        })
        .collect();
    let rep = grasp_quality(&upward, Point3::origin(), &opts).unwrap();
    assert_eq!(rep.status, QualityStatus::NotForceClosure);
    assert_eq!(rep.epsilon_l1, 0.0);
    assert_eq!(rep.epsilon_linf.unwrap(), 0.0);
    assert!(rep.volume_l1.is_none());
}

/// The L-infinity refinement split into 2 and 4 direction cells (far points shadowing the
/// rest, cells in parallel) gives the unsplit result: same exact epsilon, or overlapping proven
/// brackets when a refinement was capped.
#[test]
fn split_linf_epsilon_equals_the_unsplit_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut exact_pairs = 0;
    for case in 0..10 {
        let n = rng.random_range(4..10);
        let contacts = random_grasp(&mut rng, n, case % 2 == 1);
        let with = |split| QualityOptions {
            epsilon_split: Some(split),
            ..Default::default()
        };
        let one = grasp_quality(&contacts, Point3::origin(), &with(0)).unwrap();
        for split in [1, 2] {
            let many = grasp_quality(&contacts, Point3::origin(), &with(split)).unwrap();
            assert_eq!(one.status, many.status, "case {case} split {split}");
            if one.status != QualityStatus::ForceClosure {
                continue;
            }
            if one.linf_exact && many.linf_exact {
                exact_pairs += 1;
                assert!(
                    close(one.epsilon_linf.unwrap(), many.epsilon_linf.unwrap(), 1e-8),
                    "case {case} split {split}: {} vs {}",
                    one.epsilon_linf.unwrap(),
                    many.epsilon_linf.unwrap()
                );
            } else {
                assert!(
                    one.epsilon_linf.unwrap() <= many.epsilon_linf_upper.unwrap() + 1e-9
                        && many.epsilon_linf.unwrap() <= one.epsilon_linf_upper.unwrap() + 1e-9,
                    "case {case} split {split}: brackets do not overlap"
                );
            }
            // The L1 results come from the same full hull either way.
            assert_eq!(one.epsilon_l1, many.epsilon_l1);
        }
    }
    assert!(exact_pairs >= 6, "{exact_pairs} exact pairs");
}

fn upward_grasp() -> Vec<Contact> {
    (0..4)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 + 0.3;
            on_sphere(Vector3::new(0.6 * a.cos(), 0.6 * a.sin(), -0.8), point(0.3))
        })
        .collect()
}

/// Every quality path: full hull (volume and L-infinity), fast and split L1 searches, and the
/// fast search seeding the L-infinity refinement.
fn every_path() -> Vec<(&'static str, QualityOptions)> {
    let base = QualityOptions::default();
    vec![
        ("full", base),
        (
            "fast",
            QualityOptions {
                compute_volume: false,
                compute_linf: false,
                epsilon_split: Some(0),
                ..base
            },
        ),
        (
            "split",
            QualityOptions {
                compute_volume: false,
                compute_linf: false,
                epsilon_split: Some(2),
                ..base
            },
        ),
        (
            "fast+linf",
            QualityOptions {
                compute_volume: false,
                ..base
            },
        ),
    ]
}

#[test]
fn epsilons_are_zero_and_the_signed_distance_is_path_independent_without_closure() {
    let contacts = upward_grasp();
    let prim = primitive_wrenches(&contacts, Point3::origin(), 8, None).unwrap();
    let mut signed = Vec::new();
    for (name, opts) in every_path() {
        let rep = grasp_quality(&contacts, Point3::origin(), &opts).unwrap();
        assert_eq!(rep.status, QualityStatus::NotForceClosure, "{name}");
        assert_eq!(rep.epsilon_l1, 0.0, "{name}");
        assert!(rep.epsilon_linf.is_none_or(|e| e == 0.0), "{name}");
        signed.push(rep.signed_distance_l1.unwrap());
    }
    for s in &signed {
        assert!((s - signed[0]).abs() < 1e-12, "{signed:?}");
    }
    // Bounds independent of the distance program: every violated facet hyperplane of the full
    // hull is at least as far as its violation, and every primitive wrench at least as far
    // as the distance.
    let pts: Vec<Vec<f64>> = prim.wrenches.iter().map(|w| w.to_vec()).collect();
    let hull = ConvexHull::new(&pts).unwrap();
    let violation = -hull.min_offset_facet().1;
    let nearest_point = prim
        .wrenches
        .iter()
        .map(|w| w.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(f64::INFINITY, f64::min);
    let d = -signed[0];
    assert!(
        violation > 0.0 && d >= violation - 1e-9,
        "{d} vs {violation}"
    );
    assert!(d <= nearest_point + 1e-9);
}

#[test]
fn signed_distance_of_wrenches_beyond_a_plane_is_minus_the_plane_distance() {
    // Points d e1 +- a e_k and (d + 1) e1 +- a e_k (k = 2..6): all on the far side of the
    // plane x1 = d, whose foot d e1 is their centroid's projection and in the set.
    let (d, a) = (0.37, 0.8);
    let mut near = Vec::new();
    let mut far = Vec::new();
    for k in 1..6 {
        for s in [a, -a] {
            let mut w = [0.0; 6];
            w[0] = d;
            w[k] = s;
            near.push(w);
            w[0] = d + 1.0;
            far.push(w);
        }
    }
    let one_contact = |wrenches: Vec<[f64; 6]>| PrimitiveWrenches {
        offsets: vec![0, wrenches.len()],
        wrenches,
        length_scale: 1.0,
    };
    let slab = one_contact([near.clone(), far].concat());
    let plane = one_contact(near);
    for (name, opts) in every_path() {
        let rep = quality_of_wrenches(&slab, &opts).unwrap();
        assert_eq!(rep.status, QualityStatus::NotForceClosure, "{name}");
        assert!(
            (rep.signed_distance_l1.unwrap() + d).abs() < 1e-7,
            "{name}: {rep:?}"
        );
        let rep = quality_of_wrenches(&plane, &opts).unwrap();
        assert_eq!(rep.status, QualityStatus::Degenerate { rank: 5 }, "{name}");
        assert!((rep.signed_distance_l1.unwrap() + d).abs() < 1e-7, "{name}");
        assert_eq!(rep.epsilon_l1, 0.0);
    }
}

/// The distance from the origin to the convex hull of `pts` by enumerating every subset:
/// the nearest point is the projection of the origin onto the affine hull of some subset,
/// with non-negative affine weights; the least such projection over all subsets is it.
fn brute_force_distance(pts: &[[f64; 6]]) -> f64 {
    let n = pts.len();
    let mut best = f64::INFINITY;
    for mask in 1u32..(1 << n) {
        let idx: Vec<usize> = (0..n).filter(|&i| mask & (1 << i) != 0).collect();
        let k = idx.len();
        if k > 7 {
            continue;
        }
        // KKT of min ||sum l_i p_i||^2 s.t. sum l_i = 1: [2 P^T P, 1; 1^T, 0].
        let mut m = nalgebra::DMatrix::zeros(k + 1, k + 1);
        let mut rhs = nalgebra::DVector::zeros(k + 1);
        for (a, &i) in idx.iter().enumerate() {
            for (b, &j) in idx.iter().enumerate() {
                m[(a, b)] = 2.0 * (0..6).map(|c| pts[i][c] * pts[j][c]).sum::<f64>();
            }
            m[(a, k)] = 1.0;
            m[(k, a)] = 1.0;
        }
        rhs[k] = 1.0;
        let Some(sol) = m.lu().solve(&rhs) else {
            continue;
        };
        if (0..k).any(|a| sol[a] < -1e-12) {
            continue;
        }
        let mut p = [0.0; 6];
        for (a, &i) in idx.iter().enumerate() {
            for c in 0..6 {
                p[c] += sol[a] * pts[i][c];
            }
        }
        best = best.min(p.iter().map(|x| x * x).sum::<f64>().sqrt());
    }
    best
}

#[test]
fn distance_to_the_l1_set_matches_brute_force_on_random_point_sets() {
    let mut rng = ChaCha8Rng::seed_from_u64(1234);
    let mut outside = 0;
    for _ in 0..40 {
        let shift: Vec<f64> = (0..6).map(|_| rng.random_range(-1.5..1.5)).collect();
        let wrenches: Vec<[f64; 6]> = (0..9)
            .map(|_| std::array::from_fn(|c| shift[c] + rng.random_range(-1.0..1.0)))
            .collect();
        let expected = brute_force_distance(&wrenches);
        let prim = PrimitiveWrenches {
            offsets: vec![0, wrenches.len()],
            wrenches,
            length_scale: 1.0,
        };
        let d = distance_to_l1_set(&prim).unwrap();
        assert!((d - expected).abs() < 1e-7, "{d} vs {expected}");
        let rep = quality_of_wrenches(&prim, &QualityOptions::default()).unwrap();
        match rep.status {
            QualityStatus::ForceClosure => {
                assert!(expected < 1e-9);
                assert_eq!(rep.signed_distance_l1, Some(rep.epsilon_l1));
            }
            _ => {
                assert!((rep.signed_distance_l1.unwrap() + expected).abs() < 1e-7);
                outside += 1;
            }
        }
    }
    assert!(outside >= 20, "{outside}");
}

/// The soft pinch of examples/grasps/antipodal_pinch_2f.json (26 mm fruit, patch radius 0.7 mm).
fn tomato_pinch(mu: f64) -> Vec<Contact> {
    let model = ContactModel::Soft {
        mu,
        e_n: 3.0 * std::f64::consts::PI / 16.0 * 0.0007,
    };
    vec![
        Contact::new(Point3::new(0.013, 0.0, 0.0), -Vector3::x(), model).unwrap(),
        Contact::new(Point3::new(-0.013, 0.0, 0.0), Vector3::x(), model).unwrap(),
    ]
}

#[test]
fn absurd_friction_is_out_of_range_not_a_zero_epsilon_for_a_closed_grasp() {
    // mu = 1e10 makes the primitive wrenches 1e10 N per N wide while the squeeze direction
    // resists only 1 N per N: the hull tolerance cannot resolve it. The grasp closes (exact
    // test), so the quality must not say otherwise.
    let opts = orchard_grasp::ForceClosureOptions::default();
    let fc = orchard_grasp::force_closure(&tomato_pinch(1e10), Point3::origin(), &opts).unwrap();
    assert!(fc.is_force_closure());
    for (name, q) in every_path() {
        let rep = grasp_quality(&tomato_pinch(1e10), Point3::origin(), &q).unwrap();
        assert!(
            matches!(
                rep.status,
                QualityStatus::OutOfRange { .. } | QualityStatus::ForceClosure
            ),
            "{name}: {:?}",
            rep.status
        );
        let plausible = grasp_quality(&tomato_pinch(0.4), Point3::origin(), &q).unwrap();
        assert_eq!(plausible.status, QualityStatus::ForceClosure, "{name}");
    }
}

#[test]
fn huge_capacities_are_out_of_range_or_rejected_by_name_never_a_hull_failure() {
    let four = |model: ContactModel| -> Vec<Contact> {
        [
            Vector3::new(-1.0, 0.0, 0.1),
            Vector3::new(0.8, 0.5, 0.0),
            Vector3::new(0.9, 0.0, -0.2),
            Vector3::new(0.8, -0.5, 0.1),
        ]
        .into_iter()
        .map(|d| on_sphere(d, model))
        .collect()
    };
    let rep = grasp_quality(
        &four(ContactModel::Soft { mu: 0.4, e_n: 1e8 }),
        Point3::origin(),
        &QualityOptions::default(),
    )
    .unwrap();
    // The robust hull (orchard-hull) may now build this set: force closure with a finite
    // positive epsilon is then the answer; otherwise the tolerance says it is out of range.
    match rep.status {
        QualityStatus::OutOfRange { .. } => assert_eq!(rep.epsilon_l1, 0.0),
        QualityStatus::ForceClosure => {
            assert!(
                rep.epsilon_l1.is_finite() && rep.epsilon_l1 > 0.0,
                "{rep:?}"
            )
        }
        ref s => panic!("{s:?}"),
    }
    for (model, name) in [
        (
            ContactModel::Soft {
                mu: 0.4,
                e_n: 1e308,
            },
            "torsional_friction",
        ),
        (
            ContactModel::Patch {
                mu: 0.4,
                e_n: 0.002,
                a: 1e308,
                rolling_factor: 0.8,
            },
            "patch_radius",
        ),
    ] {
        let err =
            grasp_quality(&four(model), Point3::origin(), &QualityOptions::default()).unwrap_err();
        let located = matches!(
            &err,
            QualityError::Input(GraspError::ContactModel {
                index: 0,
                source: orchard_contact::ContactError::Invalid { field, .. },
            }) if field == name
        );
        assert!(located, "{err:?}");
    }
}

/// A full hull beyond `volume_max_facets` is abandoned, not an error: the volume is `None`
/// with the typed reason, and the epsilons (from the nearest-facet search) equal those of the
/// uncapped full hull, the other path.
#[test]
fn a_volume_hull_beyond_its_facet_cap_leaves_the_volume_uncomputed_and_the_epsilons_exact() {
    let soft = ContactModel::Soft {
        mu: 0.4,
        e_n: 0.004,
    };
    let contacts = spread(13, soft, 7);
    let full = grasp_quality(&contacts, Point3::origin(), &QualityOptions::default()).unwrap();
    assert_eq!(full.status, QualityStatus::ForceClosure);
    assert!(full.hull_facets > 200, "{}", full.hull_facets);
    assert!(full.volume_not_computed.is_none());
    let capped = QualityOptions {
        volume_max_facets: Some(200),
        ..QualityOptions::default()
    };
    let r = grasp_quality(&contacts, Point3::origin(), &capped).unwrap();
    assert_eq!(r.status, QualityStatus::ForceClosure);
    assert_eq!(r.volume_l1, None);
    assert_eq!(r.hull_facets, 0);
    assert_eq!(
        r.volume_not_computed,
        Some(NotComputed::FacetLimit {
            limit: 200,
            primitive_wrenches: 13 * 10
        })
    );
    let why = r.volume_not_computed.as_ref().unwrap().to_string();
    assert!(
        why.contains("130 primitive wrenches") && why.contains("200 facets"),
        "{why}"
    );
    let (a, b) = (r.epsilon_l1, full.epsilon_l1);
    assert!(close(a, b, 1e-9), "{a} vs {b}");
    let (a, b) = (r.epsilon_linf.unwrap(), full.epsilon_linf.unwrap());
    assert!(r.linf_exact && full.linf_exact);
    assert!(close(a, b, 1e-8), "{a} vs {b}");
}
