//! The hand's collision geometry against one placed object: the [`ProximityOracle`] the
//! closing uses, and the contacts of a closed hand.
//!
//! # Contacts (the rule)
//! A hand geometry object whose signed distance to the object is at most `touch_band` touches.
//! Its contact point is the witness point on the object's surface, its inward normal the hand
//! primitive's outward normal there (from the hand into the object), its segment the geometry
//! model's label at the hand witness point (the fingertip pad is a segment of its own). Two
//! touching objects of the same link whose object points are closer than `merge_distance` are
//! one contact (a distal capsule and its pad meeting the object at one place): the deeper one is
//! kept.
//!
//! # Local curvatures (Hertz input)
//! The relative curvature of a contact is the sum of the two surfaces' curvature tensors in the
//! common tangent plane (`K = K_object + K_hand`); its eigenvectors give the contact frame's
//! tangents (`t` along the first principal direction, as the contact stiffness expects) and its
//! eigenvalues the principal relative curvatures, handed to Hertz as a flat hand body against an
//! object body carrying the whole relative curvature (only the sum matters in Hertz theory).
//! The object's tensor is its principal curvatures (`orchard_object::Shape::closest_point`);
//! the hand's is that of a sphere of the primitive's radius at capsules and spheres (a rounded
//! pad; docs of [`HandSurface`]), and of a sphere of `flat_surface_radius` at boxes and
//! cylinders (a gently domed palm; a flat palm against a flat tool face would be a line or
//! area contact that point-Hertz theory does not cover).

use nalgebra::{Isometry3, Matrix2, Point3, Unit, Vector2, Vector3};
use orchard_contact::hertz::Surface;
use orchard_contact::ContactFrame;
use orchard_geometry::{
    hand_distance_bound, hand_proximity, object_proximity, GeometryData, GeometryModel, HandShape,
    ObjectGeometry, Proximity, Segment,
};
use orchard_model::LinkId;
use orchard_object::Shape;
use serde::Serialize;

use crate::closing::ProximityOracle;

/// How the hand's surface is curved at a contact (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HandSurface {
    /// Radius of the sphere standing in for boxes and cylinders (the palm), m.
    pub flat_surface_radius: f64,
}

impl Default for HandSurface {
    fn default() -> Self {
        // Assumption: a 3-D printed palm is not a perfect plane; 50 mm keeps the patch finite.
        Self {
            flat_surface_radius: 0.05,
        }
    }
}

/// The object as the closing sees it: its shape placed in H, against the hand's geometry.
pub struct GeometryOracle<'a> {
    geometry: &'a GeometryModel,
    data: GeometryData,
    object: &'a ObjectGeometry,
    hand_from_object: Isometry3<f64>,
    reach: Vec<f64>,
    /// Per hand object, the others it may collide with (the geometry model's allowed pairs).
    partners: Vec<Vec<usize>>,
    /// Per hand object, how far its points lie at most from its core segment
    /// ([`GeometryData::core_h`]), m.
    spread: Vec<f64>,
}

/// Self distances at least this large are reported as a lower bound (bounding spheres), m.
const SELF_DISTANCE_EXACT_BELOW: f64 = 1e-3;

/// The largest distance of a primitive's points from its link origin, m.
fn primitive_reach(shape: &HandShape) -> f64 {
    match shape {
        HandShape::Capsule { a, b, radius } => a.coords.norm().max(b.coords.norm()) + radius,
        HandShape::Sphere { center, radius } => center.coords.norm() + radius,
        HandShape::Box {
            link_from_box,
            half_extents,
        } => link_from_box.translation.vector.norm() + half_extents.norm(),
        HandShape::Cylinder {
            link_from_cylinder,
            radius,
            half_length,
        } => link_from_cylinder.translation.vector.norm() + radius.hypot(*half_length),
    }
}

impl<'a> GeometryOracle<'a> {
    /// The oracle for `object` placed at `hand_from_object`.
    pub fn new(
        geometry: &'a GeometryModel,
        object: &'a ObjectGeometry,
        hand_from_object: Isometry3<f64>,
    ) -> Self {
        let reach = geometry
            .objects()
            .iter()
            .map(|o| primitive_reach(&o.shape))
            .collect();
        let mut partners = vec![Vec::new(); geometry.len()];
        for &(i, j) in geometry.pairs() {
            partners[i].push(j);
            partners[j].push(i);
        }
        Self {
            geometry,
            data: GeometryData::new(geometry),
            object,
            hand_from_object,
            reach,
            partners,
            spread: geometry
                .objects()
                .iter()
                .map(|o| o.shape.core_spread().0)
                .collect(),
        }
    }

    /// The placements of the last update.
    pub fn data(&self) -> &GeometryData {
        &self.data
    }

    /// Full proximity of hand object `i` (after an update).
    pub fn proximity(&self, i: usize) -> Proximity {
        object_proximity(
            self.geometry,
            &self.data,
            i,
            self.object,
            &self.hand_from_object,
        )
    }
}

impl ProximityOracle for GeometryOracle<'_> {
    fn len(&self) -> usize {
        self.geometry.len()
    }
    fn link(&self, i: usize) -> LinkId {
        self.geometry.objects()[i].link
    }
    fn reach(&self, i: usize) -> f64 {
        self.reach[i]
    }
    fn update(&mut self, hand_from_link: &[Isometry3<f64>]) {
        self.data.update(self.geometry, hand_from_link);
    }
    fn distance(&mut self, i: usize) -> f64 {
        self.proximity(i).distance()
    }
    /// Exact below `SELF_DISTANCE_EXACT_BELOW` (and for two capsules or spheres); above it
    /// possibly a lower bound ([`hand_distance_bound`]; the closing needs the distance only
    /// near contact).
    fn self_distance(&mut self, i: usize) -> f64 {
        let sphere = |k: usize| {
            let (a, b) = self.data.core_h(k);
            (
                nalgebra::center(&a, &b),
                0.5 * (b - a).norm() + self.spread[k],
            )
        };
        let (ci, ri) = sphere(i);
        self.partners[i]
            .iter()
            .map(|&j| {
                // Bounding spheres first (a few ns), then the cores, then the exact query.
                let (cj, rj) = sphere(j);
                let far = (ci - cj).norm() - ri - rj;
                if far >= SELF_DISTANCE_EXACT_BELOW {
                    return far;
                }
                let (bound, exact) = hand_distance_bound(self.geometry, &self.data, i, j);
                if exact || bound >= SELF_DISTANCE_EXACT_BELOW {
                    bound
                } else {
                    hand_proximity(self.geometry, &self.data, i, j).distance()
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// A place where the closed hand touches the object, in H.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TouchContact {
    /// Hand geometry object index.
    pub geometry: usize,
    /// Its name in the geometry model.
    pub geometry_name: String,
    pub link: LinkId,
    /// Index into the model's fingers (`None`: palm).
    pub finger: Option<usize>,
    pub segment: Segment,
    /// Contact point on the object surface, m, H.
    pub position_h: Point3<f64>,
    /// The same point in the link frame, m.
    pub point_link: Point3<f64>,
    /// Contact frame in H: `n` into the object, `t` along the first principal direction of
    /// the relative curvature.
    pub frame_h: ContactFrame,
    /// Signed distance at the final configuration, m.
    pub gap: f64,
    /// Relative principal curvatures (1/m), `[along t, along tau]`.
    pub relative_curvature: [f64; 2],
    /// Object surface curvatures at the point (1/m), `[k1, k2]`.
    pub object_curvature: [f64; 2],
}

impl TouchContact {
    /// The relative surface for Hertz (a flat hand body against this), radii along `t`, `tau`.
    pub fn relative_surface(&self) -> Surface {
        let r = |k: f64| if k > 0.0 { 1.0 / k } else { f64::INFINITY };
        Surface::principal(r(self.relative_curvature[0]), r(self.relative_curvature[1]))
    }
}

fn hand_curvature(shape: &HandShape, surface: &HandSurface) -> f64 {
    match shape {
        HandShape::Capsule { radius, .. } | HandShape::Sphere { radius, .. } => 1.0 / radius,
        HandShape::Box { .. } | HandShape::Cylinder { .. } => 1.0 / surface.flat_surface_radius,
    }
}

/// The contacts of the hand placed as in `oracle` (see the module docs).
pub fn touch_contacts(
    oracle: &GeometryOracle<'_>,
    hand_from_link: &[Isometry3<f64>],
    touch_band: f64,
    merge_distance: f64,
    hand_surface: &HandSurface,
) -> Vec<TouchContact> {
    let geometry = oracle.geometry;
    let shape: &Shape = oracle.object.shape();
    let object_from_hand = oracle.hand_from_object.inverse();
    let mut out: Vec<TouchContact> = Vec::new();
    for (i, obj) in geometry.objects().iter().enumerate() {
        let p = oracle.proximity(i);
        if p.distance().is_nan() || p.distance() > touch_band {
            continue;
        }
        let n = Unit::new_normalize(p.normal_h());
        let point_h = p.point_on_object_h();
        // Object curvature at the point, rotated into H.
        let sp = shape.closest_point(&(object_from_hand * point_h));
        let rot = oracle.hand_from_object.rotation;
        let (d1, d2) = (rot * sp.curvature.dir1, rot * sp.curvature.dir2);
        // Tangent basis of the contact plane.
        let base = ContactFrame::from_normal(n);
        let (e1, e2) = (base.t.into_inner(), base.tau.into_inner());
        let project = |d: &Vector3<f64>| Vector2::new(d.dot(&e1), d.dot(&e2));
        let (p1, p2) = (project(&d1), project(&d2));
        let k_hand = hand_curvature(&obj.shape, hand_surface);
        let k: Matrix2<f64> = p1 * p1.transpose() * sp.curvature.k1
            + p2 * p2.transpose() * sp.curvature.k2
            + Matrix2::identity() * k_hand;
        let eig = k.symmetric_eigen();
        let (i1, i2) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
            (0, 1)
        } else {
            (1, 0)
        };
        let v = eig.eigenvectors.column(i1);
        let t = Unit::new_normalize(e1 * v[0] + e2 * v[1]);
        let tau = Unit::new_normalize(n.cross(&t));
        let frame_h = ContactFrame { t, tau, n };
        let link_from_hand = hand_from_link[obj.link.0].inverse();
        let hand_point_link = link_from_hand * p.point_on_hand_h();
        let segment = geometry.segment_at(i, &hand_point_link);
        let contact = TouchContact {
            geometry: i,
            geometry_name: obj.name.clone(),
            link: obj.link,
            finger: obj.finger,
            segment,
            position_h: point_h,
            point_link: link_from_hand * point_h,
            frame_h,
            gap: p.distance(),
            relative_curvature: [eig.eigenvalues[i1], eig.eigenvalues[i2]],
            object_curvature: [sp.curvature.k1, sp.curvature.k2],
        };
        if let Some(other) = out.iter_mut().find(|c| {
            c.link == contact.link && (c.position_h - contact.position_h).norm() < merge_distance
        }) {
            if contact.gap < other.gap {
                *other = contact;
            }
        } else {
            out.push(contact);
        }
    }
    out
}
