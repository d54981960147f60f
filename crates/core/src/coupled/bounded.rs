//! The bounded pendulum in the vehicle: the plane's pendulum (the paper's or the modal
//! model's) with its full nonlinear equations ([`NonlinearPlane`]), stopped where the free
//! surface it stands for wets the roof.
//!
//! The contact is a unilateral constraint on the liquid's angle relative to the tank,
//! `|phi - theta| <= limit` (`limit` the surface angle at which the liquid first wets the
//! roof of its compartment, [`roof_angle`]). At a contact, Newton's impact with restitution
//! `e` acts along the constraint, `q'+ = q'- + M^-1 G^T lambda` with `G = [1, -1]`, so that
//! the relative rate reverses by `e` and the pair's kinetic energy never grows; the chassis
//! takes the impulse's reaction. A rebound slower than [`REST_SPEED`] leaves the liquid
//! resting on the roof, moving with the tank, until the loads pull it away.
//!
//! A step in free flight (no contact, no breakpoint inside) is an exponential integrator:
//! the linear plane's exact step (the transition matrix of §3, first-order hold) plus the
//! nonlinear remainder `N = f(y, a) - (A y + B a)` held linear over the step from its
//! values at the start and at a predicted end (ETD2RK, second order; two evaluations of the
//! equations a step where RK4 takes four, and exact for the linear plane). A step that
//! reaches the roof, rests on it or holds a breakpoint is taken again by classic RK4 in
//! equal sub-steps (split at the breakpoints), and a sub-step that crosses the roof is cut
//! where it reaches it (by bisection). Sub-steps shorter than the sample step take RK4
//! throughout (the reference the exponential steps are checked against).

use super::{HeldPlane, PlaneDynamics, PlaneLoads};
use crate::error::ParamError;
use crate::geometry::CompartmentGeometry;
use crate::integrate::{EqualSubsteps, Lerp, Walled, rk4_step, walk};
use crate::liquid::REST_SPEED;
use crate::liquid::pendulum::roof_angle;
use crate::liquid::tank::DEFAULT_RESTITUTION;
use crate::model::TankerModel;
use crate::plane::{LinearPlane, NonlinearPlane, PlaneParams};
use crate::plant::plane_in_bounds;
use crate::stepper::{StepInput, discretise};
use crate::tank::TankParams;
use crate::vehicle::Cargo;
use nalgebra::{Matrix2, Matrix4, SMatrix, Vector2, Vector4};

/// The exponential integrator's matrices over one sample step `h`: the linear plane's exact
/// step `y(h) = Phi y + G1 u0 + G2 (u1 - u0)`, and the same integrals for the remainder's two
/// rows (the accelerations), `Gamma1` for its held value and `Gamma2` for its change.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Exponential {
    a: Matrix4<f64>,
    b: Vector4<f64>,
    phi: Matrix4<f64>,
    g1: Vector4<f64>,
    g2: Vector4<f64>,
    gamma1: SMatrix<f64, 4, 2>,
    gamma2: SMatrix<f64, 4, 2>,
}

impl Exponential {
    fn new(linear: &LinearPlane, h: f64) -> Self {
        let (phi, g1, g2) = discretise(&linear.a, &linear.b, h);
        let mut gamma1 = SMatrix::<f64, 4, 2>::zeros();
        let mut gamma2 = SMatrix::<f64, 4, 2>::zeros();
        for (column, row) in [(0, 1), (1, 3)] {
            let (_, c1, c2) = discretise(&linear.a, &Vector4::ith(row, 1.0), h);
            gamma1.set_column(column, &c1);
            gamma2.set_column(column, &c2);
        }
        Self {
            a: linear.a,
            b: linear.b,
            phi,
            g1,
            g2,
            gamma1,
            gamma2,
        }
    }
}

/// The state of a bounded plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundedState {
    /// `[phi, phi', theta, theta']`.
    pub y: Vector4<f64>,
    /// The liquid rests against the roof (`phi - theta = ±limit`, `phi' = theta'`).
    pub resting: bool,
}

/// Whether a bounded plane's chassis moves with its liquid ([`Free`], the vehicle) or is
/// held level on a prescribed motion ([`Held`], the tank-response problem): a type, so that
/// the vehicle's steps carry no test of it.
pub trait Chassis: Clone + std::fmt::Debug + PartialEq {
    /// Whether the chassis is held.
    const HELD: bool;
}

/// The vehicle's chassis, free on its suspension.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Free;

impl Chassis for Free {
    const HELD: bool = false;
}

/// A chassis held level: which plane it is (the sign of its moment) and where the tank's
/// axis is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Held {
    roll: bool,
    /// The tank's axis above the pivot, m.
    axis_height: f64,
}

impl Chassis for Held {
    const HELD: bool = true;
}

/// One plane with the bounded pendulum, its chassis `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedPlane<C: Chassis = Free> {
    params: PlaneParams,
    plane: NonlinearPlane,
    linear: LinearPlane,
    /// The largest relative angle, rad.
    limit: f64,
    restitution: f64,
    dt: f64,
    max_step: f64,
    /// The exponential steps, where a sub-step is the whole sample step.
    exponential: Option<Exponential>,
    chassis: C,
}

impl BoundedPlane {
    /// The plane of `model` (`roll` or pitch) with its pendulum bounded by the roof of the
    /// tank's compartments (the smallest roof angle of those that hold liquid), restitution
    /// [`DEFAULT_RESTITUTION`], sample step `dt` and RK4 sub-steps of at most `max_step`.
    pub fn of(model: &TankerModel, roll: bool, dt: f64, max_step: f64) -> Result<Self, ParamError> {
        let params = if roll { model.roll } else { model.pitch };
        let limit = roof_limit(&model.tank, roll)?;
        Ok(Self::new(params, limit, DEFAULT_RESTITUTION, dt, max_step))
    }

    /// A plane of `params` whose pendulum swings at most `limit` rad from the tank, with
    /// restitution `restitution` (in `[0, 1]`), at sample step `dt`, sub-steps of at most
    /// `max_step`.
    pub fn new(params: PlaneParams, limit: f64, restitution: f64, dt: f64, max_step: f64) -> Self {
        BoundedPlane::with_chassis(params, limit, restitution, dt, max_step, Free)
    }

    /// The roll (`roll`) or pitch plane of `params` in `tank` with its chassis held level
    /// (the tank's axis `tank.center_height` above the pivot): only the pendulum moves,
    /// under the plane's prescribed acceleration, stopped at the roof with restitution
    /// `restitution` (in `[0, 1]`); RK4 sub-steps of at most `max_step` throughout (the
    /// exponential step is the free chassis' linear plane's). The tank-response problem
    /// ([`super::held::respond_held`]).
    pub fn held_of(
        params: PlaneParams,
        tank: &TankParams,
        roll: bool,
        restitution: f64,
        dt: f64,
        max_step: f64,
    ) -> Result<BoundedPlane<Held>, ParamError> {
        crate::liquid::check_restitution(restitution)?;
        let held = Held {
            roll,
            axis_height: tank.center_height,
        };
        let limit = roof_limit(tank, roll)?;
        Ok(BoundedPlane::with_chassis(
            params,
            limit,
            restitution,
            dt,
            max_step,
            held,
        ))
    }
}

impl<C: Chassis> BoundedPlane<C> {
    /// [`BoundedPlane::new`] on the chassis `chassis`; a held one takes no exponential step.
    fn with_chassis(
        params: PlaneParams,
        limit: f64,
        restitution: f64,
        dt: f64,
        max_step: f64,
        chassis: C,
    ) -> Self {
        let linear = LinearPlane::new(&params, Cargo::Sloshing);
        Self {
            exponential: (!C::HELD && max_step >= dt).then(|| Exponential::new(&linear, dt)),
            plane: NonlinearPlane::new(&params, Cargo::Sloshing),
            linear,
            params,
            limit,
            restitution,
            dt,
            max_step,
            chassis,
        }
    }

    /// The largest swing from the tank, rad.
    pub fn limit(&self) -> f64 {
        self.limit
    }

    /// `M^-1 G^T`, `G = [1, -1]`: how the rates answer an impulse on the contact.
    fn contact_response(&self, y: &Vector4<f64>) -> Vector2<f64> {
        let p = &self.params;
        let (m1, r, l) = (p.sloshing_mass, p.pendulum_length, p.pivot_height());
        let m12 = m1 * l * r * (y[2] + y[0]).cos();
        let m = Matrix2::new(m1 * r * r, m12, m12, p.loaded_inertia());
        // The mass matrix is positive definite for a validated plane.
        let inv = m.try_inverse().unwrap_or_else(Matrix2::zeros);
        inv * Vector2::new(1.0, -1.0)
    }

    /// `y'` under `a`, with the liquid held on the roof while `resting`.
    #[inline]
    fn rate(&self, y: &Vector4<f64>, a: f64, resting: bool) -> Vector4<f64> {
        if C::HELD {
            // The roof holds a resting pendulum still in the held tank.
            return if resting {
                Vector4::zeros()
            } else {
                self.plane.held_pendulum_derivative(y, a)
            };
        }
        let mut d = self.plane.sloshing_derivative(y, a);
        if resting {
            // The contact's force keeps the relative acceleration at 0.
            let w = self.contact_response(y);
            let lambda = -(d[1] - d[3]) / (w[0] - w[1]);
            d[1] += w[0] * lambda;
            d[3] += w[1] * lambda;
        }
        d
    }

    /// The relative angle `phi - theta`.
    fn relative(y: &Vector4<f64>) -> f64 {
        y[0] - y[2]
    }

    /// The impact on the roof with restitution `e`.
    fn impact(&self, y: &mut Vector4<f64>, e: f64) {
        if C::HELD {
            // The held chassis takes any impulse: the pendulum's rate reverses by `e`.
            y[1] *= -e;
            return;
        }
        let w = self.contact_response(y);
        let closing = y[1] - y[3];
        let lambda = -(1.0 + e) * closing / (w[0] - w[1]);
        y[1] += w[0] * lambda;
        y[3] += w[1] * lambda;
    }

    /// The nonlinear remainder's acceleration rows `f(y, u) - (A y + B u)`.
    #[inline]
    fn remainder(&self, e: &Exponential, y: &Vector4<f64>, u: f64) -> Vector2<f64> {
        let d = self.plane.sloshing_derivative(y, u);
        let l = e.a * y + e.b * u;
        Vector2::new(d[1] - l[1], d[3] - l[3])
    }

    /// The exponential step over the sample step, if it stays in free flight: `None` where
    /// it would cross the roof.
    #[inline]
    fn exponential_step(
        &self,
        e: &Exponential,
        y: &Vector4<f64>,
        u0: f64,
        u1: f64,
    ) -> Option<Vector4<f64>> {
        let linear = e.phi * y + e.g1 * u0 + e.g2 * (u1 - u0);
        let n0 = self.remainder(e, y, u0);
        let predicted = linear + e.gamma1 * n0;
        let n1 = self.remainder(e, &predicted, u1);
        let next = predicted + e.gamma2 * (n1 - n0);
        (Self::relative(&next).abs() <= self.limit).then_some(next)
    }
}

/// The largest swing of the roll (`roll`) or pitch pendulum in `tank`: the smallest roof
/// angle of the compartments that hold liquid.
fn roof_limit(tank: &TankParams, roll: bool) -> Result<f64, ParamError> {
    let length = tank.length / tank.compartments as f64;
    let mut limit = f64::INFINITY;
    for fill in tank.compartment_fills() {
        if fill == 0.0 {
            continue;
        }
        let geometry = CompartmentGeometry::new(tank.section, length, fill)
            .map_err(|e| ParamError::new("tank.fill", fill, e.to_string()))?;
        limit = limit.min(roof_angle(&geometry, roll));
    }
    Ok(limit)
}

/// The roof is the plane's one wall: [`walk`] locates the contacts, the plane lands on it.
impl<C: Chassis> Walled for BoundedPlane<C> {
    type State = BoundedState;
    type Input = f64;
    const WALLS: usize = 1;

    #[inline]
    fn substep(&self, state: &BoundedState, k: f64, ua: f64, ub: f64) -> BoundedState {
        let rate = |y: &Vector4<f64>, u: f64| self.rate(y, u, state.resting);
        BoundedState {
            y: rk4_step(&state.y, k, (ua, ua.middle(ub), ub), rate),
            resting: state.resting,
        }
    }

    #[inline]
    fn past(&self, state: &BoundedState, _roof: usize) -> bool {
        !state.resting && Self::relative(&state.y).abs() > self.limit
    }

    fn land(&self, reached: &mut BoundedState, _roof: usize, uncut: &BoundedState) {
        let y = &mut reached.y;
        let side = Self::relative(&uncut.y).signum();
        y[0] = y[2] + side * self.limit;
        self.impact(y, self.restitution);
        if (y[1] - y[3]).abs() < REST_SPEED {
            self.impact(y, 0.0);
            reached.resting = true;
        }
    }

    #[inline]
    fn release(&self, state: &mut BoundedState, u: f64) {
        if state.resting {
            // The liquid leaves the roof when the loads pull it away.
            let free = self.rate(&state.y, u, false);
            if (free[1] - free[3]) * Self::relative(&state.y).signum() < 0.0 {
                state.resting = false;
            }
        }
    }
}

impl<C: Chassis> PlaneDynamics for BoundedPlane<C> {
    type State = BoundedState;

    fn rest(&self, a: f64) -> BoundedState {
        let mut y = if C::HELD {
            // The pendulum along the effective gravity, in the level tank.
            Vector4::new((a / self.params.gravity).atan(), 0.0, 0.0, 0.0)
        } else {
            self.linear.equilibrium(a)
        };
        let relative = Self::relative(&y);
        let resting = relative.abs() > self.limit;
        if resting {
            y[0] = y[2] + relative.signum() * self.limit;
        }
        BoundedState { y, resting }
    }

    fn advance(&self, state: &mut BoundedState, input: &StepInput<'_>) {
        if let Some(e) = &self.exponential
            && !state.resting
            && input.interior.is_empty()
            && let Some(next) = self.exponential_step(e, &state.y, input.start, input.end)
        {
            state.y = next;
            return;
        }
        input.pieces(self.dt, |h, u0, u1| {
            walk(
                self,
                state,
                &mut EqualSubsteps::new(h, (u0, u1), self.max_step),
            )
        });
    }

    #[inline]
    fn suspension_moment(&self, state: &BoundedState) -> f64 {
        let p = &self.params;
        crate::plane::suspension_moment(p.stiffness, p.damping, state.y[2], state.y[3])
    }

    #[inline]
    fn excursion(&self, state: &BoundedState) -> f64 {
        Self::relative(&state.y).abs()
    }

    #[inline]
    fn view(&self, state: &BoundedState) -> Vector4<f64> {
        state.y
    }

    #[inline]
    fn in_bounds(&self, state: &BoundedState) -> bool {
        plane_in_bounds(&state.y)
    }
}

/// The pendulum's loads on the held tank: the liquid's weight and inertial force less the
/// sloshing mass's acceleration, and their moment from the fixed mass at its height and the
/// rod's pull at its hinge (both on the tank's axis), with the stop's torque while the
/// pendulum rests on the roof (docs/model.md §16's bounded pendulum).
impl HeldPlane for BoundedPlane<Held> {
    fn liquid_loads(&self, state: &BoundedState, a: f64) -> PlaneLoads {
        let held = self.chassis;
        let p = &self.params;
        let (phi, rate) = (state.y[0], state.y[1]);
        let acc = self.rate(&state.y, a, state.resting)[1];
        let r = p.pendulum_length;
        let (sn, cs) = phi.sin_cos();
        // Heights from the tank's axis.
        let hinge = p.hinge_height - held.axis_height;
        let fixed = p.fixed_mass_height - held.axis_height;
        let bob = [r * sn, hinge - r * cs];
        let bob_acc = [
            r * (acc * cs - rate * rate * sn),
            r * (acc * sn + rate * rate * cs),
        ];
        let (m, m1, m0) = (p.liquid_mass, p.sloshing_mass, p.fixed_mass);
        let pull = m1 * (a - bob_acc[0]);
        // Resting on the roof, the stop at the hinge holds the pendulum against the torque
        // that would swing it, `m_1 r^2 phi''` of its free motion, and the tank takes it: the
        // moment of the liquid frozen where it rests.
        let stop = if state.resting {
            m1 * r * r * self.plane.held_pendulum_derivative(&state.y, a)[1]
        } else {
            0.0
        };
        let lever = fixed * m0 * a + hinge * pull - stop;
        let lowest = hinge - r;
        PlaneLoads {
            horizontal: m * a - m1 * bob_acc[0],
            vertical: -m * p.gravity - m1 * bob_acc[1],
            // Right-handed about the tank's `x` (roll) or `y` (pitch) axis.
            moment: if held.roll { -lever } else { lever },
            centroid: [
                m1 * bob[0] / m,
                (m0 * fixed + m1 * lowest) / m + m1 * (bob[1] - lowest) / m,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Cargo, Preset, SloshModel, TankerModel};

    /// Newton's impact on the contact reverses the relative rate by `e` and never adds
    /// kinetic energy (`1/2 q'^T M q'`), whatever the state.
    #[test]
    fn an_impact_reverses_the_closing_rate_by_e_and_never_adds_energy() {
        let (vehicle, mut tank) = Preset::Default.params();
        tank.slosh_model = SloshModel::Modal;
        let model = TankerModel::new(&vehicle, &tank, Cargo::Sloshing).unwrap();
        let plane = BoundedPlane::new(model.roll, 0.3, 0.5, 0.005, 0.005);
        let p = model.roll;
        let energy = |y: &Vector4<f64>| {
            let (m1, r, l) = (p.sloshing_mass, p.pendulum_length, p.pivot_height());
            let m12 = m1 * l * r * (y[2] + y[0]).cos();
            let m = Matrix2::new(m1 * r * r, m12, m12, p.loaded_inertia());
            let v = Vector2::new(y[1], y[3]);
            0.5 * (v.transpose() * m * v)[0]
        };
        for (phi, dphi, theta, dtheta) in [
            (0.35, 1.2, 0.05, -0.1),
            (-0.28, -0.7, -0.02, 0.3),
            (0.31, 2.0, 0.01, 0.0),
        ] {
            for e in [0.0, 0.5, 1.0] {
                let before = Vector4::new(phi, dphi, theta, dtheta);
                let mut after = before;
                plane.impact(&mut after, e);
                let closing = before[1] - before[3];
                assert!(((after[1] - after[3]) + e * closing).abs() < 1e-12);
                assert!(energy(&after) <= energy(&before) * (1.0 + 1e-12));
                if e == 1.0 {
                    assert!((energy(&after) - energy(&before)).abs() < 1e-9 * energy(&before));
                }
            }
        }
    }
}
