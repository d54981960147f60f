//! The vehicle's planes with the chassis held answer the tank-response problem: the bounded
//! modal pendulum in roll as the linear oscillator for a small motion and as the frozen
//! liquid on the roof, shallow water at the vehicle's resolution in pitch as the validated
//! candidate (docs/validation.md) on the CFD suite's kinds of motion.

use slosh_core::coupled::held::planes_response;
use slosh_core::liquid::ResponseRow;
use slosh_core::liquid::motion::{Motion, MotionRow};
use slosh_core::liquid::tank::{equivalent_planes, shallow_response};
use slosh_core::{Preset, SectionShape, SloshModel, TankParams};

const DT: f64 = 0.005;
const MAX_STEP: f64 = 0.001;
const RESTITUTION: f64 = 0.5;
/// The vehicle's shallow water: 24 cells, 10 ms steps (docs/model.md §17).
const CELLS: usize = 24;
const SHALLOW_STEP: f64 = 0.01;

fn motion(rows: &[(f64, f64, f64)]) -> Motion {
    Motion::new(
        rows.iter()
            .map(|&(t, a_p, a_r)| MotionRow { t, a_p, a_r })
            .collect(),
    )
    .unwrap()
}

fn tank(section: SectionShape, length: f64, fill: f64) -> TankParams {
    let (_, mut tank) = Preset::Default.params();
    tank.section = section;
    tank.length = length;
    tank.fill = fill;
    tank.compartments = 1;
    tank.fills = Default::default();
    tank
}

/// The largest difference of columns `columns` of two responses (force, moment or
/// centroid components by name) over their scale (the larger response's peak).
fn largest_difference(a: &[ResponseRow], b: &[ResponseRow], column: &str) -> f64 {
    let get = |r: &ResponseRow| match column {
        "fx" => r.loads.force[0],
        "fy" => r.loads.force[1],
        "fz" => r.loads.force[2],
        "mx" => r.loads.moment[0],
        "my" => r.loads.moment[1],
        "cx" => r.loads.centroid[0],
        "cy" => r.loads.centroid[1],
        "cz" => r.loads.centroid[2],
        _ => unreachable!(),
    };
    assert_eq!(a.len(), b.len());
    let scale = a
        .iter()
        .chain(b)
        .map(|r| get(r).abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (get(x) - get(y)).abs() / scale)
        .fold(0.0, f64::max)
}

/// A small lateral step swings the held roll pendulum as the linear damped oscillator
/// `r phi'' + 2 zeta w r phi' + g phi = a` (`w^2 = g / r`): its centroid `m_1 r sin(phi) / m`
/// and its force `m a - m_1 r phi''` follow the closed form to the pendulum's nonlinearity
/// (`phi^2 / 6`, some 1e-6 here) and RK4's error.
#[test]
fn a_small_step_swings_the_held_roll_pendulum_as_the_linear_oscillator() {
    let (vehicle, _) = Preset::Default.params();
    let g = vehicle.gravity;
    for fill in [0.3, 0.5, 0.9] {
        let mut t = tank(SectionShape::Circle { diameter: 2.4 }, 1.0, fill);
        t.slosh_damping_ratio = 0.05;
        let a = 0.02;
        let m = motion(&[(0.0, 0.0, 0.0), (0.0, 0.0, a), (6.0, 0.0, a)]);
        let rows = planes_response(&t, &vehicle, RESTITUTION, &m, DT, MAX_STEP, 0.01, 24).unwrap();
        let (mass, roll, _) = equivalent_planes(&t, SloshModel::Modal, g).unwrap();
        let (r, m1, zeta) = (roll.pendulum_length, roll.sloshing_mass, 0.05f64);
        let w = (g / r).sqrt();
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let phi = |t: f64| {
            let decay = (-zeta * w * t).exp();
            a / g * (1.0 - decay * ((wd * t).cos() + zeta * w / wd * (wd * t).sin()))
        };
        // phi'' = a / r - 2 zeta w phi' - w^2 phi, phi' = (a / g) (w^2 / wd) e^(-zeta w t) sin(wd t).
        let acc = |t: f64| {
            let rate = a / g * w * w / wd * (-zeta * w * t).exp() * (wd * t).sin();
            a / r - 2.0 * zeta * w * rate - w * w * phi(t)
        };
        let (cy_peak, fy_peak) = (m1 * r * 2.0 * a / g / mass, m1 * r * a / r);
        for row in &rows[1..] {
            let cy = m1 * r * phi(row.t).sin() / mass;
            let fy = mass * a - m1 * r * acc(row.t);
            assert!(
                (row.loads.centroid[1] - cy).abs() < 1e-5 * cy_peak,
                "fill {fill}, t {}: cy {} against {cy}",
                row.t,
                row.loads.centroid[1]
            );
            assert!(
                (row.force[1] - fy).abs() < 1e-4 * fy_peak,
                "fill {fill}, t {}: fy {} against {fy}",
                row.t,
                row.force[1]
            );
        }
    }
}

#[test]
fn the_held_pitch_plane_is_the_shallow_water_of_the_validation() {
    let (vehicle, _) = Preset::Default.params();
    let mut worst: f64 = 0.0;
    let box_section = SectionShape::Rectangle {
        width: 2.4,
        height: 2.4,
    };
    // A jump between the liquid's steps (every motion here: at 0, 3 s), or inside one (2.381
    // s): the vehicle takes a step's mean deceleration, the exact impulse, where the candidate
    // takes its middle value, so that the two part there by more than rounding.
    let motions = [
        (
            "step 2",
            motion(&[(0.0, 0.0, 0.0), (0.0, 2.0, 0.0), (8.0, 2.0, 0.0)]),
        ),
        (
            "step 5",
            motion(&[(0.0, 0.0, 0.0), (0.0, 5.0, 0.0), (8.0, 5.0, 0.0)]),
        ),
        (
            "release",
            motion(&[
                (0.0, 0.0, 0.0),
                (0.0, 3.5, 0.0),
                (3.0, 3.5, 0.0),
                (3.0, 0.0, 0.0),
                (8.0, 0.0, 0.0),
            ]),
        ),
        (
            "to the stop",
            motion(&[
                (0.0, 0.0, 0.0),
                (0.0, 3.5, 0.0),
                (2.381, 3.5, 0.0),
                (2.381, 0.0, 0.0),
                (8.0, 0.0, 0.0),
            ]),
        ),
    ];
    // The vehicle's resolution, and a liquid step shorter than the samples (two to each).
    let resolutions = [(DT, CELLS, SHALLOW_STEP), (0.01, 32, 0.005)];
    for fill in [0.3, 0.5, 0.7] {
        let t = tank(box_section, 6.6, fill);
        for (name, m) in &motions {
            for (dt, cells, step) in resolutions {
                let held = planes_response(&t, &vehicle, RESTITUTION, m, dt, MAX_STEP, step, cells)
                    .unwrap();
                let candidate = shallow_response(&t, vehicle.gravity, m, dt, cells, step).unwrap();
                let mut largest: f64 = 0.0;
                for column in ["fx", "fz", "my", "cx", "cz"] {
                    largest = largest.max(largest_difference(&held, &candidate, column));
                }
                if *name == "to the stop" {
                    assert!(largest > 1e-4, "fill {fill}: {largest:e}");
                } else {
                    worst = worst.max(largest);
                }
            }
        }
    }
    assert!(worst < 1e-9, "{worst:e} of the peak");
}

/// Resting on the roof, the held pendulum's liquid moves with the tank: its loads are those
/// of the liquid frozen where it rests, the force `m g_e` and the moment of the fixed mass's
/// and the sloshing mass's weights and inertial forces at their points.
#[test]
fn a_pendulum_resting_on_the_roof_loads_the_tank_as_the_liquid_frozen_there() {
    use slosh_core::coupled::bounded::BoundedPlane;
    use slosh_core::coupled::held::respond_held;
    use slosh_core::{Cargo, TankerModel};
    let (vehicle, _) = Preset::Default.params();
    let mut t = tank(SectionShape::Circle { diameter: 2.4 }, 6.6, 0.7);
    t.slosh_model = SloshModel::Modal;
    let model = TankerModel::new(&vehicle, &t, Cargo::Sloshing).unwrap();
    let a = 5.0;
    // Braking reached over a second and held; restitution 0 leaves the pendulum on the roof
    // at its first contact.
    let m = motion(&[(0.0, 0.0, 0.0), (1.0, a, 0.0), (10.0, a, 0.0)]);
    let plane = BoundedPlane::held_of(model.pitch, &t, false, 0.0, DT, MAX_STEP).unwrap();
    let phi = plane.limit();
    assert!(
        (a / vehicle.gravity).atan() > phi,
        "the braking presses it on the roof"
    );
    let last = *respond_held(&plane, &m, false, DT).last().unwrap();
    let p = model.pitch;
    let (z_t, g) = (t.center_height, vehicle.gravity);
    let (hinge, fixed) = (p.hinge_height - z_t, p.fixed_mass_height - z_t);
    let bob = [
        p.pendulum_length * phi.sin(),
        hinge - p.pendulum_length * phi.cos(),
    ];
    // `my = z fx - x fz` of each mass under its `m (a, -g)`.
    let moment = p.fixed_mass * fixed * a + p.sloshing_mass * (bob[1] * a + bob[0] * g);
    let mass = p.liquid_mass;
    assert!((last.horizontal - mass * a).abs() < 1e-9 * mass * a);
    assert!((last.vertical + mass * g).abs() < 1e-9 * mass * g);
    assert!(
        (last.moment - moment).abs() < 1e-9 * moment.abs(),
        "{last:?} {moment}"
    );
}
