//! Time steppers for one plane, behind one interface ([`PlaneStepper`]).
//!
//! * [`Scheme::ExactFoh`] / [`Scheme::ExactZoh`]: the exact discretisation of the linear
//!   plane, `Phi = exp(A dt)`, with the input held linear (first-order hold) or constant
//!   (zero-order hold) over a step. `Phi` and the input matrices come from one augmented
//!   matrix exponential (Van Loan), so a singular `A` needs no special case.
//! * [`Scheme::PaperLagged`]: the paper's transition-matrix scheme, in which each
//!   coordinate's equation sees the other's acceleration (and the centripetal term) from
//!   the previous step. Kept to reproduce the paper; it is unstable for realistic tankers
//!   (see [`lagged_amplification_factor`]).
//! * [`Scheme::Rk4`]: classic Runge-Kutta on the full nonlinear Lagrangian equations.
//!
//! Discretisation happens once, in [`PlaneStepper::new`]; [`PlaneStepper::advance`]
//! allocates nothing. A step whose interval contains input breakpoints is split there;
//! the partial-step matrices are computed on the spot (a few per run).

use crate::input::Breakpoint;
use crate::integrate::{self, rk4_step};
use crate::plane::{LinearPlane, NonlinearPlane, PlaneParams};
use crate::vehicle::Cargo;
use nalgebra::{Matrix2, Matrix4, Matrix6, SMatrix, Vector2, Vector4};

/// The time-stepping scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Scheme {
    /// Exact discretisation, input linear between samples (second order with breakpoints).
    #[default]
    ExactFoh,
    /// Exact discretisation, input held constant over a step (paper eq. 4; first order).
    ExactZoh,
    /// The paper's lagged transition-matrix scheme (zero-order hold, coupling one step late).
    PaperLagged,
    /// Classic RK4 on the nonlinear equations, with internal steps of at most
    /// [`SolverSettings::rk4_max_step`](crate::SolverSettings::rk4_max_step).
    Rk4,
}

impl Scheme {
    /// The names accepted by [`Scheme::from_name`], in the order of the variants.
    pub const NAMES: [&'static str; 4] = ["exact-foh", "exact-zoh", "paper-lagged", "rk4"];

    /// The scheme's name as written in a study file.
    pub fn as_str(self) -> &'static str {
        match self {
            Scheme::ExactFoh => "exact-foh",
            Scheme::ExactZoh => "exact-zoh",
            Scheme::PaperLagged => "paper-lagged",
            Scheme::Rk4 => "rk4",
        }
    }

    /// Parses a scheme name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES.iter().position(|n| *n == name).map(|i| {
            [
                Scheme::ExactFoh,
                Scheme::ExactZoh,
                Scheme::PaperLagged,
                Scheme::Rk4,
            ][i]
        })
    }
}

/// The state of one plane during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneState {
    /// `[phi, phi', theta, theta']`.
    pub y: Vector4<f64>,
    /// Lagged scheme only: the added accelerations `[u_phi, u_theta]` (coupling and
    /// centripetal term) that the previous step produced, used as inputs over the next.
    pub lagged_input: Vector2<f64>,
}

impl PlaneState {
    /// A state at rest in `y` (no lagged inputs: the plane starts in equilibrium).
    pub fn at(y: Vector4<f64>) -> Self {
        Self {
            y,
            lagged_input: Vector2::zeros(),
        }
    }
}

/// The input over one step `[t0, t0 + dt]`: linear from `start` to the first interior
/// breakpoint's `before`, jumping to its `after`, and so on, ending at `end`.
#[derive(Debug, Clone, Copy)]
pub struct StepInput<'a> {
    /// Time at the start of the step, s.
    pub t0: f64,
    /// Input value just after `t0`.
    pub start: f64,
    /// Input value just before `t0 + dt`.
    pub end: f64,
    /// Breakpoints strictly inside the step, in time order.
    pub interior: &'a [Breakpoint],
}

impl StepInput<'_> {
    /// The linear pieces of the step (of length `dt`), in time order: `each(h, u0, u1)`, the
    /// input linear from `u0` to `u1` over `h`, split at the step's breakpoints (one-sided
    /// values at each; [`integrate::pieces`]).
    #[inline]
    pub fn pieces(&self, dt: f64, each: impl FnMut(f64, f64, f64)) {
        self.pieces_at(dt, |_| true, each);
    }

    /// [`Self::pieces`] split only at the breakpoints `splits` keeps (the input is taken as
    /// linear through the others).
    #[inline]
    pub fn pieces_at(
        &self,
        dt: f64,
        splits: impl Fn(&Breakpoint) -> bool,
        each: impl FnMut(f64, f64, f64),
    ) {
        let interior = self.interior.iter().filter(|bp| splits(bp));
        integrate::pieces(
            (self.t0, self.t0 + dt),
            (self.start, self.end),
            interior.map(|bp| (bp.t, bp.before, bp.after)),
            each,
        );
    }
}

/// Row `i` of an exact step, `Phi_i . y + G1_i u0 + G2_i (u1 - u0)` (without `G2` for
/// zero-order hold), in fused multiply-adds: this one expression is what every exact step
/// computes, single or in lanes (`crate::batch`), so both agree to the last bit, and
/// `f64::mul_add` rounds once on every machine (in hardware where there is FMA, in the C
/// library otherwise), so they agree across machines too.
#[inline(always)]
pub(crate) fn exact_row(
    row: &[f64; 4],
    y: [f64; 4],
    g1: f64,
    g2: Option<f64>,
    start: f64,
    change: f64,
) -> f64 {
    let mut acc = row[0].mul_add(y[0], row[1] * y[1]);
    acc = row[2].mul_add(y[2], acc);
    acc = row[3].mul_add(y[3], acc);
    acc = g1.mul_add(start, acc);
    match g2 {
        Some(g2) => g2.mul_add(change, acc),
        None => acc,
    }
}

/// Exact discretisation `(Phi, G1, G2)` of `y' = A y + B u` over `h`, with `u` linear from
/// `u0` to `u1`: `y(h) = Phi y(0) + G1 u0 + G2 (u1 - u0)`.
///
/// Van Loan: `exp([[A, B, 0], [0, 0, 1/h], [0, 0, 0]] h) = [[Phi, G1, G2], [0, 1, 1], [0, 0, 1]]`.
pub fn discretise(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    h: f64,
) -> (Matrix4<f64>, Vector4<f64>, Vector4<f64>) {
    let mut m = Matrix6::<f64>::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * h));
    m.fixed_view_mut::<4, 1>(0, 4).copy_from(&(b * h));
    m[(4, 5)] = 1.0;
    let e = m.exp();
    (
        e.fixed_view::<4, 4>(0, 0).into_owned(),
        e.fixed_view::<4, 1>(0, 4).into_owned(),
        e.fixed_view::<4, 1>(0, 5).into_owned(),
    )
}

/// Zero-order-hold discretisation of the lagged scheme's plant `y' = A y + B [a, u_phi, u_theta]`.
fn discretise_zoh3(
    a: &Matrix4<f64>,
    b: &SMatrix<f64, 4, 3>,
    h: f64,
) -> (Matrix4<f64>, SMatrix<f64, 4, 3>) {
    let mut m = SMatrix::<f64, 7, 7>::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * h));
    m.fixed_view_mut::<4, 3>(0, 4).copy_from(&(b * h));
    let e = m.exp();
    (
        e.fixed_view::<4, 4>(0, 0).into_owned(),
        e.fixed_view::<4, 3>(0, 4).into_owned(),
    )
}

/// The lagged scheme's pieces: the plant with only its diagonal inertia (`A`, and `B` for
/// `[a, u_phi, u_theta]`), and the coupling `D` that maps the previous accelerations
/// `[phi'', theta'']` to the added accelerations `[u_phi, u_theta]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaggedPlant {
    a: Matrix4<f64>,
    b: SMatrix<f64, 4, 3>,
    coupling: Matrix2<f64>,
    /// `L / r_p`, the centripetal term's factor in the pendulum row.
    centripetal: f64,
}

impl LaggedPlant {
    fn new(p: &PlaneParams) -> Self {
        let (ml, rp, l) = (p.sloshing_mass, p.pendulum_length, p.pivot_height());
        let jt = p.loaded_inertia();
        let m_pend = ml * rp * rp;
        let cs = p.slosh_damping();
        let mut a = Matrix4::zeros();
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        // r_p phi'' = -g phi + a - L theta''[n-1] + L theta'^2 (phi + theta)[n-1] - slosh damper
        a[(1, 0)] = -p.gravity / rp;
        a[(1, 1)] = -cs / m_pend;
        a[(1, 3)] = cs / m_pend;
        // (J + m_l L^2) theta'' = -k_net theta - c theta' + F a - m_l L r_p phi''[n-1] - slosh damper
        a[(3, 2)] = -p.net_stiffness() / jt;
        a[(3, 3)] = -(p.damping + cs) / jt;
        a[(3, 1)] = cs / jt;
        let mut b = SMatrix::<f64, 4, 3>::zeros();
        b[(1, 0)] = 1.0 / rp;
        b[(3, 0)] = p.forcing()[1] / jt;
        b[(1, 1)] = 1.0;
        b[(3, 2)] = 1.0;
        let coupling = Matrix2::new(0.0, -l / rp, -ml * l * rp / jt, 0.0);
        Self {
            a,
            b,
            coupling,
            centripetal: l / rp,
        }
    }

    /// Accelerations `[phi'', theta'']` of state `y` under input `a` and added accelerations `u`.
    #[inline]
    fn accelerations(&self, y: &Vector4<f64>, a: f64, u: &Vector2<f64>) -> Vector2<f64> {
        let d = self.a * y;
        Vector2::new(
            d[1] + self.b[(1, 0)] * a + u[0],
            d[3] + self.b[(3, 0)] * a + u[1],
        )
    }
}

/// The one-step amplification factor (spectral radius of the homogeneous one-step map) of
/// the paper's lagged scheme for a plane at step `dt`, with the centripetal term dropped.
/// Above 1 the scheme diverges. Rigid cargo has no lagged coupling: its factor is that of
/// the exact scheme (below 1 for a damped plane).
pub fn lagged_amplification_factor(p: &PlaneParams, cargo: Cargo, dt: f64) -> f64 {
    match cargo {
        Cargo::Rigid => {
            // The 1-DOF theta block carries all the dynamics of a rigid plane.
            let plane = LinearPlane::new(p, cargo);
            let (phi, _, _) = discretise(&plane.a, &plane.b, dt);
            let block = phi.fixed_view::<2, 2>(2, 2).into_owned();
            block
                .complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max)
        }
        Cargo::Sloshing => {
            let lp = LaggedPlant::new(p);
            let (phi, gamma) = discretise_zoh3(&lp.a, &lp.b, dt);
            let gu = gamma.fixed_view::<4, 2>(0, 1).into_owned();
            // On z = [y[n], acc[n-1]] with a = 0 and the centripetal term dropped:
            // y[n+1] = Phi y[n] + Gu D acc[n-1],  acc[n] = R y[n] + D acc[n-1].
            let mut r = SMatrix::<f64, 2, 4>::zeros();
            r.set_row(0, &lp.a.row(1));
            r.set_row(1, &lp.a.row(3));
            let d = lp.coupling;
            let mut map = Matrix6::<f64>::zeros();
            map.fixed_view_mut::<4, 4>(0, 0).copy_from(&phi);
            map.fixed_view_mut::<4, 2>(0, 4).copy_from(&(gu * d));
            map.fixed_view_mut::<2, 4>(4, 0).copy_from(&r);
            map.fixed_view_mut::<2, 2>(4, 4).copy_from(&d);
            map.complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max)
        }
    }
}

/// A plane discretised for one scheme and step.
#[derive(Debug, Clone, PartialEq)]
pub enum PlaneStepper {
    /// Exact discretisation with first- or zero-order hold.
    Exact {
        /// The plant (kept for partial steps at breakpoints).
        plane: LinearPlane,
        /// `exp(A dt)`.
        phi: Matrix4<f64>,
        /// Input matrix of the held value.
        g1: Vector4<f64>,
        /// Input matrix of the input's change over the step (first-order hold only).
        g2: Vector4<f64>,
        /// `true` for first-order hold.
        first_order: bool,
        /// Split steps at kinks too, not only at jumps.
        split_kinks: bool,
        /// The step, s.
        dt: f64,
    },
    /// The paper's lagged scheme.
    Lagged {
        /// Transition matrix of the diagonal-inertia plant.
        phi: Matrix4<f64>,
        /// Input matrices for `[a, u_phi, u_theta]`.
        gamma: SMatrix<f64, 4, 3>,
        /// The plant's pieces.
        plant: LaggedPlant,
    },
    /// RK4 on the nonlinear equations.
    Rk4 {
        /// The nonlinear plane.
        plane: NonlinearPlane,
        /// Largest internal step, s.
        max_step: f64,
        /// The step, s.
        dt: f64,
    },
}

impl PlaneStepper {
    /// Discretises a plane for `scheme` at step `dt` (validated by the caller: finite, > 0).
    pub fn new(
        params: &PlaneParams,
        cargo: Cargo,
        scheme: Scheme,
        dt: f64,
        rk4_max_step: f64,
    ) -> Self {
        let exact = |first_order: bool| {
            let plane = LinearPlane::new(params, cargo);
            let (phi, g1, g2) = discretise(&plane.a, &plane.b, dt);
            PlaneStepper::Exact {
                plane,
                phi,
                g1,
                g2,
                first_order,
                split_kinks: false,
                dt,
            }
        };
        match (scheme, cargo) {
            (Scheme::ExactFoh, _) => exact(true),
            (Scheme::ExactZoh, _) | (Scheme::PaperLagged, Cargo::Rigid) => exact(false),
            (Scheme::PaperLagged, Cargo::Sloshing) => {
                let plant = LaggedPlant::new(params);
                let (phi, gamma) = discretise_zoh3(&plant.a, &plant.b, dt);
                PlaneStepper::Lagged { phi, gamma, plant }
            }
            (Scheme::Rk4, _) => PlaneStepper::Rk4 {
                plane: NonlinearPlane::new(params, cargo),
                max_step: rk4_max_step,
                dt,
            },
        }
    }

    /// Whether the exact steppers also split steps at kinks (continuous breakpoints);
    /// they always split at jumps. Other schemes ignore this.
    pub fn splitting_kinks(mut self, split: bool) -> Self {
        if let PlaneStepper::Exact { split_kinks, .. } = &mut self {
            *split_kinks = split;
        }
        self
    }

    /// Whether [`Self::advance`] splits this step at a breakpoint inside it (the exact
    /// schemes at a jump, or at a kink with [`Self::splitting_kinks`]); the other schemes
    /// always step through their own loops.
    #[inline]
    pub fn splits(&self, input: &StepInput<'_>) -> bool {
        match self {
            PlaneStepper::Exact { split_kinks, .. } => input
                .interior
                .iter()
                .any(|bp| *split_kinks || bp.before != bp.after),
            _ => true,
        }
    }

    /// Advances `state` over one step with the given input.
    #[inline(always)]
    pub fn advance(&self, state: &mut PlaneState, input: &StepInput<'_>) {
        match self {
            PlaneStepper::Exact {
                plane,
                phi,
                g1,
                g2,
                first_order,
                split_kinks,
                dt,
            } => {
                let splits = |bp: &Breakpoint| *split_kinks || bp.before != bp.after;
                if !self.splits(input) {
                    let y = [state.y[0], state.y[1], state.y[2], state.y[3]];
                    let change = input.end - input.start;
                    state.y = Vector4::from_fn(|i, _| {
                        let row = [phi[(i, 0)], phi[(i, 1)], phi[(i, 2)], phi[(i, 3)]];
                        let g2 = first_order.then_some(g2[i]);
                        exact_row(&row, y, g1[i], g2, input.start, change)
                    });
                } else {
                    let step = |y: &mut Vector4<f64>, h: f64, u0: f64, u1: f64| {
                        let (p, q1, q2) = discretise(&plane.a, &plane.b, h);
                        *y = if *first_order {
                            p * *y + q1 * u0 + q2 * (u1 - u0)
                        } else {
                            p * *y + q1 * u0
                        };
                    };
                    input.pieces_at(*dt, splits, |h, u0, u1| step(&mut state.y, h, u0, u1));
                }
            }
            PlaneStepper::Lagged { phi, gamma, plant } => {
                // Paper-faithful: samples only, zero-order hold, and the inertial coupling
                // and centripetal term of step n-1 as inputs over step n.
                let y = state.y;
                let u = state.lagged_input;
                let acc = plant.accelerations(&y, input.start, &u);
                let v = nalgebra::Vector3::new(input.start, u[0], u[1]);
                state.y = phi * y + gamma * v;
                let mut next = plant.coupling * acc;
                next[0] += plant.centripetal * y[3] * y[3] * (y[0] + y[2]);
                state.lagged_input = next;
            }
            PlaneStepper::Rk4 {
                plane,
                max_step,
                dt,
            } => input.pieces(*dt, |h, u0, u1| {
                rk4_piece(plane, &mut state.y, h, u0, u1, *max_step)
            }),
        }
    }
}

/// RK4 over `h` with the input linear from `u0` to `u1`, in equal sub-steps of at most `max_step`.
fn rk4_piece(
    plane: &NonlinearPlane,
    y: &mut Vector4<f64>,
    h: f64,
    u0: f64,
    u1: f64,
    max_step: f64,
) {
    let n = (h / max_step).ceil().max(1.0) as usize;
    let k = h / n as f64;
    let slope = (u1 - u0) / h;
    for i in 0..n {
        let s = i as f64 * k;
        let inputs = (
            u0 + slope * s,
            u0 + slope * (s + 0.5 * k),
            u0 + slope * (s + k),
        );
        *y = rk4_step(y, k, inputs, |y, u| plane.derivative(y, u));
    }
}
