use super::*;
use proptest::prelude::*;

pub(super) fn circle(diameter: f64, length: f64, fill: f64) -> CompartmentGeometry {
    CompartmentGeometry::new(SectionShape::Circle { diameter }, length, fill).unwrap()
}

pub(super) fn ellipse(width: f64, height: f64, length: f64, fill: f64) -> CompartmentGeometry {
    CompartmentGeometry::new(SectionShape::Ellipse { width, height }, length, fill).unwrap()
}

pub(super) fn rectangle(width: f64, height: f64, length: f64, fill: f64) -> CompartmentGeometry {
    CompartmentGeometry::new(SectionShape::Rectangle { width, height }, length, fill).unwrap()
}

/// Half the section's height, the unit of the tolerances.
pub(super) fn radius(g: &CompartmentGeometry) -> f64 {
    0.5 * g.section().size().1
}

/// A small deterministic generator (SplitMix64) for spread-out test states.
pub(super) struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The depth of a circular segment's centroid below the centre for the area fraction
/// `fill`, from its half-angle found by bisection: `4 R sin^3(t) / (3 (2t - sin 2t))`.
fn segment_depth(radius: f64, fill: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, std::f64::consts::PI);
    for _ in 0..200 {
        let t = 0.5 * (lo + hi);
        if (2.0 * t - (2.0 * t).sin()) / (2.0 * PI) < fill {
            lo = t;
        } else {
            hi = t;
        }
    }
    let t = 0.5 * (lo + hi);
    4.0 * radius * t.sin().powi(3) / (3.0 * (2.0 * t - (2.0 * t).sin()))
}

#[test]
fn rest_states_match_known_values() {
    for r in [0.3, 1.0, 1.25, 40.0] {
        let rest = circle(2.0 * r, 3.0 * r, 0.5).rest();
        assert_eq!(rest.centroid[0], 0.0);
        assert_eq!(rest.centroid[1], 0.0);
        assert!((rest.centroid[2] + 4.0 * r / (3.0 * PI)).abs() < 4e-16 * r);
        assert!(rest.surface_offset.abs() < 1e-16 * r);
        let w = rest.walls;
        assert!(w.shell && w.front_end && w.rear_end && !w.roof && !w.dry_bottom);
    }
    for fill in [0.001, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999] {
        let g = circle(2.4, 6.6, fill);
        let d = segment_depth(1.2, fill);
        assert!((g.rest().centroid[2] + d).abs() < 2e-14, "fill {fill}");
        // An ellipse's depth is that of the circle of its height.
        let e = ellipse(3.1, 2.4, 5.0, fill);
        assert!((e.rest().centroid[2] + d).abs() < 2e-14, "fill {fill}");
        let rect = rectangle(2.5, 1.8, 4.0, fill).rest();
        assert!((rect.centroid[2] - (-0.9 + fill * 0.9)).abs() < 5e-16);
        assert!((rect.surface_offset - (-0.9 + fill * 1.8)).abs() < 1e-15);
        assert_eq!(rect.centroid[..2], [0.0, 0.0]);
    }
}

#[test]
fn circle_segment_rotates_rigidly_when_level_along_x() {
    for fill in [0.01, 0.05, 0.2, 0.5, 0.63, 0.9, 0.99] {
        let g = circle(2.0, 4.0, fill);
        let d = -g.rest().centroid[2];
        for alpha in [-1.4, -0.7, -1e-9, 0.0, 1e-12, 0.2, 0.9, 1.4] {
            let s = g.liquid(alpha, 0.0).unwrap();
            let j = g.liquid_jet(alpha, 0.0).unwrap();
            for c in [s.centroid, j.state.centroid] {
                assert_eq!(c[0], 0.0);
                assert!((c[1] - d * alpha.sin()).abs() < 4e-16, "{fill} {alpha}");
                assert!((c[2] + d * alpha.cos()).abs() < 4e-16, "{fill} {alpha}");
            }
            // The circle's derivatives in alpha are those of the rotation.
            let ca = j.centroid_derivatives.alpha;
            assert!((ca[1] - d * alpha.cos()).abs() < 1e-15);
            assert!((ca[2] - d * alpha.sin()).abs() < 1e-15);
        }
    }
}

/// States spread over each section, fills and angles (avoiding the limits by `margin`).
pub(super) fn sample_geometries() -> Vec<CompartmentGeometry> {
    let mut out = Vec::new();
    for fill in [0.02, 0.15, 0.5, 0.77, 0.97] {
        out.push(circle(2.0, 3.0, fill));
        out.push(circle(2.4, 9.0, fill));
        out.push(circle(1.0, 0.4, fill));
        for aspect in [0.6, 1.2, 1.5] {
            out.push(ellipse(2.0 * aspect, 2.0, 4.0, fill));
        }
        out.push(rectangle(2.6, 2.0, 5.0, fill));
        out.push(rectangle(1.0, 2.0, 1.2, fill));
    }
    out
}

const ANGLES: [(f64, f64); 12] = [
    (0.0, 0.0),
    (0.3, 0.0),
    (0.0, 0.2),
    (0.25, 0.1),
    (-0.6, 0.03),
    (0.05, -0.5),
    (1.0, 0.7),
    (-1.3, -1.2),
    (0.4, 1.35),
    (1e-7, 2e-3),
    (0.8, -0.002),
    (-0.2, 0.9),
];

/// `[z0, c_x, c_y, c_z]`.
fn values(s: &LiquidState) -> [f64; 4] {
    [
        s.surface_offset,
        s.centroid[0],
        s.centroid[1],
        s.centroid[2],
    ]
}

fn first(j: &LiquidJet, beta: bool) -> [f64; 4] {
    let (z, c) = if beta {
        (
            j.surface_offset_derivatives.beta,
            j.centroid_derivatives.beta,
        )
    } else {
        (
            j.surface_offset_derivatives.alpha,
            j.centroid_derivatives.alpha,
        )
    };
    [z, c[0], c[1], c[2]]
}

/// Worst `|analytic - central difference| - 3 |FD(h) - FD(2h)|` (the differences' own error)
/// over the quantities, relative to the compartment's size; `None` when a wall changes
/// within the steps (the derivatives jump there).
fn difference_error(g: &CompartmentGeometry, alpha: f64, beta: f64) -> Option<(f64, f64)> {
    let h = 1e-5;
    let size = radius(g) + g.length();
    let jet = g.liquid_jet(alpha, beta).unwrap();
    let mut worst: (f64, f64) = (0.0, 0.0);
    for beta_dir in [false, true] {
        let at = |step: f64| {
            let (a, b) = if beta_dir {
                (alpha, beta + step)
            } else {
                (alpha + step, beta)
            };
            g.liquid_jet(a, b).unwrap()
        };
        let points = [at(-2.0 * h), at(-h), at(h), at(2.0 * h)];
        if points.iter().any(|p| p.state.walls != jet.state.walls) {
            return None;
        }
        let fd = |f: &dyn Fn(&LiquidJet) -> [f64; 4], step: f64, i: usize| {
            let (m, p) = if step == h { (1, 2) } else { (0, 3) };
            (f(&points[p])[i] - f(&points[m])[i]) / (2.0 * step)
        };
        let d = first(&jet, beta_dir);
        let second_along = |j: &LiquidJet, beta_of: bool| first(j, beta_of);
        for i in 0..4 {
            // First derivatives from the values.
            let v = |j: &LiquidJet| values(&j.state);
            let (f1, f2) = (fd(&v, h, i), fd(&v, 2.0 * h, i));
            worst.0 = worst
                .0
                .max(((d[i] - f1).abs() - 3.0 * (f1 - f2).abs()) / size);
            // Second derivatives from the analytic first derivatives, both orders for the mixed.
            for beta_of in [false, true] {
                let s = |j: &LiquidJet| second_along(j, beta_of);
                let (f1, f2) = (fd(&s, h, i), fd(&s, 2.0 * h, i));
                let exact = {
                    let dz = &jet.surface_offset_derivatives;
                    let dc = &jet.centroid_derivatives;
                    let (z, c) = match (beta_dir, beta_of) {
                        (false, false) => (dz.alpha_alpha, dc.alpha_alpha),
                        (true, true) => (dz.beta_beta, dc.beta_beta),
                        _ => (dz.alpha_beta, dc.alpha_beta),
                    };
                    [z, c[0], c[1], c[2]][i]
                };
                worst.1 = worst
                    .1
                    .max(((exact - f1).abs() - 3.0 * (f1 - f2).abs()) / size);
            }
        }
    }
    Some(worst)
}

#[test]
fn derivatives_match_central_differences() {
    let (mut checked, mut skipped) = (0, 0);
    let mut worst: (f64, f64) = (0.0, 0.0);
    for g in sample_geometries() {
        for &(alpha, beta) in &ANGLES {
            match difference_error(&g, alpha, beta) {
                Some(e) => {
                    checked += 1;
                    assert!(
                        e.0 < 1e-9 && e.1 < 1e-8,
                        "{:?} l {} f {} at ({alpha}, {beta}): {e:?}",
                        g.section(),
                        g.length(),
                        g.fill()
                    );
                    worst = (worst.0.max(e.0), worst.1.max(e.1));
                }
                None => skipped += 1,
            }
        }
    }
    eprintln!("finite differences: {checked} states, {skipped} at a wall change, worst {worst:?}");
    assert!(
        checked > 8 * skipped,
        "{checked} checked, {skipped} skipped"
    );
}

/// `n . c_a` and `n . c_b` relative to `|n| |c_a|`, `|n| |c_b|`.
fn metacentric_defect(g: &CompartmentGeometry, alpha: f64, beta: f64) -> f64 {
    let j = g.liquid_jet(alpha, beta).unwrap();
    let n = [-beta.tan(), -alpha.tan(), 1.0];
    let norm = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let dot = |v: &[f64; 3]| n.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    let mut worst = 0.0_f64;
    for v in [j.centroid_derivatives.alpha, j.centroid_derivatives.beta] {
        let scale = norm(&n) * norm(&v).max(1e-300 * radius(g));
        worst = worst.max(dot(&v).abs() / scale);
    }
    worst
}

#[test]
fn centroid_moves_along_the_free_surface() {
    for g in sample_geometries() {
        for &(alpha, beta) in &ANGLES {
            let defect = metacentric_defect(&g, alpha, beta);
            assert!(
                defect < 1e-12,
                "{:?} ({alpha}, {beta}): {defect:e}",
                g.section()
            );
        }
    }
}

#[test]
fn surface_offset_holds_the_volume() {
    let mut rng = Rng(7);
    let mut geometries = sample_geometries();
    for fill in [1e-9, 1e-6, 1e-3, 0.999, 0.999_999] {
        geometries.push(circle(2.0, 5.0, fill));
        geometries.push(ellipse(3.0, 2.0, 1.0, fill));
        geometries.push(rectangle(1.5, 2.0, 3.0, fill));
    }
    for g in geometries {
        for _ in 0..20 {
            let (alpha, beta) = (rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4));
            let s = g.liquid(alpha, beta).unwrap();
            let v = g.volume_below(s.surface_offset, alpha, beta).unwrap();
            assert!(
                (v - g.volume()).abs() < 1e-13 * g.section_area() * g.length(),
                "{:?} f {} ({alpha}, {beta}): {v} vs {}",
                g.section(),
                g.fill(),
                g.volume()
            );
            // The value-only path agrees with the jet's values.
            let j = g.liquid_jet(alpha, beta).unwrap();
            assert_eq!(j.state.walls, s.walls);
            for (a, b) in values(&j.state).iter().zip(values(&s)) {
                assert!((a - b).abs() < 1e-14 * (radius(&g) + g.length()));
            }
        }
    }
}

#[test]
fn empty_compartment_is_the_limit_of_small_fills() {
    let shapes = [
        SectionShape::Circle { diameter: 2.0 },
        SectionShape::Ellipse {
            width: 3.0,
            height: 2.0,
        },
        SectionShape::Rectangle {
            width: 3.0,
            height: 2.0,
        },
    ];
    for shape in shapes {
        let empty = CompartmentGeometry::new(shape, 4.0, 0.0).unwrap();
        let tiny = CompartmentGeometry::new(shape, 4.0, 1e-9).unwrap();
        assert_eq!(empty.volume(), 0.0);
        for (alpha, beta) in [(0.0, 0.0), (0.3, 0.0), (0.3, 0.2), (-0.7, -1.1), (0.0, 0.5)] {
            let e = empty.liquid_jet(alpha, beta).unwrap();
            let t = tiny.liquid(alpha, beta).unwrap();
            assert!(e.state.walls.dry_bottom && !e.state.walls.shell);
            for i in 0..3 {
                // The sliver's centroid tends to the support point; lengths are 2 and 4 m.
                assert!(
                    (e.state.centroid[i] - t.centroid[i]).abs() < 2e-2,
                    "{shape:?} {i}"
                );
            }
            assert!((e.state.surface_offset - t.surface_offset).abs() < 1e-2);
            assert!(metacentric_defect(&empty, alpha, beta) < 1e-14);
        }
        let face = empty.liquid(0.0, 0.0).unwrap();
        assert_eq!(face.centroid, [0.0, 0.0, -1.0]);
        assert_eq!(face.surface_offset, -1.0);
    }
    // A circle's support point under a lateral tilt, at the front end's bottom.
    let e = CompartmentGeometry::new(SectionShape::Circle { diameter: 2.0 }, 4.0, 0.0)
        .unwrap()
        .liquid(0.4, 0.1)
        .unwrap();
    assert!((e.centroid[0] - 2.0).abs() < 1e-15);
    assert!((e.centroid[1] - 0.4_f64.sin()).abs() < 1e-15);
    assert!((e.centroid[2] + 0.4_f64.cos()).abs() < 1e-15);
}

#[test]
fn errors_name_the_field_and_the_value() {
    let circle_of = |d: f64, l: f64, f: f64| {
        CompartmentGeometry::new(SectionShape::Circle { diameter: d }, l, f).unwrap_err()
    };
    let field_value = |e: GeometryError| match e {
        GeometryError::Parameter { field, value, .. } => (field, value),
        other => panic!("{other:?}"),
    };
    for f in [1.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
        let (field, value) = field_value(circle_of(2.0, 3.0, f));
        assert_eq!(field, "tank.fill");
        assert!(value.to_bits() == f.to_bits());
    }
    for d in [0.0, -2.0, f64::NAN, f64::NEG_INFINITY] {
        let e = circle_of(d, 3.0, 0.5);
        assert!(e.to_string().starts_with("tank.diameter = "), "{e}");
        assert_eq!(field_value(e).0, "tank.diameter");
    }
    assert_eq!(field_value(circle_of(2.0, 0.0, 0.5)), ("tank.length", 0.0));
    assert_eq!(field_value(circle_of(2.0, 3e7, 0.5)), ("tank.length", 3e7));
    for (w, h, field, value) in [
        (0.0, 2.0, "tank.width", 0.0),
        (2.0, -1.0, "tank.height", -1.0),
        (f64::INFINITY, 2.0, "tank.width", f64::INFINITY),
    ] {
        for shape in [
            SectionShape::Ellipse {
                width: w,
                height: h,
            },
            SectionShape::Rectangle {
                width: w,
                height: h,
            },
        ] {
            let e = CompartmentGeometry::new(shape, 3.0, 0.5).unwrap_err();
            assert_eq!(field_value(e), (field, value));
        }
    }
    let g = circle(2.0, 3.0, 0.5);
    for (alpha, beta, name, value) in [
        (1.41, 0.0, "alpha", 1.41),
        (0.0, -1.5, "beta", -1.5),
        (f64::NAN, 0.0, "alpha", f64::NAN),
        (0.0, f64::INFINITY, "beta", f64::INFINITY),
    ] {
        for e in [
            g.liquid(alpha, beta).unwrap_err(),
            g.liquid_jet(alpha, beta).unwrap_err(),
            g.volume_below(0.0, alpha, beta).unwrap_err(),
        ] {
            let GeometryError::Angle {
                angle,
                value: v,
                limit,
            } = e
            else {
                panic!("{e:?}");
            };
            assert_eq!((angle, limit), (name, MAX_SURFACE_ANGLE));
            assert_eq!(v.to_bits(), value.to_bits());
            assert!(e.to_string().starts_with(&format!("{name} = ")), "{e}");
        }
    }
    let e = g.volume_below(f64::NAN, 0.0, 0.0).unwrap_err();
    assert!(matches!(
        e,
        GeometryError::Parameter {
            field: "surface_offset",
            ..
        }
    ));
    // The crate's parameter error keeps the field and the value.
    let p: ParamError = circle_of(2.0, 3.0, 1.0).into();
    assert_eq!((p.field.as_str(), p.value), ("tank.fill", 1.0));
}

#[test]
fn segment_helpers() {
    let r = 1.7;
    assert_eq!(segment_area(r, -r), 0.0);
    assert!((segment_area(r, 2.0 * r) - PI * r * r).abs() < 1e-15 * r * r);
    assert!((segment_area(r, 0.0) - 0.5 * PI * r * r).abs() < 1e-15 * r * r);
    assert!((segment_centroid(r, 0.0) + 4.0 * r / (3.0 * PI)).abs() < 1e-15 * r);
    assert_eq!(segment_centroid(r, -r), -r);
    assert_eq!(segment_chord(r, 0.0), 2.0 * r);
    for fill in [1e-12, 1e-6, 0.01, 0.3, 0.5, 0.8, 0.999_999] {
        let p = segment_offset(r, fill);
        let area = segment_area(r, p);
        assert!(
            (area / (PI * r * r) - fill).abs() < 4e-16 * fill.max(1e-3),
            "{fill}"
        );
        if fill < 1e-9 {
            continue; // the area's rounding swamps a difference quotient of a sliver
        }
        // The chord is the area's derivative; the moment's derivative is p times it.
        let h = 1e-4 * (r - p.abs());
        let da = (segment_area(r, p + h) - segment_area(r, p - h)) / (2.0 * h);
        let dm = (segment_moment(r, p + h) - segment_moment(r, p - h)) / (2.0 * h);
        let chord = segment_chord(r, p);
        assert!((da / chord - 1.0).abs() < 1e-6, "{fill}: {da} vs {chord}");
        assert!((dm - p * chord).abs() < 1e-6 * r * chord, "{fill}");
    }
    // A sliver's area by the series: 4 sqrt(2) / 3 sqrt(r) u^(3/2) (1 - 3u / 20r) (a radius
    // of 2 keeps the offset's digits).
    let r = 2.0;
    for u in [1e-10, 1e-6, 1e-3] {
        let p = -r + u;
        let u = p + r; // exact (Sterbenz)
        let sliver = segment_area(r, p);
        let leading = 4.0 * 2f64.sqrt() / 3.0 * r.sqrt() * u.powf(1.5);
        assert!(
            (sliver / leading - 1.0 + 0.15 * u / r).abs() < 1e-5 * u,
            "{u}"
        );
    }
}

fn any_geometry() -> impl Strategy<Value = CompartmentGeometry> {
    (0..3usize, 0.4..3.0f64, 0.2..4.0f64, 0.005..0.995f64).prop_map(|(kind, aspect, l, f)| {
        match kind {
            0 => circle(2.0, 2.0 * l, f),
            1 => ellipse(2.0 * aspect, 2.0, 2.0 * l, f),
            _ => rectangle(2.0 * aspect, 2.0, 2.0 * l, f),
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn random_states_are_consistent(
        g in any_geometry(),
        alpha in -1.39..1.39f64,
        beta in -1.39..1.39f64,
    ) {
        let defect = metacentric_defect(&g, alpha, beta);
        prop_assert!(defect < 1e-11, "metacentric defect {defect:e}");
        let s = g.liquid(alpha, beta).unwrap();
        let v = g.volume_below(s.surface_offset, alpha, beta).unwrap();
        prop_assert!((v - g.volume()).abs() < 1e-13 * g.section_area() * g.length());
        if let Some(e) = difference_error(&g, alpha, beta) {
            prop_assert!(e.0 < 1e-9 && e.1 < 1e-8, "finite differences {e:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Extreme proportions and fills stay finite and keep the volume and the metacentric
    /// property.
    #[test]
    fn extreme_shapes_stay_consistent(
        kind in 0..3usize,
        log_aspect in -3.0..3.0f64,
        log_length in -3.0..3.0f64,
        fill in prop_oneof![1e-12..1e-6f64, 1e-6..0.999f64, 0.999..(1.0 - 1e-12)],
        alpha in prop_oneof![Just(0.0), -1.4..1.4f64, -1e-9..1e-9f64],
        beta in prop_oneof![Just(0.0), -1.4..1.4f64, -1e-9..1e-9f64],
    ) {
        let (w, l) = (2.0 * 10f64.powf(log_aspect), 2.0 * 10f64.powf(log_length));
        let g = match kind {
            0 => circle(2.0, l, fill),
            1 => ellipse(w, 2.0, l, fill),
            _ => rectangle(w, 2.0, l, fill),
        };
        let j = g.liquid_jet(alpha, beta).unwrap();
        let d = &j.centroid_derivatives;
        let all = [j.state.centroid, d.alpha, d.beta, d.alpha_alpha, d.alpha_beta, d.beta_beta];
        prop_assert!(all.iter().flatten().all(|x| x.is_finite()), "{j:?}");
        let c = j.state.centroid;
        prop_assert!(c[0].abs() <= 0.5 * l * (1.0 + 1e-12) && c[2].abs() <= 1.0 + 1e-12);
        let v = g.volume_below(j.state.surface_offset, alpha, beta).unwrap();
        prop_assert!(
            (v - g.volume()).abs() <= 1e-12 * g.section_area() * g.length(),
            "volume {v} vs {}", g.volume()
        );
        let defect = metacentric_defect(&g, alpha, beta);
        prop_assert!(defect < 1e-9, "metacentric defect {defect:e}");
    }
}
