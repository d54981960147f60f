//! The equivalent pendulums of the linear slosh models (the paper's and the modal one,
//! docs/model.md §2 and §12) in a tank moved as prescribed, made nonlinear and bounded by the tank: the candidate
//! "modal pendulum bounded by the tank, with impacts that never add energy".
//!
//! Each plane has a fixed mass `m_0` at height `z_0` on the tank axis and a sloshing mass
//! `m_1` on a rigid pendulum of length `r_1` hinged at height `z_1` (the model's
//! [`EquivalentPlane`]). The roll pendulum swings in the `y-z` plane by `phi_r`, the pitch one
//! in `x-z` by `phi_p`; with the tank held still their exact equations are
//!
//! ```text
//! r_1 phi'' = a cos(phi) - g sin(phi) - 2 zeta w r_1 phi'      (a = a_r or a_p)
//! ```
//!
//! and a pendulum stops where the free surface it stands for would reach the roof: the
//! surface angle, normal to the effective gravity, at which the exact liquid region first
//! wets the roof (§15's geometry; 1.4 rad when it never does), where it takes Newton's impact
//! with restitution `e`. As in the vehicle's uncoupled planes, the two pendulums share no
//! mass: a prescribed motion in one plane excites only that plane's pendulum. The force on the
//! tank is `m g_e - m_1 p''` summed over the planes (`p` a sloshing mass's position), the
//! moment that of the fixed masses' weights at their points and of the rods' pulls at their
//! hinges.

use super::{Loads, TankLiquid};
use crate::error::ParamError;
use crate::geometry::{CompartmentGeometry, MAX_SURFACE_ANGLE};
use crate::modal::EquivalentPlane;

/// One plane's pendulum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanePendulum {
    /// The plane's equivalent model (heights from the tank axis).
    pub plane: EquivalentPlane,
    /// The largest swing, rad: the surface angle at which the liquid reaches the roof.
    pub limit: f64,
}

/// The bounded pendulums of one compartment.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedPendulum {
    mass: f64,
    gravity: f64,
    roll: PlanePendulum,
    pitch: PlanePendulum,
    damping_ratio: f64,
    restitution: f64,
}

/// The smallest surface angle in `(0, 1.4]` (`alpha` when `lateral`, else `beta`) at which
/// the liquid region of `geometry` wets the roof; 1.4 when it never does. By bisection on the
/// geometry's wall contacts (wetting is monotone in the tilt for a convex section).
pub fn roof_angle(geometry: &CompartmentGeometry, lateral: bool) -> f64 {
    let wets = |angle: f64| {
        let (a, b) = if lateral { (angle, 0.0) } else { (0.0, angle) };
        geometry.liquid(a, b).map(|s| s.walls.roof).unwrap_or(true)
    };
    if !wets(MAX_SURFACE_ANGLE) {
        return MAX_SURFACE_ANGLE;
    }
    let (mut lo, mut hi) = (0.0, MAX_SURFACE_ANGLE);
    if wets(lo) {
        return 0.0;
    }
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if wets(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

impl BoundedPendulum {
    /// The pendulums of a liquid of `mass` with the planes' equivalent models, bounded by the
    /// roof angles of `geometry`, with the damping ratio and the restitution `e` in `[0, 1]`.
    pub fn new(
        mass: f64,
        roll: EquivalentPlane,
        pitch: EquivalentPlane,
        geometry: &CompartmentGeometry,
        gravity: f64,
        damping_ratio: f64,
        restitution: f64,
    ) -> Result<Self, ParamError> {
        super::check_restitution(restitution)?;
        Ok(Self {
            mass,
            gravity,
            roll: PlanePendulum {
                plane: roll,
                limit: roof_angle(geometry, true),
            },
            pitch: PlanePendulum {
                plane: pitch,
                limit: roof_angle(geometry, false),
            },
            damping_ratio,
            restitution,
        })
    }

    /// `phi''` of a plane's pendulum at angle `phi`, rate `rate`, under the input `a`.
    fn angular_acceleration(&self, p: &PlanePendulum, phi: f64, rate: f64, a: f64) -> f64 {
        let r = p.plane.pendulum_length;
        let w = (self.gravity / r).sqrt();
        (a * phi.cos() - self.gravity * phi.sin()) / r - 2.0 * self.damping_ratio * w * rate
    }
}

impl TankLiquid for BoundedPendulum {
    fn mass(&self) -> f64 {
        self.mass
    }

    fn rest(&self, g_e: [f64; 3]) -> [f64; 4] {
        let g = -g_e[2];
        let clamp = |phi: f64, limit: f64| phi.clamp(-limit, limit);
        [
            clamp((g_e[1] / g).atan(), self.roll.limit),
            clamp((g_e[0] / g).atan(), self.pitch.limit),
            0.0,
            0.0,
        ]
    }

    fn derivative(&self, s: &[f64; 4], g_e: [f64; 3]) -> [f64; 4] {
        [
            s[2],
            s[3],
            self.angular_acceleration(&self.roll, s[0], s[2], g_e[1]),
            self.angular_acceleration(&self.pitch, s[1], s[3], g_e[0]),
        ]
    }

    fn loads(&self, s: &[f64; 4], g_e: [f64; 3]) -> Loads {
        let d = self.derivative(s, g_e);
        // A sloshing mass at `hinge + r (sin phi, -cos phi)` in its plane's (horizontal, z):
        // its acceleration there, from `phi'` and `phi''`.
        let bob = |p: &PlanePendulum, phi: f64, rate: f64, acc: f64| {
            let r = p.plane.pendulum_length;
            let (sn, cs) = phi.sin_cos();
            let position = [r * sn, p.plane.hinge_height - r * cs];
            let acceleration = [
                r * (acc * cs - rate * rate * sn),
                r * (acc * sn + rate * rate * cs),
            ];
            (position, acceleration)
        };
        let (pr, ar) = bob(&self.roll, s[0], s[2], d[2]);
        let (pp, ap) = bob(&self.pitch, s[1], s[3], d[3]);
        let (m1r, m1p) = (
            self.roll.plane.sloshing_mass,
            self.pitch.plane.sloshing_mass,
        );
        let force = [
            self.mass * g_e[0] - m1p * ap[0],
            self.mass * g_e[1] - m1r * ar[0],
            self.mass * g_e[2] - m1r * ar[1] - m1p * ap[1],
        ];
        // Each plane's masses carry the whole liquid in that plane: the roll plane gives
        // `mx`, the pitch plane `my`. A rod pulls its hinge with its bob's force
        // `m_1 (g_e - p'')` (along the rod); a fixed mass weighs at its height.
        // Only the pull's horizontal part has a lever about the axis.
        let pull = |p: &PlanePendulum, acc: [f64; 2], a: f64| p.plane.sloshing_mass * (a - acc[0]);
        let (roll_pull, pitch_pull) = (pull(&self.roll, ar, g_e[1]), pull(&self.pitch, ap, g_e[0]));
        // About the origin, right-handed: `mx = y fz - z fy`, `my = z fx - x fz`; the fixed
        // masses and hinges are on the axis (`x = y = 0`).
        let (r0, p0) = (&self.roll.plane, &self.pitch.plane);
        let mx = -(r0.fixed_mass_height * r0.fixed_mass * g_e[1] + r0.hinge_height * roll_pull);
        let my = p0.fixed_mass_height * p0.fixed_mass * g_e[0] + p0.hinge_height * pitch_pull;
        // The centroid: the fixed masses where they are, each sloshing mass at its bob.
        let m = self.mass;
        let rest_z = |p: &EquivalentPlane| {
            (p.fixed_mass * p.fixed_mass_height
                + p.sloshing_mass * (p.hinge_height - p.pendulum_length))
                / m
        };
        let centroid = [
            m1p * pp[0] / m,
            m1r * pr[0] / m,
            // The rest height, raised by each bob's rise above its lowest point.
            rest_z(r0)
                + m1r * (pr[1] - (r0.hinge_height - r0.pendulum_length)) / m
                + m1p * (pp[1] - (p0.hinge_height - p0.pendulum_length)) / m,
        ];
        Loads {
            force,
            moment: [mx, my],
            centroid,
        }
    }

    fn limits(&self) -> [f64; 2] {
        [self.roll.limit, self.pitch.limit]
    }

    fn impact(&self, s: &mut [f64; 4], j: usize) {
        // The planes share no mass: the impact reverses the one rate, scaled by `e`, and the
        // kinetic energy falls by `(1 - e^2)` of that pendulum's.
        s[2 + j] *= -self.restitution;
    }
}
