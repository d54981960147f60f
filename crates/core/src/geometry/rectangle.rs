//! Compartments of rectangular section.
//!
//! In units of the half-height (`H = 2`), the liquid column at `(x, y)` of the compartment's
//! floor plan `|x| <= L, |y| <= a` is `clamp(q, 0, 2)` with `q = z0 + 1 + x tan(beta) +
//! y tan(alpha)` the surface's height above the bottom face. The free surface covers the
//! polygon `D = {0 < q < 2}` of the floor plan, full columns the polygon `{q >= 2}`, and
//! every integral is one of a polynomial over these convex polygons (exact by the
//! edge-midpoint rule on a fan of triangles) or, for second derivatives, along the chords
//! `q = 0` and `q = 2` where they end (exact by 2-point Gauss–Legendre). With `u` the
//! surface height at a reference point `r` inside `D`, `d q / d(u, tan alpha, tan beta) =
//! (1, eta, xi)` (`(xi, eta) = (x, y) - r`), so
//!
//! * `dV = int_D (1, eta, xi)`, `dM = int_D (xi, eta, q - 1) (1, eta, xi)`;
//! * `d2V = int_{q=0} e e - int_{q=2} e e` (per unit of `q` across the chord), and so on.

use super::WallContacts;
use super::jet::{Jet, Taylor3};

const MAX_ITERATIONS: usize = 100;

/// Exponents `(of xi, of eta)` of the variables' factors `e = (1, eta, xi)`.
const FACTORS: [(usize, usize); 3] = [(0, 0), (0, 1), (1, 0)];

/// A convex polygon of the floor plan, counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Polygon {
    len: usize,
    v: [[f64; 2]; 8],
}

/// The surface's height above the bottom face, `q = q0 + x tb + y ta`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Surface {
    q0: f64,
    ta: f64,
    tb: f64,
}

impl Surface {
    fn at(&self, p: [f64; 2]) -> f64 {
        self.q0 + p[0] * self.tb + p[1] * self.ta
    }
}

impl Polygon {
    fn floor(half_length: f64, half_width: f64) -> Self {
        let (l, a) = (half_length, half_width);
        let mut v = [[0.0; 2]; 8];
        v[..4].copy_from_slice(&[[-l, -a], [l, -a], [l, a], [-l, a]]);
        Self { len: 4, v }
    }

    /// The part where `q >= level` (`above`) or `q <= level` (Sutherland–Hodgman).
    fn clip(&self, surface: &Surface, level: f64, above: bool) -> Self {
        let side = |p: [f64; 2]| {
            let d = surface.at(p) - level;
            if above { d } else { -d }
        };
        let mut out = Self {
            len: 0,
            v: [[0.0; 2]; 8],
        };
        for i in 0..self.len {
            let (p, q) = (self.v[i], self.v[(i + 1) % self.len]);
            let (dp, dq) = (side(p), side(q));
            if dp >= 0.0 {
                out.v[out.len] = p;
                out.len += 1;
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let t = dp / (dp - dq);
                out.v[out.len] = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
                out.len += 1;
            }
        }
        out
    }

    fn vertex_mean(&self) -> [f64; 2] {
        let mut m = [0.0; 2];
        for p in &self.v[..self.len] {
            m[0] += p[0];
            m[1] += p[1];
        }
        let n = self.len.max(1) as f64;
        [m[0] / n, m[1] / n]
    }

    /// `int xi^i eta^j` for `i + j <= 2` about `origin`, as `m[i][j]`.
    fn moments(&self, origin: [f64; 2]) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        if self.len < 3 {
            return m;
        }
        let rel = |p: [f64; 2]| [p[0] - origin[0], p[1] - origin[1]];
        let p0 = rel(self.v[0]);
        for i in 1..self.len - 1 {
            let (p1, p2) = (rel(self.v[i]), rel(self.v[i + 1]));
            let area =
                0.5 * ((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]));
            let w = area / 3.0;
            for (a, b) in [(p0, p1), (p1, p2), (p2, p0)] {
                let (x, y) = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]));
                m[0][0] += w;
                m[1][0] += w * x;
                m[0][1] += w * y;
                m[2][0] += w * x * x;
                m[1][1] += w * x * y;
                m[0][2] += w * y * y;
            }
        }
        m
    }
}

/// `int xi^i eta^j dl / |grad q|` for `i + j <= 3` along the chord `q = level` of the floor
/// plan (zero if the line misses it), about `origin`.
fn chord_moments(
    surface: &Surface,
    level: f64,
    half_length: f64,
    half_width: f64,
    origin: [f64; 2],
) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    let (ta, tb) = (surface.ta, surface.tb);
    let r = level - surface.q0; // the line: x tb + y ta = r
    // Parametrise by the coordinate along which the line runs the steeper way, so that the
    // measure dl / |grad q| = d(coordinate) / |slope| never divides by a vanishing slope.
    let along_x = ta.abs() >= tb.abs();
    let (slope, other, ext, ext_other) = if along_x {
        (ta, tb, half_length, half_width)
    } else {
        (tb, ta, half_width, half_length)
    };
    if slope == 0.0 {
        return m;
    }
    // The line: c slope + s other = r, with s the running coordinate in [-ext, ext].
    let mut lo = -ext;
    let mut hi = ext;
    if other != 0.0 {
        let s1 = (r - ext_other * slope) / other;
        let s2 = (r + ext_other * slope) / other;
        lo = lo.max(s1.min(s2));
        hi = hi.min(s1.max(s2));
    } else if (r / slope).abs() >= ext_other {
        return m;
    }
    if lo >= hi {
        return m;
    }
    let measure = (hi - lo) / slope.abs();
    let offset = 0.5 / 3.0_f64.sqrt();
    for t in [0.5 - offset, 0.5 + offset] {
        let s = lo + t * (hi - lo);
        let c = (r - s * other) / slope;
        let (x, y) = if along_x { (s, c) } else { (c, s) };
        let (xi, eta) = (x - origin[0], y - origin[1]);
        let w = 0.5 * measure;
        let mut xp = 1.0;
        for row in m.iter_mut() {
            let mut yp = 1.0;
            for cell in row.iter_mut() {
                *cell += w * xp * yp;
                yp *= eta;
            }
            xp *= xi;
        }
    }
    m
}

/// `E[ramp(c + g)]` and its first two derivatives in `c`, for `g = X + Y` with `X`, `Y`
/// uniform on `[-wide, wide]` and `[-narrow, narrow]` (`wide >= narrow >= 0`): `g` has a
/// trapezoidal density, so this is a piecewise cubic, written in the distance `t = c + wide +
/// narrow` from the density's left end so that no piece cancels, and for `c > 0` through
/// `E[ramp(c + g)] = c + E[ramp(-c + g)]` (`g` is symmetric).
fn ramp_mean(c: f64, wide: f64, narrow: f64) -> (f64, f64, f64) {
    if c > 0.0 {
        let (m0, m1, m2) = ramp_mean(-c, wide, narrow);
        return (c + m0, 1.0 - m1, m2);
    }
    let t = c + wide + narrow;
    if t <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if t <= 2.0 * narrow {
        let d = 4.0 * wide * narrow;
        (t * t * t / (6.0 * d), t * t / (2.0 * d), t / d)
    } else {
        let r = t - narrow;
        (
            (r * r + narrow * narrow / 3.0) / (4.0 * wide),
            r / (2.0 * wide),
            1.0 / (2.0 * wide),
        )
    }
}

/// The volume per unit floor area, `E[clamp(q0 + g, 0, 2)]`, and its first two derivatives
/// in `q0` (`g = x tan(beta) + y tan(alpha)` over the floor plan, `wide >= narrow` the
/// half-ranges of its two terms).
fn layer(q0: f64, wide: f64, narrow: f64) -> (f64, f64, f64) {
    let (a0, a1, a2) = ramp_mean(q0, wide, narrow);
    let (b0, b1, b2) = ramp_mean(q0 - 2.0, wide, narrow);
    (a0 - b0, a1 - b1, a2 - b2)
}

/// A compartment of half-height 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RectangularCompartment {
    pub half_length: f64,
    pub half_width: f64,
    pub fill: f64,
    /// `8 a L fill`.
    pub volume: f64,
}

/// The liquid under a plane, ready for the integrals.
struct Layout {
    surface: Surface,
    /// Where `0 < q < 2`: the free surface's projection.
    free_surface: Polygon,
    /// Where `q >= 2`: full columns.
    full: Polygon,
}

impl RectangularCompartment {
    pub fn new(half_length: f64, half_width: f64, fill: f64) -> Self {
        Self {
            half_length,
            half_width,
            fill,
            volume: 8.0 * half_length * half_width * fill,
        }
    }

    /// The liquid under the surface at height `q0` above the bottom at the centre.
    fn layout(&self, q0: f64, ta: f64, tb: f64) -> Layout {
        let surface = Surface { q0, ta, tb };
        let floor = Polygon::floor(self.half_length, self.half_width);
        let wet = floor.clip(&surface, 0.0, true);
        Layout {
            surface,
            free_surface: wet.clip(&surface, 2.0, false),
            full: wet.clip(&surface, 2.0, true),
        }
    }

    /// Volume below the plane at `z0`, by the polygons (the offset's solve uses the closed
    /// form of [`layer`] instead; the tests compare the two).
    pub fn volume_below(&self, z0: f64, ta: f64, tb: f64) -> f64 {
        let layout = self.layout(z0 + 1.0, ta, tb);
        let d = layout.free_surface.moments([0.0, 0.0]);
        let s = &layout.surface;
        let columns = s.q0 * d[0][0] + s.tb * d[1][0] + s.ta * d[0][1];
        columns + 2.0 * layout.full.moments([0.0, 0.0])[0][0]
    }

    /// The surface's height `q0` above the bottom at the centre that holds the volume (the
    /// unknown rather than `z0 = q0 - 1`, so that a shallow layer keeps its digits): exact
    /// while the plane cuts neither the top nor the bottom face, by Halley's method on the
    /// closed-form volume ([`layer`]) inside a bisection bracket otherwise.
    fn solve_depth(&self, ta: f64, tb: f64) -> f64 {
        let (u, v) = (self.half_length * tb.abs(), self.half_width * ta.abs());
        let spread = u + v;
        let level = 2.0 * self.fill;
        if level - spread >= 0.0 && level + spread <= 2.0 {
            return level;
        }
        let (wide, narrow) = (u.max(v), u.min(v));
        super::bracketed_halley(
            |q| layer(q, wide, narrow),
            level,
            (-spread, 2.0 + spread),
            level,
            1e-14,
            MAX_ITERATIONS,
        )
    }

    fn walls(&self, surface: &Surface) -> WallContacts {
        let (l, a) = (self.half_length, self.half_width);
        let q = |x: f64, y: f64| surface.at([x, y]);
        let crosses = |u: f64, v: f64| u.max(v) > 0.0 && u.min(v) < 2.0;
        let corners = [q(-l, -a), q(l, -a), q(l, a), q(-l, a)];
        let max = corners.iter().copied().fold(f64::MIN, f64::max);
        let min = corners.iter().copied().fold(f64::MAX, f64::min);
        WallContacts {
            shell: crosses(corners[0], corners[1]) || crosses(corners[3], corners[2]),
            front_end: crosses(corners[1], corners[2]),
            rear_end: crosses(corners[0], corners[3]),
            roof: max > 2.0,
            dry_bottom: min < 0.0,
        }
    }

    /// The limit of a vanishing fill: the lowest corner, edge or face under the plane.
    fn empty(&self, ta: f64, tb: f64) -> (f64, [f64; 3]) {
        let (sa, sb) = (signum(ta), signum(tb));
        let z0 = -1.0 - self.half_length * tb.abs() - self.half_width * ta.abs();
        (z0, [self.half_length * sb, self.half_width * sa, -1.0])
    }

    /// Volume and moments `(M_xi, M_eta, M_z)` about `r` as functions of `(u, tan alpha,
    /// tan beta)`, `u` the surface's height above the axis at `r`; Hessians when `SECOND`.
    fn integrals<const SECOND: bool>(
        &self,
        layout: &Layout,
        r: [f64; 2],
    ) -> (f64, Taylor3, [Taylor3; 3]) {
        let s = &layout.surface;
        let (ta, tb) = (s.ta, s.tb);
        let q_r = s.at(r);
        let u = q_r - 1.0;
        let d = layout.free_surface.moments(r);
        let n = layout.full.moments(r);
        let at = |(i, j): (usize, usize)| d[i][j];
        // int_D q e_k and int_D (q - 1) e_k, with q = q_r + eta ta + xi tb.
        let plus = |e: (usize, usize), di: usize, dj: usize| at((e.0 + di, e.1 + dj));
        let q_times =
            |e: (usize, usize), base: f64| base * at(e) + ta * plus(e, 0, 1) + tb * plus(e, 1, 0);
        let mut volume = Taylor3 {
            value: q_times((0, 0), q_r) + 2.0 * n[0][0],
            ..Taylor3::default()
        };
        let mut mx = Taylor3 {
            value: q_times((1, 0), q_r) + 2.0 * n[1][0],
            ..Taylor3::default()
        };
        let mut my = Taylor3 {
            value: q_times((0, 1), q_r) + 2.0 * n[0][1],
            ..Taylor3::default()
        };
        // int_D q (q - 2) / 2 about q_r (so that a shallow layer does not cancel); full
        // columns add nothing.
        let product = q_r * (q_r - 2.0) * d[0][0]
            + 2.0 * u * (ta * d[0][1] + tb * d[1][0])
            + ta * ta * d[0][2]
            + 2.0 * ta * tb * d[1][1]
            + tb * tb * d[2][0];
        let mut mz = Taylor3 {
            value: 0.5 * product,
            ..Taylor3::default()
        };
        for (k, &e) in FACTORS.iter().enumerate() {
            volume.grad[k] = at(e);
            mx.grad[k] = plus(e, 1, 0);
            my.grad[k] = plus(e, 0, 1);
            mz.grad[k] = q_times(e, u);
        }
        if SECOND {
            let (l, a) = (self.half_length, self.half_width);
            let bottom = chord_moments(s, 0.0, l, a, r);
            let top = chord_moments(s, 2.0, l, a, r);
            let wet_edges = |i: usize, j: usize| bottom[i][j] - top[i][j];
            for (k, &ek) in FACTORS.iter().enumerate() {
                for (m, &em) in FACTORS.iter().enumerate() {
                    let (i, j) = (ek.0 + em.0, ek.1 + em.1);
                    volume.hess[k][m] = wet_edges(i, j);
                    mx.hess[k][m] = wet_edges(i + 1, j);
                    my.hess[k][m] = wet_edges(i, j + 1);
                    mz.hess[k][m] = d[i][j] - (bottom[i][j] + top[i][j]);
                }
            }
        }
        (u, volume, [mx, my, mz])
    }

    pub fn state(&self, ta: f64, tb: f64) -> (f64, [f64; 3], WallContacts) {
        if self.fill == 0.0 {
            let (z0, c) = self.empty(ta, tb);
            return (z0, c, dry());
        }
        let q0 = self.solve_depth(ta, tb);
        let layout = self.layout(q0, ta, tb);
        let r = layout.free_surface.vertex_mean();
        let (_, _, [mx, my, mz]) = self.integrals::<false>(&layout, r);
        let v = self.volume;
        (
            q0 - 1.0,
            [r[0] + mx.value / v, r[1] + my.value / v, mz.value / v],
            self.walls(&layout.surface),
        )
    }

    /// `[z0, c_x, c_y, c_z]` as jets in the angles, from jets of `tan(alpha)`, `tan(beta)`.
    pub fn jet(&self, ta: Jet, tb: Jet) -> ([Jet; 4], WallContacts) {
        if self.fill == 0.0 {
            // Derivatives of the limit: the support point moves only by jumps.
            let (_, c) = self.empty(ta.v, tb.v);
            let z0 = Jet::constant(-1.0)
                .sub(ta.scale(self.half_width * signum(ta.v)))
                .sub(tb.scale(self.half_length * signum(tb.v)));
            let [cx, cy, cz] = c.map(Jet::constant);
            return ([z0, cx, cy, cz], dry());
        }
        let q0 = self.solve_depth(ta.v, tb.v);
        let layout = self.layout(q0, ta.v, tb.v);
        let r = layout.free_surface.vertex_mean();
        let (u, volume, moments) = self.integrals::<true>(&layout, r);
        let u_jet = volume.implicit_first(u, &[Jet::default(), ta, tb]);
        let inputs = [u_jet, ta, tb];
        let [mx, my, mz] = moments.map(|m| m.compose(&inputs).scale(1.0 / self.volume));
        // u = z0 + x_r tan(beta) + y_r tan(alpha).
        let z0_jet = u_jet.sub(tb.scale(r[0])).sub(ta.scale(r[1]));
        (
            [
                z0_jet,
                mx.add(Jet::constant(r[0])),
                my.add(Jet::constant(r[1])),
                mz,
            ],
            self.walls(&layout.surface),
        )
    }
}

/// `sign(t)` with `sign(0) = 0`.
fn signum(t: f64) -> f64 {
    if t == 0.0 { 0.0 } else { t.signum() }
}

fn dry() -> WallContacts {
    WallContacts {
        dry_bottom: true,
        ..WallContacts::default()
    }
}
