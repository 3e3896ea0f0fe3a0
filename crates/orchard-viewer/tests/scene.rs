//! The scene and the page without a browser. Truths: the geometry crate's own placement of the
//! primitives, the unoptimised reference FK, the materials file's friction coefficient, the
//! coupling identity, and JSON round trips of the page's embedded scene.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orchard_geometry::{GeometryData, GeometryModel};
use orchard_kinematics::{forward_kinematics_reference, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_model::{ActuatorVector, JointVector};
use orchard_object::{Shape, TriMesh};
use orchard_viewer::scene::{actuators_for, object_scene_shape};
use orchard_viewer::{
    page_html, scene_at, view_scene, Pose, SceneShape, Server, ViewContent, ViewRequest,
    ViewerError, ViewerScene,
};

fn rest_scene() -> ViewerScene {
    view_scene(&orchard_hand(), &ViewRequest::new(ViewContent::Rest)).unwrap()
}

/// The tree of the scene evaluated here (the page's algorithm, in Rust): hand_from_link.
fn tree_fk(scene: &ViewerScene, u: &[f64]) -> Vec<Isometry3<f64>> {
    let mut q = vec![0.0; scene.dofs.len()];
    for d in &scene.coupling {
        q[d.dof] = d.ratio * u[d.actuator] + d.offset;
    }
    let mut poses = vec![Isometry3::identity(); scene.links.len()];
    for j in &scene.joints {
        let motion = match (j.kind, j.axis, j.dof) {
            ("revolute" | "continuous", Some(a), Some(dof)) => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(
                    &nalgebra::Unit::new_normalize(Vector3::from(a)),
                    q[dof],
                ),
            ),
            ("prismatic", Some(a), Some(dof)) => {
                Isometry3::translation(a[0] * q[dof], a[1] * q[dof], a[2] * q[dof])
            }
            ("fixed", None, None) => Isometry3::identity(),
            other => panic!("joint {}: inconsistent {other:?}", j.name),
        };
        poses[j.child] = poses[j.parent] * j.origin.isometry() * motion;
    }
    poses
}

fn reference_fk(u: &[f64]) -> Vec<Isometry3<f64>> {
    let model = orchard_hand();
    let q = model.joints_from_actuators(&ActuatorVector::from_vec(u.to_vec()));
    let mut kin = KinematicsData::new(&model);
    forward_kinematics_reference(&model, &mut kin, &q);
    kin.hand_from_link.clone()
}

fn max_pose_error(a: &[Isometry3<f64>], b: &[Isometry3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let dt = (x.translation.vector - y.translation.vector).amax();
            let dr = x.rotation.angle_to(&y.rotation);
            dt.max(dr)
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_exported_tree_reproduces_the_reference_fk_at_every_check_sample() {
    let scene = rest_scene();
    assert!(scene.fk_check.len() >= 5);
    for s in &scene.fk_check {
        let tree = tree_fk(&scene, &s.actuators);
        let reference = reference_fk(&s.actuators);
        assert!(max_pose_error(&tree, &reference) < 1e-12);
        // ...and the samples the page checks itself against are those poses.
        let carried: Vec<Isometry3<f64>> = s.hand_from_link.iter().map(Pose::isometry).collect();
        assert!(max_pose_error(&carried, &reference) < 1e-12);
    }
}

#[test]
fn primitives_placed_by_their_link_pose_are_where_the_geometry_crate_puts_them() {
    let model = orchard_hand();
    let scene = rest_scene();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    assert_eq!(scene.shapes.len(), geometry.len());
    let u = &scene.fk_check.last().unwrap().actuators;
    let poses = tree_fk(&scene, u);
    let q = model.joints_from_actuators(&ActuatorVector::from_vec(u.clone()));
    let mut kin = KinematicsData::new(&model);
    forward_kinematics_reference(&model, &mut kin, &q);
    let mut data = GeometryData::new(&geometry);
    data.update(&geometry, &kin.hand_from_link);
    for (i, s) in scene.shapes.iter().enumerate() {
        let link = &poses[s.link];
        match &s.shape {
            SceneShape::Capsule { a, b, .. } => {
                let (ga, gb) = data.core_h(i);
                assert!((link * Point3::from(*a) - ga).norm() < 1e-12, "{}", s.name);
                assert!((link * Point3::from(*b) - gb).norm() < 1e-12, "{}", s.name);
            }
            SceneShape::Sphere { center, .. } => {
                let (ga, _) = data.core_h(i);
                assert!(
                    (link * Point3::from(*center) - ga).norm() < 1e-12,
                    "{}",
                    s.name
                );
            }
            SceneShape::Box { pose, .. } | SceneShape::Cylinder { pose, .. } => {
                let placed = link * pose.isometry();
                let err = max_pose_error(&[placed], &[*data.hand_from_shape(i)]);
                assert!(err < 1e-12, "{}: {err}", s.name);
            }
            other => panic!("{}: unexpected hand shape {other:?}", s.name),
        }
    }
    // The orchard hand has a pad on each of its four fingers.
    let pads = scene
        .shapes
        .iter()
        .filter(|s| s.name.ends_with("/pad"))
        .count();
    assert_eq!(pads, 4);
}

#[test]
fn slider_ranges_are_the_feasible_actuator_ranges_and_the_sliders_start_where_the_coupling_gives_the_joints(
) {
    let model = orchard_hand();
    let scene = rest_scene();
    let ranges = orchard_model::feasible_actuator_ranges(&model).unwrap();
    for (a, r) in scene.actuators.iter().zip(&ranges) {
        assert_eq!(a.range, [r.lower, r.upper], "{}", a.name);
    }
    // A joint vector that obeys the coupling gives back its actuator vector.
    let u: Vec<f64> = scene
        .actuators
        .iter()
        .map(|a| a.range[0] + 0.3 * (a.range[1] - a.range[0]))
        .collect();
    let q = model.joints_from_actuators(&ActuatorVector::from_vec(u.clone()));
    let ranges: Vec<[f64; 2]> = scene.actuators.iter().map(|a| a.range).collect();
    let back = actuators_for(&model, &q, &ranges);
    for (x, y) in back.as_slice().iter().zip(&u) {
        assert!((x - y).abs() < 1e-14, "{x} vs {y}");
    }
    // The coupled swing: one actuator drives two joints.
    assert!(scene.actuators.iter().any(|a| a.joints.len() == 2));
}

#[test]
fn a_configuration_of_the_wrong_length_or_with_nan_is_an_error_naming_the_field() {
    let model = orchard_hand();
    let e = scene_at(&model, &JointVector::from_vec(vec![0.0; 3]), "t").unwrap_err();
    assert!(
        matches!(&e, ViewerError::Invalid { field, .. } if field == "joints"),
        "{e}"
    );
    let mut q = model.zero_joints();
    q[2] = f64::NAN;
    let e = scene_at(&model, &q, "t").unwrap_err();
    let name = model.dof_names()[2].to_string();
    assert!(e.to_string().contains(&format!("joints.{name}")), "{e}");
}

#[test]
fn a_non_finite_number_in_a_scene_is_refused_by_the_page_naming_the_field() {
    let mut scene = rest_scene();
    scene.display.cone_height_m = f64::INFINITY;
    let e = page_html(&scene).unwrap_err();
    assert!(e.to_string().contains("scene.display"), "{e}");
}

/// The scene embedded in a page, parsed back.
fn embedded_scene(page: &str) -> serde_json::Value {
    let start = page
        .find(r#"<script type="application/json" id="orchard-scene">"#)
        .unwrap();
    let rest = &page[start..];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    serde_json::from_str(body).unwrap()
}

#[test]
fn the_page_is_self_contained_and_carries_the_scene_unchanged() {
    let mut scene = rest_scene();
    scene.title = "a </script><b>title</b> & more".into();
    let page = page_html(&scene).unwrap();
    // No element loads anything: no src attribute, and the import map holds data: URLs only.
    assert!(!page.contains(" src="), "an element with a src attribute");
    assert_eq!(page.matches(r#"<script type="importmap">"#).count(), 1);
    let map_start = page.find(r#"<script type="importmap">"#).unwrap() + 25;
    let map_end = map_start + page[map_start..].find("</script>").unwrap();
    let map: serde_json::Value = serde_json::from_str(&page[map_start..map_end]).unwrap();
    let imports = map["imports"].as_object().unwrap();
    assert_eq!(imports.len(), 2);
    for (name, url) in imports {
        assert!(
            url.as_str()
                .unwrap()
                .starts_with("data:text/javascript;base64,"),
            "{name}"
        );
    }
    // The title is escaped where it is HTML, and the JSON cannot end its script element.
    assert!(page.contains("<title>a &lt;/script&gt;&lt;b&gt;title&lt;/b&gt; &amp; more</title>"));
    let back = embedded_scene(&page);
    assert_eq!(back, serde_json::to_value(&scene).unwrap());
    // The licence of the vendored three.js is in the page.
    assert!(page.contains("three.js 0.160.1"));
    assert!(page.contains("Permission is hereby granted"));
}

#[test]
fn object_shapes_keep_their_placement_and_mesh_triangles() {
    let sphere = Shape::Sphere { radius: 0.02 };
    let offset = Isometry3::translation(0.1, -0.2, 0.3);
    let compound = Shape::Compound(vec![(offset, sphere)]);
    match object_scene_shape(&compound) {
        SceneShape::Compound { parts } => match &parts[0] {
            SceneShape::Sphere { center, radius } => {
                assert_eq!(*center, [0.1, -0.2, 0.3]);
                assert_eq!(*radius, 0.02);
            }
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    }
    let tetra = TriMesh::new(
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.01, 0.0, 0.0),
            Point3::new(0.0, 0.01, 0.0),
            Point3::new(0.0, 0.0, 0.01),
        ],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    )
    .unwrap();
    match object_scene_shape(&Shape::Mesh(std::sync::Arc::new(tetra.clone()))) {
        SceneShape::Mesh {
            vertices,
            triangles,
        } => {
            assert_eq!(triangles, tetra.triangles);
            assert_eq!(vertices[3], [0.0, 0.0, 0.01]);
        }
        other => panic!("{other:?}"),
    }
    // A capsule along z of half-length h is the segment (0, 0, -h)-(0, 0, h).
    match object_scene_shape(&Shape::Capsule {
        radius: 0.01,
        half_length: 0.05,
    }) {
        SceneShape::Capsule { a, b, radius } => {
            assert_eq!((a, b, radius), ([0.0, 0.0, -0.05], [0.0, 0.0, 0.05], 0.01));
        }
        other => panic!("{other:?}"),
    }
}

fn request(port: u16, text: &str) -> String {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    s.write_all(text.as_bytes()).unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    out
}

#[test]
fn the_server_listens_on_loopback_only_and_serves_the_page_and_the_scene() {
    let server = Server::bind(0, "<html>page</html>".into(), "{\"a\":1}".into()).unwrap();
    let addr = server.local_addr().unwrap();
    assert!(addr.ip().is_loopback(), "{addr}");
    let port = addr.port();
    let t = std::thread::spawn(move || {
        for _ in 0..4 {
            server.serve_one().unwrap();
        }
    });
    let page = request(port, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
    assert!(page.starts_with("HTTP/1.1 200 OK\r\n"), "{page}");
    assert!(page.contains("Content-Length: 17\r\n") && page.ends_with("<html>page</html>"));
    let scene = request(port, "GET /scene.json HTTP/1.1\r\n\r\n");
    assert!(scene.contains("application/json") && scene.ends_with("{\"a\":1}"));
    let missing = request(port, "GET /elsewhere HTTP/1.1\r\n\r\n");
    assert!(missing.starts_with("HTTP/1.1 404"), "{missing}");
    let post = request(port, "POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
    assert!(post.starts_with("HTTP/1.1 405"), "{post}");
    t.join().unwrap();
}

#[test]
fn a_planned_pinch_puts_the_object_at_the_plans_pose_with_the_materials_friction_on_every_cone() {
    use orchard_planning::gesture::GestureLibrary;
    use orchard_planning::gesture_plan::plan_gesture;
    use orchard_planning::plan::PlanOptions;
    let model = orchard_hand();
    let object = orchard_object::builtin_object("cherry_tomato_26").unwrap();
    let plan = plan_gesture(
        &model,
        &GestureLibrary::builtin(),
        "two_finger_pinch",
        &object,
        &PlanOptions::default(),
    )
    .unwrap();
    let scene = orchard_viewer::scene_from_plan(&model, &plan, &object).unwrap();
    let o = scene.object.as_ref().unwrap();
    assert_eq!(o.hand_from_object.translation, plan.object_position_h);
    let w = plan.object_orientation_h;
    let r = o.hand_from_object.rotation_wxyz;
    let dot: f64 = (0..4).map(|k| w[k] * r[k]).sum();
    assert!((dot.abs() - 1.0).abs() < 1e-12, "{w:?} vs {r:?}");
    assert!(matches!(o.shape, SceneShape::Sphere { radius, .. } if (radius - 0.013).abs() < 1e-12));
    // Every contact, with the friction of the pad on tomato skin from the materials file.
    let lib = orchard_contact::MaterialLibrary::builtin();
    let pad = lib.defaults().unwrap().pad_material.clone();
    let mu = lib.friction(&pad, object.material().unwrap()).unwrap();
    assert_eq!(scene.contacts.len(), plan.contacts.len());
    assert!(scene.contacts.len() >= 2);
    for (c, p) in scene.contacts.iter().zip(&plan.contacts) {
        assert_eq!(c.mu, Some(mu), "{}", c.label);
        assert_eq!(c.position_h, p.position_h);
        assert_eq!(c.force_h, p.force_h);
    }
    // The longest arrow is 0.8 times the tomato's radius (13 mm) long, within 10-40 mm.
    let longest = scene
        .contacts
        .iter()
        .filter_map(|c| c.force_h)
        .map(|f| Vector3::from(f).norm() * scene.display.force_scale_m_per_n)
        .fold(0.0, f64::max);
    assert!((longest - 0.0104).abs() < 1e-12, "{longest}");
    // The sliders start at the plan's actuator positions.
    for (a, u) in scene.actuators.iter().zip(&scene.initial_actuators) {
        assert_eq!(*u, plan.actuators[&a.name], "{}", a.name);
    }
}
