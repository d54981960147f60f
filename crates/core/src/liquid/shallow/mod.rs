//! The pitch plane's liquid: one-dimensional dispersive shallow water along a compartment of
//! any section (circle, ellipse, rectangle), pressurised under the roof by a Preissmann slot
//! (docs/model.md, "The pitch plane's liquid").
//!
//! With `x` along the compartment, `A(x, t)` the wetted area of the section and `Q(x, t)` the
//! volume flux, in the tank's frame (`g_n` the effective gravity normal to the floor, `b_x`
//! the body force per unit mass along it):
//!
//! ```text
//! A_t + Q_x = 0,    Q_t + (Q^2 / A + g_n I(A))_x = b_x A    (+ Peregrine's dispersion)
//! ```
//!
//! `I(A)` is the wetted area's first moment about the free surface (so `dI/dA = A / T`, the
//! hydraulic depth, with `T` the top width). Above the height where the section's width falls
//! to the slot's (the roof of a box), the section continues as a slot of width
//! [`SLOT_WIDTH`] times the section's largest width, so that a full column carries a pressure
//! head. Finite volumes, MUSCL-Hancock with minmod slopes and HLL fluxes (second order in
//! space and time), reflecting end walls; after each hyperbolic update the flux's increment
//! is corrected by Peregrine's dispersion, `(1 - d/dx beta h^2 d/dx) dQ = dQ_sw` with
//! `beta = 1/3` on the hydraulic depth `h = A / T`, with no correction across a face next to
//! a column that touches the roof and `dQ = 0` on the end walls. Fixed steps; a step whose
//! wave speeds (the slot's under the roof) would exceed the Courant number is split into
//! equal sub-steps, so the slot costs only where and when a column is full.
//!
//! The loads come from the model's own balances: `fx` from its momentum, `fz = -W - m c_z''`
//! and `my` about the compartment's centre from its angular momentum, the vertical velocity
//! from continuity (`int w dA = (A z)_t + (Q z)_x` per section, `z` the height of the wetted
//! area's centroid), which makes `L_y = rho (2 sum Q z dx - d/dt sum x A z dx)`.

mod respond;
mod section;

use super::Loads;
use crate::dispatch::VectorUnit;
use crate::error::ParamError;
use crate::geometry::SectionShape;
use section::{Section, lerp, shared_section};

/// The slot's width relative to the section's largest width: the model's one numerical
/// parameter, chosen on the CFD case `pitch_f50_ap3p5` alone (docs/validation.md).
pub const SLOT_WIDTH: f64 = 0.1;

/// Peregrine's dispersion coefficient on the hydraulic depth (the long-wave expansion of
/// potential flow).
pub const DISPERSION: f64 = 1.0 / 3.0;

/// Cells along a compartment by default.
pub const CELLS: usize = 32;

/// The model's fixed step by default, s.
pub const STEP: f64 = 0.005;

/// The largest Courant number of a sub-step at its start's speeds. MUSCL-Hancock with HLL
/// keeps the areas non-negative below 0.5: this leaves a tenth for the speeds' growth over
/// the step.
const COURANT: f64 = 0.45;

/// The Courant number of a sub-step's fluxes beyond which its step is taken again in twice
/// the sub-steps (MUSCL-Hancock is stable to 1), and the most sub-steps a step takes.
const STABLE: f64 = 0.9;
const MAX_SUBSTEPS: usize = 256;

/// Intervals of the section's table in area.
const TABLE: usize = 1024;

/// A column thinner than this fraction of the section's area is dry: it carries no flux.
const DRY: f64 = 1e-9;

/// The inputs of one step of the pitch liquid, in the tank's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchInputs {
    /// The longitudinal inertial force per unit mass toward the front (the deceleration),
    /// m/s^2.
    pub a_x: f64,
    /// Gravity, m/s^2.
    pub gravity: f64,
    /// The tank's pitch angle, positive nose down (rad).
    pub pitch: f64,
    /// Its rate, rad/s (its centrifugal force along the floor, `rate^2 x`, acts on the
    /// liquid).
    pub pitch_rate: f64,
}

impl PitchInputs {
    /// The inputs of a tank that does not rotate.
    pub fn level(a_x: f64, gravity: f64) -> Self {
        Self {
            a_x,
            gravity,
            pitch: 0.0,
            pitch_rate: 0.0,
        }
    }

    /// The effective gravity normal to the floor, `g cos(pitch)`.
    pub fn g_n(&self) -> f64 {
        // cos(0) is exactly 1: a level tank needs no call of the library's cosine.
        let cos = if self.pitch == 0.0 {
            1.0
        } else {
            self.pitch.cos()
        };
        self.gravity * cos
    }

    /// The body force per unit mass along the floor at the compartment's centre, toward the
    /// front: `a_x + g sin(pitch)`.
    pub fn b_x(&self) -> f64 {
        // sin(±0) is exactly ±0.
        let sin = if self.pitch == 0.0 {
            self.pitch
        } else {
            self.pitch.sin()
        };
        self.a_x + self.gravity * sin
    }
}

/// The sums of one state that the loads need.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Sums {
    /// `sum Q dx`, m^4/s.
    momentum: f64,
    /// `sum Q z dx`.
    q_z: f64,
    /// `sum x A z dx`.
    x_a_z: f64,
    /// `sum x A dx`, `sum A z dx`.
    x_a: f64,
    a_z: f64,
}

/// What a step leaves for the loads: the sums at its end and its mean body force and
/// impulse.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Record {
    sums: Sums,
    /// The step's length, s.
    dt: f64,
    /// `sum b A dx` integrated over the step (the body force's impulse over `rho`).
    impulse: f64,
    /// The step's `g_n` and `b_x`.
    g_n: f64,
    b_x: f64,
}

/// One compartment's pitch liquid: its cells' state, stepped by [`Shallow::step`], its loads
/// by [`Shallow::loads`].
#[derive(Debug, Clone, PartialEq)]
pub struct Shallow {
    /// Shared by every liquid of the same section and slot ([`shared_section`]): its table
    /// is some 50 kB and costs as much to build as a hundred steps.
    section: std::sync::Arc<Section>,
    length: f64,
    fill: f64,
    density: f64,
    dispersion: f64,
    dx: f64,
    x: Vec<f64>,
    a: Vec<f64>,
    q: Vec<f64>,
    volume: f64,
    dry: f64,
    /// Each cell's hydraulic depth `A / T` (of the current state).
    depth: Vec<f64>,
    /// The state at the start of a step of several sub-steps (to take it again in more).
    saved_a: Vec<f64>,
    saved_q: Vec<f64>,
    /// The last three records (oldest first): the loads are those at the middle one's end.
    history: [Record; 3],
    /// The CPU's vector unit that the step runs on (every unit gives the same bits).
    unit: VectorUnit,
    work: Work,
}

/// A predicted state at one of the faces of each cell (its left or its right one) and its
/// physical flux, velocity and long-wave speed: arrays of each quantity, so that the
/// divisions and square roots of all the states run in vector instructions.
#[derive(Debug, Clone, PartialEq)]
struct FaceStates {
    a: Vec<f64>,
    q: Vec<f64>,
    depth: Vec<f64>,
    moment: Vec<f64>,
    /// The mass flux (`Q`, 0 where dry) and the momentum's, `Q^2 / A + g_n I(A)`.
    mass: Vec<f64>,
    flux: Vec<f64>,
    u: Vec<f64>,
    c: Vec<f64>,
}

impl FaceStates {
    fn new(cells: usize) -> Self {
        Self {
            a: vec![0.0; cells],
            q: vec![0.0; cells],
            depth: vec![0.0; cells],
            moment: vec![0.0; cells],
            mass: vec![0.0; cells],
            flux: vec![0.0; cells],
            u: vec![0.0; cells],
            c: vec![0.0; cells],
        }
    }

    /// The physical fluxes, velocities and wave speeds of the states `a`, `q`.
    #[inline(always)]
    fn physical(&mut self, section: &Section, dry: f64, g_n: f64) {
        let n = self.a.len();
        section.columns(&self.a, Some(&mut self.depth), Some(&mut self.moment), None);
        let (a, q) = (&self.a[..n], &self.q[..n]);
        let (depth, moment) = (&self.depth[..n], &self.moment[..n]);
        let (mass, flux) = (&mut self.mass[..n], &mut self.flux[..n]);
        let (u, c) = (&mut self.u[..n], &mut self.c[..n]);
        for i in 0..n {
            let wet = a[i] > dry;
            let v = q[i] / a[i];
            let m = g_n * moment[i];
            let s = (g_n * depth[i]).sqrt();
            mass[i] = if wet { q[i] } else { 0.0 };
            u[i] = if wet { v } else { 0.0 };
            flux[i] = if wet { q[i] * v + m } else { m };
            c[i] = if wet { s } else { 0.0 };
        }
    }

    /// State `i` as HLL takes it.
    #[inline(always)]
    fn get(&self, i: usize, dry: f64) -> Side {
        Side {
            a: self.a[i],
            q: self.q[i],
            mass: self.mass[i],
            flux: self.flux[i],
            u: self.u[i],
            c: self.c[i],
            dry: self.a[i] <= dry,
        }
    }
}

/// One side's state of a face.
#[derive(Debug, Clone, Copy)]
struct Side {
    a: f64,
    q: f64,
    /// The mass flux and the momentum's.
    mass: f64,
    flux: f64,
    u: f64,
    c: f64,
    dry: bool,
}

impl Side {
    /// A wall's mirrored state: the same column, the flux reversed (exactly: the signs of a
    /// quotient and a product are their factors').
    #[inline(always)]
    fn mirror(self) -> Self {
        if self.dry {
            Self { q: -self.q, ..self }
        } else {
            Self {
                q: -self.q,
                mass: -self.mass,
                u: -self.u,
                ..self
            }
        }
    }
}

/// The HLL flux between a left and a right state, and the larger magnitude of its two wave
/// speeds (0 between two dry states). Selects rather than branches, so that a loop of faces
/// runs in vector instructions.
#[inline(always)]
fn hll(l: Side, r: Side) -> ([f64; 2], f64) {
    let both = l.dry && r.dry;
    let sl = if l.dry {
        r.u - 2.0 * r.c
    } else {
        (l.u - l.c).min(r.u - r.c)
    };
    let sr = if r.dry {
        l.u + 2.0 * l.c
    } else {
        (l.u + l.c).max(r.u + r.c)
    };
    let d = sr - sl;
    let mass = (sr * l.mass - sl * r.mass + sl * sr * (r.a - l.a)) / d;
    let momentum = (sr * l.flux - sl * r.flux + sl * sr * (r.q - l.q)) / d;
    let flux = if both {
        [0.0, 0.5 * (l.flux + r.flux)]
    } else if sl >= 0.0 {
        [l.mass, l.flux]
    } else if sr <= 0.0 {
        [r.mass, r.flux]
    } else {
        [mass, momentum]
    };
    (flux, if both { 0.0 } else { sr.max(-sl) })
}

/// The largest of `v` (as a fold of `f64::max` from 0, in vector instructions: the
/// largest does not depend on the order).
#[inline(always)]
fn largest(v: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 8];
    let mut chunks = v.chunks_exact(8);
    for chunk in &mut chunks {
        for (m, &x) in lanes.iter_mut().zip(chunk) {
            *m = m.max(x);
        }
    }
    let rest = chunks.remainder().iter().fold(0.0f64, |m, &x| m.max(x));
    lanes.iter().fold(rest, |m, &x| m.max(x))
}

/// A sub-step's work arrays.
#[derive(Debug, Clone, PartialEq)]
struct Work {
    /// The predicted states at the cells' faces: each cell's left face's, the rear wall's
    /// mirrored ghost of the first, then each cell's right face's (one array of all, so that
    /// one pass takes them, and the faces' left and right states are two runs of it).
    states: FaceStates,
    /// The faces' fluxes of mass and momentum, and wave speeds.
    mass: Vec<f64>,
    momentum: Vec<f64>,
    speed: Vec<f64>,
    /// Each cell's body force's source over the sub-step.
    source: Vec<f64>,
    /// The areas and fluxes before the last sub-step (its update writes the new areas here,
    /// then swaps).
    a_old: Vec<f64>,
    q_old: Vec<f64>,
    /// The dispersion's depths (negative where there is no correction), its couplings
    /// across the faces, its matrix's diagonal and lower diagonal, and its sweep.
    wet_depth: Vec<f64>,
    coupling: Vec<f64>,
    diag: Vec<f64>,
    west: Vec<f64>,
    sweep_c: Vec<f64>,
    sweep_d: Vec<f64>,
    /// The cells' centroid heights (the loads' sums).
    z: Vec<f64>,
}

impl Work {
    fn new(cells: usize) -> Self {
        Self {
            states: FaceStates::new(2 * cells + 1),
            mass: vec![0.0; cells + 1],
            momentum: vec![0.0; cells + 1],
            speed: vec![0.0; cells + 1],
            source: vec![0.0; cells],
            a_old: vec![0.0; cells],
            q_old: vec![0.0; cells],
            wet_depth: vec![0.0; cells],
            coupling: vec![0.0; cells + 1],
            diag: vec![0.0; cells],
            west: vec![0.0; cells],
            sweep_c: vec![0.0; cells],
            sweep_d: vec![0.0; cells],
            z: vec![0.0; cells],
        }
    }
}

/// The minmod limiter, as selects (it runs in vector instructions).
#[inline(always)]
fn minmod(a: f64, b: f64) -> f64 {
    let smaller = if a.abs() < b.abs() { a } else { b };
    if a * b <= 0.0 { 0.0 } else { smaller }
}

impl Shallow {
    /// The liquid of a compartment `length` m long of section `shape`, filled to `fill` (a
    /// volume fraction in `(0, 1)`), on `cells` cells, at rest under gravity `gravity`.
    pub fn new(
        shape: SectionShape,
        length: f64,
        fill: f64,
        density: f64,
        gravity: f64,
        cells: usize,
    ) -> Result<Self, ParamError> {
        Self::with_slot(shape, length, fill, density, gravity, cells, SLOT_WIDTH)
    }

    /// The same with the slot's relative width `slot` (in `(0, 1)`; [`SLOT_WIDTH`] by
    /// default): for the check of the loads' dependence on it.
    pub fn with_slot(
        shape: SectionShape,
        length: f64,
        fill: f64,
        density: f64,
        gravity: f64,
        cells: usize,
        slot: f64,
    ) -> Result<Self, ParamError> {
        if !(fill > 0.0 && fill < 1.0) {
            return Err(ParamError::new(
                "tank.fill",
                fill,
                "a fill in (0, 1) for the shallow-water liquid",
            ));
        }
        if cells < 8 {
            return Err(ParamError::new(
                "cells",
                cells as f64,
                "at least 8 cells along the compartment",
            ));
        }
        if !(slot > 0.0 && slot < 1.0) {
            return Err(ParamError::new(
                "slot",
                slot,
                "a relative slot width in (0, 1)",
            ));
        }
        let (w, h) = shape.size();
        for (name, v) in [
            ("section width", w),
            ("section height", h),
            ("length", length),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError::new(name, v, "a positive length, m"));
            }
        }
        if !(density.is_finite() && density > 0.0 && gravity.is_finite() && gravity > 0.0) {
            return Err(ParamError::new(
                "density",
                density,
                "a positive density and gravity",
            ));
        }
        let section = shared_section(shape, slot);
        let dx = length / cells as f64;
        let x: Vec<f64> = (0..cells)
            .map(|i| -0.5 * length + (i as f64 + 0.5) * dx)
            .collect();
        let area = fill * shape.area();
        let a = vec![area; cells];
        let q = vec![0.0; cells];
        let mut liquid = Self {
            dry: DRY * shape.area(),
            section,
            length,
            fill,
            density,
            dispersion: DISPERSION,
            dx,
            x,
            volume: area * length,
            a,
            q,
            depth: vec![0.0; cells],
            saved_a: vec![0.0; cells],
            saved_q: vec![0.0; cells],
            history: [Record::default(); 3],
            unit: VectorUnit::detect(),
            work: Work::new(cells),
        };
        liquid.update_depths();
        let rest = Record {
            sums: liquid.sums(),
            dt: STEP,
            impulse: 0.0,
            g_n: gravity,
            b_x: 0.0,
        };
        liquid.history = [rest; 3];
        Ok(liquid)
    }

    /// The same model without dispersion (plain shallow water): for the checks that show
    /// what dispersion does.
    pub fn without_dispersion(mut self) -> Self {
        self.dispersion = 0.0;
        self
    }

    /// The liquid's mass, kg.
    pub fn mass(&self) -> f64 {
        self.density * self.volume
    }

    /// The liquid's volume now, `sum A dx`, m^3 (constant to rounding).
    pub fn volume(&self) -> f64 {
        self.a.iter().sum::<f64>() * self.dx
    }

    /// The cells' wetted areas (m^2) and volume fluxes (m^3/s), from the rear.
    pub fn state(&self) -> (&[f64], &[f64]) {
        (&self.a, &self.q)
    }

    /// The cells' centres along the compartment from its centre, m (front positive).
    pub fn cell_centres(&self) -> &[f64] {
        &self.x
    }

    /// The fill it was built with.
    pub fn fill(&self) -> f64 {
        self.fill
    }

    /// The compartment's length, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The free surface's height (from the section's centre) over the rearmost and the
    /// foremost cell, m: `I / A + z`, the pressure head where a column is under the roof.
    pub fn end_surfaces(&self) -> (f64, f64) {
        let s = &self.section;
        let head = |a: f64| {
            if s.full(a) {
                s.h_roof + (a - s.a_roof) / s.slot
            } else {
                let (k, f) = s.interval(a);
                let (moment, z) = (lerp(&s.moments, k, f), lerp(&s.heights, k, f));
                if a > self.dry { moment / a + z } else { z }
            }
        };
        (head(self.a[0]), head(self.a[self.a.len() - 1]))
    }

    #[inline(always)]
    fn sums(&self) -> Sums {
        let n = self.a.len();
        let (a, q, x) = (&self.a[..n], &self.q[..n], &self.x[..n]);
        // The centroids' heights of the current areas (`update_depths` leaves them).
        let z = &self.work.z[..n];
        let mut s = Sums::default();
        for i in 0..n {
            let (a, q, x, z) = (a[i], q[i], x[i], z[i]);
            s.momentum += q;
            s.q_z += q * z;
            s.x_a_z += x * a * z;
            s.x_a += x * a;
            s.a_z += a * z;
        }
        let dx = self.dx;
        s.momentum *= dx;
        s.q_z *= dx;
        s.x_a_z *= dx;
        s.x_a *= dx;
        s.a_z *= dx;
        s
    }

    /// Each cell's hydraulic depth, the dispersion's (negative where a column touches the
    /// roof or is dry: no correction there) and its centroid's height (for the loads' sums),
    /// from the current areas.
    #[inline(always)]
    fn update_depths(&mut self) {
        let n = self.a.len();
        let (section, dry) = (&self.section, self.dry);
        let a = &self.a[..n];
        section.columns(a, Some(&mut self.depth), None, Some(&mut self.work.z));
        let (depth, wet) = (&self.depth[..n], &mut self.work.wet_depth[..n]);
        for i in 0..n {
            wet[i] = if section.full(a[i]) || a[i] <= dry {
                -1.0
            } else {
                depth[i]
            };
        }
    }

    /// The largest wave speed of the cells, m/s.
    #[inline(always)]
    fn speed(&mut self, g_n: f64) -> f64 {
        let n = self.a.len();
        let (a, q, depth) = (&self.a[..n], &self.q[..n], &self.depth[..n]);
        let speed = &mut self.work.speed[..n];
        for i in 0..n {
            let s = (q[i] / a[i]).abs() + (g_n * depth[i]).sqrt();
            speed[i] = if a[i] <= self.dry { 0.0 } else { s };
        }
        largest(speed)
    }

    /// One hyperbolic sub-step of length `h` (MUSCL-Hancock, HLL), then the dispersive
    /// correction. Returns the body force's impulse `sum b A dx` over the sub-step and the
    /// largest wave speed of its fluxes. The state before it is left in the work's `a_old`,
    /// `q_old`.
    #[inline(always)]
    fn sub_step(&mut self, h: f64, g_n: f64, b_x: f64, spin: f64) -> (f64, f64) {
        let n = self.a.len();
        let dx = self.dx;
        let half = 0.5 * h / dx;
        let (section, dry) = (&self.section, self.dry);
        let w = &mut self.work;
        let (a, q, x) = (&self.a[..n], &self.q[..n], &self.x[..n]);
        // Slopes with the walls' mirrored states as ghosts: the reconstructed states.
        {
            let (la, ra) = w.states.a.split_at_mut(n + 1);
            let (lq, rq) = w.states.q.split_at_mut(n + 1);
            let (la, ra, lq, rq) = (&mut la[..n], &mut ra[..n], &mut lq[..n], &mut rq[..n]);
            let reconstruct = |(a_m, a, a_p): (f64, f64, f64), (q_m, q, q_p): (f64, f64, f64)| {
                let da = minmod(a - a_m, a_p - a);
                let dq = minmod(q - q_m, q_p - q);
                (a - 0.5 * da, q - 0.5 * dq, a + 0.5 * da, q + 0.5 * dq)
            };
            (la[0], lq[0], ra[0], rq[0]) = reconstruct((a[0], a[0], a[1]), (-q[0], q[0], q[1]));
            let e = n - 1;
            (la[e], lq[e], ra[e], rq[e]) =
                reconstruct((a[e - 1], a[e], a[e]), (q[e - 1], q[e], -q[e]));
            let m = n - 2;
            let (am, ac, ap) = (&a[..m], &a[1..=m], &a[2..]);
            let (qm, qc, qp) = (&q[..m], &q[1..=m], &q[2..]);
            let (la, lq, ra, rq) = (
                &mut la[1..=m],
                &mut lq[1..=m],
                &mut ra[1..=m],
                &mut rq[1..=m],
            );
            for j in 0..m {
                (la[j], lq[j], ra[j], rq[j]) =
                    reconstruct((am[j], ac[j], ap[j]), (qm[j], qc[j], qp[j]));
            }
        }
        // The Hancock predictor (with the reconstructed states' physical fluxes); first
        // order in a cell that is or would go dry (its two faces' states are then the cell's
        // with the half step's source: the fluxes' difference is 0).
        section.columns(&w.states.a, None, Some(&mut w.states.moment), None);
        {
            let (la, ra) = w.states.a.split_at_mut(n + 1);
            let (lq, rq) = w.states.q.split_at_mut(n + 1);
            let (ml, mr) = w.states.moment.split_at(n + 1);
            let (la, ra, lq, rq, ml, mr) = (
                &mut la[..n],
                &mut ra[..n],
                &mut lq[..n],
                &mut rq[..n],
                &ml[..n],
                &mr[..n],
            );
            let flux_of = |a: f64, q: f64, moment: f64| -> [f64; 2] {
                let moment = g_n * moment;
                let v = q * (q / a);
                if a <= dry {
                    [0.0, moment]
                } else {
                    [q, v + moment]
                }
            };
            for i in 0..n {
                let [fl0, fl1] = flux_of(la[i], lq[i], ml[i]);
                let [fr0, fr1] = flux_of(ra[i], rq[i], mr[i]);
                let b = b_x + spin * x[i];
                let source = 0.5 * h * b * a[i];
                let ua = -half * (fr0 - fl0);
                let uq = -half * (fr1 - fl1) + source;
                let (l_a, l_q, r_a, r_q) = (la[i] + ua, lq[i] + uq, ra[i] + ua, rq[i] + uq);
                let first = l_a < 0.0 || r_a < 0.0 || a[i] <= dry;
                let q_first = q[i] + source;
                la[i] = if first { a[i] } else { l_a };
                lq[i] = if first { q_first } else { l_q };
                ra[i] = if first { a[i] } else { r_a };
                rq[i] = if first { q_first } else { r_q };
            }
        }
        // The rear wall's ghost: the first cell's left state, mirrored.
        (w.states.a[n], w.states.q[n]) = (w.states.a[0], -w.states.q[0]);
        // (Its physical flux is the mirrored one exactly: the signs of a quotient and a
        // product are their factors'.)
        w.states.physical(section, dry, g_n);
        // Fluxes; the walls' mass fluxes are exactly 0.
        let (mass, momentum, speed) = (
            &mut w.mass[..n + 1],
            &mut w.momentum[..n + 1],
            &mut w.speed[..n + 1],
        );
        {
            // A face's left state is the right face's of the cell before it (the ghost's at
            // the rear wall), its right state the left face's of the cell after it.
            let st = &w.states;
            let west = n..2 * n;
            let (la, lq) = (&st.a[west.clone()], &st.q[west.clone()]);
            let (lm, lf) = (&st.mass[west.clone()], &st.flux[west.clone()]);
            let (lu, lc) = (&st.u[west.clone()], &st.c[west]);
            let (ra, rq, rm, rf) = (&st.a[..n], &st.q[..n], &st.mass[..n], &st.flux[..n]);
            let (ru, rc) = (&st.u[..n], &st.c[..n]);
            let (mass, momentum, speed) = (&mut mass[..n], &mut momentum[..n], &mut speed[..n]);
            for j in 0..n {
                let left = Side {
                    a: la[j],
                    q: lq[j],
                    mass: lm[j],
                    flux: lf[j],
                    u: lu[j],
                    c: lc[j],
                    dry: la[j] <= dry,
                };
                let right = Side {
                    a: ra[j],
                    q: rq[j],
                    mass: rm[j],
                    flux: rf[j],
                    u: ru[j],
                    c: rc[j],
                    dry: ra[j] <= dry,
                };
                let (f, s) = hll(left, right);
                (mass[j], momentum[j], speed[j]) = (f[0], f[1], s);
            }
        }
        mass[0] = 0.0;
        let last = w.states.get(2 * n, dry);
        let (f, s) = hll(last, last.mirror());
        (mass[n], momentum[n], speed[n]) = (0.0, f[1], s);
        let fastest = largest(speed);
        {
            let (a_new, q_old) = (&mut w.a_old[..n], &mut w.q_old[..n]);
            let (q, source) = (&mut self.q[..n], &mut w.source[..n]);
            for i in 0..n {
                let a_old = a[i];
                let a_next = a_old - h / dx * (mass[i + 1] - mass[i]);
                let b = b_x + spin * x[i];
                source[i] = h * b * 0.5 * (a_old + a_next);
                q_old[i] = q[i];
                q[i] += -h / dx * (momentum[i + 1] - momentum[i]) + source[i];
                a_new[i] = a_next;
            }
        }
        let impulse = w.source[..n].iter().fold(0.0, |s, &x| s + x) * dx;
        std::mem::swap(&mut self.a, &mut self.work.a_old);
        self.update_depths();
        if self.dispersion > 0.0 {
            self.disperse();
        } else {
            for (q, &a) in self.q.iter_mut().zip(&self.a) {
                if a <= dry {
                    *q = 0.0;
                }
            }
        }
        (impulse, fastest)
    }

    /// Peregrine's correction of the flux's increment: `(1 - d/dx beta h^2 d/dx) dQ = dQ_sw`,
    /// none across a face next to a full column, `dQ = 0` on the end walls (Thomas'
    /// algorithm; the matrix is diagonally dominant). A dry column's flux is then 0.
    #[inline(always)]
    fn disperse(&mut self) {
        let n = self.a.len();
        let inv_dx2 = 1.0 / (self.dx * self.dx);
        let beta = self.dispersion;
        let w = &mut self.work;
        let depth = &w.wet_depth[..n];
        let (a, q, q_old) = (&self.a[..n], &mut self.q[..n], &w.q_old[..n]);
        // The couplings across the faces (`coupling[i]` west of cell `i`), the walls' at the
        // ends; none next to a column that touches the roof or is dry (negative depth).
        let coupling = &mut w.coupling[..n + 1];
        let wall = |h: f64| -> f64 {
            if h < 0.0 {
                0.0
            } else {
                2.0 * beta * h * h * inv_dx2
            }
        };
        coupling[0] = wall(depth[0]);
        coupling[n] = wall(depth[n - 1]);
        for ((k, &hi), &hj) in coupling[1..n]
            .iter_mut()
            .zip(&depth[..n - 1])
            .zip(&depth[1..])
        {
            // The depths' product: the coupling vanishes toward a drying column, whose thin
            // flux an average depth would drive.
            let h2 = hi * hj;
            *k = if hi < 0.0 || hj < 0.0 {
                0.0
            } else {
                beta * h2 * inv_dx2
            };
        }
        // Rows: -k_w dQ_{i-1} + (1 + k_w + k_e) dQ_i - k_e dQ_{i+1} = rhs_i; the walls' k
        // only on the diagonal. The sweep's arrays start as the upper diagonal and the rhs.
        let (diag, west) = (&mut w.diag[..n], &mut w.west[..n]);
        let (sweep_c, sweep_d) = (&mut w.sweep_c[..n], &mut w.sweep_d[..n]);
        for i in 0..n {
            diag[i] = 1.0 + coupling[i] + coupling[i + 1];
            west[i] = coupling[i];
            sweep_c[i] = -coupling[i + 1];
            sweep_d[i] = q[i] - q_old[i];
        }
        (west[0], sweep_c[n - 1]) = (0.0, 0.0);
        // Forward elimination.
        let mut prev_upper = 0.0;
        let mut prev_rhs = 0.0;
        for i in 0..n {
            let m = diag[i] - (-west[i]) * prev_upper;
            let c = sweep_c[i] / m;
            let d = (sweep_d[i] - (-west[i]) * prev_rhs) / m;
            sweep_c[i] = c;
            sweep_d[i] = d;
            prev_upper = c;
            prev_rhs = d;
        }
        let mut next = 0.0;
        for i in (0..n).rev() {
            let dq = sweep_d[i] - sweep_c[i] * next;
            q[i] = if a[i] <= self.dry { 0.0 } else { q_old[i] + dq };
            next = dq;
        }
    }

    /// Advances the liquid by `dt` under `inputs` (held over the step): one or more equal
    /// sub-steps, as many as the Courant number needs (the slot's fast waves only where a
    /// column is full).
    pub fn step(&mut self, inputs: PitchInputs, dt: f64) {
        // Compiled for the CPU's widest vector unit: the same operations in the same order.
        self.unit.run(
            #[inline(always)]
            || self.step_here(inputs, dt),
        )
    }

    #[inline(always)]
    fn step_here(&mut self, inputs: PitchInputs, dt: f64) {
        let (g_n, b_x) = (inputs.g_n(), inputs.b_x());
        let spin = inputs.pitch_rate * inputs.pitch_rate;
        // The speeds at the step's start (`COURANT` leaves room for their growth).
        let speed = self.speed(g_n);
        let mut subs = ((speed * dt / (COURANT * self.dx)).ceil() as usize).max(1);
        // A column that reaches the roof inside the step can raise the speeds past the
        // estimate (the slot's waves): a step whose fluxes' waves ran past the stable limit
        // is undone and taken again in twice the sub-steps.
        let impulse = loop {
            let h = dt / subs as f64;
            // A single sub-step leaves the state before it in the work arrays; several
            // need it kept.
            if subs > 1 {
                self.saved_a.copy_from_slice(&self.a);
                self.saved_q.copy_from_slice(&self.q);
            }
            let mut impulse = 0.0;
            let mut stable = true;
            for _ in 0..subs {
                let (i, fastest) = self.sub_step(h, g_n, b_x, spin);
                impulse += i;
                if fastest * h > STABLE * self.dx {
                    stable = false;
                    break;
                }
            }
            if stable || subs >= MAX_SUBSTEPS {
                break impulse;
            }
            if subs > 1 {
                self.a.copy_from_slice(&self.saved_a);
                self.q.copy_from_slice(&self.saved_q);
            } else {
                std::mem::swap(&mut self.a, &mut self.work.a_old);
                self.q.copy_from_slice(&self.work.q_old);
            }
            self.update_depths();
            subs *= 2;
        };
        let record = Record {
            sums: self.sums(),
            dt,
            impulse,
            g_n,
            b_x,
        };
        self.history = [self.history[1], self.history[2], record];
    }

    /// The loads on the tank at the end of the step before the last one (the balances'
    /// rates are central differences, so they lag the state by a step), about the
    /// compartment's centre, and the liquid's centroid then.
    pub fn loads(&self) -> Loads {
        let [r0, r1, r2] = &self.history;
        let rho = self.density;
        let m = self.mass();
        let v = self.volume;
        // fx: the body force's impulse less the momentum's change, over each of the two
        // steps around the time, averaged.
        let fx_of = |r: &Record, before: &Record| {
            rho * (r.impulse - (r.sums.momentum - before.sums.momentum)) / r.dt
        };
        let fx = 0.5 * (fx_of(r1, r0) + fx_of(r2, r1));
        let (h1, h2) = (r1.dt, r2.dt);
        // Second derivative on a possibly uneven grid of the three samples.
        let second = |f0: f64, f1: f64, f2: f64| {
            2.0 * (h1 * f2 - (h1 + h2) * f1 + h2 * f0) / (h1 * h2 * (h1 + h2))
        };
        let first = |f0: f64, f2: f64| (f2 - f0) / (h1 + h2);
        let (s0, s1, s2) = (&r0.sums, &r1.sums, &r2.sums);
        let g_n = 0.5 * (r1.g_n + r2.g_n);
        let b_x = 0.5 * (r1.b_x + r2.b_x);
        let czz = second(s0.a_z, s1.a_z, s2.a_z) / v;
        let fz = -m * g_n - m * czz;
        // Angular momentum L_y / rho = 2 sum Q z dx - d/dt sum x A z dx.
        let dl = 2.0 * first(s0.q_z, s2.q_z) - second(s0.x_a_z, s1.x_a_z, s2.x_a_z);
        let my = rho * (s1.a_z * b_x + s1.x_a * g_n) - rho * dl;
        Loads {
            force: [fx, 0.0, fz],
            moment: [0.0, my],
            centroid: [s1.x_a / v, 0.0, s1.a_z / v],
        }
    }
}
