//! One Hertz contact between a fingertip pad (body 1) and a fruit (body 2), with the paper's
//! defaults: the `orchard-hand hertz` command and `orchard_hand.hertz`.
//!
//! [`hertz_contact`] resolves each body's elastic constants (a material of the built-in
//! library, `data/materials.toml`, by name or unique prefix, its `[defaults]` pad or object
//! material, or given constants) and radius (default: the built-in hand's index pad radius for
//! body 1, half the larger diameter of [`crate::paper::HERTZ_DEFAULT_OBJECT`], the navel orange
//! of paper Table 3, for body 2), then computes the patch (`orchard_contact::HertzPair`, paper
//! section 4.3: eq. (12) for `R`, eq. (13) for `E*` and `d`, eq. (14) for `a`, eq. (15)
//! corrected for `p0`, docs/paper-notes.md erratum 5), the full-slip torsional friction limit
//! `mu e_n F` and the bruise check against body 2's allowable pressure.
//!
//! Units SI (m, N, Pa, N m); no frame (the patch's axes are the surfaces' principal axes).

use orchard_contact::{
    BruiseCheck, ElasticConstants, HertzPair, HertzPatch, Material, MaterialLibrary,
};
use serde::Serialize;

use crate::error::PlanningError;

/// Where a body's elastic constants come from.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyElastic {
    /// The material library's default: its pad material for body 1, its object material for
    /// body 2.
    LibraryDefault,
    /// A material of the library by name, or by a prefix that matches exactly one name.
    Material(String),
    /// Given constants (checked: `E` finite and > 0, `nu` in (-1, 0.5]).
    Constants(ElasticConstants),
}

/// One body of the contact.
#[derive(Clone, Debug, PartialEq)]
pub struct HertzBodySpec {
    /// Radius of curvature, m (> 0; `f64::INFINITY` for a flat); `None`: the default.
    pub radius_m: Option<f64>,
    pub elastic: BodyElastic,
}

/// The inputs of [`hertz_contact`]. `body1` is the fingertip pad, `body2` the fruit.
#[derive(Clone, Debug, PartialEq)]
pub struct HertzSpec {
    /// Normal force, N (finite, > 0).
    pub force_n: f64,
    pub body1: HertzBodySpec,
    pub body2: HertzBodySpec,
    /// Friction coefficient of the torsional limit (finite, >= 0); `None`: the material pair's
    /// when both bodies are library materials and the library has the pair, else the library's
    /// default pair's.
    pub mu: Option<f64>,
    /// Allowable peak pressure of body 2 for the bruise check, Pa; `None`: body 2's material's
    /// (no check when it has none or body 2 is given by constants).
    pub allowable_pressure_pa: Option<f64>,
}

impl HertzSpec {
    /// The defaults of every body at `force_n`: the library's pad material on the index pad, the
    /// library's object material on the navel orange.
    pub fn at_force(force_n: f64) -> Self {
        let default = HertzBodySpec {
            radius_m: None,
            elastic: BodyElastic::LibraryDefault,
        };
        HertzSpec {
            force_n,
            body1: default.clone(),
            body2: default,
            mu: None,
            allowable_pressure_pa: None,
        }
    }
}

/// One body as used: where its constants came from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyReport {
    /// Material name, or `null` when the constants were given.
    pub material: Option<String>,
    pub radius_m: f64,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

/// Where mu came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MuSource {
    /// Given ([`HertzSpec::mu`]).
    Option,
    /// The library's coefficient of the two bodies' materials.
    MaterialPair,
    /// The library's default pair's coefficient.
    Default,
}

/// The result of [`hertz_contact`] (SI; the CLI's `hertz --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HertzReport {
    pub body1: BodyReport,
    pub body2: BodyReport,
    pub patch: HertzPatch,
    pub mu: f64,
    pub mu_source: MuSource,
    /// Full-slip torsional friction limit `mu e_n F` (`(3 pi / 16) mu a F` for a circle), N m.
    pub torsional_friction_limit_nm: f64,
    /// Peak pressure against body 2's allowable pressure; `null` when none is known.
    pub bruise_check: Option<BruiseCheck>,
}

/// The default radius of body 1: the built-in hand's index fingertip pad, m.
pub fn default_pad_radius() -> Result<f64, PlanningError> {
    orchard_model::builtin::orchard_hand()
        .finger_by_name("index")
        .and_then(|f| f.pad_radius)
        .ok_or_else(|| {
            PlanningError::invalid(
                "body1.radius_m",
                "the built-in hand has no index pad radius",
            )
        })
}

/// The default radius of body 2: half the larger diameter of the default fruit, m.
pub fn default_fruit_radius() -> Result<f64, PlanningError> {
    Ok(crate::paper::hertz_default_fruit()?.diameter / 2.0)
}

fn body(
    lib: &MaterialLibrary,
    spec: &HertzBodySpec,
    default_material: &str,
    default_radius: fn() -> Result<f64, PlanningError>,
    n: u8,
) -> Result<(Option<Material>, ElasticConstants, f64), PlanningError> {
    let (material, elastic) = match &spec.elastic {
        BodyElastic::Constants(c) => {
            c.validate("(unnamed)")
                .map_err(|e| PlanningError::invalid(format!("body{n}.elastic"), e.to_string()))?;
            (None, *c)
        }
        BodyElastic::LibraryDefault | BodyElastic::Material(_) => {
            let name = match &spec.elastic {
                BodyElastic::Material(name) => name.as_str(),
                _ => default_material,
            };
            let m = lib
                .resolve(name)
                .map_err(|e| PlanningError::invalid(format!("body{n}.material"), e.to_string()))?;
            (Some(m.clone()), m.elastic)
        }
    };
    let radius = match spec.radius_m {
        Some(r) if r.is_nan() || r <= 0.0 => {
            return Err(PlanningError::invalid(
                format!("body{n}.radius_m"),
                format!("must be > 0 (inf for a flat), got {r}"),
            ))
        }
        Some(r) => r,
        None => default_radius()?,
    };
    Ok((material, elastic, radius))
}

/// The contact of `spec` ([module docs](self)).
///
/// Errors (bad input, [`PlanningError::Invalid`] naming the field: `force_n`, `body1.material`,
/// `body2.elastic`, `body1.radius_m`, `mu`, `allowable_pressure_pa`, ...).
pub fn hertz_contact(spec: &HertzSpec) -> Result<HertzReport, PlanningError> {
    let lib = MaterialLibrary::builtin();
    let defaults = lib.defaults()?;
    let (m1, e1, r1) = body(
        &lib,
        &spec.body1,
        &defaults.pad_material,
        default_pad_radius,
        1,
    )?;
    let (m2, e2, r2) = body(
        &lib,
        &spec.body2,
        &defaults.object_material,
        default_fruit_radius,
        2,
    )?;
    let pair = HertzPair::spheres(r1, e1, r2, e2)?;
    let patch = pair
        .at_force(spec.force_n)
        .map_err(|e| PlanningError::invalid("force_n", e.to_string()))?;
    let (mu, mu_source) = match (spec.mu, &m1, &m2) {
        (Some(mu), _, _) => {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(PlanningError::invalid(
                    "mu",
                    format!("must be finite and >= 0, got {mu}"),
                ));
            }
            (mu, MuSource::Option)
        }
        (None, Some(a), Some(b)) => match lib.friction(&a.name, &b.name) {
            Ok(mu) => (mu, MuSource::MaterialPair),
            Err(_) => (lib.default_friction()?, MuSource::Default),
        },
        _ => (lib.default_friction()?, MuSource::Default),
    };
    let allowable_pa = spec
        .allowable_pressure_pa
        .or_else(|| m2.as_ref().and_then(|m| m.allowable_pressure));
    let bruise_check = match allowable_pa {
        Some(p) => Some(
            patch
                .bruise_check(p)
                .map_err(|e| PlanningError::invalid("allowable_pressure_pa", e.to_string()))?,
        ),
        None => None,
    };
    let report_body = |m: &Option<Material>, r: f64, e: &ElasticConstants| BodyReport {
        material: m.as_ref().map(|m| m.name.clone()),
        radius_m: r,
        youngs_modulus_pa: e.youngs_modulus,
        poisson_ratio: e.poisson_ratio,
    };
    Ok(HertzReport {
        body1: report_body(&m1, r1, &e1),
        body2: report_body(&m2, r2, &e2),
        torsional_friction_limit_nm: patch.torsional_friction_limit(mu),
        patch,
        mu,
        mu_source,
        bruise_check,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a / b - 1.0).abs() < rel
    }

    /// Paper section 4.3: E1 = 1404.70 MPa, nu1 = 0.30 (pad), E2 = 9.84 MPa, nu2 = 0.47 (fruit);
    /// the index pad R1 = 10 mm; the navel orange 79 mm (Table 3) at its larger radius.
    #[test]
    fn the_defaults_are_the_index_pad_on_the_navel_orange_with_the_papers_constants() {
        let r = hertz_contact(&HertzSpec::at_force(2.0)).unwrap();
        assert!((r.body1.radius_m - 0.010).abs() < 1e-15, "{:?}", r.body1);
        assert!((r.body2.radius_m - 0.0395).abs() < 1e-15, "{:?}", r.body2);
        assert!(close(r.body1.youngs_modulus_pa, 1404.70e6, 1e-12));
        assert_eq!(r.body1.poisson_ratio, 0.30);
        assert!(close(r.body2.youngs_modulus_pa, 9.84e6, 1e-12));
        assert_eq!(r.body2.poisson_ratio, 0.47);
        assert!(r.body1.material.is_some() && r.body2.material.is_some());
        // The default pad and object materials' pair in data/materials.toml (docs/paper-notes.md).
        assert_eq!((r.mu, r.mu_source), (0.4, MuSource::MaterialPair));
        assert!(r.bruise_check.is_some());
    }

    #[test]
    fn the_patch_follows_eqs_12_to_15_and_the_torsional_limit() {
        let f = 2.0;
        let r = hertz_contact(&HertzSpec::at_force(f)).unwrap();
        let (b1, b2) = (&r.body1, &r.body2);
        // eq. (13): 1/E* = (1 - nu1²)/E1 + (1 - nu2²)/E2; eq. (12): 1/R = 1/R1 + 1/R2.
        let e_star = 1.0
            / ((1.0 - b1.poisson_ratio.powi(2)) / b1.youngs_modulus_pa
                + (1.0 - b2.poisson_ratio.powi(2)) / b2.youngs_modulus_pa);
        let big_r = 1.0 / (1.0 / b1.radius_m + 1.0 / b2.radius_m);
        let a = (3.0 * f * big_r / (4.0 * e_star)).cbrt(); // eq. (14)
        assert!(close(r.patch.contact_radius_m, a, 1e-9));
        assert!(close(r.patch.indentation_m, a * a / big_r, 1e-9));
        // eq. (15) corrected: p0 = 3F / (2 pi a²).
        assert!(close(
            r.patch.peak_pressure_pa,
            3.0 * f / (2.0 * PI * a * a),
            1e-9
        ));
        let m = 3.0 * PI / 16.0 * r.mu * a * f;
        assert!(close(r.torsional_friction_limit_nm, m, 1e-9));
    }

    #[test]
    fn given_constants_take_the_default_mu_and_check_bruising_only_against_a_given_pressure() {
        let steel = ElasticConstants {
            youngs_modulus: 200e9,
            poisson_ratio: 0.3,
        };
        let body = |radius_m| HertzBodySpec {
            radius_m: Some(radius_m),
            elastic: BodyElastic::Constants(steel),
        };
        let mut spec = HertzSpec {
            force_n: 1.0,
            body1: body(0.010),
            body2: body(f64::INFINITY),
            mu: None,
            allowable_pressure_pa: None,
        };
        let r = hertz_contact(&spec).unwrap();
        assert_eq!(r.mu_source, MuSource::Default);
        assert!(r.body1.material.is_none() && r.bruise_check.is_none());
        // A flat body 2: R = R1; E* = E / (2 (1 - nu²)) for equal bodies.
        assert_eq!(r.patch.effective_radius_m, 0.010);
        assert!(close(r.patch.e_star_pa, 200e9 / (2.0 * 0.91), 1e-12));
        spec.allowable_pressure_pa = Some(1e12);
        spec.mu = Some(0.2);
        let r = hertz_contact(&spec).unwrap();
        assert_eq!((r.mu, r.mu_source), (0.2, MuSource::Option));
        assert!(!r.bruise_check.unwrap().bruised);
    }

    #[test]
    fn bad_values_are_errors_naming_the_field() {
        let msg = |spec: HertzSpec| hertz_contact(&spec).unwrap_err().to_string();
        assert!(msg(HertzSpec::at_force(-1.0)).starts_with("force_n: "));
        let mut s = HertzSpec::at_force(1.0);
        s.body2.elastic = BodyElastic::Material("unobtainium".into());
        let e = msg(s);
        assert!(
            e.starts_with("body2.material: ") && e.contains("unobtainium"),
            "{e}"
        );
        let mut s = HertzSpec::at_force(1.0);
        s.body1.radius_m = Some(0.0);
        assert!(msg(s).starts_with("body1.radius_m: must be > 0"));
        let mut s = HertzSpec::at_force(1.0);
        s.body1.elastic = BodyElastic::Constants(ElasticConstants {
            youngs_modulus: 1e9,
            poisson_ratio: 0.7,
        });
        let e = msg(s);
        assert!(
            e.starts_with("body1.elastic: ") && e.contains("poisson_ratio"),
            "{e}"
        );
        let mut s = HertzSpec::at_force(1.0);
        s.mu = Some(f64::NAN);
        assert!(msg(s).starts_with("mu: "));
        let mut s = HertzSpec::at_force(1.0);
        s.allowable_pressure_pa = Some(-1.0);
        assert!(msg(s).starts_with("allowable_pressure_pa: "));
    }
}
