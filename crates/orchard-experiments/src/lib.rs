//! The paper's experiments (section 5) in simulation, on top of grasp synthesis
//! (`orchard-planning`), the compliant grip (`orchard_grasp::compliant_grip`) and joint
//! control (`orchard-control`), and the report that is the program's main job.
//!
//! - [`stability`]: a held grasp ([`stability::HeldGrasp`]), its 60 s static hold with the
//!   control loop ([`stability::static_hold`]) and the 1.8 m/s² dynamic test
//!   ([`stability::dynamic`]);
//! - [`trials`]: perturbed trials of one grasp and the success rate of eq. (38);
//! - [`table2`]: the nine Table 2 groups with their trials, side by side with the paper;
//! - [`table3`]: Table 3 and Figure 16, the navel orange under four gestures, forces per site
//!   against the measured ones ([`spearman`]: rank correlation with ties);
//! - [`range`]: the graspable range of citrus spheres;
//! - [`control`]: step responses and a gesture's motor currents;
//! - [`run`]: [`run::run_experiments`], everything in one report; [`report`] renders it
//!   (Markdown, self-contained HTML, figures).
//!
//! SI units throughout (m, kg, N, N m, rad, A, s); renderers alone use mm. Frames: H the hand
//! frame, O the object frame, W the world frame of the dynamic test.

pub mod control;
pub mod range;
pub mod report;
pub mod run;
pub mod spearman;
pub mod stability;
pub mod table2;
pub mod table3;
pub mod trials;

pub use run::{
    run_experiments, ExperimentOptions, ExperimentsReport, NoProgress, Progress, RunError,
};
