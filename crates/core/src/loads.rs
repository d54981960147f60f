//! Suspension forces and the lateral load transfer ratio (paper eq. 7).

use crate::vehicle::VehicleParams;

/// Static axle loads and the geometry that turns plane moments into wheel forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadModel {
    /// Static front axle load `W_f`, N.
    pub front_static: f64,
    /// Static rear axle load `W_r`, N.
    pub rear_static: f64,
    /// Wheelbase `b`, m.
    pub wheelbase: f64,
    /// Track `T`, m.
    pub track: f64,
    /// Front share of the roll moment `psi_f`.
    pub front_roll_share: f64,
    /// `1 / b`, `psi_f / T` and `(1 - psi_f) / T`: the per-step force split multiplies.
    factors: [f64; 3],
}

/// The four suspension forces, N, in the order front-left, front-right, rear-left, rear-right.
pub type WheelForces = [f64; 4];

impl LoadModel {
    /// From the vehicle and the liquid mass.
    pub fn new(vehicle: &VehicleParams, liquid_mass: f64) -> Self {
        let weight = (vehicle.chassis_mass + liquid_mass) * vehicle.gravity;
        let psi = vehicle.front_roll_stiffness_share;
        Self {
            front_static: vehicle.front_load_share * weight,
            rear_static: (1.0 - vehicle.front_load_share) * weight,
            wheelbase: vehicle.wheelbase,
            track: vehicle.track,
            front_roll_share: psi,
            factors: [
                1.0 / vehicle.wheelbase,
                psi / vehicle.track,
                (1.0 - psi) / vehicle.track,
            ],
        }
    }

    /// `[1 / b, psi_f / T, (1 - psi_f) / T]`, as [`Self::wheel_forces`] uses them.
    #[inline]
    pub(crate) fn factors(&self) -> [f64; 3] {
        self.factors
    }

    /// Total front and rear axle loads `[W_f + M_p / b, W_r - M_p / b]`, N, under the pitch
    /// moment `m_pitch` (positive: nose down). An axle whose total is `<= 0` has lifted as a
    /// whole.
    ///
    /// ```
    /// use slosh_core::loads::LoadModel;
    /// use slosh_core::{Preset, Cargo, TankerModel};
    /// let (vehicle, tank) = Preset::Default.params();
    /// let loads = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap().loads;
    /// let [front, rear] = loads.axle_loads(1e4);
    /// assert!(front > loads.front_static && rear < loads.rear_static);
    /// assert!((front + rear - loads.front_static - loads.rear_static).abs() < 1e-6);
    /// ```
    #[inline]
    pub fn axle_loads(&self, m_pitch: f64) -> [f64; 2] {
        let inv_b = self.factors[0];
        [
            self.front_static + m_pitch * inv_b,
            self.rear_static - m_pitch * inv_b,
        ]
    }

    /// Wheel forces from the roll moment `m_roll` (positive: leaning right, i.e. to the
    /// outside of a left turn) and the pitch moment `m_pitch` (positive: nose down).
    #[inline]
    pub fn wheel_forces(&self, m_roll: f64, m_pitch: f64) -> WheelForces {
        let [_, front_share, rear_share] = self.factors;
        let [front, rear] = self.axle_loads(m_pitch);
        // Half of each axle's lateral transfer D = 2 psi M_r / T goes to each side.
        let d_front = front_share * m_roll;
        let d_rear = rear_share * m_roll;
        [
            0.5 * front - d_front,
            0.5 * front + d_front,
            0.5 * rear - d_rear,
            0.5 * rear + d_rear,
        ]
    }
}

/// LLTR of one axle from its left and right forces, and whether a wheel has lifted.
///
/// While both wheels carry load this is `|F_L - F_R| / (F_L + F_R)`, which then lies in
/// [0, 1). Once a wheel's force is `<= 0` the raw ratio is meaningless (negative or
/// unbounded for a negative axle load), so the result is exactly 1 and the lift flag is set.
///
/// ```
/// use slosh_core::loads::axle_lltr;
/// assert_eq!(axle_lltr(30e3, 10e3), (0.5, false));
/// assert_eq!(axle_lltr(-1.0, 5e3), (1.0, true));
/// ```
#[inline]
pub fn axle_lltr(left: f64, right: f64) -> (f64, bool) {
    if left > 0.0 && right > 0.0 {
        ((left - right).abs() / (left + right), false)
    } else {
        (1.0, true)
    }
}

/// The LLTR of both axles from the four wheel forces (`[FL, FR, RL, RR]`), and whether a
/// wheel of each has lifted: [`axle_lltr`] of each axle, computed with one division for the
/// two rather than one each. A run evaluates this at every step, and the vector divisions
/// were the costliest instructions of a step: `1 / (S_f S_r)` gives both reciprocals
/// (`S_r / (S_f S_r)` and `S_f / (S_f S_r)`, with the axle sums `S = F_L + F_R`). Each ratio
/// is within a few units in the last place of `axle_lltr`'s (tested), and at most 1.
///
/// ```
/// use slosh_core::loads::{axle_lltr, axle_lltrs};
/// let ([front, rear], lifts) = axle_lltrs([30e3, 10e3, 42e3, 38e3]);
/// assert!((front - 0.5).abs() < 1e-15 && (rear - axle_lltr(42e3, 38e3).0).abs() < 1e-15);
/// assert_eq!(lifts, [false, false]);
/// assert_eq!(axle_lltrs([-1.0, 5e3, 42e3, 38e3]).1, [true, false]);
/// ```
#[inline(always)]
pub fn axle_lltrs([fl, fr, rl, rr]: WheelForces) -> ([f64; 2], [bool; 2]) {
    let front_lift = !(fl > 0.0 && fr > 0.0);
    let rear_lift = !(rl > 0.0 && rr > 0.0);
    // An axle with a lifted wheel takes 1, and its sum (meaningless then) is replaced by 1
    // so that it cannot spoil the other axle's reciprocal. Selections, not branches: the
    // lanes' loop computes exactly this for 8 runs at once.
    let front_sum = if front_lift { 1.0 } else { fl + fr };
    let rear_sum = if rear_lift { 1.0 } else { rl + rr };
    let inv = 1.0 / (front_sum * rear_sum);
    // At most 1 (`f64::min(r, 1.0)`, as a selection).
    let at_most_one = |r: f64| if r < 1.0 { r } else { 1.0 };
    let front_ratio = at_most_one((fl - fr).abs() * rear_sum * inv);
    let rear_ratio = at_most_one((rl - rr).abs() * front_sum * inv);
    (
        [
            if front_lift { 1.0 } else { front_ratio },
            if rear_lift { 1.0 } else { rear_ratio },
        ],
        [front_lift, rear_lift],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// One division for both axles gives each axle's LLTR to within 8 units in the last
        /// place of its own division, the same lift flags, and never more than 1.
        #[test]
        fn both_axles_with_one_division_equal_each_alone(
            forces in prop::array::uniform4(prop_oneof![
                -1e5..1e5_f64,
                1e-3..1.0_f64,
                1e4..2e5_f64,
            ])
        ) {
            let (ratios, lifts) = axle_lltrs(forces);
            for (axle, (ratio, lift)) in ratios.iter().zip(lifts).enumerate() {
                let (alone, lift_alone) = axle_lltr(forces[2 * axle], forces[2 * axle + 1]);
                prop_assert_eq!(lift, lift_alone);
                prop_assert!(*ratio <= 1.0 && *ratio >= 0.0);
                prop_assert!(
                    (ratio - alone).abs() <= 8.0 * f64::EPSILON * alone,
                    "axle {}: {} against {}", axle, ratio, alone
                );
            }
        }
    }
}
