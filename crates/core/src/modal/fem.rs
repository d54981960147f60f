//! The finite-element solution of one section's first sloshing mode.
//!
//! **Mesh.** The liquid's half section (`x >= 0`) is mapped from a rectangle of parameters
//! `(sigma, tau)` and meshed there with tensor-product Lagrange elements of degree
//! [`Resolution::degree`]. For a circle or an ellipse the map is bipolar coordinates with
//! their foci at the two contact points of the free surface and the wall (after scaling
//! `x` so that the ellipse becomes a circle): the free surface is `sigma = pi`, the wall the
//! circle `sigma = sigma_w` through both foci, the symmetry plane `tau = 0`, and the contact
//! point lies at `tau -> infinity`. The map is conformal (an ellipse adds only a constant
//! stretch), the geometry is exact (no polygonal wall), and equal steps in `tau` shrink
//! geometrically toward the contact point, which is where the corner of free surface and
//! wall would otherwise cost accuracy: its corner singularities `r^(n pi / alpha)` become
//! the smooth, exponentially decaying `exp(-n pi tau / alpha)` in the parameters. The strip is
//! cut at `tau = T`, where the neglected lens next to the contact point is `~ w exp(-T)`
//! wide.
//!
//! **Equations.** With `J = d(x, z) / d(sigma, tau)`, the weak form
//! `int_Q (grad phi . grad v + k^2 phi v) dA = lambda int_F phi v dx` becomes
//! `int (grad_p phi)^T G grad_p v + k^2 |J| phi v = lambda int phi v |dx/dtau|` on the
//! rectangle, `G = |J| J^-1 J^-T` (the identity for a circle, by conformality). Walls are
//! natural (Neumann) boundaries; the lateral mode of a section without baffle is odd in `x`
//! (Dirichlet `phi = 0` on `x = 0`), every other problem even (Neumann there).
//!
//! **Eigen-solver.** Numbering the nodes across the thin direction first gives a banded
//! stiffness matrix, so a banded Cholesky factorisation costs `n b^2` (a few milliseconds)
//! where a dense one would cost `n^3`, and static condensation onto the free surface would
//! form a dense Schur complement of a few hundred unknowns. Only the first mode is needed:
//! subspace iteration with a few vectors (each step one banded solve per vector) and a
//! Rayleigh-Ritz projection converges in about ten steps. The small projected generalized
//! eigenproblem is reduced by a Cholesky factor of its mass matrix and solved with
//! nalgebra's `SymmetricEigen`, a well-tested dense symmetric solver for a 4 x 4 problem.

use nalgebra::{DMatrix, SymmetricEigen};
use std::f64::consts::PI;

/// The map from the parameter rectangle to the half section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SectionMap {
    /// Bipolar coordinates of an ellipse's liquid segment: `scale = a / b` stretches the
    /// circle of radius `b` into the ellipse, `w` is the half width of the free surface in the
    /// circle's coordinates, `c` the surface's height above the axis.
    Bipolar {
        scale: f64,
        w: f64,
        c: f64,
        sigma_wall: f64,
        tau_max: f64,
    },
    /// A rectangle of half width `half_width` and depth `depth`, surface at `z = 0` (tests:
    /// the closed forms).
    #[allow(dead_code)]
    Rectangle { half_width: f64, depth: f64 },
}

/// A point of the section and the Jacobian `[[x_s, x_t], [z_s, z_t]]` there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MapPoint {
    pub x: f64,
    pub z: f64,
    pub jac: [[f64; 2]; 2],
}

impl SectionMap {
    /// Parameter ranges `([sigma_0, sigma_1], [0, tau_1])`; `sigma_1` is the free surface,
    /// `sigma_0` the wall, `tau = 0` the symmetry plane (or baffle).
    pub(crate) fn ranges(&self) -> ([f64; 2], f64) {
        match *self {
            SectionMap::Bipolar {
                sigma_wall,
                tau_max,
                ..
            } => ([sigma_wall, PI], tau_max),
            SectionMap::Rectangle { .. } => ([0.0, 1.0], 1.0),
        }
    }

    /// Whether the edge `tau = tau_1` is a wall (the rectangle's side) rather than the cut
    /// next to the contact point. Either way it is a natural boundary; the cut is left out of
    /// the wall integrals (it is `~ exp(-T)` long).
    fn far_edge_is_wall(&self) -> bool {
        matches!(self, SectionMap::Rectangle { .. })
    }

    pub(crate) fn at(&self, s: f64, t: f64) -> MapPoint {
        match *self {
            SectionMap::Bipolar { scale, w, c, .. } => {
                // x' + i y = i w cot((s + i t) / 2), y the depth below the surface.
                let (sh, ch) = (t.sinh(), t.cosh());
                let (ss, cs) = s.sin_cos();
                let d = ch - cs;
                let d2 = d * d;
                let xp = w * sh / d;
                let y = w * ss / d;
                let xs = -w * sh * ss / d2;
                let xt = w * (1.0 - ch * cs) / d2;
                let ys = w * (cs * ch - 1.0) / d2;
                let yt = -w * ss * sh / d2;
                MapPoint {
                    x: scale * xp,
                    z: c - y,
                    jac: [[scale * xs, scale * xt], [-ys, -yt]],
                }
            }
            SectionMap::Rectangle { half_width, depth } => MapPoint {
                x: half_width * t,
                z: -depth * (1.0 - s),
                jac: [[0.0, half_width], [depth, 0.0]],
            },
        }
    }
}

/// Mesh size and element degree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Resolution {
    /// Elements across (in `sigma`, from wall to free surface).
    pub across: usize,
    /// Elements along (in `tau`, from the symmetry plane to the contact point).
    pub along: usize,
    /// Polynomial degree of the elements.
    pub degree: usize,
}

/// Which first mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Problem {
    /// `k` of `Laplace(phi) - k^2 phi = 0` (0: lateral).
    pub k: f64,
    /// The mode is odd in `x` (lateral, no baffle): `phi = 0` on `x = 0`.
    pub odd: bool,
    /// `x = 0` is a wall (a baffle), part of the wetted boundary.
    pub baffle: bool,
}

/// The first mode and the integrals the modal parameters need (over the half section).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModeIntegrals {
    /// `lambda = w^2 / g`, 1/m.
    pub lambda: f64,
    /// Area of the half section.
    pub area: f64,
    /// `int_F phi dx`, `int_F x phi dx`, `int_F phi^2 dx`.
    pub surface: [f64; 3],
    /// `int_Q phi dA`, `int_Q z phi dA`, `int_Q (x phi_z - z phi_x) dA`.
    pub volume: [f64; 3],
    /// Over the wetted walls: `int phi n_x ds`, `int phi n_z ds`,
    /// `int phi (x n_z - z n_x) ds`.
    pub wall: [f64; 3],
}

/// Gauss-Legendre points and weights on [-1, 1].
fn gauss(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut t = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, t);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * t * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
            let dt = p1 / dp;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        x[i] = t;
        w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
    (x, w)
}

/// Gauss-Lobatto nodes of degree `p` on [-1, 1] (the element's nodes: well conditioned, and
/// shared ends).
fn lobatto(p: usize) -> Vec<f64> {
    // Interior nodes: roots of P'_p, by Newton from Chebyshev-Gauss-Lobatto guesses.
    let mut x: Vec<f64> = (0..=p).map(|i| -(PI * i as f64 / p as f64).cos()).collect();
    for xi in x.iter_mut().take(p).skip(1) {
        for _ in 0..100 {
            // P_p, P'_p and P''_p by the recurrence.
            let (mut p0, mut p1) = (1.0, *xi);
            for k in 2..=p {
                let p2 = ((2 * k - 1) as f64 * *xi * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let t = *xi;
            let d1 = p as f64 * (p0 - t * p1) / (1.0 - t * t);
            let d2 = (2.0 * t * d1 - (p * (p + 1)) as f64 * p1) / (1.0 - t * t);
            let step = d1 / d2;
            *xi -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
    }
    x
}

/// Values and derivatives of the Lagrange basis on `nodes` at `t`.
fn lagrange(nodes: &[f64], t: f64) -> (Vec<f64>, Vec<f64>) {
    let n = nodes.len();
    let mut v = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 0..n {
        let mut value = 1.0;
        let mut deriv = 0.0;
        for j in 0..n {
            if j == i {
                continue;
            }
            let f = 1.0 / (nodes[i] - nodes[j]);
            deriv = deriv * (t - nodes[j]) * f + value * f;
            value *= (t - nodes[j]) * f;
        }
        v[i] = value;
        d[i] = deriv;
    }
    (v, d)
}

/// A symmetric positive definite banded matrix, factorised in place by Cholesky. Row `i`
/// holds columns `i - bw ..= i` in ascending order (`a[i * (bw + 1) + (j + bw - i)]`), so
/// that the factorisation's inner products run over contiguous memory.
struct Banded {
    n: usize,
    bw: usize,
    a: Vec<f64>,
}

/// `sum x_k y_k` in four independent sums (the compiler keeps a single sum in order, which
/// serialises on the addition's latency).
#[inline]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (a, b) in xc.zip(yc) {
        for k in 0..4 {
            acc[k] += a[k] * b[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

impl Banded {
    fn new(n: usize, bw: usize) -> Self {
        Self {
            n,
            bw,
            a: vec![0.0; n * (bw + 1)],
        }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> usize {
        i * (self.bw + 1) + (j + self.bw - i)
    }

    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.at(i, j);
        self.a[k] += v;
    }

    /// Replaces row and column `i` by the identity's (a Dirichlet unknown).
    fn pin(&mut self, i: usize) {
        for j in i.saturating_sub(self.bw)..=i {
            let k = self.at(i, j);
            self.a[k] = 0.0;
        }
        for r in i + 1..(i + self.bw + 1).min(self.n) {
            let k = self.at(r, i);
            self.a[k] = 0.0;
        }
        let k = self.at(i, i);
        self.a[k] = 1.0;
    }

    /// `L L^T`, with `L` stored over the matrix. `None` if not positive definite.
    fn factorise(&mut self) -> Option<()> {
        let w = self.bw + 1;
        for i in 0..self.n {
            let j0 = i.saturating_sub(self.bw);
            for j in j0..=i {
                // a[i][j] - sum_k L[i][k] L[j][k], over the columns both rows hold.
                let k0 = j0.max(j.saturating_sub(self.bw));
                let ri = i * w + self.bw - i;
                let rj = j * w + self.bw - j;
                let s = self.a[ri + j] - dot(&self.a[ri + k0..ri + j], &self.a[rj + k0..rj + j]);
                if i == j {
                    if s.is_nan() || s <= 0.0 {
                        return None;
                    }
                    self.a[ri + i] = s.sqrt();
                } else {
                    self.a[ri + j] = s / self.a[rj + j];
                }
            }
        }
        Some(())
    }

    /// Solves `L L^T x = b` in place.
    fn solve(&self, b: &mut [f64]) {
        let w = self.bw + 1;
        for i in 0..self.n {
            let k0 = i.saturating_sub(self.bw);
            let ri = i * w + self.bw - i;
            let s = b[i] - dot(&self.a[ri + k0..ri + i], &b[k0..i]);
            b[i] = s / self.a[ri + i];
        }
        for i in (0..self.n).rev() {
            let mut s = b[i];
            let end = (i + self.bw + 1).min(self.n);
            for (r, br) in b.iter().enumerate().take(end).skip(i + 1) {
                s -= self.a[self.at(r, i)] * br;
            }
            b[i] = s / self.a[self.at(i, i)];
        }
    }
}

/// The assembled problem of one section.
struct Assembled {
    stiffness: Banded,
    /// Free-surface mass matrix on the surface nodes (dense; a few hundred nodes at most).
    surface_mass: DMatrix<f64>,
    /// Global index of each surface node, in `tau` order.
    surface_nodes: Vec<usize>,
}

/// Element layout: parameter breakpoints and the reference nodes.
struct Layout {
    s_edges: Vec<f64>,
    t_edges: Vec<f64>,
    nodes: Vec<f64>,
    p: usize,
    ns: usize,
    nt: usize,
}

impl Layout {
    fn new(map: &SectionMap, res: Resolution) -> Self {
        let ([s0, s1], t1) = map.ranges();
        let p = res.degree;
        // Elements shrink toward the wall and the symmetry plane: at high fill the bulk of
        // the liquid maps to the corner (sigma_w, 0) of the strip, where the scale factor
        // peaks. `(u^2 + u) / 2` halves the first element and keeps the map smooth in the
        // fill (the table interpolates the results).
        let grade = |u: f64| (u * u + u) / 2.0;
        let s_edges = (0..=res.across)
            .map(|i| s0 + (s1 - s0) * grade(i as f64 / res.across as f64))
            .collect();
        let t_edges = (0..=res.along)
            .map(|j| t1 * grade(j as f64 / res.along as f64))
            .collect();
        Self {
            s_edges,
            t_edges,
            nodes: lobatto(p),
            p,
            ns: p * res.across + 1,
            nt: p * res.along + 1,
        }
    }

    #[inline]
    fn index(&self, i: usize, j: usize) -> usize {
        j * self.ns + i
    }
}

/// Basis values of one element at one quadrature point: `phi`, `d phi / ds`, `d phi / dt`
/// (parameter derivatives), by local node `(a, b)` flattened as `b * (p + 1) + a`.
struct PointBasis {
    v: Vec<f64>,
    ds: Vec<f64>,
    dt: Vec<f64>,
}

/// The element basis at every quadrature point of the reference square, `q = qv * nq + qu`.
struct RefBasis {
    points: Vec<f64>,
    weights: Vec<f64>,
    /// 1-D values at the points: `line[qu][a]`.
    line: Vec<Vec<f64>>,
    by_point: Vec<PointBasis>,
}

impl RefBasis {
    fn new(nodes: &[f64], quadrature: usize) -> Self {
        let (points, weights) = gauss(quadrature);
        let one: Vec<(Vec<f64>, Vec<f64>)> = points.iter().map(|&u| lagrange(nodes, u)).collect();
        let m = nodes.len();
        let mut by_point = Vec::with_capacity(quadrature * quadrature);
        for qv in 0..quadrature {
            for qu in 0..quadrature {
                let (bu, du) = &one[qu];
                let (bv, dv) = &one[qv];
                let mut out = PointBasis {
                    v: vec![0.0; m * m],
                    ds: vec![0.0; m * m],
                    dt: vec![0.0; m * m],
                };
                for b in 0..m {
                    for a in 0..m {
                        let k = b * m + a;
                        out.v[k] = bu[a] * bv[b];
                        out.ds[k] = du[a] * bv[b];
                        out.dt[k] = bu[a] * dv[b];
                    }
                }
                by_point.push(out);
            }
        }
        Self {
            points,
            weights,
            line: one.into_iter().map(|(v, _)| v).collect(),
            by_point,
        }
    }
}

fn assemble(map: &SectionMap, res: Resolution, prob: Problem) -> (Layout, Assembled) {
    let lay = Layout::new(map, res);
    let p = lay.p;
    let m = p + 1;
    let n = lay.ns * lay.nt;
    let mut stiffness = Banded::new(n, p * lay.ns + p);
    let rb = RefBasis::new(&lay.nodes, p + 3);
    let (gx, gw) = (&rb.points, &rb.weights);
    let nq = gx.len();
    let k2 = prob.k * prob.k;
    for ej in 0..res.along {
        let (ta, tb) = (lay.t_edges[ej], lay.t_edges[ej + 1]);
        for ei in 0..res.across {
            let (sa, sb) = (lay.s_edges[ei], lay.s_edges[ei + 1]);
            let (hs, ht) = (sb - sa, tb - ta);
            let mut ke = vec![0.0; m * m * m * m];
            for (iv, (qv, wv)) in gx.iter().zip(gw).enumerate() {
                for (iu, (qu, wu)) in gx.iter().zip(gw).enumerate() {
                    let s = sa + 0.5 * hs * (qu + 1.0);
                    let t = ta + 0.5 * ht * (qv + 1.0);
                    let pt = map.at(s, t);
                    let [[a, b], [c, d]] = pt.jac;
                    let det = a * d - b * c;
                    let jd = det.abs();
                    // G = |J| J^-1 J^-T, J^-1 = [[d, -b], [-c, a]] / det, with the
                    // reference-to-element factors 2 / hs and 2 / ht of the derivatives.
                    let (fs, ft) = (2.0 / hs, 2.0 / ht);
                    let g00 = (d * d + b * b) / jd * fs * fs;
                    let g01 = -(d * c + b * a) / jd * fs * ft;
                    let g11 = (c * c + a * a) / jd * ft * ft;
                    let wq = wu * wv * 0.25 * hs * ht;
                    let bs = &rb.by_point[iv * nq + iu];
                    for r in 0..m * m {
                        let (vr, sr, tr) = (bs.v[r], bs.ds[r], bs.dt[r]);
                        let gs = g00 * sr + g01 * tr;
                        let gt = g01 * sr + g11 * tr;
                        for q in 0..=r {
                            ke[r * m * m + q] +=
                                wq * (gs * bs.ds[q] + gt * bs.dt[q] + k2 * jd * vr * bs.v[q]);
                        }
                    }
                }
            }
            for r in 0..m * m {
                let gr = lay.index(ei * p + r % m, ej * p + r / m);
                for q in 0..=r {
                    let gq = lay.index(ei * p + q % m, ej * p + q / m);
                    let v = ke[r * m * m + q];
                    if gr >= gq {
                        stiffness.add(gr, gq, v);
                    } else {
                        stiffness.add(gq, gr, v);
                    }
                }
            }
        }
    }
    // Free-surface mass: the edge sigma = sigma_1, dx = |x_t| dt.
    let s1 = lay.s_edges[res.across];
    let surface_nodes: Vec<usize> = (0..lay.nt).map(|j| lay.index(lay.ns - 1, j)).collect();
    let mut surface_mass = DMatrix::zeros(lay.nt, lay.nt);
    for ej in 0..res.along {
        let (ta, tb) = (lay.t_edges[ej], lay.t_edges[ej + 1]);
        let ht = tb - ta;
        for (q, (qv, wv)) in gx.iter().zip(gw).enumerate() {
            let t = ta + 0.5 * ht * (qv + 1.0);
            let dx = map.at(s1, t).jac[0][1].abs();
            let bv = &rb.line[q];
            for a in 0..m {
                for b in 0..m {
                    surface_mass[(ej * p + a, ej * p + b)] += wv * 0.5 * ht * dx * bv[a] * bv[b];
                }
            }
        }
    }
    if prob.odd {
        for i in 0..lay.ns {
            stiffness.pin(lay.index(i, 0));
        }
        surface_mass.row_mut(0).fill(0.0);
        surface_mass.column_mut(0).fill(0.0);
    }
    (
        lay,
        Assembled {
            stiffness,
            surface_mass,
            surface_nodes,
        },
    )
}

/// Why a mode could not be found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SolveFailure {
    /// The stiffness matrix lost positive definiteness (a degenerate section).
    Singular,
    /// The iteration did not settle.
    NotConverged,
}

/// The first mode of `prob` on `map`.
pub(crate) fn first_mode(
    map: &SectionMap,
    res: Resolution,
    prob: Problem,
) -> Result<ModeIntegrals, SolveFailure> {
    let (lay, mut asm) = assemble(map, res, prob);
    let n = lay.ns * lay.nt;
    let ns = asm.surface_nodes.len();
    // With walls all round and k = 0 the constant is a mode (lambda = 0) and K is singular:
    // shift to K + s M_F (eigenvalues lambda + s) and skip that mode.
    let constant_mode = prob.k == 0.0 && !prob.odd;
    let scale = {
        let ([_, s1], t1) = map.ranges();
        let (a, b) = (map.at(s1, 0.0), map.at(s1, t1));
        (b.x - a.x).abs()
    };
    let shift = if constant_mode { 1.0 / scale } else { 0.0 };
    if shift != 0.0 {
        for a in 0..ns {
            for b in 0..=a {
                let v = shift * asm.surface_mass[(a, b)];
                asm.stiffness
                    .add(asm.surface_nodes[a], asm.surface_nodes[b], v);
            }
        }
    }
    asm.stiffness.factorise().ok_or(SolveFailure::Singular)?;
    let target = usize::from(constant_mode);
    let block = 4 + target;
    // Start from powers of the surface coordinate.
    let xs: Vec<f64> = (0..lay.nt)
        .map(|j| {
            let ([_, s1], _) = map.ranges();
            map.at(s1, lay.t_edges[0] + tau_of(&lay, j)).x / scale
        })
        .collect();
    let mut x = DMatrix::<f64>::zeros(ns, block);
    for c in 0..block {
        for (j, xv) in xs.iter().enumerate() {
            x[(j, c)] = xv.powi(c as i32 + if prob.odd { 1 } else { 0 });
        }
    }
    let mut last = f64::NAN;
    let mut full = DMatrix::<f64>::zeros(n, block);
    for _ in 0..200 {
        // Y = (K + s M)^-1 M X: only the surface rows of M X are non-zero.
        let mx = &asm.surface_mass * &x;
        let mut y = DMatrix::<f64>::zeros(ns, block);
        for c in 0..block {
            let mut rhs = vec![0.0; n];
            for (a, &g) in asm.surface_nodes.iter().enumerate() {
                rhs[g] = mx[(a, c)];
            }
            asm.stiffness.solve(&mut rhs);
            for (a, &g) in asm.surface_nodes.iter().enumerate() {
                y[(a, c)] = rhs[g];
            }
            full.column_mut(c).copy_from_slice(&rhs);
        }
        // Rayleigh-Ritz: A = Y^T K Y = Y^T M X, B = Y^T M Y.
        let a = y.transpose() * &mx;
        let a = (&a + a.transpose()) * 0.5;
        let b = y.transpose() * &asm.surface_mass * &y;
        let b = (&b + b.transpose()) * 0.5;
        let chol = b.cholesky().ok_or(SolveFailure::NotConverged)?;
        let l_inv = chol.l().try_inverse().ok_or(SolveFailure::NotConverged)?;
        let c = &l_inv * &a * l_inv.transpose();
        let eig = SymmetricEigen::new((&c + c.transpose()) * 0.5);
        let mut order: Vec<usize> = (0..block).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let coeffs = l_inv.transpose() * &eig.eigenvectors;
        let mut next = DMatrix::<f64>::zeros(ns, block);
        let mut fnext = DMatrix::<f64>::zeros(n, block);
        for (k, &i) in order.iter().enumerate() {
            next.set_column(k, &(&y * coeffs.column(i)));
            fnext.set_column(k, &(&full * coeffs.column(i)));
        }
        x = next;
        full = fnext;
        let mu = eig.eigenvalues[order[target]];
        if (mu - last).abs() <= 1e-14 * mu.abs() {
            let lambda = mu - shift;
            let phi: Vec<f64> = full.column(target).iter().copied().collect();
            return Ok(integrals(map, &lay, res, prob, lambda, &phi));
        }
        last = mu;
    }
    Err(SolveFailure::NotConverged)
}

fn tau_of(lay: &Layout, j: usize) -> f64 {
    let (e, a) = (j / lay.p, j % lay.p);
    if e == lay.t_edges.len() - 1 {
        return lay.t_edges[e];
    }
    let (ta, tb) = (lay.t_edges[e], lay.t_edges[e + 1]);
    ta + 0.5 * (tb - ta) * (lay.nodes[a] + 1.0)
}

/// The modal integrals of the mode `phi` (by global node).
fn integrals(
    map: &SectionMap,
    lay: &Layout,
    res: Resolution,
    prob: Problem,
    lambda: f64,
    phi: &[f64],
) -> ModeIntegrals {
    let p = lay.p;
    let m = p + 1;
    let rb = RefBasis::new(&lay.nodes, p + 3);
    let (gx, gw) = (&rb.points, &rb.weights);
    let nq = gx.len();
    let mut area = 0.0;
    let mut volume = [0.0; 3];
    for ej in 0..res.along {
        let (ta, tb) = (lay.t_edges[ej], lay.t_edges[ej + 1]);
        for ei in 0..res.across {
            let (sa, sb) = (lay.s_edges[ei], lay.s_edges[ei + 1]);
            let (hs, ht) = (sb - sa, tb - ta);
            for (iv, (qv, wv)) in gx.iter().zip(gw).enumerate() {
                for (iu, (qu, wu)) in gx.iter().zip(gw).enumerate() {
                    let s = sa + 0.5 * hs * (qu + 1.0);
                    let t = ta + 0.5 * ht * (qv + 1.0);
                    let pt = map.at(s, t);
                    let [[a, b], [c, d]] = pt.jac;
                    let det = a * d - b * c;
                    let bs = &rb.by_point[iv * nq + iu];
                    let (mut f, mut fs, mut ft) = (0.0, 0.0, 0.0);
                    for r in 0..m * m {
                        let g = phi[lay.index(ei * p + r % m, ej * p + r / m)];
                        f += g * bs.v[r];
                        fs += g * bs.ds[r] * 2.0 / hs;
                        ft += g * bs.dt[r] * 2.0 / ht;
                    }
                    // Physical gradient J^-T grad_p.
                    let fx = (d * fs - c * ft) / det;
                    let fz = (-b * fs + a * ft) / det;
                    let wq = wu * wv * 0.25 * hs * ht * det.abs();
                    area += wq;
                    volume[0] += wq * f;
                    volume[1] += wq * pt.z * f;
                    volume[2] += wq * (pt.x * fz - pt.z * fx);
                }
            }
        }
    }
    // Free surface sigma = sigma_1 (outward normal +z).
    let mut surface = [0.0; 3];
    let mut wall = [0.0; 3];
    let ([s0, s1], t1) = map.ranges();
    let edge = |surface: &mut [f64; 3],
                wall: &mut [f64; 3],
                along_tau: bool,
                fixed: f64,
                is_surface: bool| {
        let elements = if along_tau { res.along } else { res.across };
        let edges = if along_tau {
            &lay.t_edges
        } else {
            &lay.s_edges
        };
        for e in 0..elements {
            let (ua, ub) = (edges[e], edges[e + 1]);
            let h = ub - ua;
            for (qi, (q, wq)) in gx.iter().zip(gw).enumerate() {
                let u = ua + 0.5 * h * (q + 1.0);
                let bv = &rb.line[qi];
                let mut f = 0.0;
                for (a, bva) in bv.iter().enumerate() {
                    let node = if along_tau {
                        let i = if fixed == s0 { 0 } else { lay.ns - 1 };
                        lay.index(i, e * p + a)
                    } else {
                        let j = if fixed == 0.0 { 0 } else { lay.nt - 1 };
                        lay.index(e * p + a, j)
                    };
                    f += phi[node] * bva;
                }
                let (s, t) = if along_tau { (fixed, u) } else { (u, fixed) };
                let pt = map.at(s, t);
                let w = wq * 0.5 * h;
                // Tangent along the edge and the interior direction across it.
                let (tx, tz, ix, iz) = if along_tau {
                    let sign = if fixed == s0 { 1.0 } else { -1.0 };
                    (
                        pt.jac[0][1],
                        pt.jac[1][1],
                        sign * pt.jac[0][0],
                        sign * pt.jac[1][0],
                    )
                } else {
                    let sign = if fixed == 0.0 { 1.0 } else { -1.0 };
                    (
                        pt.jac[0][0],
                        pt.jac[1][0],
                        sign * pt.jac[0][1],
                        sign * pt.jac[1][1],
                    )
                };
                // n ds: the tangent turned a quarter, away from the interior.
                let (mut nx, mut nz) = (tz, -tx);
                if nx * ix + nz * iz > 0.0 {
                    (nx, nz) = (-nx, -nz);
                }
                if is_surface {
                    let dx = nz.abs();
                    surface[0] += w * f * dx;
                    surface[1] += w * pt.x * f * dx;
                    surface[2] += w * f * f * dx;
                } else {
                    wall[0] += w * f * nx;
                    wall[1] += w * f * nz;
                    wall[2] += w * f * (pt.x * nz - pt.z * nx);
                }
            }
        }
    };
    edge(&mut surface, &mut wall, true, s1, true);
    edge(&mut surface, &mut wall, true, s0, false);
    if map.far_edge_is_wall() {
        edge(&mut surface, &mut wall, false, t1, false);
    }
    if prob.baffle {
        edge(&mut surface, &mut wall, false, 0.0, false);
    }
    ModeIntegrals {
        lambda,
        area,
        surface,
        volume,
        wall,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_and_lobatto_rules_are_exact_where_they_should_be() {
        let (x, w) = gauss(5);
        // Exact to degree 9.
        let int: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(8)).sum();
        assert!((int - 2.0 / 9.0).abs() < 1e-15, "{int}");
        let l = lobatto(4);
        assert!((l[1] + (3.0f64 / 7.0).sqrt()).abs() < 1e-15, "{l:?}");
        assert!(l[2].abs() < 1e-15 && l[0] == -1.0 && l[4] == 1.0);
    }

    #[test]
    fn banded_cholesky_solves_a_laplacian() {
        let n = 50;
        let mut a = Banded::new(n, 2);
        for i in 0..n {
            a.add(i, i, 6.0);
            if i >= 1 {
                a.add(i, i - 1, -4.0);
            }
            if i >= 2 {
                a.add(i, i - 2, 1.0);
            }
        }
        let dense = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 6.0,
            1 => -4.0,
            2 => 1.0,
            _ => 0.0,
        });
        a.factorise().unwrap();
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut x = b.clone();
        a.solve(&mut x);
        let r = &dense * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b);
        assert!(r.amax() < 1e-9, "{}", r.amax());
    }
}
