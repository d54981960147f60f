//! One plane's step in every lane (see the module docs of [`super`]): the [`LaneKernel`]
//! trait; the exact linear step written out over the lanes ([`ExactLanes`], the transition
//! matrices of each lane's own plant applied to all lanes at once); and any other plane
//! (the lagged scheme, RK4, the bounded pendulum, shallow water) taken lane by lane by the
//! lane's own plane ([`SteppedLanes`]).

use crate::coupled::{PlaneDynamics, PlaneModel, PlaneModelState};
use crate::plane::{LinearPlane, suspension_moment};
use crate::stepper::{PlaneState, PlaneStepper, StepInput};
use crate::vehicle::Cargo;
use nalgebra::{Matrix4, Vector4};

/// `[component][lane]`.
pub(super) type Lanes<const L: usize> = [[f64; L]; 4];

/// One plane's state in every lane: the rows `[phi, phi', theta, theta']` by lane, which the
/// exact kernel steps, or each lane's own state, which a kernel that steps lane by lane
/// does (its rows are then unused).
#[derive(Clone)]
pub(super) struct PlaneLanes<const L: usize> {
    pub(super) rows: Lanes<L>,
    /// By lane; empty for the exact kernel.
    pub(super) states: Vec<PlaneModelState>,
    /// By lane: whether the lane's state has left its plane's domain (it is then no longer
    /// stepped, and the lane is rerun alone for its error).
    pub(super) out: [bool; L],
}

impl<const L: usize> PlaneLanes<L> {
    pub(super) fn new() -> Self {
        Self {
            rows: [[0.0; L]; 4],
            states: Vec::new(),
            out: [false; L],
        }
    }

    /// Lane `l`'s rows as a vector.
    fn column(&self, l: usize) -> Vector4<f64> {
        Vector4::from_fn(|c, _| self.rows[c][l])
    }

    fn set_column(&mut self, l: usize, y: &Vector4<f64>) {
        for (row, value) in self.rows.iter_mut().zip(y.iter()) {
            row[l] = *value;
        }
    }

    /// Whether lane `l`'s rows are all finite (a NaN that the bounds' running maxima pass
    /// over stays in the state).
    pub(super) fn finite(&self, l: usize) -> bool {
        self.rows.iter().all(|c| c[l].is_finite())
    }
}

/// What the metrics read of one plane's lanes after a step, by lane.
#[derive(Clone, Copy)]
pub(super) struct Seen<const L: usize> {
    /// The suspension moment, N m.
    pub(super) moment: [f64; L],
    /// The liquid's excursion relative to the tank, rad.
    pub(super) excursion: [f64; L],
    /// What the bounds are tested on: `|theta|` and `|phi|` for the exact kernel (whose
    /// domain is `|theta| <= pi/2`, `|phi| <= pi`); 0 inside its plane's domain and infinity
    /// outside for a kernel that tests each lane's own.
    pub(super) chassis: [f64; L],
    pub(super) liquid: [f64; L],
}

impl<const L: usize> Seen<L> {
    fn zero() -> Self {
        Self {
            moment: [0.0; L],
            excursion: [0.0; L],
            chassis: [0.0; L],
            liquid: [0.0; L],
        }
    }
}

/// One plane's step in every lane: each lane's state becomes exactly its single run's after
/// the step (the same operations in the same order), so a batched run's metrics equal the
/// single run's to the bit. A liquid model is stepped in lanes lane by lane by its own
/// [`PlaneDynamics`] ([`SteppedLanes`]); a faster kernel of its own is one more implementor,
/// and one more variant of [`PlaneKernel`].
pub(super) trait LaneKernel<const L: usize> {
    /// One step of every lane from the sample time `t0`, lane `l`'s input linear from
    /// `start[l]` to `end[l]` with no breakpoint inside.
    fn step(&self, lanes: &mut PlaneLanes<L>, t0: f64, start: &[f64; L], end: &[f64; L]);

    /// What the metrics read of every lane.
    fn seen(&self, lanes: &PlaneLanes<L>) -> Seen<L>;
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
struct ExactParts<'p> {
    phi: &'p Matrix4<f64>,
    g1: &'p Vector4<f64>,
    g2: &'p Vector4<f64>,
    first_order: bool,
}

impl<'p> ExactParts<'p> {
    fn of(stepper: &'p PlaneStepper) -> Option<Self> {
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

/// What the metrics read of a linear plane's rows, lane by lane: the single run's
/// observation ([`LinearPlane::suspension_moment`] and `slosh_angle`).
#[derive(Clone, Copy)]
pub(super) struct Observed<const L: usize> {
    /// Suspension moment `k theta + c theta'`.
    stiffness: [f64; L],
    damping: [f64; L],
    /// 1 where the lane's cargo sloshes.
    sloshing: [f64; L],
}

impl<const L: usize> Observed<L> {
    fn of(planes: [&LinearPlane; L]) -> Self {
        Self {
            stiffness: lanes(|l| planes[l].stiffness),
            damping: lanes(|l| planes[l].damping),
            sloshing: lanes(|l| {
                if planes[l].cargo == Cargo::Sloshing {
                    1.0
                } else {
                    0.0
                }
            }),
        }
    }

    /// The metrics' reading of rows `y`, as the single run's `ExactPlane` observes them.
    #[inline(always)]
    // One index over the lanes of every array: the loop the compiler vectorises.
    #[allow(clippy::needless_range_loop)]
    fn seen(&self, y: &Lanes<L>) -> Seen<L> {
        let mut seen = Seen::zero();
        for l in 0..L {
            seen.moment[l] =
                suspension_moment(self.stiffness[l], self.damping[l], y[2][l], y[3][l]);
            seen.excursion[l] = if self.sloshing[l] == 1.0 {
                (y[0][l] - y[2][l]).abs()
            } else {
                0.0
            };
            seen.chassis[l] = y[2][l].abs();
            seen.liquid[l] = y[0][l].abs();
        }
        seen
    }
}

/// [`ExactLanes`] with its first-order term known when compiled (`FIRST_ORDER`, the
/// kernel's `first_order`): a block's loop tests it once, not at every row. The exact step
/// does not depend on the time.
#[derive(Clone, Copy)]
pub(super) struct ExactOfOrder<'k, const L: usize, const FIRST_ORDER: bool>(
    pub(super) &'k ExactLanes<L>,
    pub(super) &'k Observed<L>,
);

impl<const L: usize, const FIRST_ORDER: bool> LaneKernel<L> for ExactOfOrder<'_, L, FIRST_ORDER> {
    #[inline(always)]
    fn step(&self, lanes: &mut PlaneLanes<L>, _: f64, start: &[f64; L], end: &[f64; L]) {
        self.0.step_of::<FIRST_ORDER>(&mut lanes.rows, start, end)
    }

    #[inline(always)]
    fn seen(&self, lanes: &PlaneLanes<L>) -> Seen<L> {
        self.1.seen(&lanes.rows)
    }
}

/// Any plane, lane by lane: lane `l` is stepped by its own plane, so it is that run's step by
/// construction. The lanes still share the gathering of the inputs and the metrics, which are
/// computed over all lanes at once.
#[derive(Clone, Copy)]
pub(super) struct SteppedLanes<'s, const L: usize> {
    pub(super) planes: [&'s PlaneModel; L],
}

impl<const L: usize> SteppedLanes<'_, L> {
    /// Lane `l` over `input`, unless it has left its plane's domain. Inlined, with the
    /// plane's choice of model, into the lanes' block (compiled for FMA where the CPU has
    /// it): a linear pendulum's exact step then runs as FMA instructions there.
    #[inline(always)]
    fn step_lane(&self, lanes: &mut PlaneLanes<L>, l: usize, input: &StepInput<'_>) {
        if !lanes.out[l] {
            let plane = self.planes[l];
            plane.advance(&mut lanes.states[l], input);
            lanes.out[l] = !plane.in_bounds(&lanes.states[l]);
        }
    }
}

impl<const L: usize> LaneKernel<L> for SteppedLanes<'_, L> {
    #[inline(always)]
    fn step(&self, lanes: &mut PlaneLanes<L>, t0: f64, start: &[f64; L], end: &[f64; L]) {
        for l in 0..L {
            let input = StepInput {
                t0,
                start: start[l],
                end: end[l],
                interior: &[],
            };
            self.step_lane(lanes, l, &input);
        }
    }

    fn seen(&self, lanes: &PlaneLanes<L>) -> Seen<L> {
        let mut seen = Seen::zero();
        for (l, plane) in self.planes.iter().enumerate() {
            if lanes.out[l] {
                seen.chassis[l] = f64::INFINITY;
            } else {
                let state = &lanes.states[l];
                seen.moment[l] = plane.suspension_moment(state);
                seen.excursion[l] = plane.excursion(state);
            }
        }
        seen
    }
}

/// A plane's kernel as its lanes' planes allow: the exact step over all lanes at once where
/// every lane has the linear pendulum with an exact stepper, lane by lane otherwise.
#[derive(Clone, Copy)]
pub(super) enum PlaneKernel<'s, const L: usize> {
    /// Every lane's step is exact, with the same first-order term.
    Exact {
        lanes: ExactLanes<L>,
        observed: Observed<L>,
        steppers: [&'s PlaneStepper; L],
    },
    /// Some lane's is not.
    Stepped(SteppedLanes<'s, L>),
}

impl<'s, const L: usize> PlaneKernel<'s, L> {
    /// The kernel of the planes `planes[l]`.
    pub(super) fn of(planes: [&'s PlaneModel; L]) -> Self {
        let linear: Option<Vec<_>> = planes
            .iter()
            .map(|p| match p {
                PlaneModel::Exact(exact) => Some(exact),
                _ => None,
            })
            .collect();
        let exact = linear.and_then(|linear| {
            let steppers: [&PlaneStepper; L] = std::array::from_fn(|l| &linear[l].stepper);
            let observed = Observed::of(std::array::from_fn(|l| &linear[l].plane));
            ExactLanes::of(steppers).map(|lanes| Self::Exact {
                lanes,
                observed,
                steppers,
            })
        });
        exact.unwrap_or(Self::Stepped(SteppedLanes { planes }))
    }

    /// Every lane at rest in `states[l]`.
    pub(super) fn lanes(&self, states: Vec<PlaneModelState>) -> PlaneLanes<L> {
        let mut lanes = PlaneLanes::new();
        match self {
            Self::Exact { .. } => {
                for (l, state) in states.iter().enumerate() {
                    lanes.set_column(l, &exact(state).y);
                }
            }
            Self::Stepped(_) => lanes.states = states,
        }
        lanes
    }

    /// Lane `l`'s state, as its single run holds it.
    pub(super) fn state(&self, lanes: &PlaneLanes<L>, l: usize) -> PlaneModelState {
        match self {
            Self::Exact { .. } => PlaneModelState::Exact(PlaneState::at(lanes.column(l))),
            Self::Stepped(_) => lanes.states[l].clone(),
        }
    }

    /// Lane `l` alone over `input`, breakpoints inside it and all, by its single run's step
    /// (a step at which a lane's input is not simply its samples).
    pub(super) fn step_lane(&self, lanes: &mut PlaneLanes<L>, l: usize, input: &StepInput<'_>) {
        match self {
            Self::Exact { steppers, .. } => {
                let mut plane = PlaneState::at(lanes.column(l));
                steppers[l].advance(&mut plane, input);
                lanes.set_column(l, &plane.y);
            }
            Self::Stepped(stepped) => stepped.step_lane(lanes, l, input),
        }
    }
}

impl<const L: usize> LaneKernel<L> for PlaneKernel<'_, L> {
    #[inline]
    fn step(&self, lanes: &mut PlaneLanes<L>, t0: f64, start: &[f64; L], end: &[f64; L]) {
        match self {
            Self::Exact { lanes: exact, .. } => exact.step(&mut lanes.rows, start, end),
            Self::Stepped(stepped) => stepped.step(lanes, t0, start, end),
        }
    }

    #[inline]
    fn seen(&self, lanes: &PlaneLanes<L>) -> Seen<L> {
        match self {
            Self::Exact { observed, .. } => observed.seen(&lanes.rows),
            Self::Stepped(stepped) => stepped.seen(lanes),
        }
    }
}

/// The linear pendulum's state (the exact kernel's lanes are all linear pendulums).
fn exact(state: &PlaneModelState) -> &PlaneState {
    match state {
        PlaneModelState::Exact(s) => s,
        _ => unreachable!("the exact kernel's lanes are linear pendulums"),
    }
}

/// `[f(0), f(1), ..]`: one operation over all lanes.
#[inline(always)]
pub(super) fn lanes<const L: usize>(f: impl Fn(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}
