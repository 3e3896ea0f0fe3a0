//! Link inertia tensors from a link's mass, centre of mass and collision geometry.
//!
//! [`orchard_model::Link`] carries a mass and a centre of mass but no inertia tensor, so the
//! exporters derive one: the link's collision primitives (capsules, spheres, boxes, cylinders;
//! meshes are not read) are taken as solids of one uniform density `mass / sum of volumes`
//! (overlaps counted twice), and their second moments are summed about the link's centre of
//! mass (parallel-axis theorem). A link with mass but no usable primitive is a solid sphere of
//! `FALLBACK_DENSITY` centred on its centre of mass. The tensor is in the link frame, about the
//! centre of mass, kg m²; every term is the inertia of a physical solid, so the sum is symmetric
//! positive semi-definite and satisfies the triangle inequality `I_xx <= I_yy + I_zz`.

use nalgebra::{Matrix3, Point3, Vector3};
use orchard_model::{Geometry, Link};
use serde::Serialize;

/// Density of the fallback sphere of a link without primitives, kg/m³ (water; resin prints are
/// 1100-1250, and the value only sets the sphere's size).
pub const FALLBACK_DENSITY: f64 = 1000.0;

/// Where a link's inertia tensor came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InertiaSource {
    /// The collision primitives at uniform density.
    Geometry,
    /// A solid sphere of [`FALLBACK_DENSITY`] (no usable primitive).
    FallbackSphere,
    /// The link has no mass: zero tensor.
    Massless,
}

/// A link's mass properties, in the link frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkInertia {
    /// kg.
    pub mass: f64,
    /// m, link frame.
    pub center_of_mass: Point3<f64>,
    /// About the centre of mass, axes of the link frame, kg m².
    pub inertia: Matrix3<f64>,
    pub source: InertiaSource,
}

/// Volume, centroid and unit-density second-moment tensor (about the centroid) of a primitive;
/// `None` for meshes.
pub fn primitive_moments(g: &Geometry) -> Option<(f64, Point3<f64>, Matrix3<f64>)> {
    use std::f64::consts::PI;
    match g {
        Geometry::Sphere { center, radius } => {
            let v = 4.0 / 3.0 * PI * radius.powi(3);
            Some((
                v,
                *center,
                Matrix3::identity() * (0.4 * v * radius * radius),
            ))
        }
        Geometry::Capsule(c) => {
            let (r, d) = (c.radius, c.b - c.a);
            let l = d.norm();
            let vc = PI * r * r * l;
            let vh = 4.0 / 3.0 * PI * r.powi(3);
            // Cylinder plus two hemispheres (each hemisphere's centroid 3r/8 from its flat face,
            // its own perpendicular moment (83/320) m r², so about the capsule centre
            // m (2r²/5 + L²/4 + 3Lr/8) for the pair of mass m).
            let axial = vc * r * r / 2.0 + vh * 0.4 * r * r;
            let perp = vc * (l * l / 12.0 + r * r / 4.0)
                + vh * (0.4 * r * r + l * l / 4.0 + 3.0 * l * r / 8.0);
            let u = if l > 0.0 { d / l } else { Vector3::x() };
            Some((vc + vh, c.a + d / 2.0, axis_tensor(&u, axial, perp)))
        }
        Geometry::Box { pose, half_extents } => {
            let s = half_extents * 2.0;
            let v = s.x * s.y * s.z;
            let local = Matrix3::from_diagonal(&Vector3::new(
                s.y * s.y + s.z * s.z,
                s.x * s.x + s.z * s.z,
                s.x * s.x + s.y * s.y,
            )) * (v / 12.0);
            let r = pose.rotation.to_rotation_matrix();
            Some((
                v,
                Point3::from(pose.translation.vector),
                r.matrix() * local * r.matrix().transpose(),
            ))
        }
        Geometry::Cylinder {
            pose,
            radius,
            length,
        } => {
            let v = PI * radius * radius * length;
            let axial = v * radius * radius / 2.0;
            let perp = v * (3.0 * radius * radius + length * length) / 12.0;
            let u = pose.rotation * Vector3::z();
            Some((
                v,
                Point3::from(pose.translation.vector),
                axis_tensor(&u, axial, perp),
            ))
        }
        Geometry::Mesh { .. } => None,
    }
}

/// The tensor with moment `axial` about the unit axis `u` and `perp` about every axis normal to
/// it.
fn axis_tensor(u: &Vector3<f64>, axial: f64, perp: f64) -> Matrix3<f64> {
    let uu = u * u.transpose();
    (Matrix3::identity() - uu) * perp + uu * axial
}

/// The point-mass tensor `|d|² E - d dᵀ` (per unit mass) of the offset `d`.
fn offset_tensor(d: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * d.norm_squared() - d * d.transpose()
}

/// The mass properties of `link` (see the module docs).
pub fn link_inertia(link: &Link) -> LinkInertia {
    let com = link.center_of_mass;
    if link.mass <= 0.0 {
        return LinkInertia {
            mass: 0.0,
            center_of_mass: com,
            inertia: Matrix3::zeros(),
            source: InertiaSource::Massless,
        };
    }
    let parts: Vec<_> = link
        .collision
        .iter()
        .filter_map(primitive_moments)
        .filter(|(v, _, _)| *v > 0.0)
        .collect();
    let volume: f64 = parts.iter().map(|(v, _, _)| v).sum();
    if parts.is_empty() || volume <= 0.0 {
        let r = (3.0 * link.mass / (4.0 * std::f64::consts::PI * FALLBACK_DENSITY)).cbrt();
        return LinkInertia {
            mass: link.mass,
            center_of_mass: com,
            inertia: Matrix3::identity() * (0.4 * link.mass * r * r),
            source: InertiaSource::FallbackSphere,
        };
    }
    let density = link.mass / volume;
    let mut inertia = Matrix3::zeros();
    for (v, c, i) in &parts {
        inertia += (i + offset_tensor(&(c - com)) * *v) * density;
    }
    // Symmetric by construction; remove rounding asymmetry.
    inertia = (inertia + inertia.transpose()) / 2.0;
    LinkInertia {
        mass: link.mass,
        center_of_mass: com,
        inertia,
        source: InertiaSource::Geometry,
    }
}
