//! `Simulator::run_batch` gives every run exactly (to the bit) the metrics and errors of
//! `Simulator::run`: runs of different lengths, breakpoints (jumps and kinks) in some lanes
//! and not others, split and unsplit kinks, every scheme, both cargoes, wheel lifts and
//! diverging runs, axle unloading, and groups that do not fill the lanes.

use slosh_core::batch::{LANES, lanes_compatible, run_batch_of};
use slosh_core::coupled::{Liquids, PlaneLiquid};
use slosh_core::{
    Breakpoint, Cargo, Channel, Excitation, History, LiquidOverrides, Preset, Scheme, Simulator,
    SloshModel, SolverSettings, TankerModel,
};

const DT: f64 = 0.005;

/// A run's inputs, owned.
struct Inputs {
    roll: Vec<f64>,
    pitch: Vec<f64>,
    roll_bps: Vec<Breakpoint>,
    pitch_bps: Vec<Breakpoint>,
}

impl Inputs {
    fn excitation(&self) -> Excitation<'_> {
        Excitation {
            dt: DT,
            roll: Channel {
                samples: &self.roll,
                breakpoints: &self.roll_bps,
            },
            pitch: Channel {
                samples: &self.pitch,
                breakpoints: &self.pitch_bps,
            },
        }
    }
}

/// Run `k` of a varied set: smooth sinusoids of different lengths and amplitudes, some with
/// a jump (braking onset, off the sample grid, or on a sample), some with kinks, one on a
/// sample, and every `severe`-th one strong enough to lift a wheel.
fn inputs(k: usize, gain: f64) -> Inputs {
    let n = 1500 + 37 * (k % 11) + 5 * k;
    let amp = gain * (1.0 + 0.35 * (k % 5) as f64);
    let w = 1.0 + 0.13 * (k % 7) as f64;
    let roll: Vec<f64> = (0..n)
        .map(|i| amp * (w * i as f64 * DT).sin().powi(2))
        .collect();
    let mut pitch: Vec<f64> = (0..n)
        .map(|i| 0.3 * amp * (0.7 * w * i as f64 * DT).cos())
        .collect();
    let mut roll_bps = Vec::new();
    let mut pitch_bps = Vec::new();
    if k.is_multiple_of(3) {
        // A braking onset between samples: a jump of the deceleration.
        let t = (200 + 13 * k) as f64 * DT + 0.37 * DT;
        let first = (t / DT).ceil() as usize;
        for v in &mut pitch[first..] {
            *v += 2.5;
        }
        let base = 0.3 * amp * (0.7 * w * t).cos();
        pitch_bps.push(Breakpoint {
            t,
            before: base,
            after: base + 2.5,
        });
    }
    if k % 4 == 2 {
        // A jump on a sample, which holds the value after it: the step that ends there
        // takes the value before it from the breakpoint.
        let first = 1400 + k;
        let base = pitch[first];
        for v in &mut pitch[first..] {
            *v += 1.5;
        }
        pitch_bps.push(Breakpoint {
            t: first as f64 * DT,
            before: base,
            after: base + 1.5,
        });
    }
    if k % 2 == 1 {
        // Kinks: one between samples, one on a sample.
        for t in [(300 + 7 * k) as f64 * DT + 0.61 * DT, (900 + k) as f64 * DT] {
            let v = amp * (w * t).sin().powi(2);
            roll_bps.push(Breakpoint {
                t,
                before: v,
                after: v,
            });
        }
    }
    Inputs {
        roll,
        pitch,
        roll_bps,
        pitch_bps,
    }
}

fn simulator(cargo: Cargo, scheme: Scheme, split_kinks: bool) -> Simulator {
    let (vehicle, tank) = Preset::PaperTable1.params();
    let model = TankerModel::new(&vehicle, &tank, cargo).unwrap();
    Simulator::new(
        &model,
        SolverSettings {
            scheme,
            split_kinks,
            ..SolverSettings::default()
        },
    )
    .unwrap()
}

/// Batches of `count` runs equal single runs, field by field and bit by bit.
fn assert_batch_equals_single(sim: &Simulator, count: usize, gain: f64) {
    let all: Vec<Inputs> = (0..count).map(|k| inputs(k, gain)).collect();
    let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
    let batch = sim.run_batch(&excitations);
    assert_eq!(batch.len(), count);
    for (k, (exc, got)) in excitations.iter().zip(&batch).enumerate() {
        let want = sim.run(exc, &mut ());
        // `RunMetrics` compares its floats with `==`; compare bits so that a NaN or a
        // signed zero could not slip through.
        assert_eq!(
            format!("{got:?}"),
            format!("{want:?}"),
            "run {k} of {count} ({:?})",
            sim.settings()
        );
        if let (Ok(g), Ok(w)) = (got, &want) {
            for (a, b) in [
                (g.lltr_max, w.lltr_max),
                (g.lltr_front_mean, w.lltr_front_mean),
                (g.lltr_rear_mean, w.lltr_rear_mean),
                (g.lltr_mean, w.lltr_mean),
                (g.slosh_angle_roll_max, w.slosh_angle_roll_max),
                (g.slosh_angle_pitch_max, w.slosh_angle_pitch_max),
                (g.axle_load_min_front, w.axle_load_min_front),
                (g.axle_load_min_rear, w.axle_load_min_rear),
            ] {
                assert_eq!(a.to_bits(), b.to_bits(), "run {k}");
            }
        }
    }
}

#[test]
fn batched_runs_equal_single_runs_for_every_scheme_and_cargo() {
    for cargo in [Cargo::Sloshing, Cargo::Rigid] {
        for scheme in [
            Scheme::ExactFoh,
            Scheme::ExactZoh,
            Scheme::PaperLagged,
            Scheme::Rk4,
        ] {
            for split_kinks in [false, true] {
                let sim = simulator(cargo, scheme, split_kinks);
                assert_batch_equals_single(&sim, 2 * LANES + 3, 1.0);
            }
        }
    }
}

/// Runs `excitations[k]` with `sims[k]` in lanes ([`run_batch_of`]) and asserts that each
/// gets its single run's metrics or error, bit for bit. Returns how many single runs lift a
/// wheel and how many fail.
fn assert_own_plants_equal_single(
    sims: &[Simulator],
    excitations: &[Excitation<'_>],
    context: &str,
) -> (usize, usize) {
    let plants: Vec<&Simulator> = sims.iter().collect();
    let batch = run_batch_of(&plants, excitations);
    let (mut lifted, mut failed) = (0, 0);
    for (k, ((sim, exc), got)) in sims.iter().zip(excitations).zip(&batch).enumerate() {
        let want = sim.run(exc, &mut ());
        lifted += usize::from(want.as_ref().is_ok_and(|m| m.wheel_lift.is_some()));
        failed += usize::from(want.is_err());
        assert_eq!(
            format!("{got:?}"),
            format!("{want:?}"),
            "run {k}, {context}"
        );
        if let (Ok(g), Ok(w)) = (got, &want) {
            for (a, b) in [
                (g.lltr_mean, w.lltr_mean),
                (g.lltr_front_mean, w.lltr_front_mean),
                (g.slosh_angle_roll_max, w.slosh_angle_roll_max),
                (g.slosh_angle_pitch_max, w.slosh_angle_pitch_max),
                (g.axle_load_min_front, w.axle_load_min_front),
            ] {
                assert_eq!(a.to_bits(), b.to_bits(), "run {k}, {context}");
            }
        }
    }
    (lifted, failed)
}

/// Run `k` of a random design's batch: a plant of its own (fill, slosh model, cargo, chassis
/// mass and roll stiffness all differ from run to run).
fn own_plant(k: usize, scheme: Scheme) -> Simulator {
    let (mut vehicle, mut tank) = Preset::PaperTable1.params();
    tank.fill = 0.25 + 0.031 * k as f64;
    if k % 3 == 1 {
        // The tank's own modes, which take no overrides of the liquid.
        tank.slosh_model = SloshModel::Modal;
        tank.overrides = LiquidOverrides::default();
    }
    vehicle.chassis_mass *= 1.0 + 0.03 * (k % 4) as f64;
    vehicle.roll_stiffness *= 1.0 - 0.05 * (k % 5) as f64;
    let settings = SolverSettings {
        scheme,
        ..SolverSettings::default()
    };
    simulator_of(k, &vehicle, &tank, settings)
}

/// Run `k`'s simulator of a random design: its cargo rigid for every seventh run.
fn simulator_of(
    k: usize,
    vehicle: &slosh_core::VehicleParams,
    tank: &slosh_core::TankParams,
    settings: SolverSettings,
) -> Simulator {
    let cargo = if k % 7 == 5 {
        Cargo::Rigid
    } else {
        Cargo::Sloshing
    };
    let model = TankerModel::new(vehicle, tank, cargo).unwrap();
    Simulator::new(&model, settings).unwrap()
}

/// Lanes with a plant each (a random design's batch) give every run the metrics of its own
/// single run, bit for bit, with and without wheel lifts; simulators that cannot share lanes
/// (another scheme in the group) fall back to single runs with the same results. With the
/// lagged scheme the design's rigid cargo has an exact step and its sloshing cargo none, so
/// its lanes are stepped lane by lane.
#[test]
fn lanes_with_a_plant_each_equal_single_runs() {
    for (scheme, gain) in [
        (Scheme::ExactFoh, 1.0),
        (Scheme::ExactFoh, 3.0),
        (Scheme::PaperLagged, 1.0),
    ] {
        let count = 2 * LANES + 3;
        let sims: Vec<Simulator> = (0..count)
            .map(|k| {
                let scheme = if gain > 1.0 && k == LANES + 2 {
                    Scheme::Rk4
                } else {
                    scheme
                };
                own_plant(k, scheme)
            })
            .collect();
        let plants: Vec<&Simulator> = sims.iter().collect();
        assert!(lanes_compatible(&plants[..LANES]));
        assert_eq!(lanes_compatible(&plants[LANES..2 * LANES]), gain == 1.0);
        let all: Vec<Inputs> = (0..count).map(|k| inputs(k, gain)).collect();
        let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
        let (lifted, _) =
            assert_own_plants_equal_single(&sims, &excitations, &format!("gain {gain}"));
        if gain > 1.0 {
            assert!(
                lifted > 0 && lifted < count,
                "{lifted} of {count} runs lift a wheel"
            );
        }
    }
}

#[test]
fn batched_runs_with_wheel_lifts_equal_single_runs() {
    let sim = simulator(Cargo::Sloshing, Scheme::ExactFoh, false);
    let all: Vec<Inputs> = (0..LANES).map(|k| inputs(k, 1.8)).collect();
    let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
    let lifts = excitations
        .iter()
        .filter(|e| sim.run(e, &mut ()).unwrap().wheel_lift.is_some())
        .count();
    assert!(
        lifts > 0 && lifts < LANES,
        "the case needs some lanes with a wheel lift and some without (got {lifts})"
    );
    assert_batch_equals_single(&sim, LANES, 1.8);
}

#[test]
fn a_diverging_lane_gets_the_single_run_error_and_leaves_the_others_alone() {
    // The paper's lagged scheme diverges on this plant: its lanes are rerun alone for the error.
    let lagged = simulator(Cargo::Sloshing, Scheme::PaperLagged, false);
    assert_batch_equals_single(&lagged, 3, 1.0);
    // An exact run driven far outside the bounds diverges in its lane.
    let sim = simulator(Cargo::Sloshing, Scheme::ExactFoh, false);
    let mut all: Vec<Inputs> = (0..LANES).map(|k| inputs(k, 1.0)).collect();
    all[3].roll.iter_mut().skip(600).for_each(|v| *v = 400.0);
    let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
    let batch = sim.run_batch(&excitations);
    assert!(batch[3].is_err(), "{:?}", batch[3]);
    for (k, exc) in excitations.iter().enumerate() {
        assert_eq!(
            format!("{:?}", batch[k]),
            format!("{:?}", sim.run(exc, &mut ()))
        );
    }
}

#[test]
fn invalid_inputs_get_the_single_run_error() {
    for scheme in [Scheme::ExactFoh, Scheme::ExactZoh] {
        let sim = simulator(Cargo::Sloshing, scheme, false);
        let mut all: Vec<Inputs> = (0..LANES + 2).map(|k| inputs(k, 1.0)).collect();
        all[1].pitch.pop();
        // Samples that are not finite: inside the joint steps, at the last sample of the
        // shortest run (which zero-order hold never steps from), past the shortest run's end,
        // and next to a breakpoint's step.
        all[2].roll[500] = f64::NAN;
        let last = all[0].pitch.len() - 1;
        all[0].pitch[last] = f64::INFINITY;
        let last = all[5].roll.len() - 1;
        all[5].roll[last] = f64::NEG_INFINITY;
        let onset = (all[6].pitch_bps[0].t / DT).ceil() as usize;
        all[6].pitch[onset] = f64::NAN;
        let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
        let batch = sim.run_batch(&excitations);
        for k in [0, 1, 2, 5, 6] {
            assert!(batch[k].is_err(), "run {k}: {:?}", batch[k]);
        }
        for (k, exc) in excitations.iter().enumerate() {
            assert_eq!(
                format!("{:?}", batch[k]),
                format!("{:?}", sim.run(exc, &mut ())),
                "run {k}"
            );
        }
    }
}

/// Runs that brake for a few seconds and then stop braking at once: the rear axle's whole
/// load falls to zero in the runs that brake hard and not in those that brake gently.
fn surging(k: usize) -> Inputs {
    let mut run = inputs(k, 1.0);
    let brake = if k.is_multiple_of(2) { 5.0 } else { 0.5 };
    let (on, off) = (200 + 3 * k, 900 + 11 * k);
    for v in &mut run.pitch[on..off] {
        *v += brake;
    }
    run
}

#[test]
fn axle_load_minima_are_the_smallest_axle_loads_of_the_history() {
    let (vehicle, tank) = Preset::PaperTable1.params();
    let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
    let mut unloaded = 0;
    for k in 0..4 {
        let run = surging(k);
        let mut history = History::default();
        let m = sim.run(&run.excitation(), &mut history).unwrap();
        let min = |axle: usize| {
            history
                .samples
                .iter()
                .map(|s| model.loads.axle_loads(s.pitch_moment)[axle])
                .fold(f64::INFINITY, f64::min)
        };
        let (front, rear) = (min(0), min(1));
        assert_eq!(m.axle_load_min_front, front / model.loads.front_static);
        assert_eq!(m.axle_load_min_rear, rear / model.loads.rear_static);
        assert_eq!(m.axle_unload, front <= 0.0 || rear <= 0.0);
        // An axle that lifts as a whole lifts its wheels.
        assert!(!m.axle_unload || m.wheel_lift.is_some());
        unloaded += usize::from(m.axle_unload);
    }
    assert!(unloaded == 2, "runs 0 and 2 unload an axle, 1 and 3 do not");
}

#[test]
fn batched_runs_with_axle_unloading_equal_single_runs() {
    let sim = simulator(Cargo::Sloshing, Scheme::ExactFoh, false);
    let all: Vec<Inputs> = (0..LANES + 3).map(surging).collect();
    let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
    let unloads = excitations
        .iter()
        .filter(|e| sim.run(e, &mut ()).unwrap().axle_unload)
        .count();
    assert!(
        unloads > 0 && unloads < excitations.len(),
        "the case needs some runs that unload an axle and some that do not (got {unloads})"
    );
    let batch = sim.run_batch(&excitations);
    for (k, (exc, got)) in excitations.iter().zip(&batch).enumerate() {
        let (got, want) = (got.as_ref().unwrap(), sim.run(exc, &mut ()).unwrap());
        assert_eq!(got.axle_unload, want.axle_unload, "run {k}");
        for (a, b) in [
            (got.axle_load_min_front, want.axle_load_min_front),
            (got.axle_load_min_rear, want.axle_load_min_rear),
        ] {
            assert_eq!(a.to_bits(), b.to_bits(), "run {k}");
        }
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "run {k}");
    }
}

/// Lane `k` of a set where both axles reach an LLTR of 1: a turn that builds up over a second
/// and eases off, while braking (the rear axle unloads and lifts first) or accelerating (the
/// front lifts first); the last lane brakes at the level (found by a scan) at which both
/// axles lift at the same sample.
fn saturating(k: usize) -> Inputs {
    let last = k == LANES - 1;
    let (amp, n) = if last {
        (5.0, 1200)
    } else {
        (5.0 + 0.8 * k as f64, 1200 + 17 * k)
    };
    let pitch_level = match k {
        _ if last => 1.325,
        _ if k.is_multiple_of(2) => 3.0,
        _ => -3.0,
    };
    let roll: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * DT;
            amp * (std::f64::consts::PI * t / 3.0).sin().max(0.0).powi(2)
        })
        .collect();
    Inputs {
        pitch: vec![pitch_level; n],
        roll,
        roll_bps: Vec::new(),
        pitch_bps: Vec::new(),
    }
}

/// Where both axles reach the same maximum (an LLTR of 1), the run's peak is the first sample
/// at which either reached it, on the front axle where both did at once; the first wheel lift
/// likewise. Lanes track each axle's first maximum and first lift and settle the run's at
/// the end: these cases hold them to the single run's, bit for bit.
#[test]
fn peaks_and_lifts_shared_by_both_axles_equal_single_runs() {
    let sim = simulator(Cargo::Sloshing, Scheme::ExactFoh, false);
    let all: Vec<Inputs> = (0..LANES).map(saturating).collect();
    let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
    let single: Vec<_> = excitations
        .iter()
        .map(|e| sim.run(e, &mut ()).unwrap())
        .collect();
    // The first sample at which each axle's LLTR is 1, lane by lane.
    let firsts: Vec<[usize; 2]> = excitations
        .iter()
        .map(|e| {
            let mut history = History::default();
            sim.run(e, &mut history).unwrap();
            let first = |lltr: fn(&slosh_core::StepOutput) -> f64| {
                history.samples.iter().position(|s| lltr(s) == 1.0).unwrap()
            };
            [first(|s| s.lltr_front), first(|s| s.lltr_rear)]
        })
        .collect();
    for (m, [front, rear]) in single.iter().zip(&firsts) {
        assert!(m.lltr_front_max == 1.0 && m.lltr_rear_max == 1.0);
        assert_eq!(m.peak_index, *front.min(rear));
    }
    assert!(
        firsts.iter().any(|[f, r]| f < r),
        "a lane where the front lifts first"
    );
    assert!(
        firsts.iter().any(|[f, r]| f > r),
        "a lane where the rear lifts first"
    );
    assert!(
        firsts.iter().any(|[f, r]| f == r),
        "a lane where both lift at once"
    );
    let batch = sim.run_batch(&excitations);
    for (k, (got, want)) in batch.iter().zip(&single).enumerate() {
        assert_eq!(
            format!("{:?}", got.as_ref().unwrap()),
            format!("{want:?}"),
            "run {k}"
        );
    }
}

/// Run `k` of a random design with the liquids `liquids`: a fill, a slosh model and a cargo
/// of its own (rigid cargo has the linear planes whatever the liquids).
fn own_liquids(k: usize, liquids: Liquids) -> Simulator {
    let (vehicle, mut tank) = Preset::Default.params();
    tank.fill = 0.3 + 0.029 * k as f64;
    tank.slosh_model = if k % 3 == 1 {
        SloshModel::Paper
    } else {
        SloshModel::Modal
    };
    let settings = SolverSettings {
        liquids,
        ..SolverSettings::default()
    };
    simulator_of(k, &vehicle, &tank, settings)
}

/// The vehicle's liquids (the bounded pendulum, shallow water, and either with the linear
/// pendulum in the other plane) share the lanes, lane by lane, and give every run its single
/// run's metrics bit for bit: breakpoints inside steps and on samples, wheel lifts, lanes
/// that mix rigid and sloshing cargo, and a lane driven out of its plane's domain, which gets
/// the single run's error.
#[test]
fn lanes_of_the_vehicle_liquids_equal_single_runs() {
    use PlaneLiquid::{BoundedPendulum, Pendulum, ShallowWater};
    for (roll, pitch, gain) in [
        (BoundedPendulum, ShallowWater, 1.0),
        (BoundedPendulum, ShallowWater, 3.0),
        (BoundedPendulum, Pendulum, 1.0),
        (Pendulum, ShallowWater, 1.0),
    ] {
        let liquids = Liquids { roll, pitch };
        let count = LANES + 3;
        let sims: Vec<Simulator> = (0..count).map(|k| own_liquids(k, liquids)).collect();
        let plants: Vec<&Simulator> = sims.iter().collect();
        assert!(lanes_compatible(&plants));
        let mut all: Vec<Inputs> = (0..count).map(|k| inputs(k, gain)).collect();
        if gain == 1.0 {
            all[2].roll.iter_mut().skip(600).for_each(|v| *v = 400.0);
        }
        let excitations: Vec<Excitation<'_>> = all.iter().map(Inputs::excitation).collect();
        let context = format!("{liquids:?}, gain {gain}");
        let (lifted, failed) = assert_own_plants_equal_single(&sims, &excitations, &context);
        if gain > 1.0 {
            assert!(
                lifted > 0 && lifted < count,
                "{lifted} of {count} lift a wheel"
            );
        } else {
            assert_eq!(failed, 1, "the lane driven out of its domain");
        }
    }
}
