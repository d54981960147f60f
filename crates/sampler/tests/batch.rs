//! `Maneuver::generate_batch` gives every run exactly (to the bit) the inputs of
//! `Maneuver::generate`: samples, speeds, both accelerations and both channels' breakpoints,
//! for random speed profiles on roads of wide and tight curves, any batch size, and for the
//! manoeuvres that are not marched in lanes; and `Maneuver::simulate_batch`, which
//! simulates the inputs as they are marched, gives every run exactly the metrics (or the
//! error) of `generate` and `Simulator::run`.

use slosh_core::stepper::Scheme;
use slosh_core::{Cargo, Preset, Simulator, SolverSettings, TankerModel};
use slosh_sampler::maneuver::LANES;
use slosh_sampler::{
    InputBuffers, Maneuver, ManeuverKind, ManeuverSpec, PathMetrics, SimulatedRun, rng_from_seed,
    run_seed, simulate_batch_of,
};

fn winding(road: &str, cov: f64, correlation_length: f64) -> Maneuver {
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.road = Some(road.into());
    spec.set_param("speed_cov", cov).unwrap();
    spec.set_param("correlation_length", correlation_length)
        .unwrap();
    spec.build().unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Batches of `count` runs (seeded like a study's runs `first..`) equal single runs.
fn assert_batch_equals_single(maneuver: &Maneuver, first: u64, count: usize) {
    let seeds: Vec<u64> = (0..count as u64).map(|k| run_seed(11, first + k)).collect();
    let mut rngs: Vec<_> = seeds.iter().map(|&s| rng_from_seed(s)).collect();
    // Buffers that held a longer run before: reuse must not leave anything behind.
    let mut batch: Vec<InputBuffers> = (0..count).map(|_| InputBuffers::default()).collect();
    for out in batch.iter_mut() {
        winding("paper-583m", 0.3, 20.0)
            .generate(0.002, &mut rng_from_seed(99), out)
            .unwrap();
    }
    let stats = maneuver.generate_batch(0.005, &mut rngs, &mut batch);
    for (k, (&seed, (got, stat))) in seeds.iter().zip(batch.iter().zip(&stats)).enumerate() {
        let mut want = InputBuffers::default();
        let want_stat = maneuver.generate(0.005, &mut rng_from_seed(seed), &mut want);
        assert_eq!(format!("{stat:?}"), format!("{want_stat:?}"), "run {k}");
        if want_stat.is_err() {
            continue;
        }
        assert_eq!(got.len(), want.len(), "run {k}: sample count");
        for (name, g, w) in [
            ("s", &got.s, &want.s),
            ("v", &got.v, &want.v),
            ("a_roll", &got.a_roll, &want.a_roll),
            ("a_pitch", &got.a_pitch, &want.a_pitch),
        ] {
            assert!(bits(g) == bits(w), "run {k} of {count}: {name} differs");
        }
        assert_eq!(got.roll_breakpoints, want.roll_breakpoints, "run {k}");
        assert_eq!(got.pitch_breakpoints, want.pitch_breakpoints, "run {k}");
    }
}

/// Random speed profiles (road, COV, correlation length) on roads of wide and tight curves,
/// and batch sizes from a single run to a full batch.
const RANDOM_ROADS: [(&str, f64, f64); 3] = [
    ("paper-583m", 0.1249, 50.0),
    ("paper-583m", 0.25, 15.0),
    ("paper-583m-tight", 0.1249, 50.0),
];
const BATCH_SIZES: [usize; 4] = [1, 2, 5, LANES];

#[test]
fn batched_random_profiles_equal_single_runs() {
    for (road, cov, lc) in RANDOM_ROADS {
        let maneuver = winding(road, cov, lc);
        for count in BATCH_SIZES {
            assert_batch_equals_single(&maneuver, 100 * count as u64, count);
        }
    }
}

#[test]
fn manoeuvres_that_are_not_marched_in_lanes_equal_single_runs() {
    let mut constant = ManeuverSpec::new(ManeuverKind::WindingRoad);
    constant.road = Some("paper-583m".into());
    let mut brake = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    brake.set_param("radius", 40.0).unwrap();
    let zero_cov = winding("paper-583m", 0.0, 50.0);
    for maneuver in [constant.build().unwrap(), brake.build().unwrap(), zero_cov] {
        assert_batch_equals_single(&maneuver, 0, 3);
    }
}

/// A simulator of the paper's tanker with roll stiffness scaled by `stiffness` and `scheme`.
fn simulator(stiffness: f64, scheme: Scheme) -> Simulator {
    let (mut vehicle, tank) = Preset::PaperTable1.params();
    vehicle.roll_stiffness *= stiffness;
    let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    let settings = SolverSettings {
        scheme,
        ..SolverSettings::default()
    };
    Simulator::new(&model, settings).unwrap()
}

/// The run seeded `seed` generated and simulated on its own: what a batch must give it.
fn alone(
    maneuver: &Maneuver,
    sim: &Simulator,
    seed: u64,
) -> Result<SimulatedRun, slosh_sampler::SamplerError> {
    let mut inputs = InputBuffers::default();
    maneuver
        .generate(sim.settings().dt, &mut rng_from_seed(seed), &mut inputs)
        .map(|stats| SimulatedRun {
            stats,
            outcome: sim
                .run(&inputs.excitation(), &mut ())
                .map(|m| PathMetrics::locate(m, &inputs)),
        })
}

/// `Maneuver::simulate_batch` gives each of `count` runs (seeded like a study's runs
/// `first..`) exactly what `generate` and `Simulator::run` give it: its profile's
/// statistics, metrics, distances of the peak and the wheel lift, or its error. Returns how
/// many runs' simulations failed.
fn assert_simulated_batch_equals_single(
    maneuver: &Maneuver,
    sim: &Simulator,
    first: u64,
    count: usize,
) -> usize {
    let seeds: Vec<u64> = (0..count as u64).map(|k| run_seed(5, first + k)).collect();
    let mut rngs: Vec<_> = seeds.iter().map(|&s| rng_from_seed(s)).collect();
    let mut batch: Vec<InputBuffers> = (0..count).map(|_| InputBuffers::default()).collect();
    let got = maneuver.simulate_batch(sim, &mut rngs, &mut batch);
    assert_eq!(got.len(), count);
    let mut failed = 0;
    for (k, (&seed, got)) in seeds.iter().zip(&got).enumerate() {
        let want = alone(maneuver, sim, seed);
        // Debug output shows every float to the last bit (and NaN as NaN).
        assert_eq!(
            format!("{got:?}"),
            format!("{want:?}"),
            "run {k} of {count}"
        );
        failed += usize::from(matches!(
            want,
            Ok(SimulatedRun {
                outcome: Err(_),
                ..
            })
        ));
    }
    failed
}

#[test]
fn simulated_batches_equal_single_runs() {
    let exact = simulator(1.0, Scheme::ExactFoh);
    for (road, cov, lc) in RANDOM_ROADS {
        let maneuver = winding(road, cov, lc);
        for count in BATCH_SIZES {
            assert_simulated_batch_equals_single(&maneuver, &exact, 100 * count as u64, count);
        }
    }
    // Zero-order hold, and the schemes stepped lane by lane (lagged, RK4).
    let maneuver = winding("paper-583m", 0.1249, 50.0);
    for scheme in [Scheme::ExactZoh, Scheme::PaperLagged, Scheme::Rk4] {
        assert_simulated_batch_equals_single(&maneuver, &simulator(1.0, scheme), 7, LANES);
    }
    // Manoeuvres that are not marched in lanes.
    let mut constant = ManeuverSpec::new(ManeuverKind::WindingRoad);
    constant.road = Some("paper-583m".into());
    let mut brake = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    brake.set_param("radius", 40.0).unwrap();
    for maneuver in [constant.build().unwrap(), brake.build().unwrap()] {
        assert_simulated_batch_equals_single(&maneuver, &exact, 0, 3);
    }
}

#[test]
fn a_run_that_diverges_in_its_lane_gets_the_single_run_error() {
    // A soft suspension on a tight road, fast: some runs' roll angles leave the bounds.
    let soft = simulator(0.2, Scheme::ExactFoh);
    let mut maneuver = ManeuverSpec::new(ManeuverKind::WindingRoad);
    maneuver.road = Some("paper-583m-tight".into());
    maneuver.set_param("mean_speed_kmh", 60.0).unwrap();
    maneuver.set_param("speed_cov", 0.25).unwrap();
    let maneuver = maneuver.build().unwrap();
    let failed: usize = (0..4)
        .map(|b| assert_simulated_batch_equals_single(&maneuver, &soft, 8 * b, LANES))
        .sum();
    assert!(
        failed > 0 && failed < 4 * LANES,
        "{failed} of 32 runs failed"
    );
}

/// Run `k` of a random design's batch: its own road (radii scaled), mean speed, COV and
/// correlation length, on its own plant (roll stiffness); every third on the tight road.
fn own_run(k: usize) -> (Maneuver, Simulator) {
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.road = Some(
        if k % 3 == 2 {
            "paper-583m-tight"
        } else {
            "paper-583m"
        }
        .into(),
    );
    spec.set_param("radius_scale", 0.8 + 0.05 * k as f64)
        .unwrap();
    spec.set_param("mean_speed_kmh", 25.0 + 1.3 * k as f64)
        .unwrap();
    spec.set_param("speed_cov", 0.05 + 0.02 * (k % 5) as f64)
        .unwrap();
    spec.set_param("correlation_length", 20.0 + 7.0 * k as f64)
        .unwrap();
    let sim = simulator(0.8 + 0.03 * k as f64, Scheme::ExactFoh);
    (spec.build().unwrap(), sim)
}

/// `simulate_batch_of` gives each run, with its own manoeuvre and simulator, exactly what
/// `generate` and its simulator's `run` give it: batches of random profiles on different
/// roads and plants (marched in lanes), and batches that mix in a constant speed, a zero
/// COV, a brake-in-turn run or a run of another scheme (generated one by one).
#[test]
fn batches_with_a_manoeuvre_and_a_plant_per_run_equal_single_runs() {
    let mut brake = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    brake.set_param("radius", 40.0).unwrap();
    let brake = brake.build().unwrap();
    let zero_cov = winding("paper-583m", 0.0, 50.0);
    for mix in 0..4 {
        for count in [2, 5, LANES] {
            let mut runs: Vec<(Maneuver, Simulator)> = (0..count).map(own_run).collect();
            match mix {
                1 => runs[count / 2].0 = zero_cov.clone(),
                2 => runs[1].0 = brake.clone(),
                3 => runs[0].1 = simulator(1.0, Scheme::Rk4),
                _ => {}
            }
            let lanes: Vec<(&Maneuver, &Simulator)> = runs.iter().map(|(m, s)| (m, s)).collect();
            let seeds: Vec<u64> = (0..count as u64).map(|k| run_seed(9, k)).collect();
            let mut rngs: Vec<_> = seeds.iter().map(|&s| rng_from_seed(s)).collect();
            let mut batch: Vec<InputBuffers> =
                (0..count).map(|_| InputBuffers::default()).collect();
            let got = simulate_batch_of(&lanes, &mut rngs, &mut batch);
            for (k, ((&seed, (maneuver, sim)), got)) in
                seeds.iter().zip(&runs).zip(&got).enumerate()
            {
                let want = alone(maneuver, sim, seed);
                assert_eq!(
                    format!("{got:?}"),
                    format!("{want:?}"),
                    "mix {mix}, run {k} of {count}"
                );
            }
        }
    }
}
