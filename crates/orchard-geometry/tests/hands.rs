//! The geometry model of the orchard hand and of a URDF hand: segment labels, the pad split,
//! collision pairs, self-collision at rest and in a closed fist.

use nalgebra::{Isometry3, Point3, Vector3};
use orchard_geometry::*;
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::{HandModel, JointVector, LinkId};

fn orchard() -> (HandModel, GeometryModel) {
    let model = orchard_model::orchard_hand();
    let geometry = GeometryModel::from_hand(&model).expect("orchard geometry");
    (model, geometry)
}

fn placed(
    model: &HandModel,
    geometry: &GeometryModel,
    q: &JointVector,
) -> (KinematicsData, GeometryData) {
    let mut kd = KinematicsData::new(model);
    forward_kinematics(model, &mut kd, q);
    let mut gd = GeometryData::new(geometry);
    gd.update(geometry, &kd.hand_from_link);
    (kd, gd)
}

#[test]
fn every_orchard_finger_has_proximal_middle_distal_and_fingertip_objects_and_the_palm_is_palm() {
    let (model, geometry) = orchard();
    assert!(geometry.warnings().is_empty(), "{:?}", geometry.warnings());
    for (f, finger) in model.fingers().iter().enumerate() {
        let segments: Vec<Segment> = geometry
            .finger_objects(f)
            .iter()
            .map(|&i| geometry.objects()[i].segment)
            .collect();
        for s in [
            Segment::Knuckle,
            Segment::Proximal,
            Segment::Middle,
            Segment::Distal,
            Segment::Fingertip,
        ] {
            assert_eq!(
                segments.iter().filter(|&&x| x == s).count(),
                1,
                "finger {}: {s:?} in {segments:?}",
                finger.name
            );
        }
    }
    let palm = geometry.palm_objects();
    assert_eq!(palm.len(), 1);
    let p = &geometry.objects()[palm[0]];
    assert_eq!(
        (p.name.as_str(), p.segment, p.finger),
        ("palm", Segment::Palm, None)
    );
    // Named links carry their phalanx: the chain rule gives the model's own names.
    for (i, o) in geometry.objects().iter().enumerate() {
        let link = &model.links()[o.link.0].name;
        let expected = match link.rsplit('_').next().unwrap() {
            "palm" => Segment::Palm,
            "knuckle" => Segment::Knuckle,
            "proximal" => Segment::Proximal,
            "middle" => Segment::Middle,
            "distal" if o.name.ends_with("/pad") => Segment::Fingertip,
            "distal" => Segment::Distal,
            other => panic!("unexpected link {other}"),
        };
        assert_eq!(o.segment, expected, "object {i} {}", o.name);
    }
}

#[test]
fn the_orchard_pad_is_the_distal_capsule_beyond_one_pad_radius_from_its_end() {
    let (model, geometry) = orchard();
    let f = model
        .fingers()
        .iter()
        .position(|f| f.name == "index")
        .unwrap();
    let objects = geometry.finger_objects(f);
    let distal = objects
        .iter()
        .copied()
        .find(|&i| geometry.objects()[i].segment == Segment::Distal)
        .unwrap();
    let pad = objects
        .iter()
        .copied()
        .find(|&i| geometry.objects()[i].segment == Segment::Fingertip)
        .unwrap();
    // Model file: distal capsule (0,0,0)-(20,0,5.5) mm, r 10 mm, pad radius 10 mm; the split is
    // 10 mm back from the end along the axis: at (L - 10)/L of the segment, L = sqrt(20^2+5.5^2).
    let length = (20.0f64.powi(2) + 5.5f64.powi(2)).sqrt();
    let split = Point3::new(20.0, 0.0, 5.5) * ((length - 10.0) / length) * 1e-3;
    match (
        &geometry.objects()[distal].shape,
        &geometry.objects()[pad].shape,
    ) {
        (
            HandShape::Capsule { a, b, radius },
            HandShape::Capsule {
                a: a2,
                b: b2,
                radius: r2,
            },
        ) => {
            assert!((a - Point3::origin()).norm() < 1e-15);
            assert!((b - split).norm() < 1e-15, "{b} vs {split}");
            assert!((a2 - split).norm() < 1e-15);
            assert!((b2 - Point3::new(0.02, 0.0, 0.0055)).norm() < 1e-15);
            assert_eq!((*radius, *r2), (0.01, 0.01));
        }
        other => panic!("{other:?}"),
    }
    // The tip point (30, 0, 5.5) mm is on the pad; the distal joint centre is not.
    assert_eq!(
        geometry.segment_at(distal, &Point3::new(0.03, 0.0, 0.0055)),
        Segment::Fingertip
    );
    assert_eq!(
        geometry.segment_at(pad, &Point3::new(0.0, -0.01, 0.0)),
        Segment::Distal
    );
    assert_eq!(
        geometry.segment_at(pad, &Point3::new(0.015, 0.01, 0.004)),
        Segment::Fingertip
    );
}

#[test]
fn pairs_skip_adjacent_links_and_the_knuckles_and_proximals_on_the_palm() {
    let (model, geometry) = orchard();
    let id = |name: &str| {
        geometry
            .objects()
            .iter()
            .position(|o| o.name == name)
            .unwrap()
    };
    for (a, b, allowed) in [
        ("index_proximal", "middle_proximal", true),
        ("index_distal/pad", "thumb_distal/pad", true),
        ("index_proximal", "index_distal", true),
        ("index_knuckle", "index_middle", true),
        ("palm", "index_middle", true),
        ("palm", "thumb_distal/pad", true),
        ("palm", "index_knuckle", false),
        ("palm", "thumb_proximal", false),
        ("palm", "middle_knuckle", false),
        ("index_proximal", "index_middle", false),
        ("index_middle", "index_distal/pad", false),
        ("index_distal", "index_distal/pad", false),
        ("middle_knuckle", "middle_proximal", false),
    ] {
        assert_eq!(geometry.is_allowed_pair(id(a), id(b)), allowed, "{a} - {b}");
    }
    // The excluded proximal-palm pair really overlaps at rest (why it is excluded): the index
    // MCP joint is 6 mm beyond the palm's distal edge, the capsule radius is 12 mm.
    let (_, gd) = placed(&model, &geometry, &model.zero_joints());
    let p = hand_proximity(&geometry, &gd, id("palm"), id("index_proximal"));
    assert!((p.distance() + 0.006).abs() < 1e-12, "{}", p.distance());
}

#[test]
fn the_orchard_hand_at_rest_has_no_self_collision_among_allowed_pairs() {
    let (model, geometry) = orchard();
    let (_, gd) = placed(&model, &geometry, &model.zero_joints());
    assert_eq!(self_collisions(&geometry, &gd, 0.0), vec![]);
    // By hand: the middle and ring MCP joints are at (11, 0, -4) and (6, 0, 21) mm (finger bases
    // (0, 0, 0) and (-5, 0, 25), plus a = 11 mm along x_H and d = 4 mm toward -z_H); both
    // proximal capsules run along u = (42, 0, -5.5) mm, so their axes are parallel, offset by
    // v = (-5, 0, 25) mm, overlapping along u: gap = |v - (v.u)u| - 2 x 12 mm.
    let id = |name: &str| {
        geometry
            .objects()
            .iter()
            .position(|o| o.name == name)
            .unwrap()
    };
    let v: Vector3<f64> = Vector3::new(-5.0, 0.0, 25.0);
    let u = Vector3::new(42.0, 0.0, -5.5).normalize();
    let gap = ((v - u * v.dot(&u)).norm() - 24.0) * 1e-3;
    let p = hand_proximity(&geometry, &gd, id("middle_proximal"), id("ring_proximal"));
    assert!(
        (p.distance() - gap).abs() < 1e-12,
        "{} vs {gap}",
        p.distance()
    );
    assert!(gap > 0.0 && gap < 2e-4, "{gap}");
}

#[test]
fn a_closed_fist_drives_the_pads_into_the_palm_by_42_sin_10_degrees_mm() {
    let (model, geometry) = orchard();
    // Every flexion joint at its upper limit, swings at 0.
    let mut q = model.zero_joints();
    for (k, name) in model.dof_names().iter().enumerate() {
        if !name.ends_with("swing") {
            q[k] = model.joint_limits()[k].upper;
        }
    }
    let (kd, gd) = placed(&model, &geometry, &q);
    let collisions = self_collisions(&geometry, &gd, 0.0);
    assert!(!collisions.is_empty());
    let id = |name: &str| {
        geometry
            .objects()
            .iter()
            .position(|o| o.name == name)
            .unwrap()
    };
    // By hand, in the index finger's flexion plane (parallel to the x-y plane of H): MCP joint
    // at (x, y) = (6, 0) mm; flexion 90, +100, +80 deg, so the proximal phalanx (42 mm) points
    // along -y, the middle one (42 mm) at 190 deg from +x toward -y, putting the DIP joint at
    // (6 - 42 cos 10, -42 + 42 sin 10) mm, and the distal phalanx along +y. The pad capsule's
    // end (20 mm along the distal x axis) is at y = -22 + 42 sin 10 mm, x = -35.4 mm and
    // z = -41 mm, inside the palm box's x and z range and below its face y = -12 mm, so
    // signed distance = (-12 - y_end) - 10 mm (the pad radius) = -42 sin 10 mm = -7.29 mm.
    let expected = -0.042 * 10f64.to_radians().sin();
    let (i, j) = (id("palm"), id("index_distal/pad"));
    let hit = collisions
        .iter()
        .find(|c| (c.0, c.1) == (i, j))
        .expect("the index pad hits the palm")
        .2;
    assert!(
        (hit.distance() - expected).abs() < 1e-12,
        "{} vs {expected}",
        hit.distance()
    );
    // Seen from the pad (the hand object j): its deepest point is the fingertip point, the
    // pad's outward normal there points at the palm (+y_H).
    let from_pad = hand_proximity(&geometry, &gd, j, i);
    let tip = kd.hand_from_link[model.link_id("index_tip").unwrap().0] * Point3::origin();
    assert!((from_pad.point_on_hand_h() - tip).norm() < 1e-12);
    assert!((from_pad.normal_h() - Vector3::y()).norm() < 1e-12);
}

#[test]
fn placements_follow_forward_kinematics() {
    let (model, geometry) = orchard();
    let mut q = model.zero_joints();
    for k in 0..q.len() {
        q[k] = 0.5 * (model.joint_limits()[k].lower + model.joint_limits()[k].upper);
    }
    let (kd, gd) = placed(&model, &geometry, &q);
    for (i, o) in geometry.objects().iter().enumerate() {
        let link = kd.hand_from_link[o.link.0];
        if let HandShape::Capsule { a, b, .. } = o.shape {
            let (ah, bh) = gd.core_h(i);
            assert!((ah - link * a).norm() < 1e-15 && (bh - link * b).norm() < 1e-15);
        }
        let expected: Isometry3<f64> = link * o.shape.link_from_shape();
        assert!(
            (gd.hand_from_shape(i).translation.vector - expected.translation.vector).norm() < 1e-15
        );
    }
}

#[test]
fn allegro_links_are_labelled_by_chain_position_and_its_meshes_are_skipped_with_warnings() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/urdf/allegro_hand_r.urdf");
    let model = orchard_model::urdf::load_urdf(&path).expect("allegro loads");
    let geometry = GeometryModel::from_hand(&model).expect("allegro geometry");
    assert!(geometry.is_empty(), "every Allegro collision is a mesh");
    let meshes = model
        .links()
        .iter()
        .map(|l| l.collision.len())
        .sum::<usize>();
    assert_eq!(meshes, 21);
    let skipped = geometry
        .warnings()
        .iter()
        .filter(|w| w.message.contains("skipped"))
        .count();
    let no_pad = geometry
        .warnings()
        .iter()
        .filter(|w| w.message.contains("no fingertip"))
        .count();
    assert_eq!((skipped, no_pad), (21, 4));
    let label = |name: &str| geometry.link_label(model.link_id(name).unwrap());
    assert_eq!(label("base_link").segment, Segment::Palm);
    assert_eq!(label("base_link").finger, None);
    for (f, role) in [
        ("if", "index"),
        ("mf", "middle"),
        ("pf", "ring"),
        ("th", "thumb"),
    ] {
        let finger = model.fingers().iter().position(|x| x.name == role).unwrap();
        for (k, s) in [
            (1, Segment::Knuckle),
            (2, Segment::Proximal),
            (3, Segment::Middle),
            (4, Segment::Distal),
            (5, Segment::Distal),
        ] {
            let l = label(&format!("{f}{k}"));
            assert_eq!((l.finger, l.segment), (Some(finger), s), "{f}{k}");
        }
        // xx5 is fixed to xx4: one rigid body.
        assert_eq!(
            label(&format!("{f}5")).body,
            model.link_id(&format!("{f}4")).unwrap()
        );
    }
    assert_eq!(geometry.link_label(LinkId(0)).segment, Segment::Palm);
}
