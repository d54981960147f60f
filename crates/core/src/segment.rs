//! Circular segments: the area of a circle below a chord as a function of its angle, and the
//! angle that holds a given fill. The geometry that the tank's pendulum ([`crate::tank`]) and
//! the modal model's sections ([`crate::modal`]) share, below both.

use std::f64::consts::PI;

/// `alpha - sin(alpha)`, by its Taylor series for small angles, where the difference would
/// cancel to nothing (below `alpha = 0.01`, a fill of about 3e-8).
pub(crate) fn angle_minus_sine(alpha: f64) -> f64 {
    if alpha < 1e-2 {
        let a2 = alpha * alpha;
        alpha * a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0))
    } else {
        alpha - alpha.sin()
    }
}

/// Segment angle `alpha` (rad) of a circular segment holding `fill` of the circle's area:
/// solves `alpha - sin(alpha) = 2 pi fill` by safeguarded Newton iteration.
pub(crate) fn segment_angle(fill: f64) -> f64 {
    let target = 2.0 * PI * fill;
    if fill < 1e-9 {
        // A sliver (alpha < 0.003): invert the series of `angle_minus_sine` by fixed point,
        // where Newton's `alpha - sin(alpha)` would cancel.
        let mut alpha = (6.0 * target).cbrt();
        for _ in 0..4 {
            let a2 = alpha * alpha;
            alpha = (6.0 * target / (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0))).cbrt();
        }
        return alpha;
    }
    let (mut lo, mut hi) = (0.0_f64, 2.0 * PI);
    let mut alpha = PI * fill.cbrt().min(1.0) + PI * (fill - 0.5).max(0.0); // rough start
    for _ in 0..100 {
        let g = alpha - alpha.sin() - target;
        if g > 0.0 {
            hi = alpha;
        } else {
            lo = alpha;
        }
        let dg = 1.0 - alpha.cos();
        let mut next = alpha - g / dg;
        if !(next > lo && next < hi && next.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        if (next - alpha).abs() <= 1e-15 * alpha.max(1.0) {
            return next;
        }
        alpha = next;
    }
    alpha
}
