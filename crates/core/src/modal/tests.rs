//! The solver against closed forms (rectangles), identities of the exact solution, and its
//! own convergence.

use super::*;

fn res(across: usize, along: usize, degree: usize) -> Resolution {
    Resolution {
        across,
        along,
        degree,
    }
}

fn rectangle(half_width: f64, depth: f64, prob: Problem) -> ModeIntegrals {
    fem::first_mode(
        &SectionMap::Rectangle { half_width, depth },
        res(4, 4, 6),
        prob,
    )
    .unwrap()
}

/// Height above the free surface at which a rectangular tank's convective force acts,
/// counting the bottom pressure's moment: `(2 - cosh kh) / (k sinh kh)`.
fn rectangle_hinge(k: f64, h: f64) -> f64 {
    (2.0 - (k * h).cosh()) / (k * (k * h).sinh())
}

fn assert_rel(what: &str, got: f64, want: f64, rel: f64) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: {got} vs {want} ({:.2e})",
        (got - want).abs() / want.abs()
    );
}

#[test]
fn lateral_modes_of_rectangles_match_the_closed_forms() {
    let b = 2.0;
    for h in [0.1, 0.5, 1.0, 2.5] {
        let m = rectangle(
            b / 2.0,
            h,
            Problem {
                k: 0.0,
                odd: true,
                baffle: false,
            },
        );
        let plane = lateral_plane(&m, b / 2.0 * h);
        let k = PI / b;
        assert_rel("lambda", plane.lambda, k * (k * h).tanh(), 1e-10);
        let fraction = 8.0 * (k * h).tanh() / (PI.powi(3) * h / b);
        assert_rel("m_1 / m_l", plane.mass_fraction, fraction, 1e-9);
        assert_rel("z_1", plane.hinge_height, rectangle_hinge(k, h), 1e-8);
    }
}

#[test]
fn a_baffled_rectangle_is_two_rectangles_of_half_the_width() {
    // With a central baffle each half is a tank b / 2 wide: the constant mode is skipped,
    // and the baffle's pressures enter the hinge.
    let (b, h) = (2.0, 0.7);
    let m = rectangle(
        b / 2.0,
        h,
        Problem {
            k: 0.0,
            odd: false,
            baffle: true,
        },
    );
    let plane = lateral_plane(&m, b / 2.0 * h);
    let (half, k) = (b / 2.0, 2.0 * PI / b);
    assert_rel("lambda", plane.lambda, k * (k * h).tanh(), 1e-10);
    let fraction = 8.0 * (k * h).tanh() / (PI.powi(3) * h / half);
    assert_rel("m_1 / m_l", plane.mass_fraction, fraction, 1e-9);
    assert_rel("z_1", plane.hinge_height, rectangle_hinge(k, h), 1e-8);
}

#[test]
fn longitudinal_modes_of_boxes_match_the_closed_forms() {
    let width = 2.0;
    for (h, lc) in [(0.2, 6.0), (1.0, 6.0), (1.0, 2.0), (2.0, 1.5)] {
        let k = PI / lc;
        let m = rectangle(
            width / 2.0,
            h,
            Problem {
                k,
                odd: false,
                baffle: false,
            },
        );
        let plane = longitudinal_plane(&m, width / 2.0 * h, lc);
        assert_rel("lambda", plane.lambda, k * (k * h).tanh(), 1e-10);
        let fraction = 8.0 * (k * h).tanh() / (PI.powi(3) * h / lc);
        assert_rel("m_1 / m_l", plane.mass_fraction, fraction, 1e-9);
        // The same height as the lateral mode of a rectangle l_c wide.
        assert_rel("z_1", plane.hinge_height, rectangle_hinge(k, h), 1e-8);
    }
}

/// Identities of the exact modes that the solver does not impose: Green's theorem links
/// wall, surface and volume integrals, so they hold only as far as the solution converged.
#[test]
fn wall_surface_and_volume_integrals_agree_as_greens_theorem_says() {
    for (width, height, baffle) in [(2.0, 2.0, false), (3.0, 2.0, false), (2.4, 2.0, true)] {
        let g = ModalGeometry::new(width, height, baffle, 5.0).unwrap();
        for fill in [0.2, 0.5, 0.8] {
            let liquid = g.liquid(fill).unwrap();
            let map = bipolar_map(&g, &liquid);
            let lateral = fem::first_mode(
                &map,
                RESOLUTION,
                Problem {
                    k: 0.0,
                    odd: !baffle,
                    baffle,
                },
            )
            .unwrap();
            let scale = lateral.wall[0].abs();
            // int_W phi n_x ds = lambda int_F x phi dx.
            let force = lateral.lambda * lateral.surface[1];
            assert!(
                (lateral.wall[0] - force).abs() < 1e-6 * scale,
                "{lateral:?}"
            );
            // int_W phi (x n_z - z n_x) ds = int_Q (x phi_z - z phi_x) dA - int_F x phi dx.
            let moment = lateral.volume[2] - lateral.surface[1];
            assert!(
                (lateral.wall[2] - moment).abs() < 1e-6 * scale * height,
                "fill {fill}: {} vs {moment}",
                lateral.wall[2]
            );
            assert_rel("area", lateral.area, liquid.area / 2.0, 1e-8);
            let k = PI / 5.0;
            let long = fem::first_mode(
                &map,
                RESOLUTION,
                Problem {
                    k,
                    odd: false,
                    baffle: false,
                },
            )
            .unwrap();
            // k^2 int_Q Phi dA = lambda int_F Phi dx.
            assert_rel(
                "int Phi",
                k * k * long.volume[0],
                long.lambda * long.surface[0],
                1e-6,
            );
        }
    }
}

#[test]
fn on_a_circle_the_volume_form_of_the_hinge_is_zero_too() {
    // The wall form is zero by the geometry (every pressure acts through the axis); the
    // volume form is zero only if the computed mode is right.
    let g = ModalGeometry::new(2.0, 2.0, false, 6.0).unwrap();
    for fill in [0.1, 0.3, 0.5, 0.7, 0.9] {
        let map = bipolar_map(&g, &g.liquid(fill).unwrap());
        let m = fem::first_mode(
            &map,
            RESOLUTION,
            Problem {
                k: 0.0,
                odd: true,
                baffle: false,
            },
        )
        .unwrap();
        let z1 = -(m.volume[2] - m.surface[1]) / m.wall[0];
        assert!(z1.abs() < 1e-6, "fill {fill}: z_1 = {z1}");
    }
}

/// The error against a much finer solution falls at a high observed order as the mesh is
/// refined at fixed degree (4): 2 x 12, 3 x 18, 4 x 24 elements.
#[test]
fn the_solution_converges_under_mesh_refinement() {
    let g = ModalGeometry::new(2.4, 2.0, false, 6.6).unwrap();
    for fill in [0.3, 0.5, 0.8] {
        let reference = solve_with(&g, fill, res(6, 36, 6)).unwrap();
        let meshes = [res(2, 12, 4), res(3, 18, 4), res(4, 24, 4)];
        let errors: Vec<[f64; 4]> = meshes
            .iter()
            .map(|r| {
                let m = solve_with(&g, fill, *r).unwrap();
                let rel = |a: f64, b: f64| (a / b - 1.0).abs();
                [
                    rel(m.roll.lambda, reference.roll.lambda),
                    rel(m.roll.mass_fraction, reference.roll.mass_fraction),
                    rel(m.pitch.lambda, reference.pitch.lambda),
                    rel(m.pitch.mass_fraction, reference.pitch.mass_fraction),
                ]
            })
            .collect();
        #[allow(clippy::needless_range_loop)]
        for q in 0..4 {
            let order = (errors[0][q] / errors[2][q]).ln() / 2.0f64.ln();
            eprintln!(
                "fill {fill} quantity {q}: errors {:.2e} {:.2e} {:.2e}, observed order {order:.1}",
                errors[0][q], errors[1][q], errors[2][q]
            );
            assert!(errors[2][q] < errors[1][q] && errors[1][q] < errors[0][q]);
            assert!(order > 4.0, "fill {fill} quantity {q}: order {order}");
            assert!(
                errors[2][q] < 1e-5,
                "fill {fill} quantity {q}: {:e}",
                errors[2][q]
            );
        }
    }
}

#[test]
fn the_production_mesh_is_converged() {
    // RESOLUTION against a mesh with 1.5 times the elements and degree 6, over the fills.
    for (width, baffle) in [(2.0, false), (3.0, false), (2.0, true)] {
        let g = ModalGeometry::new(width, 2.0, baffle, 6.0).unwrap();
        for fill in [0.05, 0.2, 0.5, 0.8, 0.9, 0.95] {
            let m = solve(&g, fill).unwrap();
            let r = solve_with(&g, fill, res(6, 36, 6)).unwrap();
            for (a, b, what) in [
                (m.roll.lambda, r.roll.lambda, "roll lambda"),
                (m.pitch.lambda, r.pitch.lambda, "pitch lambda"),
            ] {
                // 1e-5 in frequency is 2e-5 in lambda.
                assert!(
                    (a / b - 1.0).abs() < 2e-5,
                    "{width} {baffle} {fill} {what}: {a} {b}"
                );
            }
            for (a, b, what) in [
                (m.roll.mass_fraction, r.roll.mass_fraction, "roll m_1"),
                (m.pitch.mass_fraction, r.pitch.mass_fraction, "pitch m_1"),
            ] {
                assert!(
                    (a / b - 1.0).abs() < 1e-4,
                    "{width} {baffle} {fill} {what}: {a} {b}"
                );
            }
        }
    }
}
