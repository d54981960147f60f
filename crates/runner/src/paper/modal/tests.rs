//! The report's findings on the paper's pendulum against the modal model.

use super::*;

fn case(run: [f64; 2], lift: Option<(f64, Axle)>, load_front: f64) -> Case {
    Case {
        to_stop: [0.2, 0.3],
        run,
        t_stop: 5.0,
        lift,
        load_min: [load_front, 0.9],
        unload: (load_front <= 0.0).then_some((6.0, Axle::Front)),
        pitch_angle_max: 0.5,
    }
}

fn model(label: &str, c: Case) -> ModelCases {
    ModelCases {
        label: label.into(),
        cases: [[c; 3]; 2],
    }
}

#[test]
fn worst_axle_follows_the_table() {
    assert_eq!(case([0.5, 0.4], None, 0.5).worst_run(), Axle::Front);
    assert_eq!(case([0.4, 0.5], None, 0.5).worst_run(), Axle::Rear);
    // A tie at 1: the axle whose wheel lifted first.
    let tie = case([1.0, 1.0], Some((7.0, Axle::Rear)), 0.5);
    assert_eq!(tie.worst_run(), Axle::Rear);
    assert_eq!(tie.worst_to_stop(), Axle::Rear);
    assert_eq!(tie.lift_after_stop(), Some(true));
}

#[test]
fn findings_count_what_the_tables_show() {
    let paper = model("paper", case([1.0, 0.2], Some((6.5, Axle::Front)), -0.1));
    let mut modal = model("modal", case([0.4, 0.6], None, 0.2));
    // One case of the modal model lifts a front wheel before the stop.
    modal.cases[1][2] = case([1.0, 0.6], Some((4.0, Axle::Front)), 0.2);
    let text = findings(&[paper, modal]);
    assert!(
        text.contains(
            "A wheel lifts with the paper in all 6 cases (A 3, B 3), all of them after the \
             stop (1.50 s after it), on the front axle; with the modal in 1 of 6 cases (A 0, \
             B 1), none of them after the stop, on the front axle."
        ),
        "{text}"
    );
    assert!(
        text.contains(
            "without any roll-over) with the paper in all 6 cases (A 3, B 3), the front \
             axle, all of them after the stop, the smallest front axle load -0.100 of \
             static; with the modal in none of the 6 cases, the smallest front axle load \
             0.200 of static."
        ),
        "{text}"
    );
    // The worst axle is counted from the same cases as the tables' column.
    assert!(
        text.contains(
            "The front axle is the worst with the paper in all 6 cases over the run and none \
             of the 6 up to the stop; with the modal in 1 of 6 cases over the run and none of \
             the 6 up to the stop."
        ),
        "{text}"
    );
    assert!(text.contains("changes by 0 % with the modal."), "{text}");
}

#[test]
fn spans_and_lists() {
    assert_eq!(span([0.1234, 0.1231].into_iter(), 3), "0.123");
    assert_eq!(span([0.2, -0.1].into_iter(), 2), "-0.10 to 0.20");
    assert_eq!(list(&["a".into(), "b".into(), "c".into()]), "a, b and c");
    assert_eq!(of(0, 6), "none of the 6");
    assert_eq!(of(6, 6), "all 6");
}
