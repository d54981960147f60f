//! The roof angle of a compartment: where the bounded pendulum of the linear slosh models
//! (the paper's and the modal one, docs/model.md §2 and §12) stops.
//!
//! A plane's pendulum stands for the free surface, normal to the effective gravity; it stops
//! at the surface angle at which the exact liquid region first wets the roof (§15's geometry;
//! 1.4 rad when it never does), where it takes Newton's impact with restitution `e`: the
//! candidate "modal pendulum bounded by the tank, with impacts that never add energy". The
//! pendulum itself is the vehicle's, [`crate::coupled::bounded::BoundedPlane`]; the
//! tank-response problem holds its chassis level ([`crate::coupled::held`]).

use crate::geometry::{CompartmentGeometry, MAX_SURFACE_ANGLE};

/// The smallest surface angle in `(0, 1.4]` (`alpha` when `lateral`, else `beta`) at which
/// the liquid region of `geometry` wets the roof; 1.4 when it never does. By bisection on the
/// geometry's wall contacts (wetting is monotone in the tilt for a convex section).
pub fn roof_angle(geometry: &CompartmentGeometry, lateral: bool) -> f64 {
    let wets = |angle: f64| {
        let (a, b) = if lateral { (angle, 0.0) } else { (0.0, angle) };
        geometry.liquid(a, b).map(|s| s.walls.roof).unwrap_or(true)
    };
    if !wets(MAX_SURFACE_ANGLE) {
        return MAX_SURFACE_ANGLE;
    }
    let (mut lo, mut hi) = (0.0, MAX_SURFACE_ANGLE);
    if wets(lo) {
        return 0.0;
    }
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if wets(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}
