//! Known answers of the pitch plane's shallow-water liquid (`slosh_core::liquid::shallow`):
//! still water, the long-wave speed of any section, the first mode's frequency against
//! potential flow, Housner's impulsive mass, mass conservation under violent inputs, and the
//! grid convergence of the peak loads.

use slosh_core::geometry::{SectionShape, segment_area, segment_chord, segment_offset};
use slosh_core::liquid::motion::{Motion, MotionRow};
use slosh_core::liquid::shallow::{PitchInputs, Shallow};
use std::f64::consts::PI;

const G: f64 = 9.81;
const RHO: f64 = 1000.0;

fn sections() -> [SectionShape; 3] {
    [
        SectionShape::Circle { diameter: 2.4 },
        SectionShape::Ellipse {
            width: 2.6,
            height: 2.0,
        },
        SectionShape::Rectangle {
            width: 1.0,
            height: 2.4,
        },
    ]
}

/// `A / T` of a section at volume fill `fill`, from the section's closed forms.
fn hydraulic_depth(shape: SectionShape, fill: f64) -> f64 {
    match shape {
        SectionShape::Rectangle { height, .. } => fill * height,
        SectionShape::Circle { diameter } => {
            let r = 0.5 * diameter;
            let p = segment_offset(r, fill);
            segment_area(r, p) / segment_chord(r, p)
        }
        SectionShape::Ellipse { height, .. } => {
            // The circle of radius H/2 stretched across: A / T is the circle's.
            let r = 0.5 * height;
            let p = segment_offset(r, fill);
            segment_area(r, p) / segment_chord(r, p)
        }
    }
}

/// The times of the local maxima of `v` (sampled every `dt` from `t0`), refined by a
/// parabola through the three samples around each.
fn maxima(v: &[f64], t0: f64, dt: f64) -> Vec<f64> {
    (1..v.len() - 1)
        .filter(|&i| v[i] > v[i - 1] && v[i] >= v[i + 1])
        .map(|i| {
            let (a, b, c) = (v[i - 1], v[i], v[i + 1]);
            let shift = 0.5 * (a - c) / (a - 2.0 * b + c);
            t0 + (i as f64 + shift) * dt
        })
        .collect()
}

/// The liquid's centroid along the compartment (from the loads, a step behind the state)
/// every step of a run of `steps` steps of `dt` under a constant `a_x`.
fn centroid_history(liquid: &mut Shallow, a_x: f64, dt: f64, steps: usize) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            liquid.step(PitchInputs::level(a_x, G), dt);
            liquid.loads().centroid[0]
        })
        .collect()
}

#[test]
fn still_water_stays_still_in_every_section() {
    for shape in sections() {
        for fill in [0.05, 0.5, 0.95] {
            let mut liquid = Shallow::new(shape, 6.6, fill, RHO, G, 32).unwrap();
            let (a0, _) = liquid.state();
            let a0 = a0.to_vec();
            let w = liquid.mass() * G;
            for _ in 0..400 {
                liquid.step(PitchInputs::level(0.0, G), 0.005);
            }
            let (a, q) = liquid.state();
            assert_eq!(a, a0.as_slice(), "{shape:?} {fill}");
            assert!(q.iter().all(|&q| q == 0.0), "{shape:?} {fill}");
            let l = liquid.loads();
            assert_eq!(l.force[0], 0.0, "{shape:?} {fill}");
            assert!((l.force[2] + w).abs() < 1e-12 * w, "{shape:?} {fill}");
            assert!(l.moment[1].abs() < 1e-12 * w, "{shape:?} {fill}: {l:?}");
        }
    }
}

#[test]
fn long_waves_travel_at_the_speed_of_the_sections_hydraulic_depth() {
    // A 200 m channel whose first mode is a long wave (k h < 0.02): its period is the
    // time a wave of speed sqrt(g A / T) takes to run there and back.
    let length = 200.0;
    for shape in sections() {
        let fill = 0.4;
        let c = (G * hydraulic_depth(shape, fill)).sqrt();
        let period = 2.0 * length / c;
        let dt = 0.02;
        let mut liquid = Shallow::new(shape, length, fill, RHO, G, 400).unwrap();
        let steps = (2.2 * period / dt) as usize;
        let cx = centroid_history(&mut liquid, 1e-3, dt, steps);
        // A step's response: every odd mode peaks at half periods (loads lag a step).
        let peaks = maxima(&cx, 0.0, dt);
        let measured = peaks[1] - peaks[0];
        println!("{shape:?}: period {measured} s, 2 L / sqrt(g A / T) = {period} s");
        assert!(
            (measured / period - 1.0).abs() < 5e-4,
            "{shape:?}: period {measured} s, a wave of speed {c} m/s gives {period} s"
        );
    }
}

#[test]
fn the_first_modes_frequency_is_potential_flows_with_dispersion() {
    // The half-full 6.6 m box: k h = 0.57, where plain shallow water is 5 % fast.
    let (length, height, fill) = (6.6, 2.4, 0.5);
    let h = fill * height;
    let k = PI / length;
    let potential = (G * k * (k * h).tanh()).sqrt();
    let shape = SectionShape::Rectangle { width: 1.0, height };
    let dt = 0.005;
    let frequency = |liquid: Shallow| {
        let mut liquid = liquid;
        let cx = centroid_history(&mut liquid, 0.01, dt, 8000);
        let peaks = maxima(&cx, 0.0, dt);
        let periods = (peaks.len() - 1) as f64;
        2.0 * PI * periods / (peaks[peaks.len() - 1] - peaks[0])
    };
    let dispersive = frequency(Shallow::new(shape, length, fill, RHO, G, 64).unwrap());
    let plain = frequency(
        Shallow::new(shape, length, fill, RHO, G, 64)
            .unwrap()
            .without_dispersion(),
    );
    println!(
        "first mode: dispersive {dispersive}, plain {plain}, potential flow {potential} rad/s"
    );
    assert!(
        (dispersive / potential - 1.0).abs() < 2e-3,
        "dispersive {dispersive} rad/s against potential flow's {potential}"
    );
    assert!(
        plain / potential - 1.0 > 0.04,
        "plain shallow water {plain} rad/s against potential flow's {potential}"
    );
}

#[test]
fn the_impulsive_load_of_a_step_is_housners() {
    // At a step of the deceleration the liquid that cannot move yet pushes the front head:
    // Housner's impulsive mass of a rectangular tank, m tanh(x) / x with
    // x = sqrt(3) L / (2 h), which Peregrine's correction gives exactly in the continuum.
    let (length, height, fill, a) = (6.6, 2.4, 0.5, 3.5);
    let h = fill * height;
    let x = 3f64.sqrt() * length / (2.0 * h);
    let housner = x.tanh() / x;
    let shape = SectionShape::Rectangle { width: 1.0, height };
    let mut liquid = Shallow::new(shape, length, fill, RHO, G, 64).unwrap();
    let m = liquid.mass();
    liquid.step(PitchInputs::level(a, G), 0.001);
    liquid.step(PitchInputs::level(a, G), 0.001);
    // The loads at the end of the first step: the mean of its and the next step's.
    let fx = liquid.loads().force[0];
    println!("impulsive load {} m a, Housner's {housner}", fx / (m * a));
    assert!(
        (fx / (m * a) / housner - 1.0).abs() < 0.01,
        "fx {} m a at the step, Housner's {housner}",
        fx / (m * a)
    );
}

#[test]
fn mass_is_conserved_to_rounding_under_braking_at_1_g_then_release() {
    let motion = |t: f64| if t < 3.0 { 9.81 } else { 0.0 };
    for shape in sections() {
        for (length, fill) in [(6.6, 0.05), (6.6, 0.5), (2.2, 0.95), (3.3, 0.7)] {
            let mut liquid = Shallow::new(shape, length, fill, RHO, G, 32).unwrap();
            let v0 = liquid.volume();
            let w = liquid.mass() * G;
            for k in 0..1600 {
                let t = k as f64 * 0.005;
                liquid.step(PitchInputs::level(motion(t), G), 0.005);
                let v = liquid.volume();
                assert!(
                    (v / v0 - 1.0).abs() < 1e-13,
                    "{shape:?} {length} m {fill}: volume {v} of {v0} at {t} s"
                );
                let (a, q) = liquid.state();
                assert!(
                    a.iter().all(|&a| a >= 0.0) && q.iter().all(|q| q.is_finite()),
                    "{shape:?} {length} m {fill} at {t} s: {a:?} {q:?}"
                );
                let l = liquid.loads();
                assert!(
                    l.force.iter().all(|f| f.abs() < 10.0 * w),
                    "{shape:?} {length} m {fill} at {t} s: {l:?}"
                );
            }
        }
    }
}

/// The peak `fx` and `my + 2.2 fx` of the half-full box of the CFD suite braked smoothly to
/// 2 m/s^2 (a raised cosine over 1 s), on `cells` cells with steps proportional to them.
fn smooth_braking_peaks(cells: usize) -> (f64, f64) {
    let rows: Vec<MotionRow> = (0..=100)
        .map(|i| {
            let t = i as f64 * 0.01;
            MotionRow {
                t,
                a_p: 1.0 - (PI * t).cos(),
                a_r: 0.0,
            }
        })
        .chain(std::iter::once(MotionRow {
            t: 4.0,
            a_p: 2.0,
            a_r: 0.0,
        }))
        .collect();
    let motion = Motion::new(rows).unwrap();
    let shape = SectionShape::Rectangle {
        width: 1.0,
        height: 2.4,
    };
    let liquid = Shallow::new(shape, 6.6, 0.3, RHO, G, cells).unwrap();
    let dt = 0.005 * 32.0 / cells as f64;
    let rows = liquid.respond(&motion, G, dt).unwrap();
    let fx = rows.iter().map(|r| r.loads.force[0]).fold(0.0, f64::max);
    let road = rows
        .iter()
        .map(|r| r.loads.moment[1] + 2.2 * r.loads.force[0])
        .fold(0.0, f64::max);
    (fx, road)
}

#[test]
fn the_peak_loads_converge_with_the_grid() {
    let peaks: Vec<(f64, f64)> = [16, 32, 64, 128]
        .into_iter()
        .map(smooth_braking_peaks)
        .collect();
    for (name, pick) in [
        ("fx", (|p: &(f64, f64)| p.0) as fn(&(f64, f64)) -> f64),
        ("M_road", |p: &(f64, f64)| p.1),
    ] {
        let v: Vec<f64> = peaks.iter().map(pick).collect();
        let orders: Vec<f64> = (0..2)
            .map(|i| ((v[i + 1] - v[i]).abs() / (v[i + 2] - v[i + 1]).abs()).log2())
            .collect();
        println!("peak {name}: {v:?}, observed orders {orders:?}");
        // Converging: each refinement's change at least halves (order >= 1).
        assert!(
            orders.iter().all(|&p| p >= 1.0),
            "peak {name} on 16..128 cells {v:?}: orders {orders:?}"
        );
        assert!(((v[3] - v[2]) / v[3]).abs() < 2e-3, "{name}: {v:?}");
    }
}

#[test]
fn a_motion_in_one_plane_keeps_its_rows_and_that_planes_input() {
    let motion = Motion::new(vec![
        MotionRow {
            t: 0.0,
            a_p: 0.0,
            a_r: 0.0,
        },
        MotionRow {
            t: 0.0,
            a_p: 3.5,
            a_r: 2.0,
        },
        MotionRow {
            t: 4.0,
            a_p: 1.0,
            a_r: -2.0,
        },
    ])
    .unwrap();
    let (pitch, roll) = (motion.in_plane(false), motion.in_plane(true));
    assert_eq!(pitch.breakpoints(), motion.breakpoints());
    for t in [0.0, 1.0, 2.5, 4.0] {
        let (a_p, a_r) = motion.at(t, true);
        assert_eq!(pitch.at(t, true), (a_p, 0.0));
        assert_eq!(roll.at(t, true), (0.0, a_r));
    }
    // The pitch liquid refuses the whole motion (its a_r) but takes its pitch plane.
    let shape = SectionShape::Circle { diameter: 2.4 };
    let liquid = Shallow::new(shape, 3.3, 0.5, RHO, G, 32).unwrap();
    assert_eq!(liquid.respond(&motion, G, 0.005).unwrap_err().field, "a_r");
    assert_eq!(liquid.respond(&pitch, G, 0.005).unwrap().len(), 801);
}

#[test]
fn a_roof_slam_on_a_fine_grid_stays_bounded() {
    // The 0.3-full box braked at 5 m/s^2 on 128 cells: the bore slams the roof inside a
    // 5 ms step, where the slot's waves outrun the step's estimate of its speeds.
    let motion = Motion::new(vec![
        MotionRow {
            t: 0.0,
            a_p: 0.0,
            a_r: 0.0,
        },
        MotionRow {
            t: 0.0,
            a_p: 5.0,
            a_r: 0.0,
        },
        MotionRow {
            t: 3.0,
            a_p: 5.0,
            a_r: 0.0,
        },
    ])
    .unwrap();
    let shape = SectionShape::Rectangle {
        width: 1.0,
        height: 2.4,
    };
    let liquid = Shallow::new(shape, 6.6, 0.3, RHO, G, 128).unwrap();
    let w = liquid.mass() * G;
    let rows = liquid.respond(&motion, G, 0.005).unwrap();
    for r in &rows {
        let (f, my) = (r.loads.force, r.loads.moment[1]);
        assert!(
            f[0].abs() < 3.0 * w && f[2].abs() < 30.0 * w && my.abs() < 30.0 * w * 3.3,
            "at {} s: {f:?}, my {my}",
            r.t
        );
    }
}
