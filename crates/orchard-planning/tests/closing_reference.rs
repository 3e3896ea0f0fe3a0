//! The closing's stepping (conservative advancement with growing steps and halving) against a
//! brute-force reference written here: every actuator advanced by one tiny fixed step at a
//! time, each stopped at the first configuration where a link it moves is within the touch
//! tolerance of the object or (self-contact, for the watched objects) of another part of the
//! hand (every allowed pair of a watched object queried exactly at every step; objects
//! already in touch at the preshape not watched), or at its limit. As the rule says, the
//! first closing watches nothing; while a closing ends with objects inside other parts of the
//! hand, they are watched too and the hand closed again (at most three more times). The reference needs no speed bound and no step control, so it
//! checks that the fast path loses no contact and stops where the rule says, on the real
//! geometry of the orchard hand and the gestures of the Table 2 groups.

use nalgebra::Vector3;
use orchard_geometry::{hand_proximity, GeometryModel, ObjectGeometry};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_model::{ActuatorVector, HandModel};
use orchard_object::builtin_object;
use orchard_planning::closing::{
    close_hand, ActuatorStop, ClosingModel, ClosingOptions, ClosingStatus, ProximityOracle,
};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_target;
use orchard_planning::hand_object::GeometryOracle;

/// Largest motion of any hand point per reference step, m (the touch tolerance: a link first
/// found within it was more than it away one step before, so it does not penetrate).
const REFERENCE_STEP_M: f64 = 1e-4;
/// A bound on the distance of any hand point from any joint axis of the orchard hand, m.
const HAND_SPAN_M: f64 = 0.25;

#[derive(Debug, PartialEq, Clone, Copy)]
enum Kind {
    Held,
    Touch,
    SelfContact,
    Limit,
    Moving,
}

fn kind(s: &ActuatorStop) -> Kind {
    match s {
        ActuatorStop::Held => Kind::Held,
        ActuatorStop::Touch { .. } => Kind::Touch,
        ActuatorStop::SelfContact { .. } => Kind::SelfContact,
        ActuatorStop::Limit => Kind::Limit,
        ActuatorStop::Moving => Kind::Moving,
    }
}

/// How fast the nearest of `link`'s collision objects closes on the object per unit travel of
/// actuator `a` at `u` (m/rad, central differences of the signed distance).
fn approach_rate(
    model: &HandModel,
    geometry: &GeometryModel,
    oracle: &mut GeometryOracle<'_>,
    u: &ActuatorVector,
    a: usize,
    link: &str,
) -> f64 {
    let id = model.link_id(link).expect("a link of the model");
    let objects: Vec<usize> = (0..geometry.len())
        .filter(|&i| geometry.objects()[i].link == id)
        .collect();
    let mut gap = |du: f64| {
        let mut v = u.clone();
        v[a] += du;
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &mut kin, &model.joints_from_actuators(&v));
        oracle.update(&kin.hand_from_link);
        objects
            .iter()
            .map(|&i| oracle.proximity(i).distance())
            .fold(f64::INFINITY, f64::min)
    };
    let h = 1e-4;
    ((gap(-h) - gap(h)) / (2.0 * h)).abs()
}

/// The fixed-step reference closing: final actuator positions and stop kinds.
fn reference_closing(
    model: &HandModel,
    geometry: &GeometryModel,
    closing_model: &ClosingModel,
    oracle: &mut GeometryOracle<'_>,
    preshape: &ActuatorVector,
    synergy: &ActuatorVector,
    options: &ClosingOptions,
) -> (ActuatorVector, Vec<Kind>) {
    let n_geo = oracle.len();
    let mut watched = vec![false; n_geo];
    let mut out = reference_pass(
        model,
        geometry,
        closing_model,
        oracle,
        preshape,
        synergy,
        options,
        &watched,
    );
    for _ in 0..3 {
        // The final configuration of the last pass: which objects are inside another part.
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &mut kin, &model.joints_from_actuators(&out.0));
        oracle.update(&kin.hand_from_link);
        let mut more = false;
        for &(i, j) in geometry.pairs() {
            if hand_proximity(geometry, oracle.data(), i, j).distance()
                < -options.penetration_tolerance
            {
                for k in [i, j] {
                    if !watched[k] {
                        watched[k] = true;
                        more = true;
                    }
                }
            }
        }
        if !more {
            break;
        }
        out = reference_pass(
            model,
            geometry,
            closing_model,
            oracle,
            preshape,
            synergy,
            options,
            &watched,
        );
    }
    out
}

/// One fixed-step closing watching `watched` for self-contact.
#[allow(clippy::too_many_arguments)]
fn reference_pass(
    model: &HandModel,
    geometry: &GeometryModel,
    closing_model: &ClosingModel,
    oracle: &mut GeometryOracle<'_>,
    preshape: &ActuatorVector,
    synergy: &ActuatorVector,
    options: &ClosingOptions,
    watched: &[bool],
) -> (ActuatorVector, Vec<Kind>) {
    let n_act = model.actuator_count();
    let limits = &closing_model.bounds().limits;
    let fastest = synergy.as_slice().iter().copied().fold(0.0, f64::max);
    let dt = REFERENCE_STEP_M / (HAND_SPAN_M * fastest.max(1e-12));
    let mut u = preshape.clone();
    let mut stops: Vec<Option<Kind>> = (0..n_act)
        .map(|a| (synergy[a] == 0.0).then_some(Kind::Held))
        .collect();
    let mut data = KinematicsData::new(model);
    let mut watched = watched.to_vec();
    let mut first = true;
    for _ in 0..200_000 {
        forward_kinematics(model, &mut data, &model.joints_from_actuators(&u));
        oracle.update(&data.hand_from_link);
        let d: Vec<f64> = (0..oracle.len()).map(|i| oracle.distance(i)).collect();
        // Exact distances of every allowed pair of hand objects, per watched object the least.
        let mut self_d = vec![f64::INFINITY; oracle.len()];
        for &(i, j) in geometry.pairs() {
            let dist = hand_proximity(geometry, oracle.data(), i, j).distance();
            self_d[i] = self_d[i].min(dist);
            self_d[j] = self_d[j].min(dist);
        }
        if first {
            // Objects in touch at the preshape are not watched.
            for (w, sd) in watched.iter_mut().zip(&self_d) {
                if *sd <= options.touch_tolerance {
                    *w = false;
                }
            }
            first = false;
        }
        let self_touch: Vec<bool> = (0..oracle.len())
            .map(|i| watched[i] && self_d[i] <= options.touch_tolerance)
            .collect();
        for a in 0..n_act {
            if stops[a].is_some() {
                continue;
            }
            let touches = (0..oracle.len())
                .any(|i| d[i] <= options.touch_tolerance && closing_model.moves(a, oracle.link(i)));
            let self_touches =
                (0..oracle.len()).any(|i| self_touch[i] && closing_model.moves(a, oracle.link(i)));
            if touches {
                stops[a] = Some(Kind::Touch);
            } else if self_touches {
                stops[a] = Some(Kind::SelfContact);
            } else if u[a] >= limits[a].upper - 1e-12 {
                stops[a] = Some(Kind::Limit);
            }
        }
        if stops.iter().all(Option::is_some) {
            break;
        }
        for a in 0..n_act {
            if stops[a].is_none() {
                u[a] = (u[a] + dt * synergy[a]).min(limits[a].upper);
            }
        }
    }
    let kinds = stops
        .into_iter()
        .map(|s| s.unwrap_or(Kind::Moving))
        .collect();
    (u, kinds)
}

#[test]
fn closing_each_table2_gesture_stops_where_a_fixed_fine_step_reference_stops() {
    let model = orchard_hand();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let closing_model = ClosingModel::new(&model).unwrap();
    let library = GestureLibrary::builtin();
    let options = ClosingOptions::default();
    let mut compared = 0;
    for row in library.table2() {
        let object = builtin_object(&row.object).unwrap();
        let resolved = library
            .gesture(&row.gesture)
            .unwrap()
            .validate_for(&model)
            .unwrap();
        let target = plan_target(&resolved, &object).unwrap();
        let object_geometry = ObjectGeometry::new(object.shape().unwrap()).unwrap();
        // The nominal placement, and for a pinch and an enveloping grasp an offset of the
        // search's size.
        let mut offsets = vec![Vector3::zeros()];
        match row.group.as_str() {
            "a" => offsets.push(Vector3::new(-0.003, 0.004, -0.004)),
            // Off the palm the fruit rests on (-y_H) and the thumb below it (-z_H).
            "e" => offsets.push(Vector3::new(0.003, -0.004, 0.004)),
            _ => {}
        }
        for offset in offsets {
            let mut pose = target.nominal_hand_from_object;
            pose.translation.vector += offset;
            let label = format!("group {} at {offset:?}", row.group);
            let mut oracle = GeometryOracle::new(&geometry, &object_geometry, pose);
            let mut kin = KinematicsData::new(&model);
            let fast = close_hand(
                &model,
                &closing_model,
                &mut kin,
                &mut oracle,
                &target.preshape,
                &target.synergy,
                &options,
            )
            .unwrap();
            if fast.status != ClosingStatus::Closed {
                // A preshape inside the object: the reference has nothing to compare.
                assert!(
                    matches!(fast.status, ClosingStatus::PreshapePenetrates { .. }),
                    "{label}: {:?}",
                    fast.status
                );
                continue;
            }
            let mut oracle = GeometryOracle::new(&geometry, &object_geometry, pose);
            let (u_ref, kinds_ref) = reference_closing(
                &model,
                &geometry,
                &closing_model,
                &mut oracle,
                &target.preshape,
                &target.synergy,
                &options,
            );
            let kinds_fast: Vec<Kind> = fast.stops.iter().map(kind).collect();
            assert_eq!(kinds_fast, kinds_ref, "{label}");
            for a in 0..model.actuator_count() {
                // Both stop inside the touch band of 0.1 mm, the reference within one 0.1 mm
                // step: 0.25 mm of approach. In actuator travel that is 0.025 rad at a lever of
                // 10 mm; where the touching link closes more slowly on the object (a fruit
                // resting on a proximal phalanx near its joint axis, a grazing pad), it is
                // 0.25 mm over the link's measured approach rate at the fast stop. A joint
                // distal to others that stopped elsewhere meets the object elsewhere too: the
                // differences of the actuators that also move its touching link add on (the
                // angles of a planar finger chain add up along it).
                let du = (fast.actuator_positions[a] - u_ref[a]).abs();
                let bound = match &fast.stops[a] {
                    ActuatorStop::Touch { link } => {
                        let rate = approach_rate(
                            &model,
                            &geometry,
                            &mut oracle,
                            &fast.actuator_positions,
                            a,
                            link,
                        );
                        let id = model.link_id(link).expect("a link of the model");
                        let upstream: f64 = (0..model.actuator_count())
                            .filter(|&b| b != a && closing_model.moves(b, id))
                            .map(|b| (fast.actuator_positions[b] - u_ref[b]).abs())
                            .sum();
                        0.025f64.max(2.5e-4 / rate).min(0.1) + upstream
                    }
                    _ => 0.025,
                };
                assert!(
                    du <= bound,
                    "{label}: actuator {a} differs by {du} (bound {bound})"
                );
            }
            // And nothing penetrates deeper than the tolerance.
            let deepest = fast.distances.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                deepest >= -options.penetration_tolerance - 1e-12,
                "{label}: {deepest}"
            );
            compared += 1;
        }
    }
    assert!(compared >= 9, "{compared} closings compared");
}

#[test]
fn a_hand_closing_on_nothing_stops_its_fingers_at_the_palm_instead_of_passing_through() {
    // The branch grasp closed with the object far away: every finger closes to its limits.
    let model = orchard_hand();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let closing_model = ClosingModel::new(&model).unwrap();
    let library = GestureLibrary::builtin();
    let object = builtin_object("branch_8").unwrap();
    let gesture = library
        .gesture("branch_grasp")
        .unwrap()
        .validate_for(&model)
        .unwrap();
    let target = plan_target(&gesture, &object).unwrap();
    let object_geometry = ObjectGeometry::new(object.shape().unwrap()).unwrap();
    let mut far = target.nominal_hand_from_object;
    far.translation.vector += Vector3::new(10.0, 10.0, 10.0);
    let close = |self_contact: bool| {
        let mut oracle = GeometryOracle::new(&geometry, &object_geometry, far);
        let mut kin = KinematicsData::new(&model);
        let options = ClosingOptions {
            self_contact,
            ..ClosingOptions::default()
        };
        let c = close_hand(
            &model,
            &closing_model,
            &mut kin,
            &mut oracle,
            &target.preshape,
            &target.synergy,
            &options,
        )
        .unwrap();
        oracle.update(&kin.hand_from_link);
        let deepest = geometry
            .pairs()
            .iter()
            .map(|&(i, j)| hand_proximity(&geometry, oracle.data(), i, j).distance())
            .fold(f64::INFINITY, f64::min);
        (c, deepest)
    };
    let tol = ClosingOptions::default().penetration_tolerance;
    let (through, deepest_through) = close(false);
    assert_eq!(through.status, ClosingStatus::Closed);
    assert!(
        deepest_through < -1e-3,
        "without self-contact a finger ends inside the hand: {deepest_through}"
    );
    let (stopped, deepest_stopped) = close(true);
    assert_eq!(stopped.status, ClosingStatus::Closed);
    assert!(
        stopped
            .stops
            .iter()
            .any(|s| matches!(s, ActuatorStop::SelfContact { .. })),
        "{:?}",
        stopped.stops
    );
    assert!(
        deepest_stopped >= -tol - 1e-9,
        "with self-contact nothing penetrates deeper than the tolerance: {deepest_stopped}"
    );
    // Nothing touches the object in either closing.
    assert!(stopped
        .stops
        .iter()
        .all(|s| !matches!(s, ActuatorStop::Touch { .. })));
}
