//! Fingertip workspace sampling throughput on the built-in orchard hand.
//!
//! `cargo bench -p orchard-kinematics --bench workspace -- --sample-count 10`; divan reports
//! items/s = fingertip samples per second (all cores, rayon).

use divan::counter::ItemsCount;
use divan::Bencher;
use orchard_kinematics::workspace::{
    sample_workspaces, Sampling, WorkspaceOptions, Workspaces, DEFAULT_RESOLUTION_M,
};

fn main() {
    divan::main();
}

const SAMPLES_PER_FINGER: u64 = 250_000;

fn options() -> WorkspaceOptions {
    WorkspaceOptions {
        sampling: Sampling::Halton {
            samples_per_finger: SAMPLES_PER_FINGER,
        },
        fingers: None,
    }
}

#[divan::bench(sample_count = 10)]
fn workspace_sampling(bencher: Bencher) {
    let model = orchard_model::builtin::orchard_hand();
    let opts = options();
    let n = SAMPLES_PER_FINGER * model.fingers().len() as u64;
    bencher
        .counter(ItemsCount::new(n))
        .bench(|| sample_workspaces(&model, &opts, &|_| {}).unwrap());
}

#[divan::bench(sample_count = 10)]
fn workspace_volumes_2mm(bencher: Bencher) {
    let model = orchard_model::builtin::orchard_hand();
    let ws: Workspaces = sample_workspaces(&model, &options(), &|_| {}).unwrap();
    bencher
        .counter(ItemsCount::new(ws.sample_count()))
        .bench(|| ws.volumes(DEFAULT_RESOLUTION_M).unwrap());
}
