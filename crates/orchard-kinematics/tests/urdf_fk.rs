//! Forward kinematics of imported URDF models against an independent evaluation of the URDF:
//! the XML is read here with roxmltree and every link pose is composed from the joints'
//! `xyz`/`rpy`/`axis` with plain 4x4 matrices (Rodrigues' formula for the joint rotation), then
//! compared with `orchard_kinematics::forward_kinematics` on the imported model for random joint
//! configurations. Mimic joints are evaluated from their `<mimic>` element here and through the
//! model's coupling there.

use std::collections::HashMap;
use std::path::PathBuf;

use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::urdf::{from_urdf_str, load_urdf};
use orchard_model::{ActuatorVector, HandModel, ModelSource};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type M4 = [[f64; 4]; 4];

fn identity() -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn from_rt(r: [[f64; 3]; 3], t: [f64; 3]) -> M4 {
    let mut m = identity();
    for i in 0..3 {
        m[i][..3].copy_from_slice(&r[i]);
        m[i][3] = t[i];
    }
    m
}

fn mul3(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// URDF origin: translation xyz, rotation Rz(yaw) Ry(pitch) Rx(roll).
fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> M4 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    from_rt(mul3(&rz, &mul3(&ry, &rx)), xyz)
}

/// Rotation by `angle` about the unit vector `k`: `I + sin(a) K + (1 - cos(a)) K^2`.
fn rodrigues(k: [f64; 3], angle: f64) -> M4 {
    let kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
    let k2 = mul3(&kx, &kx);
    let (s, c) = angle.sin_cos();
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = if i == j { 1.0 } else { 0.0 } + s * kx[i][j] + (1.0 - c) * k2[i][j];
        }
    }
    from_rt(r, [0.0; 3])
}

fn vec3(s: Option<&str>, default: [f64; 3]) -> [f64; 3] {
    match s {
        None => default,
        Some(s) => {
            let v: Vec<f64> = s.split_whitespace().map(|w| w.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        }
    }
}

struct XmlJoint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    origin: M4,
    axis: [f64; 3],
    limits: (f64, f64),
    mimic: Option<(String, f64, f64)>,
}

fn el<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn num(n: Option<roxmltree::Node<'_, '_>>, attr: &str, default: f64) -> f64 {
    n.and_then(|n| n.attribute(attr))
        .map_or(default, |s| s.trim().parse().unwrap())
}

fn xml_joints(text: &str) -> Vec<XmlJoint> {
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.root_element()
        .children()
        .filter(|n| n.tag_name().name() == "joint")
        .map(|j| {
            let o = el(j, "origin");
            let axis = vec3(
                el(j, "axis").and_then(|a| a.attribute("xyz")),
                [1.0, 0.0, 0.0],
            );
            let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            let limit = el(j, "limit");
            XmlJoint {
                name: j.attribute("name").unwrap().to_string(),
                kind: j.attribute("type").unwrap().to_string(),
                parent: el(j, "parent")
                    .unwrap()
                    .attribute("link")
                    .unwrap()
                    .to_string(),
                child: el(j, "child")
                    .unwrap()
                    .attribute("link")
                    .unwrap()
                    .to_string(),
                origin: origin(
                    vec3(o.and_then(|o| o.attribute("xyz")), [0.0; 3]),
                    vec3(o.and_then(|o| o.attribute("rpy")), [0.0; 3]),
                ),
                axis: [axis[0] / norm, axis[1] / norm, axis[2] / norm],
                limits: (num(limit, "lower", 0.0), num(limit, "upper", 0.0)),
                mimic: el(j, "mimic").map(|m| {
                    (
                        m.attribute("joint").unwrap().to_string(),
                        num(Some(m), "multiplier", 1.0),
                        num(Some(m), "offset", 0.0),
                    )
                }),
            }
        })
        .collect()
}

/// Samples independent joints, derives mimic joints, and returns positions by joint name.
fn sample_q(joints: &[XmlJoint], rng: &mut ChaCha8Rng) -> HashMap<String, f64> {
    let mut q = HashMap::new();
    for j in joints
        .iter()
        .filter(|j| j.mimic.is_none() && j.kind != "fixed")
    {
        let (lo, hi) = if j.kind == "continuous" {
            (-4.0, 4.0)
        } else {
            j.limits
        };
        q.insert(j.name.clone(), rng.random_range(lo..=hi));
    }
    // Mimics may chain: iterate until all are known.
    while q.len() < joints.iter().filter(|j| j.kind != "fixed").count() {
        for j in joints {
            if let Some((target, m, o)) = &j.mimic {
                if let Some(&qt) = q.get(target) {
                    q.entry(j.name.clone()).or_insert(m * qt + o);
                }
            }
        }
    }
    q
}

/// Pose of every link in the root frame, by link name.
fn xml_fk(joints: &[XmlJoint], q: &HashMap<String, f64>) -> HashMap<String, M4> {
    let children: std::collections::HashSet<&str> =
        joints.iter().map(|j| j.child.as_str()).collect();
    let root = joints
        .iter()
        .map(|j| j.parent.as_str())
        .find(|p| !children.contains(p))
        .unwrap();
    let mut pose = HashMap::from([(root.to_string(), identity())]);
    while pose.len() < joints.len() + 1 {
        for j in joints {
            if pose.contains_key(&j.child) {
                continue;
            }
            let Some(parent) = pose.get(&j.parent).copied() else {
                continue;
            };
            let qj = q.get(&j.name).copied().unwrap_or(0.0);
            let motion = match j.kind.as_str() {
                "revolute" | "continuous" => rodrigues(j.axis, qj),
                "prismatic" => from_rt(
                    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                    j.axis.map(|a| a * qj),
                ),
                _ => identity(),
            };
            pose.insert(j.child.clone(), mul(&mul(&parent, &j.origin), &motion));
        }
    }
    pose
}

/// Compares FK of `model` with the independent evaluation for `n` random configurations.
fn check(model: &HandModel, text: &str, n: usize, seed: u64) {
    let joints = xml_joints(text);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut data = KinematicsData::new(model);
    for _ in 0..n {
        let q_by_name = sample_q(&joints, &mut rng);
        // Drive the model through its actuators (one per independent joint, named after it).
        let mut u = ActuatorVector::zeros(model.actuator_count());
        for (i, a) in model.actuators().iter().enumerate() {
            u[i] = q_by_name[&a.name];
        }
        let q = model.joints_from_actuators(&u);
        forward_kinematics(model, &mut data, &q);
        let want = xml_fk(&joints, &q_by_name);
        assert_eq!(want.len(), model.links().len());
        for (i, link) in model.links().iter().enumerate() {
            let got = data.hand_from_link[i].to_homogeneous();
            let w = &want[&link.name];
            for r in 0..4 {
                for c in 0..4 {
                    assert!(
                        (got[(r, c)] - w[r][c]).abs() < 1e-12,
                        "link {} entry ({r},{c}): fk {} vs xml {} at q {q_by_name:?}",
                        link.name,
                        got[(r, c)],
                        w[r][c]
                    );
                }
            }
        }
    }
}

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/urdf")
        .join(name)
}

#[test]
fn allegro_fk_matches_direct_urdf_composition() {
    let path = data("allegro_hand_r.urdf");
    let model = load_urdf(&path).unwrap();
    check(&model, &std::fs::read_to_string(&path).unwrap(), 20, 1);
}

#[test]
fn shadow_fk_matches_direct_urdf_composition() {
    let path = data("shadowhand.urdf");
    let model = load_urdf(&path).unwrap();
    check(&model, &std::fs::read_to_string(&path).unwrap(), 20, 2);
}

/// Prismatic and continuous joints, unnormalised axes, full rpy origins, a mimic chain, joints
/// listed before their parents.
const MIXED: &str = r#"<robot name="mixed">
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.01 0.02 0.03" rpy="-0.7 0.2 2.9"/><axis xyz="1 1 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="-1.5" offset="0.25"/></joint>
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="tip"/>
  <joint name="j1" type="prismatic"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0" rpy="0.3 -0.4 0.5"/><axis xyz="0 2 1"/>
    <limit lower="-0.02" upper="0.03" effort="10" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.05 -0.01" rpy="1.2 0.9 -2.1"/><axis xyz="-1 0.5 3"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin rpy="0 1.5707963267948966 0"/>
    <limit lower="-1" upper="2" effort="1" velocity="1"/>
    <mimic joint="j3" multiplier="0.5"/></joint>
  <joint name="jt" type="fixed"><parent link="l4"/><child link="tip"/>
    <origin xyz="0.04 0.0 0.0" rpy="0.1 0.2 0.3"/></joint>
</robot>"#;

#[test]
fn mixed_joint_types_and_mimic_chain_fk_matches_direct_urdf_composition() {
    let model = from_urdf_str(MIXED, ModelSource::Memory, None).unwrap();
    assert_eq!((model.dof_count(), model.actuator_count()), (4, 2));
    check(&model, MIXED, 50, 3);
}

/// One random joint of a generated chain: type (0 revolute, 1 continuous, 2 prismatic, 3 fixed),
/// xyz, rpy, axis, and whether it mimics the previous movable joint.
type GenJoint = (u8, [f64; 3], [f64; 3], [f64; 3], bool);

fn generated_urdf(joints: &[GenJoint]) -> String {
    let mut s = String::from("<robot name=\"generated\">\n<link name=\"l0\"/>\n");
    let mut last_movable: Option<usize> = None;
    for (i, (kind, xyz, rpy, axis, mimic)) in joints.iter().enumerate() {
        let f = |v: &[f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
        let kind_name = ["revolute", "continuous", "prismatic", "fixed"][*kind as usize];
        let limit = match kind {
            0 => r#"<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>"#,
            2 => r#"<limit lower="-0.05" upper="0.05" effort="1" velocity="1"/>"#,
            _ => "",
        };
        let mimic = match (kind, last_movable) {
            (0..=2, Some(t)) if *mimic => {
                format!(r#"<mimic joint="j{t}" multiplier="0.75" offset="-0.1"/>"#)
            }
            _ => String::new(),
        };
        s += &format!(
            r#"<link name="l{c}"/>
<joint name="j{i}" type="{kind_name}"><parent link="l{i}"/><child link="l{c}"/>
  <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}{mimic}</joint>
"#,
            c = i + 1,
            xyz = f(xyz),
            rpy = f(rpy),
            axis = f(axis),
        );
        if *kind != 3 {
            last_movable = Some(i);
        }
    }
    s + "</robot>"
}

mod generated {
    use super::*;
    use proptest::prelude::*;

    fn joint() -> impl Strategy<Value = GenJoint> {
        let v = |r: f64| prop::array::uniform3(-r..r);
        (
            0u8..4,
            v(0.1),
            v(3.2),
            v(1.0).prop_filter("axis not too short", |a| {
                (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() > 0.1
            }),
            any::<bool>(),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn random_chain_fk_matches_direct_urdf_composition(
            joints in prop::collection::vec(joint(), 1..7),
            seed in any::<u64>(),
        ) {
            let text = generated_urdf(&joints);
            let model = from_urdf_str(&text, ModelSource::Memory, None).unwrap();
            check(&model, &text, 5, seed);
        }
    }
}
