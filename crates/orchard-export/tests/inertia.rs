//! Link inertias from collision geometry against closed forms and an independent numerical
//! integration, and URDF roll-pitch-yaw against rotations near the gimbal lock.

use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use orchard_export::inertia::{link_inertia, InertiaSource};
use orchard_export::urdf::rpy;
use orchard_model::{Capsule, Geometry, Link};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn link(mass: f64, com: Point3<f64>, collision: Vec<Geometry>) -> Link {
    Link {
        name: "l".into(),
        parent_joint: None,
        mass,
        center_of_mass: com,
        collision,
    }
}

#[test]
fn a_sphere_has_two_fifths_m_r_squared() {
    let l = link(
        0.5,
        Point3::origin(),
        vec![Geometry::Sphere {
            center: Point3::origin(),
            radius: 0.02,
        }],
    );
    let i = link_inertia(&l);
    assert_eq!(i.source, InertiaSource::Geometry);
    assert!((i.inertia - Matrix3::identity() * (0.4 * 0.5 * 0.02 * 0.02)).amax() < 1e-18);
}

#[test]
fn a_capsule_matches_a_grid_integration_of_its_solid() {
    let c = Capsule {
        a: Point3::new(0.0, 0.0, 0.0),
        b: Point3::new(0.03, 0.0, 0.01),
        radius: 0.008,
    };
    let com = Point3::new(0.01, 0.002, 0.0); // not the centroid: the parallel-axis part counts too
    let mass = 0.02;
    let i = link_inertia(&link(mass, com, vec![Geometry::Capsule(c)])).inertia;
    // Midpoint rule over a box around the capsule: count the cells inside, sum r x r terms.
    let n = 160;
    let (lo, hi) = (
        Vector3::new(-0.009, -0.009, -0.009),
        Vector3::new(0.039, 0.009, 0.019),
    );
    let h = (hi - lo) / n as f64;
    let (mut count, mut acc) = (0usize, Matrix3::zeros());
    let d = c.b - c.a;
    for ix in 0..n {
        for iy in 0..n {
            for iz in 0..n {
                let p = Point3::from(
                    lo + Vector3::new(
                        (ix as f64 + 0.5) * h.x,
                        (iy as f64 + 0.5) * h.y,
                        (iz as f64 + 0.5) * h.z,
                    ),
                );
                let t = ((p - c.a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                if (p - (c.a + d * t)).norm() <= c.radius {
                    let r = p - com;
                    acc += Matrix3::identity() * r.norm_squared() - r * r.transpose();
                    count += 1;
                }
            }
        }
    }
    let grid = acc * (mass / count as f64);
    let rel = (i - grid).amax() / i.amax();
    assert!(rel < 5e-3, "relative gap {rel}");
}

#[test]
fn a_box_split_in_two_halves_has_the_same_inertia() {
    let whole = vec![Geometry::Box {
        pose: Isometry3::translation(0.01, 0.0, 0.0),
        half_extents: Vector3::new(0.02, 0.01, 0.005),
    }];
    let halves = vec![
        Geometry::Box {
            pose: Isometry3::translation(0.0, 0.0, 0.0),
            half_extents: Vector3::new(0.01, 0.01, 0.005),
        },
        Geometry::Box {
            pose: Isometry3::translation(0.02, 0.0, 0.0),
            half_extents: Vector3::new(0.01, 0.01, 0.005),
        },
    ];
    let com = Point3::new(0.01, 0.0, 0.0);
    let a = link_inertia(&link(0.1, com, whole)).inertia;
    let b = link_inertia(&link(0.1, com, halves)).inertia;
    assert!((a - b).amax() < 1e-18 + 1e-12 * a.amax());
}

#[test]
fn every_orchard_link_inertia_is_physical() {
    for l in orchard_model::orchard_hand().links() {
        let i = link_inertia(l);
        if l.mass == 0.0 {
            assert_eq!(i.source, InertiaSource::Massless);
            continue;
        }
        let e = i.inertia.symmetric_eigen().eigenvalues;
        assert!(e.min() > 0.0, "{}: eigenvalues {e:?}", l.name);
        for k in 0..3 {
            assert!(
                e[k] <= e[(k + 1) % 3] + e[(k + 2) % 3] + 1e-18,
                "{}: triangle inequality",
                l.name
            );
        }
    }
}

#[test]
fn a_link_without_geometry_is_a_sphere_of_water() {
    let i = link_inertia(&link(
        4.0 / 3.0 * std::f64::consts::PI,
        Point3::origin(),
        vec![],
    ));
    assert_eq!(i.source, InertiaSource::FallbackSphere);
    // Mass 4/3 pi kg of density 1000 kg/m^3: radius 0.1 m.
    assert!((i.inertia[(0, 0)] - 0.4 * i.mass * 0.01).abs() < 1e-15);
}

#[test]
fn urdf_rpy_rebuilds_the_rotation_also_at_the_gimbal_lock() {
    let from = |r: [f64; 3]| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), r[2])
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), r[1])
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r[0])
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let half = std::f64::consts::FRAC_PI_2;
    let mut cases: Vec<[f64; 3]> = (0..200)
        .map(|_| {
            [
                rng.random_range(-3.0..3.0),
                rng.random_range(-1.5..1.5),
                rng.random_range(-3.0..3.0),
            ]
        })
        .collect();
    cases.extend([
        [0.3, half, 0.2],
        [0.3, -half, -1.0],
        [1.0, half - 1e-9, 0.5],
        [0.0, -half + 1e-13, 2.0],
    ]);
    for c in cases {
        let q = from(c);
        let back = from(rpy(&q));
        let gap = (q.to_rotation_matrix().matrix() - back.to_rotation_matrix().matrix()).amax();
        assert!(gap < 1e-15 * 4.0, "{c:?}: {gap:e}");
    }
}
