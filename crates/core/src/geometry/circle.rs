//! Circular sections (elliptical ones are circles scaled in `y`): the circular segment and
//! the integrals along the compartment of the segments a tilted plane cuts.
//!
//! Everything here is in units of the radius (`R = 1`). A slice at `x` holds the segment
//! below the line at signed distance `p(x) = P + k x` from the centre (`P = z0 cos(alpha)`,
//! `k = tan(beta) cos(alpha)`), so volume and centroid depend on `(P, k)` alone and the
//! centroid's section part lies along the line's normal. With `w(p) = 2 sqrt(1 - p^2)` the
//! chord, `A' = w` and the segment's normal moment `m = -(2/3)(1 - p^2)^{3/2}` has `m' = p w`,
//! so every quantity and derivative reduces to the moments `int xi^i w dx` (`i <= 2`) and
//! `int xi^i w' dx` (`i <= 3`) over the stretch where the plane cuts the circle, `xi`
//! measured from that stretch's centre (so that a short stretch far from `x = 0` loses
//! nothing to cancellation). Those moments come from closed-form antiderivatives when the
//! stretch spans a good part of the circle (`h >= CLOSED_FORM_MIN_HALF_RANGE` in `p`), and
//! from Gauss–Legendre quadrature in a variable where the integrand is analytic otherwise
//! (there the antiderivative differences would cancel as `h -> 0`, i.e. `beta -> 0`).

use std::f64::consts::{FRAC_PI_2, PI};

/// Gauss–Legendre nodes and weights on `[-1, 1]` (12 points, the positive half).
const GAUSS_LEGENDRE: [(f64, f64); 6] = [
    (0.981_560_634_246_719_3, 0.047_175_336_386_511_83),
    (0.904_117_256_370_474_9, 0.106_939_325_995_318_43),
    (0.769_902_674_194_304_7, 0.160_078_328_543_346_23),
    (0.587_317_954_286_617_4, 0.203_167_426_723_065_92),
    (0.367_831_498_998_180_2, 0.233_492_536_538_354_8),
    (0.125_233_408_511_468_9, 0.249_147_045_813_402_8),
];

/// Half-range of `p` from which the moments use the closed forms. Below it they use
/// quadrature: the closed forms lose about `(1 / h)^4` ulps (1e-13 relative here), and the
/// quadrature's integrands stay analytic on Bernstein ellipses of parameter at least 4.08
/// (near a pole, `t <= sqrt(4 h)`, singularity at `sqrt(2)`) or 5.8 (interior), where the
/// 12-point rule's error is below 3e-15.
const CLOSED_FORM_MIN_HALF_RANGE: f64 = 0.2;

/// `phi - sin(phi)` for `phi` in `[0, 2 pi]`, given `sin(phi)`; by its Taylor series below
/// `phi = 1`, where the difference would cancel.
fn angle_minus_sine(phi: f64, sin_phi: f64) -> f64 {
    if phi < 1.0 {
        // 1/(2n+3)! for n = 0..8: the first omitted term is below 1e-17 relative.
        const C: [f64; 9] = [
            1.0 / 6.0,
            1.0 / 120.0,
            1.0 / 5_040.0,
            1.0 / 362_880.0,
            1.0 / 39_916_800.0,
            1.0 / 6_227_020_800.0,
            1.0 / 1_307_674_368_000.0,
            1.0 / 355_687_428_096_000.0,
            1.0 / 121_645_100_408_832_000.0,
        ];
        let p2 = phi * phi;
        let mut acc = 0.0;
        for c in C.iter().rev() {
            acc = c - p2 * acc;
        }
        phi * p2 * acc
    } else {
        phi - sin_phi
    }
}

/// The chord of the unit circle at signed distance `p` from the centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Chord {
    /// Offset, clamped to `[-1, 1]`.
    pub p: f64,
    /// Half chord `sqrt(1 - p^2)`.
    pub s: f64,
    /// `asin(p)`.
    pub asin: f64,
    /// Area below the chord.
    pub area: f64,
}

impl Chord {
    pub fn at(p: f64) -> Self {
        if p <= -1.0 {
            return Self {
                p: -1.0,
                s: 0.0,
                asin: -FRAC_PI_2,
                area: 0.0,
            };
        }
        if p >= 1.0 {
            return Self {
                p: 1.0,
                s: 0.0,
                asin: FRAC_PI_2,
                area: PI,
            };
        }
        let s = ((1.0 - p) * (1.0 + p)).sqrt();
        let c = p.abs();
        // Half-angle of the smaller segment, atan2(s, c), small and accurate near the top
        // and bottom (atan of the smaller ratio is half the cost of atan2).
        let theta = if s <= c {
            (s / c).atan()
        } else {
            FRAC_PI_2 - (c / s).atan()
        };
        let smaller = 0.5 * angle_minus_sine(2.0 * theta, 2.0 * s * c);
        if p <= 0.0 {
            Self {
                p,
                s,
                asin: theta - FRAC_PI_2,
                area: smaller,
            }
        } else {
            Self {
                p,
                s,
                asin: FRAC_PI_2 - theta,
                area: PI - smaller,
            }
        }
    }

    /// Normal first moment of the segment below: `-(2/3) s^3`.
    pub fn moment(&self) -> f64 {
        -2.0 / 3.0 * self.s * self.s * self.s
    }
}

/// Offset of the chord below which the unit circle holds `fill` of its area (`fill` in
/// `[0, 1]`): solves `psi - sin(psi) = 2 pi min(fill, 1 - fill)` for the smaller segment's
/// central angle by safeguarded Newton iteration.
pub(super) fn unit_offset_for_fill(fill: f64) -> f64 {
    let smaller = fill.min(1.0 - fill);
    if smaller <= 0.0 {
        return if fill < 0.5 { -1.0 } else { 1.0 };
    }
    let target = 2.0 * PI * smaller;
    // psi - sin(psi) < psi^3 / 6: the cube root starts below the root, Newton then
    // approaches it from above on this convex function.
    let (mut lo, mut hi) = (0.0_f64, PI);
    let mut psi = (6.0 * target).cbrt().min(PI);
    for _ in 0..100 {
        let half = 0.5 * psi;
        let g = angle_minus_sine(psi, psi.sin()) - target;
        if g > 0.0 {
            hi = psi;
        } else {
            lo = psi;
        }
        let slope = 2.0 * half.sin().powi(2); // 1 - cos(psi), without cancellation
        let step = -g / slope;
        // Converged (tested before the bracket: a step below an ulp would not move psi).
        if step.abs() <= 1e-15 * psi {
            psi += step;
            break;
        }
        psi = if psi + step > lo && psi + step < hi {
            psi + step
        } else {
            0.5 * (lo + hi)
        };
    }
    let offset = (0.5 * psi).cos();
    if fill < 0.5 { -offset } else { offset }
}

/// The stretch `x_a <= x <= x_b` of the compartment where the plane cuts the circle, for
/// `k >= 0` (`p` grows with `x`); slices beyond `x_b` are full, before `x_a` empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Cut {
    /// The chords at `x_a` and `x_b` (the bottom or top point where the stretch is clipped).
    pub a: Chord,
    pub b: Chord,
    /// Centre and half-range of `p` over the stretch.
    pub p_c: f64,
    pub h: f64,
    /// Centre and half-length of the stretch in `x`.
    pub x_c: f64,
    pub half: f64,
    /// Length of the full stretch `x_b <= x <= L`.
    pub full: f64,
}

/// Where the plane `p = P + k x` (`k >= 0`) meets the circle over `|x| <= L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stretch {
    /// Every slice empty.
    Empty,
    /// Every slice full.
    Full,
    /// Some slices cut.
    Cut(Cut),
}

impl Stretch {
    pub fn new(offset: f64, k: f64, half_length: f64) -> Self {
        let (big_p, l) = (offset, half_length);
        let rear = big_p - k * l;
        let front = big_p + k * l;
        if front <= -1.0 {
            return Self::Empty;
        }
        if rear >= 1.0 {
            return Self::Full;
        }
        let clip_rear = rear < -1.0;
        let clip_front = front > 1.0;
        // Half-ranges from the unclipped ends' p, not from x differences, to keep the
        // digits of a short stretch.
        let (p_c, h, x_c, half) = match (clip_rear, clip_front) {
            (false, false) => (big_p, k * l, 0.0, l),
            (true, true) => (0.0, 1.0, -big_p / k, 1.0 / k),
            (false, true) => {
                let h = 0.5 * (1.0 - rear);
                (0.5 * (1.0 + rear), h, -l + h / k, h / k)
            }
            (true, false) => {
                let h = 0.5 * (front + 1.0);
                (0.5 * (front - 1.0), h, l - h / k, h / k)
            }
        };
        Self::Cut(Cut {
            a: Chord::at(if clip_rear { -1.0 } else { rear }),
            b: Chord::at(if clip_front { 1.0 } else { front }),
            p_c,
            h,
            x_c,
            half,
            full: if clip_front { (front - 1.0) / k } else { 0.0 },
        })
    }
}

/// `K[i] = int xi^i w dx` and, when asked for, `G[i] = int xi^i w' dx` over a cut
/// (`xi = x - x_c`, `w = dA/dp` the chord length).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Moments {
    pub k: [f64; 3],
    pub g: [f64; 4],
}

impl Cut {
    /// Volume below the plane (over the whole compartment), for `k >= 0`.
    pub fn volume(&self, k: f64, m: &Moments) -> f64 {
        PI * self.full + self.half * (self.a.area + self.b.area) - k * m.k[1]
    }

    /// `d2V/dP2 = int w' dx = (w_b - w_a) / k`, in a form that does not cancel as `k -> 0`.
    pub fn volume_curvature(&self) -> f64 {
        let sum = self.a.s + self.b.s;
        if sum > 0.0 {
            -8.0 * self.half * self.p_c / sum
        } else {
            0.0
        }
    }

    pub fn moments<const SECOND: bool>(&self, k: f64) -> Moments {
        if self.h >= CLOSED_FORM_MIN_HALF_RANGE {
            self.closed_form_moments::<SECOND>(k)
        } else if 1.0 - self.p_c.abs() >= 3.0 * self.h {
            self.interior_moments::<SECOND>()
        } else {
            self.near_pole_moments::<SECOND>(k)
        }
    }

    /// From the antiderivatives of `p^j w`: `p s + asin p`, `-(2/3) s^3`,
    /// `(p (2p^2 - 1) s + asin p) / 4`.
    fn closed_form_moments<const SECOND: bool>(&self, k: f64) -> Moments {
        let (a, b) = (&self.a, &self.b);
        let w0 = |c: &Chord| c.p * c.s + c.asin;
        let w1 = |c: &Chord| -2.0 / 3.0 * c.s * c.s * c.s;
        let w2 = |c: &Chord| 0.25 * (c.p * (2.0 * c.p * c.p - 1.0) * c.s + c.asin);
        let (d0, d1, d2) = (w0(b) - w0(a), w1(b) - w1(a), w2(b) - w2(a));
        let pc = 0.5 * (a.p + b.p);
        let mut m = Moments::default();
        m.k[0] = d0 / k;
        m.k[1] = (d1 - pc * d0) / (k * k);
        m.k[2] = (d2 - 2.0 * pc * d1 + pc * pc * d0) / (k * k * k);
        if SECOND {
            // By parts: int xi^i w' dx = ([xi^i w] - i K[i-1]) / k.
            let (wa, wb) = (2.0 * a.s, 2.0 * b.s);
            let d = self.half;
            m.g[0] = self.volume_curvature();
            m.g[1] = (d * (wb + wa) - m.k[0]) / k;
            m.g[2] = (d * d * (wb - wa) - 2.0 * m.k[1]) / k;
            m.g[3] = (d * d * d * (wb + wa) - 3.0 * m.k[2]) / k;
        }
        m
    }

    /// Gauss–Legendre in `x`: the integrand is analytic on an ellipse reaching at least
    /// three half-lengths beyond the stretch's centre.
    fn interior_moments<const SECOND: bool>(&self) -> Moments {
        let mut m = Moments::default();
        for &(node, weight) in &GAUSS_LEGENDRE {
            for side in [-1.0, 1.0] {
                let xi = side * node * self.half;
                let p = self.p_c + side * node * self.h;
                let s = ((1.0 - p) * (1.0 + p)).sqrt();
                let wt = weight * self.half;
                accumulate::<SECOND>(&mut m, xi, wt * 2.0 * s, -wt * 2.0 * p / s);
            }
        }
        m
    }

    /// Near the top or bottom point, in `t = sqrt(u)` with `u` the distance of the chord
    /// from that point: `w = 2 t sqrt(2 - u)` and `dx = 2 t dt / k`, so both `w dx` and
    /// `w' dx` are analytic in `t` (their singularity sits at `t = sqrt(2)`).
    fn near_pole_moments<const SECOND: bool>(&self, k: f64) -> Moments {
        // sigma = +1: near the bottom (u = 1 + p); -1: near the top (u = 1 - p).
        let sigma = if self.p_c > 0.0 { -1.0 } else { 1.0 };
        // Exactly 0 at a clipped end (p = -sigma).
        let distance = |c: &Chord| 1.0 + sigma * c.p;
        let (ua, ub) = (distance(&self.a), distance(&self.b));
        let u_c = 0.5 * (ua + ub);
        let (t_lo, t_hi) = (ua.min(ub).sqrt(), ua.max(ub).sqrt());
        let (t_mid, t_half) = (0.5 * (t_lo + t_hi), 0.5 * (t_hi - t_lo));
        let mut m = Moments::default();
        for &(node, weight) in &GAUSS_LEGENDRE {
            for side in [-1.0, 1.0] {
                let t = t_mid + side * node * t_half;
                let u = t * t;
                let p = sigma * (u - 1.0);
                let xi = sigma * (u - u_c) / k;
                let r = (2.0 - u).sqrt();
                let wt = weight * t_half;
                accumulate::<SECOND>(
                    &mut m,
                    xi,
                    wt * 4.0 * t * t * r / k,
                    -wt * 4.0 * p / (k * r),
                );
            }
        }
        m
    }
}

#[inline(always)]
fn accumulate<const SECOND: bool>(m: &mut Moments, xi: f64, w_dx: f64, dw_dx: f64) {
    m.k[0] += w_dx;
    m.k[1] += w_dx * xi;
    m.k[2] += w_dx * xi * xi;
    if SECOND {
        m.g[0] += dw_dx;
        m.g[1] += dw_dx * xi;
        m.g[2] += dw_dx * xi * xi;
        m.g[3] += dw_dx * xi * xi * xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quadrature and the closed forms agree where the switch between them happens
    /// (both are valid on either side; the closed forms lose `(1/h)^4` ulps below it).
    #[test]
    fn moment_regimes_agree_at_their_switch() {
        let mut worst = [0.0_f64; 2];
        let mut compared = 0;
        for &half_length in &[0.3, 1.0, 4.0] {
            for i in 0..=40 {
                for &h in &[0.15, 0.18, 0.2, 0.22, 0.26] {
                    // Stretches from the bottom to the top, near and away from the poles,
                    // clipped or not.
                    let centre = -1.2 + 2.4 * i as f64 / 40.0;
                    let k = h / half_length;
                    let Stretch::Cut(cut) = Stretch::new(centre, k, half_length) else {
                        continue;
                    };
                    if !(0.14..0.28).contains(&cut.h) {
                        continue; // clipped well away from the switch
                    }
                    compared += 1;
                    let closed = cut.closed_form_moments::<true>(k);
                    let quadrature = if 1.0 - cut.p_c.abs() >= 3.0 * cut.h {
                        cut.interior_moments::<true>()
                    } else {
                        cut.near_pole_moments::<true>(k)
                    };
                    let d = cut.half;
                    for i in 0..3 {
                        let scale = cut.half.powi(i as i32 + 1);
                        let e = (closed.k[i] - quadrature.k[i]).abs() / scale;
                        worst[0] = worst[0].max(e);
                    }
                    for i in 0..4 {
                        let scale = d.powi(i as i32 + 1) * (1.0 + quadrature.g[0].abs() / d);
                        let e = (closed.g[i] - quadrature.g[i]).abs() / scale;
                        worst[1] = worst[1].max(e);
                    }
                }
            }
        }
        eprintln!("moment regimes: {compared} stretches, worst {worst:?}");
        assert!(compared > 300, "{compared}");
        assert!(worst[0] < 2e-13 && worst[1] < 2e-12, "{worst:?}");
    }

    #[test]
    fn sliver_areas_keep_their_digits() {
        // psi - sin(psi) by the series and directly agree across the switch at psi = 1.
        for &phi in &[0.999_999, 1.0, 1.000_001] {
            let direct = phi - f64::sin(phi);
            assert!((angle_minus_sine(phi, phi.sin()) / direct - 1.0).abs() < 1e-14);
        }
        let tiny = 1e-5_f64;
        let exact = tiny.powi(3) / 6.0 * (1.0 - tiny * tiny / 20.0);
        assert!((angle_minus_sine(tiny, tiny.sin()) / exact - 1.0).abs() < 1e-15);
        // Offsets for fills round-trip through the areas, at both ends.
        for &fill in &[1e-15, 1e-9, 0.25, 0.5, 0.75, 1.0 - 1e-9] {
            let p = unit_offset_for_fill(fill);
            let back = Chord::at(p).area / PI;
            let allowed = 1e-14 * fill.min(1.0 - fill) + 1e-16;
            assert!(
                (back - fill).abs() < allowed.max(4e-16 * fill),
                "{fill}: {back}"
            );
        }
    }
}
