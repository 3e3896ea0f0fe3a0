//! The bounding-ball broad phase of compounds of primitives against the plain definition: a
//! compound's proximity is the least over its parts (the first part among equal ones), each
//! part queried on its own at its placed pose.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use orchard_geometry::{object_proximity, GeometryData, GeometryModel, Proximity};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_object::{builtin_object, Shape};
use rand::{Rng, SeedableRng};

fn least_over_parts(
    geometry: &GeometryModel,
    data: &GeometryData,
    i: usize,
    parts: &[(Isometry3<f64>, Shape)],
    pose: &Isometry3<f64>,
) -> Proximity {
    let mut best: Option<Proximity> = None;
    for (frame_from_part, part) in parts {
        let p = object_proximity(geometry, data, i, part, &(pose * frame_from_part));
        if best.is_none_or(|b| p.distance() < b.distance()) {
            best = Some(p);
        }
    }
    best.unwrap()
}

#[test]
fn a_compound_of_primitives_gives_exactly_the_least_proximity_over_its_parts() {
    let model = orchard_model::orchard_hand();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let mut q = model.zero_joints();
    for (k, l) in model.joint_limits().iter().enumerate() {
        q[k] = 0.5 * (l.lower + l.upper);
    }
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &mut kin, &q);
    let mut data = GeometryData::new(&geometry);
    data.update(&geometry, &kin.hand_from_link);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut penetrating = 0;
    for name in ["scissors", "pruning_shears"] {
        let object = builtin_object(name).unwrap();
        let shape = object.shape().unwrap();
        let Shape::Compound(parts) = shape else {
            panic!("{name} is a compound");
        };
        for _ in 0..60 {
            // Placements in and around the half-closed hand.
            let pose = Isometry3::from_parts(
                Translation3::new(
                    rng.random_range(-0.06..0.06),
                    rng.random_range(-0.12..0.0),
                    rng.random_range(-0.06..0.06),
                ),
                UnitQuaternion::from_euler_angles(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-1.5..1.5),
                    rng.random_range(-3.0..3.0),
                ),
            );
            for i in 0..geometry.len() {
                let fast = object_proximity(&geometry, &data, i, shape, &pose);
                let plain = least_over_parts(&geometry, &data, i, parts, &pose);
                assert_eq!(fast, plain, "{name}, object {i}, pose {pose:?}");
                if fast.is_penetrating() {
                    penetrating += 1;
                }
            }
        }
    }
    // Both sides of the surface were exercised.
    assert!(penetrating > 10, "{penetrating}");
}
