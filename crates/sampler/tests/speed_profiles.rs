//! Random speed profiles: exact COV, correlation structure, v_min, a_pitch, COV 0.

use slosh_sampler::speed::{Hermite, RandomProfile};
use slosh_sampler::{InputBuffers, ManeuverKind, ManeuverSpec, rng_from_seed, run_seed};

fn rho(h: f64, lc: f64) -> f64 {
    (1.0 + h / lc) * (-h / lc).exp()
}

fn winding(cov: f64, lc: f64) -> ManeuverSpec {
    let mut s = ManeuverSpec::new(ManeuverKind::WindingRoad);
    s.set_param("speed_cov", cov).unwrap();
    s.set_param("correlation_length", lc).unwrap();
    s
}

#[test]
fn realised_cov_is_exact_and_profile_is_valid() {
    let mut buf = InputBuffers::default();
    for (k, &(cov, lc)) in [
        (0.02, 50.0),
        (0.05, 50.0),
        (0.1, 20.0),
        (0.3, 100.0),
        (0.2, 10.0),
    ]
    .iter()
    .enumerate()
    {
        let m = winding(cov, lc).build().unwrap();
        let v_min = 0.2 * 30.64 / 3.6;
        for run in 0..40 {
            let mut rng = rng_from_seed(run_seed(7 + k as u64, run));
            let st = m.generate(0.01, &mut rng, &mut buf).unwrap();
            assert!(
                (st.speed_cov - cov).abs() < 1e-12,
                "cov {cov}: realised {}",
                st.speed_cov
            );
            assert!((st.speed_mean - 30.64 / 3.6).abs() < 1e-12);
            assert!(buf.v.iter().all(|&v| v.is_finite() && v >= v_min));
            assert!(buf.a_pitch.iter().all(|a| a.is_finite()));
            assert!(buf.a_roll.iter().all(|a| a.is_finite()));
            assert!(buf.s.windows(2).all(|w| w[1] > w[0]));
            assert!(*buf.s.last().unwrap() <= 583.0);
            // a_pitch = -dv/dt: the change of v over each step is the trapezoidal integral of
            // -a_pitch. a_pitch is continuous with kinks at the grid nodes, so the error is
            // bounded by dt times the change of a_pitch over the neighbouring steps (a kink
            // inside the step), plus the smooth trapezoid error dt^3 a''/12.
            let a = &buf.a_pitch;
            for n in 1..buf.len() - 2 {
                let (a0, a1) = (a[n], a[n + 1]);
                let err = (buf.v[n + 1] - buf.v[n] + 0.005 * (a0 + a1)).abs();
                let slopes = (a0 - a[n - 1]).abs() + (a1 - a0).abs() + (a[n + 2] - a1).abs();
                let tol = 0.01 * (0.5 * slopes + 1e-4 * a0.abs().max(a1.abs())) + 1e-12;
                assert!(err <= tol, "run {run} n {n}: {err} > {tol}");
            }
        }
    }
}

#[test]
fn v_min_redraws_and_fails_after_bounded_tries() {
    // COV 0.5 with a floor at 80 % of the mean is (almost) never met: a clear error.
    let mut s = winding(0.5, 50.0);
    s.set_param("v_min_fraction", 0.8).unwrap();
    let m = s.build().unwrap();
    let e = m
        .generate(0.01, &mut rng_from_seed(1), &mut InputBuffers::default())
        .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("maneuver.speed_cov = 0.5: the random speed profile fell below"),
        "{e}"
    );
    // A floor that binds sometimes: profiles are redrawn, never returned below it.
    let mut s = winding(0.3, 50.0);
    s.set_param("v_min_fraction", 0.55).unwrap();
    let m = s.build().unwrap();
    let mut buf = InputBuffers::default();
    for run in 0..20 {
        m.generate(0.05, &mut rng_from_seed(run), &mut buf).unwrap();
        assert!(buf.v.iter().all(|&v| v >= 0.55 * 30.64 / 3.6));
    }
}

#[test]
fn cov_zero_is_the_constant_profile_exactly() {
    let m0 = winding(0.0, 50.0).build().unwrap();
    let mc = ManeuverSpec::new(ManeuverKind::WindingRoad)
        .build()
        .unwrap();
    let (mut a, mut b) = (InputBuffers::default(), InputBuffers::default());
    let sa = m0.generate(0.01, &mut rng_from_seed(5), &mut a).unwrap();
    let sb = mc.generate(0.01, &mut rng_from_seed(6), &mut b).unwrap();
    assert_eq!(sa, sb);
    assert_eq!(a.s, b.s);
    assert_eq!(a.v, b.v);
    assert_eq!(a.a_roll, b.a_roll);
    assert_eq!(a.a_pitch, b.a_pitch);
    assert_eq!(a.roll_breakpoints, b.roll_breakpoints);
}

/// Mean over profiles of the per-profile lag products, with its standard error.
fn lag_estimate(samples: &[Vec<f64>], lag: usize) -> (f64, f64) {
    let est: Vec<f64> = samples
        .iter()
        .map(|z| {
            let m = z.len() - lag;
            (0..m).map(|i| z[i] * z[i + lag]).sum::<f64>() / m as f64
        })
        .collect();
    let n = est.len() as f64;
    let mean = est.iter().sum::<f64>() / n;
    let var = est.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn autocorrelation_matches_matern_32_over_2000_profiles() {
    let lc = 10.0;
    let road = 3000.0;
    let p = RandomProfile {
        mean: 10.0,
        cov: 0.05,
        correlation_length: lc,
        v_min_fraction: 0.2,
    };
    let n_int = p.grid_intervals(road);
    assert_eq!(n_int, 3000); // h = l_c / 10 = 1 m
    let h = road / n_int as f64;
    let n = n_int + 1;
    let mut raw = Vec::with_capacity(2000);
    let mut std = Vec::with_capacity(2000);
    let mut prof = Hermite::default();
    let (mut z, mut dz) = (Vec::new(), Vec::new());
    for run in 0..2000u64 {
        let mut rng = rng_from_seed(run_seed(2024, run));
        RandomProfile::draw_process(lc, h, n, &mut rng, &mut z, &mut dz);
        raw.push(z.clone());
        p.draw(road, &mut rng, &mut prof).unwrap();
        std.push(
            prof.y
                .iter()
                .map(|v| (v / p.mean - 1.0) / p.cov)
                .collect::<Vec<_>>(),
        );
    }
    // Expected correlation of the grid-standardised process: subtracting the sample mean and
    // dividing by the sample sd biases it by about the variance of the mean (O(l_c / L)).
    let r: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .map(|k| rho((i as f64 - k as f64).abs() * h, lc))
                .sum::<f64>()
                / n as f64
        })
        .collect();
    let rbar = r.iter().sum::<f64>() / n as f64;
    for lag_m in [lc / 2.0, lc, 2.0 * lc] {
        let lag = (lag_m / h).round() as usize;
        let theory = rho(lag_m, lc);
        let (est, se) = lag_estimate(&raw, lag);
        assert!(
            (est - theory).abs() < 4.0 * se,
            "raw lag {lag_m}: {est} vs {theory} (se {se})"
        );
        let expect = (0..n - lag)
            .map(|i| (rho(lag_m, lc) - r[i] - r[i + lag] + rbar) / (1.0 - rbar))
            .sum::<f64>()
            / (n - lag) as f64;
        let (est, se) = lag_estimate(&std, lag);
        assert!(
            (est - expect).abs() < 4.0 * se + 0.005,
            "standardised lag {lag_m}: {est} vs {expect} (se {se})"
        );
    }
    // The derivative has the right variance: Var z' = 1 / l_c^2 for Matern-3/2.
    let mut acc = 0.0;
    let mut cnt = 0.0;
    for run in 0..200u64 {
        RandomProfile::draw_process(lc, h, n, &mut rng_from_seed(run), &mut z, &mut dz);
        acc += dz.iter().map(|d| d * d).sum::<f64>();
        cnt += n as f64;
    }
    let var = acc / cnt;
    assert!(
        (var * lc * lc - 1.0).abs() < 0.05,
        "Var z' l_c^2 = {}",
        var * lc * lc
    );
}
