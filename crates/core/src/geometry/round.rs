//! Compartments of circular section, and elliptical ones mapped onto a circle.
//!
//! In units of the radius, a slice at `x` holds the segment below the line at distance
//! `p = P + k x` from the centre, `P = z0 cos(alpha)`, `k = tan(beta) cos(alpha)`. The volume
//! constraint fixes `P(k)`; the centroid is `(X(k), -N(k) sin(alpha), N(k) cos(alpha))` with
//! `N` its component along the line's normal. So the whole state is three functions of the
//! single variable `k`, whose derivatives come from implicit differentiation, and the chain
//! rule through `k(alpha, beta)` gives those in the angles.

use super::WallContacts;
use super::circle::{Cut, Moments, Stretch, unit_offset_for_fill};
use super::jet::Jet;
use std::f64::consts::PI;

/// Iterations after which the offset's solve gives up refining (never reached in the
/// tests: Halley's method with its bracket converges in a handful).
const MAX_ITERATIONS: usize = 80;

/// Halley's step below which the offset is taken as converged: the next error is of the
/// order of its cube. The final evaluation checks it and corrects by Newton if need be.
const HALLEY_TOLERANCE: f64 = 1e-6;

/// Newton's step below which the offset is exact to rounding.
const FINAL_TOLERANCE: f64 = 1e-13;

/// A compartment of radius 1 (lengths in units of the radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RoundCompartment {
    pub half_length: f64,
    pub fill: f64,
    /// The liquid's volume, `2 pi L fill`.
    pub volume: f64,
    /// `P` at rest: the offset of the segment holding the fill.
    pub rest_offset: f64,
}

/// `(value, d/dk, d2/dk2)` of the offset `P`, the centroid's `x` and its normal component `N`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct AlongK {
    offset: [f64; 3],
    x: [f64; 3],
    normal: [f64; 3],
}

impl RoundCompartment {
    pub fn new(half_length: f64, fill: f64) -> Self {
        Self {
            half_length,
            fill,
            volume: 2.0 * PI * half_length * fill,
            rest_offset: unit_offset_for_fill(fill),
        }
    }

    /// Volume below the plane `p = offset + k x`.
    pub fn volume_below(&self, offset: f64, k: f64) -> f64 {
        // Mirroring x leaves the volume unchanged.
        let k = k.abs();
        match Stretch::new(offset, k, self.half_length) {
            Stretch::Empty => 0.0,
            Stretch::Full => 2.0 * PI * self.half_length,
            Stretch::Cut(cut) => cut.volume(k, &cut.moments::<false>(k)),
        }
    }

    /// The offset `P` that holds the volume, for `k > 0`: Halley's method (the curvature
    /// `d2V/dP2` costs nothing) inside a bracket that falls back to bisection.
    fn solve_offset(&self, k: f64) -> f64 {
        let l = self.half_length;
        let h = k * l;
        // When the plane sweeps the whole section inside the compartment, V = pi (L + P/k).
        let sweep = h * (2.0 * self.fill - 1.0);
        if h >= 1.0 && sweep.abs() <= h - 1.0 {
            return sweep;
        }
        super::bracketed_halley(
            |p| match Stretch::new(p, k, l) {
                Stretch::Empty => (0.0, 0.0, 0.0),
                Stretch::Full => (2.0 * PI * l, 0.0, 0.0),
                Stretch::Cut(cut) => {
                    let m = cut.moments::<false>(k);
                    (cut.volume(k, &m), m.k[0], cut.volume_curvature())
                }
            },
            self.volume,
            (-1.0 - h, 1.0 + h),
            self.start(k),
            HALLEY_TOLERANCE,
            MAX_ITERATIONS,
        )
    }

    /// The offset for `k >= 0`, checked (and if need be refined by Newton steps) to rounding
    /// by the evaluation whose moments the final state reuses; its stretch and moments.
    fn refined_offset<const SECOND: bool>(&self, k: f64) -> (f64, Stretch, Moments) {
        let l = self.half_length;
        let mut p = if k == 0.0 {
            self.rest_offset
        } else {
            self.solve_offset(k)
        };
        for _ in 0..4 {
            let stretch = Stretch::new(p, k, l);
            let Stretch::Cut(cut) = stretch else {
                return (p, stretch, Moments::default());
            };
            let m = cut.moments::<SECOND>(k);
            let step = (self.volume - cut.volume(k, &m)) / m.k[0];
            if k == 0.0 || !(step.abs() > FINAL_TOLERANCE * (1.0 + p.abs()) && step.is_finite()) {
                return (p, stretch, m);
            }
            p += step;
        }
        let stretch = Stretch::new(p, k, l);
        let m = match stretch {
            Stretch::Cut(cut) => cut.moments::<SECOND>(k),
            _ => Moments::default(),
        };
        (p, stretch, m)
    }

    /// A start for the offset's solve: the rest offset corrected by the second-order term of
    /// `V = l (A(P) + h^2/6 A''(P) + ...)` for a short sweep, the whole-sweep offset for a long
    /// one.
    fn start(&self, k: f64) -> f64 {
        let h = k * self.half_length;
        let rest = self.rest_offset;
        if h < 1.0 {
            let gap = (1.0 - rest) * (1.0 + rest);
            rest + h * h / 6.0 * rest / gap.max(h)
        } else {
            h * (2.0 * self.fill - 1.0)
        }
    }

    /// `P`, `X`, `N` and their `k`-derivatives (the latter when `SECOND`), and the walls.
    fn along_k<const SECOND: bool>(&self, k: f64) -> (AlongK, WallContacts) {
        let l = self.half_length;
        let kk = k.abs();
        let sign = if k < 0.0 { -1.0 } else { 1.0 };
        if self.fill == 0.0 {
            // The limit of a vanishing fill: the lowest point of the compartment under the
            // plane, at the front or rear end's bottom (the middle when the plane is level
            // along x).
            let end = if k == 0.0 { 0.0 } else { sign * l };
            let along = AlongK {
                offset: [-1.0 - kk * l, -end, 0.0],
                x: [end, 0.0, 0.0],
                normal: [-1.0, 0.0, 0.0],
            };
            let walls = WallContacts {
                dry_bottom: true,
                ..WallContacts::default()
            };
            return (along, walls);
        }
        let (offset, stretch, moments) = self.refined_offset::<SECOND>(kk);
        let front = offset + k * l;
        let rear = offset - k * l;
        let walls = WallContacts {
            shell: front.max(rear) > -1.0 && front.min(rear) < 1.0,
            front_end: front.abs() < 1.0,
            rear_end: rear.abs() < 1.0,
            roof: front.max(rear) > 1.0,
            dry_bottom: front.min(rear) < -1.0,
        };
        let Stretch::Cut(cut) = stretch else {
            // Only a fill within rounding of 0 or 1 can leave no slice cut.
            let x = if offset > 0.0 { 0.0 } else { sign * l };
            let along = AlongK {
                offset: [offset, 0.0, 0.0],
                x: [x, 0.0, 0.0],
                normal: [if offset > 0.0 { 0.0 } else { -1.0 }, 0.0, 0.0],
            };
            return (along, walls);
        };
        let along = self.along_cut::<SECOND>(&cut, &moments, offset, kk);
        // P and N are even in k, X odd.
        let along = AlongK {
            offset: [along.offset[0], sign * along.offset[1], along.offset[2]],
            x: [sign * along.x[0], along.x[1], sign * along.x[2]],
            normal: [along.normal[0], sign * along.normal[1], along.normal[2]],
        };
        (along, walls)
    }

    /// Implicit differentiation of `V(P~, k) = volume` in the frame of the cut's centre
    /// (`P~ = P + k x_c`, `xi = x - x_c`), where the moments that appear are central ones.
    fn along_cut<const SECOND: bool>(&self, cut: &Cut, m: &Moments, offset: f64, k: f64) -> AlongK {
        let vt = self.volume;
        let (a, b) = (&cut.a, &cut.b);
        let [k0, k1, k2] = m.k;
        // int xi A dx and int m dx, by parts.
        let x_moment = 0.5 * PI * cut.full * (cut.full + 2.0 * cut.half)
            + 0.5 * cut.half * cut.half * (b.area - a.area)
            - 0.5 * k * k2;
        let q0 = cut.p_c * k0 + k * k1; // int p w dx
        let q1 = cut.p_c * k1 + k * k2; // int xi p w dx
        let normal_moment = cut.half * (a.moment() + b.moment()) - k * q1;
        let mut along = AlongK {
            offset: [offset, 0.0, 0.0],
            x: [cut.x_c + x_moment / vt, 0.0, 0.0],
            normal: [normal_moment / vt, 0.0, 0.0],
        };
        if SECOND {
            let [g0, g1, g2, g3] = m.g;
            let p1 = -k1 / k0;
            let p2 = -(g2 + 2.0 * g1 * p1 + g0 * p1 * p1) / k0;
            along.offset[1] = p1 - cut.x_c;
            along.offset[2] = p2;
            along.x[1] = (k2 + k1 * p1) / vt;
            along.x[2] = (g1 * p1 * p1 + 2.0 * g2 * p1 + g3 + k1 * p2) / vt;
            // Second partials of int m dx: int xi^i (p w)' dx with (p w)' = w + p w'.
            let n_pp = k0 + cut.p_c * g0 + k * g1;
            let n_pk = k1 + cut.p_c * g1 + k * g2;
            let n_kk = k2 + cut.p_c * g2 + k * g3;
            along.normal[1] = (q0 * p1 + q1) / vt;
            along.normal[2] = (n_pp * p1 * p1 + 2.0 * n_pk * p1 + n_kk + q0 * p2) / vt;
        }
        along
    }

    /// `z0` and the centroid (unit circle), `tan_alpha` the tilt of the free surface's
    /// section line, and the walls.
    pub fn state(&self, tan_alpha: f64, tan_beta: f64) -> (f64, [f64; 3], WallContacts) {
        let cos = 1.0 / tan_alpha.mul_add(tan_alpha, 1.0).sqrt();
        let (along, walls) = self.along_k::<false>(tan_beta * cos);
        let n = along.normal[0];
        (
            along.offset[0] / cos,
            [along.x[0], -tan_alpha * cos * n, cos * n],
            walls,
        )
    }

    /// `[z0, c_x, c_y, c_z]` as jets in the angles, from jets of `tan(alpha)`, `tan(beta)`.
    pub fn jet(&self, tan_alpha: Jet, tan_beta: Jet) -> ([Jet; 4], WallContacts) {
        let t = tan_alpha.v;
        let cos = 1.0 / t.mul_add(t, 1.0).sqrt();
        let c2 = cos * cos;
        let c3 = c2 * cos;
        let c5 = c3 * c2;
        let cos_jet = tan_alpha.map(cos, -t * c3, c5 * (2.0 * t * t - 1.0));
        let sec_jet = tan_alpha.map(1.0 / cos, t * cos, c3);
        let sin_jet = tan_alpha.map(t * cos, c3, -3.0 * t * c5);
        let k = tan_beta.mul(cos_jet);
        let (along, walls) = self.along_k::<true>(k.v);
        let of_k = |f: [f64; 3]| k.map(f[0], f[1], f[2]);
        let normal = of_k(along.normal);
        (
            [
                of_k(along.offset).mul(sec_jet),
                of_k(along.x),
                sin_jet.mul(normal).scale(-1.0),
                cos_jet.mul(normal),
            ],
            walls,
        )
    }
}
