//! Sloshing modes of a tank section and the equivalent mechanical model built from them.
//!
//! The liquid in a horizontal tank of circular or elliptical section, optionally split by a
//! full-height central longitudinal baffle and by `N` equal transverse bulkheads, is
//! described by linear potential flow: `Laplace(phi) - k^2 phi = 0` in the liquid section,
//! `d phi / dn = 0` on the wetted walls, `d phi / dz = lambda phi` on the free surface,
//! `lambda = w^2 / g`. `k = 0` is the lateral (roll-plane) problem, `k = pi / l_c` the first
//! longitudinal (pitch-plane) mode of a compartment of length `l_c`. `fem` solves it with
//! high-order finite elements; this module turns the first mode of each plane into a
//! pendulum (sloshing mass `m_1`, length `r_1 = 1 / lambda_1`, hinge height `z_1` above the
//! tank axis) and a fixed mass `m_0 = m_l - m_1` at the height `z_0` that keeps the liquid's
//! static centre of gravity. [`table`] tabulates the results over the fill so that a study
//! with many fills pays the solve once per geometry.
//!
//! ```
//! use slosh_core::modal::{ModalGeometry, solve};
//! // Half-full circular tank of radius 1: w^2 R / g = 1.3557, m_1 / m_l = 0.5692.
//! let geometry = ModalGeometry::new(2.0, 2.0, false, 6.0)?;
//! let modes = solve(&geometry, 0.5)?;
//! assert!((modes.roll.lambda - 1.355727).abs() < 1e-5);
//! assert!((modes.roll.mass_fraction - 0.5692).abs() < 1e-4);
//! assert!(modes.roll.hinge_height.abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod box_mode;
mod fem;
pub mod table;

use crate::error::{ParamError, Plane, in_open_unit, positive};
use crate::segment::segment_angle;
use fem::{ModeIntegrals, Problem, Resolution, SectionMap, SolveFailure};
use std::f64::consts::PI;
use thiserror::Error;

pub use box_mode::rectangular_plane;
pub use table::{FillTable, fill_table};

/// The mesh every solve uses: 4 x 24 elements of degree 4 over the half section, the
/// parameter strip cut at `tau = 24` (see [`fem`]); the tests show it converged.
const RESOLUTION: Resolution = Resolution {
    across: 4,
    along: 24,
    degree: 4,
};
const TAU_MAX: f64 = 24.0;

/// Why modes could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModalError {
    /// A geometry parameter or the fill is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The eigen-solver found no first mode (a degenerate section).
    #[error("no first {plane} sloshing mode found at fill {fill}: the section is degenerate")]
    NoMode {
        /// The plane.
        plane: Plane,
        /// The fill fraction.
        fill: f64,
    },
}

/// A section's shape and subdivision, validated: everything the modes depend on except the
/// fill (and nothing that only scales them, like density or gravity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalGeometry {
    half_width: f64,
    half_height: f64,
    baffle: bool,
    compartment_length: f64,
}

impl ModalGeometry {
    /// A section `width` wide and `height` high (equal: a circle), with or without a
    /// full-height central longitudinal baffle, in compartments `compartment_length` long
    /// (tank length / number of compartments). The error names the parameter (`tank.width`,
    /// `tank.height`, `tank.length`).
    pub fn new(
        width: f64,
        height: f64,
        longitudinal_baffle: bool,
        compartment_length: f64,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            half_width: positive("tank.width", width)? / 2.0,
            half_height: positive("tank.height", height)? / 2.0,
            baffle: longitudinal_baffle,
            compartment_length: positive("tank.length", compartment_length)?,
        })
    }

    /// Section width, m.
    pub fn width(&self) -> f64 {
        2.0 * self.half_width
    }

    /// Section height, m.
    pub fn height(&self) -> f64 {
        2.0 * self.half_height
    }

    /// Whether a central longitudinal baffle splits the section.
    pub fn longitudinal_baffle(&self) -> bool {
        self.baffle
    }

    /// Length of one compartment `l_c`, m.
    pub fn compartment_length(&self) -> f64 {
        self.compartment_length
    }

    /// The fill-dependent geometry of the liquid (exact: the ellipse is a stretched circle).
    pub fn liquid(&self, fill: f64) -> Result<LiquidSection, ParamError> {
        in_open_unit("tank.fill", fill)?;
        let (a, b) = (self.half_width, self.half_height);
        let alpha = segment_angle(fill);
        let beta = alpha / 2.0;
        let chord = alpha - alpha.sin();
        Ok(LiquidSection {
            fill,
            half_angle: beta,
            depth: b * (1.0 - beta.cos()),
            surface_height: -b * beta.cos(),
            free_surface_width: 2.0 * a * beta.sin(),
            area: a * b * chord / 2.0,
            cg_height: -4.0 * b * beta.sin().powi(3) / (3.0 * chord),
        })
    }
}

/// The liquid's section at one fill; heights are above the tank axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LiquidSection {
    /// Volume fill fraction.
    pub fill: f64,
    /// Half the segment angle `beta` of the equivalent circle (the interpolation variable).
    pub half_angle: f64,
    /// Liquid depth `h`, m.
    pub depth: f64,
    /// Height of the free surface above the tank axis `c`, m.
    pub surface_height: f64,
    /// Width of the free surface, m.
    pub free_surface_width: f64,
    /// Liquid section area `A`, m^2.
    pub area: f64,
    /// Height of the liquid's centre of gravity above the tank axis, m.
    pub cg_height: f64,
}

/// The first sloshing mode of one plane.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ModalPlane {
    /// `lambda_1 = w_1^2 / g`, 1/m.
    pub lambda: f64,
    /// Sloshing mass fraction `m_1 / m_l`.
    pub mass_fraction: f64,
    /// Pendulum hinge height above the tank axis `z_1`, m.
    pub hinge_height: f64,
}

impl ModalPlane {
    /// Pendulum length `r_1 = 1 / lambda_1`, m.
    pub fn pendulum_length(&self) -> f64 {
        1.0 / self.lambda
    }

    /// Natural frequency `sqrt(g lambda_1) / 2 pi`, Hz.
    pub fn frequency(&self, gravity: f64) -> f64 {
        (gravity * self.lambda).sqrt() / (2.0 * PI)
    }
}

/// The modes of both planes at one fill.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ModalFill {
    /// The liquid's section.
    pub liquid: LiquidSection,
    /// Lateral mode (roll plane).
    pub roll: ModalPlane,
    /// First longitudinal mode (pitch plane).
    pub pitch: ModalPlane,
}

/// The equivalent mechanical model of one plane: a pendulum and a fixed mass; heights above
/// the tank axis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EquivalentPlane {
    /// Sloshing (pendulum) mass `m_1`, kg.
    pub sloshing_mass: f64,
    /// Pendulum length `r_1`, m.
    pub pendulum_length: f64,
    /// Hinge height above the tank axis `z_1`, m.
    pub hinge_height: f64,
    /// Fixed mass `m_0 = m_l - m_1`, kg.
    pub fixed_mass: f64,
    /// Height of the fixed mass above the tank axis `z_0`, from
    /// `m_0 z_0 + m_1 (z_1 - r_1) = m_l z_cg`, m (the centre of gravity when `m_0 = 0`).
    pub fixed_mass_height: f64,
}

impl ModalFill {
    /// The equivalent model of `plane` for a liquid mass `liquid_mass`.
    pub fn equivalent(&self, plane: Plane, liquid_mass: f64) -> EquivalentPlane {
        let mode = match plane {
            Plane::Roll => &self.roll,
            Plane::Pitch => &self.pitch,
        };
        let m1 = mode.mass_fraction * liquid_mass;
        let m0 = liquid_mass - m1;
        let r1 = mode.pendulum_length();
        let z_cg = self.liquid.cg_height;
        let fixed_mass_height = if m0 > 0.0 {
            (liquid_mass * z_cg - m1 * (mode.hinge_height - r1)) / m0
        } else {
            z_cg
        };
        EquivalentPlane {
            sloshing_mass: m1,
            pendulum_length: r1,
            hinge_height: mode.hinge_height,
            fixed_mass: m0,
            fixed_mass_height,
        }
    }
}

/// Solves both planes' first modes at `fill` (a few milliseconds; use [`fill_table`] for
/// many fills of one geometry).
pub fn solve(geometry: &ModalGeometry, fill: f64) -> Result<ModalFill, ModalError> {
    solve_with(geometry, fill, RESOLUTION)
}

fn solve_with(
    geometry: &ModalGeometry,
    fill: f64,
    res: Resolution,
) -> Result<ModalFill, ModalError> {
    let liquid = geometry.liquid(fill)?;
    let map = bipolar_map(geometry, &liquid);
    let half_area = liquid.area / 2.0;
    let fail = |plane| move |_: SolveFailure| ModalError::NoMode { plane, fill };
    let lateral = fem::first_mode(
        &map,
        res,
        Problem {
            k: 0.0,
            odd: !geometry.baffle,
            baffle: geometry.baffle,
        },
    )
    .map_err(fail(Plane::Roll))?;
    let lc = geometry.compartment_length;
    // The first longitudinal mode is even in x, so a central baffle (n_z = 0, no flow
    // across x = 0 either way) changes nothing.
    let longitudinal = fem::first_mode(
        &map,
        res,
        Problem {
            k: PI / lc,
            odd: false,
            baffle: false,
        },
    )
    .map_err(fail(Plane::Pitch))?;
    Ok(ModalFill {
        liquid,
        roll: lateral_plane(&lateral, half_area),
        pitch: longitudinal_plane(&longitudinal, half_area, lc),
    })
}

fn bipolar_map(geometry: &ModalGeometry, liquid: &LiquidSection) -> SectionMap {
    let (a, b) = (geometry.half_width, geometry.half_height);
    let beta = liquid.half_angle;
    SectionMap::Bipolar {
        scale: a / b,
        w: b * beta.sin(),
        c: liquid.surface_height,
        // The wall is the circle through both foci whose inscribed angle is pi - beta.
        sigma_wall: PI - beta,
        tau_max: TAU_MAX,
    }
}

/// Lateral mode: `m_1 = rho lambda (int_F x phi)^2 / int_F phi^2` per unit length, hinge on
/// the line of action of the wall pressures, `z_1 = -M / F` with
/// `F = int_W phi n_x ds`, `M = int_W phi (x n_z - z n_x) ds` (moment about the axis). Over
/// the half section both integrals and the mass are halved alike (the odd mode's integrands
/// are even in `x`), and with a baffle the half is a compartment of its own: the same ratios
/// hold either way.
fn lateral_plane(m: &ModeIntegrals, half_area: f64) -> ModalPlane {
    let [_, x_phi, phi2] = m.surface;
    ModalPlane {
        lambda: m.lambda,
        mass_fraction: m.lambda * x_phi * x_phi / (phi2 * half_area),
        hinge_height: -m.wall[2] / m.wall[0],
    }
}

/// First longitudinal mode of a compartment `0 <= y <= l_c` with flat ends,
/// `phi(x, y, z) = Phi(x, z) sin(k eta)`, `eta = y - l_c / 2`, `k = pi / l_c`.
///
/// Mass: `m_1 / m_l = 8 l_c^2 lambda (int_F Phi)^2 / (pi^4 A int_F Phi^2)`.
///
/// Hinge: the pressure `p ~ phi` pushes on the end caps (`n = +-e_y`, where
/// `sin(k eta) = +-1`) and on the shell (`n = (n_x, 0, n_z)`). The longitudinal force is
/// `F = int_caps Phi dA (+1)(+1) + int Phi (-1)(-1) = 2 int_Q Phi dA`. The pitching moment
/// about the transverse line through the tank axis at mid-compartment,
/// `M = int p (eta n_z - z n_y) dS`, is `-2 int_Q z Phi dA` from the caps and
/// `int_W Phi n_z ds * int eta sin(k eta) d eta = (2 / k^2) int_W Phi n_z ds` from the shell.
/// A force `F` at height `z_1` has the moment `-z_1 F`, so
/// `z_1 = (int_Q z Phi dA - int_W Phi n_z ds / k^2) / int_Q Phi dA`. For a rectangular
/// section of depth `h` (surface at 0) this gives `(2 - cosh kh) / (k sinh kh)`, the height
/// at which the convective force of a rectangular tank acts when the bottom pressure's
/// moment is counted (Housner's `h_1`), and the same height the lateral formula gives for
/// the rectangle `l_c` wide.
fn longitudinal_plane(m: &ModeIntegrals, half_area: f64, lc: f64) -> ModalPlane {
    let [phi1, _, phi2] = m.surface;
    let k = PI / lc;
    ModalPlane {
        lambda: m.lambda,
        mass_fraction: 8.0 * lc * lc * m.lambda * phi1 * phi1 / (PI.powi(4) * half_area * phi2),
        hinge_height: (m.volume[1] - m.wall[1] / (k * k)) / m.volume[0],
    }
}

#[cfg(test)]
mod tests;
