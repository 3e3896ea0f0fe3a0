use nalgebra::{DMatrix, Point3, Vector3};
use orchard_contact::hertz::patch_model_from_hertz;
use orchard_contact::material::ElasticConstants;
use orchard_contact::{Contact, HertzPair};
use orchard_object::{Object, Shape};

use super::*;
use crate::force_optimization::{ActuatorLimit, HandLoad};
use crate::problem::ContactHertz;

const RADIUS: f64 = 0.03;
const PAD_RADIUS: f64 = 0.01;
const LEVER: f64 = 0.05;
const K_U: f64 = 1.0;

fn pad() -> ElasticConstants {
    ElasticConstants::new(1.4047e9, 0.30).unwrap()
}
fn peel() -> ElasticConstants {
    ElasticConstants::new(9.84e6, 0.47).unwrap()
}
fn pair() -> HertzPair {
    HertzPair::spheres(PAD_RADIUS, pad(), RADIUS, peel()).unwrap()
}

/// Hertz's circular contact, written out: `F = (4/3) E* sqrt(R) d^(3/2)`.
fn hertz_constant() -> f64 {
    let (p, o) = (pad(), peel());
    let e_star = 1.0
        / ((1.0 - p.poisson_ratio.powi(2)) / p.youngs_modulus
            + (1.0 - o.poisson_ratio.powi(2)) / o.youngs_modulus);
    let r = 1.0 / (1.0 / PAD_RADIUS + 1.0 / RADIUS);
    4.0 / 3.0 * e_star * r.sqrt()
}

/// The one-finger spring balance `k_u (s - du) = L K_h (L du)^(3/2)` by bisection: the normal
/// force of a finger whose contact moves along its normal by `L du`, the object at rest.
fn spring_balance_force(squeeze: f64, lever: f64, k_u: f64) -> f64 {
    spring_balance_force_across(squeeze, lever, k_u, 0.0)
}

/// [`spring_balance_force`] for a contact that opens with a gap (m) to close first:
/// `k_u (s - du) = L K_h (L du - gap)^(3/2)`.
fn spring_balance_force_across(squeeze: f64, lever: f64, k_u: f64, gap: f64) -> f64 {
    let k_h = hertz_constant();
    let h = |du: f64| k_u * (squeeze - du) - lever * k_h * (lever * du - gap).max(0.0).powf(1.5);
    let (mut lo, mut hi) = (0.0, squeeze);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if h(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    k_u * (squeeze - 0.5 * (lo + hi)) / lever
}

/// Contacts on the sphere at the given unit directions from its centre (inward normals), each
/// moved along its normal by its own joint with lever `levers[i]` (one actuator per joint).
fn problem(
    directions: &[Vector3<f64>],
    levers: &[f64],
    mu: f64,
    mass: f64,
    gravity: Vector3<f64>,
) -> GraspProblem {
    let nominal = pair().at_force(1.0).unwrap();
    let model = patch_model_from_hertz(&nominal, mu, 1.0).unwrap();
    let contacts: Vec<Contact> = directions
        .iter()
        .map(|d| Contact::new(Point3::from(d * RADIUS), -d, model).unwrap())
        .collect();
    let n = contacts.len();
    let m = 6 * n;
    let mut jacobian = DMatrix::zeros(m, n);
    for i in 0..n {
        jacobian[(6 * i + 2, i)] = levers[i];
    }
    let hand = HandLoad {
        jacobian,
        coupling: DMatrix::identity(n, n),
        actuators: (0..n)
            .map(|i| ActuatorLimit {
                name: format!("a{i}"),
                stall_torque: 10.0,
                torque_constant: Some(0.3),
            })
            .collect(),
    };
    let object = Object::new("sphere")
        .with_shape(Shape::Sphere { radius: RADIUS })
        .unwrap()
        .with_mass(mass)
        .unwrap();
    GraspProblem::new(object, contacts)
        .unwrap()
        .with_contact_names((0..n).map(|i| format!("c{i}")).collect())
        .unwrap()
        .with_gravity(gravity)
        .unwrap()
        .with_contact_hertz(
            (0..n)
                .map(|_| {
                    Some(ContactHertz {
                        pair: pair(),
                        allowable_pressure: None,
                    })
                })
                .collect(),
        )
        .unwrap()
        .with_hand(hand)
        .unwrap()
}

fn command(n: usize, squeeze: f64) -> GripCommand {
    GripCommand {
        squeeze: vec![squeeze; n],
        actuator_stiffness: vec![K_U; n],
        feedforward_torque: None,
        initial_penetration: None,
        extra_wrench: [0.0; 6],
    }
}

/// The force on the object of contact `c` in the object frame, from its reported wrench.
fn force_o(p: &GraspProblem, i: usize, c: &CompliantContact) -> Vector3<f64> {
    let f = &p.contacts()[i].frame;
    f.t.into_inner() * c.wrench[0]
        + f.tau.into_inner() * c.wrench[1]
        + f.n.into_inner() * c.wrench[2]
}

#[test]
fn two_opposed_fingers_squeezing_a_sphere_press_with_the_analytic_spring_force() {
    let dirs = [Vector3::x(), -Vector3::x()];
    let mass = 0.138;
    let g = Vector3::new(0.0, -9.81, 0.0);
    let p = problem(&dirs, &[LEVER; 2], 0.8, mass, g);
    let grip = compliant_grip(&p, &command(2, 0.1), &CompliantGripOptions::default()).unwrap();
    assert_eq!(grip.status, CompliantGripStatus::Holds, "{grip:?}");
    let expected = spring_balance_force(0.1, LEVER, K_U);
    for (i, c) in grip.contacts.iter().enumerate() {
        assert!(
            (c.normal_force - expected).abs() < 1e-9 * expected,
            "{}: {} vs {expected}",
            c.name,
            c.normal_force
        );
        // By symmetry each finger carries half the weight, upwards.
        let f = force_o(&p, i, c);
        assert!((f.y - 0.5 * mass * 9.81).abs() < 1e-9, "{f:?}");
    }
}

#[test]
fn three_symmetric_fingers_share_the_weight_equally_with_the_analytic_normal_force() {
    let dirs: Vec<Vector3<f64>> = (0..3)
        .map(|k| {
            let a = k as f64 * 2.0 * std::f64::consts::PI / 3.0;
            Vector3::new(a.cos(), a.sin(), 0.0)
        })
        .collect();
    let mass = 0.2;
    let p = problem(&dirs, &[LEVER; 3], 0.8, mass, Vector3::new(0.0, 0.0, -9.81));
    let grip = compliant_grip(&p, &command(3, 0.08), &CompliantGripOptions::default()).unwrap();
    assert_eq!(grip.status, CompliantGripStatus::Holds, "{grip:?}");
    let expected = spring_balance_force(0.08, LEVER, K_U);
    for (i, c) in grip.contacts.iter().enumerate() {
        assert!((c.normal_force - expected).abs() < 1e-9 * expected, "{c:?}");
        let f = force_o(&p, i, c);
        assert!((f.z - mass * 9.81 / 3.0).abs() < 1e-9, "{f:?}");
    }
}

#[test]
fn forces_of_an_asymmetric_grip_balance_the_weight_to_1e_9() {
    let dirs = [
        Vector3::new(1.0, 0.2, 0.1).normalize(),
        Vector3::new(-0.6, 0.7, -0.2).normalize(),
        Vector3::new(-0.5, -0.8, 0.3).normalize(),
    ];
    let mass = 0.15;
    let g = Vector3::new(0.3, -9.5, 1.2);
    let p = problem(&dirs, &[0.05, 0.07, 0.04], 1.0, mass, g);
    let mut cmd = command(3, 0.0);
    cmd.squeeze = vec![0.09, 0.12, 0.06];
    cmd.actuator_stiffness = vec![1.0, 0.7, 1.5];
    let grip = compliant_grip(&p, &cmd, &CompliantGripOptions::default()).unwrap();
    assert!(grip.status.holds(), "{}", grip.status);
    // G f = -w, summed independently from the reported wrenches: forces and moments about
    // the centre.
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    for (i, c) in grip.contacts.iter().enumerate() {
        let f = force_o(&p, i, c);
        let fr = &p.contacts()[i].frame;
        let m = fr.t.into_inner() * c.wrench[3]
            + fr.tau.into_inner() * c.wrench[4]
            + fr.n.into_inner() * c.wrench[5];
        force += f;
        moment += p.contacts()[i].position.coords.cross(&f) + m;
    }
    let weight = mass * g;
    assert!((force + weight).norm() < 1e-9, "{force:?} vs {weight:?}");
    assert!(moment.norm() < 1e-9, "{moment:?}");
    assert!(grip.equilibrium_residual < 1e-9);
    // Each servo's torque is its spring's: k_u (s - du) = tau_u.
    for a in 0..3 {
        let spring = cmd.actuator_stiffness[a] * (cmd.squeeze[a] - grip.actuator_deflection[a]);
        assert!((spring - grip.actuator_torques[a]).abs() < 1e-10);
    }
}

#[test]
fn weight_along_the_grip_axis_lifts_the_upper_finger_off_and_the_lower_one_carries_it() {
    let dirs = [Vector3::x(), -Vector3::x()];
    // Contact c0 at +x pushes towards -x, c1 at -x pushes towards +x; gravity along -x loads
    // c1. c0 separates once the object has moved away by the reach of c0's finger, L s = 5 mm:
    // c1's servo then yields by L W / k_u, so about 2 L s k_u / L^2 = 4 N separates c0.
    let weight = 5.0;
    let p = problem(
        &dirs,
        &[LEVER; 2],
        0.8,
        weight / 9.81,
        Vector3::new(-9.81, 0.0, 0.0),
    );
    let grip = compliant_grip(&p, &command(2, 0.1), &CompliantGripOptions::default()).unwrap();
    assert_eq!(
        grip.status,
        CompliantGripStatus::Separated {
            contacts: vec!["c0".into()]
        },
        "{grip:?}"
    );
    assert_eq!(grip.contacts[0].normal_force, 0.0);
    assert!((grip.contacts[1].normal_force - weight).abs() < 1e-9);
    // The loaded finger's servo gives exactly the weight: k_u (s - du) = L W.
    assert!((K_U * (0.1 - grip.actuator_deflection[1]) - LEVER * weight).abs() < 1e-10);
}

#[test]
fn too_little_friction_for_the_weight_is_reported_as_slip_at_both_fingers() {
    let dirs = [Vector3::x(), -Vector3::x()];
    let p = problem(
        &dirs,
        &[LEVER; 2],
        0.05,
        0.138,
        Vector3::new(0.0, -9.81, 0.0),
    );
    let grip = compliant_grip(&p, &command(2, 0.1), &CompliantGripOptions::default()).unwrap();
    // mu f_n = 0.05 * 1.7 N < half the weight 0.68 N.
    assert_eq!(
        grip.status,
        CompliantGripStatus::Slips {
            contacts: vec!["c0".into(), "c1".into()]
        }
    );
    assert!(grip.contacts.iter().all(|c| c.cone_margin_n < 0.0));
    assert!(grip.equilibrium_residual < 1e-9);
}

#[test]
fn without_squeeze_nothing_holds_the_weight_and_the_status_says_so() {
    let dirs = [Vector3::x(), -Vector3::x()];
    let p = problem(
        &dirs,
        &[LEVER; 2],
        0.8,
        0.138,
        Vector3::new(0.0, -9.81, 0.0),
    );
    let grip = compliant_grip(&p, &command(2, 0.0), &CompliantGripOptions::default()).unwrap();
    assert!(
        matches!(grip.status, CompliantGripStatus::NotConverged { .. }),
        "{grip:?}"
    );
}

#[test]
fn linearization_predicts_the_change_of_a_re_solved_grip() {
    let dirs: Vec<Vector3<f64>> = (0..3)
        .map(|k| {
            let a = k as f64 * 2.0 * std::f64::consts::PI / 3.0 + 0.3;
            Vector3::new(a.cos(), a.sin(), 0.2 * k as f64).normalize()
        })
        .collect();
    let p = problem(
        &dirs,
        &[0.05, 0.06, 0.045],
        1.0,
        0.15,
        Vector3::new(0.0, 0.0, -9.81),
    );
    let cmd = command(3, 0.1);
    let base = compliant_grip(&p, &cmd, &CompliantGripOptions::default()).unwrap();
    assert!(base.status.holds());
    let lin = base.linearization().expect("restrained");
    // A small extra wrench: the re-solved grip against the linear prediction.
    let wd = [0.01, -0.02, 0.015, 2e-4, -1e-4, 3e-4];
    let mut cmd2 = cmd.clone();
    cmd2.extra_wrench = wd;
    let moved = compliant_grip(&p, &cmd2, &CompliantGripOptions::default()).unwrap();
    // The servos move too: du solves (K_u + M_u) du = -M_w w_d.
    let ku = DMatrix::from_diagonal_element(3, 3, K_U);
    let wdv = DVector::from_column_slice(&wd);
    let du = -(ku + &lin.m_u).lu().solve(&(&lin.m_w * &wdv)).unwrap();
    let dl = &lin.l_u * &du + &lin.l_w * &wdv;
    for k in 0..dl.len() {
        let actual = moved.lambda[k] - base.lambda[k];
        assert!(
            (actual - dl[k]).abs() < 0.02 * dl.amax() + 1e-9,
            "component {k}: {actual} vs {}",
            dl[k]
        );
    }
}

#[test]
fn squeeze_of_the_wrong_length_is_an_error_naming_it() {
    let p = problem(
        &[Vector3::x(), -Vector3::x()],
        &[LEVER; 2],
        0.8,
        0.1,
        Vector3::zeros(),
    );
    let mut cmd = command(2, 0.1);
    cmd.squeeze = vec![0.1];
    let e = compliant_grip(&p, &cmd, &CompliantGripOptions::default()).unwrap_err();
    assert!(e.to_string().contains("command.squeeze"), "{e}");
}

/// The friction load `||(f_t, f_tau, m_n / e_n)||` of a contact, with `e_n` at its own force.
fn friction_load(p: &GraspProblem, i: usize, c: &CompliantContact) -> (f64, f64) {
    let pair = p.contact_hertz()[i].unwrap().pair;
    let m = crate::analysis::model_at(&p.contacts()[i].model, &pair, c.normal_force).unwrap();
    let load = match m {
        ContactModel::Soft { e_n, .. } | ContactModel::Patch { e_n, .. } => {
            c.wrench[0].hypot(c.wrench[1]).hypot(c.wrench[5] / e_n)
        }
        _ => c.wrench[0].hypot(c.wrench[1]),
    };
    (load, m.mu() * c.normal_force)
}

fn sliding() -> CompliantGripOptions {
    CompliantGripOptions {
        coulomb_sliding: true,
        stiffness_tolerance: 1e-7,
        max_outer_iterations: 400,
        ..CompliantGripOptions::default()
    }
}

#[test]
fn with_coulomb_sliding_a_contact_the_elastic_grip_overloads_rests_on_its_friction_limit() {
    // Three fingers pushing along their normals, the weight across their plane, so that the
    // tangential springs carry the weight unevenly.
    let dirs = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(-0.3, 0.95, 0.0).normalize(),
        Vector3::new(-0.3, -0.95, 0.0).normalize(),
    ];
    let mass = 0.1;
    let g = Vector3::new(0.0, 0.0, -9.81);
    let p = problem(&dirs, &[0.05, 0.05, 0.05], 0.3, mass, g);
    let mut cmd = command(3, 0.0);
    cmd.squeeze = vec![0.15, 0.05, 0.05];
    let elastic = compliant_grip(&p, &cmd, &CompliantGripOptions::default()).unwrap();
    assert!(
        matches!(elastic.status, CompliantGripStatus::Slips { .. }),
        "precondition: the elastic grip overloads a contact: {}",
        elastic.status
    );
    let grip = compliant_grip(&p, &cmd, &sliding()).unwrap();
    assert!(
        matches!(
            grip.status,
            CompliantGripStatus::HoldsAtFrictionLimit { .. }
        ),
        "{}",
        grip.status
    );
    // Coulomb: no contact carries more than mu f_n; those at the limit carry mu f_n.
    for (i, c) in grip.contacts.iter().enumerate() {
        let (load, limit) = friction_load(&p, i, c);
        assert!(load <= limit * (1.0 + 1e-5), "{c:?}: {load} > {limit}");
        if c.state == ContactState::AtFrictionLimit {
            assert!(
                (load - limit).abs() <= 1e-5 * limit,
                "{c:?}: {load} vs {limit}"
            );
        }
    }
    // Equilibrium, summed independently from the reported wrenches.
    let mut force = Vector3::zeros();
    for (i, c) in grip.contacts.iter().enumerate() {
        force += force_o(&p, i, c);
    }
    assert!((force + mass * g).norm() < 1e-8, "{force:?}");
}

#[test]
fn with_coulomb_sliding_a_weight_above_the_squeezes_friction_finds_no_equilibrium() {
    // Two opposed fingers: friction can hold at most 2 mu f_n; the weight is ten times that.
    let dirs = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0)];
    let f_n = spring_balance_force(0.05, LEVER, K_U);
    let mu = 0.3;
    let mass = 10.0 * 2.0 * mu * f_n / 9.81;
    let p = problem(&dirs, &[LEVER; 2], mu, mass, Vector3::new(0.0, 0.0, -9.81));
    let grip = compliant_grip(&p, &command(2, 0.05), &sliding()).unwrap();
    assert!(!grip.status.holds(), "{}", grip.status);
}

#[test]
fn a_grip_the_direct_solve_misses_is_found_on_the_load_path_and_balances_the_weight() {
    // Two opposed fingers with a gap of half their squeeze travel: from the half-way start
    // both contacts are just closing, with no force and no stiffness, and the direct solve
    // with sliding finds no descent step; along the load path (squeeze alone, then the
    // weight applied from there) the same grip is solved.
    let dirs = [Vector3::x(), -Vector3::x()];
    let (mass, squeeze) = (0.138, 0.1);
    let gap = 0.5 * LEVER * squeeze;
    let p = problem(&dirs, &[LEVER; 2], 0.8, mass, Vector3::new(0.0, -9.81, 0.0));
    let mut c = command(2, squeeze);
    c.initial_penetration = Some(vec![-gap; 2]);
    let grip = compliant_grip(&p, &c, &sliding()).unwrap();
    assert_eq!(grip.status, CompliantGripStatus::Holds, "{grip:?}");
    assert!(
        grip.load_path,
        "solved directly: the case no longer tests the load path"
    );
    assert!(
        grip.equilibrium_residual < 1e-9,
        "{}",
        grip.equilibrium_residual
    );
    let expected = spring_balance_force_across(squeeze, LEVER, K_U, gap);
    for (i, contact) in grip.contacts.iter().enumerate() {
        assert!(
            (contact.normal_force - expected).abs() < 1e-6 * expected,
            "{}: {} vs {expected}",
            contact.name,
            contact.normal_force
        );
        // By symmetry each finger carries half the weight, upwards.
        let f = force_o(&p, i, contact);
        assert!((f.y - 0.5 * mass * 9.81).abs() < 1e-9, "{f:?}");
    }
}

/// The stall rule stops only solves that do not converge: every grip of these tests that
/// converges (weights from none to beyond what friction holds, extra moments about the pinch
/// axis) is the same, bit for bit, with the rule and without it.
#[test]
fn the_stall_rule_leaves_every_converged_grip_unchanged() {
    let dirs = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0)];
    let f_n = spring_balance_force(0.05, LEVER, K_U);
    let mu = 0.3;
    let mut converged = 0;
    for load in [0.0, 0.5, 0.9, 1.1, 3.0] {
        for moment in [0.0, 1e-4, 3e-4, 1e-3] {
            let mass = (load * 2.0 * mu * f_n / 9.81).max(1e-3);
            let p = problem(&dirs, &[LEVER; 2], mu, mass, Vector3::new(0.0, 0.0, -9.81));
            let mut cmd = command(2, 0.05);
            cmd.extra_wrench = [0.0, 0.0, 0.0, moment, 0.0, 0.0];
            let with = compliant_grip(&p, &cmd, &sliding()).unwrap();
            let without = compliant_grip(
                &p,
                &cmd,
                &CompliantGripOptions {
                    stall_window: 0,
                    ..sliding()
                },
            )
            .unwrap();
            assert_eq!(
                with.status.holds(),
                without.status.holds(),
                "{load} {moment}"
            );
            if without.status.holds() {
                converged += 1;
                assert_eq!(with, without, "{load} {moment}");
            }
        }
    }
    assert!(converged >= 5, "{converged}");
}

/// The elastic friction load over the limit, `r`, at which the regularised law gives the
/// fraction `rho` of the limit: `r g(r) = rho` with `g(r) = (1 + r^8)^(-1/8)`, so
/// `r = rho (1 - rho^8)^(-1/8)` (solved by hand from the law in the module docs).
fn ratio_for_fraction(rho: f64) -> f64 {
    rho * (1.0 - rho.powi(8)).powf(-1.0 / 8.0)
}

/// Two opposed fingers squeezing along x, the weight along -y carried by friction at
/// `fraction` of the pads' limit `2 mu f_n`; the problem and the squeeze's normal force.
fn opposed_pads_under_weight(fraction: f64) -> (GraspProblem, f64) {
    let dirs = [Vector3::x(), -Vector3::x()];
    let mu = 0.5;
    let f_n = spring_balance_force(0.1, LEVER, K_U);
    let mass = fraction * 2.0 * mu * f_n / 9.81;
    let p = problem(&dirs, &[LEVER; 2], mu, mass, Vector3::new(0.0, -9.81, 0.0));
    (p, f_n)
}

#[test]
fn a_pad_that_slid_keeps_its_slip_when_the_load_is_taken_off() {
    // Loaded to 1 - 1e-5 of the limit, the pads slide (r = 3.25 > 2); with the weight taken
    // off (an extra wrench cancelling it) the tangential forces vanish, and the object stays
    // where the slip put it: the share 1 - 2/r of its displacement under the weight, the rest
    // (elastic) recovered. Without the history the law is path-independent and the object
    // would return to 0.
    let rho = 1.0 - 1e-5;
    let (p, f_n) = opposed_pads_under_weight(rho);
    let loaded = compliant_grip(&p, &command(2, 0.1), &sliding()).unwrap();
    assert!(
        matches!(
            loaded.status,
            CompliantGripStatus::HoldsAtFrictionLimit { .. }
        ),
        "precondition: both pads slid: {}",
        loaded.status
    );
    for c in &loaded.contacts {
        assert!((c.normal_force - f_n).abs() < 1e-9 * f_n, "{c:?}");
    }
    let r = ratio_for_fraction(rho);
    assert!(r > SLIP_RESET_RATIO, "precondition: r = {r}");
    let y_loaded = loaded.object_displacement[1];
    assert!(
        y_loaded < 0.0,
        "the weight moves the object down: {y_loaded}"
    );

    let mut off = command(2, 0.1);
    let weight = p.external_wrench().unwrap();
    for k in 0..6 {
        off.extra_wrench[k] = -weight[k];
    }
    let unloaded = compliant_grip_after(&p, &off, &sliding(), &loaded.history()).unwrap();
    assert_eq!(unloaded.status, CompliantGripStatus::Holds, "{unloaded:?}");
    for c in &unloaded.contacts {
        let t = c.wrench[0].hypot(c.wrench[1]);
        assert!(t < 1e-9, "{}: tangential force {t} N", c.name);
        assert!((c.normal_force - f_n).abs() < 1e-9 * f_n, "{c:?}");
    }
    let expected = y_loaded * (1.0 - SLIP_RESET_RATIO / r);
    let y = unloaded.object_displacement[1];
    assert!(
        (y - expected).abs() < 1e-6 * expected.abs(),
        "{y} vs {expected} (under the weight {y_loaded})"
    );
    // The same unloading without the history: back to the start.
    let fresh = compliant_grip(&p, &off, &sliding()).unwrap();
    assert!(fresh.object_displacement[1].abs() < 1e-9 * y_loaded.abs());
}

#[test]
fn a_grip_continued_under_its_own_load_balances_it_with_the_same_forces() {
    // Below twice the limit nothing is reset: the continued grip is the same solution. Above
    // it (the second case), the pads slide on until the law gives the load again.
    for rho in [0.6, 1.0 - 1e-5] {
        let (p, _) = opposed_pads_under_weight(rho);
        let cmd = command(2, 0.1);
        let first = compliant_grip(&p, &cmd, &sliding()).unwrap();
        assert!(first.status.holds(), "{}", first.status);
        let again = compliant_grip_after(&p, &cmd, &sliding(), &first.history()).unwrap();
        assert!(again.status.holds(), "{}", again.status);
        let weight = p.external_wrench().unwrap();
        for (a, b) in first.contacts.iter().zip(&again.contacts) {
            for k in 0..6 {
                assert!(
                    (a.wrench[k] - b.wrench[k]).abs() < 1e-9 * weight.norm(),
                    "rho {rho}: {} component {k}: {} vs {}",
                    a.name,
                    a.wrench[k],
                    b.wrench[k]
                );
            }
        }
        if rho < 0.9 {
            for k in 0..6 {
                let d = (first.object_displacement[k] - again.object_displacement[k]).abs();
                assert!(d < 1e-12, "rho {rho}: displacement {k} moved by {d}");
            }
        } else {
            // Slides on along the slip (down), never back.
            assert!(again.object_displacement[1] <= first.object_displacement[1] + 1e-15);
        }
    }
}

#[test]
fn a_history_of_another_grasp_is_an_error_naming_it() {
    let (p, _) = opposed_pads_under_weight(0.5);
    let grip = compliant_grip(&p, &command(2, 0.1), &sliding()).unwrap();
    let short = grip.history().subset(&[0]).unwrap();
    let err = compliant_grip_after(&p, &command(2, 0.1), &sliding(), &short).unwrap_err();
    assert!(err.to_string().contains("history.slip"), "{err}");
    let mut bad = grip.history();
    bad.actuator_deflection.push(0.0);
    let err = compliant_grip_after(&p, &command(2, 0.1), &sliding(), &bad).unwrap_err();
    assert!(
        err.to_string().contains("history.actuator_deflection"),
        "{err}"
    );
    assert!(grip.history().subset(&[2]).is_none());
}
