//! File units and conventions against independent formulas: a `dh` origin is eq. (1) at
//! theta = 0 written out element by element, an `origin` rpy is Rz(yaw) Ry(pitch) Rx(roll)
//! (URDF), and every `_mm`/`_deg`/`_g` value arrives in SI.

use nalgebra::{Matrix3, Matrix4, Vector3};
use orchard_model::*;
use proptest::prelude::*;

fn one_joint(joint_origin: &str) -> HandModel {
    let text = format!(
        r#"
format = "orchard-hand-model"
format_version = 1
name = "t"
[[links]]
name = "a"
[[links]]
name = "b"
[[joints]]
name = "j"
type = "revolute"
parent = "a"
child = "b"
{joint_origin}
lower_deg = -10.0
upper_deg = 10.0
[[actuators]]
name = "m"
drives = [{{ joint = "j" }}]
"#
    );
    from_toml_str(&text, ModelSource::Memory).unwrap()
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn dh_origin_is_eq1_at_zero_angle(alpha in -180.0f64..180.0, a in -50.0f64..50.0, d in -50.0f64..50.0) {
        let m = one_joint(&format!("dh = {{ alpha_deg = {alpha:?}, a_mm = {a:?}, d_mm = {d:?} }}"));
        let t = m.joints()[0].origin.to_homogeneous();
        let (sa, ca) = alpha.to_radians().sin_cos();
        let (a, d) = (a * 1e-3, d * 1e-3);
        // Eq. (1) with theta = 0.
        let e = Matrix4::new(
            1.0, 0.0, 0.0, a,
            0.0, ca, -sa, -d * sa,
            0.0, sa, ca, d * ca,
            0.0, 0.0, 0.0, 1.0,
        );
        prop_assert!((t - e).abs().max() < 1e-12, "{t} vs {e}");
    }

    #[test]
    fn origin_rpy_is_urdf_convention(
        xyz in proptest::array::uniform3(-100.0f64..100.0),
        rpy in proptest::array::uniform3(-179.0f64..179.0),
    ) {
        let m = one_joint(&format!(
            "origin = {{ xyz_mm = [{:?}, {:?}, {:?}], rpy_deg = [{:?}, {:?}, {:?}] }}",
            xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]
        ));
        let o = m.joints()[0].origin;
        let r = rz(rpy[2].to_radians()) * ry(rpy[1].to_radians()) * rx(rpy[0].to_radians());
        prop_assert!((o.rotation.to_rotation_matrix().into_inner() - r).abs().max() < 1e-12);
        let t = Vector3::new(xyz[0], xyz[1], xyz[2]) * 1e-3;
        prop_assert!((o.translation.vector - t).norm() < 1e-15);
    }
}
