//! Every bad description is an error naming the key and the value.

use slosh_sampler::{
    Design, DesignSpec, Distribution, GridValues, ManeuverKind, ManeuverSpec, Method, SegmentSpec,
};

fn msg<T: std::fmt::Debug>(r: Result<T, slosh_sampler::SamplerError>) -> String {
    r.unwrap_err().to_string()
}

#[test]
fn maneuver_errors() {
    let mut b = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    b.set_param("radius", -5.0).unwrap();
    assert_eq!(
        msg(b.build()),
        "maneuver.radius = -5: expected a positive number of metres"
    );
    let b = ManeuverSpec::new(ManeuverKind::BrakeInTurn);
    assert!(msg(b.build()).starts_with("maneuver.radius is missing"));

    let mut w = ManeuverSpec::new(ManeuverKind::WindingRoad);
    w.segments = Some(vec![]);
    let e = msg(w.build());
    assert!(
        e.starts_with(
            "maneuver.segments = 0 segments of total length 0 m: expected a road of positive length"
        ),
        "{e}"
    );
    w.segments = Some(vec![SegmentSpec::straight(0.0)]);
    assert_eq!(
        msg(w.build()),
        "maneuver.segments[0].straight = 0: expected a positive number of metres"
    );

    let mut w = ManeuverSpec::new(ManeuverKind::WindingRoad);
    w.set_param("speed_cov", -0.1).unwrap();
    assert_eq!(
        msg(w.build()),
        "maneuver.speed_cov = -0.1: expected a non-negative coefficient of variation"
    );
    let mut w = ManeuverSpec::new(ManeuverKind::WindingRoad);
    w.set_param("speed_cov", 0.05).unwrap();
    w.set_param("correlation_length", 0.0).unwrap();
    assert_eq!(
        msg(w.build()),
        "maneuver.correlation_length = 0: expected a positive number of metres"
    );
    w.set_param("correlation_length", -3.0).unwrap();
    assert!(msg(w.build()).starts_with("maneuver.correlation_length = -3"));

    let mut w = ManeuverSpec::new(ManeuverKind::WindingRoad);
    let e = msg(w.set_param("radius", 3.0));
    assert!(
        e.starts_with(
            "maneuver.radius = 3: unknown key; the numeric keys of a winding-road manoeuvre are"
        ),
        "{e}"
    );
    w.road = Some("paper-584m".into());
    assert!(msg(w.build()).starts_with("maneuver.road = \"paper-584m\": expected a built-in road"));
    let mut w = ManeuverSpec::new(ManeuverKind::WindingRoad);
    w.radius = Some(287.0);
    assert_eq!(
        msg(w.build()),
        "maneuver.radius = 287: unknown key; not a key of a winding-road manoeuvre"
    );
    let mut w = ManeuverSpec::new(ManeuverKind::WindingRoad);
    w.mean_speed = Some(8.0);
    w.mean_speed_kmh = Some(30.0);
    assert!(
        msg(w.build())
            .starts_with("maneuver.mean_speed = 8 conflicts with maneuver.mean_speed_kmh")
    );

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Study {
        maneuver: ManeuverSpec,
    }
    let e =
        toml::from_str::<Study>("[maneuver]\nkind = \"winding-road\"\nradious = 3\n").unwrap_err();
    assert!(e.to_string().contains("radious"), "{e}");
}

#[test]
fn design_errors() {
    let known = |k: &str| k == "tank.fill" || k == "maneuver.radius";
    let grid =
        |k: &str, v: GridValues| Design::new(&DesignSpec::Grid(vec![(k.into(), v)]), 1, 0, &known);
    let e = msg(grid("tank.fil", GridValues::List(vec![0.5, 0.7])));
    assert!(
        e.starts_with("design.grid.\"tank.fil\" = [0.5, 0.7]: unknown key"),
        "{e}"
    );
    let e = msg(grid(
        "tank.fill",
        GridValues::Linspace {
            start: 0.3,
            stop: 0.9,
            n: 0,
        },
    ));
    assert_eq!(
        e,
        "design.grid.\"tank.fill\" = { linspace = [0.3, 0.9, 0] }: expected n >= 1 values"
    );
    let e = msg(grid(
        "tank.fill",
        GridValues::Logspace {
            start: -1.0,
            stop: 0.9,
            n: 3,
        },
    ));
    assert!(
        e.contains("{ logspace = [-1, 0.9, 3] }: expected positive bounds"),
        "{e}"
    );
    let e = msg(grid("tank.fill", GridValues::List(vec![])));
    assert!(e.contains("= []: expected a non-empty list"), "{e}");

    let rnd = |d: Distribution| {
        Design::new(
            &DesignSpec::Random {
                method: Method::Lhs,
                samples: 10,
                factors: vec![("tank.fill".into(), d)],
            },
            1,
            0,
            &known,
        )
    };
    let e = msg(rnd(Distribution::Uniform { lo: 0.9, hi: 0.3 }));
    assert_eq!(
        e,
        "design.factors.\"tank.fill\" = { uniform = [0.9, 0.3] }: expected a lower bound that is not above the upper bound"
    );
    let e = msg(rnd(Distribution::Normal {
        mean: 0.5,
        sd: 0.1,
        truncate: Some((0.8, 0.2)),
    }));
    assert!(
        e.contains("truncate = [0.8, 0.2] }: expected truncation bounds"),
        "{e}"
    );
    let e = msg(rnd(Distribution::Normal {
        mean: 0.5,
        sd: -0.1,
        truncate: None,
    }));
    assert!(e.contains("{ normal = [0.5, -0.1] }: expected"), "{e}");
    let e = msg(Design::new(&DesignSpec::Single, 0, 0, &known));
    assert_eq!(e, "design.replicates = 0: expected at least 1 run per cell");
    let e = msg(Design::new(
        &DesignSpec::Random {
            method: Method::Sobol,
            samples: 70_000,
            factors: vec![],
        },
        1,
        0,
        &known,
    ));
    assert!(
        e.starts_with("design.samples = 70000: expected at most 65536"),
        "{e}"
    );
}
