//! Factor designs: grid order, LHS strata, Sobol' points, distributions.

use slosh_sampler::design::sobol_unscrambled;
use slosh_sampler::{Design, DesignSpec, Distribution, GridValues, Method};

fn any_key(_: &str) -> bool {
    true
}

#[test]
fn grid_order_is_row_major_last_factor_fastest() {
    let spec = DesignSpec::Grid(vec![
        ("maneuver.radius".into(), GridValues::List(vec![1.0, 2.0])),
        (
            "tank.fill".into(),
            GridValues::Linspace {
                start: 10.0,
                stop: 30.0,
                n: 3,
            },
        ),
    ]);
    let d = Design::new(&spec, 2, 5, &any_key).unwrap();
    assert_eq!(d.factor_names(), ["maneuver.radius", "tank.fill"]);
    assert_eq!(d.n_cells(), 6);
    assert_eq!(d.n_runs(), 12);
    let expect = [
        [1.0, 10.0],
        [1.0, 20.0],
        [1.0, 30.0],
        [2.0, 10.0],
        [2.0, 20.0],
        [2.0, 30.0],
    ];
    for run in 0..12 {
        let p = d.point(run);
        assert_eq!(p.cell, run / 2);
        assert_eq!(p.replicate, run % 2);
        assert_eq!(p.factors, expect[(run / 2) as usize]);
        assert_eq!(p.seed, slosh_sampler::run_seed(5, run));
    }
}

#[test]
fn linspace_and_logspace_values() {
    let d = Design::new(
        &DesignSpec::Grid(vec![
            (
                "a".into(),
                GridValues::Logspace {
                    start: 1.0,
                    stop: 1000.0,
                    n: 4,
                },
            ),
            (
                "b".into(),
                GridValues::Linspace {
                    start: 0.3,
                    stop: 0.9,
                    n: 1,
                },
            ),
        ]),
        1,
        0,
        &any_key,
    )
    .unwrap();
    let a: Vec<f64> = (0..4).map(|r| d.point(r).factors[0]).collect();
    assert_eq!(a[0], 1.0);
    assert_eq!(a[3], 1000.0);
    assert!((a[1] - 10.0).abs() < 1e-12 && (a[2] - 100.0).abs() < 1e-12);
    assert_eq!(d.point(2).factors[1], 0.3);
}

#[test]
fn grid_values_deserialize_from_study_syntax() {
    #[derive(serde::Deserialize)]
    struct T {
        a: GridValues,
        b: GridValues,
        c: GridValues,
        u: Distribution,
        n: Distribution,
        t: Distribution,
        l: Distribution,
        m: Method,
    }
    let t: T = toml::from_str(
        r#"
        a = [287, 325.0, 500]
        b = { linspace = [0.3, 0.9, 4] }
        c = { logspace = [28.7, 287, 3] }
        u = { uniform = [0.3, 0.9] }
        n = { normal = [8.5, 0.5] }
        t = { normal = [8.5, 0.5], truncate = [7.0, 10.0] }
        l = { lognormal = [0.0, 0.25] }
        m = "lhs"
        "#,
    )
    .unwrap();
    assert_eq!(t.a, GridValues::List(vec![287.0, 325.0, 500.0]));
    assert_eq!(
        t.b,
        GridValues::Linspace {
            start: 0.3,
            stop: 0.9,
            n: 4
        }
    );
    assert_eq!(
        t.c,
        GridValues::Logspace {
            start: 28.7,
            stop: 287.0,
            n: 3
        }
    );
    assert_eq!(t.u, Distribution::Uniform { lo: 0.3, hi: 0.9 });
    assert_eq!(
        t.n,
        Distribution::Normal {
            mean: 8.5,
            sd: 0.5,
            truncate: None
        }
    );
    assert_eq!(
        t.t,
        Distribution::Normal {
            mean: 8.5,
            sd: 0.5,
            truncate: Some((7.0, 10.0))
        }
    );
    assert_eq!(
        t.l,
        Distribution::LogNormal {
            mu_log: 0.0,
            sd_log: 0.25
        }
    );
    assert_eq!(t.m, Method::Lhs);
    assert!(toml::from_str::<T>("a = { linspace = [0, 1, 2.5] }").is_err());
}

fn random(method: Method, samples: u64, factors: Vec<(&str, Distribution)>) -> Design {
    let spec = DesignSpec::Random {
        method,
        samples,
        factors: factors
            .into_iter()
            .map(|(k, d)| (k.to_string(), d))
            .collect(),
    };
    Design::new(&spec, 3, 77, &any_key).unwrap()
}

fn unit() -> Distribution {
    Distribution::Uniform { lo: 0.0, hi: 1.0 }
}

#[test]
fn lhs_puts_one_point_in_each_stratum_of_every_factor() {
    for n in [1u64, 2, 7, 64, 97, 1000] {
        let d = random(
            Method::Lhs,
            n,
            vec![("a", unit()), ("b", unit()), ("c", unit())],
        );
        for j in 0..3 {
            let mut seen = vec![false; n as usize];
            for cell in 0..n {
                let u = d.cell_uniforms(cell).unwrap()[j];
                let k = (u * n as f64).floor() as usize;
                assert_eq!(k as u64, d.lhs_stratum(cell, j));
                assert!(!seen[k], "n {n} factor {j}: stratum {k} twice");
                seen[k] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
        // Replicates of a cell share its factor values.
        assert_eq!(d.point(0).factors, d.point(1).factors);
    }
}

#[test]
fn sobol_unscrambled_matches_published_first_points() {
    // Joe & Kuo (2008) direction numbers, natural (non-Gray-code) order: dimension 1 is van
    // der Corput, dimension 2 has m = (1, 3, 5, 15, ...), dimension 3 m = (1, 3, 3, ...).
    let d0 = [0.0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875];
    let d1 = [0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875];
    let d2 = [0.0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125];
    for i in 0..8 {
        assert_eq!(sobol_unscrambled(i, 0), d0[i as usize], "dim 0 point {i}");
        assert_eq!(sobol_unscrambled(i, 1), d1[i as usize], "dim 1 point {i}");
        assert_eq!(sobol_unscrambled(i, 2), d2[i as usize], "dim 2 point {i}");
    }
}

#[test]
fn scrambled_sobol_is_balanced_in_powers_of_two() {
    let d = random(
        Method::Sobol,
        1024,
        (0..5)
            .map(|_| ("x", unit()))
            .collect::<Vec<_>>()
            .into_iter()
            .enumerate()
            .map(|(j, (_, u))| (["a", "b", "c", "d", "e"][j], u))
            .collect(),
    );
    let pts: Vec<Vec<f64>> = (0..1024).map(|c| d.cell_uniforms(c).unwrap()).collect();
    for m in 0..=10 {
        let n = 1usize << m;
        for j in 0..5 {
            let mut count = vec![0u32; n];
            for p in &pts[..n] {
                count[(p[j] * n as f64) as usize] += 1;
            }
            assert!(count.iter().all(|&c| c == 1), "m {m} dim {j}");
        }
    }
    // Two-dimensional elementary intervals of the first two factors: a (0, m, 2)-net.
    let m = 8;
    let n = 1usize << m;
    for k in 0..=m {
        let (nx, ny) = (1usize << k, 1usize << (m - k));
        let mut count = vec![0u32; nx * ny];
        for p in &pts[..n] {
            count[(p[0] * nx as f64) as usize * ny + (p[1] * ny as f64) as usize] += 1;
        }
        assert!(count.iter().all(|&c| c == 1), "boxes 2^{k} x 2^{}", m - k);
    }
    // Scrambling depends on the study seed.
    let other = Design::new(
        &DesignSpec::Random {
            method: Method::Sobol,
            samples: 4,
            factors: vec![("a".into(), unit())],
        },
        1,
        78,
        &any_key,
    )
    .unwrap();
    assert_ne!(other.cell_uniforms(1), Some(vec![pts[1][0]]));
}

#[test]
fn distributions_map_onto_their_supports() {
    let f = vec![
        ("u", Distribution::Uniform { lo: 2.0, hi: 3.0 }),
        (
            "n",
            Distribution::Normal {
                mean: 8.5,
                sd: 0.5,
                truncate: None,
            },
        ),
        (
            "t",
            Distribution::Normal {
                mean: 8.5,
                sd: 0.5,
                truncate: Some((8.0, 8.6)),
            },
        ),
        (
            "l",
            Distribution::LogNormal {
                mu_log: 0.0,
                sd_log: 0.25,
            },
        ),
    ];
    for method in [Method::Mc, Method::Lhs, Method::Sobol] {
        let d = random(method, 4096, f.clone());
        let mut sums = [0.0; 4];
        for cell in 0..4096 {
            let x = d.point(cell * 3).factors;
            assert!((2.0..=3.0).contains(&x[0]));
            assert!((8.0..=8.6).contains(&x[2]));
            assert!(x[3] > 0.0);
            for j in 0..4 {
                sums[j] += x[j] / 4096.0;
            }
        }
        assert!((sums[0] - 2.5).abs() < 0.02, "{method:?} {sums:?}");
        assert!((sums[1] - 8.5).abs() < 0.03, "{method:?} {sums:?}");
        assert!(
            (sums[3] - (0.25f64 * 0.25 / 2.0).exp()).abs() < 0.02,
            "{method:?} {sums:?}"
        );
    }
}

#[test]
fn points_are_pure_functions_of_the_index() {
    let d = random(Method::Lhs, 50, vec![("a", unit()), ("b", unit())]);
    let forward: Vec<_> = (0..d.n_runs()).map(|r| d.point(r)).collect();
    for r in (0..d.n_runs()).rev() {
        assert_eq!(d.point(r), forward[r as usize]);
    }
}

#[test]
fn sensitivity_designs_are_study_designs_with_one_cell_per_run() {
    use slosh_sampler::DesignPlace;
    use slosh_sampler::analysis::morris::{MorrisDesign, MorrisSpec};
    use slosh_sampler::analysis::sensitivity::{SaltelliDesign, SaltelliSpec};
    let u = |lo: f64, hi: f64| Distribution::Uniform { lo, hi };
    let factors = vec![
        ("a".to_string(), u(0.0, 1.0)),
        ("b".to_string(), u(2.0, 5.0)),
    ];
    let mut spec = SaltelliSpec::new(factors.clone(), 16);
    spec.scrambles = 3;
    spec.second_order = true;
    let known = |_: &str| true;
    let d = Design::new(&DesignSpec::Saltelli(spec.clone()), 1, 9, &known).unwrap();
    let s = SaltelliDesign::new(&spec, 9, &known).unwrap();
    assert_eq!(d.n_runs(), 16 * 6 * 3);
    assert_eq!((d.n_cells(), d.replicates()), (d.n_runs(), 1));
    for run in 0..d.n_runs() {
        let (p, q) = (d.point(run), s.point(run));
        assert_eq!((p.cell, p.replicate, p.seed), (run, 0, q.seed));
        assert_eq!(p.factors, q.factors);
        assert_eq!(p.place, Some(DesignPlace::Saltelli(q.place)));
    }
    let m = MorrisSpec::new(factors, 5);
    let d = Design::new(&DesignSpec::Morris(m.clone()), 1, 9, &known).unwrap();
    let md = MorrisDesign::new(&m, 9, &known).unwrap();
    assert_eq!(d.n_runs(), 15);
    for run in 0..d.n_runs() {
        let (p, q) = (d.point(run), md.point(run));
        assert_eq!(p.factors, q.factors);
        assert_eq!(p.place, Some(DesignPlace::Morris(q.place)));
    }
    // Grids and random designs carry no place; sensitivity designs take no replicates.
    let g = Design::new(&DesignSpec::Single, 2, 9, &known).unwrap();
    assert_eq!(g.point(1).place, None);
    let e = Design::new(&DesignSpec::Morris(m), 2, 9, &known).unwrap_err();
    assert!(e.to_string().contains("design.replicates"), "{e}");
}
