//! A run's input histories: the sampled distance, speed and accelerations, and the
//! breakpoints of the accelerations, in buffers reused from run to run. The manoeuvres
//! fill them (one run, or eight marched in lanes); the core's steppers read them.

use slosh_core::{Breakpoint, Channel, Excitation};

use crate::speed::Hermite;

/// A run's inputs. Samples are at `t = n dt` for `n = 0..len()`; the buffers are reused from
/// run to run (no allocation once their capacity is reached).
#[derive(Default, Clone, Debug)]
pub struct InputBuffers {
    /// Sample interval, s.
    pub dt: f64,
    /// Distance along the path, m.
    pub s: Vec<f64>,
    /// Speed, m/s.
    pub v: Vec<f64>,
    /// Lateral acceleration `v^2 kappa(s)`, m/s^2 (positive in a left turn).
    pub a_roll: Vec<f64>,
    /// Longitudinal deceleration `-dv/dt`, m/s^2 (positive while braking).
    pub a_pitch: Vec<f64>,
    /// Jumps and kinks of `a_roll` between samples, in time order.
    pub roll_breakpoints: Vec<Breakpoint>,
    /// Jumps and kinks of `a_pitch` between samples, in time order.
    pub pitch_breakpoints: Vec<Breakpoint>,
    pub(crate) scratch: Scratch,
}

#[derive(Default, Clone, Debug)]
pub(crate) struct Scratch {
    pub(crate) profile: Hermite,
    pub(crate) node_t: Vec<f64>,
    /// Monomial coefficients of the profile's intervals (see [`Hermite::monomial`]).
    pub(crate) poly: Vec<[f64; 4]>,
}

impl InputBuffers {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// The excitation for the core's steppers.
    pub fn excitation(&self) -> Excitation<'_> {
        Excitation {
            dt: self.dt,
            roll: Channel {
                samples: &self.a_roll,
                breakpoints: &self.roll_breakpoints,
            },
            pitch: Channel {
                samples: &self.a_pitch,
                breakpoints: &self.pitch_breakpoints,
            },
        }
    }

    pub(crate) fn reset(&mut self, dt: f64, n: usize) {
        self.dt = dt;
        for b in [
            &mut self.s,
            &mut self.v,
            &mut self.a_roll,
            &mut self.a_pitch,
        ] {
            b.clear();
            b.reserve(n);
        }
        self.roll_breakpoints.clear();
        self.pitch_breakpoints.clear();
    }

    /// Sets the four sample buffers to `n` samples, to be written in place (what they held
    /// is not cleared first: filling them twice costs a run about a tenth of its march), and
    /// clears the breakpoints.
    pub(crate) fn prepare_overwrite(&mut self, dt: f64, n: usize) {
        self.dt = dt;
        self.roll_breakpoints.clear();
        self.pitch_breakpoints.clear();
        self.resize(n);
    }

    /// Sets the four sample buffers to `n` samples (after [`Self::reset`], zeros), to be
    /// written in place.
    pub(crate) fn resize(&mut self, n: usize) {
        for b in [
            &mut self.s,
            &mut self.v,
            &mut self.a_roll,
            &mut self.a_pitch,
        ] {
            b.resize(n, 0.0);
        }
    }

    pub(crate) fn push(&mut self, s: f64, v: f64, a_roll: f64, a_pitch: f64) {
        self.s.push(s);
        self.v.push(v);
        self.a_roll.push(a_roll);
        self.a_pitch.push(a_pitch);
    }
}

/// Index of the last sample at or before `t_end` on a grid of step `dt` (a relative
/// tolerance of 1e-12 keeps a `t_end` that is a whole number of steps on the grid).
pub(crate) fn last_index(t_end: f64, dt: f64) -> usize {
    (t_end / dt * (1.0 + 1e-12)).floor() as usize
}
