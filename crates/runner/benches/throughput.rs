//! Throughput benchmarks: one plane step, whole runs, and the bound no run can beat.
//!
//! ```text
//! cargo bench -p slosh-runner --bench throughput
//! ```
//!
//! * `plane_step/{roll,pitch}`: one exact first-order-hold step of one plane (with FMA
//!   instructions, as runs take it);
//! * `run/brake_in_turn`: a whole 20 s brake-in-turn run (inputs + both planes + metrics);
//! * `run/winding_road`: a whole `paper-583m` run at a random speed profile of COV 12.49 %
//!   (profile drawn, inputs generated, both planes, metrics), dt = 5 ms, sloshing cargo;
//! * `run/winding_road_inputs`: the inputs of that run alone;
//! * `run/winding_road_simulation`: the simulation of that run alone (inputs precomputed);
//! * `bound/winding_road`: the bare two-plane recurrence `y = Phi y + G1 a + G2 da` over the
//!   same number of steps on precomputed inputs, which no full run can beat;
//! * `batch/winding_road`: 8 such runs at once in SIMD lanes, as `slosh run` computes them
//!   (`Maneuver::simulate_batch`: the inputs are simulated as they are marched); criterion's
//!   time is per 8 runs, as in every `batch/...` benchmark;
//! * `batch/{winding_road_inputs,winding_road_simulation}`: the inputs of 8 runs alone
//!   (`Maneuver::generate_batch`), and their simulation alone on inputs written out
//!   beforehand (`Simulator::run_batch`); `batch/winding_road_unfused` is the two one after
//!   the other;
//! * `batch/bound`: the bare recurrence of 8 runs in lanes on inputs already in lane order
//!   (`slosh_core::batch::recurrence_bound`), which no batched run can beat;
//! * `batch/winding_road_random_plants`: 8 runs of a random design, each with a plant of its
//!   own (fill, chassis mass) and a manoeuvre of its own (mean speed, road radii): the lanes
//!   carry their own transition matrices, inputs and breakpoints (`simulate_batch_of`; the
//!   plants and manoeuvres built beforehand, as `setup/...` measures);
//! * `batch/brake_in_turn` and `batch/brake_in_turn_random_radii`: 8 brake-in-turn runs of
//!   one radius, and of 8 radii (inputs generated one by one, simulated in lanes);
//! * `liquids/{default,bounded_roll,shallow_pitch}`: a whole 20 s brake-in-turn run (30 km/h,
//!   3.5 m/s², 100 m) of the default vehicle and tank with the default liquids (the bounded
//!   modal pendulum in roll, shallow water in pitch), and with each of them alone beside the
//!   modal model's linear pendulum in the other plane (inputs generated beforehand);
//!   `liquids/default_lanes` is 8 of the default runs in the lanes (`Simulator::run_batch`,
//!   each lane stepped by its own planes), per 8 runs;
//! * `setup/{plant,plant_modal,winding_road,brake_in_turn}`: what a run of a random design
//!   builds for itself before it is simulated: its plant (`TankerModel::new` and
//!   `Simulator::new`, the discretisation of both planes; `plant_modal` with the tank's own
//!   modes, looked up in the fill table built once per geometry) and its manoeuvre;
//! * `placement/winding_road/P`: `batch/winding_road` with the stack `P` bytes deeper. The
//!   spread of these medians is how much a batch's speed depends on where its stack frames
//!   fall, which differs from one call depth to another and from one thread to another.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Matrix4, Vector4};
use rand_chacha::ChaCha8Rng;
use slosh_core::batch::{CacheAligned, LANES, recurrence_bound};
use slosh_core::stepper::{PlaneState, PlaneStepper, Scheme, StepInput, discretise};
use slosh_core::{Cargo, Preset, Simulator, SolverSettings, TankerModel};
use slosh_core::{LiquidOverrides, SloshModel};
use slosh_sampler::{
    InputBuffers, Maneuver, ManeuverKind, ManeuverSpec, rng_from_seed, simulate_batch_of,
};
use std::hint::black_box;

fn model() -> TankerModel {
    let (vehicle, tank) = Preset::PaperTable1.params();
    TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap()
}

fn winding_road_spec(mean_speed_kmh: f64, radius_scale: f64) -> ManeuverSpec {
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.road = Some("paper-583m".into());
    spec.set_param("mean_speed_kmh", mean_speed_kmh).unwrap();
    spec.set_param("speed_cov", 0.1249).unwrap();
    spec.set_param("correlation_length", 50.0).unwrap();
    spec.set_param("radius_scale", radius_scale).unwrap();
    spec
}

fn winding_road() -> Maneuver {
    winding_road_spec(30.64, 1.0).build().unwrap()
}

fn brake_in_turn_at(radius: f64) -> Maneuver {
    let mut spec = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    spec.set_param("radius", radius).unwrap();
    spec.build().unwrap()
}

fn brake_in_turn() -> Maneuver {
    brake_in_turn_at(50.0)
}

/// The paper's tanker at `fill`, with its chassis mass scaled by `mass`; with the tank's own
/// sloshing modes if `modal`.
fn plant(fill: f64, mass: f64, modal: bool) -> Simulator {
    let (mut vehicle, mut tank) = Preset::PaperTable1.params();
    tank.fill = fill;
    vehicle.chassis_mass *= mass;
    if modal {
        tank.slosh_model = SloshModel::Modal;
        tank.overrides = LiquidOverrides::default();
    }
    let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    Simulator::new(&model, SolverSettings::default()).unwrap()
}

/// One step as runs take it: with FMA instructions where the CPU has them (the step's
/// `mul_add`s are calls to the C library's `fma` in code built for baseline x86-64).
fn step(stepper: &PlaneStepper, state: &mut PlaneState, input: &StepInput<'_>) {
    slosh_core::dispatch::fused(
        #[inline(always)]
        || stepper.advance(state, input),
    )
}

fn plane_step(c: &mut Criterion) {
    let m = model();
    let mut g = c.benchmark_group("plane_step");
    for (name, params) in [("roll", &m.roll), ("pitch", &m.pitch)] {
        let stepper = PlaneStepper::new(params, Cargo::Sloshing, Scheme::ExactFoh, 0.005, 1e-3);
        let mut state = PlaneState::at(Vector4::zeros());
        let input = StepInput {
            t0: 0.0,
            start: 0.3,
            end: 0.31,
            interior: &[],
        };
        g.bench_function(name, |b| {
            b.iter(|| step(&stepper, black_box(&mut state), black_box(&input)))
        });
    }
    g.finish();
}

fn runs(c: &mut Criterion) {
    let m = model();
    let sim = Simulator::new(&m, SolverSettings::default()).unwrap();
    let mut g = c.benchmark_group("run");
    let mut buffers = InputBuffers::default();
    for (name, maneuver) in [
        ("brake_in_turn", brake_in_turn()),
        ("winding_road", winding_road()),
    ] {
        let mut seed = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                seed += 1;
                let mut rng = rng_from_seed(seed);
                maneuver.generate(0.005, &mut rng, &mut buffers).unwrap();
                black_box(sim.run(&buffers.excitation(), &mut ()).unwrap())
            })
        });
    }
    let road = winding_road();
    road.generate(0.005, &mut rng_from_seed(1), &mut buffers)
        .unwrap();
    g.bench_function("winding_road_simulation", |b| {
        b.iter(|| black_box(sim.run(&buffers.excitation(), &mut ()).unwrap()))
    });
    let mut seed = 0u64;
    g.bench_function("winding_road_inputs", |b| {
        b.iter(|| {
            seed += 1;
            let mut rng = rng_from_seed(seed);
            black_box(road.generate(0.005, &mut rng, &mut buffers).unwrap())
        })
    });
    g.finish();
}

/// The bare recurrence of both planes on precomputed inputs.
fn bound(c: &mut Criterion) {
    let m = model();
    let (roll, pitch) = m.linear_planes();
    let d = |p: &slosh_core::plane::LinearPlane| -> (Matrix4<f64>, Vector4<f64>, Vector4<f64>) {
        discretise(&p.a, &p.b, 0.005)
    };
    let (pr, g1r, g2r) = d(&roll);
    let (pp, g1p, g2p) = d(&pitch);
    let mut buffers = InputBuffers::default();
    winding_road()
        .generate(0.005, &mut rng_from_seed(1), &mut buffers)
        .unwrap();
    let (ar, ap) = (buffers.a_roll.clone(), buffers.a_pitch.clone());
    let mut g = c.benchmark_group("bound");
    g.bench_function("winding_road", |b| {
        b.iter(|| {
            let (mut yr, mut yp) = (Vector4::zeros(), Vector4::zeros());
            for n in 0..ar.len() - 1 {
                yr = pr * yr + g1r * ar[n] + g2r * (ar[n + 1] - ar[n]);
                yp = pp * yp + g1p * ap[n] + g2p * (ap[n + 1] - ap[n]);
            }
            black_box((yr, yp))
        })
    });
    g.finish();
    eprintln!("winding-road run: {} samples", ar.len());
}

/// The generators of a batch's runs: seeds `seed + 1..=seed + LANES`, `seed` advanced past
/// them (each batch of a benchmark draws new profiles).
fn next_lane_rngs(seed: &mut u64) -> Vec<ChaCha8Rng> {
    (0..LANES)
        .map(|_| {
            *seed += 1;
            rng_from_seed(*seed)
        })
        .collect()
}

/// Runs of the winding-road case in batches of `LANES`, in the `batch` and `placement`
/// groups; criterion's time is per batch, its throughput line per run.
fn batches(c: &mut Criterion) {
    let m = model();
    let sim = Simulator::new(&m, SolverSettings::default()).unwrap();
    let road = winding_road();
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(LANES as u64));
    let mut buffers: Vec<InputBuffers> = (0..LANES).map(|_| InputBuffers::default()).collect();
    let mut seed = 0u64;
    g.bench_function("winding_road", |b| {
        b.iter(|| {
            let mut rngs = next_lane_rngs(&mut seed);
            black_box(road.simulate_batch(&sim, &mut rngs, &mut buffers))
        })
    });
    g.bench_function("winding_road_unfused", |b| {
        b.iter(|| {
            let mut rngs = next_lane_rngs(&mut seed);
            road.generate_batch(0.005, &mut rngs, &mut buffers);
            let excitations: Vec<_> = buffers.iter().map(InputBuffers::excitation).collect();
            black_box(sim.run_batch(&excitations))
        })
    });
    g.bench_function("winding_road_inputs", |b| {
        b.iter(|| {
            let mut rngs = next_lane_rngs(&mut seed);
            black_box(road.generate_batch(0.005, &mut rngs, &mut buffers))
        })
    });
    for (k, buf) in buffers.iter_mut().enumerate() {
        road.generate(0.005, &mut rng_from_seed(k as u64 + 1), buf)
            .unwrap();
    }
    g.bench_function("winding_road_simulation", |b| {
        b.iter(|| {
            let excitations: Vec<_> = buffers.iter().map(InputBuffers::excitation).collect();
            black_box(sim.run_batch(&excitations))
        })
    });
    // The bound of a batch: the bare recurrence of 8 runs on inputs already in lane order,
    // each row on a cache line of its own, as the batched runs have them.
    let n = buffers.iter().map(InputBuffers::len).min().unwrap();
    let rows = |channel: fn(&InputBuffers) -> &[f64]| -> Vec<CacheAligned<[f64; LANES]>> {
        (0..n)
            .map(|i| CacheAligned(std::array::from_fn(|l| channel(&buffers[l])[i])))
            .collect()
    };
    let (roll, pitch) = (rows(|b| &b.a_roll), rows(|b| &b.a_pitch));
    let (roll, pitch) = (CacheAligned::rows(&roll), CacheAligned::rows(&pitch));
    g.bench_function("bound", |b| {
        b.iter(|| black_box(recurrence_bound(&sim, black_box(roll), black_box(pitch))))
    });
    g.finish();

    // `batch/winding_road` at several placements of its stack frames: offsets that cover
    // every 16-byte position in a cache line and several in a 4 KiB page.
    let mut g = c.benchmark_group("placement");
    g.throughput(Throughput::Elements(LANES as u64));
    g.sample_size(30);
    g.warm_up_time(std::time::Duration::from_secs(1));
    g.measurement_time(std::time::Duration::from_secs(3));
    macro_rules! at {
        ($($pad:literal),*) => {$(
            g.bench_function(BenchmarkId::new("winding_road", $pad), |b| {
                b.iter(|| {
                    let mut rngs = next_lane_rngs(&mut seed);
                    placed::<$pad, _>(&mut || {
                        black_box(road.simulate_batch(&sim, &mut rngs, &mut buffers))
                    })
                })
            });
        )*};
    }
    at!(0, 16, 32, 48, 528, 1040, 2080, 3120);
    g.finish();
}

/// Batches whose runs each have their own plant or manoeuvre, as a random design's do.
fn random_batches(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(LANES as u64));
    let mut buffers: Vec<InputBuffers> = (0..LANES).map(|_| InputBuffers::default()).collect();
    // Fill 0.3-0.8, chassis mass +-10 %, radii scaled 0.8-1.25 (which keeps the road's
    // length), and mean speeds 0.01 km/h apart: `slosh run` batches a random design's runs
    // of similar lengths together, and 8 neighbours among a part's 4096 runs drawn over
    // 25-35 km/h lie about that close.
    let u = |l: usize, k: f64| ((l as f64 + 0.5) * k).fract();
    let sims: Vec<Simulator> = (0..LANES)
        .map(|l| plant(0.3 + 0.5 * u(l, 0.618), 0.9 + 0.2 * u(l, 0.414), false))
        .collect();
    let roads: Vec<Maneuver> = (0..LANES)
        .map(|l| {
            winding_road_spec(30.64 + 0.01 * l as f64, 0.8 + 0.45 * u(l, 0.236))
                .build()
                .unwrap()
        })
        .collect();
    let lanes: Vec<(&Maneuver, &Simulator)> = roads.iter().zip(&sims).collect();
    let mut seed = 0u64;
    g.bench_function("winding_road_random_plants", |b| {
        b.iter(|| {
            let mut rngs = next_lane_rngs(&mut seed);
            black_box(simulate_batch_of(&lanes, &mut rngs, &mut buffers))
        })
    });
    let sim = Simulator::new(&model(), SolverSettings::default()).unwrap();
    let brake = brake_in_turn();
    g.bench_function("brake_in_turn", |b| {
        b.iter(|| {
            let mut rngs = next_lane_rngs(&mut seed);
            black_box(brake.simulate_batch(&sim, &mut rngs, &mut buffers))
        })
    });
    let radii: Vec<Maneuver> = (0..LANES)
        .map(|l| brake_in_turn_at(30.0 + 270.0 * u(l, 0.618)))
        .collect();
    let lanes: Vec<(&Maneuver, &Simulator)> = radii.iter().map(|m| (m, &sim)).collect();
    g.bench_function("brake_in_turn_random_radii", |b| {
        b.iter(|| {
            let mut rngs = next_lane_rngs(&mut seed);
            black_box(simulate_batch_of(&lanes, &mut rngs, &mut buffers))
        })
    });
    g.finish();
}

/// What a run of a random design builds for itself before it is simulated.
fn setup(c: &mut Criterion) {
    let mut g = c.benchmark_group("setup");
    let mut fill = 0.3;
    let mut next_fill = || {
        fill = if fill > 0.8 { 0.3 } else { fill + 0.0137 };
        fill
    };
    g.bench_function("plant", |b| {
        b.iter(|| black_box(plant(next_fill(), 1.0, false)))
    });
    // The fill table of the modal geometry is built once (outside the measurement).
    black_box(plant(0.5, 1.0, true));
    g.bench_function("plant_modal", |b| {
        b.iter(|| black_box(plant(next_fill(), 1.0, true)))
    });
    let mut speed = 25.0;
    g.bench_function("winding_road", |b| {
        b.iter(|| {
            speed = if speed > 35.0 { 25.0 } else { speed + 0.37 };
            black_box(winding_road_spec(speed, 1.0).build().unwrap())
        })
    });
    let mut radius = 30.0;
    g.bench_function("brake_in_turn", |b| {
        b.iter(|| {
            radius = if radius > 300.0 { 30.0 } else { radius + 7.3 };
            black_box(brake_in_turn_at(radius))
        })
    });
    g.finish();
}

/// Whole brake-in-turn runs with the liquids of docs/model.md §17.
fn liquids(c: &mut Criterion) {
    use slosh_core::coupled::{Liquids, PlaneLiquid};
    let (vehicle, mut tank) = Preset::Default.params();
    tank.slosh_model = SloshModel::Modal;
    let m = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    let mut spec = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    for (k, v) in [
        ("initial_speed_kmh", 30.0),
        ("deceleration", 3.5),
        ("radius", 100.0),
        ("duration", 20.0),
    ] {
        spec.set_param(k, v).unwrap();
    }
    let maneuver = spec.build().unwrap();
    let mut buffers = InputBuffers::default();
    maneuver
        .generate(0.005, &mut rng_from_seed(1), &mut buffers)
        .unwrap();
    let mut g = c.benchmark_group("liquids");
    for (name, liquids) in [
        ("default", Liquids::CHOSEN),
        (
            "bounded_roll",
            Liquids {
                roll: PlaneLiquid::BoundedPendulum,
                pitch: PlaneLiquid::Pendulum,
            },
        ),
        (
            "shallow_pitch",
            Liquids {
                roll: PlaneLiquid::Pendulum,
                pitch: PlaneLiquid::ShallowWater,
            },
        ),
    ] {
        let settings = SolverSettings {
            liquids,
            ..SolverSettings::default()
        };
        let sim = Simulator::new(&m, settings).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| black_box(sim.run(&buffers.excitation(), &mut ()).unwrap()))
        });
        if name == "default" {
            // The same run 8 times in the lanes (lane by lane: their planes have no exact
            // step), per 8 runs.
            let excitations = vec![buffers.excitation(); slosh_core::batch::LANES];
            g.bench_function("default_lanes", |b| {
                b.iter(|| black_box(sim.run_batch(&excitations)))
            });
        }
    }
    g.finish();
}

/// Calls `f` with the stack `PAD` bytes (rounded up to 16) deeper than with `PAD = 0`.
#[inline(never)]
fn placed<const PAD: usize, R>(f: &mut dyn FnMut() -> R) -> R {
    let pad = [0u8; PAD];
    black_box(&pad);
    f()
}

criterion_group!(
    benches,
    plane_step,
    runs,
    bound,
    batches,
    random_batches,
    liquids,
    setup
);
criterion_main!(benches);
