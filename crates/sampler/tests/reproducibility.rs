//! Same (seed, index) -> bit-identical inputs, alone, in order or in parallel; pinned values.

use rand::RngCore;
use rayon::prelude::*;
use slosh_sampler::{
    Design, DesignSpec, Distribution, InputBuffers, ManeuverKind, ManeuverSpec, Method,
    rng_from_seed, run_seed,
};

fn study() -> (ManeuverSpec, Design) {
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.set_param("speed_cov", 0.1).unwrap();
    let design = Design::new(
        &DesignSpec::Random {
            method: Method::Lhs,
            samples: 8,
            factors: vec![(
                "maneuver.correlation_length".into(),
                Distribution::Uniform { lo: 20.0, hi: 80.0 },
            )],
        },
        2,
        42,
        &|k| k == "maneuver.correlation_length",
    )
    .unwrap();
    (spec, design)
}

fn inputs(spec: &ManeuverSpec, design: &Design, run: u64, buf: &mut InputBuffers) -> Vec<u64> {
    let p = design.point(run);
    let mut s = spec.clone();
    for (k, v) in design.factor_names().iter().zip(&p.factors) {
        s.set_param(k, *v).unwrap();
    }
    let m = s.build().unwrap();
    m.generate(0.01, &mut rng_from_seed(p.seed), buf).unwrap();
    let mut bits: Vec<u64> = Vec::new();
    for v in [&buf.s, &buf.v, &buf.a_roll, &buf.a_pitch] {
        bits.extend(v.iter().map(|x| x.to_bits()));
    }
    for b in buf.roll_breakpoints.iter().chain(&buf.pitch_breakpoints) {
        bits.extend([b.t.to_bits(), b.before.to_bits(), b.after.to_bits()]);
    }
    bits
}

#[test]
fn alone_in_order_and_in_parallel_are_bit_identical() {
    let (spec, design) = study();
    let mut buf = InputBuffers::default();
    let in_order: Vec<Vec<u64>> = (0..design.n_runs())
        .map(|r| inputs(&spec, &design, r, &mut buf))
        .collect();
    let parallel: Vec<Vec<u64>> = (0..design.n_runs())
        .into_par_iter()
        .map(|r| inputs(&spec, &design, r, &mut InputBuffers::default()))
        .collect();
    assert_eq!(in_order, parallel);
    for r in [11, 3, 0] {
        assert_eq!(
            inputs(&spec, &design, r, &mut InputBuffers::default()),
            in_order[r as usize]
        );
    }
    // Replicates differ (different seeds), cells differ.
    assert_ne!(in_order[0], in_order[1]);
}

#[test]
fn value_stability_for_a_fixed_seed() {
    // Pinned: changing the seed derivation, the generator or the samplers changes these.
    assert_eq!(run_seed(42, 0), PINNED_RUN_SEED);
    let mut rng = rng_from_seed(run_seed(42, 0));
    assert_eq!(rng.next_u64(), PINNED_FIRST_U64);
    let (spec, design) = study();
    let p = design.point(0);
    assert_eq!(
        p.factors[0].to_bits(),
        PINNED_FACTOR.to_bits(),
        "{}",
        p.factors[0]
    );
    let mut buf = InputBuffers::default();
    inputs(&spec, &design, 0, &mut buf);
    let got = [buf.v[1000], buf.a_pitch[1000], buf.a_roll[3000]];
    assert_eq!(
        got.map(f64::to_bits),
        PINNED_VALUES.map(f64::to_bits),
        "{got:?}"
    );
}

const PINNED_RUN_SEED: u64 = 17198863959044830504;
const PINNED_FIRST_U64: u64 = 14314832535735690225;
const PINNED_FACTOR: f64 = 35.78311300255123;
const PINNED_VALUES: [f64; 3] = [8.911030818531412, -0.14198101733607088, 0.18923628414436441];
