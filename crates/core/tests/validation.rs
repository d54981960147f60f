//! Validation of the plant and the steppers against analytic solutions, independent
//! integrators and the check values of docs/model.md (computed independently of this code).

use nalgebra::{Matrix2, Vector2, Vector4};
use proptest::prelude::*;
use slosh_core::plane::{LinearPlane, PlaneParams};
use slosh_core::stepper::lagged_amplification_factor;
use slosh_core::*;

const DT: f64 = 0.005;

fn default_model(cargo: Cargo) -> TankerModel {
    let (v, t) = Preset::Default.params();
    TankerModel::new(&v, &t, cargo).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// Input histories built from closed forms, sampled on `t = n dt`.
struct Inputs {
    dt: f64,
    roll: Vec<f64>,
    pitch: Vec<f64>,
    roll_bp: Vec<Breakpoint>,
    pitch_bp: Vec<Breakpoint>,
}

impl Inputs {
    fn from_fn(dt: f64, duration: f64, f: impl Fn(f64) -> (f64, f64)) -> Self {
        let n = (duration / dt).round() as usize;
        let (roll, pitch) = (0..=n).map(|i| f(i as f64 * dt)).unzip();
        Self {
            dt,
            roll,
            pitch,
            roll_bp: vec![],
            pitch_bp: vec![],
        }
    }

    fn exc(&self) -> Excitation<'_> {
        Excitation {
            dt: self.dt,
            roll: Channel {
                samples: &self.roll,
                breakpoints: &self.roll_bp,
            },
            pitch: Channel {
                samples: &self.pitch,
                breakpoints: &self.pitch_bp,
            },
        }
    }
}

/// Braking at `decel` from `v0` at `t_brake` on a circle of radius `radius`, jumps off the grid.
fn braking_in_a_circle(dt: f64, duration: f64, with_breakpoints: bool) -> Inputs {
    braking_at(dt, duration, with_breakpoints, 1.2345)
}

fn braking_at(dt: f64, duration: f64, with_breakpoints: bool, t_brake: f64) -> Inputs {
    let (v0, decel, radius) = (30.0 / 3.6, 3.5, 50.0);
    let t_stop = t_brake + v0 / decel;
    let speed = move |t: f64| {
        if t < t_brake {
            v0
        } else {
            (v0 - decel * (t - t_brake)).max(0.0)
        }
    };
    let pitch = move |t: f64| {
        if (t_brake..t_stop).contains(&t) {
            decel
        } else {
            0.0
        }
    };
    let mut inp = Inputs::from_fn(dt, duration, |t| (speed(t).powi(2) / radius, pitch(t)));
    if with_breakpoints {
        for tb in [t_brake, t_stop] {
            let a = speed(tb).powi(2) / radius;
            // a_roll kinks (continuous), a_pitch jumps.
            inp.roll_bp.push(Breakpoint {
                t: tb,
                before: a,
                after: a,
            });
        }
        inp.pitch_bp.push(Breakpoint {
            t: t_brake,
            before: 0.0,
            after: decel,
        });
        inp.pitch_bp.push(Breakpoint {
            t: t_stop,
            before: decel,
            after: 0.0,
        });
    }
    inp
}

fn history(model: &TankerModel, scheme: Scheme, inputs: &Inputs) -> Vec<StepOutput> {
    let settings = SolverSettings {
        scheme,
        dt: inputs.dt,
        ..SolverSettings::default()
    };
    let sim = Simulator::new(model, settings).unwrap();
    let mut h = History::default();
    sim.run(&inputs.exc(), &mut h).unwrap();
    h.samples
}

/// Largest angle error (both planes, both coordinates) at the times `coarse` shares with `fine`.
fn max_angle_error(coarse: &[StepOutput], fine: &[StepOutput]) -> f64 {
    let ratio = (fine.len() - 1) / (coarse.len() - 1);
    coarse
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let f = &fine[i * ratio];
            assert!((c.t - f.t).abs() < 1e-9);
            [0, 2]
                .iter()
                .map(|&k| {
                    (c.roll[k] - f.roll[k])
                        .abs()
                        .max((c.pitch[k] - f.pitch[k]).abs())
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn observed_orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn derived_values_match_the_check_values() {
    let m = default_model(Cargo::Sloshing);
    assert!(close(m.slosh.cg_height, 1.6907, 1e-4));
    assert!(close(m.roll.pivot_height(), 2.5962, 1e-4));
    assert!(close(m.pitch.pivot_height(), 5.7602, 1e-4));
    assert!(close(m.roll.pivot_inertia(), 6145.0, 1e-6));
    assert!(close(m.pitch.pivot_inertia(), 5492.0, 1e-6));
    assert!(close(m.roll.net_stiffness(), 6.6326e6, 1e-4));
    assert!(close(m.pitch.net_stiffness(), 1.17413e8, 1e-5));
    let (fr, fp) = (m.roll.forcing(), m.pitch.forcing());
    assert!(close(fr[0], 13518.4, 1e-5) && close(fr[1], 43158.7, 1e-5));
    assert!(close(fp[0], 60753.3, 1e-5) && close(fp[1], 90393.5, 1e-5));
    assert!(close(m.roll.slosh_damping(), 1611.6, 1e-4));
    assert!(close(m.pitch.slosh_damping(), 15354.5, 1e-5));
    assert!(close(
        m.loads.front_static + m.loads.rear_static,
        185692.0,
        1e-6
    ));
}

#[test]
fn modes_match_the_check_values() {
    let check = |plane: &LinearPlane, expected: &[(f64, f64)]| {
        let modes = plane.modes();
        assert_eq!(modes.len(), expected.len());
        for (m, (f, z)) in modes.iter().zip(expected) {
            // Four significant digits, as printed.
            assert!(close(m.frequency, *f, 2.5e-4), "{m:?} vs {f}");
            assert!((m.damping_ratio - z).abs() < 1e-4, "{m:?} vs {z}");
        }
    };
    let (roll, pitch) = default_model(Cargo::Sloshing).linear_planes();
    check(&roll, &[(0.4852, 0.0200), (5.6452, 0.4683)]);
    check(&pitch, &[(0.2459, 0.0195), (23.389, 0.4892)]);
    let (roll, pitch) = default_model(Cargo::Rigid).linear_planes();
    check(&roll, &[(1.8736, 0.1566)]);
    check(&pitch, &[(7.8779, 0.1468)]);
}

#[test]
fn undamped_eigenfrequencies_are_the_roots_of_the_characteristic_polynomial() {
    let (mut v, mut t) = Preset::Default.params();
    v.roll_damping = 0.0;
    v.pitch_damping = 0.0;
    t.slosh_damping_ratio = 0.0;
    let model = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    for params in [&model.roll, &model.pitch] {
        // det(K - w^2 M) = 0 is a quadratic in w^2: solved here without the state matrix.
        let (m, k) = (params.mass_matrix(), params.stiffness_matrix());
        let qa = m.determinant();
        let qb = -(k[(0, 0)] * m[(1, 1)] + k[(1, 1)] * m[(0, 0)]);
        let qc = k.determinant();
        let disc = (qb * qb - 4.0 * qa * qc).sqrt();
        let mut w2 = [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)];
        w2.sort_by(f64::total_cmp);
        let modes = LinearPlane::new(params, Cargo::Sloshing).modes();
        for (mode, w2) in modes.iter().zip(w2) {
            let f = w2.sqrt() / (2.0 * std::f64::consts::PI);
            assert!(close(mode.frequency, f, 1e-9), "{} vs {f}", mode.frequency);
            assert!(mode.damping_ratio.abs() < 1e-9);
        }
    }
}

/// A model whose chassis inertia weakens the inertial coupling enough for the lagged
/// scheme to be stable (added-mass ratio `m_l L^2 / (J + m_l L^2)` of 0.3).
fn weakly_coupled_model() -> TankerModel {
    let (mut v, t) = Preset::Default.params();
    let base = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    let inertia_for = |p: &slosh_core::plane::PlaneParams| {
        let ml_l2 = p.liquid_mass * p.pivot_height().powi(2);
        ml_l2 * (1.0 / 0.3 - 1.0) - p.chassis_mass * p.chassis_cg_height.powi(2)
    };
    v.chassis_inertia_roll = inertia_for(&base.roll);
    v.chassis_inertia_pitch = inertia_for(&base.pitch);
    let m = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    for p in [&m.roll, &m.pitch] {
        let ml_l2 = p.liquid_mass * p.pivot_height().powi(2);
        assert!(close(ml_l2 / (p.pivot_inertia() + ml_l2), 0.3, 1e-9));
    }
    m
}

#[test]
fn constant_input_settles_to_the_static_deflection_for_every_stable_stepper() {
    let a = 0.05;
    let (mut v, mut t) = Preset::Default.params();
    t.slosh_damping_ratio = 0.3; // settle within the simulated time
    v.roll_damping *= 2.0;
    let stiff = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    let rigid = TankerModel::new(&v, &t, Cargo::Rigid).unwrap();
    let mut weak = weakly_coupled_model();
    weak = {
        let mut tank = weak.tank;
        tank.slosh_damping_ratio = 0.3;
        TankerModel::new(&weak.vehicle, &tank, Cargo::Sloshing).unwrap()
    };
    // Start from rest, then a constant input on both planes.
    let inputs = Inputs::from_fn(DT, 120.0, |t| if t > 0.0 { (a, a) } else { (0.0, 0.0) });
    let cases = [
        (&stiff, Scheme::ExactFoh, 1e-9),
        (&stiff, Scheme::ExactZoh, 1e-9),
        (&stiff, Scheme::Rk4, 2e-3), // the nonlinear equilibrium differs at second order
        (&rigid, Scheme::ExactFoh, 1e-9),
        (&rigid, Scheme::Rk4, 2e-3),
        (&weak, Scheme::PaperLagged, 1e-6),
    ];
    for (model, scheme, tol) in cases {
        let h = history(model, scheme, &inputs);
        let last = h.last().unwrap();
        for (params, y, moment) in [
            (&model.roll, last.roll, last.roll_moment),
            (&model.pitch, last.pitch, last.pitch_moment),
        ] {
            // Solve K q = F a independently of the plane's own static gain.
            let (k, f) = match model.cargo {
                Cargo::Sloshing => (params.stiffness_matrix(), params.forcing()),
                Cargo::Rigid => (
                    Matrix2::new(
                        params.rigid_net_stiffness(),
                        0.0,
                        0.0,
                        params.rigid_net_stiffness(),
                    ),
                    Vector2::new(params.rigid_forcing(), params.rigid_forcing()),
                ),
            };
            let q = k.lu().solve(&(f * a)).unwrap();
            let phi = LinearPlane::new(params, model.cargo).liquid_angle(&y);
            assert!(
                close(phi, q[0], tol),
                "{scheme:?} {:?}: phi {} vs {}",
                model.cargo,
                y[0],
                q[0]
            );
            assert!(
                close(y[2], q[1], tol),
                "{scheme:?}: theta {} vs {}",
                y[2],
                q[1]
            );
            assert!(
                close(moment, params.stiffness * q[1], tol),
                "{scheme:?}: moment"
            );
        }
    }
}

#[test]
fn the_exact_stepper_conserves_energy_without_damping() {
    let (mut v, mut t) = Preset::Default.params();
    v.roll_damping = 0.0;
    v.pitch_damping = 0.0;
    t.slosh_damping_ratio = 0.0;
    let model = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    // Released from the equilibrium of a 1 m/s^2 input that vanishes after the first sample.
    let inputs = Inputs::from_fn(
        DT,
        1e5 * DT,
        |t| if t == 0.0 { (1.0, 1.0) } else { (0.0, 0.0) },
    );
    let h = history(&model, Scheme::ExactFoh, &inputs);
    assert_eq!(h.len(), 100_001);
    let energy = |p: &slosh_core::plane::PlaneParams, y: &Vector4<f64>| {
        let q = Vector2::new(y[0], y[2]);
        let dq = Vector2::new(y[1], y[3]);
        0.5 * dq.dot(&(p.mass_matrix() * dq)) + 0.5 * q.dot(&(p.stiffness_matrix() * q))
    };
    for (params, pick) in [
        (
            &model.roll,
            (|s: &StepOutput| s.roll) as fn(&StepOutput) -> Vector4<f64>,
        ),
        (&model.pitch, |s: &StepOutput| s.pitch),
    ] {
        let e0 = energy(params, &pick(&h[1]));
        let worst = h[1..]
            .iter()
            .map(|s| (energy(params, &pick(s)) - e0).abs() / e0)
            .fold(0.0, f64::max);
        assert!(e0 > 0.0);
        assert!(worst < 1e-9, "relative energy drift {worst:e}");
    }
}

fn history_with(
    model: &TankerModel,
    scheme: Scheme,
    split_kinks: bool,
    inputs: &Inputs,
) -> Vec<StepOutput> {
    let settings = SolverSettings {
        scheme,
        dt: inputs.dt,
        split_kinks,
        ..SolverSettings::default()
    };
    let mut h = History::default();
    Simulator::new(model, settings)
        .unwrap()
        .run(&inputs.exc(), &mut h)
        .unwrap();
    h.samples
}

#[test]
fn first_order_hold_converges_at_second_order_and_zero_order_hold_at_first() {
    let model = default_model(Cargo::Sloshing);
    let duration = 8.0;
    let dts = [0.02, 0.01, 0.005, 0.0025];
    let smooth = |dt| {
        Inputs::from_fn(dt, duration, |t| {
            let w = 2.0 * std::f64::consts::PI;
            (
                0.8 * (0.7 * w * t).sin() + 0.3 * (1.9 * w * t).cos(),
                1.2 * (0.45 * w * t).sin(),
            )
        })
    };
    // The braking input's kinks (a_roll at braking onset and stop) are split here, so the
    // only error left is the hold's on the smooth pieces.
    let braking = |dt| braking_in_a_circle(dt, duration, true);
    let cases: [(&str, &dyn Fn(f64) -> Inputs); 2] = [("smooth", &smooth), ("braking", &braking)];
    for (name, make) in cases {
        let reference = history_with(&model, Scheme::ExactFoh, true, &make(1e-4));
        for (scheme, lo, hi) in [(Scheme::ExactFoh, 1.8, 2.2), (Scheme::ExactZoh, 0.85, 1.15)] {
            let errors: Vec<f64> = dts
                .iter()
                .map(|&dt| {
                    max_angle_error(&history_with(&model, scheme, true, &make(dt)), &reference)
                })
                .collect();
            let orders = observed_orders(&errors);
            for p in &orders {
                assert!(
                    *p > lo && *p < hi,
                    "{name} {scheme:?}: errors {errors:?}, orders {orders:?}"
                );
            }
        }
    }
}

/// Worst-case error over several braking times of the braking input, because where a
/// jump or kink falls inside its step changes the error (a jump mid-step almost cancels).
struct BrakingOnsets {
    model: TankerModel,
    onsets: Vec<f64>,
    /// Fine-step solutions with every breakpoint split: exact for the pieces.
    references: Vec<Vec<StepOutput>>,
}

impl BrakingOnsets {
    fn new(count: usize) -> Self {
        let model = default_model(Cargo::Sloshing);
        let onsets: Vec<f64> = (0..count).map(|k| 1.2 + 0.00237 * k as f64).collect();
        let references = onsets
            .iter()
            .map(|&tb| {
                history_with(
                    &model,
                    Scheme::ExactFoh,
                    true,
                    &braking_at(1e-4, 8.0, true, tb),
                )
            })
            .collect();
        Self {
            model,
            onsets,
            references,
        }
    }

    /// Largest angle error at step `dt` over all onsets.
    fn worst(&self, dt: f64, split_kinks: bool, with_breakpoints: bool) -> f64 {
        self.onsets
            .iter()
            .zip(&self.references)
            .map(|(&tb, r)| {
                let inputs = braking_at(dt, 8.0, with_breakpoints, tb);
                max_angle_error(
                    &history_with(&self.model, Scheme::ExactFoh, split_kinks, &inputs),
                    r,
                )
            })
            .fold(0.0, f64::max)
    }
}

#[test]
fn first_order_hold_stays_second_order_without_splitting_at_kinks() {
    // The default: steps are split at the jumps of a_pitch only; an unsplit kink adds a
    // local error that falls at second order in the worst case.
    let cases = BrakingOnsets::new(5);
    let errors: Vec<f64> = [0.01, 0.005, 0.0025]
        .iter()
        .map(|&dt| cases.worst(dt, false, true))
        .collect();
    for p in observed_orders(&errors) {
        assert!(p > 1.7 && p < 3.0, "errors {errors:?}");
    }
}

#[test]
fn without_breakpoints_a_jump_drops_first_order_hold_to_first_order() {
    // What the breakpoint handling is for: the same braking input, breakpoints withheld.
    let cases = BrakingOnsets::new(7);
    let dts = [0.01, 0.005, 0.0025];
    let errors: Vec<f64> = dts
        .iter()
        .map(|&dt| cases.worst(dt, false, false))
        .collect();
    for p in observed_orders(&errors) {
        assert!(p > 0.7 && p < 1.3, "errors {errors:?}");
    }
    for (dt, e) in dts.iter().zip(&errors) {
        assert!(
            *e > 10.0 * cases.worst(*dt, false, true),
            "breakpoints must matter at dt {dt}"
        );
    }
}

#[test]
fn splitting_at_kinks_makes_piecewise_linear_inputs_exact() {
    // A triangle pulse in both planes with its corners off the grid: first-order hold with
    // kink splitting integrates it exactly, so a coarse step matches a fine one to round-off.
    let model = default_model(Cargo::Sloshing);
    let corners = [0.5123, 1.3377, 2.0041];
    let tri = move |t: f64| {
        if t <= corners[0] || t >= corners[2] {
            0.0
        } else if t <= corners[1] {
            (t - corners[0]) / (corners[1] - corners[0])
        } else {
            (corners[2] - t) / (corners[2] - corners[1])
        }
    };
    let make = |dt| {
        let mut inp = Inputs::from_fn(dt, 6.0, |t| (2.0 * tri(t), 3.0 * tri(t)));
        for (k, &tc) in corners.iter().enumerate() {
            let v = [0.0, 1.0, 0.0][k];
            inp.roll_bp.push(Breakpoint {
                t: tc,
                before: 2.0 * v,
                after: 2.0 * v,
            });
            inp.pitch_bp.push(Breakpoint {
                t: tc,
                before: 3.0 * v,
                after: 3.0 * v,
            });
        }
        inp
    };
    let split = |inputs: &Inputs, split_kinks: bool| {
        let settings = SolverSettings {
            dt: inputs.dt,
            split_kinks,
            ..SolverSettings::default()
        };
        let mut h = History::default();
        Simulator::new(&model, settings)
            .unwrap()
            .run(&inputs.exc(), &mut h)
            .unwrap();
        h.samples
    };
    let reference = split(&make(1e-4), true);
    let exact = max_angle_error(&split(&make(0.02), true), &reference);
    let unsplit = max_angle_error(&split(&make(0.02), false), &reference);
    assert!(exact < 1e-12, "split: {exact:e}");
    assert!(
        unsplit > 1e3 * exact.max(1e-16),
        "without splitting: {unsplit:e}"
    );
}

#[test]
fn nonlinear_rk4_agrees_with_the_linear_exact_stepper_for_small_inputs() {
    let model = default_model(Cargo::Sloshing);
    let mut inputs = Inputs::from_fn(
        DT,
        20.0,
        |t| if t >= 1.0 { (0.05, 0.05) } else { (0.0, 0.0) },
    );
    inputs.roll_bp.push(Breakpoint {
        t: 1.0,
        before: 0.0,
        after: 0.05,
    });
    inputs.pitch_bp.push(Breakpoint {
        t: 1.0,
        before: 0.0,
        after: 0.05,
    });
    let exact = history(&model, Scheme::ExactFoh, &inputs);
    let rk4 = history(&model, Scheme::Rk4, &inputs);
    let mut worst = 0.0_f64;
    let mut peak = 0.0_f64;
    for (e, r) in exact.iter().zip(&rk4) {
        worst = worst
            .max((e.lltr_front - r.lltr_front).abs())
            .max((e.lltr_rear - r.lltr_rear).abs());
        peak = peak.max(e.lltr_front);
    }
    assert!(peak > 5e-3, "the input must load the axles ({peak})");
    assert!(worst < 1e-4, "LLTR difference {worst:e}");
}

#[test]
fn left_and_right_turns_mirror_each_other() {
    let model = default_model(Cargo::Sloshing);
    let left = braking_in_a_circle(DT, 10.0, true);
    let mut right = braking_in_a_circle(DT, 10.0, true);
    for a in right.roll.iter_mut() {
        *a = -*a;
    }
    for bp in right.roll_bp.iter_mut() {
        bp.before = -bp.before;
        bp.after = -bp.after;
    }
    for scheme in [Scheme::ExactFoh, Scheme::ExactZoh, Scheme::Rk4] {
        let l = history(&model, scheme, &left);
        let r = history(&model, scheme, &right);
        for (a, b) in l.iter().zip(&r) {
            assert_eq!([a.forces[0], a.forces[2]], [b.forces[1], b.forces[3]]);
            assert_eq!([a.forces[1], a.forces[3]], [b.forces[0], b.forces[2]]);
            assert_eq!(a.lltr_front, b.lltr_front);
            assert_eq!(a.lltr_rear, b.lltr_rear);
        }
    }
}

#[test]
fn the_lagged_scheme_converges_at_first_order_when_the_coupling_is_weak() {
    let model = weakly_coupled_model();
    for dt in [0.01, 0.005, 0.0025, 0.00125] {
        let (r, p) = lagged_amplification_factors(&model, dt);
        eprintln!("dt {dt}: {r} {p}");
    }
    let (r, p) = lagged_amplification_factors(&model, 0.005);
    assert!(r < 1.0 && p < 1.0, "weakly coupled: {r}, {p}");
    let make = |dt| {
        Inputs::from_fn(dt, 8.0, |t| {
            let w = 2.0 * std::f64::consts::PI;
            (0.8 * (0.7 * w * t).sin(), 1.2 * (0.45 * w * t).sin())
        })
    };
    let reference = history(&model, Scheme::ExactFoh, &make(1e-4));
    let errors: Vec<f64> = [0.01, 0.005, 0.0025]
        .iter()
        .map(|&dt| max_angle_error(&history(&model, Scheme::PaperLagged, &make(dt)), &reference))
        .collect();
    for p in observed_orders(&errors) {
        assert!(p > 0.8 && p < 1.2, "errors {errors:?}");
    }
}

#[test]
fn the_lagged_scheme_is_unstable_for_the_default_vehicle() {
    let model = default_model(Cargo::Sloshing);
    let (r, p) = lagged_amplification_factors(&model, DT);
    assert!(r > 1.0 && p > 1.0, "{r}, {p}");
    // The check values of docs/model.md (1.0303, 1.0647) leave the slosh damper out.
    let (v, mut t) = Preset::Default.params();
    t.slosh_damping_ratio = 0.0;
    let undamped = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    let (r0, p0) = lagged_amplification_factors(&undamped, DT);
    assert!(
        (r0 - 1.0303).abs() < 5e-5 && (p0 - 1.0647).abs() < 5e-5,
        "{r0}, {p0}"
    );
    // Pitch is unstable even at 0.1 ms.
    assert!(lagged_amplification_factor(&model.pitch, Cargo::Sloshing, 1e-4) > 1.0);

    let inputs = braking_in_a_circle(DT, 20.0, true);
    let sim = Simulator::new(
        &model,
        SolverSettings {
            scheme: Scheme::PaperLagged,
            ..SolverSettings::default()
        },
    )
    .unwrap();
    let mut h = History::default();
    match sim.run(&inputs.exc(), &mut h) {
        Err(SimError::Diverged { time, .. }) => {
            assert!(time > 0.0 && time <= 20.0);
            let e = sim.run(&inputs.exc(), &mut ()).unwrap_err().to_string();
            assert!(
                e.contains("diverged") && e.contains("amplification factor"),
                "{e}"
            );
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    for s in &h.samples {
        assert!(s.roll.iter().chain(s.pitch.iter()).all(|x| x.is_finite()));
    }
}

#[test]
fn a_hard_stop_lifts_a_wheel_and_lltr_stays_in_the_unit_interval() {
    let model = default_model(Cargo::Sloshing);
    let inputs = braking_in_a_circle(DT, 20.0, true);
    let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
    let mut h = History::default();
    let m = sim.run(&inputs.exc(), &mut h).unwrap();
    let lift = m
        .wheel_lift
        .expect("the surge after the stop unloads an axle");
    assert!(lift.time > 3.6, "lift after the stop, at {}", lift.time);
    assert_eq!(m.lltr_max, 1.0);
    let mut saw_negative_axle = false;
    for s in &h.samples {
        for l in [s.lltr_front, s.lltr_rear] {
            assert!((0.0..=1.0).contains(&l));
        }
        if s.forces[0] + s.forces[1] < 0.0 {
            saw_negative_axle = true;
            assert_eq!(s.lltr_front, 1.0);
        }
    }
    assert!(
        saw_negative_axle,
        "the front axle load goes negative (check value: about -8.1 kN)"
    );
    assert!(
        m.outside_linear_range,
        "the pitch pendulum swings past 0.35 rad"
    );
}

#[test]
fn rigid_cargo_does_not_lift_on_the_same_stop() {
    let model = default_model(Cargo::Rigid);
    let inputs = braking_in_a_circle(DT, 20.0, true);
    let m = Simulator::new(&model, SolverSettings::default())
        .unwrap()
        .run(&inputs.exc(), &mut ())
        .unwrap();
    assert!(m.wheel_lift.is_none());
    assert_eq!(m.slosh_angle_pitch_max, 0.0);
    assert!(m.lltr_max < 0.6 && m.lltr_max > 0.2, "{}", m.lltr_max);
}

#[test]
fn a_soft_suspension_is_a_clear_error() {
    let (mut v, t) = Preset::Default.params();
    v.roll_stiffness = 1.0e5;
    let e = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap_err();
    assert_eq!(e.field, "vehicle.roll_stiffness");
    assert!(e.to_string().contains("cannot hold"), "{e}");
}

#[test]
fn inputs_of_the_wrong_shape_are_rejected() {
    let sim = Simulator::new(&default_model(Cargo::Sloshing), SolverSettings::default()).unwrap();
    let roll = vec![0.0; 10];
    let pitch = vec![0.0; 9];
    let exc = Excitation {
        dt: DT,
        roll: Channel::smooth(&roll),
        pitch: Channel::smooth(&pitch),
    };
    assert!(matches!(
        sim.run(&exc, &mut ()),
        Err(SimError::InvalidInput(_))
    ));
    let pitch = vec![f64::NAN; 10];
    let exc = Excitation {
        dt: DT,
        roll: Channel::smooth(&roll),
        pitch: Channel::smooth(&pitch),
    };
    assert!(matches!(
        sim.run(&exc, &mut ()),
        Err(SimError::InvalidInput(_))
    ));
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1e7..1e7f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn no_parameter_makes_the_model_panic(
        values in proptest::collection::vec(any_value(), 19),
        which in proptest::collection::vec(any::<bool>(), 19),
        rigid in any::<bool>(),
    ) {
        let (mut v, mut t) = Preset::Default.params();
        let mut diameter = t.section.size().1;
        let fields: [&mut f64; 19] = [
            &mut v.chassis_mass, &mut v.chassis_inertia_roll, &mut v.chassis_inertia_pitch,
            &mut v.chassis_cg_height, &mut v.track, &mut v.wheelbase, &mut v.roll_stiffness,
            &mut v.pitch_stiffness, &mut v.roll_damping, &mut v.pitch_damping,
            &mut v.front_load_share, &mut v.front_roll_stiffness_share, &mut v.gravity,
            &mut diameter, &mut t.length, &mut t.center_height, &mut t.density, &mut t.fill,
            &mut t.slosh_damping_ratio,
        ];
        for ((f, val), w) in fields.into_iter().zip(values).zip(which) {
            if w { *f = val; }
        }
        t.section = SectionShape::Circle { diameter };
        let cargo = if rigid { Cargo::Rigid } else { Cargo::Sloshing };
        match TankerModel::new(&v, &t, cargo) {
            Err(e) => prop_assert!(!e.field.is_empty() && e.to_string().contains(&e.field)),
            Ok(model) => {
                let sim = Simulator::new(&model, SolverSettings::default()).unwrap();
                let roll = vec![1.0; 200];
                let pitch = vec![1.0; 200];
                let exc = Excitation { dt: DT, roll: Channel::smooth(&roll), pitch: Channel::smooth(&pitch) };
                if let Ok(m) = sim.run(&exc, &mut ()) {
                    prop_assert!((0.0..=1.0).contains(&m.lltr_max));
                }
            }
        }
    }
}

fn modal_model(cargo: Cargo) -> TankerModel {
    let (v, mut t) = Preset::Default.params();
    t.slosh_model = SloshModel::Modal;
    TankerModel::new(&v, &t, cargo).unwrap()
}

#[test]
fn the_paper_planes_are_the_formulas_of_the_paper_to_the_bit() {
    // The plane's matrices as the paper's model writes them (m_l on the pendulum, L = h_l +
    // r_p, no fixed mass): the fixed-mass terms must add exactly nothing.
    for p in [
        default_model(Cargo::Sloshing).roll,
        default_model(Cargo::Sloshing).pitch,
    ] {
        let (ml, rp) = (p.liquid_mass, p.pendulum_length);
        let l = p.liquid_cg_height + rp;
        let j = p.chassis_inertia + p.chassis_mass * p.chassis_cg_height.powi(2);
        let m = Matrix2::new(ml * rp * rp, ml * rp * l, ml * rp * l, j + ml * l * l);
        let k22 =
            p.stiffness - p.chassis_mass * p.gravity * p.chassis_cg_height - ml * p.gravity * l;
        let f = Vector2::new(ml * rp, p.chassis_mass * p.chassis_cg_height + ml * l);
        assert_eq!(p.mass_matrix(), m);
        assert_eq!(p.stiffness_matrix()[(1, 1)].to_bits(), k22.to_bits());
        assert_eq!(p.forcing(), f);
    }
}

#[test]
fn the_modal_plane_reduces_to_the_paper_and_to_rigid_cargo_in_its_limits() {
    let paper = default_model(Cargo::Sloshing);
    for p in [paper.roll, paper.pitch] {
        // m_1 = m_l, no fixed mass: the paper's plane (it is how the paper's is built).
        let all = PlaneParams {
            sloshing_mass: p.liquid_mass,
            fixed_mass: 0.0,
            ..p
        };
        assert_eq!(all.mass_matrix(), p.mass_matrix());
        // m_1 -> 0, the rest fixed at the CG: the chassis mode is the rigid cargo's.
        let none = PlaneParams {
            sloshing_mass: 1e-9 * p.liquid_mass,
            fixed_mass: p.liquid_mass * (1.0 - 1e-9),
            fixed_mass_height: p.liquid_cg_height,
            ..p
        };
        let sloshing = LinearPlane::new(&none, Cargo::Sloshing).modes();
        let rigid = LinearPlane::new(&p, Cargo::Rigid).modes();
        let chassis = sloshing.last().unwrap();
        assert!(
            close(chassis.frequency, rigid[0].frequency, 1e-6),
            "{sloshing:?} {rigid:?}"
        );
        assert!(close(chassis.damping_ratio, rigid[0].damping_ratio, 1e-5));
    }
}

#[test]
fn the_modal_model_keeps_the_liquid_and_its_centre_of_gravity() {
    let paper = default_model(Cargo::Sloshing);
    let modal = modal_model(Cargo::Sloshing);
    assert!(close(
        modal.slosh.liquid_mass,
        paper.slosh.liquid_mass,
        1e-12
    ));
    assert!(close(modal.slosh.cg_height, paper.slosh.cg_height, 1e-12));
    for p in [modal.roll, modal.pitch] {
        assert!(close(p.sloshing_mass + p.fixed_mass, p.liquid_mass, 1e-12));
        let cg = (p.sloshing_mass * (p.hinge_height - p.pendulum_length)
            + p.fixed_mass * p.fixed_mass_height)
            / p.liquid_mass;
        assert!(
            close(cg, p.liquid_cg_height, 1e-12),
            "{cg} {}",
            p.liquid_cg_height
        );
    }
    // The lateral pendulum of a circle hangs from the tank axis.
    assert!(close(modal.roll.hinge_height, 2.2, 1e-12));
    assert!(close(
        modal.slosh.roll.sloshing_mass / modal.slosh.liquid_mass,
        0.5692,
        1e-4
    ));
}

#[test]
fn nonlinear_rk4_agrees_with_the_exact_stepper_on_the_modal_model() {
    let model = modal_model(Cargo::Sloshing);
    let mut inputs = Inputs::from_fn(
        DT,
        20.0,
        |t| if t >= 1.0 { (0.05, 0.05) } else { (0.0, 0.0) },
    );
    for bp in [&mut inputs.roll_bp, &mut inputs.pitch_bp] {
        bp.push(Breakpoint {
            t: 1.0,
            before: 0.0,
            after: 0.05,
        });
    }
    let exact = history(&model, Scheme::ExactFoh, &inputs);
    let rk4 = history(&model, Scheme::Rk4, &inputs);
    let zoh = history(&model, Scheme::ExactZoh, &inputs);
    let (mut worst, mut peak, mut zoh_worst) = (0.0_f64, 0.0_f64, 0.0_f64);
    for ((e, r), z) in exact.iter().zip(&rk4).zip(&zoh) {
        worst = worst
            .max((e.lltr_front - r.lltr_front).abs())
            .max((e.lltr_rear - r.lltr_rear).abs());
        zoh_worst = zoh_worst.max((e.lltr_front - z.lltr_front).abs());
        peak = peak.max(e.lltr_front);
    }
    assert!(peak > 5e-3, "the input must load the axles ({peak})");
    assert!(worst < 1e-4, "LLTR difference {worst:e}");
    assert!(zoh_worst < 1e-3, "zero-order hold {zoh_worst:e}");
    // The lagged scheme builds and steps the modal plane too (its stability is another
    // matter, as for the paper's).
    let sim = Simulator::new(
        &model,
        SolverSettings {
            scheme: Scheme::PaperLagged,
            ..SolverSettings::default()
        },
    )
    .unwrap();
    let (r, p) = lagged_amplification_factors(&model, DT);
    assert!(r.is_finite() && p.is_finite());
    let _ = sim.run(&inputs.exc(), &mut ());
}

#[test]
fn overrides_conflict_with_the_modal_model_and_sections_with_the_paper() {
    let (v, mut t) = Preset::PaperTable1.params();
    t.slosh_model = SloshModel::Modal;
    let e = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap_err();
    assert_eq!(e.field, "tank.liquid_mass", "{e}");
    let (v, mut t) = Preset::Default.params();
    t.section = SectionShape::Ellipse {
        width: 2.6,
        height: 2.0,
    };
    let e = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap_err();
    assert_eq!(e.field, "tank.section", "{e}");
    t.slosh_model = SloshModel::Modal;
    t.compartments = 0;
    assert_eq!(
        TankerModel::new(&v, &t, Cargo::Sloshing).unwrap_err().field,
        "tank.compartments"
    );
    t.compartments = 3;
    t.longitudinal_baffle = true;
    let m = TankerModel::new(&v, &t, Cargo::Sloshing).unwrap();
    assert!(m.slosh.roll.fixed_mass > 0.0 && m.slosh.pitch.fixed_mass > 0.0);
}

#[test]
fn the_static_rollover_threshold_of_rigid_cargo_matches_a_hand_calculation() {
    // Defaults (docs/model.md): m_l = 14929 kg at h_l = 1.6907 m, m_c = 4000 kg at 1.1 m,
    // k = 7.056e6 N m/rad, T = 2 m, psi_f = 0.5, s_f = 0.4. Steady roll:
    // theta = a (m_c h_c + m_l h_l) / (k - g (m_c h_c + m_l h_l)); the front inner wheel
    // (the smaller static load, the same share) lifts when W_f / 2 = psi_f k theta / T.
    let (g, ml, hl) = (9.81, 14929.0, 1.6907);
    let f = 4000.0 * 1.1 + ml * hl;
    let theta_per_a = f / (7.056e6 - g * f);
    let w_front = 0.4 * (4000.0 + ml) * g;
    let a_lift = 0.5 * w_front * 2.0 / (0.5 * 7.056e6 * theta_per_a);
    let srt = default_model(Cargo::Rigid).static_rollover_threshold();
    assert!(
        close(srt.rigid, a_lift / g, 1e-4),
        "{} vs {}",
        srt.rigid,
        a_lift / g
    );
    // The paper's pendulum hangs the whole liquid from L = 2.596 m; the modal one only part
    // of it from the axis: sloshing lowers the threshold, the paper's the most.
    let paper = default_model(Cargo::Sloshing).static_rollover_threshold();
    let modal = modal_model(Cargo::Sloshing).static_rollover_threshold();
    assert!(paper.sloshing < modal.sloshing && modal.sloshing < modal.rigid);
    assert!(close(paper.rigid, modal.rigid, 1e-12));
}
