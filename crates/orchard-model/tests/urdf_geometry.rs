//! Origins (URDF fixed-axis rpy), axes, inertials and collision shapes are read as the URDF
//! specification defines them; mesh files are found as documented, with one warning per missing
//! file.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Point3, Vector3};
use orchard_model::urdf::{from_urdf_str, load_urdf};
use orchard_model::{Geometry, JointKind, ModelSource};

/// `Rz(yaw) Ry(pitch) Rx(roll)` written out element by element.
fn rpy_matrix(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

const SHAPES: &str = r#"<robot name="shapes">
  <link name="palm">
    <inertial><origin xyz="0.01 -0.02 0.03" rpy="1 2 3"/><mass value="0.25"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><geometry><box size="0.02 0.04 0.06"/></geometry></collision>
    <collision><origin xyz="0 0.2 0"/><geometry><sphere radius="0.005"/></geometry></collision>
    <collision><geometry><cylinder radius="0.01" length="0.05"/></geometry></collision>
    <collision><origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.01" length="0.2"/></geometry></collision>
    <visual><geometry><sphere radius="1"/></geometry></visual>
  </link>
  <link name="finger"/>
  <joint name="j" type="revolute">
    <parent link="palm"/><child link="finger"/>
    <origin xyz="0.1 0.2 -0.3" rpy="0.3 -0.5 1.1"/>
    <axis xyz="0 3 4"/>
    <limit lower="-0.5" upper="1.5" effort="2" velocity="3"/>
  </joint>
</robot>"#;

#[test]
fn origin_rpy_is_fixed_axis_rz_ry_rx() {
    let m = from_urdf_str(SHAPES, ModelSource::Memory, None).unwrap();
    let j = &m.joints()[m.joint_id("j").unwrap().0];
    let r = j.origin.rotation.to_rotation_matrix().into_inner();
    assert!((r - rpy_matrix(0.3, -0.5, 1.1)).norm() < 1e-12, "{r}");
    assert!((j.origin.translation.vector - Vector3::new(0.1, 0.2, -0.3)).norm() < 1e-15);
}

#[test]
fn axis_is_normalised_and_limits_are_read() {
    let m = from_urdf_str(SHAPES, ModelSource::Memory, None).unwrap();
    let j = &m.joints()[m.joint_id("j").unwrap().0];
    let JointKind::Revolute { axis } = j.kind else {
        panic!("{:?}", j.kind)
    };
    assert!((axis.into_inner() - Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-15);
    assert_eq!((j.limits.lower, j.limits.upper), (-0.5, 1.5));
    assert_eq!((j.effort_limit, j.velocity_limit), (Some(2.0), Some(3.0)));
}

#[test]
fn default_axis_is_x() {
    let xml = SHAPES.replace(r#"<axis xyz="0 3 4"/>"#, "");
    let m = from_urdf_str(&xml, ModelSource::Memory, None).unwrap();
    assert_eq!(
        m.joints()[0].kind.axis().unwrap().into_inner(),
        Vector3::x()
    );
}

#[test]
fn inertial_gives_mass_and_centre_of_mass() {
    let m = from_urdf_str(SHAPES, ModelSource::Memory, None).unwrap();
    let palm = &m.links()[m.link_id("palm").unwrap().0];
    assert_eq!(palm.mass, 0.25);
    assert_eq!(palm.center_of_mass, Point3::new(0.01, -0.02, 0.03));
    let finger = &m.links()[m.link_id("finger").unwrap().0];
    assert_eq!(
        (finger.mass, finger.center_of_mass),
        (0.0, Point3::origin())
    );
}

#[test]
fn collision_shapes_map_to_geometry_and_visuals_are_not_collision() {
    let m = from_urdf_str(SHAPES, ModelSource::Memory, None).unwrap();
    let palm = &m.links()[m.link_id("palm").unwrap().0];
    assert_eq!(
        palm.collision.len(),
        4,
        "the visual sphere must not be collision geometry"
    );
    match &palm.collision[0] {
        Geometry::Box { pose, half_extents } => {
            assert_eq!(*half_extents, Vector3::new(0.01, 0.02, 0.03));
            // Box x axis turned by 90 degrees about z: along the link's y.
            assert!((pose * Vector3::x() - Vector3::y()).norm() < 1e-12);
            assert_eq!(pose.translation.vector, Vector3::new(0.1, 0.0, 0.0));
        }
        g => panic!("{g:?}"),
    }
    assert_eq!(
        palm.collision[1],
        Geometry::Sphere {
            center: Point3::new(0.0, 0.2, 0.0),
            radius: 0.005
        }
    );
    match &palm.collision[2] {
        Geometry::Cylinder { radius, length, .. } => assert_eq!((*radius, *length), (0.01, 0.05)),
        g => panic!("{g:?}"),
    }
    match &palm.collision[3] {
        // Along z of its origin, which roll = 90 deg turns onto -y; centred at z = 1.
        Geometry::Capsule(c) => {
            assert!(
                (c.a - Point3::new(0.0, 0.1, 1.0)).norm() < 1e-12,
                "{:?}",
                c.a
            );
            assert!(
                (c.b - Point3::new(0.0, -0.1, 1.0)).norm() < 1e-12,
                "{:?}",
                c.b
            );
            assert_eq!(c.radius, 0.01);
        }
        g => panic!("{g:?}"),
    }
}

/// A scratch directory under the system temp dir, removed on drop.
struct Scratch(PathBuf);
impl Scratch {
    fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("orchard_urdf_{tag}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Scratch(p)
    }
    fn file(&self, rel: &str, text: &str) -> PathBuf {
        let p = self.0.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
        p
    }
}
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn meshes_of(m: &orchard_model::HandModel, link: &str) -> Vec<(String, bool)> {
    m.links()[m.link_id(link).unwrap().0]
        .collision
        .iter()
        .filter_map(|g| match g {
            Geometry::Mesh {
                filename, resolved, ..
            } => Some((filename.clone(), *resolved)),
            _ => None,
        })
        .collect()
}

fn mesh_urdf(abs: &Path) -> String {
    let links: String = ["a", "b", "c"]
        .iter()
        .map(|l| {
            format!(
                r#"<link name="{l}">
  <visual><geometry><mesh filename="package://gone_pkg/meshes/missing.stl"/></geometry></visual>
  <collision><geometry><mesh filename="package://gone_pkg/meshes/missing.stl" scale="0.001 0.001 0.001"/></geometry></collision>
</link>
"#
            )
        })
        .collect();
    format!(
        r#"<robot name="m">
<link name="palm">
  <collision><geometry><mesh filename="package://my_pkg/meshes/own.stl"/></geometry></collision>
  <collision><geometry><mesh filename="package://other_pkg/x.stl"/></geometry></collision>
  <collision><geometry><mesh filename="rel/b.stl"/></geometry></collision>
  <collision><geometry><mesh filename="{abs}"/></geometry></collision>
  <collision><geometry><mesh filename="file://{abs}"/></geometry></collision>
</link>
{links}
<joint name="ja" type="fixed"><parent link="palm"/><child link="a"/></joint>
<joint name="jb" type="fixed"><parent link="palm"/><child link="b"/></joint>
<joint name="jc" type="fixed"><parent link="palm"/><child link="c"/></joint>
</robot>"#,
        abs = abs.display()
    )
}

#[test]
fn meshes_are_found_by_package_relative_and_absolute_paths() {
    let s = Scratch::new("found");
    let own = s.file("ws/my_pkg/meshes/own.stl", "solid");
    let other = s.file("ws/other_pkg/x.stl", "solid");
    let rel = s.file("ws/my_pkg/urdf/rel/b.stl", "solid");
    let abs = s.file("elsewhere/abs.stl", "solid");
    let urdf = s.file("ws/my_pkg/urdf/hand.urdf", &mesh_urdf(&abs));
    let m = load_urdf(&urdf).unwrap();
    let found = meshes_of(&m, "palm");
    assert_eq!(found.len(), 5);
    for ((name, resolved), want) in found.iter().zip([&own, &other, &rel, &abs, &abs]) {
        assert!(*resolved, "{name}");
        assert!(
            Path::new(name).canonicalize().unwrap() == want.canonicalize().unwrap(),
            "{name}"
        );
    }
    // Only the missing package mesh warns, once, although 3 links use it in 6 places.
    assert_eq!(m.warnings().len(), 1, "{:#?}", m.warnings());
    let w = &m.warnings()[0];
    assert_eq!(w.element, "link 'a' mesh");
    assert!(
        w.message
            .contains("'package://gone_pkg/meshes/missing.stl'"),
        "{w}"
    );
    assert!(
        w.message.contains("gone_pkg") && w.message.contains("'b' and 1 other link"),
        "{w}"
    );
    assert_eq!(
        meshes_of(&m, "c"),
        [("package://gone_pkg/meshes/missing.stl".to_string(), false)]
    );
}

#[test]
fn meshes_without_base_directory_are_unresolved_with_a_warning_each() {
    let s = Scratch::new("nobase");
    let abs = s.file("abs.stl", "solid");
    let m = from_urdf_str(&mesh_urdf(&abs), ModelSource::Memory, None).unwrap();
    let palm = meshes_of(&m, "palm");
    assert_eq!(
        palm.iter().map(|(_, r)| *r).collect::<Vec<_>>(),
        [false, false, false, true, true]
    );
    // own.stl, x.stl, rel/b.stl, missing.stl.
    assert_eq!(m.warnings().len(), 4, "{:#?}", m.warnings());
    assert!(
        m.warnings()[0].message.contains("no base directory"),
        "{}",
        m.warnings()[0]
    );
}
