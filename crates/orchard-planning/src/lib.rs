//! Grasp planning for hand models.
//!
//! - [`mod@fingertip_grasp`]: place a sphere in the hand frame H, choose fingertip contact points
//!   on it ([`pinch_targets`]: thumb opposing the other fingers on a great circle), solve the
//!   numerical IK so that each fingertip pad touches its point, and build the object-frame
//!   contacts, the hand Jacobian and the [`orchard_grasp::HandLoad`] (motor torque limits and
//!   torque constants from the model).
//! - [`mod@fingertip_analysis`]: such a grasp as an `orchard_grasp` problem, analysed by the one
//!   grasp pipeline (`orchard_grasp::analysis::analyze_grasp`) under the object's weight and
//!   optional accelerations (the paper's 1.8 m/s² dynamic test, section 5.1): force closure,
//!   contact forces with the patch sizes at their own forces, Hertz peak pressures, joint and
//!   actuator torques, motor currents, and the held grip through each acceleration.
//! - [`paper`]: the paper's test objects used as defaults.
//! - [`mod@hertz`]: one Hertz contact of a fingertip pad and a fruit with those defaults, the
//!   `hertz` command's report.
//!
//! - [`mod@gesture`]: the 13 orchard gestures (`data/gestures.toml`, a reconstruction of the
//!   paper's Figure 1), the Table 2 groups and the Table 3 forces, resolved against a hand model
//!   into actuator-space preshapes and closing synergies.
//!
//! - [`mod@range`]: the graspable range, every gesture planned on citrus spheres of a sweep of
//!   diameters (paper section 5.1), the smallest and largest diameter with a stable gesture.
//!
//! - [`mod@squeeze`]: the held grip of a position-servoed hand, squeezed past first contact
//!   along the gesture's synergy (the compliant grip of `orchard_grasp`), under the weight and
//!   through the dynamic-test cases; the one definition that grasp synthesis judges and the
//!   experiments hold.
//!
//! Units SI (m, N, N m, rad, kg, A); frames named in field names (`_h`: hand frame H, `_link`:
//! a link frame, `_object`: the object frame, centred on the sphere and aligned with H).
//!
//! ```
//! use orchard_model::builtin::orchard_hand;
//! use orchard_planning::*;
//!
//! let model = orchard_hand();
//! let radius = 0.0305; // 61 mm citrus
//! let sphere = Sphere { center_h: PinchLayout::orchard_sphere_center_h(radius, 0.010), radius };
//! let targets = pinch_targets(&PinchLayout::orchard_three_finger())?;
//! let grasp = fingertip_grasp(&model, &sphere, &targets, &FingertipGraspOptions::default())?;
//! assert!(grasp.is_reached());
//! // 138 g, palm facing down (gravity along -y_H), plus the paper's ±1.8 m/s² cases.
//! let load = ObjectLoad::with_dynamic_test(0.138, gravity_palm_down_h());
//! let analysis = analyze_fingertip_grasp(&grasp, &load, &FingertipAnalysisOptions::default())?;
//! assert_eq!(analysis.analysis.unwrap().force_closure, Some(true));
//! # Ok::<(), PlanningError>(())
//! ```

pub mod batch;
pub mod closing;
pub mod error;
pub mod fingertip_analysis;
pub mod fingertip_grasp;
pub mod gesture;
pub mod gesture_plan;
pub mod hand_object;
pub mod hertz;
pub mod joint_stiffness;
pub mod paper;
pub mod plan;
pub mod range;
pub mod search;
pub mod squeeze;

pub use error::PlanningError;
pub use fingertip_analysis::{
    analyze_fingertip_grasp, dynamic_test_accelerations, fingertip_problem, gravity_palm_down_h,
    FingertipAnalysisOptions, FingertipGraspAnalysis, ObjectLoad, DYNAMIC_TEST_ACCELERATION,
    STANDARD_GRAVITY,
};
pub use fingertip_grasp::{
    fingertip_grasp, hand_load_of, pinch_targets, FingerContactReport, FingertipContactModel,
    FingertipGrasp, FingertipGraspOptions, FingertipTarget, GraspReach, PinchLayout, Sphere,
    NOMINAL_PATCH_FORCE,
};
pub use paper::{
    hertz_default_fruit, pinch_default_fruit, RoundFruit, HERTZ_DEFAULT_OBJECT,
    PINCH_DEFAULT_OBJECT,
};
