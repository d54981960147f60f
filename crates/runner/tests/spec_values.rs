//! End to end from a study file to LLTR: the brake-in-turn check values of docs/model.md,
//! computed independently of this code (default vehicle, geometric liquid values, 50 %
//! fill, 30 km/h, 3.5 m/s^2 from the start of the arc, 20 m lead-in, automatic transition,
//! continuous-time solution sampled at 5 ms), with the paper's linear pendulum.

use slosh_core::History;
use slosh_runner::exec::Worker;
use slosh_runner::study::Study;
use std::path::Path;

const STUDY: &str = r#"
name = "spec-values"
seed = 1
[maneuver]
kind = "brake-in-turn"
radius = 50.0
[tank]
slosh_model = "paper"
[sweep]
"maneuver.radius" = [50.0, 28.7]
"tank.cargo" = ["rigid", "sloshing"]
"#;

struct Maxima {
    front: f64,
    rear: f64,
    front_to_stop: f64,
    rear_to_stop: f64,
    min_front_axle_load: f64,
    lifted: bool,
}

fn maxima(run: u64) -> Maxima {
    let study = Study::parse(STUDY, Path::new("spec-values.toml")).unwrap();
    let point = study.design.point(run);
    let mut worker = Worker::new(&study);
    worker.prepare(&point.factors, point.seed).unwrap();
    let mut h = History::default();
    let metrics = worker
        .simulator()
        .unwrap()
        .run(&worker.inputs().excitation(), &mut h)
        .unwrap();
    let v = &worker.inputs().v;
    let stop = v.iter().position(|&v| v == 0.0).expect("the vehicle stops");
    let max = |f: &dyn Fn(&slosh_core::StepOutput) -> f64, to: usize| {
        h.samples[..to].iter().map(f).fold(0.0, f64::max)
    };
    let n = h.samples.len();
    Maxima {
        front: max(&|s| s.lltr_front, n),
        rear: max(&|s| s.lltr_rear, n),
        front_to_stop: max(&|s| s.lltr_front, stop + 1),
        rear_to_stop: max(&|s| s.lltr_rear, stop + 1),
        min_front_axle_load: h
            .samples
            .iter()
            .map(|s| s.forces[0] + s.forces[1])
            .fold(f64::INFINITY, f64::min),
        lifted: metrics.wheel_lift.is_some(),
    }
}

fn assert_4(actual: f64, expected: f64) {
    assert!(
        (actual - expected).abs() < 5e-5,
        "{actual:.6} vs {expected} (4 decimals)"
    );
}

#[test]
fn rigid_cargo_matches_the_check_values() {
    // Cells in grid order: (50, rigid), (50, sloshing), (28.7, rigid), (28.7, sloshing).
    for (run, front, rear) in [(0, 0.2886, 0.2550), (2, 0.5030, 0.4409)] {
        let m = maxima(run);
        assert_4(m.front, front);
        assert_4(m.rear, rear);
        assert!(!m.lifted);
    }
}

#[test]
fn sloshing_cargo_matches_the_check_values_up_to_the_stop_then_lifts_a_wheel() {
    for (run, front, rear) in [(1, 0.4027, 0.4302), (3, 0.7190, 0.5643)] {
        let m = maxima(run);
        assert_4(m.front_to_stop, front);
        assert_4(m.rear_to_stop, rear);
        assert!(m.lifted, "the surge after the stop unloads the front axle");
        assert_eq!(m.front, 1.0);
        // The check value: the front axle load goes down to about -8.1 kN.
        assert!(
            (m.min_front_axle_load - -8.1e3).abs() < 0.1e3,
            "{}",
            m.min_front_axle_load
        );
    }
}
