//! The liquid of one tank compartment under a tilted free surface: surface offset, centroid,
//! their first and second derivatives in the surface's angles, and the walls it meets.
//!
//! Coordinates of a compartment: `x` along the tank axis (forward), `y` lateral, `z` up, the
//! origin at the compartment's centre on the axis. The compartment spans `|x| <= l/2` and its
//! cross-section `S` is a circle, an axis-centred ellipse (width `W` along `y`, height `H`) or
//! a rectangle `|y| <= W/2, |z| <= H/2` ([`SectionShape`]). For a fill `f` in `[0, 1)` and
//! free-surface angles `(alpha, beta)` relative to the tank (`alpha > 0`: the surface rises
//! toward `+y`; `beta > 0`: toward `+x`; `|alpha|, |beta| <= 1.4` rad) the liquid is
//!
//! ```text
//! { |x| <= l/2, (y, z) in S, z <= z0 + x tan(beta) + y tan(alpha) }
//! ```
//!
//! with the surface offset `z0` that holds the volume `f |S| l`. The plane may cut the shell,
//! either or both end walls, the roof and leave part of the bottom dry, in any combination
//! ([`WallContacts`]). [`CompartmentGeometry::liquid_jet`] returns `z0`, the centroid `c`
//! (relative to the compartment centre) and their derivatives `d/dalpha`, `d/dbeta`,
//! `d2/dalpha2`, `d2/dalpha dbeta`, `d2/dbeta2` in one pass; [`CompartmentGeometry::liquid`]
//! only `z0`, `c` and the walls. Both take no allocation and no trait object.
//!
//! # Method
//!
//! Each slice `x = const` holds the section cut by a straight line. In a circle of radius
//! `R` that is a circular segment at distance `p = P + k x` from the centre along the line's
//! normal (`P = z0 cos(alpha)`, `k = tan(beta) cos(alpha)`), so volume and centroid depend on
//! `(P, k)` alone: `c = (X(k), -N(k) sin(alpha), N(k) cos(alpha))`, `N` the centroid's
//! component along the normal. An ellipse is that circle scaled in `y` by `W/H` (the line's
//! slope becomes `tan(alpha') = (W/H) tan(alpha)`, `c_y` scales by `W/H`). Writing the
//! segment's area `A(p)`, chord `w = A'` and normal moment `m(p) = -(2/3)(R^2 - p^2)^{3/2}`
//! (`m' = p w`), the volume, the centroid and all their derivatives in `(P, k)` are, after
//! integration by parts, end values of `A` and `m` plus the moments `int xi^i w dx` (`i <= 2`)
//! and `int xi^i w' dx` (`i <= 3`) over the stretch where the plane cuts the circle, with
//! `xi` measured from that stretch's centre so that short stretches far from the
//! compartment's centre keep their digits:
//!
//! * when the stretch's half-range in `p` is at least `0.2 R`, from the closed-form
//!   antiderivatives of `p^j sqrt(R^2 - p^2)` (`p s + R^2 asin(p/R)`, `-(2/3) s^3`, ...);
//! * below that, where those differences would cancel as `tan(beta) -> 0`, by 12-point
//!   Gauss–Legendre quadrature in `x`, or, when the stretch comes within three half-ranges of
//!   the top or bottom, in `t = sqrt(distance to that point)`, a variable in which the
//!   integrands stay analytic (the square-root end behaviour at the top or bottom is removed,
//!   whether that point lies inside the stretch or just beyond it).
//!
//! The offset solves `V(P, k) = f |S| l` by Halley's method (`dV/dP = int w dx` is the free
//! surface's area per `cos(alpha)`, `d2V/dP2 = (w_b - w_a)/k` comes free) inside a bracket
//! that falls back to bisection, and the final evaluation, whose moments the result reuses,
//! checks the volume to rounding (refining by Newton if need be); it is exact without
//! iteration at `beta = 0` and when the plane sweeps the whole section inside the
//! compartment. The derivatives follow by implicit differentiation of the volume constraint
//! (in the frame of the cut stretch's centre, where only central moments appear) and the
//! chain rule through `k(alpha, beta)`. One evaluation takes `tan` of both angles, a square
//! root and an arctangent at each end of the cut stretch per solver step (about 2.6 steps on
//! average), and, for `|h| < 0.2 R`, 12 square roots per step.
//!
//! A rectangle's floor plan `|x| <= l/2, |y| <= W/2` carries liquid columns of height
//! `clamp(q, 0, H)`, `q` the surface's height above the bottom: the integrals are of
//! polynomials over the convex polygons `{0 < q < H}` (the free surface) and `{q >= H}` (full
//! columns), exact by the edge-midpoint rule on triangles, and, for second derivatives, along
//! the chords `q = 0` and `q = H` (exact by 2-point Gauss–Legendre). Its offset is exact
//! while the plane cuts neither the top nor the bottom face; otherwise Halley's method solves
//! the closed-form volume `l W E[clamp(q0 + g, 0, H)]`, `g = x tan(beta) + y tan(alpha)` having
//! a trapezoidal distribution over the floor plan (a piecewise cubic in `q0`, written without
//! cancellation).
//!
//! # Accuracy
//!
//! Everything is closed form except the quadrature of the circle's moments on short
//! stretches, whose integrands are analytic on Bernstein ellipses of parameter at least 4.08
//! (near the top or bottom) or 5.8 (elsewhere): the 12-point rule's error is below 3e-15
//! relative there. The closed forms lose up to `(R / h)^4` ulps on a stretch of half-range
//! `h >= 0.2 R` in `p`, i.e. at most about 1e-13 relative (in the second `beta`-derivatives;
//! the values lose at most `(R / h)^3`). Where the two meet they agree within 6e-14 (the
//! moments of the values) and 4e-13 (those of the second derivatives). The module's tests
//! compare with an independent nested adaptive Gauss–Kronrod integration of the region over
//! 1500 states of circles, ellipses (`W/H` = 0.6, 1.2, 1.5) and rectangles, fills 0.01..0.99
//! and angles up to 1.4 rad, among them 530 with roof contact, 472 with a dry bottom, 280 and
//! 261 with only the front or only the rear end crossed, 825 with both and 134 with neither:
//! the worst centroid error is 4.2e-15 R, the worst volume error of the returned plane 3.3e-15
//! relative. The derivatives agree with central finite differences within the differences'
//! own error, and the metacentric property (`c_alpha`, `c_beta` perpendicular to the surface
//! normal) holds to 1e-12 (1e-9 at extreme proportions and fills).
//!
//! # Special cases
//!
//! * `f = 0` (empty compartment): the volume is 0 and the centroid is defined as the limit
//!   `f -> 0+`, the point of the compartment lowest under the plane (its support point in the
//!   direction opposite to the surface normal `n = (-tan(beta), -tan(alpha), 1)`): the front
//!   or rear end's bottom for `beta != 0`, the middle of the bottom line at `beta = 0`; for a
//!   rectangle a corner, the centre of an edge or of the bottom face. `z0` is the offset at
//!   which the plane touches that point. The derivatives returned are those of this limit
//!   (for a circle or an ellipse the support point slides along the section with `alpha`;
//!   its `beta`-derivatives, and all of a rectangle's centroid derivatives, are zero).
//! * At rest (`alpha = beta = 0`) the centroid is `(0, 0, -d)`, `d` the depth of the
//!   segment's centroid below the axis (`4R/(3 pi)` for a half-full circle).
//!
//! # Cost
//!
//! Per evaluation, measured with `cargo bench -p slosh-core --bench geometry` (criterion's
//! median over 64 states spread over fills 0.05..0.95 and angles up to 1.2 rad, a quarter of
//! them with `|beta| < 0.02`, divided by 64), on the shared 2-core development machine while
//! other builds kept its load average near 6, so that the wall times include preemption; in
//! brackets the CPU time per evaluation of the same states (`perf stat` task-clock over 1.28
//! million evaluations):
//!
//! | section | `liquid_jet` | `liquid` |
//! |---|---|---|
//! | circle | 0.73 µs (0.36 µs CPU) | 0.49 µs (0.28 µs CPU) |
//! | ellipse | 0.60 µs (0.37 µs CPU) | 0.49 µs (0.29 µs CPU) |
//! | rectangle | 0.71 µs (0.40 µs CPU) | 0.44 µs (0.26 µs CPU) |
//!
//! ```
//! use slosh_core::geometry::{CompartmentGeometry, SectionShape};
//! use std::f64::consts::PI;
//!
//! // A half-full circular compartment of radius 1 m, 3 m long.
//! let tank = CompartmentGeometry::new(SectionShape::Circle { diameter: 2.0 }, 3.0, 0.5)?;
//! let rest = tank.rest();
//! assert!((rest.centroid[2] + 4.0 / (3.0 * PI)).abs() < 1e-15);
//!
//! // Tilted 0.3 rad sideways, the segment just rotates: c = d (0, sin, -cos).
//! let tilted = tank.liquid_jet(0.3, 0.0)?;
//! let d = 4.0 / (3.0 * PI);
//! assert!((tilted.state.centroid[1] - d * 0.3_f64.sin()).abs() < 1e-15);
//! // The centroid moves along the free surface (perpendicular to its normal).
//! let dc = tilted.centroid_derivatives.alpha;
//! assert!((-0.3_f64.tan() * dc[1] + dc[2]).abs() < 1e-15);
//! assert!(tilted.state.walls.front_end && !tilted.state.walls.roof);
//! # Ok::<(), slosh_core::geometry::GeometryError>(())
//! ```

mod circle;
mod jet;
mod rectangle;
mod round;

#[cfg(test)]
mod bruteforce;
#[cfg(test)]
mod tests;

use crate::error::{ParamError, shown};
use jet::Jet;
use rectangle::RectangularCompartment;
use round::RoundCompartment;
use std::f64::consts::PI;
use thiserror::Error;

/// The root of `value(x) = target` by Halley's method (`eval` gives the value and its first
/// and second derivatives) inside the bracket `(lo, hi)`, which every evaluation narrows and
/// into which a step that would leave it falls back to bisection. Converged when a step is
/// below `tolerance (1 + |x|)` (tested before the bracket: a step below an ulp would not
/// move `x`); after `max_iterations` the last iterate. Shared by the round and the
/// rectangular compartments' surface solves.
fn bracketed_halley(
    mut eval: impl FnMut(f64) -> (f64, f64, f64),
    target: f64,
    (mut lo, mut hi): (f64, f64),
    start: f64,
    tolerance: f64,
    max_iterations: usize,
) -> f64 {
    let mut x = start.clamp(lo, hi);
    for _ in 0..max_iterations {
        let (value, slope, curvature) = eval(x);
        let residual = value - target;
        if residual == 0.0 {
            return x;
        }
        if residual > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let newton = -residual / slope;
        let correction = 1.0 + 0.5 * newton * curvature / slope;
        let step = if correction > 0.5 {
            newton / correction
        } else {
            newton
        };
        if step.abs() <= tolerance * (1.0 + x.abs()) {
            return x + step;
        }
        x = if x + step > lo && x + step < hi {
            x + step
        } else {
            0.5 * (lo + hi)
        };
    }
    x
}

/// Largest admissible free-surface angle relative to the tank, rad (about 80 degrees).
pub const MAX_SURFACE_ANGLE: f64 = 1.4;

/// Largest ratio between a compartment's dimensions (and smallest, inverted): beyond it the
/// shape is no tank and the integrals' magnitudes would leave the floating-point range.
pub const MAX_ASPECT_RATIO: f64 = 1e6;

/// The cross-section of a tank and of each of its compartments, inner dimensions in m: the
/// one section type of the project (the tank's parameters, the exact geometry, the liquids).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionShape {
    /// A circle.
    Circle {
        /// Diameter `D`, m.
        diameter: f64,
    },
    /// An ellipse centred on the tank axis.
    Ellipse {
        /// Width `W` (along `y`), m.
        width: f64,
        /// Height `H` (along `z`), m.
        height: f64,
    },
    /// A rectangle `|y| <= W/2`, `|z| <= H/2`.
    Rectangle {
        /// Width `W` (along `y`), m.
        width: f64,
        /// Height `H` (along `z`), m.
        height: f64,
    },
}

impl SectionShape {
    /// The section's name in a study file: `circle`, `ellipse` or `rectangle`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Circle { .. } => "circle",
            Self::Ellipse { .. } => "ellipse",
            Self::Rectangle { .. } => "rectangle",
        }
    }

    /// `(width, height)`, m.
    pub fn size(&self) -> (f64, f64) {
        match *self {
            Self::Circle { diameter } => (diameter, diameter),
            Self::Ellipse { width, height } | Self::Rectangle { width, height } => (width, height),
        }
    }

    /// The section's area `|S|`, m^2.
    pub fn area(&self) -> f64 {
        let (w, h) = self.size();
        match self {
            Self::Rectangle { .. } => w * h,
            _ => PI * w * h / 4.0,
        }
    }
}

/// Why a geometry could not be built or evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A dimension or the fill is out of range or not finite.
    #[error("{field} = {}: expected {expected}", shown(*value))]
    Parameter {
        /// The parameter as a study file names it (`tank.fill`, `tank.diameter`, ...).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What would have been accepted.
        expected: &'static str,
    },
    /// A free-surface angle is not finite or beyond [`MAX_SURFACE_ANGLE`].
    #[error(
        "{angle} = {} rad: expected a finite free-surface angle with |{angle}| <= {limit} rad",
        shown(*value)
    )]
    Angle {
        /// `"alpha"` (lateral) or `"beta"` (longitudinal).
        angle: &'static str,
        /// The offending value, rad.
        value: f64,
        /// The admissible magnitude, rad.
        limit: f64,
    },
}

impl From<GeometryError> for ParamError {
    fn from(e: GeometryError) -> Self {
        match e {
            GeometryError::Parameter {
                field,
                value,
                expected,
            } => ParamError::new(field, value, expected),
            GeometryError::Angle {
                angle,
                value,
                limit,
            } => ParamError::new(
                angle,
                value,
                format!("a finite free-surface angle with |{angle}| <= {limit} rad"),
            ),
        }
    }
}

/// Which walls the free surface meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct WallContacts {
    /// The surface meets the shell: some slice is partly filled (for a rectangle: it meets a
    /// side wall `y = +-W/2`).
    pub shell: bool,
    /// The surface crosses the front end wall `x = +l/2` inside the section.
    pub front_end: bool,
    /// The surface crosses the rear end wall `x = -l/2` inside the section.
    pub rear_end: bool,
    /// The liquid reaches the roof: some slice is entirely full (for a rectangle: part of the
    /// top face is wet).
    pub roof: bool,
    /// Part of the bottom is dry: some slice is entirely empty (for a rectangle: part of the
    /// bottom face is exposed).
    pub dry_bottom: bool,
}

/// The liquid at one free-surface tilt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiquidState {
    /// The surface offset `z0`: the free surface's height on the tank axis at the
    /// compartment's centre, m.
    pub surface_offset: f64,
    /// The liquid's centroid `(c_x, c_y, c_z)` relative to the compartment's centre, m.
    pub centroid: [f64; 3],
    /// The walls the free surface meets.
    pub walls: WallContacts,
}

/// First and second derivatives of a quantity in the free-surface angles `(alpha, beta)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AngleDerivatives<T> {
    /// `d/dalpha`.
    pub alpha: T,
    /// `d/dbeta`.
    pub beta: T,
    /// `d2/dalpha2`.
    pub alpha_alpha: T,
    /// `d2/dalpha dbeta`.
    pub alpha_beta: T,
    /// `d2/dbeta2`.
    pub beta_beta: T,
}

/// The liquid at one tilt with the derivatives of `z0` (m/rad, m/rad^2) and of the centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiquidJet {
    /// The values.
    pub state: LiquidState,
    /// Derivatives of [`LiquidState::surface_offset`].
    pub surface_offset_derivatives: AngleDerivatives<f64>,
    /// Derivatives of [`LiquidState::centroid`], componentwise.
    pub centroid_derivatives: AngleDerivatives<[f64; 3]>,
}

/// The section in units of its half-height.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Normalised {
    /// A circle, or an ellipse `aspect = W/H` times wider than high.
    Round {
        compartment: RoundCompartment,
        aspect: f64,
    },
    Rectangle(RectangularCompartment),
}

/// A validated compartment: section, length and fill.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompartmentGeometry {
    section: SectionShape,
    length: f64,
    fill: f64,
    /// Half the section's height `R`, the unit of the normalised computation.
    scale: f64,
    normalised: Normalised,
    rest: LiquidState,
}

fn dimension(field: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(GeometryError::Parameter {
            field,
            value,
            expected: "a finite dimension > 0 m",
        })
    }
}

fn aspect(field: &'static str, value: f64, height: f64) -> Result<f64, GeometryError> {
    let ratio = value / height;
    if (1.0 / MAX_ASPECT_RATIO..=MAX_ASPECT_RATIO).contains(&ratio) {
        Ok(ratio)
    } else {
        Err(GeometryError::Parameter {
            field,
            value,
            expected: "a dimension within a factor 1e6 of the section's height",
        })
    }
}

fn angle(name: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.abs() <= MAX_SURFACE_ANGLE {
        Ok(value)
    } else {
        Err(GeometryError::Angle {
            angle: name,
            value,
            limit: MAX_SURFACE_ANGLE,
        })
    }
}

impl CompartmentGeometry {
    /// Validates the section, the length `l` (m) and the volume fill `f` in `[0, 1)`; errors
    /// name the field (`tank.fill`, `tank.diameter`, `tank.width`, `tank.height`,
    /// `tank.length`) and its value.
    pub fn new(section: SectionShape, length: f64, fill: f64) -> Result<Self, GeometryError> {
        let (width, height) = match section {
            SectionShape::Circle { diameter } => {
                let d = dimension("tank.diameter", diameter)?;
                (d, d)
            }
            SectionShape::Ellipse { width, height } | SectionShape::Rectangle { width, height } => {
                (
                    dimension("tank.width", width)?,
                    dimension("tank.height", height)?,
                )
            }
        };
        dimension("tank.length", length)?;
        if !(fill.is_finite() && (0.0..1.0).contains(&fill)) {
            return Err(GeometryError::Parameter {
                field: "tank.fill",
                value: fill,
                expected: "a volume fraction in [0, 1)",
            });
        }
        let scale = 0.5 * height;
        // Lengths in units of R = H/2: l/2 -> l/H, W/2 -> W/H.
        let half_length = aspect("tank.length", length, height)?;
        let half_width = aspect("tank.width", width, height)?;
        let normalised = match section {
            SectionShape::Rectangle { .. } => {
                Normalised::Rectangle(RectangularCompartment::new(half_length, half_width, fill))
            }
            _ => Normalised::Round {
                compartment: RoundCompartment::new(half_length, fill),
                aspect: half_width,
            },
        };
        let mut geometry = Self {
            section,
            length,
            fill,
            scale,
            normalised,
            rest: LiquidState {
                surface_offset: 0.0,
                centroid: [0.0; 3],
                walls: WallContacts::default(),
            },
        };
        geometry.rest = geometry.evaluate(0.0, 0.0);
        Ok(geometry)
    }

    /// The section.
    pub fn section(&self) -> SectionShape {
        self.section
    }

    /// The compartment's length `l`, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The volume fill `f`.
    pub fn fill(&self) -> f64 {
        self.fill
    }

    /// The section's area `|S|`, m^2.
    pub fn section_area(&self) -> f64 {
        self.section.area()
    }

    /// The liquid's volume `f |S| l`, m^3.
    pub fn volume(&self) -> f64 {
        self.fill * self.section_area() * self.length
    }

    /// The liquid at rest (`alpha = beta = 0`), computed once by [`CompartmentGeometry::new`].
    pub fn rest(&self) -> LiquidState {
        self.rest
    }

    /// `z0`, the centroid and the walls at the free-surface angles `(alpha, beta)`, rad.
    pub fn liquid(&self, alpha: f64, beta: f64) -> Result<LiquidState, GeometryError> {
        let (alpha, beta) = (angle("alpha", alpha)?, angle("beta", beta)?);
        Ok(self.evaluate(alpha, beta))
    }

    /// [`CompartmentGeometry::liquid`] with the first and second derivatives of `z0` and of
    /// the centroid in `(alpha, beta)`.
    pub fn liquid_jet(&self, alpha: f64, beta: f64) -> Result<LiquidJet, GeometryError> {
        let (alpha, beta) = (angle("alpha", alpha)?, angle("beta", beta)?);
        let ta = Jet::tangent(alpha, 0);
        let tb = Jet::tangent(beta, 1);
        let ([z0, cx, cy, cz], walls) = match &self.normalised {
            Normalised::Round {
                compartment,
                aspect,
            } => {
                let (jets, walls) = compartment.jet(ta.scale(*aspect), tb);
                let [z0, cx, cy, cz] = jets;
                ([z0, cx, cy.scale(*aspect), cz], walls)
            }
            Normalised::Rectangle(compartment) => compartment.jet(ta, tb),
        };
        let r = self.scale;
        let pick = |f: fn(&Jet) -> f64| [f(&cx) * r, f(&cy) * r, f(&cz) * r];
        Ok(LiquidJet {
            state: LiquidState {
                surface_offset: z0.v * r,
                centroid: pick(|j| j.v),
                walls,
            },
            surface_offset_derivatives: AngleDerivatives {
                alpha: z0.d[0] * r,
                beta: z0.d[1] * r,
                alpha_alpha: z0.h[0] * r,
                alpha_beta: z0.h[1] * r,
                beta_beta: z0.h[2] * r,
            },
            centroid_derivatives: AngleDerivatives {
                alpha: pick(|j| j.d[0]),
                beta: pick(|j| j.d[1]),
                alpha_alpha: pick(|j| j.h[0]),
                alpha_beta: pick(|j| j.h[1]),
                beta_beta: pick(|j| j.h[2]),
            },
        })
    }

    /// The volume below the plane `z = surface_offset + x tan(beta) + y tan(alpha)` inside the
    /// compartment, m^3 (by the same closed forms; for checks and statics).
    pub fn volume_below(
        &self,
        surface_offset: f64,
        alpha: f64,
        beta: f64,
    ) -> Result<f64, GeometryError> {
        let (alpha, beta) = (angle("alpha", alpha)?, angle("beta", beta)?);
        if !surface_offset.is_finite() {
            return Err(GeometryError::Parameter {
                field: "surface_offset",
                value: surface_offset,
                expected: "a finite offset, m",
            });
        }
        let r = self.scale;
        let (ta, tb) = (alpha.tan(), beta.tan());
        let z0 = surface_offset / r;
        let normalised = match &self.normalised {
            Normalised::Round {
                compartment,
                aspect,
            } => {
                let cos = 1.0 / (aspect * ta).hypot(1.0);
                compartment.volume_below(z0 * cos, tb * cos) * aspect
            }
            Normalised::Rectangle(compartment) => compartment.volume_below(z0, ta, tb),
        };
        Ok(normalised * r * r * r)
    }

    fn evaluate(&self, alpha: f64, beta: f64) -> LiquidState {
        let (ta, tb) = (alpha.tan(), beta.tan());
        let (z0, [cx, cy, cz], walls) = match &self.normalised {
            Normalised::Round {
                compartment,
                aspect,
            } => {
                let (z0, [cx, cy, cz], walls) = compartment.state(ta * aspect, tb);
                (z0, [cx, cy * aspect, cz], walls)
            }
            Normalised::Rectangle(compartment) => compartment.state(ta, tb),
        };
        let r = self.scale;
        LiquidState {
            surface_offset: z0 * r,
            centroid: [cx * r, cy * r, cz * r],
            walls,
        }
    }
}

/// Area of the part of a circle of `radius` below a straight line at signed distance
/// `offset` from its centre (the segment on the side the line's normal points away from):
/// 0 for `offset <= -radius`, `pi radius^2` for `offset >= radius`. Accurate to rounding for
/// slivers too (series below a central angle of 1 rad).
pub fn segment_area(radius: f64, offset: f64) -> f64 {
    radius * radius * circle::Chord::at(offset / radius).area
}

/// First moment of that segment about the circle's centre, along the line's normal:
/// `-(2/3)(radius^2 - offset^2)^{3/2}` (0 outside the circle).
pub fn segment_moment(radius: f64, offset: f64) -> f64 {
    radius * radius * radius * circle::Chord::at(offset / radius).moment()
}

/// Signed position of that segment's centroid along the line's normal (moment over area):
/// `-4 radius / (3 pi)` for a half circle, tending to `-radius` for a vanishing segment and
/// 0 for the full circle.
pub fn segment_centroid(radius: f64, offset: f64) -> f64 {
    let chord = circle::Chord::at(offset / radius);
    if chord.area == 0.0 {
        -radius
    } else {
        radius * chord.moment() / chord.area
    }
}

/// Length of the chord at signed distance `offset` from the centre, `2 sqrt(radius^2 -
/// offset^2)` (0 outside the circle).
pub fn segment_chord(radius: f64, offset: f64) -> f64 {
    2.0 * radius * circle::Chord::at(offset / radius).s
}

/// The signed offset of the line below which a circle of `radius` holds the area fraction
/// `fill` (in `[0, 1]`): `-radius` for 0, 0 for one half, `radius` for 1.
pub fn segment_offset(radius: f64, fill: f64) -> f64 {
    radius * circle::unit_offset_for_fill(fill.clamp(0.0, 1.0))
}
