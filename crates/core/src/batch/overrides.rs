//! The steps at which a lane's inputs are not simply its samples, found from its
//! breakpoints alone before the samples arrive (see the module docs of [`super`]).

use crate::coupled::PlaneDynamics;
use crate::run::{RunInProgress, Simulator, SlowStep};

/// A step at which a lane's input is not simply its samples, as its breakpoints make it: a
/// breakpoint on a sample sets a one-sided value there, and one inside a step that a plane
/// splits there ([`PlaneDynamics::splits`]) leaves the lanes' arithmetic altogether.
pub(super) struct Override<'a> {
    pub(super) step: usize,
    pub(super) roll: SlowStep<'a>,
    pub(super) pitch: SlowStep<'a>,
}

/// The overrides of one lane over `steps`, found from its breakpoints alone by walking its
/// cursors through the steps that reach one (which leaves them where the single run's are
/// at the end of `steps`). Most breakpoints of a winding road are kinks inside a step,
/// which change nothing there and give no override.
pub(super) fn overrides<'a, State>(
    sim: &Simulator,
    run: &mut RunInProgress<'a, State>,
    steps: usize,
) -> Vec<Override<'a>> {
    let mut list = Vec::new();
    let slow = |run: &RunInProgress<'_, State>, i: usize| {
        run.roll_cursor
            .first_slow_step(i)
            .min(run.pitch_cursor.first_slow_step(i))
    };
    let mut i = slow(run, 0);
    while i < steps {
        let roll = run.roll_cursor.step_ahead(i);
        let pitch = run.pitch_cursor.step_ahead(i);
        // Whether a step splits depends on its interior breakpoints alone.
        let split = sim.vehicle.roll.splits(&roll.input(0.0, 0.0))
            || sim.vehicle.pitch.splits(&pitch.input(0.0, 0.0));
        let sets_an_end = |s: &SlowStep<'_>| s.start.is_some() || s.end.is_some();
        if split || sets_an_end(&roll) || sets_an_end(&pitch) {
            list.push(Override {
                step: i,
                roll,
                pitch,
            });
        }
        i = slow(run, i + 1);
    }
    list
}
