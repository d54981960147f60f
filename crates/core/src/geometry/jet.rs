//! Second-order Taylor data of a quantity in the two free-surface angles `(alpha, beta)`.
//!
//! The sections' integrals come as partial derivatives in their own variables (a surface
//! offset, `tan alpha`, `tan beta`); composing them here with the chain rule turns them into
//! derivatives in the angles without writing each product rule out by hand.

/// A value with its gradient and Hessian in `(alpha, beta)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Jet {
    /// The value.
    pub v: f64,
    /// `[d/dalpha, d/dbeta]`.
    pub d: [f64; 2],
    /// `[d2/dalpha2, d2/dalpha dbeta, d2/dbeta2]`.
    pub h: [f64; 3],
}

/// The `(i, j)` index pairs of the Hessian entries, in the order of [`Jet::h`].
const PAIRS: [(usize, usize); 3] = [(0, 0), (0, 1), (1, 1)];

impl Jet {
    pub fn constant(v: f64) -> Self {
        Self {
            v,
            ..Self::default()
        }
    }

    /// `tan(angle)` as a jet in variable `index` (0: alpha, 1: beta).
    pub fn tangent(angle: f64, index: usize) -> Self {
        let t = angle.tan();
        let sec2 = 1.0 + t * t;
        let mut jet = Self::constant(t);
        jet.d[index] = sec2;
        jet.h[if index == 0 { 0 } else { 2 }] = 2.0 * sec2 * t;
        jet
    }

    pub fn scale(self, s: f64) -> Self {
        Self {
            v: self.v * s,
            d: self.d.map(|d| d * s),
            h: self.h.map(|h| h * s),
        }
    }

    pub fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: [self.d[0] + o.d[0], self.d[1] + o.d[1]],
            h: [self.h[0] + o.h[0], self.h[1] + o.h[1], self.h[2] + o.h[2]],
        }
    }

    pub fn sub(self, o: Self) -> Self {
        self.add(o.scale(-1.0))
    }

    pub fn mul(self, o: Self) -> Self {
        let mut h = [0.0; 3];
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            h[k] = self.h[k] * o.v + self.d[i] * o.d[j] + self.d[j] * o.d[i] + self.v * o.h[k];
        }
        Self {
            v: self.v * o.v,
            d: [
                self.d[0] * o.v + self.v * o.d[0],
                self.d[1] * o.v + self.v * o.d[1],
            ],
            h,
        }
    }

    /// `f(self)` for a function with value `f0`, slope `f1` and curvature `f2` at `self.v`.
    pub fn map(self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut h = [0.0; 3];
        for (k, &(i, j)) in PAIRS.iter().enumerate() {
            h[k] = f1 * self.h[k] + f2 * self.d[i] * self.d[j];
        }
        Self {
            v: f0,
            d: [f1 * self.d[0], f1 * self.d[1]],
            h,
        }
    }
}

/// Second-order data of a function of three variables at a point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Taylor3 {
    pub value: f64,
    pub grad: [f64; 3],
    /// Symmetric: `hess[i][j] = hess[j][i]`.
    pub hess: [[f64; 3]; 3],
}

impl Taylor3 {
    /// `F(inputs(alpha, beta))` by the chain rule.
    pub fn compose(&self, inputs: &[Jet; 3]) -> Jet {
        let mut out = Jet::constant(self.value);
        for (k, input) in inputs.iter().enumerate() {
            for i in 0..2 {
                out.d[i] += self.grad[k] * input.d[i];
            }
            for s in 0..3 {
                out.h[s] += self.grad[k] * input.h[s];
            }
        }
        for (s, &(i, j)) in PAIRS.iter().enumerate() {
            let mut acc = 0.0;
            for (k, a) in inputs.iter().enumerate() {
                for (l, b) in inputs.iter().enumerate() {
                    acc += self.hess[k][l] * a.d[i] * b.d[j];
                }
            }
            out.h[s] += acc;
        }
        out
    }

    /// The jet of the first variable `u(alpha, beta)` that keeps `F(u, inputs[1], inputs[2])`
    /// constant (implicit differentiation; `inputs[0]` is ignored, `grad[0]` must not vanish).
    pub fn implicit_first(&self, u: f64, inputs: &[Jet; 3]) -> Jet {
        let mut solved = Jet::constant(u);
        for i in 0..2 {
            solved.d[i] =
                -(self.grad[1] * inputs[1].d[i] + self.grad[2] * inputs[2].d[i]) / self.grad[0];
        }
        // With a zero Hessian for u, the composition's Hessian is what u's must cancel.
        let residual = self.compose(&[solved, inputs[1], inputs[2]]);
        for s in 0..3 {
            solved.h[s] = -residual.h[s] / self.grad[0];
        }
        solved
    }
}
