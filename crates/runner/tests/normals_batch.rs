//! A subset study's runs in SIMD lanes: `Worker::run_normals_batch` gives every run exactly
//! what `Worker::run_normals` gives it alone, when each run has its own plant and manoeuvre
//! (random factors on the fill, the mean speed and the road's radii).

use slosh_runner::exec::Worker;
use slosh_runner::study::Study;
use slosh_sampler::normals::draw_normals;
use slosh_sampler::{rng_from_seed, run_seed};
use std::path::Path;

const STUDY: &str = r#"
name = "lanes"
seed = 4
[vehicle]
preset = "paper-table1"
[maneuver]
kind = "winding-road"
road = "paper-583m"
mean_speed_kmh = 30.0
speed_cov = 0.25
correlation_length = 50.0
v_min_fraction = 0.5
[design]
method = "subset"
metric = "lltr_max"
threshold = 0.5
[design.factors]
"tank.fill" = { uniform = [0.3, 0.7] }
"maneuver.mean_speed_kmh" = { uniform = [26.0, 34.0] }
"maneuver.radius_scale" = { uniform = [0.8, 1.2] }
"#;

#[test]
fn runs_with_their_own_plant_and_manoeuvre_in_lanes_equal_runs_alone() {
    let study = Study::parse(STUDY, Path::new("lanes.toml")).unwrap();
    let inputs = study.normal_inputs().unwrap();
    let us: Vec<Vec<f64>> = (0..20)
        .map(|k| {
            let mut u = Vec::new();
            draw_normals(&mut rng_from_seed(run_seed(4, k)), inputs.len(), &mut u);
            u
        })
        .collect();
    let outside = us.iter().filter(|u| !inputs.in_support(u).unwrap()).count();
    assert!(outside > 0, "some runs outside the support");
    let (mut batched, mut alone) = (Worker::new(&study), Worker::new(&study));
    let mut fills = Vec::new();
    // Batches of 8, 8 and 4 runs.
    for chunk in us.chunks(8) {
        let views: Vec<&[f64]> = chunk.iter().map(Vec::as_slice).collect();
        let got = batched.run_normals_batch(&inputs, &views);
        assert_eq!(got.len(), chunk.len());
        for (u, (values, outcome)) in chunk.iter().zip(got) {
            let (want_values, want) = alone.run_normals(&inputs, u);
            assert_eq!(values, want_values);
            assert_eq!(outcome, want);
            fills.push(values[0]);
        }
    }
    assert!(fills.windows(2).all(|w| w[0] != w[1]), "a plant per run");
}
