//! `Maneuver::generate_batch` gives every run exactly (to the bit) the inputs of
//! `Maneuver::generate`: samples, speeds, both accelerations and both channels' breakpoints,
//! for random speed profiles on roads of wide and tight curves, any batch size, and for the
//! manoeuvres that are not marched in lanes.

use slosh_sampler::maneuver::LANES;
use slosh_sampler::{InputBuffers, Maneuver, ManeuverKind, ManeuverSpec, rng_from_seed, run_seed};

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

#[test]
fn batched_random_profiles_equal_single_runs() {
    for (road, cov, lc) in [
        ("paper-583m", 0.1249, 50.0),
        ("paper-583m", 0.25, 15.0),
        ("paper-583m-tight", 0.1249, 50.0),
    ] {
        let maneuver = winding(road, cov, lc);
        for count in [1, 2, 5, LANES] {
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
