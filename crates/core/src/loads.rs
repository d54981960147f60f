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
    /// `W_f / 2`, `W_r / 2` and `1 / 2b`: the per-step half axle loads' constants
    /// ([`Self::halves_and_transfers`]).
    halves: [f64; 3],
}

/// The four suspension forces, N, in the order front-left, front-right, rear-left, rear-right.
pub type WheelForces = [f64; 4];

impl LoadModel {
    /// From the vehicle and the liquid mass.
    pub fn new(vehicle: &VehicleParams, liquid_mass: f64) -> Self {
        let weight = (vehicle.chassis_mass + liquid_mass) * vehicle.gravity;
        let psi = vehicle.front_roll_stiffness_share;
        let (front_static, rear_static) = (
            vehicle.front_load_share * weight,
            (1.0 - vehicle.front_load_share) * weight,
        );
        let inv_b = 1.0 / vehicle.wheelbase;
        Self {
            front_static,
            rear_static,
            wheelbase: vehicle.wheelbase,
            track: vehicle.track,
            front_roll_share: psi,
            factors: [inv_b, psi / vehicle.track, (1.0 - psi) / vehicle.track],
            halves: [0.5 * front_static, 0.5 * rear_static, 0.5 * inv_b],
        }
    }

    /// `[1 / b, psi_f / T, (1 - psi_f) / T]`, as [`Self::wheel_forces`] uses them.
    #[inline]
    pub(crate) fn factors(&self) -> [f64; 3] {
        self.factors
    }

    /// `[W_f / 2, W_r / 2, 1 / 2b]`, as [`Self::halves_and_transfers`] uses them.
    #[inline]
    pub(crate) fn halves(&self) -> [f64; 3] {
        self.halves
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

    /// Half of each axle's total load, `[W_f + M_p / b, W_r - M_p / b] / 2`, and each
    /// axle's side-to-side transfer `[psi_f, 1 - psi_f] M_r / T`, N, under the roll moment
    /// `m_roll` and the pitch moment `m_pitch`: the left wheel of an axle carries `h - d`
    /// and the right `h + d` ([`Self::wheel_forces`]). Each half load is exactly half of
    /// [`Self::axle_loads`]' (the factors are halved, and halving is exact).
    #[inline(always)]
    pub fn halves_and_transfers(&self, m_roll: f64, m_pitch: f64) -> ([f64; 2], [f64; 2]) {
        let [_, front_share, rear_share] = self.factors;
        let [half_front, half_rear, half_inv_b] = self.halves;
        (
            [
                half_front + m_pitch * half_inv_b,
                half_rear - m_pitch * half_inv_b,
            ],
            [front_share * m_roll, rear_share * m_roll],
        )
    }

    /// Wheel forces from the roll moment `m_roll` (positive: leaning right, i.e. to the
    /// outside of a left turn) and the pitch moment `m_pitch` (positive: nose down).
    #[inline]
    pub fn wheel_forces(&self, m_roll: f64, m_pitch: f64) -> WheelForces {
        let (halves, transfers) = self.halves_and_transfers(m_roll, m_pitch);
        wheel_forces_of(halves, transfers)
    }
}

/// The wheel forces `[h_f - d_f, h_f + d_f, h_r - d_r, h_r + d_r]` of each axle's half load
/// `h` and side-to-side transfer `d` ([`LoadModel::halves_and_transfers`]): half of each
/// axle's lateral transfer `D = 2 psi M_r / T` goes to each side.
#[inline(always)]
pub(crate) fn wheel_forces_of([front, rear]: [f64; 2], [d_front, d_rear]: [f64; 2]) -> WheelForces {
    [
        front - d_front,
        front + d_front,
        rear - d_rear,
        rear + d_rear,
    ]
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

/// The LLTR of both axles, and whether a wheel of each has lifted, from each axle's half
/// load `h` and side-to-side transfer `d` ([`LoadModel::halves_and_transfers`]; the wheels
/// carry `h - d` and `h + d`): [`axle_lltr`] of each axle, in the form a run evaluates at
/// every step.
///
/// - The LLTR is `|d| / h`, which equals `|F_L - F_R| / (F_L + F_R)` but takes `|d|` as it
///   is rather than from the difference of two nearly equal forces, and costs fewer
///   operations.
/// - A wheel has lifted when `h <= |d|`: the same test as `F_L > 0 && F_R > 0` on the forces
///   `h - d` and `h + d` (the sign of a difference of two doubles is exact).
/// - One division serves both axles: `1 / (h_f h_r)` gives both reciprocals. The vector
///   divisions used to be the costliest instructions of a step.
///
/// Each ratio is within a few units in the last place of `|d| / h` (tested), and at most 1.
///
/// ```
/// use slosh_core::loads::{axle_lltr, axle_lltrs};
/// // Wheels of 10 and 30 kN in front, 38 and 42 kN behind.
/// let ([front, rear], lifts) = axle_lltrs([20e3, 40e3], [10e3, 2e3]);
/// assert!((front - 0.5).abs() < 1e-15 && (rear - axle_lltr(38e3, 42e3).0).abs() < 1e-15);
/// assert_eq!(lifts, [false, false]);
/// // A wheel at zero load has lifted: the axle's LLTR is 1.
/// assert_eq!(axle_lltrs([20e3, 40e3], [-20e3, 2e3]), ([1.0, rear], [true, false]));
/// ```
#[inline(always)]
pub fn axle_lltrs(
    halves: [f64; 2],
    [front_transfer, rear_transfer]: [f64; 2],
) -> ([f64; 2], [bool; 2]) {
    axle_lltrs_of_magnitudes(halves, [front_transfer.abs(), rear_transfer.abs()])
}

/// [`axle_lltrs`] from the transfers' magnitudes `|d|`, for a caller that has them without
/// the signs (the SIMD lanes take one `abs` of the roll moment for both axles).
///
/// ```
/// use slosh_core::loads::{axle_lltrs, axle_lltrs_of_magnitudes};
/// let halves = [20e3, 40e3];
/// assert_eq!(axle_lltrs_of_magnitudes(halves, [10e3, 2e3]), axle_lltrs(halves, [-10e3, 2e3]));
/// ```
#[inline(always)]
pub fn axle_lltrs_of_magnitudes(
    [front_half, rear_half]: [f64; 2],
    [front_d, rear_d]: [f64; 2],
) -> ([f64; 2], [bool; 2]) {
    // Negated so that a NaN counts as a lift, as `!(F_L > 0 && F_R > 0)` does.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let [front_lift, rear_lift] = [!(front_half > front_d), !(rear_half > rear_d)];
    // An axle with a lifted wheel takes 1, and its half load (meaningless then) is replaced
    // by 1 so that it cannot spoil the other axle's reciprocal. Selections, not branches:
    // the lanes' loop computes exactly this for 8 runs at once.
    let front_h = if front_lift { 1.0 } else { front_half };
    let rear_h = if rear_lift { 1.0 } else { rear_half };
    let inv = 1.0 / (front_h * rear_h);
    // At most 1 (`f64::min(r, 1.0)`, as a selection).
    let at_most_one = |r: f64| if r < 1.0 { r } else { 1.0 };
    let front_ratio = at_most_one(front_d * rear_h * inv);
    let rear_ratio = at_most_one(rear_d * front_h * inv);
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
        /// Both axles with one division: each LLTR within 4 units in the last place of its
        /// own division `|d| / h`, within rounding of `axle_lltr` on the wheel forces, the
        /// same lift flags as `axle_lltr`, and never more than 1.
        #[test]
        fn both_axles_with_one_division_equal_each_alone(
            halves in prop::array::uniform2(prop_oneof![
                -1e5..1e5_f64,
                1e-3..1.0_f64,
                1e4..2e5_f64,
            ]),
            transfers in prop::array::uniform2(prop_oneof![
                -1e5..1e5_f64,
                -1.0..1.0_f64,
                -2e5..2e5_f64,
            ]),
        ) {
            let (ratios, lifts) = axle_lltrs(halves, transfers);
            for (axle, (ratio, lift)) in ratios.iter().zip(lifts).enumerate() {
                let (h, d) = (halves[axle], transfers[axle]);
                let (alone, lift_alone) = axle_lltr(h - d, h + d);
                prop_assert_eq!(lift, lift_alone);
                prop_assert!(*ratio <= 1.0 && *ratio >= 0.0);
                if !lift {
                    let exact = d.abs() / h;
                    prop_assert!(
                        (ratio - exact).abs() <= 4.0 * f64::EPSILON * exact,
                        "axle {}: {} against {}", axle, ratio, exact
                    );
                    // The wheel forces' form loses |d| / h's digits to the difference
                    // F_L - F_R when |d| << h: it agrees within that rounding.
                    prop_assert!(
                        (ratio - alone).abs() <= 8.0 * f64::EPSILON * (h + d.abs()) / h,
                        "axle {}: {} against {}", axle, ratio, alone
                    );
                } else {
                    prop_assert_eq!(*ratio, 1.0);
                }
            }
        }
    }

    /// Half loads and transfers are exactly the wheel forces' halves and differences.
    #[test]
    fn halves_are_half_the_axle_loads() {
        let (vehicle, tank) = crate::Preset::PaperTable1.params();
        let model = crate::TankerModel::new(&vehicle, &tank, crate::Cargo::Sloshing).unwrap();
        let loads = model.loads;
        for (m_roll, m_pitch) in [(0.0, 0.0), (3.7e4, -2.1e5), (-1.3e5, 8.9e4)] {
            let ([hf, hr], [df, dr]) = loads.halves_and_transfers(m_roll, m_pitch);
            let [front, rear] = loads.axle_loads(m_pitch);
            assert_eq!((2.0 * hf, 2.0 * hr), (front, rear));
            assert_eq!(
                loads.wheel_forces(m_roll, m_pitch),
                [
                    0.5 * front - df,
                    0.5 * front + df,
                    0.5 * rear - dr,
                    0.5 * rear + dr
                ]
            );
        }
    }
}
