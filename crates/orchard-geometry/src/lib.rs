//! Collision geometry of the hand, beside the kinematics (Pinocchio's GeometryModel /
//! GeometryData split): the model's capsules, spheres, boxes and cylinders and the fingertip
//! pads as a [`GeometryModel`], their placements for one configuration in a [`GeometryData`]
//! (updated from forward kinematics' `hand_from_link`), and signed distances with witness points
//! and normals between hand objects and an object shape, and between hand objects.
//!
//! Frames, units, signs: everything is in the hand frame H (the model's root link), in metres.
//! A [`Proximity`]'s `distance` is signed (< 0: penetration depth), its `normal_h` is the unit
//! outward normal of the *hand* primitive at its witness point (from the hand toward the object,
//! also under penetration), and `point_on_object_h = point_on_hand_h + distance * normal_h`.
//!
//! ```no_run
//! # use orchard_geometry::*;
//! # use nalgebra::Isometry3;
//! # fn demo(model: &orchard_model::HandModel, hand_from_link: &[Isometry3<f64>]) {
//! let geometry = GeometryModel::from_hand(model).expect("valid collision geometry");
//! let mut data = GeometryData::new(&geometry);
//! data.update(&geometry, hand_from_link); // e.g. &kinematics_data.hand_from_link
//! let orange = orchard_object::Shape::Sphere { radius: 0.0305 };
//! let pose = Isometry3::translation(0.06, -0.05, 0.0);
//! for (i, p) in closest_to_object(&geometry, &data, &orange, &pose, ObjectFilter::Hand) {
//!     println!("{}: {:.4} m", geometry.objects()[i].name, p.distance());
//! }
//! # }
//! ```
//!
//! # What is exact
//! Hand primitives: capsule, sphere (a capsule with a point core), box, cylinder. A capsule is
//! its core segment swept by a ball, and for a convex object `sd(capsule) = sd(core) − radius`
//! holds exactly, apart or penetrating ([`closed_form`](crate::closed_form) module docs), so:
//! - capsule/sphere vs sphere, capsule (and capsule vs capsule between hand objects): exact
//!   closed forms, penetration included;
//! - capsule/sphere vs box, and box vs capsule/sphere (the palm): exact, penetration included
//!   (separating axes once the core enters the box);
//! - capsule/sphere vs ellipsoid (Eberly's point distance, then a convex 1-D minimisation along
//!   the core) and vs cylinder (closed-form point distance, same minimisation): exact while the
//!   core stays outside the object, i.e. for every penetration shallower than the capsule's
//!   radius (10-12 mm on the orchard hand, against the 0.1 mm of the closing criterion); deeper,
//!   the depth of the core's deepest point plus the radius, a lower bound of the penetration;
//! - box/cylinder vs box, cylinder, ellipsoid: parry's GJK (separated) and EPA (penetrating) on
//!   support maps (parry's exact box-box for two boxes), to parry's tolerance (the tests hold
//!   GJK distances to 1e-9 m and EPA depths to 1e-6 m); parry has no ellipsoid, so this crate
//!   gives it a support map. The palm box against the navel-orange ellipsoid costs about 3 µs
//!   this way (GJK converges slowly on a curved surface), against 0.05-0.6 µs for the capsule
//!   closed forms (see `benches/geometry.rs`);
//! - anything vs a triangle mesh: parry's BVH queries. Separated: the exact distance to the
//!   triangles. Capsule and sphere cores crossing the surface: minus the radius (a lower bound
//!   of the depth). A hand solid wholly inside the (closed) mesh: minus the translation along
//!   the normal toward the nearest surface that brings it out, a local depth. Box and cylinder
//!   crossing the surface: parry's contact depth against the crossed triangles (local, right for
//!   depths below the solid's half-thickness).
//!
//! Compounds give the least distance over their parts.
//!
//! # Parry
//! `parry3d-f64` 0.25 is the last line on nalgebra (0.34, the workspace's): from 0.26 on parry
//! is built on glam. Its GJK/EPA, cuboid-cuboid and triangle-mesh queries are used directly on
//! nalgebra types; the closed forms above are this crate's (faster, and exact under
//! penetration, where GJK-based depths on rounded shapes are approximate).

pub mod closed_form;
pub mod data;
pub mod ellipsoid;
pub mod error;
pub mod model;
pub mod object;
pub mod proximity;
pub mod segment;
mod solid;

pub use data::GeometryData;
pub use error::GeometryError;
pub use model::{GeometryModel, GeometryObject, HandShape};
pub use object::{ObjectGeometry, ObjectShape};
pub use proximity::{
    closest_to_object, closest_to_object_into, hand_distance_bound, hand_proximity,
    object_proximity, self_collisions, ObjectFilter, Proximity,
};
pub use segment::{LinkLabel, Segment};
