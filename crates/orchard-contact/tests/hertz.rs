//! Hertz contact against independent truths: quadrature of the pressure, Boussinesq
//! displacements, two formulas for the same quantity, unit systems, limits.

use std::f64::consts::PI;

use orchard_contact::hertz::{
    contact_stiffness, patch_model_from_hertz, HertzBody, HertzError, HertzPair, HertzPatch,
    Surface,
};
use orchard_contact::material::{ElasticConstants, MaterialLibrary};
use orchard_contact::ContactModel;
use proptest::prelude::*;

fn resin() -> ElasticConstants {
    ElasticConstants::from_mpa(1404.70, 0.30).unwrap()
}
fn peel() -> ElasticConstants {
    ElasticConstants::from_mpa(9.84, 0.47).unwrap()
}

/// Fingertip pad (R1 = 10 mm, docs/paper-notes.md) on a 79 mm navel orange (R2 = 39.5 mm), SI.
fn citrus_pair() -> HertzPair {
    HertzPair::spheres(0.010, resin(), 0.0395, peel()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Composite Simpson weights on [0, 1] with `n` (even) intervals.
fn simpson(n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            (i as f64 / n as f64, w / (3.0 * n as f64))
        })
        .collect()
}

/// `∫∫ f(x, y) p(x, y) dA` over the patch by 2-D quadrature of `HertzPatch::pressure_at`
/// (elliptic polar coordinates, `rho = sin u` to remove the square-root edge).
fn integrate(patch: &HertzPatch, f: impl Fn(f64, f64) -> f64) -> f64 {
    let (ax, ay) = (patch.semi_axis_x_m, patch.semi_axis_y_m);
    let nphi = 256;
    let mut total = 0.0;
    for (s, w) in simpson(200) {
        let u = s * PI / 2.0;
        let (rho, drho) = (u.sin(), u.cos() * PI / 2.0);
        for j in 0..nphi {
            let phi = 2.0 * PI * j as f64 / nphi as f64;
            let (x, y) = (ax * rho * phi.cos(), ay * rho * phi.sin());
            let da = ax * ay * rho * drho * w * 2.0 * PI / nphi as f64;
            total += f(x, y) * patch.pressure_at(x, y) * da;
        }
    }
    total
}

/// Surface approach `u1 + u2` at `(px, py)` from the patch's pressure, by Boussinesq's point-load
/// solution `u = p dA / (pi E* s)` integrated in polar coordinates about the point.
fn boussinesq_approach(patch: &HertzPatch, px: f64, py: f64) -> f64 {
    let (ax, ay) = (patch.semi_axis_x_m, patch.semi_axis_y_m);
    let nphi = 512;
    let mut total = 0.0;
    for j in 0..nphi {
        let phi = 2.0 * PI * (j as f64 + 0.5) / nphi as f64;
        let (c, s) = (phi.cos(), phi.sin());
        let alpha = c * c / (ax * ax) + s * s / (ay * ay);
        let beta = px * c / (ax * ax) + py * s / (ay * ay);
        let gamma = px * px / (ax * ax) + py * py / (ay * ay) - 1.0;
        let rho_max = (-beta + (beta * beta - alpha * gamma).sqrt()) / alpha;
        // rho = rho_max (1 - t²): the square root at the edge becomes linear in t.
        let mut ray = 0.0;
        for (t, w) in simpson(200) {
            let rho = rho_max * (1.0 - t * t);
            let p = patch.pressure_at(px + rho * c, py + rho * s);
            ray += p * 2.0 * rho_max * t * w;
        }
        total += ray * 2.0 * PI / nphi as f64;
    }
    total / (PI * patch.e_star_pa)
}

#[test]
fn pressure_integrates_to_force_circle() {
    let patch = citrus_pair().at_force(2.0).unwrap();
    assert!(rel(integrate(&patch, |_, _| 1.0), 2.0) < 1e-6);
}

#[test]
fn pressure_integrates_to_force_ellipse() {
    // A 10 mm pad on an oblate fruit: radii 30 mm along x, 45 mm along y.
    let pad = HertzBody {
        surface: Surface::sphere(0.010),
        elastic: resin(),
    };
    let fruit = HertzBody {
        surface: Surface::principal(0.030, 0.045),
        elastic: peel(),
    };
    let patch = HertzPair::new(&pad, &fruit).unwrap().at_force(3.0).unwrap();
    assert!(patch.ellipticity < 0.95);
    assert!(rel(integrate(&patch, |_, _| 1.0), 3.0) < 1e-6);
}

#[test]
fn peak_pressure_two_formulas() {
    // p0 = 3F / (2 pi a²) = (6 F E*² / (pi³ R²))^(1/3) (docs/paper-notes.md erratum 5).
    let pair = citrus_pair();
    for f in [0.1, 1.0, 2.3, 10.0] {
        let p = pair.at_force(f).unwrap();
        let a = p.contact_radius_m;
        let r = 1.0 / (1.0 / 0.010 + 1.0 / 0.0395);
        let e_star = 1.0 / ((1.0 - 0.09) / 1404.70e6 + (1.0 - 0.47 * 0.47) / 9.84e6);
        let closed = (6.0 * f * e_star * e_star / (PI.powi(3) * r * r)).cbrt();
        assert!(rel(p.peak_pressure_pa, 3.0 * f / (2.0 * PI * a * a)) < 1e-12);
        assert!(rel(p.peak_pressure_pa, closed) < 1e-12, "F = {f}");
        assert!(rel(p.e_star_pa, e_star) < 1e-14);
        assert!(rel(p.effective_radius_m, r) < 1e-14);
        assert!(rel(p.mean_pressure_pa, 2.0 / 3.0 * p.peak_pressure_pa) < 1e-14);
    }
}

#[test]
fn printed_eq15_underestimates_peak_pressure_by_2_3x() {
    // The printed eq. (15) evaluated in the paper's units (N, mm, MPa) at r = 0.
    let (r1, r2, f) = (10.0, 39.5, 2.0);
    let pair = HertzPair::spheres(
        r1,
        ElasticConstants::new(1404.70, 0.30).unwrap(),
        r2,
        ElasticConstants::new(9.84, 0.47).unwrap(),
    )
    .unwrap();
    let p = pair.at_force(f).unwrap();
    let r = 1.0 / (1.0 / r1 + 1.0 / r2);
    let printed = (6.0 * f * p.e_star_pa / (r * r)).cbrt() / PI;
    let ratio = p.peak_pressure_pa / printed;
    // The ratio is cbrt(E* in MPa) = cbrt(12.53) = 2.32 (units-dependent: the printed formula
    // is dimensionally wrong).
    assert!((ratio - 2.32).abs() < 0.01, "ratio {ratio}");
    assert!(rel(ratio, p.e_star_pa.cbrt()) < 1e-12);
}

#[test]
fn same_numbers_in_si_and_n_mm_mpa() {
    let si = citrus_pair().at_force(2.0).unwrap();
    let mm = HertzPair::spheres(
        10.0,
        ElasticConstants::new(1404.70, 0.30).unwrap(),
        39.5,
        ElasticConstants::new(9.84, 0.47).unwrap(),
    )
    .unwrap()
    .at_force(2.0)
    .unwrap();
    assert!(rel(mm.contact_radius_m, si.contact_radius_m * 1e3) < 1e-12);
    assert!(rel(mm.indentation_m, si.indentation_m * 1e3) < 1e-12);
    assert!(rel(mm.peak_pressure_pa, si.peak_pressure_pa * 1e-6) < 1e-12);
    assert!(
        rel(
            mm.normal_stiffness_n_per_m,
            si.normal_stiffness_n_per_m * 1e-3
        ) < 1e-12
    );
    assert!(
        rel(
            mm.tangential_stiffness_n_per_m,
            si.tangential_stiffness_n_per_m * 1e-3
        ) < 1e-12
    );
    // N mm/rad vs N m/rad.
    assert!(
        rel(
            mm.torsional_stiffness_nm_per_rad,
            si.torsional_stiffness_nm_per_rad * 1e3
        ) < 1e-12
    );
    assert!(
        rel(
            mm.rolling_stiffness_x_nm_per_rad,
            si.rolling_stiffness_x_nm_per_rad * 1e3
        ) < 1e-12
    );
}

#[test]
fn flat_limit_converges() {
    let flat = HertzPair::spheres(0.010, resin(), f64::INFINITY, peel())
        .unwrap()
        .at_force(2.0)
        .unwrap();
    let flat2 = HertzPair::new(
        &HertzBody {
            surface: Surface::sphere(0.010),
            elastic: resin(),
        },
        &HertzBody {
            surface: Surface::flat(),
            elastic: peel(),
        },
    )
    .unwrap()
    .at_force(2.0)
    .unwrap();
    assert_eq!(flat, flat2);
    assert!(rel(flat.effective_radius_m, 0.010) < 1e-15);
    let mut previous = f64::INFINITY;
    for r2 in [1.0, 10.0, 100.0, 1e4, 1e8] {
        let p = HertzPair::spheres(0.010, resin(), r2, peel())
            .unwrap()
            .at_force(2.0)
            .unwrap();
        let err = rel(p.contact_radius_m, flat.contact_radius_m);
        assert!(err < previous, "R2 = {r2}");
        previous = err;
    }
    assert!(previous < 1e-9);
}

#[test]
fn indentation_is_a_squared_over_r_and_eq13_inverts() {
    let pair = citrus_pair();
    for f in [0.05, 0.5, 5.0] {
        let p = pair.at_force(f).unwrap();
        let (a, r, d) = (p.contact_radius_m, p.effective_radius_m, p.indentation_m);
        assert!(rel(d, a * a / r) < 1e-12);
        // eq. (13): F = (4/3) E* R^(1/2) d^(3/2).
        let f13 = 4.0 / 3.0 * p.e_star_pa * r.sqrt() * d.powf(1.5);
        assert!(rel(f13, f) < 1e-12);
        assert!(rel(pair.force_for_indentation(d).unwrap(), f) < 1e-12);
        let back = pair.at_indentation(d).unwrap();
        assert!(rel(back.contact_radius_m, a) < 1e-12);
    }
}

#[test]
fn normal_stiffness_is_derivative_of_force() {
    let pair = citrus_pair();
    let p = pair.at_force(2.0).unwrap();
    let d = p.indentation_m;
    let h = d * 1e-5;
    let numeric = (pair.force_for_indentation(d + h).unwrap()
        - pair.force_for_indentation(d - h).unwrap())
        / (2.0 * h);
    assert!(rel(p.normal_stiffness_n_per_m, numeric) < 1e-8);
    assert!(
        rel(
            p.normal_stiffness_n_per_m,
            2.0 * p.e_star_pa * p.contact_radius_m
        ) < 1e-12
    );
}

#[test]
fn elliptic_normal_stiffness_is_derivative_of_force() {
    let pair = HertzPair::new(
        &HertzBody {
            surface: Surface::principal(0.012, 0.004),
            elastic: resin(),
        },
        &HertzBody {
            surface: Surface::principal(0.035, 0.050),
            elastic: peel(),
        },
    )
    .unwrap();
    let p = pair.at_force(1.5).unwrap();
    let (d, h) = (p.indentation_m, p.indentation_m * 1e-5);
    let numeric = (pair.force_for_indentation(d + h).unwrap()
        - pair.force_for_indentation(d - h).unwrap())
        / (2.0 * h);
    assert!(rel(p.normal_stiffness_n_per_m, numeric) < 1e-8);
}

#[test]
fn elliptic_reduces_to_circular() {
    let circle = citrus_pair().at_force(2.0).unwrap();
    let body = |rx, ry, e| HertzBody {
        surface: Surface::principal(rx, ry),
        elastic: e,
    };
    let exact = HertzPair::new(&body(0.010, 0.010, resin()), &body(0.0395, 0.0395, peel()))
        .unwrap()
        .at_force(2.0)
        .unwrap();
    assert_eq!(exact.ellipticity, 1.0);
    assert!(rel(exact.contact_radius_m, circle.contact_radius_m) < 1e-14);
    // Nearly equal curvatures: continuous, no cancellation blow-up.
    for eps in [1e-10, 1e-7, 1e-4] {
        let near = HertzPair::new(
            &body(0.010, 0.010 * (1.0 + eps), resin()),
            &body(0.0395, 0.0395, peel()),
        )
        .unwrap()
        .at_force(2.0)
        .unwrap();
        assert!(rel(near.contact_radius_m, circle.contact_radius_m) < 2.0 * eps);
        assert!(rel(near.indentation_m, circle.indentation_m) < 2.0 * eps);
        assert!(rel(near.peak_pressure_pa, circle.peak_pressure_pa) < 2.0 * eps);
        assert!(rel(near.semi_axis_x_m, near.semi_axis_y_m) < eps);
    }
}

#[test]
fn elliptic_solution_satisfies_boussinesq_inside_the_patch() {
    // Independent check of a_x, a_y and d: the elastic approach computed from the pressure by
    // Boussinesq's point-load solution must equal d - A_x x² - A_y y² everywhere inside.
    let pair = HertzPair::new(
        &HertzBody {
            surface: Surface::sphere(0.010),
            elastic: resin(),
        },
        &HertzBody {
            surface: Surface::principal(0.020, f64::INFINITY),
            elastic: peel(),
        },
    )
    .unwrap();
    let p = pair.at_force(2.0).unwrap();
    assert!(p.ellipticity < 0.8, "k = {}", p.ellipticity);
    let (ax, ay) = (p.semi_axis_x_m, p.semi_axis_y_m);
    for (fx, fy) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.6), (0.3, -0.4)] {
        let (x, y) = (fx * ax, fy * ay);
        let expected = p.indentation_m - pair.a_x_per_m * x * x - pair.a_y_per_m * y * y;
        let got = boussinesq_approach(&p, x, y);
        assert!(
            rel(got, expected) < 1e-4,
            "({fx}, {fy}): {got} vs {expected}"
        );
    }
}

#[test]
fn circular_solution_satisfies_boussinesq() {
    let pair = citrus_pair();
    let p = pair.at_force(2.0).unwrap();
    for f in [0.0, 0.7] {
        let x = f * p.contact_radius_m;
        let expected = p.indentation_m - x * x / (2.0 * p.effective_radius_m);
        assert!(rel(boussinesq_approach(&p, x, 0.0), expected) < 1e-4);
    }
}

#[test]
fn torsional_friction_is_mu_times_integral_of_p_r() {
    let mu = 0.4;
    let circle = citrus_pair().at_force(2.0).unwrap();
    let m = mu * integrate(&circle, |x, y| x.hypot(y));
    assert!(rel(circle.torsional_friction_limit(mu), m) < 1e-5);
    let a = circle.contact_radius_m;
    assert!(
        rel(
            circle.torsional_friction_limit(mu),
            3.0 * PI / 16.0 * mu * a * 2.0
        ) < 1e-12
    );
    let ellipse = HertzPair::new(
        &HertzBody {
            surface: Surface::sphere(0.008),
            elastic: resin(),
        },
        &HertzBody {
            surface: Surface::principal(0.020, f64::INFINITY),
            elastic: peel(),
        },
    )
    .unwrap()
    .at_force(2.0)
    .unwrap();
    let m = mu * integrate(&ellipse, |x, y| x.hypot(y));
    assert!(rel(ellipse.torsional_friction_limit(mu), m) < 1e-5);
}

#[test]
fn tangential_torsional_rolling_stiffness_formulas() {
    let p = citrus_pair().at_force(2.0).unwrap();
    let (g1, g2) = (1404.70e6 / 2.6, 9.84e6 / 2.94);
    let g_star = 1.0 / ((2.0 - 0.30) / g1 + (2.0 - 0.47) / g2);
    let a = p.contact_radius_m;
    assert!(rel(p.tangential_stiffness_n_per_m, 8.0 * g_star * a) < 1e-12);
    let g_tor = 1.0 / (1.0 / g1 + 1.0 / g2);
    assert!(
        rel(
            p.torsional_stiffness_nm_per_rad,
            16.0 / 3.0 * g_tor * a.powi(3)
        ) < 1e-12
    );
    // Rolling: F R (shifted Hertz pressure) equals the flat-punch rocking stiffness (4/3) E* a³.
    let fr = p.force_n * p.effective_radius_m;
    assert!(rel(p.rolling_stiffness_x_nm_per_rad, fr) < 1e-12);
    assert!(
        rel(
            p.rolling_stiffness_y_nm_per_rad,
            4.0 / 3.0 * p.e_star_pa * a.powi(3)
        ) < 1e-12
    );
    // Mindlin's partial slip softening: full at q = 0, zero at gross sliding.
    assert_eq!(
        p.tangential_stiffness_under_load(0.0, 0.4),
        p.tangential_stiffness_n_per_m
    );
    let half = p.tangential_stiffness_under_load(0.4, 0.4);
    assert!(rel(half, p.tangential_stiffness_n_per_m * 0.5_f64.cbrt()) < 1e-12);
    assert_eq!(p.tangential_stiffness_under_load(0.8, 0.4), 0.0);
}

#[test]
fn rolling_moment_of_shifted_pressure() {
    // Tilt by theta about y: the pressure shifts by theta / (2 A_x) along x; its moment about
    // the contact point, by quadrature of the shifted pressure, is k_roll_y theta.
    let pair = HertzPair::new(
        &HertzBody {
            surface: Surface::principal(0.010, 0.006),
            elastic: resin(),
        },
        &HertzBody {
            surface: Surface::principal(0.040, 0.030),
            elastic: peel(),
        },
    )
    .unwrap();
    let p = pair.at_force(2.0).unwrap();
    let theta = 1e-3;
    let shift = theta / (2.0 * pair.a_x_per_m);
    let moment = integrate(&p, |x, _| x + shift);
    assert!(rel(moment, p.rolling_stiffness_y_nm_per_rad * theta) < 1e-6);
}

#[test]
fn bruise_check_for_citrus() {
    let lib = MaterialLibrary::builtin();
    let allowable = lib.get("citrus_peel").unwrap().allowable_pressure.unwrap();
    let pair = citrus_pair();
    let light = pair.at_force(0.5).unwrap().bruise_check(allowable).unwrap();
    assert_eq!(light.p0_pa, pair.at_force(0.5).unwrap().peak_pressure_pa);
    let limit = light.allowable_force_n;
    let at = pair.at_force(limit).unwrap();
    assert!(rel(at.peak_pressure_pa, allowable) < 1e-12);
    let below = pair
        .at_force(limit * 0.99)
        .unwrap()
        .bruise_check(allowable)
        .unwrap();
    let above = pair
        .at_force(limit * 1.01)
        .unwrap()
        .bruise_check(allowable)
        .unwrap();
    assert!(!below.bruised && below.margin > 0.0);
    assert!(above.bruised && above.margin < 0.0);
    assert!(rel(above.margin, 1.0 - above.p0_pa / allowable) < 1e-12);
    assert!(matches!(
        at.bruise_check(-1.0),
        Err(HertzError::Invalid { field, .. }) if field == "allowable_pressure"
    ));
}

#[test]
fn pair_from_library_materials() {
    let lib = MaterialLibrary::builtin();
    let (resin_m, peel_m) = (
        lib.get("resin_szuv_w8001p").unwrap(),
        lib.get("citrus_peel").unwrap(),
    );
    let pair = HertzPair::from_materials(
        resin_m,
        Surface::sphere(0.010),
        peel_m,
        Surface::sphere(0.0395),
    )
    .unwrap();
    assert_eq!(pair, citrus_pair());
    let patch = pair.at_force(1.0).unwrap();
    let check = patch.bruise_check_for(peel_m).unwrap();
    assert_eq!(
        check,
        patch
            .bruise_check(peel_m.allowable_pressure.unwrap())
            .unwrap()
    );
    assert!(patch.bruise_check_for(resin_m).is_none());
}

#[test]
fn patch_contact_model_from_hertz() {
    let p = citrus_pair().at_force(2.0).unwrap();
    let mu = MaterialLibrary::builtin()
        .friction("resin_szuv_w8001p", "citrus_peel")
        .unwrap();
    let model = patch_model_from_hertz(&p, mu, 0.8).unwrap();
    let a = p.contact_radius_m;
    match model {
        ContactModel::Patch {
            mu: m,
            e_n,
            a: bound,
            rolling_factor,
        } => {
            assert_eq!(m, 0.4);
            assert!(rel(e_n, 3.0 * PI * a / 16.0) < 1e-12);
            assert!(rel(bound, a) < 1e-12);
            assert_eq!(rolling_factor, 0.8);
        }
        other => panic!("{other:?}"),
    }
    assert!(patch_model_from_hertz(&p, mu, 1.5).is_err());
    let k = contact_stiffness(&p);
    let expected = [
        p.tangential_stiffness_n_per_m,
        p.tangential_stiffness_n_per_m,
        2.0 * p.e_star_pa * a,
        p.force_n * p.effective_radius_m,
        p.force_n * p.effective_radius_m,
        p.torsional_stiffness_nm_per_rad,
    ];
    for i in 0..6 {
        for j in 0..6 {
            if i == j {
                assert!(rel(k[(i, i)], expected[i]) < 1e-12);
            } else {
                assert_eq!(k[(i, j)], 0.0);
            }
        }
    }
}

#[test]
fn invalid_inputs_name_the_field() {
    let field = |r: Result<HertzPair, HertzError>| match r {
        Err(HertzError::Invalid { field, .. }) => field,
        Ok(_) => panic!("accepted"),
    };
    let body = |r: f64, e| HertzBody {
        surface: Surface::sphere(r),
        elastic: e,
    };
    assert_eq!(
        field(HertzPair::new(
            &body(f64::NAN, resin()),
            &body(0.03, peel())
        )),
        "body1.radius_x"
    );
    assert_eq!(
        field(HertzPair::new(&body(0.01, resin()), &body(0.0, peel()))),
        "body2.radius_x"
    );
    // A concave seat of the same radius conforms: no point contact.
    assert_eq!(
        field(HertzPair::new(&body(0.01, resin()), &body(-0.01, peel()))),
        "curvature"
    );
    assert_eq!(
        field(HertzPair::new(
            &body(f64::INFINITY, resin()),
            &body(f64::INFINITY, peel())
        )),
        "curvature"
    );
    let bad = ElasticConstants {
        youngs_modulus: -1.0,
        poisson_ratio: 0.3,
    };
    assert_eq!(
        field(HertzPair::new(&body(0.01, bad), &body(0.03, peel()))),
        "body1.elastic"
    );
    let pair = citrus_pair();
    for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(pair.at_force(f), Err(HertzError::Invalid { field, .. }) if field == "force")
        );
    }
    assert!(matches!(
        pair.at_indentation(-1e-3),
        Err(HertzError::Invalid { field, .. }) if field == "indentation"
    ));
}

#[test]
fn concave_seat_gives_larger_patch() {
    // A sphere in a larger concave seat: 1/R = 1/R1 - 1/|R2| (eq. 12 with a signed radius).
    let convex = HertzPair::spheres(0.010, resin(), 0.0395, peel()).unwrap();
    let concave = HertzPair::spheres(0.010, resin(), -0.0395, peel()).unwrap();
    let r = 1.0 / (1.0 / 0.010 - 1.0 / 0.0395);
    assert!(rel(concave.effective_radius_m, r) < 1e-14);
    assert!(
        concave.at_force(1.0).unwrap().contact_radius_m
            > convex.at_force(1.0).unwrap().contact_radius_m
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn swapping_bodies_changes_nothing(
        r1x in 0.003_f64..0.05, r1y in 0.003_f64..0.05,
        r2x in 0.01_f64..0.2, r2y in 0.01_f64..0.2, f in 0.05_f64..20.0,
    ) {
        let b1 = HertzBody { surface: Surface::principal(r1x, r1y), elastic: resin() };
        let b2 = HertzBody { surface: Surface::principal(r2x, r2y), elastic: peel() };
        let p = HertzPair::new(&b1, &b2).unwrap().at_force(f).unwrap();
        let q = HertzPair::new(&b2, &b1).unwrap().at_force(f).unwrap();
        prop_assert!(rel(p.semi_axis_x_m, q.semi_axis_x_m) < 1e-12);
        prop_assert!(rel(p.semi_axis_y_m, q.semi_axis_y_m) < 1e-12);
        prop_assert!(rel(p.indentation_m, q.indentation_m) < 1e-12);
        prop_assert!(rel(p.torsional_stiffness_nm_per_rad, q.torsional_stiffness_nm_per_rad) < 1e-12);
    }

    #[test]
    fn rotating_the_axes_swaps_semi_axes(
        rx in 0.003_f64..0.05, ry in 0.003_f64..0.05, f in 0.05_f64..20.0,
    ) {
        let pad = HertzBody { surface: Surface::sphere(0.01), elastic: resin() };
        let a = HertzPair::new(&pad, &HertzBody { surface: Surface::principal(rx, ry), elastic: peel() })
            .unwrap().at_force(f).unwrap();
        let b = HertzPair::new(&pad, &HertzBody { surface: Surface::principal(ry, rx), elastic: peel() })
            .unwrap().at_force(f).unwrap();
        prop_assert!(rel(a.semi_axis_x_m, b.semi_axis_y_m) < 1e-12);
        prop_assert!(rel(a.rolling_stiffness_x_nm_per_rad, b.rolling_stiffness_y_nm_per_rad) < 1e-12);
        prop_assert!(rel(a.peak_pressure_pa, b.peak_pressure_pa) < 1e-12);
    }

    #[test]
    fn force_scaling_laws(f in 0.01_f64..50.0, s in 1.1_f64..8.0) {
        // a ∝ F^(1/3), d ∝ F^(2/3), p0 ∝ F^(1/3) (eqs. 13-15).
        let pair = citrus_pair();
        let (p, q) = (pair.at_force(f).unwrap(), pair.at_force(f * s).unwrap());
        prop_assert!(rel(q.contact_radius_m / p.contact_radius_m, s.cbrt()) < 1e-12);
        prop_assert!(rel(q.indentation_m / p.indentation_m, s.powf(2.0 / 3.0)) < 1e-12);
        prop_assert!(rel(q.peak_pressure_pa / p.peak_pressure_pa, s.cbrt()) < 1e-12);
    }

    #[test]
    fn elliptic_pressure_integrates_to_force(
        rx in 0.004_f64..0.04, ry in 0.004_f64..0.04, f in 0.1_f64..10.0,
    ) {
        let p = HertzPair::new(
            &HertzBody { surface: Surface::principal(rx, ry), elastic: resin() },
            &HertzBody { surface: Surface::principal(0.035, 0.06), elastic: peel() },
        ).unwrap().at_force(f).unwrap();
        prop_assert!(rel(integrate(&p, |_, _| 1.0), f) < 1e-6);
    }
}
