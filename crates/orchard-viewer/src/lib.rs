//! A 3-D view of a hand in the browser: the hand's collision primitives and fingertip pads, the
//! grasped object, the contacts with their force arrows and friction cones, and optionally the
//! fingertip workspace clouds, in one self-contained HTML page (three.js 0.160.1 vendored under
//! `assets/`, inlined; nothing is fetched when the page runs).
//!
//! - [`scene`]: the [`ViewerScene`], a serde description of everything drawn (SI units, hand
//!   frame H), built from a model at a configuration ([`scene_at`]) or from a grasp plan
//!   ([`scene_from_plan`]); [`view_scene`] does it from a [`ViewRequest`] (rest pose, a joint
//!   configuration, or a gesture planned on an object by `orchard_planning::plan_gesture`).
//! - [`page`]: the HTML page of a scene ([`page_html`]).
//! - [`server`]: a loopback-only HTTP server for the page ([`Server`]).
//!
//! # Frames, units, signs
//! Everything is in metres and radians. Hand primitives are given in their *link* frames and
//! the kinematic tree (joint origins, axes, kinds, limits, the coupling and the actuators'
//! feasible ranges) is exported with them, so that the page moves the hand itself; object,
//! contacts, arrows, cones and clouds are in H. The object pose is `hand_from_object` (O in H).
//! A contact's `normal_h` points into the object; `force_h` is the force the hand applies to the
//! object.
//!
//! # Which forward kinematics the page uses
//! The page's sliders drive the *actuators* (each over its feasible range,
//! `orchard_model::feasible_actuator_range`), the coupling `q = ratio u + offset` gives the joint
//! positions, and the page computes forward kinematics in JavaScript, in double precision, from
//! the exported tree: `hand_from_child = hand_from_parent * origin * motion(q)` (paper eqs.
//! (1)-(3), as `orchard_kinematics::forward_kinematics`). To hold it to the Rust FK, the scene
//! carries [`FkSample`]s, actuator vectors with the link poses `orchard_kinematics` computes for
//! them; the page recomputes them on load, publishes the largest difference
//! (`window.orchardViewer.fkMaxError`) and logs a console error above 1e-9 m. The browser test
//! (`tests/browser.rs`) checks it, and also moves the sliders to those samples and compares the
//! link poses the page then shows.
//!
//! ```no_run
//! use orchard_viewer::{page_html, view_scene, ViewContent, ViewRequest};
//! let model = orchard_model::builtin::orchard_hand();
//! let scene = view_scene(&model, &ViewRequest::new(ViewContent::Rest)).unwrap();
//! std::fs::write("hand.html", page_html(&scene).unwrap()).unwrap();
//! ```

pub mod error;
pub mod page;
pub mod scene;
pub mod server;

pub use error::ViewerError;
pub use page::{page_html, THREE_VERSION};
pub use scene::{
    scene_at, scene_from_plan, view_scene, FkSample, Pose, SceneActuator, SceneCloud, SceneContact,
    SceneDisplay, SceneDrive, SceneHandShape, SceneJoint, SceneLink, SceneObject, SceneShape,
    ViewContent, ViewRequest, ViewerScene,
};
pub use server::Server;
