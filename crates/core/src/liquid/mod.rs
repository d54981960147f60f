//! The liquid in motion, in a tank moved as prescribed (the tank-response problem): the force
//! and moment of the liquid on the tank, and its centroid, under a motion `a_p(t), a_r(t)`.
//!
//! A liquid model ([`TankLiquid`]) gives its state's rest and rate of change under the
//! effective gravity `g_e = (a_p, a_r, -g)` (per unit mass, in the tank's axes: `x` forward,
//! `y` toward `+a_r`, `z` up) and its loads; [`respond`] integrates it with classic RK4 in
//! sub-steps (split at the motion's breakpoints), with impacts located inside the sub-step
//! where a coordinate reaches its wall, and samples the loads every `dt`.
//!
//! These are the candidates of the CFD validation (`tests/cfd/`, docs/validation.md):
//!
//! * [`flat::FlatSurface`]: docs/model.md §15's point mass at the exact centroid of a flat free
//!   surface, with its extra inertia and Newton's impacts at the walls;
//! * [`pendulum::BoundedPendulum`]: the paper's or the modal model's pendulums, nonlinear and
//!   stopped where the surface they stand for wets the roof;
//! * [`surge::Surge`]: shallow water along a box compartment, with a pressurised slot under
//!   the roof (the pitch plane only; its own stepping);
//! * [`shallow::Shallow`]: the pitch plane's chosen liquid, second-order dispersive shallow
//!   water along a compartment of any section, stepped by its owner (`step`, `loads`).
//!
//! [`tank::TankLiquids`] puts one liquid in each compartment of a tank and adds their loads.
//! [`tank::planes_response`] runs each plane's chosen liquid: the bounded modal pendulum in
//! roll, which meets every gate of the validation on every roll case, and the shallow-water
//! liquid in pitch, which meets them on all pitch cases but one (a roof slam's vertical force)
//! and is the best by the moment about the road (docs/validation.md). They answer the tank-response problem; the vehicle
//! steps the same liquids with its chassis in [`crate::coupled`].
//!
//! ```
//! use slosh_core::liquid::{flat::FlatSurface, motion::{Motion, MotionRow}, respond};
//! use slosh_core::geometry::SectionShape;
//! // A half-full circle of 2.4 m, 1 m long, under a lateral step of 2 m/s^2.
//! let liquid = FlatSurface::new(SectionShape::Circle { diameter: 2.4 }, 1.0, 0.5, 1000.0, 9.81, 0.02, 0.5)?;
//! let motion = Motion::new(vec![
//!     MotionRow { t: 0.0, a_p: 0.0, a_r: 0.0 },
//!     MotionRow { t: 0.0, a_p: 0.0, a_r: 2.0 },
//!     MotionRow { t: 3.0, a_p: 0.0, a_r: 2.0 },
//! ])?;
//! let rows = respond(&liquid, &motion, 9.81, 0.005, 0.0005);
//! // At rest the liquid weighs on the tank; under the step it pushes toward +y.
//! assert!((rows[0].force[2] + 9.81 * 1000.0 * 0.5 * std::f64::consts::PI * 1.44).abs() < 1e-6);
//! assert!(rows.iter().map(|r| r.force[1]).fold(0.0, f64::max) > 2.0 * 0.5 * 1000.0 * 4.5);
//! # Ok::<(), slosh_core::ParamError>(())
//! ```

pub mod flat;
pub mod motion;
pub mod pendulum;
pub mod shallow;
pub mod surge;
pub mod tank;

use motion::Motion;

/// Refuses a walls' coefficient of restitution outside `[0, 1]` (an impact must not add
/// energy).
pub fn check_restitution(restitution: f64) -> Result<(), crate::error::ParamError> {
    if (0.0..=1.0).contains(&restitution) {
        Ok(())
    } else {
        Err(crate::error::ParamError::new(
            "tank.slosh_restitution",
            restitution,
            "a coefficient of restitution in [0, 1]",
        ))
    }
}

/// The loads of the liquid on the tank and its centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loads {
    /// Force of the liquid on the tank `(fx, fy, fz)`, N (at rest `fz` is minus the weight).
    pub force: [f64; 3],
    /// Moment about the point on the tank's axis at its centre, `(mx, my)`, N m, right-handed.
    pub moment: [f64; 2],
    /// The liquid's centroid from that point, m.
    pub centroid: [f64; 3],
}

/// A liquid model in a tank held still but accelerated: a state of two coordinates and their
/// rates `[q_0, q_1, q_0', q_1']`.
pub trait TankLiquid {
    /// The liquid's mass, kg.
    fn mass(&self) -> f64;
    /// The state at rest under the effective gravity `g_e`.
    fn rest(&self, g_e: [f64; 3]) -> [f64; 4];
    /// The state's rate of change under `g_e`.
    fn derivative(&self, s: &[f64; 4], g_e: [f64; 3]) -> [f64; 4];
    /// The loads in state `s` under `g_e`.
    fn loads(&self, s: &[f64; 4], g_e: [f64; 3]) -> Loads;
    /// The coordinates' walls: `|q_j| <= limits()[j]`.
    fn limits(&self) -> [f64; 2];
    /// The impact of coordinate `j` on its wall: the rates jump (never gaining energy).
    fn impact(&self, s: &mut [f64; 4], j: usize);
}

/// One sample of a tank's response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseRow {
    /// Time, s.
    pub t: f64,
    /// The loads then.
    pub loads: Loads,
    /// Alias of `loads.force`, for readability at call sites.
    pub force: [f64; 3],
}

/// The effective gravity of the motion's inputs `(a_p, a_r)`.
fn effective((a_p, a_r): (f64, f64), gravity: f64) -> [f64; 3] {
    [a_p, a_r, -gravity]
}

/// A rebound slower than this ends a bounce sequence: the coordinate rests against its wall
/// (rad/s).
pub const REST_SPEED: f64 = 1e-3;

/// The response of `liquid` to `motion`, sampled every `dt` from `t = 0` to the motion's
/// end, integrated by RK4 in sub-steps of at most `max_step` (split at the motion's
/// breakpoints, the inputs linear in between). The tank starts at rest with the motion's
/// first inputs. A coordinate that crosses its wall inside a sub-step is stopped at the
/// crossing (located by bisection) and takes the model's impact there; a rebound slower than
/// [`REST_SPEED`] leaves it resting against the wall while the loads press it there.
pub fn respond(
    liquid: &impl TankLiquid,
    motion: &Motion,
    gravity: f64,
    dt: f64,
    max_step: f64,
) -> Vec<ResponseRow> {
    let g_at = |t: f64, after: bool| effective(motion.at(t, after), gravity);
    let mut s = liquid.rest(g_at(0.0, false));
    let limits = liquid.limits();
    let mut resting = [false; 2];
    let n = (motion.duration() / dt).round() as usize;
    let mut cuts = motion.next_breakpoints();
    let mut out = Vec::with_capacity(n + 1);
    let sample = |s: &[f64; 4], t: f64, after: bool| {
        let loads = liquid.loads(s, g_at(t, after));
        ResponseRow {
            t,
            force: loads.force,
            loads,
        }
    };
    out.push(sample(&s, 0.0, true));
    let mut t = 0.0;
    let constrained = |rate: &mut [f64; 4], resting: &[bool; 2], s: &[f64; 4]| {
        for j in 0..2 {
            // Pressed against its wall: no motion into it.
            if resting[j] && rate[2 + j] * s[j].signum() >= 0.0 {
                rate[j] = 0.0;
                rate[2 + j] = 0.0;
            }
        }
    };
    for i in 1..=n {
        let t_end = i as f64 * dt;
        while t < t_end - 1e-12 {
            let next_cut = cuts.after(t);
            let h = (t_end - t).min(max_step).min(next_cut - t);
            let (g0, g1) = (g_at(t, true), g_at(t + h, false));
            let step = |s: &[f64; 4], h: f64, g_end: [f64; 3], resting: &[bool; 2]| {
                let gm: [f64; 3] = std::array::from_fn(|k| 0.5 * (g0[k] + g_end[k]));
                let add = |a: &[f64; 4], b: &[f64; 4], w: f64| -> [f64; 4] {
                    std::array::from_fn(|k| a[k] + w * b[k])
                };
                let mut k1 = liquid.derivative(s, g0);
                constrained(&mut k1, resting, s);
                let mut k2 = liquid.derivative(&add(s, &k1, 0.5 * h), gm);
                constrained(&mut k2, resting, s);
                let mut k3 = liquid.derivative(&add(s, &k2, 0.5 * h), gm);
                constrained(&mut k3, resting, s);
                let mut k4 = liquid.derivative(&add(s, &k3, h), g_end);
                constrained(&mut k4, resting, s);
                std::array::from_fn(|k| {
                    s[k] + h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
                })
            };
            let next = step(&s, h, g1, &resting);
            // A wall crossed inside the sub-step: find the crossing by bisection on the
            // step's length, step there, impact.
            if let Some(j) = (0..2).find(|&j| !resting[j] && next[j].abs() > limits[j]) {
                let (mut lo, mut hi) = (0.0, h);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    let g = g_at(t + mid, false);
                    if step(&s, mid, g, &resting)[j].abs() > limits[j] {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let g = g_at(t + lo, false);
                s = step(&s, lo, g, &resting);
                s[j] = limits[j] * s[j].signum();
                liquid.impact(&mut s, j);
                if s[2 + j].abs() < REST_SPEED {
                    s[2 + j] = 0.0;
                    resting[j] = true;
                }
                t += lo.max(1e-12);
                continue;
            }
            s = next;
            t += h;
            // A resting coordinate leaves its wall when the loads pull it away.
            for j in 0..2 {
                if resting[j] {
                    let rate = liquid.derivative(&s, g_at(t, true));
                    if rate[2 + j] * s[j].signum() < 0.0 {
                        resting[j] = false;
                    }
                }
            }
        }
        out.push(sample(&s, t_end, true));
    }
    out
}
