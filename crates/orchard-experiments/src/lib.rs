//! The paper's experiments (section 5) in simulation, on top of grasp synthesis
//! (`orchard-planning`), the compliant grip (`orchard_grasp::compliant_grip`) and joint
//! control (`orchard-control`).
//!
//! - [`stability`]: a held grasp ([`stability::HeldGrasp`]), its 60 s static hold with the
//!   control loop ([`stability::static_hold`]) and the 1.8 m/s² dynamic test
//!   ([`stability::dynamic`]);
//! - [`trials`]: perturbed trials of one grasp and the success rate of eq. (38);
//! - [`table2`]: the nine Table 2 groups with their trials, side by side with the paper.
//!
//! SI units throughout (m, N, N m, rad, A, s); frames: H the hand frame, O the object frame,
//! W the world frame of the dynamic test.

pub mod stability;
pub mod table2;
pub mod trials;
