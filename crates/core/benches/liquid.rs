//! Cost of the liquid candidates in a tank moved as prescribed: one 20 s response to a
//! brake-and-turn step (`a_p = 3.5`, `a_r = 2` m/s^2), sampled every 5 ms.
//!
//! ```text
//! cargo bench -p slosh-core --bench liquid
//! ```
//!
//! The pendulum models (the vehicle's planes with the chassis held, one per plane) integrate
//! with RK4 in sub-steps of 5 ms here (the vehicle's step), so a run is 2 x 4000 steps of 4
//! stages and 4001 samples of the loads (the planes built once, outside the timing). The flat surface takes
//! the same steps, each stage a full geometry jet. The surge model's cost is
//! its cells times its CFL-limited steps (some 0.4 ms under the roof), whatever the sampling.
//! The shallow-water pitch liquid runs one compartment (the CFD suite's half-full 6.6 m box
//! 1 m wide, and the project's round compartment, 2.2 m of a 2.4 m circle, half full) on
//! its 32 cells in fixed 5 ms steps, sub-stepped only where its slot needs it; the
//! `_<cells>c_<step>ms` entries run it coarser (24 or 16 cells, 5 or 10 ms steps: the loads
//! every step), for the cost of each setting.
//! The medians measured are in docs/validation.md.

use criterion::{Criterion, criterion_group, criterion_main};
use slosh_core::coupled::held::{held_pendulums, respond_held};
use slosh_core::geometry::SectionShape;
use slosh_core::liquid::Loads;
use slosh_core::liquid::motion::{Motion, MotionRow};
use slosh_core::liquid::shallow::{CELLS, PitchInputs, Shallow};
use slosh_core::liquid::surge::Surge;
use slosh_core::liquid::tank::TankLiquids;
use slosh_core::{SloshModel, TankParams};
use std::hint::black_box;

fn motion(a_r: f64) -> Motion {
    Motion::new(vec![
        MotionRow {
            t: 0.0,
            a_p: 0.0,
            a_r: 0.0,
        },
        MotionRow {
            t: 0.0,
            a_p: 3.5,
            a_r,
        },
        MotionRow {
            t: 20.0,
            a_p: 3.5,
            a_r,
        },
    ])
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("liquid_20s");
    g.sample_size(20);
    let circle = TankParams {
        section: SectionShape::Circle { diameter: 2.4 },
        length: 6.6,
        fill: 0.5,
        ..TankParams::default()
    };
    let m = motion(2.0);
    let (vehicle, _) = slosh_core::Preset::Default.params();
    for (name, model) in [
        ("modal_pendulum", SloshModel::Modal),
        ("paper_pendulum", SloshModel::Paper),
    ] {
        let [roll, pitch] = held_pendulums(&circle, &vehicle, model, 0.5, 0.005, 0.005).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box((
                    respond_held(&roll, black_box(&m), true, 0.005),
                    respond_held(&pitch, black_box(&m), false, 0.005),
                ))
            })
        });
    }
    let liquids = TankLiquids::new(&circle, 9.81, 0.5).unwrap();
    g.bench_function("flat_surface", |b| {
        b.iter(|| black_box(liquids.respond(black_box(&m), 0.005, 0.005)))
    });
    let pitch = motion(0.0);
    let surge = Surge::new(6.6, 2.4, 2.4, 0.5, 1000.0, 9.81, 264).unwrap();
    g.bench_function("surge_264_cells", |b| {
        b.iter(|| black_box(surge.respond(black_box(&pitch), 0.005).unwrap()))
    });
    for (name, shape, length) in [
        (
            "shallow_box_6p6m",
            SectionShape::Rectangle {
                width: 1.0,
                height: 2.4,
            },
            6.6,
        ),
        (
            "shallow_circle_2p2m",
            SectionShape::Circle { diameter: 2.4 },
            2.2,
        ),
    ] {
        let liquid = Shallow::new(shape, length, 0.5, 1000.0, 9.81, CELLS).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| black_box(liquid.respond(black_box(&pitch), 9.81, 0.005).unwrap()))
        });
        for (cells, step) in [(24, 5), (16, 5), (32, 10), (24, 10), (16, 10)] {
            let liquid = Shallow::new(shape, length, 0.5, 1000.0, 9.81, cells).unwrap();
            let h = step as f64 * 1e-3;
            g.bench_function(format!("{name}_{cells}c_{step}ms"), |b| {
                b.iter(|| black_box(stepped(&liquid, black_box(&pitch), 9.81, h)))
            });
        }
    }
    g.finish();
}

/// The shallow-water liquid's loads under `motion` in steps of `h` (as `Shallow::respond`,
/// whose steps are at most the default's).
fn stepped(liquid: &Shallow, motion: &Motion, gravity: f64, h: f64) -> Vec<Loads> {
    let mut liquid = liquid.clone();
    let steps = (motion.duration() / h).round() as usize;
    let mut loads = Vec::with_capacity(steps + 2);
    loads.push(liquid.loads());
    for k in 0..=steps {
        let t = k as f64 * h;
        let (a_p, _) = motion.at((t + 0.5 * h).min(motion.duration()), true);
        liquid.step(PitchInputs::level(a_p, gravity), h);
        loads.push(liquid.loads());
    }
    loads
}

criterion_group!(benches, bench);
criterion_main!(benches);
