//! Shared invariants of the fuzz targets: what must hold for any input that a loader accepts,
//! and for any error it reports.
//!
//! Every target has the same shape: turn the bytes into text, call the library's entry point,
//! and then either [`check_model`] (or a format's own checks) on success or [`check_error`] on
//! failure. A panic anywhere, or a failed assertion here, is a finding.

use orchard_kinematics::{forward_kinematics, KinematicsData};
use orchard_model::{HandModel, JointVector, ModelError};

/// The bytes as text: the loaders take `&str`, so invalid UTF-8 is the caller's (the file
/// reader's) error, not the parser's. Lossy conversion keeps the rest of the input useful.
pub fn text(data: &[u8]) -> String {
    String::from_utf8_lossy(data).into_owned()
}

/// An error names its source and says something.
pub fn check_error(e: &ModelError, source: &str) {
    let msg = e.to_string();
    assert!(
        msg.starts_with(source),
        "error does not name its source: {msg}"
    );
    assert!(msg.len() > source.len() + 2, "empty error message: {msg}");
}

/// The structural invariants `HandModel::new` promises, then FK at zero, at the lower and upper
/// limits and at the actuator zero: every pose finite with a unit quaternion.
pub fn check_model(model: &HandModel) {
    let links = model.links();
    let joints = model.joints();
    assert!(!links.is_empty());
    assert!(
        links[0].parent_joint.is_none(),
        "the root has no parent joint"
    );
    for (i, l) in links.iter().enumerate().skip(1) {
        let j = l
            .parent_joint
            .expect("every non-root link has a parent joint");
        assert_eq!(joints[j.0].child.0, i);
    }
    for j in joints {
        assert!(j.parent.0 < j.child.0, "links in topological order");
        if let Some(axis) = j.kind.axis() {
            assert!((axis.norm() - 1.0).abs() < 1e-12, "unit axis: {axis:?}");
        }
        assert!(j.limits.lower <= j.limits.upper);
    }
    assert_eq!(model.dofs().len(), model.coupling().drives.len());
    for f in model.fingers() {
        assert!(f.tip_link.0 < links.len() && f.base_link.0 < links.len());
    }

    let mut data = KinematicsData::new(model);
    let n = model.dof_count();
    let at = |pick: &dyn Fn(&orchard_model::Joint) -> f64| {
        JointVector::from_vec(model.dofs().iter().map(|d| pick(model.joint(*d))).collect())
    };
    let bounded = |x: f64| if x.is_finite() { x } else { 0.0 };
    let configs = [
        JointVector::zeros(n),
        at(&|j| bounded(j.limits.lower)),
        at(&|j| bounded(j.limits.upper)),
        model.joints_from_actuators(&model.zero_actuators()),
    ];
    for q in &configs {
        forward_kinematics(model, &mut data, q);
        check_poses(&data);
    }
}

/// Every link pose finite, with a unit rotation quaternion.
pub fn check_poses(data: &KinematicsData) {
    for pose in &data.hand_from_link {
        let q = pose.rotation.coords;
        assert!(
            q.iter().all(|x| x.is_finite()) && (q.norm() - 1.0).abs() < 1e-9,
            "rotation is not a unit quaternion: {q:?}"
        );
        assert!(
            pose.translation.vector.iter().all(|x| x.is_finite()),
            "translation is not finite: {:?}",
            pose.translation.vector
        );
    }
}

/// The first `NaN` or `inf` token of a `Debug` rendering (not part of a word such as
/// `epsilon_linf` or `Infeasible`, nor inside a quoted string such as a contact name), with some
/// context: a non-finite float in a report.
pub fn non_finite_token(debug: &str) -> Option<String> {
    // String literals blanked byte for byte (offsets kept): `Debug` writes strings in double
    // quotes with inner quotes and backslashes escaped.
    let mut masked = debug.as_bytes().to_vec();
    let (mut inside, mut escaped) = (false, false);
    for b in masked.iter_mut() {
        if inside {
            let c = *b;
            *b = b' ';
            if escaped {
                escaped = false;
            } else if c == b'\\' {
                escaped = true;
            } else if c == b'"' {
                inside = false;
            }
        } else if *b == b'"' {
            inside = true;
        } else if !b.is_ascii() {
            *b = b'?';
        }
    }
    let bytes = masked.as_slice();
    let text = std::str::from_utf8(bytes).expect("the masked text is ASCII");
    for token in ["NaN", "inf"] {
        let mut from = 0;
        while let Some(k) = text.get(from..).and_then(|t| t.find(token)) {
            let at = from + k;
            let word = |i: Option<usize>| {
                i.and_then(|i| bytes.get(i))
                    .is_some_and(|&b| b.is_ascii_alphanumeric() || b == b'_')
            };
            if !word(at.checked_sub(1)) && !word(Some(at + token.len())) {
                let lo = debug.floor_char_boundary(at.saturating_sub(80));
                let hi = debug.ceil_char_boundary((at + 10).min(debug.len()));
                return Some(debug[lo..hi].to_string());
            }
            from = at + token.len();
        }
    }
    None
}
