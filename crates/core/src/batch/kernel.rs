//! One plane's exact linear step in every lane: the transition matrices of each lane's own
//! plant, applied to all lanes at once (see the module docs of [`super`]).

use crate::stepper::PlaneStepper;
use crate::vehicle::Cargo;
use nalgebra::Vector4;

/// `[component][lane]`.
pub(super) type Lanes<const L: usize> = [[f64; L]; 4];

/// One plane's exact discretisation in every lane, each lane with its own plant (a random
/// design gives every run its own): `phi[i][j][l]` is `Phi[(i, j)]` of lane `l`. A lane's
/// row is then one vector load where a shared plant's would be a broadcast, at the same cost.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct LaneKernel<const L: usize> {
    /// `Phi` by rows, by lane.
    pub(super) phi: [[[f64; L]; 4]; 4],
    pub(super) g1: [[f64; L]; 4],
    pub(super) g2: [[f64; L]; 4],
    /// The same in every lane: a lane's step is the single run's, and that has its
    /// first-order term or not.
    pub(super) first_order: bool,
    /// Suspension moment `k theta + c theta'`.
    pub(super) stiffness: [f64; L],
    pub(super) damping: [f64; L],
    /// 1 where the lane's cargo sloshes.
    pub(super) sloshing: [f64; L],
}

/// The parts of an exact stepper the lanes use; `None` for the lagged and RK4 schemes.
pub(super) struct ExactParts<'p> {
    pub(super) phi: &'p nalgebra::Matrix4<f64>,
    pub(super) g1: &'p Vector4<f64>,
    pub(super) g2: &'p Vector4<f64>,
    pub(super) first_order: bool,
    pub(super) stiffness: f64,
    pub(super) damping: f64,
    pub(super) sloshing: bool,
}

impl<'p> ExactParts<'p> {
    pub(super) fn of(stepper: &'p PlaneStepper) -> Option<Self> {
        match stepper {
            PlaneStepper::Exact {
                plane,
                phi,
                g1,
                g2,
                first_order,
                ..
            } => Some(Self {
                phi,
                g1,
                g2,
                first_order: *first_order,
                stiffness: plane.stiffness,
                damping: plane.damping,
                sloshing: plane.cargo == Cargo::Sloshing,
            }),
            _ => None,
        }
    }
}

impl<const L: usize> LaneKernel<L> {
    /// The kernel of lane `l`'s exact stepper `steppers[l]`; `None` where a lane's scheme
    /// has no exact step (lagged, RK4). The steppers share their scheme
    /// ([`lanes_compatible`]), so their first-order term too.
    pub(super) fn of(steppers: [&PlaneStepper; L]) -> Option<Self> {
        let parts: Vec<ExactParts<'_>> = steppers
            .iter()
            .map(|s| ExactParts::of(s))
            .collect::<Option<_>>()?;
        let first_order = parts[0].first_order;
        debug_assert!(parts.iter().all(|p| p.first_order == first_order));
        Some(Self {
            phi: std::array::from_fn(|i| std::array::from_fn(|j| lanes(|l| parts[l].phi[(i, j)]))),
            g1: std::array::from_fn(|i| lanes(|l| parts[l].g1[i])),
            g2: std::array::from_fn(|i| lanes(|l| parts[l].g2[i])),
            first_order,
            stiffness: lanes(|l| parts[l].stiffness),
            damping: lanes(|l| parts[l].damping),
            sloshing: lanes(|l| if parts[l].sloshing { 1.0 } else { 0.0 }),
        })
    }

    /// One step of every lane, with the input linear from `start` to `end`: each lane's
    /// rows are `exact_row`, the single run's step.
    #[inline(always)]
    pub(super) fn step(&self, y: &mut Lanes<L>, start: &[f64; L], end: &[f64; L]) {
        if self.first_order {
            self.step_of::<true>(y, start, end)
        } else {
            self.step_of::<false>(y, start, end)
        }
    }

    /// [`Self::step`] with its first-order term (`FIRST_ORDER`, the kernel's
    /// `first_order`) known when compiled: a block's loop tests it once, not at every row.
    #[inline(always)]
    pub(super) fn step_of<const FIRST_ORDER: bool>(
        &self,
        y: &mut Lanes<L>,
        start: &[f64; L],
        end: &[f64; L],
    ) {
        debug_assert_eq!(FIRST_ORDER, self.first_order);
        let old = *y;
        let change: [f64; L] = lanes(|l| end[l] - start[l]);
        // `exact_row` written out over the lanes (the same operations in the same order),
        // as plain loops over the lanes: building each lane's row as an array and calling it
        // made the compiler vectorise along the row, with shuffles, instead of the lanes.
        for (i, row) in self.phi.iter().enumerate() {
            let mut acc = [0.0; L];
            for l in 0..L {
                let mut a = row[0][l].mul_add(old[0][l], row[1][l] * old[1][l]);
                a = row[2][l].mul_add(old[2][l], a);
                a = row[3][l].mul_add(old[3][l], a);
                acc[l] = self.g1[i][l].mul_add(start[l], a);
            }
            if FIRST_ORDER {
                for l in 0..L {
                    acc[l] = self.g2[i][l].mul_add(change[l], acc[l]);
                }
            }
            y[i] = acc;
        }
    }
}

/// `[f(0), f(1), ..]`: one operation over all lanes.
#[inline(always)]
pub(super) fn lanes<const L: usize>(f: impl Fn(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}
