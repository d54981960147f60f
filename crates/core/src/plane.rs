//! The planar models: an inverted pendulum (chassis) carrying a simple pendulum (liquid).
//!
//! Coordinates `q = [phi, theta]`: `phi` is the liquid pendulum's absolute angle from the
//! vertical, `theta` the chassis angle, both positive toward the outside of the manoeuvre.
//! State `y = [phi, phi', theta, theta']`, `y' = A y + B a(t)`.
//!
//! A rigid (non-sloshing) plane uses the same four-state layout so that every stepper
//! treats both cargo kinds alike: `theta` carries the 1-DOF dynamics and the `phi` states
//! stay at zero (the frozen liquid's angle is the chassis angle, [`LinearPlane::liquid_angle`]).

use crate::vehicle::Cargo;
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

/// Physical parameters of one plane.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlaneParams {
    /// Chassis mass `m_c`, kg.
    pub chassis_mass: f64,
    /// Chassis CG height above the pivot `h_c`, m.
    pub chassis_cg_height: f64,
    /// Chassis inertia about its CG `I_c`, kg m^2.
    pub chassis_inertia: f64,
    /// Equivalent torsional stiffness `k`, N m/rad.
    pub stiffness: f64,
    /// Equivalent torsional damping `c`, N m s/rad.
    pub damping: f64,
    /// Liquid mass `m_l`, kg.
    pub liquid_mass: f64,
    /// Pendulum length `r_p`, m.
    pub pendulum_length: f64,
    /// Liquid static CG height above the pivot `h_l`, m.
    pub liquid_cg_height: f64,
    /// Pendulum (sloshing) mass `m_1`, kg: `m_l` in the paper's model.
    pub sloshing_mass: f64,
    /// Pendulum hinge height above the pivot `L`, m: `h_l + r_p` in the paper's model.
    pub hinge_height: f64,
    /// Mass fixed to the chassis `m_0 = m_l - m_1`, kg: 0 in the paper's model.
    pub fixed_mass: f64,
    /// Height of the fixed mass above the pivot `h_0`, m.
    pub fixed_mass_height: f64,
    /// Slosh damping ratio `zeta_s`.
    pub slosh_damping_ratio: f64,
    /// Gravity `g`, m/s^2.
    pub gravity: f64,
}

impl PlaneParams {
    /// Pendulum pivot (hinge) height `L`, m (`h_l + r_p` in the paper's model).
    pub fn pivot_height(&self) -> f64 {
        self.hinge_height
    }

    /// Chassis inertia about the pivot `J = I_c + m_c h_c^2`, kg m^2.
    pub fn pivot_inertia(&self) -> f64 {
        self.chassis_inertia + self.chassis_mass * self.chassis_cg_height.powi(2)
    }

    /// Slosh damper `c_s = 2 zeta_s m_1 r_p^2 sqrt(g / r_p)`, N m s/rad.
    pub fn slosh_damping(&self) -> f64 {
        2.0 * self.slosh_damping_ratio
            * self.sloshing_mass
            * self.pendulum_length.powi(2)
            * (self.gravity / self.pendulum_length).sqrt()
    }

    /// Net chassis stiffness of the sloshing plane `k - m_c g h_c - m_1 g L - m_0 g h_0`,
    /// N m/rad.
    pub fn net_stiffness(&self) -> f64 {
        self.stiffness
            - self.chassis_mass * self.gravity * self.chassis_cg_height
            - self.sloshing_mass * self.gravity * self.pivot_height()
            - self.fixed_mass * self.gravity * self.fixed_mass_height
    }

    /// Net chassis stiffness of the rigid-cargo plane `k - (m_c h_c + m_l h_l) g`, N m/rad.
    pub fn rigid_net_stiffness(&self) -> f64 {
        self.stiffness - self.rigid_forcing() * self.gravity
    }

    /// Forcing of the rigid-cargo plane per unit acceleration `m_c h_c + m_l h_l`, kg m.
    pub fn rigid_forcing(&self) -> f64 {
        self.chassis_mass * self.chassis_cg_height + self.liquid_mass * self.liquid_cg_height
    }

    /// Inertia of the rigid-cargo plane about the pivot `J + m_l h_l^2`, kg m^2.
    pub fn rigid_inertia(&self) -> f64 {
        self.pivot_inertia() + self.liquid_mass * self.liquid_cg_height.powi(2)
    }

    /// Inertia of the chassis with the liquid's hinge mass and fixed mass about the pivot
    /// `J + m_1 L^2 + m_0 h_0^2`, kg m^2.
    pub fn loaded_inertia(&self) -> f64 {
        let l = self.pivot_height();
        self.pivot_inertia()
            + self.sloshing_mass * l * l
            + self.fixed_mass * self.fixed_mass_height * self.fixed_mass_height
    }

    /// Mass matrix `M` of the sloshing plane (Lagrange's equations of the pendulum `m_1, r_p`
    /// hinged at `L` on the chassis and the fixed mass `m_0` at `h_0`).
    pub fn mass_matrix(&self) -> Matrix2<f64> {
        let (m1, rp, l) = (
            self.sloshing_mass,
            self.pendulum_length,
            self.pivot_height(),
        );
        Matrix2::new(
            m1 * rp * rp,
            m1 * rp * l,
            m1 * rp * l,
            self.loaded_inertia(),
        )
    }

    /// Stiffness matrix `K` of the sloshing plane.
    pub fn stiffness_matrix(&self) -> Matrix2<f64> {
        Matrix2::new(
            self.sloshing_mass * self.gravity * self.pendulum_length,
            0.0,
            0.0,
            self.net_stiffness(),
        )
    }

    /// Damping matrix `C` of the sloshing plane.
    pub fn damping_matrix(&self) -> Matrix2<f64> {
        let cs = self.slosh_damping();
        Matrix2::new(cs, -cs, -cs, self.damping + cs)
    }

    /// Forcing vector `F` of the sloshing plane (generalised force per unit acceleration).
    pub fn forcing(&self) -> Vector2<f64> {
        Vector2::new(
            self.sloshing_mass * self.pendulum_length,
            self.chassis_mass * self.chassis_cg_height
                + self.sloshing_mass * self.pivot_height()
                + self.fixed_mass * self.fixed_mass_height,
        )
    }
}

/// The linear state-space form `y' = A y + B a` of one plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearPlane {
    /// State matrix.
    pub a: Matrix4<f64>,
    /// Input vector (per unit acceleration).
    pub b: Vector4<f64>,
    /// Suspension stiffness `k` (for the suspension moment `k theta + c theta'`).
    pub stiffness: f64,
    /// Suspension damping `c`.
    pub damping: f64,
    /// Which cargo model this is.
    pub cargo: Cargo,
    /// Static deflection per unit constant acceleration, `[phi, theta]` (`K^-1 F`).
    pub static_gain: Vector2<f64>,
}

impl LinearPlane {
    /// Builds the state-space form. `params` must have passed the model's validation
    /// (positive masses, net stiffness > 0).
    pub fn new(params: &PlaneParams, cargo: Cargo) -> Self {
        let mut a = Matrix4::zeros();
        let mut b = Vector4::zeros();
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        let static_gain = match cargo {
            Cargo::Sloshing => {
                let m_inv = params
                    .mass_matrix()
                    .try_inverse()
                    .expect("mass matrix of a validated plane is positive definite");
                let mk = m_inv * params.stiffness_matrix();
                let mc = m_inv * params.damping_matrix();
                let mf = m_inv * params.forcing();
                // Acceleration rows: q'' = M^-1 (F a - C q' - K q), with y = [q0, q0', q1, q1'].
                for (row, i) in [(1usize, 0usize), (3, 1)] {
                    a[(row, 0)] = -mk[(i, 0)];
                    a[(row, 1)] = -mc[(i, 0)];
                    a[(row, 2)] = -mk[(i, 1)];
                    a[(row, 3)] = -mc[(i, 1)];
                    b[row] = mf[i];
                }
                let k = params.stiffness_matrix();
                let f = params.forcing();
                Vector2::new(f[0] / k[(0, 0)], f[1] / k[(1, 1)])
            }
            Cargo::Rigid => {
                // Only the theta rows carry dynamics; phi stays at zero and the frozen
                // liquid's angle is reported as the chassis angle (see `liquid_angle`).
                let j = params.rigid_inertia();
                a[(0, 1)] = 0.0;
                a[(3, 2)] = -params.rigid_net_stiffness() / j;
                a[(3, 3)] = -params.damping / j;
                b[3] = params.rigid_forcing() / j;
                Vector2::new(0.0, params.rigid_forcing() / params.rigid_net_stiffness())
            }
        };
        Self {
            a,
            b,
            stiffness: params.stiffness,
            damping: params.damping,
            cargo,
            static_gain,
        }
    }

    /// Suspension moment `k theta + c theta'` of a state, N m.
    #[inline]
    pub fn suspension_moment(&self, y: &Vector4<f64>) -> f64 {
        suspension_moment(self.stiffness, self.damping, y[2], y[3])
    }

    /// The liquid's absolute angle `phi` (for rigid cargo, frozen in the tank: `theta`), rad.
    #[inline]
    pub fn liquid_angle(&self, y: &Vector4<f64>) -> f64 {
        match self.cargo {
            Cargo::Sloshing => y[0],
            Cargo::Rigid => y[2],
        }
    }

    /// Liquid angle relative to the tank `phi - theta` (zero for rigid cargo), rad.
    #[inline]
    pub fn slosh_angle(&self, y: &Vector4<f64>) -> f64 {
        match self.cargo {
            Cargo::Sloshing => y[0] - y[2],
            Cargo::Rigid => 0.0,
        }
    }

    /// The equilibrium state under a constant acceleration `a`.
    pub fn equilibrium(&self, a: f64) -> Vector4<f64> {
        Vector4::new(self.static_gain[0] * a, 0.0, self.static_gain[1] * a, 0.0)
    }

    /// Natural frequencies (Hz) and damping ratios of the plane's modes, slowest first.
    /// A rigid plane has one mode.
    pub fn modes(&self) -> Vec<Mode> {
        let (a, n) = match self.cargo {
            Cargo::Sloshing => (self.a, 4),
            Cargo::Rigid => {
                // The 2x2 theta block carries the dynamics.
                let mut m = Matrix4::zeros();
                m[(0, 1)] = 1.0;
                m[(1, 0)] = self.a[(3, 2)];
                m[(1, 1)] = self.a[(3, 3)];
                (m, 2)
            }
        };
        let eig = a.complex_eigenvalues();
        let mut modes: Vec<Mode> = eig
            .iter()
            .take(n)
            .filter(|l| l.im > 0.0)
            .map(|l| Mode {
                frequency: l.norm() / (2.0 * std::f64::consts::PI),
                damping_ratio: -l.re / l.norm(),
            })
            .collect();
        modes.sort_by(|x, y| x.frequency.total_cmp(&y.frequency));
        modes
    }
}

/// One vibration mode of a plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency `|lambda| / 2 pi`, Hz.
    pub frequency: f64,
    /// Damping ratio `-Re(lambda) / |lambda|`.
    pub damping_ratio: f64,
}

/// The nonlinear equations of motion of one plane (the full Lagrangian), for the RK4
/// reference integrator and the bounded pendulum ([`crate::coupled::bounded`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonlinearPlane {
    p: PlaneParams,
    cargo: Cargo,
    /// The products of parameters that every evaluation needs, computed once in the order
    /// [`NonlinearPlane::derivative`] multiplies them (so that its results keep their bits).
    k: Constants,
}

/// See [`NonlinearPlane::k`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Constants {
    /// `m_1 r_p^2`, `m_1 L r_p`, `m_1 g r_p`, `m_1 r_p`.
    m11: f64,
    m1_l_rp: f64,
    m1_g_rp: f64,
    m1_rp: f64,
    /// `J + m_1 L^2 + m_0 h_0^2`, `F_c`, `F_c g`, `c_s`.
    m22: f64,
    f_c: f64,
    f_c_g: f64,
    c_s: f64,
    /// Rigid cargo: `m_c h_c + m_l h_l`, times `g`, and the inertia.
    rigid_f: f64,
    rigid_f_g: f64,
    rigid_j: f64,
}

impl NonlinearPlane {
    /// Wraps validated plane parameters.
    pub fn new(params: &PlaneParams, cargo: Cargo) -> Self {
        let p = params;
        let (ml, rp, l, g) = (
            p.sloshing_mass,
            p.pendulum_length,
            p.pivot_height(),
            p.gravity,
        );
        let f_c = p.forcing()[1];
        let rigid_f = p.rigid_forcing();
        Self {
            p: *params,
            cargo,
            k: Constants {
                m11: ml * rp * rp,
                m1_l_rp: ml * l * rp,
                m1_g_rp: ml * g * rp,
                m1_rp: ml * rp,
                m22: p.loaded_inertia(),
                f_c,
                f_c_g: f_c * g,
                c_s: p.slosh_damping(),
                rigid_f,
                rigid_f_g: rigid_f * g,
                rigid_j: p.rigid_inertia(),
            },
        }
    }

    /// The plane's parameters.
    pub fn params(&self) -> &PlaneParams {
        &self.p
    }

    /// [`Self::derivative`] of a sloshing plane with the angles' sines and cosines from two
    /// `sin_cos` (those of `theta + phi` by the sum formulas): the same equations at about
    /// half the cost, to rounding (the bounded pendulum's integrator, whose results are its
    /// own).
    #[inline]
    pub fn sloshing_derivative(&self, y: &Vector4<f64>, a: f64) -> Vector4<f64> {
        let p = &self.p;
        let k = &self.k;
        let (phi, dphi, theta, dtheta) = (y[0], y[1], y[2], y[3]);
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let s = st * cp + ct * sp;
        let c = ct * cp - st * sp;
        let m12 = k.m1_l_rp * c;
        let relative = dphi - dtheta;
        let r1 =
            k.m1_l_rp * dtheta * dtheta * s - k.m1_g_rp * sp + k.m1_rp * a * cp - k.c_s * relative;
        let r2 = k.m1_l_rp * dphi * dphi * s + k.f_c_g * st - p.stiffness * theta + k.f_c * a * ct
            - p.damping * dtheta
            + k.c_s * relative;
        let inv_det = 1.0 / (k.m11 * k.m22 - m12 * m12);
        Vector4::new(
            dphi,
            (k.m22 * r1 - m12 * r2) * inv_det,
            dtheta,
            (k.m11 * r2 - m12 * r1) * inv_det,
        )
    }

    /// `y'` of a sloshing plane whose chassis is held level (`theta = theta' = 0` at all
    /// times): the pendulum row alone, the tank-response problem (the chassis' entries of
    /// `y` are not read),
    ///
    /// `m_1 r_p^2 phi'' = m_1 r_p (a cos(phi) - g sin(phi)) - c_s phi'`.
    #[inline]
    pub fn held_pendulum_derivative(&self, y: &Vector4<f64>, a: f64) -> Vector4<f64> {
        let k = &self.k;
        let (sp, cp) = y[0].sin_cos();
        let r1 = k.m1_rp * a * cp - k.m1_g_rp * sp - k.c_s * y[1];
        Vector4::new(y[1], r1 / k.m11, 0.0, 0.0)
    }

    /// `y'` for state `y` under acceleration `a`.
    ///
    /// Sloshing: `M(q) q'' = Q - h(q, q')` with
    /// `M = [[m_1 r_p^2, m_1 L r_p cos(theta+phi)], [.., J + m_1 L^2 + m_0 h_0^2]]`,
    /// pendulum row `m_1 L r_p theta'^2 sin(theta+phi) - m_1 g r_p sin(phi) + m_1 r_p a cos(phi)`,
    /// chassis row `m_1 L r_p phi'^2 sin(theta+phi) + F_c g sin(theta) - k theta
    /// + F_c a cos(theta)`, `F_c = m_c h_c + m_1 L + m_0 h_0`, dampers `c theta'` and
    /// `c_s (phi' - theta')` (`m_1 = m_l`, `m_0 = 0` in the paper's model).
    #[inline]
    pub fn derivative(&self, y: &Vector4<f64>, a: f64) -> Vector4<f64> {
        let p = &self.p;
        let k = &self.k;
        let (phi, dphi, theta, dtheta) = (y[0], y[1], y[2], y[3]);
        match self.cargo {
            Cargo::Sloshing => {
                // The fixed mass moves with the chassis: it adds to the chassis' inertia,
                // gravity moment and inertial force like the chassis' own mass.
                let (s, c) = (theta + phi).sin_cos();
                let m11 = k.m11;
                let m12 = k.m1_l_rp * c;
                let m22 = k.m22;
                let relative = dphi - dtheta;
                let r1 = k.m1_l_rp * dtheta * dtheta * s - k.m1_g_rp * phi.sin()
                    + k.m1_rp * a * phi.cos()
                    - k.c_s * relative;
                let r2 = k.m1_l_rp * dphi * dphi * s + k.f_c_g * theta.sin() - p.stiffness * theta
                    + k.f_c * a * theta.cos()
                    - p.damping * dtheta
                    + k.c_s * relative;
                let det = m11 * m22 - m12 * m12;
                let ddphi = (m22 * r1 - m12 * r2) / det;
                let ddtheta = (m11 * r2 - m12 * r1) / det;
                Vector4::new(dphi, ddphi, dtheta, ddtheta)
            }
            Cargo::Rigid => {
                let ddtheta = (k.rigid_f_g * theta.sin() - p.stiffness * theta
                    + k.rigid_f * a * theta.cos()
                    - p.damping * dtheta)
                    / k.rigid_j;
                Vector4::new(0.0, 0.0, dtheta, ddtheta)
            }
        }
    }
}

/// The moment a plane's suspension carries, `k theta + c theta'`, N m: every plane's, a
/// single run's or a lane's (`crate::batch`), so that they agree to the bit.
#[inline(always)]
pub(crate) fn suspension_moment(stiffness: f64, damping: f64, theta: f64, rate: f64) -> f64 {
    stiffness * theta + damping * rate
}
