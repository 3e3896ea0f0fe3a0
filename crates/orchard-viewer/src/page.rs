//! The page: one self-contained HTML file. three.js and its OrbitControls (vendored from the npm
//! package `three`, see `assets/README.md`) go into an import map as base64 `data:` URLs, the
//! scene as a JSON script element, the viewer (`assets/viewer.js`) as an inline module. No
//! external URL appears in the page; nothing is fetched when it runs.

use base64::Engine;

use crate::{Pose, SceneShape, ViewerError, ViewerScene};

/// The vendored three.js version.
pub const THREE_VERSION: &str = "0.160.1";

const TEMPLATE: &str = include_str!("../assets/viewer.html");
const VIEWER_JS: &str = include_str!("../assets/viewer.js");
const THREE_JS: &str = include_str!("../assets/three.module.min.js");
const ORBIT_CONTROLS_JS: &str = include_str!("../assets/OrbitControls.js");
const THREE_LICENSE: &str = include_str!("../assets/THREE-LICENSE");

fn data_url(js: &str) -> String {
    format!(
        "data:text/javascript;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(js)
    )
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The HTML page of `scene`. Errors: a non-finite number in the scene (JSON has none).
pub fn page_html(scene: &ViewerScene) -> Result<String, ViewerError> {
    if let Some(field) = first_non_finite(scene) {
        return Err(ViewerError::invalid(
            format!("scene.{field}"),
            "contains a non-finite number",
        ));
    }
    let json = serde_json::to_string(scene)?;
    // `<` only occurs inside JSON strings, where `\u003c` means the same: no `</script>` can
    // end the element early.
    let json = json.replace('<', "\\u003c");
    let import_map = serde_json::json!({
        "imports": {
            "three": data_url(THREE_JS),
            "three/addons/controls/OrbitControls.js": data_url(ORBIT_CONTROLS_JS),
        }
    })
    .to_string();
    let licence = format!(
        "three.js {THREE_VERSION} (https://threejs.org) is included in this page under its licence:\n{}",
        THREE_LICENSE.replace("--", "- -")
    );
    Ok(fill(
        TEMPLATE,
        &[
            ("{{TITLE}}", &escape_html(&scene.title)),
            ("{{THREE_LICENSE}}", &licence),
            ("{{IMPORT_MAP}}", &import_map),
            ("{{VIEWER_JS}}", VIEWER_JS),
            ("{{SCENE_JSON}}", &json),
        ],
    ))
}

/// `template` with each marker replaced, in one pass (a value containing a marker stays as it is).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        match values.iter().find(|(marker, _)| tail.starts_with(marker)) {
            Some((marker, value)) => {
                out.push_str(value);
                rest = &tail[marker.len()..];
            }
            None => {
                out.push_str("{{");
                rest = &tail[2..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// The first non-finite number of the scene, by field (serde_json would write it as `null`
/// and the page would draw nonsense).
fn first_non_finite(scene: &ViewerScene) -> Option<String> {
    fn pose(p: &Pose) -> bool {
        p.translation
            .iter()
            .chain(&p.rotation_wxyz)
            .all(|x| x.is_finite())
    }
    fn all(xs: &[f64]) -> bool {
        xs.iter().all(|x| x.is_finite())
    }
    fn shape(s: &SceneShape) -> bool {
        match s {
            SceneShape::Capsule { a, b, radius } => all(a) && all(b) && radius.is_finite(),
            SceneShape::Sphere { center, radius } => all(center) && radius.is_finite(),
            SceneShape::Box {
                pose: p,
                half_extents,
            } => pose(p) && all(half_extents),
            SceneShape::Cylinder {
                pose: p,
                radius,
                half_length,
            } => pose(p) && radius.is_finite() && half_length.is_finite(),
            SceneShape::Ellipsoid { pose: p, semi_axes } => pose(p) && all(semi_axes),
            SceneShape::Mesh { vertices, .. } => vertices.iter().all(|v| all(v)),
            SceneShape::Compound { parts } => parts.iter().all(shape),
        }
    }
    let d = &scene.display;
    let checks: [(&str, bool); 11] = [
        (
            "joints",
            scene.joints.iter().all(|j| {
                pose(&j.origin)
                    && j.axis.is_none_or(|a| all(&a))
                    && j.limits.is_none_or(|l| all(&l))
            }),
        ),
        ("actuators", scene.actuators.iter().all(|a| all(&a.range))),
        (
            "coupling",
            scene.coupling.iter().all(|c| all(&[c.ratio, c.offset])),
        ),
        ("initial_joints", all(&scene.initial_joints)),
        ("initial_actuators", all(&scene.initial_actuators)),
        ("shapes", scene.shapes.iter().all(|s| shape(&s.shape))),
        (
            "object",
            scene
                .object
                .iter()
                .all(|o| pose(&o.hand_from_object) && shape(&o.shape)),
        ),
        (
            "contacts",
            scene.contacts.iter().all(|c| {
                all(&c.position_h)
                    && all(&c.normal_h)
                    && c.force_h.is_none_or(|f| all(&f))
                    && c.mu.is_none_or(f64::is_finite)
            }),
        ),
        (
            "workspaces",
            scene
                .workspaces
                .iter()
                .all(|w| w.points_h.iter().all(|p| all(p))),
        ),
        (
            "fk_check",
            scene
                .fk_check
                .iter()
                .all(|s| all(&s.actuators) && s.hand_from_link.iter().all(pose)),
        ),
        (
            "display",
            all(&[d.force_scale_m_per_n, d.cone_height_m, d.contact_radius_m]),
        ),
    ];
    checks
        .iter()
        .find(|(_, ok)| !ok)
        .map(|(f, _)| f.to_string())
}
