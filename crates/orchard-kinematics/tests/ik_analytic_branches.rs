//! Which swing branch of the closed-form index-finger IK is the finger's own: over random
//! configurations within the built-in orchard hand's joint limits, the configuration that
//! produced the target is always among the solutions flagged `within_limits`, on the branch
//! given by the sign of `rho = a_1 + X` (module docs of `ik_analytic`) — which is `Backward`
//! for a sizeable share of in-range configurations (39 % of these samples: strongly flexed
//! fingers whose tip curls behind the swing axis), so "Forward is the physical branch" does not
//! hold in general.

use orchard_kinematics::ik_analytic::{index_finger_ik, IndexFingerGeometry, SwingBranch};
use orchard_model::builtin::orchard_hand;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn the_within_limits_solution_is_the_original_and_its_branch_follows_the_sign_of_rho() {
    let model = orchard_hand();
    let finger = model.finger_by_name("index").unwrap();
    let (g, _) = IndexFingerGeometry::from_finger(&model, finger).unwrap();
    let limits: [orchard_model::JointLimits; 4] =
        std::array::from_fn(|k| model.joints()[finger.joints[k].0].limits);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 4000;
    let (mut backward, mut several_in_limits) = (0, 0);
    for _ in 0..n {
        let theta: [f64; 4] =
            std::array::from_fn(|k| rng.random_range(limits[k].lower..=limits[k].upper));
        let target = g.tip_position(theta);
        let pitch = theta[1] + theta[2] + theta[3];
        let rep = index_finger_ik(&g, &target, pitch, Some(&limits)).unwrap();
        let [l1, l2, l3] = g.lengths;
        let x = l1 * theta[1].cos()
            + l2 * (theta[1] + theta[2]).cos()
            + l3 * (theta[1] + theta[2] + theta[3]).cos();
        let expected = if g.a1 + x > 0.0 {
            SwingBranch::Forward
        } else {
            SwingBranch::Backward
        };
        let original = rep
            .solutions
            .iter()
            .find(|s| (0..4).all(|k| (s.theta[k] - theta[k]).abs() < 1e-9))
            .unwrap_or_else(|| panic!("{theta:?} not recovered: {:?}", rep.solutions));
        assert!(original.within_limits, "{theta:?}");
        assert_eq!(original.swing, expected, "{theta:?}");
        if original.swing == SwingBranch::Backward {
            backward += 1;
        }
        if rep.solutions.iter().filter(|s| s.within_limits).count() > 1 {
            several_in_limits += 1;
        }
    }
    let share = backward as f64 / n as f64;
    println!(
        "backward swing branch: {:.1} % of {n} in-range configurations; more than one solution within the limits: {:.1} %",
        100.0 * share,
        100.0 * several_in_limits as f64 / n as f64
    );
    assert!(share > 0.05, "{share}");
}
