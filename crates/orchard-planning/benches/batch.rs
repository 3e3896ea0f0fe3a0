//! Throughput of the batch evaluation (`orchard_planning::batch`): candidate evaluations per
//! second on the built-in hand, for the Table 2 group a and b gestures on their objects, two
//! placements each, all threads (rayon). divan reports the time per grid of 8 cells and the
//! throughput in cells per second (`items/s`).
//!
//! Run: `cargo bench -p orchard-planning --bench batch -- --sample-count 5`.

use divan::counter::ItemsCount;
use divan::Bencher;
use orchard_model::builtin::orchard_hand;
use orchard_object::{builtin_objects, find_object};
use orchard_planning::batch::{batch_cells, BatchContext, BatchSpec, Shard};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::plan::PlanOptions;

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 5)]
fn batch_grid_of_eight_cells(bencher: Bencher) {
    let model = orchard_hand();
    let library = GestureLibrary::builtin();
    let all = builtin_objects();
    let spec = BatchSpec {
        objects: ["cherry_tomato_26", "small_citrus_38"]
            .iter()
            .map(|n| find_object(&all, n).unwrap().clone())
            .collect(),
        gestures: vec!["two_finger_pinch".into(), "three_finger_pinch".into()],
        poses: 2,
        seed: 0,
        shard: Shard::ALL,
        options: PlanOptions::default(),
    };
    let ctx = BatchContext::new(&model, &library, &spec).unwrap();
    let cells = batch_cells(&spec).unwrap();
    bencher
        .counter(ItemsCount::new(cells.len()))
        .bench_local(|| ctx.evaluate_all(&cells));
}
