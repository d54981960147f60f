//! The first sloshing mode of a box, in closed form (potential flow), as the modal model's
//! equivalent pendulum of a plane: what the bounded pendulum of a rectangular compartment
//! swings (the finite elements of `fem` are for round sections).

use super::EquivalentPlane;

/// The first-mode pendulum of a box of in-plane length `length` and height `height` filled
/// to `fill`, for a liquid of `mass` (potential flow, the classic closed forms): with the
/// depth `h` and `x = pi h / length`, the sloshing mass `m_1 = m (8 / pi^3) (length / h)
/// tanh(x)`, the pendulum `r_1 = g / w_1^2 = length / (pi tanh(x))`, and its hinge at the
/// height of the sloshing force's moment with the bottom's pressure included,
/// `h [1 - (cosh(x) - 2) / (x sinh(x))]` above the bottom; the fixed mass keeps the
/// liquid's centre of gravity. Heights from the tank axis.
pub fn rectangular_plane(mass: f64, length: f64, height: f64, fill: f64) -> EquivalentPlane {
    use std::f64::consts::PI;
    let h = fill * height;
    let x = PI * h / length;
    let m1 = mass * 8.0 / PI.powi(3) * (length / h) * x.tanh();
    let r1 = length / (PI * x.tanh());
    let bottom = -0.5 * height;
    let z1 = bottom + h * (1.0 - (x.cosh() - 2.0) / (x * x.sinh()));
    let z_cg = bottom + 0.5 * h;
    let m0 = mass - m1;
    let fixed_mass_height = if m0 > 0.0 {
        (mass * z_cg - m1 * (z1 - r1)) / m0
    } else {
        z_cg
    };
    EquivalentPlane {
        sloshing_mass: m1,
        pendulum_length: r1,
        hinge_height: z1,
        fixed_mass: m0,
        fixed_mass_height,
    }
}
