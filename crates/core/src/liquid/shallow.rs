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

use super::motion::Motion;
use super::{Loads, ResponseRow};
use crate::error::ParamError;
use crate::geometry::{SectionShape, segment_centroid, segment_chord, segment_offset};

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

/// The largest Courant number of a sub-step (MUSCL-Hancock with HLL keeps the areas
/// non-negative below 0.5).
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
        self.gravity * self.pitch.cos()
    }

    /// The body force per unit mass along the floor at the compartment's centre, toward the
    /// front: `a_x + g sin(pitch)`.
    pub fn b_x(&self) -> f64 {
        self.a_x + self.gravity * self.pitch.sin()
    }
}

/// The section's hydraulics below the slot, tabulated in the wetted area, and the slot.
#[derive(Debug, Clone, PartialEq)]
struct Section {
    /// Area where the slot begins (the roof of a box).
    a_roof: f64,
    /// Height of the surface there, from the section's centre.
    h_roof: f64,
    /// `I` and the centroid's height there.
    i_roof: f64,
    z_roof: f64,
    /// The slot's width.
    slot: f64,
    inv_da: f64,
    /// Per area `k a_roof / TABLE`: `[hydraulic depth A / T, I, centroid height]`.
    rows: Vec<[f64; 3]>,
}

/// A column's hydraulics.
#[derive(Debug, Clone, Copy)]
struct Column {
    /// `A / T`, m.
    depth: f64,
    /// `I(A)`, m^3.
    moment: f64,
}

impl Section {
    fn new(shape: SectionShape, slot: f64) -> Self {
        let (width, height) = shape.size();
        let slot_width = slot * width;
        let (a_roof, h_roof, rows): (f64, f64, Vec<[f64; 3]>) = match shape {
            SectionShape::Rectangle { width, height } => {
                let a_roof = width * height;
                let rows = (0..=TABLE)
                    .map(|k| {
                        let a = a_roof * k as f64 / TABLE as f64;
                        let h = a / width;
                        [h, 0.5 * width * h * h, -0.5 * height + 0.5 * h]
                    })
                    .collect();
                (a_roof, 0.5 * height, rows)
            }
            SectionShape::Circle { .. } | SectionShape::Ellipse { .. } => {
                // A circle of radius R = H/2 stretched by W/H across.
                let r = 0.5 * height;
                let stretch = width / height;
                let circle = std::f64::consts::PI * r * r;
                // The slot begins where the chord is the slot's width.
                let p_roof = r * (1.0 - slot * slot).sqrt();
                let a_roof = stretch * crate::geometry::segment_area(r, p_roof);
                let rows = (0..=TABLE)
                    .map(|k| {
                        let a = a_roof * k as f64 / TABLE as f64;
                        let p = if k == TABLE {
                            p_roof
                        } else {
                            segment_offset(r, a / (stretch * circle))
                        };
                        let t = stretch * segment_chord(r, p);
                        let z = segment_centroid(r, p);
                        let depth = if k == 0 { 0.0 } else { a / t };
                        [depth, a * (p - z), z]
                    })
                    .collect();
                (a_roof, p_roof, rows)
            }
        };
        let (i_roof, z_roof) = (rows[TABLE][1], rows[TABLE][2]);
        Self {
            a_roof,
            h_roof,
            i_roof,
            z_roof,
            slot: slot_width,
            inv_da: TABLE as f64 / a_roof,
            rows,
        }
    }

    /// Whether a column of area `a` touches the roof (rises in the slot).
    fn full(&self, a: f64) -> bool {
        a > self.a_roof
    }

    #[inline]
    fn column(&self, a: f64) -> Column {
        if a > self.a_roof {
            let e = (a - self.a_roof) / self.slot;
            Column {
                depth: a / self.slot,
                moment: self.i_roof + self.a_roof * e + 0.5 * self.slot * e * e,
            }
        } else {
            let x = a.max(0.0) * self.inv_da;
            let k = (x as usize).min(TABLE - 1);
            let f = x - k as f64;
            let (r0, r1) = (&self.rows[k], &self.rows[k + 1]);
            Column {
                depth: r0[0] + f * (r1[0] - r0[0]),
                moment: r0[1] + f * (r1[1] - r0[1]),
            }
        }
    }

    /// The height of the wetted area's centroid from the section's centre; the slot's area
    /// counts at the roof (it stands for liquid pressed against it).
    fn centroid(&self, a: f64) -> f64 {
        if a > self.a_roof {
            (self.a_roof * self.z_roof + (a - self.a_roof) * self.h_roof) / a
        } else {
            let x = a.max(0.0) * self.inv_da;
            let k = (x as usize).min(TABLE - 1);
            let f = x - k as f64;
            let (r0, r1) = (&self.rows[k], &self.rows[k + 1]);
            r0[2] + f * (r1[2] - r0[2])
        }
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
    section: Section,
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
    /// The state at the start of the step (to take it again in more sub-steps).
    saved_a: Vec<f64>,
    saved_q: Vec<f64>,
    /// The last three records (oldest first): the loads are those at the middle one's end.
    history: [Record; 3],
    // Work arrays.
    left: Vec<[f64; 2]>,
    right: Vec<[f64; 2]>,
    flux: Vec<[f64; 2]>,
    q_old: Vec<f64>,
    sweep_d: Vec<f64>,
    depth: Vec<f64>,
    sweep_c: Vec<f64>,
}

fn minmod(a: f64, b: f64) -> f64 {
    if a * b <= 0.0 {
        0.0
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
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
        let section = Section::new(shape, slot);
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
            saved_a: vec![0.0; cells],
            saved_q: vec![0.0; cells],
            history: [Record::default(); 3],
            left: vec![[0.0; 2]; cells],
            right: vec![[0.0; 2]; cells],
            flux: vec![[0.0; 2]; cells + 1],
            q_old: vec![0.0; cells],
            sweep_d: vec![0.0; cells],
            depth: vec![0.0; cells],
            sweep_c: vec![0.0; cells],
        };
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

    fn sums(&self) -> Sums {
        let mut s = Sums::default();
        for i in 0..self.a.len() {
            let (a, q, x) = (self.a[i], self.q[i], self.x[i]);
            let z = self.section.centroid(a);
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

    /// The physical flux of a state and its velocity and wave speed.
    #[inline]
    fn physical(&self, (a, q): (f64, f64), g_n: f64) -> ([f64; 2], f64, f64) {
        let col = self.section.column(a);
        if a <= self.dry {
            return ([0.0, g_n * col.moment], 0.0, 0.0);
        }
        let u = q / a;
        ([q, q * u + g_n * col.moment], u, (g_n * col.depth).sqrt())
    }

    /// The physical flux of a state alone (the predictor's).
    #[inline]
    fn flux_of(&self, (a, q): (f64, f64), g_n: f64) -> [f64; 2] {
        let moment = self.section.column(a).moment;
        if a <= self.dry {
            [0.0, g_n * moment]
        } else {
            [q, q * (q / a) + g_n * moment]
        }
    }

    /// The HLL flux between a left and a right state.
    #[inline]
    fn hll(&self, l: (f64, f64), r: (f64, f64), g_n: f64, fastest: &mut f64) -> [f64; 2] {
        let (fl, ul, cl) = self.physical(l, g_n);
        let (fr, ur, cr) = self.physical(r, g_n);
        let (l_dry, r_dry) = (l.0 <= self.dry, r.0 <= self.dry);
        if l_dry && r_dry {
            return [0.0, 0.5 * (fl[1] + fr[1])];
        }
        let sl = if l_dry {
            ur - 2.0 * cr
        } else {
            (ul - cl).min(ur - cr)
        };
        let sr = if r_dry {
            ul + 2.0 * cl
        } else {
            (ul + cl).max(ur + cr)
        };
        *fastest = fastest.max(sr).max(-sl);
        if sl >= 0.0 {
            fl
        } else if sr <= 0.0 {
            fr
        } else {
            let d = sr - sl;
            [
                (sr * fl[0] - sl * fr[0] + sl * sr * (r.0 - l.0)) / d,
                (sr * fl[1] - sl * fr[1] + sl * sr * (r.1 - l.1)) / d,
            ]
        }
    }

    /// The largest wave speed of the cells, m/s.
    fn speed(&self, g_n: f64) -> f64 {
        self.a
            .iter()
            .zip(&self.q)
            .map(|(&a, &q)| {
                if a <= self.dry {
                    0.0
                } else {
                    (q / a).abs() + (g_n * self.section.column(a).depth).sqrt()
                }
            })
            .fold(0.0, f64::max)
    }

    /// One hyperbolic sub-step of length `h` (MUSCL-Hancock, HLL), then the dispersive
    /// correction. Returns the body force's impulse `sum b A dx` over the sub-step and the
    /// largest wave speed of its fluxes.
    fn sub_step(&mut self, h: f64, g_n: f64, b_x: f64, spin: f64) -> (f64, f64) {
        let mut fastest = 0.0;
        let n = self.a.len();
        let dx = self.dx;
        let half = 0.5 * h / dx;
        // Slopes with the walls' mirrored states as ghosts, the Hancock predictor.
        for i in 0..n {
            let (a, q) = (self.a[i], self.q[i]);
            let (a_m, q_m) = if i == 0 {
                (a, -q)
            } else {
                (self.a[i - 1], self.q[i - 1])
            };
            let (a_p, q_p) = if i + 1 == n {
                (a, -q)
            } else {
                (self.a[i + 1], self.q[i + 1])
            };
            let mut da = minmod(a - a_m, a_p - a);
            let mut dq = minmod(q - q_m, q_p - q);
            let b = b_x + spin * self.x[i];
            let predict = |da: f64, dq: f64| {
                let l = (a - 0.5 * da, q - 0.5 * dq);
                let r = (a + 0.5 * da, q + 0.5 * dq);
                let fl = self.flux_of(l, g_n);
                let fr = self.flux_of(r, g_n);
                let ua = -half * (fr[0] - fl[0]);
                let uq = -half * (fr[1] - fl[1]) + 0.5 * h * b * a;
                ([l.0 + ua, l.1 + uq], [r.0 + ua, r.1 + uq])
            };
            let (mut l, mut r) = predict(da, dq);
            if l[0] < 0.0 || r[0] < 0.0 || a <= self.dry {
                // First order in a cell that would go dry.
                da = 0.0;
                dq = 0.0;
                (l, r) = predict(da, dq);
            }
            self.left[i] = l;
            self.right[i] = r;
        }
        // Fluxes; the walls' mass fluxes are exactly 0.
        let first = self.left[0];
        self.flux[0] = [
            0.0,
            self.hll(
                (first[0], -first[1]),
                (first[0], first[1]),
                g_n,
                &mut fastest,
            )[1],
        ];
        for i in 1..n {
            let (l, r) = (self.right[i - 1], self.left[i]);
            self.flux[i] = self.hll((l[0], l[1]), (r[0], r[1]), g_n, &mut fastest);
        }
        let last = self.right[n - 1];
        self.flux[n] = [
            0.0,
            self.hll((last[0], last[1]), (last[0], -last[1]), g_n, &mut fastest)[1],
        ];
        let mut impulse = 0.0;
        for i in 0..n {
            let a_old = self.a[i];
            let a_new = a_old - h / dx * (self.flux[i + 1][0] - self.flux[i][0]);
            let b = b_x + spin * self.x[i];
            let source = h * b * 0.5 * (a_old + a_new);
            impulse += source;
            self.q_old[i] = self.q[i];
            self.q[i] += -h / dx * (self.flux[i + 1][1] - self.flux[i][1]) + source;
            self.a[i] = a_new;
        }
        impulse *= dx;
        if self.dispersion > 0.0 {
            self.disperse();
        }
        for i in 0..n {
            if self.a[i] <= self.dry {
                self.q[i] = 0.0;
            }
        }
        (impulse, fastest)
    }

    /// Peregrine's correction of the flux's increment: `(1 - d/dx beta h^2 d/dx) dQ = dQ_sw`,
    /// none across a face next to a full column, `dQ = 0` on the end walls (Thomas'
    /// algorithm; the matrix is diagonally dominant).
    fn disperse(&mut self) {
        let n = self.a.len();
        let inv_dx2 = 1.0 / (self.dx * self.dx);
        let beta = self.dispersion;
        // Each column's depth once; negative where it touches the roof or is dry (no
        // correction there).
        for i in 0..n {
            let a = self.a[i];
            self.depth[i] = if self.section.full(a) || a <= self.dry {
                -1.0
            } else {
                self.section.column(a).depth
            };
        }
        let face = |s: &Self, i: usize, j: usize| -> f64 {
            let (hi, hj) = (s.depth[i], s.depth[j]);
            if hi < 0.0 || hj < 0.0 {
                0.0
            } else {
                // The depths' product: the coupling vanishes toward a drying column, whose
                // thin flux an average depth would drive.
                let h2 = hi * hj;
                beta * h2 * inv_dx2
            }
        };
        let wall = |s: &Self, i: usize| -> f64 {
            let h = s.depth[i];
            if h < 0.0 {
                0.0
            } else {
                2.0 * beta * h * h * inv_dx2
            }
        };
        // Rows: -k_w dQ_{i-1} + (1 + k_w + k_e) dQ_i - k_e dQ_{i+1} = rhs_i.
        let mut k_west = wall(self, 0);
        let mut prev_upper = 0.0;
        let mut prev_rhs = 0.0;
        for i in 0..n {
            let (k_east, east_wall) = if i + 1 == n {
                (wall(self, i), true)
            } else {
                (face(self, i, i + 1), false)
            };
            let west = if i == 0 { 0.0 } else { k_west };
            let diag = 1.0 + k_west + k_east;
            let upper = if east_wall { 0.0 } else { -k_east };
            let rhs = self.q[i] - self.q_old[i];
            // Forward elimination.
            let m = diag - (-west) * prev_upper;
            let c = upper / m;
            let d = (rhs - (-west) * prev_rhs) / m;
            self.sweep_c[i] = c;
            self.sweep_d[i] = d;
            prev_upper = c;
            prev_rhs = d;
            k_west = k_east;
        }
        let mut next = 0.0;
        for i in (0..n).rev() {
            let dq = self.sweep_d[i] - self.sweep_c[i] * next;
            self.q[i] = self.q_old[i] + dq;
            next = dq;
        }
    }

    /// Advances the liquid by `dt` under `inputs` (held over the step): one or more equal
    /// sub-steps, as many as the Courant number needs (the slot's fast waves only where a
    /// column is full).
    pub fn step(&mut self, inputs: PitchInputs, dt: f64) {
        let (g_n, b_x) = (inputs.g_n(), inputs.b_x());
        let spin = inputs.pitch_rate * inputs.pitch_rate;
        // The step's speeds, a tenth more for the step's own growth.
        let speed = 1.1 * self.speed(g_n);
        let mut subs = ((speed * dt / (COURANT * self.dx)).ceil() as usize).max(1);
        // A column that reaches the roof inside the step can raise the speeds past the
        // estimate (the slot's waves): a step whose fluxes' waves ran past the stable limit
        // is undone and taken again in twice the sub-steps.
        self.saved_a.copy_from_slice(&self.a);
        self.saved_q.copy_from_slice(&self.q);
        let impulse = loop {
            let h = dt / subs as f64;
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
            self.a.copy_from_slice(&self.saved_a);
            self.q.copy_from_slice(&self.saved_q);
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

    /// The response to `motion` (its `a_r` must be 0: the model is the pitch plane) of a tank
    /// that does not rotate, sampled every `dt`, in steps of at most [`STEP`] that end on
    /// every sample.
    pub fn respond(
        &self,
        motion: &Motion,
        gravity: f64,
        dt: f64,
    ) -> Result<Vec<ResponseRow>, ParamError> {
        let (_, a_r) = motion.largest_inputs();
        if a_r != 0.0 {
            return Err(ParamError::new(
                "a_r",
                a_r,
                "0: the shallow-water liquid is the pitch plane (use another model for a \
                 lateral motion)",
            ));
        }
        let mut liquid = self.clone();
        let inner = (dt / STEP).ceil().max(1.0) as usize;
        let h = dt / inner as f64;
        let samples = (motion.duration() / dt).round() as usize;
        let mut rows = Vec::with_capacity(samples + 1);
        let row = |t: f64, loads: Loads| ResponseRow {
            t,
            force: loads.force,
            loads,
        };
        // At rest before the motion.
        rows.push(row(0.0, liquid.loads()));
        let total = samples * inner;
        // One step past the end: the loads lag the state by a step.
        for k in 0..=total {
            let t = k as f64 * h;
            let (a_p, _) = motion.at((t + 0.5 * h).min(motion.duration()), true);
            liquid.step(PitchInputs::level(a_p, gravity), h);
            if k >= 1 && k % inner == 0 {
                rows.push(row(t, liquid.loads()));
            }
        }
        Ok(rows)
    }
}
