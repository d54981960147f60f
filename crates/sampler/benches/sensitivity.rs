//! Cost of the Sobol' and Morris estimators alone (the runs' outputs are computed once,
//! outside the timed loop): D = 5 factors, N = 2^14 base points, 1000 bootstrap resamples.
//!
//! `cargo bench -p slosh-sampler --bench sensitivity`

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use slosh_sampler::Distribution;
use slosh_sampler::analysis::morris::{MorrisDesign, MorrisOptions, MorrisSpec, morris_analyze};
use slosh_sampler::analysis::sensitivity::{
    SaltelliDesign, SaltelliSpec, SobolOptions, sobol_analyze,
};

fn factors(d: usize) -> Vec<(String, Distribution)> {
    (0..d)
        .map(|i| (format!("x{i}"), Distribution::Uniform { lo: -PI, hi: PI }))
        .collect()
}

fn model(x: &[f64]) -> f64 {
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin() + 0.3 * x[3] * x[4]
}

fn sobol(c: &mut Criterion) {
    let mut group = c.benchmark_group("sobol_analyze");
    group.sample_size(10);
    for second_order in [false, true] {
        let mut spec = SaltelliSpec::new(factors(5), 1 << 14);
        spec.second_order = second_order;
        let design = SaltelliDesign::new(&spec, 1, &|_| true).unwrap();
        let rows: Vec<_> = (0..design.n_runs())
            .map(|run| {
                let p = design.point(run);
                (p.place, model(&p.factors))
            })
            .collect();
        let options = SobolOptions {
            resamples: 1000,
            ..SobolOptions::default()
        };
        let name = if second_order {
            "d5_n2^14_b1000_second_order"
        } else {
            "d5_n2^14_b1000"
        };
        group.bench_function(name, |b| {
            b.iter(|| sobol_analyze(&design.layout(), rows.iter().copied(), &options).unwrap())
        });
    }
    group.finish();
}

fn morris(c: &mut Criterion) {
    let design = MorrisDesign::new(&MorrisSpec::new(factors(5), 1000), 1, &|_| true).unwrap();
    let rows: Vec<_> = (0..design.n_runs())
        .map(|run| {
            let p = design.point(run);
            (p.place, model(&p.factors))
        })
        .collect();
    c.bench_function("morris_analyze/d5_r1000_b1000", |b| {
        b.iter(|| {
            morris_analyze(
                black_box(&design),
                rows.iter().copied(),
                &MorrisOptions::default(),
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, sobol, morris);
criterion_main!(benches);
