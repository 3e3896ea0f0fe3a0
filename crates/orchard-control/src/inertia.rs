//! The load inertia each actuator sees at its output, estimated from the model's links.
//!
//! The model carries link masses and centres of mass but no inertia tensors, so each link is a
//! point mass at its centre of mass; the fingers are taken straight (all joints at zero), where
//! the flexion inertia is largest. A revolute DOF sees `sum m d^2` over the links it carries (`d`
//! the distance of the centre of mass from its axis), a prismatic one the carried mass; an
//! actuator driving DOFs with ratios `r_k` (`q_k = r_k u + c_k`) sees `sum r_k^2 I_k` (kinetic
//! energy `1/2 sum I_k qdot_k^2`, cross terms between the driven chains neglected). For the
//! orchard hand this is well below the reflected rotor inertia `eta N^2 J_rotor`, so the crude
//! estimate hardly matters.

use nalgebra::Isometry3;
use orchard_model::{ActuatorId, HandModel, JointKind};

/// The estimated load inertia at the output of every actuator, kg m^2 (see the module docs).
pub fn link_load_inertia(model: &HandModel) -> Vec<f64> {
    // Link frames at zero joint positions (links and joints are in topological order).
    let mut frames = vec![Isometry3::identity(); model.links().len()];
    for joint in model.joints() {
        frames[joint.child.0] = frames[joint.parent.0] * joint.origin;
    }
    let dof_inertia: Vec<f64> = model
        .dofs()
        .iter()
        .map(|&jid| {
            let joint = &model.joints()[jid.0];
            let frame = frames[joint.parent.0] * joint.origin;
            let carried = model
                .links()
                .iter()
                .enumerate()
                .filter(|(i, _)| model.joint_path(orchard_model::LinkId(*i)).contains(&jid));
            match joint.kind {
                JointKind::Revolute { axis } | JointKind::Continuous { axis } => {
                    let a = frame.rotation * axis.into_inner();
                    let p = frame.translation.vector;
                    carried
                        .map(|(i, link)| {
                            let c = (frames[i] * link.center_of_mass).coords - p;
                            link.mass * (c.norm_squared() - c.dot(&a).powi(2)).max(0.0)
                        })
                        .sum()
                }
                JointKind::Prismatic { .. } => carried.map(|(_, link)| link.mass).sum(),
                JointKind::Fixed => 0.0,
            }
        })
        .collect();
    (0..model.actuator_count())
        .map(|a| {
            model
                .coupling()
                .dofs_of(ActuatorId(a))
                .map(|d| model.coupling().drives[d.0].ratio.powi(2) * dof_inertia[d.0])
                .sum()
        })
        .collect()
}
