//! One plane's step in every lane (see the module docs of [`super`]): the [`LaneKernel`]
//! trait, the exact linear step written out over the lanes ([`ExactLanes`], the transition
//! matrices of each lane's own plant applied to all lanes at once), and any other stepping
//! taken lane by lane by the lane's own single-run stepper ([`SteppedLanes`]).

use crate::stepper::{PlaneState, PlaneStepper, StepInput};
use nalgebra::{Vector2, Vector4};

/// `[component][lane]`.
pub(super) type Lanes<const L: usize> = [[f64; L]; 4];

/// What a lane's step carries to the next beyond its four rows, by lane: the lagged scheme's
/// added accelerations ([`PlaneState::lagged_input`]; zero for every other scheme).
pub(super) type Carried<const L: usize> = [Vector2<f64>; L];

/// One plane's step in every lane: each lane's rows and carried values become exactly its
/// single run's after the step (the same operations in the same order), so a batched run's
/// metrics equal the single run's to the bit. A plane whose runs step another way is one more
/// implementor; a vehicle's liquids (`crate::coupled`) are not yet, since what they carry
/// (a resting flag, a shallow liquid's cells) is more than [`Carried`] holds.
pub(super) trait LaneKernel<const L: usize> {
    /// One step of every lane from the sample time `t0`, lane `l`'s input linear from
    /// `start[l]` to `end[l]` with no breakpoint inside.
    fn step(
        &self,
        y: &mut Lanes<L>,
        carried: &mut Carried<L>,
        t0: f64,
        start: &[f64; L],
        end: &[f64; L],
    );
}

/// One plane's exact discretisation in every lane, each lane with its own plant (a random
/// design gives every run its own): `phi[i][j][l]` is `Phi[(i, j)]` of lane `l`. A lane's
/// row is then one vector load where a shared plant's would be a broadcast, at the same cost.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct ExactLanes<const L: usize> {
    /// `Phi` by rows, by lane.
    pub(super) phi: [[[f64; L]; 4]; 4],
    pub(super) g1: [[f64; L]; 4],
    pub(super) g2: [[f64; L]; 4],
    /// The same in every lane: a lane's step is the single run's, and that has its
    /// first-order term or not.
    pub(super) first_order: bool,
}

/// The parts of an exact stepper the lanes use; `None` for the lagged and RK4 schemes.
pub(super) struct ExactParts<'p> {
    pub(super) phi: &'p nalgebra::Matrix4<f64>,
    pub(super) g1: &'p Vector4<f64>,
    pub(super) g2: &'p Vector4<f64>,
    pub(super) first_order: bool,
}

impl<'p> ExactParts<'p> {
    pub(super) fn of(stepper: &'p PlaneStepper) -> Option<Self> {
        match stepper {
            PlaneStepper::Exact {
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
            }),
            _ => None,
        }
    }
}

impl<const L: usize> ExactLanes<L> {
    /// The kernel of lane `l`'s exact stepper `steppers[l]`; `None` where a lane's scheme
    /// has no exact step (lagged, RK4), or the lanes' steps differ in their first-order term
    /// (the lagged scheme, exact for rigid cargo only, in a design that mixes cargoes).
    pub(super) fn of(steppers: [&PlaneStepper; L]) -> Option<Self> {
        let parts: Vec<ExactParts<'_>> = steppers
            .iter()
            .map(|s| ExactParts::of(s))
            .collect::<Option<_>>()?;
        let first_order = parts[0].first_order;
        if parts.iter().any(|p| p.first_order != first_order) {
            return None;
        }
        Some(Self {
            phi: std::array::from_fn(|i| std::array::from_fn(|j| lanes(|l| parts[l].phi[(i, j)]))),
            g1: std::array::from_fn(|i| lanes(|l| parts[l].g1[i])),
            g2: std::array::from_fn(|i| lanes(|l| parts[l].g2[i])),
            first_order,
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

/// [`ExactLanes`] with its first-order term known when compiled (`FIRST_ORDER`, the
/// kernel's `first_order`): a block's loop tests it once, not at every row. The exact step
/// carries nothing and does not depend on the time.
#[derive(Clone, Copy)]
pub(super) struct ExactOfOrder<'k, const L: usize, const FIRST_ORDER: bool>(
    pub(super) &'k ExactLanes<L>,
);

impl<const L: usize, const FIRST_ORDER: bool> LaneKernel<L> for ExactOfOrder<'_, L, FIRST_ORDER> {
    #[inline(always)]
    fn step(&self, y: &mut Lanes<L>, _: &mut Carried<L>, _: f64, start: &[f64; L], end: &[f64; L]) {
        self.0.step_of::<FIRST_ORDER>(y, start, end)
    }
}

/// Any plane's stepping, lane by lane: lane `l` is stepped by its own single-run stepper
/// (the lagged scheme, RK4), so it is that run's step by construction. The lanes still share
/// the gathering of the inputs and the metrics, which are computed over all lanes at once.
#[derive(Clone, Copy)]
pub(super) struct SteppedLanes<'s, const L: usize> {
    pub(super) steppers: [&'s PlaneStepper; L],
}

impl<const L: usize> LaneKernel<L> for SteppedLanes<'_, L> {
    fn step(
        &self,
        y: &mut Lanes<L>,
        carried: &mut Carried<L>,
        t0: f64,
        start: &[f64; L],
        end: &[f64; L],
    ) {
        for (l, stepper) in self.steppers.iter().enumerate() {
            let mut plane = PlaneState {
                y: Vector4::from_fn(|c, _| y[c][l]),
                lagged_input: carried[l],
            };
            let input = StepInput {
                t0,
                start: start[l],
                end: end[l],
                interior: &[],
            };
            stepper.advance(&mut plane, &input);
            for (row, value) in y.iter_mut().zip(plane.y.iter()) {
                row[l] = *value;
            }
            carried[l] = plane.lagged_input;
        }
    }
}

/// A plane's lanes as the steppers allow: the exact step over all lanes at once where every
/// lane has one, lane by lane otherwise.
#[derive(Clone, Copy)]
pub(super) enum PlaneLanes<'s, const L: usize> {
    /// Every lane's step is exact, with the same first-order term.
    Exact(ExactLanes<L>),
    /// Some lane's is not.
    Stepped(SteppedLanes<'s, L>),
}

impl<'s, const L: usize> PlaneLanes<'s, L> {
    /// The lanes of the steppers `steppers[l]`.
    pub(super) fn of(steppers: [&'s PlaneStepper; L]) -> Self {
        match ExactLanes::of(steppers) {
            Some(exact) => Self::Exact(exact),
            None => Self::Stepped(SteppedLanes { steppers }),
        }
    }
}

impl<const L: usize> LaneKernel<L> for PlaneLanes<'_, L> {
    #[inline]
    fn step(
        &self,
        y: &mut Lanes<L>,
        carried: &mut Carried<L>,
        t0: f64,
        start: &[f64; L],
        end: &[f64; L],
    ) {
        match self {
            Self::Exact(exact) => exact.step(y, start, end),
            Self::Stepped(stepped) => stepped.step(y, carried, t0, start, end),
        }
    }
}

/// `[f(0), f(1), ..]`: one operation over all lanes.
#[inline(always)]
pub(super) fn lanes<const L: usize>(f: impl Fn(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}
