//! Speed of the documents the front ends return: `simulate --json` of the paper's drogue
//! (simulation with its history, the engineering warnings, the summary, the finiteness check),
//! which is what `paramass.simulate` runs in Rust before its numpy conversion, next to the bare
//! library call `paramass::dynamics::simulate` (the `dynamics` bench of the `paramass` crate).
//! Run with `cargo bench -p paramass-cli --bench documents`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let case = paramass::deck::example();
    let model = case.simulation_model(case.dynamics.method).unwrap();
    c.bench_function("library simulate, paper's drogue (no history)", |b| {
        b.iter(|| paramass::dynamics::simulate(black_box(&model)).unwrap())
    });
    c.bench_function("simulate --json document, paper's drogue", |b| {
        b.iter(|| paramass_cli::commands::simulate::simulate_json(black_box(&case), None).unwrap())
    });
}

criterion_group!(group, benches);
criterion_main!(group);
