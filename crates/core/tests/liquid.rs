//! The liquid in a tank moved as prescribed: known answers of every candidate model.

use slosh_core::coupled::held::pendulums_response;
use slosh_core::geometry::{CompartmentGeometry, SectionShape};
use slosh_core::liquid::flat::FlatSurface;
use slosh_core::liquid::motion::{Motion, MotionRow};
use slosh_core::liquid::pendulum::roof_angle;
use slosh_core::liquid::surge::Surge;
use slosh_core::liquid::tank::{TankLiquids, equivalent_planes};
use slosh_core::liquid::{TankLiquid, respond};
use slosh_core::modal::rectangular_plane;
use slosh_core::{Preset, SloshModel, TankParams};

const G: f64 = 9.81;

fn step(a_p: f64, a_r: f64, end: f64) -> Motion {
    Motion::new(vec![
        MotionRow {
            t: 0.0,
            a_p: 0.0,
            a_r: 0.0,
        },
        MotionRow { t: 0.0, a_p, a_r },
        MotionRow { t: end, a_p, a_r },
    ])
    .unwrap()
}

/// A motion that ramps up over `ramp` s and holds: the liquid ends quasi-static.
fn ramp(a_p: f64, a_r: f64, ramp: f64, end: f64) -> Motion {
    Motion::new(vec![
        MotionRow {
            t: 0.0,
            a_p: 0.0,
            a_r: 0.0,
        },
        MotionRow { t: ramp, a_p, a_r },
        MotionRow { t: end, a_p, a_r },
    ])
    .unwrap()
}

#[test]
fn at_rest_every_model_weighs_on_the_tank_and_nothing_else() {
    let still = Motion::new(vec![
        MotionRow {
            t: 0.0,
            a_p: 0.0,
            a_r: 0.0,
        },
        MotionRow {
            t: 2.0,
            a_p: 0.0,
            a_r: 0.0,
        },
    ])
    .unwrap();
    let circle = TankParams {
        section: SectionShape::Circle { diameter: 2.4 },
        length: 1.0,
        ..TankParams::default()
    };
    let liquids = TankLiquids::new(&circle, G, 0.5).unwrap();
    let weight = liquids.mass() * G;
    let (vehicle, _) = Preset::Default.params();
    let pendulums = [SloshModel::Modal, SloshModel::Paper]
        .map(|model| pendulums_response(&circle, &vehicle, model, 0.5, &still, 0.01, 0.001));
    for rows in [Ok(liquids.respond(&still, 0.01, 0.001))]
        .into_iter()
        .chain(pendulums)
    {
        for r in rows.unwrap() {
            assert!((r.force[2] + weight).abs() < 1e-9 * weight, "{r:?}");
            assert!(r.force[0].abs() < 1e-9 * weight && r.force[1].abs() < 1e-9 * weight);
        }
    }
    let surge = Surge::new(6.6, 1.0, 2.4, 0.5, 1000.0, G, 132).unwrap();
    let weight = surge.mass() * G;
    for r in surge.respond(&still, 0.01).unwrap() {
        assert!((r.force[2] + weight).abs() < 1e-9 * weight);
        assert!(r.force[0].abs() < 1e-9 * weight);
    }
}

#[test]
fn a_slow_ramp_ends_in_the_exact_quasi_static_state() {
    // Ramped over many sloshing periods and damped, every model's liquid ends pressed
    // toward the front with the force m a_p and (flat surface) the exact centroid of the
    // surface normal to the effective gravity.
    let a_p = 2.0;
    let section = SectionShape::Circle { diameter: 2.4 };
    let flat = FlatSurface::new(section, 6.6, 0.5, 1000.0, G, 0.2, 0.5).unwrap();
    let rows = respond(&flat, &ramp(a_p, 0.0, 20.0, 40.0), G, 0.01, 0.002);
    let last = rows.last().unwrap();
    let m = flat.mass();
    assert!((last.force[0] / (m * a_p) - 1.0).abs() < 1e-3, "{last:?}");
    let exact = CompartmentGeometry::new(section, 6.6, 0.5)
        .unwrap()
        .liquid(0.0, (a_p / G).atan())
        .unwrap();
    for k in 0..3 {
        assert!(
            (last.loads.centroid[k] - exact.centroid[k]).abs() < 1e-3,
            "{:?} vs {:?}",
            last.loads.centroid,
            exact.centroid
        );
    }
    // The box's surge: the force of the pressed liquid is m a_p, its surface a plane.
    let surge = Surge::new(6.6, 1.0, 2.4, 0.3, 1000.0, G, 264).unwrap();
    let rows = surge.respond(&ramp(a_p, 0.0, 20.0, 40.0), 0.01).unwrap();
    // Its only damping is the scheme's: the mean over the last 10 s, which holds some
    // periods of the residual sloshing. The walls' fluxes are the momentum balance's, so a
    // steady discrete state presses on them with m a_p exactly.
    let late: Vec<f64> = rows
        .iter()
        .filter(|r| r.t > 30.0)
        .map(|r| r.force[0])
        .collect();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!(
        (mean / (surge.mass() * a_p) - 1.0).abs() < 2e-3,
        "{mean} vs {}",
        surge.mass() * a_p
    );
    let box_exact = CompartmentGeometry::new(
        SectionShape::Rectangle {
            width: 1.0,
            height: 2.4,
        },
        6.6,
        0.3,
    )
    .unwrap()
    .liquid(0.0, (a_p / G).atan())
    .unwrap();
    // Its mean over the last 10 s (a first-order scheme's resting surface is not exactly the
    // plane: its HLL fluxes are not well balanced).
    let cx: Vec<f64> = rows
        .iter()
        .filter(|r| r.t > 30.0)
        .map(|r| r.loads.centroid[0])
        .collect();
    let cx = cx.iter().sum::<f64>() / cx.len() as f64;
    assert!(
        (cx / box_exact.centroid[0] - 1.0).abs() < 0.015,
        "{cx} vs {:?}",
        box_exact.centroid
    );
}

#[test]
fn the_bounded_pendulum_stops_at_the_roof_and_loses_energy_there() {
    let section = SectionShape::Rectangle {
        width: 1.0,
        height: 2.4,
    };
    let geometry = CompartmentGeometry::new(section, 6.6, 0.5).unwrap();
    // A half-full 6.6 m box wets its roof at tan(beta) = 1.2 / 3.3.
    let beta = roof_angle(&geometry, false);
    assert!((beta - (1.2f64 / 3.3).atan()).abs() < 1e-9, "{beta}");
    let mass = 1000.0 * 6.6 * 2.4 * 0.5;
    let plane = rectangular_plane(mass, 6.6, 2.4, 0.5);
    // The first mode of a 6.6 m box at 1.2 m depth: w^2 = (pi g / L) tanh(pi h / L).
    let w2 = std::f64::consts::PI * G / 6.6 * (std::f64::consts::PI * 1.2 / 6.6).tanh();
    assert!((G / plane.pendulum_length - w2).abs() < 1e-12);
    // The planes keep the liquid's centre of gravity at rest.
    let cg = (plane.fixed_mass * plane.fixed_mass_height
        + plane.sloshing_mass * (plane.hinge_height - plane.pendulum_length))
        / mass;
    assert!((cg - (-1.2 + 0.6)).abs() < 1e-12, "{cg}");
    // The vehicle's pitch plane, its chassis held, in the same box (1 m wide).
    let tank = TankParams {
        section,
        length: 6.6,
        fill: 0.5,
        slosh_damping_ratio: 0.0,
        ..TankParams::default()
    };
    let (vehicle, _) = Preset::Default.params();
    let m = step(5.0, 0.0, 6.0);
    let rows =
        pendulums_response(&tank, &vehicle, SloshModel::Modal, 0.5, &m, 0.005, 0.0005).unwrap();
    // A 5 m/s^2 step would swing an undamped pendulum to 2 atan(5 / g) = 0.94 rad; it is
    // stopped at the roof angle, so the centroid's excursion stays that of the roof angle.
    let bob_at_roof = plane.sloshing_mass * plane.pendulum_length * beta.sin() / mass;
    let cx: Vec<f64> = rows.iter().map(|r| r.loads.centroid[0]).collect();
    let cx_max = cx.iter().copied().fold(f64::MIN, f64::max);
    assert!(cx_max <= bob_at_roof + 1e-9, "{cx_max} > {bob_at_roof}");
    assert!(
        cx_max > 0.99 * bob_at_roof,
        "{cx_max} never reached the roof"
    );
    // Undamped, it would swing back to the tank's axis; an impact with e = 0.5 keeps a
    // quarter of the swing's kinetic energy, so after the roof it turns well short of it.
    let first = cx.iter().position(|&c| c > 0.99 * bob_at_roof).unwrap();
    let back = cx[first..].iter().copied().fold(f64::MAX, f64::min);
    assert!(back > 0.3 * bob_at_roof, "{back} of {bob_at_roof}");
}

#[test]
fn surge_loads_its_heads_as_linear_shallow_water_waves_cross_the_box() {
    // A shallow layer (h / L = 0.11) under a small step (the waves' height some 10 % of
    // the depth), so that linear theory holds.
    let (l, h) = (6.6, 0.72);
    let surge = Surge::new(l, 1.0, 2.4, h / 2.4, 1000.0, G, 264).unwrap();
    let a_p = 0.2;
    let rows = surge.respond(&step(a_p, 0.0, 3.0), 0.005).unwrap();
    let m = surge.mass();
    for r in &rows {
        assert!((r.loads.centroid[1]).abs() < 1e-12);
        assert!(r.loads.centroid[0].abs() < 0.5 * l);
    }
    // Before the first wave reaches a wall the liquid weighs its weight.
    let first = rows.iter().find(|r| r.t > 0.02).unwrap();
    assert!((first.force[2] / (m * G) + 1.0).abs() < 1e-3, "{first:?}");
    let crossing = 0.5 * l / (G * h).sqrt();
    // Linear shallow water: the step starts a wave at each head (rising at the front,
    // falling at the rear), and the walls' force grows linearly, reaching m a_p when the
    // waves have crossed half the box.
    assert!(rows[1].force[0].abs() < 0.05 * m * a_p, "{:?}", rows[1]);
    let half = rows.iter().find(|r| r.force[0] >= 0.5 * m * a_p).unwrap();
    assert!(
        (half.t / (0.5 * crossing) - 1.0).abs() < 0.15,
        "half of m a_p at {} s, the waves cross half the box at {crossing} s",
        half.t
    );
    let at_crossing = rows.iter().find(|r| r.t >= crossing).unwrap();
    assert!(
        (at_crossing.force[0] / (m * a_p) - 1.0).abs() < 0.15,
        "{at_crossing:?}"
    );
}

/// The peak of the 50 ms running mean of `v` sampled every 5 ms.
fn peak_of_means(v: &[f64]) -> f64 {
    v.windows(11)
        .map(|w| w.iter().sum::<f64>() / 11.0)
        .fold(f64::MIN, f64::max)
}

/// The peaks of the 50 ms means of `fx` and `my` of `surge` under a 3.5 m/s^2 braking step.
fn half_full_box_peaks(surge: Surge) -> (f64, f64) {
    let rows = surge.respond(&step(3.5, 0.0, 3.0), 0.005).unwrap();
    let fx: Vec<f64> = rows.iter().map(|r| r.force[0]).collect();
    let my: Vec<f64> = rows.iter().map(|r| r.loads.moment[1]).collect();
    (peak_of_means(&fx), peak_of_means(&my))
}

#[test]
fn surge_peaks_converge_with_its_cells() {
    // The suite's hardest pitch case: half full, 3.5 m/s^2, the bore slams the head and the
    // roof. The peak of the 50 ms means on 132, 264 and 528 cells.
    let peaks: Vec<(f64, f64)> = [132, 264, 528]
        .iter()
        .map(|&cells| {
            half_full_box_peaks(Surge::new(6.6, 1.0, 2.4, 0.5, 1000.0, G, cells).unwrap())
        })
        .collect();
    eprintln!("{peaks:?}");
    let change = |a: f64, b: f64| (b / a - 1.0).abs();
    for k in 0..2 {
        let pick = |p: &(f64, f64)| if k == 0 { p.0 } else { p.1 };
        let (coarse, fine) = (
            change(pick(&peaks[0]), pick(&peaks[1])),
            change(pick(&peaks[1]), pick(&peaks[2])),
        );
        assert!(fine < 0.05, "{k}: {peaks:?}");
        assert!(fine <= coarse + 1e-3, "{k}: {peaks:?}");
    }
}

#[test]
fn surge_peaks_depend_little_on_the_slot() {
    // The slot is the model's one numerical parameter: halving or doubling it moves the
    // peaks of the 50 ms means of the half-full box under 3.5 m/s^2 by a few per cent.
    let peaks: Vec<(f64, f64)> = [0.01, 0.02, 0.04]
        .iter()
        .map(|&slot| {
            half_full_box_peaks(
                Surge::new(6.6, 1.0, 2.4, 0.5, 1000.0, G, 264)
                    .unwrap()
                    .with_slot(slot)
                    .unwrap(),
            )
        })
        .collect();
    eprintln!("{peaks:?}");
    for p in &peaks {
        assert!((p.0 / peaks[1].0 - 1.0).abs() < 0.05, "{peaks:?}");
        assert!((p.1 / peaks[1].1 - 1.0).abs() < 0.05, "{peaks:?}");
    }
}

#[test]
fn a_tanks_compartments_add_their_loads_about_its_centre() {
    // Two compartments of a 6.6 m tank, only the front one holding liquid: at rest its
    // weight acts at the front compartment's centre, 1.65 m ahead of the tank's.
    let mut tank = TankParams {
        section: SectionShape::Circle { diameter: 2.4 },
        length: 6.6,
        compartments: 2,
        ..TankParams::default()
    };
    tank.set_fill(0.5);
    tank.set_compartment_fill(0, 0.5);
    tank.set_compartment_fill(1, 0.0);
    let still = ramp(0.0, 0.0, 1.0, 2.0);
    let liquids = TankLiquids::new(&tank, G, 0.5).unwrap();
    assert_eq!(liquids.compartments.len(), 1);
    let weight = liquids.mass() * G;
    for r in liquids.respond(&still, 0.1, 0.01) {
        assert!(
            (r.loads.moment[1] - 1.65 * weight).abs() < 1e-9 * weight,
            "{r:?}"
        );
        assert!((r.loads.centroid[0] - 1.65).abs() < 1e-12);
    }
    // Equal fills: the moments of the two cancel, the force is the sum.
    tank.set_compartment_fill(1, 0.5);
    let both = TankLiquids::new(&tank, G, 0.5).unwrap();
    for r in both.respond(&still, 0.1, 0.01) {
        assert!(r.loads.moment[1].abs() < 1e-9 * weight);
        assert!((r.force[2] + 2.0 * weight).abs() < 1e-9 * weight);
    }
    // The linear models refuse unequal fills, naming the geometric model.
    tank.set_compartment_fill(1, 0.3);
    let e = equivalent_planes(&tank, SloshModel::Modal, G).unwrap_err();
    assert!(e.to_string().contains("geometric"), "{e}");
}
