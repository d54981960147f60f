//! The surge model: the pitch plane of a box compartment as one-dimensional shallow water
//! with a pressurised (Preissmann) slot under the roof, the candidate for the long pitch
//! plane where the liquid runs to the head as a bore rather than swinging as a pendulum.
//!
//! Per unit width, with `A(x, t)` the liquid's area of the longitudinal section and
//! `q = A u` its discharge, in the tank's frame (`x` forward, `a_p` the inertial force per
//! unit mass toward the front):
//!
//! ```text
//! A_t + q_x = 0,    q_t + (q^2 / A + P(A))_x = a_p A
//! ```
//!
//! `P` is the hydrostatic force of a column over `rho`: `g h^2 / 2` below the roof, and above
//! it, where the column is pressed against the roof and its pressure head `h` rises in a
//! slot of relative width `s`, `g (H^2 / 2 + H (h - H)) + g s (h - H)^2 / 2` with
//! `h = H + (A - H) / s`: the slot turns the roof into a stiff wall whose pressure is the
//! head's. Finite volumes, first order, HLL fluxes, reflecting end walls, forward Euler in
//! steps of CFL 0.45 (about 0.4 ms under the roof). The loads are the pressures': the end
//! walls' hydrostatic forces give `fx` (exactly the walls' HLL momentum fluxes), the bottom's
//! and the roof's `fz`, and all of them `my`; `fz` adds the vertical momentum balance
//! `-m c_z''` of the centroid the model moves (the hydrostatic columns alone would keep it at
//! the weight).

use super::ResponseRow;
use super::motion::Motion;
use crate::error::ParamError;

/// The slot's width relative to the tank's (its wave speed under the roof is
/// `sqrt(g A / s)`, some 35 m/s in a 2.4 m box).
pub const SLOT_WIDTH: f64 = 0.02;

/// The surge model of one box compartment.
#[derive(Debug, Clone, PartialEq)]
pub struct Surge {
    length: f64,
    height: f64,
    width: f64,
    fill: f64,
    density: f64,
    gravity: f64,
    cells: usize,
    slot: f64,
}

impl Surge {
    /// A box compartment `length` long, `width` wide and `height` high, filled to `fill`,
    /// on `cells` cells along its length.
    pub fn new(
        length: f64,
        width: f64,
        height: f64,
        fill: f64,
        density: f64,
        gravity: f64,
        cells: usize,
    ) -> Result<Self, ParamError> {
        if !(fill > 0.0 && fill < 1.0) {
            return Err(ParamError::new(
                "tank.fill",
                fill,
                "a fill in (0, 1) for the surge model",
            ));
        }
        if cells < 8 {
            return Err(ParamError::new(
                "cells",
                cells as f64,
                "at least 8 cells along the compartment",
            ));
        }
        Ok(Self {
            length,
            height,
            width,
            fill,
            density,
            gravity,
            cells,
            slot: SLOT_WIDTH,
        })
    }

    /// The same model with the slot's relative width `slot` (in `(0, 1]`; the default is
    /// [`SLOT_WIDTH`]): how much the loads depend on it is part of the validation.
    pub fn with_slot(mut self, slot: f64) -> Result<Self, ParamError> {
        if !(slot > 0.0 && slot <= 1.0) {
            return Err(ParamError::new(
                "slot",
                slot,
                "a relative slot width in (0, 1]",
            ));
        }
        self.slot = slot;
        Ok(self)
    }

    /// The pressure head `h` of a column of area `a`.
    fn head(&self, a: f64) -> f64 {
        if a <= self.height {
            a
        } else {
            self.height + (a - self.height) / self.slot
        }
    }

    /// `P(A)`: the column's hydrostatic force over `rho`, per unit width.
    fn pressure(&self, a: f64) -> f64 {
        let g = self.gravity;
        let hh = self.height;
        if a <= hh {
            0.5 * g * a * a
        } else {
            let over = self.head(a) - hh;
            g * (0.5 * hh * hh + hh * over) + 0.5 * g * self.slot * over * over
        }
    }

    /// The wave speed of a column of area `a`.
    fn celerity(&self, a: f64) -> f64 {
        let a = a.max(1e-9);
        if a <= self.height {
            (self.gravity * a).sqrt()
        } else {
            (self.gravity * a / self.slot).sqrt()
        }
    }

    /// The HLL flux between the states `(a_l, q_l)` and `(a_r, q_r)`, and the largest wave
    /// speed.
    fn flux(&self, (al, ql): (f64, f64), (ar, qr): (f64, f64)) -> ([f64; 2], f64) {
        let (ul, ur) = (ql / al, qr / ar);
        let (cl, cr) = (self.celerity(al), self.celerity(ar));
        let sl = (ul - cl).min(ur - cr);
        let sr = (ul + cl).max(ur + cr);
        let fl = [ql, ql * ul + self.pressure(al)];
        let fr = [qr, qr * ur + self.pressure(ar)];
        let speed = sl.abs().max(sr.abs());
        let f = if sl >= 0.0 {
            fl
        } else if sr <= 0.0 {
            fr
        } else {
            let d = sr - sl;
            [
                (sr * fl[0] - sl * fr[0] + sl * sr * (ar - al)) / d,
                (sr * fl[1] - sl * fr[1] + sl * sr * (qr - ql)) / d,
            ]
        };
        (f, speed)
    }

    /// The liquid's mass, kg.
    pub fn mass(&self) -> f64 {
        self.density * self.width * self.length * self.height * self.fill
    }

    /// The response to `motion` (its `a_r` must be 0: the model is the pitch plane), sampled
    /// every `dt`.
    pub fn respond(&self, motion: &Motion, dt: f64) -> Result<Vec<ResponseRow>, ParamError> {
        let (_, a_r) = motion.largest_inputs();
        if a_r != 0.0 {
            return Err(ParamError::new(
                "a_r",
                a_r,
                "0: the surge model is the pitch plane of a box (use another model for a \
                 lateral motion)",
            ));
        }
        let n = self.cells;
        let dx = self.length / n as f64;
        let x: Vec<f64> = (0..n)
            .map(|i| -0.5 * self.length + (i as f64 + 0.5) * dx)
            .collect();
        let mut a = vec![self.fill * self.height; n];
        let mut q = vec![0.0; n];
        let mut flux = vec![[0.0; 2]; n + 1];
        let rho_w = self.density * self.width;
        let mass = self.mass();
        let steps_out = (motion.duration() / dt).round() as usize;
        // Per sample: the wall fluxes' loads and the centroid; fz's momentum term after.
        let mut samples: Vec<(f64, [f64; 3], f64, [f64; 3])> = Vec::with_capacity(steps_out + 1);
        let hh = self.height;
        let g = self.gravity;
        let loads = |a: &[f64], flux: &[[f64; 2]]| {
            // End walls: the momentum fluxes into them (reflecting walls: the HLL flux with
            // the mirrored state); their moment from the hydrostatic profile of the end cell.
            let front = flux[n][1];
            let rear = flux[0][1];
            let fx = rho_w * (front - rear);
            let wall_moment = |area: f64| {
                let h = self.head(area);
                let b = h.min(hh);
                // int_0^b g (h - s)(s - H/2) ds, heights from the tank's centre.
                g * (h * (0.5 * b * b - 0.5 * hh * b) - (b * b * b / 3.0 - 0.25 * hh * b * b))
            };
            let mut my = rho_w * (wall_moment(a[n - 1]) - wall_moment(a[0]));
            let mut fz = 0.0;
            let (mut mx_sum, mut mz_sum, mut m_sum) = (0.0, 0.0, 0.0);
            for i in 0..n {
                let h = self.head(a[i]);
                let bottom = rho_w * g * h * dx;
                let roof = rho_w * g * (h - hh).max(0.0) * dx;
                fz += roof - bottom;
                // my = z fx - x fz: the bottom pushed down at x, the roof pushed up.
                my += x[i] * bottom - x[i] * roof;
                let column = a[i].min(hh);
                m_sum += a[i];
                mx_sum += x[i] * a[i];
                mz_sum += column * (-0.5 * hh + 0.5 * column);
            }
            let centroid = [mx_sum / m_sum, 0.0, mz_sum / m_sum];
            ([fx, 0.0, fz], my, centroid)
        };
        let wall_fluxes = |s: &Self, a: &[f64], q: &[f64], flux: &mut [[f64; 2]]| {
            let mut speed: f64 = 0.0;
            let (f0, s0) = s.flux((a[0], -q[0]), (a[0], q[0]));
            flux[0] = f0;
            speed = speed.max(s0);
            for i in 1..n {
                let (f, sp) = s.flux((a[i - 1], q[i - 1]), (a[i], q[i]));
                flux[i] = f;
                speed = speed.max(sp);
            }
            let (fnn, sn) = s.flux((a[n - 1], q[n - 1]), (a[n - 1], -q[n - 1]));
            flux[n] = fnn;
            speed.max(sn)
        };
        wall_fluxes(self, &a, &q, &mut flux);
        let (f0, m0, c0) = loads(&a, &flux);
        // At rest before the motion: the walls' fluxes are the hydrostatic pressures.
        samples.push((0.0, f0, m0, c0));
        let mut t = 0.0;
        let mut breakpoints = motion.next_breakpoints();
        for k in 1..=steps_out {
            let t_end = k as f64 * dt;
            while t < t_end - 1e-12 {
                let speed = wall_fluxes(self, &a, &q, &mut flux);
                let next_break = breakpoints.after(t);
                let h = (0.45 * dx / speed.max(1e-9))
                    .min(t_end - t)
                    .min(next_break - t);
                // The input at the step's middle (linear between rows).
                let (a_p, _) = motion.at(t + 0.5 * h, true);
                for i in 0..n {
                    a[i] -= h / dx * (flux[i + 1][0] - flux[i][0]);
                    q[i] += h * (-(flux[i + 1][1] - flux[i][1]) / dx + a_p * a[i]);
                    a[i] = a[i].max(1e-9);
                }
                // Momentum added where cells were clipped dry is negligible and discarded.
                let _ = mass;
                t += h;
            }
            wall_fluxes(self, &a, &q, &mut flux);
            let (f, m, c) = loads(&a, &flux);
            samples.push((t_end, f, m, c));
        }
        // fz: the columns' weight on the bottom (less the roof's push) and the centroid's
        // vertical acceleration, by central differences of the sampled centroid.
        let cz: Vec<f64> = samples.iter().map(|s| s.3[2]).collect();
        let rows = samples
            .iter()
            .enumerate()
            .map(|(i, &(t, f, my, c))| {
                let czdd = if i == 0 || i + 1 == cz.len() {
                    0.0
                } else {
                    (cz[i + 1] - 2.0 * cz[i] + cz[i - 1]) / (dt * dt)
                };
                let force = [f[0], f[1], f[2] - mass * czdd];
                ResponseRow {
                    t,
                    force,
                    loads: super::Loads {
                        force,
                        moment: [0.0, my],
                        centroid: c,
                    },
                }
            })
            .collect();
        Ok(rows)
    }
}
