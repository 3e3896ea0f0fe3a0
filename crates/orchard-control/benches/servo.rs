//! Joint-control simulation timings: `cargo bench -p orchard-control --bench servo`.
//!
//! The static-stability test simulates a 60 s hold of the whole hand per trial: 60 000 control
//! steps of 14 actuators, 10 sub-steps each (8.4 million motor sub-steps), with sensor noise
//! and a constant load, once without recording and once recording every 10th step.

use divan::{black_box, Bencher};
use orchard_control::{ControlParams, HandServo};
use orchard_model::ActuatorVector;

fn main() {
    divan::main();
}

fn setup() -> (HandServo, ActuatorVector, ActuatorVector) {
    let model = orchard_model::orchard_hand();
    let servo = HandServo::new(&model, &ControlParams::builtin(), 1).unwrap();
    let hold = ActuatorVector::from_vec(
        model
            .actuators()
            .iter()
            .map(|a| 0.5 * (a.limits.lower + a.limits.upper))
            .collect(),
    );
    let load = ActuatorVector::from_vec(vec![0.05; model.actuator_count()]);
    (servo, hold, load)
}

#[divan::bench(sample_count = 5)]
fn hold_60_s_14_actuators(bencher: Bencher) {
    let (servo, hold, load) = setup();
    bencher
        .with_inputs(|| servo.clone())
        .bench_local_values(|mut s| {
            s.reset(&hold).unwrap();
            for _ in 0..60_000 {
                s.step(&hold, &load, &load);
            }
            black_box(s.currents())
        });
}

#[divan::bench(sample_count = 5)]
fn hold_60_s_14_actuators_recorded_every_10_steps(bencher: Bencher) {
    let (servo, hold, load) = setup();
    bencher
        .with_inputs(|| servo.clone())
        .bench_local_values(|mut s| {
            s.reset(&hold).unwrap();
            let trace = s
                .simulate(60_000, 10, |_, _, inp| {
                    inp.reference.clone_from(&hold);
                    inp.feedforward_torque.clone_from(&load);
                    inp.load_torque.clone_from(&load);
                })
                .unwrap();
            black_box(trace.len())
        });
}
