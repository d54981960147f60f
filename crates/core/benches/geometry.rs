//! Cost of one compartment's liquid state: the full jet (values, first and second
//! derivatives, walls) and the values alone, for each section.
//!
//! ```text
//! cargo bench -p slosh-core --bench geometry
//! ```
//!
//! Each iteration evaluates the same 64 states, spread over fills 0.05..0.95 and free-surface
//! angles up to 1.2 rad (a quarter of them with `|beta| < 0.02`, where the circle's moments
//! come from quadrature), so that every branch is paid for in proportion: divide the median
//! by 64 for one evaluation. Compartment: 2.4 m high (a circle of that diameter, an ellipse
//! 3.0 m wide, a rectangle 2.6 m wide), 4.4 m long. The medians measured are in the module
//! doc of `slosh_core::geometry`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use slosh_core::geometry::{CompartmentGeometry, SectionShape};
use std::hint::black_box;

const STATES: usize = 64;

/// `(fill index, alpha, beta)`, deterministic and spread out.
fn states() -> Vec<(usize, f64, f64)> {
    let mut seed = 0x2545_F491_4F6C_DD1D_u64;
    let mut uniform = move |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..STATES)
        .map(|i| {
            let alpha = uniform(-1.2, 1.2);
            let beta = if i % 4 == 0 {
                uniform(-0.02, 0.02)
            } else {
                uniform(-1.2, 1.2)
            };
            (i % FILLS.len(), alpha, beta)
        })
        .collect()
}

const FILLS: [f64; 8] = [0.05, 0.15, 0.3, 0.45, 0.6, 0.75, 0.85, 0.95];

fn bench(c: &mut Criterion) {
    let shapes = [
        ("circle", SectionShape::Circle { diameter: 2.4 }),
        (
            "ellipse",
            SectionShape::Ellipse {
                width: 3.0,
                height: 2.4,
            },
        ),
        (
            "rectangle",
            SectionShape::Rectangle {
                width: 2.6,
                height: 2.4,
            },
        ),
    ];
    let states = states();
    for (name, shape) in shapes {
        let tanks: Vec<CompartmentGeometry> = FILLS
            .iter()
            .map(|&f| CompartmentGeometry::new(shape, 4.4, f).unwrap())
            .collect();
        let mut group = c.benchmark_group(format!("geometry/{name}"));
        group.throughput(Throughput::Elements(STATES as u64));
        group.bench_function("liquid_jet", |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for &(i, alpha, beta) in &states {
                    let jet = tanks[i]
                        .liquid_jet(black_box(alpha), black_box(beta))
                        .unwrap();
                    acc += jet.centroid_derivatives.alpha_beta[2];
                }
                acc
            })
        });
        group.bench_function("liquid", |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for &(i, alpha, beta) in &states {
                    acc += tanks[i]
                        .liquid(black_box(alpha), black_box(beta))
                        .unwrap()
                        .centroid[2];
                }
                acc
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
