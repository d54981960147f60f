//! The sloshing-mode solver against published values, the limits of shallow and full
//! tanks, and the fill table against direct solves.

use slosh_core::modal::{FillTable, ModalGeometry, fill_table, solve, table::FILL_RANGE};

fn circle(diameter: f64) -> ModalGeometry {
    ModalGeometry::new(diameter, diameter, false, 6.0).unwrap()
}

#[test]
fn the_half_full_circle_matches_the_published_values() {
    // Budiansky (1960): w^2 R / g = 1.355727; first-mode mass 0.5692 m_l; r_1 = 0.73761 R.
    for radius in [0.5, 1.0, 1.2] {
        let m = solve(&circle(2.0 * radius), 0.5).unwrap();
        let lr = m.roll.lambda * radius;
        assert!((lr / 1.355727 - 1.0).abs() < 1e-5, "w^2 R / g = {lr}");
        assert!(
            (m.roll.mass_fraction - 0.5692).abs() < 1e-4,
            "{}",
            m.roll.mass_fraction
        );
        let r1 = m.roll.pendulum_length() / radius;
        assert!((r1 - 0.73761).abs() < 1e-5, "r_1 / R = {r1}");
    }
}

#[test]
fn on_a_circle_the_lateral_pendulum_hangs_from_the_axis_at_every_fill() {
    let g = circle(2.4);
    for i in 1..20 {
        let fill = 0.05 * i as f64;
        let m = solve(&g, fill).unwrap();
        assert!(
            m.roll.hinge_height.abs() < 1e-12,
            "fill {fill}: {}",
            m.roll.hinge_height
        );
    }
}

#[test]
fn an_ellipse_hinge_is_off_the_axis_and_a_wide_ellipse_sloshes_slower() {
    let wide = ModalGeometry::new(3.0, 2.0, false, 6.0).unwrap();
    let round = circle(2.0);
    let (w, c) = (solve(&wide, 0.5).unwrap(), solve(&round, 0.5).unwrap());
    assert!(w.roll.hinge_height.abs() > 1e-3, "{}", w.roll.hinge_height);
    assert!(w.roll.lambda < c.roll.lambda);
    assert!(w.roll.mass_fraction > c.roll.mass_fraction);
}

#[test]
fn a_central_baffle_makes_two_narrower_compartments() {
    let plain = circle(2.4);
    let baffled = ModalGeometry::new(2.4, 2.4, true, 6.0).unwrap();
    for fill in [0.2, 0.5, 0.8] {
        let (p, b) = (solve(&plain, fill).unwrap(), solve(&baffled, fill).unwrap());
        // Half as wide: faster, and less of the liquid sloshes.
        assert!(b.roll.lambda > 1.5 * p.roll.lambda, "fill {fill}");
        assert!(b.roll.mass_fraction < p.roll.mass_fraction, "fill {fill}");
        // The longitudinal mode is even across the section: the baffle does not change it.
        assert_eq!(b.pitch, p.pitch);
    }
}

#[test]
fn transverse_compartments_shorten_the_longitudinal_mode_only() {
    let (lt, n) = (6.6, 3.0);
    let one = ModalGeometry::new(2.4, 2.4, false, lt).unwrap();
    let three = ModalGeometry::new(2.4, 2.4, false, lt / n).unwrap();
    let (a, b) = (solve(&one, 0.6).unwrap(), solve(&three, 0.6).unwrap());
    assert_eq!(a.roll, b.roll);
    assert!(b.pitch.lambda > 2.0 * a.pitch.lambda);
    assert!(b.pitch.mass_fraction < a.pitch.mass_fraction);
}

#[test]
fn shallow_and_nearly_full_tanks_have_sane_limits() {
    let g = circle(2.0);
    let shallow = solve(&g, 0.002).unwrap();
    // A puddle at the bottom of a circle moves like a bead on it: w^2 -> g / R.
    assert!(
        (shallow.roll.lambda - 1.0).abs() < 0.01,
        "{}",
        shallow.roll.lambda
    );
    assert!(
        shallow.roll.mass_fraction > 0.97,
        "{}",
        shallow.roll.mass_fraction
    );
    // Shallow water in a long box: 8 / pi^2 of the liquid in the first mode.
    let shallow_box = 8.0 / std::f64::consts::PI.powi(2);
    assert!((shallow.pitch.mass_fraction - shallow_box).abs() < 0.01);
    assert!(
        shallow.pitch.hinge_height > 100.0,
        "{}",
        shallow.pitch.hinge_height
    );
    let full = solve(&g, 0.995).unwrap();
    assert!(full.roll.mass_fraction < 0.05 && full.roll.mass_fraction > 0.0);
    assert!(full.roll.lambda > 4.0 && full.roll.lambda.is_finite());
    // Between them everything is monotone in the fill.
    let mut last = shallow;
    for i in 1..=20 {
        let m = solve(&g, 0.002 + (0.995 - 0.002) * i as f64 / 20.0).unwrap();
        assert!(m.roll.lambda > last.roll.lambda && m.pitch.lambda > last.pitch.lambda);
        assert!(m.roll.mass_fraction < last.roll.mass_fraction);
        assert!(m.pitch.hinge_height < last.pitch.hinge_height);
        last = m;
    }
}

#[test]
fn the_fill_table_matches_direct_solves() {
    for (width, height, baffle, lc) in [
        (2.4, 2.4, false, 6.6),
        (3.0, 2.0, false, 6.6),
        (2.4, 2.4, true, 2.2),
    ] {
        let g = ModalGeometry::new(width, height, baffle, lc).unwrap();
        let table = FillTable::new(g).unwrap();
        let mut worst = [0.0f64; 3];
        // Fills between the table's nodes, over its whole range.
        for i in 0..=40 {
            let fill = FILL_RANGE.0 + (FILL_RANGE.1 - FILL_RANGE.0) * (i as f64 + 0.37) / 41.0;
            let (t, d) = (table.at(fill).unwrap(), solve(&g, fill).unwrap());
            assert_eq!(t.liquid, d.liquid);
            for (a, b) in [(t.roll, d.roll), (t.pitch, d.pitch)] {
                worst[0] = worst[0].max((a.lambda / b.lambda - 1.0).abs());
                worst[1] = worst[1].max((a.mass_fraction / b.mass_fraction - 1.0).abs());
                // z_1 crosses zero on some sections: measured against r_1.
                worst[2] = worst[2].max((a.hinge_height - b.hinge_height).abs() * b.lambda);
            }
        }
        eprintln!(
            "{width} x {height}, baffle {baffle}, l_c {lc}: worst {:?}",
            worst.map(|e| format!("{e:.2e}"))
        );
        assert!(worst.iter().all(|e| *e < 1e-6), "{worst:?}");
        // Outside the range the table solves directly.
        assert_eq!(table.at(0.995).unwrap(), solve(&g, 0.995).unwrap());
    }
}

#[test]
fn the_cache_builds_a_geometry_once() {
    let g = ModalGeometry::new(2.2, 2.0, false, 5.0).unwrap();
    let a = fill_table(&g).unwrap();
    let b = fill_table(&g).unwrap();
    assert!(std::sync::Arc::ptr_eq(&a, &b));
    let other = fill_table(&ModalGeometry::new(2.2, 2.0, true, 5.0).unwrap()).unwrap();
    assert!(!std::sync::Arc::ptr_eq(&a, &other));
}

#[test]
fn bad_geometry_and_fill_name_the_parameter() {
    assert_eq!(
        ModalGeometry::new(-1.0, 2.0, false, 6.0).unwrap_err().field,
        "tank.width"
    );
    assert_eq!(
        ModalGeometry::new(2.0, f64::NAN, false, 6.0)
            .unwrap_err()
            .field,
        "tank.height"
    );
    assert_eq!(
        ModalGeometry::new(2.0, 2.0, false, 0.0).unwrap_err().field,
        "tank.length"
    );
    let e = solve(&circle(2.0), 1.0).unwrap_err();
    assert!(e.to_string().contains("tank.fill"), "{e}");
}
