//! The hand Jacobian at contacts against independent truths: central finite differences of the
//! contact point's position and the link's orientation projected on the contact frame, in joint
//! and actuator space; joint torques of a fingertip force and moment computed directly as
//! `(r x F + M) . axis` from the FK joint axes; the row selection of each contact model.

use nalgebra::{DMatrix, DVector, Point3, Unit, Vector3};
use orchard_contact::{ContactFrame, ContactModel};
use orchard_kinematics::hand_jacobian::{
    hand_jacobian, hand_jacobian_actuators, hand_jacobian_rows, HandContact,
};
use orchard_kinematics::{
    forward_kinematics, forward_kinematics_actuators, KinematicsData, KinematicsError,
};
use orchard_model::builtin::orchard_hand;
use orchard_model::{ActuatorVector, HandModel, JointVector, LinkId};
use proptest::prelude::*;

const H: f64 = 1e-6;

const PATCH: ContactModel = ContactModel::Patch {
    mu: 0.4,
    e_n: 0.002,
    a: 0.003,
    rolling_factor: 1.0,
};

fn q_from_fractions(model: &HandModel, f: &[f64]) -> JointVector {
    JointVector::from_vec(
        model
            .joint_limits()
            .iter()
            .zip(f)
            .map(|(l, &x)| l.lower + x * (l.upper - l.lower))
            .collect(),
    )
}

fn tip_link(model: &HandModel, finger: &str) -> LinkId {
    model.finger_by_name(finger).unwrap().tip_link
}

fn frame(n: [f64; 3]) -> ContactFrame {
    ContactFrame::from_normal(Unit::new_normalize(Vector3::from(n)))
}

/// Contact-frame components `[t, tau, n, rot_t, rot_tau, rot_n]` of the finite-difference
/// velocity of each contact, per unit velocity of coordinate `i`, from a pose function.
fn fd_rows(
    contacts: &[HandContact],
    ncols: usize,
    mut pose_at: impl FnMut(usize, f64) -> Vec<nalgebra::Isometry3<f64>>,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(hand_jacobian_rows(contacts), ncols);
    for i in 0..ncols {
        let plus = pose_at(i, H);
        let minus = pose_at(i, -H);
        let mut row = 0;
        for c in contacts {
            let (tp, tm) = (plus[c.link.0], minus[c.link.0]);
            let v = (tp * c.point_link - tm * c.point_link) / (2.0 * H);
            let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * H);
            let r = c.frame_h.rotation();
            let (vc, wc) = (r.transpose() * v, r.transpose() * w);
            let full = [vc.x, vc.y, vc.z, wc.x, wc.y, wc.z];
            for &k in c.model.components() {
                j[(row, i)] = full[k];
                row += 1;
            }
        }
    }
    j
}

fn pinch_contacts(model: &HandModel) -> Vec<HandContact> {
    vec![
        HandContact {
            link: tip_link(model, "thumb"),
            point_link: Point3::new(-0.01, 0.008, 0.001),
            frame_h: frame([0.3, 0.2, 1.0]),
            model: PATCH,
        },
        HandContact {
            link: tip_link(model, "index"),
            point_link: Point3::new(-0.005, 0.01, 0.0),
            frame_h: frame([-0.5, -0.1, -0.8]),
            model: ContactModel::Point { mu: 0.4 },
        },
        HandContact {
            link: tip_link(model, "middle"),
            point_link: Point3::new(0.0, 0.0, 0.0),
            frame_h: frame([-1.0, 0.2, 0.1]),
            model: ContactModel::Soft {
                mu: 0.4,
                e_n: 0.002,
            },
        },
        HandContact {
            link: model.link_id("ring_middle").unwrap(),
            point_link: Point3::new(0.02, 0.012, 0.0),
            frame_h: frame([0.0, 1.0, 0.0]),
            model: ContactModel::Frictionless,
        },
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// J_h matches central differences of the contact point position and link orientation,
    /// projected on the contact frame, for every contact model's rows.
    #[test]
    fn hand_jacobian_matches_finite_differences(f in prop::collection::vec(0.02f64..0.98, 15)) {
        let model = orchard_hand();
        let q = q_from_fractions(&model, &f);
        let contacts = pinch_contacts(&model);
        let mut data = KinematicsData::new(&model);
        forward_kinematics(&model, &mut data, &q);
        let j = hand_jacobian(&model, &data, &contacts).unwrap();
        prop_assert_eq!(j.shape(), (6 + 3 + 4 + 1, model.dof_count()));
        let mut fd_data = KinematicsData::new(&model);
        let fd = fd_rows(&contacts, model.dof_count(), |i, h| {
            let mut qh = q.clone();
            qh[i] += h;
            forward_kinematics(&model, &mut fd_data, &qh);
            fd_data.hand_from_link.clone()
        });
        let err = (&j - &fd).abs().max();
        prop_assert!(err < 1e-7, "max |J - FD| = {err:e}\nJ = {j}\nFD = {fd}");
    }

    /// The actuator version J_h A matches central differences in actuator space (the index/ring
    /// swing actuator drives two joints with opposite ratios).
    #[test]
    fn actuator_hand_jacobian_matches_finite_differences(f in prop::collection::vec(0.02f64..0.98, 15)) {
        let model = orchard_hand();
        let q = q_from_fractions(&model, &f);
        // Actuator positions whose joints are q (each drive is q = r u + o).
        let mut u = ActuatorVector::zeros(model.actuator_count());
        for (dof, d) in model.coupling().drives.iter().enumerate() {
            u[d.actuator.0] = (q[dof] - d.offset) / d.ratio;
        }
        let contacts = pinch_contacts(&model);
        let mut data = KinematicsData::new(&model);
        forward_kinematics_actuators(&model, &mut data, &u);
        let j_u = hand_jacobian_actuators(&model, &hand_jacobian(&model, &data, &contacts).unwrap()).unwrap();
        prop_assert_eq!(j_u.shape(), (14, model.actuator_count()));
        let mut fd_data = KinematicsData::new(&model);
        let fd = fd_rows(&contacts, model.actuator_count(), |i, h| {
            let mut uh = u.clone();
            uh[i] += h;
            forward_kinematics_actuators(&model, &mut fd_data, &uh);
            fd_data.hand_from_link.clone()
        });
        let err = (&j_u - &fd).abs().max();
        prop_assert!(err < 1e-7, "max |J_u - FD| = {err:e}");
    }

    /// Virtual work, computed independently: a wrench `[F; M]` applied by the fingertip at the
    /// contact point loads each revolute joint with `((p - o) x F + M) . a`, `a` the joint axis
    /// and `o` its origin in H taken from the FK poses of the joint's child link.
    #[test]
    fn joint_torques_of_fingertip_wrench_are_moments_about_joint_axes(
        f in prop::collection::vec(0.02f64..0.98, 15),
        force in prop::array::uniform3(-5.0f64..5.0),
        moment in prop::array::uniform3(-0.05f64..0.05),
    ) {
        let model = orchard_hand();
        let q = q_from_fractions(&model, &f);
        let mut data = KinematicsData::new(&model);
        forward_kinematics(&model, &mut data, &q);
        let c = HandContact {
            link: tip_link(&model, "index"),
            point_link: Point3::new(-0.004, 0.009, 0.002),
            frame_h: frame([0.2, -0.7, 0.4]),
            model: PATCH,
        };
        let j = hand_jacobian(&model, &data, &[c]).unwrap();
        let r = c.frame_h.rotation();
        let (f_h, m_h) = (Vector3::from(force), Vector3::from(moment));
        // The same wrench in the contact frame: [f_t f_tau f_n m_t m_tau m_n].
        let (fc, mc) = (r.transpose() * f_h, r.transpose() * m_h);
        let lambda = DVector::from_vec(vec![fc.x, fc.y, fc.z, mc.x, mc.y, mc.z]);
        let tau = j.transpose() * lambda;
        let p = data.hand_from_link[c.link.0] * c.point_link;
        let ancestors: Vec<_> = model.dof_path(c.link);
        for dof in 0..model.dof_count() {
            let joint = model.dof_joint(orchard_model::DofId(dof));
            let expected = if ancestors.iter().any(|d| d.0 == dof) {
                let pose = data.hand_from_link[joint.child.0];
                let a = pose.rotation * joint.kind.axis().unwrap().into_inner();
                let o = Point3::from(pose.translation.vector);
                ((p - o).cross(&f_h) + m_h).dot(&a)
            } else {
                0.0
            };
            prop_assert!((tau[dof] - expected).abs() < 1e-12, "dof {dof}: {} vs {expected}", tau[dof]);
        }
    }
}

/// A frictionless contact has the single row `n . v_p`; a hard finger the three linear rows.
#[test]
fn rows_follow_the_contact_model_components() {
    let model = orchard_hand();
    let q = q_from_fractions(&model, &[0.3; 15]);
    let mut data = KinematicsData::new(&model);
    forward_kinematics(&model, &mut data, &q);
    let base = HandContact {
        link: tip_link(&model, "middle"),
        point_link: Point3::new(-0.01, 0.01, 0.0),
        frame_h: frame([0.1, -1.0, 0.3]),
        model: PATCH,
    };
    let full = hand_jacobian(&model, &data, &[base]).unwrap();
    for (m, rows) in [
        (ContactModel::Frictionless, vec![2]),
        (ContactModel::Point { mu: 0.5 }, vec![0, 1, 2]),
        (
            ContactModel::Soft {
                mu: 0.5,
                e_n: 0.001,
            },
            vec![0, 1, 2, 5],
        ),
    ] {
        let j = hand_jacobian(&model, &data, &[HandContact { model: m, ..base }]).unwrap();
        assert_eq!(j.nrows(), rows.len());
        for (k, &r) in rows.iter().enumerate() {
            assert_eq!(j.row(k), full.row(r), "{} row {k}", m.name());
        }
    }
    // Columns of DOFs that do not move the middle fingertip are zero.
    let moving: Vec<usize> = model.dof_path(base.link).iter().map(|d| d.0).collect();
    assert_eq!(moving.len(), 3);
    for dof in 0..model.dof_count() {
        if !moving.contains(&dof) {
            assert!(full.column(dof).iter().all(|&v| v == 0.0), "dof {dof}");
        }
    }
}

#[test]
fn unknown_link_and_non_finite_point_are_errors() {
    let model = orchard_hand();
    let mut data = KinematicsData::new(&model);
    forward_kinematics(&model, &mut data, &model.zero_joints());
    let c = HandContact {
        link: LinkId(999),
        point_link: Point3::origin(),
        frame_h: frame([0.0, 0.0, 1.0]),
        model: ContactModel::Frictionless,
    };
    assert!(matches!(
        hand_jacobian(&model, &data, &[c]),
        Err(KinematicsError::UnknownLink { link: 999, .. })
    ));
    let c = HandContact {
        link: LinkId(1),
        point_link: Point3::new(f64::NAN, 0.0, 0.0),
        ..c
    };
    assert!(matches!(
        hand_jacobian(&model, &data, &[c]),
        Err(KinematicsError::NonFinite { .. })
    ));
    assert!(matches!(
        hand_jacobian_actuators(&model, &DMatrix::zeros(3, 2)),
        Err(KinematicsError::WrongLength { .. })
    ));
}
