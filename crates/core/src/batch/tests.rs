//! The lanes against single runs, bit for bit.

use super::*;
use crate::{Cargo, Preset, SolverSettings, TankerModel};

/// The divergence bounds hold for a lane whose largest angles are inside them and whose
/// state is finite: a NaN, which the running maxima pass over, fails the lane.
#[test]
fn a_lane_is_in_bounds_with_its_angles_inside_and_its_state_finite() {
    let mut m = LaneMetrics::<LANES>::new();
    m.theta_abs_max = [1.5; LANES];
    m.phi_abs_max = [3.1; LANES];
    m.theta_abs_max[1] = 1.6;
    m.phi_abs_max[2] = 3.2;
    let mut roll = kernel::PlaneLanes::<LANES>::new();
    let mut pitch = roll.clone();
    roll.rows = [[0.1; LANES]; 4];
    pitch.rows = [[0.1; LANES]; 4];
    pitch.rows[1][3] = f64::NAN;
    pitch.rows[3][4] = f64::INFINITY;
    let inside: Vec<bool> = (0..LANES)
        .map(|l| m.in_bounds(l) && roll.finite(l) && pitch.finite(l))
        .collect();
    assert_eq!(inside[..5], [true, false, false, false, false]);
    assert!(inside[5..].iter().all(|&b| b));
}

/// Every compiled variant of the lanes' blocks (AVX-512, AVX2, baseline) gives the same
/// states and metrics to the last bit, so results do not depend on the CPU.
#[test]
fn every_variant_of_the_block_gives_the_same_bits() {
    let (vehicle, tank) = Preset::PaperTable1.params();
    let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
    // Inputs that make some lanes lift a wheel.
    let samples = 20 * BLOCK + 1;
    let input = |n: usize, l: usize, w: f64| (0.4 + 0.3 * l as f64) * (w * n as f64 * 0.005).sin();
    let roll: Vec<[f64; LANES]> = (0..samples)
        .map(|n| std::array::from_fn(|l| input(n, l, 2.0) * 2.5))
        .collect();
    let pitch: Vec<[f64; LANES]> = (0..samples)
        .map(|n| std::array::from_fn(|l| input(n, l, 1.3)))
        .collect();
    let run = |unit: VectorUnit| {
        let mut feed = sim.lane_feed([[&[][..]; 2]; LANES], samples).unwrap();
        feed.unit = unit;
        feed.feed(&roll, &pitch);
        let s = &feed.state;
        let m = &s.metrics;
        let fields = [
            m.front_max,
            m.rear_max,
            m.front_peak_index,
            m.rear_peak_index,
            m.sum_front,
            m.sum_rear,
            m.sum_max,
            m.front_lift_index,
            m.rear_lift_index,
            m.slosh_roll,
            m.slosh_pitch,
            m.front_half_min,
            m.rear_half_min,
            m.theta_abs_max,
            m.phi_abs_max,
        ];
        let bits: Vec<u64> = s
            .roll
            .rows
            .iter()
            .chain(&s.pitch.rows)
            .chain(&fields)
            .flatten()
            .map(|v| v.to_bits())
            .collect();
        let lifts: [f64; LANES] =
            std::array::from_fn(|l| m.front_lift_index[l].min(m.rear_lift_index[l]));
        (bits, lifts)
    };
    let (baseline, lifts) = run(VectorUnit::Baseline);
    let lifted = lifts.iter().filter(|i| i.is_finite()).count();
    assert!(lifted > 0 && lifted < LANES, "{lifted} lanes lift a wheel");
    let unit = VectorUnit::detect();
    if unit != VectorUnit::Baseline {
        // Every CPU with AVX-512F has AVX2.
        assert!(
            run(VectorUnit::Avx2).0 == baseline,
            "AVX2 differs from the baseline"
        );
    }
    if unit == VectorUnit::Avx512 {
        assert!(
            run(VectorUnit::Avx512).0 == baseline,
            "AVX-512 differs from the baseline"
        );
    }
}
