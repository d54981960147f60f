//! A run's randomness as standard normals: the map u -> inputs reproduces plain Monte Carlo
//! bit for bit, the speed floor is the support, factors go through their inverse CDFs.

use std::path::Path;

use slosh_sampler::normals::{NormalInputs, draw_normals, std_normal_cdf, std_normal_quantile};
use slosh_sampler::speed::{Hermite, RandomProfile};
use slosh_sampler::{
    Distribution, FactorDistribution, InputBuffers, ManeuverKind, ManeuverSpec, SamplerError,
    rng_from_seed, run_seed,
};

fn winding(cov: f64, v_min_fraction: f64) -> ManeuverSpec {
    let mut s = ManeuverSpec::new(ManeuverKind::WindingRoad);
    s.set_param("speed_cov", cov).unwrap();
    s.set_param("v_min_fraction", v_min_fraction).unwrap();
    s
}

fn assert_same_inputs(a: &InputBuffers, b: &InputBuffers) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.s), bits(&b.s));
    assert_eq!(bits(&a.v), bits(&b.v));
    assert_eq!(bits(&a.a_roll), bits(&b.a_roll));
    assert_eq!(bits(&a.a_pitch), bits(&b.a_pitch));
    assert_eq!(a.roll_breakpoints, b.roll_breakpoints);
    assert_eq!(a.pitch_breakpoints, b.pitch_breakpoints);
}

/// Monte Carlo's draw is "draw u from the run stream until it is in the support, then map":
/// the same inputs bit for bit, including runs whose first profiles were redrawn.
#[test]
fn mapping_normals_drawn_from_the_run_stream_reproduces_monte_carlo() {
    // COV 0.3 with a floor at 55 % of the mean binds often; COV 0.1 at the default never.
    for (cov, floor, expect_redraws) in [(0.1, 0.2, false), (0.3, 0.55, true)] {
        let spec = winding(cov, floor);
        let maneuver = spec.build().unwrap();
        let inputs = NormalInputs::new(&spec, Path::new("."), &[]).unwrap();
        assert_eq!(inputs.len(), inputs.profile_len());
        let (mut mc, mut mapped) = (InputBuffers::default(), InputBuffers::default());
        let mut redrawn = 0;
        for run in 0..30 {
            let seed = run_seed(11, run);
            let mc_stats = maneuver
                .generate(0.01, &mut rng_from_seed(seed), &mut mc)
                .unwrap();
            let mut rng = rng_from_seed(seed);
            let mut u = Vec::new();
            let mut draws = 0;
            loop {
                draw_normals(&mut rng, inputs.len(), &mut u);
                draws += 1;
                if inputs.in_support(&u).unwrap() {
                    break;
                }
                // Outside the support, generating is an error that says why.
                let e = inputs.generate(&u, 0.01, &mut mapped).unwrap_err();
                assert!(matches!(e, SamplerError::OutsideSupport { .. }), "{e}");
            }
            redrawn += usize::from(draws > 1);
            let stats = inputs.generate(&u, 0.01, &mut mapped).unwrap();
            assert_eq!(stats, mc_stats, "run {run}");
            assert_same_inputs(&mc, &mapped);
        }
        assert_eq!(
            redrawn > 0,
            expect_redraws,
            "cov {cov}: {redrawn} runs redrawn"
        );
    }
}

#[test]
fn profile_map_is_one_attempt_of_draw() {
    let p = RandomProfile {
        mean: 8.0,
        cov: 0.12,
        correlation_length: 30.0,
        v_min_fraction: 0.2,
    };
    let road = 400.0;
    let (mut drawn, mut mapped) = (Hermite::default(), Hermite::default());
    for seed in 0..10 {
        let stats = p.draw(road, &mut rng_from_seed(seed), &mut drawn).unwrap();
        let mut u = Vec::new();
        draw_normals(&mut rng_from_seed(seed), p.noise_len(road), &mut u);
        assert_eq!(p.profile_from_normals(road, &u, &mut mapped), Some(stats));
        assert_eq!(drawn, mapped);
        // Normals beyond the noise length drive nothing.
        u.extend([5.0, -3.0]);
        p.profile_from_normals(road, &u, &mut mapped).unwrap();
        assert_eq!(drawn, mapped);
    }
    // Noise that is zero but for one deep kick gives a profile with one deep dip: at COV 0.3
    // and a floor at half the mean it falls below the floor, outside the support.
    let p = RandomProfile {
        cov: 0.3,
        v_min_fraction: 0.5,
        ..p
    };
    let mut u = vec![0.0; p.noise_len(road)];
    u[40] = -40.0;
    assert_eq!(p.profile_from_normals(road, &u, &mut mapped), None);
    assert!(mapped.min_value() < p.v_min());
}

#[test]
fn factors_go_through_phi_then_the_inverse_cdf() {
    let key = "design.factors.\"x\"";
    let normal = FactorDistribution::new(
        &Distribution::Normal {
            mean: 2.0,
            sd: 0.5,
            truncate: None,
        },
        key,
    )
    .unwrap();
    let uniform =
        FactorDistribution::new(&Distribution::Uniform { lo: 1.0, hi: 3.0 }, key).unwrap();
    let lognormal = FactorDistribution::new(
        &Distribution::LogNormal {
            mu_log: 0.1,
            sd_log: 0.3,
        },
        key,
    )
    .unwrap();
    let truncated = FactorDistribution::new(
        &Distribution::Normal {
            mean: 0.0,
            sd: 1.0,
            truncate: Some((-1.0, 2.0)),
        },
        key,
    )
    .unwrap();
    for &u in &[-9.0, -3.0, -1.0, -0.2, 0.0, 0.7, 2.5, 9.0] {
        assert_eq!(normal.from_standard_normal(u), 2.0 + 0.5 * u);
        assert_eq!(lognormal.from_standard_normal(u), (0.1 + 0.3 * u).exp());
        let p = std_normal_cdf(u);
        let x = uniform.from_standard_normal(u);
        assert!((x - (1.0 + 2.0 * p)).abs() < 1e-14, "uniform at {u}: {x}");
        let t = truncated.from_standard_normal(u);
        assert!((-1.0..=2.0).contains(&t));
        assert!((t - truncated.quantile(p)).abs() < 1e-9, "truncated at {u}");
    }
    assert_eq!(uniform.from_standard_normal(0.0), 2.0);
    // Far tails, where Phi(u) rounds to 1, stay finite and inside the bounds.
    for u in [8.5, 12.0, 40.0] {
        assert!(uniform.from_standard_normal(u) <= 3.0);
        assert!(uniform.from_standard_normal(-u) >= 1.0);
        let t = truncated.from_standard_normal(u);
        assert!(
            t.is_finite() && t <= 2.0 && t > 1.99,
            "truncated at {u}: {t}"
        );
    }
    assert!((std_normal_quantile(std_normal_cdf(1.3)) - 1.3).abs() < 1e-13);
}

#[test]
fn layout_puts_the_noise_first_then_one_normal_per_factor() {
    let spec = winding(0.1, 0.2);
    let factors = vec![
        (
            "maneuver.mean_speed".to_string(),
            Distribution::Normal {
                mean: 8.5,
                sd: 0.3,
                truncate: None,
            },
        ),
        (
            "tank.fill".to_string(),
            Distribution::Uniform { lo: 0.4, hi: 0.8 },
        ),
    ];
    let inputs = NormalInputs::new(&spec, Path::new("."), &factors).unwrap();
    let alone = NormalInputs::new(&spec, Path::new("."), &[]).unwrap();
    assert!(inputs.profile_len() >= alone.profile_len());
    assert_eq!(inputs.len(), inputs.profile_len() + 2);
    assert_eq!(inputs.factor_names(), ["maneuver.mean_speed", "tank.fill"]);
    let mut u = Vec::new();
    draw_normals(&mut rng_from_seed(3), inputs.len(), &mut u);
    let k = inputs.profile_len();
    u[k] = 1.0;
    u[k + 1] = 0.0;
    let values = inputs.factor_values(&u);
    assert_eq!(values[0], 8.5 + 0.3);
    assert!((values[1] - 0.6).abs() < 1e-15);
    // The mean-speed factor reaches the manoeuvre; the tank factor is left to the caller.
    let m = inputs.maneuver(&u).unwrap();
    assert!((m.reference_speed() - 8.8).abs() < 1e-12);
    let mut buf = InputBuffers::default();
    if inputs.in_support(&u).unwrap() {
        let st = inputs.generate(&u, 0.01, &mut buf).unwrap();
        assert!((st.speed_mean - 8.8).abs() < 1e-12);
        assert!((st.speed_cov - 0.1).abs() < 1e-12);
    }
}

#[test]
fn a_factor_that_changes_the_grid_is_sized_by_its_probes() {
    let spec = winding(0.1, 0.2);
    let factors = vec![(
        "maneuver.correlation_length".to_string(),
        Distribution::Uniform { lo: 20.0, hi: 80.0 },
    )];
    let inputs = NormalInputs::new(&spec, Path::new("."), &factors).unwrap();
    let mut short = spec.clone();
    short.set_param("correlation_length", 20.0).unwrap();
    let short_len = NormalInputs::new(&short, Path::new("."), &[])
        .unwrap()
        .profile_len();
    // The shortest correlation length has the finest grid: the block is sized for it.
    assert_eq!(inputs.profile_len(), short_len);
    let mut buf = InputBuffers::default();
    for seed in 0..8 {
        let mut u = Vec::new();
        draw_normals(&mut rng_from_seed(seed), inputs.len(), &mut u);
        if inputs.in_support(&u).unwrap() {
            inputs.generate(&u, 0.02, &mut buf).unwrap();
            assert!(buf.v.iter().all(|v| v.is_finite() && *v > 0.0));
        }
    }
}

#[test]
fn a_study_without_randomness_is_an_error() {
    let mut brake = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    brake.set_param("radius", 287.0).unwrap();
    for spec in [
        brake.clone(),
        winding(0.0, 0.2),
        ManeuverSpec::new(ManeuverKind::WindingRoad),
    ] {
        let e = NormalInputs::new(&spec, Path::new("."), &[]).unwrap_err();
        assert!(
            e.to_string().starts_with("design.method = \"subset\""),
            "{e}"
        );
    }
    // A random factor alone is randomness enough (and a brake-in-turn has no noise).
    let f = vec![(
        "maneuver.deceleration".to_string(),
        Distribution::Uniform { lo: 2.0, hi: 4.0 },
    )];
    let spec = brake;
    let inputs = NormalInputs::new(&spec, Path::new("."), &f).unwrap();
    assert_eq!((inputs.profile_len(), inputs.len()), (0, 1));
    let mut buf = InputBuffers::default();
    assert!(inputs.in_support(&[0.3]).unwrap());
    inputs.generate(&[0.3], 0.01, &mut buf).unwrap();
    let mut direct = spec.clone();
    direct
        .set_param("deceleration", inputs.factor_values(&[0.3])[0])
        .unwrap();
    let mut want = InputBuffers::default();
    direct
        .build()
        .unwrap()
        .generate(0.01, &mut rng_from_seed(0), &mut want)
        .unwrap();
    assert_same_inputs(&want, &buf);
}

/// Runs mapped from normals and simulated in SIMD lanes are, run for run, what generating
/// them alone and simulating them gives; a `u` outside the support is an error in its slot
/// and leaves the others alone.
#[test]
fn simulate_batch_equals_runs_generated_and_simulated_alone() {
    use slosh_core::{Cargo, Preset, Simulator, SolverSettings, TankerModel};
    use slosh_sampler::PathMetrics;
    let (vehicle, tank) = Preset::PaperTable1.params();
    let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
    let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
    let spec = winding(0.3, 0.55);
    let inputs = NormalInputs::new(&spec, Path::new("."), &[]).unwrap();
    let maneuver = inputs.maneuver(&vec![0.0; inputs.len()]).unwrap();
    let mut us: Vec<Vec<f64>> = Vec::new();
    let mut outside = 0;
    for run in 0..40 {
        let mut u = Vec::new();
        draw_normals(&mut rng_from_seed(run_seed(3, run)), inputs.len(), &mut u);
        let inside = inputs.in_support(&u).unwrap();
        if inside || outside == 0 {
            outside += usize::from(!inside);
            us.push(u);
        }
        if us.len() == 7 && outside == 1 {
            break;
        }
    }
    assert_eq!(
        (us.len(), outside),
        (7, 1),
        "a batch with one run outside the support"
    );
    let views: Vec<&[f64]> = us.iter().map(Vec::as_slice).collect();
    let mut buffers = vec![InputBuffers::default(); us.len()];
    let batch = inputs.simulate_batch(&maneuver, &views, &sim, &mut buffers);
    let mut alone = InputBuffers::default();
    for (u, got) in us.iter().zip(&batch) {
        let dt = sim.settings().dt;
        match inputs.generate_on(&maneuver, u, dt, &mut alone) {
            Ok(stats) => {
                let got = got.as_ref().unwrap();
                assert_eq!(got.stats, stats);
                let m = sim.run(&alone.excitation(), &mut ()).unwrap();
                assert_eq!(
                    got.outcome.as_ref().unwrap(),
                    &PathMetrics::locate(m, &alone)
                );
            }
            Err(e) => {
                assert!(matches!(e, SamplerError::OutsideSupport { .. }));
                assert!(matches!(got, Err(SamplerError::OutsideSupport { .. })));
            }
        }
    }
}

/// `simulate_batch_of` gives each run, with its own manoeuvre (factors on the mean speed, the
/// speed COV and the road's radii, so profiles of different lengths share the lanes) and its own plant (a fill
/// per run), exactly what `generate_on` and `Simulator::run` give it alone; a run outside the
/// support and a batch with a run of another scheme (RK4), which cannot share the lanes, included.
#[test]
fn simulate_batch_of_equals_runs_with_their_own_manoeuvre_and_plant_alone() {
    use slosh_core::{Cargo, Preset, Scheme, Simulator, SolverSettings, TankerModel};
    use slosh_sampler::PathMetrics;
    let factors = [
        (
            "maneuver.mean_speed_kmh".to_string(),
            Distribution::Uniform { lo: 26.0, hi: 34.0 },
        ),
        (
            "maneuver.speed_cov".to_string(),
            Distribution::Uniform { lo: 0.1, hi: 0.3 },
        ),
        (
            "maneuver.radius_scale".to_string(),
            Distribution::Uniform { lo: 0.8, hi: 1.2 },
        ),
    ];
    let inputs = NormalInputs::new(&winding(0.2, 0.55), Path::new("."), &factors).unwrap();
    let (vehicle, tank) = Preset::PaperTable1.params();
    let mut us: Vec<Vec<f64>> = Vec::new();
    let mut outside = 0;
    for run in 0..60 {
        let mut u = Vec::new();
        draw_normals(&mut rng_from_seed(run_seed(5, run)), inputs.len(), &mut u);
        let inside = inputs.in_support(&u).unwrap();
        if inside || outside == 0 {
            outside += usize::from(!inside);
            us.push(u);
        }
        if us.len() == 8 && outside == 1 {
            break;
        }
    }
    assert_eq!((us.len(), outside), (8, 1), "a batch with one run outside");
    let maneuvers: Vec<_> = us.iter().map(|u| inputs.maneuver(u).unwrap()).collect();
    let plant = |k: usize, scheme: Scheme| {
        let mut tank = tank;
        tank.fill = 0.35 + 0.05 * k as f64;
        let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
        let settings = SolverSettings {
            scheme,
            ..SolverSettings::default()
        };
        Simulator::new(&model, settings).unwrap()
    };
    let exact: Vec<Simulator> = (0..us.len()).map(|k| plant(k, Scheme::ExactFoh)).collect();
    let mut mixed = exact.clone();
    mixed[3] = plant(3, Scheme::Rk4);
    let views: Vec<&[f64]> = us.iter().map(Vec::as_slice).collect();
    let mut alone = InputBuffers::default();
    for sims in [&exact, &mixed] {
        let runs: Vec<_> = maneuvers.iter().zip(sims.iter()).collect();
        let mut buffers = vec![InputBuffers::default(); us.len()];
        let batch = inputs.simulate_batch_of(&runs, &views, &mut buffers);
        for (((u, m), sim), got) in us.iter().zip(&maneuvers).zip(sims.iter()).zip(&batch) {
            match inputs.generate_on(m, u, sim.settings().dt, &mut alone) {
                Ok(stats) => {
                    let got = got.as_ref().unwrap();
                    assert_eq!(got.stats, stats);
                    let metrics = sim.run(&alone.excitation(), &mut ()).unwrap();
                    assert_eq!(
                        got.outcome.as_ref().unwrap(),
                        &PathMetrics::locate(metrics, &alone)
                    );
                }
                Err(e) => {
                    assert!(matches!(e, SamplerError::OutsideSupport { .. }), "{e}");
                    assert!(matches!(got, Err(SamplerError::OutsideSupport { .. })));
                }
            }
        }
    }
    // The lanes held runs of different lengths.
    let lengths: Vec<f64> = maneuvers.iter().map(|m| m.reference_speed()).collect();
    assert!(
        lengths.iter().any(|&v| (v - lengths[0]).abs() > 0.3),
        "{lengths:?}"
    );
}
