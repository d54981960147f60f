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
//! * the paper's or the modal model's pendulums, nonlinear and stopped where the surface
//!   they stand for wets the roof ([`pendulum::roof_angle`]): the vehicle's bounded-pendulum
//!   planes with the chassis held ([`crate::coupled::held::pendulums_response`]);
//! * [`surge::Surge`]: shallow water along a box compartment, with a pressurised slot under
//!   the roof (the pitch plane only; its own stepping);
//! * [`shallow::Shallow`]: the pitch plane's chosen liquid, second-order dispersive shallow
//!   water along a compartment of any section, stepped by its owner (`step`, `loads`).
//!
//! [`tank::TankLiquids`] puts a flat surface in each compartment of a tank and adds their
//! loads.
//! The chosen liquid of each plane, the bounded modal pendulum in roll (it meets every gate
//! of the validation on every roll case) and the shallow-water liquid in pitch (every pitch
//! case but one, a roof slam's vertical force, and the best by the moment about the road;
//! docs/validation.md), is what the vehicle steps ([`crate::coupled`]); the tank-response
//! problem runs it there, with the chassis held ([`crate::coupled::held`]).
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

use crate::integrate::{Lerp, Schedule, Walled, rk4_step, walk};
use motion::{Motion, NextBreakpoint};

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

/// A [`TankLiquid`] against its walls, with which of its coordinates rest on them: what
/// [`walk`] steps.
struct AgainstWalls<'l, L> {
    liquid: &'l L,
    limits: [f64; 2],
}

/// A tank liquid's state and which coordinates rest against their walls.
type WalledState = ([f64; 4], [bool; 2]);

impl<L: TankLiquid> Walled for AgainstWalls<'_, L> {
    type State = WalledState;
    type Input = [f64; 3];
    const WALLS: usize = 2;

    fn substep(
        &self,
        (s, resting): &WalledState,
        h: f64,
        g0: [f64; 3],
        g1: [f64; 3],
    ) -> WalledState {
        let rate = |y: &[f64; 4], g: [f64; 3]| {
            let mut rate = self.liquid.derivative(y, g);
            for j in 0..2 {
                // Pressed against its wall: no motion into it.
                if resting[j] && rate[2 + j] * s[j].signum() >= 0.0 {
                    rate[j] = 0.0;
                    rate[2 + j] = 0.0;
                }
            }
            rate
        };
        (rk4_step(s, h, (g0, g0.middle(g1), g1), rate), *resting)
    }

    fn past(&self, (s, resting): &WalledState, j: usize) -> bool {
        !resting[j] && s[j].abs() > self.limits[j]
    }

    fn land(&self, (s, resting): &mut WalledState, j: usize, _uncut: &WalledState) {
        s[j] = self.limits[j] * s[j].signum();
        self.liquid.impact(s, j);
        if s[2 + j].abs() < REST_SPEED {
            s[2 + j] = 0.0;
            resting[j] = true;
        }
    }

    fn release(&self, (s, resting): &mut WalledState, g: [f64; 3]) {
        if !resting.contains(&true) {
            return;
        }
        let rate = self.liquid.derivative(s, g);
        for j in 0..2 {
            if resting[j] && rate[2 + j] * s[j].signum() < 0.0 {
                resting[j] = false;
            }
        }
    }
}

/// The sub-steps of a tank's response: from the walk's time, at most `max_step` long, cut at
/// the motion's breakpoints and at each sample, the inputs the motion's own (one-sided at a
/// breakpoint). They run on one clock over the whole motion, not per sample: whether a flat
/// surface's bounces in pitch end at rest can turn on one rounding, so the documented errors
/// hold to this schedule (docs/model.md §16, "Stepping").
struct MotionSubsteps<'m> {
    motion: &'m Motion,
    gravity: f64,
    cuts: NextBreakpoint,
    max_step: f64,
    t: f64,
    /// The sample the walk goes to.
    t_end: f64,
}

impl MotionSubsteps<'_> {
    fn g(&self, t: f64, after: bool) -> [f64; 3] {
        effective(self.motion.at(t, after), self.gravity)
    }
}

impl Schedule<[f64; 3]> for MotionSubsteps<'_> {
    fn next(&mut self) -> Option<(f64, [f64; 3], [f64; 3])> {
        if self.t >= self.t_end - 1e-12 {
            return None;
        }
        let next_cut = self.cuts.after(self.t);
        let h = (self.t_end - self.t)
            .min(self.max_step)
            .min(next_cut - self.t);
        Some((h, self.g(self.t, true), self.g(self.t + h, false)))
    }

    fn within(&self, s: f64) -> [f64; 3] {
        self.g(self.t + s, false)
    }

    fn stepped(&mut self, k: f64) -> [f64; 3] {
        self.t += k;
        self.g(self.t, true)
    }

    fn landed(&mut self, s: f64) {
        self.t += s.max(1e-12);
    }
}

/// The response of `liquid` to `motion`, sampled every `dt` from `t = 0` to the motion's
/// end, integrated by RK4 in sub-steps of at most `max_step` (split at the motion's
/// breakpoints, the inputs linear in between; `MotionSubsteps`). The tank starts at rest
/// with the motion's first inputs. A coordinate that crosses its wall inside a sub-step is
/// stopped at the crossing (located by bisection, [`walk`]) and takes the model's impact
/// there; a rebound slower than [`REST_SPEED`] leaves it resting against the wall while the
/// loads press it there.
pub fn respond(
    liquid: &impl TankLiquid,
    motion: &Motion,
    gravity: f64,
    dt: f64,
    max_step: f64,
) -> Vec<ResponseRow> {
    let walls = AgainstWalls {
        liquid,
        limits: liquid.limits(),
    };
    let mut schedule = MotionSubsteps {
        motion,
        gravity,
        cuts: motion.next_breakpoints(),
        max_step,
        t: 0.0,
        t_end: 0.0,
    };
    let mut state: WalledState = (liquid.rest(schedule.g(0.0, false)), [false; 2]);
    let n = (motion.duration() / dt).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    let sample = |s: &[f64; 4], t: f64| {
        let loads = liquid.loads(s, effective(motion.at(t, true), gravity));
        ResponseRow {
            t,
            force: loads.force,
            loads,
        }
    };
    out.push(sample(&state.0, 0.0));
    for i in 1..=n {
        schedule.t_end = i as f64 * dt;
        walk(&walls, &mut state, &mut schedule);
        out.push(sample(&state.0, schedule.t_end));
    }
    out
}
