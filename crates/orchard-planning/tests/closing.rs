//! Closing along a synergy, checked with an independent sphere oracle (closed-form
//! capsule-sphere and box-sphere distances written here) and brute-force scans.

use nalgebra::{Isometry3, Point3, Vector3};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_model::{ActuatorVector, Geometry, HandModel, LinkId};
use orchard_planning::closing::{
    close_hand, ActuatorStop, ClosingModel, ClosingOptions, ClosingStatus, ProximityOracle,
};

/// A sphere against the model's capsules and boxes.
struct SphereOracle {
    center: Point3<f64>,
    radius: f64,
    prims: Vec<(LinkId, Geometry)>,
    poses: Vec<Isometry3<f64>>,
}

impl SphereOracle {
    fn new(model: &HandModel, center: Point3<f64>, radius: f64) -> Self {
        let mut prims = Vec::new();
        for (l, link) in model.links().iter().enumerate() {
            for g in &link.collision {
                if matches!(g, Geometry::Capsule(_) | Geometry::Box { .. }) {
                    prims.push((LinkId(l), g.clone()));
                }
            }
        }
        Self {
            center,
            radius,
            prims,
            poses: Vec::new(),
        }
    }
}

fn segment_point_distance(a: &Point3<f64>, b: &Point3<f64>, p: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-300)).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

fn box_point_signed_distance(half: &Vector3<f64>, p: &Point3<f64>) -> f64 {
    let q = p.coords.abs() - half;
    let outside = q.map(|x| x.max(0.0)).norm();
    let inside = q.max().min(0.0);
    outside + inside
}

impl ProximityOracle for SphereOracle {
    fn len(&self) -> usize {
        self.prims.len()
    }
    fn link(&self, i: usize) -> LinkId {
        self.prims[i].0
    }
    fn reach(&self, i: usize) -> f64 {
        match &self.prims[i].1 {
            Geometry::Capsule(c) => c.a.coords.norm().max(c.b.coords.norm()) + c.radius,
            Geometry::Box { pose, half_extents } => {
                pose.translation.vector.norm() + half_extents.norm()
            }
            _ => unreachable!(),
        }
    }
    fn update(&mut self, hand_from_link: &[Isometry3<f64>]) {
        self.poses = hand_from_link.to_vec();
    }
    fn distance(&mut self, i: usize) -> f64 {
        let (l, g) = &self.prims[i];
        let link_from_hand = self.poses[l.0].inverse();
        let c = link_from_hand * self.center;
        match g {
            Geometry::Capsule(cap) => {
                segment_point_distance(&cap.a, &cap.b, &c) - cap.radius - self.radius
            }
            Geometry::Box { pose, half_extents } => {
                box_point_signed_distance(half_extents, &(pose.inverse() * c)) - self.radius
            }
            _ => unreachable!(),
        }
    }
}

fn actuator(model: &HandModel, name: &str) -> usize {
    model.actuator_id(name).unwrap().0
}

fn all_distances(model: &HandModel, oracle: &mut SphereOracle, u: &ActuatorVector) -> Vec<f64> {
    let mut data = KinematicsData::new(model);
    let q = model.joints_from_actuators(u);
    forward_kinematics(model, &mut data, &q);
    oracle.update(&data.hand_from_link);
    (0..oracle.len()).map(|i| oracle.distance(i)).collect()
}

/// A sphere under the palm (palm side is -y_H), in front of the finger bases.
fn palm_sphere(radius: f64) -> Point3<f64> {
    Point3::new(0.045, -(0.012 + radius + 0.004), 0.0)
}

#[test]
fn power_closing_on_a_sphere_stops_every_finger_on_touch_or_limit_without_penetrating() {
    let model = orchard_hand();
    let cm = ClosingModel::new(&model).unwrap();
    let mut data = KinematicsData::new(&model);
    let radius = 0.0305;
    let mut oracle = SphereOracle::new(&model, palm_sphere(radius), radius);
    let preshape = ActuatorVector::zeros(model.actuator_count());
    let mut synergy = ActuatorVector::zeros(model.actuator_count());
    for f in ["index", "middle", "ring"] {
        for j in ["mcp", "pip", "dip"] {
            synergy[actuator(&model, &format!("{f}_{j}"))] = 1.0;
        }
    }
    let opts = ClosingOptions::default();
    let c = close_hand(
        &model,
        &cm,
        &mut data,
        &mut oracle,
        &preshape,
        &synergy,
        &opts,
    )
    .unwrap();
    assert_eq!(c.status, ClosingStatus::Closed, "{c:?}");
    // Independent recomputation at the final configuration.
    let d = all_distances(&model, &mut oracle, &c.actuator_positions);
    let deepest = d.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(deepest >= -opts.penetration_tolerance - 1e-12, "{deepest}");
    let mut touched_fingers = 0;
    for (a, stop) in c.stops.iter().enumerate() {
        let name = &model.actuators()[a].name;
        match stop {
            ActuatorStop::Held => {
                assert_eq!(synergy[a], 0.0);
                assert_eq!(c.actuator_positions[a], preshape[a], "{name} moved");
            }
            ActuatorStop::Touch { link } => {
                let l = model.link_id(link).unwrap();
                assert!(cm.moves(a, l), "{name} stopped by a link it does not move");
                let dmin = (0..oracle.len())
                    .filter(|&i| oracle.link(i) == l)
                    .map(|i| d[i])
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    dmin <= opts.touch_tolerance + 1e-12,
                    "{name}: {link} at {dmin}"
                );
                touched_fingers += 1;
            }
            ActuatorStop::Limit => {
                let upper = cm.bounds().limits[a].upper;
                assert!((c.actuator_positions[a] - upper).abs() < 1e-9, "{name}");
            }
            ActuatorStop::SelfContact { link } => {
                panic!("{name}: self-contact at {link}, but this oracle has no hand geometry")
            }
            ActuatorStop::Moving => panic!("{name} still moving"),
        }
    }
    assert!(touched_fingers >= 3, "{:?}", c.stops);
}

#[test]
fn a_single_joint_stops_where_a_fine_scan_first_finds_contact() {
    // Only index_mcp closes; the sphere sits under the index finger. The first contact angle by
    // a 1e-5 rad scan of the same oracle is the truth.
    let model = orchard_hand();
    let cm = ClosingModel::new(&model).unwrap();
    let mut data = KinematicsData::new(&model);
    let radius = 0.02;
    let center = Point3::new(0.06, -0.05, -0.035);
    let mut oracle = SphereOracle::new(&model, center, radius);
    let a = actuator(&model, "index_mcp");
    let preshape = ActuatorVector::zeros(model.actuator_count());
    let mut synergy = ActuatorVector::zeros(model.actuator_count());
    synergy[a] = 1.0;
    let opts = ClosingOptions::default();
    let c = close_hand(
        &model,
        &cm,
        &mut data,
        &mut oracle,
        &preshape,
        &synergy,
        &opts,
    )
    .unwrap();
    // Scan.
    let upper = cm.bounds().limits[a].upper;
    let mut first = None;
    let mut u = preshape.clone();
    let n = (upper / 1e-5) as usize;
    for k in 0..=n {
        u[a] = k as f64 * 1e-5;
        let d = all_distances(&model, &mut oracle, &u);
        if d.iter().cloned().fold(f64::INFINITY, f64::min) <= 0.0 {
            first = Some(u[a]);
            break;
        }
    }
    let first = first.expect("the sphere is in the index finger's path");
    assert!(
        matches!(c.stops[a], ActuatorStop::Touch { .. }),
        "{:?}",
        c.stops[a]
    );
    // Within the touch band: the stopping angle is at most a little before the first contact
    // (distance <= 0.1 mm) and never past the 0.1 mm penetration.
    let got = c.actuator_positions[a];
    assert!(
        got <= first + 2e-3 && got >= first - 5e-3,
        "got {got}, first contact {first}"
    );
    let d = all_distances(&model, &mut oracle, &c.actuator_positions);
    let dmin = d.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(dmin.abs() <= 1e-4 + 1e-12, "{dmin}");
    assert!(c.evaluations < 200, "{} evaluations", c.evaluations);
}

#[test]
fn nothing_to_touch_drives_every_closing_actuator_to_its_limit() {
    let model = orchard_hand();
    let cm = ClosingModel::new(&model).unwrap();
    let mut data = KinematicsData::new(&model);
    let mut oracle = SphereOracle::new(&model, Point3::new(1.0, 1.0, 1.0), 0.01);
    let preshape = ActuatorVector::zeros(model.actuator_count());
    let mut synergy = ActuatorVector::zeros(model.actuator_count());
    for a in 0..model.actuator_count() {
        synergy[a] = 0.5 + 0.1 * a as f64;
    }
    let c = close_hand(
        &model,
        &cm,
        &mut data,
        &mut oracle,
        &preshape,
        &synergy,
        &ClosingOptions::default(),
    )
    .unwrap();
    assert_eq!(c.status, ClosingStatus::Closed);
    for a in 0..model.actuator_count() {
        assert_eq!(c.stops[a], ActuatorStop::Limit);
        assert!((c.actuator_positions[a] - cm.bounds().limits[a].upper).abs() < 1e-12);
    }
    // The coupled swing moved both fingers by the same angle, opposite signs.
    let qi = c.joint_positions[model.dof_id("index_swing").unwrap().0];
    let qr = c.joint_positions[model.dof_id("ring_swing").unwrap().0];
    assert!((qi + qr).abs() < 1e-12 && qi.abs() > 0.1, "{qi} {qr}");
}

#[test]
fn a_preshape_inside_the_object_is_reported_not_closed() {
    let model = orchard_hand();
    let cm = ClosingModel::new(&model).unwrap();
    let mut data = KinematicsData::new(&model);
    // A sphere through the straight middle finger.
    let mut oracle = SphereOracle::new(&model, Point3::new(0.06, 0.0, 0.0), 0.01);
    let preshape = ActuatorVector::zeros(model.actuator_count());
    let synergy = ActuatorVector::from_vec(vec![1.0; model.actuator_count()]);
    let c = close_hand(
        &model,
        &cm,
        &mut data,
        &mut oracle,
        &preshape,
        &synergy,
        &ClosingOptions::default(),
    )
    .unwrap();
    match c.status {
        ClosingStatus::PreshapePenetrates { link, depth } => {
            assert!(link.starts_with("middle"), "{link}");
            assert!(depth > 0.01, "{depth}");
        }
        s => panic!("{s:?}"),
    }
}

#[test]
fn negative_speeds_and_out_of_range_preshapes_are_errors_naming_the_actuator() {
    let model = orchard_hand();
    let cm = ClosingModel::new(&model).unwrap();
    let mut data = KinematicsData::new(&model);
    let mut oracle = SphereOracle::new(&model, Point3::new(1.0, 1.0, 1.0), 0.01);
    let preshape = ActuatorVector::zeros(model.actuator_count());
    let mut synergy = ActuatorVector::zeros(model.actuator_count());
    synergy[actuator(&model, "middle_pip")] = -1.0;
    let e = close_hand(
        &model,
        &cm,
        &mut data,
        &mut oracle,
        &preshape,
        &synergy,
        &ClosingOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("synergy.middle_pip"), "{e}");
    let mut pre = preshape.clone();
    pre[actuator(&model, "ring_dip")] = 3.0;
    let e = close_hand(
        &model,
        &cm,
        &mut data,
        &mut oracle,
        &pre,
        &ActuatorVector::zeros(model.actuator_count()),
        &ClosingOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("preshape.ring_dip"), "{e}");
}
