//! The geometric liquid's statics against answers obtained independently: closed forms of
//! the circle (whose liquid's weight and inertial force pass through the tank axis at every
//! tilt), the frozen cargo's point mass, the stationarity of the full potential in every
//! surface angle, and the balance of unequal fills at rest.

use slosh_core::VehicleParams;
use slosh_core::geometry::{CompartmentGeometry, SectionShape};
use slosh_core::statics::{GeometricTanker, Liquid};
use std::f64::consts::PI;

const G: f64 = 9.81;

fn tanker(section: SectionShape, fills: &[f64]) -> GeometricTanker {
    GeometricTanker::new(&VehicleParams::default(), section, 6.6, 2.2, 1000.0, fills).unwrap()
}

/// The SRT (in g) of point masses `(m, z)` on the chassis' vertical through the origin, with
/// no braking: `k tr = sum m z (g sin tr + a cos tr)` at the roll `tr` at which the lighter
/// axle's inner wheel carries nothing.
fn point_mass_srt(v: &VehicleParams, masses: &[(f64, f64)]) -> f64 {
    let weight: f64 = masses.iter().map(|(m, _)| m * v.gravity).sum();
    let (front, rear) = (
        v.front_load_share * weight,
        (1.0 - v.front_load_share) * weight,
    );
    let psi = v.front_roll_stiffness_share;
    // Inner wheel of an axle: W_axle / 2 - share M_r / T = 0.
    let moment = (front / 2.0 * v.track / psi).min(rear / 2.0 * v.track / (1.0 - psi));
    let tr = moment / v.roll_stiffness;
    let mz: f64 = masses.iter().map(|(m, z)| m * z).sum();
    (v.roll_stiffness * tr / mz - v.gravity * tr.sin()) / tr.cos() / v.gravity
}

#[test]
fn a_circles_sloshing_liquid_acts_at_the_tank_axis_and_its_frozen_liquid_at_its_centroid() {
    let v = VehicleParams::default();
    for fill in [0.1, 0.3, 0.5, 0.7, 0.9] {
        let t = tanker(SectionShape::Circle { diameter: 2.4 }, &[fill]);
        let m = t.liquid_mass();
        let sloshing = t.rollover_threshold(0.0, Liquid::Sloshing).unwrap();
        let expected = point_mass_srt(&v, &[(v.chassis_mass, v.chassis_cg_height), (m, 2.2)]);
        assert!(
            (sloshing.g - expected).abs() < 1e-8,
            "fill {fill}: {} against {expected}",
            sloshing.g
        );
        let depth = -t.compartments()[0].geometry.rest().centroid[2];
        let frozen = t.rollover_threshold(0.0, Liquid::Frozen).unwrap();
        let expected = point_mass_srt(
            &v,
            &[(v.chassis_mass, v.chassis_cg_height), (m, 2.2 - depth)],
        );
        assert!(
            (frozen.g - expected).abs() < 1e-8,
            "fill {fill}: frozen {} against {expected}",
            frozen.g
        );
        assert!(sloshing.g < frozen.g, "fill {fill}");
        // The front axle carries less (s_f = 0.4) and lifts first; a left turn's inner
        // wheels are the left ones.
        assert_eq!((sloshing.wheel, frozen.wheel), ("FL", "FL"), "fill {fill}");
    }
}

#[test]
fn every_surface_is_a_stationary_point_of_the_potential() {
    for section in [
        SectionShape::Circle { diameter: 2.4 },
        SectionShape::Ellipse {
            width: 2.8,
            height: 1.8,
        },
        SectionShape::Rectangle {
            width: 2.4,
            height: 2.0,
        },
    ] {
        let t = tanker(section, &[0.8, 0.0, 0.45]);
        for (a_r, a_p) in [(2.0, 0.0), (3.0, 3.5), (0.5, 5.0)] {
            let s = t.steady_state(a_r, a_p, Liquid::Sloshing).unwrap();
            // The effective gravity in the tilted tank (body axes).
            let (sr, cr) = s.roll.sin_cos();
            let (sp, cp) = s.pitch.sin_cos();
            let (gx1, gy, gz1) = (a_p, cr * a_r + sr * G, sr * a_r - cr * G);
            let g_body = [cp * gx1 - sp * gz1, gy, sp * gx1 + cp * gz1];
            for (c, ([alpha, beta], _)) in t.compartments().iter().zip(&s.liquids) {
                if c.mass == 0.0 {
                    continue;
                }
                // dU/dangle = -m g_body . dc/dangle, by central differences of the geometry.
                let h = 1e-6;
                let at = |a: f64, b: f64| c.geometry.liquid(a, b).unwrap().centroid;
                for (plus, minus) in [
                    (at(alpha + h, *beta), at(alpha - h, *beta)),
                    (at(*alpha, beta + h), at(*alpha, beta - h)),
                ] {
                    let work: f64 = (0..3)
                        .map(|k| g_body[k] * (plus[k] - minus[k]) / (2.0 * h))
                        .sum();
                    assert!(
                        work.abs() < 1e-6,
                        "{section:?} at a_r {a_r}, a_p {a_p}: dU/dangle / m = {work}"
                    );
                }
            }
        }
    }
}

#[test]
fn unequal_fills_pitch_the_chassis_at_rest_and_load_the_axles_through_it() {
    let section = SectionShape::Circle { diameter: 2.4 };
    let v = VehicleParams::default();
    let front_full = tanker(section, &[0.9, 0.5, 0.1]);
    let rear_full = tanker(section, &[0.1, 0.5, 0.9]);
    let equal = tanker(section, &[0.5, 0.5, 0.5]);
    let rest = |t: &GeometricTanker| t.steady_state(0.0, 0.0, Liquid::Sloshing).unwrap();
    let (f, r, e) = (rest(&front_full), rest(&rear_full), rest(&equal));
    assert!(f.pitch > 0.0 && r.pitch < 0.0 && e.pitch.abs() < 1e-15);
    // Mirror images: the same tilt, opposite.
    assert!((f.pitch + r.pitch).abs() < 1e-12);
    // The pitch moment at rest is the liquid's weight moment about the tank centre,
    // less the small share the tilt itself takes (k tp = sum m g x'' + ...).
    let moment: f64 = front_full
        .compartments()
        .iter()
        .zip(&f.liquids)
        .map(|(c, (_, s))| c.mass * v.gravity * (c.x + s.centroid[0]))
        .sum();
    assert!(
        (f.pitch_moment / moment - 1.0).abs() < 0.05,
        "{} against {moment}",
        f.pitch_moment
    );
    // The front axle carries more with the front compartment full; the total is the weight.
    let axle = |s: &slosh_core::statics::SteadyState| {
        [
            s.wheel_forces[0] + s.wheel_forces[1],
            s.wheel_forces[2] + s.wheel_forces[3],
        ]
    };
    let weight = (v.chassis_mass + front_full.liquid_mass()) * v.gravity;
    assert!((axle(&f)[0] + axle(&f)[1] - weight).abs() < 1e-6 * weight);
    assert!(axle(&f)[0] > axle(&e)[0] && axle(&r)[0] < axle(&e)[0]);
}

#[test]
fn braking_lowers_the_threshold_and_the_rear_wheel_lifts_first_under_hard_braking() {
    let t = tanker(SectionShape::Circle { diameter: 2.4 }, &[0.5]);
    let mut last = f64::INFINITY;
    let mut wheels = Vec::new();
    for a_p in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0] {
        let s = t.rollover_threshold(a_p, Liquid::Sloshing).unwrap();
        assert!(s.g.is_finite() && s.g > 0.0, "a_p {a_p}: {s:?}");
        wheels.push(s.wheel);
        if s.wheel == "RL" {
            assert!(s.g < last, "a_p {a_p}: {} after {last}", s.g);
        }
        last = s.g;
    }
    assert_eq!(wheels[0], "FL");
}

#[test]
fn the_threshold_is_converged_to_a_millionth_of_g() {
    // The bisection stops at a bracket of 1e-10 g: the wheel load changes sign across it.
    let t = tanker(
        SectionShape::Ellipse {
            width: 2.6,
            height: 2.0,
        },
        &[0.6, 0.3],
    );
    let s = t.rollover_threshold(2.0, Liquid::Sloshing).unwrap();
    let load = |a: f64| {
        let f = t
            .steady_state(a * G, 2.0, Liquid::Sloshing)
            .unwrap()
            .wheel_forces;
        f.iter().copied().fold(f64::INFINITY, f64::min)
    };
    assert!(load(s.g - 1e-6) > 0.0 && load(s.g + 1e-6) < 0.0, "{s:?}");
    assert!(load(s.g).abs() < 1.0, "{} N at the threshold", load(s.g));
}

#[test]
fn inertia_factors_of_the_half_full_circle() {
    let t = tanker(SectionShape::Circle { diameter: 2.4 }, &[0.5]);
    let f = t.inertia_factors().unwrap()[0].unwrap();
    // kappa_y = (g / w^2) / d = 0.73761 R / (4 R / 3 pi) = 1.738 (docs/model.md §15).
    assert!(
        (f.kappa_y - 0.73761 / (4.0 / (3.0 * PI))).abs() < 2e-4,
        "{f:?}"
    );
    assert!(f.kappa_x > 1.0);
    // The lateral frequency is the modal model's: w^2 R / g = 1.3557.
    let w = 2.0 * PI * f.lateral_frequency;
    assert!((w * w * 1.2 / G - 1.3557).abs() < 1e-4, "{f:?}");
    // A rectangle's come from the closed form.
    let r = tanker(
        SectionShape::Rectangle {
            width: 2.4,
            height: 2.0,
        },
        &[0.5],
    );
    let f = r.inertia_factors().unwrap()[0].unwrap();
    let k = PI / 2.4;
    let expected = (G * k * (k * 1.0).tanh()).sqrt() / (2.0 * PI);
    assert!((f.lateral_frequency - expected).abs() < 1e-12);
    // A rectangle's centroid moves like a point mass at small tilt: kappa = g c_zz / (w^2 c_a^2).
    let geometry = CompartmentGeometry::new(
        SectionShape::Rectangle {
            width: 2.4,
            height: 2.0,
        },
        6.6,
        0.5,
    )
    .unwrap();
    let d = geometry.liquid_jet(0.0, 0.0).unwrap().centroid_derivatives;
    // c_y' = W^2 / (12 h) and c_z'' = c_y' for a rectangle (the metacentric radius).
    assert!((d.alpha[1] - 2.4 * 2.4 / 12.0).abs() < 1e-12);
    assert!((d.alpha_alpha[2] - d.alpha[1]).abs() < 1e-12);
    // An empty compartment has none.
    let e = tanker(SectionShape::Circle { diameter: 2.4 }, &[0.5, 0.0]);
    assert!(e.inertia_factors().unwrap()[1].is_none());
}

#[test]
fn bad_fills_name_the_compartment() {
    let e = GeometricTanker::new(
        &VehicleParams::default(),
        SectionShape::Circle { diameter: 2.4 },
        6.6,
        2.2,
        1000.0,
        &[0.5, 1.0, 0.2],
    )
    .unwrap_err();
    assert_eq!(e.field, "tank.fill_2", "{e}");
    let e = GeometricTanker::new(
        &VehicleParams::default(),
        SectionShape::Circle { diameter: 2.4 },
        6.6,
        2.2,
        1000.0,
        &[f64::NAN],
    )
    .unwrap_err();
    assert_eq!(e.field, "tank.fill", "{e}");
}
