//! A grasp problem: what is held, where the contacts are, what load they must carry and,
//! optionally, the hand behind them. Read from the JSON grasp file
//! ([`GraspProblem::from_json_str`], [`GraspProblem::from_path`]) or built in code
//! ([`GraspProblem::new`] and the `with_*` methods, as `orchard-planning` does); analysed by
//! [`crate::analysis::analyze_grasp`].
//!
//! # Frames, units and signs
//! SI throughout. Positions are in the object frame O, in metres; contact normals point *into*
//! the object; the external wrench `[fx fy fz mx my mz]` (N, N m about the centre of mass, O's
//! axes) is the load the contact forces must balance (`G lambda + w = 0`, eq. 22).
//!
//! # The grasp file (JSON)
//!
//! ```json
//! {"object": {"center_of_mass": [0, 0, 0], "mass": 0.138, "length_scale": 0.0305},
//!  "contacts": [{"position": [0.0305, 0, 0], "normal": [-1, 0, 0],
//!                "model": "soft", "friction": 0.4, "torsional_friction": 0.0012}],
//!  "wrench": [0, 0, -1.35, 0, 0, 0]}
//! ```
//!
//! - `object.center_of_mass` (3 numbers, m) is required; `object.mass` (kg) and
//!   `object.length_scale` (m; the torque scale of the grasp quality measures) are optional.
//! - Each contact needs `position` (m), `normal` (any non-zero length; normalised here) and
//!   `model`: `frictionless`, `point` (hard finger), `soft` (soft finger) or `patch`.
//!   `friction` (mu) is required for every model but `frictionless`. `soft` needs the
//!   torsional friction length `torsional_friction` (e_n, m) or a `patch_radius` (a, m), from
//!   which `e_n = 3 pi a / 16` ([`orchard_contact::TORSION_LENGTH_PER_RADIUS`]). `patch`
//!   needs either or both (`a = 16 e_n / (3 pi)` when only e_n is given) and takes an optional
//!   `rolling_factor` in (0, 1] (default: the materials file's `defaults.rolling_factor`, 1:
//!   the centre of pressure anywhere in the patch). An optional `name` labels the contact.
//! - `wrench` (6 numbers) is the external wrench on the object. `gravity` (3 numbers, m/s²)
//!   with `object.mass` adds the weight `mass * gravity` to it.
//! - `hertz` (optional): `{"pad_radius": 0.01, "object_radius": 0.0305, "pad_material":
//!   "resin", "object_material": "citrus_peel"}` (m; `object_radius` left out for a flat;
//!   materials by name or unique prefix in `data/materials.toml`, defaulting to its
//!   `[defaults]`): every contact gets a Hertz patch at its normal force in the contact-force
//!   report, with the peak pressure's bruise check.
//! - `description` (a string) is free text.
//!
//! Strictness: unknown fields are errors (they are usually typos), and so is a field given
//! twice in one object (`"friction": -5, "friction": 0.4` is not read as 0.4), and `null` where
//! a value is expected. A UTF-8 byte-order mark before the document is skipped. Bare `NaN` and
//! `Infinity` tokens, which JSON does not allow but some writers emit, are read so that the
//! error can name the field holding them. Every error names the field by its path, e.g.
//! `contacts[2].normal: zero-length normal`; syntax errors give the line and column.
//!
//! # Plausible ranges
//! Values outside these ranges are errors naming the field. They are far wider than any hand
//! grasp and keep the numerics of the analyses in range (a 1e300 m patch makes the wrench-space
//! hull and the conic programs meaningless or slow, which is how such input used to hang).
//!
//! | quantity | range | reasoning |
//! |---|---|---|
//! | coordinates of positions and the centre of mass | `|x| <=` [`MAX_COORDINATE`] = 10 m | a hand reaches well under 1 m; 10 m leaves room for any frame origin |
//! | `object.length_scale` | [`LENGTH_SCALE_RANGE`] = [1e-4, 10] m | 0.1 mm to 10 m: from a seed to a large object |
//! | `patch_radius`, `torsional_friction` | [`PATCH_LENGTH_RANGE`] = [1e-6, 0.1] m | fingertip Hertz patches are 0.5-3 mm; 10 cm is a palm |
//! | `friction` | [`FRICTION_RANGE`] = [0, 10] | measured dry friction is below about 2; 10 is where the minimum-friction search stops |
//! | `rolling_factor` | (0, 1] | the centre of pressure stays in the patch |
//! | `object.mass` | [`MASS_RANGE`] = [1e-6, 1000] kg | a milligram to a tonne |
//! | `gravity` | `|g| <=` [`MAX_ACCELERATION`] = 1000 m/s² | about 100 g; load-case accelerations too |
//! | `wrench` components | `|w_i| <=` [`MAX_WRENCH_COMPONENT`] = 1e6 N, N m | |
//! | `hertz.pad_radius`, `hertz.object_radius` | [`HERTZ_RADIUS_RANGE`] = [1e-4, 10] m | |
//!
//! The same ranges hold for problems built in code.

mod file;

use std::fmt;
use std::path::Path;

use nalgebra::{Point3, Vector3, Vector6};
use orchard_contact::{
    Contact, ContactError, ContactModel, HertzPair, MaterialLibrary, TORSION_LENGTH_PER_RADIUS,
};
use orchard_object::Object;
use serde::{Deserialize, Deserializer, Serialize};

use crate::force_optimization::HandLoad;
use file::{nonfinite_token, ContactFile, HertzFile, ProblemFile};

/// Largest coordinate of a position or the centre of mass, m.
pub const MAX_COORDINATE: f64 = 10.0;
/// Admissible torque length scale, m.
pub const LENGTH_SCALE_RANGE: [f64; 2] = [1e-4, 10.0];
/// Admissible patch radius and torsional friction length, m.
pub const PATCH_LENGTH_RANGE: [f64; 2] = [1e-6, 0.1];
/// Admissible friction coefficient.
pub const FRICTION_RANGE: [f64; 2] = [0.0, 10.0];
/// Admissible object mass, kg.
pub const MASS_RANGE: [f64; 2] = [1e-6, 1000.0];
/// Largest magnitude of gravity or of a load-case acceleration, m/s².
pub const MAX_ACCELERATION: f64 = 1000.0;
/// Largest magnitude of an external wrench component, N or N m.
pub const MAX_WRENCH_COMPONENT: f64 = 1e6;
/// Admissible Hertz pad and object radius, m.
pub const HERTZ_RADIUS_RANGE: [f64; 2] = [1e-4, 10.0];

/// Bad grasp-problem input: the file (when read from one), the field path and the problem.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ProblemError {
    /// The file, when the problem was read from one.
    pub file: Option<String>,
    /// Field path, e.g. `contacts[2].normal`; empty for the whole document.
    pub path: String,
    pub message: String,
}

impl fmt::Display for ProblemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}: ")?;
        }
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

fn fail<T>(path: impl Into<String>, message: impl Into<String>) -> Result<T, ProblemError> {
    Err(ProblemError {
        file: None,
        path: path.into(),
        message: message.into(),
    })
}

/// `x` in `[lo, hi]`, or an error naming `path` and the unit.
fn in_range(path: &str, x: f64, [lo, hi]: [f64; 2], unit: &str) -> Result<f64, ProblemError> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        fail(
            path,
            format!("must be in [{lo}, {hi}]{unit}, got {}", short(x)),
        )
    }
}

/// `x` as written, or in exponent form when that is shorter (`1e308`, not 309 digits).
fn short(x: f64) -> String {
    let plain = format!("{x}");
    let exp = format!("{x:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

fn coordinates(path: &str, p: &[f64]) -> Result<(), ProblemError> {
    for (i, &x) in p.iter().enumerate() {
        if !(x.is_finite() && x.abs() <= MAX_COORDINATE) {
            return fail(
                format!("{path}[{i}]"),
                format!("must be within +-{MAX_COORDINATE} m, got {}", short(x)),
            );
        }
    }
    Ok(())
}

fn acceleration(path: &str, a: &Vector3<f64>) -> Result<(), ProblemError> {
    if !a.iter().all(|x| x.is_finite()) {
        return fail(path, "non-finite value");
    }
    let n = a.norm();
    if n > MAX_ACCELERATION {
        return fail(
            path,
            format!("magnitude must be at most {MAX_ACCELERATION} m/s², got {n}"),
        );
    }
    Ok(())
}

/// The `hertz` block: the fingertip pad and the object surface, the same for every contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HertzSpec {
    /// Pad radius, m.
    pub pad_radius: f64,
    /// Object surface radius, m (`None` for a flat).
    pub object_radius: Option<f64>,
    /// Pad material name (resolved in the material library).
    pub pad_material: String,
    /// Object material name (resolved in the material library).
    pub object_material: String,
}

/// The Hertz data of one contact: the pad-object pair and the object's allowable pressure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactHertz {
    pub pair: HertzPair,
    /// Peak pressure above which the object's surface is damaged (bruised), Pa, if known.
    pub allowable_pressure: Option<f64>,
}

/// An extra load case: the object (with the hand) accelerating at `acceleration` (m/s², O's
/// axes). Its external wrench is `m (g - a)` through the centre of mass (the d'Alembert force
/// of the acceleration, `crate::gravity_and_inertia_wrench`) plus the problem's given wrench.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadCase {
    /// e.g. `+x 1.8 m/s^2`.
    pub label: String,
    pub acceleration: Vector3<f64>,
}

impl LoadCase {
    /// A case labelled from its acceleration: `+x 1.8 m/s^2` along an axis, else
    /// `(ax, ay, az) m/s^2`.
    pub fn from_acceleration(a: Vector3<f64>) -> Self {
        let nonzero: Vec<usize> = (0..3).filter(|&i| a[i] != 0.0).collect();
        let label = match nonzero.as_slice() {
            [] => "no acceleration".to_string(),
            [i] => format!(
                "{}{} {} m/s^2",
                if a[*i] > 0.0 { '+' } else { '-' },
                ["x", "y", "z"][*i],
                a[*i].abs()
            ),
            _ => format!("({}, {}, {}) m/s^2", a.x, a.y, a.z),
        };
        LoadCase {
            label,
            acceleration: a,
        }
    }
}

/// A validated grasp problem. Fields are behind accessors: contacts, names, Hertz data and the
/// hand's Jacobian must agree in number, and every value lies in its plausible range
/// ([module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct GraspProblem {
    description: Option<String>,
    object: Object,
    contacts: Vec<Contact>,
    names: Vec<String>,
    wrench: Option<Vector6<f64>>,
    gravity: Option<Vector3<f64>>,
    hertz_spec: Option<HertzSpec>,
    hertz: Vec<Option<ContactHertz>>,
    hand: Option<HandLoad>,
    joint_stiffness: Option<Vec<f64>>,
    load_cases: Vec<LoadCase>,
    warnings: Vec<String>,
}

/// Checks a contact model's parameters against the ranges, naming `path.<field>`.
fn check_model(path: &str, model: &ContactModel) -> Result<(), ProblemError> {
    let field = |f: &str| format!("{path}.{f}");
    let mu = model.mu();
    if !matches!(model, ContactModel::Frictionless) {
        in_range(&field("friction"), mu, FRICTION_RANGE, "")?;
    }
    match *model {
        ContactModel::Soft { e_n, .. } => {
            // e_n may come from a patch radius in range (e_n = 3 pi a / 16), so its lower
            // bound is the smallest radius's e_n.
            let range = [
                TORSION_LENGTH_PER_RADIUS * PATCH_LENGTH_RANGE[0],
                PATCH_LENGTH_RANGE[1],
            ];
            in_range(&field("torsional_friction"), e_n, range, " m")?;
        }
        ContactModel::Patch {
            e_n,
            a,
            rolling_factor,
            ..
        } => {
            // Derived lengths (a from e_n or e_n from a) may leave the range by the factor
            // 3 pi / 16: only their finiteness and sign matter then.
            for (name, x) in [("torsional_friction", e_n), ("patch_radius", a)] {
                if !(x.is_finite() && x > 0.0) {
                    return fail(field(name), format!("must be finite and > 0, got {x}"));
                }
            }
            if !(rolling_factor.is_finite() && rolling_factor > 0.0 && rolling_factor <= 1.0) {
                return fail(
                    field("rolling_factor"),
                    format!("must be in (0, 1], got {rolling_factor}"),
                );
            }
        }
        _ => {}
    }
    model.validate().map_err(|e| match e {
        ContactError::Invalid { field: f, message } => ProblemError {
            file: None,
            path: field(&f),
            message,
        },
    })
}

fn check_contact(i: usize, c: &Contact) -> Result<(), ProblemError> {
    let path = format!("contacts[{i}]");
    coordinates(&format!("{path}.position"), c.position.coords.as_slice())?;
    let n = c.frame.n.into_inner();
    if !n.iter().all(|x| x.is_finite()) || (n.norm() - 1.0).abs() > 1e-9 {
        return fail(format!("{path}.normal"), "must be a finite unit vector");
    }
    check_model(&path, &c.model)
}

fn normal_warning(i: usize, c: &Contact, com: &Point3<f64>) -> Option<String> {
    (c.frame.n.dot(&(com - c.position)) < 0.0).then(|| {
        format!(
            "contacts[{i}].normal points away from the centre of mass; normals must point into the object"
        )
    })
}

impl GraspProblem {
    /// A problem of `object` held by `contacts` (object frame), no load yet. Contacts are named
    /// `contact <i>`. Errors: no contact, values outside their ranges (module docs), an object
    /// whose centre of mass or length scale is out of range.
    pub fn new(object: Object, contacts: Vec<Contact>) -> Result<Self, ProblemError> {
        if contacts.is_empty() {
            return fail("contacts", "at least one contact is needed");
        }
        coordinates(
            "object.center_of_mass",
            object.center_of_mass().coords.as_slice(),
        )?;
        if let Some(m) = object.mass() {
            in_range("object.mass", m, MASS_RANGE, " kg")?;
        }
        if let Some(l) = object.length_scale() {
            in_range("object.length_scale", l, LENGTH_SCALE_RANGE, " m")?;
        }
        let com = object.center_of_mass();
        let mut warnings = Vec::new();
        for (i, c) in contacts.iter().enumerate() {
            check_contact(i, c)?;
            warnings.extend(normal_warning(i, c, &com));
        }
        let names = (0..contacts.len())
            .map(|i| format!("contact {i}"))
            .collect();
        let n = contacts.len();
        Ok(GraspProblem {
            description: None,
            object,
            contacts,
            names,
            wrench: None,
            gravity: None,
            hertz_spec: None,
            hertz: vec![None; n],
            hand: None,
            joint_stiffness: None,
            load_cases: Vec::new(),
            warnings,
        })
    }

    /// Names the contacts (one per contact, in order).
    pub fn with_contact_names(mut self, names: Vec<String>) -> Result<Self, ProblemError> {
        if names.len() != self.contacts.len() {
            return fail(
                "contact_names",
                format!("{} names for {} contacts", names.len(), self.contacts.len()),
            );
        }
        self.names = names;
        Ok(self)
    }

    /// Free-text description.
    pub fn with_description(mut self, description: impl Into<String>) -> Self {
        self.description = Some(description.into());
        self
    }

    /// Sets the given external wrench (N, N m about the centre of mass, O's axes); gravity, if
    /// set, is added to it.
    pub fn with_wrench(mut self, wrench: Vector6<f64>) -> Result<Self, ProblemError> {
        for (i, &w) in wrench.iter().enumerate() {
            if !(w.is_finite() && w.abs() <= MAX_WRENCH_COMPONENT) {
                return fail(
                    format!("wrench[{i}]"),
                    format!(
                        "must be within +-{MAX_WRENCH_COMPONENT} (N, N m), got {}",
                        short(w)
                    ),
                );
            }
        }
        self.wrench = Some(wrench);
        Ok(self)
    }

    /// Sets gravity (m/s², O's axes); needs the object's mass.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self, ProblemError> {
        acceleration("gravity", &gravity)?;
        if self.object.mass().is_none() {
            return fail("object.mass", "missing field (needed with gravity)");
        }
        self.gravity = Some(gravity);
        Ok(self)
    }

    /// The same Hertz pad and object surface at every contact, materials resolved in `library`
    /// (exact name or unique prefix).
    pub fn with_hertz(
        mut self,
        spec: HertzSpec,
        library: &MaterialLibrary,
    ) -> Result<Self, ProblemError> {
        in_range(
            "hertz.pad_radius",
            spec.pad_radius,
            HERTZ_RADIUS_RANGE,
            " m",
        )?;
        if let Some(r) = spec.object_radius {
            in_range("hertz.object_radius", r, HERTZ_RADIUS_RANGE, " m")?;
        }
        let material = |path: &str, name: &str| {
            library.resolve(name).map_err(|e| ProblemError {
                file: None,
                path: path.into(),
                message: e.to_string(),
            })
        };
        let pad = material("hertz.pad_material", &spec.pad_material)?;
        let obj = material("hertz.object_material", &spec.object_material)?;
        let pair = HertzPair::spheres(
            spec.pad_radius,
            pad.elastic,
            spec.object_radius.unwrap_or(f64::INFINITY),
            obj.elastic,
        )
        .map_err(|e| ProblemError {
            file: None,
            path: "hertz".into(),
            message: e.to_string(),
        })?;
        let h = ContactHertz {
            pair,
            allowable_pressure: obj.allowable_pressure,
        };
        self.hertz = vec![Some(h); self.contacts.len()];
        self.hertz_spec = Some(HertzSpec {
            pad_material: pad.name.clone(),
            object_material: obj.name.clone(),
            ..spec
        });
        Ok(self)
    }

    /// Hertz data per contact (one entry per contact, `None` for a contact without).
    pub fn with_contact_hertz(
        mut self,
        hertz: Vec<Option<ContactHertz>>,
    ) -> Result<Self, ProblemError> {
        if hertz.len() != self.contacts.len() {
            return fail(
                "hertz",
                format!(
                    "{} entries for {} contacts",
                    hertz.len(),
                    self.contacts.len()
                ),
            );
        }
        for (i, h) in hertz.iter().enumerate() {
            if let Some(p) = h.and_then(|h| h.allowable_pressure) {
                if !(p.is_finite() && p > 0.0) {
                    return fail(
                        format!("hertz[{i}].allowable_pressure"),
                        format!("must be finite and > 0, got {p} Pa"),
                    );
                }
            }
        }
        self.hertz = hertz;
        self.hertz_spec = None;
        Ok(self)
    }

    /// The hand behind the contacts: its Jacobian (rows in the contacts' transmitted
    /// components, [`crate::GraspMatrix`] order), coupling and actuator torque limits.
    pub fn with_hand(mut self, hand: HandLoad) -> Result<Self, ProblemError> {
        let m: usize = self.contacts.iter().map(|c| c.model.dim()).sum();
        if hand.jacobian.nrows() != m {
            return fail(
                "hand.jacobian",
                format!(
                    "has {} rows, the contacts transmit {m} components",
                    hand.jacobian.nrows()
                ),
            );
        }
        if hand.coupling.nrows() != hand.jacobian.ncols() {
            return fail(
                "hand.coupling",
                format!(
                    "has {} rows, the jacobian has {} joint columns",
                    hand.coupling.nrows(),
                    hand.jacobian.ncols()
                ),
            );
        }
        if hand.actuators.len() != hand.coupling.ncols() {
            return fail(
                "hand.actuators",
                format!(
                    "{} limits for {} coupling columns",
                    hand.actuators.len(),
                    hand.coupling.ncols()
                ),
            );
        }
        self.hand = Some(hand);
        Ok(self)
    }

    /// Joint servo stiffnesses (N m/rad, one per Jacobian column, `f64::INFINITY` for a rigid
    /// joint) for the held-grip response of the load cases; without them the joints are rigid.
    pub fn with_joint_stiffness(mut self, k: Vec<f64>) -> Result<Self, ProblemError> {
        let Some(hand) = &self.hand else {
            return fail("joint_stiffness", "needs the hand (with_hand first)");
        };
        if k.len() != hand.jacobian.ncols() {
            return fail(
                "joint_stiffness",
                format!("{} values for {} joints", k.len(), hand.jacobian.ncols()),
            );
        }
        for (j, &x) in k.iter().enumerate() {
            if x.is_nan() || x <= 0.0 {
                return fail(
                    format!("joint_stiffness[{j}]"),
                    format!("must be > 0 (INFINITY for a rigid joint), got {x}"),
                );
            }
        }
        self.joint_stiffness = Some(k);
        Ok(self)
    }

    /// Extra load cases (accelerations of the held object); needs the object's mass.
    pub fn with_load_cases(mut self, cases: Vec<LoadCase>) -> Result<Self, ProblemError> {
        if !cases.is_empty() && self.object.mass().is_none() {
            return fail("object.mass", "missing field (needed with load cases)");
        }
        for (i, c) in cases.iter().enumerate() {
            acceleration(&format!("load_cases[{i}].acceleration"), &c.acceleration)?;
        }
        self.load_cases = cases;
        Ok(self)
    }

    /// Parses and validates a grasp file's text ([module docs](self)).
    pub fn from_json_str(text: &str) -> Result<Self, ProblemError> {
        from_file(file::read(text)?)
    }

    /// Reads and validates a grasp file; errors name the file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ProblemError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ProblemError {
            file: Some(name.clone()),
            path: String::new(),
            message: format!("cannot read file: {e}"),
        })?;
        Self::from_json_str(&text).map_err(|e| ProblemError {
            file: Some(name),
            ..e
        })
    }

    /// The free-text description, if any.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }
    /// What is held.
    pub fn object(&self) -> &Object {
        &self.object
    }
    /// The contacts, object frame, in order.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }
    /// One label per contact.
    pub fn contact_names(&self) -> &[String] {
        &self.names
    }
    /// The wrench given explicitly (without the weight).
    pub fn given_wrench(&self) -> Option<Vector6<f64>> {
        self.wrench
    }
    /// Gravity, m/s², if given.
    pub fn gravity(&self) -> Option<Vector3<f64>> {
        self.gravity
    }
    /// The external wrench of the main load case: the given wrench plus the weight; `None`
    /// when neither is given.
    pub fn external_wrench(&self) -> Option<Vector6<f64>> {
        self.wrench_with_acceleration(None)
    }
    /// The external wrench with the object accelerating at `a`: given wrench + `m (g - a)`.
    pub fn wrench_with_acceleration(&self, a: Option<Vector3<f64>>) -> Option<Vector6<f64>> {
        let inertial = match (self.object.mass(), self.gravity, a) {
            (Some(m), g, a) if g.is_some() || a.is_some() => {
                Some(crate::gravity_and_inertia_wrench(
                    m,
                    g.unwrap_or_else(Vector3::zeros),
                    a.unwrap_or_else(Vector3::zeros),
                ))
            }
            _ => None,
        };
        match (self.wrench, inertial) {
            (None, None) => None,
            (w, i) => Some(w.unwrap_or_else(Vector6::zeros) + i.unwrap_or_else(Vector6::zeros)),
        }
    }
    /// The `hertz` block as given (materials resolved to their full names), if the problem
    /// came from one.
    pub fn hertz_spec(&self) -> Option<&HertzSpec> {
        self.hertz_spec.as_ref()
    }
    /// Hertz data per contact.
    pub fn contact_hertz(&self) -> &[Option<ContactHertz>] {
        &self.hertz
    }
    /// The hand behind the contacts, if given.
    pub fn hand(&self) -> Option<&HandLoad> {
        self.hand.as_ref()
    }
    /// Joint servo stiffnesses, if given (else rigid joints).
    pub fn joint_stiffness(&self) -> Option<&[f64]> {
        self.joint_stiffness.as_deref()
    }
    /// Extra load cases.
    pub fn load_cases(&self) -> &[LoadCase] {
        &self.load_cases
    }
    /// Non-fatal remarks (e.g. a normal pointing away from the centre of mass).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The same problem with other contact models (same kinds, e.g. patch sizes at another
    /// force); used by the analysis.
    pub(crate) fn with_models(&self, models: &[ContactModel]) -> Vec<Contact> {
        self.contacts
            .iter()
            .zip(models)
            .map(|(c, m)| Contact { model: *m, ..*c })
            .collect()
    }
}

impl<'de> Deserialize<'de> for GraspProblem {
    /// The grasp file format ([module docs](GraspProblem)); the located message of a
    /// [`ProblemError`] becomes the deserializer's custom error.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let file = ProblemFile::deserialize(d)?;
        from_file(file).map_err(serde::de::Error::custom)
    }
}

impl Serialize for GraspProblem {
    /// The grasp file format: object, contacts (with their parameters; `patch_radius` for
    /// soft contacts is written as `torsional_friction`), given wrench, gravity, the `hertz`
    /// block when the problem has one. The hand and the load cases are not part of the file.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use file::{Num, Numbers, ObjectFile};
        let v3 = |v: &Vector3<f64>| Numbers([v.x, v.y, v.z]);
        let contacts = self
            .contacts
            .iter()
            .zip(&self.names)
            .map(|(c, name)| {
                let (friction, e_n, a, k) = match c.model {
                    ContactModel::Frictionless => (None, None, None, None),
                    ContactModel::Point { mu } => (Some(mu), None, None, None),
                    ContactModel::Soft { mu, e_n } => (Some(mu), Some(e_n), None, None),
                    ContactModel::Patch {
                        mu,
                        e_n,
                        a,
                        rolling_factor,
                    } => (Some(mu), Some(e_n), Some(a), Some(rolling_factor)),
                };
                ContactFile {
                    name: Some(name.clone()),
                    position: v3(&c.position.coords),
                    normal: v3(&c.frame.n),
                    model: Some(c.model.name().to_string()),
                    friction: friction.map(Num),
                    torsional_friction: e_n.map(Num),
                    patch_radius: a.map(Num),
                    rolling_factor: k.map(Num),
                }
            })
            .collect();
        let file = ProblemFile {
            description: self.description.clone(),
            object: ObjectFile {
                center_of_mass: v3(&self.object.center_of_mass().coords),
                mass: self.object.mass().map(Num),
                length_scale: self.object.length_scale().map(Num),
            },
            contacts,
            wrench: self
                .wrench
                .map(|w| Numbers([w[0], w[1], w[2], w[3], w[4], w[5]])),
            gravity: self.gravity.as_ref().map(v3),
            hertz: self.hertz_spec.as_ref().map(|h| HertzFile {
                pad_radius: Num(h.pad_radius),
                object_radius: h.object_radius.map(Num),
                pad_material: Some(h.pad_material.clone()),
                object_material: Some(h.object_material.clone()),
            }),
        };
        file.serialize(s)
    }
}

const MODELS: &str = "frictionless, point, soft or patch";

/// A string field that must not hold a bare `NaN`/`Infinity` token.
fn text(path: &str, s: &str) -> Result<String, ProblemError> {
    match nonfinite_token(s) {
        Some(t) => fail(path, format!("expected a string, got {t}")),
        None => Ok(s.to_string()),
    }
}

fn contact_from_file(
    i: usize,
    c: ContactFile,
    rolling_default: f64,
) -> Result<(Contact, String), ProblemError> {
    let path = format!("contacts[{i}]");
    let field = |f: &str| format!("{path}.{f}");
    let name = match &c.name {
        Some(n) => text(&field("name"), n)?,
        None => format!("contact {i}"),
    };
    let position = Point3::from(c.position.0);
    coordinates(&field("position"), &c.position.0)?;
    // Huge components would overflow the norm: scale those by the largest one first.
    let n = Vector3::from(c.normal.0);
    let scale = n.amax();
    let normal = if n.norm().is_finite() { n } else { n / scale };
    if scale == 0.0 || normal.norm() < 1e-12 {
        return fail(field("normal"), "zero-length normal");
    }
    let model_name = match &c.model {
        None => return fail(field("model"), format!("missing field (one of {MODELS})")),
        Some(m) => text(&field("model"), m)?,
    };
    // Every numeric field that is present is checked, even if this model ignores it.
    let friction = c
        .friction
        .map(|x| in_range(&field("friction"), x.0, FRICTION_RANGE, ""))
        .transpose()?;
    let e_n = c
        .torsional_friction
        .map(|x| in_range(&field("torsional_friction"), x.0, PATCH_LENGTH_RANGE, " m"))
        .transpose()?;
    let radius = c
        .patch_radius
        .map(|x| in_range(&field("patch_radius"), x.0, PATCH_LENGTH_RANGE, " m"))
        .transpose()?;
    let rolling = match c.rolling_factor {
        Some(k) if !(k.0 > 0.0 && k.0 <= 1.0) => {
            return fail(
                field("rolling_factor"),
                format!("must be in (0, 1], got {}", k.0),
            )
        }
        k => k.map(|k| k.0),
    };
    let need_mu = || match friction {
        Some(mu) => Ok(mu),
        None => fail(
            field("friction"),
            format!("missing field (the '{model_name}' model needs a friction coefficient)"),
        ),
    };
    let model = match model_name.as_str() {
        "frictionless" => ContactModel::Frictionless,
        "point" => ContactModel::Point { mu: need_mu()? },
        "soft" => {
            let mu = need_mu()?;
            let e_n = match (e_n, radius) {
                (Some(e), _) => e,
                (None, Some(a)) => TORSION_LENGTH_PER_RADIUS * a,
                (None, None) => {
                    return fail(
                        field("torsional_friction"),
                        "missing field (soft contacts need torsional_friction (e_n, m) or patch_radius (m))",
                    )
                }
            };
            ContactModel::Soft { mu, e_n }
        }
        "patch" => {
            let mu = need_mu()?;
            let (e_n, a) = match (e_n, radius) {
                (Some(e), Some(a)) => (e, a),
                (Some(e), None) => (e, e / TORSION_LENGTH_PER_RADIUS),
                (None, Some(a)) => (TORSION_LENGTH_PER_RADIUS * a, a),
                (None, None) => {
                    return fail(
                        field("patch_radius"),
                        "missing field (patch contacts need patch_radius (m) or torsional_friction (e_n, m))",
                    )
                }
            };
            ContactModel::Patch {
                mu,
                e_n,
                a,
                rolling_factor: rolling.unwrap_or(rolling_default),
            }
        }
        other => {
            return fail(
                field("model"),
                format!("unknown contact model {other:?} (expected {MODELS})"),
            )
        }
    };
    let contact = Contact::new(position, normal, model).map_err(|e| match e {
        ContactError::Invalid { field: f, message } => ProblemError {
            file: None,
            path: field(&f),
            message,
        },
    })?;
    Ok((contact, name))
}

/// The file, validated.
fn from_file(f: ProblemFile) -> Result<GraspProblem, ProblemError> {
    let library = MaterialLibrary::builtin();
    let defaults = library.defaults().map_err(|e| ProblemError {
        file: None,
        path: String::new(),
        message: format!("built-in materials: {e}"),
    })?;
    let description = f
        .description
        .as_deref()
        .map(|d| text("description", d))
        .transpose()?;

    coordinates("object.center_of_mass", &f.object.center_of_mass.0)?;
    let com = Point3::from(f.object.center_of_mass.0);
    let mut object = Object::new("object");
    let bad_object = |e: orchard_object::ObjectError| ProblemError {
        file: None,
        path: "object".into(),
        message: e.to_string(),
    };
    object = object.with_center_of_mass(com).map_err(bad_object)?;
    if let Some(m) = f.object.mass {
        let m = in_range("object.mass", m.0, MASS_RANGE, " kg")?;
        object = object.with_mass(m).map_err(bad_object)?;
    }
    if let Some(l) = f.object.length_scale {
        let l = in_range("object.length_scale", l.0, LENGTH_SCALE_RANGE, " m")?;
        object = object.with_length_scale(l).map_err(bad_object)?;
    }

    if f.contacts.is_empty() {
        return fail("contacts", "at least one contact is needed");
    }
    let mut contacts = Vec::with_capacity(f.contacts.len());
    let mut names = Vec::with_capacity(f.contacts.len());
    for (i, c) in f.contacts.into_iter().enumerate() {
        let (contact, name) = contact_from_file(i, c, defaults.rolling_factor)?;
        contacts.push(contact);
        names.push(name);
    }
    let mut problem = GraspProblem::new(object, contacts)?.with_contact_names(names)?;
    problem.description = description;
    if let Some(w) = f.wrench {
        problem = problem.with_wrench(Vector6::from_column_slice(&w.0))?;
    }
    if let Some(g) = f.gravity {
        problem = problem.with_gravity(Vector3::from(g.0))?;
    }
    if let Some(h) = f.hertz {
        let name = |path: &str, v: &Option<String>, default: &str| match v {
            Some(s) => text(path, s),
            None => Ok(default.to_string()),
        };
        let spec = HertzSpec {
            pad_radius: h.pad_radius.0,
            object_radius: h.object_radius.map(|r| r.0),
            pad_material: name(
                "hertz.pad_material",
                &h.pad_material,
                &defaults.pad_material,
            )?,
            object_material: name(
                "hertz.object_material",
                &h.object_material,
                &defaults.object_material,
            )?,
        };
        problem = problem.with_hertz(spec, &library)?;
    }
    Ok(problem)
}

#[cfg(test)]
mod tests;
