//! The manoeuvres' keys, their checks and their inputs.

use super::*;
use crate::march::inv_speed_integral;
use crate::seed::{rng_from_seed, run_seed};

/// The march puts each sample where the profile says the vehicle is at `t = n dt`:
/// `t(s_n) = integral_0^{s_n} ds / v` equals `n dt`, computed independently here by
/// Gauss-Legendre quadrature node interval by node interval.
#[test]
fn distance_march_solves_the_time_equation() {
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.set_param("speed_cov", 0.1249).unwrap();
    let road = spec.build().unwrap();
    let Maneuver::WindingRoad(w) = &road else {
        unreachable!()
    };
    let mut buf = InputBuffers::default();
    let mut worst = 0.0_f64;
    for run in 0..20 {
        let mut rng = rng_from_seed(run_seed(5, run));
        w.generate(0.005, &mut rng, &mut buf).unwrap();
        let p = &buf.scratch.profile;
        let mut node_t = vec![0.0];
        for i in 0..p.x.len() - 1 {
            let t = node_t[i] + inv_speed_integral(p, i, p.x[i], p.x[i + 1]);
            node_t.push(t);
        }
        for (n, &s) in buf.s.iter().enumerate() {
            let i = p.interval(s);
            let t = node_t[i] + inv_speed_integral(p, i, p.x[i], s);
            worst = worst.max((t - n as f64 * 0.005).abs());
        }
    }
    // A time error of 1e-11 s is a distance error below 1e-10 m.
    assert!(worst < 1e-11, "largest time residual {worst:e} s");
}
