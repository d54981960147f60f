//! The lanes' metrics: what they read of the load model, lane by lane, and the running
//! metrics of every lane, the single run's accumulator written over the lanes
//! (see the module docs of [`super`]).

use super::kernel::{Seen, lanes};
use crate::loads::axle_lltrs_of_magnitudes;
use crate::run::{Axle, Simulator};

/// What the lanes' metrics read of the load model, lane by lane.
#[derive(Clone, Copy)]
pub(super) struct LaneLoads<const L: usize> {
    /// [`LoadModel::halves_and_transfers`]' constants: half the static axle loads, `1 / 2b`,
    /// `|psi_f / T|` and `|(1 - psi_f) / T|`.
    half_front_static: [f64; L],
    half_rear_static: [f64; L],
    half_inv_b: [f64; L],
    front_share: [f64; L],
    rear_share: [f64; L],
}

impl<const L: usize> LaneLoads<L> {
    /// Lane `l`'s from `sims[l]`: its load model.
    pub(super) fn of(sims: [&Simulator; L]) -> Self {
        // The shares' magnitudes: the lanes need only the transfers' (see `LaneMetrics::add`).
        let share = |k: usize| lanes(|l| sims[l].loads.factors()[k].abs());
        let half = |k: usize| lanes(|l| sims[l].loads.halves()[k]);
        Self {
            half_front_static: half(0),
            half_rear_static: half(1),
            half_inv_b: half(2),
            front_share: share(1),
            rear_share: share(2),
        }
    }
}

/// The running metrics of every lane: the fields of the single-run accumulator, by lane.
/// Indices and flags are held as `f64` (indices are exact below 2^53; flags are 0 or 1) so
/// that every field has the width of the state and the loop over lanes vectorises.
#[derive(Clone, Copy)]
#[repr(C)]
pub(super) struct LaneMetrics<const L: usize> {
    pub(super) front_max: [f64; L],
    pub(super) rear_max: [f64; L],
    /// The first sample index at which each axle's LLTR reached its maximum so far. The
    /// single run's peak (the first sample at which `max(front, rear)` reached its maximum,
    /// on the front axle where both are equal there) follows from these and the maxima
    /// ([`LaneMetrics::peak`]); tracking it directly took a comparison of the two axles
    /// and two more selections at every step.
    pub(super) front_peak_index: [f64; L],
    pub(super) rear_peak_index: [f64; L],
    pub(super) sum_front: [f64; L],
    pub(super) sum_rear: [f64; L],
    pub(super) sum_max: [f64; L],
    /// Index of the first wheel lift on the front and on the rear axle, infinity while
    /// none: the run's first lift is the smaller, on the front axle where both are equal
    /// (the single run's order). A running minimum of the sample index, two operations a
    /// step where tracking the first lift itself took about ten.
    pub(super) front_lift_index: [f64; L],
    pub(super) rear_lift_index: [f64; L],
    pub(super) slosh_roll: [f64; L],
    pub(super) slosh_pitch: [f64; L],
    /// Smallest halves of the front and rear axle loads so far, N (doubled and divided by
    /// the static loads once, when the lane is finished).
    pub(super) front_half_min: [f64; L],
    pub(super) rear_half_min: [f64; L],
    /// The largest `|theta|` and `|phi|` of either plane after any step so far, rad, as the
    /// kernels see them ([`Seen`]: infinity once a lane left a plane that tests its own
    /// domain). An exact lane stayed inside the divergence bounds (`|theta| <= pi/2`,
    /// `|phi| <= pi`, tested after every step of a single run) if these are inside them and
    /// its state is still finite: a NaN, which a running maximum passes over, spreads to
    /// every component of the state at the next step (`0 * NaN` is NaN) and stays there.
    /// Testing the bounds once, at the end, takes half the operations of testing them at
    /// every step.
    pub(super) theta_abs_max: [f64; L],
    pub(super) phi_abs_max: [f64; L],
}

impl<const L: usize> LaneMetrics<L> {
    pub(super) fn new() -> Self {
        Self {
            front_max: [0.0; L],
            rear_max: [0.0; L],
            front_peak_index: [0.0; L],
            rear_peak_index: [0.0; L],
            sum_front: [0.0; L],
            sum_rear: [0.0; L],
            sum_max: [0.0; L],
            front_lift_index: [f64::INFINITY; L],
            rear_lift_index: [f64::INFINITY; L],
            slosh_roll: [0.0; L],
            slosh_pitch: [0.0; L],
            front_half_min: [f64::INFINITY; L],
            rear_half_min: [f64::INFINITY; L],
            theta_abs_max: [0.0; L],
            phi_abs_max: [0.0; L],
        }
    }

    /// Whether lane `l` stayed inside the divergence bounds after every step so far, given
    /// that its current state is finite (see `theta_abs_max`).
    pub(super) fn in_bounds(&self, l: usize) -> bool {
        use std::f64::consts::{FRAC_PI_2, PI};
        self.theta_abs_max[l] <= FRAC_PI_2 && self.phi_abs_max[l] <= PI
    }

    /// Lane `l`'s largest `max(front, rear)`, the first sample index at which it was
    /// reached, and the axle it was on, as the single run records them. Every LLTR is at
    /// least 0 (a lane whose LLTR is NaN is rerun alone), so the maxima, which start at 0,
    /// are the single run's, whose `best` starts at -1 so that the first sample sets it.
    /// - An axle whose maximum is the larger reached the run's maximum first at its own
    ///   peak index: the other axle never came as high.
    /// - Where the maxima are equal, the run's peak is the earlier of the two indices, on
    ///   the front axle where they are the same sample (the single run's `front >= rear`).
    pub(super) fn peak(&self, l: usize) -> (f64, usize, Axle) {
        let (front, rear) = (self.front_max[l], self.rear_max[l]);
        let (front_index, rear_index) = (self.front_peak_index[l], self.rear_peak_index[l]);
        let on_front = front > rear || (front == rear && front_index <= rear_index);
        if on_front {
            (front, front_index as usize, Axle::Front)
        } else {
            (rear, rear_index as usize, Axle::Rear)
        }
    }

    /// Lane `l`'s first wheel lift, as the single run records it.
    pub(super) fn first_lift(&self, l: usize) -> Option<(usize, Axle)> {
        let (front, rear) = (self.front_lift_index[l], self.rear_lift_index[l]);
        let index = front.min(rear);
        (index != f64::INFINITY).then(|| (index as usize, axle(front <= rear)))
    }

    /// Adds sample `index` of every lane, given what the metrics read of each plane: the
    /// single run's wheel forces, `axle_lltrs` and accumulation, and the maxima its
    /// divergence test needs, lane by lane. The formulas are written out here rather than
    /// called (calling `LoadModel::wheel_forces` per lane measured slower); `tests/batch.rs`
    /// holds both copies to the same bits.
    #[inline(always)]
    pub(super) fn add(
        &mut self,
        loads: &LaneLoads<L>,
        index: f64,
        roll: &Seen<L>,
        pitch: &Seen<L>,
    ) {
        for l in 0..L {
            let (roll_moment, pitch_moment) = (roll.moment[l], pitch.moment[l]);
            let (slosh_roll, slosh_pitch) = (roll.excursion[l], pitch.excursion[l]);
            let half_inv_b = loads.half_inv_b[l];
            let front_half = loads.half_front_static[l] + pitch_moment * half_inv_b;
            let rear_half = loads.half_rear_static[l] - pitch_moment * half_inv_b;
            self.front_half_min[l] = running_min(self.front_half_min[l], front_half);
            self.rear_half_min[l] = running_min(self.rear_half_min[l], rear_half);
            // Only the transfers' magnitudes matter here: `|s M| = |s| |M|` exactly, so one
            // `abs` serves both axles (the shares are held as magnitudes).
            let moment = roll_moment.abs();
            let ([front, rear], [front_lift, rear_lift]) = axle_lltrs_of_magnitudes(
                [front_half, rear_half],
                [loads.front_share[l] * moment, loads.rear_share[l] * moment],
            );
            let front_higher = front > self.front_max[l];
            let rear_higher = rear > self.rear_max[l];
            self.front_peak_index[l] = if front_higher {
                index
            } else {
                self.front_peak_index[l]
            };
            self.rear_peak_index[l] = if rear_higher {
                index
            } else {
                self.rear_peak_index[l]
            };
            self.front_max[l] = running_max(self.front_max[l], front);
            self.rear_max[l] = running_max(self.rear_max[l], rear);
            let worst = running_max(front, rear);
            self.sum_front[l] += front;
            self.sum_rear[l] += rear;
            self.sum_max[l] += worst;
            let lift_at = |lift: bool| if lift { index } else { f64::INFINITY };
            self.front_lift_index[l] = running_min(self.front_lift_index[l], lift_at(front_lift));
            self.rear_lift_index[l] = running_min(self.rear_lift_index[l], lift_at(rear_lift));
            self.slosh_roll[l] = running_max(self.slosh_roll[l], slosh_roll);
            self.slosh_pitch[l] = running_max(self.slosh_pitch[l], slosh_pitch);
            let theta = running_max(roll.chassis[l], pitch.chassis[l]);
            let phi = running_max(roll.liquid[l], pitch.liquid[l]);
            self.theta_abs_max[l] = running_max(self.theta_abs_max[l], theta);
            self.phi_abs_max[l] = running_max(self.phi_abs_max[l], phi);
        }
    }
}

/// `m.max(x)` where `m` is not NaN (a running maximum, which starts from a number): one
/// compare and selection, a single `vmaxpd`, where `f64::max` adds a test for NaN. A NaN `x`
/// leaves `m`, as `f64::max` does. (A lane whose state or inputs are not finite is rerun
/// alone in any case.)
#[inline(always)]
fn running_max(m: f64, x: f64) -> f64 {
    if x > m { x } else { m }
}

/// `m.min(x)` where `m` is not NaN, as [`running_max`].
#[inline(always)]
fn running_min(m: f64, x: f64) -> f64 {
    if x < m { x } else { m }
}

fn axle(front: bool) -> Axle {
    if front { Axle::Front } else { Axle::Rear }
}
