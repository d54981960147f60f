//! Input histories: the two accelerations that excite the planes, sampled at a fixed `dt`,
//! with the breakpoints where an input jumps or kinks between (or on) samples.

/// A time at which an input jumps or kinks, with its one-sided values.
///
/// Between samples the steppers treat each input as linear, which is exact for the
/// piecewise-linear pieces of a manoeuvre but smears a jump over a whole step (and drops the
/// first-order-hold stepper to first order). A breakpoint tells the stepper to split the
/// step at `t` and to use `before` on its left and `after` on its right.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breakpoint {
    /// Time of the jump or kink, s.
    pub t: f64,
    /// Left limit of the input at `t`, m/s^2.
    pub before: f64,
    /// Right limit of the input at `t`, m/s^2.
    pub after: f64,
}

/// One input channel: samples at `t = n dt` and its breakpoints, sorted by time.
///
/// `samples[n]` is the value at `n dt`; where a breakpoint falls exactly on a sample, the
/// breakpoint's one-sided values take precedence on either side of it.
#[derive(Debug, Clone, Copy)]
pub struct Channel<'a> {
    /// Input samples, m/s^2, one per time step (`t = 0, dt, 2 dt, ...`).
    pub samples: &'a [f64],
    /// Breakpoints in increasing time order.
    pub breakpoints: &'a [Breakpoint],
}

impl<'a> Channel<'a> {
    /// A channel without breakpoints.
    pub fn smooth(samples: &'a [f64]) -> Self {
        Self {
            samples,
            breakpoints: &[],
        }
    }
}

/// The excitation of one run: lateral (roll-plane) and longitudinal (pitch-plane)
/// accelerations on a common time grid.
///
/// Sign conventions: `roll` is `a_roll = v^2 kappa`, positive in a left turn (the inertial
/// force then pushes the vehicle to the right, which is the positive side of the roll
/// plane); `pitch` is `a_pitch = -dv/dt`, positive while braking (nose-down).
#[derive(Debug, Clone, Copy)]
pub struct Excitation<'a> {
    /// Sample interval, s.
    pub dt: f64,
    /// Lateral acceleration `a_roll`.
    pub roll: Channel<'a>,
    /// Longitudinal deceleration `a_pitch`.
    pub pitch: Channel<'a>,
}
