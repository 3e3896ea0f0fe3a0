//! Grasp synthesis of the orchard gestures on the library's objects (issue: objects, gestures
//! and grasp synthesis, tests). The truths are geometric (the closed-form distances of the
//! geometry crate, re-evaluated here at the planned configuration) and the paper's outcomes.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use orchard_geometry::{object_proximity, GeometryData, GeometryModel, Segment};
use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_object::builtin_object;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::{plan_gesture, plan_table2};
use orchard_planning::plan::{close_at, GraspPlan, JointStiffness, PlanOptions, PlanStatus};

fn plan(gesture: &str, object: &str) -> GraspPlan {
    plan_with(gesture, object, &PlanOptions::default())
}

fn plan_with(gesture: &str, object: &str, options: &PlanOptions) -> GraspPlan {
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let object = builtin_object(object).unwrap();
    plan_gesture(&model, &lib, gesture, &object, options).unwrap()
}

/// The deepest penetration of any hand object into the object at the plan's configuration,
/// recomputed from scratch.
fn deepest_penetration(plan: &GraspPlan, object: &str) -> f64 {
    let model = orchard_hand();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let object = builtin_object(object).unwrap();
    let mut q = model.zero_joints();
    for (i, n) in model.dof_names().iter().enumerate() {
        q[i] = plan.configuration[*n];
    }
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &mut kin, &q);
    let mut data = GeometryData::new(&geometry);
    data.update(&geometry, &kin.hand_from_link);
    let [w, x, y, z] = plan.object_orientation_h;
    let [px, py, pz] = plan.object_position_h;
    let pose = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(px, py, pz),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)),
    );
    (0..geometry.len())
        .map(|i| object_proximity(&geometry, &data, i, object.shape().unwrap(), &pose).distance())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_two_finger_pinch_of_the_cherry_tomato_touches_both_pads_without_penetrating() {
    let p = plan("two_finger_pinch", "cherry_tomato_26");
    let pads: Vec<&str> = p
        .contacts
        .iter()
        .filter(|c| c.segment == Segment::Fingertip)
        .filter_map(|c| c.finger.as_deref())
        .collect();
    assert!(
        pads.contains(&"thumb") && pads.contains(&"index"),
        "{:?}: {pads:?}",
        p.status
    );
    let d = deepest_penetration(&p, "cherry_tomato_26");
    assert!(d >= -1e-4 - 1e-9, "penetration {d} m");
}

/// The target pattern (about 10 s in the test profile for the nine plans): a-f, h and i
/// plan `stable` and g fails on geometry (docs/gestures.md, "What the grasp synthesis finds").
#[test]
fn table2_pattern_eight_groups_stable_and_the_branch_fails() {
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let objects = orchard_object::builtin_objects();
    let r = plan_table2(&model, &lib, &objects, &PlanOptions::default()).unwrap();
    assert_eq!(r.groups.len(), 9);
    let summary: Vec<String> = r
        .groups
        .iter()
        .map(|g| format!("{} {} {}: {}", g.group, g.gesture, g.object, g.plan.status))
        .collect();
    for g in &r.groups {
        if g.group == "g" {
            assert!(!g.stable, "{summary:#?}");
            // The reason is geometry or joint range, not a mechanics verdict on good contacts.
            assert!(
                matches!(
                    g.plan.status,
                    PlanStatus::InsufficientContact { .. }
                        | PlanStatus::Collision { .. }
                        | PlanStatus::Unreachable { .. }
                        | PlanStatus::NotForceClosure { .. }
                ),
                "{summary:#?}"
            );
        } else {
            assert!(g.stable, "{summary:#?}");
        }
    }
    assert_eq!(r.agreements, 9, "{summary:#?}");
}

#[test]
fn the_pinches_of_table2_groups_a_and_b_plan_stable_and_the_branch_g_does_not() {
    for (gesture, object) in [
        ("two_finger_pinch", "cherry_tomato_26"),
        ("three_finger_pinch", "small_citrus_38"),
    ] {
        let p = plan(gesture, object);
        assert!(p.status.is_stable(), "{gesture} on {object}: {}", p.status);
        assert_eq!(p.force_closure, Some(true));
        assert_eq!(p.load_cases.len(), 6);
        assert!(p.load_cases.iter().all(|c| c.holds), "{:?}", p.load_cases);
        // Every reported normal force is positive and every contact is on the object surface
        // to within the touch band.
        for c in &p.contacts {
            assert!(c.normal_force.is_some_and(|f| f >= 0.0), "{c:?}");
            assert!(c.gap.abs() <= 5e-4 + 1e-12, "{c:?}");
        }
    }
    let g = plan("branch_grasp", "branch_8");
    assert!(!g.status.is_stable(), "{}", g.status);
    // For a reason of geometry or joint range, like the paper's 0/3, not a mechanics verdict.
    assert!(
        matches!(
            g.status,
            PlanStatus::Collision { .. }
                | PlanStatus::InsufficientContact { .. }
                | PlanStatus::Unreachable { .. }
        ),
        "{}",
        g.status
    );
}

#[test]
fn plans_are_deterministic_for_a_seed() {
    let a = plan("three_finger_pinch", "small_citrus_38");
    let b = plan("three_finger_pinch", "small_citrus_38");
    assert_eq!(a.configuration, b.configuration);
    assert_eq!(a.object_position_h, b.object_position_h);
    assert_eq!(a.status, b.status);
    assert_eq!(a.evaluations, b.evaluations);
}

#[test]
fn plans_with_another_seed_are_deterministic_too() {
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let object = builtin_object("cherry_tomato_26").unwrap();
    let mut options = PlanOptions::default();
    options.search.seed = 7;
    let a = plan_gesture(&model, &lib, "two_finger_pinch", &object, &options).unwrap();
    let b = plan_gesture(&model, &lib, "two_finger_pinch", &object, &options).unwrap();
    assert_eq!(a.configuration, b.configuration);
    assert_eq!(a.object_position_h, b.object_position_h);
    assert_eq!(a.status, b.status);
    assert_eq!(a.dynamic_margin, b.dynamic_margin);
    assert_eq!(a.evaluations, b.evaluations);
}

/// The palm grasp (Table 2 f) holds the fruit on the palm against the adducted thumb, a still
/// side stop: the placement moves the fruit onto it, so the thumb touches with one of its
/// expected segments (middle or proximal) and the palm touches, with no link penetrating the
/// fruit by more than 0.1 mm (re-checked from scratch).
#[test]
fn the_palm_grasp_puts_the_fruit_against_the_still_thumb_and_the_palm() {
    let p = plan("palm_grasp", "small_citrus_58");
    let thumb = p.contacts.iter().any(|c| {
        c.finger.as_deref() == Some("thumb")
            && matches!(c.segment, Segment::Middle | Segment::Proximal)
    });
    let palm = p.contacts.iter().any(|c| c.finger.is_none());
    assert!(thumb && palm, "{}: {:?}", p.status, p.contacts);
    assert!(
        !matches!(
            p.status,
            PlanStatus::InsufficientContact { .. }
                | PlanStatus::Collision { .. }
                | PlanStatus::Unreachable { .. }
        ),
        "{}",
        p.status
    );
    let d = deepest_penetration(&p, "small_citrus_58");
    assert!(d >= -1e-4 - 1e-9, "penetration {d} m");
}

#[test]
fn unknown_gesture_names_are_errors_listing_the_known_ones() {
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let object = builtin_object("large_citrus_61").unwrap();
    let e = plan_gesture(
        &model,
        &lib,
        "no_such_gesture",
        &object,
        &PlanOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no_such_gesture") && e.contains("two_finger_pinch"),
        "{e}"
    );
}

/// Issue 8, section 4: the four-finger enveloping grasp of the navel orange (ellipsoid 79 x 71
/// mm, 234 g) touches at least eight segments, the palm among them, and no link penetrates the
/// orange by more than the closing's 0.1 mm (re-checked from scratch at the planned pose).
#[test]
fn the_four_finger_enveloping_grasp_of_the_navel_orange_touches_eight_segments_and_the_palm() {
    let p = plan("four_finger_grasp", "navel_orange");
    let mut segments: Vec<(Option<String>, Segment)> = p
        .contacts
        .iter()
        .map(|c| (c.finger.clone(), c.segment))
        .collect();
    segments.sort();
    segments.dedup();
    assert!(segments.len() >= 8, "{}: {segments:?}", p.status);
    assert!(
        segments
            .iter()
            .any(|(f, s)| f.is_none() && *s == Segment::Palm),
        "{segments:?}"
    );
    // Every contact is on the orange's surface to within the touch band.
    for c in &p.contacts {
        assert!(c.gap.abs() <= 5e-4 + 1e-12, "{c:?}");
    }
    let d = deepest_penetration(&p, "navel_orange");
    assert!(d >= -1e-4 - 1e-9, "penetration {d} m");
}

/// The default joint stiffness is the servo stiffness of the control crate: with the gains of
/// data/control.toml (Kp 40 V/rad) and the N20 data (k_t_out 0.3 N m/A, R = 6 V / 0.5 A = 12
/// ohm), Kp k_t_out / R = 1.0 N m/rad at every DOF (the coupled swings too: one actuator with
/// ratios -1 and +1 gives 1 / C_q[i][i] = k_u).
#[test]
fn the_default_joint_stiffness_is_the_servo_stiffness_of_the_pid_gains() {
    let model = orchard_hand();
    let options = PlanOptions::default();
    assert_eq!(options.joint_stiffness, JointStiffness::Servo);
    let k = options.joint_stiffness.per_dof(&model).unwrap().unwrap();
    assert_eq!(k.len(), model.dof_count());
    for (i, k) in k.iter().enumerate() {
        assert!((k - 40.0 * 0.3 / 12.0).abs() < 1e-9, "dof {i}: {k}");
    }
    assert_eq!(JointStiffness::Rigid.per_dof(&model).unwrap(), None);
    let e = JointStiffness::Uniform { n_m_per_rad: -1.0 }
        .per_dof(&model)
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint_stiffness"), "{e}");
}

/// With the lightest grip as the held grip (`HeldGripModel::LightestGrip`), the dynamic test
/// goes through the grasp stiffness with the servo compliance: the held grip's
/// margins under the 1.8 m/s² cases differ from those of rigid joints (compliant joints shift
/// the load between the contacts), while the static grip under the weight alone is the same.
#[test]
fn servo_compliance_changes_the_held_grip_of_the_dynamic_test() {
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let object = builtin_object("cherry_tomato_26").unwrap();
    // One placement (no search), so that the pose and the contacts are the same and only the
    // joint stiffness differs.
    let mut fixed = PlanOptions::default();
    fixed.search.samples = 0;
    fixed.search.refine_rounds = 0;
    fixed.held_grip = orchard_planning::plan::HeldGripModel::LightestGrip;
    let rigid_fixed = PlanOptions {
        joint_stiffness: JointStiffness::Rigid,
        ..fixed.clone()
    };
    let a = plan_gesture(&model, &lib, "two_finger_pinch", &object, &fixed).unwrap();
    let b = plan_gesture(&model, &lib, "two_finger_pinch", &object, &rigid_fixed).unwrap();
    assert_eq!(a.configuration, b.configuration);
    assert_eq!(a.contacts.len(), b.contacts.len());
    for (ca, cb) in a.contacts.iter().zip(&b.contacts) {
        let (fa, fb) = (ca.normal_force.unwrap(), cb.normal_force.unwrap());
        assert!((fa - fb).abs() <= 1e-6 * fa.abs().max(1e-3), "{fa} vs {fb}");
    }
    let margins = |p: &GraspPlan| -> Vec<f64> {
        p.load_cases
            .iter()
            .map(|c| c.least_cone_margin.unwrap())
            .collect()
    };
    let (ma, mb) = (margins(&a), margins(&b));
    assert_eq!(ma.len(), 6);
    assert!(
        ma.iter().zip(&mb).any(|(x, y)| (x - y).abs() > 1e-6),
        "servo {ma:?} vs rigid {mb:?}"
    );
}

#[test]
fn the_palm_grasp_holds_with_the_servo_squeeze_and_slips_with_the_lightest_grip() {
    let model = orchard_hand();
    let lib = GestureLibrary::builtin();
    let object = builtin_object("small_citrus_58").unwrap();
    let squeezed =
        plan_gesture(&model, &lib, "palm_grasp", &object, &PlanOptions::default()).unwrap();
    assert!(squeezed.status.is_stable(), "{}", squeezed.status);
    assert_eq!(squeezed.load_cases.len(), 6);
    assert!(
        squeezed.load_cases.iter().all(|c| c.holds),
        "{:?}",
        squeezed.load_cases
    );
    // The squeeze preloads the finger pads: several contacts carry force under the weight.
    let held = squeezed.held_grip.as_ref().expect("evaluated");
    assert_eq!(held.model, "squeeze");
    let loaded = squeezed
        .contacts
        .iter()
        .filter(|c| c.held_normal_force.is_some_and(|f| f > 1e-3))
        .count();
    assert!(loaded >= 3, "{:?}", squeezed.contacts);
    let lightest = plan_gesture(
        &model,
        &lib,
        "palm_grasp",
        &object,
        &PlanOptions {
            held_grip: orchard_planning::plan::HeldGripModel::LightestGrip,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    assert!(
        matches!(
            lightest.status,
            PlanStatus::Infeasible {
                cause: orchard_planning::plan::InfeasibleCause::DynamicSlip { .. },
                ..
            }
        ),
        "{}",
        lightest.status
    );
}

/// The hand, its geometry, the gesture's target for the object and the object, for `close_at`.
fn closing_setup(
    gesture: &str,
    object: &str,
) -> (
    orchard_model::HandModel,
    GeometryModel,
    orchard_planning::plan::PlanTarget,
    orchard_object::Object,
) {
    let model = orchard_hand();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let object = builtin_object(object).unwrap();
    let gesture = GestureLibrary::builtin()
        .gesture(gesture)
        .unwrap()
        .validate_for(&model)
        .unwrap();
    let target = orchard_planning::gesture_plan::plan_target(&gesture, &object).unwrap();
    (model, geometry, target, object)
}

/// The preshape's least signed distance to the object at `pose` (closed forms of the geometry
/// crate, recomputed here).
fn preshape_clearance(
    target: &orchard_planning::plan::PlanTarget,
    object: &orchard_object::Object,
    pose: &nalgebra::Isometry3<f64>,
) -> f64 {
    let model = orchard_hand();
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(
        &model,
        &mut kin,
        &model.joints_from_actuators(&target.preshape),
    );
    let mut data = GeometryData::new(&geometry);
    data.update(&geometry, &kin.hand_from_link);
    (0..geometry.len())
        .map(|i| object_proximity(&geometry, &data, i, object.shape().unwrap(), pose).distance())
        .fold(f64::INFINITY, f64::min)
}

/// A trial's placement cannot overlap the open hand: `close_at` pushes an object drawn into
/// the preshape out of it before closing (it would otherwise be `unreachable`), and the moved
/// placement is clear of every link at the preshape (recomputed from scratch).
#[test]
fn an_object_placed_into_the_open_hand_is_pushed_out_before_the_hand_closes() {
    let (model, geometry, target, object) = closing_setup("two_finger_pinch", "cherry_tomato_26");
    let options = PlanOptions::default();
    let p = plan("two_finger_pinch", "cherry_tomato_26");
    assert!(p.status.is_stable(), "{}", p.status);
    // Move the fruit along an axis of H until the preshape penetrates it by 2 mm or more.
    let mut moved = None;
    'search: for shift in [0.005, 0.01, 0.015, 0.02, 0.03] {
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut pose = p.hand_from_object();
                pose.translation.vector[axis] += sign * shift;
                if preshape_clearance(&target, &object, &pose) < -0.002 {
                    moved = Some(pose);
                    break 'search;
                }
            }
        }
    }
    let pose = moved.expect("a shift that puts the fruit into the open hand");
    let closed = close_at(&model, &geometry, &target, &object, &options, &pose).unwrap();
    assert!(closed.cleared_m > 0.002, "cleared {} m", closed.cleared_m);
    assert!(
        !matches!(closed.failure, Some(PlanStatus::Unreachable { .. })),
        "{:?}",
        closed.failure
    );
    let clearance = preshape_clearance(&target, &object, &closed.hand_from_object);
    assert!(
        clearance >= -1e-6,
        "still {clearance} m inside the open hand"
    );
    // A placement clear of the hand is not moved.
    let closed = close_at(
        &model,
        &geometry,
        &target,
        &object,
        &options,
        &p.hand_from_object(),
    )
    .unwrap();
    assert_eq!(closed.cleared_m, 0.0);
    assert!(closed.failure.is_none() && closed.formation.is_none());
}

/// An object moved onto the palm rests on whatever it meets there. A fruit clear of the open
/// hand but centred past the palm's distal edge is moved onto that edge along an oblique
/// normal, into the middle finger's proximal phalanx (before this rule: `unreachable`, the
/// preshape penetrating it by 1-3 mm); it is pushed back out and rests on the hand, clear of
/// every link (recomputed from scratch) and within the touch band of the nearest.
#[test]
fn a_fruit_moved_onto_the_palm_edge_rests_on_the_hand_without_entering_a_finger() {
    let (model, geometry, target, object) = closing_setup("four_finger_grasp", "ugly_orange_90");
    let options = PlanOptions::default();
    let Some(&orchard_object::Shape::Sphere { radius: r }) = object.shape() else {
        panic!("the 90 mm orange is a sphere");
    };
    for x in [0.014, 0.02, 0.025] {
        for z in [-0.005, 0.0] {
            // 1 mm below the palm surface (y_H = -12.2 mm), past its edge (x_H = 12 mm).
            let pose = Isometry3::from_parts(
                Translation3::new(x, -0.0122 - r - 0.001, z),
                UnitQuaternion::identity(),
            );
            assert!(preshape_clearance(&target, &object, &pose) > 5e-4);
            let closed = close_at(&model, &geometry, &target, &object, &options, &pose).unwrap();
            assert!(
                !matches!(closed.failure, Some(PlanStatus::Unreachable { .. })),
                "at x {x}, z {z}: {:?}",
                closed.failure
            );
            let clearance = preshape_clearance(&target, &object, &closed.hand_from_object);
            assert!(
                (-1e-6..=options.touch_band).contains(&clearance),
                "at x {x}, z {z}: {clearance} m from the open hand"
            );
        }
    }
}

/// A trial whose closing misses an expected contact is still analysed: `close_at` builds the
/// problem from the contacts there are and reports the missing ones as `formation` (the
/// plan's `insufficient_contact`), so that the stability tests decide whether they hold.
#[test]
fn a_closing_that_misses_an_expected_contact_still_gives_the_problem_of_the_contacts_it_made() {
    let (model, geometry, target, object) = closing_setup("four_finger_pinch", "large_citrus_61");
    let options = PlanOptions::default();
    let p = plan("four_finger_pinch", "large_citrus_61");
    assert!(p.status.is_stable(), "{}", p.status);
    let approach = p.approach_cosine.unwrap();
    assert!(approach < 0.1, "precondition: a grazing finger: {approach}");
    // The ring pad touches the edge of the fruit: a shift of 2 mm away from it (+x_H, toward
    // the index side, or along -z_H) loses it for some direction; find one.
    let mut found = None;
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut pose = p.hand_from_object();
            pose.translation.vector[axis] += sign * 0.002;
            let c = close_at(&model, &geometry, &target, &object, &options, &pose).unwrap();
            if c.formation.is_some() && c.failure.is_none() {
                found = Some(c);
            }
        }
    }
    let closed = found.expect("a 2 mm shift that loses an expected contact");
    let missing = closed.formation.as_ref().unwrap();
    assert!(
        matches!(missing, PlanStatus::InsufficientContact { .. }),
        "{missing}"
    );
    let problem = closed
        .problem
        .as_ref()
        .expect("the problem of the contacts made");
    assert_eq!(problem.contacts().len(), closed.contact_names.len());
    assert!(!problem.contacts().is_empty());
    // The plan judges the same placement `insufficient_contact` and stops there.
    let evaluator = orchard_planning::plan::CandidateEvaluator::new(
        &model, &geometry, &target, &object, &options,
    )
    .unwrap();
    let judged = evaluator.evaluate(&closed.hand_from_object);
    assert!(
        matches!(judged.status, PlanStatus::InsufficientContact { .. }),
        "{}",
        judged.status
    );
}

/// The plan's approach cosine against finite differences: each contact point (fixed on its
/// link) moved by forward kinematics along a small step of the synergy, its velocity projected
/// on the contact normal; per finger the best, over the fingers the least.
#[test]
fn the_approach_cosine_is_the_contact_points_closing_direction_against_the_normal() {
    for (gesture, object) in [
        ("two_finger_pinch", "cherry_tomato_26"),
        ("three_finger_grasp", "large_citrus_61"),
    ] {
        let (model, _, target, _) = closing_setup(gesture, object);
        let p = plan(gesture, object);
        let u0 = p.closing.actuator_positions.clone();
        let step = 1e-6;
        let mut u1 = u0.clone();
        for a in 0..u1.len() {
            u1[a] += step * target.synergy[a];
        }
        let mut k0 = KinematicsData::new(&model);
        let mut k1 = KinematicsData::new(&model);
        forward_kinematics(&model, &mut k0, &model.joints_from_actuators(&u0));
        forward_kinematics(&model, &mut k1, &model.joints_from_actuators(&u1));
        let mut best: std::collections::BTreeMap<String, f64> = Default::default();
        for c in &p.contacts {
            let Some(finger) = &c.finger else { continue };
            let link = model.link_id(&c.link).unwrap();
            let x = nalgebra::Point3::from(c.position_h);
            let local = k0.hand_from_link[link.0].inverse_transform_point(&x);
            let v = (k1.hand_from_link[link.0] * local - x) / step;
            if v.norm() < 1e-6 {
                continue;
            }
            let cos = v.dot(&nalgebra::Vector3::from(c.normal_h)) / v.norm();
            let e = best.entry(finger.clone()).or_insert(f64::NEG_INFINITY);
            *e = e.max(cos);
        }
        let least = best.values().copied().fold(f64::INFINITY, f64::min);
        let reported = p.approach_cosine.unwrap();
        assert!(
            (least - reported).abs() < 1e-4,
            "{gesture}: {reported} vs finite differences {least} ({best:?})"
        );
    }
}

/// A plan's final analysis leaves the L1 volume out by default (its full hull cost two thirds
/// of that analysis); asked for, the volume comes with the full hull, and the plan is the same
/// grasp with the same epsilon_L1 from both algorithms (nearest-facet search and full hull).
#[test]
fn a_plan_reports_the_volume_only_when_asked_and_its_epsilon_does_not_depend_on_it() {
    let fast = plan("palm_grasp", "small_citrus_58");
    let mut options = PlanOptions::default();
    options.analysis.quality.compute_volume = true;
    let full = plan_with("palm_grasp", "small_citrus_58", &options);
    let q_fast = fast.analysis.as_ref().unwrap().quality.as_ref().unwrap();
    let q_full = full.analysis.as_ref().unwrap().quality.as_ref().unwrap();
    assert!(q_fast.volume_l1.is_none());
    assert!(q_full.volume_l1.unwrap() > 0.0);
    assert_eq!(fast.object_position_h, full.object_position_h);
    assert!(q_fast.epsilon_l1 > 0.0);
    assert!(
        (q_fast.epsilon_l1 - q_full.epsilon_l1).abs() <= 1e-12 * q_full.epsilon_l1,
        "{} vs {}",
        q_fast.epsilon_l1,
        q_full.epsilon_l1
    );
}
