//! Fingertip workspace sampling and voxel volumes, against analytic truths.

mod workspace_common;

use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orchard_kinematics::workspace::{
    planned_sample_count, sample_workspaces, Sampling, VoxelSet, WorkspaceError, WorkspaceOptions,
};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::{FingerRole, HandModel, JointVector};
use proptest::prelude::*;
use workspace_common::*;

const L: f64 = 0.05;
const SWING: (f64, f64) = (-0.3, 0.3);
const FLEX1: (f64, f64) = (-0.6, 0.6);
const FLEX2: (f64, f64) = (0.5, 1.5);

fn base_at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
}

fn analytic_finger(
    name: &'static str,
    role: FingerRole,
    base: Isometry3<f64>,
    acts: [&'static str; 3],
) -> ChainSpec {
    swing_two_link(name, role, base, L, SWING, FLEX1, FLEX2, acts)
}

fn one_finger_model() -> HandModel {
    build(
        vec![analytic_finger(
            "f",
            FingerRole::Index,
            base_at(0.0103, 0.0031, -0.0017),
            ["s", "p", "d"],
        )],
        &[("s", -1.0, 1.0), ("p", -1.0, 1.0), ("d", 0.0, 2.0)],
    )
}

fn halton(n: u64) -> WorkspaceOptions {
    WorkspaceOptions {
        sampling: Sampling::Halton {
            samples_per_finger: n,
        },
        fingers: None,
    }
}

/// Closed-form volume of the swing + two-link finger's workspace.
///
/// With equal links `l`, flexion angles `t1` (first) and `t2` (second), the tip lies at distance
/// `r = 2 l cos(t2 / 2)` from the first flexion axis' base point, at elevation `e = t1 + t2 / 2`
/// above the base's xy plane and azimuth `s` (the swing) about the swing axis z. In these
/// spherical coordinates `dV = r^2 cos(e) dr de ds`, so
/// `V = ds * int_r r^2 [sin(b1 + beta(r)) - sin(a1 + beta(r))] dr`, `beta = acos(r / 2l)`, and
/// `int r^2 sin(c + beta) dr = sin c r^4 / (8 l) + cos c (R^3 / 8)(u - sin(4u) / 4)`, `R = 2l`,
/// `u = asin(r / R)`.
fn analytic_volume() -> f64 {
    let big_r = 2.0 * L;
    let f = |c: f64, r: f64| {
        let u = (r / big_r).asin();
        c.sin() * r.powi(4) / (8.0 * L)
            + c.cos() * big_r.powi(3) / 8.0 * (u - (4.0 * u).sin() / 4.0)
    };
    let (r0, r1) = (big_r * (FLEX2.1 / 2.0).cos(), big_r * (FLEX2.0 / 2.0).cos());
    let ds = SWING.1 - SWING.0;
    ds * ((f(FLEX1.1, r1) - f(FLEX1.1, r0)) - (f(FLEX1.0, r1) - f(FLEX1.0, r0)))
}

/// The same integral by the midpoint rule over (t2, e), in joint coordinates: `dr = l sin(t2/2)
/// dt2`; checks the closed form above.
fn quadrature_volume() -> f64 {
    let n = 4000;
    let dt2 = (FLEX2.1 - FLEX2.0) / n as f64;
    let mut v = 0.0;
    for i in 0..n {
        let t2 = FLEX2.0 + (i as f64 + 0.5) * dt2;
        let r = 2.0 * L * (t2 / 2.0).cos();
        let dr = L * (t2 / 2.0).sin() * dt2;
        let e_width = (FLEX1.1 + t2 / 2.0).sin() - (FLEX1.0 + t2 / 2.0).sin();
        v += r * r * e_width * dr;
    }
    v * (SWING.1 - SWING.0)
}

#[test]
fn closed_form_volume_matches_quadrature() {
    let (a, q) = (analytic_volume(), quadrature_volume());
    assert!(
        (a - q).abs() / a < 1e-6,
        "closed form {a} vs quadrature {q}"
    );
}

#[test]
fn voxel_volume_converges_to_analytic_spherical_shell_sector() {
    let model = one_finger_model();
    let truth = analytic_volume();
    let mut errors = Vec::new();
    // Halve the voxel edge and multiply the samples by 8: constant samples per voxel.
    for (h, n) in [(0.004, 40_000u64), (0.002, 320_000), (0.001, 2_560_000)] {
        let ws = sample_workspaces(&model, &halton(n), &|_| {}).unwrap();
        let v = ws.volumes(h).unwrap().fingers[0].volume_m3;
        errors.push((h, (v - truth) / truth));
    }
    // Dense sampling: the bias is the boundary over-count, positive and linear in h (halving h
    // halves it), so the Richardson extrapolation 2 V(h/2) - V(h) removes it.
    assert!(
        errors.iter().all(|e| e.1 > 0.0),
        "dense sampling must over-estimate: {errors:?}"
    );
    for w in errors.windows(2) {
        let ratio = w[0].1 / w[1].1;
        assert!(
            (1.6..2.4).contains(&ratio),
            "not first-order convergence: {errors:?}"
        );
    }
    assert!(errors[1].1 < 0.25, "2 mm error too large: {errors:?}");
    assert!(errors[2].1 < 0.12, "1 mm error too large: {errors:?}");
    let richardson = 2.0 * errors[2].1 - errors[1].1;
    assert!(
        richardson.abs() < 0.02,
        "extrapolated error {richardson}: {errors:?}"
    );
}

#[test]
fn undersampling_leaves_holes_and_underestimates() {
    let model = one_finger_model();
    let truth = analytic_volume();
    let ws = sample_workspaces(&model, &halton(2_000), &|_| {}).unwrap();
    let v = ws.volumes(0.001).unwrap().fingers[0].volume_m3;
    // 2000 samples cannot fill ~90 000 one-millimetre voxels.
    assert!(v < 0.1 * truth, "v {v} truth {truth}");
}

#[test]
fn overlap_of_identical_fingers_equals_their_volume_and_disjoint_is_zero() {
    let base = base_at(0.0, 0.0, 0.0);
    let far = base_at(1.0, 0.0, 0.0);
    let model = build(
        vec![
            analytic_finger("thumb", FingerRole::Thumb, base, ["t1", "t2", "t3"]),
            analytic_finger("index", FingerRole::Index, base, ["i1", "i2", "i3"]),
            analytic_finger("ring", FingerRole::Ring, far, ["r1", "r2", "r3"]),
        ],
        &[
            ("t1", -1.0, 1.0),
            ("t2", -1.0, 1.0),
            ("t3", 0.0, 2.0),
            ("i1", -1.0, 1.0),
            ("i2", -1.0, 1.0),
            ("i3", 0.0, 2.0),
            ("r1", -1.0, 1.0),
            ("r2", -1.0, 1.0),
            ("r3", 0.0, 2.0),
        ],
    );
    let ws = sample_workspaces(&model, &halton(50_000), &|_| {}).unwrap();
    let rep = ws.volumes(0.002).unwrap();
    assert_eq!(rep.fingers.len(), 3);
    assert_eq!(rep.thumb_overlaps.len(), 2);
    let index = rep
        .thumb_overlaps
        .iter()
        .find(|o| o.finger == "index")
        .unwrap();
    let ring = rep
        .thumb_overlaps
        .iter()
        .find(|o| o.finger == "ring")
        .unwrap();
    assert_eq!(index.voxels, rep.fingers[0].voxels);
    assert!(index.voxels > 1000);
    assert!((index.volume_m3 - rep.fingers[1].volume_m3).abs() < 1e-15);
    assert_eq!(ring.voxels, 0);
    assert_eq!(ring.volume_m3, 0.0);
    assert_eq!(
        rep.fingers[2].voxels, rep.fingers[1].voxels,
        "a 1 m translation keeps the voxel count"
    );
}

#[test]
fn overlap_of_same_finger_sampled_differently_is_almost_its_volume() {
    // Same geometry, but the second finger's actuator ranges are traversed in reverse (ratio -1),
    // so its Halton cloud differs: the overlap must still be nearly the whole volume.
    let mut reversed = analytic_finger(
        "index",
        FingerRole::Index,
        base_at(0.0, 0.0, 0.0),
        ["i1", "i2", "i3"],
    );
    for j in &mut reversed.joints {
        j.ratio = -1.0;
    }
    let model = build(
        vec![
            analytic_finger(
                "thumb",
                FingerRole::Thumb,
                base_at(0.0, 0.0, 0.0),
                ["t1", "t2", "t3"],
            ),
            reversed,
        ],
        &[
            ("t1", -1.0, 1.0),
            ("t2", -1.0, 1.0),
            ("t3", 0.0, 2.0),
            ("i1", -1.0, 1.0),
            ("i2", -1.0, 1.0),
            ("i3", -2.0, 0.0),
        ],
    );
    let ws = sample_workspaces(&model, &halton(300_000), &|_| {}).unwrap();
    assert_ne!(ws.fingers[0].points_h[1], ws.fingers[1].points_h[1]);
    let rep = ws.volumes(0.003).unwrap();
    let o = rep.thumb_overlaps[0].voxels as f64;
    for f in &rep.fingers {
        assert!(o / f.voxels as f64 > 0.97, "overlap {o} vs {}", f.voxels);
    }
}

/// Index and ring swing driven by one motor, opening symmetrically (ring ratio -1): the motor
/// range is the intersection of both joints' pre-images, and every sample respects it.
#[test]
fn coupled_swing_samples_the_feasible_actuator_interval() {
    let mut index = analytic_finger(
        "index",
        FingerRole::Index,
        base_at(0.0, 0.0, -0.02),
        ["swing", "i2", "i3"],
    );
    let mut ring = analytic_finger(
        "ring",
        FingerRole::Ring,
        base_at(0.0, 0.0, 0.02),
        ["swing", "r2", "r3"],
    );
    index.joints[0].lower = -0.35;
    index.joints[0].upper = 0.35;
    ring.joints[0].lower = -0.2;
    ring.joints[0].upper = 0.3;
    ring.joints[0].ratio = -1.0;
    let model = build(
        vec![index, ring],
        &[
            ("swing", -1.0, 1.0),
            ("i2", -1.0, 1.0),
            ("i3", 0.0, 2.0),
            ("r2", -1.0, 1.0),
            ("r3", 0.0, 2.0),
        ],
    );
    let ws = sample_workspaces(&model, &halton(20_000), &|_| {}).unwrap();
    // ring q = -u in [-0.2, 0.3]  =>  u in [-0.3, 0.2]; index q = u in [-0.35, 0.35].
    let iw = ws.finger_by_name("index").unwrap();
    let rw = ws.finger_by_name("ring").unwrap();
    let sw = model.actuator_id("swing").unwrap();
    assert_eq!(iw.actuators[0], sw);
    assert_eq!(iw.actuator_ranges[0], [-0.3, 0.2]);
    assert_eq!(rw.actuator_ranges[0], [-0.3, 0.2]);
    // The swing angle of a sample is the tip's azimuth about the base z axis.
    let azimuths = |pts: &[Point3<f64>]| -> (f64, f64) {
        pts.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let a = p.y.atan2(p.x);
                (lo.min(a), hi.max(a))
            })
    };
    let (ilo, ihi) = azimuths(&iw.points_h);
    let (rlo, rhi) = azimuths(&rw.points_h);
    let tol = 1e-9;
    assert!(
        ilo >= -0.3 - tol && ihi <= 0.2 + tol,
        "index azimuth [{ilo}, {ihi}]"
    );
    assert!(
        rlo >= -0.2 - tol && rhi <= 0.3 + tol,
        "ring azimuth [{rlo}, {rhi}]"
    );
    assert!(
        ilo < -0.29 && ihi > 0.19,
        "index range not covered: [{ilo}, {ihi}]"
    );
    assert!(
        rlo < -0.19 && rhi > 0.29,
        "ring range not covered: [{rlo}, {rhi}]"
    );
}

/// Radical inverse written independently of the library's incremental generator.
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut x, mut f) = (0.0, 1.0 / b as f64);
    while i > 0 {
        x += (i % b) as f64 * f;
        i /= b;
        f /= b as f64;
    }
    x
}

#[test]
fn halton_samples_match_reference_forward_kinematics() {
    let model = one_finger_model();
    let ws = sample_workspaces(&model, &halton(30_000), &|_| {}).unwrap();
    let fw = &ws.fingers[0];
    let ranges = [SWING, FLEX1, FLEX2]; // actuator limits are wider than the joint limits
    let mut data = KinematicsData::new(&model);
    let tip = model.fingers()[0].tip_link;
    for i in [0u64, 1, 2, 17, 8191, 8192, 8193, 12_345, 29_999] {
        let q: Vec<f64> = [2u64, 3, 5]
            .iter()
            .zip(ranges)
            .map(|(&b, r)| r.0 + (r.1 - r.0) * radical_inverse(i, b))
            .collect();
        forward_kinematics(&model, &mut data, &JointVector::from_vec(q));
        let expect = data.hand_from(tip).translation.vector;
        let got = fw.points_h[i as usize].coords;
        assert!(
            (expect - got).norm() < 1e-12,
            "sample {i}: {got:?} vs {expect:?}"
        );
    }
}

#[test]
fn grid_contains_the_limit_corners() {
    let model = one_finger_model();
    let opts = WorkspaceOptions {
        sampling: Sampling::Grid { grid_steps: 3 },
        fingers: None,
    };
    let ws = sample_workspaces(&model, &opts, &|_| {}).unwrap();
    let pts = &ws.fingers[0].points_h;
    assert_eq!(pts.len(), 27);
    let mut data = KinematicsData::new(&model);
    let tip = model.fingers()[0].tip_link;
    for q in [
        [SWING.0, FLEX1.0, FLEX2.0],
        [SWING.1, FLEX1.1, FLEX2.1],
        [0.0, 0.0, 1.0],
        [SWING.1, FLEX1.0, FLEX2.1],
    ] {
        forward_kinematics(&model, &mut data, &JointVector::from_slice(&q));
        let p = data.hand_from(tip).translation.vector;
        assert!(
            pts.iter().any(|s| (s.coords - p).norm() < 1e-12),
            "grid misses {q:?}"
        );
    }
}

#[test]
fn sampling_is_deterministic_and_independent_of_thread_count() {
    let model = one_finger_model();
    let opts = halton(40_000);
    let a = sample_workspaces(&model, &opts, &|_| {}).unwrap();
    let b = sample_workspaces(&model, &opts, &|_| {}).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let c = pool.install(|| sample_workspaces(&model, &opts, &|_| {}).unwrap());
    assert_eq!(a, b);
    assert_eq!(a, c);
}

#[test]
fn progress_increments_add_up_to_the_planned_count() {
    let model = build(
        vec![
            analytic_finger(
                "a",
                FingerRole::Thumb,
                base_at(0.0, 0.0, 0.0),
                ["a1", "a2", "a3"],
            ),
            analytic_finger(
                "b",
                FingerRole::Index,
                base_at(0.0, 0.0, 0.03),
                ["b1", "b2", "b3"],
            ),
        ],
        &[
            ("a1", -1.0, 1.0),
            ("a2", -1.0, 1.0),
            ("a3", 0.0, 2.0),
            ("b1", -1.0, 1.0),
            ("b2", -1.0, 1.0),
            ("b3", 0.0, 2.0),
        ],
    );
    let opts = halton(20_001);
    let done = AtomicU64::new(0);
    let calls = AtomicU64::new(0);
    let ws = sample_workspaces(&model, &opts, &|n| {
        done.fetch_add(n, Ordering::Relaxed);
        calls.fetch_add(1, Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(planned_sample_count(&model, &opts).unwrap(), 40_002);
    assert_eq!(done.load(Ordering::Relaxed), 40_002);
    assert_eq!(ws.sample_count(), 40_002);
    assert!(calls.load(Ordering::Relaxed) >= 2);
}

#[test]
fn finger_selection_by_name() {
    let model = one_finger_model();
    let opts = WorkspaceOptions {
        sampling: Sampling::Halton {
            samples_per_finger: 10,
        },
        fingers: Some(vec!["f".into()]),
    };
    assert_eq!(
        sample_workspaces(&model, &opts, &|_| {})
            .unwrap()
            .fingers
            .len(),
        1
    );
    let bad = WorkspaceOptions {
        fingers: Some(vec!["pinky".into()]),
        ..opts
    };
    let e = sample_workspaces(&model, &bad, &|_| {}).unwrap_err();
    assert!(
        matches!(e, WorkspaceError::UnknownFinger(ref n) if n == "pinky"),
        "{e}"
    );
}

#[test]
fn bad_options_are_typed_errors() {
    let model = one_finger_model();
    for (opts, field) in [
        (halton(0), "samples_per_finger"),
        (
            WorkspaceOptions {
                sampling: Sampling::Grid { grid_steps: 1 },
                fingers: None,
            },
            "grid_steps",
        ),
        (
            WorkspaceOptions {
                sampling: Sampling::Grid {
                    grid_steps: 100_000,
                },
                fingers: None,
            },
            "grid_steps",
        ),
    ] {
        match sample_workspaces(&model, &opts, &|_| {}) {
            Err(WorkspaceError::InvalidOptions { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected InvalidOptions({field}), got {other:?}"),
        }
    }
    let ws = sample_workspaces(&model, &halton(100), &|_| {}).unwrap();
    for h in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            ws.volumes(h),
            Err(WorkspaceError::InvalidOptions { .. })
        ));
    }
    // Far too fine for the extent: voxel indices would overflow.
    assert!(matches!(
        ws.volumes(1e-9),
        Err(WorkspaceError::Voxel { .. })
    ));
}

#[test]
fn empty_actuator_interval_names_the_actuator() {
    // The actuator's limits [1, 2] rad do not meet the joint's limits [-0.3, 0.3].
    let model = build(
        vec![analytic_finger(
            "f",
            FingerRole::Index,
            base_at(0.0, 0.0, 0.0),
            ["s", "p", "d"],
        )],
        &[("s", 1.0, 2.0), ("p", -1.0, 1.0), ("d", 0.0, 2.0)],
    );
    let e = sample_workspaces(&model, &halton(10), &|_| {}).unwrap_err();
    match &e {
        WorkspaceError::ActuatorRange {
            finger, actuator, ..
        } => assert_eq!((finger.as_str(), actuator.as_str()), ("f", "s")),
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("'s'"), "{e}");
}

#[test]
fn regression_halton_chunk_boundaries_do_not_repeat_samples() {
    // Chunks start their generator at their own index: consecutive samples across a chunk
    // boundary must differ (a restart at index 0 would repeat the first points).
    let model = one_finger_model();
    let ws = sample_workspaces(&model, &halton(20_000), &|_| {}).unwrap();
    let pts = &ws.fingers[0].points_h;
    let mut keys: Vec<[u64; 3]> = pts
        .iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), pts.len());
}

fn cloud() -> impl Strategy<Value = Vec<Point3<f64>>> {
    // Coordinates on a 2^-20 m lattice so that shifts by whole voxels are exact.
    prop::collection::vec(
        (-20_000i64..20_000, -20_000i64..20_000, -20_000i64..20_000),
        0..300,
    )
    .prop_map(|v| {
        v.into_iter()
            .map(|(x, y, z)| {
                Point3::new(x as f64, y as f64, z as f64) * (1.0 / (1u64 << 20) as f64)
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn voxel_sets_are_invariant_under_whole_voxel_shifts_and_intersections_are_symmetric(
        a in cloud(),
        b in cloud(),
        shift in (-50i64..50, -50i64..50, -50i64..50),
    ) {
        let h = 1.0 / 512.0; // ~1.95 mm, a power of two
        let sa = VoxelSet::from_points(&a, h).unwrap();
        let sb = VoxelSet::from_points(&b, h).unwrap();
        let t = Vector3::new(shift.0 as f64, shift.1 as f64, shift.2 as f64) * h;
        let a_shifted: Vec<Point3<f64>> = a.iter().map(|p| p + t).collect();
        let b_shifted: Vec<Point3<f64>> = b.iter().map(|p| p + t).collect();
        let sa2 = VoxelSet::from_points(&a_shifted, h).unwrap();
        let sb2 = VoxelSet::from_points(&b_shifted, h).unwrap();
        prop_assert_eq!(sa.len(), sa2.len());
        let ab = sa.intersection_len(&sb).unwrap();
        prop_assert_eq!(ab, sb.intersection_len(&sa).unwrap());
        prop_assert_eq!(ab, sa2.intersection_len(&sb2).unwrap());
        prop_assert!(ab <= sa.len().min(sb.len()));
        prop_assert_eq!(sa.intersection_len(&sa).unwrap(), sa.len());
        // Brute force: distinct floor-index triples.
        let mut idx: Vec<[i64; 3]> = a.iter().map(|p| [(p.x / h).floor() as i64, (p.y / h).floor() as i64, (p.z / h).floor() as i64]).collect();
        idx.sort();
        idx.dedup();
        prop_assert_eq!(&idx, &sa.indices().collect::<Vec<_>>());
    }
}
