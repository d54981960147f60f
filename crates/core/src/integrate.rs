//! The integration every stepped model shares: one classic RK4 step ([`rk4_step`]), one walk
//! of a step's input along its breakpoints ([`pieces`]), and one sub-stepping with the
//! contacts located inside a sub-step ([`walk`]) — the vehicle's bounded pendulum against the
//! roof (in the vehicle and held on a prescribed motion), the flat surface of the tank-response
//! problem against its walls, the nonlinear planes without walls.
//!
//! A model with walls says how it steps, where its walls are and what an impact does
//! ([`Walled`]); a [`Schedule`] says where the sub-steps fall. Where a sub-step crosses a
//! wall, [`walk`] cuts it where the wall is reached (by bisection on the sub-step's length),
//! lets the model land there, and goes on from the landing. The model keeps what is its own
//! (its equations, its impact law, its resting contact), the walk keeps the order of the
//! operations, so every model locates its contacts the same way.
//!
//! ```
//! use slosh_core::integrate::rk4_step;
//! use nalgebra::Vector4;
//! // y' = -y from 1 over 0.1 s: RK4's error is of order h^5.
//! let y = Vector4::new(1.0, 0.0, 0.0, 0.0);
//! let next = rk4_step(&y, 0.1, (0.0, 0.0, 0.0), |y: &Vector4<f64>, _u: f64| -y);
//! assert!((next[0] - (-0.1f64).exp()).abs() < 1e-7);
//! ```

use nalgebra::Vector4;

/// A state an explicit integrator can step: `state + rate * h`, component by component.
pub trait Axpy: Sized {
    /// `self + rate * h`.
    fn plus_scaled(&self, rate: &Self, h: f64) -> Self;
}

impl Axpy for Vector4<f64> {
    #[inline(always)]
    fn plus_scaled(&self, rate: &Self, h: f64) -> Self {
        self + rate * h
    }
}

impl Axpy for [f64; 4] {
    #[inline(always)]
    fn plus_scaled(&self, rate: &Self, h: f64) -> Self {
        std::array::from_fn(|k| self[k] + rate[k] * h)
    }
}

/// An input that varies linearly over a piece of a step: the value a fraction `w` of the way
/// from `self` to `end`, and the midpoint RK4's middle stages take.
pub trait Lerp: Copy {
    /// `self + (end - self) w`.
    fn toward(self, end: Self, w: f64) -> Self;
    /// `(self + end) / 2`.
    fn middle(self, end: Self) -> Self;
}

impl Lerp for f64 {
    #[inline(always)]
    fn toward(self, end: f64, w: f64) -> f64 {
        self + (end - self) * w
    }

    #[inline(always)]
    fn middle(self, end: f64) -> f64 {
        0.5 * (self + end)
    }
}

impl Lerp for [f64; 3] {
    #[inline(always)]
    fn toward(self, end: Self, w: f64) -> Self {
        std::array::from_fn(|k| self[k].toward(end[k], w))
    }

    #[inline(always)]
    fn middle(self, end: Self) -> Self {
        std::array::from_fn(|k| self[k].middle(end[k]))
    }
}

/// One classic fourth-order Runge-Kutta step of length `h` from `y`, with the inputs
/// `(start, middle, end)` of the step and the rate `rate(state, input)`.
#[inline(always)]
pub fn rk4_step<S: Axpy, U: Copy>(
    y: &S,
    h: f64,
    (start, middle, end): (U, U, U),
    mut rate: impl FnMut(&S, U) -> S,
) -> S {
    let k1 = rate(y, start);
    let k2 = rate(&y.plus_scaled(&k1, 0.5 * h), middle);
    let k3 = rate(&y.plus_scaled(&k2, 0.5 * h), middle);
    let k4 = rate(&y.plus_scaled(&k3, h), end);
    // (k1 + 2 k2 + 2 k3 + k4) h / 6, summed in that order.
    let sum = k1
        .plus_scaled(&k2, 2.0)
        .plus_scaled(&k3, 2.0)
        .plus_scaled(&k4, 1.0);
    y.plus_scaled(&sum, h / 6.0)
}

/// The linear pieces of a step from `t0` to `t_end` whose input goes from `start` to `end`
/// through `interior` breakpoints `(t, before, after)` (in time order, strictly inside):
/// `each(h, u0, u1)` for each piece in time order, the input linear from `u0` to `u1` over
/// `h`, one-sided values at each breakpoint. A breakpoint at or before the pieces' time so
/// far (two at one time) ends no piece but moves the input to its `after`.
#[inline]
pub fn pieces<U: Copy>(
    (t0, t_end): (f64, f64),
    (start, end): (U, U),
    interior: impl IntoIterator<Item = (f64, U, U)>,
    mut each: impl FnMut(f64, U, U),
) {
    let mut t = t0;
    let mut u = start;
    for (bp, before, after) in interior {
        if bp > t {
            each(bp - t, u, before);
            t = bp;
        }
        u = after;
    }
    if t_end > t {
        each(t_end - t, u, end);
    }
}

/// A model stepped by RK4 whose coordinates stop at walls (`WALLS` of them), with what is its
/// own: its sub-step, which walls a state is past, and the landing on a wall.
pub trait Walled {
    /// The state, with whatever marks a coordinate resting on its wall.
    type State;
    /// The input, linear over a piece.
    type Input: Lerp;
    /// How many walls [`Self::past`] tells apart.
    const WALLS: usize;

    /// One RK4 sub-step of length `h` from `state`, the input linear from `start` to `end`
    /// (a resting coordinate held on its wall).
    fn substep(
        &self,
        state: &Self::State,
        h: f64,
        start: Self::Input,
        end: Self::Input,
    ) -> Self::State;

    /// Whether a coordinate free in `state` is past wall `wall`.
    fn past(&self, state: &Self::State, wall: usize) -> bool;

    /// At `reached`, the sub-step cut where it reaches wall `wall` (`uncut` the whole
    /// sub-step's end): put the coordinate on the wall and take the impact, leaving it resting
    /// there if it rebounds too slowly.
    fn land(&self, reached: &mut Self::State, wall: usize, uncut: &Self::State);

    /// After a sub-step in free flight ending with the input `input`: a resting coordinate
    /// leaves its wall when the loads pull it away.
    fn release(&self, state: &mut Self::State, input: Self::Input);
}

/// The number of halvings that locate a contact inside a sub-step (2^-40 of its length).
const BISECTIONS: usize = 40;

/// Where a [`walk`]'s sub-steps fall, and its inputs along them.
pub trait Schedule<U> {
    /// The next sub-step from the walk's time: its length and the inputs at its start and at
    /// its end; `None` when the walk is over.
    fn next(&mut self) -> Option<(f64, U, U)>;
    /// The input a time `s` into the sub-step [`Self::next`] gave (its end's value at a
    /// breakpoint).
    fn within(&self, s: f64) -> U;
    /// The walk took the whole sub-step of length `k`; the input now (its value just after).
    fn stepped(&mut self, k: f64) -> U;
    /// The walk landed on a wall a time `s` into the sub-step.
    fn landed(&mut self, s: f64);
}

/// Equal sub-steps of at most `max_step` over a piece of length `h` whose input is linear
/// from `u0` to `u1`; after a landing the walk goes on from it with the same length, the
/// last sub-step shortened to end on the piece.
#[derive(Debug, Clone, Copy)]
pub struct EqualSubsteps<U> {
    h: f64,
    sub: f64,
    u: (U, U),
    s: f64,
    /// A sub-step shorter than this ends the piece (the rounding of the sums of `s`).
    tiny: f64,
}

impl<U: Lerp> EqualSubsteps<U> {
    /// The sub-steps of a piece of length `h`, the input from `u0` to `u1`.
    #[inline]
    pub fn new(h: f64, (u0, u1): (U, U), max_step: f64) -> Self {
        let n = (h / max_step).ceil().max(1.0);
        Self {
            h,
            sub: h / n,
            u: (u0, u1),
            s: 0.0,
            tiny: 1e-9 * h,
        }
    }

    #[inline(always)]
    fn at(&self, s: f64) -> U {
        self.u.0.toward(self.u.1, s / self.h)
    }
}

impl<U: Lerp> Schedule<U> for EqualSubsteps<U> {
    #[inline]
    fn next(&mut self) -> Option<(f64, U, U)> {
        (self.s < self.h - self.tiny).then(|| {
            let k = self.sub.min(self.h - self.s);
            (k, self.at(self.s), self.at(self.s + k))
        })
    }

    #[inline]
    fn within(&self, s: f64) -> U {
        self.at(self.s + s)
    }

    #[inline]
    fn stepped(&mut self, k: f64) -> U {
        self.s += k;
        self.at(self.s)
    }

    #[inline]
    fn landed(&mut self, s: f64) {
        self.s += s.max(self.tiny);
    }
}

/// Integrates `state` of `model` by RK4 over the sub-steps of `schedule`. A sub-step that
/// takes a free coordinate past its wall is cut where it reaches it (by bisection on the
/// sub-step's length), the model lands there, and the walk goes on from the landing; after a
/// sub-step in free flight the model may release a resting coordinate.
pub fn walk<W: Walled>(model: &W, state: &mut W::State, schedule: &mut impl Schedule<W::Input>) {
    while let Some((k, ua, ub)) = schedule.next() {
        let next = model.substep(state, k, ua, ub);
        if let Some(wall) = (0..W::WALLS).find(|&j| model.past(&next, j)) {
            let (mut lo, mut hi) = (0.0, k);
            for _ in 0..BISECTIONS {
                let mid = 0.5 * (lo + hi);
                if model.past(&model.substep(state, mid, ua, schedule.within(mid)), wall) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let mut reached = model.substep(state, lo, ua, schedule.within(lo));
            model.land(&mut reached, wall, &next);
            *state = reached;
            schedule.landed(lo);
            continue;
        }
        *state = next;
        let now = schedule.stepped(k);
        model.release(state, now);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball on `x >= -1` under `x'' = -1`, restitution 1/2: after each impact it rises to a
    /// quarter of the height, and the walk lands it on the wall to the bisection's precision.
    struct Ball;

    impl Walled for Ball {
        type State = ([f64; 4], bool);
        type Input = f64;
        const WALLS: usize = 1;

        fn substep(&self, s: &Self::State, h: f64, a: f64, b: f64) -> Self::State {
            let rate = |y: &[f64; 4], g: f64| {
                if s.1 { [0.0; 4] } else { [y[2], 0.0, g, 0.0] }
            };
            (rk4_step(&s.0, h, (a, a.middle(b), b), rate), s.1)
        }

        fn past(&self, s: &Self::State, _wall: usize) -> bool {
            !s.1 && s.0[0] < -1.0
        }

        fn land(&self, s: &mut Self::State, _wall: usize, _uncut: &Self::State) {
            s.0[0] = -1.0;
            s.0[2] *= -0.5;
            if s.0[2].abs() < 1e-3 {
                s.0[2] = 0.0;
                s.1 = true;
            }
        }

        fn release(&self, _s: &mut Self::State, _input: f64) {}
    }

    #[test]
    fn a_bouncing_ball_lands_on_its_wall_and_loses_three_quarters_of_its_energy_each_time() {
        // Dropped from 0 (1 above the wall): it lands at sqrt(2) s with speed sqrt(2).
        let mut s = ([0.0; 4], false);
        let mut peaks = vec![];
        let mut last = 0.0f64;
        for _ in 0..400 {
            let before = s.0[2];
            walk(
                &Ball,
                &mut s,
                &mut EqualSubsteps::new(0.01, (-1.0, -1.0), 0.01),
            );
            if before > 0.0 && s.0[2] <= 0.0 {
                peaks.push(s.0[0] + 1.0);
            }
            last = last.min(s.0[0]);
        }
        assert!(last >= -1.0 - 1e-12, "never through the wall: {last}");
        // The heights after each impact: 1/4, 1/16, ... (RK4 is exact on a parabola).
        for (i, peak) in peaks.iter().take(3).enumerate() {
            let expected = 0.25f64.powi(i as i32 + 1);
            assert!(
                (peak - expected).abs() < 1e-3 * expected + 1e-4,
                "{i}: {peak} against {expected}"
            );
        }
    }

    #[test]
    fn pieces_split_a_step_at_its_breakpoints_with_one_sided_values() {
        let mut got = vec![];
        pieces(
            (1.0, 2.0),
            (0.0, 5.0),
            [(1.25, 1.0, 2.0), (1.25, 2.0, 3.0), (1.5, 3.5, 4.0)],
            |h, a, b| got.push((h, a, b)),
        );
        assert_eq!(
            got,
            vec![(0.25, 0.0, 1.0), (0.25, 3.0, 3.5), (0.5, 4.0, 5.0)]
        );
    }
}
