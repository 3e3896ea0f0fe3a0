//! Proximity queries in the hand frame H: a hand object against an object shape, two hand
//! objects against each other, and the batched and self-collision forms.
//!
//! Signs and directions: `distance` is the signed distance (m), < 0 the penetration depth;
//! `normal_h` is the unit outward normal of the *hand* primitive at its witness point, i.e. it
//! points from the hand toward the object, also under penetration; and always
//! `point_on_object_h = point_on_hand_h + distance * normal_h`.

use nalgebra::{Isometry3, Point3, Vector3};
use orchard_object::Shape;

use crate::data::GeometryData;
use crate::model::{GeometryModel, HandShape};
#[allow(unused_imports)] // for the docs
use crate::object::ObjectGeometry;
use crate::object::ObjectShape;
use crate::object::PreparedMesh;
use crate::solid::{solid_mesh, solid_solid, Convex, Solid};

/// Signed distance and witness points between a hand object and an object (or another hand
/// object), in H. Built only by the queries, so its fields agree (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    distance: f64,
    point_on_hand_h: Point3<f64>,
    point_on_object_h: Point3<f64>,
    normal_h: Vector3<f64>,
}

impl Proximity {
    pub(crate) fn new(distance: f64, point_on_hand_h: Point3<f64>, normal_h: Vector3<f64>) -> Self {
        let point_on_object_h = if distance.is_finite() {
            point_on_hand_h + normal_h * distance
        } else {
            point_on_hand_h
        };
        Proximity {
            distance,
            point_on_hand_h,
            point_on_object_h,
            normal_h,
        }
    }
    /// Signed distance, m: > 0 apart, < 0 penetration depth.
    pub fn distance(&self) -> f64 {
        self.distance
    }
    /// Witness point on the hand primitive's surface, H, m.
    pub fn point_on_hand_h(&self) -> Point3<f64> {
        self.point_on_hand_h
    }
    /// Witness point on the object's surface, H, m.
    pub fn point_on_object_h(&self) -> Point3<f64> {
        self.point_on_object_h
    }
    /// Unit outward normal of the hand primitive at its witness point (toward the object), H.
    pub fn normal_h(&self) -> Vector3<f64> {
        self.normal_h
    }
    /// True when the two penetrate (`distance < 0`).
    pub fn is_penetrating(&self) -> bool {
        self.distance < 0.0
    }
    /// The same pair seen from the other side: witnesses swapped, normal reversed.
    pub fn flipped(&self) -> Proximity {
        Proximity {
            distance: self.distance,
            point_on_hand_h: self.point_on_object_h,
            point_on_object_h: self.point_on_hand_h,
            normal_h: -self.normal_h,
        }
    }
}

/// The placed solid of hand object `index`.
pub(crate) fn hand_solid(model: &GeometryModel, data: &GeometryData, index: usize) -> Solid {
    let (a, b) = data.core_h(index);
    match &model.objects()[index].shape {
        HandShape::Capsule { radius, .. } | HandShape::Sphere { radius, .. } => Solid::Core {
            a,
            b,
            radius: *radius,
        },
        HandShape::Box { half_extents, .. } => Solid::Convex {
            pose: *data.hand_from_shape(index),
            convex: Convex::Box(*half_extents),
        },
        HandShape::Cylinder {
            radius,
            half_length,
            ..
        } => Solid::Convex {
            pose: *data.hand_from_shape(index),
            convex: Convex::Cylinder(*radius, *half_length),
        },
    }
}

/// The least proximity of `hand` to `shape` at `hand_from_shape`; `meshes` holds the prepared
/// meshes of `shape` in depth-first order (`None`: prepare them on the fly), `next` counts them.
fn shape_proximity(
    hand: &Solid,
    shape: &Shape,
    hand_from_shape: &Isometry3<f64>,
    meshes: Option<&[PreparedMesh]>,
    next: &mut usize,
) -> Proximity {
    let convex = |convex: Convex| Solid::Convex {
        pose: *hand_from_shape,
        convex,
    };
    match shape {
        Shape::Sphere { radius } => {
            let c = Point3::from(hand_from_shape.translation.vector);
            solid_solid(
                hand,
                &Solid::Core {
                    a: c,
                    b: c,
                    radius: *radius,
                },
            )
        }
        Shape::Capsule {
            radius,
            half_length,
        } => {
            let axis = hand_from_shape.rotation * Vector3::new(0.0, 0.0, *half_length);
            let c = Point3::from(hand_from_shape.translation.vector);
            solid_solid(
                hand,
                &Solid::Core {
                    a: c - axis,
                    b: c + axis,
                    radius: *radius,
                },
            )
        }
        Shape::Box { half_extents } => solid_solid(hand, &convex(Convex::Box(*half_extents))),
        Shape::Cylinder {
            radius,
            half_length,
        } => solid_solid(hand, &convex(Convex::Cylinder(*radius, *half_length))),
        Shape::Ellipsoid { semi_axes } => solid_solid(hand, &convex(Convex::Ellipsoid(*semi_axes))),
        Shape::Mesh(mesh) => {
            let i = *next;
            *next += 1;
            match meshes {
                Some(prepared) => solid_mesh(hand, hand_from_shape, &prepared[i]),
                None => {
                    let prepared = crate::object::prepare_mesh(mesh).unwrap_or_else(|e| {
                        panic!("{e} (build an ObjectGeometry to get this as an error)")
                    });
                    solid_mesh(hand, hand_from_shape, &prepared)
                }
            }
        }
        Shape::Compound(parts) if parts.iter().all(|(_, p)| bounding_radius(p).is_some()) => {
            compound_of_primitives(hand, parts, hand_from_shape)
        }
        Shape::Compound(parts) => least_over_parts(hand, parts, hand_from_shape, meshes, next),
    }
}

/// The least proximity over a compound's parts, in order (the first part among equal
/// distances); an empty compound has no surface (infinite distance).
fn least_over_parts(
    hand: &Solid,
    parts: &[(Isometry3<f64>, Shape)],
    hand_from_shape: &Isometry3<f64>,
    meshes: Option<&[PreparedMesh]>,
    next: &mut usize,
) -> Proximity {
    let mut best: Option<Proximity> = None;
    for (frame_from_part, part) in parts {
        let p = shape_proximity(
            hand,
            part,
            &(hand_from_shape * frame_from_part),
            meshes,
            next,
        );
        if best.is_none_or(|b| p.distance < b.distance) {
            best = Some(p);
        }
    }
    best.unwrap_or_else(|| {
        Proximity::new(
            f64::INFINITY,
            Point3::from(hand_from_shape.translation.vector),
            Vector3::x(),
        )
    })
}

/// The radius of a ball about the shape frame's origin holding a primitive shape (`None` for
/// meshes and compounds).
fn bounding_radius(shape: &Shape) -> Option<f64> {
    match shape {
        Shape::Sphere { radius } => Some(*radius),
        Shape::Capsule {
            radius,
            half_length,
        } => Some(radius + half_length),
        Shape::Box { half_extents } => Some(half_extents.norm()),
        Shape::Cylinder {
            radius,
            half_length,
        } => Some(radius.hypot(*half_length)),
        Shape::Ellipsoid { semi_axes } => Some(semi_axes.max()),
        Shape::Mesh(_) | Shape::Compound(_) => None,
    }
}

/// A lower bound of the signed distance between `hand` and a ball (centre `c`, radius `r`, H)
/// holding an object part.
fn lower_bound(hand: &Solid, c: &Point3<f64>, r: f64) -> f64 {
    match hand {
        Solid::Core { a, b, radius } => {
            let ab = b - a;
            let len2 = ab.norm_squared();
            let t = if len2 > 0.0 {
                ((c - a).dot(&ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (c - (a + ab * t)).norm() - radius - r
        }
        Solid::Convex { pose, convex } => {
            let reach = match *convex {
                Convex::Box(h) => h.norm(),
                Convex::Cylinder(radius, half_length) => radius.hypot(half_length),
                Convex::Ellipsoid(e) => e.max(),
            };
            (c - Point3::from(pose.translation.vector)).norm() - reach - r
        }
    }
}

/// The least proximity over a compound's primitive parts, with a bounding-ball broad phase:
/// parts are tried nearest bound first and a part whose bound exceeds the best distance so far
/// is skipped (it cannot be nearer). The result is the one of the plain loop over the parts
/// (least distance, the first part in order among equal ones).
fn compound_of_primitives(
    hand: &Solid,
    parts: &[(Isometry3<f64>, Shape)],
    hand_from_shape: &Isometry3<f64>,
) -> Proximity {
    const MAX_PARTS: usize = 32;
    if parts.is_empty() || parts.len() > MAX_PARTS {
        return least_over_parts(hand, parts, hand_from_shape, None, &mut 0);
    }
    let mut bounds = [(0.0f64, 0usize); MAX_PARTS];
    for (k, (frame_from_part, part)) in parts.iter().enumerate() {
        let c = hand_from_shape * Point3::from(frame_from_part.translation.vector);
        let r = bounding_radius(part).unwrap_or(f64::INFINITY);
        bounds[k] = (lower_bound(hand, &c, r), k);
    }
    let bounds = &mut bounds[..parts.len()];
    bounds.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut best: Option<(Proximity, usize)> = None;
    for &(lb, k) in bounds.iter() {
        if let Some((b, _)) = &best {
            if lb > b.distance {
                break;
            }
        }
        let (frame_from_part, part) = &parts[k];
        let p = shape_proximity(
            hand,
            part,
            &(hand_from_shape * frame_from_part),
            None,
            &mut 0,
        );
        let nearer = match &best {
            None => true,
            Some((b, j)) => p.distance < b.distance || (p.distance == b.distance && k < *j),
        };
        if nearer {
            best = Some((p, k));
        }
    }
    best.expect("a non-empty compound").0
}

/// Proximity of hand object `index` to an object `shape` placed at `hand_from_object` (H), for
/// the placements in `data`. `shape` is an [`orchard_object::Shape`] or an
/// [`ObjectGeometry`] (the same shape with its meshes prepared once: use it for meshes, whose
/// BVH is otherwise rebuilt on every call). A compound gives the least over its parts.
///
/// What is exact: see the crate docs.
///
/// # Panics
/// If `index` is out of range, or for a [`Shape::Mesh`] passed directly whose triangles are
/// empty or index missing vertices ([`ObjectGeometry::new`] reports that as an error).
pub fn object_proximity<S: ObjectShape + ?Sized>(
    model: &GeometryModel,
    data: &GeometryData,
    index: usize,
    shape: &S,
    hand_from_object: &Isometry3<f64>,
) -> Proximity {
    let hand = hand_solid(model, data, index);
    let (shape, meshes) = shape.parts();
    shape_proximity(&hand, shape, hand_from_object, meshes, &mut 0)
}

/// Proximity between hand objects `i` (the "hand" side: witness `point_on_hand_h`, normal
/// outward of `i`) and `j` (the "object" side).
pub fn hand_proximity(model: &GeometryModel, data: &GeometryData, i: usize, j: usize) -> Proximity {
    solid_solid(&hand_solid(model, data, i), &hand_solid(model, data, j))
}

/// A lower bound of the signed distance between hand objects `i` and `j`, m, from their cores
/// ([`GeometryData::core_h`]): the distance between the core segments less, per object, how
/// far its points lie from its core ([`HandShape::core_spread`], exact for two capsules or
/// spheres). About 20 ns: a broad phase for [`hand_proximity`]. The flag says whether it is
/// exact (both capsules or spheres).
pub fn hand_distance_bound(
    model: &GeometryModel,
    data: &GeometryData,
    i: usize,
    j: usize,
) -> (f64, bool) {
    let (ri, ei) = model.objects()[i].shape.core_spread();
    let (rj, ej) = model.objects()[j].shape.core_spread();
    let (a1, b1) = data.core_h(i);
    let (a2, b2) = data.core_h(j);
    let (c1, c2) = crate::closed_form::segment_segment(&a1, &b1, &a2, &b2);
    ((c2 - c1).norm() - ri - rj, ei && ej)
}

/// Every allowed pair ([`GeometryModel::pairs`]) closer than `tolerance` (m; 0 for touching or
/// penetrating pairs only, negative to report only penetrations deeper than `-tolerance`):
/// `(i, j, proximity of i to j)`, `i < j`, in pair order.
pub fn self_collisions(
    model: &GeometryModel,
    data: &GeometryData,
    tolerance: f64,
) -> Vec<(usize, usize, Proximity)> {
    model
        .pairs()
        .iter()
        .filter_map(|&(i, j)| {
            let p = hand_proximity(model, data, i, j);
            (p.distance <= tolerance).then_some((i, j, p))
        })
        .collect()
}

/// Which hand objects a batched query covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectFilter {
    /// Every object of the hand.
    Hand,
    /// The objects of one finger (index into `model.fingers()`).
    Finger(usize),
    /// The objects off the fingers (the palm).
    Palm,
}

fn filtered<'m>(model: &'m GeometryModel, filter: ObjectFilter) -> FilterIter<'m> {
    match filter {
        ObjectFilter::Hand => FilterIter::Range(0..model.len()),
        ObjectFilter::Finger(f) => FilterIter::List(model.finger_objects(f).iter()),
        ObjectFilter::Palm => FilterIter::List(model.palm_objects().iter()),
    }
}

enum FilterIter<'m> {
    Range(std::ops::Range<usize>),
    List(std::slice::Iter<'m, usize>),
}

impl Iterator for FilterIter<'_> {
    type Item = usize;
    fn next(&mut self) -> Option<usize> {
        match self {
            FilterIter::Range(r) => r.next(),
            FilterIter::List(l) => l.next().copied(),
        }
    }
}

/// [`object_proximity`] for every object the filter selects: `(object index, proximity)` in
/// increasing index order.
pub fn closest_to_object<S: ObjectShape + ?Sized>(
    model: &GeometryModel,
    data: &GeometryData,
    shape: &S,
    hand_from_object: &Isometry3<f64>,
    filter: ObjectFilter,
) -> Vec<(usize, Proximity)> {
    let mut out = Vec::new();
    closest_to_object_into(model, data, shape, hand_from_object, filter, &mut out);
    out
}

/// [`closest_to_object`] into a caller's buffer (cleared first): no allocation once the buffer
/// has grown to the hand's size.
pub fn closest_to_object_into<S: ObjectShape + ?Sized>(
    model: &GeometryModel,
    data: &GeometryData,
    shape: &S,
    hand_from_object: &Isometry3<f64>,
    filter: ObjectFilter,
    out: &mut Vec<(usize, Proximity)>,
) {
    out.clear();
    let (shape, meshes) = shape.parts();
    for i in filtered(model, filter) {
        let hand = hand_solid(model, data, i);
        out.push((
            i,
            shape_proximity(&hand, shape, hand_from_object, meshes, &mut 0),
        ));
    }
}
