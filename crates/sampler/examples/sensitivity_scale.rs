//! Time and memory of a large Sobol' analysis, for the record in the sampler's docs:
//! D = 5 factors, N base points per scramble, R scrambles, B bootstrap resamples. The outputs
//! are computed on the fly from each run's index and streamed into the estimator, so the
//! peak memory is the estimator's own.
//!
//! ```text
//! cargo run --release -p slosh-sampler --example sensitivity_scale -- 65536 16 100
//! /usr/bin/time -v target/release/examples/sensitivity_scale 65536 16 100   # peak RSS
//! ```

use std::f64::consts::PI;
use std::time::Instant;

use slosh_sampler::Distribution;
use slosh_sampler::analysis::sensitivity::{
    SaltelliDesign, SaltelliSpec, SobolOptions, sobol_analyze,
};

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("arguments: N R B (whole numbers)"))
        .collect();
    let (n, r, b) = match args[..] {
        [n, r, b] => (n, r, b as usize),
        _ => (1 << 14, 1, 1000),
    };
    let factors = (0..5)
        .map(|i| (format!("x{i}"), Distribution::Uniform { lo: -PI, hi: PI }))
        .collect();
    let mut spec = SaltelliSpec::new(factors, n);
    spec.scrambles = r;
    let design = SaltelliDesign::new(&spec, 1, &|_| true).unwrap();
    let model = |x: &[f64]| x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin();
    let options = SobolOptions {
        resamples: b,
        ..SobolOptions::default()
    };
    let start = Instant::now();
    let rows = (0..design.n_runs()).map(|run| {
        let p = design.point(run);
        (p.place, model(&p.factors))
    });
    let si = sobol_analyze(&design.layout(), rows, &options).unwrap();
    println!(
        "D = 5, N = {n}, R = {r}, runs = {}, resamples = {b}: {:.2} s (design, model and \
         analysis)",
        design.n_runs(),
        start.elapsed().as_secs_f64()
    );
    for i in 0..5 {
        println!(
            "x{i}: S1 = {:.4} +- {:.4}, ST = {:.4} +- {:.4}",
            si.s1[i].value, si.s1[i].conf, si.st[i].value, si.st[i].conf
        );
    }
}
