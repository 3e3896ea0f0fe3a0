//! The geometry model: one [`GeometryObject`] per collision primitive of the hand, fixed to a
//! link, with its finger and [`Segment`], and the pairs of objects allowed to collide.
//!
//! Frames and units: every primitive is described in its link's frame, in metres. The
//! [`crate::GeometryData`] places them in the hand frame H.
//!
//! # Fingertip pad
//! The pad is the part of the distal phalanx around the fingertip point (the finger's `tip`
//! landmark, else the origin of its tip link). Among the capsules and spheres on the finger's
//! distal body (same rigid body as the tip point), the one whose surface is nearest to the tip
//! point — at most one radius outside it — carries the pad:
//! - a capsule is split at the point `s` of its segment one pad radius (the finger's
//!   `pad_radius`, else the capsule radius) short of the tip point's projection onto the
//!   segment: the part from the far end to `s` stays [`Segment::Distal`], the part from `s` to
//!   the end nearest the tip becomes a [`Segment::Fingertip`] object named `<name>/pad`. The two
//!   capsules have the same radius, so their union is the original capsule exactly; they overlap
//!   only in the ball of radius `r` around `s`. When `s` falls at or before the far end, the
//!   whole capsule is the pad. For the orchard hand (distal capsule (0,0,0)-(20,0,5.5) mm,
//!   r = pad radius = 10 mm, tip point (30,0,5.5) mm on its rounded end) the split is 10 mm from
//!   the end, at 51.8 % of the segment: the pad is the distal 20 mm of the 30 mm phalanx;
//! - a sphere becomes the pad whole;
//! - with no such primitive (e.g. URDF hands whose meshes are skipped), a finger with a known
//!   `pad_radius` gets a pad sphere of that radius on its tip link, touching the tip point from
//!   the inside along the direction from the distal body's origin (the last movable joint) to the
//!   tip; a finger without one gets no pad, with a warning.
//!
//! [`GeometryModel::segment_at`] tells a point on either part of a split capsule which side of
//! `s` it lies on.
//!
//! # Collision pairs
//! Two objects may collide (see [`GeometryModel::pairs`]) unless
//! - they are on the same rigid body (links joined by fixed joints) or on two bodies joined by one
//!   movable joint (adjacent links: their capsules meet at the joint by design);
//! - both are off the fingers (the palm and, for hands with an arm, the wrist and forearm links
//!   are one piece for this purpose);
//! - one is off the fingers and the other is a finger's knuckle or proximal phalanx: those sit on
//!   the palm (the orchard hand's proximal capsules reach 6 mm into the palm box at the MCP
//!   joint at rest). Middle, distal phalanges and pads are tested against the palm, except the
//!   thumb's middle phalanx: on a thumb (role `thumb`) the module's middle link is the anatomical
//!   proximal phalanx, which folds over the thenar eminence, and the palm's single box stands for
//!   that region only crudely (on the orchard hand the box reaches over it), so it is treated
//!   like a proximal phalanx.
//!
//! So every pair of objects on different fingers is tested, and on one finger the pairs at least
//! two movable joints apart (e.g. proximal vs distal).

use nalgebra::{Isometry3, Point3, Vector3};
use orchard_model::{Geometry, HandModel, LinkId, ModelWarning};

use crate::error::GeometryError;
use crate::segment::{label_links, LinkLabel, Segment};

/// A collision primitive of the hand, in its link's frame, m.
#[derive(Clone, Debug, PartialEq)]
pub enum HandShape {
    /// The segment from `a` to `b` swept by a ball of `radius`.
    Capsule {
        a: Point3<f64>,
        b: Point3<f64>,
        radius: f64,
    },
    /// A ball.
    Sphere { center: Point3<f64>, radius: f64 },
    /// A box `[-h, h]` per axis of the frame `link_from_box`, `h = half_extents`.
    Box {
        link_from_box: Isometry3<f64>,
        half_extents: Vector3<f64>,
    },
    /// A solid cylinder along the z axis of `link_from_cylinder`, from `-half_length` to
    /// `+half_length`.
    Cylinder {
        link_from_cylinder: Isometry3<f64>,
        radius: f64,
        half_length: f64,
    },
}

impl HandShape {
    /// How far the shape's points lie at most from its core segment
    /// ([`crate::GeometryData::core_h`]), m, and whether exactly so everywhere along it (a
    /// capsule or sphere: its radius; a box: its half-diagonal; a cylinder: the half-diagonal
    /// of its section).
    pub fn core_spread(&self) -> (f64, bool) {
        match self {
            HandShape::Capsule { radius, .. } | HandShape::Sphere { radius, .. } => (*radius, true),
            HandShape::Box { half_extents, .. } => (half_extents.norm(), false),
            HandShape::Cylinder {
                radius,
                half_length,
                ..
            } => (radius.hypot(*half_length), false),
        }
    }

    /// The shape frame in the link frame: the identity for capsules and spheres (their points
    /// are link coordinates), the primitive's pose for boxes and cylinders.
    pub fn link_from_shape(&self) -> Isometry3<f64> {
        match self {
            HandShape::Capsule { .. } | HandShape::Sphere { .. } => Isometry3::identity(),
            HandShape::Box { link_from_box, .. } => *link_from_box,
            HandShape::Cylinder {
                link_from_cylinder, ..
            } => *link_from_cylinder,
        }
    }
}

/// Where a split distal capsule's pad begins: points `p` (link frame) with
/// `(p - origin) . axis >= split` are on the pad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PadSplit {
    origin: Point3<f64>,
    axis: Vector3<f64>,
    split: f64,
}

/// One collision primitive of the hand.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryObject {
    /// `<link>` for a link's only primitive, `<link>[i]` otherwise; `<...>/pad` for a pad.
    pub name: String,
    /// The link the primitive is fixed to.
    pub link: LinkId,
    /// Index into `model.fingers()`; `None` for the palm and other non-finger links.
    pub finger: Option<usize>,
    /// The part of the hand (see [`crate::segment`] and the pad rule above).
    pub segment: Segment,
    /// The primitive, in the link frame.
    pub shape: HandShape,
    pub(crate) pad_split: Option<PadSplit>,
}

/// The hand's collision objects and allowed pairs. Build with [`GeometryModel::from_hand`];
/// immutable afterwards, so that the objects, labels and pairs stay consistent.
#[derive(Clone, Debug)]
pub struct GeometryModel {
    objects: Vec<GeometryObject>,
    pairs: Vec<(usize, usize)>,
    labels: Vec<LinkLabel>,
    finger_objects: Vec<Vec<usize>>,
    palm_objects: Vec<usize>,
    warnings: Vec<ModelWarning>,
}

fn positive(element: &str, field: &str, x: f64) -> Result<(), GeometryError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(GeometryError::invalid(
            element,
            field,
            format!("must be finite and > 0, got {x}"),
        ))
    }
}

fn finite_point(element: &str, field: &str, p: &Point3<f64>) -> Result<(), GeometryError> {
    if p.coords.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(GeometryError::invalid(element, field, "must be finite"))
    }
}

fn finite_pose(element: &str, field: &str, pose: &Isometry3<f64>) -> Result<(), GeometryError> {
    let ok = pose.translation.vector.iter().all(|x| x.is_finite())
        && pose.rotation.coords.iter().all(|x| x.is_finite());
    if ok {
        Ok(())
    } else {
        Err(GeometryError::invalid(element, field, "must be finite"))
    }
}

/// The hand's primitive from a model geometry entry; `Ok(None)` for meshes (skipped).
fn hand_shape(element: &str, geometry: &Geometry) -> Result<Option<HandShape>, GeometryError> {
    Ok(Some(match geometry {
        Geometry::Capsule(c) => {
            positive(element, "radius", c.radius)?;
            finite_point(element, "a", &c.a)?;
            finite_point(element, "b", &c.b)?;
            HandShape::Capsule {
                a: c.a,
                b: c.b,
                radius: c.radius,
            }
        }
        Geometry::Sphere { center, radius } => {
            positive(element, "radius", *radius)?;
            finite_point(element, "center", center)?;
            HandShape::Sphere {
                center: *center,
                radius: *radius,
            }
        }
        Geometry::Box { pose, half_extents } => {
            finite_pose(element, "pose", pose)?;
            for (i, h) in half_extents.iter().enumerate() {
                positive(element, &format!("half_extents[{i}]"), *h)?;
            }
            HandShape::Box {
                link_from_box: *pose,
                half_extents: *half_extents,
            }
        }
        Geometry::Cylinder {
            pose,
            radius,
            length,
        } => {
            finite_pose(element, "pose", pose)?;
            positive(element, "radius", *radius)?;
            positive(element, "length", *length)?;
            HandShape::Cylinder {
                link_from_cylinder: *pose,
                radius: *radius,
                half_length: 0.5 * length,
            }
        }
        Geometry::Mesh { .. } => return Ok(None),
    }))
}

/// Link poses at the zero configuration: only used for relative poses of links on one rigid
/// body, which do not depend on the joint positions.
fn rest_poses(model: &HandModel) -> Vec<Isometry3<f64>> {
    let mut pose = vec![Isometry3::identity(); model.links().len()];
    for joint in model.joints() {
        pose[joint.child.0] = pose[joint.parent.0] * joint.origin;
    }
    pose
}

/// Signed distance from a point to a segment swept by a ball.
fn capsule_sd(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>, r: f64) -> f64 {
    let d = b - a;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        ((p - a).dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * t)).norm() - r
}

impl GeometryModel {
    /// One object per capsule, sphere, box and cylinder of every link of `model`, the fingertip
    /// pads (module docs), and the allowed pairs. Meshes are skipped with a warning (see
    /// [`GeometryModel::warnings`]); bad primitives (non-finite, non-positive sizes) are errors
    /// naming the link and field.
    pub fn from_hand(model: &HandModel) -> Result<GeometryModel, GeometryError> {
        let mut warnings = Vec::new();
        let labels = label_links(model, &mut warnings);
        let mut objects = Vec::new();
        for (li, link) in model.links().iter().enumerate() {
            let several = link.collision.len() > 1;
            for (gi, geometry) in link.collision.iter().enumerate() {
                let element = format!("link '{}' collision[{gi}]", link.name);
                match hand_shape(&element, geometry)? {
                    Some(shape) => objects.push(GeometryObject {
                        name: if several {
                            format!("{}[{gi}]", link.name)
                        } else {
                            link.name.clone()
                        },
                        link: LinkId(li),
                        finger: labels[li].finger,
                        segment: labels[li].segment,
                        shape,
                        pad_split: None,
                    }),
                    None => {
                        if let Geometry::Mesh {
                            filename, resolved, ..
                        } = geometry
                        {
                            warnings.push(ModelWarning {
                                element,
                                message: format!(
                                    "mesh '{filename}' ({}) skipped: hand geometry is capsules, \
                                     spheres, boxes and cylinders",
                                    if *resolved { "found" } else { "not found" }
                                ),
                            });
                        }
                    }
                }
            }
        }
        let rest = rest_poses(model);
        for fi in 0..model.fingers().len() {
            add_pad(model, fi, &labels, &rest, &mut objects, &mut warnings);
        }
        let pairs = allowed_pairs(&objects, &labels, model);
        let mut finger_objects = vec![Vec::new(); model.fingers().len()];
        let mut palm_objects = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            match o.finger {
                Some(f) => finger_objects[f].push(i),
                None => palm_objects.push(i),
            }
        }
        Ok(GeometryModel {
            objects,
            pairs,
            labels,
            finger_objects,
            palm_objects,
            warnings,
        })
    }

    /// All objects; indices into this slice name objects everywhere in this crate.
    pub fn objects(&self) -> &[GeometryObject] {
        &self.objects
    }
    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objects.len()
    }
    /// True when the hand has no collision object (e.g. a URDF hand with meshes only).
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }
    /// The object pairs `(i, j)`, `i < j`, allowed to collide (module docs), in increasing order.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }
    /// True when objects `i` and `j` are allowed to collide.
    pub fn is_allowed_pair(&self, i: usize, j: usize) -> bool {
        let key = (i.min(j), i.max(j));
        self.pairs.binary_search(&key).is_ok()
    }
    /// Non-fatal problems: skipped meshes, fingers without a pad, links on two fingers.
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
    }
    /// The finger, segment and rigid body of a link (also for links without geometry).
    pub fn link_label(&self, link: LinkId) -> LinkLabel {
        self.labels[link.0]
    }
    /// Number of links of the hand model this was built from.
    pub fn link_count(&self) -> usize {
        self.labels.len()
    }
    /// The objects of finger `finger` (index into `model.fingers()`), in index order.
    pub fn finger_objects(&self, finger: usize) -> &[usize] {
        &self.finger_objects[finger]
    }
    /// The objects off the fingers (the palm), in index order.
    pub fn palm_objects(&self) -> &[usize] {
        &self.palm_objects
    }
    /// The segment of the hand at `point_in_link` (link frame of object `index`, m), a point on
    /// or near that object: for either part of a split distal capsule, [`Segment::Fingertip`]
    /// when the point lies at or beyond the split along the capsule axis and
    /// [`Segment::Distal`] before it; for every other object its own segment.
    pub fn segment_at(&self, index: usize, point_in_link: &Point3<f64>) -> Segment {
        let object = &self.objects[index];
        match object.pad_split {
            Some(s) if (point_in_link - s.origin).dot(&s.axis) >= s.split => Segment::Fingertip,
            Some(_) => Segment::Distal,
            None => object.segment,
        }
    }
}

/// Adds finger `fi`'s pad: splits or relabels the primitive nearest its tip point, or adds a pad
/// sphere (module docs).
fn add_pad(
    model: &HandModel,
    fi: usize,
    labels: &[LinkLabel],
    rest: &[Isometry3<f64>],
    objects: &mut Vec<GeometryObject>,
    warnings: &mut Vec<ModelWarning>,
) {
    let finger = &model.fingers()[fi];
    let tip_body = labels[finger.tip_link.0].body;
    let (tip_link, tip_point) = finger
        .landmarks
        .iter()
        .find(|l| l.name == "tip" && labels[l.link.0].body == tip_body)
        .map_or((finger.tip_link, Point3::origin()), |l| (l.link, l.point));
    let tip_h = rest[tip_link.0] * tip_point;
    // The candidate nearest to the tip point, by |signed distance|, at most one radius outside.
    let mut best: Option<(usize, f64, Point3<f64>)> = None;
    for (i, o) in objects.iter().enumerate() {
        if o.finger != Some(fi) || labels[o.link.0].body != tip_body {
            continue;
        }
        let tip = rest[o.link.0].inverse_transform_point(&tip_h);
        let (sd, r) = match o.shape {
            HandShape::Capsule { a, b, radius } => (capsule_sd(&tip, &a, &b, radius), radius),
            HandShape::Sphere { center, radius } => ((tip - center).norm() - radius, radius),
            _ => continue,
        };
        if sd <= r && best.is_none_or(|(_, s, _)| sd.abs() < s) {
            best = Some((i, sd.abs(), tip));
        }
    }
    let pad_radius = finger.pad_radius;
    match best {
        Some((i, _, tip)) => {
            let object = objects[i].clone();
            if let HandShape::Capsule { a, b, radius } = object.shape {
                // b = the end nearer the tip point.
                let (a, b) = if (tip - b).norm() <= (tip - a).norm() {
                    (a, b)
                } else {
                    (b, a)
                };
                let length = (b - a).norm();
                let rho = pad_radius.unwrap_or(radius);
                if length > 0.0 {
                    let axis = (b - a) / length;
                    let t_tip = (tip - a).dot(&axis).clamp(0.0, length);
                    let split = t_tip - rho;
                    if split > 1e-9 * length.max(rho) {
                        let mid = a + axis * split;
                        let pad_split = Some(PadSplit {
                            origin: a,
                            axis,
                            split,
                        });
                        objects[i].shape = HandShape::Capsule { a, b: mid, radius };
                        objects[i].pad_split = pad_split;
                        objects.push(GeometryObject {
                            name: format!("{}/pad", object.name),
                            segment: Segment::Fingertip,
                            shape: HandShape::Capsule { a: mid, b, radius },
                            pad_split,
                            ..object
                        });
                        return;
                    }
                }
            }
            objects[i].segment = Segment::Fingertip;
        }
        None => {
            let element = format!("finger '{}'", finger.name);
            let Some(rho) = pad_radius else {
                warnings.push(ModelWarning {
                    element,
                    message: "no capsule or sphere at the tip point and no pad radius: \
                              the finger has no fingertip object"
                        .into(),
                });
                return;
            };
            // Direction from the distal body's origin to the tip point, in the tip link frame.
            let body_origin = rest[tip_link.0]
                .inverse_transform_point(&Point3::from(rest[tip_body.0].translation.vector));
            let out = tip_point - body_origin;
            let Some(u) = out.try_normalize(1e-12) else {
                warnings.push(ModelWarning {
                    element,
                    message: "the tip point is at the distal joint: no direction for a pad \
                              sphere, the finger has no fingertip object"
                        .into(),
                });
                return;
            };
            objects.push(GeometryObject {
                name: format!("{}/pad", model.links()[tip_link.0].name),
                link: tip_link,
                finger: Some(fi),
                segment: Segment::Fingertip,
                shape: HandShape::Sphere {
                    center: tip_point - u * rho,
                    radius: rho,
                },
                pad_split: None,
            });
            warnings.push(ModelWarning {
                element,
                message: format!(
                    "no capsule or sphere at the tip point: added a pad sphere of the pad radius \
                     {rho} m on link '{}'",
                    model.links()[tip_link.0].name
                ),
            });
        }
    }
}

/// The allowed pairs by the filter of the module docs, `(i, j)` with `i < j`, sorted.
fn allowed_pairs(
    objects: &[GeometryObject],
    labels: &[LinkLabel],
    model: &HandModel,
) -> Vec<(usize, usize)> {
    // The body a body is attached to through its (movable) parent joint.
    let parent_body = |body: LinkId| -> Option<LinkId> {
        model.links()[body.0]
            .parent_joint
            .map(|j| labels[model.joints()[j.0].parent.0].body)
    };
    let on_palm = |o: &GeometryObject| {
        let thumb = o
            .finger
            .is_some_and(|f| model.fingers()[f].role == orchard_model::FingerRole::Thumb);
        matches!(o.segment, Segment::Knuckle | Segment::Proximal)
            || (thumb && o.segment == Segment::Middle)
    };
    let mut pairs = Vec::new();
    for i in 0..objects.len() {
        for j in i + 1..objects.len() {
            let (oi, oj) = (&objects[i], &objects[j]);
            let (bi, bj) = (labels[oi.link.0].body, labels[oj.link.0].body);
            if bi == bj || parent_body(bi) == Some(bj) || parent_body(bj) == Some(bi) {
                continue;
            }
            let allowed = match (oi.finger, oj.finger) {
                (None, None) => false,
                (Some(_), None) => !on_palm(oi),
                (None, Some(_)) => !on_palm(oj),
                (Some(_), Some(_)) => true,
            };
            if allowed {
                pairs.push((i, j));
            }
        }
    }
    pairs
}
