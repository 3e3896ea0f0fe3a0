//! The paper's experiments in simulation (section 5) and the report that is the program's
//! main job.
//!
//! - [`table3`]: Table 3 and Figure 16, the navel orange under four gestures, forces per site
//!   against the measured ones ([`spearman`]: rank correlation with ties);
//! - [`range`]: the graspable range of citrus spheres;
//! - [`control`]: step responses and a gesture's motor currents;
//! - [`run`]: [`run::run_experiments`], everything in one report; [`report`] renders it
//!   (Markdown, self-contained HTML, figures).
//!
//! Units SI throughout (m, kg, N, rad, s, A); renderers alone use mm.

pub mod control;
pub mod range;
pub mod report;
pub mod run;
pub mod spearman;
pub mod table3;

pub use run::{
    run_experiments, ExperimentOptions, ExperimentsReport, NoProgress, Progress, RunError,
};
