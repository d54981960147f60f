//! Cost of the modal model's sloshing modes (docs/model.md §12): the finite-element solve of
//! one fill, the table of every fill that a study builds once per tank section, and one
//! lookup in that table (what a run with a drawn fill pays).
//!
//! ```text
//! cargo bench -p slosh-core --bench modal
//! ```
//!
//! The tank is the default circle of 2.4 m, 6.6 m long, without a baffle.

use criterion::{Criterion, criterion_group, criterion_main};
use slosh_core::modal::{FillTable, ModalGeometry, solve};
use std::hint::black_box;

fn modes(c: &mut Criterion) {
    let g = ModalGeometry::new(2.4, 2.4, false, 6.6).unwrap();
    let mut group = c.benchmark_group("modal");
    group.sample_size(10);
    group.bench_function("solve one fill (0.5)", |b| {
        b.iter(|| solve(black_box(&g), black_box(0.5)).unwrap())
    });
    group.bench_function("table of every fill", |b| {
        b.iter(|| FillTable::new(black_box(g)).unwrap())
    });
    let table = FillTable::new(g).unwrap();
    group.sample_size(100);
    group.bench_function("table lookup", |b| {
        let mut fill = 0.05;
        b.iter(|| {
            fill = if fill > 0.94 { 0.05 } else { fill + 0.0137 };
            black_box(table.at(black_box(fill)).unwrap()).roll.lambda
        })
    });
    group.finish();
}

criterion_group!(benches, modes);
criterion_main!(benches);
