//! Kinematics benchmarks (divan): FK of all frames, all joint Jacobians, one point Jacobian,
//! fingertip position via `FingerChain`, numerical and analytic IK.
//!
//! Run: `cargo bench -p orchard-kinematics` (add `-- --sample-count 20` for a quick pass).

use std::hint::black_box;
use std::path::Path;

use divan::Bencher;
use nalgebra::{Matrix6xX, Point3};
use orchard_kinematics::ik_analytic::{index_finger_ik, IndexFingerGeometry};
use orchard_kinematics::*;
use orchard_model::{FingerRole, HandModel, JointVector};

fn main() {
    divan::main();
}

fn urdf(name: &str) -> HandModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/urdf")
        .join(name);
    orchard_model::urdf::load_urdf(&path).expect("test URDF loads")
}

fn model(name: &str) -> HandModel {
    match name {
        "orchard" => orchard_model::builtin::orchard_hand(),
        "allegro" => urdf("allegro_hand_r.urdf"),
        "shadow" => urdf("shadowhand.urdf"),
        _ => unreachable!(),
    }
}

/// A configuration in the middle of the limits (continuous joints at 0.3 rad).
fn mid_q(model: &HandModel) -> JointVector {
    JointVector::from_vec(
        model
            .joint_limits()
            .iter()
            .map(|l| {
                if l.lower.is_finite() && l.upper.is_finite() {
                    0.5 * (l.lower + l.upper) + 0.1
                } else {
                    0.3
                }
            })
            .collect(),
    )
}

const MODELS: [&str; 3] = ["orchard", "allegro", "shadow"];

#[divan::bench(args = MODELS)]
fn fk_all_frames(bencher: Bencher, name: &str) {
    let m = model(name);
    let mut data = KinematicsData::new(&m);
    let q = mid_q(&m);
    bencher.bench_local(|| {
        forward_kinematics(&m, &mut data, black_box(&q));
        black_box(&data.hand_from_link);
    });
}

#[divan::bench(args = MODELS)]
fn fk_reference(bencher: Bencher, name: &str) {
    let m = model(name);
    let mut data = KinematicsData::new(&m);
    let q = mid_q(&m);
    bencher.bench_local(|| {
        forward_kinematics_reference(&m, &mut data, black_box(&q));
        black_box(&data.hand_from_link);
    });
}

#[divan::bench(args = MODELS)]
fn all_joint_jacobians(bencher: Bencher, name: &str) {
    let m = model(name);
    let mut data = KinematicsData::new(&m);
    let q = mid_q(&m);
    bencher.bench_local(|| {
        compute_joint_jacobians(&m, &mut data, black_box(&q));
        black_box(&data.joint_jacobians);
    });
}

/// One fingertip point Jacobian (6 x n) after FK (FK not included).
#[divan::bench(args = MODELS)]
fn point_jacobian_one_tip(bencher: Bencher, name: &str) {
    let m = model(name);
    let mut data = KinematicsData::new(&m);
    forward_kinematics(&m, &mut data, &mid_q(&m));
    let tip = m.fingers()[0].tip_link;
    let mut jac = Matrix6xX::zeros(m.dof_count());
    bencher.bench_local(|| {
        point_jacobian(
            &m,
            &data,
            tip,
            black_box(&Point3::new(0.001, 0.0, 0.0)),
            &mut jac,
        )
        .unwrap();
        black_box(&jac);
    });
}

/// Position-only fingertip FK (the workspace sampler's kernel).
#[divan::bench(args = MODELS)]
fn finger_chain_tip(bencher: Bencher, name: &str) {
    let m = model(name);
    let chain = FingerChain::for_finger(&m, &m.fingers()[0]).unwrap();
    let q = mid_q(&m);
    let qc: Vec<f64> = chain.dofs().iter().map(|d| q[d.0]).collect();
    bencher.bench_local(|| black_box(chain.tip_position(black_box(&qc))));
}

/// Numerical IK: the index fingertip of the orchard hand to a reachable target, from zero.
#[divan::bench]
fn numerical_ik_index_tip(bencher: Bencher) {
    let m = model("orchard");
    let mut data = KinematicsData::new(&m);
    let tip = m.finger(FingerRole::Index).unwrap().tip_link;
    let mut u = m.zero_actuators();
    for i in 0..u.len() {
        u[i] = 0.3;
    }
    forward_kinematics_actuators(&m, &mut data, &u);
    let target_h = Point3::from(data.hand_from(tip).translation.vector);
    let tasks = [IkTask::Position {
        link: tip,
        point: Point3::origin(),
        target_h,
    }];
    let seed = m.zero_actuators();
    let opts = IkOptions::default();
    bencher.bench_local(|| {
        let r = solve_ik(&m, &mut data, black_box(&tasks), &seed, &opts).unwrap();
        assert_eq!(r.status, IkStatus::Converged);
        black_box(r)
    });
}

/// Analytic index-finger IK (all branches).
#[divan::bench]
fn analytic_ik_index(bencher: Bencher) {
    let m = model("orchard");
    let finger = m.finger(FingerRole::Index).unwrap();
    let (g, _) =
        IndexFingerGeometry::from_finger(&m, finger).expect("orchard index is a Table-1 finger");
    let target = g.tip_position([0.1, 0.5, 0.6, 0.4]);
    bencher.bench_local(|| black_box(index_finger_ik(&g, black_box(&target), 1.5, None).unwrap()));
}

/// 16 fast `sin_cos` calls (one per Allegro DOF) ...
#[divan::bench]
fn sin_cos_16_fast(bencher: Bencher) {
    let xs: Vec<f64> = (0..16).map(|i| 0.1 * i as f64 - 0.7).collect();
    bencher.bench_local(|| {
        let mut acc = 0.0;
        for &x in black_box(&xs) {
            let (s, c) = sincos::sin_cos(x);
            acc += s * c;
        }
        black_box(acc)
    });
}

/// ... and 16 `f64::sin_cos` calls (libm).
#[divan::bench]
fn sin_cos_16_std(bencher: Bencher) {
    let xs: Vec<f64> = (0..16).map(|i| 0.1 * i as f64 - 0.7).collect();
    bencher.bench_local(|| {
        let mut acc = 0.0;
        for &x in black_box(&xs) {
            let (s, c) = x.sin_cos();
            acc += s * c;
        }
        black_box(acc)
    });
}
