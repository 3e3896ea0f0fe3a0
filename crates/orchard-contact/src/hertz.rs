//! Hertz contact patches (paper section 4.3, eqs. 12-15, with eq. (15) corrected per docs/paper-notes.md
//! erratum 5), extended to elliptic contacts, with the no-slip stiffnesses of the patch.
//!
//! # Geometry and frames
//! Two bodies touch at a point. Each body's surface is described by its principal radii of
//! curvature `radius_x`, `radius_y` along two shared tangent axes `x`, `y` (principal axes
//! assumed aligned; for a contact these are the contact frame's `t` and `tau`). A radius is
//! positive for a convex surface, negative for a concave one, `f64::INFINITY` for a flat
//! direction. The initial gap is `h(x, y) = A_x x² + A_y y²` with
//! `A_x = (1/R1x + 1/R2x) / 2`, `A_y = (1/R1y + 1/R2y) / 2` (eq. 12 in each direction); both must
//! be positive (a non-conforming point contact).
//!
//! # Solution (Hertz; K. L. Johnson, *Contact Mechanics*, Cambridge 1985, ch. 3-4)
//! The contact is the ellipse with semi-axes `a_x`, `a_y`, the pressure is semi-ellipsoidal
//! `p = p0 sqrt(1 - x²/a_x² - y²/a_y²)`, `F = (2/3) pi a_x a_y p0`, so `p0 = 3 F / (2 pi a_x a_y)`
//! (eq. 15 corrected). With `a >= b` the major and minor semi-axes, `k = b / a`, `m = 1 - k²`,
//! `K`, `E` the complete elliptic integrals of parameter `m` and Carlson's
//! `R_D = R_D(0, k², 1) = 3 (K - E) / m`:
//!
//! - ellipticity from the curvature ratio: `B / A = (3 K - R_D) / (k² R_D)` (solved for `k`),
//! - major semi-axis `a³ = F R_D / (2 pi E* A)`,
//! - approach (indentation) `d = 3 F K / (2 pi E* a)`,
//!
//! all computed exactly (Carlson's integrals, no curve fits; see [`elliptic`]). For `A = B`
//! (`k = 1`, `K = pi/2`, `R_D = 3 pi / 4`) this is the circular solution of the paper:
//! `1/R = 1/R1 + 1/R2` (eq. 12), `F = (4/3) E* R^(1/2) d^(3/2)` (eq. 13),
//! `1/E* = (1-nu1²)/E1 + (1-nu2²)/E2`, `a = sqrt(R d)` (eq. 14) and
//! `p0 = 3F / (2 pi a²) = (6 F E*² / (pi³ R²))^(1/3)`. The printed eq. (15),
//! `(1/pi) (6 F E* / R²)^(1/3)`, lacks the square on `E*` (dimensionally wrong, docs/paper-notes.md
//! erratum 5) and is not used.
//!
//! # Stiffnesses (incremental, no slip)
//! - normal `dF/dd = 3F / (2d)` (since `F ∝ d^(3/2)` at fixed ellipticity), `= 2 E* a` for a
//!   circle;
//! - tangential (Mindlin 1949; Johnson ch. 7) `8 G* c` with `1/G* = (2-nu1)/G1 + (2-nu2)/G2`;
//! - torsional (Lubkin 1951; Johnson ch. 7) `(16/3) G_tor c³` with
//!   `1/G_tor = 1/G1 + 1/G2`. Torsion of a bonded circle is pure anti-plane shear, so Poisson's
//!   ratio does not enter; using Mindlin's `G*` here (as a shorthand sometimes does) would
//!   understate it by a factor of about `2 - nu`;
//! - rolling about the patch's `x` axis `F / (2 A_y)`, about `y` `F / (2 A_x)`; `F R = (4/3) E* a³`
//!   for a circle. Derivation: tilting one body by a small angle `theta` about the `y` axis
//!   through the contact point changes the gap to `A_x x² + A_y y² - theta x`
//!   `= A_x (x - theta / (2 A_x))² + ... - const`, i.e. the same Hertz problem with the pressure
//!   shifted by `theta / (2 A_x)` along `x`, whose moment about the contact point is
//!   `F theta / (2 A_x)`. The same value is the rocking stiffness `(4/3) E* a³` of a rigid flat
//!   circular punch of radius `a` (Johnson ch. 3), as expected since Hertz increments
//!   behave like a flat punch of the current contact radius.
//!
//! For an elliptic patch the tangential and torsional values use the equivalent radius
//! `c = sqrt(a_x a_y)` (exact for circles, an approximation otherwise; the exact elliptic
//! Mindlin compliances differ by a few percent for moderate ellipticity). The normal and rolling
//! stiffnesses and the torsional friction limit are exact for ellipses.
//!
//! # Friction limits
//! Full-slip torsion `m_max = mu F e_n` with `e_n = 3 a E(m) / 8` (`a` the major semi-axis),
//! `= (3 pi / 16) a` for a circle: `mu ∫ p r dA` over the semi-ellipsoidal pressure.

pub mod elliptic;
mod model;

pub use model::{contact_stiffness, patch_model_from_hertz, soft_model_from_hertz};

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::material::{ElasticConstants, Material};

/// The torsional friction length of a circular Hertz patch per unit contact radius,
/// `e_n / a = 3 pi / 16`: `mu ∫ p r dA` over the semi-elliptical pressure of radius `a` is
/// `(3 pi / 16) mu a F` (module docs; docs/paper-notes.md defaults table). The one home of this
/// factor: a soft or patch contact given by its patch radius gets `e_n = 3 pi a / 16`.
pub const TORSION_LENGTH_PER_RADIUS: f64 = 3.0 * PI / 16.0;

/// Invalid Hertz input; names the field.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum HertzError {
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
}

fn invalid(field: &str, message: String) -> HertzError {
    HertzError::Invalid {
        field: field.into(),
        message,
    }
}

/// A body's surface near the contact point: principal radii of curvature along the shared
/// tangent axes `x`, `y`, in m (or any length unit used consistently). Positive convex,
/// negative concave, `f64::INFINITY` flat.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    pub radius_x: f64,
    pub radius_y: f64,
}

impl Surface {
    /// A sphere (or a spherical pad) of radius `radius`.
    pub fn sphere(radius: f64) -> Self {
        Surface {
            radius_x: radius,
            radius_y: radius,
        }
    }
    /// A flat surface (half-space): both radii infinite.
    pub fn flat() -> Self {
        Self::sphere(f64::INFINITY)
    }
    /// Principal radii along `x` and `y` (an ellipsoid's surface, a torus, a cylinder with one
    /// radius infinite).
    pub fn principal(radius_x: f64, radius_y: f64) -> Self {
        Surface { radius_x, radius_y }
    }
    /// Curvatures `(1/R_x, 1/R_y)`, 1/m (0 for a flat direction).
    pub fn curvatures(&self) -> (f64, f64) {
        (1.0 / self.radius_x, 1.0 / self.radius_y)
    }
    fn validate(&self, body: &str) -> Result<(), HertzError> {
        for (name, r) in [("radius_x", self.radius_x), ("radius_y", self.radius_y)] {
            if r.is_nan() || r == 0.0 || r == f64::NEG_INFINITY {
                return Err(invalid(
                    &format!("{body}.{name}"),
                    format!("must be non-zero (INFINITY for flat), got {r}"),
                ));
            }
        }
        Ok(())
    }
}

/// One of the two touching bodies: surface and elastic constants.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HertzBody {
    pub surface: Surface,
    pub elastic: ElasticConstants,
}

/// The force-independent part of a Hertz contact between two bodies (effective moduli,
/// curvatures, ellipticity); evaluate it at a load with [`HertzPair::at_force`] or an
/// indentation with [`HertzPair::at_indentation`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HertzPair {
    /// `E*`, `1/E* = (1-nu1²)/E1 + (1-nu2²)/E2` (eq. 13), Pa.
    pub e_star_pa: f64,
    /// Mindlin's `G*`, `1/G* = (2-nu1)/G1 + (2-nu2)/G2`, Pa.
    pub g_star_pa: f64,
    /// Torsional shear modulus, `1/G_tor = 1/G1 + 1/G2`, Pa.
    pub g_torsion_pa: f64,
    /// Half the relative curvature along `x`, `A_x`, 1/m.
    pub a_x_per_m: f64,
    /// Half the relative curvature along `y`, `A_y`, 1/m.
    pub a_y_per_m: f64,
    /// Equivalent radius `R = 1 / (2 sqrt(A_x A_y))`, m (eq. 12 for a circle).
    pub effective_radius_m: f64,
    /// `k = b / a <= 1`, minor over major semi-axis (1 for a circle).
    pub ellipticity: f64,
    /// Whether the major axis is along `x` (`A_x <= A_y`).
    pub major_along_x: bool,
    /// `K(1 - k²)`.
    elliptic_k: f64,
    /// `E(1 - k²)`.
    elliptic_e: f64,
    /// `R_D(0, k², 1)`.
    carlson_rd: f64,
}

/// Smallest ellipticity `k` the solver accepts (curvature ratio about `7e22`); beyond it the
/// contact is a line contact, which this point-contact solution does not cover.
const MIN_ELLIPTICITY: f64 = 1.0e-12;

/// Curvature ratio `B/A` of the elliptic Hertz contact with ellipticity `k` (Johnson ch. 4,
/// rewritten with Carlson's `R_D` to stay accurate as `k -> 1`).
fn curvature_ratio(k: f64) -> f64 {
    let k2 = k * k;
    let rd = elliptic::carlson_rd(0.0, k2, 1.0);
    let kk = elliptic::carlson_rf(0.0, k2, 1.0);
    (3.0 * kk - rd) / (k2 * rd)
}

/// Solves `curvature_ratio(k) = ratio` (`ratio >= 1`; the function decreases in `k`) by
/// bisection on `ln k`.
fn ellipticity_for_ratio(ratio: f64) -> Option<f64> {
    if ratio <= 1.0 + 4.0 * f64::EPSILON {
        return Some(1.0);
    }
    let (mut lo, mut hi) = (MIN_ELLIPTICITY.ln(), 0.0_f64);
    if curvature_ratio(MIN_ELLIPTICITY) < ratio {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if curvature_ratio(mid.exp()) > ratio {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    Some((0.5 * (lo + hi)).exp())
}

impl HertzPair {
    /// Checks the inputs and precomputes the force-independent quantities. Errors name
    /// `body1.radius_x` etc., `body1.elastic.*`, or `curvature` when the surfaces conform
    /// (`A_x <= 0` or `A_y <= 0`) or touch along a line.
    pub fn new(body1: &HertzBody, body2: &HertzBody) -> Result<Self, HertzError> {
        body1.surface.validate("body1")?;
        body2.surface.validate("body2")?;
        for (name, b) in [("body1", body1), ("body2", body2)] {
            b.elastic
                .validate(name)
                .map_err(|e| invalid(&format!("{name}.elastic"), e.to_string()))?;
        }
        let (e1, nu1) = (body1.elastic.youngs_modulus, body1.elastic.poisson_ratio);
        let (e2, nu2) = (body2.elastic.youngs_modulus, body2.elastic.poisson_ratio);
        let e_star = 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
        let (g1, g2) = (body1.elastic.shear_modulus(), body2.elastic.shear_modulus());
        let g_star = 1.0 / ((2.0 - nu1) / g1 + (2.0 - nu2) / g2);
        let g_torsion = 1.0 / (1.0 / g1 + 1.0 / g2);

        let (k1x, k1y) = body1.surface.curvatures();
        let (k2x, k2y) = body2.surface.curvatures();
        let a_x = 0.5 * (k1x + k2x);
        let a_y = 0.5 * (k1y + k2y);
        if !(a_x > 0.0 && a_y > 0.0 && a_x.is_finite() && a_y.is_finite()) {
            return Err(invalid(
                "curvature",
                format!(
                    "relative curvatures must be positive (a non-conforming point contact), \
                     got A_x = {a_x}, A_y = {a_y} (1/length)"
                ),
            ));
        }
        let (a_min, a_max) = (a_x.min(a_y), a_x.max(a_y));
        let k = ellipticity_for_ratio(a_max / a_min).ok_or_else(|| {
            invalid(
                "curvature",
                format!(
                    "curvature ratio {} is a line contact, not supported",
                    a_max / a_min
                ),
            )
        })?;
        let m = 1.0 - k * k;
        Ok(HertzPair {
            e_star_pa: e_star,
            g_star_pa: g_star,
            g_torsion_pa: g_torsion,
            a_x_per_m: a_x,
            a_y_per_m: a_y,
            effective_radius_m: 0.5 / (a_x * a_y).sqrt(),
            ellipticity: k,
            major_along_x: a_x <= a_y,
            elliptic_k: elliptic::ellip_k(m),
            elliptic_e: elliptic::ellip_e(m),
            carlson_rd: elliptic::carlson_rd(0.0, k * k, 1.0),
        })
    }

    /// Convenience: two spheres of radii `r1`, `r2` (either may be `f64::INFINITY`, flat).
    pub fn spheres(
        r1: f64,
        elastic1: ElasticConstants,
        r2: f64,
        elastic2: ElasticConstants,
    ) -> Result<Self, HertzError> {
        Self::new(
            &HertzBody {
                surface: Surface::sphere(r1),
                elastic: elastic1,
            },
            &HertzBody {
                surface: Surface::sphere(r2),
                elastic: elastic2,
            },
        )
    }

    /// Convenience: two library materials with their surfaces (body 1 is usually the finger
    /// pad, body 2 the object).
    pub fn from_materials(
        material1: &Material,
        surface1: Surface,
        material2: &Material,
        surface2: Surface,
    ) -> Result<Self, HertzError> {
        Self::new(
            &HertzBody {
                surface: surface1,
                elastic: material1.elastic,
            },
            &HertzBody {
                surface: surface2,
                elastic: material2.elastic,
            },
        )
    }

    /// `(A, B)`: the smaller and larger half relative curvature.
    fn a_min_max(&self) -> (f64, f64) {
        let (x, y) = (self.a_x_per_m, self.a_y_per_m);
        (x.min(y), x.max(y))
    }

    /// Major semi-axis per cube root of force: `a = c F^(1/3)`, `c³ = R_D / (2 pi E* A)`.
    fn major_coefficient(&self) -> f64 {
        let (a_min, _) = self.a_min_max();
        (self.carlson_rd / (2.0 * PI * self.e_star_pa * a_min)).cbrt()
    }

    /// The patch under normal force `force` (N, finite, > 0).
    pub fn at_force(&self, force: f64) -> Result<HertzPatch, HertzError> {
        if !(force.is_finite() && force > 0.0) {
            return Err(invalid(
                "force",
                format!("must be finite and > 0, got {force}"),
            ));
        }
        Ok(self.patch(force))
    }

    /// The force needed for the indentation (approach) `indentation` (m, finite, > 0): the
    /// inverse of eq. (13), `F = (4/3) E* R^(1/2) d^(3/2)` for a circle.
    pub fn force_for_indentation(&self, indentation: f64) -> Result<f64, HertzError> {
        if !(indentation.is_finite() && indentation > 0.0) {
            return Err(invalid(
                "indentation",
                format!("must be finite and > 0, got {indentation}"),
            ));
        }
        // d = 3 F K / (2 pi E* a), a = c F^(1/3)  =>  d = 3 K F^(2/3) / (2 pi E* c).
        let c = self.major_coefficient();
        let f23 = indentation * 2.0 * PI * self.e_star_pa * c / (3.0 * self.elliptic_k);
        Ok(f23.powf(1.5))
    }

    /// The patch at the indentation `indentation` (m, finite, > 0).
    pub fn at_indentation(&self, indentation: f64) -> Result<HertzPatch, HertzError> {
        let force = self.force_for_indentation(indentation)?;
        Ok(self.patch(force))
    }

    fn patch(&self, force: f64) -> HertzPatch {
        let k = self.ellipticity;
        let major = self.major_coefficient() * force.cbrt();
        let minor = k * major;
        let (semi_x, semi_y) = if self.major_along_x {
            (major, minor)
        } else {
            (minor, major)
        };
        let indentation = 3.0 * force * self.elliptic_k / (2.0 * PI * self.e_star_pa * major);
        let peak = 3.0 * force / (2.0 * PI * major * minor);
        let c = (major * minor).sqrt();
        HertzPatch {
            force_n: force,
            indentation_m: indentation,
            semi_axis_x_m: semi_x,
            semi_axis_y_m: semi_y,
            contact_radius_m: c,
            effective_radius_m: self.effective_radius_m,
            ellipticity: k,
            e_star_pa: self.e_star_pa,
            g_star_pa: self.g_star_pa,
            g_torsion_pa: self.g_torsion_pa,
            peak_pressure_pa: peak,
            mean_pressure_pa: force / (PI * major * minor),
            normal_stiffness_n_per_m: 1.5 * force / indentation,
            tangential_stiffness_n_per_m: 8.0 * self.g_star_pa * c,
            torsional_stiffness_nm_per_rad: 16.0 / 3.0 * self.g_torsion_pa * c * c * c,
            rolling_stiffness_x_nm_per_rad: force / (2.0 * self.a_y_per_m),
            rolling_stiffness_y_nm_per_rad: force / (2.0 * self.a_x_per_m),
            torsional_friction_length_m: 3.0 * major * self.elliptic_e / 8.0,
        }
    }
}

/// A Hertz contact patch at one load, all SI. Axes `x`, `y` are the surfaces' shared principal
/// axes (the contact frame's `t`, `tau`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HertzPatch {
    /// Normal force `F`, N.
    pub force_n: f64,
    /// Indentation (approach of distant points) `d`, m.
    pub indentation_m: f64,
    /// Semi-axis of the contact ellipse along `x`, m.
    pub semi_axis_x_m: f64,
    /// Semi-axis along `y`, m.
    pub semi_axis_y_m: f64,
    /// Contact radius `a` (circle) or equivalent radius `sqrt(a_x a_y)` (ellipse), m (eq. 14).
    pub contact_radius_m: f64,
    /// Equivalent radius of curvature `R` (eq. 12), m.
    pub effective_radius_m: f64,
    /// Minor over major semi-axis (1 for a circle).
    pub ellipticity: f64,
    /// `E*`, Pa.
    pub e_star_pa: f64,
    /// Mindlin's `G*`, Pa.
    pub g_star_pa: f64,
    /// Torsional `G_tor`, Pa.
    pub g_torsion_pa: f64,
    /// Peak pressure `p0 = 3F / (2 pi a_x a_y)`, Pa (eq. 15 corrected).
    pub peak_pressure_pa: f64,
    /// Mean pressure `F / (pi a_x a_y) = (2/3) p0`, Pa.
    pub mean_pressure_pa: f64,
    /// `dF/dd`, N/m (`2 E* a` for a circle).
    pub normal_stiffness_n_per_m: f64,
    /// Mindlin no-slip tangential stiffness `8 G* a`, N/m (same along `x` and `y`).
    pub tangential_stiffness_n_per_m: f64,
    /// No-slip torsional stiffness `(16/3) G_tor a³`, N m/rad.
    pub torsional_stiffness_nm_per_rad: f64,
    /// Rolling stiffness about the `x` axis, `F / (2 A_y)`, N m/rad (`F R` for a circle).
    pub rolling_stiffness_x_nm_per_rad: f64,
    /// Rolling stiffness about the `y` axis, `F / (2 A_x)`, N m/rad.
    pub rolling_stiffness_y_nm_per_rad: f64,
    /// Torsional friction length `e_n`: full-slip torsion `m_max = mu e_n F`, m
    /// (`3 pi a / 16` for a circle, `3 a E(m) / 8` for an ellipse of major semi-axis `a`).
    pub torsional_friction_length_m: f64,
}

impl HertzPatch {
    /// Pressure at `(x, y)` in the patch frame (m from the centre), Pa: `p0 sqrt(1 - x²/a_x² -
    /// y²/a_y²)`, 0 outside.
    pub fn pressure_at(&self, x: f64, y: f64) -> f64 {
        let s = 1.0 - (x / self.semi_axis_x_m).powi(2) - (y / self.semi_axis_y_m).powi(2);
        if s > 0.0 {
            self.peak_pressure_pa * s.sqrt()
        } else {
            0.0
        }
    }

    /// Pressure at radius `r` (m) of a circular patch, `p0 sqrt(1 - r²/a²)`, Pa (eq. 15
    /// corrected); for an ellipse, along the `x` axis.
    pub fn pressure_at_radius(&self, r: f64) -> f64 {
        self.pressure_at(r, 0.0)
    }

    /// The smaller semi-axis, m: the conservative rolling bound (centre of pressure inside the
    /// patch in every direction).
    pub fn min_semi_axis_m(&self) -> f64 {
        self.semi_axis_x_m.min(self.semi_axis_y_m)
    }

    /// Full-slip torsional friction limit `m_max = mu e_n F` (`(3 pi / 16) mu a F` for a
    /// circle), N m. `mu` the friction coefficient.
    pub fn torsional_friction_limit(&self, mu: f64) -> f64 {
        mu * self.torsional_friction_length_m * self.force_n
    }

    /// Mindlin's tangential stiffness under a tangential load `q` (N) with friction `mu`
    /// (partial slip, monotonic loading; Mindlin 1949, Johnson ch. 7):
    /// `8 G* a (1 - q / (mu F))^(1/3)`, N/m; 0 at and beyond gross sliding.
    pub fn tangential_stiffness_under_load(&self, q: f64, mu: f64) -> f64 {
        let ratio = q.abs() / (mu * self.force_n);
        if ratio.is_nan() || ratio >= 1.0 {
            return 0.0;
        }
        self.tangential_stiffness_n_per_m * (1.0 - ratio).cbrt()
    }

    /// Compares the peak pressure with an allowable (bruise) pressure `allowable_pa` (Pa, > 0).
    pub fn bruise_check(&self, allowable_pa: f64) -> Result<BruiseCheck, HertzError> {
        if !(allowable_pa.is_finite() && allowable_pa > 0.0) {
            return Err(invalid(
                "allowable_pressure",
                format!("must be finite and > 0, got {allowable_pa}"),
            ));
        }
        let p0 = self.peak_pressure_pa;
        Ok(BruiseCheck {
            p0_pa: p0,
            allowable_pa,
            margin: 1.0 - p0 / allowable_pa,
            bruised: p0 > allowable_pa,
            // p0 ∝ F^(1/3) at fixed geometry.
            allowable_force_n: self.force_n * (allowable_pa / p0).powi(3),
        })
    }

    /// [`HertzPatch::bruise_check`] against `material`'s allowable pressure; `None` when the
    /// material has none.
    pub fn bruise_check_for(&self, material: &Material) -> Option<BruiseCheck> {
        material
            .allowable_pressure
            .and_then(|p| self.bruise_check(p).ok())
    }
}

/// Peak pressure against an allowable (bruise) pressure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BruiseCheck {
    /// Peak Hertz pressure, Pa.
    pub p0_pa: f64,
    /// Allowable pressure, Pa.
    pub allowable_pa: f64,
    /// `1 - p0 / allowable`: the fraction of the allowable pressure left (negative if bruised).
    pub margin: f64,
    /// `p0 > allowable`.
    pub bruised: bool,
    /// The normal force at which `p0` would equal the allowable pressure, N.
    pub allowable_force_n: f64,
}
