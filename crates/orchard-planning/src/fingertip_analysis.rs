//! Force analysis of a [`FingertipGrasp`]: the grasp becomes an `orchard_grasp`
//! [`GraspProblem`] (its contacts, the sphere as the object, the object's weight and
//! accelerations, the pads' Hertz data and the hand's Jacobian with its actuator limits) and
//! is analysed by the one grasp pipeline, [`orchard_grasp::analysis::analyze_grasp`]: force
//! closure, quality, the optimal contact forces under the weight with joint torques
//! `J_h^T lambda`, actuator torques, motor currents and Hertz peak pressures, and the held
//! grip through each acceleration (the paper's dynamic test, section 5.1).
//!
//! The object frame is the grasp's (centred on the sphere, axes of H), so accelerations and
//! gravity are given in H. The external wrench of a case is `m (g - a)` through the centre
//! (`orchard_grasp::gravity_and_inertia_wrench`: the d'Alembert force of the acceleration `a` of
//! the hand, in which the object is held still).
//!
//! By default the patch limits of the contacts follow each contact's own normal force
//! ([`orchard_grasp::ContactLimits::FOLLOW_FORCE`]): [`crate::fingertip_grasp()`] evaluates the
//! Hertz patches at a nominal force, the analysis iterates them to the forces it finds.

use nalgebra::Vector3;
use orchard_grasp::analysis::{analyze_grasp, AnalysisOptions, ContactLimits, GraspAnalysis};
use orchard_grasp::problem::{ContactHertz, GraspProblem, LoadCase};
use orchard_object::Object;
use serde::Serialize;

use crate::{FingertipGrasp, PlanningError};

/// The paper's dynamic-stability acceleration, m/s² (section 5.1: 1.8 m/s² along each axis,
/// over a 0.3 m move).
pub const DYNAMIC_TEST_ACCELERATION: f64 = 1.8;

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Gravity in H with the palm facing down (the palm faces `-y_H`), m/s².
pub fn gravity_palm_down_h() -> Vector3<f64> {
    Vector3::new(0.0, -STANDARD_GRAVITY, 0.0)
}

/// The six accelerations `±a` along `x`, `y`, `z` of H (m/s²), in that order.
pub fn dynamic_test_accelerations(a: f64) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(6);
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut v = Vector3::zeros();
            v[axis] = sign * a;
            out.push(v);
        }
    }
    out
}

/// The load on the object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectLoad {
    /// Object mass, kg (> 0).
    pub mass: f64,
    /// Gravity in H, m/s² (e.g. [`gravity_palm_down_h`]).
    pub gravity_h: Vector3<f64>,
    /// Accelerations of the hand (and the held object) in H, m/s², analysed in addition to the
    /// static case.
    pub accelerations_h: Vec<Vector3<f64>>,
}

impl ObjectLoad {
    /// The static weight only.
    pub fn static_weight(mass: f64, gravity_h: Vector3<f64>) -> Self {
        ObjectLoad {
            mass,
            gravity_h,
            accelerations_h: Vec::new(),
        }
    }
    /// The static weight plus the paper's dynamic test, `±1.8 m/s²` along each axis of H.
    pub fn with_dynamic_test(mass: f64, gravity_h: Vector3<f64>) -> Self {
        ObjectLoad {
            mass,
            gravity_h,
            accelerations_h: dynamic_test_accelerations(DYNAMIC_TEST_ACCELERATION),
        }
    }
}

/// Settings of [`analyze_fingertip_grasp`]: the grasp pipeline's, with the contact limits
/// following the force by default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FingertipAnalysisOptions {
    pub analysis: AnalysisOptions,
}

impl Default for FingertipAnalysisOptions {
    fn default() -> Self {
        FingertipAnalysisOptions {
            analysis: AnalysisOptions {
                contact_limits: ContactLimits::FOLLOW_FORCE,
                ..AnalysisOptions::default()
            },
        }
    }
}

/// Result of [`analyze_fingertip_grasp`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingertipGraspAnalysis {
    /// Whether the grasp's pads reached their targets; when not, nothing else is computed.
    pub reachable: bool,
    /// The grasp pipeline's report (with `reachable`).
    #[serde(flatten)]
    pub analysis: Option<GraspAnalysis>,
}

/// The grasp problem of `grasp` under `load`: contacts named by finger, the sphere (centre of
/// mass at its centre, torque length scale its radius), gravity and the accelerations as load
/// cases, the pads' Hertz pairs with the object's allowable pressure, and the hand load when
/// the grasp has one.
///
/// Errors: a mass, gravity or acceleration outside the ranges of `orchard_grasp::problem`.
pub fn fingertip_problem(
    grasp: &FingertipGrasp,
    load: &ObjectLoad,
) -> Result<GraspProblem, PlanningError> {
    let field = |path: &str| match path {
        "object.mass" => "load.mass".to_string(),
        "gravity" => "load.gravity_h".to_string(),
        p => p
            .replace("load_cases", "load.accelerations_h")
            .replace("].acceleration", "]"),
    };
    let invalid =
        |e: orchard_grasp::ProblemError| PlanningError::invalid(field(&e.path), e.message);
    if !(load.mass.is_finite() && load.mass > 0.0) {
        return Err(PlanningError::invalid(
            "load.mass",
            format!("must be finite and > 0, got {} kg", load.mass),
        ));
    }
    let object = Object::new("sphere")
        .with_mass(load.mass)
        .and_then(|o| o.with_length_scale(grasp.sphere.radius))
        .map_err(|e| PlanningError::invalid("load", e.to_string()))?;
    let hertz = grasp
        .hertz
        .iter()
        .map(|p| {
            p.map(|pair| ContactHertz {
                pair,
                allowable_pressure: grasp.object_allowable_pressure,
            })
        })
        .collect();
    let mut problem = GraspProblem::new(object, grasp.contacts.clone())
        .map_err(invalid)?
        .with_contact_names(grasp.fingers.iter().map(|f| f.finger.clone()).collect())
        .map_err(invalid)?
        .with_gravity(load.gravity_h)
        .map_err(invalid)?
        .with_contact_hertz(hertz)
        .map_err(invalid)?
        .with_load_cases(
            load.accelerations_h
                .iter()
                .map(|a| LoadCase::from_acceleration(*a))
                .collect(),
        )
        .map_err(invalid)?
        .with_description(format!(
            "fingertip grasp of a {} m sphere",
            2.0 * grasp.sphere.radius
        ));
    if let Some(hand) = &grasp.hand_load {
        problem = problem.with_hand(hand.clone()).map_err(invalid)?;
    }
    Ok(problem)
}

/// The grasp pipeline on `grasp`'s problem under `load` ([`fingertip_problem`]). An
/// unreachable grasp gives `reachable: false` and no analysis.
///
/// Errors: a non-positive or non-finite mass, gravity or accelerations out of range, and
/// malformed grasp data or options reported by `orchard-grasp`.
pub fn analyze_fingertip_grasp(
    grasp: &FingertipGrasp,
    load: &ObjectLoad,
    options: &FingertipAnalysisOptions,
) -> Result<FingertipGraspAnalysis, PlanningError> {
    let problem = fingertip_problem(grasp, load)?;
    if !grasp.is_reached() {
        return Ok(FingertipGraspAnalysis {
            reachable: false,
            analysis: None,
        });
    }
    Ok(FingertipGraspAnalysis {
        reachable: true,
        analysis: Some(analyze_grasp(&problem, &options.analysis)?),
    })
}
