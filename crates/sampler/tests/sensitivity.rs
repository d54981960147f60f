//! Sensitivity designs and estimators: analytic test functions through the crate's own
//! Saltelli and Morris designs, the estimators' refusals, and equality with SALib.

use std::f64::consts::PI;
use std::io::Write;
use std::path::Path;
use std::process::Command;

use slosh_sampler::Distribution;
use slosh_sampler::analysis::morris::{
    MorrisDesign, MorrisOptions, MorrisPlace, MorrisSpec, morris_analyze,
};
use slosh_sampler::analysis::sensitivity::{
    AnalysisError, Block, SaltelliDesign, SaltelliLayout, SaltelliPlace, SaltelliSpec,
    SobolIndices, SobolOptions, resample_indices, sobol_analyze,
};

fn any_key(_: &str) -> bool {
    true
}

fn uniform_factors(d: usize, lo: f64, hi: f64) -> Vec<(String, Distribution)> {
    (0..d)
        .map(|i| (format!("x{i}"), Distribution::Uniform { lo, hi }))
        .collect()
}

fn ishigami(x: &[f64]) -> f64 {
    let (a, b) = (7.0, 0.1);
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

const ISHIGAMI_S1: [f64; 3] = [0.313905, 0.442411, 0.0];
const ISHIGAMI_ST: [f64; 3] = [0.557589, 0.442411, 0.243684];

/// Sobol' g-function on [0, 1]^D.
fn g_function(a: &[f64], x: &[f64]) -> f64 {
    a.iter()
        .zip(x)
        .map(|(a, x)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a))
        .product()
}

/// Analytic `(S1, ST, V_i / V, V)` of the g-function.
fn g_function_indices(a: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let vi: Vec<f64> = a.iter().map(|a| 1.0 / (3.0 * (1.0 + a).powi(2))).collect();
    let v = vi.iter().map(|v| 1.0 + v).product::<f64>() - 1.0;
    let s1 = vi.iter().map(|v_i| v_i / v).collect();
    let st = (0..a.len())
        .map(|i| {
            let others: f64 = (0..a.len())
                .filter(|&j| j != i)
                .map(|j| 1.0 + vi[j])
                .product();
            vi[i] * others / v
        })
        .collect();
    (s1, st, vi.iter().map(|x| x / v).collect())
}

fn run_saltelli(design: &SaltelliDesign, f: &dyn Fn(&[f64]) -> f64) -> Vec<(SaltelliPlace, f64)> {
    (0..design.n_runs())
        .map(|run| {
            let p = design.point(run);
            (p.place, f(&p.factors))
        })
        .collect()
}

fn no_bootstrap() -> SobolOptions {
    SobolOptions {
        resamples: 0,
        ..SobolOptions::default()
    }
}

#[test]
fn ishigami_indices_within_0_01_at_8192() {
    let spec = SaltelliSpec::new(uniform_factors(3, -PI, PI), 8192);
    let design = SaltelliDesign::new(&spec, 2024, &any_key).unwrap();
    assert_eq!(design.n_runs(), 8192 * 5);
    let si = sobol_analyze(
        &design.layout(),
        run_saltelli(&design, &ishigami),
        &no_bootstrap(),
    )
    .unwrap();
    for i in 0..3 {
        let (s1, st) = (si.s1[i].value, si.st[i].value);
        assert!((s1 - ISHIGAMI_S1[i]).abs() < 0.01, "S1[{i}] = {s1}");
        assert!((st - ISHIGAMI_ST[i]).abs() < 0.01, "ST[{i}] = {st}");
        assert!(si.s1[i].conf.is_nan() && si.s1[i].scrambles.is_none());
    }
}

#[test]
fn g_function_indices_within_0_01_at_8192() {
    let a = [0.0, 0.5, 3.0, 9.0, 99.0];
    let (s1_true, st_true, _) = g_function_indices(&a);
    let spec = SaltelliSpec::new(uniform_factors(a.len(), 0.0, 1.0), 8192);
    let design = SaltelliDesign::new(&spec, 7, &any_key).unwrap();
    let si = sobol_analyze(
        &design.layout(),
        run_saltelli(&design, &|x| g_function(&a, x)),
        &no_bootstrap(),
    )
    .unwrap();
    for i in 0..a.len() {
        let (s1, st) = (si.s1[i].value, si.st[i].value);
        assert!(
            (s1 - s1_true[i]).abs() < 0.01,
            "S1[{i}] = {s1}, want {}",
            s1_true[i]
        );
        assert!(
            (st - st_true[i]).abs() < 0.01,
            "ST[{i}] = {st}, want {}",
            st_true[i]
        );
    }
}

#[test]
fn scramble_interval_covers_the_truth_and_is_narrow() {
    let mut spec = SaltelliSpec::new(uniform_factors(3, -PI, PI), 8192);
    spec.scrambles = 8;
    let design = SaltelliDesign::new(&spec, 11, &any_key).unwrap();
    let options = SobolOptions {
        resamples: 100,
        confidence: 0.99,
        seed: 5,
    };
    let si = sobol_analyze(&design.layout(), run_saltelli(&design, &ishigami), &options).unwrap();
    for (name, est, truth) in [("S1", &si.s1, ISHIGAMI_S1), ("ST", &si.st, ISHIGAMI_ST)] {
        for i in 0..3 {
            let scr = est[i]
                .scrambles
                .as_ref()
                .expect("R > 1 gives a scramble interval");
            assert_eq!(scr.values.len(), 8);
            assert!(
                (scr.mean - truth[i]).abs() <= scr.conf,
                "{name}[{i}]: {} +- {} misses {}",
                scr.mean,
                scr.conf,
                truth[i]
            );
            // An interval that covers by being huge would prove nothing.
            assert!(scr.conf < 0.01, "{name}[{i}]: half-width {}", scr.conf);
            assert!(est[i].conf > 0.0 && est[i].conf.is_finite());
            // The pooled estimate uses all 8 N base points.
            assert!((est[i].value - truth[i]).abs() < 0.01);
        }
    }
}

#[test]
fn second_order_indices_of_known_interactions() {
    // Ishigami: the only interaction is x0-x2, S_02 = ST_0 - S_0.
    let mut spec = SaltelliSpec::new(uniform_factors(3, -PI, PI), 8192);
    spec.second_order = true;
    let design = SaltelliDesign::new(&spec, 3, &any_key).unwrap();
    assert_eq!(design.n_runs(), 8192 * 8);
    let si = sobol_analyze(
        &design.layout(),
        run_saltelli(&design, &ishigami),
        &no_bootstrap(),
    )
    .unwrap();
    let want = [
        (0, 1, 0.0),
        (0, 2, ISHIGAMI_ST[0] - ISHIGAMI_S1[0]),
        (1, 2, 0.0),
    ];
    assert_eq!(si.s2.len(), 3);
    for (pair, (i, j, s)) in si.s2.iter().zip(want) {
        assert_eq!((pair.i, pair.j), (i, j));
        assert!(
            (pair.estimate.value - s).abs() < 0.02,
            "S2[{i}{j}] = {}, want {s}",
            pair.estimate.value
        );
    }
    // g-function: S_ij = V_i V_j / V.
    let a = [0.0, 0.5, 3.0];
    let (_, _, vi) = g_function_indices(&a);
    let v: f64 = {
        let raw: Vec<f64> = a.iter().map(|a| 1.0 / (3.0 * (1.0 + a).powi(2))).collect();
        raw.iter().map(|x| 1.0 + x).product::<f64>() - 1.0
    };
    let mut spec = SaltelliSpec::new(uniform_factors(3, 0.0, 1.0), 8192);
    spec.second_order = true;
    let design = SaltelliDesign::new(&spec, 4, &any_key).unwrap();
    let si = sobol_analyze(
        &design.layout(),
        run_saltelli(&design, &|x| g_function(&a, x)),
        &no_bootstrap(),
    )
    .unwrap();
    for pair in &si.s2 {
        let want = vi[pair.i] * vi[pair.j] * v;
        assert!(
            (pair.estimate.value - want).abs() < 0.02,
            "S2[{}{}] = {}, want {want}",
            pair.i,
            pair.j,
            pair.estimate.value
        );
    }
    assert!(
        si.s2[0].estimate.value > 0.05,
        "the x0-x1 interaction is seen"
    );
}

#[test]
fn bootstrap_is_reproducible_for_a_seed() {
    let spec = SaltelliSpec::new(uniform_factors(3, -PI, PI), 512);
    let design = SaltelliDesign::new(&spec, 1, &any_key).unwrap();
    let rows = run_saltelli(&design, &ishigami);
    let options = |seed| SobolOptions {
        resamples: 200,
        confidence: 0.95,
        seed,
    };
    let a = sobol_analyze(&design.layout(), rows.clone(), &options(9)).unwrap();
    let b = sobol_analyze(&design.layout(), rows.clone(), &options(9)).unwrap();
    let c = sobol_analyze(&design.layout(), rows, &options(10)).unwrap();
    assert_eq!(a, b);
    for i in 0..3 {
        assert_eq!(a.s1[i].value, c.s1[i].value);
        assert_ne!(a.s1[i].conf, c.s1[i].conf);
        assert!(
            a.s1[i].conf > 0.005 && a.s1[i].conf < 0.5,
            "{}",
            a.s1[i].conf
        );
    }
    // The replicates' draws are pinned: a change of stream would change every interval.
    let first: Vec<usize> = resample_indices(9, 0, 512).take(4).collect();
    assert_eq!(
        first,
        resample_indices(9, 0, 512).take(4).collect::<Vec<_>>()
    );
    assert_ne!(
        first,
        resample_indices(9, 1, 512).take(4).collect::<Vec<_>>()
    );
}

#[test]
fn any_order_of_the_rows_gives_the_same_indices() {
    let mut spec = SaltelliSpec::new(uniform_factors(3, -PI, PI), 64);
    spec.second_order = true;
    spec.scrambles = 3;
    let design = SaltelliDesign::new(&spec, 8, &any_key).unwrap();
    let rows = run_saltelli(&design, &ishigami);
    let options = SobolOptions {
        resamples: 20,
        ..SobolOptions::default()
    };
    let ordered = sobol_analyze(&design.layout(), rows.clone(), &options).unwrap();
    let mut shuffled = rows.clone();
    shuffled.reverse();
    shuffled.swap(0, 17);
    let reversed = sobol_analyze(&design.layout(), shuffled, &options).unwrap();
    assert_eq!(ordered, reversed);
}

#[test]
fn failed_missing_and_duplicated_runs_are_refused_by_name() {
    let spec = SaltelliSpec::new(uniform_factors(3, -PI, PI), 16);
    let design = SaltelliDesign::new(&spec, 8, &any_key).unwrap();
    let layout = design.layout();
    let rows = run_saltelli(&design, &ishigami);

    let mut failed = rows.clone();
    failed[7].1 = f64::NAN;
    failed[40].1 = f64::INFINITY;
    match sobol_analyze(&layout, failed, &no_bootstrap()) {
        Err(e @ AnalysisError::BadRuns { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("2 run(s) failed") && msg.contains("run 7, 40"),
                "{msg}"
            );
        }
        other => panic!("{other:?}"),
    }

    let mut missing = rows.clone();
    missing.remove(12);
    let e = sobol_analyze(&layout, missing, &no_bootstrap()).unwrap_err();
    assert!(
        e.to_string().contains("1 run(s) are missing: run 12"),
        "{e}"
    );

    let mut twice = rows.clone();
    twice.push(rows[3]);
    let e = sobol_analyze(&layout, twice, &no_bootstrap()).unwrap_err();
    assert!(
        matches!(e, AnalysisError::DuplicateRun { run: 3, .. }),
        "{e}"
    );

    let mut outside = rows.clone();
    outside[0].0.block = Block::BA(0);
    let e = sobol_analyze(&layout, outside, &no_bootstrap()).unwrap_err();
    assert!(matches!(e, AnalysisError::OutsideDesign { .. }), "{e}");

    let bad = SobolOptions {
        confidence: 1.0,
        ..SobolOptions::default()
    };
    assert!(sobol_analyze(&layout, rows, &bad).is_err());
}

#[test]
fn saltelli_design_shape_and_nets() {
    let mut spec = SaltelliSpec::new(uniform_factors(3, 0.0, 1.0), 32);
    spec.second_order = true;
    spec.scrambles = 2;
    let design = SaltelliDesign::new(&spec, 99, &any_key).unwrap();
    let layout = design.layout();
    assert_eq!(layout.runs_per_sample(), 8);
    assert_eq!(design.n_runs(), 2 * 32 * 8);
    let labels: Vec<String> = (0..8).map(|r| design.place(r).block.to_string()).collect();
    assert_eq!(
        labels,
        ["A", "AB_0", "AB_1", "AB_2", "BA_0", "BA_1", "BA_2", "B"]
    );
    for scramble in 0..2u64 {
        // A and B are nets: each coordinate has one point per interval of width 1/N.
        let mut a_cells = vec![vec![false; 32]; 3];
        let mut b_cells = vec![vec![false; 32]; 3];
        for sample in 0..32u64 {
            let run = |block| {
                layout
                    .run_index(&SaltelliPlace {
                        scramble,
                        sample,
                        block,
                    })
                    .unwrap()
            };
            let a = design.uniforms(run(Block::A));
            let b = design.uniforms(run(Block::B));
            for j in 0..3 {
                a_cells[j][(a[j] * 32.0) as usize] = true;
                b_cells[j][(b[j] * 32.0) as usize] = true;
                let ab = design.uniforms(run(Block::AB(j)));
                let ba = design.uniforms(run(Block::BA(j)));
                for k in 0..3 {
                    assert_eq!(ab[k], if k == j { b[k] } else { a[k] });
                    assert_eq!(ba[k], if k == j { a[k] } else { b[k] });
                }
            }
            assert!(a.iter().zip(&b).all(|(a, b)| a != b));
        }
        assert!(a_cells.iter().chain(&b_cells).all(|c| c.iter().all(|&x| x)));
    }
    // The two scrambles are different replicate designs.
    assert_ne!(design.uniforms(0), design.uniforms(32 * 8));
    // A run is computed from its index alone, identically each time, and maps the uniforms
    // through the inverse CDF.
    let p = design.point(77);
    assert_eq!(p, design.point(77));
    assert_eq!(p.factors, design.uniforms(77));
    assert_eq!(p.seed, slosh_sampler::run_seed(99, 77));
}

#[test]
fn saltelli_value_stability() {
    let spec = SaltelliSpec::new(
        vec![
            ("a".into(), Distribution::Uniform { lo: 0.0, hi: 1.0 }),
            (
                "b".into(),
                Distribution::Normal {
                    mean: 10.0,
                    sd: 2.0,
                    truncate: None,
                },
            ),
        ],
        16,
    );
    let design = SaltelliDesign::new(&spec, 42, &any_key).unwrap();
    // Pinned: the first runs of seed 42. A change here changes every study's design.
    let got: Vec<[f64; 2]> = (0..3)
        .map(|r| {
            let x = design.point(r).factors;
            [x[0], x[1]]
        })
        .collect();
    let pinned: [[f64; 2]; 3] = [
        [0.842194844619371, 9.464592770843035],
        [0.9556178509956226, 9.464592770843035],
        [0.842194844619371, 14.745679991104355],
    ];
    for (g, p) in got.iter().zip(&pinned) {
        assert!(
            (g[0] - p[0]).abs() < 1e-12 && (g[1] - p[1]).abs() < 1e-12,
            "{g:?} vs {p:?}"
        );
    }
}

#[test]
fn saltelli_spec_errors() {
    let spec = SaltelliSpec::new(uniform_factors(2, 0.0, 1.0), 1000);
    let e = SaltelliDesign::new(&spec, 0, &any_key).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("design.samples = 1000") && msg.contains("power of two"),
        "{msg}"
    );
    assert!(msg.contains("512 or 1024"), "{msg}");
    let e = SaltelliDesign::new(&SaltelliSpec::new(vec![], 16), 0, &any_key).unwrap_err();
    assert!(e.to_string().contains("design.factors"), "{e}");
    let mut spec = SaltelliSpec::new(uniform_factors(2, 0.0, 1.0), 16);
    spec.scrambles = 0;
    assert!(SaltelliDesign::new(&spec, 0, &any_key).is_err());
    let spec = SaltelliSpec::new(uniform_factors(2, 0.0, 1.0), 1 << 17);
    assert!(SaltelliDesign::new(&spec, 0, &any_key).is_err());
    let spec = SaltelliSpec::new(uniform_factors(2, 0.0, 1.0), 16);
    let e = SaltelliDesign::new(&spec, 0, &|k| k != "x1").unwrap_err();
    assert!(e.to_string().contains("x1"), "{e}");
}

// ---------------------------------------------------------------------------------------
// Morris

#[test]
fn morris_on_linear_plus_one_interaction() {
    // y = 3 x0 - 2 x1 + 0.5 x2 + 4 x0 x3 + x3, x_i uniform on ranges of different widths.
    let ranges = [(0.0, 2.0), (-1.0, 1.0), (10.0, 14.0), (0.0, 1.0)];
    let factors = ranges
        .iter()
        .enumerate()
        .map(|(i, &(lo, hi))| (format!("x{i}"), Distribution::Uniform { lo, hi }))
        .collect();
    let f = |x: &[f64]| 3.0 * x[0] - 2.0 * x[1] + 0.5 * x[2] + 4.0 * x[0] * x[3] + x[3];
    let mut spec = MorrisSpec::new(factors, 40);
    spec.levels = 6;
    let design = MorrisDesign::new(&spec, 17, &any_key).unwrap();
    assert_eq!(design.n_runs(), 40 * 5);
    let rows: Vec<(MorrisPlace, f64)> = (0..design.n_runs())
        .map(|run| {
            let p = design.point(run);
            (p.place, f(&p.factors))
        })
        .collect();
    let m = morris_analyze(&design, rows, &MorrisOptions::default()).unwrap();
    let width = |i: usize| ranges[i].1 - ranges[i].0;
    // Linear factors: every elementary effect is slope * range, sigma 0.
    for (i, slope) in [(1, -2.0), (2, 0.5)] {
        let fi = &m.factors[i];
        assert!(
            (fi.mu - slope * width(i)).abs() < 1e-9,
            "mu[{i}] = {}",
            fi.mu
        );
        assert!((fi.mu_star - (slope * width(i)).abs()).abs() < 1e-9);
        assert!(fi.sigma.abs() < 1e-9 && fi.mu_star_conf.abs() < 1e-9);
    }
    // The interacting pair: EE_0 = range_0 (3 + 4 x3), EE_3 = range_3 (4 x0 + 1) with the
    // partner's value at the point where the factor moves.
    for t in 0..40u64 {
        let traj = design.trajectory(t);
        for (s, &i) in traj.order.iter().enumerate() {
            let partner = design.point(t * 5 + s as u64).factors[if i == 0 { 3 } else { 0 }];
            let want = match i {
                0 => width(0) * (3.0 + 4.0 * partner),
                3 => width(3) * (4.0 * partner + 1.0),
                1 => -2.0 * width(1),
                _ => 0.5 * width(2),
            };
            let got = m.effects[t as usize * 4 + i];
            assert!(
                (got - want).abs() < 1e-9,
                "EE[{t}][{i}] = {got}, want {want}"
            );
        }
    }
    assert!(m.factors[0].sigma > 0.5 && m.factors[3].sigma > 0.5);
    assert!(m.factors[0].mu_star_conf > 0.0);
    // With p = 6 levels the partner takes the values lo + range * k / 5.
    let e0: Vec<f64> = (0..40).map(|t| m.effects[t * 4]).collect();
    assert!(
        e0.iter().all(|e| {
            (0..6).any(|k| (e - width(0) * (3.0 + 4.0 * (k as f64 / 5.0))).abs() < 1e-9)
        })
    );
}

#[test]
fn morris_refuses_unbounded_factors_and_bad_levels() {
    let normal = vec![(
        "x0".to_string(),
        Distribution::Normal {
            mean: 0.0,
            sd: 1.0,
            truncate: None,
        },
    )];
    let e = MorrisDesign::new(&MorrisSpec::new(normal, 4), 0, &any_key).unwrap_err();
    assert!(e.to_string().contains("bounded"), "{e}");
    let mut spec = MorrisSpec::new(uniform_factors(2, 0.0, 1.0), 4);
    spec.levels = 5;
    assert!(MorrisDesign::new(&spec, 0, &any_key).is_err());
    let spec = MorrisSpec::new(uniform_factors(2, 0.0, 1.0), 1);
    assert!(MorrisDesign::new(&spec, 0, &any_key).is_err());
    let spec = MorrisSpec::new(uniform_factors(2, 0.0, 1.0), 3);
    let design = MorrisDesign::new(&spec, 0, &any_key).unwrap();
    let mut rows: Vec<(MorrisPlace, f64)> = (0..design.n_runs())
        .map(|r| (design.place(r), r as f64))
        .collect();
    rows[4].1 = f64::NAN;
    let e = morris_analyze(&design, rows, &MorrisOptions::default()).unwrap_err();
    assert!(e.to_string().contains("run 4"), "{e}");
}

// ---------------------------------------------------------------------------------------
// Equality with SALib

/// Runs `salib_check.py` on `dir`, or returns `None` (with a notice) when Python or SALib is
/// unavailable, unless `SLOSH_REQUIRE_PYTHON=1`, which makes that a failure.
fn salib(method: &str, dir: &Path) -> Option<serde_json::Value> {
    let python = std::env::var("SLOSH_PYTHON").unwrap_or_else(|_| "python3".into());
    let required = std::env::var("SLOSH_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    let probe = Command::new(&python)
        .args(["-c", "import SALib, numpy, scipy"])
        .output();
    if !probe.as_ref().is_ok_and(|o| o.status.success()) {
        let why = match &probe {
            Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
            Err(e) => e.to_string(),
        };
        assert!(
            !required,
            "SLOSH_REQUIRE_PYTHON=1 but {python} with SALib is not usable: {why}"
        );
        eprintln!("skipping the SALib comparison: {python} with SALib is not usable ({why})");
        return None;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/salib_check.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(method)
        .arg(dir)
        .output()
        .expect("run salib_check.py");
    assert!(
        out.status.success(),
        "salib_check.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("salib.json")).unwrap();
    Some(serde_json::from_str(&text).unwrap())
}

fn numbers(v: &serde_json::Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("no {key} in {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn assert_close(what: &str, ours: &[f64], theirs: &[f64]) {
    assert_eq!(ours.len(), theirs.len(), "{what}");
    for (i, (a, b)) in ours.iter().zip(theirs).enumerate() {
        assert!((a - b).abs() <= 1e-9, "{what}[{i}]: ours {a}, SALib {b}");
    }
}

fn write_resamples(dir: &Path, seed: u64, resamples: usize, n: usize) {
    let mut f = std::fs::File::create(dir.join("resamples.txt")).unwrap();
    for b in 0..resamples {
        let line: Vec<String> = resample_indices(seed, b, n)
            .map(|i| i.to_string())
            .collect();
        writeln!(f, "{}", line.join(" ")).unwrap();
    }
}

/// Writes the runs shuffled (a fixed permutation), so that the script must order them.
fn shuffled<T: Clone>(rows: &[T]) -> Vec<T> {
    let n = rows.len();
    let step = (0..)
        .map(|k| n / 2 + 1 + k)
        .find(|s| gcd(*s, n) == 1)
        .unwrap();
    (0..n).map(|i| rows[(i * step) % n].clone()).collect()
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn sobol_against_salib(second_order: bool, scrambles: u64) {
    let d = 4;
    let mut spec = SaltelliSpec::new(uniform_factors(d, 0.0, 1.0), 256);
    spec.second_order = second_order;
    spec.scrambles = scrambles;
    let design = SaltelliDesign::new(&spec, 31, &any_key).unwrap();
    let a = [0.0, 1.0, 4.5, 9.0];
    // A model with interactions and a non-zero mean, so the centring matters.
    let f = |x: &[f64]| g_function(&a, x) + 2.0 * x[0] * x[2] + 5.0;
    let rows = run_saltelli(&design, &f);
    let options = SobolOptions {
        resamples: 30,
        confidence: 0.9,
        seed: 77,
    };
    let ours: SobolIndices = sobol_analyze(&design.layout(), rows.clone(), &options).unwrap();

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("meta.json"),
        format!(
            "{{\"factors\": {d}, \"second_order\": {second_order}, \"confidence\": {}}}",
            options.confidence
        ),
    )
    .unwrap();
    let mut csv = String::from("scramble,sample,block,y\n");
    for (place, y) in shuffled(&rows) {
        csv += &format!(
            "{},{},{},{y:?}\n",
            place.scramble, place.sample, place.block
        );
    }
    std::fs::write(dir.path().join("runs.csv"), csv).unwrap();
    let bases = (scrambles * 256) as usize;
    write_resamples(dir.path(), options.seed, options.resamples, bases);
    let Some(theirs) = salib("sobol", dir.path()) else {
        return;
    };
    let pick = |v: &[slosh_sampler::analysis::sensitivity::IndexEstimate], conf: bool| {
        v.iter()
            .map(|e| if conf { e.conf } else { e.value })
            .collect::<Vec<_>>()
    };
    assert_close("S1", &pick(&ours.s1, false), &numbers(&theirs, "S1"));
    assert_close("ST", &pick(&ours.st, false), &numbers(&theirs, "ST"));
    assert_close(
        "S1_conf",
        &pick(&ours.s1, true),
        &numbers(&theirs, "S1_conf"),
    );
    assert_close(
        "ST_conf",
        &pick(&ours.st, true),
        &numbers(&theirs, "ST_conf"),
    );
    if second_order {
        let s2: Vec<f64> = ours.s2.iter().map(|p| p.estimate.value).collect();
        let s2c: Vec<f64> = ours.s2.iter().map(|p| p.estimate.conf).collect();
        assert_close("S2", &s2, &numbers(&theirs, "S2"));
        assert_close("S2_conf", &s2c, &numbers(&theirs, "S2_conf"));
    }
}

#[test]
fn sobol_equals_salib_first_order() {
    sobol_against_salib(false, 1);
}

#[test]
fn sobol_equals_salib_second_order_and_scrambles() {
    sobol_against_salib(true, 1);
    sobol_against_salib(true, 3);
}

#[test]
fn morris_equals_salib() {
    let ranges = [
        (0.0, 2.0),
        (-1.0, 1.0),
        (10.0, 14.0),
        (0.0, 1.0),
        (5.0, 6.0),
    ];
    let factors = ranges
        .iter()
        .enumerate()
        .map(|(i, &(lo, hi))| (format!("x{i}"), Distribution::Uniform { lo, hi }))
        .collect();
    let f = |x: &[f64]| x[0].sin() * x[3] + x[1] * x[1] + 0.1 * x[2] * x[4] + x[4].exp();
    let design = MorrisDesign::new(&MorrisSpec::new(factors, 25), 5, &any_key).unwrap();
    let points: Vec<_> = (0..design.n_runs()).map(|r| design.point(r)).collect();
    let options = MorrisOptions {
        resamples: 40,
        confidence: 0.95,
        seed: 3,
    };
    let ours = morris_analyze(
        &design,
        points.iter().map(|p| (p.place, f(&p.factors))),
        &options,
    )
    .unwrap();

    let dir = tempfile::tempdir().unwrap();
    let bounds: Vec<String> = ranges
        .iter()
        .map(|(lo, hi)| format!("[{lo:?}, {hi:?}]"))
        .collect();
    std::fs::write(
        dir.path().join("meta.json"),
        format!(
            "{{\"factors\": 5, \"levels\": {}, \"confidence\": {}, \"bounds\": [{}]}}",
            design.levels(),
            options.confidence,
            bounds.join(", ")
        ),
    )
    .unwrap();
    let mut csv = String::from("trajectory,step,x0,x1,x2,x3,x4,y\n");
    for p in shuffled(&points) {
        let x: Vec<String> = p.factors.iter().map(|v| format!("{v:?}")).collect();
        csv += &format!(
            "{},{},{},{:?}\n",
            p.place.trajectory,
            p.place.step,
            x.join(","),
            f(&p.factors)
        );
    }
    std::fs::write(dir.path().join("runs.csv"), csv).unwrap();
    write_resamples(dir.path(), options.seed, options.resamples, 25);
    let Some(theirs) = salib("morris", dir.path()) else {
        return;
    };
    let get = |k: fn(&slosh_sampler::analysis::morris::MorrisIndex) -> f64| {
        ours.factors.iter().map(k).collect::<Vec<_>>()
    };
    assert_close("mu", &get(|m| m.mu), &numbers(&theirs, "mu"));
    assert_close("mu_star", &get(|m| m.mu_star), &numbers(&theirs, "mu_star"));
    assert_close("sigma", &get(|m| m.sigma), &numbers(&theirs, "sigma"));
    assert_close(
        "mu_star_conf",
        &get(|m| m.mu_star_conf),
        &numbers(&theirs, "mu_star_conf"),
    );
}

#[test]
fn estimators_accept_a_layout_without_a_design() {
    // The runner can analyse from a layout alone (e.g. after `slosh merge`).
    let layout = SaltelliLayout::new(2, 3, false, 1).unwrap();
    let rows = (0..layout.n_runs()).map(|r| (layout.place(r), (r * r) as f64));
    let si = sobol_analyze(&layout, rows, &no_bootstrap()).unwrap();
    assert_eq!(si.s1.len(), 2);
    assert!(si.s1.iter().all(|e| e.value.is_finite()));
}
