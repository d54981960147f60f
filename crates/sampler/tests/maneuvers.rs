//! Manoeuvre kinematics against closed forms, study-file parsing, traces.

use slosh_sampler::path::{PAPER_583M, builtin_road};
use slosh_sampler::{
    Direction, InputBuffers, Maneuver, ManeuverKind, ManeuverSpec, Path, rng_from_seed,
};

#[derive(serde::Deserialize)]
struct Study {
    maneuver: ManeuverSpec,
}

fn parse(toml_text: &str) -> ManeuverSpec {
    toml::from_str::<Study>(toml_text).unwrap().maneuver
}

fn brake(radius: f64) -> ManeuverSpec {
    let mut s = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    s.set_param("radius", radius).unwrap();
    s
}

#[test]
fn brake_in_turn_matches_closed_form() {
    let m = brake(287.0).build().unwrap();
    let Maneuver::BrakeInTurn(b) = &m else {
        panic!()
    };
    let (v0, d, dt) = (30.0 / 3.6, 3.5, 0.01);
    assert_eq!(b.initial_speed, v0);
    let lt = v0.powi(3) / (0.5 * 287.0);
    assert!((b.transition - lt).abs() < 1e-12);
    let s_b = 20.0 + lt;
    let t_b = s_b / v0;
    assert!((b.brake_time - t_b).abs() < 1e-12);
    assert!((b.stop_time() - (t_b + v0 / d)).abs() < 1e-12);

    let mut buf = InputBuffers::default();
    let stats = m.generate(dt, &mut rng_from_seed(0), &mut buf).unwrap();
    assert_eq!(buf.len(), 2001); // duration / dt + 1
    for n in 0..buf.len() {
        let t = n as f64 * dt;
        let (s, v, ap) = if t < t_b {
            (v0 * t, v0, 0.0)
        } else if t < t_b + v0 / d {
            let tau = t - t_b;
            (s_b + v0 * tau - 0.5 * d * tau * tau, v0 - d * tau, d)
        } else {
            (s_b + v0 * v0 / (2.0 * d), 0.0, 0.0)
        };
        assert!((buf.s[n] - s).abs() < 1e-12, "s at {t}");
        assert!((buf.v[n] - v).abs() < 1e-12, "v at {t}");
        assert_eq!(buf.a_pitch[n], ap, "a_pitch at {t}");
        if buf.s[n] >= s_b {
            // On the arc (left turn: positive).
            assert!((buf.a_roll[n] - v * v / 287.0).abs() < 1e-12);
        }
    }
    // Stopping distance v0^2 / (2 d) after the braking point.
    let last = *buf.s.last().unwrap();
    assert!((last - s_b - v0 * v0 / (2.0 * d)).abs() < 1e-12);
    // Breakpoints: pitch 0 -> d at the onset, d -> 0 at the stop.
    assert_eq!(buf.pitch_breakpoints.len(), 2);
    let p0 = buf.pitch_breakpoints[0];
    assert!((p0.t - t_b).abs() < 1e-12 && p0.before == 0.0 && p0.after == d);
    let p1 = buf.pitch_breakpoints[1];
    assert!((p1.t - b.stop_time()).abs() < 1e-12 && p1.before == d && p1.after == 0.0);
    // Roll: start of the transition, end of the transition (= braking onset), in order.
    let rb = &buf.roll_breakpoints;
    assert_eq!(rb.len(), 2, "{rb:?}");
    assert!((rb[0].t - 20.0 / v0).abs() < 1e-12 && rb[0].before == 0.0 && rb[0].after == 0.0);
    assert!((rb[1].t - t_b).abs() < 1e-12);
    assert!((rb[1].before - v0 * v0 / 287.0).abs() < 1e-12 && rb[1].before == rb[1].after);
    assert!(rb.windows(2).all(|w| w[0].t < w[1].t));
    // Realised stats are those of the time samples.
    let mean = buf.v.iter().sum::<f64>() / buf.len() as f64;
    assert!((stats.speed_mean - mean).abs() < 1e-12);
    let exc = buf.excitation();
    assert_eq!(exc.dt, dt);
    assert_eq!(exc.roll.samples.len(), 2001);
    assert_eq!(exc.pitch.breakpoints.len(), 2);
}

#[test]
fn brake_at_time_and_right_turn_and_step_transition() {
    let m = parse(
        r#"
        [maneuver]
        kind = "brake-in-turn"
        initial_speed_kmh = 36.0
        radius = 100.0
        direction = "right"
        transition = 0
        lead_in = 10.0
        deceleration = 2.0
        brake_at = { time = 3.0 }
        duration = 10.0
        "#,
    )
    .build()
    .unwrap();
    let mut buf = InputBuffers::default();
    m.generate(0.01, &mut rng_from_seed(1), &mut buf).unwrap();
    assert_eq!(buf.len(), 1001);
    // Braking is ON at the sample that falls on the onset.
    assert_eq!(buf.a_pitch[299], 0.0);
    assert_eq!(buf.a_pitch[300], 2.0);
    // Stops at t = 3 + 10/2 = 8 s, after s = 30 + 25 = 55 m.
    assert_eq!(buf.a_pitch[800], 0.0);
    assert!((buf.s[1000] - 55.0).abs() < 1e-12);
    // Curvature step at s = 10 m (t = 1 s): a jump from 0 to -v^2/R.
    let j = buf.roll_breakpoints[0];
    assert!((j.t - 1.0).abs() < 1e-12);
    assert_eq!(j.before, 0.0);
    assert!((j.after + 100.0 / 100.0).abs() < 1e-12);
    assert!((buf.a_roll[500] + (10.0f64 - 2.0 * 2.0).powi(2) / 100.0).abs() < 1e-12);
}

#[test]
fn winding_road_at_constant_speed() {
    let m = ManeuverSpec::new(ManeuverKind::WindingRoad)
        .build()
        .unwrap();
    let v = 30.64 / 3.6;
    assert_eq!(m.reference_speed(), v);
    let mut buf = InputBuffers::default();
    let st = m.generate(0.01, &mut rng_from_seed(3), &mut buf).unwrap();
    assert_eq!(st.speed_cov, 0.0);
    let t_end = 583.0 / v;
    assert!(t_end > 68.0 && t_end < 69.0);
    assert_eq!(buf.len(), (t_end / 0.01).floor() as usize + 1);
    let path = m.path();
    for n in 0..buf.len() {
        let s = v * (n as f64 * 0.01);
        assert_eq!(buf.s[n], s);
        assert_eq!(buf.a_pitch[n], 0.0);
        assert_eq!(buf.a_roll[n], v * v * path.kappa(s));
    }
    // 4 curves x 4 transition ends.
    assert_eq!(buf.roll_breakpoints.len(), 16);
    assert!(buf.pitch_breakpoints.is_empty());
    let max_roll = buf.a_roll.iter().cloned().fold(0.0, f64::max);
    assert!((max_roll - v * v / 287.0).abs() < 1e-12);
}

#[test]
fn winding_road_study_table_and_inline_segments() {
    let spec = parse(
        r#"
        [maneuver]
        kind = "winding-road"
        segments = [ {straight = 50.0}, {radius = 287.0, direction = "left", angle_deg = 60.0, transition = "auto"}, {straight = 20.0}, {radius = 100.0, direction = "right", arc_length = 30.0, transition = 10} ]
        mean_speed_kmh = 30.64
        speed_cov = 0.05
        correlation_length = 40.0
        v_min_fraction = 0.3
        "#,
    );
    let m = spec.build().unwrap();
    let p = m.path();
    let c = p.curves();
    assert_eq!(c.len(), 2);
    assert!((c[0].deflection - 60f64.to_radians()).abs() < 1e-14);
    let v: f64 = 30.64 / 3.6;
    assert!((c[0].transition_in - v.powi(3) / (0.5 * 287.0)).abs() < 1e-12);
    assert!((p.heading(p.length()) - (60f64.to_radians() - 40.0 / 100.0)).abs() < 1e-12);
    let mut buf = InputBuffers::default();
    let st = m.generate(0.01, &mut rng_from_seed(9), &mut buf).unwrap();
    assert!((st.speed_cov - 0.05).abs() < 1e-12);
    assert!((buf.s.last().unwrap() - p.length()).abs() < 0.01 * 1.2 * v);
}

#[test]
fn radius_scale_and_tight_road() {
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.road = Some("paper-583m-tight".into());
    let tight = spec.build().unwrap();
    let mut spec = ManeuverSpec::new(ManeuverKind::WindingRoad);
    spec.set_param("maneuver.radius_scale", 0.1).unwrap();
    let scaled = spec.build().unwrap();
    assert_eq!(tight.path(), scaled.path());
    assert!((tight.path().length() - 583.0).abs() < 1e-9);
    let (segs, scale) = builtin_road(PAPER_583M).unwrap();
    let base = Path::from_segments(&segs, 8.5, scale, "road").unwrap();
    for (a, b) in base.curves().iter().zip(tight.path().curves()) {
        assert!((a.radius * 0.1 - b.radius).abs() < 1e-12);
        assert_eq!(a.direction, b.direction);
    }
    assert_eq!(base.curves()[2].direction, Direction::Right);
}

fn write(dir: &std::path::Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn trace_spec(file: &str, extra: &str) -> ManeuverSpec {
    parse(&format!(
        "[maneuver]\nkind = \"winding-road\"\nspeed_profile = {{ csv = \"{file}\"{extra} }}\n"
    ))
}

#[test]
fn csv_traces_distance_and_time() {
    let dir = tempfile::tempdir().unwrap();
    // A constant 36 km/h trace in distance reproduces the constant profile's timing.
    write(
        dir.path(),
        "d.csv",
        "distance_m,speed_kmh\n0,36\n300,36\n600,36\n",
    );
    let m = trace_spec("d.csv", "").build_in(dir.path()).unwrap();
    let mut buf = InputBuffers::default();
    m.generate(0.1, &mut rng_from_seed(0), &mut buf).unwrap();
    assert_eq!(buf.len(), 584); // 58.3 s at 10 m/s
    for n in 0..buf.len() {
        assert!((buf.s[n] - 1.0 * n as f64).abs() < 1e-9);
        assert!((buf.v[n] - 10.0).abs() < 1e-12);
        assert!(buf.a_pitch[n].abs() < 1e-12);
    }
    // Time trace with units from the study: accelerate 5 -> 10 m/s, then hold.
    write(dir.path(), "t.csv", "t,v\n0,5\n10,10\n100,10\n");
    let m = trace_spec(
        "t.csv",
        ", x = \"time\", x_units = \"s\", speed_units = \"m/s\"",
    )
    .build_in(dir.path())
    .unwrap();
    m.generate(0.05, &mut rng_from_seed(0), &mut buf).unwrap();
    let n_end = buf.len() - 1;
    assert!(buf.s[n_end] <= 583.0 && 583.0 - buf.s[n_end] < 0.05 * 10.0 + 1e-9);
    assert!(
        buf.v
            .iter()
            .all(|&v| (5.0 - 1e-12..=10.0 + 1e-12).contains(&v))
    );
    assert!(buf.a_pitch.iter().all(|a| a.is_finite() && *a <= 1e-12));
    // Distance covered during the first 10 s is the integral of the PCHIP cubic.
    assert!(buf.s[200] > 50.0 && buf.s[200] < 100.0);
}

#[test]
fn csv_trace_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let err = |name: &str, text: &str| {
        write(dir.path(), name, text);
        trace_spec(name, "")
            .build_in(dir.path())
            .unwrap_err()
            .to_string()
    };
    let e = err("a.csv", "distance_m,speed_kmh\n0,30\n10,abc\n");
    assert!(
        e.contains("line 3") && e.contains("\"abc\" is not a finite number"),
        "{e}"
    );
    let e = err("b.csv", "distance_m,speed_kmh\n0,30\n10,30\n5,30\n");
    assert!(
        e.contains("line 4") && e.contains("does not increase"),
        "{e}"
    );
    let e = err("c.csv", "time_s,speed_kmh\n0,30\n10,-1\n");
    assert!(
        e.contains("line 3") && e.contains("negative speed -1"),
        "{e}"
    );
    let e = err("d.csv", "distance,speed\n0,30\n10,30\n");
    assert!(e.contains("no unit for column \"distance\""), "{e}");
    let e = err("e.csv", "distance_m,speed_kmh\n0,30\n100,30\n");
    assert!(e.contains("covering the whole road, [0, 583] m"), "{e}");
    let e = err("f.csv", "time_s,speed_kmh\n0,30\n10,30\n");
    assert!(e.contains("reaches the end of the road"), "{e}");
    let e = trace_spec("missing.csv", "")
        .build_in(dir.path())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("missing.csv") && e.contains("cannot open"),
        "{e}"
    );
}
