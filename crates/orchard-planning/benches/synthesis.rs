//! Speed of grasp synthesis (issue 8, section 6) on the built-in orchard hand, for the three
//! targets of the issue:
//! - `closing_*`: one closing of a gesture on an object from its preshape, with the contacts
//!   and the finger-finger / finger-palm collision check of the closed hand (target <= 200 us);
//! - `candidate_*`: one full candidate evaluation of the planner (palm placement, closing,
//!   contacts, checks, force closure, forces under the weight, the six 1.8 m/s^2 cases) at the
//!   gesture's nominal placement (target >= 1,000 per second on 2 cores, i.e. <= 2 ms each on
//!   one core);
//! - `plan_table2_group`: `plan_grasp` of one Table 2 group with the default settings (target
//!   <= 100 ms).
//!
//! Run: `cargo bench -p orchard-planning --bench synthesis -- --sample-count 10`
//! (add a filter, e.g. `-- closing`, to run one group).

use divan::{black_box, Bencher};
use orchard_geometry::{self_collisions, GeometryModel, ObjectGeometry};
use orchard_kinematics::KinematicsData;
use orchard_model::builtin::orchard_hand;
use orchard_model::HandModel;
use orchard_object::{builtin_object, Object};
use orchard_planning::closing::{close_hand, ClosingModel, ProximityOracle};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_target;
use orchard_planning::hand_object::{touch_contacts, GeometryOracle};
use orchard_planning::plan::{plan_grasp, CandidateEvaluator, PlanOptions, PlanTarget};

fn main() {
    divan::main();
}

/// Groups of Table 2 as (group, gesture, object).
const GROUPS: [(&str, &str, &str); 9] = [
    ("a", "two_finger_pinch", "cherry_tomato_26"),
    ("b", "three_finger_pinch", "small_citrus_38"),
    ("c", "four_finger_pinch", "large_citrus_61"),
    ("d", "three_finger_grasp", "large_citrus_61"),
    ("e", "four_finger_grasp", "ugly_orange_90"),
    ("f", "palm_grasp", "small_citrus_58"),
    ("g", "branch_grasp", "branch_8"),
    ("h", "three_finger_tool_grasp", "scissors"),
    ("i", "four_finger_tool_grasp", "pruning_shears"),
];

struct Setup {
    model: HandModel,
    geometry: GeometryModel,
    object: Object,
    target: PlanTarget,
}

fn setup(group: &str) -> Setup {
    let (_, gesture, object) = GROUPS
        .iter()
        .find(|g| g.0 == group)
        .copied()
        .expect("a Table 2 group");
    let model = orchard_hand();
    let geometry = GeometryModel::from_hand(&model).expect("orchard geometry");
    let library = GestureLibrary::builtin();
    let resolved = library
        .gesture(gesture)
        .expect("gesture")
        .validate_for(&model)
        .expect("gesture resolves");
    let object = builtin_object(object).expect("object");
    let target = plan_target(&resolved, &object).expect("target");
    Setup {
        model,
        geometry,
        object,
        target,
    }
}

/// Closing from the preshape at the nominal placement, then contacts and self-collisions.
#[divan::bench(args = ["a", "c", "e"])]
fn closing_on_sphere(bencher: Bencher, group: &str) {
    let s = setup(group);
    let closing_model = ClosingModel::new(&s.model).expect("closing model");
    let object_geometry = ObjectGeometry::new(s.object.shape().unwrap()).unwrap();
    let options = PlanOptions::default();
    let mut kin = KinematicsData::new(&s.model);
    bencher.bench_local(|| {
        let mut oracle = GeometryOracle::new(
            &s.geometry,
            &object_geometry,
            black_box(s.target.nominal_hand_from_object),
        );
        let closing = close_hand(
            &s.model,
            &closing_model,
            &mut kin,
            &mut oracle,
            &s.target.preshape,
            &s.target.synergy,
            &options.closing,
        )
        .expect("closing");
        oracle.update(&kin.hand_from_link);
        let contacts = touch_contacts(
            &oracle,
            &kin.hand_from_link,
            options.touch_band,
            options.merge_distance,
            &options.hand_surface,
        );
        let collisions = self_collisions(
            &s.geometry,
            oracle.data(),
            -options.closing.penetration_tolerance,
        );
        black_box((closing, contacts, collisions))
    });
}

/// One candidate evaluation at the nominal placement.
#[divan::bench(args = ["a", "c", "d", "f", "h"])]
fn candidate(bencher: Bencher, group: &str) {
    let s = setup(group);
    let options = PlanOptions::default();
    let evaluator =
        CandidateEvaluator::new(&s.model, &s.geometry, &s.target, &s.object, &options).unwrap();
    let pose = evaluator.nominal();
    bencher.bench_local(|| evaluator.evaluate(black_box(&pose)));
}

/// `plan_grasp` of one Table 2 group, default settings.
#[divan::bench(args = ["a", "b", "c", "d", "e", "f", "g", "h", "i"], sample_count = 5, sample_size = 1)]
fn plan_table2_group(bencher: Bencher, group: &str) {
    let s = setup(group);
    let options = PlanOptions::default();
    bencher.bench_local(|| {
        plan_grasp(
            &s.model,
            &s.geometry,
            black_box(&s.target),
            &s.object,
            &options,
        )
        .expect("plan")
    });
}
