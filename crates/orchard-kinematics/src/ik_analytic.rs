//! Closed-form inverse kinematics of a Table-1 finger (the paper's index finger, section 3.2).
//!
//! The finger is the modified D-H chain of paper Table 1 in its physical reading (docs/paper-notes.md,
//! erratum 1): a swing joint `theta_1` about `z_0`, then three parallel flexion joints
//! `theta_2..theta_4` (`alpha_1 = ±pi/2`), and the fixed fingertip frame (row 5, erratum 2). With
//! `a_1` the swing-to-flexion offset, `l = (a_2, a_3, a_4)` the phalanx lengths and
//! `D = d_2 + d_3 + d_4 + d_5` the summed side offsets, the tip in the finger base frame 0 is
//!
//! ```text
//! p = Rz(theta_1) (rho, -s D, s Y),   rho = a_1 + X,   s = sin(alpha_1) = ±1
//! X = l1 c2 + l2 c23 + l3 c234,   Y = l1 s2 + l2 s23 + l3 s234.
//! ```
//!
//! Eq. (5), `-s1 px + c1 py = -s D`, gives the swing angle; the printed eq. (6) does not solve it
//! (erratum 3), so this module uses `theta_1 = atan2(py, px) + atan2(s D, ±sqrt(px² + py² - D²))`:
//! the `+` root is the [`SwingBranch::Forward`] branch (`rho > 0`, the flexion plane's tip on the
//! target's side of the swing axis), the `-` root [`SwingBranch::Backward`] (`rho < 0`). Neither
//! is "the physical one" in general: a strongly flexed finger curls its tip behind the swing axis
//! (`a_1 + X < 0`), and then its own configuration is on the backward branch (39 % of 4000
//! configurations sampled uniformly within the built-in orchard hand's index limits; test
//! `ik_analytic_branches`). The branch to use is the one whose angles lie within the joint
//! limits: pass the limits to [`index_finger_ik`] and take the solutions flagged
//! [`IndexFingerSolution::within_limits`]; the configuration that produced a reachable target
//! is always among them, and it is usually the only one (in 3.5 % of those samples a second
//! solution is within the limits too, and only continuity with the current configuration can
//! choose). The position alone does
//! not fix the three flexion angles (erratum 4): the extra input is the fingertip **pitch**
//! `phi = theta_2 + theta_3 + theta_4` (the distal phalanx's angle in the flexion plane). Then the
//! distal joint centre is `W = (X, Y) - l3 (cos phi, sin phi)` and `theta_2, theta_3` solve a planar
//! 2R arm with two elbow branches.

use nalgebra::{Isometry3, Point3};
use orchard_model::dh::DhRow;
use orchard_model::{Finger, HandModel, JointKind, JointLimits};
use serde::Serialize;

use crate::error::{check_finite, KinematicsError};

/// Geometry of a Table-1 finger, SI units; see the [module docs](self).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IndexFingerGeometry {
    /// Swing-to-flexion offset `a_1`, m (11 mm in Table 1, physical reading).
    pub a1: f64,
    /// Phalanx lengths `(a_2, a_3, a_4)`, m: proximal, middle, distal-to-tip.
    pub lengths: [f64; 3],
    /// Summed side offset `D = d_2 + d_3 + d_4 + d_5`, m.
    pub offset_d: f64,
    /// `sin(alpha_1)`: +1 or -1.
    pub twist_sign: f64,
}

/// Which root of the swing equation a solution uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SwingBranch {
    /// `rho > 0`: the flexion plane's tip lies on the target's side of the swing axis.
    Forward,
    /// `rho < 0`: the tip lies behind the swing axis, either a strongly flexed finger (within
    /// its limits) or the finger swung by about pi (outside them); `within_limits` tells which.
    Backward,
}

/// Which root of the planar 2R problem a solution uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ElbowBranch {
    /// `theta_3 >= 0`.
    Positive,
    /// `theta_3 < 0`.
    Negative,
}

/// One closed-form solution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IndexFingerSolution {
    /// `theta_1..theta_4`, rad, each wrapped into `(-pi, pi]`.
    pub theta: [f64; 4],
    pub swing: SwingBranch,
    pub elbow: ElbowBranch,
    /// True when every angle is within the limits passed to [`index_finger_ik`] (always true when
    /// no limits were given).
    pub within_limits: bool,
}

/// Why no solution exists.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AnalyticIkStatus {
    /// At least one solution (check `within_limits`).
    Solved,
    /// The target is closer than `|D|` to the swing axis (eq. (5) has no root).
    InsideSwingCylinder { distance_to_axis: f64 },
    /// For this pitch, the distal joint centre is out of the 2R arm's annulus on every branch.
    PitchUnreachable,
}

/// The result of [`index_finger_ik`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnalyticIkReport {
    pub status: AnalyticIkStatus,
    /// All solutions, in or out of limits (at most four).
    pub solutions: Vec<IndexFingerSolution>,
}

fn wrap(a: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut x = a % (2.0 * pi);
    if x <= -pi {
        x += 2.0 * pi;
    } else if x > pi {
        x -= 2.0 * pi;
    }
    x
}

const TOL: f64 = 1e-9;

impl IndexFingerGeometry {
    /// From five modified D-H rows (Table 1 layout: swing, three flexions, fixed tip frame).
    ///
    /// Errors ([`KinematicsError::Unsupported`]) unless row 1 has `alpha = a = d = 0`, row 2 has
    /// `alpha = ±pi/2`, rows 3-5 have `alpha = 0`, and every `theta_offset` is 0.
    pub fn from_dh_rows(rows: &[DhRow]) -> Result<Self, KinematicsError> {
        let bad = |m: &str| KinematicsError::Unsupported {
            what: "index finger D-H rows".into(),
            message: m.into(),
        };
        if rows.len() != 5 {
            return Err(bad("expected 5 rows (4 joints and the fingertip frame)"));
        }
        let flat = rows
            .iter()
            .flat_map(|r| [r.alpha, r.a, r.d, r.theta_offset])
            .collect::<Vec<_>>();
        check_finite("index finger D-H rows", &flat)?;
        if rows[0].alpha.abs() > TOL || rows[0].a.abs() > TOL || rows[0].d.abs() > TOL {
            return Err(bad("row 1 must have alpha = a = d = 0"));
        }
        let s = rows[1].alpha.sin();
        if (s.abs() - 1.0).abs() > TOL {
            return Err(bad("row 2 must have alpha = +-pi/2"));
        }
        if rows[2..].iter().any(|r| r.alpha.abs() > TOL) {
            return Err(bad("rows 3-5 must have alpha = 0 (parallel flexion axes)"));
        }
        if rows.iter().any(|r| r.theta_offset.abs() > TOL) {
            return Err(bad("theta offsets must be 0"));
        }
        Ok(Self {
            a1: rows[1].a,
            lengths: [rows[2].a, rows[3].a, rows[4].a],
            offset_d: rows[1].d + rows[2].d + rows[3].d + rows[4].d,
            twist_sign: s.signum(),
        })
    }

    /// Reads the geometry of a model finger and the pose of its base frame 0 in H.
    ///
    /// The finger must have four movable revolute joints about `+z` whose origins chain as
    /// Table 1 does (`Rx(alpha) Dx(a) Dz(d)` placements, the last three with no rotation), end at
    /// its tip link through one fixed `Dx(a_4) Dz(d_5)` joint, and hang from H through fixed
    /// joints only. Base frame 0 is the swing joint's frame at `theta_1 = 0`.
    pub fn from_finger(
        model: &HandModel,
        finger: &Finger,
    ) -> Result<(Self, Isometry3<f64>), KinematicsError> {
        let bad = |m: String| KinematicsError::Unsupported {
            what: format!("finger '{}'", finger.name),
            message: m,
        };
        if finger.joints.len() != 4 {
            return Err(bad(format!(
                "expected 4 movable joints, found {}",
                finger.joints.len()
            )));
        }
        let path = model.joint_path(finger.tip_link);
        let first = path
            .iter()
            .position(|j| *j == finger.joints[0])
            .ok_or_else(|| bad("first joint not on the tip path".into()))?;
        let mut base = Isometry3::identity();
        for j in &path[..first] {
            if model.joints()[j.0].kind.is_movable() {
                return Err(bad(format!(
                    "movable joint '{}' above the finger",
                    model.joints()[j.0].name
                )));
            }
            base *= model.joints()[j.0].origin;
        }
        let rest = &path[first..];
        if rest.len() != 5 {
            return Err(bad(
                "expected exactly 4 joints and one fixed tip joint below the base".into(),
            ));
        }
        let mut rows = Vec::with_capacity(5);
        for (k, j) in rest.iter().enumerate() {
            let joint = &model.joints()[j.0];
            match (k, &joint.kind) {
                (0..=3, JointKind::Revolute { axis }) if (axis.z - 1.0).abs() < TOL => {}
                (4, JointKind::Fixed) => {}
                _ => {
                    return Err(bad(format!(
                        "joint '{}' is not a +z revolute (or the fixed tip)",
                        joint.name
                    )))
                }
            }
            if k == 0 {
                // Row 1 (alpha = a = d = 0) is folded into the base frame.
                base *= joint.origin;
                rows.push(DhRow {
                    alpha: 0.0,
                    a: 0.0,
                    d: 0.0,
                    theta_offset: 0.0,
                });
                continue;
            }
            // Placement Rx(alpha) Dx(a) Dz(d): translation (a, -d sin alpha, d cos alpha).
            let (r, _p, _y) = joint.origin.rotation.euler_angles();
            let rot_err = joint
                .origin
                .rotation
                .angle_to(&nalgebra::UnitQuaternion::from_euler_angles(r, 0.0, 0.0));
            if rot_err > TOL {
                return Err(bad(format!(
                    "joint '{}' origin rotation is not about x",
                    joint.name
                )));
            }
            let t = joint.origin.translation.vector;
            let (sa, ca) = r.sin_cos();
            let d = -t.y * sa + t.z * ca;
            if (t.y + d * sa).abs() > TOL || (t.z - d * ca).abs() > TOL {
                return Err(bad(format!(
                    "joint '{}' origin is not a D-H placement",
                    joint.name
                )));
            }
            rows.push(DhRow {
                alpha: r,
                a: t.x,
                d,
                theta_offset: 0.0,
            });
        }
        Ok((Self::from_dh_rows(&rows)?, base))
    }

    /// The fingertip in the finger base frame 0 (m) for joint angles `theta` (closed form; eq. (2)).
    pub fn tip_position(&self, theta: [f64; 4]) -> Point3<f64> {
        let [l1, l2, l3] = self.lengths;
        let (t2, t23, t234) = (
            theta[1],
            theta[1] + theta[2],
            theta[1] + theta[2] + theta[3],
        );
        let x = l1 * t2.cos() + l2 * t23.cos() + l3 * t234.cos();
        let y = l1 * t2.sin() + l2 * t23.sin() + l3 * t234.sin();
        let rho = self.a1 + x;
        let side = -self.twist_sign * self.offset_d;
        let (s1, c1) = theta[0].sin_cos();
        Point3::new(
            c1 * rho - s1 * side,
            s1 * rho + c1 * side,
            self.twist_sign * y,
        )
    }
}

/// All closed-form solutions for the fingertip at `target_base` (m, finger base frame 0) with
/// pitch `pitch = theta_2 + theta_3 + theta_4` (rad); see the [module docs](self). Solutions out of
/// `limits` (theta_1..theta_4, if given) are returned with `within_limits = false`.
///
/// Errors: non-finite target or pitch.
pub fn index_finger_ik(
    geometry: &IndexFingerGeometry,
    target_base: &Point3<f64>,
    pitch: f64,
    limits: Option<&[JointLimits; 4]>,
) -> Result<AnalyticIkReport, KinematicsError> {
    check_finite("index_finger_ik target", target_base.coords.as_slice())?;
    check_finite("index_finger_ik pitch", &[pitch])?;
    let g = geometry;
    let (px, py, pz) = (target_base.x, target_base.y, target_base.z);
    // Signed side offset along y_1 and planar height, per the module formula.
    let side = -g.twist_sign * g.offset_d;
    let r2 = px * px + py * py;
    let d2 = side * side;
    if r2 < d2 {
        return Ok(AnalyticIkReport {
            status: AnalyticIkStatus::InsideSwingCylinder {
                distance_to_axis: r2.sqrt(),
            },
            solutions: Vec::new(),
        });
    }
    let root = (r2 - d2).sqrt();
    let [l1, l2, l3] = g.lengths;
    let y = g.twist_sign * pz;
    let mut solutions = Vec::new();
    for (swing, rho) in [(SwingBranch::Forward, root), (SwingBranch::Backward, -root)] {
        // p = Rz(theta_1) (rho, side): theta_1 = atan2(py, px) - atan2(side, rho), which is the
        // corrected eq. (6) with D -> -side = s D.
        let theta1 = wrap(py.atan2(px) - side.atan2(rho));
        let x = rho - g.a1;
        let wx = x - l3 * pitch.cos();
        let wy = y - l3 * pitch.sin();
        let c3 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if c3.abs() > 1.0 + TOL {
            continue;
        }
        let c3 = c3.clamp(-1.0, 1.0);
        let base3 = c3.acos();
        for (elbow, theta3) in [
            (ElbowBranch::Positive, base3),
            (ElbowBranch::Negative, -base3),
        ] {
            if elbow == ElbowBranch::Negative && base3 == 0.0 {
                continue; // the two elbow branches coincide
            }
            let theta2 = wy.atan2(wx) - (l2 * theta3.sin()).atan2(l1 + l2 * theta3.cos());
            let theta4 = pitch - theta2 - theta3;
            let theta = [theta1, wrap(theta2), wrap(theta3), wrap(theta4)];
            let within_limits =
                limits.is_none_or(|lim| (0..4).all(|k| lim[k].contains(theta[k], 1e-12)));
            solutions.push(IndexFingerSolution {
                theta,
                swing,
                elbow,
                within_limits,
            });
        }
    }
    let status = if solutions.is_empty() {
        AnalyticIkStatus::PitchUnreachable
    } else {
        AnalyticIkStatus::Solved
    };
    Ok(AnalyticIkReport { status, solutions })
}
