//! Fingertip inverse kinematics by finger name: each named finger's tip (the origin of its
//! `tip_link`) goes to a target point in the hand frame H, solved by [`solve_ik`] over only the
//! actuators that drive the targeted fingers' joints (the others stay at the seed, so coupled
//! joints stay coupled). This is the `orchard-hand ik` command and `orchard_hand.Model.ik`.
//!
//! Frames and units: targets and reached points in H, m; joint positions rad (revolute) or m
//! (prismatic); actuator positions in the actuators' units; residuals m.
//!
//! Not reaching a target is a status ([`IkStatus::Unreachable`], with the best residual), not an
//! error; errors are bad input only (no target, an unknown finger, a target or option out of
//! range, a seed of the wrong length).

use nalgebra::Point3;
use orchard_model::{ranges, ActuatorId, ActuatorVector, Finger, FingerRole, HandModel};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use crate::error::{check_finite, check_len, KinematicsError};
use crate::forward::KinematicsData;
use crate::ik_numeric::{solve_ik, IkOptions, IkStatus, IkTask};

/// The most quasi-random starts accepted: each start is a full Levenberg-Marquardt solve (about
/// a millisecond for one fingertip), so 1000 starts take about a second; more does not find
/// what 1000 quasi-random starts miss.
pub const MAX_STARTS: usize = 1000;

/// One fingertip goal: the tip of `finger` (a finger name, or a role name such as `thumb`,
/// `index`) goes to `target_h` (m, in H).
#[derive(Clone, Debug, PartialEq)]
pub struct FingertipTarget {
    pub finger: String,
    pub target_h: Point3<f64>,
}

/// Settings of [`fingertip_ik`]. `Default`: the seed all-zero, tolerance and starts those of
/// [`IkOptions::default`] (1e-7 m, 8 extra starts).
#[derive(Clone, Debug, PartialEq)]
pub struct FingertipIkOptions {
    /// Starting actuator positions (clamped into the bounds); `None`: all zero.
    pub seed: Option<ActuatorVector>,
    /// Converged when the stacked residual norm is at most this, m (> 0).
    pub tolerance_m: f64,
    /// Quasi-random starts tried after the seed, at most [`MAX_STARTS`].
    pub starts: usize,
}

impl Default for FingertipIkOptions {
    fn default() -> Self {
        let ik = IkOptions::default();
        FingertipIkOptions {
            seed: None,
            tolerance_m: ik.tolerance,
            starts: ik.extra_starts,
        }
    }
}

/// One target's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingertipTaskReport {
    /// The finger as given.
    pub finger: String,
    /// Target in H, m.
    pub target: [f64; 3],
    /// Where the fingertip ended up in H, m (the nearest reachable point found).
    pub reached: [f64; 3],
    /// Distance target - reached, m.
    pub residual: f64,
}

/// Values by name, in model order; serialises as a JSON object `name -> value`.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedValues(pub Vec<(String, f64)>);

impl Serialize for NamedValues {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (name, x) in &self.0 {
            m.serialize_entry(name, x)?;
        }
        m.end()
    }
}

/// The result of [`fingertip_ik`] (SI; the CLI's `ik --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FingertipIkReport {
    /// Model name.
    pub model: String,
    /// `converged`, or `{"unreachable": {"residual": m}}` when no start reached the tolerance.
    pub status: IkStatus,
    /// Stacked residual norm, m.
    pub residual: f64,
    /// One entry per target, in target order.
    pub tasks: Vec<FingertipTaskReport>,
    /// Joint positions of the solution by joint name, DOF order (rad or m).
    pub joint_positions: NamedValues,
    /// Actuator positions of the solution by actuator name, actuator order.
    pub actuator_positions: NamedValues,
    /// Iterations over all starts.
    pub iterations: usize,
    /// Starts tried (1 = the seed only).
    pub starts_used: usize,
}

const ROLES: [FingerRole; 6] = [
    FingerRole::Thumb,
    FingerRole::Index,
    FingerRole::Middle,
    FingerRole::Ring,
    FingerRole::Little,
    FingerRole::Other,
];

/// A finger by name, or else by role name (`thumb`, `index`, ...; the first finger with that
/// role). The error lists the model's finger names.
pub fn find_finger<'a>(model: &'a HandModel, name: &str) -> Result<&'a Finger, String> {
    if let Some(f) = model.finger_by_name(name) {
        return Ok(f);
    }
    if let Some(f) = ROLES
        .iter()
        .find(|r| r.name() == name)
        .and_then(|r| model.finger(*r))
    {
        return Ok(f);
    }
    let names: Vec<&str> = model.fingers().iter().map(|f| f.name.as_str()).collect();
    Err(format!(
        "unknown finger '{name}' (model '{}' has: {})",
        model.name(),
        names.join(", ")
    ))
}

/// The actuators that drive a finger's joints.
pub fn finger_actuators(model: &HandModel, finger: &Finger) -> Vec<ActuatorId> {
    finger
        .joints
        .iter()
        .filter_map(|j| model.joints()[j.0].dof)
        .map(|d| model.coupling().drives[d.0].actuator)
        .collect()
}

fn invalid(what: impl Into<String>, message: impl Into<String>) -> KinematicsError {
    KinematicsError::InvalidArgument {
        what: what.into(),
        message: message.into(),
    }
}

/// Moves each target's fingertip onto its target ([module docs](self)).
///
/// Errors (bad input, each naming the field): `targets` empty, `targets[i].finger` unknown,
/// `targets[i].target` not finite or outside [`ranges::COORDINATE`], `tolerance_m` not > 0,
/// `starts` above [`MAX_STARTS`], `seed` of the wrong length or not finite.
pub fn fingertip_ik(
    model: &HandModel,
    targets: &[FingertipTarget],
    options: &FingertipIkOptions,
) -> Result<FingertipIkReport, KinematicsError> {
    if targets.is_empty() {
        return Err(invalid("targets", "no target given"));
    }
    if options.starts > MAX_STARTS {
        return Err(invalid(
            "starts",
            format!("must be at most {MAX_STARTS}, got {}", options.starts),
        ));
    }
    let tol = options.tolerance_m;
    if !(tol.is_finite() && tol > 0.0) {
        return Err(invalid("tolerance_m", format!("must be > 0, got {tol}")));
    }
    let mut tasks = Vec::with_capacity(targets.len());
    let mut free = Vec::new();
    for (i, t) in targets.iter().enumerate() {
        for x in t.target_h.coords.iter() {
            ranges::COORDINATE
                .check(*x)
                .map_err(|m| invalid(format!("targets[{i}].target"), m))?;
        }
        let finger = find_finger(model, &t.finger)
            .map_err(|m| invalid(format!("targets[{i}].finger"), m))?;
        free.extend(finger_actuators(model, finger));
        tasks.push(IkTask::Position {
            link: finger.tip_link,
            point: Point3::origin(),
            target_h: t.target_h,
        });
    }
    free.sort();
    free.dedup();
    let seed = match &options.seed {
        Some(u) => {
            check_len("seed (actuator positions)", model.actuator_count(), u.len())?;
            check_finite("seed", u.as_slice())?;
            u.clone()
        }
        None => model.zero_actuators(),
    };
    let ik_options = IkOptions {
        free_actuators: Some(free),
        tolerance: tol,
        extra_starts: options.starts,
        ..IkOptions::default()
    };
    let mut data = KinematicsData::new(model);
    let report = solve_ik(model, &mut data, &tasks, &seed, &ik_options)?;
    let tasks = targets
        .iter()
        .zip(&report.tasks)
        .map(|(t, r)| FingertipTaskReport {
            finger: t.finger.clone(),
            target: t.target_h.coords.into(),
            reached: r.point_h.coords.into(),
            residual: r.residual,
        })
        .collect();
    let joint_positions = NamedValues(
        model
            .dof_names()
            .iter()
            .zip(report.joint_positions.as_slice())
            .map(|(n, q)| (n.to_string(), *q))
            .collect(),
    );
    let actuator_positions = NamedValues(
        model
            .actuators()
            .iter()
            .zip(report.actuator_positions.as_slice())
            .map(|(a, u)| (a.name.clone(), *u))
            .collect(),
    );
    Ok(FingertipIkReport {
        model: model.name().to_string(),
        status: report.status,
        residual: report.residual,
        tasks,
        joint_positions,
        actuator_positions,
        iterations: report.iterations,
        starts_used: report.starts_used,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forward::forward_kinematics;
    use crate::ik_numeric::ActuatorBounds;
    use orchard_model::builtin::orchard_hand;

    /// The index tip in H at index_mcp 0.6, index_pip 0.5, index_dip 0.3 rad (the rest 0).
    fn index_target(model: &HandModel) -> Point3<f64> {
        let mut q = model.zero_joints();
        for (name, x) in [("index_mcp", 0.6), ("index_pip", 0.5), ("index_dip", 0.3)] {
            q[model.dof_id(name).unwrap().0] = x;
        }
        tip_h(model, "index", &q)
    }

    fn tip_h(model: &HandModel, finger: &str, q: &orchard_model::JointVector) -> Point3<f64> {
        let mut data = KinematicsData::new(model);
        forward_kinematics(model, &mut data, q);
        let link = model.finger_by_name(finger).unwrap().tip_link;
        data.hand_from_link[link.0] * Point3::origin()
    }

    fn joints_of(model: &HandModel, r: &FingertipIkReport) -> orchard_model::JointVector {
        assert_eq!(r.joint_positions.0.len(), model.dof_count());
        let mut q = model.zero_joints();
        for (name, x) in &r.joint_positions.0 {
            q[model.dof_id(name).unwrap().0] = *x;
        }
        q
    }

    #[test]
    fn fk_of_the_solution_puts_the_tip_on_a_target_taken_from_fk() {
        let model = orchard_hand();
        let target = index_target(&model);
        for tol in [1e-7, 1e-4] {
            let options = FingertipIkOptions {
                tolerance_m: tol,
                ..FingertipIkOptions::default()
            };
            let targets = [FingertipTarget {
                finger: "index".into(),
                target_h: target,
            }];
            let r = fingertip_ik(&model, &targets, &options).unwrap();
            assert_eq!(r.status, IkStatus::Converged, "{r:?}");
            let reached = tip_h(&model, "index", &joints_of(&model, &r));
            assert!((reached - target).norm() <= tol, "{reached} vs {target}");
            assert!((Point3::from(r.tasks[0].reached) - reached).norm() < 1e-12);
            assert_eq!(r.tasks[0].target, <[f64; 3]>::from(target.coords));
        }
    }

    #[test]
    fn only_the_actuators_of_the_targeted_fingers_move_from_the_seed() {
        let model = orchard_hand();
        let targets = [FingertipTarget {
            finger: "index".into(),
            target_h: index_target(&model),
        }];
        let r = fingertip_ik(&model, &targets, &FingertipIkOptions::default()).unwrap();
        let index = model.finger_by_name("index").unwrap();
        let free = finger_actuators(&model, index);
        let mut seed = model.zero_actuators();
        ActuatorBounds::from_model(&model).unwrap().clamp(&mut seed);
        assert_eq!(r.actuator_positions.0.len(), model.actuator_count());
        let mut moved = 0;
        for (i, (name, u)) in r.actuator_positions.0.iter().enumerate() {
            assert_eq!(name, &model.actuators()[i].name);
            if free.contains(&ActuatorId(i)) {
                moved += usize::from(*u != seed[i]);
            } else {
                assert_eq!(*u, seed[i], "{name} moved");
            }
        }
        assert!(moved > 0);
    }

    #[test]
    fn a_far_target_is_an_unreachable_status_whose_residual_is_the_fk_distance() {
        let model = orchard_hand();
        let target = Point3::new(0.4, 0.0, 0.0);
        let targets = [FingertipTarget {
            finger: "middle".into(),
            target_h: target,
        }];
        let r = fingertip_ik(&model, &targets, &FingertipIkOptions::default()).unwrap();
        let IkStatus::Unreachable { residual } = r.status else {
            panic!("{r:?}")
        };
        let reached = tip_h(&model, "middle", &joints_of(&model, &r));
        assert!(((target - reached).norm() - residual).abs() < 1e-12);
        assert_eq!(residual, r.residual);
    }

    #[test]
    fn a_role_name_finds_the_finger_and_an_unknown_name_lists_the_fingers() {
        let model = orchard_hand();
        let thumb = model.finger(FingerRole::Thumb).unwrap();
        assert_eq!(find_finger(&model, "thumb").unwrap().name, thumb.name);
        let e = find_finger(&model, "pinky").unwrap_err();
        assert!(e.contains("'pinky'") && e.contains("index"), "{e}");
    }

    #[test]
    fn bad_input_is_an_error_naming_the_field() {
        let model = orchard_hand();
        let ok = FingertipTarget {
            finger: "index".into(),
            target_h: Point3::new(0.1, 0.0, 0.0),
        };
        let msg = |targets: &[FingertipTarget], o: FingertipIkOptions| {
            fingertip_ik(&model, targets, &o).unwrap_err().to_string()
        };
        let d = FingertipIkOptions::default;
        assert!(msg(&[], d()).starts_with("targets: "));
        let far = FingertipTarget {
            finger: "thumb".into(),
            target_h: Point3::new(1e300, 0.0, 0.0),
        };
        assert!(msg(&[ok.clone(), far], d()).starts_with("targets[1].target: "));
        let pinky = FingertipTarget {
            finger: "pinky".into(),
            ..ok.clone()
        };
        assert!(msg(&[pinky], d()).starts_with("targets[0].finger: unknown finger 'pinky'"));
        let e = msg(
            std::slice::from_ref(&ok),
            FingertipIkOptions {
                starts: MAX_STARTS + 1,
                ..d()
            },
        );
        assert_eq!(e, "starts: must be at most 1000, got 1001");
        let e = msg(
            std::slice::from_ref(&ok),
            FingertipIkOptions {
                tolerance_m: 0.0,
                ..d()
            },
        );
        assert!(e.starts_with("tolerance_m: "), "{e}");
        let e = msg(
            &[ok],
            FingertipIkOptions {
                seed: Some(ActuatorVector::zeros(1)),
                ..d()
            },
        );
        assert!(e.starts_with("seed"), "{e}");
    }
}
