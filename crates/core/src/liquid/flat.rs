//! The flat-surface liquid (docs/model.md §15's candidate): each compartment's liquid is a point
//! mass at the exact centroid `c(alpha, beta)` of the region under a flat free surface, with
//! the extra inertia `kappa` of the liquid's motion relative to the tank, Rayleigh damping,
//! and Newton's impact law where a surface angle reaches the tank's walls (`|angle| = 1.4`).
//!
//! With the tank held still (the tank-response problem) its coordinates are `q = (alpha,
//! beta)` and, with `u = dc/dt = C q'` (`C = [c_a, c_b]`) and `K = diag(kappa_x, kappa_y, 1)`,
//! Lagrange's equations are
//!
//! ```text
//! m C^T K (C q'' + h) = m C^T g_e - D q',    h = c_aa alpha'^2 + 2 c_ab alpha' beta' + c_bb beta'^2
//! ```
//!
//! (`g_e = (a_p, a_r, -g)` the effective gravity per unit mass, `D` the Rayleigh damping's
//! matrix `2 zeta m C^T diag(w_x kappa_x, w_y kappa_y, 0) C`). The liquid's momentum is `m c'`
//! whatever its internal motion, so its force on the tank is exactly `m (g_e - c'')`; as a
//! point mass its moment about the tank centre is `c x` that force.

use super::{Loads, TankLiquid};
use crate::error::{ParamError, positive};
use crate::geometry::{CompartmentGeometry, LiquidJet, MAX_SURFACE_ANGLE, SectionShape};
use crate::statics::InertiaFactors;

/// The flat-surface liquid of one compartment.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatSurface {
    geometry: CompartmentGeometry,
    mass: f64,
    gravity: f64,
    factors: InertiaFactors,
    damping_ratio: f64,
    restitution: f64,
}

impl FlatSurface {
    /// The liquid of a compartment of `section`, `length` m long, at `fill`, of `density`,
    /// with the slosh damping ratio and the walls' restitution `e` in `[0, 1]`.
    pub fn new(
        section: SectionShape,
        length: f64,
        fill: f64,
        density: f64,
        gravity: f64,
        damping_ratio: f64,
        restitution: f64,
    ) -> Result<Self, ParamError> {
        positive("vehicle.gravity", gravity)?;
        positive("tank.length", length)?;
        positive("tank.density", density)?;
        let geometry = CompartmentGeometry::new(section, length, fill)?;
        let factors = InertiaFactors::of(&geometry, gravity, "tank.fill")?.ok_or_else(|| {
            ParamError::new(
                "tank.fill",
                fill,
                "a fill above 0 (an empty tank has no liquid)",
            )
        })?;
        super::check_restitution(restitution)?;
        Ok(Self {
            mass: density * geometry.volume(),
            geometry,
            gravity,
            factors,
            damping_ratio,
            restitution,
        })
    }

    fn jet(&self, q: [f64; 2]) -> LiquidJet {
        let clamp = |a: f64| a.clamp(-MAX_SURFACE_ANGLE, MAX_SURFACE_ANGLE);
        self.geometry
            .liquid_jet(clamp(q[0]), clamp(q[1]))
            .expect("angles within the walls")
    }

    /// The mass matrix `C^T K C` (per unit mass), the right-hand side, and the jet at `q`.
    fn system(&self, s: &[f64; 4], g_e: [f64; 3]) -> ([[f64; 2]; 2], [f64; 2], LiquidJet) {
        let jet = self.jet([s[0], s[1]]);
        let d = &jet.centroid_derivatives;
        let k = [self.factors.kappa_x, self.factors.kappa_y, 1.0];
        let cols = [d.alpha, d.beta];
        let (da, db) = (s[2], s[3]);
        let h: [f64; 3] = std::array::from_fn(|i| {
            d.alpha_alpha[i] * da * da + 2.0 * d.alpha_beta[i] * da * db + d.beta_beta[i] * db * db
        });
        let w = [
            2.0 * std::f64::consts::PI * self.factors.longitudinal_frequency * self.factors.kappa_x,
            2.0 * std::f64::consts::PI * self.factors.lateral_frequency * self.factors.kappa_y,
            0.0,
        ];
        let u: [f64; 3] = std::array::from_fn(|i| cols[0][i] * da + cols[1][i] * db);
        let mut m = [[0.0; 2]; 2];
        let mut rhs = [0.0; 2];
        for a in 0..2 {
            for b in 0..2 {
                m[a][b] = (0..3).map(|i| cols[a][i] * k[i] * cols[b][i]).sum();
            }
            rhs[a] = (0..3)
                .map(|i| {
                    cols[a][i] * (g_e[i] - k[i] * h[i] - 2.0 * self.damping_ratio * w[i] * u[i])
                })
                .sum();
        }
        (m, rhs, jet)
    }
}

fn solve2(m: [[f64; 2]; 2], r: [f64; 2]) -> [f64; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        (m[1][1] * r[0] - m[0][1] * r[1]) / det,
        (m[0][0] * r[1] - m[1][0] * r[0]) / det,
    ]
}

impl TankLiquid for FlatSurface {
    fn mass(&self) -> f64 {
        self.mass
    }

    fn rest(&self, g_e: [f64; 3]) -> [f64; 4] {
        // The quasi-static surface: normal to the effective gravity.
        [
            (g_e[1] / -g_e[2]).atan(),
            (g_e[0] / -g_e[2]).atan(),
            0.0,
            0.0,
        ]
    }

    fn derivative(&self, s: &[f64; 4], g_e: [f64; 3]) -> [f64; 4] {
        let (m, rhs, _) = self.system(s, g_e);
        let qdd = solve2(m, rhs);
        [s[2], s[3], qdd[0], qdd[1]]
    }

    fn loads(&self, s: &[f64; 4], g_e: [f64; 3]) -> Loads {
        let (m, rhs, jet) = self.system(s, g_e);
        let qdd = solve2(m, rhs);
        let d = &jet.centroid_derivatives;
        let (da, db) = (s[2], s[3]);
        let c = jet.state.centroid;
        let cdd: [f64; 3] = std::array::from_fn(|i| {
            d.alpha[i] * qdd[0]
                + d.beta[i] * qdd[1]
                + d.alpha_alpha[i] * da * da
                + 2.0 * d.alpha_beta[i] * da * db
                + d.beta_beta[i] * db * db
        });
        let force: [f64; 3] = std::array::from_fn(|i| self.mass * (g_e[i] - cdd[i]));
        Loads {
            force,
            moment: [
                c[1] * force[2] - c[2] * force[1],
                c[2] * force[0] - c[0] * force[2],
            ],
            centroid: c,
        }
    }

    fn limits(&self) -> [f64; 2] {
        [MAX_SURFACE_ANGLE; 2]
    }

    fn impact(&self, s: &mut [f64; 4], j: usize) {
        // Newton's law for a one-sided limit in generalised coordinates: the rates jump by
        // `Lambda M^-1 e_j`, the angle's rate becomes `-e` times what it was.
        let (m, _, _) = self.system(s, [0.0, 0.0, -self.gravity]);
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let inv = [
            [m[1][1] / det, -m[0][1] / det],
            [-m[1][0] / det, m[0][0] / det],
        ];
        let v = s[2 + j];
        let lambda = -(1.0 + self.restitution) * v / inv[j][j];
        s[2] += lambda * inv[0][j];
        s[3] += lambda * inv[1][j];
    }
}
