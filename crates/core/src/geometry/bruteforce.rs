//! An independent reference for the tests: the liquid's volume and first moments by nested
//! adaptive Gauss–Kronrod (7/15) quadrature, over `x` of the slices and over the height of
//! each slice of the liquid's chord in `y`, with breakpoints where the integrands have kinks
//! or end singularities. It uses none of the closed forms of the module: only the chord of
//! the section at a height and where a straight line crosses the section's boundary.

use super::SectionShape;

/// Kronrod nodes (the 15-point rule's positive half, descending) and weights, and the
/// embedded 7-point Gauss weights for the odd-indexed nodes (QUADPACK's `qk15`).
const KRONROD_NODES: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const KRONROD_WEIGHTS: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const GAUSS_WEIGHTS: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// `int_a^b f` for a vector-valued `f` by adaptive bisection until the Gauss–Kronrod
/// difference of every component is below `tolerance` (split along the subintervals).
pub fn integrate<const N: usize>(
    f: &mut impl FnMut(f64) -> [f64; N],
    breaks: &[f64],
    tolerance: f64,
) -> [f64; N] {
    let mut points: Vec<f64> = breaks.iter().copied().filter(|x| x.is_finite()).collect();
    points.sort_by(f64::total_cmp);
    points.dedup();
    let total = points[points.len() - 1] - points[0];
    let mut sum = [0.0; N];
    for pair in points.windows(2) {
        if pair[1] > pair[0] {
            let part = adapt(
                f,
                pair[0],
                pair[1],
                tolerance * (pair[1] - pair[0]) / total,
                1e-12 * total,
            );
            for (s, p) in sum.iter_mut().zip(part) {
                *s += p;
            }
        }
    }
    sum
}

fn adapt<const N: usize>(
    f: &mut impl FnMut(f64) -> [f64; N],
    a: f64,
    b: f64,
    tolerance: f64,
    min_width: f64,
) -> [f64; N] {
    let (kronrod, gauss) = rule(f, a, b);
    let error = kronrod
        .iter()
        .zip(&gauss)
        .map(|(k, g)| (k - g).abs())
        .fold(0.0, f64::max);
    // The width floor only guards against an integrand whose rounding exceeds the tolerance.
    if error <= tolerance || b - a <= min_width {
        return kronrod;
    }
    let mid = 0.5 * (a + b);
    let left = adapt(f, a, mid, 0.5 * tolerance, min_width);
    let right = adapt(f, mid, b, 0.5 * tolerance, min_width);
    std::array::from_fn(|i| left[i] + right[i])
}

fn rule<const N: usize>(
    f: &mut impl FnMut(f64) -> [f64; N],
    a: f64,
    b: f64,
) -> ([f64; N], [f64; N]) {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let mut kronrod = [0.0; N];
    let mut gauss = [0.0; N];
    for (i, (&x, &w)) in KRONROD_NODES.iter().zip(&KRONROD_WEIGHTS).enumerate() {
        let sides: &[f64] = if x == 0.0 { &[0.0] } else { &[-1.0, 1.0] };
        for &side in sides {
            let v = f(mid + side * x * half);
            for n in 0..N {
                kronrod[n] += w * half * v[n];
                if i % 2 == 1 {
                    gauss[n] += GAUSS_WEIGHTS[i / 2] * half * v[n];
                }
            }
        }
    }
    (kronrod, gauss)
}

/// Volume and first moments `[V, M_x, M_y, M_z]` of `{|x| <= l/2, (y, z) in S, z <= z0 + x
/// tan(beta) + y tan(alpha)}`, to about `1e-13` relative.
pub fn liquid_moments(
    section: SectionShape,
    length: f64,
    surface_offset: f64,
    alpha: f64,
    beta: f64,
) -> [f64; 4] {
    let (width, height) = section.size();
    let (a, b) = (0.5 * width, 0.5 * height);
    let (ta, tb) = (alpha.tan(), beta.tan());
    let half_length = 0.5 * length;
    let rectangle = matches!(section, SectionShape::Rectangle { .. });
    // Lines z = s + y ta that touch the section (round) or pass its corners (rectangle).
    let critical: Vec<f64> = if rectangle {
        vec![b + a * ta, b - a * ta, -b + a * ta, -b - a * ta]
    } else {
        let reach = (b * b + a * a * ta * ta).sqrt();
        vec![reach, -reach]
    };
    let mut x_breaks = vec![-half_length, half_length];
    if tb != 0.0 {
        for s in &critical {
            let x = (s - surface_offset) / tb;
            if x.abs() < half_length {
                x_breaks.push(x);
            }
        }
    }
    let area_scale = section.area();
    let mut slice = |x: f64| {
        let s = surface_offset + x * tb;
        // The slices an order of magnitude tighter than the whole, so that the outer
        // refinement never chases their noise.
        let [area, my, mz] = slice_moments(rectangle, a, b, ta, s, 2e-15 * area_scale);
        [area, x * area, my, mz]
    };
    integrate(&mut slice, &x_breaks, 5e-14 * area_scale * length)
}

/// Area and moments `[A, M_y, M_z]` of `{(y, z) in S, z <= s + y ta}`: over `y` of the
/// liquid column, from the section's bottom up to the line or its top (no division by
/// `ta`, so the integrand stays well-conditioned for a nearly level line).
pub fn slice_moments(rectangle: bool, a: f64, b: f64, ta: f64, s: f64, tolerance: f64) -> [f64; 3] {
    let column = |y: f64, half: f64| -> [f64; 3] {
        let top = (s + y * ta).min(half);
        if top <= -half {
            return [0.0; 3];
        }
        let len = top + half;
        [len, y * len, 0.5 * (top * top - half * half)]
    };
    if rectangle {
        let mut breaks = vec![-a, a];
        if ta != 0.0 {
            for level in [-b, b] {
                let y = (level - s) / ta;
                if y.abs() < a {
                    breaks.push(y);
                }
            }
        }
        integrate(&mut |y| column(y, b), &breaks, tolerance)
    } else {
        // y = -a cos(phi): the ellipse's half-height b sin(phi) and dy = a sin(phi) dphi are
        // smooth where y would meet the square-root ends.
        let mut breaks = vec![0.0, std::f64::consts::PI];
        // Where z = s + y ta meets y^2/a^2 + z^2/b^2 = 1.
        let qa = 1.0 / (a * a) + ta * ta / (b * b);
        let qb = 2.0 * s * ta / (b * b);
        let qc = s * s / (b * b) - 1.0;
        let disc = qb * qb - 4.0 * qa * qc;
        if disc > 0.0 {
            for sign in [-1.0, 1.0] {
                let y = (-qb + sign * disc.sqrt()) / (2.0 * qa);
                breaks.push((-y / a).clamp(-1.0, 1.0).acos());
            }
        }
        let mut f = |phi: f64| {
            let (sin, cos) = phi.sin_cos();
            column(-a * cos, b * sin).map(|c| c * a * sin)
        };
        integrate(&mut f, &breaks, tolerance)
    }
}

#[cfg(test)]
mod comparison {
    use super::super::tests::{Rng, circle, ellipse, radius, rectangle};
    use super::super::{CompartmentGeometry, SectionShape, WallContacts};
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn reference_reproduces_known_values() {
        // Half-full circle at rest, and a rectangle's tilted layer.
        let [v, mx, my, mz] =
            liquid_moments(SectionShape::Circle { diameter: 2.0 }, 3.0, 0.0, 0.0, 0.0);
        assert!((v - 1.5 * PI).abs() < 1e-13);
        assert!(mx.abs() < 1e-13 && my.abs() < 1e-13);
        assert!((mz / v + 4.0 / (3.0 * PI)).abs() < 1e-13);
        let rect = SectionShape::Rectangle {
            width: 2.0,
            height: 2.0,
        };
        let [v, _, my, mz] = liquid_moments(rect, 2.0, 0.0, 0.3, 0.2);
        assert!((v - 4.0).abs() < 1e-13);
        // Column of height 1 + y tan(alpha) over |y| <= 1: M_y = (2/3) tan(alpha) * 2.
        assert!((my - 4.0 / 3.0 * 0.3_f64.tan()).abs() < 1e-13);
        let t = 0.3_f64.tan();
        let t2 = 0.2_f64.tan();
        // M_z = int ((q - 1)^2 - 1) / 2 with q - 1 = x t2 + y t over [-1, 1]^2.
        let expected = 0.5 * (4.0 / 3.0 * (t * t + t2 * t2) - 4.0);
        assert!((mz - expected).abs() < 1e-13);
    }

    /// Walls by the reference: end slices by their liquid area, a rectangle's faces by the
    /// surface's height at its corners. `None` when a contact is within rounding of changing.
    fn reference_walls(
        g: &CompartmentGeometry,
        z0: f64,
        alpha: f64,
        beta: f64,
    ) -> Option<WallContacts> {
        let section = g.section();
        let (width, height) = section.size();
        let (a, b) = (0.5 * width, 0.5 * height);
        let (ta, tb) = (alpha.tan(), beta.tan());
        let l = 0.5 * g.length();
        let full = section.area();
        let rectangle = matches!(section, SectionShape::Rectangle { .. });
        let margin = 1e-9;
        let fraction =
            |x: f64| slice_moments(rectangle, a, b, ta, z0 + x * tb, 1e-15 * full)[0] / full;
        let (front, rear) = (fraction(l), fraction(-l));
        let partial = |f: f64| f > margin && f < 1.0 - margin;
        let ambiguous = |f: f64| {
            (f - margin).abs() < margin
                || (1.0 - margin - f).abs() < margin
                || f.abs() < margin
                || (1.0 - f).abs() < margin
        };
        if [front, rear]
            .iter()
            .any(|&f| ambiguous(f) && f != 0.0 && f != 1.0)
        {
            return None;
        }
        let mut walls = WallContacts {
            shell: true,
            front_end: partial(front),
            rear_end: partial(rear),
            roof: front.max(rear) >= 1.0 - margin,
            dry_bottom: front.min(rear) <= margin,
        };
        if rectangle {
            let q = |x: f64, y: f64| z0 + x * tb + y * ta + b;
            let corners = [q(-l, -a), q(l, -a), q(l, a), q(-l, a)];
            if corners
                .iter()
                .any(|&c| c.abs() < 1e-9 || (c - height).abs() < 1e-9)
            {
                return None;
            }
            let crosses = |u: f64, v: f64| u.max(v) > 0.0 && u.min(v) < height;
            walls.shell = crosses(corners[0], corners[1]) || crosses(corners[3], corners[2]);
            walls.roof = corners.iter().any(|&c| c > height);
            walls.dry_bottom = corners.iter().any(|&c| c < 0.0);
        }
        Some(walls)
    }

    #[derive(Debug, Default)]
    struct Counts {
        cases: usize,
        roof: usize,
        dry_bottom: usize,
        front_only: usize,
        rear_only: usize,
        both_ends: usize,
        no_end: usize,
    }

    fn geometries(rng: &mut Rng, fill: f64) -> Vec<CompartmentGeometry> {
        let length = [1.0, 4.0, 10.0][(rng.uniform(0.0, 3.0) as usize).min(2)];
        vec![
            circle(2.0, length, fill),
            ellipse(1.2, 2.0, length, fill),
            ellipse(2.4, 2.0, length, fill),
            ellipse(3.0, 2.0, length, fill),
            rectangle(2.6, 2.0, length, fill),
            rectangle(1.2, 2.0, length, fill),
        ]
    }

    const CASES: usize = 250;

    #[test]
    fn closed_forms_agree_with_brute_force_integration() {
        let mut rng = Rng(2024);
        let mut counts = Counts::default();
        let (mut worst_centroid, mut worst_volume) = (0.0_f64, 0.0_f64);
        let mut worst_case = String::new();
        for case in 0..CASES {
            // Fills spread to both ends, angles over the whole range with some near 0.
            let fill = match case % 4 {
                0 => rng.uniform(0.01, 0.05),
                1 => rng.uniform(0.95, 0.99),
                _ => rng.uniform(0.01, 0.99),
            };
            let small = |rng: &mut Rng| {
                let m = 10f64.powf(rng.uniform(-7.0, -1.0));
                if rng.uniform(0.0, 1.0) < 0.5 { m } else { -m }
            };
            let alpha = match case % 5 {
                0 => 0.0,
                1 => small(&mut rng),
                _ => rng.uniform(-1.4, 1.4),
            };
            let beta = match case % 7 {
                0 => 0.0,
                1 | 2 => small(&mut rng),
                _ => rng.uniform(-1.4, 1.4),
            };
            for g in geometries(&mut rng, fill) {
                let state = g.liquid(alpha, beta).unwrap();
                if std::env::var("GEOM_DEBUG").is_ok() {
                    eprintln!(
                        "case {case} {:?} l {} f {fill} a {alpha} b {beta} z0 {}",
                        g.section(),
                        g.length(),
                        state.surface_offset
                    );
                }
                let [v, mx, my, mz] =
                    liquid_moments(g.section(), g.length(), state.surface_offset, alpha, beta);
                let r = radius(&g);
                let volume_error = (v / g.volume() - 1.0).abs();
                let centroid_error = [mx / v, my / v, mz / v]
                    .iter()
                    .zip(state.centroid)
                    .map(|(a, b)| (a - b).abs() / r)
                    .fold(0.0, f64::max);
                if centroid_error > worst_centroid {
                    worst_case = format!(
                        "{:?} l {} f {fill} alpha {alpha} beta {beta} {:?}",
                        g.section(),
                        g.length(),
                        state.walls
                    );
                }
                worst_centroid = worst_centroid.max(centroid_error);
                worst_volume = worst_volume.max(volume_error);
                // The brief asks for 1e-9 R; both agree to the reference's own accuracy.
                assert!(
                    centroid_error < 1e-11 && volume_error < 1e-11,
                    "{:?} l {} f {fill} ({alpha}, {beta}): centroid {centroid_error:e} R, \
                     volume {volume_error:e}",
                    g.section(),
                    g.length()
                );
                if let Some(walls) = reference_walls(&g, state.surface_offset, alpha, beta) {
                    assert_eq!(
                        walls,
                        state.walls,
                        "{:?} f {fill} ({alpha}, {beta})",
                        g.section()
                    );
                }
                let w = state.walls;
                counts.cases += 1;
                counts.roof += w.roof as usize;
                counts.dry_bottom += w.dry_bottom as usize;
                counts.front_only += (w.front_end && !w.rear_end) as usize;
                counts.rear_only += (w.rear_end && !w.front_end) as usize;
                counts.both_ends += (w.front_end && w.rear_end) as usize;
                counts.no_end += (!w.front_end && !w.rear_end) as usize;
            }
        }
        eprintln!(
            "brute force: {counts:?}; worst centroid {worst_centroid:e} R ({worst_case}), \
             worst volume {worst_volume:e}"
        );
        for (name, n) in [
            ("roof", counts.roof),
            ("dry bottom", counts.dry_bottom),
            ("front end only", counts.front_only),
            ("rear end only", counts.rear_only),
            ("both ends", counts.both_ends),
            ("no end", counts.no_end),
        ] {
            assert!(n >= 20, "only {n} cases with {name}: {counts:?}");
        }
        assert!(counts.cases >= 6 * CASES);
    }
}
