//! Known answers of the vehicle with a liquid chosen per plane (`slosh_core::coupled`): the
//! bounded pendulum against an independent integration and its own limits, the shallow-water
//! pitch plane against the exact statics, and both at rest.

use slosh_core::coupled::bounded::BoundedPlane;
use slosh_core::coupled::{Liquids, PlaneDynamics, PlaneLiquid};
use slosh_core::statics::Liquid;
use slosh_core::stepper::StepInput;
use slosh_core::{
    Breakpoint, Cargo, Channel, Excitation, History, Preset, RunMetrics, Scheme, Simulator,
    SloshModel, SolverSettings, TankerModel,
};

fn modal_model(fill: f64) -> TankerModel {
    let (vehicle, mut tank) = Preset::Default.params();
    tank.slosh_model = SloshModel::Modal;
    tank.fill = fill;
    TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap()
}

fn sim(model: &TankerModel, liquids: Liquids, dt: f64, liquid_step: f64) -> Simulator {
    Simulator::new(
        model,
        SolverSettings {
            liquids,
            dt,
            liquid_step,
            ..SolverSettings::default()
        },
    )
    .unwrap()
}

/// `(roll, pitch)` samples of `f(t)` over `duration` s at step `dt`.
fn sampled(dt: f64, duration: f64, f: impl Fn(f64) -> (f64, f64)) -> (Vec<f64>, Vec<f64>) {
    (0..=(duration / dt).round() as usize)
        .map(|i| f(i as f64 * dt))
        .unzip()
}

fn run(sim: &Simulator, dt: f64, (roll, pitch): &(Vec<f64>, Vec<f64>)) -> (RunMetrics, History) {
    let exc = Excitation {
        dt,
        roll: Channel::smooth(roll),
        pitch: Channel::smooth(pitch),
    };
    let mut history = History::default();
    let m = sim.run(&exc, &mut history).unwrap();
    (m, history)
}

const BOUNDED_ROLL: Liquids = Liquids {
    roll: PlaneLiquid::BoundedPendulum,
    pitch: PlaneLiquid::Pendulum,
};

/// A lateral input that swings the half-full tank's liquid onto its roof: a 4 m/s^2 pulse
/// near the sloshing frequency.
fn violent(t: f64) -> (f64, f64) {
    let pulse = if t > 0.5 && t < 6.5 {
        4.0 * (2.0 * std::f64::consts::PI * 0.55 * (t - 0.5)).sin()
    } else {
        0.0
    };
    (pulse, 0.0)
}

#[test]
fn far_from_the_roof_the_bounded_pendulum_is_the_nonlinear_plane() {
    // A gentle turn: the same nonlinear equations by the planar RK4 scheme and by the
    // bounded plane's RK4 (both in 0.5 ms sub-steps) agree to rounding.
    let model = modal_model(0.5);
    let inputs = sampled(0.005, 10.0, |t| (1.0 - (-t).exp(), 0.0));
    let bounded = sim(&model, BOUNDED_ROLL, 0.005, 0.0005);
    let reference = Simulator::new(
        &model,
        SolverSettings {
            scheme: Scheme::Rk4,
            rk4_max_step: 0.0005,
            ..SolverSettings::default()
        },
    )
    .unwrap();
    let (_, a) = run(&bounded, 0.005, &inputs);
    let (_, b) = run(&reference, 0.005, &inputs);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert!((x.roll - y.roll).norm() < 1e-10, "{} vs {}", x.roll, y.roll);
    }
}

#[test]
fn the_bounded_pendulums_exponential_steps_converge_at_second_order() {
    // The exponential integrator at sample steps of 10, 5 and 2.5 ms against RK4 in 0.1 ms
    // sub-steps, on a swing that stays below the roof: the error of the roll angle at 4 s
    // falls by about 4 each time the step halves.
    let model = modal_model(0.5);
    let f = |t: f64| (2.0 * (2.0 * std::f64::consts::PI * 0.55 * t).sin(), 0.0);
    let at_end = |dt: f64, max_step: f64| {
        let s = sim(&model, BOUNDED_ROLL, dt, max_step);
        let (_, h) = run(&s, dt, &sampled(dt, 4.0, f));
        h.samples.last().unwrap().roll
    };
    let reference = at_end(0.0025, 0.0001);
    let errors: Vec<f64> = [0.01, 0.005, 0.0025]
        .iter()
        .map(|&dt| (at_end(dt, dt) - reference).norm())
        .collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.0..6.0).contains(&ratio), "errors {errors:?}");
    }
    assert!(
        errors[1] < 2e-3 * reference.norm(),
        "errors {errors:?} of {}",
        reference.norm()
    );
}

/// The bounded plane of the half-full tank's roll plane with its roof at `limit`, stepped
/// alone over `inputs` at 5 ms samples with sub-steps of at most `max_step`: the relative
/// angle and the suspension moment at each sample.
fn bounded_history(limit: f64, max_step: f64, inputs: &[f64]) -> Vec<(f64, f64)> {
    let model = modal_model(0.5);
    let plane = BoundedPlane::new(model.roll, limit, 0.5, 0.005, max_step);
    let mut state = plane.rest(inputs[0]);
    let mut out = vec![(0.0, plane.suspension_moment(&state))];
    for i in 0..inputs.len() - 1 {
        let input = StepInput {
            t0: i as f64 * 0.005,
            start: inputs[i],
            end: inputs[i + 1],
            interior: &[],
        };
        plane.advance(&mut state, &input);
        assert!(plane.in_bounds(&state));
        out.push((state.y[0] - state.y[2], plane.suspension_moment(&state)));
    }
    out
}

#[test]
fn the_bounded_pendulum_never_passes_the_roof_and_its_peaks_converge() {
    // A round tank's roll plane has no roof short of 1.4 rad (a slice fills only at fill 1),
    // so the roof is set at 0.3 rad here, which the pulse's swing passes.
    let (roll, _) = sampled(0.005, 15.0, violent);
    let limit = 0.3;
    let default = bounded_history(limit, 0.005, &roll);
    let widest = default.iter().map(|s| s.0.abs()).fold(0.0, f64::max);
    assert!(
        widest <= limit + 1e-12,
        "{widest} beyond the roof at {limit}"
    );
    assert!(
        widest > limit - 1e-9,
        "{widest} never reached the roof at {limit}"
    );
    let free = bounded_history(10.0, 0.005, &roll);
    assert!(
        free.iter().any(|s| s.0.abs() > 1.5 * limit),
        "the free swing stays small"
    );
    // The largest suspension moment at the default step within 1 % of RK4 in 0.25 ms
    // sub-steps, and the roof moves it.
    let peak = |h: &[(f64, f64)]| h.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
    let fine = bounded_history(limit, 0.00025, &roll);
    let rel = (peak(&default) - peak(&fine)).abs() / peak(&fine);
    assert!(rel < 0.01, "{} vs {}", peak(&default), peak(&fine));
    assert!((peak(&free) - peak(&fine)).abs() > 0.05 * peak(&fine));
}

#[test]
fn at_rest_every_liquid_stays_at_rest() {
    let model = modal_model(0.5);
    let inputs = sampled(0.005, 5.0, |_| (0.0, 0.0));
    for liquids in [BOUNDED_ROLL, Liquids::CHOSEN] {
        let (m, h) = run(&sim(&model, liquids, 0.005, 0.005), 0.005, &inputs);
        assert!(m.lltr_max < 1e-9, "{liquids:?}: {m:?}");
        for s in &h.samples {
            assert!(
                s.roll_moment.abs() < 1e-6 && s.pitch_moment.abs() < 1e-6,
                "{s:?}"
            );
        }
    }
}

#[test]
fn a_held_deceleration_pitches_the_chassis_where_the_exact_statics_put_it() {
    // A deceleration of 1 m/s^2, reached gently: the shallow-water liquid sloshes about the
    // tilted surface of the statics, so the chassis' mean pitch over its last 30 s is the
    // exact steady state's (docs/model.md §13), and stiffer than the frozen liquid's.
    for fill in [0.3, 0.5, 0.7] {
        let model = modal_model(fill);
        let geometric = model.tank.geometric_tanker(&model.vehicle).unwrap();
        let exact = geometric
            .steady_state(0.0, 1.0, Liquid::Sloshing)
            .unwrap()
            .pitch;
        let frozen = geometric
            .steady_state(0.0, 1.0, Liquid::Frozen)
            .unwrap()
            .pitch;
        let inputs = sampled(0.005, 60.0, |t| {
            (
                0.0,
                if t < 4.0 {
                    0.5 - 0.5 * (std::f64::consts::PI * t / 4.0).cos()
                } else {
                    1.0
                },
            )
        });
        let (_, h) = run(&sim(&model, Liquids::CHOSEN, 0.005, 0.005), 0.005, &inputs);
        let tail = &h.samples[h.samples.len() - 6000..];
        let mean = tail.iter().map(|s| s.pitch[2]).sum::<f64>() / tail.len() as f64;
        assert!(
            (mean - exact).abs() < 0.03 * (exact - frozen).abs().max(0.01 * exact.abs()),
            "fill {fill}: mean pitch {mean:.6e}, exact statics {exact:.6e}, frozen {frozen:.6e}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// Whatever the roof, the restitution, the sub-step and the input (a square pulse whose
    /// jumps fall inside the sample steps), the bounded pendulum ends every step on or inside
    /// its roof, with a finite state: the shared contact walk (`integrate::walk`) lands every
    /// crossing, across breakpoints too.
    #[test]
    fn the_bounded_pendulum_ends_every_step_inside_its_roof(
        limit in 0.08f64..0.5,
        restitution in 0.0f64..=1.0,
        amplitude in 1.0f64..6.0,
        period in 1.0f64..5.0,
        fine in proptest::bool::ANY,
    ) {
        let dt = 0.005;
        let max_step = if fine { 0.001 } else { dt };
        let plane = BoundedPlane::new(modal_model(0.5).roll, limit, restitution, dt, max_step);
        // The pulse switches every half period, at times that are not on a sample.
        let half = 0.5 * period + 0.0013;
        let value = |t: f64| {
            if (t / half).floor() as i64 % 2 == 0 {
                amplitude
            } else {
                -amplitude
            }
        };
        let mut state = plane.rest(value(0.0));
        let mut widest = 0.0f64;
        for i in 0..1600 {
            let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
            let jump = ((t0 / half).floor() + 1.0) * half;
            let interior = if jump < t1 {
                vec![Breakpoint {
                    t: jump,
                    before: value(t0),
                    after: value(t1),
                }]
            } else {
                vec![]
            };
            let end = if interior.is_empty() { value(t0) } else { value(t1) };
            let input = StepInput {
                t0,
                start: value(t0),
                end,
                interior: &interior,
            };
            plane.advance(&mut state, &input);
            let relative = state.y[0] - state.y[2];
            proptest::prop_assert!(
                relative.abs() <= limit + 1e-12,
                "step {}: {} past {}",
                i,
                relative,
                limit
            );
            proptest::prop_assert!(plane.in_bounds(&state));
            widest = widest.max(relative.abs());
        }
        // Where the held input alone tilts the surface past the roof, the roof is reached.
        if amplitude / 9.81 > 1.2 * limit.tan() {
            proptest::prop_assert!(widest > 0.999 * limit, "{} never near {}", widest, limit);
        }
    }
}
