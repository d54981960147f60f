//! One harness of known answers, run for every plant and every stepper through the plant
//! interface (`slosh_core::plant`): a plant added to the crate is added to [`plants`] and
//! must pass the same checks.
//!
//! * at rest under constant inputs its state does not move (the rest state is a stationary
//!   point of its equations);
//! * from rest, under a constant input held long enough, each stepper settles on the rest
//!   state of that input (the steady state is the plant's own);
//! * its own stepper and the generic RK4 on its equations agree on a small-amplitude
//!   manoeuvre with a jump (two independent integrators);
//! * the generic RK4 converges at fourth order on it;
//! * the loads read of its state: the suspension moments at rest are those of the rest
//!   state, and turning or braking harder loads the plant more.
//!
//! `stepped` runs the checks that need no equations (at rest, harder loads more, the answer
//! converging as the steps shrink, the bounded pendulum far from the roof against the linear
//! one) on every stepped plant the run loop steps: the planar plant with its schemes and the
//! vehicle with each liquid per plane.

use slosh_core::input::Breakpoint;
use slosh_core::plant::{Inputs, PlanarPlant, PlanarState, Plant, Rk4, StepInputs, Stepper};
use slosh_core::stepper::StepInput;
use slosh_core::{
    Cargo, Preset, Scheme, SolverSettings, TankParams, TankerModel, tank::SloshModel,
};

/// Every plant of the crate, with the steppers it runs with.
fn plants() -> Vec<(String, TankerModel)> {
    let (vehicle, tank) = Preset::Default.params();
    let modal = TankParams {
        slosh_model: SloshModel::Modal,
        ..tank
    };
    let mut out = Vec::new();
    for (name, t) in [("paper", tank), ("modal", modal)] {
        for cargo in [Cargo::Sloshing, Cargo::Rigid] {
            out.push((
                format!("{name} planes, {} cargo", cargo.as_str()),
                TankerModel::new(&vehicle, &t, cargo).unwrap(),
            ));
        }
    }
    out
}

/// The schemes the planar plant steps with (the lagged scheme is unstable for these
/// vehicles by design, and is checked by its own tests).
const SCHEMES: [Scheme; 3] = [Scheme::ExactFoh, Scheme::ExactZoh, Scheme::Rk4];

fn stepper_of(model: &TankerModel, scheme: Scheme, dt: f64) -> slosh_core::plant::PlanarStepper {
    let max_step = SolverSettings::default().rk4_max_step;
    let plane = |p| slosh_core::stepper::PlaneStepper::new(p, model.cargo, scheme, dt, max_step);
    slosh_core::plant::PlanarStepper {
        roll: plane(&model.roll),
        pitch: plane(&model.pitch),
    }
}

/// Steps `plant` from rest over `n` steps of the inputs `u(t)` (with `jumps` in the pitch
/// channel), and returns the state after each step.
fn trajectory<S: Stepper<PlanarPlant>>(
    plant: &PlanarPlant,
    stepper: &S,
    dt: f64,
    n: usize,
    u: impl Fn(f64) -> Inputs,
    jumps: &[Breakpoint],
) -> Vec<PlanarState> {
    let mut state = plant.rest(u(0.0));
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
        let interior: Vec<Breakpoint> = jumps
            .iter()
            .filter(|b| b.t > t0 && b.t < t1)
            .copied()
            .collect();
        let (a, b) = (u(t0), u(t1));
        let pitch_end = if interior.is_empty() {
            b.pitch
        } else {
            u(t1).pitch
        };
        let inputs = StepInputs {
            roll: StepInput {
                t0,
                start: a.roll,
                end: b.roll,
                interior: &[],
            },
            pitch: StepInput {
                t0,
                start: a.pitch,
                end: pitch_end,
                interior: &interior,
            },
        };
        stepper.advance(plant, &mut state, &inputs);
        out.push(state);
    }
    out
}

fn distance(a: &PlanarState, b: &PlanarState) -> f64 {
    (a.roll.y - b.roll.y)
        .amax()
        .max((a.pitch.y - b.pitch.y).amax())
}

fn size(a: &PlanarState) -> f64 {
    a.roll.y.amax().max(a.pitch.y.amax())
}

#[test]
fn at_rest_the_state_does_not_move() {
    for (name, model) in plants() {
        let plant = PlanarPlant::of(&model);
        for u in [
            Inputs::default(),
            Inputs {
                roll: 0.05,
                pitch: 0.0,
            },
            Inputs {
                roll: 0.0,
                pitch: 0.05,
            },
        ] {
            // The planar plant's rest state is its linear planes' (`K q = F a`): its
            // nonlinear rate there is of third order in the angles (`tan` against `sin`).
            let rest = plant.rest(u);
            let rate = plant.derivative(&rest, u);
            let angle = size(&rest);
            let cubic = 1e-9 + 100.0 * angle.powi(3);
            assert!(
                size(&rate) <= cubic,
                "{name} at {u:?}: rate {rate:?} at rest {rest:?}"
            );
            for scheme in SCHEMES {
                let stepper = stepper_of(&model, scheme, 0.005);
                let states = trajectory(&plant, &stepper, 0.005, 200, |_| u, &[]);
                let moved = distance(states.last().unwrap(), &rest);
                // The transition matrix keeps the linear rest state to rounding.
                let allowed = if scheme == Scheme::Rk4 { cubic } else { 1e-14 };
                assert!(
                    moved <= allowed,
                    "{name}, {scheme:?} at {u:?}: moved {moved:e} from rest"
                );
            }
        }
    }
}

#[test]
fn a_held_input_settles_on_its_rest_state() {
    for (name, model) in plants() {
        let plant = PlanarPlant::of(&model);
        // Small, so that the nonlinear RK4's steady state is the linear one to 1e-6.
        let held = Inputs {
            roll: 0.02,
            pitch: 0.03,
        };
        let target = plant.rest(held);
        for scheme in SCHEMES {
            let stepper = stepper_of(&model, scheme, 0.005);
            // From rest at zero input, the input held from the first step: 400 s lets the
            // slosh mode (damping ratio 0.02, 0.25 Hz) die out to below 1e-5.
            let states = trajectory(&plant, &stepper, 0.005, 80_000, |_| held, &[]);
            let end = states.last().unwrap();
            let off = distance(end, &target) / size(&target);
            assert!(off < 1e-4, "{name}, {scheme:?}: {off:e} off its rest state");
            let o = plant.observe(end);
            let r = plant.observe(&target);
            assert!(
                ((o.roll_moment - r.roll_moment) / r.roll_moment).abs() < 1e-4
                    && ((o.pitch_moment - r.pitch_moment) / r.pitch_moment).abs() < 1e-4,
                "{name}, {scheme:?}: moments {o:?} against {r:?}"
            );
        }
    }
}

/// A small brake in a turn: a lateral ramp and a braking jump inside a step.
fn manoeuvre(t: f64) -> Inputs {
    Inputs {
        roll: 0.01 * (t / 2.0).min(1.0),
        pitch: if t >= 1.0025 { 0.01 } else { 0.0 },
    }
}

const JUMP: [Breakpoint; 1] = [Breakpoint {
    t: 1.0025,
    before: 0.0,
    after: 0.01,
}];

#[test]
fn own_stepper_and_generic_rk4_agree() {
    for (name, model) in plants() {
        let plant = PlanarPlant::of(&model);
        let dt = 0.005;
        let reference = trajectory(
            &plant,
            &Rk4 {
                dt,
                max_step: dt / 16.0,
            },
            dt,
            1200,
            manoeuvre,
            &JUMP,
        );
        let scale = reference.iter().map(size).fold(0.0, f64::max);
        for (scheme, tolerance) in [(Scheme::ExactFoh, 1e-3), (Scheme::Rk4, 1e-6)] {
            let stepper = stepper_of(&model, scheme, dt);
            let states = trajectory(&plant, &stepper, dt, 1200, manoeuvre, &JUMP);
            let worst = states
                .iter()
                .zip(&reference)
                .map(|(a, b)| distance(a, b))
                .fold(0.0, f64::max);
            assert!(
                worst <= tolerance * scale,
                "{name}, {scheme:?}: {worst:e} from the generic RK4 (scale {scale:e})"
            );
        }
    }
}

#[test]
fn generic_rk4_converges_at_fourth_order() {
    for (name, model) in plants() {
        let plant = PlanarPlant::of(&model);
        let dt = 0.01;
        let end = |max_step: f64| {
            *trajectory(&plant, &Rk4 { dt, max_step }, dt, 300, manoeuvre, &JUMP)
                .last()
                .unwrap()
        };
        let fine = end(dt / 64.0);
        let errors: Vec<f64> = [dt / 2.0, dt / 4.0, dt / 8.0]
            .iter()
            .map(|&h| distance(&end(h), &fine))
            .collect();
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (3.5..4.6).contains(&order),
                "{name}: observed order {order:.2} from errors {errors:?}"
            );
        }
    }
}

#[test]
fn harder_turns_and_braking_load_the_plant_more() {
    for (name, model) in plants() {
        let plant = PlanarPlant::of(&model);
        let moment = |u: Inputs| plant.observe(&plant.rest(u));
        let (a, b) = (
            moment(Inputs {
                roll: 1.0,
                pitch: 1.0,
            }),
            moment(Inputs {
                roll: 2.0,
                pitch: 2.0,
            }),
        );
        assert!(
            b.roll_moment > a.roll_moment && a.roll_moment > 0.0,
            "{name}: {a:?} {b:?}"
        );
        assert!(
            b.pitch_moment > a.pitch_moment && a.pitch_moment > 0.0,
            "{name}: {a:?} {b:?}"
        );
        let rest = moment(Inputs::default());
        assert_eq!((rest.roll_moment, rest.pitch_moment), (0.0, 0.0), "{name}");
    }
}

/// Every stepped plant of the crate (`slosh_core::plant::SteppedPlant`, what the run loop
/// steps): the planar plant with each of its schemes, and the vehicle with each liquid of
/// docs/model.md §17 in each plane, for the paper's and the modal model's parameters.
mod stepped {
    use slosh_core::coupled::{Liquids, PlaneLiquid};
    use slosh_core::plant::{Inputs, StepInputs, SteppedPlant};
    use slosh_core::stepper::StepInput;
    use slosh_core::{Cargo, Preset, Scheme, Simulator, SolverSettings, TankerModel};

    fn simulators() -> Vec<(String, Simulator)> {
        simulators_at(SolverSettings::default())
    }

    /// Every stepped plant, each with `base`'s steps (its scheme and liquids set per plant).
    fn simulators_at(base: SolverSettings) -> Vec<(String, Simulator)> {
        let mut out = Vec::new();
        for model_name in ["paper", "modal"] {
            let (vehicle, mut tank) = Preset::Default.params();
            tank.slosh_model = slosh_core::SloshModel::from_name(model_name).unwrap();
            let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
            for scheme in [Scheme::ExactFoh, Scheme::Rk4] {
                let settings = SolverSettings { scheme, ..base };
                out.push((
                    format!("{model_name}, planar, {}", scheme.as_str()),
                    Simulator::new(&model, settings).unwrap(),
                ));
            }
            let names = [
                PlaneLiquid::Pendulum,
                PlaneLiquid::BoundedPendulum,
                PlaneLiquid::ShallowWater,
            ];
            for roll in &names[..2] {
                for pitch in names {
                    let liquids = Liquids { roll: *roll, pitch };
                    if liquids.is_linear() {
                        continue;
                    }
                    let settings = SolverSettings { liquids, ..base };
                    out.push((
                        format!("{model_name}, {}/{}", roll.as_str(), pitch.as_str()),
                        Simulator::new(&model, settings).unwrap(),
                    ));
                }
            }
        }
        out
    }

    /// The suspension moments after each of `n` steps of 5 ms under constant inputs `u`,
    /// from rest under `u0` (the first step going from `u0` to `u`).
    fn moments<P: SteppedPlant>(plant: &P, u0: Inputs, u: Inputs, n: usize) -> Vec<(f64, f64)> {
        stepped_moments(plant, u0, 0.005, n, |i| (if i == 0 { u0 } else { u }, u))
    }

    /// The suspension moments after each of `n` steps of `dt` from rest under `u0`, the
    /// inputs of step `i` linear from `ends(i).0` to `ends(i).1`.
    fn stepped_moments<P: SteppedPlant>(
        plant: &P,
        u0: Inputs,
        dt: f64,
        n: usize,
        ends: impl Fn(usize) -> (Inputs, Inputs),
    ) -> Vec<(f64, f64)> {
        let mut state = plant.rest(u0);
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let t0 = i as f64 * dt;
            let (a, b) = ends(i);
            let input = |start: f64, end: f64| StepInput {
                t0,
                start,
                end,
                interior: &[],
            };
            let inputs = StepInputs {
                roll: input(a.roll, b.roll),
                pitch: input(a.pitch, b.pitch),
            };
            plant.advance(&mut state, &inputs);
            assert!(plant.diverged(&state).is_none());
            let o = plant.observe(&state);
            out.push((o.roll_moment, o.pitch_moment));
        }
        out
    }

    /// Runs `check` on every stepped plant.
    fn each(check: impl Fn(&str, &dyn Fn(Inputs, Inputs, usize) -> Vec<(f64, f64)>)) {
        for (name, sim) in simulators() {
            check(&name, &|u0, u, n| moments(sim.vehicle(), u0, u, n))
        }
    }

    #[test]
    fn every_stepped_plant_stays_at_rest_under_no_input() {
        each(|name, run| {
            let still = Inputs::default();
            for (roll, pitch) in run(still, still, 400) {
                assert!(
                    roll.abs() < 1e-6 && pitch.abs() < 1e-6,
                    "{name}: {roll}, {pitch}"
                );
            }
        });
    }

    #[test]
    fn every_stepped_plant_loads_its_suspension_more_the_harder_it_is_driven() {
        // From rest, a held lateral acceleration and a held braking: the largest moments
        // over 4 s grow with the input, and point the input's way.
        each(|name, run| {
            let peak = |a: f64| {
                let m = run(Inputs::default(), Inputs { roll: a, pitch: a }, 800);
                let roll = m.iter().map(|x| x.0).fold(f64::NEG_INFINITY, f64::max);
                let pitch = m.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
                (roll, pitch)
            };
            let (gentle, hard) = (peak(0.5), peak(1.0));
            assert!(gentle.0 > 0.0 && gentle.1 > 0.0, "{name}: {gentle:?}");
            assert!(
                hard.0 > 1.5 * gentle.0,
                "{name}: roll {hard:?} against {gentle:?}"
            );
            assert!(
                hard.1 > 1.5 * gentle.1,
                "{name}: pitch {hard:?} against {gentle:?}"
            );
        });
    }

    /// The suspension moments at `t_end` of the inputs `u(t)` (linear over each step), from
    /// rest, in steps of `dt`.
    fn moments_at<P: SteppedPlant>(
        plant: &P,
        dt: f64,
        t_end: f64,
        u: impl Fn(f64) -> Inputs,
    ) -> (f64, f64) {
        let n = (t_end / dt).round() as usize;
        let ends = |i: usize| (u(i as f64 * dt), u((i + 1) as f64 * dt));
        *stepped_moments(plant, u(0.0), dt, n, ends)
            .last()
            .expect("a step")
    }

    #[test]
    fn every_stepped_plant_converges_as_its_steps_shrink() {
        // A turn and a braking ramped up over 1 s to 1.5 m/s^2 and held: the moments at
        // 2.5 s with every step of the plant (the sample step, the bounded pendulum's and the
        // shallow water's) at 10, 5 and 2.5 ms. Each halving must shrink the difference by
        // at least 1.8 (an order of 0.85 or more), unless the answers already agree to 1e-7
        // (the exact schemes on inputs linear over each step; the bounded pendulums' contact
        // and fixed-point tolerances). The bounded pendulums converge at second order (the
        // differences fall 2.9-4.6 times a halving); the shallow-water plane at first (2.2
        // times), its coupling being late by a step and a half (docs/model.md §17).
        let u = |t: f64| {
            let a = 1.5 * t.min(1.0);
            Inputs { roll: a, pitch: a }
        };
        let at = |dt: f64| -> Vec<(String, (f64, f64))> {
            let base = SolverSettings {
                dt,
                liquid_step: dt,
                shallow_step: dt,
                ..SolverSettings::default()
            };
            simulators_at(base)
                .into_iter()
                .map(|(name, sim)| {
                    let m = moments_at(sim.vehicle(), dt, 2.5, u);
                    (name, m)
                })
                .collect()
        };
        let (coarse, mid, fine) = (at(0.01), at(0.005), at(0.0025));
        for ((name, c), ((_, m), (_, f))) in coarse.iter().zip(mid.iter().zip(&fine)) {
            for (plane, (c, m, f)) in [("roll", (c.0, m.0, f.0)), ("pitch", (c.1, m.1, f.1))] {
                let (d1, d2) = ((c - m).abs(), (m - f).abs());
                let agreed = 1e-7 * f.abs().max(1.0);
                assert!(
                    d2 <= agreed || d2 * 1.8 <= d1,
                    "{name}, {plane}: {c} at 10 ms, {m} at 5 ms, {f} at 2.5 ms"
                );
            }
        }
    }

    #[test]
    fn far_from_the_roof_the_bounded_pendulum_answers_as_the_linear_pendulum() {
        // A gentle turn (0.2 m/s^2): the bounded pendulum's suspension moment is the linear
        // pendulum's to within the nonlinearity's second order in the small angles.
        let sims = simulators();
        let find = |n: &str| &sims.iter().find(|(name, _)| name == n).unwrap().1;
        for model in ["paper", "modal"] {
            let linear = find(&format!("{model}, planar, exact-foh"));
            let bounded = find(&format!("{model}, bounded-pendulum/pendulum"));
            let u = Inputs {
                roll: 0.2,
                pitch: 0.0,
            };
            let a = moments(linear.vehicle(), Inputs::default(), u, 800);
            let b = moments(bounded.vehicle(), Inputs::default(), u, 800);
            let scale = a.iter().map(|x| x.0.abs()).fold(0.0, f64::max);
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x.0 - y.0).abs() < 1e-3 * scale,
                    "{model}: {} against {}",
                    y.0,
                    x.0
                );
            }
        }
    }
}
